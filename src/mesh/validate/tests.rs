//! Unit tests of `validate`.

use super::*;

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

fn polys<const N: usize>(faces: &[[usize; N]]) -> Vec<Vec<usize>> {
    crate::testmesh::polygons(faces)
}

/// Outward-facing tetrahedron.
fn tetra() -> (Vec<DVec3>, Vec<[usize; 3]>) {
    crate::testmesh::corner_tetrahedron()
}

/// Outward-facing regular icosahedron (edge 2).
fn icosa() -> (Vec<DVec3>, Vec<[usize; 3]>) {
    crate::testmesh::icosahedron_table(2.0)
}

fn signed_volume(m: &Mesh) -> f64 {
    m.faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| m.vertices[i]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Every interior edge is traversed in opposite directions; topology matches the docs.
fn check_topology(m: &Mesh) {
    assert_eq!(m.face_edges.len(), m.faces.len());
    for (f, fe) in m.face_edges.iter().enumerate() {
        for (k, &ei) in fe.iter().enumerate() {
            let e = &m.edges[ei];
            let a = m.faces[f][k];
            let b = m.faces[f][(k + 1) % 3];
            if e.faces.0 == f {
                assert_eq!(e.v, [a, b]);
            } else {
                assert_eq!(e.faces.1, Some(f));
                assert_eq!(e.v, [b, a]);
            }
        }
    }
    for (i, e) in m.edges.iter().enumerate() {
        assert!(m.face_edges[e.faces.0].contains(&i));
        if let Some(f1) = e.faces.1 {
            assert!(m.face_edges[f1].contains(&i));
        }
    }
}

#[test]
fn valid_tetra_no_warnings() {
    let (vs, fs) = tetra();
    let (m, w) = build(vs, polys(&fs)).unwrap();
    assert!(w.is_empty(), "{w:?}");
    assert_eq!(m.faces, fs);
    assert_eq!(m.edges.len(), 6);
    assert!(m.is_closed());
    assert!(signed_volume(&m) > 0.0);
    check_topology(&m);
    // First edge comes from face 0, k = 0.
    assert_eq!(m.edges[0].v, [0, 2]);
    assert_eq!(m.edges[0].faces.0, 0);
}

#[test]
fn empty() {
    assert!(matches!(build(vec![], vec![]), Err(MeshError::Empty)));
    assert!(matches!(
        build(vec![v(0., 0., 0.)], vec![]),
        Err(MeshError::Empty)
    ));
}

#[test]
fn bad_index() {
    let (vs, mut fs) = tetra();
    fs[2] = [0, 3, 9];
    let e = build(vs, polys(&fs)).unwrap_err();
    assert!(
        matches!(e, MeshError::BadIndex { face: 2, index: 9 }),
        "{e}"
    );
    assert!(e.to_string().contains("face 2 (0-based)"));
}

#[test]
fn non_finite() {
    let (mut vs, fs) = tetra();
    vs[3].z = f64::INFINITY;
    let e = build(vs.clone(), polys(&fs)).unwrap_err();
    assert!(matches!(e, MeshError::NonFinite { vertex: 3 }), "{e}");
    vs[3].z = f64::NAN;
    let e = build(vs.clone(), polys(&fs)).unwrap_err();
    assert!(matches!(e, MeshError::NonFinite { vertex: 3 }), "{e}");
    // An unreferenced NaN vertex is simply dropped.
    let (mut vs, fs) = tetra();
    vs.push(v(f64::NAN, 0., 0.));
    let (m, w) = build(vs, polys(&fs)).unwrap();
    assert_eq!(m.vertices.len(), 4);
    assert!(w.iter().any(|w| w.contains("unreferenced")));
}

#[test]
fn degenerate() {
    let vs = vec![v(0., 0., 0.), v(10., 0., 0.), v(0., 10., 0.), v(5., 0., 0.)];
    let e = build(vs.clone(), vec![vec![0, 1, 2], vec![0, 3, 1]]).unwrap_err();
    assert!(
        matches!(e, MeshError::DegenerateFace { face: 1, .. }),
        "{e}"
    );
    // Repeated index.
    let e = build(vs.clone(), vec![vec![0, 1, 2], vec![0, 1, 1]]).unwrap_err();
    assert!(
        matches!(e, MeshError::DegenerateFace { face: 1, .. }),
        "{e}"
    );
    // Too few corners.
    let e = build(vs.clone(), vec![vec![0, 1]]).unwrap_err();
    assert!(
        matches!(e, MeshError::DegenerateFace { face: 0, .. }),
        "{e}"
    );
    // Tiny (relative) area.
    let vs2 = vec![
        v(0., 0., 0.),
        v(100., 0., 0.),
        v(0., 100., 0.),
        v(50., 1e-12, 0.),
    ];
    let e = build(vs2, vec![vec![0, 1, 2], vec![0, 3, 1]]).unwrap_err();
    assert!(
        matches!(e, MeshError::DegenerateFace { face: 1, .. }),
        "{e}"
    );
    // All points coincide.
    let e = build(vec![v(1., 1., 1.); 3], vec![vec![0, 1, 2]]).unwrap_err();
    assert!(
        matches!(e, MeshError::DegenerateFace { face: 0, .. }),
        "{e}"
    );
}

#[test]
fn sliver() {
    let vs = vec![
        v(0., 0., 0.),
        v(10., 0., 0.),
        v(0., 10., 0.),
        v(5., -0.04, 0.),
    ];
    let e = build(vs, vec![vec![0, 1, 2], vec![0, 3, 1]]).unwrap_err();
    match e {
        MeshError::SliverFace {
            face,
            min_angle_deg,
        } => {
            assert_eq!(face, 1);
            assert!(
                min_angle_deg > 0.4 && min_angle_deg < 0.5,
                "{min_angle_deg}"
            );
        }
        e => panic!("{e}"),
    }
}

#[test]
fn duplicate() {
    let (vs, mut fs) = tetra();
    fs.push([2, 1, 0]);
    let e = build(vs, polys(&fs)).unwrap_err();
    assert!(
        matches!(e, MeshError::DuplicateFace { face: 4, other: 0 }),
        "{e}"
    );
    assert!(e.to_string().contains("face 4 (0-based)"));
    assert!(e.to_string().contains("face 0 (0-based)"));
}

#[test]
fn non_manifold_edge() {
    let vs = vec![
        v(0., 0., 0.),
        v(10., 0., 0.),
        v(5., 10., 0.),
        v(5., -10., 0.),
        v(5., 0., 10.),
    ];
    let e = build(vs, vec![vec![0, 1, 2], vec![1, 0, 3], vec![0, 1, 4]]).unwrap_err();
    match e {
        MeshError::NonManifoldEdge { v0, v1, faces } => {
            assert_eq!((v0, v1), (0, 1));
            assert_eq!(faces, vec![0, 1, 2]);
        }
        e => panic!("{e}"),
    }
}

#[test]
fn non_manifold_vertex() {
    let (mut vs, mut fs) = tetra();
    vs.extend([v(-10., 0., 0.), v(0., -10., 0.), v(0., 0., -10.)]);
    fs.extend([[0, 4, 5], [0, 6, 4], [0, 5, 6], [4, 6, 5]]);
    let e = build(vs, polys(&fs)).unwrap_err();
    assert!(
        matches!(e, MeshError::NonManifoldVertex { vertex: 0 }),
        "{e}"
    );
    // Two open fans (bow tie) sharing a vertex.
    let vs = vec![
        v(0., 0., 0.),
        v(10., 0., 0.),
        v(10., 10., 0.),
        v(-10., 0., 0.),
        v(-10., -10., 0.),
    ];
    let e = build(vs, vec![vec![0, 1, 2], vec![0, 3, 4]]).unwrap_err();
    assert!(
        matches!(e, MeshError::NonManifoldVertex { vertex: 0 }),
        "{e}"
    );
}

#[test]
fn mobius_unorientable() {
    let n = 8;
    let mut vs = Vec::new();
    for i in 0..n {
        let t = std::f64::consts::TAU * i as f64 / n as f64;
        let c = v(30. * t.cos_det(), 30. * t.sin_det(), 0.);
        let d = v(
            (t / 2.).cos_det() * t.cos_det(),
            (t / 2.).cos_det() * t.sin_det(),
            (t / 2.).sin_det(),
        );
        vs.push(c + 10. * d);
        vs.push(c - 10. * d);
    }
    let mut fs = Vec::new();
    for i in 0..n {
        let (a, b) = (2 * i, 2 * i + 1);
        let (a2, b2) = if i + 1 < n { (a + 2, b + 2) } else { (1, 0) };
        fs.push(vec![a, b, b2]);
        fs.push(vec![a, b2, a2]);
    }
    let e = build(vs, fs).unwrap_err();
    assert!(matches!(e, MeshError::Unorientable { .. }), "{e}");
}

#[test]
fn orientation_repair_open() {
    // A square of 4 triangles around a centre; flip one of them.
    let vs = vec![
        v(0., 0., 0.),
        v(10., 0., 0.),
        v(10., 10., 0.),
        v(0., 10., 0.),
        v(5., 5., 0.),
    ];
    let fs = vec![vec![0, 1, 4], vec![1, 2, 4], vec![2, 4, 3], vec![3, 0, 4]];
    let (m, w) = build(vs, fs).unwrap();
    assert!(
        w.iter().any(|w| w.starts_with("re-oriented 1 faces")),
        "{w:?}"
    );
    for f in 0..4 {
        assert!(m.face_normal(f).z > 0.99);
    }
    assert_eq!(m.faces[2], [2, 3, 4]);
    check_topology(&m);
    assert_eq!(m.edges.iter().filter(|e| e.faces.1.is_none()).count(), 4);
}

#[test]
fn orientation_majority_open() {
    // Three of four faces point down: majority wins (all end up pointing down).
    let vs = vec![
        v(0., 0., 0.),
        v(10., 0., 0.),
        v(10., 10., 0.),
        v(0., 10., 0.),
        v(5., 5., 0.),
    ];
    let fs = vec![vec![0, 1, 4], vec![2, 1, 4], vec![2, 4, 3], vec![0, 3, 4]];
    let (m, w) = build(vs, fs).unwrap();
    assert!(
        w.iter().any(|w| w.starts_with("re-oriented 1 faces")),
        "{w:?}"
    );
    for f in 0..4 {
        assert!(m.face_normal(f).z < -0.99);
    }
}

#[test]
fn outward_flip_tetra_and_icosa() {
    for (vs, fs) in [tetra(), icosa()] {
        let inv: Vec<[usize; 3]> = fs.iter().map(|&[a, b, c]| [a, c, b]).collect();
        let (m, w) = build(vs.clone(), polys(&inv)).unwrap();
        assert!(signed_volume(&m) > 0.0);
        assert!(w.iter().any(|w| w.contains("inside-out")), "{w:?}");
        assert_eq!(m.faces, fs);
        check_topology(&m);
        // Half flipped: re-oriented, and outward.
        let mixed: Vec<[usize; 3]> = fs
            .iter()
            .enumerate()
            .map(|(i, &[a, b, c])| if i % 2 == 1 { [a, c, b] } else { [a, b, c] })
            .collect();
        let (m, w) = build(vs, polys(&mixed)).unwrap();
        assert!(signed_volume(&m) > 0.0);
        assert!(m.is_closed());
        assert!(w.iter().any(|w| w.starts_with("re-oriented")), "{w:?}");
        check_topology(&m);
    }
}

#[test]
fn components_and_polygons() {
    let (mut vs, mut fs) = tetra();
    let off = v(100., 0., 0.);
    let n = vs.len();
    vs.extend(tetra().0.into_iter().map(|p| p + off));
    // Second tetrahedron inside-out.
    fs.extend(tetra().1.into_iter().map(|[a, b, c]| [a + n, c + n, b + n]));
    let (m, w) = build(vs, polys(&fs)).unwrap();
    assert!(
        w.iter()
            .any(|w| w.starts_with("mesh has 2 connected components"))
    );
    assert!(w.iter().any(|w| w.contains("inside-out")));
    for f in 0..m.faces.len() {
        let c = m.face_centroid(f);
        let centre = if f < 4 {
            v(2.5, 2.5, 2.5)
        } else {
            v(102.5, 2.5, 2.5)
        };
        assert!(m.face_normal(f).dot(c - centre) > 0.0);
    }
    // Quad cube.
    let (vs, q) = crate::testmesh::cube_quads(40.);
    let q = polys(&q);
    let (m, w) = build(vs, q).unwrap();
    assert_eq!(w, vec![w[0].clone()]);
    assert!(w[0].starts_with("triangulated 6 polygons"));
    assert_eq!(m.faces.len(), 12);
    assert_eq!(m.edges.len(), 18);
    assert!(m.is_closed());
    assert!((signed_volume(&m) - 64000.0).abs() < 1e-6);
    check_topology(&m);
}

#[test]
fn deterministic() {
    let (vs, fs) = icosa();
    let mixed: Vec<Vec<usize>> = fs
        .iter()
        .enumerate()
        .map(|(i, &[a, b, c])| {
            if i % 3 == 0 {
                vec![a, c, b]
            } else {
                vec![a, b, c]
            }
        })
        .collect();
    let a = build(vs.clone(), mixed.clone()).unwrap();
    let b = build(vs, mixed).unwrap();
    assert_eq!(a, b);
}

#[test]
fn messages_say_what_to_do() {
    let e = MeshError::NonManifoldEdge {
        v0: 3,
        v1: 5,
        faces: vec![1, 2, 7],
    };
    let s = e.to_string();
    assert!(
        s.contains("vertices 3 and 5 (0-based)") && s.contains("3 faces [1, 2, 7]"),
        "{s}"
    );
    let e = MeshError::Parse {
        path: "x.off".into(),
        line: 5,
        message: "bad".into(),
    };
    assert!(e.to_string().starts_with("x.off, line 5:"));
}
