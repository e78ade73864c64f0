//! A real slicer takes what pcbend writes: every STL of the shipped examples and of the
//! paper's icosa-020 (support, hollow support, diffuser, and each part cut to fit a small
//! printer) and the paper's dome's support parts cut for a 250 × 210 × 210 mm printer go
//! through PrusaSlicer's command line (Debian's `prusa-slicer`, 0.4 mm nozzle, 0.2 mm layers)
//! on a bed of that size; the dome's whole support does not fit that bed, which is why it is
//! cut. The diffusers' `print_minutes` is held within 25 % of PrusaSlicer's own estimate (the
//! dome's diffuser, four parts, by hand: `--ignored`).
//!
//! Needs `prusa-slicer`: required on CI (`CI=true`, installed by `.ci/run`), a loud SKIPPED
//! line elsewhere.

mod common;

use common::{loud, paper_mesh, root, run_report, scratch, skip_no_mesh};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The slicer, or None (and a loud skip) when it is not installed; on CI its absence fails.
fn slicer(test: &str) -> Option<PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("prusa-slicer"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
        assert!(
            !ci,
            "{test}: prusa-slicer is required on CI but was not found"
        );
        loud(&format!(
            "SKIPPED {test}: prusa-slicer not installed (Debian: apt install prusa-slicer)"
        ));
    }
    found
}

/// What PrusaSlicer made of one STL on a `w × d` bed with `h` of height.
enum Sliced {
    /// Its print-time estimate, minutes.
    Minutes(f64),
    /// Refused because the part does not fit the bed.
    DoesNotFit,
}

fn slice(slicer: &Path, stl: &Path, [w, d, h]: [f64; 3]) -> Sliced {
    let gcode = stl.with_extension("gcode");
    let out = Command::new(slicer)
        .args([
            "--export-gcode",
            "--nozzle-diameter",
            "0.4",
            "--layer-height",
            "0.2",
        ])
        .args(["--first-layer-height", "0.2", "--bed-shape"])
        .arg(format!("0x0,{w}x0,{w}x{d},0x{d}"))
        .arg("--max-print-height")
        .arg(h.to_string())
        .arg("-o")
        .arg(&gcode)
        .arg(stl)
        .output()
        .expect("run prusa-slicer");
    let text =
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout);
    if text.contains("could not fit on the bed") {
        return Sliced::DoesNotFit;
    }
    let g = std::fs::read_to_string(&gcode).unwrap_or_else(|_| {
        let tail: Vec<&str> = (text.lines())
            .filter(|l| !l.contains("[trace]") && !l.contains("[debug]"))
            .collect();
        panic!(
            "prusa-slicer made no G-code for {}: {}",
            stl.display(),
            tail[tail.len().saturating_sub(8)..].join("\n")
        )
    });
    let line = (g.lines())
        .find(|l| l.starts_with("; estimated printing time (normal mode) ="))
        .unwrap_or_else(|| panic!("{}: no time estimate in the G-code", stl.display()));
    Sliced::Minutes(minutes(line.rsplit('=').next().unwrap_or("")))
}

/// `1d 2h 8m 55s` → minutes.
fn minutes(s: &str) -> f64 {
    s.split_whitespace()
        .map(|t| {
            let (n, unit) = t.split_at(t.len() - 1);
            let n: f64 = n.parse().unwrap_or(0.0);
            n * match unit {
                "d" => 1440.0,
                "h" => 60.0,
                "m" => 1.0,
                _ => 1.0 / 60.0,
            }
        })
        .sum()
}

fn sliced_minutes(slicer: &Path, stl: &Path, vol: [f64; 3]) -> f64 {
    match slice(slicer, stl, vol) {
        Sliced::Minutes(m) => m,
        Sliced::DoesNotFit => panic!(
            "{}: PrusaSlicer says it does not fit {vol:?}",
            stl.display()
        ),
    }
}

fn part_files(rep: &Value, section: &str, key: &str) -> Vec<PathBuf> {
    (rep[section][key].as_array().unwrap().iter())
        .map(|p| PathBuf::from(p["file"].as_str().unwrap()))
        .collect()
}

#[test]
fn the_examples_supports_diffusers_and_parts_slice() {
    let Some(slicer) = slicer("the_examples_supports_diffusers_and_parts_slice") else {
        return;
    };
    for name in ["icosahedron-35mm", "tetrahedron-40mm"] {
        let mesh = root().join(format!("examples/{name}.off"));
        slice_everything(&slicer, name, &mesh, "small");
    }
}

#[test]
fn a_paper_meshs_supports_diffuser_and_parts_slice() {
    let test = "a_paper_meshs_supports_diffuser_and_parts_slice";
    let Some(slicer) = slicer(test) else {
        return;
    };
    let Some(mesh) = paper_mesh("icosa-020") else {
        return skip_no_mesh(test, "icosa-020");
    };
    slice_everything(&slicer, "icosa-020", &mesh, "big");
}

/// Every STL pcbend writes for `mesh` (a closed one) through PrusaSlicer: the support and
/// the diffuser on a 250 x 210 x 210 bed (the diffuser's estimate within 25 %), the hollow
/// support, and each part of both cut for a 40 mm printer on a 40 mm bed.
fn slice_everything(slicer: &Path, name: &str, mesh: &Path, module: &str) {
    let bed = [250.0, 210.0, 210.0];
    let dir = scratch(&format!("slice-{name}"));
    let at = |f: &str| dir.join(format!("{name}-{f}"));
    let rep = run_report(
        mesh,
        &dir.join(format!("{name}.kicad_pcb")),
        &[
            "--module",
            module,
            "--support",
            at("support.stl").to_str().unwrap(),
            "--diffuser",
            at("diffuser.stl").to_str().unwrap(),
        ],
        name,
    );
    sliced_minutes(slicer, &at("support.stl"), bed);
    let ps = sliced_minutes(slicer, &at("diffuser.stl"), bed);
    let ours = rep["diffuser"]["print_minutes"].as_f64().unwrap();
    assert!(
        (ours - ps).abs() <= 0.25 * ps,
        "{name}: diffuser print_minutes {ours:.0} vs PrusaSlicer {ps:.0}"
    );
    loud(&format!(
        "{name}: diffuser print_minutes {ours:.0}, PrusaSlicer {ps:.0} min"
    ));
    // hollow, and cut for a printer a third of the object's size
    let mut parts = Vec::new();
    for (sub, extra) in [("hollow", &["--support-shell", "3"][..]), ("cut", &[][..])] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).unwrap();
        let support = d.join("support.stl");
        let mut args = vec![
            "--support",
            support.to_str().unwrap(),
            "--max-print",
            "40x40x40",
        ];
        args.extend_from_slice(extra);
        let rep = run_report(mesh, &d.join(format!("{name}.kicad_pcb")), &args, name);
        sliced_minutes(slicer, &support, bed);
        parts.extend(part_files(&rep, "support", "parts"));
    }
    for part in parts {
        sliced_minutes(slicer, &part, [40.0, 40.0, 40.0]);
    }
}

#[test]
fn the_dome_needs_its_parts_on_a_250_x_210_bed_and_they_slice() {
    let test = "the_dome_needs_its_parts_on_a_250_x_210_bed_and_they_slice";
    let Some(slicer) = slicer(test) else {
        return;
    };
    let Some(mesh) = paper_mesh("dome-081") else {
        return skip_no_mesh(test, "dome-081");
    };
    let dir = scratch("slice-dome");
    let support = dir.join("dome-support.stl");
    let rep = run_report(
        &mesh,
        &dir.join("dome.kicad_pcb"),
        &[
            "--support",
            support.to_str().unwrap(),
            "--max-print",
            "250x210x210",
        ],
        "dome",
    );
    let bed = [250.0, 210.0, 210.0];
    assert!(
        matches!(slice(&slicer, &support, bed), Sliced::DoesNotFit),
        "the dome's whole support (255 x 255 mm) should not fit a 250 x 210 bed"
    );
    let parts = part_files(&rep, "support", "parts");
    assert!(parts.len() >= 2);
    for part in &parts {
        let m = sliced_minutes(&slicer, part, bed);
        loud(&format!("{}: PrusaSlicer {m:.0} min", part.display()));
    }
}

/// The dome's diffuser in the parts a 250 x 210 bed takes, and its print estimate against
/// PrusaSlicer's (about 4 minutes of slicing: by hand, `-- --ignored`).
#[test]
#[ignore = "slices 2 079 housings (about 4 min); run with --ignored"]
fn the_domes_diffuser_parts_slice_and_the_estimate_holds() {
    let test = "the_domes_diffuser_parts_slice_and_the_estimate_holds";
    let Some(slicer) = slicer(test) else {
        return;
    };
    let Some(mesh) = paper_mesh("dome-081") else {
        return skip_no_mesh(test, "dome-081");
    };
    let dir = scratch("slice-dome-diffuser");
    // the diffuser is the unfolded sheet (337 x 398 mm as one board): boards of at most
    // 200 x 200 mm give diffuser parts a 250 x 210 bed takes
    let rep = run_report(
        &mesh,
        &dir.join("dome.kicad_pcb"),
        &[
            "--diffuser",
            dir.join("dome-diffuser.stl").to_str().unwrap(),
            "--max-board",
            "200x200",
            "--max-print",
            "250x210x210",
        ],
        "dome",
    );
    let bed = [250.0, 210.0, 210.0];
    let diffuser = part_files(&rep, "diffuser", "part_files");
    assert_eq!(
        diffuser.len() as u64,
        rep["diffuser"]["parts"].as_u64().unwrap()
    );
    let ps: f64 = diffuser
        .iter()
        .map(|p| sliced_minutes(&slicer, p, bed))
        .sum();
    let ours = rep["diffuser"]["print_minutes"].as_f64().unwrap();
    loud(&format!(
        "dome-081 diffuser, {} parts: print_minutes {ours:.0}, PrusaSlicer {ps:.0} min",
        diffuser.len()
    ));
    assert!(
        (ours - ps).abs() <= 0.25 * ps,
        "dome diffuser print_minutes {ours:.0} vs PrusaSlicer {ps:.0}"
    );
}
