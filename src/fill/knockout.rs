//! Clearance shapes ("knockouts"): every copper item and board edge grown by the clearance
//! the pour keeps from it, as convex polygons.
//!
//! The polygons *circumscribe* the true grown shape (KiCad's `ERROR_OUTSIDE`): a polygon
//! with its corners on the circle would cut chords up to `max_error` into the clearance, and
//! KiCad's DRC, which measures against the exact pad/track/arc, would then report the pour
//! closer than the rule. Corners sit at most `max_error` beyond the true outline instead.
//!
//! Every item is a convex core (pad corners, a segment's two ends, a via's centre) plus a
//! disc, so its grown shape is the Minkowski sum of the core's hull with a circumscribed
//! regular polygon ([`disc`], [`minkowski`]: the two polygons' edges merged by direction).

use crate::fmath::Det as _;
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::board::{Board, CopperLayer};
use crate::geom::{Aabb, circle_through, in_convex, segment_distance};
use crate::kicad::footprint::{self, Pad};
use crate::path::ArcPath;

/// Sides of a regular polygon circumscribing a circle of radius `r` whose corners lie at
/// most `max_error` outside it.
pub(crate) fn circle_sides(r: f64, max_error: f64) -> usize {
    if r <= 0.0 {
        return 8;
    }
    let half = (r / (r + max_error)).acos_det();
    ((PI / half).ceil() as usize).max(8)
}

/// The regular polygon circumscribing a circle of radius `r` within `max_error`,
/// counter-clockwise, its corners at the same angles for every circle of that size. A
/// knockout is the [`minkowski`] sum of a core's convex hull with it.
pub(crate) fn disc(r: f64, max_error: f64) -> Vec<DVec2> {
    let n = circle_sides(r, max_error);
    let rr = r / (PI / n as f64).cos_det();
    (0..n)
        .map(|k| DVec2::from_angle(TAU * (k as f64 + 0.5) / n as f64) * rr)
        .collect()
}

/// A convex counter-clockwise polygon made ready to be the second term of many
/// [`minkowski`] sums: its lowest corner first, and its edges. A board's tens of thousands of
/// knockouts grow their cores by a handful of discs.
pub(crate) struct Summand {
    pub(super) pts: Vec<DVec2>,
    pub(super) edges: Vec<DVec2>,
}

impl Summand {
    pub(crate) fn new(p: &[DVec2]) -> Summand {
        let pts = lowest_first(p);
        Summand {
            edges: edges_of(&pts),
            pts,
        }
    }
}

/// The corners from the lowest (then leftmost) on.
fn lowest_first(p: &[DVec2]) -> Vec<DVec2> {
    let k = (0..p.len())
        .min_by(|&i, &j| p[i].y.total_cmp(&p[j].y).then(p[i].x.total_cmp(&p[j].x)))
        .unwrap_or(0);
    p[k..].iter().chain(&p[..k]).copied().collect()
}

/// The edge vectors of a polygon (none for a point).
fn edges_of(p: &[DVec2]) -> Vec<DVec2> {
    if p.len() < 2 {
        return Vec::new();
    }
    (0..p.len()).map(|i| p[(i + 1) % p.len()] - p[i]).collect()
}

/// The Minkowski sum of two convex counter-clockwise polygons (`a` may be one point or a
/// segment), by merging their edges in order of direction: linear, where the hull of all
/// pairwise sums sorted every knockout's points (60 000 of them on dome-081 small).
#[cfg(test)]
pub(crate) fn minkowski(a: &[DVec2], b: &[DVec2]) -> Vec<DVec2> {
    minkowski_with(a, &Summand::new(b))
}

/// The order of edge directions round a convex polygon from its lowest corner, from angle 0
/// up to 2π: by half-turn (upper first), then by the cross product (parallel, `Equal`, within
/// 1e-12 of the lengths' product, compared squared: no square roots in the merge).
pub(crate) fn edge_order(u: DVec2, v: DVec2) -> std::cmp::Ordering {
    use std::cmp::Ordering::*;
    let upper = |u: DVec2| u.y > 0.0 || (u.y == 0.0 && u.x > 0.0);
    match (upper(u), upper(v)) {
        (true, false) => Less,
        (false, true) => Greater,
        _ => {
            let c = u.perp_dot(v);
            if c * c <= 1e-24 * u.length_squared() * v.length_squared() {
                Equal
            } else if c > 0.0 {
                Less
            } else {
                Greater
            }
        }
    }
}

/// [`minkowski`] with its second term made ready.
pub(crate) fn minkowski_with(a: &[DVec2], b: &Summand) -> Vec<DVec2> {
    if a.is_empty() || b.pts.is_empty() {
        return Vec::new();
    }
    let a = lowest_first(a);
    let ea = edges_of(&a);
    let (b, eb) = (&b.pts, &b.edges);
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    out.push(a[0] + b[0]);
    while i < ea.len() || j < eb.len() {
        let order = match (ea.get(i), eb.get(j)) {
            (Some(&u), Some(&v)) => edge_order(u, v),
            (Some(_), None) => std::cmp::Ordering::Less,
            _ => std::cmp::Ordering::Greater,
        };
        match order {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                i += 1;
                j += 1;
            }
        }
        out.push(a[i % a.len()] + b[j % b.len()]);
    }
    out.pop(); // back at the start
    out
}

/// The polygon a core grows by for its knockout grown once more, by `grow`, for the
/// minimum-width opening: [`disc`]`(r, max_error)` plus a circumscribed `grow` polygon of `k`
/// times as many sides, the first polygon's edge directions among them (`k` the fewest that
/// keep its corners within `sagitta` of the `grow` circle).
///
/// Why: eroding the pour by `grow` is cutting out every knockout grown by `grow`, and because
/// every edge direction of the knockout is one of this polygon's (or the core's), moving the
/// grown knockout's edges back in by `grow` (the opening's dilation) gives that knockout again,
/// corner for corner: a lone knockout comes out of the opening with the vertices it went in
/// with.
pub(crate) fn grown_disc(r: f64, max_error: f64, grow: f64, sagitta: f64) -> Vec<DVec2> {
    let coarse = disc(r, max_error);
    let n = coarse.len();
    let mut k = 1;
    while grow * (1.0 / (PI / (n * k) as f64).cos_det() - 1.0) > sagitta {
        k += 1;
    }
    let m = n * k;
    let gr = grow / (PI / m as f64).cos_det();
    // corner j of the fine polygon plus the corner of the coarse one extreme in its direction
    (0..m)
        .map(|j| DVec2::from_angle(TAU * (j as f64 + 0.5) / m as f64) * gr + coarse[j / k])
        .collect()
}

/// The polyline of a path whose arcs are flattened so no chord lies farther than `sagitta`
/// from its arc (the caller grows the chords by that much to cover the arcs).
pub(crate) fn flatten(path: &ArcPath, sagitta: f64) -> Vec<DVec2> {
    let mut cur = path.start;
    let mut r_min = f64::INFINITY;
    for s in &path.steps {
        if let Some(m) = s.mid
            && let Some((_, r)) = circle_through(cur, m, s.end)
        {
            r_min = r_min.min(r);
        }
        cur = s.end;
    }
    let max_angle = if r_min.is_finite() && r_min > sagitta {
        2.0 * (1.0 - sagitta / r_min).acos_det()
    } else {
        0.2
    };
    path.polyline(max_angle)
}

/// Which copper layers an item is on: (front, back).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Layers {
    pub front: bool,
    pub back: bool,
}

impl Layers {
    pub(crate) const BOTH: Layers = Layers {
        front: true,
        back: true,
    };
    pub(crate) fn of(l: CopperLayer) -> Layers {
        Layers {
            front: l == CopperLayer::F,
            back: l == CopperLayer::B,
        }
    }
    pub(crate) fn has(self, l: CopperLayer) -> bool {
        match l {
            CopperLayer::F => self.front,
            CopperLayer::B => self.back,
        }
    }
    fn of_pad(p: &Pad) -> Layers {
        let on = |n: &str| p.layers.iter().any(|l| l == n || l == "*.Cu");
        Layers {
            front: on("F.Cu"),
            back: on("B.Cu"),
        }
    }
}

/// A convex piece of copper before growing: `core` grown by `radius`.
#[derive(Clone, Debug)]
pub(crate) struct CopperPiece {
    pub layers: Layers,
    pub net: String,
    pub core: Vec<DVec2>,
    pub radius: f64,
    /// The index in `Board::tracks` of the track this is a segment of (arcs: a chord).
    pub track: Option<usize>,
}

impl CopperPiece {
    /// Copper-to-copper distance to another piece (0 when they touch or overlap), layers
    /// not considered.
    pub(crate) fn gap(&self, o: &CopperPiece) -> f64 {
        (core_distance(&self.core, &o.core) - self.radius - o.radius).max(0.0)
    }

    /// Whether the two pieces share a copper layer.
    pub(crate) fn shares_layer(&self, o: &CopperPiece) -> bool {
        (self.layers.front && o.layers.front) || (self.layers.back && o.layers.back)
    }
}

/// Distance between two convex cores: polygons of three or more points (counter-clockwise),
/// segments or single points.
pub(crate) fn core_distance(p: &[DVec2], q: &[DVec2]) -> f64 {
    if p.len() >= 3 && q.len() >= 3 {
        return crate::geom::convex_distance(p, q);
    }
    let inside = |a: &[DVec2], b: &[DVec2]| a.len() >= 3 && b.iter().any(|&v| in_convex(v, a));
    if inside(p, q) || inside(q, p) {
        return 0.0;
    }
    let edges = |c: &[DVec2]| -> Vec<(DVec2, DVec2)> {
        match c.len() {
            1 => vec![(c[0], c[0])],
            2 => vec![(c[0], c[1])],
            n => (0..n).map(|i| (c[i], c[(i + 1) % n])).collect(),
        }
    };
    let (ep, eq) = (edges(p), edges(q));
    (ep.iter())
        .flat_map(|&(a, b)| eq.iter().map(move |&(c, d)| segment_distance(a, b, c, d)))
        .fold(f64::INFINITY, f64::min)
}

/// The convex core and corner radius of a pad, in sheet coordinates. Rectangles and rounded
/// rectangles keep their corners, ovals become a segment with round caps; other shapes are
/// taken as their bounding rectangle.
fn pad_piece(p: &Pad, at: DVec2, angle: f64) -> (Vec<DVec2>, f64) {
    let (w, h) = (p.size.x, p.size.y);
    let (local, r): (Vec<DVec2>, f64) = match p.shape.as_str() {
        "circle" => (vec![DVec2::ZERO], w / 2.0),
        "oval" if (w - h).abs() < 1e-9 => (vec![DVec2::ZERO], w / 2.0),
        "oval" if w > h => (
            vec![
                DVec2::new(-(w - h) / 2.0, 0.0),
                DVec2::new((w - h) / 2.0, 0.0),
            ],
            h / 2.0,
        ),
        "oval" => (
            vec![
                DVec2::new(0.0, -(h - w) / 2.0),
                DVec2::new(0.0, (h - w) / 2.0),
            ],
            w / 2.0,
        ),
        shape => {
            let rr = if shape == "roundrect" {
                p.roundrect_rratio.unwrap_or(0.25) * w.min(h)
            } else {
                0.0
            };
            let (hx, hy) = (w / 2.0 - rr, h / 2.0 - rr);
            (
                vec![
                    DVec2::new(-hx, -hy),
                    DVec2::new(hx, -hy),
                    DVec2::new(hx, hy),
                    DVec2::new(-hx, hy),
                ],
                rr,
            )
        }
    };
    // the pad's own angle turns it about its centre in the footprint's (y down) frame,
    // counter-clockwise on screen like every KiCad angle
    let (s, c) = p.angle.to_radians().sin_cos_det();
    let core = local
        .iter()
        .map(|q| {
            let q = DVec2::new(q.x * c + q.y * s, -q.x * s + q.y * c);
            footprint::local_to_sheet(p.at + q, at, angle)
        })
        .collect();
    (core, r)
}

/// Every piece of copper on the board: pads (through-hole ones on both layers), vias, and
/// each segment of each track (arcs flattened within `sagitta`, the radius grown to cover).
pub(crate) fn copper_pieces(b: &Board, sagitta: f64) -> Vec<CopperPiece> {
    let mut out = Vec::new();
    for f in &b.footprints {
        let Some(fp) = footprint::get(&f.footprint) else {
            continue;
        };
        for p in &fp.pads {
            let layers = Layers::of_pad(p);
            if !(layers.front || layers.back) {
                continue;
            }
            let (core, radius) = pad_piece(p, f.at, f.angle);
            out.push(CopperPiece {
                layers,
                net: f.pad_nets.get(&p.number).cloned().unwrap_or_default(),
                core,
                radius,
                track: None,
            });
        }
    }
    for v in &b.vias {
        out.push(CopperPiece {
            layers: Layers::BOTH,
            net: v.net.clone(),
            core: vec![v.at],
            radius: v.size / 2.0,
            track: None,
        });
    }
    for (i, t) in b.tracks.iter().enumerate() {
        let has_arc = t.path.steps.iter().any(|s| s.mid.is_some());
        let pts = flatten(&t.path, sagitta);
        let grow = if has_arc { sagitta } else { 0.0 };
        for w in pts.windows(2) {
            out.push(CopperPiece {
                layers: Layers::of(t.layer),
                net: t.net.clone(),
                core: vec![w[0], w[1]],
                radius: t.width / 2.0 + grow,
                track: Some(i),
            });
        }
    }
    out
}

/// Copper of a net that connects a pour island it overlaps: a point (a pad or via centre) or
/// a segment of a track's centre line, and the radius of copper around it.
#[derive(Clone, Debug)]
pub(crate) struct Anchor {
    pub layers: Layers,
    pub a: DVec2,
    /// The segment's other end; `a` again for a pad or via.
    pub b: DVec2,
    /// 0 for a pad or via centre; half the width for a track.
    pub radius: f64,
    /// The box of `a` and `b` (not grown by the radius).
    pub bbox: Aabb,
}

/// Where a pour is connected to copper of its net: pad and via centres, and every segment of
/// every track (arcs as chords) with its half width. KiCad keeps an island that any same-net
/// copper overlaps — a hinge's gnd stub may reach a face's pour with its width only, its
/// centre line ending just short of the island — so a track anchors an island within half
/// its width of it. A fill island anchored by none of its own net's is removed. Only nets
/// that have a zone can anchor one, so the copper of the others (the data tracks, by far the
/// most track length) is left out. By net, each net's anchors in order of their boxes' left
/// sides (a zone looks at the slice under its box).
///
/// A segment, not points sampled along it: dome-081 small's power tracks sampled every
/// 0.05 mm gave 459 000 anchors, a third of the time spent building the fill's obstacles.
pub(crate) fn anchors(b: &Board) -> BTreeMap<String, Vec<Anchor>> {
    let zoned: std::collections::BTreeSet<&str> = b.zones.iter().map(|z| z.net.as_str()).collect();
    let mut out: BTreeMap<String, Vec<Anchor>> = BTreeMap::new();
    let mut push = |net: &str, layers: Layers, a: DVec2, b: DVec2, radius: f64| {
        let bbox = Aabb::of(&[a, b]);
        (out.entry(net.to_string()).or_default()).push(Anchor {
            layers,
            a,
            b,
            radius,
            bbox,
        });
    };
    for f in &b.footprints {
        let Some(fp) = footprint::get(&f.footprint) else {
            continue;
        };
        for p in &fp.pads {
            if let Some(net) = f
                .pad_nets
                .get(&p.number)
                .filter(|n| zoned.contains(n.as_str()))
            {
                let at = footprint::local_to_sheet(p.at, f.at, f.angle);
                push(net, Layers::of_pad(p), at, at, 0.0);
            }
        }
    }
    for v in b.vias.iter().filter(|v| zoned.contains(v.net.as_str())) {
        push(&v.net, Layers::BOTH, v.at, v.at, 0.0);
    }
    for t in b.tracks.iter().filter(|t| zoned.contains(t.net.as_str())) {
        let pts = t.path.polyline(0.2);
        for w in pts.windows(2) {
            push(&t.net, Layers::of(t.layer), w[0], w[1], t.width / 2.0);
        }
        if let [q] = pts[..] {
            push(&t.net, Layers::of(t.layer), q, q, t.width / 2.0);
        }
    }
    for v in out.values_mut() {
        // (the order among equal keys changes no answer: a zone asks whether any anchor
        // holds a shape)
        v.sort_unstable_by(|a, b| a.bbox.min.x.total_cmp(&b.bbox.min.x));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::convex_hull;

    fn rounded_hull(core: &[DVec2], r: f64, max_error: f64) -> Vec<DVec2> {
        minkowski(&convex_hull(core.to_vec()), &disc(r, max_error))
    }

    fn grown_hull(core: &[DVec2], r: f64, e: f64, grow: f64, sagitta: f64) -> Vec<DVec2> {
        minkowski(
            &convex_hull(core.to_vec()),
            &grown_disc(r, e, grow, sagitta),
        )
    }

    /// Every edge of the circumscribed polygon stays outside the circle, and no corner is
    /// farther than the allowed error.
    #[test]
    fn circles_are_circumscribed_within_the_error() {
        for r in [0.05, 0.45, 1.05, 10.0] {
            let p = rounded_hull(&[DVec2::new(1.0, 2.0)], r, 0.005);
            for (i, a) in p.iter().enumerate() {
                let b = p[(i + 1) % p.len()];
                let d = (*a - DVec2::new(1.0, 2.0)).length();
                assert!(d <= r + 0.005 + 1e-12 && d >= r, "corner {d} r {r}");
                let mid = (*a + b) / 2.0;
                assert!((mid - DVec2::new(1.0, 2.0)).length() >= r - 1e-12);
            }
        }
    }

    /// The grown polygon holds the knockout grown by the disc, stays within the allowed
    /// error of it, and moving its edges back in by the growth gives the knockout again.
    #[test]
    fn grown_knockouts_shrink_back_to_the_knockout() {
        let core = [DVec2::new(0.0, 0.0), DVec2::new(1.3, 0.4)];
        let (r, e, g, s) = (0.3, 0.005, 0.099, 0.0005);
        let k = rounded_hull(&core, r, e);
        let grown = grown_hull(&core, r, e, g, s);
        // every corner of the grown polygon lies within g + e·(r+g)/r + s of the core hull,
        // every edge at least g beyond the knockout
        for (i, a) in grown.iter().enumerate() {
            let b = grown[(i + 1) % grown.len()];
            let d = (b - a).normalize();
            let out = DVec2::new(d.y, -d.x);
            let support = k.iter().map(|p| p.dot(out)).fold(f64::MIN, f64::max);
            assert!(
                a.dot(out) >= support + g - 1e-9,
                "edge {i} closer than the growth"
            );
            assert!(
                a.dot(out) <= support + g + s + 1e-9,
                "edge {i} farther than the error"
            );
        }
        // shrinking back: the half-planes of the grown edges moved in by g contain exactly
        // the knockout's corners on their lines (each knockout corner is on some moved edge)
        for p in &k {
            let on = (0..grown.len()).any(|i| {
                let (a, b) = (grown[i], grown[(i + 1) % grown.len()]);
                let d = (b - a).normalize();
                (d.perp_dot(*p - a) - g).abs() < 1e-9
            });
            assert!(on, "knockout corner {p} is not on a moved edge");
        }
    }

    /// The edge merge gives the hull of all pairwise sums.
    #[test]
    fn the_minkowski_sum_is_the_hull_of_the_sums() {
        let disc: Vec<DVec2> = (0..12)
            .map(|k| DVec2::from_angle(TAU * (k as f64 + 0.5) / 12.0) * 0.3)
            .collect();
        let cores: [&[DVec2]; 4] = [
            &[DVec2::new(1.0, 2.0)],
            &[DVec2::new(0.0, 0.0), DVec2::new(1.3, 0.4)],
            &[DVec2::new(0.0, 0.0), DVec2::new(0.0, 1.0)],
            &[
                DVec2::new(0.0, 0.0),
                DVec2::new(2.0, 0.0),
                DVec2::new(2.0, 1.0),
                DVec2::new(0.0, 1.0),
            ],
        ];
        for core in cores {
            let ours = minkowski(&convex_hull(core.to_vec()), &disc);
            let all: Vec<DVec2> = (core.iter())
                .flat_map(|&c| disc.iter().map(move |&d| c + d))
                .collect();
            let hull = convex_hull(all);
            // the same polygon: the same area, every hull point on our boundary (the hull may
            // keep points in the middle of an edge, which the merge does not make)
            let (sa, sh) = (
                crate::geom::signed_area(&ours),
                crate::geom::signed_area(&hull),
            );
            assert!(
                sa > 0.0 && (sa - sh).abs() < 1e-12,
                "{core:?}: {sa} vs {sh}"
            );
            for p in &hull {
                let on = (0..ours.len()).any(|i| {
                    let (a, b) = (ours[i], ours[(i + 1) % ours.len()]);
                    crate::geom::segment_distance(*p, *p, a, b) < 1e-12
                });
                assert!(on, "{core:?}: {p} is not on the sum's boundary");
            }
        }
    }

    #[test]
    fn a_stadium_covers_its_segment_grown() {
        let core = [DVec2::new(0.0, 0.0), DVec2::new(3.0, 0.0)];
        let p = rounded_hull(&core, 0.3, 0.005);
        let area = crate::geom::signed_area(&p);
        let exact = 3.0 * 0.6 + PI * 0.09;
        assert!(area > exact && area < exact + 0.005 * (6.0 + TAU * 0.3));
    }
}
