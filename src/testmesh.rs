//! Test meshes shared by the unit tests (`crate::testmesh`), the integration tests
//! (`pcbend::testmesh`, through `tests/common/meshgen.rs`) and the benches: the platonic
//! solids as raw tables (for tests of the loader and validator, which must see the input
//! before validation) and as validated [`Mesh`]es, plus generated shapes (noisy icospheres,
//! a torus, an open tube, a stellated octahedron).
//!
//! Every table is outward-facing (counter-clockwise seen from outside), in millimetres.
//! Not part of the public API: hidden from the docs, may change with the tests.

use crate::fmath::Det as _;
use glam::DVec3;

use crate::mesh::{Mesh, from_polygons};

/// A vertex table and triangles, before validation.
pub type Table = (Vec<DVec3>, Vec<[usize; 3]>);

/// The polygons of a triangle list, as [`from_polygons`] takes them.
pub fn polygons<const N: usize>(faces: &[[usize; N]]) -> Vec<Vec<usize>> {
    faces.iter().map(|f| f.to_vec()).collect()
}

/// Validates a table (panics on an invalid one: test meshes are valid).
pub fn mesh(vertices: Vec<DVec3>, faces: &[[usize; 3]]) -> Mesh {
    from_polygons(vertices, polygons(faces))
        .expect("test mesh validates")
        .mesh
}

/// Two copies of a table, the second moved `dx` mm along x: a mesh of two pieces.
pub fn twice(table: Table, dx: f64) -> Mesh {
    let (mut v, mut f) = table;
    let n = v.len();
    v.extend_from_within(..);
    for p in &mut v[n..] {
        *p += DVec3::X * dx;
    }
    let m = f.len();
    f.extend_from_within(..);
    for t in &mut f[m..] {
        *t = t.map(|k| k + n);
    }
    mesh(v, &f)
}

/// An open cap: a 4 × 4-vertex height field `step` mm apart centred on the z axis, bent
/// down from `top` as `z = top − (x² + y²) / fall`, 18 triangles facing up.
pub fn cap_grid(step: f64, top: f64, fall: f64) -> Table {
    let mut v = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            let x = (i as f64 - 1.5) * step;
            let y = (j as f64 - 1.5) * step;
            v.push(DVec3::new(x, y, top - (x * x + y * y) / fall));
        }
    }
    let mut faces = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let a = j * 4 + i;
            faces.push([a, a + 1, a + 5]);
            faces.push([a, a + 5, a + 4]);
        }
    }
    (v, faces)
}

/// The corner tetrahedron: origin and the three unit points of the axes times 10 mm (three
/// right angles at the origin, one equilateral face).
pub fn corner_tetrahedron() -> Table {
    (
        vec![
            DVec3::new(0., 0., 0.),
            DVec3::new(10., 0., 0.),
            DVec3::new(0., 10., 0.),
            DVec3::new(0., 0., 10.),
        ],
        vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    )
}

/// Regular tetrahedron with edges of `edge` mm centred on the origin (the vertices and faces
/// of `examples/tetrahedron-40mm.off`).
pub fn regular_tetrahedron_table(edge: f64) -> Table {
    let s = edge / (2.0 * 2f64.sqrt());
    (
        vec![
            DVec3::new(s, s, s),
            DVec3::new(s, -s, -s),
            DVec3::new(-s, s, -s),
            DVec3::new(-s, -s, s),
        ],
        vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    )
}

/// [`regular_tetrahedron_table`], validated.
pub fn regular_tetrahedron(edge: f64) -> Mesh {
    let (v, f) = regular_tetrahedron_table(edge);
    mesh(v, &f)
}

/// Regular icosahedron with edges of `edge` mm centred on the origin: the twelve points
/// (0, ±1, ±φ) and their cyclic permutations, scaled.
pub fn icosahedron_table(edge: f64) -> Table {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let s = edge / 2.0;
    let v = [
        (-1.0, p, 0.0),
        (1.0, p, 0.0),
        (-1.0, -p, 0.0),
        (1.0, -p, 0.0),
        (0.0, -1.0, p),
        (0.0, 1.0, p),
        (0.0, -1.0, -p),
        (0.0, 1.0, -p),
        (p, 0.0, -1.0),
        (p, 0.0, 1.0),
        (-p, 0.0, -1.0),
        (-p, 0.0, 1.0),
    ]
    .map(|(x, y, z)| DVec3::new(x, y, z) * s)
    .to_vec();
    let f = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (v, f)
}

/// [`icosahedron_table`], validated.
pub fn icosahedron(edge: f64) -> Mesh {
    let (v, f) = icosahedron_table(edge);
    mesh(v, &f)
}

/// Axis-aligned cube `[0, s]³` as six quads: vertex `i` is `(i & 1, i >> 1 & 1, i >> 2 & 1)·s`.
pub fn cube_quads(s: f64) -> (Vec<DVec3>, Vec<[usize; 4]>) {
    let v = (0..8)
        .map(|i| {
            DVec3::new(
                (i & 1) as f64 * s,
                ((i >> 1) & 1) as f64 * s,
                ((i >> 2) & 1) as f64 * s,
            )
        })
        .collect();
    let quads = vec![
        [0, 2, 3, 1], // z = 0
        [4, 5, 7, 6], // z = s
        [0, 1, 5, 4], // y = 0
        [2, 6, 7, 3], // y = s
        [0, 4, 6, 2], // x = 0
        [1, 3, 7, 5], // x = s
    ];
    (v, quads)
}

/// [`cube_quads`] with each quad split along its diagonal from its first corner (12 faces).
pub fn cube_table(s: f64) -> Table {
    let (v, quads) = cube_quads(s);
    let f = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (v, f)
}

/// [`cube_table`], validated.
pub fn cube(s: f64) -> Mesh {
    let (v, f) = cube_table(s);
    mesh(v, &f)
}

/// Icosphere of `radius` mm, `subdiv` loop subdivisions, radial noise of ±`noise` (relative)
/// from a simple deterministic hash of `seed`.
pub fn icosphere(radius: f64, subdiv: usize, noise: f64, seed: u64) -> Mesh {
    let (mut v, mut f) = icosahedron_table(2.0);
    for _ in 0..subdiv {
        let mut mid = std::collections::HashMap::new();
        let mut nf = Vec::new();
        for t in &f {
            let mut m = [0usize; 3];
            for k in 0..3 {
                let (a, b) = (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]));
                m[k] = *mid.entry((a, b)).or_insert_with(|| {
                    v.push((v[a] + v[b]) / 2.0);
                    v.len() - 1
                });
            }
            nf.push([t[0], m[0], m[2]]);
            nf.push([t[1], m[1], m[0]]);
            nf.push([t[2], m[2], m[1]]);
            nf.push([m[0], m[1], m[2]]);
        }
        f = nf;
    }
    let mut h = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut rnd = || {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        (h >> 11) as f64 / (1u64 << 53) as f64
    };
    let v: Vec<DVec3> = v
        .iter()
        .map(|p| p.normalize() * radius * (1.0 + noise * (2.0 * rnd() - 1.0)))
        .collect();
    mesh(v, &f)
}

/// Torus with `n` × `m` quads split into triangles.
pub fn torus(big: f64, small: f64, n: usize, m: usize) -> Mesh {
    let mut v = Vec::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        for j in 0..m {
            let b = std::f64::consts::TAU * j as f64 / m as f64;
            let r = big + small * b.cos_det();
            v.push(DVec3::new(
                r * a.cos_det(),
                r * a.sin_det(),
                small * b.sin_det(),
            ));
        }
    }
    let id = |i: usize, j: usize| (i % n) * m + (j % m);
    let mut f = Vec::new();
    for i in 0..n {
        for j in 0..m {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    mesh(v, &f)
}

/// An open tube (cylinder without caps): `n` around, `rows` high.
pub fn tube(radius: f64, height: f64, n: usize, rows: usize) -> Mesh {
    let mut v = Vec::new();
    for r in 0..=rows {
        for i in 0..n {
            let a = std::f64::consts::TAU * (i as f64 + 0.5 * (r % 2) as f64) / n as f64;
            v.push(DVec3::new(
                radius * a.cos_det(),
                radius * a.sin_det(),
                height * r as f64 / rows as f64,
            ));
        }
    }
    let id = |r: usize, i: usize| r * n + (i % n);
    let mut f = Vec::new();
    for r in 0..rows {
        for i in 0..n {
            if r % 2 == 0 {
                f.push([id(r, i), id(r, i + 1), id(r + 1, i)]);
                f.push([id(r, i + 1), id(r + 1, i + 1), id(r + 1, i)]);
            } else {
                f.push([id(r, i), id(r, i + 1), id(r + 1, i + 1)]);
                f.push([id(r, i), id(r + 1, i + 1), id(r + 1, i)]);
            }
        }
    }
    mesh(v, &f)
}

/// A stellated octahedron (the paper's star-024 has this shape): every face of an octahedron
/// of `radius` carries a three-sided spike whose tip stands `spike` mm above the face
/// centre. The octahedron's edges become concave valleys; taller spikes make them sharper.
pub fn star(radius: f64, spike: f64) -> Mesh {
    let mut v = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ]
    .map(|p| p * radius)
    .to_vec();
    let mut f = Vec::new();
    for (a, b, c) in [
        (0, 2, 4),
        (2, 1, 4),
        (1, 3, 4),
        (3, 0, 4),
        (2, 0, 5),
        (1, 2, 5),
        (3, 1, 5),
        (0, 3, 5),
    ] {
        let (pa, pb, pc) = (v[a], v[b], v[c]);
        let n = (pb - pa).cross(pc - pa).normalize();
        v.push((pa + pb + pc) / 3.0 + n * spike);
        let tip = v.len() - 1;
        f.push([a, b, tip]);
        f.push([b, c, tip]);
        f.push([c, a, tip]);
    }
    mesh(v, &f)
}

#[cfg(feature = "cli")]
/// Deterministic synthetic map: a 40 mm cube, each side split into `k`×`k` quads (2 triangles
/// each), with `n` LEDs scattered over the faces (LCG), chain order = generation order.
pub fn synthetic_led_map(n: usize, k: usize) -> crate::light::LedMap {
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut index: std::collections::HashMap<[i64; 3], usize> = std::collections::HashMap::new();
    let mut faces = Vec::new();
    let mut vid = |p: [f64; 3]| {
        let key = p.map(|v| (v * 1000.0).round() as i64);
        *index.entry(key).or_insert_with(|| {
            vertices.push(p);
            vertices.len() - 1
        })
    };
    let axes: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
        ([1., 0., 0.], [0., 1., 0.], [0., 0., 1.]),
        ([-1., 0., 0.], [0., 0., 1.], [0., 1., 0.]),
        ([0., 1., 0.], [0., 0., 1.], [1., 0., 0.]),
        ([0., -1., 0.], [1., 0., 0.], [0., 0., 1.]),
        ([0., 0., 1.], [1., 0., 0.], [0., 1., 0.]),
        ([0., 0., -1.], [0., 1., 0.], [1., 0., 0.]),
    ];
    for (n_, u, v) in axes {
        let p = |i: usize, j: usize| -> [f64; 3] {
            let (a, b) = (
                i as f64 / k as f64 * 2.0 - 1.0,
                j as f64 / k as f64 * 2.0 - 1.0,
            );
            [0, 1, 2].map(|c| 20.0 * (n_[c] + a * u[c] + b * v[c]))
        };
        for i in 0..k {
            for j in 0..k {
                let (a, b, c, d) = (
                    vid(p(i, j)),
                    vid(p(i + 1, j)),
                    vid(p(i + 1, j + 1)),
                    vid(p(i, j + 1)),
                );
                faces.push([a, b, c]);
                faces.push([a, c, d]);
            }
        }
    }
    let mesh = crate::light::MapMesh {
        vertices,
        faces,
        normals: vec![],
    };
    let mut tmp = crate::light::LedMap::from_parts(vec![], mesh, "GRB".into()).unwrap();
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 33) as f32 / (1u64 << 31) as f32
    };
    let mut leds = Vec::new();
    for i in 0..n {
        let f = (rnd() * tmp.mesh.faces.len() as f32) as usize % tmp.mesh.faces.len();
        let (mut a, mut b) = (rnd(), rnd());
        if a + b > 1.0 {
            a = 1.0 - a;
            b = 1.0 - b;
        }
        let [p0, p1, p2] = tmp.mesh.faces[f].map(|v| glam::DVec3::from(tmp.mesh.vertices[v]));
        let p = p0 + (p1 - p0) * a as f64 + (p2 - p0) * b as f64;
        leds.push(crate::light::MapLed {
            index: i,
            reference: format!("D{}", i + 1),
            patch: 0,
            face: f,
            position: p.to_array(),
            normal: tmp.mesh.normals[f],
            ..Default::default()
        });
    }
    tmp.leds = leds;
    tmp
}

/// A mesh unfolded, planned and solved with the default options and rules: what the unit
/// tests of the circuit stages start from.
#[cfg(test)]
pub(crate) struct Solved {
    pub mesh: Mesh,
    pub sheet: crate::unfold::Sheet,
    pub rules: crate::rules::DesignRules,
    pub hinge: crate::hinge::HingeSpec,
    pub module: crate::circuit::module::Module,
    pub connector: crate::circuit::module::Module,
    pub tasks: Vec<crate::circuit::chain::FaceTask>,
    pub layouts: Vec<crate::circuit::solve::FaceLayout>,
}

#[cfg(test)]
pub(crate) fn solved(mesh: Mesh, module: &str, rules: crate::rules::DesignRules) -> Solved {
    use crate::circuit::{chain, module as m, solve};
    let hinge = crate::hinge::HingeSpec::default();
    let (sheet, _) = crate::unfold::unfold(&mesh, &crate::unfold::UnfoldOptions::default(), &rules)
        .expect("unfolds");
    let module = m::builtin(module).expect("built-in module");
    let connector = m::builtin("connector").expect("connector");
    let tasks = chain::plan(
        &sheet,
        &hinge,
        &rules,
        &mesh.face_edges,
        &Default::default(),
    );
    let opts = solve::SolveOptions::default();
    let layouts = (tasks.iter())
        .map(|t| solve::layout_face(t, &module, &connector, &opts, &rules).expect("solves"))
        .collect();
    Solved {
        mesh,
        sheet,
        rules,
        hinge,
        module,
        connector,
        tasks,
        layouts,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signed_volume(v: &[DVec3], f: &[[usize; 3]]) -> f64 {
        f.iter()
            .map(|&[a, b, c]| v[a].dot(v[b].cross(v[c])) / 6.0)
            .sum()
    }

    /// Every table is outward-facing and the solid it claims to be: the validator would
    /// repair an inside-out table silently in `mesh`, so check the raw tables.
    #[test]
    fn tables_are_outward_and_have_their_volumes() {
        let (v, f) = corner_tetrahedron();
        assert!((signed_volume(&v, &f) - 1000.0 / 6.0).abs() < 1e-9);
        let e: f64 = 40.0;
        let (v, f) = regular_tetrahedron_table(e);
        assert!((signed_volume(&v, &f) - e.powi(3) / (6.0 * 2f64.sqrt())).abs() < 1e-6);
        let (v, f) = icosahedron_table(e);
        let ico = 5.0 / 12.0 * (3.0 + 5f64.sqrt()) * e.powi(3);
        assert!((signed_volume(&v, &f) - ico).abs() < 1e-6 * ico);
        let (v, f) = cube_table(e);
        assert!((signed_volume(&v, &f) - e.powi(3)).abs() < 1e-6);
        for (v, f) in [regular_tetrahedron_table(e), icosahedron_table(e)] {
            for &[a, b, c] in &f {
                for (p, q) in [(a, b), (b, c), (c, a)] {
                    assert!(((v[p] - v[q]).length() - e).abs() < 1e-9);
                }
            }
        }
        for m in [regular_tetrahedron(e), icosahedron(e), cube(e)] {
            assert!(m.is_closed());
        }
    }
}
