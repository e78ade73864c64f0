//! Tests of the assembly features: engraved numbers, connector pockets and channels, hollow
//! supports. Each support is held to the closed-2-manifold check (the builder's last step)
//! and, where cheap enough, to having no self-intersections.

use super::tests::{all_hinges, icosahedron, make_mesh, self_intersections};
use super::*;
use crate::geom::point_triangle_distance;

/// Every face's number, standing along the face's first edge.
fn labels(m: &Mesh) -> Vec<FaceLabel> {
    (0..m.faces.len())
        .map(|f| {
            let p = m.face_points(f);
            FaceLabel {
                face: f,
                text: f.to_string(),
                up: p[1] - p[0],
            }
        })
        .collect()
}

/// A 1x4 2.54 mm header's pins at the incentre of face `f`, along its longest edge.
fn header_on(m: &Mesh, f: usize) -> Pocket {
    let p = m.face_points(f);
    let l: [f64; 3] = std::array::from_fn(|k| (p[(k + 1) % 3] - p[(k + 2) % 3]).length());
    let c = (p[0] * l[0] + p[1] * l[1] + p[2] * l[2]) / (l[0] + l[1] + l[2]);
    let k = (0..3).max_by(|&a, &b| l[a].total_cmp(&l[b])).unwrap();
    let row = (p[(k + 2) % 3] - p[(k + 1) % 3]).normalize();
    Pocket {
        face: f,
        pins: (0..4).map(|i| c + row * (i as f64 - 1.5) * 2.54).collect(),
        pad: 1.7,
        depth: 3.2,
    }
}

fn opts(m: &Mesh, pockets: Vec<Pocket>, shell: Option<f64>) -> SupportOptions {
    SupportOptions {
        labels: labels(m),
        pockets,
        shell,
        ..SupportOptions::default()
    }
}

/// Least distance from the envelope of every pin (its pad square, `depth` down from the
/// face) to the solid, and whether every envelope's middle lies outside it.
fn pin_clearance(out: &TriMesh, m: &Mesh, pk: &Pocket) -> (f64, bool) {
    let n = m.face_normal(pk.face);
    let row = (pk.pins[3] - pk.pins[0]).normalize();
    let across = n.cross(row);
    let tris: Vec<[DVec3; 3]> = (out.triangles.iter())
        .map(|t| t.map(|i| out.vertices[i]))
        .filter(|t| t.iter().any(|&v| (v - pk.pins[0]).length() < 25.0))
        .collect();
    let all: Vec<[DVec3; 3]> = (out.triangles.iter())
        .map(|t| t.map(|i| out.vertices[i]))
        .collect();
    let h = pk.pad / 2.0;
    let steps = 12;
    let mut best = f64::INFINITY;
    let mut outside = true;
    for &pin in &pk.pins {
        for i in 0..=steps {
            for j in 0..=steps {
                let u = -h + 2.0 * h * i as f64 / steps as f64;
                let v = -h + 2.0 * h * j as f64 / steps as f64;
                for k in 0..=steps {
                    let z = pk.depth * k as f64 / steps as f64;
                    let on_surface =
                        i == 0 || i == steps || j == 0 || j == steps || k == 0 || k == steps;
                    if !on_surface {
                        continue;
                    }
                    let q = pin + row * u + across * v - n * z;
                    for t in &tris {
                        best = best.min(point_triangle_distance(q, *t));
                    }
                }
            }
        }
        let mid = pin - n * (pk.depth / 2.0);
        outside &= shell::winding(mid, &all) < 0.5;
    }
    (best, outside)
}

fn strokes_of(text: &str) -> usize {
    text.chars()
        .map(|c| glyph::segments(c).unwrap().count_ones() as usize)
        .sum()
}

#[test]
fn closed_icosahedron_gets_numbers_and_a_slot_clear_of_the_pins() {
    let m = icosahedron(35.0);
    let pk = header_on(&m, 3);
    let b = build(&m, &all_hinges(&m, 1.7), &opts(&m, vec![pk.clone()], None)).unwrap();
    b.out.check_closed_manifold().unwrap();
    assert_eq!(b.labels.len(), 20);
    for l in &b.labels {
        assert_eq!(l.strokes, strokes_of(&l.text), "face {}", l.face);
        assert!(l.height >= glyph::min_height() && l.height <= print::MAX_LABEL_HEIGHT);
    }
    assert_eq!(b.pockets.len(), 1);
    assert!(
        matches!(b.pockets[0].channel, Channel::Through { .. }),
        "{:?}",
        b.pockets[0]
    );
    let (gap, outside) = pin_clearance(&b.out, &m, &pk);
    assert!(
        gap >= print::CLEARANCE - 1e-9,
        "pins {gap} mm from the support"
    );
    assert!(outside, "a pin's envelope lies inside the solid");
    assert_eq!(self_intersections(&b.out), 0);
    // less plastic than without the slot and the grooves
    let plain = build(&m, &all_hinges(&m, 1.7), &SupportOptions::default()).unwrap();
    assert!(b.out.signed_volume() < plain.out.signed_volume());
}

#[test]
fn hollow_support_keeps_its_wall_everywhere() {
    let m = icosahedron(35.0);
    let hinges = all_hinges(&m, 1.7);
    let wall = 2.0;
    let solid = build(&m, &hinges, &opts(&m, vec![], None)).unwrap();
    let b = build(&m, &hinges, &opts(&m, vec![], Some(wall))).unwrap();
    b.out.check_closed_manifold().unwrap();
    assert_eq!(b.labels.len(), 20);
    assert!(b.out.signed_volume() < 0.5 * solid.out.signed_volume());
    let inner: std::collections::BTreeSet<usize> = b.inner.iter().copied().collect();
    assert!(!inner.is_empty());
    let (mut inn, mut out) = (Vec::new(), Vec::new());
    for t in &b.out.triangles {
        let pts = t.map(|i| b.out.vertices[i]);
        if t.iter().all(|i| inner.contains(i)) {
            inn.push(pts);
        } else {
            out.push(pts);
        }
    }
    let mut least = f64::INFINITY;
    for &v in &inner {
        for t in &out {
            least = least.min(point_triangle_distance(b.out.vertices[v], *t));
        }
    }
    for (i, p) in b.out.vertices.iter().enumerate() {
        if !inner.contains(&i) {
            for t in &inn {
                least = least.min(point_triangle_distance(*p, *t));
            }
        }
    }
    assert!(least >= wall - 1e-6, "thinnest wall {least} mm");
    assert_eq!(self_intersections(&b.out), 0);

    // with the connector: a window into the hollow and one out of the far side
    let pk = header_on(&m, 3);
    let b = build(&m, &hinges, &opts(&m, vec![pk.clone()], Some(wall))).unwrap();
    b.out.check_closed_manifold().unwrap();
    assert!(matches!(
        b.pockets[0].channel,
        Channel::Hollow { exit_face: Some(_) }
    ));
    let (gap, outside) = pin_clearance(&b.out, &m, &pk);
    assert!(gap >= print::CLEARANCE - 1e-9 && outside, "{gap}");
    assert_eq!(self_intersections(&b.out), 0);
}

#[test]
fn shell_errors_name_the_problem() {
    let m = icosahedron(35.0);
    let hinges = all_hinges(&m, 1.7);
    match build(&m, &hinges, &opts(&m, vec![], Some(28.0))) {
        Err(SupportError::ShellTooThick {
            fits: Some(fits), ..
        }) => {
            assert!(fits > 20.0 && fits < 28.0, "{fits}");
            build(&m, &hinges, &opts(&m, vec![], Some(fits * 0.95))).expect("what fits builds");
        }
        other => panic!("{:?}", other.map(|b| b.out.triangles.len())),
    }
    let dome = grid_dome(30.0);
    assert!(matches!(
        build(
            &dome,
            &all_hinges(&dome, 1.7),
            &opts(&dome, vec![], Some(2.0))
        ),
        Err(SupportError::ShellOnOpenMesh)
    ));
    assert!(matches!(
        build(&m, &hinges, &opts(&m, vec![], Some(-1.0))),
        Err(SupportError::BadOption(_))
    ));
}

/// An open 4x4-vertex height field, `step` mm apart, LEDs up.
fn grid_dome(step: f64) -> Mesh {
    let (v, faces) = crate::testmesh::cap_grid(step, 80.0, 8.0 * step);
    make_mesh(v, faces)
}

#[test]
fn open_surface_pocket_is_a_window_to_the_back() {
    let m = grid_dome(30.0);
    let pk = header_on(&m, 8);
    let b = build(&m, &all_hinges(&m, 1.7), &opts(&m, vec![pk.clone()], None)).unwrap();
    b.out.check_closed_manifold().unwrap();
    assert_eq!(b.pockets[0].channel, Channel::Back);
    assert_eq!(b.labels.len(), m.faces.len());
    let (gap, outside) = pin_clearance(&b.out, &m, &pk);
    assert!(gap >= print::CLEARANCE - 1e-9 && outside, "{gap}");
    assert_eq!(self_intersections(&b.out), 0);
}

/// A pocket whose rectangle would reach into the chamfers is left out: the support is built,
/// and the warning gives the recess to cut by hand.
#[test]
fn a_pocket_off_its_face_is_left_out_with_a_warning() {
    let m = icosahedron(35.0);
    let mut pk = header_on(&m, 3);
    let shift = (m.face_points(3)[0] - pk.pins[1]) * 0.9; // into a corner
    for p in &mut pk.pins {
        *p += shift;
    }
    let b = build(&m, &all_hinges(&m, 1.7), &opts(&m, vec![pk], None)).unwrap();
    b.out.check_closed_manifold().unwrap();
    assert!(b.pockets.is_empty());
    let w = b
        .warnings
        .iter()
        .find(|w| w.starts_with("face 3: no connector pocket"));
    let w = w.unwrap_or_else(|| panic!("{:?}", b.warnings));
    assert!(
        w.contains("past the face's flat region") && w.contains("10.3 x 2.7 mm recess 3.7 mm deep"),
        "{w}"
    );
}

/// A small face at the edge of a strongly curved open surface (18 mm cells, a cap falling
/// 6 mm in its first cell): the thicker the shell, the smaller its inner face. The pocket
/// steps down from the window as planned (2 mm shell) to a window cut down to the inner
/// face (4.5 mm) to a blind pocket in the wall (8 mm), each with a warning, and every
/// support is built and closed.
#[test]
fn a_pocket_on_a_small_boundary_face_degrades_step_by_step() {
    let (v, faces) = crate::testmesh::cap_grid(18.0, 80.0, 54.0);
    let m = make_mesh(v, faces);
    let pk = header_on(&m, 2);
    let mut seen = Vec::new();
    for th in [2.0, 4.5, 8.0] {
        let o = SupportOptions {
            thickness: th,
            ..opts(&m, vec![pk.clone()], None)
        };
        let b = build(&m, &all_hinges(&m, 1.7), &o).unwrap_or_else(|e| panic!("{th} mm: {e}"));
        b.out.check_closed_manifold().unwrap();
        assert_eq!(self_intersections(&b.out), 0, "{th} mm");
        let w: Vec<&String> = (b.warnings.iter())
            .filter(|w| w.starts_with("face 2: ") && !w.contains("engraved number"))
            .collect();
        assert_eq!(b.pockets.len(), 1, "{th} mm: {w:?}");
        seen.push((
            b.pockets[0].channel,
            w.len(),
            w.first().map(|w| w.to_string()),
        ));
    }
    assert_eq!(seen[0].0, Channel::Back);
    assert_eq!(seen[0].1, 0, "{seen:?}");
    assert_eq!(seen[1].0, Channel::Back);
    assert!(
        seen[1]
            .2
            .as_ref()
            .is_some_and(|w| w.contains("cut down to it")),
        "{seen:?}"
    );
    assert_eq!(seen[2].0, Channel::Blind);
    assert!(
        seen[2].2.as_ref().is_some_and(|w| w.contains("blind")),
        "{seen:?}"
    );
}

/// Cut to fit a 40 mm printer, the parts put back (each moved back from its print pose) are
/// the support: every sample point inside the support lies in exactly one part, or in one of
/// the pin holes or numbers cut at a joint; every point outside lies in none — the connector's
/// slot, which two of the cuts cross, among them.
#[test]
fn cut_parts_put_back_are_the_support_slot_and_all() {
    let m = icosahedron(35.0);
    let pk = header_on(&m, 3);
    let b = build(&m, &all_hinges(&m, 1.7), &opts(&m, vec![pk.clone()], None)).unwrap();
    let vol: parts::PrintVolume = "40x40x40".parse().unwrap();
    let cut = parts::cut_to_fit(&b.out, &m, vol).unwrap();
    assert!(cut.parts.len() >= 8);
    let tris = |t: &TriMesh| -> Vec<[DVec3; 3]> {
        (t.triangles.iter())
            .map(|x| x.map(|i| t.vertices[i]))
            .collect()
    };
    let whole = tris(&b.out);
    let parts: Vec<(Vec<[DVec3; 3]>, parts::Placement)> = (cut.parts.iter())
        .map(|p| (tris(&p.mesh), p.placement))
        .collect();
    let inside = |p: DVec3, t: &[[DVec3; 3]]| shell::winding(p, t) > 0.5;
    // the slot: straight down from the pins' middle, through the solid
    let n = m.face_normal(pk.face);
    let mid = pk.pins.iter().copied().sum::<DVec3>() / 4.0;
    let mut samples: Vec<DVec3> = (1..60).map(|k| mid - n * (k as f64 * 0.5)).collect();
    // and a deterministic scatter through the whole box
    let (lo, hi) = b
        .out
        .vertices
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    let mut x = 0.5_f64;
    for _ in 0..400 {
        let mut r = [0.0; 3];
        for v in &mut r {
            x = (x * 3.987 * (1.0 - x)).clamp(1e-6, 1.0 - 1e-6); // logistic map
            *v = x;
        }
        samples.push(lo + (hi - lo) * DVec3::from_array(r));
    }
    let (mut inner, mut in_holes, mut slot_empty) = (0, 0, 0);
    for (k, &p) in samples.iter().enumerate() {
        let holders = (parts.iter())
            .filter(|(t, at)| inside(at.apply(p), t))
            .count();
        if inside(p, &whole) {
            inner += 1;
            // a point in a pin hole or a groove of a joint belongs to no part
            assert!(holders <= 1, "sample {k} {p} in {holders} parts");
            in_holes += (holders == 0) as usize;
        } else {
            assert_eq!(
                holders, 0,
                "sample {k} {p}: outside the support, inside a part"
            );
            slot_empty += (k < 59) as usize;
        }
    }
    assert!(inner > 100, "{inner}");
    assert!(in_holes * 20 < inner, "{in_holes} of {inner} in holes");
    assert!(slot_empty > 10, "the slot should run through: {slot_empty}");
}
