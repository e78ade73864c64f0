//! Power budget: how much current a board may draw, and what limits it.
//!
//! Every LED at full white draws its rated channel currents (module data, from the
//! datasheet). Each patch is fed at its connector; the current of every face downstream
//! crosses the hinges between it and the connector. The vcc (F.Cu) and gnd (B.Cu) networks
//! are modelled as a tree of resistors over the real geometry:
//! - each hinge: its two vcc (or gnd) tracks in parallel, each `ρ_s · length / width`;
//! - each face's plane between two points a distance `d` apart: `ρ_s · d² / A` (a strip of the
//!   face's area A, d long), from where the supply enters the face (the connector, or the
//!   parent hinge) to each child hinge and to the face's centroid, where its LEDs' current
//!   is taken as drawn. Paths through one plane are added independently (a first-order model:
//!   it neither shares nor spreads current between them).
//!
//! with `ρ_s` the sheet resistance of the copper (resistivity 1.72·10⁻⁸ Ω·m at 20 °C over the
//! copper thickness, 35 µm for 1 oz: 0.49 mΩ per square). The limits:
//! - each hinge track's ampacity by IPC-2221 for external layers at a 10 °C rise:
//!   I = 0.048 · ΔT^0.44 · A^0.725 (A the cross-section in mil²);
//! - the connector's VCC and GND pins carry their patch's current: its pin rating (module data);
//! - the drop from the connector to every LED (vcc + gnd) keeps each LED at or above its
//!   minimum supply voltage from a 5.0 V supply.
//!
//! All currents scale with brightness, so the board's limit is full white scaled by the
//! tightest of these.

use serde::Serialize;

use glam::DVec2;

use crate::circuit::Led;
use crate::hinge::{HingeNet, HingeSpec};
use crate::rules::DesignRules;
use crate::unfold::Sheet;

/// Copper resistivity at 20 °C, Ω·m (PHYSICAL-FACTS: copper and current).
pub(crate) const COPPER_RESISTIVITY: f64 = 1.72e-8;
/// Supply voltage at the connector the budget assumes (the LEDs' nominal 5 V).
pub(crate) const SUPPLY_V: f64 = 5.0;
/// Allowed temperature rise of a track for its IPC-2221 ampacity, °C.
pub(crate) const TRACK_RISE_C: f64 = 10.0;
/// Bits per LED and bit rate of the WS2812 protocol: 24 bits at 800 kHz = 30 µs per LED.
pub(crate) const SECONDS_PER_LED: f64 = 24.0 / 800_000.0;

/// The `power` key of the report.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct PowerReport {
    /// Current of every LED at full white, A.
    pub full_white_a: f64,
    /// The most current the board may draw (full white scaled by the tightest limit), A.
    pub limit_a: f64,
    /// What sets `limit_a`: `connector pin`, `hinge track`, `voltage drop` or `none`.
    pub limited_by: String,
    /// Largest drop from the connector to an LED at full white (vcc + gnd), V.
    pub worst_drop_v: f64,
    /// Largest current through one hinge at full white, A.
    pub worst_hinge_a: f64,
    /// Highest frame rate of the longest chain (30 µs per LED plus the latch time), Hz.
    pub fps_max: f64,
    /// Inputs the budget used: supply, the LEDs' minimum supply, the pin rating, the
    /// ampacity of one vcc and one gnd hinge track.
    pub supply_v: f64,
    pub vdd_min_v: f64,
    pub pin_rating_a: f64,
    pub vcc_track_a: f64,
    pub gnd_track_a: f64,
}

/// IPC-2221 current capacity of an external track of `width` mm and `thickness` mm, A.
pub(crate) fn ipc2221_external(width: f64, thickness: f64, rise_c: f64) -> f64 {
    let mil = 1.0 / 0.0254;
    let area = (width * mil) * (thickness * mil);
    0.048 * rise_c.powf(0.44) * area.powf(0.725)
}

/// What the budget needs from the parts.
pub(crate) struct PartRatings {
    /// Minimum supply voltage of the LED, V.
    pub vdd_min: f64,
    /// Latch (reset) time of the LED, µs.
    pub reset_us: f64,
    /// Current rating of one connector contact, A.
    pub pin_rating: f64,
}

/// One face as the network sees it.
#[derive(Clone, Copy, Default)]
struct Node {
    /// Where the supply enters the face (sheet mm).
    hub: DVec2,
    /// Its own LEDs' current at full white, A.
    own: f64,
    /// Its own and all downstream faces' current, A.
    sub: f64,
    /// Drop from the connector to the hub, per rail (vcc, gnd), V.
    drop: [f64; 2],
}

/// Runs the budget. `connectors` gives each patch's connector centre on the sheet.
pub(crate) fn analyse(
    sheet: &Sheet,
    spec: &HingeSpec,
    rules: &DesignRules,
    leds: &[Led],
    connectors: &[DVec2],
    parts: &PartRatings,
) -> PowerReport {
    // Ω per square (the copper thickness is in mm)
    let rho_s = COPPER_RESISTIVITY / (rules.copper_thickness * 1e-3);
    let nf = sheet.face_at.len();
    let mut node = vec![Node::default(); nf];
    for l in leds {
        node[l.face].own += l.channel_ma.map_or(0.0, |c| c.iter().sum::<f64>()) / 1000.0;
    }
    let area = |f: usize| {
        let [a, b, c] = sheet.face(f).trimmed;
        ((b - a).perp_dot(c - a) / 2.0).abs().max(1e-9)
    };
    let centroid = |f: usize| {
        let [a, b, c] = sheet.face(f).trimmed;
        (a + b + c) / 3.0
    };
    let plane = |f: usize, a: DVec2, b: DVec2| rho_s * (a - b).length_squared() / area(f);
    // per rail, the resistance of one hinge: its two tracks (one per end) in parallel
    let hinge_r = |kind, len| {
        let mut g = [0.0f64; 2];
        for t in spec.copper(rules, kind, len) {
            let rail = match t.net {
                HingeNet::Vcc => 0,
                HingeNet::Gnd => 1,
                HingeNet::Data => continue,
            };
            let pl = t.path.polyline(0.05);
            let length: f64 = pl.windows(2).map(|w| (w[1] - w[0]).length()).sum();
            g[rail] += t.width / (rho_s * length.max(1e-9));
        }
        g.map(|g| if g > 0.0 { 1.0 / g } else { f64::INFINITY })
    };
    let vcc_track = ipc2221_external(spec.vcc_width(rules), rules.copper_thickness, TRACK_RISE_C);
    let gnd_track = ipc2221_external(spec.gnd_width(rules), rules.copper_thickness, TRACK_RISE_C);
    let mut full = 0.0;
    let mut worst_hinge = 0.0f64;
    // the tightest (allowed / actual) ratio at full white, and what sets it
    let mut k_best = (f64::INFINITY, "none");
    let mut worst_drop = 0.0f64;
    for (pi, p) in sheet.patches.iter().enumerate() {
        // subtree currents, deepest faces first
        let mut order: Vec<&crate::unfold::PlacedFace> = p.faces.iter().collect();
        order.sort_by_key(|f| std::cmp::Reverse(f.depth));
        for f in &order {
            node[f.face].sub += node[f.face].own;
            if let Some(h) = p.hinges.iter().find(|h| h.child == f.face) {
                let s = node[f.face].sub;
                node[h.parent].sub += s;
            }
        }
        let total = node[p.root].sub;
        full += total;
        if total > 0.0 {
            k_best = min_ratio(k_best, parts.pin_rating / total, "connector pin");
        }
        // drops, shallowest faces first
        node[p.root].hub = connectors
            .get(pi)
            .copied()
            .unwrap_or_else(|| centroid(p.root));
        order.reverse();
        for f in &order {
            for h in p.hinges.iter().filter(|h| h.parent == f.face) {
                let c = h.child;
                let i = node[c].sub;
                let w = spec.width(h.kind);
                let enter = h.to_sheet(DVec2::ZERO);
                let leave = h.to_sheet(DVec2::new(w, 0.0));
                let r_h = hinge_r(h.kind, h.length);
                let r_p = plane(f.face, node[f.face].hub, enter);
                node[c].hub = leave;
                let up = node[f.face].drop;
                node[c].drop = [0, 1].map(|rail| up[rail] + i * (r_p + r_h[rail]));
                worst_hinge = worst_hinge.max(i);
                if i > 0.0 {
                    k_best = min_ratio(k_best, 2.0 * vcc_track.min(gnd_track) / i, "hinge track");
                }
            }
            let n = node[f.face];
            if n.own > 0.0 {
                let r_c = plane(f.face, n.hub, centroid(f.face));
                let d = n.drop[0] + n.drop[1] + 2.0 * n.own * r_c;
                worst_drop = worst_drop.max(d);
            }
        }
    }
    let allowed_drop = SUPPLY_V - parts.vdd_min;
    if worst_drop > 0.0 {
        k_best = min_ratio(k_best, allowed_drop / worst_drop, "voltage drop");
    }
    let (limit_a, limited_by) = if k_best.0 < 1.0 {
        (full * k_best.0, k_best.1)
    } else {
        (full, "none")
    };
    let longest = (0..sheet.patches.len())
        .map(|pi| leds.iter().filter(|l| l.patch == pi).count())
        .max()
        .unwrap_or(0);
    let fps_max = if longest > 0 {
        1.0 / (longest as f64 * SECONDS_PER_LED + parts.reset_us * 1e-6)
    } else {
        0.0
    };
    PowerReport {
        full_white_a: round(full),
        limit_a: round(limit_a),
        limited_by: limited_by.into(),
        worst_drop_v: round(worst_drop),
        worst_hinge_a: round(worst_hinge),
        fps_max: round(fps_max),
        supply_v: SUPPLY_V,
        vdd_min_v: parts.vdd_min,
        pin_rating_a: parts.pin_rating,
        vcc_track_a: round(vcc_track),
        gnd_track_a: round(gnd_track),
    }
}

fn min_ratio(best: (f64, &'static str), r: f64, what: &'static str) -> (f64, &'static str) {
    if r < best.0 { (r, what) } else { best }
}

/// Four significant decimals: the report shows amperes and volts, not float noise.
fn round(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

#[cfg(test)]
mod tests {
    use super::*;

    /// PHYSICAL-FACTS' example: 1.2 mm × 35 µm ≈ 65 mil², 10 °C → ≈ 2.7 A.
    #[test]
    fn ipc2221_matches_the_worked_example() {
        let i = ipc2221_external(1.2, 0.035, 10.0);
        assert!((i - 2.7).abs() < 0.1, "{i}");
        // wider carries more, less than proportionally
        let j = ipc2221_external(2.4, 0.035, 10.0);
        assert!(j > i && j < 2.0 * i);
    }

    #[test]
    fn frame_time_is_30_us_per_led() {
        assert!((SECONDS_PER_LED - 30e-6).abs() < 1e-12);
    }
}
