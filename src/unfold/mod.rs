//! The unfolder: spanning forest → flat layout with hinges → clearance check on the final
//! geometry → cut the most-shared tree edge of conflicting pairs (or shrink a cut edge a
//! little) → re-merge patches across cut edges while the result stays clear.

use crate::fmath::Det as _;
pub(crate) mod fit;
pub(crate) mod layout;
pub(crate) mod overlap;
mod resolve;
use resolve::Work;
pub(crate) mod tree;

use std::collections::BTreeSet;

use glam::DVec2;
use serde::Serialize;

use crate::hinge::{HingeKind, HingeSpec, bend};
use crate::mesh::Mesh;
use crate::rules::DesignRules;
pub use fit::MaxBoard;
#[cfg(test)]
pub(crate) use layout::Rigid2;
pub(crate) use layout::{PlacedFace, PlacedHinge, Role};
pub use tree::Heuristic;

/// Options of the unfolding stage, checked by [`UnfoldOptions::validate`] before any geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct UnfoldOptions {
    pub heuristic: Heuristic,
    pub hinge: HingeSpec,
    /// Erosion of cut and boundary edges for fabrication (paper §5.1: 0.5 mm).
    pub fab_margin: f64,
    /// Face that carries the connector (and roots the hinge traversal) in its patch.
    pub connector_face: Option<usize>,
    /// Largest extra trim the overlap shrink fix may put on one cut edge.
    pub max_shrink: f64,
    /// Every patch must fit a board of this size in some rotation (`--max-board`); patches
    /// are then turned so they fit axis-aligned.
    pub max_board: Option<MaxBoard>,
}

impl Default for UnfoldOptions {
    fn default() -> Self {
        UnfoldOptions {
            heuristic: Heuristic::Dihedral,
            hinge: HingeSpec::default(),
            fab_margin: 0.5,
            connector_face: None,
            max_shrink: 1.0,
            max_board: None,
        }
    }
}

impl UnfoldOptions {
    pub fn validate(&self, faces: usize) -> Result<(), UnfoldError> {
        let bad = |name: &str, v: f64| UnfoldError::BadOption {
            name: name.to_string(),
            value: v,
        };
        if !(self.fab_margin.is_finite() && (0.0..=5.0).contains(&self.fab_margin)) {
            return Err(bad("fab-margin", self.fab_margin));
        }
        if let Some(f) = self.connector_face
            && f >= faces
        {
            return Err(UnfoldError::NoSuchFace { face: f, faces });
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum UnfoldError {
    #[error("option --{name} has an unusable value {value}")]
    BadOption { name: String, value: f64 },
    #[error("--connector-face {face}: the mesh has only {faces} faces (0-based)")]
    NoSuchFace { face: usize, faces: usize },
    /// A broken invariant of the unfolder (a bug, not the input's fault).
    #[error("internal error in the unfolder: {0}")]
    Internal(String),
    #[error(
        "hinge on edge {edge} (vertices {v0}-{v1}) is {length:.2} mm long but bending {angle:.1}° needs {needed:.2} mm; \
         scale the mesh by {scale:.2} (--scale {scale:.2}, or --auto-scale)"
    )]
    HingeTooShort {
        edge: usize,
        v0: usize,
        v1: usize,
        length: f64,
        needed: f64,
        angle: f64,
        scale: f64,
    },
    #[error(
        "face {face} (0-based) is too small for the trims its hinges need; scale the mesh by {scale:.2} \
         (--scale {scale:.2}, or --auto-scale)"
    )]
    FaceTooSmall { face: usize, scale: f64 },
    #[error(
        "face {face} (0-based) is {w:.1} x {h:.1} mm at its narrowest and fits no {max} mm board in any \
         rotation; give a larger --max-board or scale the mesh down"
    )]
    FaceTooLargeForBoard {
        face: usize,
        w: f64,
        h: f64,
        max: MaxBoard,
    },
    #[error("edge {edge} folds the mesh back onto itself ({angle:.1}°): no hinge can do that")]
    FoldedBack { edge: usize, angle: f64 },
    #[error(
        "the mesh is {} mm across, too large for any PCB panel (at most {max:.0} mm); \
         check its units (--scale converts them to mm)",
        if *.size < 1e6 { format!("{:.0}", .size) } else { format!("{:.3e}", .size) }
    )]
    TooLarge { size: f64, max: f64 },
}

/// The largest board pcbend will lay out, mm. Every patch goes side by side on one panel, and
/// that panel is about as long as the mesh's largest extent at least (unfolding does not bring
/// a piece's points closer together), so a mesh larger than any panel cannot become a board.
/// 2 m is a generous bound: PCB fabs' largest FR4 panels are well under that (JLCPCB's
/// standard maximum is 670 × 600 mm), so a larger mesh is almost surely in the wrong units.
/// The bound also keeps the coordinates small enough for the fold-back proof's tolerance
/// ([`crate::foldback::tolerance`]) to stay a millionth of a millimetre.
pub(crate) const MAX_PANEL_MM: f64 = 2000.0;

/// The mesh's largest bounding-box extent, mm.
pub(crate) fn mesh_size(mesh: &Mesh) -> f64 {
    let (lo, hi) = mesh.bbox();
    (hi - lo).max_element()
}

/// One flat patch: faces in DFS order from its root (the connector face).
#[derive(Clone, Debug)]
pub struct Patch {
    pub root: usize,
    pub faces: Vec<PlacedFace>,
    pub hinges: Vec<PlacedHinge>,
}

impl Patch {
    /// Each mesh face of the patch → its position in `faces` (the DFS order).
    pub fn face_index(&self) -> std::collections::BTreeMap<usize, usize> {
        (self.faces.iter().enumerate())
            .map(|(i, f)| (f.face, i))
            .collect()
    }

    /// Turns the patch about the sheet origin by `a` radians (counter-clockwise): every
    /// face's map to the sheet, its triangles and its hinges' frames.
    pub fn rotate(&mut self, a: f64) {
        let r = layout::Rigid2 {
            rot: DVec2::new(a.cos_det(), a.sin_det()),
            t: DVec2::ZERO,
        };
        for f in &mut self.faces {
            f.to_sheet = layout::Rigid2 {
                rot: r.apply(f.to_sheet.rot),
                t: r.apply(f.to_sheet.t),
            };
            f.untrimmed = f.untrimmed.map(|q| r.apply(q));
            f.trimmed = f.trimmed.map(|q| r.apply(q));
        }
        for h in &mut self.hinges {
            h.origin = r.apply(h.origin);
            h.across = r.apply(h.across);
            h.along = r.apply(h.along);
        }
    }

    /// Corners of the trimmed faces: the board outline lies in their convex hull.
    pub fn corners(&self) -> Vec<DVec2> {
        corners(&self.faces)
    }
}

/// Corners of trimmed faces.
fn corners(faces: &[PlacedFace]) -> Vec<DVec2> {
    faces.iter().flat_map(|f| f.trimmed).collect()
}

/// The unfolded board: patches laid out left to right, and what each mesh edge became.
#[derive(Clone, Debug)]
pub struct Sheet {
    pub patches: Vec<Patch>,
    pub roles: Vec<Role>,
    /// (patch, index in `patch.faces`) for every mesh face.
    pub face_at: Vec<(usize, usize)>,
    /// Shrink-fix trims that were needed: (edge, mm).
    pub shrinks: Vec<(usize, f64)>,
}

impl Sheet {
    pub fn face(&self, f: usize) -> &PlacedFace {
        let (p, i) = self.face_at[f];
        &self.patches[p].faces[i]
    }

    /// The point of the folded object that sheet point `p` of face `f` lands on: barycentric
    /// coordinates in the face's untrimmed flat triangle applied to the mesh triangle (the
    /// fold-back check proves the two triangles are congruent).
    pub fn to_mesh(&self, mesh: &Mesh, f: usize, p: glam::DVec2) -> glam::DVec3 {
        let [a, b, c] = self.face(f).untrimmed;
        let det = (b - a).perp_dot(c - a);
        let wb = (p - a).perp_dot(c - a) / det;
        let wc = (b - a).perp_dot(p - a) / det;
        let wa = 1.0 - wb - wc;
        let [va, vb, vc] = mesh.face_points(f);
        va * wa + vb * wb + vc * wc
    }
    pub fn hinge_count(&self, k: HingeKind) -> usize {
        self.patches
            .iter()
            .flat_map(|p| &p.hinges)
            .filter(|h| h.kind == k)
            .count()
    }
}

/// Statistics of the unfolding, for the report.
#[derive(Clone, Debug, Default, Serialize)]
pub struct UnfoldStats {
    pub cuts: usize,
    pub merges: usize,
    pub shrink_steps: usize,
    pub layouts: usize,
    /// Perturbed spanning trees tried after the heuristic one.
    pub restarts: u64,
    /// Hinges cut because a patch did not fit `--max-board`.
    pub size_cuts: usize,
}

/// Length a hinge needs: its bend limit and its cut pattern.
pub(crate) fn needed_length(spec: &HingeSpec, kind: HingeKind, bend_rad: f64) -> f64 {
    bend::safe_length(bend_rad.to_degrees()).max(spec.min_length(kind))
}

/// Smallest uniform scale (rounded up to 0.01) at which every hinge of the forest is long
/// enough and every trimmed face survives.
pub(crate) fn required_scale(
    mesh: &Mesh,
    in_tree: &[bool],
    opts: &UnfoldOptions,
    rules: &DesignRules,
) -> f64 {
    let mut s = 1.0f64;
    let faces: Vec<usize> = (0..mesh.faces.len()).collect();
    for _ in 0..60 {
        let m = mesh.scaled(s);
        let extra = vec![0.0; m.edges.len()];
        let st = layout::EdgeState {
            mesh: &m,
            spec: &opts.hinge,
            in_tree,
            extra: &extra,
            fab_margin: opts.fab_margin,
            rules,
        };
        let tr = layout::trims(&st, &faces);
        let mut ratio = 1.0f64;
        if tr.trimmed_local.iter().any(|t| t.is_none()) {
            ratio = 1.2;
        }
        for e in 0..m.edges.len() {
            if let Some(k) = tr.kinds[e] {
                let need = needed_length(&opts.hinge, k, m.bend_angle(e));
                if tr.length[e] <= 0.0 {
                    ratio = ratio.max(1.5);
                } else if tr.length[e] < need {
                    ratio = ratio.max(need / tr.length[e]);
                }
            }
        }
        if ratio <= 1.0 {
            break;
        }
        s *= ratio.min(2.0) * 1.002;
    }
    (s * 100.0).ceil() / 100.0
}

/// How many perturbed spanning trees the unfolder tries when the plain heuristic leaves
/// more than one patch per connected piece of the mesh.
pub(crate) const RESTARTS: u64 = 24;

/// Unfolds a validated mesh into clear, hinge-joined patches: the heuristic's own tree
/// first, then (if that needs several patches) trees from slightly perturbed weights with
/// fixed seeds, keeping the best (fewest patches, then fewest full hinges, then least
/// shrink). Deterministic.
pub fn unfold(
    mesh: &Mesh,
    opts: &UnfoldOptions,
    rules: &DesignRules,
) -> Result<(Sheet, UnfoldStats), UnfoldError> {
    use rand::{RngExt, SeedableRng};
    opts.validate(mesh.faces.len())?;
    let size = mesh_size(mesh);
    if size > MAX_PANEL_MM {
        return Err(UnfoldError::TooLarge {
            size,
            max: MAX_PANEL_MM,
        });
    }
    for e in 0..mesh.edges.len() {
        let a = mesh.bend_angle(e);
        if a > std::f64::consts::PI - 1e-3 {
            return Err(UnfoldError::FoldedBack {
                edge: e,
                angle: a.to_degrees(),
            });
        }
    }
    let base = tree::weights(mesh, opts.heuristic);
    let pieces = {
        let mut uf = tree::UnionFind::new(mesh.faces.len());
        let mut n = mesh.faces.len();
        for e in &mesh.edges {
            if let (a, Some(b)) = e.faces
                && uf.union(a, b)
            {
                n -= 1;
            }
        }
        n
    };
    let score = |s: &Sheet| {
        let shrink: f64 = s.shrinks.iter().map(|x| x.1).sum();
        (
            s.patches.len(),
            s.hinge_count(HingeKind::Full),
            (shrink * 1000.0).round() as i64,
        )
    };
    let mut best = attempt(mesh, opts, rules, base.clone())?;
    let mut tries = 0;
    if best.0.patches.len() > pieces {
        // independent attempts in parallel; the winner is picked in seed order, so the
        // result does not depend on the thread count
        use rayon::prelude::*;
        // chunks of fixed size: stop at the first chunk that reaches the target
        for chunk in (1..=RESTARTS).collect::<Vec<u64>>().chunks(4) {
            let results: Vec<_> = chunk
                .par_iter()
                .map(|&seed| {
                    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                    let w: Vec<f64> = base
                        .iter()
                        .map(|&x| {
                            let r: f64 = rng.random();
                            if x.is_finite() {
                                x + 0.3 * (r - 0.5)
                            } else {
                                x
                            }
                        })
                        .collect();
                    attempt(mesh, opts, rules, w).ok()
                })
                .collect();
            tries += chunk.len() as u64;
            for r in results.into_iter().flatten() {
                if score(&r.0) < score(&best.0) {
                    best = r;
                }
            }
            if best.0.patches.len() <= pieces {
                break;
            }
        }
    }
    best.1.restarts = tries;
    Ok(best)
}

/// One unfolding attempt from the given edge weights.
fn attempt(
    mesh: &Mesh,
    opts: &UnfoldOptions,
    rules: &DesignRules,
    weights: Vec<f64>,
) -> Result<(Sheet, UnfoldStats), UnfoldError> {
    let in_tree = tree::spanning_forest(mesh, &weights);
    let mut w = Work {
        mesh,
        opts,
        rules,
        in_tree,
        extra: vec![0.0; mesh.edges.len()],
        weights,
        stats: UnfoldStats::default(),
    };
    w.resolve()?;
    w.merge();
    // the final layout, and the bend-limit check of every hinge
    let comps = w.components();
    let mut patches = Vec::new();
    for faces in &comps {
        let (c, _, conf) = w.evaluate(faces).map_err(|p| w.incompatible(p))?;
        debug_assert!(conf.is_empty());
        for h in &c.hinges {
            let need = needed_length(&opts.hinge, h.kind, mesh.bend_angle(h.edge));
            if h.length < need - 1e-9 {
                let [v0, v1] = mesh.edges[h.edge].v;
                return Err(UnfoldError::HingeTooShort {
                    edge: h.edge,
                    v0,
                    v1,
                    length: h.length,
                    needed: need,
                    angle: mesh.bend_angle(h.edge).to_degrees(),
                    scale: required_scale(mesh, &w.in_tree, opts, rules),
                });
            }
        }
        let mut patch = Patch {
            root: c.root,
            faces: c.faces,
            hinges: c.hinges,
        };
        if let Some(m) = opts.max_board {
            // the search in `resolve` proved a fit exists; turn the patch to it
            let f = fit::fit(&corners(&patch.faces), m).ok_or_else(|| {
                UnfoldError::Internal(format!(
                    "patch {} lost its fit in a {m} mm board",
                    patches.len()
                ))
            })?;
            patch.rotate(f.angle);
        }
        patches.push(patch);
    }
    arrange(&mut patches, 10.0);
    let mut face_at = vec![(0, 0); mesh.faces.len()];
    for (pi, p) in patches.iter().enumerate() {
        for (i, f) in p.faces.iter().enumerate() {
            face_at[f.face] = (pi, i);
        }
    }
    let mut roles = vec![Role::Cut; mesh.edges.len()];
    for (e, r) in roles.iter_mut().enumerate() {
        if mesh.is_boundary(e) {
            *r = Role::Boundary;
        }
    }
    for h in patches.iter().flat_map(|p| &p.hinges) {
        roles[h.edge] = Role::Hinge(h.kind);
    }
    let shrinks = (0..mesh.edges.len())
        .filter(|&e| w.extra[e] > 0.0)
        .map(|e| (e, w.extra[e]))
        .collect();
    Ok((
        Sheet {
            patches,
            roles,
            face_at,
            shrinks,
        },
        w.stats,
    ))
}

/// Puts the patches in a row, `gap` mm apart, lower-left corner of the first at the origin.
fn arrange(patches: &mut [Patch], gap: f64) {
    let mut x = 0.0;
    for p in patches.iter_mut() {
        let pts: Vec<DVec2> = p.faces.iter().flat_map(|f| f.trimmed).collect();
        let hull: Vec<DVec2> = p
            .hinges
            .iter()
            .flat_map(|h| [h.to_sheet(DVec2::ZERO), h.to_sheet(DVec2::new(6.4, 0.0))])
            .collect();
        let bb = crate::geom::Aabb::of(&[pts, hull].concat());
        let d = DVec2::new(x - bb.min.x + 2.0, -bb.min.y + 2.0);
        for f in &mut p.faces {
            f.to_sheet.t += d;
            f.untrimmed = f.untrimmed.map(|q| q + d);
            f.trimmed = f.trimmed.map(|q| q + d);
        }
        for h in &mut p.hinges {
            h.origin += d;
        }
        x += bb.max.x - bb.min.x + gap + 4.0;
    }
}

#[cfg(test)]
mod tests;
