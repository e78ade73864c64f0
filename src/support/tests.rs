//! Tests of the support builder: chamfer geometry, manifoldness, shells, errors, STL.

use super::*;
use std::collections::HashMap;

/// A `Mesh` (edges, face_edges) of an oriented face list, built by the loader's own
/// topology; the tests' faces are consistently oriented and manifold by construction.
pub(super) fn make_mesh(vertices: Vec<DVec3>, faces: Vec<[usize; 3]>) -> Mesh {
    let (edges, face_edges) = crate::mesh::validate::topology(&faces);
    Mesh {
        vertices,
        faces,
        edges,
        face_edges,
    }
}

fn mesh_volume(m: &Mesh) -> f64 {
    TriMesh {
        vertices: m.vertices.clone(),
        triangles: m.faces.clone(),
    }
    .signed_volume()
}

pub(super) fn icosahedron(edge: f64) -> Mesh {
    let (v, faces) = crate::testmesh::icosahedron_table(edge);
    orient_outward(make_mesh(v, faces))
}

fn orient_outward(m: Mesh) -> Mesh {
    if m.is_closed() && mesh_volume(&m) < 0.0 {
        let faces = m.faces.iter().map(|f| [f[0], f[2], f[1]]).collect();
        make_mesh(m.vertices, faces)
    } else {
        m
    }
}

fn cube(s: f64) -> Mesh {
    let (v, faces) = crate::testmesh::cube_table(s);
    orient_outward(make_mesh(v, faces))
}

pub(super) fn all_hinges(m: &Mesh, w: f64) -> Vec<SupportHinge> {
    (0..m.edges.len())
        .filter(|&e| !m.is_boundary(e))
        .map(|e| SupportHinge {
            edge: e,
            rigid_width: w,
        })
        .collect()
}

fn inside_convex(m: &Mesh, p: DVec3, tol: f64) -> bool {
    (0..m.faces.len()).all(|f| (p - m.vertices[m.faces[f][0]]).dot(m.face_normal(f)) <= tol)
}

fn run(m: &Mesh, hinges: &[SupportHinge]) -> Built {
    let b = build(m, hinges, &SupportOptions::default()).expect("support builds");
    b.out.check_closed_manifold().expect("closed manifold");
    b
}

/// Every strip plane sits at depth d·cos(θ/2) below its edge and is w_r wide.
fn check_strip_depths_tol(m: &Mesh, b: &Built, hinges: &[SupportHinge], tol: f64) {
    let w: HashMap<usize, f64> = hinges.iter().map(|h| (h.edge, h.rigid_width)).collect();
    for &(e, [b0, a0, a1, b1]) in &b.strips {
        let alpha = m.bend_angle(e);
        let theta = std::f64::consts::PI - alpha;
        let d = chamfer_distance(w[&e], alpha);
        let expected = d * (theta / 2.0).cos_det();
        let p = |i: usize| b.out.vertices[i];
        let n = (p(a0) - p(b0)).cross(p(a1) - p(b0)).normalize();
        for &ov in &m.edges[e].v {
            let dist = (m.vertices[ov] - p(b0)).dot(n).abs();
            assert!(
                (dist - expected).abs() < tol,
                "edge {e}: {dist} vs {expected}"
            );
        }
        // all four points on the plane
        assert!((p(b1) - p(b0)).dot(n).abs() < tol);
        // width w_r across the strip, offsets at distance d from the edge line
        let [v0, v1] = m.edges[e].v;
        let dir = (m.vertices[v1] - m.vertices[v0]).normalize();
        let line_dist = |q: DVec3| {
            let r = q - m.vertices[v0];
            (r - dir * r.dot(dir)).length()
        };
        for q in [a0, a1, b0, b1] {
            assert!((line_dist(p(q)) - d).abs() < tol);
        }
        let ra = p(a1) - p(a0);
        let width = (ra - dir * ra.dot(dir)).length();
        assert!((width - w[&e]).abs() < tol, "width {width}");
    }
}

fn check_strip_depths(m: &Mesh, b: &Built, hinges: &[SupportHinge]) {
    check_strip_depths_tol(m, b, hinges, 1e-9)
}

#[test]
fn icosahedron_half_and_full_hinges() {
    let m = icosahedron(35.0);
    let v0 = mesh_volume(&m);
    assert!(v0 > 0.0);
    for w in [1.7, 4.4] {
        let hinges = all_hinges(&m, w);
        let b = run(&m, &hinges);
        let v = b.out.signed_volume();
        assert!(v < v0 && v > 0.95 * v0, "volume {v} vs {v0}");
        for p in &b.out.vertices {
            assert!(inside_convex(&m, *p, 1e-9), "vertex {p} outside");
        }
        assert_eq!(b.strips.len(), 30);
        check_strip_depths(&m, &b, &hinges);
        // 20 faces + 30 strips (2 tris) + 12 pentagon patches (5 tris)
        assert_eq!(b.out.triangles.len(), 20 + 60 + 60);
    }
}

#[test]
fn cube_partial_corners() {
    let s = 30.0;
    let m = cube(s);
    let v0 = mesh_volume(&m);
    let right: Vec<usize> = (0..m.edges.len())
        .filter(|&e| m.bend_angle(e) > 1.0)
        .collect();
    assert_eq!(right.len(), 12);
    // A single chamfered edge: exact plane cut, removed prism w_r²/4 · s.
    for &e in &right {
        let hinges = [SupportHinge {
            edge: e,
            rigid_width: 4.4,
        }];
        let b = run(&m, &hinges);
        check_strip_depths(&m, &b, &hinges);
        let removed = v0 - b.out.signed_volume();
        let expected = 4.4 * 4.4 / 4.0 * s;
        assert!((removed - expected).abs() < 1e-6, "{removed} vs {expected}");
        for p in &b.out.vertices {
            assert!(inside_convex(&m, *p, 1e-9));
        }
    }
    // Various subsets: some edges chamfered, some not; mixed widths.
    for mask in [
        0b1u32,
        0b11,
        0b101,
        0b1111,
        0b1010_1010_1010,
        0b0111_0111_0110,
        0xfff,
    ] {
        let hinges: Vec<SupportHinge> = right
            .iter()
            .enumerate()
            .filter(|(i, _)| mask >> i & 1 == 1)
            .map(|(i, &e)| SupportHinge {
                edge: e,
                rigid_width: if i % 2 == 0 { 4.4 } else { 1.7 },
            })
            .collect();
        let b = run(&m, &hinges);
        check_strip_depths(&m, &b, &hinges);
        let v = b.out.signed_volume();
        assert!(v < v0);
        for p in &b.out.vertices {
            assert!(inside_convex(&m, *p, 1e-9));
        }
    }
    // Flat diagonals listed as hinges do nothing.
    let b = run(&m, &all_hinges(&m, 1.7));
    assert_eq!(b.strips.len(), 12);
}

/// A prism whose ridge (the edge (0,0,H)-(0,L,H)) has interior angle `theta`.
fn ridge_prism(theta: f64, slant: f64, len: f64) -> (Mesh, usize) {
    let h = slant * (theta / 2.0).cos_det();
    let w = slant * (theta / 2.0).sin_det();
    let sec = [(-w, 0.0), (w, 0.0), (0.0, h)];
    let mut v = Vec::new();
    for &y in &[0.0, len] {
        for &(x, z) in &sec {
            v.push(DVec3::new(x, y, z));
        }
    }
    let mut faces = Vec::new();
    for i in 0..3 {
        let j = (i + 1) % 3;
        faces.push([i, j, 3 + j]);
        faces.push([i, 3 + j, 3 + i]);
    }
    faces.push([0, 2, 1]);
    faces.push([3, 4, 5]);
    let m = orient_outward(make_mesh(v, faces));
    let ridge = (0..m.edges.len())
        .find(|&e| {
            let [a, b] = m.edges[e].v;
            (a.min(b), a.max(b)) == (2, 5)
        })
        .expect("ridge edge");
    (m, ridge)
}

#[test]
fn chamfer_depth_and_plane_cut_volume() {
    for theta_deg in [30.0f64, 60.0, 90.0, 120.0, 150.0, 170.0] {
        let theta = theta_deg.to_radians();
        let (m, e) = ridge_prism(theta, 30.0, 40.0);
        assert!(m.is_convex(e));
        for w in [1.7, 4.4] {
            let hinges = [SupportHinge {
                edge: e,
                rigid_width: w,
            }];
            let b = run(&m, &hinges);
            assert_eq!(b.strips.len(), 1);
            check_strip_depths(&m, &b, &hinges);
            // independent of Mesh::bend_angle: depth from the known interior angle
            let d = w / (2.0 * (theta / 2.0).sin_det());
            let expected = d * (theta / 2.0).cos_det();
            let [b0, a0, a1, _] = b.strips[0].1;
            let p = |i: usize| b.out.vertices[i];
            let n = (p(a0) - p(b0)).cross(p(a1) - p(b0)).normalize();
            for &ov in &m.edges[e].v {
                let depth = (m.vertices[ov] - p(b0)).dot(n).abs();
                assert!(
                    (depth - expected).abs() < 1e-9,
                    "{theta_deg}: {depth} vs {expected}"
                );
            }
            // single chamfer at convex corners = exact plane cut: removed ½ d² sin θ · L
            let removed = mesh_volume(&m) - b.out.signed_volume();
            let exact = 0.5 * d * d * theta.sin_det() * 40.0;
            assert!(
                (removed - exact).abs() < 1e-6,
                "{theta_deg}: {removed} vs {exact}"
            );
            for q in &b.out.vertices {
                assert!(inside_convex(&m, *q, 1e-9));
            }
        }
    }
    assert!((chamfer_distance(4.4, 0.0) - 2.2).abs() < 1e-12);
    assert!(chamfer_depth(4.4, 0.0).abs() < 1e-12);
    assert!((chamfer_depth(2.0, std::f64::consts::FRAC_PI_2) - 1.0).abs() < 1e-12);
}

/// A tetrahedron-shaped "house": a square pyramid with a dent gives a concave edge.
fn notched_prism() -> Mesh {
    // Prism over an L-shaped... simpler: a triangular prism with a concave V top.
    // Cross-section (x, z): (0,0) (20,0) (20,10) (10,4) (0,10); extruded along y 0..30.
    let sec = [
        (0.0, 0.0),
        (20.0, 0.0),
        (20.0, 10.0),
        (10.0, 4.0),
        (0.0, 10.0),
    ];
    let n = sec.len();
    let mut v = Vec::new();
    for &y in &[0.0, 30.0] {
        for &(x, z) in &sec {
            v.push(DVec3::new(x, y, z));
        }
    }
    let mut faces = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        faces.push([i, j, n + j]);
        faces.push([i, n + j, n + i]);
    }
    // caps: fan triangulation of the pentagon (convex fan from vertex 1 is valid: the
    // pentagon is star-shaped from the bottom vertices)
    let caps = [[0, 1, 3], [1, 2, 3], [0, 3, 4]];
    for c in caps {
        faces.push([c[0], c[2], c[1]]);
        faces.push([n + c[0], n + c[1], n + c[2]]);
    }
    orient_outward(make_mesh(v, faces))
}

#[test]
fn concave_edge_not_chamfered() {
    let m = notched_prism();
    assert!(m.is_closed());
    let concave: Vec<usize> = (0..m.edges.len())
        .filter(|&e| !m.is_convex(e) && m.bend_angle(e) > 0.1)
        .collect();
    assert_eq!(concave.len(), 1);
    let hinges = all_hinges(&m, 1.7);
    let b = run(&m, &hinges);
    check_strip_depths(&m, &b, &hinges);
    assert!(b.strips.iter().all(|&(e, _)| e != concave[0]));
    assert!(b.out.signed_volume() < mesh_volume(&m));
    // Only the concave edge as a hinge: the output is the input.
    let only = [SupportHinge {
        edge: concave[0],
        rigid_width: 4.4,
    }];
    let b = run(&m, &only);
    assert!(b.strips.is_empty());
    assert!((b.out.signed_volume() - mesh_volume(&m)).abs() < 1e-9);
}

/// 3×3 grid bent into a dome (normals up, or down when `flip`).
fn dome_grid(flip: bool) -> Mesh {
    let (v, mut faces) = crate::testmesh::cap_grid(15.0, 40.0, 60.0);
    if flip {
        for f in &mut faces {
            f.swap(1, 2);
        }
    }
    make_mesh(v, faces)
}

#[test]
fn open_octahedron_top_and_dome() {
    // top half of an octahedron: 4 faces, boundary square
    let r = 30.0;
    let v = vec![
        DVec3::new(r, 0.0, 0.0),
        DVec3::new(0.0, r, 0.0),
        DVec3::new(-r, 0.0, 0.0),
        DVec3::new(0.0, -r, 0.0),
        DVec3::new(0.0, 0.0, r),
    ];
    let faces = vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
    let m = make_mesh(v, faces);
    assert!(!m.is_closed());
    let hinges = all_hinges(&m, 1.7);
    assert_eq!(hinges.len(), 4);
    let b = run(&m, &hinges);
    check_strip_depths(&m, &b, &hinges);
    assert_eq!(b.strips.len(), 4);

    let m = dome_grid(false);
    for w in [1.7, 4.4] {
        let hinges = all_hinges(&m, w);
        let b = run(&m, &hinges);
        check_strip_depths(&m, &b, &hinges);
        assert!(!b.strips.is_empty());
    }
    // no hinges at all: plain shell
    let b = run(&m, &[]);
    assert!(b.strips.is_empty());
    assert!(b.out.signed_volume() > 0.0);
}

#[test]
fn too_deep_is_an_error() {
    let m = icosahedron(5.0);
    let err = build(&m, &all_hinges(&m, 4.4), &SupportOptions::default());
    match err {
        Err(SupportError::ChamferTooDeep {
            edge,
            needed_mm,
            available_mm,
        }) => {
            assert!(edge < m.edges.len());
            assert!(needed_mm > available_mm);
        }
        other => panic!("expected ChamferTooDeep, got {:?}", other.map(|_| ())),
    }
    let bad = build(
        &m,
        &[SupportHinge {
            edge: 999,
            rigid_width: 1.7,
        }],
        &SupportOptions::default(),
    );
    assert!(matches!(bad, Err(SupportError::InvalidHinge { .. })));
}

#[test]
fn deterministic() {
    let m = icosahedron(35.0);
    let h = all_hinges(&m, 1.7);
    let a = run(&m, &h).out;
    let b = run(&m, &h).out;
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.triangles, b.triangles);
}

/// Does segment pq properly cross triangle abc (away from its edges)?
fn seg_hits_tri(p: DVec3, q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> bool {
    let n = (b - a).cross(c - a);
    let scale = n.length();
    let dp = (p - a).dot(n) / scale;
    let dq = (q - a).dot(n) / scale;
    let eps = 1e-7;
    if (dp > -eps && dq > -eps) || (dp < eps && dq < eps) {
        return false; // both on one side (or touching the plane)
    }
    let x = p + (q - p) * (dp / (dp - dq));
    let inside = |u: DVec3, v: DVec3| (v - u).cross(x - u).dot(n) / scale > eps * (v - u).length();
    inside(a, b) && inside(b, c) && inside(c, a)
}

/// Pairs of vertex-disjoint triangles that intersect (brute force).
pub(super) fn self_intersections(m: &TriMesh) -> usize {
    let t = &m.triangles;
    let v = &m.vertices;
    let mut count = 0;
    for i in 0..t.len() {
        for j in i + 1..t.len() {
            if t[i].iter().any(|x| t[j].contains(x)) {
                continue;
            }
            let hit = |s: [usize; 3], r: [usize; 3]| {
                (0..3).any(|k| seg_hits_tri(v[s[k]], v[s[(k + 1) % 3]], v[r[0]], v[r[1]], v[r[2]]))
            };
            if hit(t[i], t[j]) || hit(t[j], t[i]) {
                count += 1;
            }
        }
    }
    count
}

#[test]
fn no_self_intersections() {
    let m = icosahedron(35.0);
    assert_eq!(self_intersections(&run(&m, &all_hinges(&m, 4.4)).out), 0);
    let m = cube(30.0);
    assert_eq!(self_intersections(&run(&m, &all_hinges(&m, 4.4)).out), 0);
    let m = notched_prism();
    assert_eq!(self_intersections(&run(&m, &all_hinges(&m, 1.7)).out), 0);
    // 4.4 mm is too wide for its 10 mm walls: a typed error, not a broken mesh
    assert!(matches!(
        build(&m, &all_hinges(&m, 4.4), &SupportOptions::default()),
        Err(SupportError::ChamferTooDeep { .. })
    ));
}

/// Icosahedron subdivided once (80 faces, valence 5 and 6), on a sphere of radius `r`.
fn geosphere(r: f64) -> Mesh {
    let ico = icosahedron(10.0);
    let mut v: Vec<DVec3> = ico.vertices.iter().map(|p| p.normalize() * r).collect();
    let mut mid = HashMap::new();
    let mut faces = Vec::new();
    for f in &ico.faces {
        let mut m = [0; 3];
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            m[k] = *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) / 2.0).normalize() * r);
                v.len() - 1
            });
        }
        faces.push([f[0], m[0], m[2]]);
        faces.push([m[0], f[1], m[1]]);
        faces.push([m[2], m[1], f[2]]);
        faces.push([m[0], m[1], m[2]]);
    }
    orient_outward(make_mesh(v, faces))
}

/// Random hinge subsets and widths on perturbed meshes: always a valid solid or a typed
/// error, never a broken mesh or a panic.
#[test]
fn randomized_subsets() {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut ok = 0;
    for round in 0..100 {
        let base = match round % 5 {
            0 => geosphere(40.0),
            1 => icosahedron(35.0),
            2 => cube(30.0),
            3 => dome_grid(false),
            _ => dome_grid(true),
        };
        let vertices = base
            .vertices
            .iter()
            .map(|p| *p + DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 2.0)
            .collect();
        let m = make_mesh(vertices, base.faces.clone());
        let p_hinge = rnd();
        let mut hinges = Vec::new();
        for e in 0..m.edges.len() {
            if rnd() < p_hinge {
                let rigid_width = if rnd() < 0.5 { 1.7 } else { 4.4 };
                hinges.push(SupportHinge {
                    edge: e,
                    rigid_width,
                });
            }
        }
        match build(&m, &hinges, &SupportOptions::default()) {
            Ok(b) => {
                b.out.check_closed_manifold().expect("closed manifold");
                check_strip_depths_tol(&m, &b, &hinges, MERGE_EPS);
                if m.is_closed() {
                    assert!(b.out.signed_volume() < mesh_volume(&m) + 1e-6);
                }
                assert_eq!(self_intersections(&b.out), 0, "round {round}");
                ok += 1;
            }
            Err(SupportError::ChamferTooDeep { .. }) => {}
            Err(e) => panic!("round {round}: {e}"),
        }
    }
    assert!(ok > 60, "only {ok} rounds built");
}

fn load_off(path: &str) -> Option<Mesh> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut tok = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(|l| l.split_whitespace())
        .map(str::to_string);
    assert_eq!(tok.next()?, "OFF");
    let nv: usize = tok.next()?.parse().ok()?;
    let nf: usize = tok.next()?.parse().ok()?;
    let _ne: usize = tok.next()?.parse().ok()?;
    let mut v = Vec::new();
    for _ in 0..nv {
        let x: f64 = tok.next()?.parse().ok()?;
        let y: f64 = tok.next()?.parse().ok()?;
        let z: f64 = tok.next()?.parse().ok()?;
        v.push(DVec3::new(x, y, z));
    }
    let mut faces = Vec::new();
    for _ in 0..nf {
        let k: usize = tok.next()?.parse().ok()?;
        let idx: Vec<usize> = (0..k).filter_map(|_| tok.next()?.parse().ok()).collect();
        for i in 1..k - 1 {
            faces.push([idx[0], idx[i], idx[i + 1]]);
        }
    }
    Some(orient_outward(make_mesh(v, faces)))
}

#[test]
fn shared_meshes() {
    let dir = "/work/shared/meshes";
    for (name, closed) in [
        ("icosa-020.off", true),
        ("star-024.off", true),
        ("sqtorus-048.off", false),
        ("dome-081.off", false),
    ] {
        let Some(m) = load_off(&format!("{dir}/{name}")) else {
            eprintln!("skipping {name}: not readable");
            continue;
        };
        assert_eq!(m.is_closed(), closed, "{name}");
        let hinges = all_hinges(&m, 1.7);
        let b = build(&m, &hinges, &SupportOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        b.out
            .check_closed_manifold()
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        // merged near-coincident points (float noise in the files) move corners < MERGE_EPS
        check_strip_depths_tol(&m, &b, &hinges, MERGE_EPS);
        let convex = hinges.iter().filter(|h| m.is_convex(h.edge)).count();
        eprintln!(
            "{name}: {} hinges ({convex} convex), {} strips, {} tris, volume {:.1} (input {:.1}), warnings {:?}",
            hinges.len(),
            b.strips.len(),
            b.out.triangles.len(),
            b.out.signed_volume(),
            mesh_volume(&m),
            b.warnings
        );
        if closed {
            assert!(b.out.signed_volume() < mesh_volume(&m));
        }
        assert_eq!(self_intersections(&b.out), 0, "{name} self-intersects");
        if !closed {
            // the other orientation turns concave hinges convex and vice versa
            let flipped = make_mesh(
                m.vertices.clone(),
                m.faces.iter().map(|f| [f[0], f[2], f[1]]).collect(),
            );
            let hinges = all_hinges(&flipped, 1.7);
            let b = build(&flipped, &hinges, &SupportOptions::default())
                .unwrap_or_else(|e| panic!("{name} flipped: {e}"));
            b.out
                .check_closed_manifold()
                .unwrap_or_else(|e| panic!("{name} flipped: {e}"));
            check_strip_depths_tol(&flipped, &b, &hinges, MERGE_EPS);
            eprintln!(
                "{name} flipped: {} strips, {} tris, {} self-intersections",
                b.strips.len(),
                b.out.triangles.len(),
                self_intersections(&b.out)
            );
            assert_eq!(
                self_intersections(&b.out),
                0,
                "{name} flipped self-intersects"
            );
        }
    }
}

/// The STL bytes hold every triangle: the 84-byte header and count, 50 bytes a facet, and
/// each facet's corners are the mesh's (rounded to f32). Writing them to disk is
/// `output`'s atomic write, tested there.
#[test]
fn stl_bytes_hold_every_triangle() {
    let m = icosahedron(35.0);
    let b = run(&m, &all_hinges(&m, 1.7));
    let bytes = super::stl::stl_bytes(&b.out, "test").unwrap();
    let n = b.out.triangles.len();
    assert_eq!(bytes.len(), 84 + 50 * n);
    assert_eq!(
        u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize,
        n
    );
    assert!(bytes.starts_with(b"pcbend support test"));
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    for (k, t) in b.out.triangles.iter().enumerate() {
        for (c, &v) in t.iter().enumerate() {
            let o = 84 + 50 * k + 12 * (c + 1);
            let p = b.out.vertices[v];
            assert_eq!(
                [f32_at(o), f32_at(o + 4), f32_at(o + 8)],
                [p.x as f32, p.y as f32, p.z as f32]
            );
        }
    }
    let mut bad = b.out.clone();
    bad.triangles.push([0, 1, bad.vertices.len()]);
    assert!(super::stl::stl_bytes(&bad, "x").is_err());
}

/// The checker on a tetrahedron: closed and outward passes; a missing triangle is a hole, a
/// flipped one uses an edge twice in one direction, all flipped is inside out.
#[test]
fn checker_finds_holes_flips_and_inside_out() {
    let tet = TriMesh {
        vertices: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
        triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    };
    tet.check_closed_manifold().unwrap();
    let mut hole = tet.clone();
    hole.triangles.pop();
    assert!(hole.check_closed_manifold().unwrap_err().contains("hole"));
    let mut flip = tet.clone();
    flip.triangles[1] = [0, 3, 1];
    assert!(
        flip.check_closed_manifold()
            .unwrap_err()
            .contains("used twice")
    );
    let mut out = tet.clone();
    for t in &mut out.triangles {
        t.swap(1, 2);
    }
    assert!(
        out.check_closed_manifold()
            .unwrap_err()
            .contains("inside out")
    );
}
