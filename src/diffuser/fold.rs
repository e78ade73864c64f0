//! Does the diffuser fit once folded? Every face's rigid parts — its plate (pulled back at
//! concave folds) and its housings (each wall ring as built, clipped to the face, up to its
//! own top) — are carried onto the mesh the
//! way the board's face is (the fold-back map, lifted along the face normal above the
//! board's thickness) and tested against those of every face it shares a vertex with, and
//! against that face's board, as convex polyhedra with the separating-axis test
//! ([`crate::slabs`]). The strips bend and are left out. At a convex fold the pieces open away
//! from each other; at a concave one tall housings near the hinge can meet.

use glam::{DVec2, DVec3};
use serde::Serialize;

use super::housing::Housing;
use crate::mesh::Mesh;
use crate::slabs::{convex_separation, vertex_sharing_pairs};
use crate::unfold::Sheet;

/// What the fold test found.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub(crate) struct DiffuserFoldReport {
    /// Face pairs tested.
    pub pairs: usize,
    /// Pairs of pieces (plate, housing or board) of different faces that overlap, folded.
    pub collisions: usize,
    /// The deepest of those overlaps, mm, and its faces.
    pub worst_overlap: f64,
    pub worst_faces: Option<(usize, usize)>,
}

/// A rigid piece folded onto the mesh, for the separating-axis test.
struct FoldedPiece {
    verts: Vec<DVec3>,
    edges: Vec<DVec3>,
    normals: Vec<DVec3>,
    centre: DVec3,
    radius: f64,
    board: bool,
}

/// The prism over the convex counter-clockwise sheet polygon `ring` of face `f`, from `z0`
/// to `z1` above the mesh surface.
fn prism(
    mesh: &Mesh,
    sheet: &Sheet,
    f: usize,
    ring: &[DVec2],
    z0: f64,
    z1: f64,
    board: bool,
) -> FoldedPiece {
    let n = mesh.face_normal(f);
    let at = |p: DVec2, z: f64| sheet.to_mesh(mesh, f, p) + n * z;
    let low: Vec<DVec3> = ring.iter().map(|&p| at(p, z0)).collect();
    let mut verts = low.clone();
    verts.extend(ring.iter().map(|&p| at(p, z1)));
    let mut edges = vec![n];
    let mut normals = vec![n];
    for k in 0..low.len() {
        let e = low[(k + 1) % low.len()] - low[k];
        edges.push(e);
        normals.push(e.cross(n));
    }
    let centre = verts.iter().copied().sum::<DVec3>() / verts.len() as f64;
    let radius = verts
        .iter()
        .map(|v| (*v - centre).length())
        .fold(0.0, f64::max);
    FoldedPiece {
        verts,
        edges,
        normals,
        centre,
        radius,
        board,
    }
}

/// `poly` (convex, counter-clockwise) clipped to the counter-clockwise triangle `t`.
fn clip(poly: &[DVec2], t: &[DVec2; 3]) -> Vec<DVec2> {
    (0..3).fold(poly.to_vec(), |out, k| {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        crate::geom::clip_convex(&out, |p| (b - a).perp_dot(p - a))
    })
}

/// Folds the plates (`plates`: each face's convex outline, `plate` thick) and housings (each
/// up to its top) on a board `board` thick and tests them; `tol` is the overlap rounding may
/// leave, mm.
pub(crate) fn check(
    mesh: &Mesh,
    sheet: &Sheet,
    housings: &[Housing],
    plates: &[Vec<DVec2>],
    plate: f64,
    board: f64,
    tol: f64,
) -> DiffuserFoldReport {
    let mut pieces: Vec<Vec<FoldedPiece>> = (0..mesh.faces.len())
        .map(|f| {
            let t = sheet.face(f).trimmed;
            let mut v = vec![prism(mesh, sheet, f, &t, 0.0, board, true)];
            if plates[f].len() >= 3 {
                v.push(prism(
                    mesh,
                    sheet,
                    f,
                    &plates[f],
                    board,
                    board + plate,
                    false,
                ));
            }
            v
        })
        .collect();
    for h in housings {
        let t = sheet.face(h.face).trimmed;
        let ring = clip(&h.ring, &t);
        if ring.len() >= 3 {
            let p = prism(mesh, sheet, h.face, &ring, board, board + h.top, false);
            pieces[h.face].push(p);
        }
    }
    let pairs = vertex_sharing_pairs(mesh);
    let mut rep = DiffuserFoldReport {
        pairs: pairs.len(),
        ..DiffuserFoldReport::default()
    };
    for &(a, b) in &pairs {
        for pa in &pieces[a] {
            for pb in &pieces[b] {
                if (pa.board && pb.board)
                    || (pa.centre - pb.centre).length() > pa.radius + pb.radius
                {
                    continue;
                }
                let s = convex_separation(
                    (&pa.verts, &pa.edges, &pa.normals),
                    (&pb.verts, &pb.edges, &pb.normals),
                );
                if s < -tol {
                    rep.collisions += 1;
                    if -s > rep.worst_overlap {
                        rep.worst_overlap = -s;
                        rep.worst_faces = Some((a, b));
                    }
                }
            }
        }
    }
    rep
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmath::Det as _;
    use crate::testmesh;
    use crate::unfold::{Sheet, UnfoldOptions, unfold};

    /// Two 40 mm triangles on a common edge, folded `bend` degrees as a valley (concave seen
    /// from their normals' side) or a ridge; a housing on each face `d` mm from the hinge's
    /// trimmed edge.
    fn pair(bend: f64, valley: bool, d: f64, height: f64) -> DiffuserFoldReport {
        let (mesh, sheet, hs) = setup(bend, valley, d, height);
        let plates: Vec<Vec<DVec2>> = (0..2).map(|f| sheet.face(f).trimmed.to_vec()).collect();
        check(&mesh, &sheet, &hs, &plates, 0.6, 0.6, 1e-6)
    }

    fn setup(bend: f64, valley: bool, d: f64, height: f64) -> (Mesh, Sheet, Vec<Housing>) {
        let a = 40.0;
        let h = a * 3f64.sqrt() / 2.0;
        let (s, c) = bend.to_radians().sin_cos_det();
        let z = if valley { 1.0 } else { -1.0 };
        // face 0 in z = 0 (normal +z), face 1 turned about the x axis
        let v = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(a, 0.0, 0.0),
            DVec3::new(a / 2.0, h, 0.0),
            DVec3::new(a / 2.0, -h * c, z * h * s),
        ];
        let mesh = testmesh::mesh(v, &[[0, 1, 2], [1, 0, 3]]);
        let (sheet, _) = unfold(
            &mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap();
        let hs: Vec<Housing> = (0..2)
            .map(|f| {
                let t = sheet.face(f).trimmed;
                // the trimmed edge nearest the other face is the one on the mesh edge 0–1
                let e = mesh.face_edges[f]
                    .iter()
                    .position(|&e| mesh.edges[e].faces.1.is_some())
                    .unwrap();
                let (p, q) = (t[e], t[(e + 1) % 3]);
                let inward = (q - p).normalize().perp();
                let half = DVec2::new(2.0, 1.5);
                let centre = (p + q) / 2.0 + inward * (d + 0.8 + half.y);
                let angle = (q - p).to_angle();
                Housing {
                    face: f,
                    module_centre: DVec2::ZERO,
                    centre,
                    angle,
                    half,
                    wall: 0.8,
                    top: height,
                    ring: super::super::housing::rect_corners(centre, angle, half + 0.8).to_vec(),
                }
            })
            .collect();
        (mesh, sheet, hs)
    }

    /// A 90° valley with 5 mm housings 0.5 mm from the trimmed edges: they meet. Lowered to
    /// the bisector ([`super::super::concave`]), nothing meets: the housings come
    /// down a whole number of 0.2 mm layers, not below the floor, their rings clipped; a
    /// floor above what the fold allows leaves them as they were, counted.
    #[test]
    fn lowered_to_the_bisector_nothing_meets() {
        use super::super::{concave, pieces};
        let (mesh, sheet, mut hs) = setup(90.0, true, 0.5, 5.0);
        let trimmed: Vec<Vec<DVec2>> = (0..2).map(|f| sheet.face(f).trimmed.to_vec()).collect();
        let before = check(&mesh, &sheet, &hs, &trimmed, 0.6, 0.6, 1e-6);
        assert!(before.collisions > 0, "{before:?}");
        let limits = concave::limits(&mesh, &sheet);
        assert!(limits.iter().all(|l| l.len() == 1 && l[0].hinge));
        let tops = concave::tops(5.0, 1.5);
        let mut unfit = hs.clone();
        let f = concave::fit(&mut unfit, &limits, &concave::tops(5.0, 4.9), 0.6, 0.6);
        assert_eq!(
            (f.unfit, f.lowered, f.unfit_faces.clone()),
            (2, 0, vec![0, 1])
        );
        assert_eq!(unfit, hs);
        let f = concave::fit(&mut hs, &limits, &tops, 0.6, 0.6);
        assert_eq!((f.unfit, f.lowered), (0, 2), "{f:?}");
        for h in &hs {
            assert!(h.top < 5.0 && h.top >= 1.5, "{}", h.top);
            let layers = (5.0 - h.top) / concave::STEP;
            assert!((layers - layers.round()).abs() < 1e-6, "{}", h.top);
            // the next layer up would not fit
            assert!(!concave::fits(
                &h.corners(0.0),
                &limits[h.face],
                0.6,
                h.top + 0.2
            ));
            assert!(h.ring.len() >= 4);
            assert!(concave::fits(&h.ring, &limits[h.face], 0.6, h.top - 1e-9));
        }
        let (back, most) = concave::plate_back(&sheet, &limits, 0.6, 0.6, &[]);
        // the hinge's own offset already leaves the plates room here
        assert_eq!((most, back.clone()), (0.0, vec![None, None]));
        let plates: Vec<Vec<DVec2>> = (0..2)
            .map(|f| pieces::plate_triangle(sheet.face(f).trimmed, back[f]).to_vec())
            .collect();
        let after = check(&mesh, &sheet, &hs, &plates, 0.6, 0.6, 1e-6);
        assert_eq!(after.collisions, 0, "{after:?}");
    }

    /// In a 120° valley (60° between the faces' outsides) a point x mm from the fold line
    /// stays on its side up to x·tan 30° high: 5 mm housings 1 mm from a trimmed edge (at
    /// most 5.4 mm from the fold) meet; 1 mm tall ones, the same fold as a ridge, or a
    /// gentle valley do not.
    #[test]
    fn tall_housings_meet_in_a_sharp_valley_only() {
        let r = pair(120.0, true, 1.0, 5.0);
        assert!(r.collisions > 0, "{r:?}");
        assert_eq!(r.worst_faces, Some((0, 1)));
        assert_eq!(pair(120.0, true, 1.0, 1.0).collisions, 0);
        assert_eq!(pair(120.0, false, 1.0, 5.0).collisions, 0);
        assert_eq!(pair(20.0, true, 1.0, 5.0).collisions, 0);
    }

    #[test]
    fn clip_keeps_the_part_inside() {
        let t = [DVec2::ZERO, DVec2::new(4.0, 0.0), DVec2::new(0.0, 4.0)];
        let sq = [(2.0, -1.0), (4.0, -1.0), (4.0, 1.0), (2.0, 1.0)].map(|(x, y)| DVec2::new(x, y));
        let c = clip(&sq, &t);
        // the square's part above y = 0 and below x + y = 4: area 2 − 0.5
        assert!((crate::geom::signed_area(&c) - 1.5).abs() < 1e-12, "{c:?}");
    }
}
