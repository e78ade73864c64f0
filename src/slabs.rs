//! Folded-slab check: the fold-back proof treats the board as a sheet of zero thickness; the
//! real board is a slab. Every face's trimmed board, folded onto the mesh and thickened by
//! the board thickness on its outside (the support is inside), must not intersect the slab
//! of any face it shares a vertex with. Pairs are tested exactly as convex polyhedra with
//! the separating-axis theorem (two triangular prisms: their face normals and the cross
//! products of their edge directions).
//!
//! The pull-back that makes this hold at cut edges is [`crate::unfold::layout::thickness_pullback`];
//! hinge-joined faces are pulled back by the hinge offset (paper Eq. 1).

use std::collections::BTreeSet;

use glam::DVec3;
use serde::Serialize;

use crate::mesh::Mesh;
use crate::unfold::{Role, Sheet};

/// What the check measured, for the report.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SlabReport {
    /// Board thickness the slabs were given, mm.
    pub thickness: f64,
    /// Face pairs sharing a vertex that were tested.
    pub pairs: usize,
    /// Smallest separation found between two tested slabs (mm, along the best axis: a lower
    /// bound of their distance).
    pub min_separation: f64,
    /// Largest pull-back of a cut edge beyond the fab margin that the thickness needed, mm.
    pub max_extra_pullback: f64,
}

/// A folded slab: the 3D trimmed triangle and its outward normal.
struct Slab {
    verts: [DVec3; 6],
    /// Directions of its edges: three along the triangle, one across the thickness.
    edges: [DVec3; 4],
    /// Its face normals: top/bottom and the three sides.
    normals: [DVec3; 4],
}

impl Slab {
    /// The prism over triangle `tri`, `t` thick along its unit normal `n`.
    fn prism(tri: [DVec3; 3], n: DVec3, t: f64) -> Slab {
        let e = [tri[1] - tri[0], tri[2] - tri[1], tri[0] - tri[2]];
        Slab {
            verts: [
                tri[0],
                tri[1],
                tri[2],
                tri[0] + n * t,
                tri[1] + n * t,
                tri[2] + n * t,
            ],
            edges: [e[0], e[1], e[2], n],
            normals: [n, e[0].cross(n), e[1].cross(n), e[2].cross(n)],
        }
    }
}

fn slab(mesh: &Mesh, sheet: &Sheet, f: usize, t: f64) -> Slab {
    let tri = sheet.face(f).trimmed.map(|p| sheet.to_mesh(mesh, f, p));
    Slab::prism(tri, mesh.face_normal(f), t)
}

fn interval(verts: &[DVec3], axis: DVec3) -> (f64, f64) {
    verts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            let d = v.dot(axis);
            (lo.min(d), hi.max(d))
        })
}

/// Largest separation of the two slabs over all candidate axes: positive when they are
/// apart (by at least that much), negative when they overlap (by at most that much).
fn separation(a: &Slab, b: &Slab) -> f64 {
    convex_separation(
        (&a.verts, &a.edges, &a.normals),
        (&b.verts, &b.edges, &b.normals),
    )
}

/// A convex polyhedron for the separating-axis test: its vertices, edge directions and face
/// normals.
pub(crate) type Convex<'a> = (&'a [DVec3], &'a [DVec3], &'a [DVec3]);

/// Largest separation of two convex polyhedra over their face normals and the cross
/// products of their edge directions: positive when apart (by at least that much), negative
/// when they overlap (by at most that much).
pub(crate) fn convex_separation(a: Convex, b: Convex) -> f64 {
    let mut axes: Vec<DVec3> = a.2.iter().chain(b.2).copied().collect();
    for ea in a.1 {
        for eb in b.1 {
            axes.push(ea.cross(*eb));
        }
    }
    let mut best = f64::NEG_INFINITY;
    for ax in axes {
        let len = ax.length();
        if len < 1e-9 {
            continue;
        }
        let ax = ax / len;
        let (a0, a1) = interval(a.0, ax);
        let (b0, b1) = interval(b.0, ax);
        best = best.max((b0 - a1).max(a0 - b1));
    }
    best
}

/// Pairs of faces (a < b) that share a vertex: the faces whose folded pieces can meet.
pub(crate) fn vertex_sharing_pairs(mesh: &Mesh) -> BTreeSet<(usize, usize)> {
    let mut by_vertex = vec![Vec::new(); mesh.vertices.len()];
    for (f, tri) in mesh.faces.iter().enumerate() {
        for &v in tri {
            by_vertex[v].push(f);
        }
    }
    by_vertex
        .iter()
        .flat_map(|fs| {
            fs.iter()
                .flat_map(move |&a| fs.iter().filter(move |&&b| a < b).map(move |&b| (a, b)))
        })
        .collect()
}

/// Runs the check; `tol` is how far two slabs may interpenetrate (rounding), mm. Errors
/// name the first colliding pair.
pub fn check(
    mesh: &Mesh,
    sheet: &Sheet,
    thickness: f64,
    fab_margin: f64,
    outline_tolerance: f64,
    tol: f64,
) -> Result<SlabReport, String> {
    let slabs: Vec<Slab> = (0..mesh.faces.len())
        .map(|f| slab(mesh, sheet, f, thickness))
        .collect();
    let pairs = vertex_sharing_pairs(mesh);
    let mut min_sep = f64::INFINITY;
    for &(a, b) in &pairs {
        let s = separation(&slabs[a], &slabs[b]);
        if s < -tol {
            return Err(format!(
                "folded boards of faces {a} and {b} ({thickness} mm thick) overlap by {:.4} mm",
                -s
            ));
        }
        min_sep = min_sep.min(s);
    }
    let max_extra = (0..mesh.edges.len())
        .filter(|&e| sheet.roles[e] == Role::Cut)
        .map(|e| {
            crate::unfold::layout::thickness_pullback(mesh, e, thickness, outline_tolerance)
                - fab_margin
        })
        .fold(0.0f64, f64::max);
    Ok(SlabReport {
        thickness,
        pairs: pairs.len(),
        min_separation: if min_sep.is_finite() { min_sep } else { 0.0 },
        max_extra_pullback: max_extra,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prism(tri: [DVec3; 3], n: DVec3, t: f64) -> Slab {
        Slab::prism(tri, n, t)
    }

    /// Two boards in a 90° inside corner (floor and wall), each stopping `m` short of the
    /// corner line: 0.6 mm slabs overlap when m < 0.6 and clear when m > 0.6.
    #[test]
    fn inside_corner_needs_the_thickness() {
        let t = 0.6;
        let pair = |m: f64| {
            let floor = prism(
                [
                    DVec3::new(m, 0.0, 0.0),
                    DVec3::new(10.0, 0.0, 0.0),
                    DVec3::new(m, 0.0, 10.0),
                ],
                DVec3::Y,
                t,
            );
            let wall = prism(
                [
                    DVec3::new(0.0, m, 0.0),
                    DVec3::new(0.0, m, 10.0),
                    DVec3::new(0.0, 10.0, 0.0),
                ],
                DVec3::X,
                t,
            );
            separation(&floor, &wall)
        };
        assert!((pair(0.5) + 0.1).abs() < 1e-9, "{}", pair(0.5));
        assert!(pair(0.7) > 0.0);
    }
}
