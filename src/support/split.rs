//! Cutting a closed support solid by a plane into the closed pieces on either side (the
//! printer-bed parts of [`super::parts`]).
//!
//! No vertex may lie on the plane (the caller moves the plane off them by at least
//! [`GAP`]), so every triangle is either on one side or crossed by the plane through two of
//! its edges: it becomes one triangle on its lone vertex's side and two on the other, the
//! crossing points shared by the edge's two triangles. The crossing segments chain into closed
//! loops, and each side's cut face (its *cap*) is the region an odd number of loops enclose,
//! triangulated with those loops as constraints — so a hollow support's cut is a ring, and a
//! pocket's channel that the plane crosses stays open. Every triangle carries the cap it
//! belongs to, so a later step can find a cap again (to cut pin holes and part numbers into
//! it) even after a second cut has trimmed it.

use std::collections::BTreeMap;

use glam::DVec3;

use super::TriMesh;
use super::holes::emit_loops;

/// Least distance of any vertex from a cutting plane, mm: a plane closer than this to a
/// vertex is moved (see [`free_offset`]) so no sliver triangle is made.
pub(crate) const GAP: f64 = 0.01;

/// Which cut made a cap, and on which side of its plane the cap's piece lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) struct Cap {
    pub cut: usize,
    /// The piece lies on the plane's positive side (its cap faces against the normal).
    pub above: bool,
}

/// A cutting plane: the points `p` with `n · p = c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Plane {
    pub n: DVec3,
    pub c: f64,
}

/// A closed solid and, per triangle, the cap it belongs to (None: the support's surface).
#[derive(Clone, Debug, Default)]
pub(crate) struct Piece {
    pub mesh: TriMesh,
    pub cap: Vec<Option<Cap>>,
}

impl Piece {
    pub(crate) fn whole(mesh: TriMesh) -> Piece {
        let cap = vec![None; mesh.triangles.len()];
        Piece { mesh, cap }
    }
}

/// The offset nearest `want` at which a plane of normal `n` keeps [`GAP`] from every vertex
/// of `verts`, searched within `reach` of `want`; None when every such offset is too close.
pub(crate) fn free_offset(verts: &[DVec3], n: DVec3, want: f64, reach: f64) -> Option<f64> {
    let mut s: Vec<f64> = verts
        .iter()
        .map(|v| n.dot(*v))
        .filter(|x| (x - want).abs() <= reach + GAP)
        .collect();
    s.sort_by(f64::total_cmp);
    let clear = |c: f64| {
        let i = s.partition_point(|&x| x < c);
        let below = i.checked_sub(1).map_or(f64::INFINITY, |j| c - s[j]);
        let above = s.get(i).map_or(f64::INFINITY, |&x| x - c);
        below >= GAP && above >= GAP
    };
    if clear(want) {
        return Some(want);
    }
    // the candidates: GAP beyond each nearby vertex, nearest to `want` first
    let step = GAP * (1.0 + 1e-6);
    let mut cands: Vec<f64> = s.iter().flat_map(|&x| [x - step, x + step]).collect();
    cands.retain(|&c| (c - want).abs() <= reach);
    cands.sort_by(|a, b| {
        (a - want)
            .abs()
            .total_cmp(&(b - want).abs())
            .then(a.total_cmp(b))
    });
    cands.into_iter().find(|&c| clear(c))
}

/// The closed pieces of `piece` below and above `plane` (each connected component its own
/// piece); the new caps are tagged `Cap { cut, .. }`. An error when a vertex lies within
/// [`GAP`] of the plane or the cut faces cannot be triangulated.
pub(crate) fn split(
    piece: &Piece,
    plane: Plane,
    cut: usize,
) -> Result<(Vec<Piece>, Vec<Piece>), String> {
    let m = &piece.mesh;
    let s: Vec<f64> = m
        .vertices
        .iter()
        .map(|v| plane.n.dot(*v) - plane.c)
        .collect();
    if let Some(i) = s.iter().position(|x| x.abs() < GAP * 0.5) {
        return Err(format!("vertex {i} lies on the cutting plane"));
    }
    let mut verts = m.vertices.clone();
    let mut crossing: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let mut point = |a: usize, b: usize, verts: &mut Vec<DVec3>| -> usize {
        let key = (a.min(b), a.max(b));
        *crossing.entry(key).or_insert_with(|| {
            let (p, q) = (m.vertices[key.0], m.vertices[key.1]);
            let t = s[key.0] / (s[key.0] - s[key.1]);
            verts.push(p + (q - p) * t);
            verts.len() - 1
        })
    };
    // per side: triangles and their caps; the crossing segments (undirected)
    let mut sides: [Vec<([usize; 3], Option<Cap>)>; 2] = [Vec::new(), Vec::new()];
    let mut segments: Vec<[usize; 2]> = Vec::new();
    for (t, &cap) in m.triangles.iter().zip(&piece.cap) {
        let up = t.map(|i| s[i] > 0.0);
        if up[0] == up[1] && up[1] == up[2] {
            sides[up[0] as usize].push((*t, cap));
            continue;
        }
        // the lone vertex, then the other two in the triangle's order
        let k = (0..3)
            .find(|&k| up[k] != up[(k + 1) % 3] && up[k] != up[(k + 2) % 3])
            .unwrap_or(0);
        let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
        let pab = point(a, b, &mut verts);
        let pac = point(a, c, &mut verts);
        sides[up[k] as usize].push(([a, pab, pac], cap));
        let other = &mut sides[!up[k] as usize];
        other.push(([pab, b, c], cap));
        other.push(([pab, c, pac], cap));
        segments.push([pab, pac]);
    }
    let loops = chain(&segments)?;
    let loop_refs: Vec<&[usize]> = loops.iter().map(|l| l.as_slice()).collect();
    let mut out: [Vec<Piece>; 2] = [Vec::new(), Vec::new()];
    for (above, tris) in sides.into_iter().enumerate() {
        let above = above == 1;
        let mut cap_tris = Vec::new();
        let normal = if above { -plane.n } else { plane.n };
        emit_loops(&verts, &mut cap_tris, &loop_refs, normal)?;
        let tag = Some(Cap { cut, above });
        let all: Vec<([usize; 3], Option<Cap>)> = tris
            .into_iter()
            .chain(cap_tris.into_iter().map(|t| (t, tag)))
            .collect();
        out[above as usize] = components(&verts, &all);
    }
    for p in out.iter().flatten() {
        p.mesh
            .check_closed_manifold()
            .map_err(|e| format!("a piece of the cut is not closed: {e}"))?;
    }
    let [below, above] = out;
    Ok((below, above))
}

/// The closed loops the crossing segments make (every crossing point has two segments on a
/// closed 2-manifold), each from its smallest id, in order of that id.
fn chain(segments: &[[usize; 2]]) -> Result<Vec<Vec<usize>>, String> {
    let mut next: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &[a, b] in segments {
        next.entry(a).or_default().push(b);
        next.entry(b).or_default().push(a);
    }
    if let Some((v, _)) = next.iter().find(|(_, n)| n.len() != 2) {
        return Err(format!("the cut's outline branches at point {v}"));
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut loops = Vec::new();
    for &start in next.keys() {
        if !seen.insert(start) {
            continue;
        }
        let mut lp = vec![start];
        let (mut prev, mut cur) = (start, next[&start][0]);
        while cur != start {
            seen.insert(cur);
            lp.push(cur);
            let n = &next[&cur];
            let to = if n[0] == prev { n[1] } else { n[0] };
            (prev, cur) = (cur, to);
        }
        if lp.len() < 3 {
            return Err("the cut's outline has a loop of two points".into());
        }
        loops.push(lp);
    }
    Ok(loops)
}

/// The connected components of a triangle soup over `verts` (triangles sharing a vertex are
/// connected), each with its own compact vertex list, in order of their first triangle.
fn components(verts: &[DVec3], tris: &[([usize; 3], Option<Cap>)]) -> Vec<Piece> {
    let mut parent: Vec<usize> = (0..verts.len()).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for (t, _) in tris {
        let r = find(&mut parent, t[0]);
        for &v in &t[1..] {
            let q = find(&mut parent, v);
            parent[q] = r;
        }
    }
    let mut piece_of: BTreeMap<usize, usize> = BTreeMap::new();
    let mut pieces: Vec<(Piece, Vec<Option<usize>>)> = Vec::new();
    for (t, cap) in tris {
        let root = find(&mut parent, t[0]);
        let k = *piece_of.entry(root).or_insert_with(|| {
            pieces.push((Piece::default(), vec![None; verts.len()]));
            pieces.len() - 1
        });
        let (p, id) = &mut pieces[k];
        let t = t.map(|v| {
            *id[v].get_or_insert_with(|| {
                p.mesh.vertices.push(verts[v]);
                p.mesh.vertices.len() - 1
            })
        });
        p.mesh.triangles.push(t);
        p.cap.push(*cap);
    }
    pieces.into_iter().map(|(p, _)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box as a closed, outward mesh.
    pub(crate) fn cuboid(lo: DVec3, hi: DVec3) -> TriMesh {
        let v: Vec<DVec3> = (0..8)
            .map(|i| {
                DVec3::new(
                    if i & 1 != 0 { hi.x } else { lo.x },
                    if i & 2 != 0 { hi.y } else { lo.y },
                    if i & 4 != 0 { hi.z } else { lo.z },
                )
            })
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriMesh {
            vertices: v,
            triangles,
        }
    }

    /// A box with a box-shaped hollow (inner surface facing in).
    fn hollow_box() -> TriMesh {
        let mut m = cuboid(DVec3::ZERO, DVec3::splat(10.0));
        let inner = cuboid(DVec3::splat(2.0), DVec3::splat(8.0));
        let base = m.vertices.len();
        m.vertices.extend(inner.vertices);
        m.triangles
            .extend((inner.triangles.iter()).map(|t| [t[0] + base, t[2] + base, t[1] + base]));
        m
    }

    #[test]
    fn a_box_cut_across_gives_two_closed_boxes_of_its_volume() {
        let m = cuboid(DVec3::ZERO, DVec3::new(10.0, 4.0, 3.0));
        let plane = Plane {
            n: DVec3::X,
            c: 3.0,
        };
        let (below, above) = split(&Piece::whole(m.clone()), plane, 7).unwrap();
        let parts = [below, above].concat();
        assert_eq!(parts.len(), 2);
        let vols: Vec<f64> = parts.iter().map(|p| p.mesh.signed_volume()).collect();
        assert!((vols[0] - 36.0).abs() < 1e-9, "{vols:?}");
        assert!((vols[1] - 84.0).abs() < 1e-9, "{vols:?}");
        // each cap is the 4 x 3 cross-section, tagged with its side
        for (p, above) in parts.iter().zip([false, true]) {
            let area: f64 = (p.mesh.triangles.iter().zip(&p.cap))
                .filter(|(_, c)| **c == Some(Cap { cut: 7, above }))
                .map(|(t, _)| {
                    let [a, b, c] = t.map(|i| p.mesh.vertices[i]);
                    (b - a).cross(c - a).length() / 2.0
                })
                .sum();
            assert!((area - 12.0).abs() < 1e-9, "{area}");
        }
    }

    #[test]
    fn a_hollow_box_cut_gives_ring_caps_and_keeps_its_volume() {
        let m = hollow_box();
        let whole = m.signed_volume();
        assert!((whole - (1000.0 - 216.0)).abs() < 1e-9);
        let plane = Plane {
            n: DVec3::new(0.0, 0.6, 0.8),
            c: 7.0,
        };
        let (below, above) = split(&Piece::whole(m), plane, 0).unwrap();
        let parts = [below, above].concat();
        assert_eq!(parts.len(), 2);
        let sum: f64 = parts.iter().map(|p| p.mesh.signed_volume()).sum();
        assert!((sum - whole).abs() < 1e-9 * whole, "{sum} vs {whole}");
    }

    #[test]
    fn pieces_apart_become_parts_of_their_own() {
        // two separate bars cut across both: two pieces on each side, one cap loop each
        let mut m = cuboid(DVec3::ZERO, DVec3::new(2.0, 2.0, 10.0));
        let other = cuboid(DVec3::new(8.0, 0.0, 0.0), DVec3::new(10.0, 2.0, 10.0));
        let base = m.vertices.len();
        m.vertices.extend(other.vertices);
        m.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
        let (below, above) = split(
            &Piece::whole(m),
            Plane {
                n: DVec3::Z,
                c: 5.0,
            },
            0,
        )
        .unwrap();
        assert_eq!((below.len(), above.len()), (2, 2));
        let parts = [below, above].concat();
        for p in &parts {
            assert!((p.mesh.signed_volume() - 20.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_free_offset_keeps_clear_of_vertices() {
        let verts = [DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, 5.004)];
        let c = free_offset(&verts, DVec3::Z, 5.002, 1.0).unwrap();
        assert!((c - 5.002).abs() > 0.005, "{c}");
        for v in verts {
            assert!((v.z - c).abs() >= GAP - 1e-12, "{c}");
        }
        assert_eq!(free_offset(&verts, DVec3::Z, 9.0, 1.0), Some(9.0));
        assert!(
            split(
                &Piece::whole(cuboid(DVec3::ZERO, DVec3::ONE)),
                Plane {
                    n: DVec3::X,
                    c: 1.0
                },
                0
            )
            .is_err()
        );
    }
}
