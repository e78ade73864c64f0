//! The warning texts of a run: what the user should know about a design that was built
//! anyway (power beyond the board's limit, auto-scaling, extra trims, a diffuser that needs
//! care). One owner for their wording; the report and the summary list them in this order.

use crate::diffuser::DiffuserReport;

use super::Design;

/// Warnings about the computed design: power, scale, shrink fixes.
pub(crate) fn of_design(d: &Design) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(p) = d.circuit.as_ref().and_then(|c| c.power.as_ref())
        && p.report.limit_a < p.report.full_white_a
    {
        let p = &p.report;
        out.push(format!(
            "full white draws {:.2} A, more than the board may carry ({:.2} A, limited by the {}): keep the brightness or --max-current of the light tools below it, or feed it from more headers (--outputs auto --brightness F [--min-fps R])",
            p.full_white_a, p.limit_a, p.limited_by
        ));
    }
    if let Some(a) = d.auto_scale {
        out.push(format!("mesh scaled up by {a:.3} so every hinge can bend"));
    }
    if !d.sheet.shrinks.is_empty() {
        let max = d.sheet.shrinks.iter().map(|s| s.1).fold(0.0, f64::max);
        out.push(format!(
            "{} cut edges trimmed extra (up to {max:.1} mm) to keep pieces apart",
            d.sheet.shrinks.len()
        ));
    }
    out
}

/// Warnings about a diffuser that was built but needs care to print or to close.
pub(crate) fn of_diffuser(r: &DiffuserReport, min_wall: f64) -> Vec<String> {
    let mut out = Vec::new();
    if r.thin_walls > 0 {
        out.push(format!(
            "diffuser: {} housings have a wall thinner than one {} mm extrusion line (neighbours closer than twice the clearance plus a line): print with thin-wall detection (e.g. Arachne), or fewer LEDs (--spacing)",
            r.thin_walls, min_wall
        ));
    }
    if r.fold_collisions > 0 {
        out.push(format!(
            "diffuser: folded, {} pairs of plates/housings of neighbouring faces overlap (up to {:.2} mm) at concave folds or cuts: the part will not close there; a lower --diffuser-height shrinks the housings' share",
            r.fold_collisions, r.fold_worst_overlap
        ));
    }
    if r.unfit > 0 {
        out.push(format!(
            "diffuser: {} housings sit too close to a concave fold even with their lid lowered onto the module's tallest part: kept at full height, they will meet the neighbouring face's diffuser when folded",
            r.unfit
        ));
    }
    out
}
