//! `--max-board WxH`: every patch fits the size in the board as written, each patch is its
//! own board (`NAME-pK.kicad_pcb`), KiCad's DRC passes on each as written, and the patches'
//! chains are one chain: the LED map numbers the LEDs patch after patch, each patch board's
//! connector DIN → its LEDs → DOUT, and the wiring (report, fab notes, silkscreen) cables
//! `Jk DOUT` to `Jk+1 DIN`.

mod common;

use std::path::Path;

use common::board::{data_nets_are_point_to_point, drc, follow_chain, read_board};
use common::sx::parse;

/// Bounding box (w, h) of the Edge.Cuts graphics of a written board, mm.
fn edge_size(board: &Path) -> (f64, f64) {
    let root = parse(&String::from_utf8(common::read(board)).unwrap());
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for it in root.items() {
        let on_edge = it.child("layer").is_some_and(|l| l.atom(1) == "Edge.Cuts");
        if !on_edge {
            continue;
        }
        let mut pts = Vec::new();
        for key in ["start", "mid", "end"] {
            if let Some(p) = it.child(key) {
                pts.push([p.atom(1), p.atom(2)]);
            }
        }
        if let Some(ps) = it.child("pts") {
            for xy in ps.items().iter().filter(|c| c.head() == Some("xy")) {
                pts.push([xy.atom(1), xy.atom(2)]);
            }
        }
        for [x, y] in pts {
            let v = [x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap()];
            for k in 0..2 {
                lo[k] = lo[k].min(v[k]);
                hi[k] = hi[k].max(v[k]);
            }
        }
    }
    (hi[0] - lo[0], hi[1] - lo[1])
}

fn drc_clean(board: &Path) {
    let d = drc(board);
    assert_eq!(
        (d.violations, d.unconnected),
        (0, 0),
        "{}: {:?}",
        board.display(),
        d.by_type
    );
}

fn check(mesh: &str, max: (f64, f64), test: &str) {
    let Some(p) = common::paper_mesh(mesh) else {
        common::skip_no_mesh(test, mesh);
        return;
    };
    check_mesh(&p, mesh, max, &[], None, test);
}

/// [`check`] on any mesh file, with more flags (`--heuristic`, …). Every board is also
/// checked by pcbend's own connectivity check (the report's `connectivity`, one entry per
/// board: the combined board and each patch board). KiCad's DRC runs on every patch board,
/// or on the patches (1-based) `drc_only` names.
fn check_mesh(
    p: &Path,
    mesh: &str,
    max: (f64, f64),
    extra: &[&str],
    drc_only: Option<&[usize]>,
    test: &str,
) {
    let kicad = common::kicad_available(test);
    let dir = common::scratch(test);
    let board = dir.join(format!("{mesh}.kicad_pcb"));
    let rep = dir.join("r.json");
    let size = format!("{}x{}", max.0, max.1);
    common::run_ok(
        &[
            p.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--max-board",
            &size,
            "--report",
            rep.to_str().unwrap(),
            "-q",
        ]
        .iter()
        .chain(extra)
        .copied()
        .collect::<Vec<_>>(),
        test,
    );
    let r: serde_json::Value = serde_json::from_slice(&common::read(&rep)).unwrap();
    let n = r["patches"].as_u64().unwrap() as usize;
    assert_eq!(
        r["connectivity"]["boards"].as_u64(),
        Some(n as u64 + 1),
        "{test}"
    );
    let pbs = r["patch_boards"].as_array().unwrap();
    assert!(
        n >= 2,
        "{test}: {n} patches (the mesh is larger than {size})"
    );
    assert_eq!(pbs.len(), n);
    let mut next_led = 0usize;
    let mut total = 0;
    for (k, pb) in pbs.iter().enumerate() {
        let file = dir.join(format!("{mesh}-p{}.kicad_pcb", k + 1));
        assert_eq!(pb["file"].as_str().unwrap(), file.to_str().unwrap());
        // fits in some rotation: the board as written is turned to fit axis-aligned
        let (w, h) = edge_size(&file);
        assert!(
            w <= max.0 + 1e-6 && h <= max.1 + 1e-6,
            "{test}: patch {} is {w:.2} x {h:.2} mm, more than {size}",
            k + 1
        );
        assert!((w - pb["width_mm"].as_f64().unwrap()).abs() < 0.01);
        // its own chain: connector DIN → every LED of the board once → DOUT
        let parsed = read_board(&file);
        data_nets_are_point_to_point(&parsed);
        let leds = follow_chain(&parsed);
        assert_eq!(leds as u64, pb["leds"].as_u64().unwrap());
        let conn = format!("J{}", k + 1);
        assert_eq!(pb["connector"], conn.as_str());
        assert!(parsed.parts.contains_key(&conn));
        // the LED map numbers the patches' LEDs one after the other
        if leds > 0 {
            assert_eq!(pb["first_led"].as_u64().unwrap() as usize, next_led);
            next_led = pb["last_led"].as_u64().unwrap() as usize + 1;
            assert_eq!(next_led - pb["first_led"].as_u64().unwrap() as usize, leds);
        }
        total += leds;
        if kicad && drc_only.is_none_or(|only| only.contains(&(k + 1))) {
            drc_clean(&file);
        }
    }
    assert_eq!(total as u64, r["leds"]["final"].as_u64().unwrap());
    let map: serde_json::Value =
        serde_json::from_slice(&common::read(&board.with_extension("leds.json"))).unwrap();
    assert_eq!(map["leds"].as_array().unwrap().len(), total);
    // one cable from each connector's DOUT to the next one's DIN, also on the silkscreen
    let wiring: Vec<&str> = (r["wiring"].as_array().unwrap().iter())
        .map(|w| w.as_str().unwrap())
        .collect();
    let want: Vec<String> = (1..n)
        .map(|k| format!("J{k} DOUT -> J{} DIN", k + 1))
        .collect();
    assert_eq!(wiring, want);
    let p2 = String::from_utf8(common::read(&dir.join(format!("{mesh}-p2.kicad_pcb")))).unwrap();
    assert!(
        p2.contains("J2 DIN <- J1 DOUT"),
        "patch 2 silkscreen names its input"
    );
    eprintln!(
        "{test}: {n} patches within {size}, {total} LEDs: {:?}",
        pbs.iter()
            .map(|b| format!("{:.0}x{:.0}", b["width_mm"], b["height_mm"]))
            .collect::<Vec<_>>()
    );
}

/// Fit and one chain across the seven patches. KiCad's DRC of these seven boards runs in
/// `tests/panel.rs` (`dome_panel_of_seven_patch_boards`: the same run's boards, placed whole in
/// the panel it checks), so here only patch 1 is checked, to keep CI within its time.
#[test]
fn dome_fits_150_by_150() {
    let test = "dome_fits_150_by_150";
    let Some(p) = common::paper_mesh("dome-081") else {
        common::skip_no_mesh(test, "dome-081");
        return;
    };
    check_mesh(&p, "dome-081", (150.0, 150.0), &[], Some(&[1]), test);
}

/// Fit and one chain across the 13 patches, and every patch board DRC 0 / 0 as written
/// (patch 9 once had a gnd stub cut off by the fill's minimum-width opening; see
/// `OPENING_SAGITTA` in src/fill).
#[test]
fn sqtorus_fits_100_by_100() {
    check("sqtorus-048", (100.0, 100.0), "sqtorus_fits_100_by_100");
}

/// Issue 23's case, on a generated mesh: an ellipsoid (80 faces, 300 × 120 × 120 mm) split
/// by the perimeter heuristic into 3 boards of at most 250 × 250. Its patch 3 once had a
/// face corner where two hinges' gnd stubs meet fenced off by B.Cu data traces: the
/// verifier kept a neck of plane within µm of the minimum width, the fill (and KiCad's own
/// refill) dropped it, and the two subtrees behind those hinges were a GND island (KiCad:
/// "Missing connection between items", 0 / 1). Now every patch board is DRC 0 / 0 as
/// written and every net one piece (all three checked by hand, 0 / 0 each; the test runs
/// DRC on patch 3, the one that broke, to keep CI short).
#[test]
fn ellipsoid_splits_into_connected_boards() {
    let p = common::root().join("tests/fixtures/meshes/ellipsoid-80.off");
    let test = "ellipsoid_splits_into_connected_boards";
    let perimeter = ["--heuristic", "perimeter"];
    check_mesh(
        &p,
        "ellipsoid-80",
        (250.0, 250.0),
        &perimeter,
        Some(&[3]),
        test,
    );
}

/// The wider sweep of issue 23, hours with KiCad (every patch board DRC-checked), so not in
/// CI: `cargo test --release --test max_board -- --ignored`. The shared paper meshes split
/// at 120–300 mm squares by both heuristics.
#[test]
#[ignore]
fn split_sweep_of_the_paper_meshes() {
    for mesh in ["icosa-020", "star-024", "dome-081", "sqtorus-048"] {
        let Some(p) = common::paper_mesh(mesh) else {
            common::skip_no_mesh("split_sweep_of_the_paper_meshes", mesh);
            continue;
        };
        for size in [120.0, 150.0, 200.0, 250.0, 300.0] {
            for h in ["dihedral", "perimeter"] {
                let test = format!("sweep-{mesh}-{size}-{h}");
                let dir = common::scratch(&test);
                let r = common::run_report(
                    &p,
                    &dir.join("b.kicad_pcb"),
                    &["--max-board", &format!("{size}x{size}"), "--heuristic", h],
                    &test,
                );
                let n = r["patches"].as_u64().unwrap();
                if n < 2 {
                    continue;
                }
                check_mesh(&p, mesh, (size, size), &["--heuristic", h], None, &test);
            }
        }
    }
}

/// A face that fits no board in any rotation is refused with the face and its size, exit 5,
/// and nothing written.
#[test]
fn a_face_larger_than_the_board_is_refused() {
    let dir = common::scratch("max_board_too_small");
    let board = dir.join("b.kicad_pcb");
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let out = common::run(&[
        ex.to_str().unwrap(),
        "-o",
        board.to_str().unwrap(),
        "--max-board",
        "20x20",
    ]);
    assert_eq!(out.status.code(), Some(5));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("fits no 20x20 mm board"), "{err}");
    assert!(!board.exists());
    let bad = common::run(&[ex.to_str().unwrap(), "--max-board", "20"]);
    assert_eq!(bad.status.code(), Some(2));
}
