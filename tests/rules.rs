//! `--rules`: one rule set reaches every stage. Runs with sets that differ from the default
//! (big modules: 0.25 mm clearance; small modules, whose own layout keeps 0.225 mm: 0.22 mm;
//! both 0.35 mm copper to edge) are read back — every gap between tracks of different nets,
//! every zone's clearance and fill, every distance from copper to the outline follows the
//! set, the `.kicad_pro` carries it — and KiCad's DRC of the file as written is 0 / 0. The
//! default run, read the same way, has gaps the stricter sets forbid, so the check can fail.

mod common;

use common::copper::{self, Copper};

const EDGE: f64 = 0.35;
/// Written coordinates are rounded to 1 nm and arcs flattened to 1 µm.
const TOL: f64 = 2e-3;

fn custom_rules(dir: &std::path::Path, clearance: f64) -> std::path::PathBuf {
    let mut r = serde_json::to_value(pcbend::DesignRules::jlcpcb()).unwrap();
    r["clearance"] = clearance.into();
    r["edge_clearance"] = EDGE.into();
    let p = dir.join("strict.json");
    std::fs::write(&p, r.to_string()).unwrap();
    p
}

fn run(dir: &std::path::Path, module: &str, rules: &str, drc: bool) -> (Copper, serde_json::Value) {
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let board = dir.join("ico.kicad_pcb");
    let mut args = vec!["--rules", rules, "--module", module];
    if drc {
        args.push("--drc");
    }
    let r = common::run_report(&ex, &board, &args, rules);
    (copper::read(&board), r)
}

#[test]
fn a_stricter_rule_set_reaches_every_track_zone_and_edge() {
    let kicad = common::kicad_available("a_stricter_rule_set_reaches_every_track_zone_and_edge");
    for (module, clearance) in [("small", 0.22), ("big", 0.25)] {
        strict_board(module, clearance, kicad);
    }
}

fn strict_board(module: &str, clearance: f64, kicad: bool) {
    let base_dir = common::scratch(&format!("rules-default-{module}"));
    let (base, _) = run(&base_dir, module, "jlcpcb", false);
    let dir = common::scratch(&format!("rules-strict-{module}"));
    let file = custom_rules(&dir, clearance);
    let (c, rep) = run(&dir, module, file.to_str().unwrap(), kicad);

    // the default board has gaps the stricter set forbids: the check below can fail
    let base_gap = copper::min_track_gap(&base);
    assert!(
        base_gap < clearance - TOL,
        "the default board's narrowest gap {base_gap} already meets {clearance}"
    );
    assert!(copper::min_track_to_edge(&base) < EDGE - TOL);

    let gap = copper::min_track_gap(&c);
    assert!(gap >= clearance - TOL, "track gap {gap} < {clearance}");
    let edge = copper::min_track_to_edge(&c);
    assert!(edge >= EDGE - TOL, "track to edge {edge} < {EDGE}");
    assert!(!c.zones.is_empty());
    for z in &c.zones {
        assert_eq!(z.clearance, clearance, "zone clearance as written");
        assert!(!z.edges.is_empty(), "zone filled");
    }
    let (fill_gap, fill_edge) = copper::min_fill_gaps(&c);
    assert!(
        fill_gap >= clearance - TOL,
        "fill to other copper {fill_gap}"
    );
    assert!(fill_edge >= EDGE - TOL, "fill to edge {fill_edge}");
    assert_eq!(c.thickness, 0.6);

    let pro: serde_json::Value =
        serde_json::from_slice(&common::read(&dir.join("ico.kicad_pro"))).unwrap();
    let rules = &pro["board"]["design_settings"]["rules"];
    assert_eq!(rules["min_clearance"], clearance);
    assert_eq!(rules["min_copper_edge_clearance"], EDGE);
    assert_eq!(pro["net_settings"]["classes"][0]["clearance"], clearance);
    // the report says which rules were used
    assert_eq!(rep["rules"]["clearance"], clearance);
    assert_eq!(rep["rules"]["edge_clearance"], EDGE);
    let min_leds = if module == "small" { 200 } else { 50 };
    assert!(
        rep["leds"]["final"].as_u64().unwrap() >= min_leds,
        "{}",
        rep["leds"]
    );
    if kicad {
        assert_eq!(rep["drc"]["violations"], 0, "{}", rep["drc"]);
        assert_eq!(rep["drc"]["unconnected"], 0, "{}", rep["drc"]);
    }
    eprintln!(
        "{module}: default: gap {base_gap:.4}, edge {:.4}; strict ({clearance} / {EDGE}): gap {gap:.4}, edge {edge:.4}, fill {fill_gap:.4} / {fill_edge:.4}, LEDs {}",
        copper::min_track_to_edge(&base),
        rep["leds"]["final"]
    );
}

/// A bad `--rules` value, or one the module's own layout cannot meet, exits with the
/// documented code and writes nothing.
#[test]
fn bad_rules_are_refused_before_anything_is_written() {
    let dir = common::scratch("rules-bad");
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let board = dir.join("b.kicad_pcb");
    let thin = dir.join("thin.json");
    let mut r = serde_json::to_value(pcbend::DesignRules::jlcpcb()).unwrap();
    r["edge_clearance"] = 0.1.into();
    std::fs::write(&thin, r.to_string()).unwrap();
    let small_too_tight = custom_rules(&dir, 0.25);
    for (arg, code, says) in [
        ("oshpark", 2, "not a built-in set"),
        (thin.to_str().unwrap(), 2, "edge_clearance"),
        ("/nonexistent/rules.json", 3, "cannot read"),
        (
            small_too_tight.to_str().unwrap(),
            2,
            "module small keeps only 0.225 mm",
        ),
    ] {
        let out = common::run(&[
            ex.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--rules",
            arg,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{arg}: {err}");
        assert!(err.contains(says), "{arg}: {err}");
        assert!(!board.exists());
    }
}

/// The PCBWay set (the paper's rules: copper 0.25 mm from the edge) gives a clean board
/// with the paper's 1.2 mm vcc and 0.8 mm gnd hinge tracks.
#[test]
fn the_pcbway_set_gives_a_clean_board_with_the_papers_hinge_tracks() {
    let kicad =
        common::kicad_available("the_pcbway_set_gives_a_clean_board_with_the_papers_hinge_tracks");
    let dir = common::scratch("rules-pcbway");
    let (c, rep) = run(&dir, "small", "pcbway", kicad);
    let widths: std::collections::BTreeSet<String> = c
        .strokes
        .iter()
        .map(|s| format!("{:.3}", s.width))
        .collect();
    assert!(
        widths.contains("1.200") && widths.contains("0.800"),
        "{widths:?}"
    );
    let edge = copper::min_track_to_edge(&c);
    assert!(edge >= 0.25 - TOL, "track to edge {edge}");
    assert_eq!(rep["rules"]["edge_clearance"], 0.25);
    if kicad {
        assert_eq!(rep["drc"]["violations"], 0, "{}", rep["drc"]);
        assert_eq!(rep["drc"]["unconnected"], 0, "{}", rep["drc"]);
    }
}
