//! Everything a run computes, nothing written: unfold and proofs, the circuit (with the
//! connector re-root rule), the zone fills, patch boards and panel, the support solid and
//! the diffuser.

use crate::clock::Instant;

use crate::board::Board;
use crate::error::Error;
use crate::mesh::Mesh;
use crate::support::{Support, SupportHinge, SupportOptions};

use super::config::{connector_module, diffuser_without_modules, load_module};
use super::{Config, Design, design, reroot, warnings};

/// Wall-clock seconds of the compute stages, for the report.
#[derive(Clone, Debug, Default)]
pub struct StageSeconds {
    pub unfold: f64,
    pub circuit: f64,
    pub fill: f64,
    pub support: f64,
    pub connectivity: f64,
}

/// Everything a run computes, nothing written: unfold + proofs, the circuit (with the
/// connector re-root rule), the zone fills, the support solid. Warnings collect what the
/// user should know.
pub fn compute(
    mesh: Mesh,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<(Design, Option<Support>, StageSeconds), Error> {
    let mut secs = StageSeconds::default();
    cfg.tell("unfolding", 0, 0);
    let t = Instant::now();
    let mut d = design(mesh, name, cfg)?;
    secs.unfold = t.elapsed().as_secs_f64();
    let t = Instant::now();
    if !cfg.outline_only {
        d = reroot::circuit_or_reroot(d, name, cfg, warnings)?;
    }
    if d.circuit.is_none() {
        crate::guide::number_faces(&mut d.board, &d.sheet);
    }
    secs.circuit = t.elapsed().as_secs_f64();
    cfg.tell("filling zones", 0, 0);
    let t = Instant::now();
    d.board.zone_fills = crate::fill::fill_zones(&d.board, &cfg.rules);
    secs.fill = t.elapsed().as_secs_f64();
    d.patch_boards = crate::patches::split(&d.board, &d.sheet);
    if cfg.panel {
        d.panel = panel_of(&d, name, cfg, warnings)?;
    }
    cfg.tell("checking connectivity", 0, 0);
    let t = Instant::now();
    d.connectivity = Some(connected(&d, cfg)?);
    secs.connectivity = t.elapsed().as_secs_f64();
    warnings.extend(warnings::of_design(&d));
    if cfg.support.is_some() {
        cfg.tell("building the support", 0, 0);
    }
    let t = Instant::now();
    let support = match &cfg.support {
        Some(_) => {
            let s = build_support(&d, cfg)?;
            warnings.extend(s.warnings.iter().cloned());
            Some(s)
        }
        None => None,
    };
    secs.support = t.elapsed().as_secs_f64();
    Ok((d, support, secs))
}

/// Every board built — the combined board, the patch boards, the panel — has each net in
/// one piece of copper ([`crate::board::connect`]); a board that does not is a bug of
/// ours, found here before KiCad's DRC would find it in the written file.
pub(super) fn connected(
    d: &Design,
    cfg: &Config,
) -> Result<crate::report::ConnectivityReport, Error> {
    use rayon::prelude::*;
    let mut boards: Vec<&Board> = vec![&d.board];
    boards.extend(d.patch_boards.iter().map(|p| &p.board));
    boards.extend(d.panel.iter().map(|p| &p.board));
    let checks: Vec<_> = (boards.par_iter())
        .map(|b| crate::board::connect::check(b, cfg.rules.max_error))
        .collect();
    let mut rep = crate::report::ConnectivityReport::default();
    for (b, c) in boards.iter().zip(&checks) {
        if let Some(s) = c.split.first() {
            return Err(Error::Internal(format!(
                "board {}: net {} is in {} pieces of copper (one near ({:.3}, {:.3}) mm on the sheet){}",
                b.name,
                s.net,
                s.pieces,
                s.at.x,
                s.at.y,
                match c.split.len() {
                    1 => String::new(),
                    n => format!(", and {} more nets are split", n - 1),
                }
            )));
        }
        rep.boards += 1;
        rep.nets += c.nets;
        rep.items += c.items;
    }
    Ok(rep)
}

/// The fab panel of a design's patch boards (of its one board when it has one patch). The
/// panel is an extra (every board is written on its own anyway): a board the frame cannot
/// hold — no straight edge for two tabs, or held only through boards that are not — is left
/// out with a warning, and without any board left there is no panel.
fn panel_of(
    d: &Design,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<Option<crate::panel::Panel>, Error> {
    use crate::panel::PanelError;
    let mut keep: Vec<(usize, &Board)> = if d.patch_boards.is_empty() {
        vec![(0, &d.board)]
    } else {
        d.patch_boards.iter().map(|p| (p.patch, &p.board)).collect()
    };
    let name = format!("{name}-panel");
    while !keep.is_empty() {
        let boards: Vec<&Board> = keep.iter().map(|k| k.1).collect();
        let (k, why) = match crate::panel::build(&boards, &name, &cfg.rules) {
            Ok(p) => return Ok(Some(p)),
            Err(PanelError::TooFewTabs { board, found, need }) => (
                board - 1,
                format!(
                    "it has {found} place(s) for a tab (a straight edge of at least {need:.1} mm facing a rail or a neighbour), it needs 2"
                ),
            ),
            Err(PanelError::Loose { board }) => (
                board - 1,
                "its tabs only reach boards the frame does not hold".to_string(),
            ),
            Err(e) => return Err(e.into()),
        };
        let (patch, b) = keep.remove(k);
        warnings.push(format!(
            "--panel: {} left out of the panel ({why}): order it on its own",
            if d.patch_boards.is_empty() {
                "the board".to_string()
            } else {
                format!("patch board {} ({})", patch + 1, b.name)
            }
        ));
    }
    warnings.push("--panel: no board fits a panel frame, so no panel was written".into());
    Ok(None)
}

/// The chamfered support of the design's mesh (every hinge edge bevelled by its rigid width),
/// with every face's number engraved and a pocket under each connector, cut into parts that
/// fit the printer with `--max-print`.
fn build_support(d: &Design, cfg: &Config) -> Result<Support, Error> {
    let hinges: Vec<SupportHinge> = (d.sheet.patches.iter())
        .flat_map(|p| &p.hinges)
        .map(|h| SupportHinge {
            edge: h.edge,
            rigid_width: cfg.unfold.hinge.rigid_width(h.kind),
        })
        .collect();
    let opts = SupportOptions {
        thickness: cfg.support_thickness,
        shell: cfg.support_shell,
        labels: crate::guide::face_labels(&d.mesh, &d.sheet),
        pockets: pockets(d, cfg)?,
        ..SupportOptions::default()
    };
    let mut s = crate::support::build_assembly_support(&d.mesh, &hinges, &opts)?;
    if let Some(vol) = cfg.max_print {
        let parts = crate::support::parts::cut_to_fit(&s.mesh, &d.mesh, vol)?;
        s.warnings.extend(parts.warnings.iter().cloned());
        s.parts = Some(parts);
    }
    Ok(s)
}

/// The connector pockets of the support: every connector the circuit placed, with the
/// depth the connector's pins and solder reach behind a board of the rules' thickness.
fn pockets(d: &Design, cfg: &Config) -> Result<Vec<crate::support::Pocket>, Error> {
    let Some(c) = &d.circuit else {
        return Ok(Vec::new());
    };
    let connector = connector_module()?;
    let tail = (connector.parts.iter())
        .find_map(|p| p.tail.as_ref())
        .ok_or_else(|| Error::Internal("the connector's module data has no pin tail".into()))?;
    // every output's header, named as the board names it
    let connectors: Vec<(usize, String)> = (c.layouts.iter())
        .filter(|l| l.connector.is_some())
        .filter_map(|l| c.feeds.at_face(l.face))
        .map(|f| (f.face, connector.reference(f.channel + 1)))
        .collect();
    crate::guide::pockets(
        &d.mesh,
        &d.sheet,
        &d.board,
        &connectors,
        tail.behind_board(cfg.rules.board_thickness),
    )
    .map_err(Error::Internal)
}

/// The light diffuser of a computed design when `--diffuser` asked for one (its housings
/// over the design's modules, its plates and strips on the design's faces and hinges).
pub fn build_diffuser(
    d: &Design,
    cfg: &Config,
) -> Result<Option<crate::diffuser::Diffuser>, Error> {
    if cfg.diffuser.is_none() {
        return Ok(None);
    }
    cfg.tell("building the diffuser", 0, 0);
    let Some(c) = &d.circuit else {
        return Err(diffuser_without_modules());
    };
    let mut df = crate::diffuser::build(
        &d.mesh,
        &d.sheet,
        &cfg.unfold.hinge,
        &c.layouts,
        &load_module(&cfg.module)?,
        &connector_module()?,
        &cfg.diffuser_options,
        cfg.rules.board_thickness,
    )?;
    if let Some(vol) = cfg.max_print {
        df.printed = (df.parts.iter().enumerate())
            .map(|(k, m)| {
                let what = format!("the diffuser's part for patch {}", k + 1);
                crate::support::parts::lay_flat(m, vol, &what)
            })
            .collect::<Result<_, _>>()?;
    }
    Ok(Some(df))
}
