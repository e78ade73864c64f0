//! The solid over a classified arrangement: the union of prisms (triangle × the heights of
//! its column), with only its boundary kept. Between two consecutive levels every triangle
//! is either full or empty; a horizontal face goes where a triangle changes from one level
//! to the next, a vertical quad where two neighbours differ within a level. Vertices are
//! (arrangement point, level) pairs, shared by every face that meets there, so the surface
//! is closed and consistently oriented by construction. It is a 2-manifold as long as no
//! column ends at the height where its neighbour's begins (the options rule that out:
//! [`super::DiffuserOptions::validate`]) and no region touches another at a single point
//! (which the final check would report).

use glam::{DVec2, DVec3};

use super::arrange::Arrangement;
use super::columns::{Column, Heights, SAME};
use crate::support::TriMesh;

/// Builds the boundary of the columns `cols` (one per triangle of `ar`) between `levels`.
pub(crate) fn extrude(ar: &Arrangement, cols: &[Column], h: &Heights) -> TriMesh {
    let z = h.levels();
    let slabs = z.len() - 1;
    // full[t][k]: triangle t has material between z[k] and z[k + 1]
    let full: Vec<Vec<bool>> = cols
        .iter()
        .map(|&c| {
            let span = h.span(c);
            (0..slabs)
                .map(|k| span.is_some_and(|(lo, hi)| lo <= z[k] + SAME && z[k + 1] <= hi + SAME))
                .collect()
        })
        .collect();
    let mut out = TriMesh::default();
    let mut ids = vec![u32::MAX; ar.points.len() * z.len()];
    let mut vid = |out: &mut TriMesh, p: usize, l: usize| -> usize {
        let slot = &mut ids[p * z.len() + l];
        if *slot == u32::MAX {
            *slot = out.vertices.len() as u32;
            let q: DVec2 = ar.points[p];
            out.vertices.push(DVec3::new(q.x, q.y, z[l]));
        }
        *slot as usize
    };
    for (t, tri) in ar.triangles.iter().enumerate() {
        if cols[t] == Column::Empty {
            continue;
        }
        let [a, b, c] = *tri;
        // horizontal faces where the column starts (facing down) or ends (facing up)
        for l in 0..z.len() {
            let below = l > 0 && full[t][l - 1];
            let above = l < slabs && full[t][l];
            if above && !below {
                let v = [a, c, b].map(|p| vid(&mut out, p, l));
                out.triangles.push(v);
            } else if below && !above {
                let v = [a, b, c].map(|p| vid(&mut out, p, l));
                out.triangles.push(v);
            }
        }
        // vertical quads on the edges this triangle's material ends at
        for k in 0..3 {
            let (p, q) = (tri[k], tri[(k + 1) % 3]);
            let other = ar.neighbours[t][k];
            for (s, &here) in full[t].iter().enumerate() {
                if !here || other.is_some_and(|o| full[o][s]) {
                    continue;
                }
                let (p0, q0) = (vid(&mut out, p, s), vid(&mut out, q, s));
                let (p1, q1) = (vid(&mut out, p, s + 1), vid(&mut out, q, s + 1));
                // outward is to the right of p→q (the triangle is on its left)
                out.triangles.push([p0, q0, q1]);
                out.triangles.push([p0, q1, p1]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diffuser::arrange::{Group, arrange};

    fn heights() -> Heights {
        Heights {
            strip: 0.4,
            plate: 0.6,
            lid: 0.6,
            tops: vec![3.0],
        }
    }

    /// A 4 × 4 mm square split into a wall ring and a lidded cavity (a housing on its own):
    /// closed, outward, and its volume is the ring × 3 mm plus the cavity × the 0.6 mm lid.
    #[test]
    fn a_lone_housing_is_a_closed_solid_of_the_right_volume() {
        let sq = |h: f64| [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, y)| DVec2::new(x, y));
        let (outer, inner) = (sq(2.0), sq(1.0));
        let ar = arrange(&[(Group::A, &outer[..]), (Group::B, &inner[..])]).unwrap();
        let cols: Vec<Column> = ar
            .triangles
            .iter()
            .map(|t| {
                let c = (ar.points[t[0]] + ar.points[t[1]] + ar.points[t[2]]) / 3.0;
                if crate::geom::in_convex(c, &inner) {
                    Column::Lid(0)
                } else {
                    Column::Wall(0)
                }
            })
            .collect();
        let m = extrude(&ar, &cols, &heights());
        m.check_closed_manifold().unwrap();
        let want = (16.0 - 4.0) * 3.0 + 4.0 * 0.6;
        assert!(
            (m.signed_volume() - want).abs() < 1e-9,
            "{}",
            m.signed_volume()
        );
    }

    /// A plate with a strip beside it and a plate–strip–plate chain: the steps between the
    /// 0.6 mm plates and the 0.4 mm strip close the solid; volume adds up.
    #[test]
    fn plates_joined_by_a_strip_step_down_and_up() {
        let r = |x0: f64, x1: f64| {
            [(x0, 0.0), (x1, 0.0), (x1, 2.0), (x0, 2.0)].map(|(x, y)| DVec2::new(x, y))
        };
        let (a, s, b) = (r(0.0, 3.0), r(3.0, 4.0), r(4.0, 7.0));
        let ar = arrange(&[(Group::A, &a[..]), (Group::B, &s[..]), (Group::A, &b[..])]).unwrap();
        let cols: Vec<Column> = ar
            .triangles
            .iter()
            .map(|t| {
                let c = (ar.points[t[0]] + ar.points[t[1]] + ar.points[t[2]]) / 3.0;
                if c.x > 3.0 && c.x < 4.0 {
                    Column::Strip
                } else {
                    Column::Plate
                }
            })
            .collect();
        let m = extrude(&ar, &cols, &heights());
        m.check_closed_manifold().unwrap();
        let want = 2.0 * 6.0 * 0.6 + 2.0 * 0.4;
        assert!((m.signed_volume() - want).abs() < 1e-9);
    }
}
