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
//! Closed components of an otherwise open mesh stay solid.

//!
//! One part per file: [`bevel`] (the chamfered surface), [`shell`] (open surfaces), [`check`]
//! (the closed-2-manifold checker), [`stl`] (the STL writer); this file holds the public types
//! and the build steps.

mod bevel;
mod check;
mod shell;
mod stl;
#[cfg(test)]
mod tests;

use crate::mesh::Mesh;
use bevel::{Builder, Fan, vertex_normals};
use glam::DVec3;
use shell::open_faces;
use std::io;
use std::path::PathBuf;

pub use stl::{stl_bytes, stl_bytes_titled, welded_f32, write_stl};

/// A hinge edge of the unfolding and the rigid width `w_r` of its kerf pattern
/// (4.4 mm for a full hinge, 1.7 mm for a half hinge).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportHinge {
    pub edge: usize,
    pub rigid_width: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportOptions {
    /// Shell thickness in mm, used for open meshes only.
    pub thickness: f64,
}

impl Default for SupportOptions {
    fn default() -> Self {
        SupportOptions { thickness: 2.0 }
    }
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
    #[error("internal error, support is not a closed manifold: {0}")]
    NotManifold(String),
    #[error("i/o error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
}

/// Distance `d_θ` of the chamfer boundary lines from the edge, for rigid width `w_r` and bend
/// angle `α` (`θ = π − α`).
pub fn chamfer_distance(rigid_width: f64, bend_angle: f64) -> f64 {
    let theta = std::f64::consts::PI - bend_angle;
    rigid_width / (2.0 * (theta / 2.0).sin())
}

/// Depth `h = d_θ·cos(θ/2)` of the chamfer plane below the original edge.
pub fn chamfer_depth(rigid_width: f64, bend_angle: f64) -> f64 {
    let theta = std::f64::consts::PI - bend_angle;
    chamfer_distance(rigid_width, bend_angle) * (theta / 2.0).cos()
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

/// What [`build`] makes: the solid, the warnings and (for tests) the chamfer strips.
struct Built {
    out: TriMesh,
    warnings: Vec<String>,
    /// (edge, [B0, A0, A1, B1]) of every chamfer strip, for tests.
    #[cfg_attr(not(test), allow(dead_code))]
    strips: Vec<(usize, [usize; 4])>,
}

/// The chamfer plane of every edge: distance of its boundary lines from the edge (0 = not
/// chamfered), plane normal (the dihedral bisector) and depth below the edge.
struct Chamfers {
    d: Vec<f64>,
    plane_n: Vec<DVec3>,
    plane_h: Vec<f64>,
}

/// The steps of the construction in the module documentation. `mesh` comes from
/// `mesh::validate` (the only way the pipeline makes one), so its topology is not checked again
/// here; the result is checked to be a closed 2-manifold.
fn build(
    mesh: &Mesh,
    hinges: &[SupportHinge],
    opts: &SupportOptions,
) -> Result<Built, SupportError> {
    if mesh.faces.is_empty() {
        return Err(SupportError::EmptyMesh);
    }
    let mut warnings = Vec::new();
    let width = hinge_widths(mesh, hinges, &mut warnings)?;
    let ch = chamfers(mesh, &width)?;
    check_face_room(mesh, &ch.d)?;
    let mut b = Builder::new(mesh, ch.d);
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
    emit_surface(&mut b, &fans, &ch.plane_n, &vnormals, &mut warnings)?;
    shell_if_open(&mut b, opts, &vnormals, &mut warnings)?;
    let (out, strips) = b.into_parts();
    out.check_closed_manifold()
        .map_err(SupportError::NotManifold)?;
    Ok(Built {
        out,
        warnings,
        strips,
    })
}

/// Rigid width per edge from the hinge list (None = no hinge). Bad hinges are errors; hinges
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

/// The chamfered surface: clipped faces, strips, corner patches (flat corner polygons become
/// edge splits first, so they are collected before the faces are emitted).
fn emit_surface(
    b: &mut Builder,
    fans: &[Fan],
    plane_n: &[DVec3],
    vnormals: &[DVec3],
    warnings: &mut Vec<String>,
) -> Result<(), SupportError> {
    let mesh = b.mesh;
    let mut patches = Vec::new();
    for fan in fans {
        if let Some(poly) = b.corner_polygon(fan) {
            patches.push((fan.v, fan.cyclic, poly));
        }
    }
    for f in 0..mesh.faces.len() {
        b.emit_face(f)?;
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

/// Open components become a shell of `opts.thickness` (closed ones stay solid).
fn shell_if_open(
    b: &mut Builder,
    opts: &SupportOptions,
    vnormals: &[DVec3],
    warnings: &mut Vec<String>,
) -> Result<(), SupportError> {
    let mesh = b.mesh;
    let open = open_faces(mesh);
    if open.iter().any(|&o| o) {
        let t = opts.thickness;
        if !(t.is_finite() && t > 0.0) {
            return Err(SupportError::InvalidThickness(t));
        }
        b.emit_shell(&open, vnormals, t)?;
        warnings.push(format!(
            "open mesh: support is a {t} mm shell (inner surface not chamfered)"
        ));
    }
    Ok(())
}
