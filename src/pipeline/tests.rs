//! Unit tests of the run: option checks, the compute stages on a small mesh, the files and
//! the report of a whole run.

use super::*;
use crate::rules::DesignRules;
use crate::testmesh;

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pcbend-pipeline-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn options_are_checked_before_any_geometry() {
    let ok = Config::new("m.off".into(), "b.kicad_pcb".into());
    check_options(&ok).unwrap();
    let refuse = |cfg: Config, says: &str| {
        let e = check_options(&cfg).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    };
    let mut c = ok.clone();
    c.support_shell = Some(2.0);
    refuse(c, "needs --support");
    let mut c = ok.clone();
    c.output = "b.pcb".into();
    refuse(c, "kicad_pcb");
    let mut c = ok.clone();
    c.rules.clearance = 0.25;
    refuse(c, "module small keeps only 0.225 mm");
    let mut c = ok.clone();
    c.rules.mill = 0.5;
    refuse(c, "mill");
    let mut c = ok.clone();
    c.outline_only = true;
    c.diffuser = Some("d.stl".into());
    refuse(c, "--outline-only");
}

/// An outline-only design: proofs run, no circuit, every face numbered on the bottom silk,
/// no zones to fill; one patch, so no patch boards.
#[test]
fn an_outline_only_design_has_proofs_and_face_numbers() {
    let mut cfg = Config::new("t.off".into(), "t.kicad_pcb".into());
    cfg.outline_only = true;
    let mut warnings = Vec::new();
    let (d, support, _) = compute(
        testmesh::regular_tetrahedron(40.0),
        "t",
        &cfg,
        &mut warnings,
    )
    .unwrap();
    assert!(d.circuit.is_none() && support.is_none());
    assert_eq!(d.fold.faces, 4);
    assert_eq!(d.board.silk_bottom.len(), 4);
    assert!(d.board.zones.is_empty() && d.board.zone_fills.is_empty());
    assert!(d.patch_boards.is_empty() && d.panel.is_none());
    assert!(!d.board.edge_cuts.is_empty());
}

/// A whole run writes exactly the files its report lists (board, project, library, map,
/// support, report), with the rules it was given in the report.
#[test]
fn a_run_writes_what_its_report_lists() {
    let dir = scratch("run");
    let mesh = dir.join("t.off");
    let (v, f) = testmesh::regular_tetrahedron_table(40.0);
    let mut off = format!("OFF\n{} {} 0\n", v.len(), f.len());
    for p in &v {
        off += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for t in &f {
        off += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(&mesh, off).unwrap();
    let mut cfg = Config::new(mesh.clone(), dir.join("t.kicad_pcb"));
    cfg.support = Some(dir.join("t-support.stl"));
    cfg.report = Some(dir.join("t.json"));
    cfg.rules = DesignRules::pcbway();
    let rep = run(&cfg).unwrap();
    assert_eq!((rep.faces, rep.patches), (4, 1));
    assert_eq!(rep.rules, DesignRules::pcbway());
    assert!(rep.leds.as_ref().unwrap().r#final > 0);
    for o in &rep.files {
        assert!(std::path::Path::new(o).is_file(), "{o} listed, not written");
    }
    let names: std::collections::BTreeSet<String> = (std::fs::read_dir(&dir).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for want in [
        "t.kicad_pcb",
        "t.kicad_pro",
        "fp-lib-table",
        "footprints",
        "t.leds.json",
        "t.leds.csv",
        "t-support.stl",
        "t.json",
        "t.off",
    ] {
        assert!(names.contains(want), "{want} missing: {names:?}");
    }
    assert_eq!(names.len(), 9, "{names:?}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("t.json")).unwrap()).unwrap();
    assert_eq!(json["rules"]["edge_clearance"], 0.25);
    std::fs::remove_dir_all(&dir).ok();
}

/// Every board built is checked for nets in one piece of copper; the same board with one
/// data track taken out fails the check, naming the net.
#[test]
fn every_board_is_checked_for_nets_in_one_piece() {
    let cfg = Config::new("t.off".into(), "t.kicad_pcb".into());
    let (mut d, _, _) = compute(
        testmesh::regular_tetrahedron(40.0),
        "t",
        &cfg,
        &mut Vec::new(),
    )
    .unwrap();
    let c = d.connectivity.clone().expect("checked");
    assert_eq!(c.boards, 1);
    assert!(c.nets > 10, "{c:?}");
    let k = (d.board.tracks.iter())
        .position(|t| t.net != "GND" && t.net != "VCC")
        .expect("a data track");
    let net = d.board.tracks.remove(k).net;
    let e = compute::connected(&d, &cfg).unwrap_err();
    assert_eq!(e.exit_code(), crate::error::exit::INTERNAL);
    assert!(e.to_string().contains(&format!("net {net} is in ")), "{e}");
}
