//! The repair phase's one-module moves scored from the positions they change (issue 19).
//!
//! Or-opt takes the module at position `i` out of the tour and puts it back between two
//! other items, either way round; a flip is the same module put back into its own place
//! turned round. Either drops two or three links, adds as many and turns at most one
//! module, and which links those are follows from `i` and the insertion point alone. The
//! general candidate scorer found them by comparing every link of the candidate tour with
//! the current one — O(n) per candidate, with a table look-up per link, and the largest
//! part of the router's time on sqtorus-048's long faces (89 modules on the longest). Here
//! only the changed terms are touched.
//!
//! The length must still be summed link by link in the candidate's order, as the full score
//! sums it, for the comparisons to come out as they do with the full score. The links
//! before the first changed one are the current tour's, so that sum starts from the current
//! tour's running sum there (the same additions in the same order) and goes on from there.

use super::{Incremental, NONE};
use crate::circuit::order::{Item, Score, better};

/// What a move changes: the current positions whose links it drops, the links it adds (as
/// the items they join), and the order of the candidate's links from the first changed one
/// on (a slot is a current position's link or one of the added ones).
struct Change {
    /// The first `n` entries of `dropped` and `added` are used.
    dropped: [usize; 3],
    added: [(Item, Item); 3],
    n: usize,
    /// The candidate's links from position `first` on: `Cur(a, b)` the current links at
    /// `a..b`, `New(k)` added link `k`.
    order: [Slot; 5],
    first: usize,
}

#[derive(Clone, Copy)]
enum Slot {
    Cur(usize, usize),
    New(usize),
}

impl Incremental<'_, '_> {
    /// The score of the current tour with its module at position `i` taken out and put back
    /// at position `pos` of the tour without it (between that tour's items `pos - 1` and
    /// `pos`, `1 <= pos < n`) with flip `nf`, if it is better than `bound`; else None.
    /// `pos == i` with the flip changed is the module turned in place.
    pub(in crate::circuit::order) fn move_score(
        &mut self,
        i: usize,
        pos: usize,
        nf: bool,
        bound: &Score,
    ) -> Option<Score> {
        let Item::Mod(m, f) = self.items[i] else {
            unreachable!("only modules move")
        };
        if pos == i && nf == f {
            // the current tour itself
            return better(&self.score, bound).then_some(self.score);
        }
        let ch = self.change(i, pos, Item::Mod(m, nf));
        let flipped = (nf != f).then_some(m);
        let dropped = &ch.dropped[..ch.n];
        let kept = |k: usize| !dropped.contains(&k);
        let mut crossings = self.score.crossings as i64;
        let mut violations = self.score.violations as i64;
        // the dropped links: out go their pair terms (a pair of two dropped links counted
        // twice, so once back in) and their copper terms
        for &r in dropped {
            crossings -= self.pair[r].0 as i64;
            violations -= (self.pair[r].1 + self.copper[r]) as i64;
            for &(o, c, v) in &self.near[r] {
                if o as usize > r && dropped.contains(&(o as usize)) {
                    crossings += c as i64;
                    violations += v as i64;
                }
            }
        }
        // the kept links against the turned module's vias, moved
        if let Some(m) = flipped {
            violations += self.kept_turn_change(m, kept);
        }
        let worse = |c: i64, v: i64| (c, v) > (bound.crossings as i64, bound.violations as i64);
        if worse(crossings, violations) {
            return None;
        }
        // the added links: their copper, their pairs with the kept links and each other
        let mut ids = [NONE; 3];
        for (a, &(from, to)) in ch.added[..ch.n].iter().enumerate() {
            let id = self.link_id(from, to);
            ids[a] = id;
            let turned = |mm: usize| self.flip[mm] != (flipped == Some(mm));
            violations += self.copper_term(id, turned) as i64;
            let (c, v) = self.pairs_with_current(id, kept);
            crossings += c as i64;
            violations += v as i64;
            for &other in &ids[..a] {
                let (c, v) = self.pair_of(id, other);
                crossings += c as i64;
                violations += v as i64;
            }
            if worse(crossings, violations) {
                return None;
            }
        }
        // the length, link by link in the candidate's order
        let mut length = self.prefix[ch.first];
        for slot in &ch.order {
            match *slot {
                Slot::Cur(a, b) => {
                    for &id in &self.cur[a..b] {
                        self.add_length(&mut length, id);
                    }
                }
                Slot::New(k) => self.add_length(&mut length, ids[k]),
            }
        }
        let s = Score {
            crossings: crossings as usize,
            violations: violations as usize,
            length,
        };
        better(&s, bound).then_some(s)
    }

    /// The links the move of [`Incremental::move_score`] drops and adds, and the order of
    /// the candidate's links (`x` the moved module as it is put back).
    fn change(&self, i: usize, pos: usize, x: Item) -> Change {
        use Slot::{Cur, New};
        let n = self.items.len();
        let t = |k: usize| self.items[k % n];
        if pos == i {
            // turned in place: links i-1 and i give way to the turned module's
            let unused = (x, x);
            Change {
                dropped: [i - 1, i, 0],
                n: 2,
                added: [(t(i - 1), x), (x, t(i + 1)), unused],
                order: [New(0), New(1), Cur(i + 1, n), Cur(n, n), Cur(n, n)],
                first: i - 1,
            }
        } else if pos < i {
            // the candidate: .. t(pos-1) x t(pos) .. t(i-1) t(i+1) ..
            Change {
                dropped: [pos - 1, i - 1, i],
                n: 3,
                added: [(t(pos - 1), x), (x, t(pos)), (t(i - 1), t(i + 1))],
                order: [New(0), New(1), Cur(pos, i - 1), New(2), Cur(i + 1, n)],
                first: pos - 1,
            }
        } else {
            // the candidate: .. t(i-1) t(i+1) .. t(pos) x t(pos+1) ..
            Change {
                dropped: [i - 1, i, pos],
                n: 3,
                added: [(t(i - 1), t(i + 1)), (t(pos), x), (x, t(pos + 1))],
                order: [New(0), Cur(i + 1, pos), New(1), New(2), Cur(pos + 1, n)],
                first: i - 1,
            }
        }
    }
}
