//! The circuit stage of a run: every face placed, ordered, routed and verified in parallel,
//! then the board's items emitted and the power budget worked out.

use crate::circuit::Led;
use crate::circuit::chain::FaceTask;
use crate::circuit::module::Module;
use crate::circuit::solve::{FaceLayout, SolveError, layout_face};
use crate::error::Error;
use crate::feeds::Feeds;
use crate::report::{Failures, Leds};

use super::config::{connector_module, load_module};
use super::{Config, Design};

/// The circuit stage's result.
pub struct Circuit {
    /// Per-face work (chain terminals, domains) and the solved faces.
    pub tasks: Vec<FaceTask>,
    pub layouts: Vec<FaceLayout>,
    /// Chain-ordered LEDs, as the LED map lists them (empty with --place-only).
    pub leds: Vec<Led>,
    pub counts: Leds,
    pub failures: Failures,
    /// CPU seconds of placer, router and verifier summed over the faces.
    pub cpu: [f64; 3],
    /// The controller outputs the chain is cut into (one per patch without `--outputs`).
    pub feeds: Feeds,
    /// The power budget and the solved feed currents (None with --place-only, or when the
    /// module has no LED data).
    pub power: Option<crate::power::Analysis>,
}

/// A progress bar over the faces, on a terminal only (the `cli` feature).
#[cfg(feature = "cli")]
fn progress(faces: usize, show: bool) -> Option<indicatif::ProgressBar> {
    if !show {
        return None;
    }
    let b = indicatif::ProgressBar::new(faces as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} faces {elapsed}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b.set_prefix("placing and routing");
    Some(b)
}

/// Without a terminal there is no bar (a page shows the stages itself).
#[cfg(not(feature = "cli"))]
fn progress(_faces: usize, _show: bool) -> Option<NoBar> {
    None
}

#[cfg(not(feature = "cli"))]
struct NoBar;

#[cfg(not(feature = "cli"))]
impl NoBar {
    fn inc(&self, _: u64) {}
    fn finish_and_clear(&self) {}
}

/// Places, orders, routes and verifies every face (in parallel), then emits the board's
/// items; the result goes into `d.circuit`. With `--outputs` the chain is cut into that many
/// controller outputs first ([`super::feeds`]).
pub fn circuit(d: &mut Design, cfg: &Config) -> Result<(), Error> {
    match cfg.outputs {
        None => solve_with(d, cfg, Feeds::per_patch(&d.sheet)),
        Some(ask) => super::feeds::outputs(d, cfg, ask),
    }
}

/// The circuit with the chain cut into `feeds`: added to `d.board`, result in `d.circuit`.
/// On an error the board is as it was.
pub(super) fn solve_with(d: &mut Design, cfg: &Config, feeds: Feeds) -> Result<(), Error> {
    use rayon::prelude::*;
    let module = load_module(&cfg.module)?;
    let connector = connector_module()?;
    let tasks = crate::circuit::chain::plan(
        &d.sheet,
        &cfg.unfold.hinge,
        &cfg.rules,
        &d.mesh.face_edges,
        &feeds.cuts(),
    );
    let bar = progress(tasks.len(), cfg.progress);
    let done = std::sync::atomic::AtomicUsize::new(0);
    cfg.tell("placing and routing", 0, tasks.len());
    let results: Vec<_> = tasks
        .par_iter()
        .map(|t| {
            let r = layout_face(t, &module, &connector, &cfg.solve, &cfg.rules);
            if let Some(b) = &bar {
                b.inc(1);
            }
            let n = 1 + done.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            cfg.tell("placing and routing", n, tasks.len());
            r
        })
        .collect::<Vec<_>>();
    let layouts = first_error_in_face_order(results, tasks.len())?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let counts = Leds {
        max: layouts.iter().map(|l| l.max_placed).sum(),
        r#final: layouts.iter().map(|l| l.modules.len()).sum(),
    };
    let failures = Failures {
        router: layouts.iter().map(|l| l.router_failures).sum(),
        verifier: layouts.iter().map(|l| l.verifier_failures).sum(),
    };
    let mut cpu = [0.0; 3];
    for l in &layouts {
        for (c, s) in cpu.iter_mut().zip(l.seconds) {
            *c += s;
        }
    }
    let mut leds = Vec::new();
    if !cfg.solve.place_only {
        let a = crate::circuit::emit::emit(
            &mut d.board,
            &d.sheet,
            &cfg.unfold.hinge,
            &cfg.rules,
            &tasks,
            &layouts,
            &module,
            &connector,
            &feeds,
        );
        leds = a.leds;
    }
    let power = power_budget(d, cfg, &module, &connector, &layouts, &leds, &feeds);
    d.circuit = Some(Circuit {
        tasks,
        layouts,
        leds,
        counts,
        failures,
        cpu,
        feeds,
        power,
    });
    Ok(())
}

/// The solved faces, or the first failing face's error in task order (not whichever thread
/// was first), a connector that does not fit before anything else: the caller can fix that.
fn first_error_in_face_order(
    results: Vec<Result<FaceLayout, SolveError>>,
    faces: usize,
) -> Result<Vec<FaceLayout>, Error> {
    let first_err = (results.iter())
        .position(|r| matches!(r, Err(SolveError::ConnectorDoesNotFit { .. })))
        .or_else(|| results.iter().position(|r| r.is_err()));
    let mut layouts = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(l) => layouts.push(l),
            Err(e) if Some(i) == first_err => return Err(e.into()),
            Err(_) => {}
        }
    }
    if layouts.len() != faces {
        return Err(Error::Internal("a face failed without an error".into()));
    }
    Ok(layouts)
}

/// The power budget of an assembled board, from the module data of its parts, fed at every
/// output's header.
fn power_budget(
    d: &Design,
    cfg: &Config,
    module: &Module,
    connector: &Module,
    layouts: &[FaceLayout],
    leds: &[Led],
    feeds: &Feeds,
) -> Option<crate::power::Analysis> {
    let ratings = part_ratings(module, connector)?;
    if leds.is_empty() {
        return None;
    }
    let points = feed_points(&d.sheet, feeds, layouts);
    let loads = crate::power::Loads::of_leds(leds, d.mesh.faces.len(), feeds.feeds.len());
    Some(crate::power::analyse(
        &d.sheet,
        &cfg.unfold.hinge,
        &cfg.rules,
        &loads,
        &points,
        &ratings,
    ))
}

/// What the budget needs from the module data: the LED's minimum supply and latch time, the
/// connector's contact rating (None when the parts carry no such data).
pub(super) fn part_ratings(
    module: &Module,
    connector: &Module,
) -> Option<crate::power::PartRatings> {
    let led = module.led_part()?.led.as_ref()?;
    let pin = connector.parts.iter().find_map(|p| p.pin_rating.as_ref())?;
    Some(crate::power::PartRatings {
        vdd_min: led.vdd_min,
        reset_us: led.reset_us,
        pin_rating: pin.amps,
    })
}

/// Where each output's header feeds the network: its connector's centre once placed, its
/// face's centroid before.
pub(super) fn feed_points(
    sheet: &crate::unfold::Sheet,
    feeds: &Feeds,
    layouts: &[FaceLayout],
) -> Vec<crate::power::FeedPoint> {
    (feeds.feeds.iter())
        .map(|f| crate::power::FeedPoint {
            face: f.face,
            at: (layouts.iter())
                .find(|l| l.face == f.face)
                .and_then(|l| l.connector.as_ref())
                .map_or_else(|| sheet.face(f.face).centroid(), |r| r.centre),
        })
        .collect()
}
