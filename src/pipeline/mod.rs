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

use crate::clock::Instant;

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
    let (d, support, files) = compute_files(mesh, cfg, &mut rep)?;

    let t = Instant::now();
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

/// The run for a host without a file system or KiCad (the web page): the mesh's bytes in,
/// every file [`run`] would write out, named by their paths relative to the board's folder —
/// the same bytes, the report (`cfg.report`, when set) among them — plus what `--fab` writes
/// without KiCad (BOMs, CPLs, order notes) under `fab/`. `cfg.input` only names the mesh in
/// messages; `--drc` and `--fab` need KiCad and are refused.
pub fn run_in_memory(cfg: &Config, mesh: &[u8]) -> Result<InMemory, Error> {
    let t0 = Instant::now();
    if cfg.drc || cfg.fab.is_some() {
        return Err(Error::Options(
            "--drc and --fab run KiCad (kicad-cli): they need the command line".into(),
        ));
    }
    check_options(cfg)?;
    let mut rep = report::start(cfg);
    let mesh = design::load_bytes(cfg, mesh, &mut rep.warnings)?;
    rep.seconds.load = t0.elapsed().as_secs_f64();
    let (d, support, files) = compute_files(mesh, cfg, &mut rep)?;
    let layouts = d.circuit.as_ref().map_or(&[][..], |c| &c.layouts[..]);
    let sheet_svg = crate::svg::sheet_svg(&d.sheet, &d.board, &cfg.unfold.hinge, layouts);
    let mut out: Vec<(String, Vec<u8>)> = (files.into_iter())
        .map(|(p, data)| (relative_name(&p), data))
        .collect();
    out.extend(
        kicad_steps::assembly_files(&d, cfg, support.as_ref(), &rep, std::path::Path::new("fab"))
            .into_iter()
            .map(|(p, data)| (relative_name(&p), data)),
    );
    (rep.files).extend(out.iter().map(|(n, _)| n.clone()));
    rep.seconds.total = t0.elapsed().as_secs_f64();
    // the report last, listing itself as the command line's does
    if let Some(path) = &cfg.report {
        (rep.files).push(relative_name(path));
        out.push((relative_name(path), report::json(&rep)?.into_bytes()));
    }
    Ok(InMemory {
        report: rep,
        files: out,
        sheet_svg,
    })
}

/// What [`run_in_memory`] gives.
pub struct InMemory {
    pub report: Report,
    /// Every file the command line writes, by its path relative to the board's folder.
    pub files: Vec<(String, Vec<u8>)>,
    /// The unfolded sheet drawn as `--dump-stages` draws it (outline, slots, modules,
    /// data traces), for a page to show; not among `files`.
    pub sheet_svg: String,
}

/// A path as a name in an archive: `/`-separated, without a leading `./`.
fn relative_name(p: &std::path::Path) -> String {
    let p = p.strip_prefix(".").unwrap_or(p);
    (p.components())
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Everything between the loaded mesh and the files: compute, diffuser, the report's
/// figures, and the files' bytes (not written).
fn compute_files(
    mesh: crate::mesh::Mesh,
    cfg: &Config,
    rep: &mut Report,
) -> Result<
    (
        Design,
        Option<crate::support::Support>,
        Vec<crate::output::OutFile>,
    ),
    Error,
> {
    let name = cfg.name();
    let (d, support, secs) = compute(mesh, &name, cfg, &mut rep.warnings)?;
    let diffuser = build_diffuser(&d, cfg)?;
    report::fill(rep, &d, cfg, support.as_ref(), diffuser.as_ref(), &secs)?;
    let files = outputs::files(&d, cfg, support.as_ref(), diffuser.as_ref(), &name)?;
    Ok((d, support, files))
}

#[cfg(test)]
mod tests;
