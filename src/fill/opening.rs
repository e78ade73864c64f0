//! The minimum-width opening's dilation: the eroded pour grown back by `by` with one boolean.
//!
//! Each ring of the pour (outer rings counter-clockwise, holes clockwise: the pour on the
//! left) is replaced by its raw offset curve: every edge moved right by `by`, consecutive
//! moved edges joined by an arc about their shared vertex where the boundary turns left (a
//! convex corner of the pour) and through the vertex itself where it turns right. As a chain
//! that curve is the ring plus the boundary of each edge's swept rectangle and each convex
//! corner's wedge of disc, all counter-clockwise, so its winding number at a point is the
//! ring's plus the number of rectangles and wedges holding the point. Summed over all rings,
//! a point within `by` of the pour has a positive winding number and any other point zero: the
//! dilation is the positive part of all raw curves together, one i_overlay boolean. Where a
//! right turn's two moved edges cross within both, the curve takes the crossing instead of the
//! detour through the vertex: that drops the loop where the two rectangles overlap, which
//! held the points twice, and leaves the curve free of the crossings the boolean would
//! otherwise have to find at every corner of every clearance hole.
//!
//! i_overlay's own outline builds the same curves but resolves each contour in a boolean of
//! its own before the one that joins them; for a pour of thousands of clearance holes that
//! doubled the cost of the fill's largest step.

use crate::fmath::Det as _;
use std::f64::consts::FRAC_PI_2;

use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;

use super::{Ring, Shapes};

/// `eroded` (rings as i_overlay makes them: outer rings counter-clockwise, holes clockwise) grown by
/// `by`; arcs split into equal steps of at most `step` radians, their inner corners on an arc
/// `pull` smaller (chords and pull only ever take copper away).
pub(super) fn dilate(eroded: &[&[[f64; 2]]], by: f64, step: f64, pull: f64) -> Shapes {
    let raw: Vec<Ring> = (eroded.iter())
        .filter_map(|r| raw_curve(r, by, step, pull))
        .collect();
    // i_overlay's fragment solver, as for the cut: a ninth fewer instructions than the tree
    // it picks by default for this many segments (callgrind, star-024 small), the same rings
    i_overlay::float::overlay::FloatOverlay::with_subj_custom(
        &raw,
        Default::default(),
        i_overlay::core::solver::Solver::FRAG,
    )
    .overlay(OverlayRule::Subject, FillRule::Positive)
}

/// The raw offset curve of one ring (see the module doc); None for a ring of fewer than three
/// distinct points.
fn raw_curve(ring: &[[f64; 2]], by: f64, step: f64, pull: f64) -> Option<Ring> {
    let mut v: Vec<DVec2> = Vec::with_capacity(ring.len());
    for p in ring {
        let p = DVec2::new(p[0], p[1]);
        if v.last() != Some(&p) {
            v.push(p);
        }
    }
    while v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    let n = v.len();
    if n < 3 {
        return None;
    }
    let dirs: Vec<DVec2> = (0..n)
        .map(|i| (v[(i + 1) % n] - v[i]).normalize())
        .collect();
    let lens: Vec<f64> = (0..n).map(|i| v[(i + 1) % n].distance(v[i])).collect();
    let right = |d: DVec2| DVec2::new(d.y, -d.x);
    // corner i+1, between edges i and i+1: its turn, counter-clockwise positive, and whether
    // the moved edges meet there within both (a right turn where each edge can give up the
    // length: then the curve takes their crossing, not the detour through the vertex)
    let turns: Vec<f64> = (0..n)
        .map(|i| {
            let (d, e) = (dirs[i], dirs[(i + 1) % n]);
            d.perp_dot(e).atan2_det(d.dot(e))
        })
        .collect();
    let meets: Vec<bool> = (0..n)
        .map(|i| {
            let t = turns[i];
            t < 0.0 && t > -FRAC_PI_2 && {
                let trim = by * (-t / 2.0).tan_det();
                trim <= lens[i].min(lens[(i + 1) % n]) / 2.0 + 1e-9
            }
        })
        .collect();
    let mut out: Ring = Vec::with_capacity(3 * n);
    let mut push = |p: DVec2| out.push([p.x, p.y]);
    for i in 0..n {
        let d = dirs[i];
        let b = v[(i + 1) % n];
        let nd = right(d) * by;
        // the start of this moved edge is the previous corner's crossing when it has one
        if !meets[(i + n - 1) % n] {
            push(v[i] + nd);
        }
        let turn = turns[i];
        if meets[i] {
            push(b + nd - d * (by * (-turn / 2.0).tan_det()));
            continue;
        }
        push(b + nd);
        if turn > 0.0 {
            let k = (turn / step).ceil().max(1.0) as usize;
            let arc = nd * ((by - pull) / by);
            for j in 1..k {
                push(b + DVec2::from_angle(turn * j as f64 / k as f64).rotate(arc));
            }
        } else if turn < 0.0 {
            push(b);
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::super::shapes_area as area;
    use super::*;
    use i_overlay::float::single::SingleFloatOverlay;
    use i_overlay::mesh::float::outline::offset::OutlineOffset;
    use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

    fn square(c: [f64; 2], h: f64) -> Ring {
        vec![
            [c[0] - h, c[1] - h],
            [c[0] + h, c[1] - h],
            [c[0] + h, c[1] + h],
            [c[0] - h, c[1] + h],
        ]
    }

    /// The one-boolean dilation covers what i_overlay's outline covers, on a pour with lone
    /// holes, holes that ran together, a hole narrower than the dilation (it closes), a
    /// notch narrower than it, an island inside a ring of holes and a second plate close by.
    #[test]
    fn the_dilation_is_the_outline() {
        let plate: Ring = vec![
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 4.0],
            [5.2, 4.0],
            [5.2, 3.0],
            [5.0, 3.0],
            [5.0, 4.0],
            [0.0, 4.0],
            [0.0, 8.0],
            [-1.0, 8.0],
        ];
        let other: Ring = vec![[10.3, 0.0], [14.0, 0.0], [14.0, 3.0], [10.3, 3.0]];
        let mut clip: Vec<Ring> = vec![square([2.0, 2.0], 0.6), square([6.0, 1.6], 0.6)];
        clip.push(square([6.8, 2.2], 0.6));
        clip.push(vec![[8.0, 1.0], [8.3, 1.0], [8.3, 2.5], [8.0, 2.5]]);
        // a ring of holes around an island
        clip.push(vec![[11.0, 0.5], [13.5, 0.5], [13.5, 2.5], [11.0, 2.5]]);
        let subject: Shapes = vec![vec![plate], vec![other]];
        let cut = subject.overlay(&clip, OverlayRule::Difference, FillRule::NonZero);
        let island: Shapes = vec![vec![square([12.25, 1.5], 0.4)]];
        let eroded = cut.overlay(&island, OverlayRule::Union, FillRule::NonZero);
        assert!(eroded.len() >= 3, "{}", eroded.len());
        for (by, step) in [(0.2, 0.3), (0.099, 0.64), (0.5, 0.1)] {
            let rings: Vec<&[[f64; 2]]> = eroded.iter().flatten().map(|r| r.as_slice()).collect();
            let ours = dilate(&rings, by, step, 0.0);
            let theirs = eroded.outline(&OutlineStyle::new(by).line_join(LineJoin::Round(step)));
            // the two split their arcs differently: each lies within the other grown by the
            // largest chord error
            let tol = by * (1.0 - (step / 2.0).cos_det()) + 1e-6;
            let grow = |s: &Shapes| s.outline(&OutlineStyle::new(tol));
            let beyond = |a: &Shapes, b: &Shapes| {
                area(&a.overlay(&grow(b), OverlayRule::Difference, FillRule::NonZero))
            };
            assert!(beyond(&ours, &theirs) < 1e-9, "by {by}: ours beyond theirs");
            assert!(beyond(&theirs, &ours) < 1e-9, "by {by}: theirs beyond ours");
            assert_eq!(ours.len(), theirs.len(), "by {by}");
            let holes = |s: &Shapes| s.iter().map(|x| x.len() - 1).sum::<usize>();
            assert_eq!(holes(&ours), holes(&theirs), "by {by}");
        }
    }
}
