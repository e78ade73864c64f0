//! Property tests on generated meshes: whatever the shape, the sheet folds back exactly onto
//! the mesh, no two pieces touch, every outline is closed, and the support is a closed solid.

mod common;

use common::meshgen as gen_;
use pcbend::Heuristic;
use pcbend::{Config, design};

fn check(mesh: pcbend::Mesh, label: &str, h: Heuristic) {
    let mut cfg = Config::new("gen.off".into(), "gen.kicad_pcb".into());
    cfg.unfold.heuristic = h;
    cfg.auto_scale = true;
    let d = design(mesh, label, &cfg).unwrap_or_else(|e| panic!("{label}: {e}"));
    let f = pcbend::testing::foldback::check(
        &d.mesh,
        &d.sheet,
        &cfg.unfold.hinge,
        pcbend::testing::foldback::tolerance(&d.mesh),
    )
    .unwrap_or_else(|e| panic!("{label} {h:?}: {e}"));
    assert!(f.min_gap >= cfg.rules.mill - 1e-9, "{label}: {f:?}");
    let u = &cfg.unfold;
    let slabs = pcbend::testing::slabs::check(
        &d.mesh,
        &d.sheet,
        cfg.rules.board_thickness,
        u.fab_margin,
        cfg.rules.outline_tolerance,
        pcbend::testing::foldback::tolerance(&d.mesh),
    )
    .unwrap_or_else(|e| panic!("{label} {h:?}: {e}"));
    assert!(slabs.min_separation >= 0.0, "{label}: {slabs:?}");
    for p in &d.board.edge_cuts {
        assert_eq!(p.last(), p.start, "{label}: open contour");
    }
    let hinges: Vec<_> = d
        .sheet
        .patches
        .iter()
        .flat_map(|p| &p.hinges)
        .map(|hg| pcbend::testing::support::SupportHinge {
            edge: hg.edge,
            rigid_width: cfg.unfold.hinge.rigid_width(hg.kind),
        })
        .collect();
    let (s, _) = pcbend::testing::support::build_support(
        &d.mesh,
        &hinges,
        &pcbend::SupportOptions {
            thickness: 2.0,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{label}: support: {e}"));
    s.check_closed_manifold()
        .unwrap_or_else(|e| panic!("{label}: support: {e}"));
    eprintln!(
        "{label} {h:?}: {} faces, {} patches, {} full / {} half, slabs {slabs:?}",
        d.mesh.faces.len(),
        d.sheet.patches.len(),
        d.sheet.hinge_count(pcbend::testing::hinge::HingeKind::Full),
        d.sheet.hinge_count(pcbend::testing::hinge::HingeKind::Half)
    );
}

#[test]
fn noisy_icospheres() {
    for seed in 0..6 {
        let m = gen_::icosphere(60.0, 1, 0.08, seed);
        check(m, &format!("icosphere80 seed {seed}"), Heuristic::Dihedral);
    }
    check(
        gen_::icosphere(110.0, 2, 0.05, 7),
        "icosphere320",
        Heuristic::Dihedral,
    );
}

#[test]
fn torus_and_tube() {
    for h in [Heuristic::Dihedral, Heuristic::Perimeter] {
        check(gen_::torus(90.0, 35.0, 12, 6), "torus", h);
        check(gen_::tube(50.0, 80.0, 10, 3), "tube", h);
    }
}

/// A star with tall spikes has concave valleys of 86° bend (94° of free angle), several of
/// them cut: a 0.6 mm board needs 0.56 mm of pull-back there (plus the outline tolerance),
/// more than the 0.5 mm fab margin. Unfolded as if the board had no thickness, the folded
/// slabs collide; with the thickness-aware pull-back they do not.
#[test]
fn concave_cut_edges_are_pulled_back_for_the_board_thickness() {
    let mesh = || gen_::star(40.0, 80.0);
    let mut cfg = Config::new("gen.off".into(), "gen.kicad_pcb".into());
    cfg.auto_scale = true;
    cfg.unfold.heuristic = Heuristic::Perimeter;
    let t = cfg.rules.board_thickness;
    let d = design(mesh(), "star", &cfg).unwrap();
    let ok = pcbend::testing::slabs::check(
        &d.mesh,
        &d.sheet,
        t,
        0.5,
        0.2,
        pcbend::testing::foldback::tolerance(&d.mesh),
    )
    .unwrap();
    assert!(ok.max_extra_pullback > 0.05, "{ok:?}");
    // as the paper's sheet model would cut it: zero thickness, no tolerance
    cfg.rules.board_thickness = 0.0;
    cfg.rules.outline_tolerance = 0.0;
    // (and no shrink fix, which would otherwise trim this edge for a flat clearance)
    cfg.unfold.max_shrink = 0.0;
    let thin = design(mesh(), "star", &cfg).unwrap();
    let err = pcbend::testing::slabs::check(
        &thin.mesh,
        &thin.sheet,
        t,
        0.5,
        0.0,
        pcbend::testing::foldback::tolerance(&thin.mesh),
    )
    .unwrap_err();
    assert!(err.contains("overlap"), "{err}");
    eprintln!("star: {ok:?}; zero-thickness cut: {err}");
}
