//! The position-based overlap solver: from a CVT start, pairwise separating-axis pushes,
//! containment in the domain walls, a small pull toward the Voronoi-cell centroids (on the
//! spread domain) and one of several orientation strategies ([`Mode`]).

use super::TOL;
use super::cvt::voronoi_centroids;
use super::obb::{Bodies, SLOP, corners_on, rot};
use super::tri::Tri;
use super::tuning::PlaceTuning;
use glam::DVec2;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Orientation strategy of one solver run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Mode {
    /// Local x along the nearest domain edge (`false`) or local y along it (`true`).
    NearestEdge(bool),
    /// Every rectangle at this angle.
    Common(f64),
    /// Start along the nearest edge, then rotate freely from corner contacts.
    Free,
    /// Start at uniform random angles, then rotate freely from corner contacts.
    FreeRandom,
}

/// What is packed: the packing domain, the (untrimmed) domain of the distribution forces and
/// the grown half extents of every body (extra first).
pub(crate) struct PlaceProblem {
    pub(crate) dom: Tri,
    pub(crate) spread: Tri,
    /// grown half extents of every body (extra first)
    pub(crate) half: Vec<DVec2>,
}

/// Orientation strategies tried per count, in order.
pub(crate) fn modes(dom: &Tri) -> Vec<Mode> {
    // longest edge direction as the common angle
    let mut le = 0;
    let mut ll = 0.0;
    for i in 0..3 {
        let l = (dom.p[(i + 1) % 3] - dom.p[i]).length();
        if l > ll {
            ll = l;
            le = i;
        }
    }
    let a = dom.edge_angle(le);
    // measured on the reference triangle (inradius 7.3, 10 small modules): Free succeeds in ~30 %
    // of the tries, NearestEdge(false) in ~10 %, the others rarely (but they help elsewhere)
    vec![
        Mode::Free,
        Mode::NearestEdge(false),
        Mode::Free,
        Mode::Free,
        Mode::Common(a),
        Mode::Free,
        Mode::Free,
        Mode::NearestEdge(true),
        Mode::Free,
        Mode::FreeRandom,
        Mode::Free,
        Mode::Free,
    ]
}

/// Angle of the edge nearest to `q`, or its quarter turn: the `NearestEdge` orientation.
fn nearest_angle(dom: &Tri, q: DVec2, quarter: bool) -> f64 {
    let a = dom.edge_angle(dom.nearest_edge(q));
    if quarter {
        a + std::f64::consts::FRAC_PI_2
    } else {
        a
    }
}

/// The state of one solver run.
struct Run<'a> {
    pb: &'a PlaceProblem,
    mode: Mode,
    /// Whether contacts also rotate the bodies (the `Free` modes).
    rotate: bool,
    c: Vec<DVec2>,
    ang: Vec<f64>,
    /// `rot(ang[i])`, updated with every angle.
    axes: Vec<(DVec2, DVec2)>,
    /// inverse rotational inertia of each grown rectangle (unit mass)
    inv_i: Vec<f64>,
    radius: Vec<f64>,
    /// Voronoi-cell centroids the pull moves toward.
    target: Vec<DVec2>,
}

impl<'a> Run<'a> {
    /// CVT start on the packing domain (random points + Lloyd iterations), angles by `mode`.
    /// The random draws (points first, then angles) fix the run for a given seed.
    fn start(pb: &'a PlaceProblem, mode: Mode, rng: &mut ChaCha8Rng, tune: &PlaceTuning) -> Self {
        let n = pb.half.len();
        let dom = &pb.dom;
        let mut c: Vec<DVec2> = (0..n).map(|_| dom.sample(rng)).collect();
        for _ in 0..tune.lloyd_start {
            c = voronoi_centroids(&c, dom);
        }
        let ang: Vec<f64> = match mode {
            Mode::NearestEdge(q) => c.iter().map(|&p| nearest_angle(dom, p, q)).collect(),
            Mode::Common(a) => vec![a; n],
            Mode::Free => c
                .iter()
                .map(|&p| nearest_angle(dom, p, rng.random::<f64>() < 0.5))
                .collect(),
            Mode::FreeRandom => (0..n)
                .map(|_| rng.random::<f64>() * std::f64::consts::TAU)
                .collect(),
        };
        let inv_i: Vec<f64> = pb
            .half
            .iter()
            .map(|h| 3.0 / (h.x * h.x + h.y * h.y).max(1e-12))
            .collect();
        let radius: Vec<f64> = pb.half.iter().map(|h| h.length()).collect();
        let axes: Vec<(DVec2, DVec2)> = ang.iter().map(|&a| rot(a)).collect();
        let target = c.clone();
        Run {
            pb,
            mode,
            rotate: matches!(mode, Mode::Free | Mode::FreeRandom),
            c,
            ang,
            axes,
            inv_i,
            radius,
            target,
        }
    }

    /// Distribution pull toward the Voronoi-cell centroids on the untrimmed triangle.
    fn pull(&mut self, it: usize, pull: f64, tune: &PlaceTuning) {
        if it.is_multiple_of(tune.cell_every) {
            self.target = voronoi_centroids(&self.c, &self.pb.spread);
        }
        for i in 0..self.c.len() {
            let ci = self.c[i];
            self.c[i] = ci + (self.target[i] - ci) * pull;
        }
    }

    /// `NearestEdge`: re-align every body with the edge now nearest to it.
    fn realign(&mut self, q: bool) {
        for i in 0..self.c.len() {
            self.ang[i] = nearest_angle(&self.pb.dom, self.c[i], q);
            self.axes[i] = rot(self.ang[i]);
        }
    }

    /// Push every overlapping pair apart along its SAT axis (rotating them from the contact
    /// point in the `Free` modes). Returns the deepest penetration.
    fn pairwise_pushes(&mut self) -> f64 {
        let n = self.c.len();
        let half = &self.pb.half;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            for j in i + 1..n {
                let bodies = Bodies {
                    c: &self.c,
                    axes: &self.axes,
                    half,
                    radius: &self.radius,
                };
                let Some((pen, ax, from_i)) = bodies.overlap(i, j) else {
                    continue;
                };
                worst = worst.max(pen);
                let push = pen + SLOP;
                if self.rotate {
                    self.rotating_push(i, j, ax, from_i, push);
                } else {
                    self.c[i] -= ax * (push * 0.5);
                    self.c[j] += ax * (push * 0.5);
                }
            }
        }
        worst
    }

    /// Split a push of `push` along `ax` between bodies `i` and `j` as an impulse at the
    /// contact point (the deepest corner of the body that does not own the axis), so contacts
    /// turn the bodies into each other's orientation.
    fn rotating_push(&mut self, i: usize, j: usize, ax: DVec2, from_i: bool, push: f64) {
        let (c, ang, half, inv_i) = (&mut self.c, &mut self.ang, &self.pb.half, &self.inv_i);
        let axes = &mut self.axes;
        let p = if from_i {
            *corners_on(c[j], axes[j], half[j])
                .iter()
                .min_by(|a, b| a.dot(ax).total_cmp(&b.dot(ax)))
                .unwrap_or(&c[j])
        } else {
            *corners_on(c[i], axes[i], half[i])
                .iter()
                .max_by(|a, b| a.dot(ax).total_cmp(&b.dot(ax)))
                .unwrap_or(&c[i])
        };
        let ri = (p - c[i]).perp_dot(-ax);
        let rj = (p - c[j]).perp_dot(ax);
        let w = 2.0 + ri * ri * inv_i[i] + rj * rj * inv_i[j];
        let lam = push / w;
        c[i] -= ax * lam;
        c[j] += ax * lam;
        ang[i] += ri * inv_i[i] * lam;
        ang[j] += rj * inv_i[j] * lam;
        axes[i] = rot(ang[i]);
        axes[j] = rot(ang[j]);
    }

    /// Keep body `i` inside the walls: in the `Free` modes first by impulses at the deepest
    /// corner (which also turn it), then always by pure translation so the walls hold.
    /// Returns the deepest wall crossing.
    fn contain(&mut self, i: usize) -> f64 {
        let dom = &self.pb.dom;
        let h = self.pb.half[i];
        let mut worst: f64 = 0.0;
        if self.rotate {
            for _pass in 0..2 {
                for e in 0..3 {
                    let ne = dom.n[e];
                    let cs = corners_on(self.c[i], self.axes[i], h);
                    let (k, dmax) = cs.iter().map(|&q| dom.out(e, q)).enumerate().fold(
                        (0, f64::NEG_INFINITY),
                        |acc, (k, d)| {
                            if d > acc.1 { (k, d) } else { acc }
                        },
                    );
                    if dmax > 0.0 {
                        worst = worst.max(dmax);
                        let r = (cs[k] - self.c[i]).perp_dot(-ne);
                        let w = 1.0 + r * r * self.inv_i[i];
                        let lam = (dmax + SLOP) / w;
                        self.c[i] -= ne * lam;
                        self.ang[i] += r * self.inv_i[i] * lam;
                        self.axes[i] = rot(self.ang[i]);
                    }
                }
            }
        }
        for _pass in 0..2 {
            worst = worst.max(dom.push_inside(&mut self.c[i], self.axes[i], h));
        }
        worst
    }

    fn state(&self) -> Vec<(DVec2, f64)> {
        self.c
            .iter()
            .copied()
            .zip(self.ang.iter().copied())
            .collect()
    }
}

/// One solver run. Returns (centre, angle) per body when a valid layout was reached: the last
/// valid state, `settle` iterations after the first (spreading it), within `budget` + `settle`.
pub(crate) fn pack(
    pb: &PlaceProblem,
    mode: Mode,
    rng: &mut ChaCha8Rng,
    tune: &PlaceTuning,
) -> Option<Vec<(DVec2, f64)>> {
    let n = pb.half.len();
    if n == 0 {
        return Some(Vec::new());
    }
    let (budget, settle) = (tune.budget, tune.settle);
    let mut run = Run::start(pb, mode, rng, tune);
    let mut best: Option<Vec<(DVec2, f64)>> = None;
    let mut first_valid: Option<usize> = None;
    let mut pull_on = true;
    let mut it = 0;
    while it < budget + settle {
        if let Some(f) = first_valid
            && it >= f + settle
        {
            break;
        }
        if first_valid.is_none() && it >= budget {
            break;
        }
        // the pull is switched off in the last part of the budget so the layout can settle
        // into validity
        if it as f64 > budget as f64 * tune.pull_frac && first_valid.is_none() {
            pull_on = false;
        }
        if pull_on && n > 1 {
            run.pull(it, tune.pull, tune);
        }
        if let Mode::NearestEdge(q) = run.mode
            && it.is_multiple_of(tune.edge_every)
            && it < budget / 2
        {
            run.realign(q);
        }
        let mut worst = run.pairwise_pushes();
        for i in 0..n {
            worst = worst.max(run.contain(i));
        }
        if worst < TOL {
            // nothing needed fixing: the state is valid
            if first_valid.is_none() {
                first_valid = Some(it);
            }
            best = Some(run.state());
        }
        it += 1;
    }
    best
}
