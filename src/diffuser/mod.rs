//! The optional light diffuser (paper §5.1.1, Fig. 22–23): a 3D-printed part that reproduces
//! the board's outline and folds onto the folded board, with a rectangular housing over
//! each LED module that slips over its soldered parts; the LEDs then light a thin lid each
//! instead of showing as bright points.
//!
//! One flat part per patch, in the board's own coordinates (x, y as the board; z up from
//! the board's LED side, where the part's flat bottom rests), printed as it lies:
//!
//! * **plates**: every trimmed face, `plate` thick — the board's own trims, so the part
//!   folds on the board's hinge lines ([`pieces`]);
//! * **strips**: across every hinge, the band between its two trimmed edges, `strip` thick,
//!   thin enough to fold;
//! * **housings** ([`housing`]): over each module a cavity — the box of its parts'
//!   courtyards grown by `clearance`, open towards the board — ringed by a `wall` thick wall
//!   and closed by a `lid` thick lid whose top is `height` above the board; walls are
//!   clipped to their face, so no housing crosses a hinge line, and where two cavities
//!   overlap they share one;
//! * **holes**: the connector's courtyard grown by `clearance`, through everything.
//!
//! The solid is built over one planar arrangement of all those outlines ([`arrange`]),
//! every triangle classified by what stands on it ([`columns`]) and extruded ([`solid`]);
//! the result is checked as the STL file will hold it (f32 coordinates) to be a closed,
//! outward 2-manifold.
//!
//! Printing figures (defaults), for a 0.4 mm nozzle at 0.2 mm layers:
//! * wall 0.8 mm: two extrusion lines, the minimum practical wall for a 0.4 mm nozzle
//!   (printparams.com, "Designing for real-world fit": 0.8 mm = 2 perimeters); walls left
//!   narrower than one line (0.4 mm) between close neighbours are counted (`thin_walls`):
//!   slicers only print those with thin-wall detection (e.g. PrusaSlicer/Cura's Arachne);
//! * clearance 0.1 mm: a KiCad courtyard already lies 0.25 mm outside its part's body and
//!   pads (KiCad library convention KLC F5.3), so the cavity stands at least 0.35 mm from every
//!   body — more than FDM's typical ±0.2 mm accuracy (printparams.com, as above) — and fits
//!   snugly, as the paper's housings "snap in place onto the soldered components";
//! * strip 0.4 mm (two layers), plate 0.6 mm and lid 0.6 mm (three layers; the lid bridges
//!   the cavity);
//! * height 3.0 mm: room under the 0.6 mm lid for the tallest built-in part (the WS2812B,
//!   1.7 mm at most, module data) with an air gap that lets the light spread.
//!
//! Folded onto the mesh, the plates and housings of faces that share a vertex are tested
//! against each other and against the boards ([`fold`]); overlaps are counted and warned
//! about. Near a concave fold the board's trims leave room for the board only: plates are
//! pulled back and housings lowered (whole layers, down to the module's tallest part plus
//! the lid) until everything stays on its side of the fold's bisector plane ([`concave`]);
//! a housing that cannot is kept as it is and counted (`unfit`). Not modelled: how the strip itself
//! bends. It folds like the board's hinge between the same lines; its outer fibre stretches
//! by `strip · bend / (2 · hinge width)` if it bends into an even arc (reported as
//! `max_strip_strain`, to compare with the filament's elongation at break).

pub(crate) mod arrange;
pub(crate) mod columns;
pub(crate) mod concave;
pub(crate) mod fold;
pub(crate) mod housing;
pub(crate) mod pieces;
pub(crate) mod solid;

use crate::clock::Instant;

use glam::DVec2;
use rayon::prelude::*;
use serde::Serialize;

use crate::circuit::module::Module;
use crate::circuit::solve::FaceLayout;
use crate::error::Error;
use crate::hinge::HingeSpec;
use crate::mesh::Mesh;
use crate::support::TriMesh;
use crate::unfold::Sheet;
use columns::{Column, FaceShapes, Heights, Shapes};
pub(crate) use housing::Housing;

/// Grid every outline point is snapped to, mm (2^-10, about 1 µm: exact in binary, far
/// below what a printer resolves, far above the STL's f32 resolution at board sizes).
pub(crate) const GRID: f64 = 1.0 / 1024.0;

/// Extrusion width and layer height of the common 0.4 mm nozzle at 0.2 mm layers: the
/// narrowest wall one line prints (`min_wall`).
pub(crate) const PRINT_LINE: [f64; 2] = [0.4, 0.2];

/// The volume a printer lays down per second on a diffuser, mm³/s: the print-time estimate is
/// its volume over this. Calibrated against PrusaSlicer 2.5's own estimate ("normal mode";
/// 0.4 mm nozzle, 0.2 mm layers, its default print settings otherwise) on six diffusers —
/// the icosahedron and tetrahedron examples, star-024 and icosa-020, small and big modules:
/// 1.36 to 1.49 mm³/s, 1.43 on average. A diffuser is all thin walls, lids and plates, printed
/// solid at perimeter and solid-infill speeds with a travel between every housing, so this is
/// about a third of the nominal 40 mm/s × 0.4 × 0.2 mm line; `tests/slicer.rs` checks the
/// estimate against PrusaSlicer's on the example's diffuser.
pub(crate) const PRINT_RATE_MM3_S: f64 = 1.43;

/// `p` on the snapping grid.
pub(crate) fn snap(p: DVec2) -> DVec2 {
    (p / GRID).round() * GRID
}

/// The diffuser's dimensions, mm (defaults and their reasons: the module doc). The report
/// carries them as they were used.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DiffuserOptions {
    /// Top of the housings above the board.
    pub height: f64,
    /// Thickness of the folding strips across the hinges.
    pub strip: f64,
    /// Gap between a housing's cavity and the part courtyards it covers.
    pub clearance: f64,
    pub plate: f64,
    pub lid: f64,
    pub wall: f64,
    /// Narrowest wall a printer lays down as a line (one nozzle width): narrower ones are
    /// counted as thin.
    pub min_wall: f64,
}

impl Default for DiffuserOptions {
    fn default() -> Self {
        DiffuserOptions {
            height: 3.0,
            strip: 0.4,
            clearance: 0.1,
            plate: 0.6,
            lid: 0.6,
            wall: 0.8,
            min_wall: PRINT_LINE[0],
        }
    }
}

impl DiffuserOptions {
    /// Checks the values and that the housings clear the module's tallest part; the error
    /// names the option (`--diffuser-…`) and, for the height, the part and its source.
    pub fn validate(&self, module: &Module) -> Result<(), String> {
        for (name, v, lo, hi) in [
            ("--diffuser-height", self.height, 0.0, 100.0),
            ("--diffuser-strip", self.strip, 0.0, 10.0),
            ("diffuser plate thickness", self.plate, 0.0, 10.0),
            ("diffuser lid thickness", self.lid, 0.0, 10.0),
            ("diffuser wall thickness", self.wall, 0.0, 10.0),
            ("diffuser minimum wall", self.min_wall, 0.0, 10.0),
        ] {
            if !(v.is_finite() && v > lo && v <= hi) {
                return Err(format!(
                    "{name} must be a positive number of mm (at most {hi}), got {v}"
                ));
            }
        }
        if !(self.clearance.is_finite() && (0.0..=5.0).contains(&self.clearance)) {
            return Err(format!(
                "--diffuser-clearance must be between 0 and 5 mm, got {}",
                self.clearance
            ));
        }
        let under_lid = self.height - self.lid;
        let (part, tall) = housing::tallest_part(module)?;
        if under_lid < tall {
            let src = part.height.as_ref().map_or("", |h| h.source.as_str());
            return Err(format!(
                "--diffuser-height {} mm leaves {under_lid:.2} mm under the {} mm lid, but the module's {} ({}) stands {tall} mm tall ({src}); use --diffuser-height {:.2} or more",
                self.height,
                self.lid,
                part.value,
                part.footprint,
                tall + self.lid
            ));
        }
        // a column ending where its neighbour's begins would make the solid non-manifold
        let low = self.plate.max(self.strip);
        if under_lid <= low + GRID {
            return Err(format!(
                "--diffuser-height {} mm: the lid's underside ({under_lid:.2} mm) must stay above the plates and strips ({low} mm)",
                self.height
            ));
        }
        if self.strip > self.height {
            return Err(format!(
                "--diffuser-strip {} mm is thicker than the diffuser is high ({} mm)",
                self.strip, self.height
            ));
        }
        Ok(())
    }

    /// The lowest top a housing may be lowered to near a concave fold: the module's
    /// tallest part under the lid, and the lid's underside above the plates and strips (as
    /// [`Self::validate`] asks of the full height).
    fn floor(&self, module: &Module) -> Result<f64, String> {
        let (_, tall) = housing::tallest_part(module)?;
        Ok((tall + self.lid).max(self.plate.max(self.strip) + self.lid + 2.0 * GRID))
    }
}

/// The figures of the `--report` JSON's `diffuser` object.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct DiffuserReport {
    /// Printable parts: one per patch.
    pub parts: usize,
    pub housings: usize,
    pub triangles: usize,
    /// Housings with a wall narrower than one extrusion line (`min_wall`) to a neighbour, the
    /// connector hole or their face's edge.
    pub thin_walls: usize,
    pub volume_mm3: f64,
    /// Print-time estimate, PrusaSlicer's within a few per cent ([`PRINT_RATE_MM3_S`]).
    pub print_minutes: f64,
    /// Largest outer-fibre strain of a strip bent evenly over its hinge (fraction).
    pub max_strip_strain: f64,
    /// Folded onto the mesh: pieces of different faces that overlap (plates, housings,
    /// boards; [`fold`]), and the deepest overlap, mm.
    pub fold_collisions: usize,
    pub fold_worst_overlap: f64,
    /// Housings whose lid was lowered below `height` to fold shut at a concave fold, and
    /// the lowest top, mm ([`concave`]).
    pub lowered: usize,
    pub lowest_top: f64,
    /// Housings too close to a concave fold even at the lowest top their module allows:
    /// kept at `height`, they meet the neighbour's diffuser when folded.
    pub unfit: usize,
    /// Largest distance the plates were pulled back beyond the board's trims at a concave
    /// fold, mm.
    pub max_plate_pullback: f64,
    /// The dimensions it was built with (`height`, `strip`, `clearance`, `plate`, `lid`,
    /// `wall`, `min_wall`).
    #[serde(flatten)]
    pub options: DiffuserOptions,
    /// With `--max-print`: each part's own STL, laid out to fit the printer.
    pub part_files: Vec<crate::report::PrintedPart>,
    pub seconds: f64,
}

/// The diffuser of a design: the solid, the housings it was built from, its figures.
#[derive(Clone, Debug)]
pub struct Diffuser {
    pub mesh: TriMesh,
    /// The housings the solid was built from: the tests compare them with the placed modules.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) housings: Vec<Housing>,
    pub report: DiffuserReport,
    /// One solid per patch (the parts `mesh` holds side by side).
    pub(crate) parts: Vec<TriMesh>,
    /// Each part laid out to fit the printer (`--max-print`).
    pub(crate) printed: Vec<crate::support::parts::PrintPart>,
}

/// Builds the diffuser for the solved faces `layouts` of `sheet` (modules of type `module`,
/// the connector `connector`, on a board `board` thick). Errors: a bad option or a housing that does not fit inside its
/// face (`Error::Options`), a solid that fails its closed-manifold check (`Error::Internal`).
pub(crate) fn build(
    mesh: &Mesh,
    sheet: &Sheet,
    spec: &HingeSpec,
    layouts: &[FaceLayout],
    module: &Module,
    connector: &Module,
    opts: &DiffuserOptions,
    board: f64,
) -> Result<Diffuser, Error> {
    let t0 = Instant::now();
    opts.validate(module).map_err(Error::Options)?;
    let no_courtyard = |m: &Module| {
        Error::Options(format!(
            "module {}: no part has a courtyard to house",
            m.name
        ))
    };
    let mut housings = Vec::new();
    let mut holes = Vec::new();
    for l in layouts {
        for r in &l.modules {
            housings.push(
                housing::housing(module, r, l.face, opts.clearance, opts.wall, opts.height)
                    .ok_or_else(|| no_courtyard(module))?,
            );
        }
        if let Some(r) = &l.connector {
            let (c, half) = housing::cavity(connector, r, opts.clearance)
                .ok_or_else(|| no_courtyard(connector))?;
            holes.push((l.face, housing::rect_corners(c, r.angle, half)));
        }
    }
    for h in &housings {
        check_inside(sheet, h, opts)?;
    }
    let limits = concave::limits(mesh, sheet);
    let tops = concave::tops(opts.height, opts.floor(module).map_err(Error::Options)?);
    let fitted = concave::fit(&mut housings, &limits, &tops, board, opts.lid);
    // the tops in use, the full height first
    let used: Vec<f64> = (tops.iter().copied())
        .filter(|&t| t == tops[0] || housings.iter().any(|h| h.top == t))
        .collect();
    let heights = Heights {
        strip: opts.strip,
        plate: opts.plate,
        lid: opts.lid,
        tops: used.clone(),
    };
    let mut by_face: Vec<FaceShapes> = vec![FaceShapes::default(); mesh.faces.len()];
    // per face and housing: the room its cavity leaves to a concave fold's line at its top
    let mut rooms: Vec<Vec<f64>> = vec![Vec::new(); mesh.faces.len()];
    for h in &housings {
        let k = used.iter().position(|&t| t == h.top).unwrap_or(0) as u16;
        by_face[h.face]
            .housings
            .push((h.corners(0.0).map(snap), snapped(&h.ring), k));
        let cavity = h.corners(0.0);
        let room = (limits[h.face].iter())
            .flat_map(|l| cavity.iter().map(move |&c| (l, c)))
            .map(|(l, c)| l.inward.dot(c - l.at) - l.offset(board, h.top))
            .fold(f64::INFINITY, f64::min);
        // negative only for a housing kept unfit (counted as such, not as a thin wall)
        rooms[h.face].push(if room < 0.0 { f64::INFINITY } else { room });
    }
    for (f, c) in &holes {
        by_face[*f].holes.push(c.map(snap));
    }
    let (back, max_pullback) =
        concave::plate_back(sheet, &limits, board, opts.plate, &fitted.unfit_faces);
    let plates: Vec<Vec<DVec2>> = (0..mesh.faces.len())
        .map(|f| pieces::plate_triangle(sheet.face(f).trimmed, back[f]).to_vec())
        .collect();
    let parts: Vec<Result<TriMesh, String>> = sheet
        .patches
        .par_iter()
        .map(|p| {
            let pcs = pieces::pieces(p, spec, &mesh.face_edges, &back);
            let shapes = Shapes::new(&pcs, |f| by_face[f].clone());
            let ar = arrange::arrange(&shapes.rings())?;
            let cols = classify(&ar, &shapes);

            Ok(solid::extrude(&ar, &cols, &heights))
        })
        .collect();
    let parts = parts
        .into_iter()
        .collect::<Result<Vec<TriMesh>, String>>()
        .map_err(Error::Internal)?;
    let mut solid = TriMesh::default();
    for m in &parts {
        let base = solid.vertices.len();
        solid.vertices.extend(m.vertices.iter().copied());
        solid
            .triangles
            .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    crate::support::welded_f32(&solid)
        .check_closed_manifold()
        .map_err(|e| {
            Error::Internal(format!(
                "the diffuser solid is not a closed 2-manifold as written: {e}"
            ))
        })?;
    let folded = fold::check(
        mesh,
        sheet,
        &housings,
        &plates,
        opts.plate,
        board,
        crate::foldback::tolerance(mesh),
    );
    let volume = solid.signed_volume();
    let report = DiffuserReport {
        parts: sheet.patches.len(),
        housings: housings.len(),
        triangles: solid.triangles.len(),
        thin_walls: thin_walls(sheet, &by_face, &rooms, opts.min_wall),
        volume_mm3: volume,
        print_minutes: volume / PRINT_RATE_MM3_S / 60.0,
        max_strip_strain: max_strip_strain(mesh, sheet, spec, opts.strip),
        fold_collisions: folded.collisions,
        fold_worst_overlap: folded.worst_overlap,
        lowered: fitted.lowered,
        lowest_top: fitted.lowest,
        unfit: fitted.unfit,
        max_plate_pullback: max_pullback,
        options: *opts,
        part_files: Vec::new(),
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok(Diffuser {
        mesh: solid,
        housings,
        report,
        parts,
        printed: Vec::new(),
    })
}

/// The column of every triangle: that of its cell, judged at the centroid of the cell's
/// largest triangle (the point farthest from the cell's edges among the candidates, so
/// grid rounding at a kinked edge cannot mislead it).
fn classify(ar: &arrange::Arrangement, shapes: &Shapes) -> Vec<Column> {
    let tri = |t: usize| ar.triangles[t].map(|i| ar.points[i]);
    let mut best = vec![(f64::NEG_INFINITY, usize::MAX); ar.cells];
    for t in 0..ar.triangles.len() {
        let a = crate::geom::signed_area(&tri(t));
        let b = &mut best[ar.cell[t]];
        if a > b.0 {
            *b = (a, t);
        }
    }
    let col: Vec<Column> = best
        .iter()
        .map(|&(_, t)| {
            let p = tri(t);
            shapes.column((p[0] + p[1] + p[2]) / 3.0)
        })
        .collect();
    ar.cell.iter().map(|&c| col[c]).collect()
}

/// A housing's cavity must lie inside its face: past the trimmed edge it would reach over
/// the hinge (or off the board), and its lid would cross the folding line.
fn check_inside(sheet: &Sheet, h: &Housing, opts: &DiffuserOptions) -> Result<(), Error> {
    let t = sheet.face(h.face).trimmed;
    let c = h.corners(0.0);
    if c.iter()
        .all(|&q| (0..3).all(|k| crate::geom::orient(t[k], t[(k + 1) % 3], q) > 0.0))
    {
        return Ok(());
    }
    let room = c
        .iter()
        .flat_map(|&q| (0..3).map(move |k| (q, k)))
        .map(|(q, k)| {
            let d = (t[(k + 1) % 3] - t[k]).normalize();
            d.perp_dot(q - t[k])
        })
        .fold(f64::INFINITY, f64::min);
    Err(Error::Options(format!(
        "the diffuser housing of the module at ({:.2}, {:.2}) on face {} would reach {:.2} mm past the face's trimmed edge: use a --diffuser-clearance below {:.2} mm",
        h.module_centre.x,
        h.module_centre.y,
        h.face,
        -room,
        (opts.clearance + room).max(0.0)
    )))
}

/// A ring on the snapping grid, without repeated points.
fn snapped(ring: &[DVec2]) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = ring.iter().map(|&p| snap(p)).collect();
    out.dedup();
    if out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    out
}

/// Housings with a wall narrower than `min_wall` on some side: to another cavity or hole of
/// the same face, to the face's edge, or to the line a concave fold clips it to (`rooms`,
/// per face and housing).
fn thin_walls(sheet: &Sheet, by_face: &[FaceShapes], rooms: &[Vec<f64>], min_wall: f64) -> usize {
    let mut n = 0;
    for (f, fs) in by_face.iter().enumerate() {
        if fs.housings.is_empty() {
            continue;
        }
        let t = sheet.face(f).trimmed;
        for (i, (c, _, _)) in fs.housings.iter().enumerate() {
            let to_edge = c
                .iter()
                .flat_map(|&q| {
                    (0..3)
                        .map(move |k| crate::geom::point_segment_distance(q, t[k], t[(k + 1) % 3]))
                })
                .fold(f64::INFINITY, f64::min);
            let to_other = (fs.housings.iter().enumerate())
                .filter(|(j, _)| *j != i)
                .map(|(_, (o, _, _))| o)
                .chain(&fs.holes)
                .map(|o| crate::geom::convex_distance(c, o))
                .filter(|&d| d > 0.0)
                .fold(f64::INFINITY, f64::min);
            if to_edge.min(to_other).min(rooms[f][i]) < min_wall {
                n += 1;
            }
        }
    }
    n
}

/// The largest outer-fibre strain of a strip of thickness `t` bent evenly through its
/// hinge's bend angle over the hinge width: `t/2 / R` with `R = width / bend`.
fn max_strip_strain(mesh: &Mesh, sheet: &Sheet, spec: &HingeSpec, t: f64) -> f64 {
    sheet
        .patches
        .iter()
        .flat_map(|p| &p.hinges)
        .map(|h| t * mesh.bend_angle(h.edge) / (2.0 * spec.width(h.kind)))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests;
