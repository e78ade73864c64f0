//! The 3D-printable support the folded board rests on (PCBend, SIGGRAPH 2023, §3.5).
//!
//! The support is the input surface with every CONVEX hinge edge chamfered so the curved
//! kerf hinge sits flush. For a hinge with bend angle `α` (0 = flat) the interior angle is
//! `θ = π − α` and the chamfer boundary lines run parallel to the edge, at distance
//! `d_θ = w_r / (2·sin(θ/2))` from it, in both adjacent faces. The chamfer is the plane
//! through those two lines: it sits at depth `h = d_θ·cos(θ/2)` below the edge (measured along
//! the bisector of the dihedral) and is exactly `w_r` wide.
//!
//! # Construction (a mesh "bevel")
//! * every face is replaced by its triangle clipped by the offset lines of its chamfered
//!   edges (a smaller, convex triangle); where a corner has exactly one chamfered edge the
//!   new corner lands on the other (un-chamfered) edge and is inserted into the face on the
//!   other side of that edge too (no T-junctions);
//! * every chamfered edge becomes a planar trapezoid strip between the two clipped faces;
//! * at every vertex touching a chamfer the remaining gap is closed by a corner patch.
//!   Runs of un-chamfered edges between two chamfered ones have their middle faces clipped
//!   by a chord at the points where the neighbouring chamfer planes meet those edges (so a
//!   single chamfered edge ending at a convex corner gives exactly the plane-cut result,
//!   e.g. on a cube), and the patch is fan-triangulated around its centroid (around the
//!   vertex itself on a mesh boundary). A patch that comes out flat (collinear, as when the
//!   chord lies exactly in the strip's end) is not triangulated; its points are inserted
//!   into the neighbouring strip/face edges instead, so the result stays manifold.
//! * points closer than `MERGE_EPS` (1e-4 mm) along an edge are merged (float noise in
//!   input files), so corners may move by that much; a chamfer that would leave a face or
//!   an edge less than `MIN_FEATURE` (1 µm) is a [`SupportError::ChamferTooDeep`].
//!
//! Open inputs become a shell: the chamfered surface outside, an un-chamfered copy offset
//! inwards by about [`SupportOptions::thickness`] inside, and side walls along the boundary.
//! Closed components stay solid, or become hollow with [`SupportOptions::shell`] (a wall of
//! at least that much everywhere: see [`shell::Offset::AtLeast`]).
//!
//! # Assembly features
//! What the maker needs to put the board on ([`features`] plans them, [`holes`] builds them):
//! a pocket under each connector for its pins and solder, with the cable's channel (through
//! an open surface's shell to its back; straight through a closed solid to its far side), and
//! every face's number engraved ([`glyph`]) upright as on the board's bottom silkscreen.
//! Faces with holes are triangulated with their holes, and every hole gets walls to a floor
//! or to the matching hole of another surface, so the result is still checked to be a closed
//! 2-manifold.

//!
//! One part per file: [`bevel`] (the chamfered surface), [`shell`] (open surfaces), [`check`]
//! (the closed-2-manifold checker), [`stl`] (the STL writer), [`split`] (a plane cut into
//! closed pieces) and [`parts`] (the parts that fit a printer, `--max-print`); this file holds
//! the public types and the build steps.

use crate::fmath::Det as _;
mod bevel;
mod check;
#[cfg(test)]
mod feature_tests;
mod features;
mod glyph;
mod holes;
pub(crate) mod parts;
pub(crate) mod print;
mod shell;
mod split;
mod stl;
#[cfg(test)]
mod tests;

use crate::mesh::Mesh;
use bevel::{Builder, vertex_normals};
use glam::DVec3;
use shell::open_faces;
use std::collections::BTreeMap;

pub use parts::{Joint, Orientation, PrintVolume};
pub use stl::stl_bytes_titled;
pub(crate) use stl::{stl_bytes, welded_f32};

/// A hinge edge of the unfolding and the rigid width `w_r` of its kerf pattern
/// (4.4 mm for a full hinge, 1.7 mm for a half hinge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportHinge {
    pub edge: usize,
    pub rigid_width: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SupportOptions {
    /// Shell thickness in mm, used for open meshes only.
    pub thickness: f64,
    /// Hollow closed components with this wall (mm); None = solid.
    pub shell: Option<f64>,
    /// Clearance of the pockets around what goes into them, mm.
    pub clearance: f64,
    /// Face numbers to engrave.
    pub labels: Vec<FaceLabel>,
    /// Connector pockets (one per patch).
    pub pockets: Vec<Pocket>,
}

impl Default for SupportOptions {
    fn default() -> Self {
        SupportOptions {
            thickness: 2.0,
            shell: None,
            clearance: print::CLEARANCE,
            labels: Vec::new(),
            pockets: Vec::new(),
        }
    }
}

/// A face number to engrave on the support.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceLabel {
    pub face: usize,
    /// Digits only (the built-in font has nothing else).
    pub text: String,
    /// Which way the digits stand (3D, projected onto the face): the up direction of the
    /// board's bottom text on that face, so both read the same way.
    pub up: DVec3,
}

/// The back of a through-hole connector: its pins stick out of the board's back, which
/// lies flat on `face`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pocket {
    pub face: usize,
    /// Pin centres, on the face's plane (the board's back), in pin order.
    pub pins: Vec<DVec3>,
    /// Side of each pin's square pad, mm: the solder stays on it.
    pub pad: f64,
    /// How far pins and solder reach below the board's back, mm.
    pub depth: f64,
}

/// Where the cable goes from a pocket.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Through the shell of an open surface to its back.
    Back,
    /// Straight through the closed solid, out of this face on the far side.
    Through { exit_face: usize },
    /// Into the hollow of a shelled closed support, and out of this face on the far side.
    Hollow { exit_face: Option<usize> },
    /// No straight way out fits: a blind pocket.
    Blind,
}

/// A pocket as built.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PlacedPocket {
    pub face: usize,
    /// Its opening on the face (3D, a convex loop: the rectangle around the pins, or less
    /// where a shell's window had to be cut down to the inner face).
    pub outline: Vec<DVec3>,
    /// Depth below the face of a blind pocket; None when it goes through.
    pub depth: Option<f64>,
    pub channel: Channel,
}

/// An engraved face number as built.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PlacedLabel {
    pub face: usize,
    pub text: String,
    /// Digit height, mm.
    pub height: f64,
    /// Number of engraved strokes (segments).
    pub strokes: usize,
}

/// The support solid and what was built into it.
#[derive(Clone, Debug, Default)]
pub struct Support {
    pub mesh: TriMesh,
    pub warnings: Vec<String>,
    pub(crate) labels: Vec<PlacedLabel>,
    pub(crate) pockets: Vec<PlacedPocket>,
    /// Cut to fit a printer (`--max-print`).
    pub(crate) parts: Option<parts::Parts>,
}

/// A plain indexed triangle mesh (the support solid), counter-clockwise seen from outside.
#[derive(Clone, Debug, Default)]
pub struct TriMesh {
    pub vertices: Vec<DVec3>,
    pub triangles: Vec<[usize; 3]>,
}

#[derive(Debug, thiserror::Error)]
pub enum SupportError {
    #[error("the mesh has no faces")]
    EmptyMesh,
    #[error("inconsistent mesh: {0}")]
    InvalidMesh(String),
    #[error("hinge on edge {edge}: {reason}")]
    InvalidHinge { edge: usize, reason: String },
    #[error("shell thickness must be a positive number of mm, got {0}")]
    InvalidThickness(f64),
    #[error(
        "chamfer of hinge edge {edge} is too deep: it needs {needed_mm:.3} mm on the faces \
         but only about {available_mm:.3} mm is available (faces too small for this hinge)"
    )]
    ChamferTooDeep {
        edge: usize,
        needed_mm: f64,
        available_mm: f64,
    },
    #[error("could not close the support around vertex {vertex}: {reason}")]
    CornerPatch { vertex: usize, reason: String },
    #[error("shell offset failed at vertex {vertex}: {reason}")]
    Shell { vertex: usize, reason: String },
    #[error("{0} must be a positive number of mm")]
    BadOption(&'static str),
    #[error(
        "--support-shell only hollows closed meshes; this one is an open surface, whose support \
         is a shell already (--support-thickness)"
    )]
    ShellOnOpenMesh,
    #[error(
        "a {wall} mm wall is too thick for this model: the inner surface would cross itself or \
         come closer than {wall} mm to the outside near vertex {vertex}{}",
        match fits { Some(f) => format!(" (about {f:.1} mm fits)"), None => String::new() }
    )]
    ShellTooThick {
        wall: f64,
        vertex: usize,
        fits: Option<f64>,
    },
    #[error("connector pocket on face {face}: {reason}")]
    Pocket { face: usize, reason: String },
    #[error("label of face {face}: {reason}")]
    Label { face: usize, reason: String },
    #[error("internal error, could not build the holes of face {face}: {reason}")]
    Feature { face: usize, reason: String },
    #[error(
        "face {face} is {:.1} x {:.1} mm: it fits a {volume} mm print volume in no \
         orientation (scale the mesh down, or give a larger --max-print)",
        size[0], size[1]
    )]
    FaceTooLargeToPrint {
        face: usize,
        size: [f64; 2],
        volume: String,
    },
    #[error(
        "{what} is {:.0} x {:.0} x {:.0} mm and fits a {volume} mm print volume lying flat in \
         no turn: make the boards smaller (--max-board) for smaller parts",
        size[0], size[1], size[2]
    )]
    PartTooLarge {
        what: String,
        size: [f64; 3],
        volume: String,
    },
    #[error("could not cut the support to fit the printer: {0}")]
    Print(String),
    #[error("internal error, support is not a closed manifold: {0}")]
    NotManifold(String),
}

/// Distance `d_θ` of the chamfer boundary lines from the edge, for rigid width `w_r` and bend
/// angle `α` (`θ = π − α`).
pub(crate) fn chamfer_distance(rigid_width: f64, bend_angle: f64) -> f64 {
    let theta = std::f64::consts::PI - bend_angle;
    rigid_width / (2.0 * (theta / 2.0).sin_det())
}

/// Depth `h = d_θ·cos(θ/2)` of the chamfer plane below the original edge.
pub(crate) fn chamfer_depth(rigid_width: f64, bend_angle: f64) -> f64 {
    let theta = std::f64::consts::PI - bend_angle;
    chamfer_distance(rigid_width, bend_angle) * (theta / 2.0).cos_det()
}

/// Points closer than this along an edge are the same point (mm).
const MERGE_EPS: f64 = 1e-4;
/// Smallest feature the chamfered faces may keep (mm).
const MIN_FEATURE: f64 = 1e-3;
/// Corner polygons flatter than this (mm) are closed by edge splits instead of triangles.
const FLAT_EPS: f64 = 1e-5;
/// Chamfers shallower than this are not cut (mm).
const MIN_DEPTH: f64 = 1e-6;
/// Relative (to the longest edge squared) size of |cross| below which a triangle is degenerate.
const DEGENERATE_REL: f64 = 1e-12;
/// Stricter threshold used while building, so the result passes the final check.
const BUILD_DEGENERATE_REL: f64 = 1e-9;

/// The support solid for `mesh`, and human-readable warnings.
pub fn build_support(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    opts: &SupportOptions,
) -> Result<(TriMesh, Vec<String>), SupportError> {
    build(mesh, hinges, opts).map(|b| (b.out, b.warnings))
}

/// The support solid with its assembly features and what was built.
pub(crate) fn build_assembly_support(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    opts: &SupportOptions,
) -> Result<Support, SupportError> {
    build(mesh, hinges, opts).map(|b| Support {
        mesh: b.out,
        warnings: b.warnings,
        labels: b.labels,
        pockets: b.pockets,
        parts: None,
    })
}

/// What [`build`] makes: the solid, the warnings and (for tests) the chamfer strips.
struct Built {
    out: TriMesh,
    warnings: Vec<String>,
    labels: Vec<PlacedLabel>,
    pockets: Vec<PlacedPocket>,
    /// (edge, [B0, A0, A1, B1]) of every chamfer strip, for tests.
    #[cfg_attr(not(test), allow(dead_code))]
    strips: Vec<(usize, [usize; 4])>,
    /// Output ids of the shell's inner-surface vertices, for tests.
    #[cfg_attr(not(test), allow(dead_code))]
    inner: Vec<usize>,
}

/// The chamfer plane of every edge: distance of its boundary lines from the edge (0 = not
/// chamfered), plane normal (the dihedral bisector) and depth below the edge.
struct Chamfers {
    d: Vec<f64>,
    plane_n: Vec<DVec3>,
    plane_h: Vec<f64>,
}

/// The support, and when its assembly features (engraved numbers, connector pockets and
/// channels) cannot be cut into it, the support without them and a warning: they are
/// conveniences, and a support that fits the board is worth more than a failed run. The
/// plain support's own errors stay errors.
fn build(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    opts: &SupportOptions,
) -> Result<Built, SupportError> {
    let featured = !opts.labels.is_empty() || !opts.pockets.is_empty();
    match build_once(mesh, hinges, opts) {
        Err(e @ (SupportError::Feature { .. } | SupportError::NotManifold(_))) if featured => {
            let plain = SupportOptions {
                labels: Vec::new(),
                pockets: Vec::new(),
                ..opts.clone()
            };
            let mut b = build_once(mesh, hinges, &plain)?;
            b.warnings.insert(
                0,
                format!(
                    "the support's engraved face numbers and connector pockets could not be cut \
                     ({e}); it is written without them: mark the faces and make room under the \
                     connectors' pins by hand"
                ),
            );
            Ok(b)
        }
        r => r,
    }
}

/// The steps of the construction in the module documentation. `mesh` comes from
/// `mesh::validate` (the only way the pipeline makes one), so its topology is not checked again
/// here; the result is checked to be a closed 2-manifold.
fn build_once(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    opts: &SupportOptions,
) -> Result<Built, SupportError> {
    if mesh.faces.is_empty() {
        return Err(SupportError::EmptyMesh);
    }
    let mut warnings = Vec::new();
    check_options(mesh, opts)?;
    let width = hinge_widths(mesh, hinges, &mut warnings)?;
    let ch = chamfers(mesh, &width)?;
    check_face_room(mesh, &ch.d)?;
    let mut b = Builder::new(mesh, ch.d.clone());
    for f in 0..mesh.faces.len() {
        for k in 0..3 {
            b.compute_corner(f, k);
        }
    }
    // chord clipping of faces in runs of un-chamfered edges
    let fans = b.fans()?;
    for fan in &fans {
        b.clip_runs(fan, &ch.plane_n, &ch.plane_h);
    }
    b.check_edge_room()?;
    let vnormals = vertex_normals(mesh);
    // corner polygons first: flat ones become edge splits the face polygons then carry
    let mut patches = Vec::new();
    for fan in &fans {
        if let Some(poly) = b.corner_polygon(fan) {
            patches.push((fan.v, fan.cyclic, poly));
        }
    }
    let polys = (0..mesh.faces.len())
        .map(|f| b.face_polygon(f))
        .collect::<Result<Vec<_>, _>>()?;
    let (shelled, inner) = shell_plan(mesh, opts, &vnormals, &ch, &mut warnings)?;
    let surfaces = features::Surfaces {
        mesh,
        outer: polys
            .iter()
            .map(|p| p.iter().map(|&i| b.verts[i]).collect())
            .collect(),
        inner: (0..mesh.faces.len())
            .map(|f| {
                let [a, c, d] = mesh.faces[f];
                match (shelled[f], inner[a], inner[c], inner[d]) {
                    (true, Some(p), Some(q), Some(r)) => Some([p, r, q]),
                    _ => None,
                }
            })
            .collect(),
    };
    let plan = features::plan(
        &surfaces,
        &opts.labels,
        &opts.pockets,
        opts.clearance,
        opts.shell.is_some(),
    )?;
    warnings.extend(plan.warnings.iter().cloned());
    // the hole loops' vertices, shared by the surfaces and the walls
    let mut outer_holes: BTreeMap<usize, Vec<Vec<usize>>> = BTreeMap::new();
    let mut inner_holes: BTreeMap<usize, Vec<Vec<usize>>> = BTreeMap::new();
    // (top loop, bottom loop when the cut ends on a surface, the cut)
    type Walls<'c> = Vec<(Vec<usize>, Option<Vec<usize>>, &'c features::Cut)>;
    let mut walls: Walls = Vec::new();
    for cut in &plan.cuts {
        let top: Vec<usize> = cut.pts.iter().map(|&p| b.new_vertex(p, None)).collect();
        let mut add = |s: features::Surf, lp: Vec<usize>| match s {
            features::Surf::Outer(f) => outer_holes.entry(f).or_default().push(lp),
            features::Surf::Inner(f) => inner_holes.entry(f).or_default().push(lp),
        };
        add(cut.top, top.clone());
        let bottom = match &cut.bottom {
            features::Bottom::Floor(_) => None,
            features::Bottom::Surface(s, pts) => {
                let lp: Vec<usize> = pts.iter().map(|&p| b.new_vertex(p, None)).collect();
                add(*s, lp.clone());
                Some(lp)
            }
        };
        walls.push((top, bottom, cut));
    }
    emit_surface(
        &mut b,
        &polys,
        &outer_holes,
        patches,
        &ch.plane_n,
        &vnormals,
        &mut warnings,
    )?;
    let mut inner_ids = Vec::new();
    if shelled.iter().any(|&s| s) {
        inner_ids = (b.emit_shell(&shelled, &inner, &inner_holes)?)
            .into_iter()
            .flatten()
            .collect();
    }
    for (mut top, bottom, cut) in walls {
        let mut axis = cut.pts.iter().copied().sum::<DVec3>() / cut.pts.len() as f64;
        let mut dir = cut.dir;
        if let Some((depth, d2)) = cut.bend {
            let mid: Vec<usize> = cut
                .pts
                .iter()
                .map(|&p| b.new_vertex(p + cut.dir * depth, None))
                .collect();
            holes::emit_walls(&b.verts, &mut b.tris, &top, &mid, axis, cut.dir).map_err(
                |reason| SupportError::Feature {
                    face: cut_face(cut),
                    reason,
                },
            )?;
            top = mid;
            axis += cut.dir * depth;
            dir = d2;
        }
        let floor = match (&cut.bottom, bottom) {
            (_, Some(lp)) => lp,
            (features::Bottom::Floor(depth), None) => {
                let lp: Vec<usize> = cut
                    .pts
                    .iter()
                    .map(|&p| b.new_vertex(p + cut.dir * *depth, None))
                    .collect();
                holes::emit_floor(&b.verts, &mut b.tris, &lp, -cut.dir).map_err(|reason| {
                    SupportError::Feature {
                        face: cut_face(cut),
                        reason,
                    }
                })?;
                lp
            }
            _ => unreachable!("a surface bottom always has its loop"),
        };
        holes::emit_walls(&b.verts, &mut b.tris, &top, &floor, axis, dir).map_err(|reason| {
            SupportError::Feature {
                face: cut_face(cut),
                reason,
            }
        })?;
    }
    let (out, strips) = b.into_parts();
    out.check_closed_manifold()
        .map_err(SupportError::NotManifold)?;
    Ok(Built {
        out,
        warnings,
        labels: plan.labels,
        pockets: plan.pockets,
        strips,
        inner: inner_ids,
    })
}

/// The face a cut starts on (for error messages).
fn cut_face(c: &features::Cut) -> usize {
    match c.top {
        features::Surf::Outer(f) | features::Surf::Inner(f) => f,
    }
}

/// Options the geometry does not decide.
fn check_options(mesh: &Mesh, opts: &SupportOptions) -> Result<(), SupportError> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(opts.clearance) {
        return Err(SupportError::BadOption("the pocket clearance"));
    }
    if let Some(w) = opts.shell {
        if !positive(w) {
            return Err(SupportError::BadOption("--support-shell"));
        }
        if shell::open_faces(mesh).iter().all(|&o| o) {
            return Err(SupportError::ShellOnOpenMesh);
        }
    }
    Ok(())
}

/// Which faces get an inner surface and where it lies: open components always (a shell of
/// `opts.thickness`), closed ones when `opts.shell` asks for a hollow support (a wall of at
/// least that much, plus the engraving depth under the faces, which carry the labels).
fn shell_plan(
    mesh: &Mesh,
    opts: &SupportOptions,
    vnormals: &[DVec3],
    ch: &Chamfers,
    warnings: &mut Vec<String>,
) -> Result<(Vec<bool>, Vec<Option<DVec3>>), SupportError> {
    let open = open_faces(mesh);
    let mut inner = vec![None; mesh.vertices.len()];
    if open.iter().any(|&o| o) {
        let t = opts.thickness;
        if !(t.is_finite() && t > 0.0) {
            return Err(SupportError::InvalidThickness(t));
        }
        let pts = shell::inner_points(mesh, &open, vnormals, &shell::Offset::Mean(t))?;
        merge(&mut inner, pts);
        warnings.push(format!(
            "open mesh: support is a {t} mm shell (inner surface not chamfered)"
        ));
    }
    let mut shelled = open.clone();
    if let Some(wall) = opts.shell {
        let closed: Vec<bool> = open.iter().map(|&o| !o).collect();
        let planes: Vec<(DVec3, f64)> = ch
            .plane_n
            .iter()
            .zip(&ch.plane_h)
            .zip(&ch.d)
            .map(|((&n, &h), &d)| (n, if d > 0.0 { h } else { 0.0 }))
            .collect();
        let at = |w: f64| -> Result<Vec<Option<DVec3>>, SupportError> {
            let how = shell::Offset::AtLeast {
                face_wall: w + print::ENGRAVE_DEPTH,
                chamfer_wall: w,
                chamfers: &planes,
            };
            shell::inner_points(mesh, &closed, vnormals, &how)
        };
        let pts = at(wall)?;
        if let Err(vertex) = shell::wall_holds(mesh, &closed, &pts, wall) {
            // the thickest wall that still holds, for the message
            let (mut lo, mut hi) = (0.0, wall);
            for _ in 0..16 {
                let m = 0.5 * (lo + hi);
                match at(m) {
                    Ok(p) if shell::wall_holds(mesh, &closed, &p, m).is_ok() => lo = m,
                    _ => hi = m,
                }
            }
            return Err(SupportError::ShellTooThick {
                wall,
                vertex,
                fits: (lo > 0.05).then_some(lo),
            });
        }
        merge(&mut inner, pts);
        for (s, c) in shelled.iter_mut().zip(&closed) {
            *s |= *c;
        }
    }
    Ok((shelled, inner))
}

fn merge(into: &mut [Option<DVec3>], from: Vec<Option<DVec3>>) {
    for (a, b) in into.iter_mut().zip(from) {
        if b.is_some() {
            *a = b;
        }
    }
}

/// Rigid2 width per edge from the hinge list (None = no hinge). Bad hinges are errors; hinges
/// on boundary edges (nothing to fold onto) and edges listed twice are warned about, the larger
/// width wins.
fn hinge_widths(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    warnings: &mut Vec<String>,
) -> Result<Vec<Option<f64>>, SupportError> {
    let ne = mesh.edges.len();
    let mut width: Vec<Option<f64>> = vec![None; ne];
    let mut boundary_hinges = 0usize;
    for h in hinges {
        if h.edge >= ne {
            return Err(SupportError::InvalidHinge {
                edge: h.edge,
                reason: format!("no such edge (mesh has {ne})"),
            });
        }
        if !(h.rigid_width.is_finite() && h.rigid_width > 0.0) {
            return Err(SupportError::InvalidHinge {
                edge: h.edge,
                reason: format!("rigid width {} is not a positive length", h.rigid_width),
            });
        }
        if mesh.is_boundary(h.edge) {
            boundary_hinges += 1;
            continue;
        }
        if let Some(w) = width[h.edge] {
            if w != h.rigid_width {
                warnings.push(format!(
                    "hinge edge {} listed twice with widths {w} and {} mm; using the larger",
                    h.edge, h.rigid_width
                ));
            }
            width[h.edge] = Some(w.max(h.rigid_width));
        } else {
            width[h.edge] = Some(h.rigid_width);
        }
    }
    if boundary_hinges > 0 {
        warnings.push(format!(
            "{boundary_hinges} hinge(s) on boundary edges ignored (nothing to fold onto)"
        ));
    }
    Ok(width)
}

/// The chamfer of every convex hinge edge (concave and flat-enough ones are not cut).
fn chamfers(mesh: &Mesh, width: &[Option<f64>]) -> Result<Chamfers, SupportError> {
    let ne = mesh.edges.len();
    let mut d = vec![0.0; ne];
    let mut plane_n = vec![DVec3::ZERO; ne];
    let mut plane_h = vec![0.0; ne];
    for e in 0..ne {
        let Some(w) = width[e] else { continue };
        let Some(f1) = mesh.edges[e].faces.1 else {
            continue;
        };
        if !mesh.is_convex(e) {
            continue;
        }
        let alpha = mesh.bend_angle(e);
        let dist = chamfer_distance(w, alpha);
        let depth = chamfer_depth(w, alpha);
        if !dist.is_finite() || dist > 1e9 {
            return Err(SupportError::ChamferTooDeep {
                edge: e,
                needed_mm: dist,
                available_mm: 0.0,
            });
        }
        if depth > MIN_DEPTH {
            d[e] = dist;
            let n = (mesh.face_normal(mesh.edges[e].faces.0) + mesh.face_normal(f1))
                .normalize_or_zero();
            plane_n[e] = n;
            plane_h[e] = depth;
        }
    }
    Ok(Chamfers {
        d,
        plane_n,
        plane_h,
    })
}

/// Stage 1 of the room checks: every clipped face keeps some area (at least `MIN_FEATURE`
/// of inradius), else the deepest chamfer of the face is too deep, with what would fit.
fn check_face_room(mesh: &Mesh, d: &[f64]) -> Result<(), SupportError> {
    for f in 0..mesh.faces.len() {
        let p = mesh.face_points(f);
        let l: [f64; 3] = std::array::from_fn(|k| (p[(k + 1) % 3] - p[k]).length());
        let dk: [f64; 3] = std::array::from_fn(|k| d[mesh.face_edges[f][k]]);
        if dk.iter().all(|&x| x == 0.0) {
            continue;
        }
        let area2 = 2.0 * mesh.face_area(f);
        let used: f64 = (0..3).map(|k| l[k] * dk[k]).sum();
        let s = 1.0 - used / area2;
        let r = area2 / (l[0] + l[1] + l[2]);
        if s * r < MIN_FEATURE {
            let k = (0..3)
                .max_by(|&a, &b| (l[a] * dk[a]).total_cmp(&(l[b] * dk[b])))
                .unwrap_or(0);
            let others = used - l[k] * dk[k];
            let avail = ((area2 * (1.0 - MIN_FEATURE / r) - others) / l[k]).max(0.0);
            return Err(SupportError::ChamferTooDeep {
                edge: mesh.face_edges[f][k],
                needed_mm: dk[k],
                available_mm: avail,
            });
        }
    }
    Ok(())
}

/// The chamfered surface: clipped faces (with their holes), strips, corner patches.
fn emit_surface(
    b: &mut Builder,
    polys: &[Vec<usize>],
    holes: &BTreeMap<usize, Vec<Vec<usize>>>,
    patches: Vec<(usize, bool, Vec<usize>)>,
    plane_n: &[DVec3],
    vnormals: &[DVec3],
    warnings: &mut Vec<String>,
) -> Result<(), SupportError> {
    for (f, poly) in polys.iter().enumerate() {
        let h = holes.get(&f).map(|v| v.as_slice()).unwrap_or(&[]);
        b.emit_face(f, poly, h)?;
    }
    for (e, &n) in plane_n.iter().enumerate() {
        if b.chamfered(e) {
            b.emit_strip(e, n)?;
        }
    }
    let mut lenient = 0usize;
    for (v, cyclic, poly) in &patches {
        if b.emit_patch(*v, *cyclic, poly, vnormals[*v])? {
            lenient += 1;
        }
    }
    if lenient > 0 {
        warnings.push(format!(
            "{lenient} corner patch(es) at saddle-like vertices could not be triangulated \
             facing outwards everywhere; check them in a slicer"
        ));
    }
    Ok(())
}
