//! The paper's test meshes: patch counts, hinge types, fold-back proof, support solid and
//! DRC of the outline board, through the library and the CLI.

mod common;

use pcbend::Heuristic;
use pcbend::testing::hinge::HingeKind;
use pcbend::{Config, design};

struct Case {
    name: &'static str,
    heuristic: Heuristic,
    patches: usize,
    full: usize,
    half: usize,
}

// Table 2 of the paper: icosa 0F/19H, star 18F/5H (minimum-perimeter heuristic, as the
// authors ran it), sqtorus 0F/47H, dome 0F/80H — all one patch.
const CASES: &[Case] = &[
    Case {
        name: "icosa-020",
        heuristic: Heuristic::Dihedral,
        patches: 1,
        full: 0,
        half: 19,
    },
    Case {
        name: "star-024",
        heuristic: Heuristic::Perimeter,
        patches: 1,
        full: 18,
        half: 5,
    },
    Case {
        name: "sqtorus-048",
        heuristic: Heuristic::Perimeter,
        patches: 1,
        full: 0,
        half: 47,
    },
    Case {
        name: "dome-081",
        heuristic: Heuristic::Dihedral,
        patches: 1,
        full: 0,
        half: 80,
    },
];

#[test]
fn unfolds_like_the_paper_and_folds_back() {
    for c in CASES {
        let Some(path) = common::paper_mesh(c.name) else {
            common::skip_no_mesh("unfolds_like_the_paper_and_folds_back", c.name);
            continue;
        };
        let mesh = pcbend::load_mesh(&path, 1.0).unwrap().mesh;
        let mut cfg = Config::new(path.clone(), "x.kicad_pcb".into());
        cfg.unfold.heuristic = c.heuristic;
        let d = design(mesh, c.name, &cfg).unwrap();
        assert_eq!(d.sheet.patches.len(), c.patches, "{}", c.name);
        assert_eq!(d.sheet.hinge_count(HingeKind::Full), c.full, "{}", c.name);
        assert_eq!(d.sheet.hinge_count(HingeKind::Half), c.half, "{}", c.name);
        let f = pcbend::testing::foldback::check(
            &d.mesh,
            &d.sheet,
            &cfg.unfold.hinge,
            pcbend::testing::foldback::tolerance(&d.mesh),
        )
        .unwrap();
        assert!(
            f.max_vertex_error < 1e-6 && f.max_length_error < 1e-6,
            "{}: {f:?}",
            c.name
        );
        assert!(f.min_gap >= cfg.rules.mill - 1e-9, "{}: {f:?}", c.name);
    }
}

#[test]
fn both_heuristics_fold_back_on_every_mesh() {
    for c in CASES {
        let Some(path) = common::paper_mesh(c.name) else {
            common::skip_no_mesh("both_heuristics_fold_back_on_every_mesh", c.name);
            continue;
        };
        for h in [Heuristic::Dihedral, Heuristic::Perimeter] {
            let mesh = pcbend::load_mesh(&path, 1.0).unwrap().mesh;
            let mut cfg = Config::new(path.clone(), "x.kicad_pcb".into());
            cfg.unfold.heuristic = h;
            let d = design(mesh, c.name, &cfg).unwrap();
            pcbend::testing::foldback::check(
                &d.mesh,
                &d.sheet,
                &cfg.unfold.hinge,
                pcbend::testing::foldback::tolerance(&d.mesh),
            )
            .unwrap_or_else(|e| panic!("{} {h:?}: {e}", c.name));
            // every outline contour is closed
            for p in &d.board.edge_cuts {
                assert_eq!(p.last(), p.start, "{} {h:?}", c.name);
            }
        }
    }
}

#[test]
fn cli_writes_board_report_and_closed_support_and_drc_is_clean() {
    let kicad =
        common::kicad_available("cli_writes_board_report_and_closed_support_and_drc_is_clean");
    for c in CASES {
        let Some(path) = common::paper_mesh(c.name) else {
            common::skip_no_mesh("cli_writes_board_report_and_closed_support", c.name);
            continue;
        };
        let dir = common::scratch(c.name);
        let board = dir.join(format!("{}.kicad_pcb", c.name));
        let stl = dir.join("support.stl");
        let rep = dir.join("report.json");
        let h = format!("{:?}", c.heuristic).to_lowercase();
        let mut args = vec![
            path.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--heuristic",
            &h,
            "--support",
            stl.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
            "--outline-only",
            "-q",
        ];
        if kicad {
            args.push("--drc");
        }
        common::run_ok(&args, c.name);
        let r: serde_json::Value = serde_json::from_slice(&common::read(&rep)).unwrap();
        assert_eq!(r["patches"], c.patches as u64);
        assert_eq!(r["hinges"]["full"], c.full as u64);
        assert_eq!(r["hinges"]["half"], c.half as u64);
        assert_eq!(
            r["faces"].as_u64().unwrap() as usize,
            c.name[c.name.len() - 3..].parse::<usize>().unwrap()
        );
        assert!(r["seconds"]["total"].as_f64().unwrap() >= 0.0);
        if kicad {
            assert_eq!(r["drc"]["violations"], 0, "{}: {}", c.name, r["drc"]);
            assert_eq!(r["drc"]["unconnected"], 0, "{}", c.name);
        }
        let stl_mesh = common::read_stl(&stl);
        stl_mesh
            .check_closed_manifold()
            .unwrap_or_else(|e| panic!("{}: {e}", c.name));
        assert!(stl_mesh.signed_volume() > 0.0);
        assert!(dir.join(format!("{}.kicad_pro", c.name)).is_file());
    }
}
