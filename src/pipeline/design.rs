//! The geometry stage of a run: the oriented mesh unfolded (auto-scaling on request), the
//! fold-back proofs, and the EDA-neutral board of the sheet's outline.

use crate::board::Board;
use crate::error::Error;
use crate::foldback::FoldbackReport;
use crate::mesh::{self, Mesh};
use crate::rules::DesignRules;
use crate::slabs::SlabReport;
use crate::unfold::{self, Sheet, UnfoldError, UnfoldOptions};

use super::Config;
use super::circuit::Circuit;

/// The geometry of a run, before anything is written: plain data the writers and the report
/// read.
pub struct Design {
    pub mesh: Mesh,
    pub sheet: Sheet,
    /// The board model: outline and slots, plus the circuit once [`super::circuit`] ran.
    pub board: Board,
    pub stats: unfold::UnfoldStats,
    pub auto_scale: Option<f64>,
    /// The proofs that the sheet folds back onto the mesh, run right after unfolding.
    pub fold: FoldbackReport,
    pub slabs: SlabReport,
    /// The LEDs, their chain and copper; None for an outline-only board.
    pub circuit: Option<Circuit>,
    /// One board per patch when there are several, split from `board` after its fill.
    pub patch_boards: Vec<crate::patches::PatchBoard>,
    /// The fab panel of the patch boards (with `--panel`).
    pub panel: Option<crate::panel::Panel>,
    /// Our connectivity check of every board above (set once they are all built).
    pub connectivity: Option<crate::report::ConnectivityReport>,
}

/// Unfolds, scaling up by the suggested factor when `auto_scale` is set, then proves the
/// sheet folds back onto the mesh (as a sheet and as slabs of the board's thickness): a
/// failure there is a bug, reported before any circuit work.
pub fn design(mesh: Mesh, name: &str, cfg: &Config) -> Result<Design, Error> {
    let mut mesh = mesh;
    let mut applied = 1.0;
    let mut tries = 0;
    let (sheet, stats) = loop {
        match unfold::unfold(&mesh, &cfg.unfold, &cfg.rules) {
            Ok(x) => break x,
            Err(
                UnfoldError::HingeTooShort { scale, .. } | UnfoldError::FaceTooSmall { scale, .. },
            ) if cfg.auto_scale && tries < 6 => {
                let s = scale.max(1.01);
                mesh = mesh.scaled(s);
                applied *= s;
                tries += 1;
            }
            Err(e) => return Err(e.into()),
        }
    };
    room_between_faces(&mesh, cfg)?;
    let (fold, slabs) = prove(&mesh, &sheet, &cfg.unfold, &cfg.rules)?;
    let board = crate::outline::build_board(&mesh, &sheet, name, &cfg.unfold.hinge);
    Ok(Design {
        mesh,
        sheet,
        board,
        stats,
        auto_scale: (tries > 0).then_some(applied),
        fold,
        slabs,
        circuit: None,
        patch_boards: Vec::new(),
        panel: None,
        connectivity: None,
    })
}

/// Faces that look at each other across a gap must leave room for both boards and the parts
/// on them (`mesh::proximity`); checked on the mesh as it will be built (after any
/// auto-scaling), before the proofs, which only look at faces sharing a vertex.
fn room_between_faces(mesh: &Mesh, cfg: &Config) -> Result<(), Error> {
    let need = 2.0 * (cfg.rules.board_thickness + super::config::parts_height(cfg)?);
    match mesh::closest_facing(mesh, need) {
        Some(mesh::Near { a, b, gap }) => {
            Err(mesh::MeshError::FacesTooClose { a, b, gap, need }.into())
        }
        None => Ok(()),
    }
}

/// The fold-back proof and the folded-slab check, with a tolerance relative to the model.
fn prove(
    mesh: &Mesh,
    sheet: &Sheet,
    u: &UnfoldOptions,
    rules: &DesignRules,
) -> Result<(FoldbackReport, SlabReport), Error> {
    let tol = crate::foldback::tolerance(mesh);
    let fold = crate::foldback::check(mesh, sheet, &u.hinge, tol).map_err(Error::FoldBack)?;
    let slabs = crate::slabs::check(
        mesh,
        sheet,
        rules.board_thickness,
        u.fab_margin,
        rules.outline_tolerance,
        tol,
    )
    .map_err(Error::FoldBack)?;
    Ok((fold, slabs))
}

/// Open surfaces have no inside: the LED side is chosen as the side their normals point to on
/// average, away from the centroid (the convex side of a dome or mask). `flip` reverses that.
/// Closed meshes are already outward-facing from the loader.
pub fn orient_open(m: Mesh, flip: bool, warnings: &mut Vec<String>) -> Result<Mesh, Error> {
    if m.is_closed() {
        if flip {
            return Err(Error::Options(
                "--flip only applies to open surfaces; a closed mesh always carries its LEDs outside"
                    .into(),
            ));
        }
        return Ok(m);
    }
    let c = m.vertices.iter().copied().sum::<glam::DVec3>() / m.vertices.len().max(1) as f64;
    let score: f64 = (0..m.faces.len())
        .map(|f| m.face_normal(f).dot(m.face_centroid(f) - c) * m.face_area(f))
        .sum();
    let want_flip = (score < 0.0) != flip;
    if !want_flip {
        return Ok(m);
    }
    warnings.push(if flip {
        "--flip: LEDs face the concave side of the open surface".to_string()
    } else {
        "open surface: oriented so the LEDs face its convex side (use --flip for the other)"
            .to_string()
    });
    let polys = m.faces.iter().map(|f| vec![f[0], f[2], f[1]]).collect();
    Ok(mesh::from_polygons(m.vertices.clone(), polys)?.mesh)
}

/// Loads and orients the input mesh; its warnings go to `warnings`.
pub(crate) fn load(cfg: &Config, warnings: &mut Vec<String>) -> Result<Mesh, Error> {
    let mut loaded = mesh::load(&cfg.input, cfg.scale)?;
    warnings.append(&mut loaded.warnings);
    orient_open(loaded.mesh, cfg.flip, warnings)
}

/// [`load`] of a mesh already in memory (`cfg.input` names it in messages).
pub(crate) fn load_bytes(
    cfg: &Config,
    bytes: &[u8],
    warnings: &mut Vec<String>,
) -> Result<Mesh, Error> {
    let mut loaded = mesh::load_bytes(&cfg.input, bytes, cfg.scale)?;
    warnings.append(&mut loaded.warnings);
    orient_open(loaded.mesh, cfg.flip, warnings)
}
