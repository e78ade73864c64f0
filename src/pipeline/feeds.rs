//! `--outputs`: the chain cut into controller outputs ([`crate::feeds`]) and, with `auto`,
//! the smallest number of outputs for which the object reaches `--brightness` of full white
//! within every limit of the solved power network and refreshes at `--min-fps` on every
//! output.

use std::collections::BTreeSet;

use crate::circuit::solve::SolveError;
use crate::error::Error;
use crate::feeds::{FeedError, Feeds, choose};

use super::circuit::{feed_points, part_ratings, solve_with};
use super::config::{Outputs, connector_module, load_module};
use super::{Config, Design};

/// How many layouts the auto search places and routes (each a whole circuit stage) before it
/// gives up: the estimates are close, so the first or second meets the goal in practice.
const AUTO_LAYOUTS: usize = 4;

/// Lays the circuit out with the outputs `ask` wants.
pub(super) fn outputs(d: &mut Design, cfg: &Config, ask: Outputs) -> Result<(), Error> {
    match ask {
        Outputs::Count(n) => {
            let w = area_weights(d);
            fixed(d, cfg, n, &w)
        }
        Outputs::Auto => auto(d, cfg),
    }
}

/// Every face's trimmed area: where LEDs go, before any is placed.
fn area_weights(d: &Design) -> Vec<f64> {
    (0..d.mesh.faces.len())
        .map(|f| d.sheet.face(f).area())
        .collect()
}

/// Lays the circuit out with `n` outputs balanced by `weight`. A face the chooser picked
/// for a header that turns out too small for it is left out and the outputs are chosen again.
fn fixed(d: &mut Design, cfg: &Config, n: usize, weight: &[f64]) -> Result<(), Error> {
    let room = header_room(d)?;
    let mut excluded: BTreeSet<usize> = BTreeSet::new();
    loop {
        let feeds = choose(&d.sheet, n, weight, &|f| room[f] && !excluded.contains(&f))?;
        match solve_with(d, cfg, feeds.clone()) {
            Err(Error::Circuit(SolveError::ConnectorDoesNotFit { face, .. }))
                if feeds.at_face(face).is_some_and(|x| x.cut.is_some()) =>
            {
                excluded.insert(face);
            }
            r => return r,
        }
    }
}

/// Which faces have room for a header: the header and the modules' ways around it need
/// four times the header's area (the placer has the last word; a face it refuses is left
/// out and the outputs chosen again).
fn header_room(d: &Design) -> Result<Vec<bool>, Error> {
    let c = connector_module()?;
    let need = 4.0 * c.size[0] * c.size[1];
    Ok(area_weights(d).into_iter().map(|a| a >= need).collect())
}

/// What an auto run must reach.
struct Goal {
    brightness: f64,
    fps: f64,
}

impl Goal {
    fn describe(&self) -> String {
        let mut parts = Vec::new();
        if self.brightness > 0.0 {
            parts.push(format!("--brightness {}", self.brightness));
        }
        if self.fps > 0.0 {
            parts.push(format!("--min-fps {}", self.fps));
        }
        parts.join(" and ")
    }
}

/// What a laid-out circuit reaches: the share of full white its limits allow, the frame
/// rate of its slowest output, and what binds.
fn reached(d: &Design, goal: &Goal) -> Option<Reached> {
    let c = d.circuit.as_ref()?;
    Some(goal.judge(c.power.as_ref()?))
}

/// The smallest number of outputs that meets the goal. The first layout (one output per
/// patch) measures every face's load; from there the network is solved for 1, 2, … outputs
/// with those loads (milliseconds each) to find the smallest number that meets the goal,
/// which is then laid out and checked with the LEDs it really places — one more output if
/// the placed layout falls short.
fn auto(d: &mut Design, cfg: &Config) -> Result<(), Error> {
    let goal = Goal {
        brightness: cfg.brightness.unwrap_or(0.0),
        fps: cfg.min_fps.unwrap_or(0.0),
    };
    let base = d.board.clone();
    solve_with(d, cfg, Feeds::per_patch(&d.sheet))?;
    let Some(first) = reached(d, &goal) else {
        return Err(Error::Options(
            "--outputs auto needs the LEDs' power data: a module with LED currents, and not --place-only".into(),
        ));
    };
    if goal.met(&first) {
        return Ok(());
    }
    let ratings = part_ratings(&load_module(&cfg.module)?, &connector_module()?)
        .expect("reached() saw the power data");
    // one LED per output is as fast as a chain gets
    let fastest = crate::power::fps_of(1, ratings.reset_us);
    if goal.fps > fastest {
        return Err(FeedError::Unreachable {
            goal: goal.describe(),
            limit: format!("frame rate of a chain of one LED ({fastest:.0} frames/s)"),
            tried: d.sheet.patches.len(),
            best: first.0,
            fps: first.1,
        }
        .into());
    }
    let c = d.circuit.as_ref().expect("reached() saw the circuit");
    let faces = d.mesh.faces.len();
    let loads = crate::power::Loads::of_leds(&c.leds, faces, 1);
    let mut face_leds = vec![0usize; faces];
    for l in &c.leds {
        face_leds[l.face] += 1;
    }
    let eligible = header_room(d)?;
    // the network with `n` outputs and the first layout's loads
    let estimate = |d: &Design, n: usize| -> Result<Reached, FeedError> {
        let feeds = choose(&d.sheet, n, &loads.face_a, &|f| eligible[f])?;
        let owner = feeds.owners(&d.sheet);
        let mut channel_leds = vec![0usize; n];
        for (f, &k) in face_leds.iter().enumerate() {
            channel_leds[owner[f]] += k;
        }
        let l = crate::power::Loads {
            face_a: loads.face_a.clone(),
            channel_leds,
        };
        let a = crate::power::analyse(
            &d.sheet,
            &cfg.unfold.hinge,
            &cfg.rules,
            &l,
            &feed_points(&d.sheet, &feeds, &[]),
            &ratings,
        );
        Ok(goal.judge(&a))
    };
    let mut best = first;
    let mut best_n = d.sheet.patches.len();
    // no fewer than the headers' pins and the frame rate allow
    let full = loads.face_a.iter().sum::<f64>();
    let by_pins = (goal.brightness * full / ratings.pin_rating).ceil() as usize;
    let per_output = ((1.0 / goal.fps.max(1e-9) - ratings.reset_us * 1e-6)
        / crate::power::SECONDS_PER_LED)
        .floor()
        .max(1.0) as usize;
    let by_fps = face_leds.iter().sum::<usize>().div_ceil(per_output);
    let mut n = (best_n + 1).max(by_pins).max(by_fps);
    let mut laid_out = 0;
    loop {
        let e = match estimate(d, n) {
            Ok(e) => e,
            // more outputs than faces that can take a header: nothing more to try
            Err(FeedError::TooMany { .. }) => break,
            Err(e) => return Err(e.into()),
        };
        if better(&e, &best) {
            (best, best_n) = (e.clone(), n);
        }
        if goal.met(&e) {
            d.board = base.clone();
            d.circuit = None;
            fixed(d, cfg, n, &loads.face_a)?;
            let r = reached(d, &goal).expect("the first layout had power data");
            if goal.met(&r) {
                return Ok(());
            }
            if better(&r, &best) {
                (best, best_n) = (r, n);
            }
            laid_out += 1;
            if laid_out >= AUTO_LAYOUTS {
                break;
            }
        }
        n += 1;
    }
    Err(FeedError::Unreachable {
        goal: goal.describe(),
        limit: best.2,
        tried: best_n,
        best: best.0,
        fps: best.1,
    }
    .into())
}

/// Share of full white, frame rate of the slowest output, what binds.
type Reached = (f64, f64, String);

impl Goal {
    fn met(&self, r: &Reached) -> bool {
        r.0 >= self.brightness && r.1 >= self.fps
    }

    /// What a solved network reaches and what binds it: the power limit when the brightness
    /// falls short, else the frame rate when that does.
    fn judge(&self, a: &crate::power::Analysis) -> Reached {
        let limit = if a.scale < self.brightness || a.report.fps_max >= self.fps {
            a.report.limited_by.clone()
        } else {
            "frame rate of the longest output".to_string()
        };
        (a.scale, a.report.fps_max, limit)
    }
}

/// Brighter first, then faster.
fn better(a: &Reached, b: &Reached) -> bool {
    a.0 > b.0 || (a.0 == b.0 && a.1 > b.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Kirchhoff's current law on the solved network of dome-081 with 6 outputs: what the
    /// headers' VCC pins supply and what their GND pins take back each equal the LEDs' load
    /// to 1e-9 A.
    #[test]
    fn feed_currents_sum_to_the_load_on_the_dome() {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../shared/meshes/dome-081.obj");
        if !path.exists() {
            eprintln!(
                "\n*** SKIPPED feed_currents_sum_to_the_load_on_the_dome: {} not found ***\n",
                path.display()
            );
            return;
        }
        let mut cfg = Config::new(path, "dome.kicad_pcb".into());
        cfg.outputs = Some(Outputs::Count(6));
        let mut warnings = Vec::new();
        let mesh = super::super::design::load(&cfg, &mut warnings).unwrap();
        let mut d = super::super::design(mesh, "dome", &cfg).unwrap();
        super::super::circuit(&mut d, &cfg).unwrap();
        let c = d.circuit.as_ref().unwrap();
        assert_eq!(c.feeds.feeds.len(), 6);
        let a = c.power.as_ref().unwrap();
        assert!(a.load_a > 30.0, "{}", a.load_a);
        let vcc: f64 = a.feed_a.iter().map(|f| f[0]).sum();
        let gnd: f64 = a.feed_a.iter().map(|f| f[1]).sum();
        assert!((vcc - a.load_a).abs() < 1e-9, "{vcc} vs {}", a.load_a);
        assert!((gnd - a.load_a).abs() < 1e-9, "{gnd} vs {}", a.load_a);
        // several feeds share the load: none carries it all
        assert!(a.feed_a.iter().all(|f| f[0] < 0.5 * a.load_a));
    }
}
