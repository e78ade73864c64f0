//! Zone filling with KiCad's semantics, so the board as written is the board KiCad checks and
//! plots (`kicad-cli` 9 never refills: without stored fills DRC finds every pour-connected pad
//! unconnected and the Gerbers carry no planes).
//!
//! Per zone, what KiCad's `ZONE_FILLER` does for a solid-connected pour (the zone clause the
//! writer emits is `(connect_pads yes …)`):
//!
//! 1. the outline, clipped to the board (Edge.Cuts contours, even–odd, so slots are holes);
//! 2. minus every other-net pad, via and track on the layer grown by the clearance, and every
//!    Edge.Cuts segment grown by the copper-to-edge clearance (measured from the edge's centre
//!    line, as KiCad does), all polygons circumscribing their curves ([`knockout`]); same-net
//!    pads are not cut out at all (solid connection, no thermal spokes);
//! 3. `min_thickness`: eroded by half of it and dilated back (less KiCad's 1 µm epsilon).
//!    The erosion is folded into steps 1 and 2 instead of being an offset of their result:
//!    eroding `outline ∩ board − ∪ knockouts` by `h` is `erode(outline) ∩ erode(board) −
//!    ∪ (knockout ⊕ disc h)`, exactly, and each knockout grown by `h` is again a convex
//!    polygon ([`knockout::grown_disc`]) whose edges, moved back by `h`, are the knockout's:
//!    the opening gives every lone clearance hole back vertex for vertex, as KiCad's does.
//!    A track's segments enter the cut as one curve ([`convolution`]), not one polygon each.
//!    Every approximation here only takes copper away: the outline's and board's erosions
//!    reach their arcs' sagitta further in, the grown clearances' corners stand outside the
//!    exact ones, and the dilation's arcs are inscribed chords pulled in
//!    ([`opening::dilate`]), so the pour never comes back into a clearance and is not
//!    clipped again (a reclip that did so for the offset erosion this replaced found nothing
//!    to clip on any test or paper board, and `kicad-cli` DRC checks every one);
//! 4. islands holding no pad, via or track of the zone's net removed (KiCad's default
//!    "remove islands: always");
//! 5. rounded to the 1 nm grid and fractured ([`fracture`]).
//!
//! Booleans and offsets are i_overlay's (one sweep subtracts all of a zone's knockouts,
//! non-zero rule). Zones fill in parallel; the result is in zone order and each zone's
//! computation is sequential, so the output does not depend on the thread count.

use crate::fmath::Det as _;
mod convolution;
pub(crate) mod fracture;
pub(crate) mod knockout;
mod opening;

use std::collections::BTreeMap;

use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::single::SingleFloatOverlay;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};
use rayon::prelude::*;

use crate::board::{Board, Zone, ZoneFill};
use crate::geom::Aabb;
use crate::rules::DesignRules;
use knockout::Layers;

/// KiCad's filler adds this to every clearance (`ADVANCED_CFG::m_ExtraClearance`, mm) so a
/// fill exactly at the rule never trips DRC on rounding.
pub(crate) const EXTRA_CLEARANCE: f64 = 0.0005;

/// KiCad erodes and dilates by `min_thickness / 2` less this (mm), so a neck exactly
/// `min_thickness` wide survives.
pub(crate) const MIN_THICKNESS_EPSILON: f64 = 0.001;

/// Ring vertices closer than this to the line through their neighbours are dropped (nm);
/// see [`to_grid`].
const COLLINEAR_TOLERANCE_NM: i64 = 2;

/// Largest inward error of the edge-clearance erosion's arcs (mm).
const EDGE_JOIN_SAGITTA: f64 = 0.0005;

/// Largest error of the `min_thickness` erosion along the zone outline (mm): how far beyond
/// the exact erosion the outline's round joins may reach; see step 3. The opening erodes up
/// to this much further than KiCad's, so a neck up to `2 ×` this wider than the minimum,
/// which KiCad keeps, may be cut here: at 2.5 µm along every edge such a neck beside a
/// hinge's gnd stub left that stub unconnected (sqtorus-048 at `--max-board 100x100`,
/// patch 9; still at 1 µm).
const OPENING_SAGITTA: f64 = 0.0005;

/// Largest error of the grown clearances ([`knockout::grown_disc`], mm): how far their corners
/// may stand beyond the exact erosion. Unlike [`OPENING_SAGITTA`] this is at corners only (their
/// edges are exact), so it cuts a neck only where two corners face each other across it; at
/// 1.2 µm every pad and via clearance takes its own number of sides, half the vertices of
/// 0.5 µm (dome-081 small: fill 1.9 → 1.6 s), and sqtorus-048's patch 9 keeps its stub.
const GROWN_SAGITTA: f64 = 0.0012;

/// How much smaller than the dilation the opening's arcs at the pour's convex corners are:
/// half of `max_error` (2.5 µm at the default rules), what our clearance polygons stand inside
/// KiCad's at most.
///
/// Why: KiCad's clearance polygons stand up to `max_error` outside the true shape (each
/// turned with its pad), ours up to half of it, so at an acute tip of pour between two
/// clearances KiCad's opening rounds the tip off further back than ours, by the difference /
/// sin(half the tip angle): up to 0.0114 mm at some LEDs of the example, past the 0.01 mm
/// the fill test allows. Pulling our arcs in takes such tips back by as much; elsewhere it
/// takes a sliver of µm off a rounded corner. Only ever less copper.
fn corner_pull(rules: &DesignRules, inset: f64) -> f64 {
    (rules.max_error / 2.0).min(inset / 4.0)
}

type Ring = Vec<[f64; 2]>;
type Shapes = Vec<Vec<Ring>>;

/// A grown piece of copper, or a whole track: what the pour of another net keeps out of,
/// grown by the opening's erosion besides, with its box.
struct Knockout {
    layers: Layers,
    net: String,
    /// The copper grown by its clearance and the opening's erosion
    /// ([`knockout::grown_disc`]), or by the clearance alone when the rules ask for no
    /// minimum width: a convex ring, or a track's [`convolution`] curve (counter-clockwise,
    /// its positive winding number marking the knockout).
    grown: Ring,
    /// The box of `grown`.
    bbox: Aabb,
}

/// Everything the zones are cut against, built once per board.
struct Obstacles {
    knockouts: Vec<Knockout>,
    /// Indices of `knockouts` by the left side of their boxes, and the widest box: a zone
    /// looks only at the slice that can reach its box.
    by_x: Vec<usize>,
    widest: f64,
    /// The board (Edge.Cuts contours, even–odd) eroded by the copper-to-edge clearance and
    /// the opening's erosion: one erosion of the whole board instead of a grown band per edge
    /// segment in every zone.
    /// Each part's rings with their boxes, the outer ring's first.
    board: Vec<Vec<(Ring, Aabb)>>,
    /// Each zoned net's anchors, by x (a zone looks at the slice under its box).
    anchors: BTreeMap<String, Vec<knockout::Anchor>>,
    /// How far left of a box an anchor's box may start and its copper still reach into it:
    /// the widest anchor box plus the largest radius.
    anchor_reach: f64,
    /// The opening's erosion and dilation (mm; 0 when the rules ask for no minimum width).
    inset: f64,
}

/// How far the minimum-width opening erodes and dilates: half the minimum width less KiCad's
/// epsilon, or 0 when there is no minimum.
fn opening_inset(rules: &DesignRules) -> f64 {
    (rules.zone_min_thickness / 2.0 - MIN_THICKNESS_EPSILON).max(0.0)
}

/// The signed area of shapes (outer rings counter-clockwise, holes clockwise): the tests'
/// measure of a boolean's answer.
#[cfg(test)]
fn shapes_area(s: &[Vec<Ring>]) -> f64 {
    let ring = |r: &Ring| {
        let n = r.len();
        (0..n)
            .map(|i| r[i][0] * r[(i + 1) % n][1] - r[(i + 1) % n][0] * r[i][1])
            .sum::<f64>()
            / 2.0
    };
    s.iter().flatten().map(ring).sum()
}

fn ring_of(pts: &[DVec2]) -> Ring {
    pts.iter().map(|p| [p.x, p.y]).collect()
}

fn bbox_of(r: &Ring) -> Aabb {
    let pts: Vec<DVec2> = r.iter().map(|p| DVec2::new(p[0], p[1])).collect();
    Aabb::of(&pts)
}

impl Obstacles {
    fn new(b: &Board, rules: &DesignRules) -> Obstacles {
        // Half the error budget for flattening arcs, half for circumscribing circles. (All of
        // it for the circles of pads and vias, as KiCad counts sides, puts a knockout's edges
        // up to 5 µm from KiCad's where its polygon turns with the pad and ours does not, and
        // at an acute tip of pour between two knockouts that moved the opening's arc some
        // 0.01 mm past KiCad's: 6.6e-3 mm² of the example's fill.)
        let sag = rules.max_error / 2.0;
        let inset = opening_inset(rules);
        // the knockouts, the board's erosion and the anchors are independent: built side by
        // side, the two smaller ones beside the first's parallel part
        let ((knockouts, board), anchors) = rayon::join(
            || {
                rayon::join(
                    || knockouts_of(b, rules, sag, inset),
                    || eroded_board(b, rules, sag, inset),
                )
            },
            || knockout::anchors(b),
        );
        let mut by_x: Vec<usize> = (0..knockouts.len()).collect();
        by_x.sort_unstable_by(|&i, &j| {
            let (a, b) = (&knockouts[i].bbox, &knockouts[j].bbox);
            a.min.x.total_cmp(&b.min.x).then(i.cmp(&j))
        });
        let widest = (knockouts.iter())
            .map(|k| k.bbox.max.x - k.bbox.min.x)
            .fold(0.0, f64::max);
        Obstacles {
            by_x,
            widest,
            knockouts,
            board,
            anchor_reach: anchors
                .values()
                .flatten()
                .map(|a| a.bbox.max.x - a.bbox.min.x + a.radius)
                .fold(0.0, f64::max),
            anchors,
            inset,
        }
    }
}

/// Every copper piece grown by its clearance and by the opening's erosion besides, in board
/// order, a track's segments together as one curve ([`convolution`]); `sag` as in
/// [`Obstacles::new`].
fn knockouts_of(b: &Board, rules: &DesignRules, sag: f64, inset: f64) -> Vec<Knockout> {
    let pieces = knockout::copper_pieces(b, sag);
    // the polygon each clearance radius grows a core by, made once per radius (a board has
    // a handful of radii and tens of thousands of pieces)
    let grow = GROWN_SAGITTA.min(inset / 2.0);
    let discs: BTreeMap<u64, knockout::Summand> = (pieces.iter())
        .map(|p| (p.radius + rules.clearance + EXTRA_CLEARANCE).to_bits())
        .collect::<std::collections::BTreeSet<u64>>()
        .into_iter()
        .map(|bits| {
            let r = f64::from_bits(bits);
            let grown = if inset > 0.0 {
                knockout::grown_disc(r, sag, inset, grow)
            } else {
                knockout::disc(r, sag)
            };
            (bits, knockout::Summand::new(&grown))
        })
        .collect();
    // a track's segments are consecutive pieces
    let items: Vec<&[knockout::CopperPiece]> = pieces
        .chunk_by(|a, b| a.track.is_some() && a.track == b.track)
        .collect();
    items
        .into_par_iter()
        .map(|run| {
            let p = &run[0];
            let d = &discs[&(p.radius + rules.clearance + EXTRA_CLEARANCE).to_bits()];
            let grown = if run.len() > 1 {
                let line: Vec<DVec2> = std::iter::once(p.core[0])
                    .chain(run.iter().map(|s| s.core[1]))
                    .collect();
                convolution::polyline_sum(&line, d)
            } else {
                knockout::minkowski_with(&crate::geom::convex_hull(p.core.clone()), d)
            };
            Knockout {
                layers: p.layers,
                net: p.net.clone(),
                bbox: Aabb::of(&grown),
                grown: ring_of(&grown),
            }
        })
        .collect()
}

/// The board (Edge.Cuts contours, even–odd) eroded by the copper-to-edge clearance and the
/// opening's erosion, each ring of each part with its box.
fn eroded_board(b: &Board, rules: &DesignRules, sag: f64, inset: f64) -> Vec<Vec<(Ring, Aabb)>> {
    // Flattened slot arcs bulge into the slot by up to `sag`, and the erosion's round
    // joins cut chords up to `EDGE_JOIN_SAGITTA` into the clearance: erode by both more.
    let contours: Vec<Ring> = b
        .edge_cuts
        .iter()
        .map(|c| ring_of(&knockout::flatten(c, sag)))
        .collect();
    let area = contours.overlay(&Vec::<Ring>::new(), OverlayRule::Subject, FillRule::EvenOdd);
    let by = rules.edge_clearance + EXTRA_CLEARANCE + sag + EDGE_JOIN_SAGITTA + inset;
    let step = 2.0 * (1.0 - EDGE_JOIN_SAGITTA / by).acos_det();
    area.outline(&OutlineStyle::new(-by).line_join(LineJoin::Round(step)))
        .into_iter()
        .map(|s| {
            (s.into_iter())
                .map(|r| {
                    let bb = bbox_of(&r);
                    (r, bb)
                })
                .collect()
        })
        .collect()
}

/// Whether the points lie wholly outside one edge of the convex counter-clockwise `hull`,
/// farther than `margin` (then copper within `margin` of them touches nothing inside it).
fn beyond_an_edge(r: &[[f64; 2]], hull: &[DVec2], margin: f64) -> bool {
    let n = hull.len();
    n >= 3
        && (0..n).any(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            let e = b - a;
            let m = margin * e.length();
            r.iter()
                .all(|p| e.perp_dot(DVec2::new(p[0], p[1]) - a) < -m)
        })
}

/// The four corners of a box.
fn corners(b: &Aabb) -> [[f64; 2]; 4] {
    [
        [b.min.x, b.min.y],
        [b.max.x, b.min.y],
        [b.max.x, b.max.y],
        [b.min.x, b.max.y],
    ]
}

/// `r` cut to the box `w` (Sutherland–Hodgman, one side at a time). On a concave ring the
/// result may run back and forth along the box's sides, but every point inside the box keeps
/// its winding number, which is all the non-zero boolean after it reads.
fn clip_to_box(r: &Ring, w: &Aabb) -> Ring {
    let mut pts: Vec<DVec2> = r.iter().map(|p| DVec2::new(p[0], p[1])).collect();
    let sides: [(DVec2, f64); 4] = [
        (DVec2::X, -w.min.x),
        (-DVec2::X, w.max.x),
        (DVec2::Y, -w.min.y),
        (-DVec2::Y, w.max.y),
    ];
    for (n, c) in sides {
        if pts.is_empty() {
            break;
        }
        pts = crate::geom::clip_convex(&pts, |p| n.dot(p) + c);
    }
    ring_of(&pts)
}

/// Fills every zone of `b` (see the module doc); index for index with `b.zones`.
pub(crate) fn fill_zones(b: &Board, rules: &DesignRules) -> Vec<ZoneFill> {
    if b.zones.is_empty() {
        return Vec::new();
    }
    let obs = Obstacles::new(b, rules);
    // the largest zones first, one per task: a few large zones (star-024's) otherwise end
    // up behind each other on one thread; each zone's fill depends on it alone, so the
    // order leaves the answer unchanged
    let size = |z: &Zone| {
        let bb = bbox_of(&ring_of(&z.outline));
        (bb.max - bb.min).x * (bb.max - bb.min).y
    };
    let mut order: Vec<(f64, usize)> = b.zones.iter().map(size).zip(0..).collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut fills: Vec<(usize, ZoneFill)> = order
        .par_iter()
        .with_max_len(1)
        .map(|&(_, i)| (i, fill_zone(&b.zones[i], &obs, rules)))
        .collect();
    fills.sort_by_key(|f| f.0);
    fills.into_iter().map(|f| f.1).collect()
}

fn fill_zone(z: &Zone, obs: &Obstacles, rules: &DesignRules) -> ZoneFill {
    let outline = ring_of(&z.outline);
    let zb = bbox_of(&outline);
    let inset = obs.inset;
    // 1. clip to the board: the board's rings cut to the zone's box first (a convex window
    // keeps every winding number inside it), so this boolean sees the zone's part only
    let window = Aabb {
        min: zb.min - DVec2::splat(1.0),
        max: zb.max + DVec2::splat(1.0),
    };
    // (a ring wholly beside the window would be clipped away: the slots of the rest of the
    // board are skipped unclipped)
    let board: Vec<Ring> = (obs.board.iter())
        .filter(|s| s[0].1.near(&zb, 0.0))
        .flatten()
        .filter(|(_, bb)| bb.near(&window, 0.0))
        .map(|(r, _)| clip_to_box(r, &window))
        .filter(|r| r.len() >= 3)
        .collect();
    // 3a. the opening's erosion of the outline (the board's and the knockouts' are built in)
    let inner: Shapes = if inset > 0.0 {
        // Round joins put their corners on the arc, so their chords cut up to `sag` into it:
        // eroding by that much more keeps the opening inside the outline.
        let sag = OPENING_SAGITTA.min(inset / 2.0);
        let step = 2.0 * (1.0 - sag / (inset + sag)).acos_det();
        vec![vec![outline]]
            .outline(&OutlineStyle::new(-(inset + sag)).line_join(LineJoin::Round(step)))
    } else {
        vec![vec![outline]]
    };
    let on_board: Shapes = inner.overlay(&board, OverlayRule::Intersect, FillRule::NonZero);
    if on_board.is_empty() {
        return ZoneFill::default();
    }
    // 2. clearances, grown by the opening's erosion
    let hull = crate::geom::convex_hull(z.outline.clone());
    // the knockouts whose box starts within reach of the zone's, back in board order
    let lo = (obs.by_x).partition_point(|&i| obs.knockouts[i].bbox.min.x < zb.min.x - obs.widest);
    let hi = (obs.by_x).partition_point(|&i| obs.knockouts[i].bbox.min.x <= zb.max.x);
    // (the column's few that pass the box tests sorted, not the whole column)
    let mut under: Vec<usize> = (obs.by_x[lo..hi].iter().copied())
        .filter(|&i| {
            let k = &obs.knockouts[i];
            k.bbox.near(&zb, 0.0) && k.layers.has(z.layer) && k.net != z.net
        })
        .collect();
    under.sort_unstable();
    let near: Vec<&Knockout> = (under.into_iter())
        .map(|i| &obs.knockouts[i])
        // the box's corners first: a knockout of a neighbouring face is usually beyond the
        // hull's edge with them already (four points, not every corner of its ring)
        .filter(|k| !beyond_an_edge(&corners(&k.bbox), &hull, 0.0))
        .filter(|k| !beyond_an_edge(&k.grown, &hull, 0.0))
        .collect();
    let grown: Vec<&[[f64; 2]]> = near.iter().map(|k| k.grown.as_slice()).collect();
    // i_overlay's fragment solver finds the crossings of thousands of overlapping convex
    // polygons faster than the tree it picks by default (dome-081 small: fill 0.94 -> 0.85 s,
    // the same boards)
    let mut cut = i_overlay::float::overlay::FloatOverlay::with_subj_and_clip_custom(
        &on_board,
        &grown,
        Default::default(),
        i_overlay::core::solver::Solver::FRAG,
    );
    // 3. minimum width: the dilation back rounds its arcs as coarsely as KiCad does
    // (`max_error`): inscribed chords only ever take copper away, and at an acute tip of a
    // pour the opening's tip moves by (radius error) / sin(half the tip angle), so fine arcs
    // here left tips up to 0.05 mm past KiCad's on the example board.
    let thick = if inset > 0.0 {
        // The dilation reads the eroded pour's rings one by one, never which outer ring a
        // hole belongs to: the cut hands them over flat, without placing its hundreds of
        // holes in their shapes (the same rings, each simplified as in shapes).
        let mut eroded = i_overlay::i_shape::flat::float::FloatFlatContoursBuffer::default();
        cut.overlay_into(OverlayRule::Difference, FillRule::NonZero, &mut eroded);
        let rings: Vec<&[[f64; 2]]> = (eroded.ranges.iter())
            .map(|r| &eroded.points[r.clone()])
            .collect();
        if rings.is_empty() {
            Vec::new()
        } else {
            let back = 2.0 * (1.0 - rules.max_error.min(inset / 2.0) / inset).acos_det();
            opening::dilate(&rings, inset, back, corner_pull(rules, inset))
        }
    } else {
        cut.overlay(OverlayRule::Difference, FillRule::NonZero)
    };
    // 4. islands
    let of_net: &[knockout::Anchor] = obs.anchors.get(&z.net).map_or(&[], |v| v);
    let lo = of_net.partition_point(|a| a.bbox.min.x < zb.min.x - obs.anchor_reach);
    let hi = of_net.partition_point(|a| a.bbox.min.x <= zb.max.x + obs.anchor_reach);
    let anchors: Vec<&knockout::Anchor> = of_net[lo..hi]
        .iter()
        .filter(|a| a.layers.has(z.layer))
        .filter(|a| zb.near(&a.bbox, a.radius))
        // beyond the zone's hull by more than its copper: it holds nothing here (the anchors
        // of the neighbouring faces under the box would each cost a test per shape)
        .filter(|a| !beyond_an_edge(&[[a.a.x, a.a.y], [a.b.x, a.b.y]], &hull, a.radius))
        .collect();
    // an anchor outside a shape's box (grown by its copper) cannot hold it: the box test
    // first spares the point tests of a face's pour against the anchors of its neighbours
    let kept = thick.into_iter().filter(|s| {
        let bb = bbox_of(&s[0]);
        anchors.iter().any(|a| {
            bb.near(&a.bbox, a.radius)
                && (shape_contains(s, a.a)
                    || (a.radius > 0.0 && near_boundary(s, a.a, a.b, a.radius)))
        })
    });
    // 5. grid and fracture
    let polygons = kept
        .filter_map(|s| {
            let mut rings: Vec<Vec<fracture::P>> =
                s.iter().map(to_grid).filter(|r| r.len() >= 3).collect();
            if rings.is_empty() {
                return None;
            }
            let outer = rings.remove(0);
            let ring = fracture::fracture(&outer, &rings);
            Some(
                ring.iter()
                    .map(|p| DVec2::new(p[0] as f64 * 1e-6, p[1] as f64 * 1e-6))
                    .collect(),
            )
        })
        .collect();
    ZoneFill { polygons }
}

/// A ring on the 1 nm grid, repeated points dropped and points within
/// [`COLLINEAR_TOLERANCE_NM`] of the line through their neighbours removed.
///
/// The offsets and the rounding leave nm-sized jogs in otherwise straight edges. KiCad's DRC
/// collides pads and tracks with a zone through a triangulation of its fill, and its
/// triangulator mis-handles such jogs: triangles then cover a clearance hole and DRC reports
/// the pour touching the pad ("actual 0.0000 mm"; seen on a torus board). Moving an edge by
/// 2 nm is far inside the 0.5 µm [`EXTRA_CLEARANCE`].
fn to_grid(r: &Ring) -> Vec<fracture::P> {
    let mut out: Vec<fracture::P> = Vec::with_capacity(r.len());
    let straight = |a: fracture::P, b: fracture::P, c: fracture::P| {
        let (ux, uy) = ((c[0] - a[0]) as i128, (c[1] - a[1]) as i128);
        let (vx, vy) = ((b[0] - a[0]) as i128, (b[1] - a[1]) as i128);
        let cross = ux * vy - uy * vx;
        let t = COLLINEAR_TOLERANCE_NM as i128;
        // a spike (a == c) goes too
        cross * cross <= t * t * (ux * ux + uy * uy)
    };
    let grid = r
        .iter()
        .map(|p| [(p[0] * 1e6).round() as i64, (p[1] * 1e6).round() as i64]);
    for q in grid {
        if out.last() == Some(&q) {
            continue;
        }
        out.push(q);
        while out.len() >= 3 && straight(out[out.len() - 3], out[out.len() - 2], q) {
            out.remove(out.len() - 2);
            if out.len() >= 2 && out[out.len() - 2] == q {
                out.pop();
            }
        }
    }
    // the same across the ring's closing point
    loop {
        while out.len() > 1 && out.first() == out.last() {
            out.pop();
        }
        let n = out.len();
        if n < 3 {
            break;
        }
        if straight(out[n - 2], out[n - 1], out[0]) {
            out.pop();
        } else if straight(out[n - 1], out[0], out[1]) {
            out.remove(0);
        } else {
            break;
        }
    }
    out
}

/// Whether the segment `p`–`q` comes closer than `r` to an edge of the shape (copper of
/// radius `r` around it overlaps the shape when `p` itself is outside).
fn near_boundary(s: &[Ring], p: DVec2, q: DVec2, r: f64) -> bool {
    let seg = Aabb::of(&[p, q]);
    s.iter().any(|ring| {
        let n = ring.len();
        (0..n).any(|i| {
            let a = DVec2::new(ring[i][0], ring[i][1]);
            let b = DVec2::new(ring[(i + 1) % n][0], ring[(i + 1) % n][1]);
            // an edge whose box is farther than `r` from the segment's is farther than `r`
            Aabb::of(&[a, b]).near(&seg, r) && crate::geom::segment_distance(p, q, a, b) < r
        })
    })
}

/// Even–odd point test over a shape's outer ring and holes.
fn shape_contains(s: &[Ring], p: DVec2) -> bool {
    let mut inside = false;
    for r in s {
        let n = r.len();
        for i in 0..n {
            let (a, b) = (r[i], r[(i + 1) % n]);
            if (a[1] > p.y) != (b[1] > p.y) {
                let x = a[0] + (p.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                if x > p.x {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    /// nm jogs and spikes go, corners stay.
    #[test]
    fn grid_rings_lose_near_collinear_points() {
        let r: Ring = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.5],
            [1.000001, 0.500001],
            [1.0, 0.5000015],
            [1.0, 1.0],
            [0.5, 1.0],
            [0.5, 1.2],
            [0.5, 1.0],
            [0.0, 1.0],
            [0.0, 0.5],
        ];
        let g = to_grid(&r);
        assert_eq!(
            g,
            vec![
                [0, 0],
                [1_000_000, 0],
                [1_000_000, 1_000_000],
                [0, 1_000_000]
            ]
        );
    }
}
