//! Does a patch fit on a board of a given size, in some rotation (`--max-board WxH`)?
//!
//! Fabs price and panelise by board size and have a largest panel, so a user may ask that
//! every patch fit `W × H` mm. A patch's board outline lies inside the convex hull of its
//! trimmed faces (hinges only bridge the gap between two trimmed edges), so the test runs on
//! that hull: its extent along a direction is the same as the outline's.
//!
//! The rotation is searched, not solved: every hull edge direction (the minimum-area
//! bounding rectangle has a side on one, Freeman & Shapira 1975) plus every quarter degree.
//! A rotation is only ever *claimed* when the rotated hull really fits, so the search can miss
//! a fit in a sliver of angles between samples but never reports one that is not there.

use crate::fmath::Det as _;
use glam::DVec2;

use crate::geom::{Aabb, convex_hull, rotate};

/// A board size limit, mm. `w ≥ h` is not required: every rotation is tried.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaxBoard {
    pub w: f64,
    pub h: f64,
}

impl std::fmt::Display for MaxBoard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.w, self.h)
    }
}

impl std::str::FromStr for MaxBoard {
    type Err = String;
    /// `WxH` in mm, e.g. `150x150` or `100.5X80`.
    fn from_str(s: &str) -> Result<Self, String> {
        let [w, h] = sizes(s, "WxH", "150x100", "board sides", super::MAX_PANEL_MM)?;
        Ok(MaxBoard { w, h })
    }
}

/// `N` sizes in mm joined by `x` (`WxH`, `WxDxH`), each in (0, `max`]: the one parser of the
/// size flags (`--max-board`, `--max-print`). `form` and `example` go into the message.
pub(crate) fn sizes<const N: usize>(
    s: &str,
    form: &str,
    example: &str,
    what: &str,
    max: f64,
) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(['x', 'X']).collect();
    if parts.len() != N {
        return Err(format!("expected {form} in mm (e.g. {example}), got `{s}`"));
    }
    let mut out = [0.0; N];
    for (o, t) in out.iter_mut().zip(parts) {
        let v: f64 = t
            .trim()
            .parse()
            .map_err(|_| format!("`{t}` in `{s}` is not a number of mm"))?;
        if !(v.is_finite() && v > 0.0 && v <= max) {
            return Err(format!("{what} must be between 0 and {max} mm, got {t}"));
        }
        *o = v;
    }
    Ok(out)
}

/// A rotation that makes a point set fit, and the size it then has.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fit {
    /// Radians, counter-clockwise: rotate the patch by this to fit axis-aligned.
    pub angle: f64,
    /// Width and height of the rotated bounding box, mm.
    pub size: DVec2,
}

/// Angles tried besides the hull edge directions: every quarter degree of a half turn (a
/// half turn is enough: rotating by 180° keeps the box's size).
const SAMPLES: usize = 720;

/// Width and height of `hull` rotated by `a`.
fn extent(hull: &[DVec2], a: f64) -> DVec2 {
    let pts: Vec<DVec2> = hull.iter().map(|&p| rotate(p, a)).collect();
    let bb = Aabb::of(&pts);
    bb.max - bb.min
}

/// The candidate angles of a hull, in [0, π), sorted and deduplicated so the choice among
/// equally good ones is the same on every machine.
fn candidates(hull: &[DVec2]) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    let mut out: Vec<f64> = (0..SAMPLES)
        .map(|i| i as f64 * pi / SAMPLES as f64)
        .collect();
    for i in 0..hull.len() {
        let d = hull[(i + 1) % hull.len()] - hull[i];
        if d.length() > 1e-9 {
            // rotate by -θ to lay this edge along x
            out.push((-d.y.atan2_det(d.x)).rem_euclid(pi));
        }
    }
    out.sort_by(f64::total_cmp);
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    out
}

/// The best rotation putting `points` inside `max` (smallest bounding-box area, then the
/// smallest angle), or None when no rotation fits. Without a limit the patch stays as laid
/// out.
pub(crate) fn fit(points: &[DVec2], max: MaxBoard) -> Option<Fit> {
    let hull = convex_hull(points.to_vec());
    let eps = 1e-9;
    let mut best: Option<Fit> = None;
    for a in candidates(&hull) {
        let s = extent(&hull, a);
        if s.x <= max.w + eps && s.y <= max.h + eps {
            let better = match best {
                None => true,
                Some(b) => s.x * s.y < b.size.x * b.size.y - 1e-9,
            };
            if better {
                best = Some(Fit { angle: a, size: s });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(w: f64, h: f64, a: f64) -> Vec<DVec2> {
        [
            DVec2::ZERO,
            DVec2::new(w, 0.0),
            DVec2::new(w, h),
            DVec2::new(0.0, h),
        ]
        .map(|p| rotate(p, a))
        .to_vec()
    }

    /// A 100 × 20 rectangle turned by 37° fits a 101 × 21 board only when turned back
    /// (its axis-aligned box is far larger), and the rotation found makes it fit.
    #[test]
    fn a_turned_rectangle_is_turned_back() {
        let a = 37f64.to_radians();
        let pts = rect(100.0, 20.0, a);
        let f = fit(&pts, MaxBoard { w: 101.0, h: 21.0 }).expect("fits turned back");
        assert!((f.size.x - 100.0).abs() < 1e-6 && (f.size.y - 20.0).abs() < 1e-6);
        let turned: Vec<DVec2> = pts.iter().map(|&p| rotate(p, f.angle)).collect();
        let bb = Aabb::of(&turned);
        assert!(bb.max.x - bb.min.x <= 101.0 && bb.max.y - bb.min.y <= 21.0);
        // upright on a tall board: a quarter turn more
        let g = fit(&pts, MaxBoard { w: 21.0, h: 101.0 }).expect("fits upright");
        assert!((g.size.x - 20.0).abs() < 1e-6, "{g:?}");
        // diagonally on a square board: 120/√2 = 84.85 mm each way at 45°, so 86 × 86 fits and
        // 84 × 84 does not
        let d = fit(&pts, MaxBoard { w: 86.0, h: 86.0 }).expect("fits diagonally");
        assert!(d.size.x <= 86.0 && d.size.y <= 86.0);
        assert!(fit(&pts, MaxBoard { w: 84.0, h: 84.0 }).is_none());
    }

    /// A square of side 10 has a 14.14 mm diagonal: it fits 10 × 10 axis-aligned only, and
    /// the search never claims a fit that the rotated points do not have.
    #[test]
    fn claimed_fits_are_real() {
        let pts = rect(10.0, 10.0, 0.3);
        let f = fit(&pts, MaxBoard { w: 10.0, h: 10.0 }).expect("fits");
        let turned: Vec<DVec2> = pts.iter().map(|&p| rotate(p, f.angle)).collect();
        let bb = Aabb::of(&turned);
        assert!(bb.max.x - bb.min.x <= 10.0 + 1e-9 && bb.max.y - bb.min.y <= 10.0 + 1e-9);
        assert!(fit(&pts, MaxBoard { w: 9.99, h: 20.0 }).is_none());
    }

    #[test]
    fn parses_sizes() {
        let m: MaxBoard = "150x100".parse().unwrap();
        assert_eq!((m.w, m.h), (150.0, 100.0));
        assert!("150".parse::<MaxBoard>().is_err());
        assert!("0x10".parse::<MaxBoard>().is_err());
        assert!("axb".parse::<MaxBoard>().is_err());
        assert!("10x-3".parse::<MaxBoard>().is_err());
    }
}
