//! The connector re-root rule: when the connector does not fit on the default connector face
//! (the patch's largest leaf), the patch is rooted at its largest face instead — once, with
//! a warning — and unfolded and solved again. Any auto-scale of the first attempt is kept.

use crate::circuit::solve::SolveError;
use crate::error::Error;

use super::{Config, Design, circuit, design};

/// Runs the circuit stage on `d`; if the connector does not fit and no `--connector-face`
/// was given, re-roots at the patch's largest face and runs both stages again.
pub(crate) fn circuit_or_reroot(
    mut d: Design,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<Design, Error> {
    match circuit(&mut d, cfg) {
        Err(Error::Circuit(SolveError::ConnectorDoesNotFit { face, .. }))
            if cfg.unfold.connector_face.is_none() =>
        {
            reroot_connector(d, face, name, cfg, warnings)
        }
        r => r.map(|()| d),
    }
}

/// The patch's largest face (ties to the lowest index) becomes the connector face.
fn reroot_connector(
    d: Design,
    face: usize,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<Design, Error> {
    let (pi, _) = d.sheet.face_at[face];
    let big = d.sheet.patches[pi]
        .faces
        .iter()
        .map(|f| f.face)
        .max_by(|&a, &b| {
            d.mesh
                .face_area(a)
                .total_cmp(&d.mesh.face_area(b))
                .then(b.cmp(&a))
        })
        .unwrap_or(face);
    let mut cfg2 = cfg.clone();
    cfg2.unfold.connector_face = Some(big);
    warnings.push(format!(
        "the connector does not fit on face {face}; it went on face {big} (--connector-face to choose)"
    ));
    let first_scale = d.auto_scale;
    let mut d2 = design(d.mesh, name, &cfg2)?;
    d2.auto_scale = match (first_scale, d2.auto_scale) {
        (Some(a), Some(b)) => Some(a * b),
        (a, b) => a.or(b),
    };
    circuit(&mut d2, &cfg2)?;
    Ok(d2)
}
