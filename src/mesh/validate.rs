//! Validation, orientation repair and edge topology for triangle meshes.
//!
//! [`build`] turns raw vertices and polygons into a validated [`Mesh`]: polygons are
//! fan-triangulated, every face is checked (indices, finiteness, degeneracy, slivers,
//! duplicates), the edge topology is built, manifoldness is checked, orientation is made
//! consistent per connected component and closed components are turned outward-facing.
//!
//! Face indices in errors refer to the *input* polygons (0-based), vertex indices to the
//! input vertices (0-based). Unreferenced vertices are removed from the resulting mesh.

use crate::fmath::Det as _;
use std::collections::HashMap;
use std::collections::VecDeque;
use std::path::PathBuf;

use glam::DVec3;

use super::{Edge, Mesh};

/// Relative area (times the squared bbox diagonal) below which a face is degenerate.
pub(crate) const DEGENERATE_AREA_REL: f64 = 1e-9;
/// Smallest allowed triangle angle in degrees.
pub(crate) const MIN_ANGLE_DEG: f64 = 1.0;

/// Everything that can be wrong with an input mesh. Messages name the element (0-based
/// indices) and say what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("cannot read mesh file {}: {source}; check that the path exists and is readable", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "{}: unrecognised mesh format; use an .obj, .off or .stl (ASCII or binary) file",
        .path.display()
    )]
    UnknownFormat { path: PathBuf },
    #[error("{}; fix the file or re-export it from your modeller", parse_location(.path, *.line, .message))]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("mesh has no faces; export the surface itself (faces), not only points or lines")]
    Empty,
    #[error(
        "vertex {vertex} (0-based) has a NaN or infinite coordinate (after scaling); fix the vertex in the input or use a smaller --scale"
    )]
    NonFinite { vertex: usize },
    #[error(
        "face {face} (0-based) refers to vertex {index} (0-based), which does not exist; fix the face's vertex indices or re-export the mesh"
    )]
    BadIndex { face: usize, index: usize },
    #[error(
        "face {face} (0-based) is degenerate (area {area:.3e} mm², zero area or a repeated vertex); delete it or merge its vertices in your modeller"
    )]
    DegenerateFace { face: usize, area: f64 },
    #[error(
        "face {face} (0-based) is a sliver (smallest angle {min_angle_deg:.4}° < 1°); remesh or collapse the short edge to remove thin triangles"
    )]
    SliverFace { face: usize, min_angle_deg: f64 },
    #[error(
        "face {face} (0-based) duplicates face {other} (0-based) (same vertices); delete one of them"
    )]
    DuplicateFace { face: usize, other: usize },
    #[error(
        "edge between vertices {v0} and {v1} (0-based) is shared by {n} faces {faces:?} (0-based), at most 2 are allowed (non-manifold edge); split the mesh so every edge has at most two faces",
        n = .faces.len()
    )]
    NonManifoldEdge {
        v0: usize,
        v1: usize,
        faces: Vec<usize>,
    },
    #[error(
        "vertex {vertex} (0-based) is non-manifold: its faces form more than one fan (e.g. two parts touching in one point); separate the parts or duplicate the vertex"
    )]
    NonManifoldVertex { vertex: usize },
    #[error(
        "the surface containing face {face} (0-based) cannot be oriented consistently (one-sided, like a Möbius strip); cut it or rebuild it as a two-sided surface"
    )]
    Unorientable { face: usize },
    #[error(
        "{}: the surface passes through itself, so it cannot be unfolded and folded back; move the faces apart in your modeller (or run a self-intersection repair, e.g. MeshLab's \"Select Self Intersecting Faces\", PyMeshFix)",
        crossing_text(*.face, *.other, .at)
    )]
    SelfIntersecting {
        face: usize,
        other: usize,
        at: DVec3,
    },
    #[error(
        "faces {a} and {b} (0-based) face each other {gap:.2} mm apart, but their folded boards and the parts on them need {need:.2} mm: scale the mesh by at least {:.2} (--scale) or move the faces apart",
        need / gap.max(1e-9)
    )]
    FacesTooClose {
        a: usize,
        b: usize,
        gap: f64,
        need: f64,
    },
    #[error(
        "scale {scale} is invalid; --scale must be a positive finite number (mm per input unit)"
    )]
    BadScale { scale: f64 },
}

fn crossing_text(face: usize, other: usize, at: &DVec3) -> String {
    let at = format!("({:.3}, {:.3}, {:.3}) mm", at.x, at.y, at.z);
    if face == other {
        format!("face {face} (0-based) is a polygon whose triangles cross each other at {at}")
    } else {
        format!(
            "faces {face} and {other} (0-based) cross or touch at {at}, away from any vertex or edge they share"
        )
    }
}

fn parse_location(path: &std::path::Path, line: usize, message: &str) -> String {
    if line == 0 {
        format!("{}: parse error: {message}", path.display())
    } else {
        format!("{}, line {line}: parse error: {message}", path.display())
    }
}

/// Simple union-find with path halving; deterministic.
struct Dsu {
    parent: Vec<usize>,
}

impl Dsu {
    fn new(n: usize) -> Self {
        Dsu {
            parent: (0..n).collect(),
        }
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let ra = self.find(a);
        let rb = self.find(b);
        if ra != rb {
            // Smaller root wins: deterministic.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi] = lo;
        }
    }
}

/// Smallest interior angle of a triangle in degrees (NaN for non-finite input).
fn min_angle_deg(p: [DVec3; 3]) -> f64 {
    let mut min = f64::INFINITY;
    for k in 0..3 {
        let a = p[k];
        let u = p[(k + 1) % 3] - a;
        let v = p[(k + 2) % 3] - a;
        let ang = u.cross(v).length().atan2_det(u.dot(v));
        if ang.is_nan() {
            return f64::NAN;
        }
        min = min.min(ang);
    }
    min.to_degrees()
}

fn tri_area(p: [DVec3; 3]) -> f64 {
    0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length()
}

/// Validate raw polygons and build the mesh. Returns the mesh and human-readable warnings.
/// The numbered steps run in this order because each relies on the ones before (e.g. the
/// orientation BFS needs manifold edges), and the first failing step names the error.
pub(crate) fn build(
    vertices: Vec<DVec3>,
    polygons: Vec<Vec<usize>>,
) -> Result<(Mesh, Vec<String>), MeshError> {
    let mut warnings = Vec::new();
    if polygons.is_empty() {
        return Err(MeshError::Empty);
    }
    let referenced = check_polygons(&vertices, &polygons)?;
    let (mut tris, src) = fan_triangulate(&polygons, &mut warnings);
    check_shapes(&vertices, &referenced, &tris, &src)?;
    check_duplicates(&tris, &src)?;
    let uses = EdgeUses::new(&tris, &src)?;
    check_vertex_fans(&tris, &uses, vertices.len())?;
    if let Some(c) = super::first_crossing(&vertices, &tris) {
        let (face, other) = (src[c.a].min(src[c.b]), src[c.a].max(src[c.b]));
        return Err(MeshError::SelfIntersecting {
            face,
            other,
            at: c.at,
        });
    }
    let components = orient_consistently(&mut tris, &uses, &src, &mut warnings)?;
    face_outward(
        &vertices,
        &mut tris,
        &components,
        &uses,
        &src,
        &mut warnings,
    );
    if components.len() > 1 {
        warnings.push(format!(
            "mesh has {} connected components (each becomes separate patches)",
            components.len()
        ));
    }
    let (new_vertices, faces) = drop_unreferenced(&vertices, &referenced, &tris, &mut warnings);

    // 11. Final topology.
    let (edges, face_edges) = topology(&faces);
    Ok((
        Mesh {
            vertices: new_vertices,
            faces,
            edges,
            face_edges,
        },
        warnings,
    ))
}

/// Steps 1-2: indices in range, no repeated index, at least three corners, finite referenced
/// coordinates (unreferenced vertices are dropped anyway). Returns which vertices are used.
fn check_polygons(vertices: &[DVec3], polygons: &[Vec<usize>]) -> Result<Vec<bool>, MeshError> {
    // 1. Indices, repeated indices, too few corners.
    for (f, poly) in polygons.iter().enumerate() {
        if let Some(&index) = poly.iter().find(|&&i| i >= vertices.len()) {
            return Err(MeshError::BadIndex { face: f, index });
        }
    }
    for (f, poly) in polygons.iter().enumerate() {
        let mut sorted = poly.clone();
        sorted.sort_unstable();
        let repeated = sorted.windows(2).any(|w| w[0] == w[1]);
        if poly.len() < 3 || repeated {
            return Err(MeshError::DegenerateFace { face: f, area: 0.0 });
        }
    }

    // 2. Finite coordinates (referenced vertices; unreferenced ones are dropped anyway).
    let mut referenced = vec![false; vertices.len()];
    for poly in polygons {
        for &i in poly {
            referenced[i] = true;
        }
    }
    for (i, v) in vertices.iter().enumerate() {
        if referenced[i] && !v.is_finite() {
            return Err(MeshError::NonFinite { vertex: i });
        }
    }
    Ok(referenced)
}

/// Step 3: fan triangulation. Returns the triangles and the input polygon of each (errors
/// name input polygons).
fn fan_triangulate(
    polygons: &[Vec<usize>],
    warnings: &mut Vec<String>,
) -> (Vec<[usize; 3]>, Vec<usize>) {
    let mut tris: Vec<[usize; 3]> = Vec::new();
    let mut src: Vec<usize> = Vec::new();
    let mut n_poly = 0usize;
    for (f, poly) in polygons.iter().enumerate() {
        if poly.len() > 3 {
            n_poly += 1;
        }
        for k in 1..poly.len() - 1 {
            tris.push([poly[0], poly[k], poly[k + 1]]);
            src.push(f);
        }
    }
    if n_poly > 0 {
        warnings.push(format!(
            "triangulated {n_poly} polygons (fan triangulation; non-convex polygons may need manual triangulation)"
        ));
    }
    (tris, src)
}

/// Step 4: degenerate faces (area relative to the squared bbox diagonal of the used vertices)
/// and slivers (smallest angle): both would break the unfolder's geometry.
fn check_shapes(
    vertices: &[DVec3],
    referenced: &[bool],
    tris: &[[usize; 3]],
    src: &[usize],
) -> Result<(), MeshError> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for (i, v) in vertices.iter().enumerate() {
        if referenced[i] {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    let diag = (hi - lo).length();
    let area_min = DEGENERATE_AREA_REL * diag * diag;
    for (t, tri) in tris.iter().enumerate() {
        let p = tri_points(vertices, tri);
        let area = tri_area(p);
        if area == 0.0 || area < area_min {
            return Err(MeshError::DegenerateFace { face: src[t], area });
        }
        let ang = min_angle_deg(p);
        if ang.is_nan() || ang < MIN_ANGLE_DEG {
            return Err(MeshError::SliverFace {
                face: src[t],
                min_angle_deg: ang,
            });
        }
    }
    Ok(())
}

fn tri_points(vertices: &[DVec3], t: &[usize; 3]) -> [DVec3; 3] {
    [vertices[t[0]], vertices[t[1]], vertices[t[2]]]
}

/// Step 5: duplicate faces (same vertex set).
fn check_duplicates(tris: &[[usize; 3]], src: &[usize]) -> Result<(), MeshError> {
    let mut seen: HashMap<[usize; 3], usize> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        let mut key = *tri;
        key.sort_unstable();
        if let Some(&other) = seen.get(&key) {
            return Err(MeshError::DuplicateFace {
                face: src[t],
                other: src[other],
            });
        }
        seen.insert(key, t);
    }
    Ok(())
}

/// Step 6: undirected edges in order of first appearance, with their incident (triangle,
/// local edge k); the manifold, orientation and closedness steps all read it.
struct EdgeUses {
    edge_of: HashMap<(usize, usize), usize>,
    /// (tri, k) per edge.
    uses: Vec<Vec<(usize, usize)>>,
}

impl EdgeUses {
    /// The edges of `tris`; an edge used by more than two triangles is an error.
    fn new(tris: &[[usize; 3]], src: &[usize]) -> Result<EdgeUses, MeshError> {
        let mut edge_of: HashMap<(usize, usize), usize> = HashMap::new();
        let mut edge_verts: Vec<(usize, usize)> = Vec::new();
        let mut edge_uses: Vec<Vec<(usize, usize)>> = Vec::new(); // (tri, k)
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let a = tri[k];
                let b = tri[(k + 1) % 3];
                let key = (a.min(b), a.max(b));
                let e = *edge_of.entry(key).or_insert_with(|| {
                    edge_verts.push(key);
                    edge_uses.push(Vec::new());
                    edge_verts.len() - 1
                });
                edge_uses[e].push((t, k));
            }
        }
        for (e, uses) in edge_uses.iter().enumerate() {
            if uses.len() > 2 {
                let (v0, v1) = edge_verts[e];
                let mut faces: Vec<usize> = uses.iter().map(|&(t, _)| src[t]).collect();
                faces.dedup();
                return Err(MeshError::NonManifoldEdge { v0, v1, faces });
            }
        }
        Ok(EdgeUses {
            edge_of,
            uses: edge_uses,
        })
    }

    /// Whether the edge a-b has two triangles (is interior).
    fn interior(&self, a: usize, b: usize) -> bool {
        self.edge_of
            .get(&(a.min(b), a.max(b)))
            .is_some_and(|&e| self.uses[e].len() == 2)
    }
}

/// Step 7: non-manifold vertices: corners (t, k) around a vertex joined across interior edges
/// must form a single fan (the unfolder walks vertex fans).
fn check_vertex_fans(tris: &[[usize; 3]], uses: &EdgeUses, nv: usize) -> Result<(), MeshError> {
    let mut dsu = Dsu::new(tris.len() * 3);
    for uses in &uses.uses {
        if let [(t0, k0), (t1, k1)] = uses[..] {
            // Edge (t0,k0) joins corners k0 and k0+1 of t0; same vertices in t1 at k1, k1+1
            // (in some order).
            for c0 in [k0, (k0 + 1) % 3] {
                let v = tris[t0][c0];
                for c1 in [k1, (k1 + 1) % 3] {
                    if tris[t1][c1] == v {
                        dsu.union(t0 * 3 + c0, t1 * 3 + c1);
                    }
                }
            }
        }
    }
    let mut fan_root: Vec<Option<usize>> = vec![None; nv];
    let mut bad_vertex: Option<usize> = None;
    for (t, tri) in tris.iter().enumerate() {
        for (c, &v) in tri.iter().enumerate() {
            let r = dsu.find(t * 3 + c);
            match fan_root[v] {
                None => fan_root[v] = Some(r),
                Some(r0) if r0 != r => {
                    bad_vertex = Some(bad_vertex.map_or(v, |b: usize| b.min(v)));
                }
                _ => {}
            }
        }
    }
    match bad_vertex {
        Some(vertex) => Err(MeshError::NonManifoldVertex { vertex }),
        None => Ok(()),
    }
}

/// Step 8: consistent orientation per connected component (BFS over interior edges), each
/// component keeping its majority orientation (ties keep the component's first face).
/// Returns the components (triangle lists).
fn orient_consistently(
    tris: &mut [[usize; 3]],
    uses: &EdgeUses,
    src: &[usize],
    warnings: &mut Vec<String>,
) -> Result<Vec<Vec<usize>>, MeshError> {
    let (components, mut flip) = orientation_components(tris, uses, src)?;
    let mut reoriented = 0usize;
    for members in &components {
        let flipped = members.iter().filter(|&&t| flip[t]).count();
        if flipped * 2 > members.len() {
            for &t in members {
                flip[t] = !flip[t];
            }
        }
        reoriented += members.iter().filter(|&&t| flip[t]).count();
    }
    for (t, tri) in tris.iter_mut().enumerate() {
        if flip[t] {
            tri.swap(1, 2);
        }
    }
    if reoriented > 0 {
        warnings.push(format!(
            "re-oriented {reoriented} faces to make the orientation consistent"
        ));
    }
    Ok(components)
}

/// The BFS of step 8: connected components and, per triangle, whether it must flip to agree
/// with its component's first face; an unorientable component (Möbius) is an error.
fn orientation_components(
    tris: &[[usize; 3]],
    uses: &EdgeUses,
    src: &[usize],
) -> Result<(Vec<Vec<usize>>, Vec<bool>), MeshError> {
    // Face t traverses edge e "forward" when it goes min -> max.
    let forward = |t: usize, k: usize| tris[t][k] < tris[t][(k + 1) % 3];
    let mut adj: Vec<Vec<(usize, bool)>> = vec![Vec::new(); tris.len()]; // (neighbour, same_dir)
    for uses in &uses.uses {
        if let [(t0, k0), (t1, k1)] = uses[..] {
            let same = forward(t0, k0) == forward(t1, k1);
            adj[t0].push((t1, same));
            adj[t1].push((t0, same));
        }
    }
    let mut comp: Vec<usize> = vec![usize::MAX; tris.len()];
    let mut flip = vec![false; tris.len()];
    let mut components: Vec<Vec<usize>> = Vec::new();
    for start in 0..tris.len() {
        if comp[start] != usize::MAX {
            continue;
        }
        let c = components.len();
        let mut members = vec![start];
        comp[start] = c;
        let mut queue = VecDeque::from([start]);
        while let Some(t) = queue.pop_front() {
            for &(n, same) in &adj[t] {
                // Consistent iff the two faces traverse the edge in opposite directions.
                let want = flip[t] ^ same;
                if comp[n] == usize::MAX {
                    comp[n] = c;
                    flip[n] = want;
                    members.push(n);
                    queue.push_back(n);
                } else if flip[n] != want {
                    return Err(MeshError::Unorientable {
                        face: src[t.max(n)],
                    });
                }
            }
        }
        components.push(members);
    }
    Ok((components, flip))
}

/// Step 9: closed components face outward (positive signed volume): the support and the LED
/// side depend on knowing outside from inside.
fn face_outward(
    vertices: &[DVec3],
    tris: &mut [[usize; 3]],
    components: &[Vec<usize>],
    uses: &EdgeUses,
    src: &[usize],
    warnings: &mut Vec<String>,
) {
    for (c, members) in components.iter().enumerate() {
        let closed = members.iter().all(|&t| {
            let tri = tris[t];
            (0..3).all(|k| uses.interior(tri[k], tri[(k + 1) % 3]))
        });
        if !closed {
            continue;
        }
        let origin = vertices[tris[members[0]][0]];
        let volume: f64 = members
            .iter()
            .map(|&t| {
                let [a, b, cc] = tri_points(vertices, &tris[t]).map(|p| p - origin);
                a.dot(b.cross(cc))
            })
            .sum::<f64>()
            / 6.0;
        if volume < 0.0 {
            for &t in members {
                tris[t].swap(1, 2);
            }
            let which = if components.len() > 1 {
                format!(
                    "closed component {c} (containing face {} (0-based))",
                    src[members[0]]
                )
            } else {
                "closed mesh".to_string()
            };
            warnings.push(format!(
                "{which} was inside-out; flipped its {} faces to face outward",
                members.len()
            ));
        }
    }
}

/// Step 10: drop unreferenced vertices (renumbering the faces), so every vertex of a `Mesh`
/// belongs to a face.
fn drop_unreferenced(
    vertices: &[DVec3],
    referenced: &[bool],
    tris: &[[usize; 3]],
    warnings: &mut Vec<String>,
) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let mut remap = vec![usize::MAX; vertices.len()];
    let mut new_vertices = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        if referenced[i] {
            remap[i] = new_vertices.len();
            new_vertices.push(*v);
        }
    }
    let dropped = vertices.len() - new_vertices.len();
    if dropped > 0 {
        warnings.push(format!("removed {dropped} unreferenced vertices"));
    }
    let faces: Vec<[usize; 3]> = tris.iter().map(|t| t.map(|i| remap[i])).collect();
    (new_vertices, faces)
}

/// Build `Mesh.edges` / `Mesh.face_edges` for consistently oriented, edge-manifold faces.
/// Edges are numbered in order of first appearance (faces in order, then k = 0, 1, 2);
/// `faces.0` of each edge is the face that first traverses it, which goes `v[0] -> v[1]`.
pub(crate) fn topology(faces: &[[usize; 3]]) -> (Vec<Edge>, Vec<[usize; 3]>) {
    let mut edges: Vec<Edge> = Vec::new();
    let mut index: HashMap<(usize, usize), usize> = HashMap::new();
    let mut face_edges = vec![[0usize; 3]; faces.len()];
    for (f, tri) in faces.iter().enumerate() {
        for k in 0..3 {
            let a = tri[k];
            let b = tri[(k + 1) % 3];
            let key = (a.min(b), a.max(b));
            let e = match index.get(&key) {
                Some(&e) => {
                    if edges[e].faces.1.is_none() && edges[e].faces.0 != f {
                        edges[e].faces.1 = Some(f);
                    }
                    e
                }
                None => {
                    edges.push(Edge {
                        v: [a, b],
                        faces: (f, None),
                    });
                    index.insert(key, edges.len() - 1);
                    edges.len() - 1
                }
            };
            face_edges[f][k] = e;
        }
    }
    (edges, face_edges)
}

#[cfg(test)]
mod tests;
