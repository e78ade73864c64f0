//! Lays one tree component flat: hinge types from the bend-limit fit, dihedral-offset trims,
//! hinge snapping (children slide toward their parent so the gap between trimmed edges is
//! exactly the hinge width), and the pieces whose clearances the unfolder checks.

use crate::fmath::Det as _;
use glam::{DVec2, DVec3};

use crate::geom::offset_triangle;
use crate::hinge::{DATA_INSET_WIDE, HingeKind, HingeSpec, bend};
use crate::mesh::Mesh;
use crate::rules::DesignRules;

/// A rigid map from a face's own 2D frame to the sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid2 {
    pub rot: DVec2, // (cos, sin)
    pub t: DVec2,
}

impl Rigid2 {
    pub fn apply(&self, p: DVec2) -> DVec2 {
        DVec2::new(
            self.rot.x * p.x - self.rot.y * p.y,
            self.rot.y * p.x + self.rot.x * p.y,
        ) + self.t
    }
    /// The proper rigid map sending `a → pa` and the direction of `b - a` to that of `pb - pa`.
    pub fn from_pair(a: DVec2, b: DVec2, pa: DVec2, pb: DVec2) -> Rigid2 {
        let d0 = (b - a).normalize();
        let d1 = (pb - pa).normalize();
        let rot = DVec2::new(d0.dot(d1), d0.perp_dot(d1));
        let r = Rigid2 {
            rot,
            t: DVec2::ZERO,
        };
        let t = pa - r.apply(a);
        Rigid2 { rot, t }
    }
}

/// Each face in its own frame: vertex 0 at the origin, vertex 1 on +x, vertex 2 above.
pub(crate) fn local_triangle(mesh: &Mesh, f: usize) -> [DVec2; 3] {
    let [a, b, c] = mesh.face_points(f);
    let x = (b - a).normalize();
    let n = (b - a).cross(c - a).normalize();
    let y = n.cross(x);
    let p = |v: DVec3| DVec2::new((v - a).dot(x), (v - a).dot(y));
    [DVec2::ZERO, p(b), p(c)]
}

/// What every edge is on the board.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Hinge(HingeKind),
    Cut,
    Boundary,
}

/// Per-edge decisions shared by all components.
pub(crate) struct EdgeState<'a> {
    pub mesh: &'a Mesh,
    pub spec: &'a HingeSpec,
    pub in_tree: &'a [bool],
    /// Extra trim on cut edges (the overlap shrink fix), mm.
    pub extra: &'a [f64],
    pub fab_margin: f64,
    /// The run's rules: board thickness and the fab's outline tolerance are what a cut
    /// edge's pull-back adds up from at a concave fold ([`thickness_pullback`]); the trace
    /// insets place the wide side's data stub.
    pub rules: &'a DesignRules,
}

impl EdgeState<'_> {
    pub(crate) fn offset(&self, e: usize, kind: Option<HingeKind>) -> f64 {
        match kind {
            Some(k) => self.spec.offset(k, self.mesh.bend_angle(e)),
            None => self.cut_pullback(e) + self.extra[e],
        }
    }

    /// Pull-back of a cut or boundary edge before the shrink fix: the fab margin, or more
    /// where the board's thickness needs it.
    pub(crate) fn cut_pullback(&self, e: usize) -> f64 {
        self.fab_margin.max(thickness_pullback(
            self.mesh,
            e,
            self.rules.board_thickness,
            self.rules.outline_tolerance,
        ))
    }
}

/// How far both boards must stop short of a cut edge so that, folded, they do not collide.
///
/// The boards lie on the outside of the support as slabs of thickness `t`. Across the section
/// of a concave edge the two boards leave a free angle φ = π − β (β the bend between the face
/// normals); slab A stays on its side of the bisector — clear of slab B — when its cut face,
/// at distance m from the edge, rises no higher than the bisector does there:
/// t ≤ m·tan(φ/2), i.e. m ≥ t·cot(φ/2) = t·tan(β/2). Each routed edge may come out `tol`
/// further (the fab's outline tolerance), so that is added. Convex and boundary edges: 0 (the
/// slabs open away from each other).
pub(crate) fn thickness_pullback(mesh: &Mesh, e: usize, t: f64, tol: f64) -> f64 {
    if mesh.edges[e].faces.1.is_none() || mesh.is_convex(e) {
        return 0.0;
    }
    let bend = mesh.bend_angle(e);
    if bend <= 1e-9 {
        return 0.0;
    }
    // a fold past 180° would need an infinite pull-back: the unfolder's overlap test and
    // the shrink fix deal with such faces (they cannot both carry board at the edge)
    t * (bend / 2.0).min(1.5).tan_det() + tol
}

/// Offsets of the three edges of face `f`.
pub(crate) fn face_offsets(st: &EdgeState, kinds: &[Option<HingeKind>], f: usize) -> [f64; 3] {
    let fe = st.mesh.face_edges[f];
    [0, 1, 2].map(|k| st.offset(fe[k], kinds[fe[k]]))
}

/// Interval of the trimmed edge `e` of face `f`, measured along the mesh edge from its
/// vertex `v[0]` (None when the trim swallows the face).
pub(crate) fn trimmed_interval(
    mesh: &Mesh,
    f: usize,
    e: usize,
    trimmed_local: &[DVec2; 3],
) -> (f64, f64) {
    let loc = local_triangle(mesh, f);
    let k = mesh.local_edge(f, e);
    let v0 = mesh.edges[e].v[0];
    let (a, b) = if mesh.faces[f][k] == v0 {
        (loc[k], loc[(k + 1) % 3])
    } else {
        (loc[(k + 1) % 3], loc[k])
    };
    let d = (b - a).normalize();
    let p = (trimmed_local[k] - a).dot(d);
    let q = (trimmed_local[(k + 1) % 3] - a).dot(d);
    (p.min(q), p.max(q))
}

/// Result of the hinge-type / trim computation for a set of tree edges.
pub(crate) struct Trims {
    pub kinds: Vec<Option<HingeKind>>,
    /// Per face, trimmed triangle in its local frame (None: too small).
    pub trimmed_local: Vec<Option<[DVec2; 3]>>,
    pub offsets: Vec<[f64; 3]>,
    /// Per hinge edge: length of the overlap of the two trimmed edges.
    pub length: Vec<f64>,
}

/// Picks hinge types (paper §3.3 "adding half hinges": half when the bend is below 40 % of
/// the full hinge's safe angle at the all-full length) and computes every trim. The choice
/// only depends on the two faces of each edge, not on where they land on the sheet.
pub(crate) fn trims(st: &EdgeState, faces: &[usize]) -> Trims {
    let mesh = st.mesh;
    let mut kinds: Vec<Option<HingeKind>> = (0..mesh.edges.len())
        .map(|e| st.in_tree[e].then_some(HingeKind::Full))
        .collect();
    let edges: Vec<usize> = {
        let mut v: Vec<usize> = faces
            .iter()
            .flat_map(|&f| mesh.face_edges[f])
            .filter(|&e| st.in_tree[e])
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let mut t = compute(st, &kinds, faces, &edges);
    let full_len = t.length.clone();
    // Monotone: turning a hinge half only lengthens its neighbours' trimmed edges.
    for _ in 0..8 {
        let mut changed = false;
        for &e in &edges {
            if kinds[e] == Some(HingeKind::Full) {
                let alpha = mesh.bend_angle(e).to_degrees();
                let ok_angle = alpha < bend::HALF_FRACTION * bend::full_safe_angle_deg(full_len[e]);
                if ok_angle {
                    kinds[e] = Some(HingeKind::Half);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
        t = compute(st, &kinds, faces, &edges);
        // a half hinge too short for its own cut pattern goes back to full
        for &e in &edges {
            if kinds[e] == Some(HingeKind::Half)
                && t.length[e] < st.spec.min_length(HingeKind::Half)
            {
                kinds[e] = Some(HingeKind::Full);
                changed = true;
            }
        }
        t = compute(st, &kinds, faces, &edges);
        if !changed {
            break;
        }
    }
    t
}

fn compute(st: &EdgeState, kinds: &[Option<HingeKind>], faces: &[usize], edges: &[usize]) -> Trims {
    let mesh = st.mesh;
    let mut trimmed_local = vec![None; mesh.faces.len()];
    let mut offsets = vec![[0.0; 3]; mesh.faces.len()];
    for &f in faces {
        let off = face_offsets(st, kinds, f);
        offsets[f] = off;
        trimmed_local[f] = offset_triangle(local_triangle(mesh, f), off);
    }
    let mut length = vec![0.0; mesh.edges.len()];
    for &e in edges {
        if let (f0, Some(f1)) = mesh.edges[e].faces
            && let (Some(t0), Some(t1)) = (&trimmed_local[f0], &trimmed_local[f1])
        {
            let (a0, a1) = trimmed_interval(mesh, f0, e, t0);
            let (b0, b1) = trimmed_interval(mesh, f1, e, t1);
            length[e] = (a1.min(b1) - a0.max(b0)).max(0.0);
        }
    }
    Trims {
        kinds: kinds.to_vec(),
        trimmed_local,
        offsets,
        length,
    }
}

/// A face placed on the sheet.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedFace {
    pub face: usize,
    pub to_sheet: Rigid2,
    pub untrimmed: [DVec2; 3],
    pub trimmed: [DVec2; 3],
    pub offsets: [f64; 3],
    /// Hinge (mesh edge) to the parent, None for the root.
    pub parent_edge: Option<usize>,
    pub depth: usize,
}

impl PlacedFace {
    /// Area of the trimmed triangle, mm² (where the LEDs and the planes are).
    pub fn area(&self) -> f64 {
        let [a, b, c] = self.trimmed;
        ((b - a).perp_dot(c - a) / 2.0).abs()
    }

    /// Centroid of the trimmed triangle on the sheet.
    pub fn centroid(&self) -> DVec2 {
        let [a, b, c] = self.trimmed;
        (a + b + c) / 3.0
    }
}

/// A hinge placed on the sheet; `origin + u·across + s·along` maps hinge-local points.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedHinge {
    pub edge: usize,
    pub kind: HingeKind,
    pub parent: usize,
    pub child: usize,
    pub length: f64,
    pub origin: DVec2,
    pub across: DVec2,
    pub along: DVec2,
}

impl PlacedHinge {
    pub fn to_sheet(&self, p: DVec2) -> DVec2 {
        self.origin + self.across * p.x + self.along * p.y
    }
}

/// A component laid flat.
pub(crate) struct Component {
    pub root: usize,
    /// Faces in DFS order from the root (children visited in the face's CCW edge order).
    pub faces: Vec<PlacedFace>,
    pub hinges: Vec<PlacedHinge>,
}

#[derive(Debug, Clone)]
pub(crate) enum LayoutProblem {
    /// The trims swallow this face.
    FaceTooSmall { face: usize },
    /// The trimmed edges of a hinge do not overlap enough for any hinge.
    NoOverlap { edge: usize },
}

/// Places the component containing `root`. Children slide toward the parent by
/// `δ_parent + δ_child − width` so the trimmed edges end up exactly one hinge width apart.
pub(crate) fn place(st: &EdgeState, tr: &Trims, root: usize) -> Result<Component, LayoutProblem> {
    let mesh = st.mesh;
    let spec = st.spec;
    let mut faces = Vec::new();
    let mut hinges = Vec::new();
    let rig0 = Rigid2 {
        rot: DVec2::X,
        t: DVec2::ZERO,
    };
    // explicit stack: (face, rigid, parent edge, depth)
    let mut stack = vec![(root, rig0, None::<usize>, 0usize)];
    let mut seen = vec![false; mesh.faces.len()];
    seen[root] = true;
    while let Some((f, rig, pe, depth)) = stack.pop() {
        let loc = local_triangle(mesh, f);
        let tl = tr.trimmed_local[f].ok_or(LayoutProblem::FaceTooSmall { face: f })?;
        let untrimmed = loc.map(|p| rig.apply(p));
        let trimmed = tl.map(|p| rig.apply(p));
        faces.push(PlacedFace {
            face: f,
            to_sheet: rig,
            untrimmed,
            trimmed,
            offsets: tr.offsets[f],
            parent_edge: pe,
            depth,
        });
        // children in reverse so the stack pops them in CCW edge order
        let mut kids = Vec::new();
        for k in 0..3 {
            let e = mesh.face_edges[f][k];
            let Some(kind) = tr.kinds[e] else { continue };
            let (f0, Some(f1)) = mesh.edges[e].faces else {
                continue;
            };
            let g = if f0 == f { f1 } else { f0 };
            if seen[g] {
                continue;
            }
            seen[g] = true;
            let p = untrimmed[k];
            let q = untrimmed[(k + 1) % 3];
            let along = (q - p).normalize();
            let across = DVec2::new(along.y, -along.x); // right of f's CCW edge: outside f
            // child: map its copy of the edge onto q→p (it traverses the edge backwards)
            let gl = local_triangle(mesh, g);
            let j = mesh.local_edge(g, e);
            let ga = gl[j];
            let gb = gl[(j + 1) % 3];
            let shift = tr.offsets[f][k] + tr.offsets[g][j] - spec.width(kind);
            let mut grig = Rigid2::from_pair(ga, gb, q, p);
            grig.t -= across * shift;
            // hinge frame: origin on the parent's trimmed edge at the overlap centre
            let tk = trimmed[k];
            let gt = tr.trimmed_local[g].ok_or(LayoutProblem::FaceTooSmall { face: g })?;
            let gtk = grig.apply(gt[j]);
            let gtk1 = grig.apply(gt[(j + 1) % 3]);
            let pa = 0.0f64;
            let pb = (trimmed[(k + 1) % 3] - tk).dot(along);
            let ca = (gtk - tk).dot(along);
            let cb = (gtk1 - tk).dot(along);
            let mut lo = pa.max(ca.min(cb));
            let mut hi = pb.min(ca.max(cb));
            if hi - lo <= 0.0 {
                return Err(LayoutProblem::NoOverlap { edge: e });
            }
            if kind == HingeKind::Half {
                // the wide side's data crossings sit near the hinge ends: pull each end back
                // from a sharp corner of the wide face so the data stub keeps its edge
                // clearance (reference-facts §2.5, "shrink")
                let gtri = [gt[0], gt[1], gt[2]].map(|q| grig.apply(q));
                let corner_angle = |v: usize| {
                    let a = gtri[(v + 1) % 3] - gtri[v];
                    let b = gtri[(v + 2) % 3] - gtri[v];
                    a.angle_to(b).abs()
                };
                let (vmax, vmin) = if ca > cb {
                    (j, (j + 1) % 3)
                } else {
                    ((j + 1) % 3, j)
                };
                // the data trace runs a trace edge inset inside the track's outer side
                // (hinge::copper); its stub from the wide-side I/O point, DATA_INSET_WIDE
                // deep, must keep the detour inset from the face's other edges
                let end_data = spec.outer / 2.0 + st.rules.trace_edge_inset();
                let clear = st.rules.detour_inset();
                let need = |theta: f64| {
                    (clear + DATA_INSET_WIDE * theta.cos_det()) / theta.sin_det().max(1e-6)
                };
                let s_hi = (need(corner_angle(vmax)) - end_data - (ca.max(cb) - hi)).max(0.0);
                let s_lo = (need(corner_angle(vmin)) - end_data - (lo - ca.min(cb))).max(0.0);
                hi -= s_hi;
                lo += s_lo;
                if hi - lo <= 0.0 {
                    return Err(LayoutProblem::NoOverlap { edge: e });
                }
            }
            let origin = tk + along * ((lo + hi) / 2.0);
            hinges.push(PlacedHinge {
                edge: e,
                kind,
                parent: f,
                child: g,
                length: hi - lo,
                origin,
                across,
                along,
            });
            kids.push((g, grig, Some(e), depth + 1));
        }
        stack.extend(kids.into_iter().rev());
    }
    Ok(Component {
        root,
        faces,
        hinges,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;

    /// Two 20 mm triangles on the edge (0,0,0)–(20,0,0): face 0 in the plane z = 0 facing
    /// +z, face 1 bent up out of it by `bend` (a valley seen from the normals' side), or the
    /// same surface facing the other way (a ridge) when `flip`.
    fn hinge_pair(bend: f64, flip: bool) -> (Mesh, usize) {
        let v = vec![
            DVec3::ZERO,
            DVec3::new(20.0, 0.0, 0.0),
            DVec3::new(10.0, -10.0, 0.0),
            DVec3::new(10.0, 10.0 * bend.cos_det(), 10.0 * bend.sin_det()),
        ];
        let mut f = vec![[0, 2, 1], [0, 1, 3]];
        if flip {
            f = f.iter().map(|&[a, b, c]| [a, c, b]).collect();
        }
        let m = testmesh::mesh(v, &f);
        let e = (0..m.edges.len()).find(|&e| !m.is_boundary(e)).unwrap();
        (m, e)
    }

    /// At a concave edge the pull-back is t·tan(β/2) + tol, and that is where the corner of
    /// a slab of thickness t reaches the bisector of the free angle between the two boards
    /// (measured here on the geometry, not from the bend angle); convex, flat and boundary
    /// edges need none.
    #[test]
    fn thickness_pullback_on_concave_convex_and_boundary_edges() {
        let (t, tol) = (0.6, 0.2);
        for deg in [5.0f64, 30.0, 60.0, 90.0, 120.0, 160.0] {
            let beta = deg.to_radians();
            let (m, e) = hinge_pair(beta, false);
            assert!(!m.is_convex(e));
            let got = thickness_pullback(&m, e, t, tol);
            assert!(
                (got - (t * (beta / 2.0).tan_det() + tol)).abs() < 1e-9,
                "{deg}°: {got}"
            );
            // the slab corner of face 0 at distance got − tol from the edge, t above it
            let [a, b] = m.edges[e].v.map(|i| m.vertices[i]);
            let axis = (b - a).normalize();
            let inward = |f: usize| {
                let q = m.vertices[m.opposite_vertex(f, e)] - a;
                (q - axis * q.dot(axis)).normalize()
            };
            let (d0, d1) = (inward(0), inward(1));
            let free = d0.dot(d1).clamp(-1.0, 1.0).acos_det(); // π − β
            let corner = d0 * (got - tol) + m.face_normal(0) * t;
            let seen = corner.dot(m.face_normal(0)).atan2_det(corner.dot(d0));
            assert!((seen - free / 2.0).abs() < 1e-9, "{deg}°");
            // the same surface seen from the other side is a ridge: no pull-back
            let (m, e) = hinge_pair(beta, true);
            assert!(m.is_convex(e));
            assert_eq!(thickness_pullback(&m, e, t, tol), 0.0);
            for b in (0..m.edges.len()).filter(|&b| m.is_boundary(b)) {
                assert_eq!(thickness_pullback(&m, b, t, tol), 0.0);
            }
        }
        let (m, e) = hinge_pair(0.0, false);
        assert_eq!(thickness_pullback(&m, e, t, tol), 0.0, "flat");
    }

    /// A cut edge's trim is the fab margin or the thickness pull-back, whichever is more;
    /// hinge edges get the hinge offset whatever the thickness.
    #[test]
    fn cut_edges_take_the_larger_of_margin_and_pullback() {
        let (m, e) = hinge_pair(100f64.to_radians(), false);
        let spec = HingeSpec::default();
        let rules = DesignRules::default();
        let extra = vec![0.0; m.edges.len()];
        let cut = vec![false; m.edges.len()];
        for margin in [0.2, 0.5, 1.5] {
            let st = EdgeState {
                mesh: &m,
                spec: &spec,
                in_tree: &cut,
                extra: &extra,
                fab_margin: margin,
                rules: &rules,
            };
            let pb = thickness_pullback(&m, e, 0.6, 0.2);
            assert_eq!(st.offset(e, None), margin.max(pb));
            assert_eq!(
                st.offset(e, Some(HingeKind::Full)),
                spec.offset(HingeKind::Full, m.bend_angle(e))
            );
        }
    }
}
