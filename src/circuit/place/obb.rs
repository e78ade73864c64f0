//! Oriented boxes and the separating-axis test (SAT) that every overlap check and push of the
//! placer is built on.

use crate::fmath::Det as _;
use glam::DVec2;

/// Extra push beyond the measured penetration, so solved layouts are strictly valid (mm).
pub(crate) const SLOP: f64 = 1e-6;

/// Unit local axes (x, y) of a body rotated by `a` radians.
pub(crate) fn rot(a: f64) -> (DVec2, DVec2) {
    let (s, c) = a.sin_cos_det();
    (DVec2::new(c, s), DVec2::new(-s, c))
}

/// The four corners (CCW) of a box with centre `c`, angle `a` and half extents `h`.
pub(crate) fn corners(c: DVec2, a: f64, h: DVec2) -> [DVec2; 4] {
    corners_on(c, rot(a), h)
}

/// [`corners`] from the box's unit axes (`rot` of its angle, which the solver keeps beside
/// every angle: its sine and cosine were most of the placer's time, computed afresh per
/// corner test).
pub(crate) fn corners_on(c: DVec2, (u, v): (DVec2, DVec2), h: DVec2) -> [DVec2; 4] {
    let (x, y) = (u * h.x, v * h.y);
    [c - x - y, c + x - y, c + x + y, c - x + y]
}

/// An oriented box: centre, unit axes, half extents.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Obb {
    pub(crate) c: DVec2,
    pub(crate) u: DVec2,
    pub(crate) v: DVec2,
    pub(crate) h: DVec2,
}

impl Obb {
    /// The box of a body at centre `c` and angle `a` with half extents `h`.
    pub(crate) fn new(c: DVec2, a: f64, h: DVec2) -> Obb {
        let (u, v) = rot(a);
        Obb { c, u, v, h }
    }
}

/// Separating-axis test between two oriented boxes. Returns the minimum penetration depth, its
/// unit axis pointing from A to B and whether that axis is one of A's, or None when separated
/// (penetration <= `tol` on some axis).
pub(crate) fn sat(a: &Obb, b: &Obb, tol: f64) -> Option<(f64, DVec2, bool)> {
    let (ca, ua, va, ha) = (a.c, a.u, a.v, a.h);
    let (cb, ub, vb, hb) = (b.c, b.u, b.v, b.h);
    let d = cb - ca;
    let mut best = f64::INFINITY;
    let mut axis = DVec2::X;
    let mut from_a = true;
    for (k, ax) in [ua, va, ub, vb].into_iter().enumerate() {
        let ra = ha.x * ua.dot(ax).abs() + ha.y * va.dot(ax).abs();
        let rb = hb.x * ub.dot(ax).abs() + hb.y * vb.dot(ax).abs();
        let dd = d.dot(ax);
        let pen = ra + rb - dd.abs();
        if pen.is_nan() || pen <= tol {
            return None;
        }
        if pen < best {
            best = pen;
            axis = if dd >= 0.0 { ax } else { -ax };
            from_a = k < 2;
        }
    }
    Some((best, axis, from_a))
}

/// Bodies of a layout in the form the pairwise pushes need: centres, unit axes, grown half
/// extents and bounding radii (for the cheap circle rejection before the SAT).
pub(crate) struct Bodies<'a> {
    pub(crate) c: &'a [DVec2],
    pub(crate) axes: &'a [(DVec2, DVec2)],
    pub(crate) half: &'a [DVec2],
    pub(crate) radius: &'a [f64],
}

impl Bodies<'_> {
    /// Penetration of bodies `i` and `j` (see [`sat`], touching counts as separated), after a
    /// bounding-circle rejection: the one pair test of the solver and the relaxation.
    pub(crate) fn overlap(&self, i: usize, j: usize) -> Option<(f64, DVec2, bool)> {
        let (c, axes, half) = (self.c, self.axes, self.half);
        let d = c[j] - c[i];
        let rr = self.radius[i] + self.radius[j];
        if d.length_squared() >= rr * rr {
            return None;
        }
        let bi = Obb {
            c: c[i],
            u: axes[i].0,
            v: axes[i].1,
            h: half[i],
        };
        let bj = Obb {
            c: c[j],
            u: axes[j].0,
            v: axes[j].1,
            h: half[j],
        };
        sat(&bi, &bj, 0.0)
    }
}
