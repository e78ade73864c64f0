//! Greedy gap filling of a valid layout: row layouts leave gaps at the domain boundary, where
//! single modules still fit at some edge angle.

use super::obb::{Obb, rot, sat};
use super::tri::Tri;
use super::tuning::PlaceTuning;
use glam::DVec2;

/// Margin kept from the domain edges by the lattice layouts and the gap filling (mm).
pub(crate) const LAT_EPS: f64 = 1e-7;

/// Uniform-grid bucket index of body centres, so a candidate is tested against its
/// neighbours only.
struct Grid {
    cell: f64,
    min: DVec2,
    nx: usize,
    ny: usize,
    b: Vec<Vec<usize>>,
}

impl Grid {
    fn new(dom: &Tri, cell: f64) -> Grid {
        let (min, max) = dom.bbox();
        let nx = (((max.x - min.x) / cell).floor() as usize + 1).min(4096);
        let ny = (((max.y - min.y) / cell).floor() as usize + 1).min(4096);
        Grid {
            cell,
            min,
            nx,
            ny,
            b: vec![Vec::new(); nx * ny],
        }
    }
    fn key(&self, p: DVec2) -> (usize, usize) {
        let q = (p - self.min) / self.cell;
        (
            (q.x.max(0.0) as usize).min(self.nx - 1),
            (q.y.max(0.0) as usize).min(self.ny - 1),
        )
    }
    fn add(&mut self, p: DVec2, i: usize) {
        let (x, y) = self.key(p);
        self.b[y * self.nx + x].push(i);
    }
    /// Bodies whose centre lies in the 3x3 block around `p`.
    fn near(&self, p: DVec2, out: &mut Vec<usize>) {
        out.clear();
        let (x, y) = self.key(p);
        for yy in y.saturating_sub(1)..=(y + 1).min(self.ny - 1) {
            for xx in x.saturating_sub(1)..=(x + 1).min(self.nx - 1) {
                out.extend_from_slice(&self.b[yy * self.nx + xx]);
            }
        }
    }
}

/// The layout being filled: its boxes, indexed by the grid.
struct Filled {
    grid: Grid,
    boxes: Vec<Obb>,
    near: Vec<usize>,
}

impl Filled {
    /// Whether a body at `p` with axes `(u, v)` and half extents `h` fits: inside the walls by
    /// `LAT_EPS` and apart from every neighbour by `LAT_EPS`.
    fn fits(&mut self, dom: &Tri, p: DVec2, (u, v): (DVec2, DVec2), h: DVec2) -> bool {
        let inside = (0..3).all(|e| dom.box_out(e, p, (u, v), h) <= -LAT_EPS);
        if !inside {
            return false;
        }
        let b = Obb { c: p, u, v, h };
        self.grid.near(p, &mut self.near);
        !self
            .near
            .iter()
            .any(|&j| sat(&self.boxes[j], &b, -LAT_EPS).is_some())
    }

    fn add(&mut self, b: Obb) {
        let i = self.boxes.len();
        self.grid.add(b.c, i);
        self.boxes.push(b);
    }
}

/// Greedily add bodies of half extents `h` into the free space of a valid layout `st` (bodies of
/// half extents `half`): candidate centres on a fine grid near the domain boundary (where row
/// layouts leave gaps), at the edge angles and their quarter turns, first fit, at most
/// `max_rects` bodies.
pub(crate) fn fill_gaps(
    dom: &Tri,
    half: &mut Vec<DVec2>,
    st: &mut Vec<(DVec2, f64)>,
    h: DVec2,
    tune: &PlaceTuning,
) {
    let cap = tune.max_rects;
    let rmax = half
        .iter()
        .chain(std::iter::once(&h))
        .map(|q| q.length())
        .fold(0.0, f64::max);
    let mut filled = Filled {
        grid: Grid::new(dom, 2.0 * rmax),
        boxes: Vec::with_capacity(st.len() + 16),
        near: Vec::new(),
    };
    for (i, &(c, a)) in st.iter().enumerate() {
        filled.add(Obb::new(c, a, half[i]));
    }
    // the candidate angles with their axes, turned once (not per grid point)
    let mut angles = Vec::with_capacity(6);
    for i in 0..3 {
        let a = dom.edge_angle(i);
        for a in [a, a + std::f64::consts::FRAC_PI_2] {
            angles.push((a, rot(a)));
        }
    }
    let step = (h.x.min(h.y) * tune.fill_step).max(1e-3);
    let (min, max) = dom.bbox();
    let nx = (((max.x - min.x) / step).ceil() as usize).min(2000);
    let ny = (((max.y - min.y) / step).ceil() as usize).min(2000);
    let band = h.length() * tune.fill_band;
    let mut added = 0;
    for iy in 0..=ny {
        for ix in 0..=nx {
            if added >= cap {
                return;
            }
            let p = min + DVec2::new(ix as f64, iy as f64) * step;
            let d = (0..3)
                .map(|e| dom.out(e, p))
                .fold(f64::NEG_INFINITY, f64::max);
            if d > 0.0 || d < -band {
                continue;
            }
            for &(a, axes) in &angles {
                if !filled.fits(dom, p, axes, h) {
                    continue;
                }
                filled.add(Obb {
                    c: p,
                    u: axes.0,
                    v: axes.1,
                    h,
                });
                half.push(h);
                st.push((p, a));
                added += 1;
                break;
            }
        }
    }
}
