//! Kerf hinges: every dimension of the full and half hinge lives here — the rigid and total
//! widths, the dihedral offset that trims the triangles (paper Eq. 1), the bend-limit fit that
//! picks half hinges, the Edge.Cuts pattern at each hinge end, the closed inner slot, and the
//! copper (vcc on F.Cu, gnd and data on B.Cu) that crosses the hinge.
//!
//! Geometry is described in a hinge-local frame: `u` runs across the hinge from the parent
//! (narrow) face at `u = 0` to the child (wide) face at `u = width`, `s` runs along the edge
//! with `s = 0` at the hinge centre and the ends at `±length/2`. The frame is right-handed,
//! so shapes map to the sheet by `origin + u·across + s·along` without mirroring.

use crate::fmath::Det as _;
use glam::DVec2;
use serde::Serialize;

use crate::board::CopperLayer;
use crate::geom::convex_hull;
use crate::path::ArcPath;
use crate::rules::DesignRules;

/// Full hinges have two torsion tracks and bend further; half hinges use one track and
/// less board area.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum HingeKind {
    Full,
    Half,
}

/// Hinge dimensions in mm (defaults: reference-facts §2.1 and the design rules of §11).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HingeSpec {
    /// Torsion track width `w_t`.
    pub track: f64,
    /// Inner slot width `d_i`.
    pub inner: f64,
    /// Outer slot width `d_o`.
    pub outer: f64,
}

impl Default for HingeSpec {
    fn default() -> Self {
        HingeSpec {
            track: 1.7,
            inner: 1.0,
            outer: 1.0,
        }
    }
}

/// Inset of the data I/O point from the trimmed edge on the wide side of a half hinge: the
/// chain planner puts it there, and the unfolder shrinks the wide side so its stub clears
/// the face's other edges.
pub(crate) const DATA_INSET_WIDE: f64 = 0.75;

/// Which end of a hinge (sign of `s`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    Minus,
    Plus,
}

impl End {
    pub fn sign(self) -> f64 {
        match self {
            End::Minus => -1.0,
            End::Plus => 1.0,
        }
    }
}

/// A copper trace through a hinge, in hinge-local coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct HingeTrace {
    pub net: HingeNet,
    pub layer: CopperLayer,
    pub width: f64,
    pub end: End,
    pub path: ArcPath,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum HingeNet {
    Vcc,
    Gnd,
    Data,
}

impl HingeSpec {
    /// Width of the rigid section `w_r`: it sets the dihedral offset and the support chamfer.
    pub fn rigid_width(&self, k: HingeKind) -> f64 {
        match k {
            HingeKind::Full => 2.0 * self.track + self.inner,
            HingeKind::Half => self.track,
        }
    }
    /// Total width across the hinge, from trimmed edge to trimmed edge.
    pub fn width(&self, k: HingeKind) -> f64 {
        match k {
            HingeKind::Full => 2.0 * (self.outer + self.track) + self.inner,
            HingeKind::Half => self.outer + self.track + self.inner,
        }
    }
    /// Shortest hinge whose cut pattern closes (the straight runs reach zero length).
    pub fn min_length(&self, k: HingeKind) -> f64 {
        match k {
            HingeKind::Full => 4.0 * self.track + self.outer + self.inner,
            HingeKind::Half => 4.0 * self.track + 2.0 * self.outer + self.inner,
        }
    }
    /// Dihedral offset δ (paper Eq. 1) removed from each triangle on either side of a hinge
    /// with bend angle `bend` (radians between the normals, 0 = flat).
    pub fn offset(&self, k: HingeKind, bend: f64) -> f64 {
        let theta = std::f64::consts::PI - bend;
        let d = match k {
            HingeKind::Full => self.outer,
            HingeKind::Half => self.inner,
        };
        d + self.rigid_width(k) / (2.0 * (theta / 2.0).sin_det())
    }
    /// `d_θ` of the support chamfer: `h = d_θ·cos(θ/2)` deep on convex edges.
    pub fn chamfer_dtheta(&self, k: HingeKind, bend: f64) -> f64 {
        let theta = std::f64::consts::PI - bend;
        self.rigid_width(k) / (2.0 * (theta / 2.0).sin_det())
    }

    /// Radius of the hinge-end arc of the torsion track(s), centred on the inner slot end.
    fn end_radius(&self) -> f64 {
        self.track + self.inner / 2.0
    }

    /// Edge.Cuts path at one hinge end, from the parent's trimmed edge (`u = 0`) to the
    /// child's (`u = width`), for a hinge of length `len`.
    pub fn end_pattern(&self, k: HingeKind, len: f64, end: End) -> ArcPath {
        let a = len / 2.0;
        let (t, dor) = (self.track, self.outer);
        let lever = t + dor / 2.0; // centre of the outer slot's round end
        let mut p = ArcPath::new(DVec2::new(0.0, lever));
        // outer slot end (Ø d_o) around (d_o/2, lever)
        p.arc(
            DVec2::new(dor / 2.0, lever - dor / 2.0),
            DVec2::new(dor, lever),
        );
        match k {
            HingeKind::Full => {
                let c = a - self.end_radius(); // centre of the track end semicircle
                let w = self.width(k);
                p.line(DVec2::new(dor, c));
                p.arc(DVec2::new(w / 2.0, a), DVec2::new(w - dor, c));
                p.line(DVec2::new(w - dor, lever));
                p.arc(
                    DVec2::new(w - dor / 2.0, lever - dor / 2.0),
                    DVec2::new(w, lever),
                );
            }
            HingeKind::Half => {
                let uc = dor + t + self.inner / 2.0; // inner slot centre line
                let c = a - dor / 2.0 - self.end_radius(); // inner slot end centre
                p.line(DVec2::new(dor, c));
                p.arc_around(DVec2::new(uc, c), -std::f64::consts::FRAC_PI_2);
                // concave fillet of the mill radius onto the wide face
                p.arc_around(DVec2::new(uc, a), std::f64::consts::FRAC_PI_2);
            }
        }
        if end == End::Minus {
            p = p.map(|q| DVec2::new(q.x, -q.y));
        }
        p
    }

    /// The closed inner slot (a hole in the board), counter-clockwise.
    pub fn inner_slot(&self, k: HingeKind, len: f64) -> ArcPath {
        let a = len / 2.0;
        let (u0, u1, c) = match k {
            HingeKind::Full => {
                let u0 = self.outer + self.track;
                (u0, u0 + self.inner, a - self.end_radius())
            }
            HingeKind::Half => {
                let u0 = self.outer + self.track;
                (
                    u0,
                    u0 + self.inner,
                    a - self.outer / 2.0 - self.end_radius(),
                )
            }
        };
        let um = (u0 + u1) / 2.0;
        let r = self.inner / 2.0;
        let mut p = ArcPath::new(DVec2::new(u1, -c));
        p.line(DVec2::new(u1, c));
        p.arc(DVec2::new(um, c + r), DVec2::new(u0, c));
        p.line(DVec2::new(u0, -c));
        p.arc(DVec2::new(um, -c - r), DVec2::new(u1, -c));
        p
    }

    /// Convex hull of the hinge's torsion material (tracks and their rounded ends, without
    /// the levers), in hinge-local coordinates: what must keep the milling clearance from
    /// every piece of board the hinge is not attached to.
    pub fn track_hull(&self, k: HingeKind, len: f64) -> Vec<DVec2> {
        let a = len / 2.0;
        let w = self.width(k);
        let r = self.end_radius();
        // 45-degree cut tangent to the round end: conservative and convex
        let kk = r * (std::f64::consts::SQRT_2 - 1.0);
        let u0 = self.outer;
        let pts = match k {
            HingeKind::Full => {
                let c = a - r;
                let uc = w / 2.0;
                let u1 = w - self.outer;
                vec![
                    DVec2::new(u0, -c - kk),
                    DVec2::new(uc - kk, -a),
                    DVec2::new(uc + kk, -a),
                    DVec2::new(u1, -c - kk),
                    DVec2::new(u1, c + kk),
                    DVec2::new(uc + kk, a),
                    DVec2::new(uc - kk, a),
                    DVec2::new(u0, c + kk),
                ]
            }
            HingeKind::Half => {
                let c = a - self.outer / 2.0 - r;
                let uc = self.outer + self.track + self.inner / 2.0;
                vec![
                    DVec2::new(u0, -c - kk),
                    DVec2::new(uc - kk, -c - r),
                    DVec2::new(w, -a),
                    DVec2::new(w, a),
                    DVec2::new(uc - kk, c + r),
                    DVec2::new(u0, c + kk),
                ]
            }
        };
        convex_hull(pts)
    }

    /// Width of the vcc track on F.Cu: the torsion track less the edge clearance each side.
    pub fn vcc_width(&self, r: &DesignRules) -> f64 {
        self.track - 2.0 * r.edge_clearance
    }

    /// Width of the gnd track on B.Cu, which shares the torsion track with one data trace.
    pub fn gnd_width(&self, r: &DesignRules) -> f64 {
        self.track - (2.0 * r.edge_clearance + r.trace_width + r.clearance)
    }

    /// The hinge copper a rule set leaves must still be copper: the gnd track beside the data
    /// trace at least a trace wide, the slots at least the mill.
    pub fn check(&self, r: &DesignRules) -> Result<(), String> {
        let gnd = self.gnd_width(r);
        if gnd < r.trace_width {
            return Err(format!(
                "the {} mm hinge track leaves a {gnd:.2} mm gnd track beside the data trace \
                 (edge clearance twice, trace width and clearance taken off): less than one trace width",
                self.track
            ));
        }
        if self.inner < r.mill || self.outer < r.mill {
            return Err(format!(
                "the hinge slots ({} / {} mm) are narrower than the {} mm mill",
                self.inner, self.outer, r.mill
            ));
        }
        Ok(())
    }

    /// Copper crossing the hinge: for each end, vcc (F.Cu, centred on the track), gnd and one
    /// data trace (B.Cu). Each trace starts `plane_inset` inside the parent face (data: on its
    /// trimmed edge) and ends the same way in the child.
    pub fn copper(&self, r: &DesignRules, k: HingeKind, len: f64) -> Vec<HingeTrace> {
        let t = self.track;
        let vcc_w = self.vcc_width(r);
        let gnd_w = self.gnd_width(r);
        // fractional position across the track, measured from the inner-slot side
        let data_t = (t - (r.edge_clearance + r.trace_width / 2.0)) / t;
        let gnd_t = (r.edge_clearance + gnd_w / 2.0) / t;
        let specs = [
            (HingeNet::Vcc, CopperLayer::F, vcc_w, 0.5, 0.0),
            (HingeNet::Gnd, CopperLayer::B, gnd_w, gnd_t, 0.0),
            (HingeNet::Data, CopperLayer::B, r.trace_width, data_t, 0.0),
        ];
        let mut out = Vec::new();
        for end in [End::Minus, End::Plus] {
            for &(net, layer, width, frac, inset) in &specs {
                let path = self.trace_path(k, len, frac, inset);
                let path = if end == End::Minus {
                    path.map(|q| DVec2::new(q.x, -q.y))
                } else {
                    path
                };
                out.push(HingeTrace {
                    net,
                    layer,
                    width,
                    end,
                    path,
                });
            }
        }
        out
    }

    /// Centre line of a trace at fraction `frac` of the track (from the inner slot side),
    /// entering `inset` into both faces; the `+s` end.
    fn trace_path(&self, k: HingeKind, len: f64, frac: f64, inset: f64) -> ArcPath {
        let a = len / 2.0;
        let (t, dor) = (self.track, self.outer);
        let lever = t + dor / 2.0;
        let w = self.width(k);
        let r1 = dor / 2.0 + (1.0 - frac) * t; // around the outer slot end
        let s_lever = lever - r1; // where it crosses the lever
        let mut p = ArcPath::new(DVec2::new(-inset, s_lever));
        p.line(DVec2::new(dor / 2.0, s_lever));
        p.arc_around(DVec2::new(dor / 2.0, lever), std::f64::consts::FRAC_PI_2);
        match k {
            HingeKind::Full => {
                let c = a - self.end_radius();
                p.line(DVec2::new(p.last().x, c));
                p.arc_around(DVec2::new(w / 2.0, c), -std::f64::consts::PI);
                p.line(DVec2::new(p.last().x, lever));
                p.arc_around(
                    DVec2::new(w - dor / 2.0, lever),
                    std::f64::consts::FRAC_PI_2,
                );
                p.line(DVec2::new(w + inset, p.last().y));
            }
            HingeKind::Half => {
                let uc = dor + t + self.inner / 2.0;
                let c = a - dor / 2.0 - self.end_radius();
                p.line(DVec2::new(p.last().x, c));
                p.arc_around(DVec2::new(uc, c), -std::f64::consts::FRAC_PI_2);
                p.line(DVec2::new(w + inset, p.last().y));
            }
        }
        p
    }
}

/// Bend-limit data of the paper's Fig. 5 (linear fits of the authors' measurements).
pub(crate) mod bend {
    /// Safe bending angle of a full hinge of length `len` mm, in degrees.
    pub(crate) fn full_safe_angle_deg(len: f64) -> f64 {
        if len < 9.0 {
            0.0
        } else if len > 21.0 {
            180.0
        } else {
            26.26 + (len - 8.97) * (180.0 - 26.26) / (20.92 - 8.97)
        }
    }
    /// Shortest hinge that bends `angle_deg` safely.
    pub(crate) fn safe_length(angle_deg: f64) -> f64 {
        9.0 + 12.0 * angle_deg / 180.0
    }
    /// Half hinges are used below 40 % of the full hinge's safe angle (Fig. 5, green).
    pub(crate) const HALF_FRACTION: f64 = 0.4;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_match_reference() {
        let h = HingeSpec::default();
        assert!((h.width(HingeKind::Full) - 6.4).abs() < 1e-12);
        assert!((h.width(HingeKind::Half) - 3.7).abs() < 1e-12);
        assert!((h.rigid_width(HingeKind::Full) - 4.4).abs() < 1e-12);
        assert!((h.min_length(HingeKind::Full) - 8.8).abs() < 1e-12);
        assert!((h.min_length(HingeKind::Half) - 9.8).abs() < 1e-12);
        // flat: 3.2 per side for full, 1.85 for half; 90 degrees full: 4.11
        assert!((h.offset(HingeKind::Full, 0.0) - 3.2).abs() < 1e-12);
        assert!((h.offset(HingeKind::Half, 0.0) - 1.85).abs() < 1e-12);
        let o = h.offset(HingeKind::Full, std::f64::consts::FRAC_PI_2);
        assert!((o - (1.0 + 2.2 / (std::f64::consts::FRAC_PI_4).sin_det())).abs() < 1e-12);
    }

    #[test]
    fn end_pattern_spans_the_hinge() {
        let h = HingeSpec::default();
        for k in [HingeKind::Full, HingeKind::Half] {
            let len = 15.0;
            for end in [End::Minus, End::Plus] {
                let p = h.end_pattern(k, len, end);
                assert!((p.start.x).abs() < 1e-12);
                assert!((p.last().x - h.width(k)).abs() < 1e-12);
                for q in p.polyline(0.1) {
                    assert!(q.y.abs() <= len / 2.0 + 1e-9, "{k:?} {q}");
                }
            }
        }
    }

    #[test]
    fn copper_keeps_edge_clearance_from_slots() {
        let h = HingeSpec::default();
        for (r, k) in [DesignRules::jlcpcb(), DesignRules::pcbway()]
            .into_iter()
            .flat_map(|r| [(r, HingeKind::Full), (r, HingeKind::Half)])
        {
            let len = 12.0;
            let slot = h.inner_slot(k, len).polyline(0.02);
            let ends: Vec<Vec<DVec2>> = [End::Minus, End::Plus]
                .iter()
                .map(|&e| h.end_pattern(k, len, e).polyline(0.02))
                .collect();
            for tr in h.copper(&r, k, len) {
                let pts = tr.path.polyline(0.02);
                for &q in &pts {
                    for poly in std::iter::once(&slot).chain(ends.iter()) {
                        for w in poly.windows(2) {
                            let d = crate::geom::point_segment_distance(q, w[0], w[1]);
                            assert!(
                                d >= tr.width / 2.0 + r.edge_clearance - 1e-3,
                                "{k:?} {:?} at {q}: {d}",
                                tr.net
                            );
                        }
                    }
                }
            }
        }
    }
}
