//! The bevel builder: clipped faces, chamfer strips and corner patches (see the module
//! documentation of [`super`] for the construction).

use super::check::is_degenerate;
use super::{BUILD_DEGENERATE_REL, FLAT_EPS, MERGE_EPS, MIN_FEATURE, SupportError, TriMesh};
use crate::fmath::Det as _;
use crate::mesh::Mesh;
use glam::DVec3;
use std::collections::BTreeMap;

/// What a face keeps of one of its corners.
#[derive(Clone, Copy, Debug, PartialEq)]
enum CornerPts {
    /// One point (the vertex itself, a point on an edge, or an interior point).
    Single(usize),
    /// The corner is cut off by a chord from a point on the in-edge to one on the out-edge.
    Chord { inp: usize, out: usize },
}

impl CornerPts {
    fn inp(self) -> usize {
        match self {
            CornerPts::Single(i) | CornerPts::Chord { inp: i, .. } => i,
        }
    }
    fn out(self) -> usize {
        match self {
            CornerPts::Single(i) | CornerPts::Chord { out: i, .. } => i,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct EdgePoint {
    /// Distance from the edge end this point belongs to.
    t: f64,
    id: usize,
}

/// The faces around one vertex, in the order "next = across the in-edge".
pub(crate) struct Fan {
    pub(crate) v: usize,
    /// (face, local corner index of `v`).
    faces: Vec<(usize, usize)>,
    /// `g[i]` is the out-edge of `faces[i]` at `v`; a linear (boundary) fan has one more entry,
    /// the in-edge of the last face. Face `i` lies between `g[i]` and `g[(i + 1) % g.len()]`.
    g: Vec<usize>,
    pub(crate) cyclic: bool,
}

pub(crate) struct Builder<'m> {
    pub(crate) mesh: &'m Mesh,
    /// Chamfer distance per edge (0 = not chamfered).
    d: Vec<f64>,
    pub(crate) verts: Vec<DVec3>,
    /// The chamfered edge responsible for an output vertex (error attribution).
    src: Vec<Option<usize>>,
    orig: Vec<Option<usize>>,
    edge_pts: Vec<[Vec<EdgePoint>; 2]>,
    corners: Vec<[CornerPts; 3]>,
    corner_t: Vec<[f64; 3]>,
    pub(crate) tris: Vec<[usize; 3]>,
    strips: Vec<(usize, [usize; 4])>,
    /// Directed polygon edge -> points to insert, ordered from its first end.
    splits: BTreeMap<(usize, usize), Vec<usize>>,
}

fn other_face(mesh: &Mesh, e: usize, f: usize) -> Option<usize> {
    let ed = &mesh.edges[e];
    if ed.faces.0 == f {
        ed.faces.1
    } else {
        Some(ed.faces.0)
    }
}

/// Interior angle of face `f` at local corner `k`.
fn corner_angle(mesh: &Mesh, f: usize, k: usize) -> f64 {
    let p = mesh.face_points(f);
    let u = p[(k + 1) % 3] - p[k];
    let w = p[(k + 2) % 3] - p[k];
    u.angle_between(w)
}

/// Angle-weighted vertex normals (zero for unused vertices).
pub(crate) fn vertex_normals(mesh: &Mesh) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; mesh.vertices.len()];
    for f in 0..mesh.faces.len() {
        let fnrm = mesh.face_normal(f);
        for k in 0..3 {
            n[mesh.faces[f][k]] += fnrm * corner_angle(mesh, f, k);
        }
    }
    n.iter().map(|v| v.normalize_or_zero()).collect()
}

impl<'m> Builder<'m> {
    /// An empty builder for `mesh` with chamfer distance `d` per edge (0 = not chamfered).
    pub(crate) fn new(mesh: &'m Mesh, d: Vec<f64>) -> Self {
        let (ne, nf) = (mesh.edges.len(), mesh.faces.len());
        Builder {
            mesh,
            d,
            verts: Vec::new(),
            src: Vec::new(),
            orig: vec![None; mesh.vertices.len()],
            edge_pts: vec![[Vec::new(), Vec::new()]; ne],
            corners: vec![[CornerPts::Single(usize::MAX); 3]; nf],
            corner_t: vec![[0.0; 3]; nf],
            tris: Vec::new(),
            strips: Vec::new(),
            splits: BTreeMap::new(),
        }
    }

    /// The output (vertices, triangles) and the chamfer strips (for tests).
    pub(crate) fn into_parts(self) -> (TriMesh, Vec<(usize, [usize; 4])>) {
        let out = TriMesh {
            vertices: self.verts,
            triangles: self.tris,
        };
        (out, self.strips)
    }

    /// Whether edge `e` is chamfered.
    pub(crate) fn chamfered(&self, e: usize) -> bool {
        self.d[e] > 0.0
    }

    /// Stage 2 of the room checks: the corner points on an un-chamfered edge, coming from
    /// both ends, must not cross (or come closer than `MIN_FEATURE`); the error names the
    /// chamfer that put the farther point there.
    pub(crate) fn check_edge_room(&self) -> Result<(), SupportError> {
        let mesh = self.mesh;
        for e in 0..mesh.edges.len() {
            if self.d[e] > 0.0 {
                continue;
            }
            let len = mesh.edge_length(e);
            let far = |pts: &Vec<EdgePoint>| {
                pts.iter()
                    .copied()
                    .max_by(|a, c| a.t.total_cmp(&c.t))
                    .map(|p| (p.t, Some(p.id)))
                    .unwrap_or((0.0, None))
            };
            let (t0, i0) = far(&self.edge_pts[e][0]);
            let (t1, i1) = far(&self.edge_pts[e][1]);
            if t0 + t1 > len - MIN_FEATURE {
                let (t, other, id) = if t0 >= t1 { (t0, t1, i0) } else { (t1, t0, i1) };
                let c = id.and_then(|i| self.src[i]).unwrap_or(e);
                let needed = self.d[c];
                let avail = (needed * (len - MIN_FEATURE - other) / t).max(0.0);
                return Err(SupportError::ChamferTooDeep {
                    edge: c,
                    needed_mm: needed,
                    available_mm: avail,
                });
            }
        }
        Ok(())
    }
}

impl Builder<'_> {
    pub(crate) fn new_vertex(&mut self, p: DVec3, src: Option<usize>) -> usize {
        self.verts.push(p);
        self.src.push(src);
        self.verts.len() - 1
    }

    pub(crate) fn orig_id(&mut self, v: usize) -> usize {
        if let Some(i) = self.orig[v] {
            return i;
        }
        let i = self.new_vertex(self.mesh.vertices[v], None);
        self.orig[v] = Some(i);
        i
    }

    /// The point at distance `t` from vertex `from` along edge `e` (shared by all users).
    fn edge_point(&mut self, e: usize, from: usize, t: f64, src: Option<usize>) -> usize {
        let ed = &self.mesh.edges[e];
        let end = if ed.v[0] == from { 0 } else { 1 };
        let other = ed.v[1 - end];
        if let Some(p) = self.edge_pts[e][end]
            .iter()
            .find(|p| (p.t - t).abs() <= MERGE_EPS)
        {
            return p.id;
        }
        let a = self.mesh.vertices[from];
        let dir = (self.mesh.vertices[other] - a).normalize_or_zero();
        let id = self.new_vertex(a + dir * t, src);
        self.edge_pts[e][end].push(EdgePoint { t, id });
        id
    }

    pub(crate) fn compute_corner(&mut self, f: usize, k: usize) {
        let mesh = self.mesh;
        let p = mesh.face_points(f);
        let v = mesh.faces[f][k];
        let e_out = mesh.face_edges[f][k];
        let e_in = mesh.face_edges[f][(k + 2) % 3];
        let (d_out, d_in) = (self.d[e_out], self.d[e_in]);
        let u = (p[(k + 1) % 3] - p[k]).normalize();
        let w = (p[(k + 2) % 3] - p[k]).normalize();
        let sin = u.cross(w).length();
        let (id, t) = match (d_in > 0.0, d_out > 0.0) {
            (false, false) => (self.orig_id(v), 0.0),
            (true, true) => {
                let x = p[k] + (u * d_in + w * d_out) / sin;
                let src = if d_in >= d_out { e_in } else { e_out };
                (self.new_vertex(x, Some(src)), 0.0)
            }
            // Offset line of the in-edge meets the (un-chamfered) out-edge.
            (true, false) => {
                let t = d_in / sin;
                (self.edge_point(e_out, v, t, Some(e_in)), t)
            }
            // Offset line of the out-edge meets the (un-chamfered) in-edge.
            (false, true) => {
                let t = d_out / sin;
                (self.edge_point(e_in, v, t, Some(e_out)), t)
            }
        };
        self.corners[f][k] = CornerPts::Single(id);
        self.corner_t[f][k] = t;
    }

    pub(crate) fn fans(&self) -> Result<Vec<Fan>, SupportError> {
        let mesh = self.mesh;
        let mut inc: Vec<Vec<(usize, usize)>> = vec![Vec::new(); mesh.vertices.len()];
        for (f, face) in mesh.faces.iter().enumerate() {
            for (k, &v) in face.iter().enumerate() {
                inc[v].push((f, k));
            }
        }
        let mut fans = Vec::new();
        for (v, list) in inc.iter().enumerate() {
            let mut seen = vec![false; list.len()];
            let idx = |f: usize| list.iter().position(|&(g, _)| g == f);
            let walk = |start: usize, seen: &mut Vec<bool>| -> Result<Fan, SupportError> {
                let mut fan = Fan {
                    v,
                    faces: Vec::new(),
                    g: Vec::new(),
                    cyclic: false,
                };
                let mut cur = start;
                loop {
                    seen[cur] = true;
                    let (f, k) = list[cur];
                    fan.faces.push((f, k));
                    fan.g.push(mesh.face_edges[f][k]);
                    let e_in = mesh.face_edges[f][(k + 2) % 3];
                    match other_face(mesh, e_in, f) {
                        None => {
                            fan.g.push(e_in);
                            break;
                        }
                        Some(g) => {
                            let next = idx(g).ok_or_else(|| {
                                SupportError::InvalidMesh(format!(
                                    "face {g} across edge {e_in} does not contain vertex {v}"
                                ))
                            })?;
                            if next == start {
                                fan.cyclic = true;
                                break;
                            }
                            if seen[next] {
                                return Err(SupportError::InvalidMesh(format!(
                                    "faces around vertex {v} do not form a fan"
                                )));
                            }
                            cur = next;
                        }
                    }
                }
                Ok(fan)
            };
            // Boundary fans start at the face whose out-edge is a boundary edge.
            for (i, &(f, k)) in list.iter().enumerate() {
                if mesh.is_boundary(mesh.face_edges[f][k]) && !seen[i] {
                    fans.push(walk(i, &mut seen)?);
                }
            }
            while let Some(i) = seen.iter().position(|&s| !s) {
                fans.push(walk(i, &mut seen)?);
            }
        }
        Ok(fans)
    }

    /// Clip the middle faces of every run of un-chamfered edges bounded by chamfered ones.
    pub(crate) fn clip_runs(&mut self, fan: &Fan, plane_n: &[DVec3], plane_h: &[f64]) {
        let mesh = self.mesh;
        let n = fan.g.len();
        let is_c: Vec<bool> = fan.g.iter().map(|&e| self.d[e] > 0.0).collect();
        let Some(first_c) = is_c.iter().position(|&c| c) else {
            return;
        };
        // Runs as (a, len) in g-index space, each bounded by chamfered edges on both sides.
        let mut runs = Vec::new();
        if fan.cyclic {
            let mut i = 1;
            while i <= n {
                let j = (first_c + i) % n;
                if is_c[j] {
                    i += 1;
                    continue;
                }
                let mut len = 0;
                while !is_c[(j + len) % n] {
                    len += 1;
                }
                runs.push((j, len));
                i += len;
            }
        } else {
            let mut j = 0;
            while j < n {
                if is_c[j] {
                    j += 1;
                    continue;
                }
                let mut len = 0;
                while j + len < n && !is_c[j + len] {
                    len += 1;
                }
                // Runs touching the mesh boundary keep their faces' corners at the vertex.
                if j > 0 && j + len < n {
                    runs.push((j, len));
                }
                j += len;
            }
        }
        let nfaces = fan.faces.len();
        let v = fan.v;
        for (a, len) in runs {
            if len < 2 {
                continue;
            }
            let gi = |i: usize| (a + i) % n; // i-th edge of the run
            // End faces: the face before g[a] and the face starting at g[b].
            let (fa, ka) = fan.faces[(a + nfaces - 1) % nfaces];
            let (fb, kb) = fan.faces[gi(len - 1) % nfaces];
            let (pa, ta) = (self.corners[fa][ka].inp(), self.corner_t[fa][ka]);
            let (pb, tb) = (self.corners[fb][kb].out(), self.corner_t[fb][kb]);
            let c_before = fan.g[(a + n - 1) % n];
            let c_after = fan.g[gi(len)];
            let mut ids = vec![pa];
            for i in 1..len - 1 {
                let e = fan.g[gi(i)];
                let ed = &mesh.edges[e];
                let other = if ed.v[0] == v { ed.v[1] } else { ed.v[0] };
                let u = (mesh.vertices[other] - mesh.vertices[v]).normalize();
                let interp = ta + (tb - ta) * i as f64 / (len - 1) as f64;
                let mut t_plane: Option<f64> = None;
                for c in [c_before, c_after] {
                    let dn = u.dot(plane_n[c]);
                    if dn < -1e-9 {
                        let t = plane_h[c] / -dn;
                        t_plane = Some(t_plane.map_or(t, |x: f64| x.max(t)));
                    }
                }
                let t = match t_plane {
                    Some(t) if t > 0.0 && t <= 2.0 * ta.max(tb) => t,
                    _ => interp,
                };
                let src = if self.d[c_before] >= self.d[c_after] {
                    c_before
                } else {
                    c_after
                };
                ids.push(self.edge_point(e, v, t, Some(src)));
            }
            ids.push(pb);
            // Middle faces: face (a + i) lies between run edges i and i + 1.
            for i in 0..len - 1 {
                let (f, k) = fan.faces[gi(i) % nfaces];
                self.corners[f][k] = CornerPts::Chord {
                    inp: ids[i + 1],
                    out: ids[i],
                };
            }
        }
    }

    /// Points on edge `e` strictly between `start` and `end` (ids), ordered from `start`.
    pub(crate) fn side_points(&self, e: usize, start: usize, end: usize) -> Vec<usize> {
        let ed = &self.mesh.edges[e];
        let len = self.mesh.edge_length(e);
        let mut pts: Vec<(f64, usize)> = Vec::new();
        for p in &self.edge_pts[e][0] {
            pts.push((p.t, p.id));
        }
        for p in &self.edge_pts[e][1] {
            pts.push((len - p.t, p.id));
        }
        let s_of = |id: usize| -> f64 {
            if self.orig[ed.v[0]] == Some(id) {
                0.0
            } else if self.orig[ed.v[1]] == Some(id) {
                len
            } else {
                pts.iter()
                    .find(|p| p.1 == id)
                    .map(|p| p.0)
                    .unwrap_or(f64::NAN)
            }
        };
        let (s0, s1) = (s_of(start), s_of(end));
        let (lo, hi) = (s0.min(s1), s0.max(s1));
        let mut inner: Vec<(f64, usize)> = pts
            .into_iter()
            .filter(|&(s, id)| id != start && id != end && s > lo && s < hi)
            .collect();
        inner.sort_by(|a, b| a.0.total_cmp(&b.0));
        if s0 > s1 {
            inner.reverse();
        }
        inner.into_iter().map(|p| p.1).collect()
    }

    /// The C edge to blame for trouble around face `f`.
    fn blame_face(&self, f: usize) -> (usize, f64) {
        let mesh = self.mesh;
        let mut best = (mesh.face_edges[f][0], 0.0);
        for &v in &mesh.faces[f] {
            for (e, ed) in mesh.edges.iter().enumerate() {
                if (ed.v[0] == v || ed.v[1] == v) && self.d[e] > best.1 {
                    best = (e, self.d[e]);
                }
            }
        }
        best
    }

    /// The clipped polygon of face `f` (output ids, convex, counter-clockwise about its
    /// normal, with every point other pieces put on its edges). Call after the corner
    /// polygons registered their splits.
    pub(crate) fn face_polygon(&mut self, f: usize) -> Result<Vec<usize>, SupportError> {
        let mesh = self.mesh;
        let mut poly: Vec<usize> = Vec::new();
        for k in 0..3 {
            let c = self.corners[f][k];
            poly.push(c.inp());
            poly.push(c.out());
            let e = mesh.face_edges[f][k];
            if self.d[e] == 0.0 {
                let end = self.corners[f][(k + 1) % 3].inp();
                poly.extend(self.side_points(e, c.out(), end));
            }
        }
        let poly = self.apply_splits(&dedup_cyclic(poly));
        if !convex_ok(&self.verts, &poly, mesh.face_normal(f)) {
            return Err(self.face_error(f));
        }
        Ok(poly)
    }

    fn face_error(&self, f: usize) -> SupportError {
        let (edge, needed) = self.blame_face(f);
        SupportError::ChamferTooDeep {
            edge,
            needed_mm: needed,
            available_mm: 0.0,
        }
    }

    /// Emits face `f` from its polygon: a fan, or with `holes` (loops of output ids inside
    /// it) a constrained triangulation.
    pub(crate) fn emit_face(
        &mut self,
        f: usize,
        poly: &[usize],
        holes: &[Vec<usize>],
    ) -> Result<(), SupportError> {
        let normal = self.mesh.face_normal(f);
        if !holes.is_empty() {
            return super::holes::emit_region(&self.verts, &mut self.tris, poly, holes, normal)
                .map_err(|reason| SupportError::Feature { face: f, reason });
        }
        let tris = triangulate(
            &mut self.verts,
            &mut self.src,
            poly,
            normal,
            &[],
            Triangulation::STRICT,
        )
        .ok_or_else(|| self.face_error(f))?;
        self.tris.extend(tris);
        Ok(())
    }

    pub(crate) fn emit_strip(&mut self, e: usize, normal: DVec3) -> Result<(), SupportError> {
        let mesh = self.mesh;
        let ed = &mesh.edges[e];
        let Some(f1) = ed.faces.1 else { return Ok(()) };
        let f0 = ed.faces.0;
        let [v0, v1] = ed.v;
        let corner = |f: usize, v: usize| -> usize {
            let k = mesh.faces[f].iter().position(|&x| x == v).unwrap_or(0);
            self.corners[f][k].out()
        };
        let a0 = corner(f0, v0);
        let b0 = corner(f0, v1);
        let a1 = corner(f1, v0);
        let b1 = corner(f1, v1);
        let quad = [b0, a0, a1, b1];
        let poly = self.apply_splits(&quad);
        let tris = triangulate(
            &mut self.verts,
            &mut self.src,
            &poly,
            normal,
            &[],
            Triangulation::STRICT,
        )
        .ok_or(SupportError::ChamferTooDeep {
            edge: e,
            needed_mm: self.d[e],
            available_mm: 0.0,
        })?;
        self.tris.extend(tris);
        self.strips.push((e, quad));
        Ok(())
    }

    /// Insert the split points registered by flat corner polygons into `poly`'s edges.
    fn apply_splits(&self, poly: &[usize]) -> Vec<usize> {
        let n = poly.len();
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let (a, c) = (poly[i], poly[(i + 1) % n]);
            out.push(a);
            if let Some(mid) = self.splits.get(&(a, c)) {
                out.extend(mid.iter().copied());
            } else if let Some(mid) = self.splits.get(&(c, a)) {
                out.extend(mid.iter().rev().copied());
            }
        }
        out
    }

    /// The polygon closing the gap around a fan's vertex, or None when there is no gap.
    /// A flat (collinear) gap is closed by splitting the neighbours' edges instead.
    pub(crate) fn corner_polygon(&mut self, fan: &Fan) -> Option<Vec<usize>> {
        let mut poly = Vec::new();
        if !fan.cyclic {
            poly.push(self.orig_id(fan.v));
        }
        for &(f, k) in &fan.faces {
            let c = self.corners[f][k];
            poly.push(c.out());
            poly.push(c.inp());
        }
        let poly = dedup_cyclic(poly);
        if poly.len() < 3 {
            return None;
        }
        // Collinear? Line through the two points farthest apart.
        let p = |i: usize| self.verts[poly[i]];
        let far = |from: DVec3| {
            (0..poly.len())
                .max_by(|&x, &y| {
                    (p(x) - from)
                        .length_squared()
                        .total_cmp(&(p(y) - from).length_squared())
                })
                .unwrap_or(0)
        };
        let q = far(p(0));
        let r = far(p(q));
        let (o, dir) = (p(q), (p(r) - p(q)).normalize_or_zero());
        let flat = dir != DVec3::ZERO
            && (0..poly.len()).all(|i| {
                let x = p(i) - o;
                (x - dir * x.dot(dir)).length() < FLAT_EPS
            });
        if !flat {
            return Some(poly);
        }
        let n = poly.len();
        let param: Vec<f64> = (0..n).map(|i| (p(i) - o).dot(dir)).collect();
        for i in 0..n {
            let j = (i + 1) % n;
            let (lo, hi) = (param[i].min(param[j]), param[i].max(param[j]));
            let mut mid: Vec<usize> = (0..n)
                .filter(|&m| param[m] > lo + MERGE_EPS && param[m] < hi - MERGE_EPS)
                .collect();
            if mid.is_empty() {
                continue;
            }
            mid.sort_by(|&x, &y| param[x].total_cmp(&param[y]));
            if param[i] > param[j] {
                mid.reverse();
            }
            self.splits.insert(
                (poly[i], poly[j]),
                mid.into_iter().map(|m| poly[m]).collect(),
            );
        }
        None
    }

    /// Close the gap around a vertex. Returns true when only a lenient triangulation worked.
    pub(crate) fn emit_patch(
        &mut self,
        v: usize,
        cyclic: bool,
        poly: &[usize],
        vnormal: DVec3,
    ) -> Result<bool, SupportError> {
        let poly = self.apply_splits(poly);
        let apex_first = !cyclic || poly.len() == 3;
        let prefer: &[usize] = if apex_first { &[0] } else { &[] };
        let centroid_first = !apex_first;
        // strictly first; a relaxed triangulation is reported (Ok(true)) to the caller
        for strict in [true, false] {
            if let Some(t) = triangulate(
                &mut self.verts,
                &mut self.src,
                &poly,
                vnormal,
                prefer,
                Triangulation {
                    strict,
                    centroid_first,
                },
            ) {
                self.tris.extend(t);
                return Ok(!strict);
            }
        }
        Err(SupportError::CornerPatch {
            vertex: v,
            reason: "corner polygon is degenerate".into(),
        })
    }
}

fn dedup_cyclic(mut poly: Vec<usize>) -> Vec<usize> {
    poly.dedup();
    while poly.len() > 1 && poly.first() == poly.last() {
        poly.pop();
    }
    poly
}

/// A convex, simple, positively oriented (about `normal`) polygon with no repeated points;
/// collinear points are allowed.
fn convex_ok(verts: &[DVec3], poly: &[usize], normal: DVec3) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let p = |i: usize| verts[poly[i % n]];
    let mut turning = 0.0;
    let mut area = 0.0;
    for i in 0..n {
        let a = p(i + 1) - p(i);
        let b = p(i + 2) - p(i + 1);
        if a.length() <= MERGE_EPS {
            return false;
        }
        let cr = a.cross(b).dot(normal);
        if cr < -1e-9 * a.length() * b.length() {
            return false;
        }
        turning += cr.atan2_det(a.dot(b));
        area += p(i).cross(p(i + 1)).dot(normal);
    }
    (turning - std::f64::consts::TAU).abs() < 1e-6 && area * 0.5 > MIN_FEATURE * MIN_FEATURE
}

/// How [`triangulate`] fans a polygon.
#[derive(Clone, Copy, Debug)]
struct Triangulation {
    /// Every triangle must face along the polygon's normal.
    strict: bool,
    /// Try the centroid as the apex before every vertex (else after them).
    centroid_first: bool,
}

impl Triangulation {
    /// Triangles facing along the normal, vertex apexes first.
    const STRICT: Triangulation = Triangulation {
        strict: true,
        centroid_first: false,
    };
}

/// Fan-triangulate `poly`, trying the apexes in `prefer`, then the centroid (first if
/// `how.centroid_first`), then every vertex. With `how.strict`, every triangle must face
/// along `normal`.
fn triangulate(
    verts: &mut Vec<DVec3>,
    src: &mut Vec<Option<usize>>,
    poly: &[usize],
    normal: DVec3,
    prefer: &[usize],
    how: Triangulation,
) -> Option<Vec<[usize; 3]>> {
    let Triangulation {
        strict,
        centroid_first,
    } = how;
    let n = poly.len();
    if n < 3 {
        return None;
    }
    let good = |a: DVec3, b: DVec3, c: DVec3| {
        !is_degenerate(a, b, c, BUILD_DEGENERATE_REL)
            && (!strict || normal == DVec3::ZERO || (b - a).cross(c - a).dot(normal) > 0.0)
    };
    let try_apex = |verts: &Vec<DVec3>, j: usize| -> Option<Vec<[usize; 3]>> {
        let mut out = Vec::with_capacity(n - 2);
        for i in 1..n - 1 {
            let (a, b, c) = (poly[j], poly[(j + i) % n], poly[(j + i + 1) % n]);
            if !good(verts[a], verts[b], verts[c]) {
                return None;
            }
            out.push([a, b, c]);
        }
        Some(out)
    };
    let try_centroid = |verts: &mut Vec<DVec3>, src: &mut Vec<Option<usize>>| {
        let c: DVec3 = poly.iter().map(|&i| verts[i]).sum::<DVec3>() / n as f64;
        if !(0..n).all(|i| good(c, verts[poly[i]], verts[poly[(i + 1) % n]])) {
            return None;
        }
        verts.push(c);
        src.push(None);
        let ci = verts.len() - 1;
        Some(
            (0..n)
                .map(|i| [ci, poly[i], poly[(i + 1) % n]])
                .collect::<Vec<_>>(),
        )
    };
    for &j in prefer {
        if let Some(t) = try_apex(verts, j) {
            return Some(t);
        }
    }
    if centroid_first && let Some(t) = try_centroid(verts, src) {
        return Some(t);
    }
    for j in 0..n {
        if let Some(t) = try_apex(verts, j) {
            return Some(t);
        }
    }
    if !centroid_first {
        return try_centroid(verts, src);
    }
    None
}
