//! The housing over each LED module and the hole over the connector, from the module data:
//! a housing's open inside (its *cavity*) is the bounding box of the module's part
//! courtyards grown by the clearance, in the module's own frame, so it sits centred on the
//! parts it covers and follows the module's rotation. Its wall ring is the cavity grown by
//! the wall thickness; the lid covers both.

use glam::DVec2;

use crate::circuit::module::{Module, Part};
use crate::circuit::place::Rect;
use crate::kicad::footprint;

/// One housing: the cavity rectangle (module frame axes) and its wall.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Housing {
    /// Mesh face the module sits on.
    pub face: usize,
    /// Centre of the module rectangle as placed (what the footprints were instantiated at).
    pub module_centre: DVec2,
    /// Centre of the cavity: the centre of the module's part courtyards.
    pub centre: DVec2,
    /// Radians, counter-clockwise: the module's angle.
    pub angle: f64,
    /// Half size of the cavity (courtyards + clearance), along the module's x and y.
    pub half: DVec2,
    /// Wall thickness around the cavity.
    pub wall: f64,
    /// Top of the lid above the board: the diffuser's height, or lower near a concave fold
    /// ([`super::concave`]).
    pub top: f64,
    /// Outline of the wall ring as built (convex, counter-clockwise): the cavity grown by the
    /// wall, clipped where a concave fold needs it.
    pub ring: Vec<DVec2>,
}

impl Housing {
    /// Corners of the cavity grown by `by` (counter-clockwise).
    pub(crate) fn corners(&self, by: f64) -> [DVec2; 4] {
        rect_corners(self.centre, self.angle, self.half + DVec2::splat(by))
    }
}

/// Counter-clockwise corners of a rectangle of half size `half` about `centre`, turned `angle`.
pub(crate) fn rect_corners(centre: DVec2, angle: f64, half: DVec2) -> [DVec2; 4] {
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(sx, sy)| centre + crate::geom::rotate(DVec2::new(sx * half.x, sy * half.y), angle))
}

/// Bounding box (min, max) of the part courtyards of a module, in the module frame (origin at
/// its lower-left corner, y up). None when no part has a courtyard.
pub(crate) fn courtyard_box(m: &Module) -> Option<(DVec2, DVec2)> {
    let mut pts = Vec::new();
    for p in &m.parts {
        let Some((a, b)) = footprint::get(&p.footprint).and_then(|fp| fp.courtyard()) else {
            continue;
        };
        let at = DVec2::new(p.at[0], p.at[1]);
        for c in [a, DVec2::new(a.x, b.y), b, DVec2::new(b.x, a.y)] {
            pts.push(footprint::local_to_sheet(c, at, p.rotation));
        }
    }
    let first = *pts.first()?;
    Some(
        pts.iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))),
    )
}

/// The tallest part of a module and its height; Err names the first part without one.
pub(crate) fn tallest_part(m: &Module) -> Result<(&Part, f64), String> {
    let mut best: Option<(&Part, f64)> = None;
    for p in &m.parts {
        let Some(h) = &p.height else {
            return Err(format!(
                "module {}: part {} ({}) gives no height; a diffuser housing must clear it (add \"height\": {{\"mm\": ..., \"source\": ...}} to the part)",
                m.name, p.prefix, p.footprint
            ));
        };
        if best.is_none_or(|(_, b)| h.mm > b) {
            best = Some((p, h.mm));
        }
    }
    best.ok_or_else(|| format!("module {} has no parts", m.name))
}

/// The cavity of a placed module (or connector) `r`: its courtyard box grown by `clearance`,
/// as (centre, half size) in the sheet, turned by the module's angle.
pub(crate) fn cavity(m: &Module, r: &Rect, clearance: f64) -> Option<(DVec2, DVec2)> {
    let (lo, hi) = courtyard_box(m)?;
    let mid = (lo + hi) / 2.0;
    let centre = m.to_sheet(r.centre, r.angle, [mid.x, mid.y]);
    Some((centre, (hi - lo) / 2.0 + DVec2::splat(clearance)))
}

/// The housing over module rectangle `r` on `face`, `top` high.
pub(crate) fn housing(
    m: &Module,
    r: &Rect,
    face: usize,
    clearance: f64,
    wall: f64,
    top: f64,
) -> Option<Housing> {
    let (centre, half) = cavity(m, r, clearance)?;
    let ring = rect_corners(centre, r.angle, half + DVec2::splat(wall)).to_vec();
    Some(Housing {
        face,
        module_centre: r.centre,
        centre,
        angle: r.angle,
        half,
        wall,
        top,
        ring,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::circuit::module::builtin;

    /// The small module's parts: the EC15 courtyard (±1.1 mm about (3.86, 1.35)) and the 0603
    /// courtyard (±1.5 × ±0.73 mm, turned 90° about (1.88, 1.73)) give x 1.15…4.96 and
    /// y 0.23…3.23 in the module frame; the cavity is that box grown by the clearance and
    /// turns with the module.
    #[test]
    fn small_module_cavity_is_its_courtyard_box() {
        let m = builtin("small").unwrap();
        let (lo, hi) = courtyard_box(&m).unwrap();
        assert!((lo - DVec2::new(1.15, 0.23)).length() < 1e-9, "{lo}");
        assert!((hi - DVec2::new(4.96, 3.23)).length() < 1e-9, "{hi}");
        let r = Rect {
            centre: DVec2::new(10.0, 20.0),
            angle: std::f64::consts::FRAC_PI_2,
            size: m.size(),
        };
        let h = housing(&m, &r, 3, 0.1, 0.8, 3.0).unwrap();
        assert_eq!(h.ring, h.corners(0.8).to_vec());
        assert!((h.half - DVec2::new(1.905 + 0.1, 1.5 + 0.1)).length() < 1e-9);
        // box centre (3.055, 1.73) is 0.5 mm right of the module centre (2.555, 1.73): turned
        // 90° that is 0.5 mm up
        assert!(
            (h.centre - DVec2::new(10.0, 20.5)).length() < 1e-9,
            "{}",
            h.centre
        );
        let c = h.corners(0.0);
        assert!((c[0] - (h.centre + DVec2::new(1.6, -2.005))).length() < 1e-9);
        assert!(crate::geom::signed_area(&c) > 0.0);
    }

    #[test]
    fn tallest_part_names_a_part_without_height() {
        let m = builtin("small").unwrap();
        let (p, h) = tallest_part(&m).unwrap();
        assert_eq!(p.prefix, "C");
        assert_eq!(h, 0.9);
        let big = builtin("big").unwrap();
        let (p, h) = tallest_part(&big).unwrap();
        assert_eq!((p.prefix.as_str(), h), ("D", 1.7));
        let mut m2 = m.clone();
        m2.parts[1].height = None;
        let e = tallest_part(&m2).unwrap_err();
        assert!(e.contains("part C") && e.contains("height"), "{e}");
    }
}
