//! Holes in planar support faces without mesh booleans: a face that carries engraved
//! strokes, a pocket or a channel opening is triangulated as a polygon with holes
//! (constrained Delaunay, spade), and each hole gets walls down to a floor (a groove or a
//! blind pocket) or to the matching hole of another face (a channel). The hole loops'
//! vertices are shared by the face and the walls, so the solid stays a closed 2-manifold.

use glam::{DVec2, DVec3};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::BUILD_DEGENERATE_REL;
use super::check::is_degenerate;

/// Two unit vectors spanning the plane normal to `n`, with `e1 × e2 = n`.
pub(crate) fn plane_frame(n: DVec3) -> (DVec3, DVec3) {
    let e1 = n.any_orthonormal_vector();
    (e1, n.cross(e1))
}

/// Triangulates the planar region inside loop `outer` and outside every loop of `holes`
/// (ids into `verts`), facing along `normal`, onto `tris`. Loops may have any orientation;
/// the holes must lie strictly inside `outer` and apart from each other. (The support's
/// faces and the caps of a cut support both use it: [`super::parts`].)
pub(crate) fn emit_region(
    verts: &[DVec3],
    tris: &mut Vec<[usize; 3]>,
    outer: &[usize],
    holes: &[Vec<usize>],
    normal: DVec3,
) -> Result<(), String> {
    let loops: Vec<&[usize]> = std::iter::once(outer)
        .chain(holes.iter().map(|h| h.as_slice()))
        .collect();
    emit_loops(verts, tris, &loops, normal)
}

/// The planar region that an odd number of `loops` enclose (ids into `verts`), facing along
/// `normal`, onto `tris`. Loops may nest to any depth and have any orientation; they must
/// not cross or touch.
pub(crate) fn emit_loops(
    verts: &[DVec3],
    tris: &mut Vec<[usize; 3]>,
    loops: &[&[usize]],
    normal: DVec3,
) -> Result<(), String> {
    let Some(first) = loops.first().and_then(|l| l.first()) else {
        return Ok(());
    };
    let (e1, e2) = plane_frame(normal);
    let o = verts[*first];
    let to2 = |p: DVec3| DVec2::new((p - o).dot(e1), (p - o).dot(e2));
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut id_of: Vec<usize> = Vec::new();
    let mut handles = Vec::new();
    for lp in loops {
        let mut hs = Vec::with_capacity(lp.len());
        for &id in lp.iter() {
            let q = to2(verts[id]);
            let h = cdt
                .insert(Point2::new(q.x, q.y))
                .map_err(|e| format!("bad point in a face with holes: {e:?}"))?;
            if h.index() == id_of.len() {
                id_of.push(id);
            } else if id_of.get(h.index()) != Some(&id) {
                return Err("two points of a face with holes coincide".into());
            }
            hs.push(h);
        }
        handles.push(hs);
    }
    for hs in &handles {
        for i in 0..hs.len() {
            let (a, b) = (hs[i], hs[(i + 1) % hs.len()]);
            if !cdt.can_add_constraint(a, b) {
                return Err("the holes of a face cross its boundary or each other".into());
            }
            cdt.add_constraint(a, b);
        }
    }
    // inside = an odd number of constraint edges crossed from outside the hull; decided
    // by the triangulation's topology, not by testing sliver centroids against the loops
    let mut odd: Vec<Option<bool>> = vec![None; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if e.rev().face().is_outer() && odd[f.fix().index()].is_none() {
                odd[f.fix().index()] = Some(e.is_constraint_edge());
                stack.push(f.fix());
            }
        }
    }
    while let Some(fx) = stack.pop() {
        let f = cdt.face(fx);
        let p = odd[fx.index()].unwrap_or(false);
        for e in f.adjacent_edges() {
            if let Some(g) = e.rev().face().as_inner()
                && odd[g.fix().index()].is_none()
            {
                odd[g.fix().index()] = Some(p ^ e.is_constraint_edge());
                stack.push(g.fix());
            }
        }
    }
    let mut out = Vec::new();
    for f in cdt.inner_faces() {
        if odd[f.fix().index()] != Some(true) {
            continue;
        }
        let vs = f.vertices();
        let p: [DVec2; 3] = std::array::from_fn(|k| {
            let q = vs[k].position();
            DVec2::new(q.x, q.y)
        });
        let mut t = [0usize; 3];
        for k in 0..3 {
            t[k] = id_of[vs[k].fix().index()];
        }
        if (p[1] - p[0]).perp_dot(p[2] - p[0]) < 0.0 {
            t.swap(1, 2);
        }
        let [a, b, cc] = t.map(|i| verts[i]);
        if is_degenerate(a, b, cc, BUILD_DEGENERATE_REL) {
            return Err("a sliver triangle next to a hole".into());
        }
        out.push(t);
    }
    tris.extend(out);
    Ok(())
}

/// The walls joining loop `top` to loop `bottom` (same length, vertex i to vertex i),
/// facing the empty inside of the tube whose axis runs through `axis_at` along `axis_dir`.
pub(crate) fn emit_walls(
    verts: &[DVec3],
    tris: &mut Vec<[usize; 3]>,
    top: &[usize],
    bottom: &[usize],
    axis_at: DVec3,
    axis_dir: DVec3,
) -> Result<(), String> {
    let n = top.len();
    if bottom.len() != n {
        return Err("wall loops differ in length".into());
    }
    let d = axis_dir.normalize_or_zero();
    for i in 0..n {
        let j = (i + 1) % n;
        for mut t in [[top[i], top[j], bottom[j]], [top[i], bottom[j], bottom[i]]] {
            let [a, b, c] = t.map(|k| verts[k]);
            if is_degenerate(a, b, c, BUILD_DEGENERATE_REL) {
                return Err("degenerate wall triangle".into());
            }
            let w = (a + b + c) / 3.0;
            let on_axis = axis_at + d * (w - axis_at).dot(d);
            if (b - a).cross(c - a).dot(on_axis - w) < 0.0 {
                t.swap(1, 2);
            }
            tris.push(t);
        }
    }
    Ok(())
}

/// A convex floor loop, facing along `normal`.
pub(crate) fn emit_floor(
    verts: &[DVec3],
    tris: &mut Vec<[usize; 3]>,
    lp: &[usize],
    normal: DVec3,
) -> Result<(), String> {
    for i in 1..lp.len() - 1 {
        let mut t = [lp[0], lp[i], lp[i + 1]];
        let [a, b, c] = t.map(|k| verts[k]);
        if is_degenerate(a, b, c, BUILD_DEGENERATE_REL) {
            return Err("degenerate floor triangle".into());
        }
        if (b - a).cross(c - a).dot(normal) < 0.0 {
            t.swap(1, 2);
        }
        tris.push(t);
    }
    Ok(())
}
