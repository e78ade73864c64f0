//! Self-intersection: two faces of the input that cross or touch anywhere but at the
//! vertices and the edge they share. Unfolding and folding assume an embedded surface; a
//! mesh whose faces pass through each other (scanned or hand-modelled meshes, swapped vertex
//! lines) would only be found much later, by the folded-slab proof, as if it were a bug.
//!
//! Broad phase: sweep and prune over the faces' bounding boxes along x (grown by the
//! tolerance, [`nearby_pairs`], shared with the proximity check), so the work is the number
//! of nearby pairs, not all pairs. Narrow phase: every
//! edge of each face against the other face (a crossing of two triangles always has an end
//! on an edge of one of them), with the coplanar case clipped in the plane; hits at a shared
//! vertex or along a shared edge do not count. Faces are processed in parallel; the pair
//! reported is the smallest (lower face, higher face), so the message is the same on any
//! thread count.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

/// Two faces (indices into the face list, `a < b`) that meet where they should not, and a
/// point they share.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    pub a: usize,
    pub b: usize,
    pub at: DVec3,
}

/// Relative tolerance: distances below `TOL × bounding-box diagonal` count as touching.
const TOL: f64 = 1e-9;

/// How far from a shared vertex (as a fraction of the smaller face's longest edge) two faces
/// must still meet to count as crossing; see `pair_crossing`.
const NEAR_VERTEX: f64 = 1e-3;

/// The first pair of faces of `faces` (over `vertices`) that cross or touch away from their
/// shared elements, or `None` for an embedded surface.
pub fn first_crossing(vertices: &[DVec3], faces: &[[usize; 3]]) -> Option<Crossing> {
    let tris: Vec<[DVec3; 3]> = faces.iter().map(|f| f.map(|i| vertices[i])).collect();
    let eps = TOL * diagonal(&tris).max(f64::MIN_POSITIVE);
    nearby_pairs(&tris, eps)
        .into_par_iter()
        .filter_map(|(a, b)| {
            pair_crossing(faces[a], tris[a], faces[b], tris[b], eps).map(|at| Crossing { a, b, at })
        })
        .min_by(|x, y| (x.a, x.b).cmp(&(y.a, y.b)))
}

/// The diagonal of the triangles' bounding box.
pub(crate) fn diagonal(tris: &[[DVec3; 3]]) -> f64 {
    let (lo, hi) = tris.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    (hi - lo).length()
}

/// Every pair `(a, b)`, `a < b`, of triangles whose bounding boxes, each grown by `grow`,
/// overlap: sweep and prune along x, so the work is the number of nearby pairs, not all
/// pairs. Sorted, so what is made of them does not depend on the thread count.
pub(crate) fn nearby_pairs(tris: &[[DVec3; 3]], grow: f64) -> Vec<(usize, usize)> {
    let boxes: Vec<(DVec3, DVec3)> = tris
        .iter()
        .map(|t| {
            let lo = t[0].min(t[1]).min(t[2]) - DVec3::splat(grow);
            let hi = t[0].max(t[1]).max(t[2]) + DVec3::splat(grow);
            (lo, hi)
        })
        .collect();
    let mut order: Vec<usize> = (0..tris.len()).collect();
    order.sort_by(|&i, &j| boxes[i].0.x.total_cmp(&boxes[j].0.x).then(i.cmp(&j)));
    let mut pairs: Vec<(usize, usize)> = (0..order.len())
        .into_par_iter()
        .flat_map_iter(|k| {
            let i = order[k];
            let boxes = &boxes;
            order[k + 1..]
                .iter()
                .take_while(move |&&j| boxes[j].0.x <= boxes[i].1.x)
                .filter(move |&&j| {
                    boxes[i].0.cmple(boxes[j].1).all() && boxes[j].0.cmple(boxes[i].1).all()
                })
                .map(move |&j| (i.min(j), i.max(j)))
        })
        .collect();
    pairs.sort_unstable();
    pairs
}

/// Where faces `fa` and `fb` (vertex indices, with their points `ta`, `tb`) meet away from
/// what they share, if they do.
fn pair_crossing(
    fa: [usize; 3],
    ta: [DVec3; 3],
    fb: [usize; 3],
    tb: [DVec3; 3],
    eps: f64,
) -> Option<DVec3> {
    let shared = shared_points(fa, ta, fb);
    if shared.len() == 2 {
        return folded_onto(fa, ta, fb, tb, &shared, eps);
    }
    // Faces that share a vertex meet in a segment from it. Count it only when it runs
    // farther than a thousandth of the smaller face (`NEAR_VERTEX`): two faces whose edges
    // leave the vertex along almost the same line (a vertex a hair off its neighbour's edge)
    // touch for microns there, which the stages after this never notice, while faces that
    // really pass through each other cross over a good part of their size.
    let size = |t: [DVec3; 3]| {
        t[0].distance(t[1])
            .max(t[1].distance(t[2]))
            .max(t[2].distance(t[0]))
    };
    let near = (NEAR_VERTEX * size(ta).min(size(tb))).max(eps);
    let away = |p: DVec3| shared.iter().all(|&s| (p - s).length() > near);
    let edges = |t: [DVec3; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    for (tri, other) in [(ta, tb), (tb, ta)] {
        for (p, q) in edges(tri) {
            for hit in segment_triangle(p, q, other, eps).into_iter().flatten() {
                if away(hit) {
                    return Some(hit);
                }
            }
        }
    }
    None
}

/// The points of face `fa` (vertex indices, points `ta`) that face `fb` has too.
fn shared_points(fa: [usize; 3], ta: [DVec3; 3], fb: [usize; 3]) -> Vec<DVec3> {
    (0..3)
        .filter(|&i| fb.contains(&fa[i]))
        .map(|i| ta[i])
        .collect()
}

/// Two faces sharing an edge meet elsewhere only when one is folded flat onto the other:
/// its third vertex in the other's plane, on the same side of the shared edge.
fn folded_onto(
    fa: [usize; 3],
    ta: [DVec3; 3],
    fb: [usize; 3],
    tb: [DVec3; 3],
    shared: &[DVec3],
    eps: f64,
) -> Option<DVec3> {
    let apex = |f: [usize; 3], t: [DVec3; 3], other: [usize; 3]| {
        (0..3).find(|&i| !other.contains(&f[i])).map(|i| t[i])
    };
    let (a, b) = (apex(fa, ta, fb)?, apex(fb, tb, fa)?);
    let (u, v) = (shared[0], shared[1]);
    let n = (ta[1] - ta[0]).cross(ta[2] - ta[0]).normalize_or_zero();
    if (b - u).dot(n).abs() > eps {
        return None;
    }
    let axis = (v - u).normalize_or_zero();
    let side = |p: DVec3| {
        let r = p - u;
        r - axis * r.dot(axis)
    };
    (side(a).dot(side(b)) > 0.0).then(|| (a + b + u + v) / 4.0)
}

/// Where segment `p`–`q` meets triangle `tri`: one point when it passes through the plane,
/// the two ends of the overlap when it lies in the plane, nothing when they do not meet.
fn segment_triangle(p: DVec3, q: DVec3, tri: [DVec3; 3], eps: f64) -> [Option<DVec3>; 2] {
    let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    let nl = n.length();
    if nl == 0.0 {
        return [None, None];
    }
    let n = n / nl;
    let (dp, dq) = ((p - tri[0]).dot(n), (q - tri[0]).dot(n));
    if dp.abs() <= eps && dq.abs() <= eps {
        return coplanar_overlap(p, q, tri, n, eps);
    }
    if (dp > eps && dq > eps) || (dp < -eps && dq < -eps) {
        return [None, None];
    }
    let x = if (dp - dq).abs() <= f64::MIN_POSITIVE {
        p
    } else {
        p + (q - p) * (dp / (dp - dq)).clamp(0.0, 1.0)
    };
    let inside = (0..3).all(|i| {
        let (a, b) = (tri[i], tri[(i + 1) % 3]);
        (b - a).cross(x - a).dot(n) >= -eps * (b - a).length()
    });
    [inside.then_some(x), None]
}

/// The part of segment `p`–`q` (in the plane of `tri`, normal `n`) inside `tri`: its two ends.
fn coplanar_overlap(p: DVec3, q: DVec3, tri: [DVec3; 3], n: DVec3, eps: f64) -> [Option<DVec3>; 2] {
    let u = (tri[1] - tri[0]).normalize();
    let w = n.cross(u);
    let flat = |x: DVec3| DVec2::new((x - tri[0]).dot(u), (x - tri[0]).dot(w));
    let (p2, q2) = (flat(p), flat(q));
    let t2 = tri.map(flat);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for i in 0..3 {
        let (a, b) = (t2[i], t2[(i + 1) % 3]);
        let e = b - a;
        let len = e.length();
        // Signed distance inside the edge (positive inside a counter-clockwise triangle).
        let side = |x: DVec2| (e.perp_dot(x - a)) / len + eps;
        let (sp, sq) = (side(p2), side(q2));
        if sp < 0.0 && sq < 0.0 {
            return [None, None];
        }
        if sp < 0.0 {
            t0 = t0.max(sp / (sp - sq));
        } else if sq < 0.0 {
            t1 = t1.min(sp / (sp - sq));
        }
    }
    if t0 > t1 {
        return [None, None];
    }
    [Some(p + (q - p) * t0), Some(p + (q - p) * t1)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh::icosahedron;

    #[test]
    fn embedded_solids_have_no_crossing() {
        let m = icosahedron(35.0);
        assert_eq!(first_crossing(&m.vertices, &m.faces), None);
    }

    /// Swapping the positions of any two vertices of the icosahedron (66 pairs: neighbours,
    /// second neighbours and antipodes) pulls the faces around each through the solid, while
    /// a mirror image of the whole solid (every vertex negated) stays embedded.
    #[test]
    fn every_vertex_swap_crosses_a_mirror_does_not() {
        let m = icosahedron(35.0);
        let mirror: Vec<DVec3> = m.vertices.iter().map(|&p| -p).collect();
        assert_eq!(first_crossing(&mirror, &m.faces), None);
        let n = m.vertices.len();
        for i in 0..n {
            for j in i + 1..n {
                let mut v = m.vertices.clone();
                v.swap(i, j);
                let c = first_crossing(&v, &m.faces).unwrap_or_else(|| panic!("swap {i}<->{j}"));
                assert!(c.a < c.b);
                let touches = |f: usize| m.faces[f].contains(&i) || m.faces[f].contains(&j);
                assert!(touches(c.a) || touches(c.b), "swap {i}<->{j}: {c:?}");
            }
        }
    }

    #[test]
    fn two_triangles_crossing_touching_and_apart() {
        let faces = [[0, 1, 2], [3, 4, 5]];
        let a = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let pierce = [
            DVec3::new(0.2, 0.2, -1.0),
            DVec3::new(0.2, 0.2, 1.0),
            DVec3::new(2.0, 2.0, 0.0),
        ];
        let apart = pierce.map(|p| p + DVec3::new(0.0, 0.0, 5.0));
        // A corner of the second face on the first face's edge: a touch is a crossing.
        let touch = [
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.5, -1.0, 1.0),
            DVec3::new(0.5, -1.0, -1.0),
        ];
        let coplanar = [
            DVec3::new(0.1, 0.1, 0.0),
            DVec3::new(2.0, 0.1, 0.0),
            DVec3::new(0.1, 2.0, 0.0),
        ];
        for (b, want) in [
            (pierce, true),
            (apart, false),
            (touch, true),
            (coplanar, true),
        ] {
            let v: Vec<DVec3> = a.iter().chain(&b).copied().collect();
            assert_eq!(first_crossing(&v, &faces).is_some(), want, "{b:?}");
        }
    }

    #[test]
    fn shared_edge_folded_flat_is_a_crossing() {
        let faces = [[0, 1, 2], [1, 0, 3]];
        let base = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let open = DVec3::new(0.3, -1.0, 0.2);
        let folded = DVec3::new(0.3, 0.5, 0.0);
        for (apex, want) in [(open, false), (folded, true)] {
            let v: Vec<DVec3> = base.iter().copied().chain([apex]).collect();
            assert_eq!(first_crossing(&v, &faces).is_some(), want, "{apex}");
        }
    }

    #[test]
    fn shared_vertex_touch_is_not_a_crossing_but_a_pass_through_is() {
        let faces = [[0, 1, 2], [0, 3, 4]];
        let a = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let fan = [DVec3::new(-1.0, 0.0, 0.5), DVec3::new(0.0, -1.0, 0.5)];
        let through = [DVec3::new(0.5, 0.2, -1.0), DVec3::new(0.5, 0.2, 1.0)];
        for (b, want) in [(fan, false), (through, true)] {
            let v: Vec<DVec3> = a.iter().chain(&b).copied().collect();
            assert_eq!(first_crossing(&v, &faces).is_some(), want, "{b:?}");
        }
    }
}
