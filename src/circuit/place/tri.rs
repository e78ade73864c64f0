//! The convex domain triangle every placer algorithm works in, and the one "push a box back
//! inside the walls" step the solver and the relaxation share.

use super::obb::SLOP;
use crate::fmath::Det as _;
use glam::DVec2;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A convex CCW triangle with unit edge directions and outward normals.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tri {
    pub(crate) p: [DVec2; 3],
    /// outward unit normals
    pub(crate) n: [DVec2; 3],
    /// unit edge directions
    pub(crate) t: [DVec2; 3],
}

impl Tri {
    /// None when degenerate or not finite. Clockwise input is reordered.
    pub(crate) fn new(p: [DVec2; 3]) -> Option<Tri> {
        if !p.iter().all(|q| q.is_finite()) {
            return None;
        }
        let a2 = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        let scale = (p[1] - p[0])
            .length()
            .max((p[2] - p[1]).length())
            .max((p[0] - p[2]).length());
        let ok = a2.abs() > 1e-12 * scale * scale && scale > 0.0;
        if !ok {
            return None;
        }
        let p = if a2 > 0.0 { p } else { [p[0], p[2], p[1]] };
        let mut n = [DVec2::ZERO; 3];
        let mut t = [DVec2::ZERO; 3];
        for i in 0..3 {
            let d = (p[(i + 1) % 3] - p[i]).normalize();
            t[i] = d;
            n[i] = DVec2::new(d.y, -d.x);
        }
        Some(Tri { p, n, t })
    }

    pub(crate) fn area(&self) -> f64 {
        0.5 * (self.p[1] - self.p[0]).perp_dot(self.p[2] - self.p[0])
    }

    /// Direction angle of edge `i` (radians): the orientation of modules aligned with it.
    pub(crate) fn edge_angle(&self, i: usize) -> f64 {
        self.t[i].y.atan2_det(self.t[i].x)
    }

    /// Axis-aligned bounding box (min, max): the extent of the placer's grids.
    pub(crate) fn bbox(&self) -> (DVec2, DVec2) {
        let min = self.p[0].min(self.p[1]).min(self.p[2]);
        let max = self.p[0].max(self.p[1]).max(self.p[2]);
        (min, max)
    }

    /// Signed distance outside edge i (positive = outside).
    pub(crate) fn out(&self, i: usize, q: DVec2) -> f64 {
        (q - self.p[i]).dot(self.n[i])
    }

    /// How far a box (centre `c`, unit axes `(u, v)`, half extents `h`) reaches outside edge
    /// `e` (positive = outside): the centre's distance plus the box's support along the normal.
    pub(crate) fn box_out(&self, e: usize, c: DVec2, (u, v): (DVec2, DVec2), h: DVec2) -> f64 {
        let ne = self.n[e];
        self.out(e, c) + h.x * u.dot(ne).abs() + h.y * v.dot(ne).abs()
    }

    /// One pass over the three walls: translate the box (centre `c`) back inside every wall it
    /// crosses, by the crossing plus [`SLOP`] so the result is strictly inside. Returns the
    /// deepest crossing found (0 when the box was inside), which tells the caller whether the
    /// state was already valid.
    pub(crate) fn push_inside(&self, c: &mut DVec2, axes: (DVec2, DVec2), h: DVec2) -> f64 {
        let mut worst: f64 = 0.0;
        for e in 0..3 {
            let d = self.box_out(e, *c, axes, h);
            if d > 0.0 {
                worst = worst.max(d);
                *c -= self.n[e] * (d + SLOP);
            }
        }
        worst
    }

    /// Index of the nearest edge (to the line through it) from an inside point.
    pub(crate) fn nearest_edge(&self, q: DVec2) -> usize {
        let mut best = 0;
        let mut bd = f64::NEG_INFINITY;
        for i in 0..3 {
            let d = self.out(i, q); // negative inside; nearest = largest
            if d > bd {
                bd = d;
                best = i;
            }
        }
        best
    }

    /// Uniform random point inside (the solver's random start).
    pub(crate) fn sample(&self, rng: &mut ChaCha8Rng) -> DVec2 {
        let mut u: f64 = rng.random::<f64>();
        let mut v: f64 = rng.random::<f64>();
        if u + v > 1.0 {
            u = 1.0 - u;
            v = 1.0 - v;
        }
        self.p[0] + (self.p[1] - self.p[0]) * u + (self.p[2] - self.p[0]) * v
    }
}
