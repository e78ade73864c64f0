//! The planar arrangement every layer of the diffuser is cut from. All outline, cavity,
//! wall and hole rings are first *noded* on the snapping grid by i_overlay (its integer
//! splitter cuts every edge where another crosses or touches it and rounds the crossing to
//! the grid), then the pieces are triangulated by spade as a constrained Delaunay
//! triangulation. Every vertex is then a grid point (so no two are closer than the grid,
//! which the STL's f32 coordinates resolve at any board size), no triangle straddles an
//! edge, and the triangles between edges form the *cells* that are classified as a whole.
//!
//! Two rings that share an edge in opposite directions would cancel on it in i_overlay's
//! winding count and lose it, so rings are given in two groups ([`Group`]) whose counts are
//! kept apart: faces and strips (which share their joins) go in different groups.

use std::collections::BTreeMap;

use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::{Overlay, ShapeType};
use i_overlay::i_float::int::point::IntPoint;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::GRID;

/// Which of i_overlay's two winding counts a ring adds to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Group {
    A,
    B,
}

/// The triangulated plane: counter-clockwise triangles over `points`, with the triangle
/// across each edge (`k`: from corner `k` to corner `k + 1`; None on the hull), whether that
/// edge lies on a ring, and the cell (edge-connected triangles not separated by a ring edge)
/// each triangle belongs to.
#[derive(Clone, Debug, Default)]
pub(crate) struct Arrangement {
    pub points: Vec<DVec2>,
    pub triangles: Vec<[usize; 3]>,
    pub neighbours: Vec<[Option<usize>; 3]>,
    pub cell: Vec<usize>,
    pub cells: usize,
}

fn to_grid(p: DVec2) -> IntPoint<i64> {
    let q = (p / GRID).round();
    IntPoint::new(q.x as i64, q.y as i64)
}

/// Nodes and triangulates the closed `rings` (points on the grid).
pub(crate) fn arrange(rings: &[(Group, &[DVec2])]) -> Result<Arrangement, String> {
    let mut ov = Overlay::<i64>::new(rings.iter().map(|r| r.1.len()).sum());
    ov.options.preserve_input_collinear = true;
    for (g, r) in rings {
        let pts: Vec<IntPoint<i64>> = r.iter().map(|&p| to_grid(p)).collect();
        let t = match g {
            Group::A => ShapeType::Subject,
            Group::B => ShapeType::Clip,
        };
        ov.add_contour(&pts, t);
    }
    let mut edges: Vec<(IntPoint<i64>, IntPoint<i64>)> = ov
        .build_separate_vectors(FillRule::NonZero)
        .into_iter()
        .map(|e| (e.a, e.b))
        .collect();
    edges.sort_by_key(|(a, b)| (a.x, a.y, b.x, b.y));
    // distinct grid points in first-use order, and the edges between them
    let mut ids: BTreeMap<(i64, i64), usize> = BTreeMap::new();
    let mut verts = Vec::new();
    let mut id = |p: IntPoint<i64>| {
        *ids.entry((p.x, p.y)).or_insert_with(|| {
            verts.push(Point2::new(p.x as f64 * GRID, p.y as f64 * GRID));
            verts.len() - 1
        })
    };
    let pairs: Vec<[usize; 2]> = edges
        .iter()
        .map(|&(a, b)| [id(a), id(b)])
        .filter(|[a, b]| a != b)
        .collect();
    let n_verts = verts.len();
    let mut crossing = false;
    let cdt =
        ConstrainedDelaunayTriangulation::<Point2<f64>>::try_bulk_load_cdt(verts, pairs, |_| {
            crossing = true
        })
        .map_err(|e| format!("cannot triangulate the diffuser outline: {e:?}"))?;
    if crossing {
        return Err("the noded diffuser outline has crossing edges".into());
    }
    if cdt.num_vertices() != n_verts {
        return Err("the diffuser triangulation lost or added vertices".into());
    }
    let points: Vec<DVec2> = cdt
        .vertices()
        .map(|v| {
            let p = v.position();
            DVec2::new(p.x, p.y)
        })
        .collect();
    // inner faces get dense indices in iteration order
    let mut index = vec![usize::MAX; cdt.num_all_faces()];
    for (i, f) in cdt.inner_faces().enumerate() {
        index[f.fix().index()] = i;
    }
    let n = cdt.num_inner_faces();
    let mut triangles = Vec::with_capacity(n);
    let mut neighbours = Vec::with_capacity(n);
    let mut ring_edge = Vec::with_capacity(n);
    for f in cdt.inner_faces() {
        let e = f.adjacent_edges();
        triangles.push(e.map(|e| e.from().fix().index()));
        neighbours.push(e.map(|e| e.rev().face().as_inner().map(|g| index[g.fix().index()])));
        ring_edge.push(e.map(|e| cdt.is_constraint_edge(e.as_undirected().fix())));
    }
    // cells: flood fill across edges that are not on a ring
    let mut cell = vec![usize::MAX; n];
    let mut cells = 0;
    let mut stack = Vec::new();
    for start in 0..n {
        if cell[start] != usize::MAX {
            continue;
        }
        cell[start] = cells;
        stack.push(start);
        while let Some(t) = stack.pop() {
            for k in 0..3 {
                if let Some(o) = neighbours[t][k]
                    && !ring_edge[t][k]
                    && cell[o] == usize::MAX
                {
                    cell[o] = cells;
                    stack.push(o);
                }
            }
        }
        cells += 1;
    }
    Ok(Arrangement {
        points,
        triangles,
        neighbours,
        cell,
        cells,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::signed_area;

    /// Two crossing squares: the triangles cover their union's hull exactly, are
    /// counter-clockwise, and none crosses an edge of either square (checked by testing
    /// every triangle's corners against both squares); the cells are the regions between
    /// the edges.
    #[test]
    fn crossing_squares_are_split_along_every_edge() {
        let sq = |c: DVec2, h: f64| {
            [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, y)| c + DVec2::new(x, y))
        };
        let a = sq(DVec2::ZERO, 1.0);
        let b = sq(DVec2::new(1.0, 0.5), 1.0);
        let ar = arrange(&[(Group::A, &a[..]), (Group::A, &b[..])]).unwrap();
        // 8 corners + 2 crossings
        assert_eq!(ar.points.len(), 10);
        let mut area = 0.0;
        for t in &ar.triangles {
            let p = t.map(|i| ar.points[i]);
            let s = signed_area(&p);
            assert!(s > 0.0);
            area += s;
            let c = (p[0] + p[1] + p[2]) / 3.0;
            for sq in [a, b] {
                let inside = crate::geom::in_convex(c, &sq);
                for q in p {
                    // a corner strictly on the other side would mean the edge is crossed
                    let q_in = crate::geom::in_convex(q, &sq);
                    let on = (0..4).any(|k| crate::geom::orient(sq[k], sq[(k + 1) % 4], q) == 0.0);
                    assert!(inside == q_in || on, "triangle {p:?} crosses a square edge");
                }
            }
        }
        assert_eq!(
            ar.cells, 5,
            "a only, b only, a∩b and the hull's two notches"
        );
        // the triangles tile the convex hull of all points
        let hull = crate::geom::convex_hull(ar.points.clone());
        assert!((area - signed_area(&hull)).abs() < 1e-9, "{area}");
        for (i, n) in ar.neighbours.iter().enumerate() {
            for (k, o) in n.iter().enumerate() {
                if let Some(j) = *o {
                    let (u, v) = (ar.triangles[i][k], ar.triangles[i][(k + 1) % 3]);
                    let back = (0..3)
                        .find(|&m| ar.triangles[j][m] == v && ar.triangles[j][(m + 1) % 3] == u);
                    assert_eq!(ar.neighbours[j][back.unwrap()], Some(i));
                }
            }
        }
    }
}
