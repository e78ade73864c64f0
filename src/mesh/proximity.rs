//! Proximity: faces that do not meet but lie closer than their folded boards need. Each face
//! gets a board on its outside (the support is inside), so where two faces' outsides look at
//! each other across a gap (a cleft, a spike beside a spike, the inside of a handle) both
//! boards and the parts standing on them must fit in it. The fold-back slab check looks
//! only at faces that share a vertex (the hinges' neighbourhoods); this check covers every
//! other pair, before any work is done, and says how far to scale.
//!
//! Broad phase: [`super::intersect::nearby_pairs`] with every box grown by half the gap
//! needed. Narrow phase: the two faces' boards as prisms (the face extruded outward by a
//! board and its parts) tested for overlap by separating axes; the message gives the exact
//! distance between the two triangles (none crosses: the self-intersection check ran
//! first), from the 6 vertex-to-triangle and 9 edge-to-edge distances.

use glam::DVec3;
use rayon::prelude::*;

use super::Mesh;
use super::intersect::nearby_pairs;

/// Two faces (`a < b`) whose boards collide, `gap` mm apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Near {
    pub a: usize,
    pub b: usize,
    pub gap: f64,
}

/// The closest pair of faces that share no vertex and whose boards collide: each face's
/// board with its parts is taken as the face extruded outward by `need / 2` (a prism), and
/// two prisms that overlap leave no room. None when every pair has room. The closest
/// colliding pair is reported with the faces' distance (ties to the lower indices), the same
/// on any thread count.
///
/// Faces a few faces apart on a gently concave surface lie close and lean toward each other,
/// but their prisms stay apart unless the surface bends sharper than the boards are thick;
/// that is why the prisms are tested, not the faces' distance.
pub fn closest_facing(mesh: &Mesh, need: f64) -> Option<Near> {
    let tris: Vec<[DVec3; 3]> = (0..mesh.faces.len()).map(|f| mesh.face_points(f)).collect();
    let h = need / 2.0;
    let prism = |f: usize| {
        let up = mesh.face_normal(f) * h;
        [0, 1, 2, 3, 4, 5].map(|k| tris[f][k % 3] + if k < 3 { DVec3::ZERO } else { up })
    };
    nearby_pairs(&tris, h)
        .into_par_iter()
        .filter(|&(a, b)| !mesh.faces[a].iter().any(|v| mesh.faces[b].contains(v)))
        .filter(|&(a, b)| prisms_overlap(&prism(a), &prism(b), h * 1e-9))
        .map(|(a, b)| Near {
            a,
            b,
            gap: triangle_distance(tris[a], tris[b]).0,
        })
        .min_by(|x, y| x.gap.total_cmp(&y.gap).then((x.a, x.b).cmp(&(y.a, y.b))))
}

/// Do two triangular prisms (corners 0-2 the base, 3-5 the top) overlap by more than `eps`?
/// Separating-axis test: convex solids are apart exactly when their projections on one of
/// the face normals or edge-pair cross products are.
fn prisms_overlap(p: &[DVec3; 6], q: &[DVec3; 6], eps: f64) -> bool {
    let dirs = |c: &[DVec3; 6]| [c[1] - c[0], c[2] - c[1], c[0] - c[2], c[3] - c[0]];
    let (dp, dq) = (dirs(p), dirs(q));
    let mut axes: Vec<DVec3> = Vec::with_capacity(26);
    for d in [&dp, &dq] {
        axes.push(d[0].cross(d[1]));
        axes.extend((0..3).map(|i| d[i].cross(d[3])));
    }
    axes.extend(dp.iter().flat_map(|&a| dq.iter().map(move |&b| a.cross(b))));
    let span = |c: &[DVec3; 6], n: DVec3| {
        c.iter()
            .map(|v| v.dot(n))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    };
    axes.iter().all(|&n| {
        let len = n.length();
        if len < 1e-12 {
            return true; // parallel edges: no axis here
        }
        let n = n / len;
        let ((a0, a1), (b0, b1)) = (span(p, n), span(q, n));
        a1 - b0 > eps && b1 - a0 > eps
    })
}

/// Distance between two triangles that do not cross, and the closest points (on `s`, on `t`).
fn triangle_distance(s: [DVec3; 3], t: [DVec3; 3]) -> (f64, DVec3, DVec3) {
    let mut best = (f64::INFINITY, s[0], t[0]);
    let mut keep = |p: DVec3, q: DVec3| {
        let d = p.distance(q);
        if d < best.0 {
            best = (d, p, q);
        }
    };
    for &p in &s {
        keep(p, closest_on_triangle(p, t));
    }
    for &q in &t {
        keep(closest_on_triangle(q, s), q);
    }
    for i in 0..3 {
        for j in 0..3 {
            let (p, q) = closest_segments(s[i], s[(i + 1) % 3], t[j], t[(j + 1) % 3]);
            keep(p, q);
        }
    }
    best
}

/// The point of triangle `t` closest to `p`.
fn closest_on_triangle(p: DVec3, t: [DVec3; 3]) -> DVec3 {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    if n.length_squared() > 0.0 {
        let q = p - n * ((p - t[0]).dot(n) / n.length_squared());
        let inside = (0..3).all(|i| (t[(i + 1) % 3] - t[i]).cross(q - t[i]).dot(n) >= 0.0);
        if inside {
            return q;
        }
    }
    (0..3)
        .map(|i| closest_on_segment(p, t[i], t[(i + 1) % 3]))
        .min_by(|a, b| a.distance(p).total_cmp(&b.distance(p)))
        .unwrap_or(t[0])
}

fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    a + d * t
}

/// The closest points of segments `p1`–`q1` and `p2`–`q2` (clamped parameters, the
/// standard two-step solution; degenerate segments are points).
fn closest_segments(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> (DVec3, DVec3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let tiny = f64::MIN_POSITIVE;
    let (s, t) = if a <= tiny && e <= tiny {
        (0.0, 0.0)
    } else if a <= tiny {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= tiny {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let den = a * e - b * b;
            let mut s = if den > tiny {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh::{icosahedron, twice};

    #[test]
    fn distances_of_simple_pairs() {
        let base = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let above = base.map(|p| p + DVec3::new(0.1, 0.1, 2.0));
        assert!((triangle_distance(base, above).0 - 2.0).abs() < 1e-12);
        // crossed edges, 1 apart
        let (p, q) = closest_segments(
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, -1.0, 1.0),
            DVec3::new(0.0, 1.0, 1.0),
        );
        assert!(p.distance(DVec3::ZERO) < 1e-12 && q.distance(DVec3::Z) < 1e-12);
        // edge to edge beats every vertex: two triangles meeting edge-on across a gap
        let s = [
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, -1.0),
        ];
        let t = [
            DVec3::new(0.0, -1.0, 0.5),
            DVec3::new(0.0, 1.0, 0.5),
            DVec3::new(0.0, 0.0, 1.5),
        ];
        assert!((triangle_distance(s, t).0 - 0.5).abs() < 1e-12);
    }

    /// A convex solid's boards never collide; two icosahedra side by side, 1 mm apart at
    /// their nearest edges, collide when each board needs more than half of that, and the
    /// closest pair is reported with its gap. A smooth concave surface (the inside of a
    /// torus, faces 2.5 mm wide around a 40 mm hole) has near faces leaning together whose
    /// boards still fit.
    #[test]
    fn facing_faces_across_a_gap() {
        let ico = icosahedron(35.0);
        assert_eq!(closest_facing(&ico, 50.0), None);
        let r = ico
            .vertices
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        // two copies 1 mm apart at their nearest vertices, as one (two-part) mesh
        let two = twice((ico.vertices.clone(), ico.faces.clone()), 2.0 * r + 1.0);
        let near = closest_facing(&two, 2.0).expect("the copies face each other 1 mm apart");
        assert!((near.gap - 1.0).abs() < 1e-9, "{near:?}");
        assert!(near.a < 20 && near.b >= 20);
        assert_eq!(closest_facing(&two, 0.99), None);
        let torus = crate::testmesh::torus(60.0, 20.0, 100, 50);
        assert_eq!(closest_facing(&torus, 3.0), None);
    }
}
