//! The diffuser on small designs: option checks, the solid of a 10-LED tetrahedron, housings
//! on their modules, clearances too large for a face, thin-wall counting.

use glam::{DVec2, DVec3};

use super::*;
use crate::circuit::module::builtin;
use crate::pipeline::{Config, build_diffuser, circuit, design};
use crate::testmesh;

fn small() -> Module {
    builtin("small").unwrap()
}

#[test]
fn defaults_fit_both_built_in_modules() {
    let o = DiffuserOptions::default();
    o.validate(&small()).unwrap();
    o.validate(&builtin("big").unwrap()).unwrap();
}

/// Too low a housing names the part that does not fit under the lid, with its source, and
/// the height that would; every other bad value names its option.
#[test]
fn bad_options_name_what_is_wrong() {
    let o = |f: &dyn Fn(&mut DiffuserOptions)| {
        let mut o = DiffuserOptions::default();
        f(&mut o);
        o
    };
    // 1.4 − 0.6 = 0.8 mm under the lid; the 0603 capacitor stands 0.9 mm
    let e = o(&|o| o.height = 1.4).validate(&small()).unwrap_err();
    assert!(e.contains("--diffuser-height 1.4"), "{e}");
    assert!(
        e.contains("C_0603_1608Metric") && e.contains("Yageo"),
        "{e}"
    );
    assert!(e.contains("--diffuser-height 1.50"), "{e}");
    o(&|o| o.height = 1.5).validate(&small()).unwrap();
    // the WS2812B (1.7 mm) needs 2.3 mm
    let e = o(&|o| o.height = 2.2)
        .validate(&builtin("big").unwrap())
        .unwrap_err();
    assert!(e.contains("WS2812B"), "{e}");
    for (f, name) in [
        (
            &(|o: &mut DiffuserOptions| o.strip = -0.4) as &dyn Fn(&mut DiffuserOptions),
            "--diffuser-strip",
        ),
        (&|o: &mut DiffuserOptions| o.strip = 0.0, "--diffuser-strip"),
        (
            &|o: &mut DiffuserOptions| o.height = f64::NAN,
            "--diffuser-height",
        ),
        (
            &|o: &mut DiffuserOptions| o.clearance = -0.1,
            "--diffuser-clearance",
        ),
        (
            &|o: &mut DiffuserOptions| o.clearance = f64::INFINITY,
            "--diffuser-clearance",
        ),
        // the plate's top would meet the lid's underside
        (&|o: &mut DiffuserOptions| o.plate = 2.4, "must stay above"),
    ] {
        let e = o(f).validate(&small()).unwrap_err();
        assert!(e.contains(name), "{name}: {e}");
    }
    let mut m = small();
    m.parts[0].height = None;
    let e = DiffuserOptions::default().validate(&m).unwrap_err();
    assert!(e.contains("gives no height"), "{e}");
}

/// A 40 mm tetrahedron with big modules: the design as the CLI computes it.
fn tetra(clearance: f64) -> (crate::pipeline::Design, Config) {
    let mut cfg = Config::new("tetra.off".into(), "tetra.kicad_pcb".into());
    cfg.module = "big".into();
    cfg.diffuser = Some("tetra-diffuser.stl".into());
    cfg.diffuser_options.clearance = clearance;
    let mut d = design(testmesh::regular_tetrahedron(40.0), "tetra", &cfg).unwrap();
    circuit(&mut d, &cfg).unwrap();
    (d, cfg)
}

/// Module centre and angle of every LED footprint on the board, and the cavity the module
/// data asks for: its courtyard box, from the footprints as placed.
fn board_cavities(d: &crate::pipeline::Design, m: &Module, c: f64) -> Vec<(DVec2, f64, DVec2)> {
    let led = m.led_part().unwrap();
    let (lo, hi) = housing::courtyard_box(m).unwrap();
    d.board
        .footprints
        .iter()
        .filter(|f| f.footprint == led.footprint)
        .map(|f| {
            let a = (f.angle - led.rotation).to_radians();
            // the LED sits at `led.at` of the module frame
            let origin = f.at - crate::geom::rotate(DVec2::new(led.at[0], led.at[1]), a);
            let centre = origin + crate::geom::rotate((lo + hi) / 2.0, a);
            (centre, a, (hi - lo) / 2.0 + DVec2::splat(c))
        })
        .collect()
}

#[test]
fn tetrahedron_diffuser_is_closed_and_houses_every_module() {
    let (d, cfg) = tetra(0.1);
    let df = build_diffuser(&d, &cfg).unwrap().unwrap();
    crate::support::welded_f32(&df.mesh)
        .check_closed_manifold()
        .unwrap();
    let m = builtin("big").unwrap();
    let want = board_cavities(&d, &m, 0.1);
    assert!(!want.is_empty());
    assert_eq!(df.housings.len(), want.len());
    for (c, a, half) in &want {
        let h = df
            .housings
            .iter()
            .find(|h| (h.centre - *c).length() < 1e-6)
            .unwrap_or_else(|| panic!("no housing centred on the module at {c}"));
        assert!((h.half - *half).length() < 1e-9);
        let turn = (h.angle - a).rem_euclid(std::f64::consts::TAU);
        assert!(turn.min(std::f64::consts::TAU - turn) < 1e-9);
    }
    assert_eq!(df.report.housings, want.len());
    assert_eq!(df.report.parts, d.sheet.patches.len());
    assert_eq!(df.report.triangles, df.mesh.triangles.len());
    // the part lies on the board (z from 0) and rises to the housings' tops
    let z: Vec<f64> = df.mesh.vertices.iter().map(|v| v.z).collect();
    assert_eq!(z.iter().copied().fold(f64::INFINITY, f64::min), 0.0);
    assert_eq!(
        z.iter().copied().fold(0.0, f64::max),
        cfg.diffuser_options.height
    );
    // volume: at least the plates (faces less cavities) and at most everything full height
    let faces: f64 = (0..4)
        .map(|f| crate::geom::signed_area(&d.sheet.face(f).trimmed))
        .sum();
    let v = df.report.volume_mm3;
    assert!(
        v > 0.5 * faces * 0.6 && v < faces * 3.0 * 1.1,
        "{v} vs faces {faces}"
    );
    let minutes = v / super::PRINT_RATE_MM3_S / 60.0;
    assert!((df.report.print_minutes - minutes).abs() < 1e-9);
}

/// The same design built twice, and on one thread: the same solid, vertex for vertex.
#[test]
fn the_solid_does_not_depend_on_threads() {
    let (d, cfg) = tetra(0.1);
    let a = build_diffuser(&d, &cfg).unwrap().unwrap().mesh;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| build_diffuser(&d, &cfg).unwrap().unwrap().mesh);
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.triangles, b.triangles);
}

/// A clearance that pushes a cavity past its face's trimmed edge is refused, naming the
/// module and the clearance that would fit.
#[test]
fn a_housing_past_its_face_is_refused() {
    let (d, mut cfg) = tetra(0.1);
    cfg.diffuser_options.clearance = 3.0;
    let e = build_diffuser(&d, &cfg).unwrap_err();
    assert!(matches!(e, Error::Options(_)), "{e}");
    let s = e.to_string();
    assert!(
        s.contains("past the face's trimmed edge") && s.contains("--diffuser-clearance below"),
        "{s}"
    );
}

/// One 60 mm triangle with two housings 0.3 mm apart (thin between them) and one alone in
/// the middle of nowhere: two thin walls; moved 1 mm apart: none.
#[test]
fn thin_walls_count_close_neighbours() {
    let a = 60.0;
    let v = vec![
        DVec3::ZERO,
        DVec3::new(a, 0.0, 0.0),
        DVec3::new(a / 2.0, a * 0.866, 0.0),
    ];
    let mesh = testmesh::mesh(v, &[[0, 1, 2]]);
    let (sheet, _) = crate::unfold::unfold(
        &mesh,
        &Default::default(),
        &crate::rules::DesignRules::default(),
    )
    .unwrap();
    let t = sheet.face(0).trimmed;
    let mid = (t[0] + t[1] + t[2]) / 3.0;
    let rect = |c: DVec2| {
        let h = housing::rect_corners(c, 0.0, DVec2::new(1.0, 1.0));
        (
            h,
            housing::rect_corners(c, 0.0, DVec2::new(1.8, 1.8)).to_vec(),
            0,
        )
    };
    let shapes = |gap: f64| {
        vec![FaceShapes {
            housings: vec![
                rect(mid),
                rect(mid + DVec2::new(2.0 + gap, 0.0)),
                rect(mid + DVec2::new(-8.0, -4.0)),
            ],
            holes: vec![],
        }]
    };
    let far = vec![vec![f64::INFINITY; 3]];
    assert_eq!(thin_walls(&sheet, &shapes(0.3), &far, 0.4), 2);
    assert_eq!(thin_walls(&sheet, &shapes(1.0), &far, 0.4), 0);
    // the lone one clipped 0.3 mm from its cavity by a concave fold's line
    let clipped = vec![vec![f64::INFINITY, f64::INFINITY, 0.3]];
    assert_eq!(thin_walls(&sheet, &shapes(1.0), &clipped, 0.4), 1);
}
