//! The steps that run KiCad on the written boards: `--drc` on the boards that are ordered,
//! `--fab` packages, and the run's failure when a checked board is not clean.

use crate::clock::Instant;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::report::Report;
use crate::support::Support;

use super::outputs::{WrittenBoard, written_boards};
use super::{Config, Design};

/// `--drc`: `kicad-cli pcb drc` on the boards that are ordered: the one board of a
/// one-patch design; of a design split into patch boards, each patch board and the panel,
/// not the combined board they are cut from (the same copper, checked again at several
/// times the cost). Each patch board's and the panel's results go beside them in the
/// report; the report's `drc` adds up the boards it lists in `boards`.
pub(crate) fn drc(d: &Design, cfg: &Config, rep: &mut Report) -> Result<(), Error> {
    if !cfg.drc {
        return Ok(());
    }
    let t = Instant::now();
    let boards = written_boards(d, cfg);
    let ordered = if boards.len() > 1 {
        &boards[1..]
    } else {
        &boards[..]
    };
    let results = (ordered.iter())
        .map(|w| crate::kicad::cli::drc(&w.path))
        .collect::<Result<Vec<_>, _>>()?;
    rep.drc = Some(crate::kicad::cli::DrcSummary::total(&results));
    if boards.len() > 1 {
        let mut each = results.into_iter();
        for r in &mut rep.patch_boards {
            r.drc = each.next();
        }
        if let Some(p) = &mut rep.panel {
            p.drc = each.next();
        }
    }
    rep.seconds.drc = t.elapsed().as_secs_f64();
    Ok(())
}

/// Wire sizes for a feed (PHYSICAL-FACTS, connector ratings: JST XH class contacts 3 A on
/// AWG 22; installer guides: 18 AWG for distribution, 16–14 AWG for long runs).
const FEED_WIRE: &str = "AWG 22 (3 A, as JST XH-class contacts are rated)";
const TRUNK_WIRE: &str = "18 AWG, 16-14 AWG for long runs (installer guides)";

/// The order notes' table of controller outputs (`--outputs`): which controller output goes
/// to which header, what each header's supply pins carry, the wire for it and how to feed them.
fn outputs_note(rep: &Report) -> String {
    let mut s = String::from(
        "\nController outputs and power feeds\n\
         ----------------------------------\n",
    );
    let scale = rep.power.as_ref().map_or(1.0, |p| {
        if p.full_white_a > 0.0 {
            p.limit_a / p.full_white_a
        } else {
            1.0
        }
    });
    for o in &rep.outputs {
        let leds = match (o.first_led, o.last_led) {
            (Some(a), Some(b)) => format!("LEDs {a}-{b}"),
            _ => "no LEDs".into(),
        };
        s += &format!(
            "  channel {} (a controller output) -> {} DIN (face {}, {leds}, {} LEDs, up to {:.0} frames/s)\n",
            o.channel, o.connector, o.face, o.leds, o.fps_max
        );
        if let Some(a) = o.feed_a {
            s += &format!(
                "      {} VCC/GND: {:.2} A at the board's limit ({a:.2} A at full white); wire {FEED_WIRE}\n",
                o.connector,
                a * scale
            );
        }
    }
    if let Some(p) = &rep.power {
        s += &format!(
            "  Power: one 5 V supply of at least {:.1} A, wired in a star to every header's VCC and GND ({TRUNK_WIRE}); never join two supplies' V+: the VCC plane is one net across the hinges.\n\n",
            p.limit_a
        );
    }
    s
}

/// Where each written board's fab package goes in `dir`, and the order notes' extra text
/// (the fold-order hint, the outputs table, and for the panel its order note).
fn packages<'a>(
    d: &'a Design,
    cfg: &Config,
    support: Option<&Support>,
    rep: &Report,
    dir: &Path,
) -> Vec<(WrittenBoard<'a>, PathBuf, String)> {
    let mut hint = crate::guide::fold_order(&d.mesh, &d.sheet, support);
    if let (Some(parts), Some(path)) = (support.and_then(|s| s.parts.as_ref()), &cfg.support) {
        let files: Vec<String> = (super::outputs::part_paths(path))
            .take(parts.parts.len())
            .map(|p| {
                p.file_name()
                    .map_or_else(String::new, |f| f.to_string_lossy().into_owned())
            })
            .collect();
        hint += &crate::guide::support_parts(parts, &files);
    }
    if d.circuit.as_ref().is_some_and(|c| c.feeds.explicit) {
        hint = outputs_note(rep) + &hint;
    }
    let panel_note = (d.panel.as_ref()).map(|p| crate::panel::order_note(p) + &hint);
    (written_boards(d, cfg).into_iter().enumerate())
        .map(|(i, w)| {
            // the combined board's package in DIR, every other board's in a folder of its
            // own (their Gerbers share the prefix)
            let sub = if i == 0 {
                dir.to_path_buf()
            } else {
                dir.join(&w.board.name)
            };
            let note = match (&panel_note, w.panel) {
                (Some(n), true) => n.clone(),
                _ => hint.clone(),
            };
            (w, sub, note)
        })
        .collect()
}

/// `--fab DIR`: the fabrication package of every written board, with the fold-order hint
/// (and, for the panel, its order note) in the order notes.
pub(crate) fn fab(
    d: &Design,
    cfg: &Config,
    support: Option<&Support>,
    rep: &mut Report,
) -> Result<(), Error> {
    let Some(dir) = &cfg.fab else {
        return Ok(());
    };
    let t = Instant::now();
    let mut files = Vec::new();
    for (w, sub, note) in packages(d, cfg, support, rep, dir) {
        files.extend(crate::fab::write_package(
            &w.path, w.board, &cfg.rules, &note, &sub,
        )?);
    }
    rep.files
        .extend(files.iter().map(|p| p.display().to_string()));
    rep.seconds.fab = t.elapsed().as_secs_f64();
    Ok(())
}

/// The part of every fab package that needs no KiCad — BOMs, CPLs and order notes, laid out
/// in `dir` as `--fab dir` lays them out — for a run without KiCad (the web page).
pub(crate) fn assembly_files(
    d: &Design,
    cfg: &Config,
    support: Option<&Support>,
    rep: &Report,
    dir: &Path,
) -> Vec<crate::output::OutFile> {
    (packages(d, cfg, support, rep, dir).into_iter())
        .flat_map(|(w, sub, note)| {
            crate::fab::assembly_files(&w.path, w.board, &cfg.rules, &note, &sub)
        })
        .collect()
}

/// The run fails (exit 8) when any board DRC checked has violations or unconnected items;
/// the error names the first such board's report.
pub(crate) fn fail_unless_clean(rep: &Report) -> Result<(), Error> {
    let patches = (rep.patch_boards.iter()).filter_map(|b| b.drc.as_ref());
    let panel = (rep.panel.iter()).filter_map(|p| p.drc.as_ref());
    // the per-board results first; the total alone for a one-board design
    for d in patches.chain(panel).chain(rep.drc.iter()) {
        if d.violations + d.unconnected > 0 {
            let board = PathBuf::from(d.boards.first().map_or("", String::as_str));
            return Err(Error::DrcFailed {
                violations: d.violations,
                unconnected: d.unconnected,
                report: board.with_extension("drc.json").display().to_string(),
            });
        }
    }
    Ok(())
}
