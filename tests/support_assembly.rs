//! A support you can assemble on, read back from the written files: the STL is a closed
//! 2-manifold with the connector's pocket and every face's engraved number; the pocket
//! clears the header's pins (their positions read from the written board's `J1` pads, folded
//! onto the connector face through the LED map) by the clearance; the board's bottom
//! silkscreen names every face; DRC stays 0 / 0 with those texts. `--support-shell` hollows
//! a closed support and refuses what it cannot do.
// checks on the host: std's trigonometry is fine here (clippy.toml)
#![allow(clippy::disallowed_methods)]

mod common;

use glam::{DVec2, DVec3};
use pcbend::TriMesh;
use pcbend::testing::geom::point_triangle_distance;
use serde_json::Value;

use common::sx::{Sx, parse};

struct Run {
    board: std::path::PathBuf,
    report: Value,
    stl: TriMesh,
    seconds: f64,
}

fn run(mesh: &std::path::Path, name: &str, extra: &[&str]) -> Run {
    let dir = common::scratch(name);
    let board = dir.join(format!("{name}.kicad_pcb"));
    let stl = dir.join(format!("{name}.stl"));
    let mut args = vec!["--support", stl.to_str().unwrap()];
    args.extend_from_slice(extra);
    let t = std::time::Instant::now();
    let report = common::run_report(mesh, &board, &args, name);
    let seconds = t.elapsed().as_secs_f64();
    let stl = common::read_stl(&stl);
    stl.check_closed_manifold()
        .unwrap_or_else(|e| panic!("{name}: the support is not a closed 2-manifold: {e}"));
    Run {
        board,
        report,
        stl,
        seconds,
    }
}

fn num(s: &Sx, i: usize) -> f64 {
    s.atom(i).parse().unwrap()
}

/// The footprint `reference` of a written board.
fn footprint<'a>(board: &'a Sx, reference: &str) -> &'a Sx {
    (board.items().iter())
        .find(|c| {
            c.head() == Some("footprint")
                && c.items().iter().any(|t| {
                    t.head() == Some("fp_text")
                        && t.atom(1) == "reference"
                        && t.atom(2) == reference
                })
        })
        .unwrap_or_else(|| panic!("no footprint {reference}"))
}

/// The pads of footprint `reference` (KiCad page mm) and their largest size.
fn pads(board: &Sx, reference: &str) -> (Vec<DVec2>, f64) {
    let fp = footprint(board, reference);
    let at = fp.child("at").unwrap();
    let (fx, fy) = (num(at, 1), num(at, 2));
    let ang = at
        .items()
        .get(3)
        .map(|_| num(at, 3))
        .unwrap_or(0.0)
        .to_radians();
    let (s, c) = ang.sin_cos();
    let mut out = Vec::new();
    let mut size: f64 = 0.0;
    for pad in fp.items().iter().filter(|c| c.head() == Some("pad")) {
        let p = pad.child("at").unwrap();
        let (px, py) = (num(p, 1), num(p, 2));
        // KiCad: X = fx + px·cosθ + py·sinθ, Y = fy − px·sinθ + py·cosθ
        out.push(DVec2::new(fx + px * c + py * s, fy - px * s + py * c));
        let sz = pad.child("size").unwrap();
        size = size.max(num(sz, 1)).max(num(sz, 2));
    }
    (out, size)
}

/// The face numbers that start the bottom-silkscreen texts (the reader keeps an escaped
/// newline as `n`, so the number is the text's leading digits).
fn bottom_numbers(board: &Sx) -> Vec<String> {
    (board.items().iter())
        .filter(|c| {
            c.head() == Some("gr_text") && c.child("layer").map(|l| l.atom(1)) == Some("B.SilkS")
        })
        .filter(|c| {
            // mirrored, as bottom text is
            format!("{:?}", c.child("effects")).contains("mirror")
        })
        .map(|c| {
            c.atom(1)
                .chars()
                .take_while(|c| c.is_ascii_digit())
                .collect::<String>()
        })
        .filter(|t| !t.is_empty())
        .collect()
}

fn v3(v: &Value) -> DVec3 {
    DVec3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}
fn v2(v: &Value) -> DVec2 {
    DVec2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// Header pins in 3D: the written board's `J1` pads, taken from KiCad's page to the sheet
/// (the page is the sheet moved and mirrored in y: an LED footprint's origin and its
/// position in the LED map fix the move) and folded onto `face` by the affine map three of the
/// face's LEDs give (sheet → 3D module centres in the LED map).
fn pins_3d(board_sx: &Sx, map: &Value, face: usize) -> (Vec<DVec3>, f64) {
    let (page, pad) = pads(board_sx, "J1");
    let leds = map["leds"].as_array().unwrap();
    let d1 = &leds[0];
    let d1_page = origin(board_sx, d1["reference"].as_str().unwrap());
    // an LED footprint's origin is the LED itself: the map's `board`
    let m = v2(&d1["board"]);
    let (x0, y0) = (d1_page.x - m.x, d1_page.y + m.y);
    let on: Vec<(DVec2, DVec3)> = (leds.iter())
        .filter(|l| l["face"].as_u64() == Some(face as u64))
        .map(|l| (v2(&l["module_board"]), v3(&l["module_position"])))
        .collect();
    assert!(on.len() >= 3, "face {face} has {} LEDs", on.len());
    // the three LEDs spanning the largest triangle
    let mut best = (0.0, [0, 1, 2]);
    for i in 0..on.len() {
        for j in i + 1..on.len() {
            for k in j + 1..on.len() {
                let a = (on[j].0 - on[i].0).perp_dot(on[k].0 - on[i].0).abs();
                if a > best.0 {
                    best = (a, [i, j, k]);
                }
            }
        }
    }
    let [i, j, k] = best.1;
    let (s0, s1, s2) = (on[i].0, on[j].0, on[k].0);
    let (p0, p1, p2) = (on[i].1, on[j].1, on[k].1);
    let det = (s1 - s0).perp_dot(s2 - s0);
    let pins = page
        .iter()
        .map(|q| {
            let s = DVec2::new(q.x - x0, y0 - q.y);
            let b = (s - s0).perp_dot(s2 - s0) / det;
            let c = (s1 - s0).perp_dot(s - s0) / det;
            p0 + (p1 - p0) * b + (p2 - p0) * c
        })
        .collect();
    (pins, pad)
}

/// Where footprint `reference`'s origin is on the page.
fn origin(board: &Sx, reference: &str) -> DVec2 {
    let at = footprint(board, reference).child("at").unwrap();
    DVec2::new(num(at, 1), num(at, 2))
}

/// Least distance from every pin's envelope (its pad square, `depth` behind the board's
/// back) to the support, and whether each envelope's middle is outside the solid.
fn pin_clearance(stl: &TriMesh, pins: &[DVec3], n: DVec3, pad: f64, depth: f64) -> (f64, bool) {
    let all: Vec<[DVec3; 3]> = stl
        .triangles
        .iter()
        .map(|t| t.map(|i| stl.vertices[i]))
        .collect();
    let near: Vec<[DVec3; 3]> = (all.iter().copied())
        .filter(|t| t.iter().any(|&v| (v - pins[0]).length() < 30.0))
        .collect();
    let row = (pins[pins.len() - 1] - pins[0]).normalize();
    let across = n.cross(row);
    let h = pad / 2.0;
    let k = 14;
    let mut least = f64::INFINITY;
    let mut outside = true;
    for &pin in pins {
        for a in 0..=k {
            for b in 0..=k {
                for c in 0..=k {
                    if ![a, b, c].iter().any(|&x| x == 0 || x == k) {
                        continue;
                    }
                    let u = -h + 2.0 * h * a as f64 / k as f64;
                    let v = -h + 2.0 * h * b as f64 / k as f64;
                    let z = depth * c as f64 / k as f64;
                    let q = pin + row * u + across * v - n * z;
                    for t in &near {
                        least = least.min(point_triangle_distance(q, *t));
                    }
                }
            }
        }
        let mid = pin - n * (depth / 2.0);
        let mut w = 0.0;
        for t in &all {
            let (a, b, c) = (t[0] - mid, t[1] - mid, t[2] - mid);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            w += 2.0
                * a.dot(b.cross(c))
                    .atan2(la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb);
        }
        outside &= w / (4.0 * std::f64::consts::PI) < 0.5;
    }
    (least, outside)
}

/// Engraved stroke floors of face `f`: triangles facing along its normal, the engraving
/// depth below it, over the face.
fn engraved_floor_triangles(stl: &TriMesh, tri: [DVec3; 3]) -> usize {
    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
    let depth = pcbend::testing::support::ENGRAVE_DEPTH;
    stl.triangles
        .iter()
        .filter(|t| {
            let p = t.map(|i| stl.vertices[i]);
            let tn = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            let c = (p[0] + p[1] + p[2]) / 3.0;
            let inside = (0..3).all(|k| (tri[(k + 1) % 3] - tri[k]).cross(c - tri[k]).dot(n) > 0.0);
            tn.dot(n) > 0.9999 && ((c - tri[0]).dot(n) + depth).abs() < 1e-3 && inside
        })
        .count()
}

fn strokes(text: &str) -> usize {
    // seven-segment counts of 0..9
    const SEG: [usize; 10] = [6, 2, 5, 5, 4, 5, 6, 3, 7, 6];
    text.chars()
        .map(|c| SEG[c.to_digit(10).unwrap() as usize])
        .sum()
}

/// The checks every run gets; returns the pocket's channel.
fn check(r: &Run, name: &str) -> Value {
    let sx = parse(&String::from_utf8(common::read(&r.board)).unwrap());
    let map: Value =
        serde_json::from_slice(&common::read(&r.board.with_extension("leds.json"))).unwrap();
    let faces = r.report["faces"].as_u64().unwrap() as usize;
    let sup = &r.report["support"];
    // every face's number, once, on the board's back and engraved on the support
    let mut nums = bottom_numbers(&sx);
    nums.sort_by_key(|t| t.parse::<usize>().unwrap());
    let want: Vec<String> = (0..faces).map(|f| f.to_string()).collect();
    assert_eq!(nums, want, "{name}: bottom silkscreen face numbers");
    assert_eq!(sup["labels"].as_u64(), Some(faces as u64), "{name}: {sup}");
    let verts: Vec<DVec3> = map["mesh"]["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(v3)
        .collect();
    let mfaces: Vec<[usize; 3]> = (map["mesh"]["faces"].as_array().unwrap().iter())
        .map(|f| std::array::from_fn(|k| f[k].as_u64().unwrap() as usize))
        .collect();
    for (f, fv) in mfaces.iter().enumerate() {
        let tri = fv.map(|i| verts[i]);
        assert_eq!(
            engraved_floor_triangles(&r.stl, tri),
            2 * strokes(&f.to_string()),
            "{name}: engraved strokes of face {f}"
        );
    }
    // the pocket clears every header pin by the clearance
    let pk = &sup["pockets"][0];
    let face = pk["face"].as_u64().unwrap() as usize;
    let (pins, pad) = pins_3d(&sx, &map, face);
    assert_eq!(pins.len(), 4);
    let fv = mfaces[face].map(|i| verts[i]);
    let n = (fv[1] - fv[0]).cross(fv[2] - fv[0]).normalize();
    for p in &pins {
        assert!(
            (p - fv[0]).dot(n).abs() < 1e-6,
            "{name}: pin off the connector face"
        );
    }
    let connector = pcbend::testing::circuit::module::builtin("connector").unwrap();
    let tail = connector.parts.iter().find_map(|p| p.tail.clone()).unwrap();
    let depth = tail.behind_board(pcbend::DesignRules::default().board_thickness);
    let (gap, outside) = pin_clearance(&r.stl, &pins, n, pad, depth);
    let clearance = pcbend::testing::support::CLEARANCE;
    assert!(
        gap >= clearance - 1e-4,
        "{name}: the support comes {gap:.3} mm from a pin, less than the {clearance} mm clearance"
    );
    assert!(outside, "{name}: a pin lies inside the support");
    eprintln!(
        "{name}: support {} triangles, {:.1} cm³, pins {gap:.3} mm clear, channel {}, run {:.1} s",
        r.stl.triangles.len(),
        r.stl.signed_volume() / 1000.0,
        pk["channel"],
        r.seconds
    );
    pk["channel"].clone()
}

#[test]
fn example_support_solid_and_hollow() {
    let ico = common::root().join("examples/icosahedron-35mm.off");
    let kicad = common::kicad_available("example_support_solid_and_hollow");
    let drc: &[&str] = if kicad { &["--drc"] } else { &[] };
    let solid = run(&ico, "support-solid", drc);
    let ch = check(&solid, "example solid");
    assert!(
        ch.get("through").is_some(),
        "closed solid: slot through, got {ch}"
    );
    if kicad {
        assert_eq!(
            solid.report["drc"]["violations"], 0,
            "{}",
            solid.report["drc"]
        );
        assert_eq!(
            solid.report["drc"]["unconnected"], 0,
            "{}",
            solid.report["drc"]
        );
    }
    let hollow = run(&ico, "support-hollow", &["--support-shell", "2"]);
    let ch = check(&hollow, "example hollow");
    assert!(
        ch["hollow"]["exit_face"].is_u64(),
        "hollow: out of the far side, got {ch}"
    );
    assert_eq!(hollow.report["support"]["shell"].as_f64(), Some(2.0));
    let (vs, vh) = (solid.stl.signed_volume(), hollow.stl.signed_volume());
    assert!(vh < 0.5 * vs, "hollow {vh} mm³ vs solid {vs} mm³");
}

#[test]
fn open_dome_support_has_its_window_to_the_back() {
    let Some(dome) = common::paper_mesh("dome-081") else {
        common::skip_no_mesh("open_dome_support_has_its_window_to_the_back", "dome-081");
        return;
    };
    let r = run(&dome, "support-dome", &["--module", "big"]);
    let ch = check(&r, "dome-081 big");
    assert_eq!(ch, "back", "open surface: out the back, got {ch}");
}

#[test]
fn support_shell_refuses_what_it_cannot_do() {
    let ico = common::root().join("examples/icosahedron-35mm.off");
    let dir = common::scratch("support-shell-errors");
    let board = dir.join("b.kicad_pcb");
    let stl = dir.join("s.stl");
    let go = |mesh: &std::path::Path, extra: &[&str]| {
        let mut a = vec![
            mesh.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--outline-only",
        ];
        a.extend_from_slice(extra);
        common::run(&a)
    };
    let s = stl.to_str().unwrap();
    // far too thick for a 35 mm icosahedron: exit 5, the wall that fits named, nothing written
    let out = go(&ico, &["--support", s, "--support-shell", "30"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(err.contains("too thick") && err.contains("fits"), "{err}");
    assert!(!board.exists() && !stl.exists(), "a failed run wrote files");
    // no support asked for, or a bad value: usage errors
    for extra in [
        &["--support-shell", "2"][..],
        &["--support", s, "--support-shell", "-1"][..],
    ] {
        let out = go(&ico, extra);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // an open surface is a shell already
    let mut open = String::from("OFF\n4 2 0\n0 0 0\n40 0 0\n40 40 0\n0 40 5\n3 0 1 2\n3 0 2 3\n");
    open.push('\n');
    let p = dir.join("open.off");
    std::fs::write(&p, open).unwrap();
    let out = go(&p, &["--support", s, "--support-shell", "2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--support-thickness"), "{err}");
}

/// The example tetrahedron hollowed with a 2 mm wall: the connector sits near an edge of its
/// face, where the inner face of the wall is too small for the window under the pins. The run
/// used to fail (exit 5, no files); now the board, map and support are written, the window
/// is cut down to the inner face, and the warning says what to file out by hand.
#[test]
fn a_pocket_that_does_not_fit_degrades_and_the_run_writes_everything() {
    let tet = common::root().join("examples/tetrahedron-40mm.off");
    let r = run(&tet, "support-tet-shell", &["--support-shell", "2"]);
    let warnings: Vec<&str> = (r.report["warnings"].as_array().unwrap().iter())
        .filter_map(|w| w.as_str())
        .collect();
    let w = warnings
        .iter()
        .find(|w| w.contains("does not fit the shell's inner face"))
        .unwrap_or_else(|| panic!("no pocket warning in {warnings:?}"));
    assert!(w.contains("cut down to it") && w.contains("by hand"), "{w}");
    assert!(r.board.exists() && r.board.with_extension("leds.json").exists());
    assert!(!r.stl.triangles.is_empty());
    assert_eq!(
        r.report["support"]["pockets"].as_array().map(|p| p.len()),
        Some(1),
        "{}",
        r.report["support"]
    );
}
