//! Clearance test on the final board geometry: trimmed triangles and hinge track hulls must
//! stay one milling-bit diameter apart unless a hinge joins them. Contact is decided with
//! exact orientation predicates; the clearance itself is a metric comparison.

use glam::DVec2;

use super::layout::Component;
use crate::geom::{Aabb, convex_distance};
use crate::hinge::HingeSpec;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Owner {
    Face(usize),
    /// A hinge: (mesh edge, parent face, child face).
    Hinge(usize, usize, usize),
}

#[derive(Clone, Debug)]
pub(crate) struct SheetPiece {
    pub owner: Owner,
    pub poly: Vec<DVec2>,
    pub aabb: Aabb,
}

/// The pieces of a laid-out component.
pub(crate) fn pieces(c: &Component, spec: &HingeSpec) -> Vec<SheetPiece> {
    let mut out = Vec::new();
    for f in &c.faces {
        let poly = f.trimmed.to_vec();
        out.push(SheetPiece {
            owner: Owner::Face(f.face),
            aabb: Aabb::of(&poly),
            poly,
        });
    }
    for h in &c.hinges {
        let poly: Vec<DVec2> = spec
            .track_hull(h.kind, h.length)
            .into_iter()
            .map(|p| h.to_sheet(p))
            .collect();
        out.push(SheetPiece {
            owner: Owner::Hinge(h.edge, h.parent, h.child),
            aabb: Aabb::of(&poly),
            poly,
        });
    }
    out
}

fn attached(a: Owner, b: Owner, hinged: &dyn Fn(usize, usize) -> bool) -> bool {
    match (a, b) {
        (Owner::Face(f), Owner::Face(g)) => hinged(f, g),
        (Owner::Face(f), Owner::Hinge(_, p, c)) | (Owner::Hinge(_, p, c), Owner::Face(f)) => {
            f == p || f == c
        }
        _ => false,
    }
}

/// Pairs of pieces closer than `gap` that no hinge joins, as `(i, j)` indices with `i < j`,
/// sorted.
pub(crate) fn conflicts(pcs: &[SheetPiece], gap: f64, c: &Component) -> Vec<(usize, usize)> {
    let pairs: std::collections::HashSet<(usize, usize)> = c
        .hinges
        .iter()
        .map(|h| (h.parent.min(h.child), h.parent.max(h.child)))
        .collect();
    let hinged = |f: usize, g: usize| pairs.contains(&(f.min(g), f.max(g)));
    let mut order: Vec<usize> = (0..pcs.len()).collect();
    order.sort_by(|&a, &b| {
        pcs[a]
            .aabb
            .min
            .x
            .total_cmp(&pcs[b].aabb.min.x)
            .then(a.cmp(&b))
    });
    let mut out = Vec::new();
    for (oi, &i) in order.iter().enumerate() {
        for &j in &order[oi + 1..] {
            if pcs[j].aabb.min.x > pcs[i].aabb.max.x + gap {
                break;
            }
            if !pcs[i].aabb.near(&pcs[j].aabb, gap) {
                continue;
            }
            if attached(pcs[i].owner, pcs[j].owner, &hinged) {
                continue;
            }
            if convex_distance(&pcs[i].poly, &pcs[j].poly) < gap {
                out.push((i.min(j), i.max(j)));
            }
        }
    }
    out.sort_unstable();
    out
}
