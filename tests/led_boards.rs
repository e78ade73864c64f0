//! Full LED boards: read the written `.kicad_pcb` back and follow the nets (connector DIN →
//! every LED exactly once → connector DOUT; every LED and capacitor on VCC and GND), check
//! the LED map, and run KiCad's DRC on the board as written (zones filled by pcbend) expecting 0 / 0.

mod common;

use std::collections::BTreeSet;

use common::board::{data_nets_are_point_to_point, follow_chain, read_board};

fn build(
    mesh: &std::path::Path,
    module: &str,
    heuristic: &str,
    name: &str,
    drc: bool,
) -> (std::path::PathBuf, serde_json::Value) {
    let dir = common::scratch(name);
    let board = dir.join(format!("{name}.kicad_pcb"));
    let mut args = vec!["--module", module, "--heuristic", heuristic];
    if drc {
        args.push("--drc");
    }
    let r = common::run_report(mesh, &board, &args, name);
    (board, r)
}

fn check(mesh: &std::path::Path, module: &str, heuristic: &str, name: &str) {
    let kicad = common::kicad_available(name);
    let (board, r) = build(mesh, module, heuristic, name, kicad);
    assert_eq!(r["heuristic"], heuristic, "{name}");
    let parsed = read_board(&board);
    data_nets_are_point_to_point(&parsed);
    let n = follow_chain(&parsed);
    assert_eq!(n as u64, r["leds"]["final"].as_u64().unwrap());
    assert!(parsed.nets.contains("VCC") && parsed.nets.contains("GND"));
    // the LED map lists the same LEDs in chain order, on the mesh
    let map: serde_json::Value =
        serde_json::from_slice(&common::read(&board.with_extension("leds.json"))).unwrap();
    let leds = map["leds"].as_array().unwrap();
    assert_eq!(leds.len(), n);
    for (i, l) in leds.iter().enumerate() {
        assert_eq!(l["index"].as_u64().unwrap() as usize, i);
        let nrm: Vec<f64> = l["normal"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(((nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]).sqrt() - 1.0).abs() < 1e-5);
    }
    // the map's board positions are the LEDs' own centres: the page is the sheet moved and
    // mirrored in y, so distances between map positions equal those between the LED
    // footprints' origins in the written board
    let xy = |l: &serde_json::Value, k: &str| -> [f64; 2] {
        [l[k][0].as_f64().unwrap(), l[k][1].as_f64().unwrap()]
    };
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    for w in leds.windows(2) {
        let (r0, r1) = (
            w[0]["reference"].as_str().unwrap(),
            w[1]["reference"].as_str().unwrap(),
        );
        let on_board = dist(parsed.at[r0], parsed.at[r1]);
        let in_map = dist(xy(&w[0], "board"), xy(&w[1], "board"));
        assert!(
            (on_board - in_map).abs() < 1e-4,
            "{r0}-{r1}: board {on_board} map {in_map}"
        );
    }
    // power budget: full white is every LED's channel currents, the limit never above it nor
    // above what one connector pin carries per patch; the map carries the limit
    let p = &r["power"];
    let f = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("power.{k}: {p}"));
    let ma: f64 = leds
        .iter()
        .map(|l| {
            (0..3)
                .map(|k| l["channel_ma"][k].as_f64().unwrap())
                .sum::<f64>()
        })
        .sum();
    assert!((f("full_white_a") - ma / 1000.0).abs() < 1e-3, "{p}");
    let patches = r["patches"].as_f64().unwrap();
    assert!(f("limit_a") <= f("full_white_a") + 1e-9, "{p}");
    assert!(f("limit_a") <= f("pin_rating_a") * patches + 1e-9, "{p}");
    assert!(f("worst_drop_v") > 0.0 && f("fps_max") > 0.0, "{p}");
    assert_eq!(map["limit_a"].as_f64(), Some(f("limit_a")));
    if kicad {
        assert_eq!(r["drc"]["violations"], 0, "{name}: {}", r["drc"]);
        assert_eq!(r["drc"]["unconnected"], 0, "{name}: {}", r["drc"]);
    }
    eprintln!("{name}: {n} LEDs, chain followed, DRC {}", r["drc"]);
}

#[test]
fn example_small_board_is_one_chain_and_drc_clean() {
    check(
        &common::root().join("examples/icosahedron-35mm.off"),
        "small",
        "dihedral",
        "example-small",
    );
}

#[test]
fn icosa_small_and_big_and_star_big() {
    for (m, module, heur) in [
        ("icosa-020", "small", "dihedral"),
        ("icosa-020", "big", "dihedral"),
        ("star-024", "big", "perimeter"),
    ] {
        let Some(p) = common::paper_mesh(m) else {
            common::skip_no_mesh("icosa_small_and_big_and_star_big", m);
            continue;
        };
        check(&p, module, heur, &format!("{m}-{module}-{heur}"));
    }
}

#[test]
fn fab_package_matches_the_board() {
    if !common::kicad_available("fab_package_matches_the_board") {
        return;
    }
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let dir = common::scratch("fab");
    let board = dir.join("ico.kicad_pcb");
    let fab = dir.join("fab");
    common::run_ok(
        &[
            ex.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--fab",
            fab.to_str().unwrap(),
            "-q",
        ],
        "fab",
    );
    let parsed = read_board(&board);
    let smd: BTreeSet<String> = parsed
        .parts
        .keys()
        .filter(|r| !r.starts_with('J'))
        .cloned()
        .collect();
    let text = |n: &str| String::from_utf8(common::read(&fab.join(n))).unwrap();
    // CPL: one row per assembled part
    let cpl: Vec<String> = text("ico-cpl-jlcpcb.csv")
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(cpl.len(), smd.len());
    assert_eq!(cpl.iter().cloned().collect::<BTreeSet<_>>(), smd);
    // rotations in [0, 360), both placement files list the same parts
    for name in ["ico-cpl-jlcpcb.csv", "ico-cpl-pcbway.csv"] {
        let t = text(name);
        let mut refs = BTreeSet::new();
        for l in t.lines().skip(1) {
            let f: Vec<&str> = l.split(',').collect();
            let rot: f64 = f[4].parse().unwrap();
            assert!((0.0..360.0).contains(&rot), "{name}: {l}");
            assert_eq!(f[3], "Top");
            refs.insert(f[0].to_string());
        }
        assert_eq!(refs, smd, "{name}");
    }
    // the order notes carry what the order form asks for
    let notes = text("ico-order.txt");
    for want in [
        "Layers:                 2",
        "Board thickness:        0.6 mm",
        "Copper weight:          1 oz",
        "Min. slot / mill:       1 mm",
        "hand-soldered",
    ] {
        assert!(notes.contains(want), "order notes lack {want:?}:\n{notes}");
    }
    // the folding hint: glue the connector face first, then every hinge once (20 faces, one
    // patch: 19 hinges), each folding onto a face already glued
    assert!(notes.contains("Assembly (a hint)"), "{notes}");
    let folds: Vec<&str> = notes.lines().filter(|l| l.contains(" -> face ")).collect();
    assert_eq!(folds.len(), 19, "{notes}");
    // PCBWay buys by manufacturer part number: every assembled row has one
    for l in text("ico-bom-pcbway.csv").lines().skip(1) {
        if l.contains(",SMD,") {
            assert!(
                l.contains("SK6805-EC15") || l.contains("CC0603KRX7R9BB104"),
                "no MPN: {l}"
            );
        }
    }
    // BOM: the designators of all rows together, each once
    let mut bom = Vec::new();
    for l in text("ico-bom-jlcpcb.csv").lines().skip(1) {
        let f: Vec<&str> = l.split("\",\"").collect();
        bom.extend(f[1].split(',').map(|s| s.to_string()));
        assert!(
            !f[3].trim_matches('"').is_empty(),
            "LCSC number missing: {l}"
        );
    }
    assert_eq!(bom.len(), smd.len());
    assert_eq!(bom.into_iter().collect::<BTreeSet<_>>(), smd);
    // Gerbers are complete files and the copper layers carry the pours
    for g in ["ico-F_Cu.gtl", "ico-B_Cu.gbl", "ico-Edge_Cuts.gm1"] {
        let t = text(&format!("gerbers/{g}"));
        assert!(t.trim_end().ends_with("M02*"), "{g} truncated");
    }
    assert!(
        text("gerbers/ico-F_Cu.gtl").contains("G36"),
        "no copper pour plotted"
    );
    assert!(text("gerbers/ico-PTH.drl").contains("M30"));
    let zip = common::read(&fab.join("ico-gerbers.zip"));
    assert_eq!(&zip[0..4], b"PK\x03\x04");
}
