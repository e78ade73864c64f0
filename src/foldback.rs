//! Fold-back check: rebuilds the 3D object from the flat sheet alone and proves it lands on
//! the mesh. Each face's untrimmed triangle is recovered from its trimmed one and its edge
//! offsets; each hinge is undone (slide the child back by the snap distance, then rotate it
//! about the shared edge) walking down the hinge tree from every patch root. Every vertex
//! must land on its mesh vertex, every edge keep its length, and no two pieces of the flat
//! board may touch.

use crate::fmath::Det as _;
use glam::{DVec2, DVec3};
use serde::Serialize;

use crate::geom::{convex_distance, offset_triangle};
use crate::hinge::HingeSpec;
use crate::mesh::Mesh;
use crate::unfold::{Patch, PlacedHinge, Sheet};

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FoldbackReport {
    pub faces: usize,
    pub hinges: usize,
    /// Largest distance between a folded vertex and its mesh vertex, mm.
    pub max_vertex_error: f64,
    /// Largest edge-length difference between the flat untrimmed triangle and the mesh, mm.
    pub max_length_error: f64,
    /// Smallest gap between two unjoined pieces of the flat board, mm.
    pub min_gap: f64,
}

/// A plane embedding: 2D sheet point `p` ↦ `o + p.x·ex + p.y·ey`.
#[derive(Clone, Copy, Debug)]
struct Embed {
    o: DVec3,
    ex: DVec3,
    ey: DVec3,
}

impl Embed {
    fn at(&self, p: DVec2) -> DVec3 {
        self.o + self.ex * p.x + self.ey * p.y
    }
    fn normal(&self) -> DVec3 {
        self.ex.cross(self.ey)
    }
    fn rotated(&self, pivot: DVec3, axis: DVec3, ang: f64) -> Embed {
        let q = glam::DQuat::from_axis_angle(axis, ang);
        Embed {
            o: pivot + q * (self.o - pivot),
            ex: q * self.ex,
            ey: q * self.ey,
        }
    }
}

/// Relative part of [`tolerance`]: rounding in the unfolder grows with the coordinates, so
/// the allowed error is this fraction of the model's bounding-box diagonal.
pub(crate) const RELATIVE_TOLERANCE: f64 = 1e-9;
/// Least allowed error, mm (what every model of a printable size gets).
pub(crate) const MIN_TOLERANCE: f64 = 1e-6;

/// The fold-back tolerance for `mesh`, mm: [`RELATIVE_TOLERANCE`] × its bounding-box
/// diagonal, never below [`MIN_TOLERANCE`] (1e-6 mm for anything under 1 m).
pub fn tolerance(mesh: &Mesh) -> f64 {
    let (lo, hi) = mesh.bbox();
    let diag = (hi - lo).length();
    if diag.is_finite() {
        (RELATIVE_TOLERANCE * diag).max(MIN_TOLERANCE)
    } else {
        MIN_TOLERANCE
    }
}

/// Runs the check; `tol` is the allowed error in mm ([`tolerance`] of the mesh).
pub fn check(
    mesh: &Mesh,
    sheet: &Sheet,
    spec: &HingeSpec,
    tol: f64,
) -> Result<FoldbackReport, String> {
    let nf = mesh.faces.len();
    let (untrimmed, max_len) = untrimmed_faces(mesh, sheet)?;
    if max_len > tol {
        return Err(format!(
            "an untrimmed edge differs from the mesh by {max_len:.3e} mm"
        ));
    }
    let mut fold = Fold {
        mesh,
        sheet,
        spec,
        tol,
        untrimmed,
        embed: vec![None; nf],
        max_v: 0.0,
        hinges: 0,
    };
    for p in &sheet.patches {
        fold.patch(p)?;
    }
    if fold.embed.iter().any(|e| e.is_none()) {
        return Err("some face is on no patch".into());
    }
    let max_v = fold.max_v;
    if max_v > tol {
        return Err(format!("a folded vertex misses the mesh by {max_v:.3e} mm"));
    }
    let min_gap = min_gap(sheet, spec)?;
    Ok(FoldbackReport {
        faces: nf,
        hinges: fold.hinges,
        max_vertex_error: max_v,
        max_length_error: max_len,
        min_gap,
    })
}

/// Every face's untrimmed triangle, rebuilt from the trimmed one and its offsets (so the check
/// does not trust the unfolder's own copy), and the largest edge-length error against the mesh.
fn untrimmed_faces(mesh: &Mesh, sheet: &Sheet) -> Result<(Vec<[DVec2; 3]>, f64), String> {
    let mut untrimmed = vec![[DVec2::ZERO; 3]; mesh.faces.len()];
    let mut max_len = 0.0f64;
    for p in &sheet.patches {
        for f in &p.faces {
            let neg = f.offsets.map(|o| -o);
            let u = offset_triangle(f.trimmed, neg)
                .ok_or_else(|| format!("face {}: cannot rebuild its untrimmed triangle", f.face))?;
            let pts = mesh.face_points(f.face);
            for k in 0..3 {
                let l2 = (u[(k + 1) % 3] - u[k]).length();
                let l3 = (pts[(k + 1) % 3] - pts[k]).length();
                max_len = max_len.max((l2 - l3).abs());
            }
            untrimmed[f.face] = u;
        }
    }
    Ok((untrimmed, max_len))
}

/// The folding of the sheet back onto the mesh: embeddings so far and the errors measured.
struct Fold<'a> {
    mesh: &'a Mesh,
    sheet: &'a Sheet,
    spec: &'a HingeSpec,
    tol: f64,
    untrimmed: Vec<[DVec2; 3]>,
    embed: Vec<Option<Embed>>,
    /// Largest distance of a folded vertex from its mesh vertex.
    max_v: f64,
    hinges: usize,
}

impl Fold<'_> {
    /// Fold one patch: its root onto the mesh face, then every hinge child about its shared
    /// edge (hinges are stored parent-before-child in DFS order, but any order converges).
    fn patch(&mut self, p: &Patch) -> Result<(), String> {
        let mesh = self.mesh;
        let nf = mesh.faces.len();
        let r = p.root;
        let u = self.untrimmed[r];
        let m = mesh.face_points(r);
        let root = root_embed(mesh, r, u);
        self.embed[r] = Some(root);
        let mut pending: Vec<&PlacedHinge> = p.hinges.iter().collect();
        let mut guard = 0;
        while !pending.is_empty() {
            guard += 1;
            if guard > nf + 2 {
                return Err("hinge tree is not connected to its root".into());
            }
            let mut rest = Vec::new();
            for h in pending {
                let Some(pe) = self.embed[h.parent] else {
                    rest.push(h);
                    continue;
                };
                self.hinges += 1;
                let ce = self.unfold_hinge(h, pe)?;
                let mv = mesh.face_points(h.child);
                for (&q, &v) in self.untrimmed[h.child].iter().zip(&mv) {
                    self.max_v = self.max_v.max((ce.at(q) - v).length());
                }
                self.embed[h.child] = Some(ce);
            }
            pending = rest;
        }
        // the root itself
        for k in 0..3 {
            self.max_v = self
                .max_v
                .max((self.embed[r].unwrap_or(root).at(u[k]) - m[k]).length());
        }
        Ok(())
    }

    /// The embedding of hinge `h`'s child given its parent's `pe`: check the hinge width,
    /// undo the snap (the child slides away from the parent), check the shared edge, then
    /// rotate about it until the child's normal is its mesh normal.
    fn unfold_hinge(&self, h: &PlacedHinge, pe: Embed) -> Result<Embed, String> {
        let (mesh, sheet, tol) = (self.mesh, self.sheet, self.tol);
        let pf = sheet.face(h.parent);
        let cf = sheet.face(h.child);
        let kp = mesh.local_edge(h.parent, h.edge);
        let kc = mesh.local_edge(h.child, h.edge);
        // hinge width between the two trimmed edges
        let w = self.spec.width(h.kind);
        let dir = (pf.trimmed[(kp + 1) % 3] - pf.trimmed[kp]).normalize();
        let across = DVec2::new(dir.y, -dir.x);
        let gap = (cf.trimmed[kc] - pf.trimmed[kp]).dot(across);
        if (gap - w).abs() > tol {
            return Err(format!(
                "hinge on edge {}: trimmed edges are {gap:.6} mm apart, the hinge is {w} mm",
                h.edge
            ));
        }
        // undo the snap: the child slides away from the parent
        let snap = pf.offsets[kp] + cf.offsets[kc] - w;
        let cu = self.untrimmed[h.child].map(|q| q + across * snap);
        // the shared edge must now coincide with the parent's
        let pa = self.untrimmed[h.parent][kp];
        let pb = self.untrimmed[h.parent][(kp + 1) % 3];
        let e1 = (cu[kc] - pb).length().max((cu[(kc + 1) % 3] - pa).length());
        if e1 > tol {
            return Err(format!(
                "hinge on edge {}: unsnapped edge misses its parent by {e1:.3e} mm",
                h.edge
            ));
        }
        // rotate about the shared edge until the child's normal is its mesh normal
        let a3 = pe.at(pa);
        let b3 = pe.at(pb);
        let axis = (b3 - a3).normalize();
        let n0 = pe.normal();
        let n1 = mesh.face_normal(h.child);
        let ang = n0.cross(n1).dot(axis).atan2_det(n0.dot(n1));
        Ok(Embed {
            o: pe.o + (pe.ex * across.x + pe.ey * across.y) * snap,
            ..pe
        }
        .rotated(a3, axis, ang))
    }
}

/// The embedding that sends root face `r`'s untrimmed triangle `u` onto the mesh face.
fn root_embed(mesh: &Mesh, r: usize, u: [DVec2; 3]) -> Embed {
    let m = mesh.face_points(r);
    let ex2 = (u[1] - u[0]).normalize();
    let ex3 = (m[1] - m[0]).normalize();
    let n3 = mesh.face_normal(r);
    let ey3 = n3.cross(ex3);
    // 2D basis (ex2, ey2) ↦ (ex3, ey3); so unit x ↦ ex2.x·ex3 + ex2.y·... (invert 2D rotation)
    let ex = ex3 * ex2.x - ey3 * ex2.y;
    let ey = ex3 * ex2.y + ey3 * ex2.x;
    let o = m[0] - ex * u[0].x - ey * u[0].y;
    Embed { o, ex, ey }
}

/// No two pieces of the flat board touch (faces with faces; hinge tracks with faces they do
/// not hold), across all patches. Returns the smallest gap.
fn min_gap(sheet: &Sheet, spec: &HingeSpec) -> Result<f64, String> {
    let mut faces: Vec<(usize, Vec<DVec2>)> = Vec::new();
    for p in &sheet.patches {
        for f in &p.faces {
            faces.push((f.face, f.trimmed.to_vec()));
        }
    }
    let mut min_gap = f64::INFINITY;
    for i in 0..faces.len() {
        for j in i + 1..faces.len() {
            let d = convex_distance(&faces[i].1, &faces[j].1);
            if d <= 0.0 {
                return Err(format!(
                    "faces {} and {} overlap on the sheet",
                    faces[i].0, faces[j].0
                ));
            }
            min_gap = min_gap.min(d);
        }
    }
    for h in sheet.patches.iter().flat_map(|p| &p.hinges) {
        let hull: Vec<DVec2> = spec
            .track_hull(h.kind, h.length)
            .into_iter()
            .map(|q| h.to_sheet(q))
            .collect();
        for (f, tri) in &faces {
            if *f == h.parent || *f == h.child {
                continue;
            }
            let d = convex_distance(&hull, tri);
            if d <= 0.0 {
                return Err(format!("hinge on edge {} overlaps face {f}", h.edge));
            }
            min_gap = min_gap.min(d);
        }
    }
    Ok(min_gap)
}

#[cfg(test)]
mod tolerance_tests {
    use super::*;

    #[test]
    fn tolerance_is_relative_to_the_model_with_a_floor() {
        let tri = |s: f64| {
            crate::mesh::from_polygons(
                vec![
                    glam::DVec3::ZERO,
                    glam::DVec3::new(s, 0.0, 0.0),
                    glam::DVec3::new(0.0, s, 0.0),
                ],
                vec![vec![0, 1, 2]],
            )
            .unwrap()
            .mesh
        };
        assert_eq!(tolerance(&tri(35.0)), MIN_TOLERANCE);
        let big = tolerance(&tri(1e11));
        assert!((big / (1e11 * 2f64.sqrt()) - RELATIVE_TOLERANCE).abs() < 1e-15);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;
    use crate::unfold::{UnfoldOptions, unfold};

    fn unfolded(mesh: &Mesh) -> Sheet {
        unfold(
            mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap()
        .0
    }

    fn shift(sheet: &mut Sheet, f: usize, d: DVec2) {
        let (p, i) = sheet.face_at[f];
        let pl = &mut sheet.patches[p].faces[i];
        pl.trimmed = pl.trimmed.map(|q| q + d);
        pl.untrimmed = pl.untrimmed.map(|q| q + d);
    }

    /// Real unfolds fold back onto their mesh within the tolerance, through every hinge,
    /// and the flat pieces keep at least a hinge's width (or the mill) apart.
    #[test]
    fn real_unfolds_fold_back() {
        let spec = HingeSpec::default();
        for mesh in [
            testmesh::regular_tetrahedron(40.0),
            testmesh::cube(40.0),
            testmesh::icosphere(60.0, 1, 0.08, 3),
            testmesh::tube(50.0, 80.0, 10, 3),
            testmesh::star(40.0, 80.0),
        ] {
            let sheet = unfolded(&mesh);
            let tol = tolerance(&mesh);
            let r = check(&mesh, &sheet, &spec, tol).unwrap();
            assert_eq!(r.faces, mesh.faces.len());
            assert_eq!(r.hinges, mesh.faces.len() - sheet.patches.len());
            assert!(r.max_vertex_error <= tol && r.max_length_error <= tol);
            let narrowest = sheet
                .patches
                .iter()
                .flat_map(|p| &p.hinges)
                .map(|h| spec.width(h.kind))
                .fold(crate::rules::DesignRules::default().mill, f64::min);
            assert!(r.min_gap >= narrowest - 1e-9, "{} < {narrowest}", r.min_gap);
        }
    }

    /// A face moved by 0.1 mm on the sheet fails the check, naming the hinge and the error:
    /// along its hinge the unsnapped edge misses, across it the hinge width is wrong.
    #[test]
    fn a_face_moved_by_a_tenth_of_a_millimetre_fails() {
        let mesh = testmesh::cube(40.0);
        let spec = HingeSpec::default();
        let sheet = unfolded(&mesh);
        let tol = tolerance(&mesh);
        let h = sheet.patches[0].hinges.last().unwrap().clone();
        let along = h.along * 0.1;
        let across = h.across * 0.1;
        let mut s = sheet.clone();
        shift(&mut s, h.child, along);
        let e = check(&mesh, &s, &spec, tol).unwrap_err();
        assert_eq!(
            e,
            format!(
                "hinge on edge {}: unsnapped edge misses its parent by 1.000e-1 mm",
                h.edge
            )
        );
        let mut s = sheet.clone();
        shift(&mut s, h.child, across);
        let e = check(&mesh, &s, &spec, tol).unwrap_err();
        let w = spec.width(h.kind);
        assert_eq!(
            e,
            format!(
                "hinge on edge {}: trimmed edges are {:.6} mm apart, the hinge is {w} mm",
                h.edge,
                w + 0.1
            )
        );
    }

    /// The mesh moved under the sheet fails too: the untrimmed edges no longer match it.
    #[test]
    fn a_mesh_vertex_moved_fails() {
        let mut mesh = testmesh::cube(40.0);
        let sheet = unfolded(&mesh);
        mesh.vertices[7].x += 0.1;
        let e = check(&mesh, &sheet, &HingeSpec::default(), tolerance(&mesh)).unwrap_err();
        assert!(
            e.starts_with("an untrimmed edge differs from the mesh by 1.0"),
            "{e}"
        );
    }

    /// Two patches pushed onto each other are caught by the gap check.
    #[test]
    fn overlapping_patches_fail() {
        let mesh = testmesh::twice(testmesh::regular_tetrahedron_table(40.0), 100.0);
        let mut sheet = unfolded(&mesh);
        assert_eq!(sheet.patches.len(), 2);
        let d = sheet.patches[0].faces[0].trimmed[0] - sheet.patches[1].faces[0].trimmed[0];
        let second: Vec<usize> = sheet.patches[1].faces.iter().map(|f| f.face).collect();
        for f in second {
            shift(&mut sheet, f, d);
        }
        for h in &mut sheet.patches[1].hinges {
            h.origin += d;
        }
        let e = check(&mesh, &sheet, &HingeSpec::default(), tolerance(&mesh)).unwrap_err();
        assert!(
            e.starts_with("faces ") && e.ends_with(" overlap on the sheet"),
            "{e}"
        );
    }
}
