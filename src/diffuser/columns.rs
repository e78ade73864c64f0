//! What stands on each triangle of the arrangement: the diffuser seen as columns over the
//! board, one kind per region. A point on a strip carries the thin strip; on a plate the
//! plate; inside a housing's cavity only its lid (the cavity is open towards the board);
//! in a housing's wall ring the full-height wall; over the connector nothing. Every test
//! is exact (orientation predicates on the snapped shapes), so a triangle's kind is that of
//! every point in it.

use glam::DVec2;

use super::arrange::Group;
use super::pieces::{DiffuserPiece, PieceKind};
use crate::geom::{Aabb, in_convex, in_polygon};

/// The material over one region, bottom (the board's top) to top.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Column {
    Empty,
    /// The folding strip across a hinge.
    Strip,
    /// A face's plate.
    Plate,
    /// A housing's wall, from the board up to the top of its lid (index in
    /// [`Heights::tops`]).
    Wall(u16),
    /// A housing's lid over its open cavity (index in [`Heights::tops`]).
    Lid(u16),
}

/// The housings and holes of one face, as snapped counter-clockwise convex polygons.
#[derive(Clone, Debug, Default)]
pub(crate) struct FaceShapes {
    /// (cavity, its wall ring's outline, index of its top in [`Heights::tops`]) per housing.
    pub housings: Vec<([DVec2; 4], Vec<DVec2>, u16)>,
    /// Holes through everything (the connector and its clearance).
    pub holes: Vec<[DVec2; 4]>,
}

/// Everything the classification looks at in one patch.
pub(crate) struct Shapes<'a> {
    pub pieces: &'a [DiffuserPiece],
    boxes: Vec<Aabb>,
    /// Per piece: the face's shapes (faces only).
    faces: Vec<Option<FaceShapes>>,
}

impl<'a> Shapes<'a> {
    /// `face_shapes(f)` gives the housings and holes of mesh face `f`.
    pub(crate) fn new(
        pieces: &'a [DiffuserPiece],
        mut face_shapes: impl FnMut(usize) -> FaceShapes,
    ) -> Self {
        Shapes {
            boxes: pieces.iter().map(|p| Aabb::of(&p.ring)).collect(),
            faces: pieces
                .iter()
                .map(|p| match p.kind {
                    PieceKind::Face(f) => Some(face_shapes(f)),
                    PieceKind::Strip(_) => None,
                })
                .collect(),
            pieces,
        }
    }

    /// Every ring the arrangement must not cross, in the winding groups that keep shared
    /// edges apart: plates and wall rings in one, strips, cavities and holes in the other (a
    /// plate shares its joins with strips; a cavity may share an edge with a neighbour's wall
    /// ring; what else could coincide has the same column on both sides).
    pub(crate) fn rings(&self) -> Vec<(Group, &[DVec2])> {
        let mut out: Vec<(Group, &[DVec2])> = Vec::new();
        for p in self.pieces {
            let g = match p.kind {
                PieceKind::Face(_) => Group::A,
                PieceKind::Strip(_) => Group::B,
            };
            out.push((g, &p.ring));
        }
        for f in self.faces.iter().flatten() {
            for (c, g, _) in &f.housings {
                out.push((Group::B, c));
                out.push((Group::A, g));
            }
            for h in &f.holes {
                out.push((Group::B, h));
            }
        }
        out
    }

    /// The column standing on point `p` (a triangle's centroid).
    pub(crate) fn column(&self, p: DVec2) -> Column {
        let inside =
            |b: &Aabb| p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y;
        let Some(i) = (0..self.pieces.len())
            .find(|&i| inside(&self.boxes[i]) && in_polygon(p, &self.pieces[i].ring))
        else {
            return Column::Empty;
        };
        let Some(f) = &self.faces[i] else {
            return Column::Strip;
        };
        if f.holes.iter().any(|h| in_convex(p, h)) {
            return Column::Empty;
        }
        if let Some((_, _, k)) = f.housings.iter().find(|(c, _, _)| in_convex(p, c)) {
            return Column::Lid(*k);
        }
        // clipped, snapped rings: convex up to the grid, so the general test
        if let Some((_, _, k)) = f.housings.iter().find(|(_, g, _)| in_polygon(p, g)) {
            return Column::Wall(*k);
        }
        Column::Plate
    }
}

/// Heights closer than this are the same level, mm (far below the STL's f32 resolution).
pub(crate) const SAME: f64 = 1e-9;

/// The heights a column's material spans, mm above the board.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Heights {
    pub strip: f64,
    pub plate: f64,
    pub lid: f64,
    /// Tops of the housings: the diffuser's height first, then the lowered ones in use.
    pub tops: Vec<f64>,
}

impl Heights {
    /// The interval of material of a column (None for an empty one).
    pub(crate) fn span(&self, c: Column) -> Option<(f64, f64)> {
        match c {
            Column::Empty => None,
            Column::Strip => Some((0.0, self.strip)),
            Column::Plate => Some((0.0, self.plate)),
            Column::Wall(k) => Some((0.0, self.tops[k as usize])),
            Column::Lid(k) => {
                let t = self.tops[k as usize];
                Some((t - self.lid, t))
            }
        }
    }

    /// Every height some column starts or ends at, ascending, without repeats: heights
    /// within [`SAME`] of each other (a lowered top and another's lid underside, computed
    /// by different sums) are one level, the first of them.
    pub(crate) fn levels(&self) -> Vec<f64> {
        let mut z = vec![0.0, self.strip, self.plate];
        for &t in &self.tops {
            z.extend([t - self.lid, t]);
        }
        z.sort_by(f64::total_cmp);
        z.dedup_by(|b, a| *b - *a < SAME);
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diffuser::housing::rect_corners;

    /// One square face with a housing and a hole, and a strip beside it: the kinds at
    /// points in each region, and none outside.
    #[test]
    fn regions_get_their_columns() {
        let face = DiffuserPiece {
            kind: PieceKind::Face(7),
            ring: vec![
                DVec2::new(0.0, 0.0),
                DVec2::new(10.0, 0.0),
                DVec2::new(10.0, 10.0),
                DVec2::new(0.0, 10.0),
            ],
        };
        let strip = DiffuserPiece {
            kind: PieceKind::Strip(0),
            ring: vec![
                DVec2::new(10.0, 2.0),
                DVec2::new(13.0, 2.0),
                DVec2::new(13.0, 8.0),
                DVec2::new(10.0, 8.0),
            ],
        };
        let pieces = [face, strip];
        let sh = Shapes::new(&pieces, |f| {
            assert_eq!(f, 7);
            FaceShapes {
                housings: vec![(
                    rect_corners(DVec2::new(3.0, 3.0), 0.3, DVec2::new(1.0, 0.5)),
                    rect_corners(DVec2::new(3.0, 3.0), 0.3, DVec2::new(1.8, 1.3)).to_vec(),
                    0,
                )],
                holes: vec![rect_corners(DVec2::new(7.0, 7.0), 0.0, DVec2::splat(1.0))],
            }
        });
        assert_eq!(sh.column(DVec2::new(3.0, 3.0)), Column::Lid(0));
        assert_eq!(sh.column(DVec2::new(3.0, 4.1)), Column::Wall(0));
        assert_eq!(sh.column(DVec2::new(7.0, 7.0)), Column::Empty);
        assert_eq!(sh.column(DVec2::new(8.0, 2.0)), Column::Plate);
        assert_eq!(sh.column(DVec2::new(11.0, 5.0)), Column::Strip);
        assert_eq!(sh.column(DVec2::new(11.0, 9.0)), Column::Empty);
        assert_eq!(sh.rings().len(), 5);
    }
}
