//! The whole run as the CLI performs it: options → load → compute (unfold, proofs,
//! circuit, fills, support, diffuser) → files → KiCad steps (`--drc`, `--fab`) → report.
//! Everything is computed before the first file is written, so a failing run leaves nothing
//! behind. One job per file:
//!
//! | file | job |
//! |---|---|
//! | `config` | [`Config`] and the option checks that need no geometry |
//! | `design` | load and orient the mesh, unfold, fold-back proofs, the outline board |
//! | `circuit` | per-face solve in parallel, board items, power budget |
//! | `reroot` | the connector re-root rule |
//! | `feeds` | `--outputs`: the chain cut into controller outputs, `auto`'s search |
//! | `compute` | every stage in order, nothing written |
//! | `warnings` | the warning texts |
//! | `report` | the report's figures |
//! | `outputs` | the files and the list of boards written |
//! | `kicad_steps` | DRC and fab packages on the written boards |

mod circuit;
mod compute;
mod config;
mod design;
mod feeds;
mod kicad_steps;
mod outputs;
mod report;
mod reroot;
mod warnings;

use std::time::Instant;

pub use crate::outline::build_board;
pub use circuit::{Circuit, circuit};
pub(crate) use compute::StageSeconds;
pub use compute::{build_diffuser, compute};
pub(crate) use config::check_options;
pub use config::{Config, Outputs, load_module};
pub use design::{Design, design, orient_open};

use crate::error::Error;
use crate::report::Report;

/// Runs everything and writes the outputs: options, load, compute, write, then DRC and the
/// fab package on the written board, and the report last (it holds their results).
pub fn run(cfg: &Config) -> Result<Report, Error> {
    let t0 = Instant::now();
    check_options(cfg)?;
    let mut rep = report::start(cfg);
    let mesh = design::load(cfg, &mut rep.warnings)?;
    rep.seconds.load = t0.elapsed().as_secs_f64();
    let name = cfg.name();
    let (d, support, secs) = compute(mesh, &name, cfg, &mut rep.warnings)?;
    let diffuser = build_diffuser(&d, cfg)?;
    report::fill(
        &mut rep,
        &d,
        cfg,
        support.as_ref(),
        diffuser.as_ref(),
        &secs,
    )?;

    let t = Instant::now();
    let support_mesh = support.as_ref().map(|s| &s.mesh);
    let files = outputs::files(&d, cfg, support_mesh, diffuser.as_ref(), &name)?;
    crate::output::write_all(&files)?;
    for p in outputs::stale(&d, cfg) {
        std::fs::remove_file(&p).map_err(|e| crate::output::OutputError::io(&p, e))?;
    }
    (rep.files).extend(files.iter().map(|(p, _)| p.display().to_string()));
    rep.seconds.write = t.elapsed().as_secs_f64();

    kicad_steps::drc(&d, cfg, &mut rep)?;
    kicad_steps::fab(&d, cfg, support.as_ref(), &mut rep)?;
    rep.seconds.total = t0.elapsed().as_secs_f64();
    report::write(cfg, &rep)?;
    kicad_steps::fail_unless_clean(&rep)?;
    Ok(rep)
}

#[cfg(test)]
mod tests;
