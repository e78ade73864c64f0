//! Triangle meshes: loading (OBJ, OFF, STL), validation and the edge/face topology the
//! unfolder needs. Everything downstream works on a validated [`Mesh`]: 2-manifold (with or
//! without boundary), consistently oriented, outward-facing when closed, no degenerate faces.

use crate::fmath::Det as _;
use glam::DVec3;

/// One undirected mesh edge. `faces.0` traverses it as `v[0] -> v[1]` in its
/// counter-clockwise order; `faces.1` (absent on a boundary edge) traverses it `v[1] -> v[0]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub v: [usize; 2],
    pub faces: (usize, Option<usize>),
}

/// A validated triangle mesh in millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<DVec3>,
    /// Counter-clockwise seen from outside.
    pub faces: Vec<[usize; 3]>,
    pub edges: Vec<Edge>,
    /// `face_edges[f][k]` is the edge joining `faces[f][k]` and `faces[f][(k + 1) % 3]`.
    pub face_edges: Vec<[usize; 3]>,
}

impl Mesh {
    pub fn face_points(&self, f: usize) -> [DVec3; 3] {
        let [a, b, c] = self.faces[f];
        [self.vertices[a], self.vertices[b], self.vertices[c]]
    }
    pub fn face_normal(&self, f: usize) -> DVec3 {
        let [a, b, c] = self.face_points(f);
        (b - a).cross(c - a).normalize()
    }
    pub fn face_area(&self, f: usize) -> f64 {
        let [a, b, c] = self.face_points(f);
        0.5 * (b - a).cross(c - a).length()
    }
    pub fn face_centroid(&self, f: usize) -> DVec3 {
        let [a, b, c] = self.face_points(f);
        (a + b + c) / 3.0
    }
    pub fn edge_length(&self, e: usize) -> f64 {
        let [a, b] = self.edges[e].v;
        (self.vertices[a] - self.vertices[b]).length()
    }
    pub fn is_boundary(&self, e: usize) -> bool {
        self.edges[e].faces.1.is_none()
    }
    /// Unsigned bend angle between the two face normals in radians (0 = flat). Boundary: 0.
    pub fn bend_angle(&self, e: usize) -> f64 {
        match self.edges[e].faces {
            (f0, Some(f1)) => self
                .face_normal(f0)
                .dot(self.face_normal(f1))
                .clamp(-1.0, 1.0)
                .acos_det(),
            _ => 0.0,
        }
    }
    /// True when the edge is convex seen from outside (the support must be chamfered there).
    pub fn is_convex(&self, e: usize) -> bool {
        match self.edges[e].faces {
            (f0, Some(f1)) => {
                let ov0 = self.opposite_vertex(f0, e);
                let ov1 = self.opposite_vertex(f1, e);
                (self.vertices[ov1] - self.vertices[ov0]).dot(self.face_normal(f0)) <= 0.0
            }
            _ => false,
        }
    }
    /// The vertex of face `f` not on edge `e`.
    pub fn opposite_vertex(&self, f: usize, e: usize) -> usize {
        let k = self.face_edges[f]
            .iter()
            .position(|&x| x == e)
            .expect("edge of face");
        self.faces[f][(k + 2) % 3]
    }
    /// Index `k` (0..3) of edge `e` within face `f`.
    pub fn local_edge(&self, f: usize, e: usize) -> usize {
        self.face_edges[f]
            .iter()
            .position(|&x| x == e)
            .expect("edge of face")
    }
    pub fn is_closed(&self) -> bool {
        self.edges.iter().all(|e| e.faces.1.is_some())
    }
    pub fn bbox(&self) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for v in &self.vertices {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
        (lo, hi)
    }
    /// Uniformly scaled copy (used by `--scale` and `--auto-scale`).
    pub fn scaled(&self, s: f64) -> Mesh {
        let mut m = self.clone();
        for v in &mut m.vertices {
            *v *= s;
        }
        m
    }
}

mod intersect;
mod proximity;
pub use intersect::{Crossing, first_crossing};
pub use proximity::{Near, closest_facing};

pub mod load;
pub(crate) mod validate;

pub(crate) use load::from_polygons;
pub(crate) use load::load_bytes;
pub use load::{Loaded, load};
pub(crate) use validate::MeshError;
