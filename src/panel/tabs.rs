//! Tabs and their mouse bites, found on the boards' real outlines.
//!
//! A tab is a `tab_width` strip perpendicular to one of the four frame sides, from a board
//! to the next thing in that direction — a neighbouring board or the frame's inner edge.
//! It may only land on a *straight* step of an outline (a line, not a hinge's rounded cut
//! end) that faces the tab, runs on past both of the tab's sides by the fillet's reach plus
//! one mill diameter, and tilts at most 45° from square (the fillet on the acute side then
//! stays short); nothing of the board itself may stand above that edge within the strip,
//! and the tab keeps a mill diameter from every other outline, rail edge and tab, so the
//! router passes everywhere. The inner corners where a tab meets an edge are rounded with
//! the mill's radius ([`crate::rules::DesignRules::mill`]), as a router leaves them.
//!
//! Mouse bites (KiKit `mousebites`): a row of NPTH holes along each board edge a tab joins,
//! centred on the tab, `bite_spacing` apart, each hole tangent to the edge from outside —
//! so every hole lies outside the board and the board's copper keeps its copper-to-edge
//! clearance to it — and the routing tolerance
//! ([`crate::rules::DesignRules::outline_tolerance`]) inside the tab's sides.
//!
//! Each board gets up to `tabs_per_side` tabs per side, the shortest first; a board with
//! fewer than two, or not held by the frame through its tabs, is an error naming it.

use crate::fmath::Det as _;
use glam::DVec2;

use super::layout::Layout;
use super::{PanelError, PanelSpec, PlacedBoard};
use crate::geom::segment_distance;
use crate::path::ArcPath;
use crate::rules::DesignRules;

/// The four directions a tab leaves a board in (and the frame side it reaches): top,
/// bottom, right, left.
pub(crate) const DIRS: [DVec2; 4] = [
    DVec2::new(0.0, 1.0),
    DVec2::new(0.0, -1.0),
    DVec2::new(1.0, 0.0),
    DVec2::new(-1.0, 0.0),
];

/// Steepest edge a tab lands on, as |tan| of its tilt from square.
const MAX_TILT: f64 = 1.0;

/// Distance between the tab positions tried along a side, mm.
const PROBE_STEP: f64 = 1.0;

/// How far a mouse bite's hole keeps off the board edge it follows, mm: the file's
/// nanometre rounding must not put it a hair inside the board.
const BITE_SLACK: f64 = 0.001;

/// Slack on the mill-diameter gaps, so the written (nanometre-rounded) geometry keeps them.
const GAP_SLACK: f64 = 0.05;

/// One straight piece of an outer contour: its ends, its board and the step of the
/// contour it belongs to (None for a piece of a flattened arc).
#[derive(Clone, Copy, Debug)]
struct Seg {
    a: DVec2,
    b: DVec2,
    step: Option<usize>,
}

/// Where a tab ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    /// The side in `DIRS[side]` of the frame's opening `opening`.
    Rail {
        opening: usize,
        side: usize,
    },
    Board(usize),
}

/// A piece of a line step (or rail side) the tab takes away: `from`..`to` on the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cut {
    pub step: usize,
    pub from: DVec2,
    pub to: DVec2,
}

#[derive(Clone, Debug)]
pub(crate) struct Tab {
    pub board: usize,
    /// Which side of the board the tab leaves by: the tests check every board has one down.
    #[cfg_attr(not(test), allow(dead_code))]
    pub dir: usize,
    pub target: Target,
    /// The two sides, each with its fillets: from the board edge to the target.
    pub sides: Vec<ArcPath>,
    /// Mouse-bite hole centres.
    pub bites: Vec<DVec2>,
    /// What it takes out of the board's outer contour, and of the target's edge.
    pub cut_board: Cut,
    pub cut_target: Cut,
    /// Corners of the strip (edge and target ends of both sides), for the spacing checks.
    pub quad: [DVec2; 4],
}

/// Every tab of the panel.
#[derive(Clone, Debug, Default)]
pub(crate) struct Found {
    pub tabs: Vec<Tab>,
}

impl Found {
    /// The cuts on board `k`'s outer contour.
    pub(crate) fn cuts_on_board(&self, k: usize) -> Vec<Cut> {
        let mut out = Vec::new();
        for t in &self.tabs {
            if t.board == k {
                out.push(t.cut_board);
            }
            if t.target == Target::Board(k) {
                out.push(t.cut_target);
            }
        }
        out
    }
    /// The cuts on the frame's openings, `step` = 4 × opening + the side's index in [`DIRS`].
    pub(crate) fn rail_cuts(&self) -> Vec<Cut> {
        (self.tabs.iter())
            .filter(|t| matches!(t.target, Target::Rail { .. }))
            .map(|t| t.cut_target)
            .collect()
    }
    /// Tabs touching board `k`.
    pub(crate) fn count(&self, k: usize) -> usize {
        (self.tabs.iter())
            .filter(|t| t.board == k || t.target == Target::Board(k))
            .count()
    }
}

/// The tab-local frame: `u` across the strip, `v` along the direction `d`.
#[derive(Clone, Copy)]
struct Frame {
    d: DVec2,
    p: DVec2,
}

impl Frame {
    fn new(d: DVec2) -> Frame {
        Frame {
            d,
            p: DVec2::new(d.y, -d.x),
        }
    }
    fn uv(&self, q: DVec2) -> DVec2 {
        DVec2::new(q.dot(self.p), q.dot(self.d))
    }
    fn xy(&self, u: f64, v: f64) -> DVec2 {
        self.p * u + self.d * v
    }
}

/// The outer contour of a placed board as pieces (arcs flattened finely).
fn segments(p: &PlacedBoard) -> Vec<Seg> {
    let path = p.outer_path();
    let mut out = Vec::new();
    let mut cur = path.start;
    for (i, st) in path.steps.iter().enumerate() {
        match st.mid {
            None => out.push(Seg {
                a: cur,
                b: st.end,
                step: Some(i),
            }),
            Some(_) => {
                let one = ArcPath {
                    start: cur,
                    steps: vec![*st],
                };
                let pts = one.polyline(0.1);
                out.extend(pts.windows(2).map(|w| Seg {
                    a: w[0],
                    b: w[1],
                    step: None,
                }));
            }
        }
        cur = st.end;
    }
    out
}

/// A straight edge in the tab's frame: `v` at `u`, its u-range and its unit direction.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: DVec2,
    b: DVec2,
}

impl Edge {
    fn v_at(&self, u: f64) -> f64 {
        self.a.y + (u - self.a.x) * (self.b.y - self.a.y) / (self.b.x - self.a.x)
    }
    fn spans(&self, lo: f64, hi: f64) -> bool {
        self.a.x.min(self.b.x) <= lo && self.a.x.max(self.b.x) >= hi
    }
    fn tilt(&self) -> f64 {
        ((self.b.y - self.a.y) / (self.b.x - self.a.x)).abs()
    }
}

/// Part of segment (uv) `s` within `lo..hi` in u, as its two ends.
fn clip(a: DVec2, b: DVec2, lo: f64, hi: f64) -> Option<(DVec2, DVec2)> {
    let (a, b) = if a.x <= b.x { (a, b) } else { (b, a) };
    if b.x < lo || a.x > hi {
        return None;
    }
    let at = |u: f64| {
        if (b.x - a.x).abs() < 1e-12 {
            DVec2::new(u, a.y.max(b.y))
        } else {
            DVec2::new(u, a.y + (u - a.x) * (b.y - a.y) / (b.x - a.x))
        }
    };
    Some((at(a.x.max(lo)), at(b.x.min(hi))))
}

/// The fillet of radius `r` in the corner at `c` between the tab side leaving along `s`
/// and the edge leaving along `e` (unit vectors; the open gap lies between them): its
/// tangent points on the edge and on the side, and the arc's midpoint.
pub(crate) fn fillet(c: DVec2, s: DVec2, e: DVec2, r: f64) -> (DVec2, DVec2, DVec2) {
    let phi = s.angle_to(e).abs();
    let t = r / (phi / 2.0).tan_det();
    let bis = (s + e).normalize();
    let centre = c + bis * (r / (phi / 2.0).sin_det());
    (c + e * t, centre - bis * r, c + s * t)
}

/// How far along the edge a fillet reaches at the steepest tilt allowed.
fn fillet_reach(r: f64) -> f64 {
    let phi = std::f64::consts::FRAC_PI_2 - MAX_TILT.atan_det();
    r / (phi / 2.0).tan_det()
}

/// What one probe at `c` found.
struct Probe {
    edge: Edge,
    step: usize,
    target: Target,
    /// The target's edge (uv) and step (the rail side's index for a rail).
    tedge: Edge,
    tstep: usize,
    length: f64,
}

struct Ctx<'a> {
    segs: Vec<Vec<Seg>>,
    lay: &'a Layout,
    spec: &'a PanelSpec,
    r: f64,
    mill: f64,
    /// The fab's routing tolerance: bites stay this far inside a tab's sides.
    tolerance: f64,
}

impl Ctx<'_> {
    /// The sides of board `k`'s opening in the frame as segments, in [`DIRS`] order.
    fn rail_sides(&self, k: usize) -> [(DVec2, DVec2); 4] {
        let o = self.lay.opening_of(k);
        let (lo, hi) = (o.min, o.max);
        [
            (DVec2::new(lo.x, hi.y), hi),
            (lo, DVec2::new(hi.x, lo.y)),
            (DVec2::new(hi.x, lo.y), hi),
            (lo, DVec2::new(lo.x, hi.y)),
        ]
    }

    /// The edge of board `k` facing `f.d` at `u = c` (the one highest in v), if it can
    /// carry a tab there: a line step spanning the strip and its reach, tilted at most
    /// 45°, facing `sign · d`, with nothing of the board beyond it within the reach.
    fn edge_at(&self, k: usize, f: &Frame, c: f64, sign: f64) -> Option<(Edge, usize)> {
        let hw = self.spec.tab_width / 2.0;
        let reach = hw + fillet_reach(self.r) + self.mill;
        let uv: Vec<(DVec2, DVec2, Option<usize>)> = (self.segs[k].iter())
            .map(|s| (f.uv(s.a), f.uv(s.b), s.step))
            .collect();
        let best = (uv.iter().enumerate())
            .filter(|(_, (a, b, _))| a.x.min(b.x) <= c && a.x.max(b.x) >= c && a.x != b.x)
            .max_by(|x, y| {
                let e = |s: &(DVec2, DVec2, Option<usize>)| sign * Edge { a: s.0, b: s.1 }.v_at(c);
                e(x.1).total_cmp(&e(y.1))
            })?;
        let (i, &(a, b, step)) = best;
        let edge = Edge { a, b };
        let step = step?;
        if !edge.spans(c - reach, c + reach) || edge.tilt() > MAX_TILT {
            return None;
        }
        // outward (counter-clockwise contour: the outside is on the right) must face sign·d
        let t = self.segs[k][i].b - self.segs[k][i].a;
        if DVec2::new(t.y, -t.x).dot(f.d) * sign <= 0.0 {
            return None;
        }
        for (j, (a, b, _)) in uv.iter().enumerate() {
            if j == i {
                continue;
            }
            if let Some((p, q)) = clip(*a, *b, c - reach, c + reach)
                && (sign * (p.y - edge.v_at(p.x)) > 1e-9 || sign * (q.y - edge.v_at(q.x)) > 1e-9)
            {
                return None;
            }
        }
        Some((edge, step))
    }

    /// Probes a tab of board `k` in direction `dir` centred at `u = c`.
    fn probe(&self, k: usize, dir: usize, c: f64) -> Option<Probe> {
        let f = Frame::new(DIRS[dir]);
        let hw = self.spec.tab_width / 2.0;
        let (edge, step) = self.edge_at(k, &f, c, 1.0)?;
        let v0 = edge.v_at(c - hw).min(edge.v_at(c + hw));
        // the nearest other board of the same row across the strip (other rows lie beyond
        // the backbone)
        let mut near: Option<(f64, usize)> = None;
        let row = |j: usize| self.lay.cells[j].0;
        for (j, segs) in self.segs.iter().enumerate() {
            if j == k || row(j) != row(k) {
                continue;
            }
            for s in segs {
                if let Some((p, q)) = clip(f.uv(s.a), f.uv(s.b), c - hw, c + hw) {
                    let v = p.y.min(q.y);
                    if v > v0 && near.is_none_or(|(w, _)| v < w) {
                        near = Some((v, j));
                    }
                }
            }
        }
        let (target, tedge, tstep) = match near {
            Some((_, j)) => {
                let (e, s) = self.edge_at(j, &f, c, -1.0)?;
                (Target::Board(j), e, s)
            }
            None => {
                let (a, b) = self.rail_sides(k)[dir];
                let (a, b) = (f.uv(a), f.uv(b));
                // the rail's straight inner side, clear of its rounded corners
                let room = hw + self.r + self.mill;
                if c - room < a.x.min(b.x) || c + room > a.x.max(b.x) {
                    return None;
                }
                let opening = self.lay.cells[k].0;
                let side = dir;
                (
                    Target::Rail { opening, side },
                    Edge { a, b },
                    4 * opening + side,
                )
            }
        };
        let mut length: f64 = 0.0;
        for sigma in [-1.0, 1.0] {
            let u = c + sigma * hw;
            let side = tedge.v_at(u) - edge.v_at(u);
            // the two fillets must fit on the side, with some straight between them
            let t = |e: &Edge, s: DVec2| {
                let dir = DVec2::new(sigma, sigma * (e.b.y - e.a.y) / (e.b.x - e.a.x));
                let (_, _, on_side) = fillet(DVec2::ZERO, s, dir.normalize(), self.r);
                on_side.length()
            };
            if side < t(&edge, DVec2::Y) + t(&tedge, -DVec2::Y) + GAP_SLACK {
                return None;
            }
            length = length.max(side);
        }
        if length > self.spec.max_tab_length {
            return None;
        }
        Some(Probe {
            edge,
            step,
            target,
            tedge,
            tstep,
            length,
        })
    }

    /// The tab of a probe: sides with fillets, cuts, mouse bites.
    fn tab(&self, k: usize, dir: usize, c: f64, pr: &Probe) -> Tab {
        let f = Frame::new(DIRS[dir]);
        let hw = self.spec.tab_width / 2.0;
        let along = |e: &Edge, sigma: f64| {
            let t = (f.xy(e.b.x, e.b.y) - f.xy(e.a.x, e.a.y)).normalize();
            if t.dot(f.p) * sigma > 0.0 { t } else { -t }
        };
        let mut sides = Vec::new();
        let mut ends = [[DVec2::ZERO; 2]; 2];
        let mut quad = [DVec2::ZERO; 4];
        for (i, sigma) in [-1.0, 1.0].into_iter().enumerate() {
            let u = c + sigma * hw;
            let ca = f.xy(u, pr.edge.v_at(u));
            let cb = f.xy(u, pr.tedge.v_at(u));
            let (ea, ma, sa) = fillet(ca, f.d, along(&pr.edge, sigma), self.r);
            let (eb, mb, sb) = fillet(cb, -f.d, along(&pr.tedge, sigma), self.r);
            let mut p = ArcPath::new(ea);
            p.arc(ma, sa);
            p.line(sb);
            p.arc(mb, eb);
            sides.push(p);
            ends[i] = [ea, eb];
            quad[2 * i] = ca;
            quad[2 * i + 1] = cb;
        }
        let mut bites = self.bites(&f, c, &pr.edge, 1.0);
        if matches!(pr.target, Target::Board(_)) {
            bites.extend(self.bites(&f, c, &pr.tedge, -1.0));
        }
        Tab {
            board: k,
            dir,
            target: pr.target,
            sides,
            bites,
            cut_board: Cut {
                step: pr.step,
                from: ends[0][0],
                to: ends[1][0],
            },
            cut_target: Cut {
                step: pr.tstep,
                from: ends[0][1],
                to: ends[1][1],
            },
            quad: [quad[0], quad[1], quad[3], quad[2]],
        }
    }

    /// The mouse bites along `edge` (uv), outside it on the `sign · d` side, centred on the
    /// strip at `c`.
    fn bites(&self, f: &Frame, c: f64, edge: &Edge, sign: f64) -> Vec<DVec2> {
        let rh = self.spec.bite_drill / 2.0;
        let t = (edge.b - edge.a).normalize();
        // the unit normal on the tab's side, in uv
        let mut n = DVec2::new(-t.y, t.x);
        if n.y * sign < 0.0 {
            n = -n;
        }
        let room = self.spec.tab_width / 2.0 - rh - self.tolerance - rh * n.x.abs();
        let count = (2.0 * room / self.spec.bite_spacing).floor() as usize + 1;
        (0..count)
            .map(|i| {
                let u = c + (i as f64 - (count - 1) as f64 / 2.0) * self.spec.bite_spacing;
                let q = DVec2::new(u, edge.v_at(u)) + n * (rh + BITE_SLACK);
                f.xy(q.x, q.y)
            })
            .collect()
    }

    /// Does the tab keep a mill diameter from every outline but the two it joins, from the
    /// rail sides but its own, and from every tab already taken?
    fn clear(&self, t: &Tab, taken: &[Tab]) -> bool {
        let gap = self.mill + GAP_SLACK;
        let sides = [(t.quad[0], t.quad[1]), (t.quad[3], t.quad[2])];
        let near = |a: DVec2, b: DVec2, w: f64| {
            sides.iter().any(|&(p, q)| segment_distance(p, q, a, b) < w)
        };
        for (j, segs) in self.segs.iter().enumerate() {
            for s in segs {
                let own = (j == t.board && s.step == Some(t.cut_board.step))
                    || (t.target == Target::Board(j) && s.step == Some(t.cut_target.step));
                if !own && near(s.a, s.b, gap) {
                    return false;
                }
            }
        }
        for (i, (a, b)) in self.rail_sides(t.board).into_iter().enumerate() {
            let target = matches!(t.target, Target::Rail { side, .. } if side == i);
            if !target && near(a, b, gap) {
                return false;
            }
        }
        // two tabs keep the mill between their fillets
        let w = gap + 2.0 * fillet_reach(self.r);
        for o in taken {
            for e in 0..4 {
                if near(o.quad[e], o.quad[(e + 1) % 4], w) {
                    return false;
                }
            }
        }
        true
    }
}

/// Finds the tabs of the panel.
pub(crate) fn find(
    placed: &[PlacedBoard],
    lay: &Layout,
    spec: &PanelSpec,
    rules: &DesignRules,
) -> Result<Found, PanelError> {
    use rayon::prelude::*;
    let ctx = Ctx {
        segs: placed.iter().map(segments).collect(),
        lay,
        spec,
        r: rules.mill / 2.0,
        mill: rules.mill,
        tolerance: rules.outline_tolerance,
    };
    // every usable probe of every board side, in parallel, in (board, side) order
    let sides: Vec<(usize, usize)> = (0..placed.len())
        .flat_map(|k| (0..4).map(move |d| (k, d)))
        .collect();
    let probes: Vec<Vec<(f64, Probe)>> = sides
        .par_iter()
        .map(|&(k, d)| {
            let f = Frame::new(DIRS[d]);
            let us: Vec<f64> = ctx.segs[k].iter().map(|s| f.uv(s.a).x).collect();
            let lo = us.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = us.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let n = ((hi - lo) / PROBE_STEP).floor() as usize;
            (0..=n)
                .filter_map(|i| {
                    let c = lo + i as f64 * PROBE_STEP;
                    ctx.probe(k, d, c).map(|p| (c, p))
                })
                .collect()
        })
        .collect();
    let mut found = Found::default();
    for (&(k, d), list) in sides.iter().zip(&probes) {
        let mut order: Vec<usize> = (0..list.len()).collect();
        order.sort_by(|&a, &b| {
            list[a]
                .1
                .length
                .total_cmp(&list[b].1.length)
                .then(a.cmp(&b))
        });
        let extent = list.last().map_or(0.0, |l| l.0) - list.first().map_or(0.0, |l| l.0);
        let mut here: Vec<f64> = Vec::new();
        for i in order {
            if here.len() >= spec.tabs_per_side {
                break;
            }
            let (c, pr) = &list[i];
            if here
                .iter()
                .any(|h| (h - c).abs() < spec.tab_spread * extent)
            {
                continue;
            }
            // (a tab between two boards is probed from both; the spacing check keeps one)
            let t = ctx.tab(k, d, *c, pr);
            if ctx.clear(&t, &found.tabs) {
                here.push(*c);
                found.tabs.push(t);
            }
        }
    }
    let need = spec.tab_width + 2.0 * (fillet_reach(ctx.r) + ctx.mill);
    for k in 0..placed.len() {
        let n = found.count(k);
        if n < 2 {
            return Err(PanelError::TooFewTabs {
                board: k + 1,
                found: n,
                need,
            });
        }
    }
    // every board hangs on the frame through its tabs
    let mut held = vec![false; placed.len()];
    let mut grew = true;
    while grew {
        grew = false;
        for t in &found.tabs {
            let (a, b) = match t.target {
                Target::Rail { .. } => (t.board, None),
                Target::Board(j) => (t.board, Some(j)),
            };
            let now = match b {
                None => {
                    !held[a] && {
                        held[a] = true;
                        true
                    }
                }
                Some(b) if held[a] != held[b] => {
                    held[a] = true;
                    held[b] = true;
                    true
                }
                _ => false,
            };
            grew |= now;
        }
    }
    if let Some(k) = held.iter().position(|h| !h) {
        return Err(PanelError::Loose { board: k + 1 });
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fillet's tangent points lie `r` from its centre, on the side and on the edge.
    #[test]
    fn fillet_touches_both_lines() {
        let c = DVec2::new(1.0, 2.0);
        let s = DVec2::Y;
        let e = DVec2::new(1.0, -0.5).normalize();
        let r = 0.5;
        let (te, m, ts) = fillet(c, s, e, r);
        let (centre, rad) = crate::geom::circle_through(te, m, ts).unwrap();
        assert!((rad - r).abs() < 1e-9);
        // tangent: the radius to each point is perpendicular to its line
        assert!((centre - te).dot(e).abs() < 1e-9);
        assert!((centre - ts).dot(s).abs() < 1e-9);
        assert!(((te - c).length() - (ts - c).length()).abs() < 1e-9);
        // square corner: both tangent points at r
        let (te, _, ts) = fillet(c, DVec2::Y, DVec2::X, r);
        assert!(((te - c).length() - r).abs() < 1e-12 && ((ts - c).length() - r).abs() < 1e-12);
    }
}
