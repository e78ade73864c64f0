//! Ordering (paper §4.4): one cycle through every module of a face and its terminals, with
//! module flips (a 180° turn about the centre swaps which side its data vias face). The
//! terminals keep their counter-clockwise boundary order; modules are inserted cheapest
//! first, then improved by 2-opt (segment reversal, which flips the modules in it), Or-opt
//! (move one module, either way round) and single flips — first for length, then, while any
//! trace crosses another or passes too near foreign copper, for (crossings, violations,
//! length).

use crate::fmath::Det as _;
use glam::DVec2;

mod incremental;

use crate::geom::{point_segment_distance, segment_distance, segments_intersect};
use crate::rules::DesignRules;

/// A module as the router sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ModGeom {
    pub centre: DVec2,
    pub din: DVec2,
    pub dout: DVec2,
    pub gnd: Option<DVec2>,
}

impl ModGeom {
    pub(crate) fn flipped(&self) -> ModGeom {
        let f = |p: DVec2| 2.0 * self.centre - p;
        ModGeom {
            centre: self.centre,
            din: f(self.din),
            dout: f(self.dout),
            gnd: self.gnd.map(f),
        }
    }
}

/// A fixed pair: the chain reaches `entry` (and leaves the face), comes back at `exit`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TermGeom {
    pub entry: DVec2,
    pub exit: DVec2,
    /// Stub from `entry` to the board edge, and from the edge to `exit` (fixed copper).
    pub entry_stub: Option<DVec2>,
    pub exit_stub: Option<DVec2>,
    /// On the face boundary (a hinge), not inside it (the connector).
    pub boundary: bool,
    /// The stubs end on pads of this radius (the connector's DOUT at `entry_stub`, DIN at
    /// `exit_stub`): copper every other link must clear.
    pub pad_r: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Item {
    Term(usize),
    Mod(usize, bool),
}

impl Item {
    /// The item turned round: a module with its flip toggled, a terminal as it is.
    pub(crate) fn flipped(self) -> Item {
        match self {
            Item::Mod(m, f) => Item::Mod(m, !f),
            t => t,
        }
    }
}

pub(crate) struct OrderProblem<'a> {
    pub mods: &'a [ModGeom],
    pub terms: &'a [TermGeom],
    /// Other B.Cu copper: (centre, radius) — hinge gnd trace caps, connector pads.
    pub obstacles: &'a [(DVec2, f64)],
    /// Trace width and clearance.
    pub rules: DesignRules,
    /// Radius of the modules' vias (module data).
    pub via_radius: f64,
    /// The face (trimmed, counter-clockwise): an empty sub-chain between two hinges follows
    /// its boundary through the corners in between, so the ground plane is not cut off.
    pub face: Option<[DVec2; 3]>,
}

/// Insertion points tried per module by the repair phase's Or-opt.
const OR_OPT_NEAREST: usize = 16;

/// Position of `p` along the triangle boundary: edge index + fraction.
fn boundary_param(p: DVec2, t: &[DVec2; 3]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let d = b - a;
        let u = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        let dist = (a + d * u - p).length();
        if dist < best.0 {
            best = (dist, k as f64 + u);
        }
    }
    best.1
}

/// Corners (inset by `inset` mm) met going counter-clockwise from `a` to `b` along the
/// boundary.
fn corners_between(a: DVec2, b: DVec2, t: &[DVec2; 3], inset: f64) -> Vec<DVec2> {
    let Some(inset) = crate::geom::offset_triangle(*t, [inset; 3]) else {
        return Vec::new();
    };
    let pa = boundary_param(a, t);
    let mut pb = boundary_param(b, t);
    if pb <= pa {
        pb += 3.0;
    }
    let mut out = Vec::new();
    for c in 1..=6 {
        let c = c as f64;
        if c > pa && c < pb {
            out.push(inset[(c as usize) % 3]);
        }
    }
    out
}

/// A piece of B.Cu copper (centre, radius); a module's data vias remember their module.
#[derive(Clone, Copy, Debug)]
pub(super) struct Copper {
    pub at: DVec2,
    pub r: f64,
    din_of: Option<Item>,
    dout_of: Option<Item>,
}

impl Copper {
    fn plain(at: DVec2, r: f64) -> Copper {
        Copper {
            at,
            r,
            din_of: None,
            dout_of: None,
        }
    }

    /// Whether the link from `a` to `b` must keep clear of this copper: everything except
    /// the dout via it starts on and the din via it ends on.
    pub(super) fn foreign_to(&self, a: Item, b: Item) -> bool {
        self.dout_of != Some(a) && self.din_of != Some(b)
    }
}

/// The polyline of one link (trace) from `a` to `b`.
pub(crate) type Link = Vec<DVec2>;

#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub(crate) struct Score {
    pub crossings: usize,
    pub violations: usize,
    pub length: f64,
}

impl OrderProblem<'_> {
    /// Module `m` as it sits with flip state `f`.
    fn placed(&self, m: usize, f: bool) -> ModGeom {
        if f {
            self.mods[m].flipped()
        } else {
            self.mods[m]
        }
    }

    fn geom(&self, it: Item) -> (DVec2, DVec2) {
        match it {
            Item::Term(t) => (self.terms[t].entry, self.terms[t].exit),
            Item::Mod(m, f) => {
                let g = if f {
                    self.mods[m].flipped()
                } else {
                    self.mods[m]
                };
                (g.din, g.dout)
            }
        }
    }

    /// The links of a tour: link k runs from item k's exit to item k+1's entry.
    pub(crate) fn links(&self, tour: &[Item]) -> Vec<Link> {
        let n = tour.len();
        (0..n)
            .map(|k| self.link(tour[k], tour[(k + 1) % n]))
            .collect()
    }

    /// The link (trace) from item `a`'s exit to item `b`'s entry: through the stubs of a
    /// terminal, and along the face's boundary between two hinges.
    pub(super) fn link(&self, a: Item, b: Item) -> Link {
        let mut l = Vec::with_capacity(4);
        self.link_into(a, b, &mut l);
        l
    }

    /// [`OrderProblem::link`] appended to `l`.
    pub(super) fn link_into(&self, a: Item, b: Item, l: &mut Link) {
        if let Item::Term(t) = a
            && let Some(e) = self.terms[t].exit_stub
        {
            l.push(e);
        }
        l.push(self.geom(a).1);
        if let (Item::Term(ta), Item::Term(tb), Some(face)) = (a, b, &self.face)
            && self.terms[ta].boundary
            && self.terms[tb].boundary
        {
            l.extend(corners_between(
                self.geom(a).1,
                self.geom(b).0,
                face,
                self.rules.detour_inset(),
            ));
        }
        l.push(self.geom(b).0);
        if let Item::Term(t) = b
            && let Some(e) = self.terms[t].entry_stub
        {
            l.push(e);
        }
    }

    /// All B.Cu copper the data links meet: the obstacles, then each module's vias (dout,
    /// din, gnd) in tour order — the order the detour pass meets them in.
    fn copper(&self, tour: &[Item]) -> Vec<Copper> {
        let mut out = self.fixed_copper();
        for &it in tour {
            out.extend(self.module_copper(it));
        }
        out
    }

    /// The copper no move changes: the obstacles and the connector's data pads.
    pub(super) fn fixed_copper(&self) -> Vec<Copper> {
        let mut out: Vec<Copper> = self
            .obstacles
            .iter()
            .map(|&(at, r)| Copper::plain(at, r))
            .collect();
        // a connector's DOUT pad is the link arriving at it's own, its DIN pad the leaving one's
        for (t, g) in self.terms.iter().enumerate() {
            if let (Some(pr), Some(dout), Some(din)) = (g.pad_r, g.entry_stub, g.exit_stub) {
                out.push(Copper {
                    din_of: Some(Item::Term(t)),
                    ..Copper::plain(dout, pr)
                });
                out.push(Copper {
                    dout_of: Some(Item::Term(t)),
                    ..Copper::plain(din, pr)
                });
            }
        }
        out
    }

    /// A module's vias as it sits (dout, din, then gnd); nothing for a terminal.
    pub(super) fn module_copper(&self, it: Item) -> impl Iterator<Item = Copper> {
        let r = self.via_radius;
        let pieces = match it {
            Item::Mod(m, f) => {
                let g = self.placed(m, f);
                [
                    Some(Copper {
                        dout_of: Some(it),
                        ..Copper::plain(g.dout, r)
                    }),
                    Some(Copper {
                        din_of: Some(it),
                        ..Copper::plain(g.din, r)
                    }),
                    g.gnd.map(|gv| Copper::plain(gv, r)),
                ]
            }
            Item::Term(_) => [None; 3],
        };
        pieces.into_iter().flatten()
    }

    pub(crate) fn score(&self, tour: &[Item]) -> Score {
        let links = self.links(tour);
        self.score_links(tour, &links)
    }

    pub(crate) fn score_links(&self, tour: &[Item], links: &[Link]) -> Score {
        self.score_detail(tour, links).0
    }

    /// The pair term of the score: how many segment pairs of two links cross, and how many
    /// of the rest pass closer than a trace width plus the clearance. It depends on the two
    /// links alone (and is symmetric), so the incremental score can add and remove it.
    pub(super) fn pair_hits(&self, l: &[DVec2], m: &[DVec2]) -> (usize, usize) {
        let min_tt = self.rules.trace_width + self.rules.clearance;
        let (mut crossings, mut violations) = (0, 0);
        for a in l.windows(2) {
            for b in m.windows(2) {
                if segments_intersect(a[0], a[1], b[0], b[1]) {
                    crossings += 1;
                } else if segment_distance(a[0], a[1], b[0], b[1]) < min_tt - 1e-9 {
                    violations += 1;
                }
            }
        }
        (crossings, violations)
    }

    /// The copper term of the score for one piece: how many segments of `link` pass closer
    /// to copper of radius `r` at `at` than half a trace plus the clearance.
    pub(super) fn copper_hits(&self, link: &[DVec2], at: DVec2, r: f64) -> usize {
        let need = r + self.rules.trace_width / 2.0 + self.rules.clearance - 1e-9;
        link.windows(2)
            .filter(|w| point_segment_distance(at, w[0], w[1]) < need)
            .count()
    }

    /// The score and, per link, whether it crosses or comes too close to anything.
    pub(crate) fn score_detail(&self, tour: &[Item], links: &[Link]) -> (Score, Vec<bool>) {
        let mut bad = vec![false; links.len()];
        let mut s = Score::default();
        let half = self.rules.trace_width / 2.0;
        let min_tt = self.rules.trace_width + self.rules.clearance;
        // the largest copper a link can meet, for pruning
        let biggest = (self.obstacles.iter().map(|o| o.1))
            .chain(self.terms.iter().filter_map(|t| t.pad_r))
            .fold(self.via_radius, f64::max);
        let reach = biggest + half + self.rules.clearance;
        let boxes: Vec<crate::geom::Aabb> =
            links.iter().map(|l| crate::geom::Aabb::of(l)).collect();
        for l in links {
            for w in l.windows(2) {
                s.length += (w[1] - w[0]).length();
            }
        }
        for i in 0..links.len() {
            for j in i + 1..links.len() {
                if !boxes[i].near(&boxes[j], min_tt) {
                    continue;
                }
                let (c, v) = self.pair_hits(&links[i], &links[j]);
                s.crossings += c;
                s.violations += v;
                if c + v > 0 {
                    bad[i] = true;
                    bad[j] = true;
                }
            }
        }
        // every via / obstacle against every link, pruned by the link's box. The copper is
        // sorted by x once, so each link looks only at the slice within its box's x range
        // (a face of n modules has some 3n pieces and n links). The repair phase's moves
        // are scored by `incremental` from the same terms; this scores whole tours. The
        // pieces tested are those the box test keeps, so the score is unchanged.
        let n = tour.len();
        let mut copper = self.copper(tour);
        copper.sort_unstable_by(|p, q| p.at.x.total_cmp(&q.at.x));
        for k in 0..links.len() {
            let (a, b) = (tour[k], tour[(k + 1) % n]);
            let bb = &boxes[k];
            let from = copper.partition_point(|c| c.at.x < bb.min.x - reach);
            let to = copper.partition_point(|c| c.at.x <= bb.max.x + reach);
            for c in copper[from..to.max(from)]
                .iter()
                .filter(|c| c.foreign_to(a, b))
            {
                let p = c.at;
                if p.y < bb.min.y - reach || p.y > bb.max.y + reach {
                    continue;
                }
                let v = self.copper_hits(&links[k], p, c.r);
                s.violations += v;
                bad[k] |= v > 0;
            }
        }
        (s, bad)
    }

    /// Bends links around the vias they pass too close to: the violating stretch is
    /// replaced by three points on a circle just outside the exclusion radius, on the side
    /// the trace already passes. Returns the new links (the caller re-scores them).
    pub(crate) fn detoured(&self, tour: &[Item], links: &[Link]) -> Vec<Link> {
        let half = self.rules.trace_width / 2.0;
        let copper = self.copper(tour);
        links
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let mut l = l.clone();
                let (a, b) = (tour[k], tour[(k + 1) % tour.len()]);
                let fo: Vec<(DVec2, f64)> = copper
                    .iter()
                    .filter(|c| c.foreign_to(a, b))
                    .map(|c| (c.at, c.r))
                    .collect();
                for _ in 0..4 {
                    let mut hit = None;
                    'find: for (si, w) in l.windows(2).enumerate() {
                        for &(c, r) in &fo {
                            let need = r + half + self.rules.clearance;
                            if point_segment_distance(c, w[0], w[1]) < need - 1e-9 {
                                hit = Some((si, c, need));
                                break 'find;
                            }
                        }
                    }
                    let Some((si, c, need)) = hit else { break };
                    let (p, q) = (l[si], l[si + 1]);
                    let d = q - p;
                    let t = ((c - p).dot(d) / d.length_squared()).clamp(0.0, 1.0);
                    let foot = p + d * t;
                    let mut nrm = foot - c;
                    if nrm.length() < 1e-9 {
                        nrm = d.perp();
                    }
                    let nrm = nrm.normalize();
                    let rr = (need + 0.02) / (std::f64::consts::PI / 8.0).cos_det();
                    let dir = d.normalize();
                    // points around the via from the side facing p to the side facing q
                    let pts = [-0.7f64, 0.0, 0.7].map(|s| {
                        let v = (nrm + dir * s).normalize();
                        c + v * rr
                    });
                    l.splice(si + 1..si + 1, pts);
                }
                l
            })
            .collect()
    }

    fn exit_of(&self, it: Item) -> DVec2 {
        self.geom(it).1
    }

    #[allow(dead_code)]
    fn length(&self, tour: &[Item]) -> f64 {
        let n = tour.len();
        (0..n)
            .map(|k| (self.geom(tour[(k + 1) % n]).0 - self.geom(tour[k]).1).length())
            .sum()
    }
}

fn better(a: &Score, b: &Score) -> bool {
    (a.crossings, a.violations) < (b.crossings, b.violations)
        || ((a.crossings, a.violations) == (b.crossings, b.violations)
            && a.length < b.length - 1e-9)
}

fn reverse(tour: &mut [Item], i: usize, j: usize) {
    tour[i..=j].reverse();
    for it in &mut tour[i..=j] {
        if let Item::Mod(_, f) = it {
            *f = !*f;
        }
    }
}

/// Orders modules into one cycle with the terminals (terminal 0 first, all in order).
pub(crate) fn order_tour(p: &OrderProblem) -> (Vec<Item>, Score) {
    // cheapest insertion, modules sorted by angle around the face centre for a stable start
    let mut tour: Vec<Item> = (0..p.terms.len()).map(Item::Term).collect();
    let c = if p.mods.is_empty() {
        DVec2::ZERO
    } else {
        p.mods.iter().map(|m| m.centre).sum::<DVec2>() / p.mods.len() as f64
    };
    let mut order: Vec<usize> = (0..p.mods.len()).collect();
    order.sort_by(|&a, &b| {
        let aa = (p.mods[a].centre - c).to_angle();
        let bb = (p.mods[b].centre - c).to_angle();
        aa.total_cmp(&bb).then(a.cmp(&b))
    });
    for m in order {
        let mut best = (f64::INFINITY, 0, false);
        for pos in 0..tour.len() {
            for f in [false, true] {
                let (din, dout) = p.geom(Item::Mod(m, f));
                let a = p.geom(tour[pos]).1;
                let b = p.geom(tour[(pos + 1) % tour.len()]).0;
                let d = (din - a).length() + (b - dout).length() - (b - a).length();
                if d < best.0 - 1e-12 {
                    best = (d, pos + 1, f);
                }
            }
        }
        tour.insert(best.1, Item::Mod(m, best.2));
    }
    // length phase (cheap evaluation)
    length_search(p, &mut tour, 40);
    // repair phase: only moves touching a bad link, full scoring — unless bending the
    // near-misses around their vias already clears everything
    let mut s = p.score(&tour);
    if s.crossings == 0 && s.violations > 0 {
        let links = p.links(&tour);
        let d = p.detoured(&tour, &links);
        let s2 = p.score_links(&tour, &d);
        if s2.crossings + s2.violations == 0 {
            return (tour, s);
        }
    }
    // one evaluator for all rounds: its links depend on the problem alone
    let mut eval = incremental::Incremental::new(p, &tour);
    for _ in 0..30 {
        if s.crossings + s.violations == 0 {
            break;
        }
        let links = p.links(&tour);
        let (_, bad) = p.score_detail(&tour, &links);
        let n = tour.len();
        let focus: Vec<bool> = (0..n).map(|k| bad[k] || bad[(k + n - 1) % n]).collect();
        let before = s;
        eval.accept(&tour);
        local_search(&mut tour, &mut eval, &focus, 1, Some(p));
        s = p.score(&tour);
        if !better(&s, &before) {
            break;
        }
    }
    (tour, s)
}

/// Length-only local search with constant-time move evaluation: single flips, Or-opt (move
/// one module anywhere, either way round) and 2-opt (reverse a run of modules, flipping
/// each), terminals fixed. O(n²) per pass.
fn length_search(p: &OrderProblem, tour: &mut Vec<Item>, passes: usize) {
    let g = |it: Item| p.geom(it);
    let flip = Item::flipped;
    let d = |a: Item, b: Item| (g(b).0 - g(a).1).length();
    for _ in 0..passes {
        let n = tour.len();
        let mut improved = false;
        // flips
        for i in 0..n {
            if matches!(tour[i], Item::Term(_)) {
                continue;
            }
            let (a, x, b) = (tour[(i + n - 1) % n], tour[i], tour[(i + 1) % n]);
            let fx = flip(x);
            if d(a, fx) + d(fx, b) < d(a, x) + d(x, b) - 1e-9 {
                tour[i] = fx;
                improved = true;
            }
        }
        // 2-opt on runs of modules, incremental internal cost
        for i in 0..n {
            if matches!(tour[i], Item::Term(_)) {
                continue;
            }
            let x = tour[(i + n - 1) % n];
            let mut orig_in = 0.0; // sum of links inside i..=j as they are
            let mut rev_in = 0.0; // same links after reversal + flips
            let mut best: Option<(f64, usize)> = None;
            let mut j = i;
            while j < n && !matches!(tour[j], Item::Term(_)) {
                if j > i {
                    orig_in += d(tour[j - 1], tour[j]);
                    rev_in += d(flip(tour[j]), flip(tour[j - 1]));
                }
                let y = tour[(j + 1) % n];
                if j > i && (j + 1) % n != i {
                    let old = d(x, tour[i]) + orig_in + d(tour[j], y);
                    let new = d(x, flip(tour[j])) + rev_in + d(flip(tour[i]), y);
                    let gain = old - new;
                    if gain > 1e-9 && best.is_none_or(|b| gain > b.0) {
                        best = Some((gain, j));
                    }
                }
                j += 1;
            }
            if let Some((_, j)) = best {
                reverse(tour, i, j);
                improved = true;
            }
        }
        // Or-opt
        let mut i = 0;
        while i < tour.len() {
            let n = tour.len();
            let x = tour[i];
            if matches!(x, Item::Term(_)) || n < 3 {
                i += 1;
                continue;
            }
            let a = tour[(i + n - 1) % n];
            let b = tour[(i + 1) % n];
            let removal = d(a, x) + d(x, b) - d(a, b);
            let mut best: Option<(f64, usize, Item)> = None;
            for k in 0..n {
                // insert between tour[k] and tour[k+1] (neither being x)
                let (u, v) = (tour[k], tour[(k + 1) % n]);
                if k == i || (k + 1) % n == i {
                    continue;
                }
                for cand in [x, flip(x)] {
                    let add = d(u, cand) + d(cand, v) - d(u, v);
                    let gain = removal - add;
                    if gain > 1e-9 && best.is_none_or(|bb| gain > bb.0) {
                        best = Some((gain, k, cand));
                    }
                }
            }
            if let Some((_, k, cand)) = best {
                tour.remove(i);
                let k = if k > i { k - 1 } else { k };
                tour.insert(k + 1, cand);
                improved = true;
            }
            i += 1;
        }
        if !improved {
            break;
        }
    }
}

/// The repair phase's local search: first-improvement flips and 2-opt, best-insertion Or-opt,
/// on the full (crossings, violations, length) score; terminals never move. `eval` holds the
/// current tour and scores each candidate from the terms it changes (issue 19: scoring
/// every candidate in full made faces of n modules cost ~n⁴). `focus[k]`: item k may be
/// moved (flip, Or-opt) or start/end a reversal.
fn local_search(
    tour: &mut Vec<Item>,
    eval: &mut incremental::Incremental,
    focus: &[bool],
    passes: usize,
    geom_of: Option<&OrderProblem>,
) {
    let n = tour.len();
    let mut cur = eval.current();
    let mut run = eval.new_run();
    for _ in 0..passes {
        let mut improved = false;
        // flips
        for i in 0..n {
            if !focus[i] {
                continue;
            }
            if let Item::Mod(m, f) = tour[i]
                && eval.move_score(i, i, !f, &cur).is_some()
            {
                tour[i] = Item::Mod(m, !f);
                cur = eval.accept(tour);
                improved = true;
            }
        }
        // 2-opt on runs without terminals
        for i in 1..n {
            if matches!(tour[i], Item::Term(_)) {
                continue;
            }
            eval.begin_run(&mut run, tour, i);
            for j in i + 1..n {
                if matches!(tour[j], Item::Term(_)) {
                    break;
                }
                eval.extend_run(&mut run, tour);
                if !(focus[i] || focus[j]) {
                    continue;
                }
                if eval.run_score(&run, tour, &cur).is_some() {
                    reverse(tour, i, j);
                    cur = eval.accept(tour);
                    improved = true;
                    // the tour changed: the runs from i start again, up to this one
                    eval.begin_run(&mut run, tour, i);
                    for _ in i + 1..=j {
                        eval.extend_run(&mut run, tour);
                    }
                }
            }
        }
        // Or-opt: move one module anywhere, either way round
        for i in 0..n {
            if !focus[i] {
                continue;
            }
            let Item::Mod(m, f) = tour[i] else { continue };
            let mut best: Option<(Score, usize, bool)> = None;
            for pos in insertion_points(tour, i, geom_of.map(|p| (p, p.mods[m].centre))) {
                for nf in [f, !f] {
                    // better than the best so far is better than the current tour too
                    let bound = best.as_ref().map_or(cur, |b| b.0);
                    if let Some(s) = eval.move_score(i, pos, nf, &bound) {
                        best = Some((s, pos, nf));
                    }
                }
            }
            if let Some((_, pos, nf)) = best {
                tour.remove(i);
                tour.insert(pos, Item::Mod(m, nf));
                cur = eval.accept(tour);
                improved = true;
            }
        }
        if !improved {
            break;
        }
    }
}

/// Where Or-opt tries to put back the module at `i`: positions of the tour without it
/// (between its items `pos - 1` and `pos`), all of them on a short tour, else the
/// [`OR_OPT_NEAREST`] whose first item's exit lies nearest the module's centre (ties by
/// position), nearest first. The order is total, so selecting the nearest and sorting only
/// them gives what sorting all of them would.
fn insertion_points(tour: &[Item], i: usize, near: Option<(&OrderProblem, DVec2)>) -> Vec<usize> {
    let n = tour.len() - 1;
    let Some((p, centre)) = near.filter(|_| n > OR_OPT_NEAREST) else {
        return (1..=n).collect();
    };
    // item pos - 1 of the tour without the module at i
    let before = |pos: usize| tour[if pos - 1 < i { pos - 1 } else { pos }];
    let mut keyed: Vec<(f64, usize)> = (1..=n)
        .map(|pos| ((p.exit_of(before(pos)) - centre).length(), pos))
        .collect();
    let cmp = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
    keyed.select_nth_unstable_by(OR_OPT_NEAREST - 1, cmp);
    keyed.truncate(OR_OPT_NEAREST);
    keyed.sort_unstable_by(cmp);
    keyed.into_iter().map(|(_, pos)| pos).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_problem(n: usize) -> (Vec<ModGeom>, Vec<TermGeom>) {
        let mut mods = Vec::new();
        for i in 0..n {
            let c = DVec2::new((i % 4) as f64 * 7.0 + 4.5, (i / 4) as f64 * 6.0 + 4.0);
            mods.push(ModGeom {
                centre: c,
                din: c + DVec2::new(1.8, 1.0),
                dout: c + DVec2::new(-1.8, 1.0),
                gnd: Some(c + DVec2::new(-1.8, -1.1)),
            });
        }
        let terms = vec![
            // boundary points of the box [0,30]x[0,26] in counter-clockwise order
            TermGeom {
                entry: DVec2::new(10.0, 0.0),
                exit: DVec2::new(13.0, 0.0),
                entry_stub: None,
                exit_stub: None,
                boundary: true,
                pad_r: None,
            },
            TermGeom {
                entry: DVec2::new(30.0, 10.0),
                exit: DVec2::new(30.0, 13.0),
                entry_stub: None,
                exit_stub: None,
                boundary: true,
                pad_r: None,
            },
        ];
        (mods, terms)
    }

    /// The problem of [`grid_problem`]'s parts, without obstacles or a face, at the default
    /// rules.
    fn problem_of<'a>(mods: &'a [ModGeom], terms: &'a [TermGeom]) -> OrderProblem<'a> {
        OrderProblem {
            mods,
            terms,
            obstacles: &[],
            rules: DesignRules::default(),
            via_radius: DesignRules::default().via_radius(),
            face: None,
        }
    }

    #[test]
    fn tour_visits_every_module_once_in_terminal_order() {
        for n in [0, 1, 3, 8, 16] {
            let (mods, terms) = grid_problem(n);
            let p = problem_of(&mods, &terms);
            let (tour, s) = order_tour(&p);
            let mut seen: Vec<usize> = tour
                .iter()
                .filter_map(|i| {
                    if let Item::Mod(m, _) = i {
                        Some(*m)
                    } else {
                        None
                    }
                })
                .collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..n).collect::<Vec<_>>());
            let ts: Vec<usize> = tour
                .iter()
                .filter_map(|i| {
                    if let Item::Term(t) = i {
                        Some(*t)
                    } else {
                        None
                    }
                })
                .collect();
            assert_eq!(ts, vec![0, 1]);
            assert_eq!(s.crossings, 0, "n={n}");
        }
    }

    #[test]
    fn insertion_points_are_the_nearest_in_order_of_a_full_sort() {
        let (mods, terms) = grid_problem(24);
        let p = problem_of(&mods, &terms);
        let (tour, _) = order_tour(&p);
        for i in 1..tour.len() {
            let Item::Mod(m, _) = tour[i] else { continue };
            let centre = mods[m].centre;
            // what the search did before: the tour without the module, every position
            // sorted (stably) by distance, the first OR_OPT_NEAREST
            let mut without = tour.clone();
            without.remove(i);
            let mut all: Vec<usize> = (1..=without.len()).collect();
            all.sort_by(|&a, &b| {
                let da = (p.exit_of(without[a - 1]) - centre).length();
                let db = (p.exit_of(without[b - 1]) - centre).length();
                da.total_cmp(&db).then(a.cmp(&b))
            });
            all.truncate(OR_OPT_NEAREST);
            assert_eq!(
                insertion_points(&tour, i, Some((&p, centre))),
                all,
                "module at {i}"
            );
            let every: Vec<usize> = (1..tour.len()).collect();
            assert_eq!(insertion_points(&tour, i, None), every);
        }
    }
}
