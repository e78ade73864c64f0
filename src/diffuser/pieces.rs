//! The diffuser's flat outline: every trimmed face of a patch as a plate and every hinge as a
//! strip, in the board's own coordinates. A strip is the hinge's band between the two
//! trimmed edges it joins (`u` from 0 to the hinge width, `s` over the hinge length, the
//! frame of [`crate::hinge`]), so the diffuser folds on the board's own hinge lines: the
//! plates stop at the same trims the board's faces do.
//!
//! A strip's corners lie on its faces' trimmed edges; they are inserted into those faces'
//! outlines, so plate and strip share their common edge point for point (the solid built
//! from them is then watertight along it).
//!
//! At a concave fold a plate is pulled back further than the board ([`super::concave`]):
//! its edge there moves into the face by the extra distance, and a hinge's strip then
//! reaches from the one plate's pulled-back edge to the other's (over the length both
//! edges share, within the hinge's), so the strip still joins them.

use glam::DVec2;

use super::snap;
use crate::hinge::HingeSpec;
use crate::unfold::Patch;

/// What a piece of the outline is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PieceKind {
    /// The plate of this mesh face.
    Face(usize),
    /// The strip of this hinge (index in `patch.hinges`).
    Strip(usize),
}

/// One piece: a counter-clockwise ring, vertices on the snapping grid.
#[derive(Clone, Debug)]
pub(crate) struct DiffuserPiece {
    pub kind: PieceKind,
    pub ring: Vec<DVec2>,
}

/// The corners of hinge `h`'s strip: parent side (`u = 0`, or `-back[0]` where the parent's
/// plate is pulled back that much) from `s = -L/2`, then the child side (`u = width +
/// back[1]`); `plates` are the two plates' outlines (parent, child) and `edges` the local
/// edges the hinge is on, which bound `s` when either plate was pulled back (`clamp`). None
/// when the pulled-back edges no longer share a stretch.
fn strip_corners(
    h: &crate::unfold::PlacedHinge,
    spec: &HingeSpec,
    back: [f64; 2],
    plates: [&[DVec2; 3]; 2],
    edges: [usize; 2],
    clamp: bool,
) -> Option<[DVec2; 4]> {
    let a = h.length / 2.0;
    let w = spec.width(h.kind);
    let (mut s0, mut s1) = (-a, a);
    if clamp {
        for (t, k) in plates.iter().zip(edges) {
            let s = |p: DVec2| (p - h.origin).dot(h.along);
            let (p, q) = (s(t[k]), s(t[(k + 1) % 3]));
            s0 = s0.max(p.min(q));
            s1 = s1.min(p.max(q));
        }
        if s1 <= s0 + 2.0 * super::GRID {
            return None;
        }
    }
    Some(
        [
            DVec2::new(-back[0], s0),
            DVec2::new(w + back[1], s0),
            DVec2::new(w + back[1], s1),
            DVec2::new(-back[0], s1),
        ]
        .map(|q| snap(h.to_sheet(q))),
    )
}

/// A face's plate outline: its trimmed triangle, with edge `k` moved in by `back[k]` more
/// (None: not moved; also when that would swallow the face).
pub(crate) fn plate_triangle(trimmed: [DVec2; 3], back: Option<[f64; 3]>) -> [DVec2; 3] {
    back.and_then(|b| crate::geom::offset_triangle(trimmed, b))
        .unwrap_or(trimmed)
}

/// The plates and strips of one patch: faces in patch order, then the strips. `back[f]`:
/// how much further than the board face `f`'s plate stops short of each of its edges.
pub(crate) fn pieces(
    patch: &Patch,
    spec: &HingeSpec,
    face_edges: &[[usize; 3]],
    back: &[Option<[f64; 3]>],
) -> Vec<DiffuserPiece> {
    // points to insert per (face, local edge): (parameter along the edge, point)
    let mut extra: Vec<[Vec<(f64, DVec2)>; 3]> = vec![Default::default(); patch.faces.len()];
    let idx = |f: usize| patch.faces.iter().position(|p| p.face == f);
    let plates: Vec<[DVec2; 3]> = (patch.faces.iter())
        .map(|pl| plate_triangle(pl.trimmed, back[pl.face]))
        .collect();
    let mut strips = Vec::new();
    for (hi, h) in patch.hinges.iter().enumerate() {
        let side = |f: usize| {
            let k = face_edges[f].iter().position(|&e| e == h.edge)?;
            let i = idx(f)?;
            // the distance actually moved (an edge of a swallowed face is not)
            let moved = if plates[i] == patch.faces[i].trimmed {
                0.0
            } else {
                back[f].map_or(0.0, |b| b[k])
            };
            Some((i, k, moved))
        };
        let (Some((ip, kp, bp)), Some((ic, kc, bc))) = (side(h.parent), side(h.child)) else {
            continue;
        };
        let clamp = [ip, ic]
            .iter()
            .any(|&i| plates[i] != patch.faces[i].trimmed);
        let plates2 = [&plates[ip], &plates[ic]];
        let Some(c) = strip_corners(h, spec, [bp, bc], plates2, [kp, kc], clamp) else {
            continue;
        };
        for (face, pts) in [(h.parent, [c[0], c[3]]), (h.child, [c[1], c[2]])] {
            let (Some(i), Some(k)) = (
                idx(face),
                face_edges[face].iter().position(|&e| e == h.edge),
            ) else {
                continue;
            };
            let t = plates[i];
            let (a, b) = (t[k], t[(k + 1) % 3]);
            for p in pts {
                let s = (p - a).dot(b - a) / (b - a).length_squared();
                extra[i][k].push((s, p));
            }
        }
        strips.push(DiffuserPiece {
            kind: PieceKind::Strip(hi),
            ring: c.to_vec(),
        });
    }
    let mut out: Vec<DiffuserPiece> = patch
        .faces
        .iter()
        .zip(extra)
        .zip(&plates)
        .map(|((pl, mut ex), t)| {
            let mut ring = Vec::new();
            for (k, on_edge) in ex.iter_mut().enumerate() {
                ring.push(snap(t[k]));
                on_edge.sort_by(|x, y| x.0.total_cmp(&y.0));
                for &(_, p) in on_edge.iter() {
                    if ring.last() != Some(&p) && p != snap(t[(k + 1) % 3]) {
                        ring.push(p);
                    }
                }
            }
            if ring.len() > 1 && ring.first() == ring.last() {
                ring.pop();
            }
            DiffuserPiece {
                kind: PieceKind::Face(pl.face),
                ring,
            }
        })
        .collect();
    out.extend(strips);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::signed_area;
    use crate::testmesh;
    use crate::unfold::{UnfoldOptions, unfold};

    /// On the example icosahedron (one patch, 19 half hinges): 20 plates and 19 strips, all
    /// counter-clockwise; each strip's corners are vertices of both faces it joins; the
    /// strips' area is length × width of their hinge and the plates' area that of the
    /// trimmed faces.
    #[test]
    fn plates_and_strips_share_their_edges() {
        let mesh = testmesh::icosahedron(35.0);
        let (sheet, _) = unfold(
            &mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap();
        let spec = HingeSpec::default();
        let p = &sheet.patches[0];
        let ps = pieces(p, &spec, &mesh.face_edges, &vec![None; mesh.faces.len()]);
        assert_eq!(ps.len(), p.faces.len() + p.hinges.len());
        for pc in &ps {
            assert!(signed_area(&pc.ring) > 0.0, "{:?}", pc.kind);
        }
        let ring_of = |f: usize| {
            &ps.iter()
                .find(|x| x.kind == PieceKind::Face(f))
                .unwrap()
                .ring
        };
        for (hi, h) in p.hinges.iter().enumerate() {
            let s = ps.iter().find(|x| x.kind == PieceKind::Strip(hi)).unwrap();
            let area = signed_area(&s.ring);
            let want = h.length * spec.width(h.kind);
            // corners move by up to half a grid step when snapped
            let perimeter = 2.0 * (h.length + spec.width(h.kind));
            assert!(
                (area - want).abs() < perimeter * crate::diffuser::GRID,
                "{area} vs {want}"
            );
            for q in [s.ring[0], s.ring[3]] {
                assert!(ring_of(h.parent).contains(&q), "parent lacks strip corner");
            }
            for q in [s.ring[1], s.ring[2]] {
                assert!(ring_of(h.child).contains(&q), "child lacks strip corner");
            }
        }
        for f in &p.faces {
            let a = signed_area(ring_of(f.face));
            let perimeter: f64 = (0..3)
                .map(|k| (f.trimmed[k] - f.trimmed[(k + 1) % 3]).length())
                .sum();
            assert!((a - signed_area(&f.trimmed)).abs() < perimeter * crate::diffuser::GRID);
        }
    }
}
