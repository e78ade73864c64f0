//! Shells: an inner copy of the surface offset inwards and, along an open surface's
//! boundary, walls. Open meshes always get one (they have no inside to fill); closed ones on
//! request (`--support-shell`: a hollow support, less plastic and print time).

use super::bevel::Builder;
use super::check::is_degenerate;
use super::{BUILD_DEGENERATE_REL, SupportError};
use crate::fmath::Det as _;
use crate::geom::point_triangle_distance;
use crate::mesh::Mesh;
use glam::DVec3;

/// Per face: does it belong to a connected component with boundary edges?
pub(crate) fn open_faces(mesh: &Mesh) -> Vec<bool> {
    let nf = mesh.faces.len();
    let mut parent: Vec<usize> = (0..nf).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for ed in &mesh.edges {
        if let (a, Some(c)) = ed.faces {
            let (ra, rc) = (find(&mut parent, a), find(&mut parent, c));
            if ra != rc {
                parent[ra.max(rc)] = ra.min(rc);
            }
        }
    }
    let mut open_root = vec![false; nf];
    for ed in &mesh.edges {
        if ed.faces.1.is_none() {
            let r = find(&mut parent, ed.faces.0);
            open_root[r] = true;
        }
    }
    (0..nf)
        .map(|f| {
            let r = find(&mut parent, f);
            open_root[r]
        })
        .collect()
}

/// How far inside the inner surface lies.
pub(crate) enum Offset<'a> {
    /// Open surfaces: `t` over the mean cosine between the vertex normal and its faces'
    /// normals (clamped to 0.3..1), about `t` from every face.
    Mean(f64),
    /// Hollow closed supports: along the vertex normal until the point is at least
    /// `face_wall` below the plane of every face around the vertex and `chamfer_wall` below
    /// every chamfer plane there (`chamfers[e]` = (plane normal, depth below the edge), zero
    /// depth for an edge without chamfer). The inner faces then keep that wall to their own
    /// face everywhere (each of their corners does, and a plane distance is linear).
    AtLeast {
        face_wall: f64,
        chamfer_wall: f64,
        chamfers: &'a [(DVec3, f64)],
    },
}

/// The inner point of every vertex of the faces in `faces`.
pub(crate) fn inner_points(
    mesh: &Mesh,
    faces: &[bool],
    vnormals: &[DVec3],
    how: &Offset,
) -> Result<Vec<Option<DVec3>>, SupportError> {
    let nv = mesh.vertices.len();
    let mut cos_sum = vec![0.0; nv];
    let mut cos_min = vec![f64::INFINITY; nv];
    let mut cnt = vec![0usize; nv];
    for (f, _) in faces.iter().enumerate().filter(|o| *o.1) {
        let fnrm = mesh.face_normal(f);
        for &v in &mesh.faces[f] {
            let c = fnrm.dot(vnormals[v]);
            cos_sum[v] += c;
            cos_min[v] = cos_min[v].min(c);
            cnt[v] += 1;
        }
    }
    let mut need = vec![0.0f64; nv];
    if let Offset::AtLeast {
        face_wall,
        chamfer_wall,
        chamfers,
    } = how
    {
        for v in 0..nv {
            need[v] = face_wall / cos_min[v];
        }
        for (e, &(pn, h)) in chamfers.iter().enumerate() {
            if h <= 0.0 || !faces[mesh.edges[e].faces.0] {
                continue;
            }
            for v in mesh.edges[e].v {
                let c = pn.dot(vnormals[v]);
                if c > 1e-6 {
                    need[v] = need[v].max((h + chamfer_wall) / c);
                }
            }
        }
    }
    let mut inner = vec![None; nv];
    for v in 0..nv {
        if cnt[v] == 0 {
            continue;
        }
        let c = cos_sum[v] / cnt[v] as f64;
        let strict = matches!(how, Offset::AtLeast { .. });
        if vnormals[v] == DVec3::ZERO || c.is_nan() || c <= 0.05 || (strict && cos_min[v] <= 0.05) {
            return Err(SupportError::Shell {
                vertex: v,
                reason: "no usable vertex normal (surface folds back on itself)".into(),
            });
        }
        let off = match how {
            Offset::Mean(t) => t / c.clamp(0.3, 1.0),
            Offset::AtLeast { .. } => need[v],
        };
        inner[v] = Some(mesh.vertices[v] - vnormals[v] * off);
    }
    Ok(inner)
}

/// Whether the inner surface of a hollow support (faces `faces`, inner points `inner`)
/// keeps `wall` from the outer surface: no inner face turned over, every inner point inside
/// the model and at least `wall` from every face of it. Err names the first vertex that
/// fails.
pub(crate) fn wall_holds(
    mesh: &Mesh,
    faces: &[bool],
    inner: &[Option<DVec3>],
    wall: f64,
) -> Result<(), usize> {
    for (f, _) in faces.iter().enumerate().filter(|o| *o.1) {
        let [a, b, c] = mesh.faces[f];
        let (Some(pa), Some(pb), Some(pc)) = (inner[a], inner[b], inner[c]) else {
            return Err(a);
        };
        let n = (pb - pa).cross(pc - pa);
        if n.dot(mesh.face_normal(f)) <= 1e-9 * n.length().max(1e-300) {
            return Err(a);
        }
    }
    let tris: Vec<[DVec3; 3]> = (0..mesh.faces.len()).map(|f| mesh.face_points(f)).collect();
    for (v, p) in inner.iter().enumerate() {
        let Some(p) = *p else { continue };
        let d = tris
            .iter()
            .map(|&t| point_triangle_distance(p, t))
            .fold(f64::INFINITY, f64::min);
        if d < wall * (1.0 - 1e-6) || winding(p, &tris) < 0.5 {
            return Err(v);
        }
    }
    Ok(())
}

/// Generalised winding number of `p` with respect to the closed triangle set `tris`
/// (1 inside, 0 outside; Van Oosterom–Strackee solid angles).
pub(crate) fn winding(p: DVec3, tris: &[[DVec3; 3]]) -> f64 {
    let mut sum = 0.0;
    for t in tris {
        let (a, b, c) = (t[0] - p, t[1] - p, t[2] - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
        sum += 2.0 * num.atan2_det(den);
    }
    sum / (4.0 * std::f64::consts::PI)
}

impl Builder<'_> {
    /// Adds the inner surface of the faces in `faces` (inner points `inner`, each face with
    /// its `holes`: loops of output ids on its inner triangle) and the walls along their
    /// boundary edges.
    pub(crate) fn emit_shell(
        &mut self,
        faces: &[bool],
        inner: &[Option<DVec3>],
        holes: &std::collections::BTreeMap<usize, Vec<Vec<usize>>>,
    ) -> Result<Vec<Option<usize>>, SupportError> {
        let mesh = self.mesh;
        let ids: Vec<Option<usize>> = inner
            .iter()
            .map(|p| p.map(|p| self.new_vertex(p, None)))
            .collect();
        let iv = |v: usize| {
            ids[v].ok_or_else(|| SupportError::Shell {
                vertex: v,
                reason: "missing inner vertex".into(),
            })
        };
        for (f, _) in faces.iter().enumerate().filter(|o| *o.1) {
            let [a, bb, c] = mesh.faces[f];
            let t = [iv(a)?, iv(c)?, iv(bb)?];
            match holes.get(&f) {
                Some(h) if !h.is_empty() => {
                    let [p, q, r] = t.map(|i| self.verts[i]);
                    let n = (q - p).cross(r - p).normalize_or_zero();
                    super::holes::emit_region(&self.verts, &mut self.tris, &t, h, n)
                        .map_err(|reason| SupportError::Feature { face: f, reason })?;
                }
                _ => self.push_checked(t, a)?,
            }
        }
        for e in 0..mesh.edges.len() {
            let ed = &mesh.edges[e];
            if ed.faces.1.is_some() || !faces[ed.faces.0] {
                continue;
            }
            let [a, bv] = ed.v;
            let oa = self.orig_id(a);
            let ob = self.orig_id(bv);
            let mids = self.side_points(e, oa, ob);
            let (ia, ib) = (iv(a)?, iv(bv)?);
            // Wall polygon a, a', b', b, mids reversed; fan from a'.
            self.push_checked([ia, ib, ob], a)?;
            let mut prev = ob;
            for &m in mids.iter().rev() {
                self.push_checked([ia, prev, m], a)?;
                prev = m;
            }
            self.push_checked([ia, prev, oa], a)?;
        }
        Ok(ids)
    }

    /// Add a shell triangle, refusing a degenerate one (attributed to vertex `v`).
    fn push_checked(&mut self, t: [usize; 3], v: usize) -> Result<(), SupportError> {
        if is_degenerate(
            self.verts[t[0]],
            self.verts[t[1]],
            self.verts[t[2]],
            BUILD_DEGENERATE_REL,
        ) {
            return Err(SupportError::Shell {
                vertex: v,
                reason: "degenerate shell triangle".into(),
            });
        }
        self.tris.push(t);
        Ok(())
    }
}
