//! Row-lattice layouts for large counts: rows of modules stacked from one domain edge inward,
//! each row's orientation chosen by a dynamic program (~85-90 % density on large triangles,
//! where the CVT solver reaches ~61 %), the connector posed first, gaps filled afterwards.

use super::gaps::{LAT_EPS, fill_gaps};
use super::obb::{Obb, sat};
use super::tri::Tri;
use super::tuning::PlaceTuning;
use crate::fmath::Det as _;
use glam::DVec2;

/// Half extents and (centre, angle) state of a layout.
pub(crate) type Layout = (Vec<DVec2>, Vec<(DVec2, f64)>);

/// The domain seen from edge `e`: x along the edge from its first corner, y inward. The apex
/// (third corner) is at (`ax`, `hy`); the triangle's width at height y is `xl(y)..xr(y)`.
struct EdgeFrame {
    o: DVec2,
    ex: DVec2,
    ey: DVec2,
    len: f64,
    ax: f64,
    hy: f64,
}

impl EdgeFrame {
    fn new(dom: &Tri, e: usize) -> EdgeFrame {
        let o = dom.p[e];
        let ex = dom.t[e];
        let ey = -dom.n[e];
        let len = (dom.p[(e + 1) % 3] - o).length();
        let q2 = dom.p[(e + 2) % 3] - o;
        let (ax, hy) = (q2.dot(ex), q2.dot(ey));
        EdgeFrame {
            o,
            ex,
            ey,
            len,
            ax,
            hy,
        }
    }
    /// Left side of the triangle at height `y`.
    fn xl(&self, y: f64) -> f64 {
        self.ax * y / self.hy
    }
    /// Right side of the triangle at height `y`.
    fn xr(&self, y: f64) -> f64 {
        self.len + (self.ax - self.len) * y / self.hy
    }
    /// The domain point at frame coordinates (x, y).
    fn at(&self, x: f64, y: f64) -> DVec2 {
        self.o + self.ex * x + self.ey * y
    }
    fn angle(&self) -> f64 {
        self.ex.y.atan2_det(self.ex.x)
    }
}

/// Row layout aligned with one domain edge: rows of rectangles stacked from edge `e` inward; every
/// row picks its own orientation (local x or local y along the edge) by a small dynamic program
/// over the row heights that maximises the total count. Within a row the modules are spread with
/// equal gaps. Returns (centre, angle) of the grown half extents `h`.
pub(crate) fn lattice_edge(dom: &Tri, h: DVec2, e: usize, just: u8) -> Vec<(DVec2, f64)> {
    let g = h * 2.0;
    let fr = EdgeFrame::new(dom, e);
    let hy = fr.hy;
    if hy <= 0.0 || fr.len <= 0.0 {
        return Vec::new();
    }
    let ae = fr.angle();
    // orientation k: (width along the row, row height, angle)
    let ori = [(g.x, g.y, ae), (g.y, g.x, ae + std::f64::consts::FRAC_PI_2)];
    // interval of the row [y0, y0 + rh]: the rectangle-feasible x range and the count
    let row = |y0: f64, k: usize| -> (usize, f64, f64) {
        let (w, rh, _) = ori[k];
        let y1 = y0 + rh;
        if y1 > hy - LAT_EPS {
            return (0, 0.0, 0.0);
        }
        let l = fr.xl(y0).max(fr.xl(y1)) + LAT_EPS;
        let r = fr.xr(y0).min(fr.xr(y1)) - LAT_EPS;
        if r - l < w {
            return (0, l, r);
        }
        (((r - l) / w).floor() as usize, l, r)
    };
    let na = (hy / ori[0].1).floor() as usize + 1;
    let nb = (hy / ori[1].1).floor() as usize + 1;
    let y_of = |a: usize, b: usize| LAT_EPS + a as f64 * ori[0].1 + b as f64 * ori[1].1;
    // dp[a][b]: best count with a rows of orientation 0 and b rows of orientation 1 below
    let idx = |a: usize, b: usize| a * (nb + 1) + b;
    let mut dp = vec![(-1i64, usize::MAX, 0usize); (na + 1) * (nb + 1)];
    dp[0] = (0, usize::MAX, 0);
    let mut best = (0i64, 0usize);
    for a in 0..=na {
        for b in 0..=nb {
            let (v, _, _) = dp[idx(a, b)];
            if v < 0 {
                continue;
            }
            if v > best.0 {
                best = (v, idx(a, b));
            }
            let y0 = y_of(a, b);
            for k in 0..2 {
                let (cnt, _, _) = row(y0, k);
                if cnt == 0 {
                    continue;
                }
                let (a2, b2) = if k == 0 { (a + 1, b) } else { (a, b + 1) };
                if a2 > na || b2 > nb {
                    continue;
                }
                let nv = v + cnt as i64;
                if nv > dp[idx(a2, b2)].0 {
                    dp[idx(a2, b2)] = (nv, idx(a, b), k);
                }
            }
        }
    }
    // reconstruct the rows
    let mut out = Vec::new();
    let mut s = best.1;
    while s != 0 && dp[s].1 != usize::MAX {
        let (_, p, k) = dp[s];
        let (a, b) = (p / (nb + 1), p % (nb + 1));
        let y0 = y_of(a, b);
        let (cnt, l, r) = row(y0, k);
        let (w, rh, ang) = ori[k];
        let slack = r - l - cnt as f64 * w;
        // equal gaps, or all the slack at the right / left end (room for the gap filler)
        let (x0, gap) = match just {
            0 => (l + slack / (cnt as f64 + 1.0), slack / (cnt as f64 + 1.0)),
            1 => (l, 0.0),
            _ => (l + slack, 0.0),
        };
        for i in 0..cnt {
            let x = x0 + gap * i as f64 + w * (i as f64 + 0.5);
            out.push((fr.at(x, y0 + rh * 0.5), ang));
        }
        s = p;
    }
    out
}

/// Poses of the extra body (half extents `he`) tried with a lattice: along each edge, at both
/// ends and the middle.
fn extra_poses(dom: &Tri, he: DVec2) -> Vec<Option<(DVec2, f64)>> {
    let mut poses = Vec::new();
    for f in 0..3 {
        let fr = EdgeFrame::new(dom, f);
        let (y0, y1) = (2.0 * LAT_EPS, 2.0 * LAT_EPS + 2.0 * he.y);
        if y1 >= fr.hy {
            continue;
        }
        let l = fr.xl(y0).max(fr.xl(y1)) + 2.0 * LAT_EPS;
        let r = fr.xr(y0).min(fr.xr(y1)) - 2.0 * LAT_EPS;
        if r - l < 2.0 * he.x {
            continue;
        }
        let a = fr.angle();
        for x in [l + he.x, 0.5 * (l + r), r - he.x] {
            poses.push(Some((fr.at(x, y0 + he.y), a)));
        }
    }
    poses
}

/// A lattice `lat` of bodies with half extents `h` combined with the extra body at `pose`:
/// the extra first, then the lattice bodies that do not overlap it.
fn with_extra(lat: &[(DVec2, f64)], h: DVec2, (c, a): (DVec2, f64), he: DVec2) -> Layout {
    let mut half = Vec::with_capacity(lat.len() + 8);
    let mut st = Vec::with_capacity(lat.len() + 8);
    let eb = Obb::new(c, a, he);
    half.push(he);
    st.push((c, a));
    for &(p, b) in lat {
        if sat(&eb, &Obb::new(p, b, h), -LAT_EPS).is_none() {
            half.push(h);
            st.push((p, b));
        }
    }
    (half, st)
}

/// Best row layout over the three domain edges (with gap filling), modules of half extents `h`,
/// optional fixed body of half extents `he` first. Returns (half extents, state).
pub(crate) fn lattice_layout(dom: &Tri, h: DVec2, he: Option<DVec2>, tune: &PlaceTuning) -> Layout {
    let mut best: Layout = (Vec::new(), Vec::new());
    let mut best_n = 0usize;
    let mut cands: Vec<Layout> = Vec::new();
    for e in 0..3 {
        // (left/right-justified rows were measured: the gap filler gains nothing from them)
        let lat = lattice_edge(dom, h, e, 0);
        match he {
            None => {
                let mut half = Vec::with_capacity(lat.len() + 8);
                let mut st = Vec::with_capacity(lat.len() + 8);
                half.extend(std::iter::repeat_n(h, lat.len()));
                st.extend_from_slice(&lat);
                cands.push((half, st));
            }
            Some(he) => {
                for pose in extra_poses(dom, he).into_iter().flatten() {
                    cands.push(with_extra(&lat, h, pose, he));
                }
            }
        }
    }
    // gap-fill only the few most promising candidates (the filler is the costly part)
    cands.sort_by_key(|c| std::cmp::Reverse(c.1.len()));
    for (mut half, mut st) in cands.into_iter().take(tune.fill_cands) {
        fill_gaps(dom, &mut half, &mut st, h, tune);
        let n = st.len();
        if n > best_n {
            best_n = n;
            best = (half, st);
        }
    }
    best
}
