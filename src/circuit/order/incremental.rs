//! The repair phase's score, kept up to date move by move (issue 19).
//!
//! The full score of a tour ([`OrderProblem::score_detail`]) is a sum of terms that each
//! depend on little: the length of each link; for each pair of links, their segment pairs
//! that cross or pass too near ([`OrderProblem::pair_hits`]); for each link and each piece
//! of copper it must clear, its segments that pass too near
//! ([`OrderProblem::copper_hits`]). A link is fixed by the two items it joins (flip states
//! included), a module's copper by its flip state. So a move that swaps a few links and
//! flips a few modules changes only the terms those appear in: a candidate's score is the
//! current one less the terms of the links it drops, plus the terms of the links it adds
//! (against the links it keeps and each other, and against all copper), plus the change of
//! the flipped modules' copper against the kept links.
//!
//! Crossings and violations are counts, so that sum is exact. The length is summed link by
//! link in tour order — the same additions in the same order as the full score — so every
//! comparison, and so every tour the repair phase chooses, is the one the full score gives;
//! the tests check the two agree on every candidate of a search.
//!
//! Why: the full score costs O(n²) per candidate and the repair phase tries O(n²)
//! candidates on a face of n modules. sqtorus-048's long faces carry up to 89 modules
//! (dome-081's about 26), and its router cost 7.5× the dome's per LED.
//!
//! The two kinds of move each have their scorer, which knows from the move alone what it
//! changes: [`moves`] a module moved or turned (Or-opt, flips), [`reversal`] a run of
//! modules reversed (2-opt). Two more savings keep the verdicts: a candidate whose dropped
//! links and moved copper alone leave it worse than the bound is turned down before its new
//! links are built (the new links' terms only add), and links are built once per problem,
//! not per candidate.

mod moves;
mod reversal;

pub(super) use reversal::Run;

use glam::DVec2;

use super::{Copper, Item, Link, OrderProblem, Score};
use crate::geom::{Aabb, point_segment_distance};
use crate::grid::BoxGrid as Grid;

/// No link built yet / a link not in the current tour.
const NONE: u32 = u32::MAX;

/// A link as the score sees it, built once per (from, to); its points, segment lengths and
/// module terms are in [`Links`].
#[derive(Clone, Copy)]
struct CachedLink {
    bb: Aabb,
    /// Where its points (and segment lengths) start, and how many there are.
    pts: u32,
    n_pts: u32,
    /// Its copper term against the copper no move changes (obstacles, connector pads).
    fixed_hits: usize,
    /// Where its module terms start, and how many: the modules whose vias it passes too
    /// near, with its copper term against them unflipped and flipped (modules with neither
    /// left out).
    mods: u32,
    n_mods: u32,
}

/// The links built so far, with the points, segment lengths and module terms of all of
/// them in one vector each: three allocations per link, made and freed again per problem,
/// were a third of the cost of building links (which is a fifth to a third of the
/// router's instructions).
#[derive(Default)]
struct Links {
    heads: Vec<CachedLink>,
    pts: Vec<DVec2>,
    /// One per point: the length of the segment it starts (0 after a link's last point).
    seg_len: Vec<f64>,
    mods: Vec<(usize, usize, usize)>,
}

impl Links {
    fn len(&self) -> usize {
        self.heads.len()
    }

    fn push(&mut self, pts: &[DVec2], bb: Aabb, fixed_hits: usize, mods: &[(usize, usize, usize)]) {
        self.heads.push(CachedLink {
            bb,
            pts: self.pts.len() as u32,
            n_pts: pts.len() as u32,
            fixed_hits,
            mods: self.mods.len() as u32,
            n_mods: mods.len() as u32,
        });
        self.pts.extend_from_slice(pts);
        (self.seg_len).extend(pts.windows(2).map(|w| (w[1] - w[0]).length()));
        self.seg_len.push(0.0);
        self.mods.extend_from_slice(mods);
    }

    fn bb(&self, id: u32) -> Aabb {
        self.heads[id as usize].bb
    }

    fn fixed_hits(&self, id: u32) -> usize {
        self.heads[id as usize].fixed_hits
    }

    fn pts(&self, id: u32) -> &[DVec2] {
        let h = &self.heads[id as usize];
        &self.pts[h.pts as usize..(h.pts + h.n_pts) as usize]
    }

    /// The lengths of its segments, in order.
    fn seg_len(&self, id: u32) -> &[f64] {
        let h = &self.heads[id as usize];
        &self.seg_len[h.pts as usize..(h.pts + h.n_pts - 1) as usize]
    }

    fn mods(&self, id: u32) -> &[(usize, usize, usize)] {
        let h = &self.heads[id as usize];
        &self.mods[h.mods as usize..(h.mods + h.n_mods) as usize]
    }
}

/// The score of the current tour, split into its terms, and the means to score a candidate
/// tour from it.
pub(super) struct Incremental<'p, 'a> {
    p: &'p OrderProblem<'a>,
    /// Trace width plus clearance: links whose boxes are farther apart have no pair term.
    min_tt: f64,
    /// Items' dense index range: terminals, then each module unflipped and flipped.
    n_items: usize,
    /// Link ids by `from * n_items + to`.
    ids: Vec<u32>,
    links: Links,
    /// Scratch for building a link: its points and module terms.
    scratch_pts: Link,
    scratch_mods: Vec<(usize, usize, usize)>,
    /// The fixed copper sorted by x, and how far from a link's box any of it can reach.
    fixed: Vec<Copper>,
    fixed_reach: f64,
    /// Modules binned by centre, and how far from a link's box any of a module's vias can
    /// reach.
    mod_grid: Grid,
    mod_reach: f64,
    /// Per module, how far its vias stand from its centre.
    spread: Vec<f64>,
    /// A via's clearance distance, for pruning one via against a link's box.
    via_reach: f64,
    /// The current tour: its link ids, each link id's position in it (or NONE), each
    /// module's flip.
    cur: Vec<u32>,
    pos: Vec<u32>,
    flip: Vec<bool>,
    /// Per position: the link's pair terms summed over the other links, the nonzero ones
    /// (other position, crossings, violations), and its copper term.
    pair: Vec<(usize, usize)>,
    near: Vec<Vec<(u32, usize, usize)>>,
    copper: Vec<usize>,
    /// Per module, the positions whose link has a copper term against it.
    by_module: Vec<Vec<u32>>,
    grid: Grid,
    score: Score,
    /// The current tour's items, and its length summed over its first k links (k = 0..=n),
    /// link by link as the full score sums it.
    items: Vec<Item>,
    prefix: Vec<f64>,
    /// Scratch for the tour being accepted: its link ids; stamps for the grid's look-ups.
    cand: Vec<u32>,
    stamp: Vec<u32>,
    stamp_now: u32,
}

impl<'p, 'a> Incremental<'p, 'a> {
    /// The evaluator of `tour` (which holds every module once).
    pub(super) fn new(p: &'p OrderProblem<'a>, tour: &[Item]) -> Self {
        let half = p.rules.trace_width / 2.0;
        let mut fixed = p.fixed_copper();
        fixed.sort_by(|a, b| a.at.x.total_cmp(&b.at.x));
        let fixed_reach = fixed.iter().map(|c| c.r).fold(0.0, f64::max) + half + p.rules.clearance;
        let via_reach = p.via_radius + half + p.rules.clearance;
        let spread: Vec<f64> = (p.mods.iter())
            .map(|m| {
                [Some(m.din), Some(m.dout), m.gnd]
                    .into_iter()
                    .flatten()
                    .map(|v| (v - m.centre).length())
                    .fold(0.0, f64::max)
            })
            .collect();
        let mod_reach = spread.iter().copied().fold(0.0, f64::max) + via_reach;
        let centres: Vec<Aabb> = (p.mods.iter())
            .map(|m| Aabb {
                min: m.centre,
                max: m.centre,
            })
            .collect();
        let mod_grid = Grid::with_cell(&centres, 0.0, mod_reach.max(0.5));
        let n_items = p.terms.len() + 2 * p.mods.len();
        let mut e = Incremental {
            p,
            min_tt: p.rules.trace_width + p.rules.clearance,
            n_items,
            ids: vec![NONE; n_items * n_items],
            links: Links::default(),
            scratch_pts: Vec::new(),
            scratch_mods: Vec::new(),
            fixed,
            fixed_reach,
            mod_grid,
            mod_reach,
            spread,
            via_reach,
            cur: Vec::new(),
            pos: Vec::new(),
            flip: vec![false; p.mods.len()],
            pair: Vec::new(),
            near: Vec::new(),
            copper: Vec::new(),
            by_module: vec![Vec::new(); p.mods.len()],
            grid: Grid::default(),
            score: Score::default(),
            items: Vec::new(),
            prefix: Vec::new(),
            cand: Vec::new(),
            stamp: Vec::new(),
            stamp_now: 0,
        };
        e.accept(tour);
        e
    }

    /// A fresh run state for [`Incremental::begin_run`].
    pub(super) fn new_run(&self) -> Run {
        Run::new(self.flip.len())
    }

    /// The current tour's score.
    pub(super) fn current(&self) -> Score {
        self.score
    }

    fn index(&self, it: Item) -> usize {
        match it {
            Item::Term(t) => t,
            Item::Mod(m, f) => self.p.terms.len() + 2 * m + f as usize,
        }
    }

    /// The id of the link from `a` to `b`, built on first use.
    fn link_id(&mut self, a: Item, b: Item) -> u32 {
        let key = self.index(a) * self.n_items + self.index(b);
        if self.ids[key] == NONE {
            self.ids[key] = self.links.len() as u32;
            self.pos.push(NONE);
            self.build_link(a, b);
        }
        self.ids[key]
    }

    /// Builds the link from `a` to `b` as the next one of `self.links`.
    fn build_link(&mut self, a: Item, b: Item) {
        let mut pts = std::mem::take(&mut self.scratch_pts);
        let mut mods = std::mem::take(&mut self.scratch_mods);
        pts.clear();
        mods.clear();
        self.p.link_into(a, b, &mut pts);
        let bb = Aabb::of(&pts);
        let from = (self.fixed).partition_point(|c| c.at.x < bb.min.x - self.fixed_reach);
        let to = (self.fixed).partition_point(|c| c.at.x <= bb.max.x + self.fixed_reach);
        let fixed_hits = self.fixed[from..to.max(from)]
            .iter()
            .filter(|c| c.foreign_to(a, b) && bb.near_point(c.at, self.fixed_reach))
            .map(|c| self.p.copper_hits(&pts, c.at, c.r))
            .sum();
        self.mod_grid.each(&bb, self.mod_reach, |m| {
            let c = self.p.mods[m].centre;
            let reach = self.spread[m] + self.via_reach;
            if bb.near_point(c, self.mod_reach)
                && (pts.windows(2)).any(|w| point_segment_distance(c, w[0], w[1]) < reach)
            {
                let hits = |f| self.module_hits(&pts, &bb, (a, b), m, f);
                let (h0, h1) = (hits(false), hits(true));
                if h0 + h1 > 0 {
                    mods.push((m, h0, h1));
                }
            }
        });
        self.links.push(&pts, bb, fixed_hits, &mods);
        self.scratch_pts = pts;
        self.scratch_mods = mods;
    }

    /// The pair term of two links, zero without looking when their boxes are apart.
    fn pair_of(&self, i: u32, j: u32) -> (usize, usize) {
        if !self.links.bb(i).near(&self.links.bb(j), self.min_tt) {
            return (0, 0);
        }
        self.hits_of(i, j)
    }

    /// The pair term of two links whose boxes are near.
    fn hits_of(&self, i: u32, j: u32) -> (usize, usize) {
        self.p.pair_hits(self.links.pts(i), self.links.pts(j))
    }

    /// The copper term of a link (points, box, ends) against module `m`'s vias with flip
    /// state `f`.
    fn module_hits(
        &self,
        pts: &[DVec2],
        bb: &Aabb,
        ends: (Item, Item),
        m: usize,
        f: bool,
    ) -> usize {
        self.p
            .module_copper(Item::Mod(m, f))
            .filter(|c| c.foreign_to(ends.0, ends.1) && bb.near_point(c.at, self.via_reach))
            .map(|c| self.p.copper_hits(pts, c.at, c.r))
            .sum()
    }

    /// The whole copper term of link `id`, each module flipped as `flipped(m)` says.
    fn copper_term(&self, id: u32, flipped: impl Fn(usize) -> bool) -> usize {
        let mods: usize = (self.links.mods(id).iter())
            .map(|&(m, h0, h1)| if flipped(m) { h1 } else { h0 })
            .sum();
        self.links.fixed_hits(id) + mods
    }

    /// How a copper term against module `m` (`h0` unflipped, `h1` flipped) changes when the
    /// module turns from its current flip.
    fn copper_change(&self, m: usize, h0: usize, h1: usize) -> i64 {
        let (now, was) = if self.flip[m] { (h0, h1) } else { (h1, h0) };
        now as i64 - was as i64
    }

    /// How the copper terms of the current links at the positions `kept` accepts change when
    /// module `m` turns from its current flip.
    fn kept_turn_change(&self, m: usize, kept: impl Fn(usize) -> bool) -> i64 {
        (self.by_module[m].iter())
            .map(|&k| k as usize)
            .filter(|&k| kept(k))
            .map(|k| {
                let (_, h0, h1) = self.mods_entry(self.cur[k], m);
                self.copper_change(m, h0, h1)
            })
            .sum()
    }

    /// The copper terms of link `id` against module `m` (unflipped, flipped).
    fn mods_entry(&self, id: u32, m: usize) -> (usize, usize, usize) {
        *(self.links.mods(id).iter())
            .find(|e| e.0 == m)
            .expect("indexed by its modules")
    }

    /// Calls `f` once for each current position whose link's box may be near `bb`.
    fn for_near(&mut self, bb: Aabb, mut f: impl FnMut(&Self, usize)) {
        if self.grid.is_empty() {
            return;
        }
        self.stamp_now = self.stamp_now.wrapping_add(1);
        if self.stamp_now == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.stamp_now = 1;
        }
        let (x0, x1, y0, y1) = self.grid.range(&bb, self.min_tt / 2.0);
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &k in self.grid.cell(x, y) {
                    if self.stamp[k as usize] != self.stamp_now {
                        self.stamp[k as usize] = self.stamp_now;
                        f(self, k as usize);
                    }
                }
            }
        }
    }

    /// The pair terms of link `id` with the current tour's links at the positions `keep`
    /// accepts.
    fn pairs_with_current(&mut self, id: u32, keep: impl Fn(usize) -> bool) -> (usize, usize) {
        let mut sum = (0, 0);
        self.for_near(self.links.bb(id), |e, k| {
            if keep(k) {
                let (c, v) = e.pair_of(id, e.cur[k]);
                sum = (sum.0 + c, sum.1 + v);
            }
        });
        sum
    }

    /// Adds link `id`'s length to `length` segment by segment, as the full score sums it.
    fn add_length(&self, length: &mut f64, id: u32) {
        for &l in self.links.seg_len(id) {
            *length += l;
        }
    }

    /// Fills `self.cand` with the link ids of `tour` and `self.prefix` with its running
    /// length, and returns its length, summed as the full score sums it.
    fn candidate_links(&mut self, tour: &[Item]) -> f64 {
        let n = tour.len();
        let mut cand = std::mem::take(&mut self.cand);
        let mut prefix = std::mem::take(&mut self.prefix);
        cand.clear();
        prefix.clear();
        let mut length = 0.0;
        for k in 0..n {
            prefix.push(length);
            let id = self.link_id(tour[k], tour[(k + 1) % n]);
            self.add_length(&mut length, id);
            cand.push(id);
        }
        prefix.push(length);
        self.cand = cand;
        self.prefix = prefix;
        length
    }

    /// Makes `tour` the current tour and returns its score (every term computed afresh).
    pub(super) fn accept(&mut self, tour: &[Item]) -> Score {
        let length = self.candidate_links(tour);
        for &id in &self.cur {
            self.pos[id as usize] = NONE;
        }
        self.cur.clone_from(&self.cand);
        self.items.clear();
        self.items.extend_from_slice(tour);
        for (k, &id) in self.cur.iter().enumerate() {
            self.pos[id as usize] = k as u32;
        }
        for &it in tour {
            if let Item::Mod(m, f) = it {
                self.flip[m] = f;
            }
        }
        let n = self.cur.len();
        let boxes: Vec<Aabb> = self.cur.iter().map(|&id| self.links.bb(id)).collect();
        self.grid = Grid::build(&boxes, self.min_tt / 2.0);
        self.stamp = vec![0; n];
        self.stamp_now = 0;
        let mut near: Vec<Vec<(u32, usize, usize)>> = vec![Vec::new(); n];
        for i in 0..n {
            let mut found = Vec::new();
            self.for_near(boxes[i], |e, k| {
                if k > i {
                    let (c, v) = e.pair_of(e.cur[i], e.cur[k]);
                    if c + v > 0 {
                        found.push((k, c, v));
                    }
                }
            });
            for (k, c, v) in found {
                near[i].push((k as u32, c, v));
                near[k].push((i as u32, c, v));
            }
        }
        self.pair = (near.iter())
            .map(|l| l.iter().fold((0, 0), |s, &(_, c, v)| (s.0 + c, s.1 + v)))
            .collect();
        self.near = near;
        self.copper = (self.cur.iter())
            .map(|&id| self.copper_term(id, |m| self.flip[m]))
            .collect();
        self.by_module.iter_mut().for_each(Vec::clear);
        for (k, &id) in self.cur.iter().enumerate() {
            for &(m, _, _) in self.links.mods(id) {
                self.by_module[m].push(k as u32);
            }
        }
        let crossings = self.pair.iter().map(|p| p.0).sum::<usize>() / 2;
        let violations =
            self.pair.iter().map(|p| p.1).sum::<usize>() / 2 + self.copper.iter().sum::<usize>();
        self.score = Score {
            crossings,
            violations,
            length,
        };
        self.score
    }
}

#[cfg(test)]
mod tests;
