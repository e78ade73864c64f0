//! How far the diffuser must stay from a concave fold or cut so that, folded, it closes.
//!
//! **The bisector condition.** Cut the folded object across a concave edge (bend θ between
//! the two face normals, the valley on the LED side). Each face carries, along its normal,
//! the board (`0 … t` above the mesh surface, which is the board's underside) and on it the
//! diffuser (`t … t + z`). In that section put face A along the x axis from the edge, its
//! normal up; face B leaves the edge at the free angle φ = π − θ. A point of A's material
//! at distance `x` from the mesh edge (measured in the face, i.e. in the sheet, from the
//! face's *untrimmed* edge) and height `z` above the board lies at angle
//! atan((t + z) / x) from A; it stays on A's side of the plane that bisects the free angle —
//! and so clear of everything B carries, which by symmetry stays on B's side — when
//! (t + z) / x ≤ tan(φ/2) = cot(θ/2), that is
//!
//! > x ≥ (t + z) · tan(θ/2).
//!
//! The board itself keeps it for z = 0 (its cut edges are trimmed by t · tan(θ/2) plus the
//! fab's outline tolerance: [`crate::unfold::layout::thickness_pullback`]). Diffuser material
//! whose top is `z` above the board must keep it for its top, which is its highest point: the
//! plates (`z` = plate) are pulled back from every concave edge to that line, and each
//! housing's lid is lowered to the height its cavity's corners allow there (the wall ring
//! is clipped to the same line). Since the condition is linear in the point, a convex piece
//! meets it when its corners do. Every line is moved in by [`MARGIN`] more, for the
//! snapping of outline points to the grid.
//!
//! The condition is sufficient for two faces that share the edge. Faces that share only a
//! vertex are not covered by it; the fold test ([`super::fold`]) checks those.

use crate::fmath::Det as _;
use glam::DVec2;

use super::GRID;
use super::housing::Housing;
use crate::mesh::Mesh;
use crate::unfold::Sheet;

/// Extra distance every limit line keeps, mm: two grid steps, more than snapping a point to
/// the grid can move it (half a step on each axis).
pub(crate) const MARGIN: f64 = 2.0 * GRID;

/// The bisector condition of one concave edge of a face, in the face's sheet frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Limit {
    /// A point of the untrimmed edge (the mesh edge) and the unit normal into the face.
    pub at: DVec2,
    pub inward: DVec2,
    /// tan(θ/2) of the bend θ between the face normals.
    pub tan: f64,
    /// Whether a hinge folds there (else it is a cut).
    pub hinge: bool,
    /// The face's local edge (from corner `edge` to the next).
    pub edge: usize,
}

impl Limit {
    /// How far from the fold line material whose top is `z` above a board `board` thick
    /// must stay (the bisector condition and the margin).
    pub(crate) fn offset(&self, board: f64, z: f64) -> f64 {
        (board + z) * self.tan + MARGIN
    }

    /// Whether `p` keeps the condition for material whose top is `z` high.
    pub(crate) fn allows(&self, p: DVec2, board: f64, z: f64) -> bool {
        self.inward.dot(p - self.at) >= self.offset(board, z)
    }
}

/// The limits of every face: its concave edges with another face (hinged or cut).
pub(crate) fn limits(mesh: &Mesh, sheet: &Sheet) -> Vec<Vec<Limit>> {
    let mut hinged = vec![false; mesh.edges.len()];
    for h in sheet.patches.iter().flat_map(|p| &p.hinges) {
        hinged[h.edge] = true;
    }
    (0..mesh.faces.len())
        .map(|f| {
            let u = sheet.face(f).untrimmed;
            (0..3)
                .filter_map(|k| {
                    let e = mesh.face_edges[f][k];
                    if mesh.edges[e].faces.1.is_none() || mesh.is_convex(e) {
                        return None;
                    }
                    let bend = mesh.bend_angle(e);
                    if bend <= 1e-9 {
                        return None;
                    }
                    let (a, b) = (u[k], u[(k + 1) % 3]);
                    Some(Limit {
                        at: a,
                        inward: (b - a).normalize().perp(),
                        // as the board's own pull-back: past 172° the fold would need an
                        // unbounded one
                        tan: (bend / 2.0).min(1.5).tan_det(),
                        hinge: hinged[e],
                        edge: k,
                    })
                })
                .collect()
        })
        .collect()
}

/// The part of the convex counter-clockwise polygon `poly` that keeps every limit in `lims`
/// for material `z` high (empty when nothing does).
pub(crate) fn clip(poly: &[DVec2], lims: &[&Limit], board: f64, z: f64) -> Vec<DVec2> {
    lims.iter().fold(poly.to_vec(), |out, l| {
        let d = l.offset(board, z);
        crate::geom::clip_convex(&out, |p| l.inward.dot(p - l.at) - d)
    })
}

/// Whether every corner of `poly` keeps every limit for material `z` high.
pub(crate) fn fits(poly: &[DVec2], lims: &[Limit], board: f64, z: f64) -> bool {
    poly.iter()
        .all(|&p| lims.iter().all(|l| l.allows(p, board, z)))
}

/// Layer height the lowered lids step by (the 0.2 mm layers of [`super::PRINT_LINE`]): a
/// lid a whole number of layers below the diffuser's top prints as sliced.
pub(crate) const STEP: f64 = super::PRINT_LINE[1];

/// What lowering the housings did.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Fitted {
    /// Housings whose lid was lowered, and the lowest top, mm.
    pub lowered: usize,
    pub lowest: f64,
    /// Housings that meet the fold line even at the lowest top the module allows: kept at
    /// the full height (their walls only clipped to the face), and counted.
    pub unfit: usize,
    /// The faces of those housings, ascending.
    pub unfit_faces: Vec<usize>,
}

/// The tops a housing may have: `height`, then a layer lower at a time down to `floor`
/// (the module's tallest part plus the lid), and `floor` itself.
pub(crate) fn tops(height: f64, floor: f64) -> Vec<f64> {
    // to the nanometre, so a lowered top prints as a round number
    let mut t: Vec<f64> = (0..)
        .map(|k| match k {
            0 => height,
            _ => crate::geom::round_nm(height - k as f64 * STEP),
        })
        .take_while(|&z| z > floor + 1e-9)
        .collect();
    if floor <= height + 1e-9 {
        t.push(floor.min(height));
    }
    t
}

/// Gives every housing the highest top in `tops` at which its cavity keeps its face's
/// `limits`, and clips its wall ring to the line of that top. Housings on faces without a
/// concave edge, or far enough from it, keep `tops[0]` and their whole ring. Two housings
/// whose rings touch never get tops a `lid` apart (one's lid would then end where the
/// other's wall or lid begins, which is not a 2-manifold): the higher goes a step lower.
pub(crate) fn fit(
    housings: &mut [Housing],
    limits: &[Vec<Limit>],
    tops: &[f64],
    board: f64,
    lid: f64,
) -> Fitted {
    let mut level = vec![0usize; housings.len()];
    let mut unfit = vec![false; housings.len()];
    let set = |h: &mut Housing, k: usize, lims: &[Limit]| {
        h.top = tops[k];
        let all: Vec<&Limit> = lims.iter().collect();
        h.ring = clip(&h.corners(h.wall), &all, board, tops[k]);
    };
    let mut by_face: Vec<Vec<usize>> = vec![Vec::new(); limits.len()];
    for (i, h) in housings.iter_mut().enumerate() {
        let lims = &limits[h.face];
        if lims.is_empty() {
            continue;
        }
        by_face[h.face].push(i);
        let cavity = h.corners(0.0);
        match (0..tops.len()).find(|&k| fits(&cavity, lims, board, tops[k])) {
            Some(k) => {
                level[i] = k;
                set(h, k, lims);
            }
            None => unfit[i] = true,
        }
    }
    for ids in &by_face {
        loop {
            let mut changed = false;
            for (a, &i) in ids.iter().enumerate() {
                for &j in &ids[a + 1..] {
                    let (ti, tj) = (housings[i].top, housings[j].top);
                    if ((ti - tj).abs() - lid).abs() > 1e-6
                        || crate::geom::convex_distance(&housings[i].ring, &housings[j].ring)
                            > 4.0 * GRID
                    {
                        continue;
                    }
                    // lower the higher one, or the other when the higher is kept as it is
                    let (hi, lo) = if ti > tj { (i, j) } else { (j, i) };
                    let m = if unfit[hi] { lo } else { hi };
                    if !unfit[m] && level[m] + 1 < tops.len() {
                        level[m] += 1;
                        let f = housings[m].face;
                        set(&mut housings[m], level[m], &limits[f]);
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
    }
    let lowered: Vec<f64> = (housings.iter().zip(&unfit))
        .filter(|(h, u)| !**u && h.top < tops[0])
        .map(|(h, _)| h.top)
        .collect();
    let mut unfit_faces: Vec<usize> = (housings.iter().zip(&unfit))
        .filter(|(_, u)| **u)
        .map(|(h, _)| h.face)
        .collect();
    unfit_faces.dedup();
    unfit_faces.sort_unstable();
    unfit_faces.dedup();
    Fitted {
        lowered: lowered.len(),
        lowest: lowered.iter().copied().fold(tops[0], f64::min),
        unfit: unfit.iter().filter(|&&u| u).count(),
        unfit_faces,
    }
}

/// How much further than the board each face's plate must stop short of each of its edges
/// (None: nowhere), and the most of that: the plate's top on the bisector line. A face with a
/// housing kept unfit (`unfit_faces`) keeps the board's trims, since its housing would lose
/// its walls past them.
pub(crate) fn plate_back(
    sheet: &Sheet,
    limits: &[Vec<Limit>],
    board: f64,
    plate: f64,
    unfit_faces: &[usize],
) -> (Vec<Option<[f64; 3]>>, f64) {
    let mut back = vec![None; limits.len()];
    let mut most = 0.0f64;
    for (f, lims) in limits.iter().enumerate() {
        let t = sheet.face(f).trimmed;
        if fits(&t, lims, board, plate) || unfit_faces.contains(&f) {
            continue;
        }
        let mut b = [0.0; 3];
        for l in lims {
            let trim = l.inward.dot(t[l.edge] - l.at);
            b[l.edge] = (l.offset(board, plate) - trim).max(0.0);
            most = most.max(b[l.edge]);
        }
        back[f] = Some(b);
    }
    (back, most)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 90° valley: tan 45° = 1, so on a 0.6 mm board material 2.4 mm high keeps 3 mm
    /// (plus the margin) from the fold line; clipping a square that straddles the line
    /// keeps the part beyond it.
    #[test]
    fn the_line_is_at_board_plus_height_times_tan_half_bend() {
        let l = Limit {
            at: DVec2::ZERO,
            inward: DVec2::Y,
            tan: (std::f64::consts::FRAC_PI_4).tan_det(),
            hinge: false,
            edge: 0,
        };
        assert!((l.offset(0.6, 2.4) - 3.0 - MARGIN).abs() < 1e-12);
        assert!(l.allows(DVec2::new(5.0, 3.01), 0.6, 2.4));
        assert!(!l.allows(DVec2::new(5.0, 2.99), 0.6, 2.4));
        let sq = [(0.0, 2.0), (2.0, 2.0), (2.0, 4.0), (0.0, 4.0)].map(|(x, y)| DVec2::new(x, y));
        let c = clip(&sq, &[&l], 0.6, 2.4);
        let area = crate::geom::signed_area(&c);
        assert!((area - 2.0 * (1.0 - MARGIN)).abs() < 1e-9, "{c:?}");
        assert!(fits(&c, &[l], 0.6, 2.4 - 1e-6));
        assert!(!fits(&sq, &[l], 0.6, 2.4));
    }
}
