//! `--max-print WxDxH`: the support cut into parts a printer takes, read back from the STL
//! files as written — every part a closed 2-manifold inside the build volume, the parts
//! adding up to the support, the joints pinned where there is room — and the errors a user
//! meets (a face too large for the printer, a diffuser part too large, a bad volume).

mod common;

use common::{paper_mesh, read_stl, root, run, run_report, scratch, skip_no_mesh};
use glam::DVec3;
use serde_json::Value;
use std::path::Path;

/// The printed parts' margin from the bed's edges (src/support/print.rs BED_MARGIN).
const BED_MARGIN: f64 = 1.0;

/// Checks every part of `rep`'s `section` (`support` or `diffuser`) against the volume
/// `w x d x h`, as its STL holds it; returns the parts' summed volume before their holes.
/// The shipped example's command line with its support cut for a printer of `volume`,
/// writing `ico.kicad_pcb` and `ico-support.stl` (and its parts) into `dir`.
fn example_cut_for(dir: &Path, volume: &str) -> Vec<String> {
    let mesh = root().join("examples/icosahedron-35mm.off");
    let path = |p: &Path| p.to_str().unwrap().to_string();
    vec![
        path(&mesh),
        "-o".into(),
        path(&dir.join("ico.kicad_pcb")),
        "--support".into(),
        path(&dir.join("ico-support.stl")),
        "--max-print".into(),
        volume.into(),
    ]
}

fn as_strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn check_parts(parts: &[Value], dir: &Path, [w, d, h]: [f64; 3]) -> f64 {
    let mut sum = 0.0;
    for p in parts {
        let file = dir.join(p["file"].as_str().unwrap());
        let m = read_stl(&file);
        m.check_closed_manifold()
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert_eq!(m.triangles.len() as u64, p["triangles"].as_u64().unwrap());
        let lo = m.vertices.iter().fold(DVec3::INFINITY, |l, v| l.min(*v));
        let hi = m
            .vertices
            .iter()
            .fold(DVec3::NEG_INFINITY, |a, v| a.max(*v));
        let e = 1e-3; // f32 in the file
        assert!(lo.z.abs() < e, "{}: not on the bed ({lo})", file.display());
        assert!(
            lo.x >= BED_MARGIN - e && lo.y >= BED_MARGIN - e,
            "{}: {lo}",
            file.display()
        );
        assert!(
            hi.x <= w - BED_MARGIN + e && hi.y <= d - BED_MARGIN + e && hi.z <= h + e,
            "{}: {hi} outside {w}x{d}x{h}",
            file.display()
        );
        let size: Vec<f64> = (p["size_mm"].as_array().unwrap().iter())
            .map(|v| v.as_f64().unwrap())
            .collect();
        let got = hi - lo;
        for k in 0..3 {
            assert!((size[k] - got[k]).abs() < 2e-3, "{}: size", file.display());
        }
        let v = m.signed_volume();
        let reported = p["volume_mm3"].as_f64().unwrap();
        assert!((v - reported).abs() < 1e-4 * reported, "{v} vs {reported}");
        sum += p["solid_mm3"].as_f64().unwrap();
    }
    sum
}

#[test]
fn dome_support_fits_a_250_x_210_x_210_printer_in_parts_adding_up_to_it() {
    let Some(mesh) = paper_mesh("dome-081") else {
        return skip_no_mesh("dome_support_fits_a_250_x_210_x_210_printer", "dome-081");
    };
    let dir = scratch("print-dome");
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
        "dome --max-print",
    );
    let s = &rep["support"];
    assert_eq!(s["max_print"]["w"], 250.0);
    let parts = s["parts"].as_array().unwrap();
    // 255 x 255 x 93 mm: more than the bed in both directions, so at least two parts
    assert!(parts.len() >= 2, "{parts:?}");
    let sum = check_parts(parts, &dir, [250.0, 210.0, 210.0]);
    let whole = s["volume_mm3"].as_f64().unwrap();
    assert!(
        (sum - whole).abs() <= 1e-3 * whole,
        "parts {sum} mm³ vs support {whole} mm³"
    );
    // the whole support is still written, and each part is a piece of it moved rigidly by
    // its `transform`: a rotation, and most of the part's vertices are the whole's moved
    let whole_mesh = read_stl(&support);
    assert!((whole_mesh.signed_volume() - whole).abs() < 1e-4 * whole);
    for p in parts {
        let rows: Vec<[f64; 4]> = serde_json::from_value(p["transform"].clone()).unwrap();
        let r: Vec<DVec3> = rows.iter().map(|w| DVec3::new(w[0], w[1], w[2])).collect();
        let t = DVec3::new(rows[0][3], rows[1][3], rows[2][3]);
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((r[i].dot(r[j]) - want).abs() < 1e-9, "{rows:?}");
            }
        }
        assert!(
            (r[0].cross(r[1]).dot(r[2]) - 1.0).abs() < 1e-9,
            "a reflection: {rows:?}"
        );
        let key = |q: DVec3| (q * 100.0).round().as_i64vec3().to_array();
        let moved: std::collections::HashSet<[i64; 3]> = (whole_mesh.vertices.iter())
            .map(|&v| key(DVec3::new(r[0].dot(v), r[1].dot(v), r[2].dot(v)) + t))
            .collect();
        let file = read_stl(&dir.join(p["file"].as_str().unwrap()));
        let hits = (file.vertices.iter())
            .filter(|&&v| moved.contains(&key(v)))
            .count();
        assert!(
            2 * hits > file.vertices.len(),
            "{} of {} vertices of {} are the whole's moved",
            hits,
            file.vertices.len(),
            p["file"]
        );
    }
    // a 2 mm shell: the joints have no room for pins, and the run says so
    for j in s["joints"].as_array().unwrap() {
        assert_eq!(j["pins"], 0, "{j}");
    }
    let warned = rep["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str()
            .is_some_and(|w| w.contains("no room for pin holes"))
    });
    assert!(warned, "{:?}", rep["warnings"]);
    assert!(rep["files"].as_array().unwrap().len() >= 3 + parts.len());
}

#[test]
fn the_example_cut_small_gets_pinned_numbered_joints_and_its_hollow_too() {
    let mesh = root().join("examples/icosahedron-35mm.off");
    let dir = scratch("print-ico");
    for (extra, pinned) in [(&[][..], true), (&["--support-shell", "4"][..], false)] {
        let sup = dir.join("ico-support.stl");
        let mut args = vec![
            "--support",
            sup.to_str().unwrap(),
            "--max-print",
            "40x40x40",
        ];
        args.extend_from_slice(extra);
        let rep = run_report(
            &mesh,
            &dir.join("ico.kicad_pcb"),
            &args,
            "icosahedron 40 mm",
        );
        let s = &rep["support"];
        let parts = s["parts"].as_array().unwrap();
        assert!(parts.len() >= 8, "{}", parts.len());
        let sum = check_parts(parts, &dir, [40.0, 40.0, 40.0]);
        let whole = s["volume_mm3"].as_f64().unwrap();
        assert!((sum - whole).abs() <= 1e-3 * whole, "{sum} vs {whole}");
        let joints = s["joints"].as_array().unwrap();
        assert!(joints.len() >= parts.len() - 1);
        let pins: u64 = joints.iter().map(|j| j["pins"].as_u64().unwrap()).sum();
        if pinned {
            // the solid's joints take pins (not where the connector's channel crosses the
            // cut: the solid around it is too thin), and each part's holes are its joints'
            let pinned = (joints.iter())
                .filter(|j| j["pins"].as_u64() >= Some(1))
                .count();
            assert!(4 * pinned >= 3 * joints.len(), "{joints:?}");
            let holes: u64 = parts.iter().map(|p| p["pins"].as_u64().unwrap()).sum();
            assert_eq!(holes, 2 * pins);
            // a pin hole is as deep as the pins need and as wide: the removed volume
            for p in parts {
                let cut = p["solid_mm3"].as_f64().unwrap() - p["volume_mm3"].as_f64().unwrap();
                let one = std::f64::consts::PI * 1.0 * 1.0 * 5.0;
                assert!(cut >= p["pins"].as_f64().unwrap() * one * 0.99, "{p}");
            }
        }
    }
}

#[test]
fn a_face_larger_than_the_printer_exits_5_naming_it_and_writes_nothing() {
    let dir = scratch("print-too-big");
    let (board, sup) = (dir.join("ico.kicad_pcb"), dir.join("ico-support.stl"));
    let out = run(&as_strs(&example_cut_for(&dir, "25x25x25")));
    assert_eq!(out.status.code(), Some(5));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("face ") && err.contains("35.0 x") && err.contains("25x25x25"),
        "{err}"
    );
    assert!(!board.exists() && !sup.exists());
}

#[test]
fn diffuser_parts_are_checked_against_the_printer_and_written_each_in_its_own_file() {
    let mesh = root().join("examples/icosahedron-35mm.off");
    let dir = scratch("print-diffuser");
    let df = dir.join("ico-diffuser.stl");
    let board = dir.join("ico.kicad_pcb");
    let out = run(&[
        mesh.to_str().unwrap(),
        "-o",
        board.to_str().unwrap(),
        "--diffuser",
        df.to_str().unwrap(),
        "--max-print",
        "120x120x50",
    ]);
    assert_eq!(out.status.code(), Some(5));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("diffuser's part for patch 1") && err.contains("--max-board"),
        "{err}"
    );
    assert!(!df.exists() && !board.exists());
    let rep = run_report(
        &mesh,
        &board,
        &[
            "--diffuser",
            df.to_str().unwrap(),
            "--max-print",
            "250x210x210",
        ],
        "diffuser on a 250 mm bed",
    );
    let parts = rep["diffuser"]["part_files"].as_array().unwrap();
    assert_eq!(
        parts.len() as u64,
        rep["diffuser"]["parts"].as_u64().unwrap()
    );
    check_parts(parts, &dir, [250.0, 210.0, 210.0]);
    // the part is the diffuser turned on the bed: same volume as the whole file
    let whole = read_stl(&df).signed_volume();
    let sum: f64 = parts
        .iter()
        .map(|p| p["volume_mm3"].as_f64().unwrap())
        .sum();
    assert!((whole - sum).abs() < 1e-4 * whole);
}

#[test]
fn bad_print_volumes_are_usage_errors() {
    let mesh = root().join("examples/icosahedron-35mm.off");
    let dir = scratch("print-bad");
    let board = dir.join("b.kicad_pcb");
    let sup = dir.join("s.stl");
    let (m, b, s) = (
        mesh.to_str().unwrap(),
        board.to_str().unwrap(),
        sup.to_str().unwrap(),
    );
    for (args, want) in [
        (
            vec![m, "-o", b, "--support", s, "--max-print", "250x210"],
            "WxDxH",
        ),
        (
            vec![m, "-o", b, "--support", s, "--max-print", "250x0x210"],
            "between 0 and",
        ),
        // nothing to print
        (
            vec![m, "-o", b, "--max-print", "250x210x210"],
            "needs --support",
        ),
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!board.exists() && !sup.exists());
    }
}

#[test]
fn the_summary_says_how_many_parts_and_joints() {
    let dir = scratch("print-summary");
    let out = common::run_ok(&as_strs(&example_cut_for(&dir, "40x40x40")), "summary");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    let line = (text.lines())
        .find(|l| l.trim_start().starts_with("printed parts:"))
        .unwrap_or_else(|| panic!("no parts line in {text}"));
    assert!(
        line.contains(" for 40x40x40 mm (") && line.contains(" joints, "),
        "{line}"
    );
    for k in 1..=8 {
        assert!(
            dir.join(format!("ico-support-p{k}.stl")).is_file(),
            "part {k}"
        );
    }
}
