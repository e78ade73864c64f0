//! The run report's figures, gathered from the computed design ([`crate::report::Report`]
//! owns the keys and the summary; this file only fills them in).

use crate::diffuser::Diffuser;
use crate::error::Error;
use crate::hinge::HingeKind;
use crate::report::OutputReport;
use crate::report::{
    Hinges, PanelReport, PatchBoardReport, PocketSummary, PrintedPart, Report, SupportSummary,
};
use crate::support::Support;
use crate::support::parts::PrintPart;

use super::config::connector_module;
use super::{Config, Design, StageSeconds, warnings};

/// The report before anything ran: the input and the options that name the run.
pub(crate) fn start(cfg: &Config) -> Report {
    Report {
        input: cfg.input.display().to_string(),
        heuristic: format!("{:?}", cfg.unfold.heuristic).to_lowercase(),
        rules: cfg.rules,
        ..Report::default()
    }
}

/// The figures of a computed design, its support and diffuser, and the compute timings.
pub(crate) fn fill(
    rep: &mut Report,
    d: &Design,
    cfg: &Config,
    support: Option<&Support>,
    diffuser: Option<&Diffuser>,
    secs: &StageSeconds,
) -> Result<(), Error> {
    rep.seconds.unfold = secs.unfold;
    rep.seconds.circuit = secs.circuit;
    rep.seconds.fill = secs.fill;
    rep.seconds.support = secs.support;
    rep.seconds.connectivity = secs.connectivity;
    rep.connectivity = d.connectivity.clone();
    design(rep, d, cfg)?;
    rep.support = support.map(|s| support_summary(s, cfg));
    if let Some(df) = diffuser {
        rep.seconds.diffuser = df.report.seconds;
        (rep.warnings).extend(warnings::of_diffuser(
            &df.report,
            cfg.diffuser_options.min_wall,
        ));
        let mut dr = df.report.clone();
        dr.part_files = printed(&df.printed, cfg.diffuser.as_deref());
        rep.diffuser = Some(dr);
    }
    Ok(())
}

/// The unfolding, proofs, boards, panel and circuit figures.
fn design(rep: &mut Report, d: &Design, cfg: &Config) -> Result<(), Error> {
    let connector = connector_module()?;
    rep.faces = d.mesh.faces.len();
    rep.closed = d.mesh.is_closed();
    rep.patches = d.sheet.patches.len();
    rep.hinges = Hinges {
        full: d.sheet.hinge_count(HingeKind::Full),
        half: d.sheet.hinge_count(HingeKind::Half),
    };
    rep.scale = cfg.scale * d.auto_scale.unwrap_or(1.0);
    rep.auto_scale = d.auto_scale;
    rep.shrunk_edges = d.sheet.shrinks.len();
    rep.max_shrink_mm = d.sheet.shrinks.iter().map(|s| s.1).fold(0.0, f64::max);
    rep.unfold = d.stats.clone();
    rep.foldback = Some(d.fold.clone());
    rep.slabs = Some(d.slabs.clone());
    rep.wiring = d.board.wiring.iter().map(|w| w.to_string()).collect();
    rep.patch_boards = (d.patch_boards.iter())
        .map(|pb| {
            let on: Vec<usize> = (d.circuit.iter())
                .flat_map(|c| &c.leds)
                .filter(|l| l.patch == pb.patch)
                .map(|l| l.index)
                .collect();
            PatchBoardReport {
                patch: pb.patch + 1,
                file: crate::patches::board_path(&cfg.output, pb.patch)
                    .display()
                    .to_string(),
                width_mm: pb.size.x,
                height_mm: pb.size.y,
                // its first output's header (J<patch> without --outputs)
                connector: connector.reference(
                    (d.circuit.iter())
                        .flat_map(|c| &c.feeds.feeds)
                        .find(|f| f.patch == pb.patch)
                        .map_or(pb.patch, |f| f.channel)
                        + 1,
                ),
                first_led: on.iter().min().copied(),
                last_led: on.iter().max().copied(),
                leds: on.len(),
                drc: None,
            }
        })
        .collect();
    rep.panel = d.panel.as_ref().map(|p| PanelReport {
        file: crate::panel::board_path(&cfg.output).display().to_string(),
        width_mm: p.size.x,
        height_mm: p.size.y,
        boards: p.boards,
        tabs: p.tabs,
        mouse_bites: p.mouse_bites,
        fiducials: p.fiducials,
        tooling_holes: p.tooling_holes,
        drc: None,
    });
    if let Some(c) = &d.circuit {
        rep.power = c.power.as_ref().map(|a| a.report.clone());
        rep.outputs = outputs_of(c);
        rep.leds = Some(c.counts.clone());
        rep.failures = Some(c.failures.clone());
        [rep.seconds.placer, rep.seconds.router, rep.seconds.verifier] = c.cpu;
    }
    Ok(())
}

/// One entry per controller output: its header, its LEDs in chain order, its current and
/// frame rate. An output's `limit_a` is its share of the object's limit (its full white
/// scaled as the whole object's is), so every output at its limit keeps every limit held.
fn outputs_of(c: &crate::pipeline::Circuit) -> Vec<OutputReport> {
    (c.feeds.feeds.iter())
        .enumerate()
        .map(|(k, f)| {
            let on: Vec<&crate::circuit::Led> =
                c.leds.iter().filter(|l| l.channel == f.channel).collect();
            let full: f64 = (on.iter()).map(|l| l.full_white_a()).sum();
            let power = c.power.as_ref();
            OutputReport {
                channel: f.channel,
                connector: format!("J{}", f.channel + 1),
                patch: f.patch + 1,
                face: f.face,
                first_led: on.first().map(|l| l.index),
                last_led: on.last().map(|l| l.index),
                leds: on.len(),
                full_white_a: crate::power::round(full),
                limit_a: crate::power::round(full * power.map_or(1.0, |p| p.scale)),
                feed_a: power
                    .map(|p| crate::power::round(p.feed_a[k][0].abs().max(p.feed_a[k][1].abs()))),
                fps_max: power.map_or(0.0, |p| {
                    crate::power::round(crate::power::fps_of(on.len(), p.report.reset_us))
                }),
            }
        })
        .collect()
}

/// The report's entries of the parts of `path` cut to fit (`--max-print`).
fn printed(parts: &[PrintPart], path: Option<&std::path::Path>) -> Vec<PrintedPart> {
    let Some(path) = path else {
        return Vec::new();
    };
    let r = |x: f64| (x * 1000.0).round() / 1000.0;
    (parts.iter().zip(super::outputs::part_paths(path)))
        .map(|(p, file)| PrintedPart {
            file: file.to_string_lossy().into_owned(),
            triangles: p.mesh.triangles.len(),
            volume_mm3: p.mesh.signed_volume(),
            solid_mm3: p.solid_mm3,
            size_mm: p.size.to_array().map(r),
            orientation: Some(p.orientation),
            transform: p.placement.rows(),
            joins: p.joins.clone(),
            pins: p.pins,
        })
        .collect()
}

fn support_summary(s: &Support, cfg: &Config) -> SupportSummary {
    let parts = s.parts.as_ref();
    SupportSummary {
        triangles: s.mesh.triangles.len(),
        volume_mm3: s.mesh.signed_volume(),
        shell: cfg.support_shell,
        max_print: parts.and(cfg.max_print),
        parts: printed(
            parts.map_or(&[][..], |p| &p.parts[..]),
            cfg.support.as_deref(),
        ),
        joints: parts.map_or_else(Vec::new, |p| p.joints.clone()),
        labels: s.labels.len(),
        pockets: (s.pockets.iter())
            .map(|p| PocketSummary {
                face: p.face,
                channel: p.channel,
                depth: p.depth,
            })
            .collect(),
    }
}

/// The report as the `--report` file holds it (pretty JSON, one final newline).
pub(crate) fn json(rep: &Report) -> Result<String, Error> {
    serde_json::to_string_pretty(rep)
        .map(|j| j + "\n")
        .map_err(|e| Error::Internal(format!("the report does not serialise: {e}")))
}

/// Writes the report JSON (`--report`), all or nothing.
pub(crate) fn write(cfg: &Config, rep: &Report) -> Result<(), Error> {
    let Some(path) = &cfg.report else {
        return Ok(());
    };
    crate::output::write_one(path, json(rep)?.into_bytes())?;
    Ok(())
}
