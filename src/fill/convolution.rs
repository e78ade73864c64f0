//! A whole track's clearance as one closed curve: the convolution of its polyline with the
//! convex polygon every segment grows by.
//!
//! Why: a track of `m` segments used to enter the zone's cut as `m` convex stadiums
//! ([`super::knockout::minkowski_with`] per segment), each carrying the whole polygon's
//! corners. At every joint two of them overlap in nearly a full polygon, which the cut's
//! sweep had to intersect and merge again; tracks are three quarters of a small-module board's
//! copper pieces. The curve here has the polygon's corners once per track plus those of the
//! bends' outer wedges.
//!
//! The curve walks the polyline forward and back (a closed ring of zero area), each edge
//! moved to its right onto the polygon's corner (or parallel edge) extreme that way, and at
//! each corner either the polygon's corners between the two moved edges (a left turn: the
//! outer side of a bend, and the two end caps, which are left turns by a half turn) or back
//! through the corner itself (a right turn: the inner side of a bend). As a chain that is the
//! zero-area ring plus the boundary of each edge's swept quadrilateral and of each left
//! turn's fan of the polygon, all counter-clockwise (the spokes cancel), so its winding
//! number at a point is the number of quadrilaterals and fans holding it: never negative, and
//! positive exactly on the union of the segments' Minkowski sums, which is what a non-zero
//! boolean reads. The sums' edges are the moved edges and the fans' corners are theirs, so
//! the cut's answer is the same set of rings.

use crate::fmath::Det as _;
use std::cmp::Ordering;
use std::f64::consts::{PI, TAU};

use glam::DVec2;

use super::knockout::{Summand, edge_order};

/// The convolution curve of the polyline `pts` with `d` (see the module doc): a closed ring,
/// counter-clockwise, whose positive winding number marks the polyline grown by `d`. Repeated
/// points are skipped; a single point gives `d` moved there.
pub(crate) fn polyline_sum(pts: &[DVec2], d: &Summand) -> Vec<DVec2> {
    let mut v: Vec<DVec2> = Vec::with_capacity(pts.len());
    for &p in pts {
        if v.last() != Some(&p) {
            v.push(p);
        }
    }
    let n = d.pts.len();
    if v.len() < 2 || n < 3 {
        return v
            .first()
            .map_or(Vec::new(), |&p| d.pts.iter().map(|&c| p + c).collect());
    }
    // forward and back: p0 .. pm .. p1, and the edge after each of its corners
    let m = v.len();
    let walk: Vec<DVec2> = v.iter().chain(v[1..m - 1].iter().rev()).copied().collect();
    let k = walk.len();
    let dirs: Vec<DVec2> = (0..k).map(|j| walk[(j + 1) % k] - walk[j]).collect();
    let sup: Vec<(usize, usize)> = dirs.iter().map(|&u| support(d, u)).collect();
    let mut out = Vec::with_capacity(2 * k + n + k);
    // whether the next moved edge starts where the last one ended (same extreme corner)
    let mut joined = false;
    for j in 0..k {
        let (first, last) = sup[j];
        let (a, b) = (walk[j], walk[(j + 1) % k]);
        if !joined {
            out.push(a + d.pts[first]);
        }
        out.push(b + d.pts[last]);
        let next = (j + 1) % k;
        let start = sup[next].0;
        joined = start == last;
        if joined {
            continue;
        }
        let (u, w) = (dirs[j], dirs[next]);
        let (cross, dot) = (u.perp_dot(w), u.dot(w));
        // the turn at b, counter-clockwise positive; walking back along the same edge is a
        // left half turn (an end cap)
        let turn = if cross == 0.0 && dot < 0.0 {
            PI
        } else {
            cross.atan2_det(dot)
        };
        let steps = (start + n - last) % n;
        // a left turn's fan: the polygon's corners from one extreme to the other, no more
        // than the turn holds (two of them are the ends; a wrap round the polygon, from the
        // parallel-edge tolerance at a turn of 1e-12, goes through the corner instead)
        let fan = turn > 0.0 && (steps as f64 - 2.0) * TAU / n as f64 <= turn + 1e-9;
        if fan {
            out.extend((1..steps).map(|s| b + d.pts[(last + s) % n]));
        } else {
            out.push(b);
        }
    }
    if joined && out.len() > 1 {
        // the first moved edge's start was pushed as the last one's end
        out.pop();
    }
    out
}

/// The corners of `d` extreme to the right of direction `u`: (first, last) counter-clockwise,
/// the same corner unless an edge of `d` runs parallel to `u` (within
/// [`edge_order`]'s tolerance), as the Minkowski sum of a segment along `u` with `d` finds
/// them.
fn support(d: &Summand, u: DVec2) -> (usize, usize) {
    let n = d.pts.len();
    // the edges turn once round from the lowest corner: those before `u` come first
    let k = d
        .edges
        .partition_point(|&e| edge_order(e, u) == Ordering::Less);
    if k < n && edge_order(d.edges[k], u) == Ordering::Equal {
        (k, (k + 1) % n)
    } else {
        (k % n, k % n)
    }
}

#[cfg(test)]
mod tests {
    use super::super::knockout::{disc, grown_disc, minkowski};
    use super::*;
    use i_overlay::core::fill_rule::FillRule;
    use i_overlay::core::overlay_rule::OverlayRule;
    use i_overlay::float::single::SingleFloatOverlay;

    use super::super::{Ring, ring_of as ring, shapes_area as area};

    /// The area where the curve and the union of the segments' sums differ (either way).
    fn mismatch(pts: &[DVec2], d: &[DVec2]) -> (f64, f64) {
        let curve = vec![ring(&polyline_sum(pts, &Summand::new(d)))];
        let stadiums: Vec<Ring> = (pts.windows(2))
            .map(|w| ring(&minkowski(&crate::geom::convex_hull(w.to_vec()), d)))
            .collect();
        let union = stadiums.overlay(&Vec::<Ring>::new(), OverlayRule::Subject, FillRule::NonZero);
        let positive = curve.overlay(
            &Vec::<Ring>::new(),
            OverlayRule::Subject,
            FillRule::Positive,
        );
        let negative = curve.overlay(
            &Vec::<Ring>::new(),
            OverlayRule::Subject,
            FillRule::Negative,
        );
        let xor = positive.overlay(&union, OverlayRule::Xor, FillRule::NonZero);
        assert!(area(&negative).abs() < 1e-12, "negative winding somewhere");
        (area(&xor), area(&union))
    }

    fn check(pts: &[DVec2]) {
        for d in [disc(0.3, 0.0025), grown_disc(0.424, 0.0025, 0.124, 0.0012)] {
            let (xor, total) = mismatch(pts, &d);
            assert!(xor < 1e-9 * total.max(1.0), "{pts:?}: {xor} of {total}");
        }
    }

    /// A single segment is its stadium.
    #[test]
    fn one_segment_is_its_minkowski_sum() {
        check(&[DVec2::new(0.0, 0.0), DVec2::new(1.3, 0.4)]);
        check(&[DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0)]);
        check(&[DVec2::new(0.0, 0.0), DVec2::new(0.0, -2.0)]);
    }

    /// Bends both ways, axis-aligned runs (edges parallel to the polygon's), a straight run
    /// split in two, a hairpin back along itself, and segments shorter than the radius.
    #[test]
    fn polylines_are_the_union_of_their_segments_sums() {
        let p = |v: &[(f64, f64)]| v.iter().map(|&(x, y)| DVec2::new(x, y)).collect::<Vec<_>>();
        check(&p(&[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (2.5, 1.2)]));
        check(&p(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (2.0, -1.0)]));
        check(&p(&[(0.0, 0.0), (2.0, 0.0), (0.1, 0.05)]));
        check(&p(&[(0.0, 0.0), (2.0, 0.0), (0.0, 0.0)]));
        check(&p(&[
            (0.0, 0.0),
            (0.05, 0.02),
            (0.1, -0.01),
            (0.12, 0.3),
            (1.0, 0.31),
        ]));
        check(&p(&[
            (0.0, 0.0),
            (1.0, 1.0),
            (2.0, 0.0),
            (3.0, 1.0),
            (4.0, 0.0),
        ]));
        check(&p(&[(0.0, 0.0), (1.0, 0.0), (1.0, 0.0), (1.0, 1.0)]));
        // a closed loop of track
        check(&p(&[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 2.0),
            (0.0, 2.0),
            (0.0, 0.0),
        ]));
    }

    /// Random polylines of up to eight segments, some of them tiny.
    #[test]
    fn random_polylines_match() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            s = crate::geom::splitmix64_mix(s);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let n = 2 + (rnd() * 7.0) as usize;
            let scale = if rnd() < 0.3 { 0.2 } else { 2.0 };
            let pts: Vec<DVec2> = (0..n)
                .map(|_| DVec2::new(rnd() * scale, rnd() * scale))
                .collect();
            check(&pts);
        }
    }
}
