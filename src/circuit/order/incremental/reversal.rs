//! The 2-opt moves of the repair phase scored one step at a time (issue 19).
//!
//! For a fixed start `i`, local search tries reversing the runs `i..=j` for every `j` in
//! turn. Scored as whole candidates, each costs time in proportion to the run's length
//! (every link inside it changes: its modules are flipped), which made the reversals of
//! sqtorus-048's long faces — runs of 20 modules on average, 137 000 of them — cost the
//! router ten times the dome's per LED. Going from `j` to `j + 1` changes little, though:
//! one more current link drops out, one more module flips, one more reversed link joins
//! the run. [`Run`] keeps the terms of the run so far and updates them by that step; the
//! two links joining the run to the rest of the tour are scored afresh per `j`. The
//! counts are exact and the length is summed in tour order as in the full score, so the
//! search chooses as it did with the full score (the tests compare the two on every run).

use super::Incremental;
use crate::circuit::order::{Item, Score};
use crate::geom::Aabb;

/// The terms of reversing the run `i..=j` of the current tour, all as integers.
pub(in crate::circuit::order) struct Run {
    i: usize,
    j: usize,
    /// Sums over the dropped positions `i-1..=j` of their pair and copper terms, and the
    /// pair terms among them (counted twice in the sums).
    dropped_pair: (usize, usize),
    dropped_copper: usize,
    among_dropped: (usize, usize),
    /// The reversed inner links, `inner[k - i]` the link from flipped `x_{k+1}` to flipped
    /// `x_k`; their pair terms with each other and with the kept links, their copper terms
    /// with the run's modules flipped.
    inner: Vec<u32>,
    /// The inner links' boxes, beside each other for the pair tests' box check.
    inner_bb: Vec<Aabb>,
    among_inner: (usize, usize),
    inner_kept: (usize, usize),
    inner_copper: i64,
    /// The kept links' copper terms' change from the run's flipped modules.
    kept_change: i64,
    /// Per module: whether it is in the run (flipped), and the inner links with a copper
    /// term against it; the modules touched, to clear both.
    in_run: Vec<bool>,
    inner_of: Vec<Vec<u32>>,
    touched: Vec<usize>,
    /// Per position still kept that a longer run drops: its pair terms with the inner links
    /// (already in `inner_kept`, out again when it drops); the positions to clear.
    with_inner: Vec<(usize, usize)>,
    touched_pos: Vec<usize>,
}

impl Run {
    pub(in crate::circuit::order) fn new(modules: usize) -> Run {
        Run {
            i: 0,
            j: 0,
            dropped_pair: (0, 0),
            dropped_copper: 0,
            among_dropped: (0, 0),
            inner: Vec::new(),
            inner_bb: Vec::new(),
            among_inner: (0, 0),
            inner_kept: (0, 0),
            inner_copper: 0,
            kept_change: 0,
            in_run: vec![false; modules],
            inner_of: vec![Vec::new(); modules],
            touched: Vec::new(),
            with_inner: Vec::new(),
            touched_pos: Vec::new(),
        }
    }

    /// Whether position `k` keeps its current link when `i..=j` is reversed.
    fn kept(&self, k: usize) -> bool {
        k + 1 < self.i || k > self.j
    }
}

fn add(a: &mut (usize, usize), b: (usize, usize)) {
    a.0 += b.0;
    a.1 += b.1;
}

fn sub(a: &mut (usize, usize), b: (usize, usize)) {
    a.0 -= b.0;
    a.1 -= b.1;
}

fn module_of(it: Item) -> usize {
    match it {
        Item::Mod(m, _) => m,
        Item::Term(_) => unreachable!("a run holds modules only"),
    }
}

impl Incremental<'_, '_> {
    /// Starts the runs at `i` of `tour` (the current tour; `i >= 1`, `tour[i]` a module):
    /// the run `i..=i`, one module flipped in place.
    pub(in crate::circuit::order) fn begin_run(&mut self, run: &mut Run, tour: &[Item], i: usize) {
        for &m in &run.touched {
            run.in_run[m] = false;
            run.inner_of[m].clear();
        }
        run.touched.clear();
        for &k in &run.touched_pos {
            run.with_inner[k] = (0, 0);
        }
        run.touched_pos.clear();
        run.with_inner.resize(tour.len(), (0, 0));
        run.i = i;
        run.j = i;
        run.dropped_pair = (0, 0);
        run.dropped_copper = 0;
        run.among_dropped = (0, 0);
        run.inner.clear();
        run.inner_bb.clear();
        run.among_inner = (0, 0);
        run.inner_kept = (0, 0);
        run.inner_copper = 0;
        run.kept_change = 0;
        for k in [i - 1, i] {
            self.drop_position(run, k);
        }
        self.flip_into_run(run, module_of(tour[i]));
    }

    /// Moves position `k` (next after the dropped ones) from kept to dropped.
    fn drop_position(&self, run: &mut Run, k: usize) {
        add(&mut run.dropped_pair, self.pair[k]);
        run.dropped_copper += self.copper[k];
        let lo = run.i - 1;
        for &(o, c, v) in &self.near[k] {
            let o = o as usize;
            if o >= lo && o < k {
                add(&mut run.among_dropped, (c, v));
            }
        }
        let id = self.cur[k];
        // it was kept: out go its pairs with the inner links and its copper change
        sub(&mut run.inner_kept, run.with_inner[k]);
        for &(m, h0, h1) in self.links.mods(id) {
            if run.in_run[m] {
                run.kept_change -= self.copper_change(m, h0, h1);
            }
        }
    }

    /// Flips module `m` into the run: the kept links and inner links near its vias see it
    /// moved.
    fn flip_into_run(&self, run: &mut Run, m: usize) {
        run.in_run[m] = true;
        run.touched.push(m);
        run.kept_change += self.kept_turn_change(m, |k| run.kept(k));
        for &e in &run.inner_of[m] {
            let (_, h0, h1) = self.mods_entry(e, m);
            run.inner_copper += self.copper_change(m, h0, h1);
        }
    }

    /// Extends the run by one module: `i..=j` becomes `i..=j+1`.
    pub(in crate::circuit::order) fn extend_run(&mut self, run: &mut Run, tour: &[Item]) {
        let j = run.j;
        // position j+1 (x_{j+1} -> x_{j+2}) drops out; it counted as kept until now
        self.drop_position(run, j + 1);
        run.j = j + 1;
        self.flip_into_run(run, module_of(tour[j + 1]));
        // the new inner link, flipped x_{j+1} -> flipped x_j, with the flips as they are now
        let e = self.link_id(tour[j + 1].flipped(), tour[j].flipped());
        let bb = self.links.bb(e);
        let among = self.pairs_with_inner(run, e);
        add(&mut run.among_inner, among);
        // its pairs with the kept links; those with a position a longer run drops are
        // remembered there, to come out again when it does
        self.for_near(bb, |me, k| {
            if run.kept(k) {
                let hit = me.pair_of(e, me.cur[k]);
                if hit != (0, 0) {
                    add(&mut run.inner_kept, hit);
                    if k > run.j {
                        add(&mut run.with_inner[k], hit);
                        run.touched_pos.push(k);
                    }
                }
            }
        });
        run.inner_copper += self.copper_term(e, |m| self.flip[m] != run.in_run[m]) as i64;
        for &(m, _, _) in self.links.mods(e) {
            if run.inner_of[m].is_empty() && !run.in_run[m] {
                run.touched.push(m);
            }
            run.inner_of[m].push(e);
        }
        run.inner.push(e);
        run.inner_bb.push(bb);
    }

    /// The pair terms of link `e` with the run's inner links.
    fn pairs_with_inner(&self, run: &Run, e: u32) -> (usize, usize) {
        let bb = self.links.bb(e);
        let mut sum = (0, 0);
        for (&o, obb) in run.inner.iter().zip(&run.inner_bb) {
            if bb.near(obb, self.min_tt) {
                add(&mut sum, self.hits_of(e, o));
            }
        }
        sum
    }

    /// The score of `tour` with the run `i..=j` reversed (and its modules flipped), if it is
    /// better than `cur` (the current tour's); None when it is not. The terms of the two
    /// links that join the run to the rest only ever add, so a run already worse without
    /// them is turned down before they are built.
    pub(in crate::circuit::order) fn run_score(
        &mut self,
        run: &Run,
        tour: &[Item],
        cur: &Score,
    ) -> Option<Score> {
        let (i, j, n) = (run.i, run.j, tour.len());
        let mut crossings = self.score.crossings as i64 - run.dropped_pair.0 as i64
            + (run.among_dropped.0 + run.among_inner.0 + run.inner_kept.0) as i64;
        let mut violations = self.score.violations as i64 - run.dropped_pair.1 as i64
            + (run.among_dropped.1 + run.among_inner.1 + run.inner_kept.1) as i64
            + run.inner_copper
            + run.kept_change
            - run.dropped_copper as i64;
        let (c0, v0) = (cur.crossings as i64, cur.violations as i64);
        if (crossings, violations) > (c0, v0) {
            return None;
        }
        let b1 = self.link_id(tour[i - 1], tour[j].flipped());
        let b2 = self.link_id(tour[i].flipped(), tour[(j + 1) % n]);
        let mut p = self.pair_of(b1, b2);
        for b in [b1, b2] {
            violations += self.copper_term(b, |m| self.flip[m] != run.in_run[m]) as i64;
            add(&mut p, self.pairs_with_inner(run, b));
            if (crossings + p.0 as i64, violations + p.1 as i64) > (c0, v0) {
                return None;
            }
            add(&mut p, self.pairs_with_current(b, |k| run.kept(k)));
        }
        crossings += p.0 as i64;
        violations += p.1 as i64;
        if (crossings, violations) > (c0, v0) {
            return None;
        }
        // the length, link by link in the candidate's order
        let mut length = 0.0;
        let order = (self.cur[..i - 1].iter())
            .chain([&b1])
            .chain(run.inner.iter().rev())
            .chain([&b2])
            .chain(&self.cur[j + 1..n]);
        for &id in order {
            self.add_length(&mut length, id);
        }
        let s = Score {
            crossings: crossings as usize,
            violations: violations as usize,
            length,
        };
        crate::circuit::order::better(&s, cur).then_some(s)
    }
}
