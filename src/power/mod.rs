//! Power budget: how much current a board may draw, and what limits it.
//!
//! Every LED at full white draws its rated channel currents (module data, from the
//! datasheet). Each output's header ([`crate::feeds`]) feeds the patch's VCC and GND nets at
//! the supply voltage (one supply wired in a star to every header). The network is solved,
//! not estimated ([`nodal`]): per rail, one node per face at its centroid, where its LEDs'
//! current is drawn, joined as the hinge tree joins the faces by
//! - each hinge: its two vcc (or gnd) tracks in parallel, each `ρ_s · length / width`;
//! - the planes on both sides: between two points a distance `d` apart on a face of area A,
//!   `ρ_s · d² / A` (a strip of the face's area, d long) — from the parent face's centroid to
//!   where the hinge leaves it, and from where it enters the child to the child's centroid;
//! - each header: the plane from its pins to its face's centroid.
//!
//! with `ρ_s` the sheet resistance of the copper (resistivity 1.72·10⁻⁸ Ω·m at 20 °C over the
//! copper thickness, 35 µm for 1 oz: 0.49 mΩ per square). The LEDs are taken as constant
//! current loads (their drivers regulate the channel current above the minimum supply), so
//! the network is linear and every current scales with brightness. The limits:
//! - each hinge track's ampacity by IPC-2221 for external layers at a 10 °C rise:
//!   I = 0.048 · ΔT^0.44 · A^0.725 (A the cross-section in mil²), two tracks per rail;
//! - each header's VCC and GND pins carry their feed's current: its pin rating (module data);
//! - every face's supply (vcc − gnd at its centroid) stays at or above the LEDs' minimum
//!   supply voltage from a 5.0 V supply.
//!
//! The board's limit is full white scaled by the tightest of these.

use crate::fmath::Det as _;
pub(crate) mod nodal;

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
    /// How the currents were found: `nodal` (the network solved, [`nodal`]).
    pub solver: String,
    /// Current of every LED at full white, A.
    pub full_white_a: f64,
    /// The most current the board may draw (full white scaled by the tightest limit), A.
    pub limit_a: f64,
    /// What sets `limit_a`: `connector pin`, `hinge track`, `voltage drop` or `none`.
    pub limited_by: String,
    /// Largest drop from the supply to a face's LEDs at full white (vcc + gnd), V.
    pub worst_drop_v: f64,
    /// Lowest supply (vcc − gnd) of any face's LEDs at full white, V.
    pub lowest_led_v: f64,
    /// Largest current through one hinge (one rail) at full white, A.
    pub worst_hinge_a: f64,
    /// Highest frame rate of the longest chain (30 µs per LED plus the latch time), Hz.
    pub fps_max: f64,
    /// Inputs the budget used: supply, the LEDs' minimum supply, the pin rating, the
    /// ampacity of one vcc and one gnd hinge track.
    pub supply_v: f64,
    pub vdd_min_v: f64,
    pub reset_us: f64,
    pub pin_rating_a: f64,
    pub vcc_track_a: f64,
    pub gnd_track_a: f64,
}

/// A header feeding the network: its face and where its pins are on the sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FeedPoint {
    pub face: usize,
    pub at: DVec2,
}

/// The budget and the solved currents behind it, at full white.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    pub report: PowerReport,
    /// Per feed (in the order given): current through its VCC pin and its GND pin, A.
    pub feed_a: Vec<[f64; 2]>,
    /// Every LED's current at full white summed, A (unrounded).
    pub load_a: f64,
    /// The share of full white the tightest limit allows (1 when nothing limits).
    pub scale: f64,
}

/// IPC-2221 current capacity of an external track of `width` mm and `thickness` mm, A.
pub(crate) fn ipc2221_external(width: f64, thickness: f64, rise_c: f64) -> f64 {
    let mil = 1.0 / 0.0254;
    let area = (width * mil) * (thickness * mil);
    0.048 * rise_c.powf_det(0.44) * area.powf_det(0.725)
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

/// What the network carries at full white: every face's LEDs' current (A, by mesh face) and
/// how many LEDs each output's chain has (by channel).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Loads {
    pub face_a: Vec<f64>,
    pub channel_leds: Vec<usize>,
}

impl Loads {
    /// The loads of placed LEDs on a sheet of `faces` faces with `channels` outputs.
    pub(crate) fn of_leds(leds: &[Led], faces: usize, channels: usize) -> Loads {
        let mut l = Loads {
            face_a: vec![0.0; faces],
            channel_leds: vec![0; channels],
        };
        for x in leds {
            l.face_a[x.face] += x.full_white_a();
            if let Some(n) = l.channel_leds.get_mut(x.channel) {
                *n += 1;
            }
        }
        l
    }
}

/// Runs the budget. `feeds` gives every header; each patch must have at least one.
pub(crate) fn analyse(
    sheet: &Sheet,
    spec: &HingeSpec,
    rules: &DesignRules,
    loads: &Loads,
    feeds: &[FeedPoint],
    parts: &PartRatings,
) -> Analysis {
    // Ω per square (the copper thickness is in mm)
    let rho_s = COPPER_RESISTIVITY / (rules.copper_thickness * 1e-3);
    let own = &loads.face_a;
    let area = |f: usize| sheet.face(f).area().max(1e-9);
    let centroid = |f: usize| sheet.face(f).centroid();
    // a plane path is never taken as a perfect conductor: a feed right at a centroid gets a
    // square's resistance
    let plane =
        |f: usize, a: DVec2, b: DVec2| (rho_s * (a - b).length_squared() / area(f)).max(rho_s);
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
    let track = [
        ipc2221_external(spec.vcc_width(rules), rules.copper_thickness, TRACK_RISE_C),
        ipc2221_external(spec.gnd_width(rules), rules.copper_thickness, TRACK_RISE_C),
    ];
    let full: f64 = own.iter().sum();
    let mut feed_a = vec![[0.0f64; 2]; feeds.len()];
    let mut worst_hinge = 0.0f64;
    let mut lowest = SUPPLY_V;
    // the tightest (allowed / actual) ratio at full white, and what sets it
    let mut k_best = (f64::INFINITY, "none");
    for (pi, p) in sheet.patches.iter().enumerate() {
        let index = p.face_index();
        let mut nodes: [Vec<nodal::NodeIn>; 2] = [0, 1].map(|rail| {
            (p.faces.iter())
                .map(|f| nodal::NodeIn {
                    parent: None,
                    g_parent: 0.0,
                    g_source: 0.0,
                    // VCC: the load draws current out of the node; GND: it returns into it
                    inject: if rail == 0 { -own[f.face] } else { own[f.face] },
                })
                .collect()
        });
        for h in &p.hinges {
            let c = index[&h.child];
            let w = spec.width(h.kind);
            let enter = h.to_sheet(DVec2::ZERO);
            let leave = h.to_sheet(DVec2::new(w, 0.0));
            let r_h = hinge_r(h.kind, h.length);
            let r_planes = plane(h.parent, centroid(h.parent), enter)
                + plane(h.child, leave, centroid(h.child));
            for rail in 0..2 {
                nodes[rail][c].parent = Some(index[&h.parent]);
                nodes[rail][c].g_parent = 1.0 / (r_h[rail] + r_planes);
            }
        }
        let mine: Vec<usize> = (0..feeds.len())
            .filter(|&k| sheet.face_at[feeds[k].face].0 == pi)
            .collect();
        for &k in &mine {
            let f = feeds[k].face;
            let g = 1.0 / plane(f, feeds[k].at, centroid(f));
            for rail in &mut nodes {
                rail[index[&f]].g_source += g;
            }
        }
        let solved = [
            nodal::solve(&nodes[0], SUPPLY_V),
            nodal::solve(&nodes[1], 0.0),
        ];
        let [Some(vcc), Some(gnd)] = solved else {
            // a patch without a header has no supply: every face of it is dark
            if p.faces.iter().any(|f| own[f.face] > 0.0) {
                lowest = 0.0;
                k_best = (0.0, "connector pin");
            }
            continue;
        };
        for &k in &mine {
            let i = index[&feeds[k].face];
            // one feed of several on a face shares that face's source conductance evenly
            let on_face = mine
                .iter()
                .filter(|&&j| feeds[j].face == feeds[k].face)
                .count() as f64;
            feed_a[k] = [vcc.from_source[i] / on_face, -gnd.from_source[i] / on_face];
            let worst = feed_a[k][0].abs().max(feed_a[k][1].abs());
            if worst > 0.0 {
                k_best = min_ratio(k_best, parts.pin_rating / worst, "connector pin");
            }
        }
        for (i, f) in p.faces.iter().enumerate() {
            if nodes[0][i].parent.is_some() {
                for (rail, s) in [&vcc, &gnd].into_iter().enumerate() {
                    let a = s.from_parent[i].abs();
                    worst_hinge = worst_hinge.max(a);
                    if a > 0.0 {
                        k_best = min_ratio(k_best, 2.0 * track[rail] / a, "hinge track");
                    }
                }
            }
            if own[f.face] > 0.0 {
                lowest = lowest.min(vcc.v[i] - gnd.v[i]);
            }
        }
    }
    let worst_drop = SUPPLY_V - lowest;
    if worst_drop > 0.0 {
        k_best = min_ratio(
            k_best,
            (SUPPLY_V - parts.vdd_min) / worst_drop,
            "voltage drop",
        );
    }
    let (scale, limited_by) = if k_best.0 < 1.0 {
        (k_best.0, k_best.1)
    } else {
        (1.0, "none")
    };
    let longest = loads.channel_leds.iter().copied().max().unwrap_or(0);
    let report = PowerReport {
        solver: "nodal".into(),
        full_white_a: round(full),
        limit_a: round(full * scale),
        limited_by: limited_by.into(),
        worst_drop_v: round(worst_drop),
        lowest_led_v: round(lowest),
        worst_hinge_a: round(worst_hinge),
        fps_max: round(fps_of(longest, parts.reset_us)),
        supply_v: SUPPLY_V,
        vdd_min_v: parts.vdd_min,
        reset_us: parts.reset_us,
        pin_rating_a: parts.pin_rating,
        vcc_track_a: round(track[0]),
        gnd_track_a: round(track[1]),
    };
    Analysis {
        report,
        feed_a,
        load_a: full,
        scale,
    }
}

/// Frames per second of a chain of `leds` (30 µs each, then the latch); 0 for none.
pub(crate) fn fps_of(leds: usize, reset_us: f64) -> f64 {
    if leds == 0 {
        return 0.0;
    }
    1.0 / (leds as f64 * SECONDS_PER_LED + reset_us * 1e-6)
}

fn min_ratio(best: (f64, &'static str), r: f64, what: &'static str) -> (f64, &'static str) {
    if r < best.0 { (r, what) } else { best }
}

/// Four significant decimals: the report shows amperes and volts, not float noise.
pub(crate) fn round(x: f64) -> f64 {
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
