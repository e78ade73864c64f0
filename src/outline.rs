//! The board outline: one closed contour per patch, traced like the paper's contour walk —
//! around each face counter-clockwise, crossing into a child face through one hinge end and
//! coming back through the other — plus every hinge's closed inner slot.

use glam::DVec2;

use crate::board::{Board, Note};
use crate::hinge::{End, HingeKind, HingeSpec};
use crate::mesh::Mesh;
use crate::path::ArcPath;
use crate::unfold::{Patch, PlacedHinge, Sheet};

/// Contours of one patch: `outer` is counter-clockwise, `holes` are the inner slots.
#[derive(Clone, Debug, Default)]
pub(crate) struct Outline {
    pub outer: ArcPath,
    pub holes: Vec<ArcPath>,
}

fn map(h: &PlacedHinge, p: &ArcPath) -> ArcPath {
    p.map(|q| h.to_sheet(q))
}

fn append(dst: &mut ArcPath, src: &ArcPath) {
    // `src.start` equals `dst.last()` by construction (same computation); bridge tiny gaps
    if (src.start - dst.last()).length() > 1e-9 {
        dst.steps.push(crate::path::Step {
            mid: None,
            end: src.start,
        });
    }
    dst.steps.extend(src.steps.iter().copied());
}

fn line(dst: &mut ArcPath, to: DVec2) {
    if (to - dst.last()).length() > 1e-9 {
        dst.steps.push(crate::path::Step { mid: None, end: to });
    }
}

struct Ctx<'a> {
    patch: &'a Patch,
    spec: &'a HingeSpec,
    /// index in patch.faces by mesh face
    idx: std::collections::HashMap<usize, usize>,
    /// hinge where (parent face, parent local edge)
    child_hinge: std::collections::HashMap<(usize, usize), usize>,
    face_edges: &'a [[usize; 3]],
}

impl Ctx<'_> {
    fn local_edge(&self, f: usize, e: usize) -> usize {
        self.face_edges[f].iter().position(|&x| x == e).unwrap_or(0)
    }

    fn walk(&self, f: usize, entry: Option<usize>, out: &mut ArcPath) {
        let pl = &self.patch.faces[self.idx[&f]];
        let t = pl.trimmed;
        let seq: Vec<usize> = match entry {
            None => vec![0, 1, 2],
            Some(k) => {
                line(out, t[(k + 1) % 3]);
                vec![(k + 1) % 3, (k + 2) % 3]
            }
        };
        for j in seq {
            if let Some(&hi) = self.child_hinge.get(&(f, j)) {
                let h = &self.patch.hinges[hi];
                let go = map(h, &self.spec.end_pattern(h.kind, h.length, End::Minus));
                let back = map(
                    h,
                    &self
                        .spec
                        .end_pattern(h.kind, h.length, End::Plus)
                        .reversed(),
                );
                line(out, go.start);
                append(out, &go);
                let k = self.local_edge(h.child, h.edge);
                self.walk(h.child, Some(k), out);
                line(out, back.start);
                append(out, &back);
            }
            line(out, t[(j + 1) % 3]);
        }
    }
}

/// Traces the outline of a patch.
pub(crate) fn patch_outline(patch: &Patch, spec: &HingeSpec, face_edges: &[[usize; 3]]) -> Outline {
    let idx = patch
        .faces
        .iter()
        .enumerate()
        .map(|(i, f)| (f.face, i))
        .collect();
    let mut child_hinge = std::collections::HashMap::new();
    for (hi, h) in patch.hinges.iter().enumerate() {
        let k = face_edges[h.parent]
            .iter()
            .position(|&x| x == h.edge)
            .unwrap_or(0);
        child_hinge.insert((h.parent, k), hi);
    }
    let ctx = Ctx {
        patch,
        spec,
        idx,
        child_hinge,
        face_edges,
    };
    let root = &patch.faces[0];
    let mut outer = ArcPath::new(root.trimmed[0]);
    ctx.walk(root.face, None, &mut outer);
    // close exactly on the start point
    if let Some(last) = outer.steps.last_mut()
        && (last.end - outer.start).length() < 1e-9
    {
        last.end = outer.start;
    }
    simplify(&mut outer);
    let holes = patch
        .hinges
        .iter()
        .map(|h| map(h, &spec.inner_slot(h.kind, h.length)))
        .collect();
    Outline { outer, holes }
}

/// Shortest step KiCad accepts in an outline comfortably (it flags segments of a few hundred
/// nanometres as malformed). Shorter steps are merged into their predecessor.
pub(crate) const MIN_STEP: f64 = 0.005;

/// Removes steps shorter than [`MIN_STEP`] by moving the previous step's end onto theirs,
/// keeping the contour closed and connected.
pub(crate) fn simplify(p: &mut ArcPath) {
    let mut out: Vec<crate::path::Step> = Vec::with_capacity(p.steps.len());
    let mut prev = p.start;
    for st in &p.steps {
        if (st.end - prev).length() < MIN_STEP {
            if let Some(last) = out.last_mut() {
                last.end = st.end;
            }
            // (a tiny first step leaves the start where it is; the closing step absorbs it)
            prev = st.end;
            continue;
        }
        out.push(*st);
        prev = st.end;
    }
    if let Some(last) = out.last_mut() {
        last.end = p.start;
    }
    p.steps = out;
}

/// The EDA-neutral board of a sheet: outline and slots of every patch.
pub fn build_board(mesh: &Mesh, sheet: &Sheet, name: &str, hinge: &HingeSpec) -> Board {
    let mut b = Board {
        name: name.to_string(),
        ..Board::default()
    };
    for p in &sheet.patches {
        let o = patch_outline(p, hinge, &mesh.face_edges);
        b.edge_cuts.push(o.outer);
        b.edge_cuts.extend(o.holes);
    }
    let bb = b.bbox();
    b.notes.push(Note {
        text: format!(
            "{name}: {} patches, {} full / {} half hinges (pcbend {})",
            sheet.patches.len(),
            sheet.hinge_count(HingeKind::Full),
            sheet.hinge_count(HingeKind::Half),
            env!("CARGO_PKG_VERSION")
        ),
        at: glam::DVec2::new(bb.min.x, bb.min.y - 4.0),
        size: 1.5,
        angle: 0.0,
    });
    b
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{segments_intersect, signed_area};
    use crate::testmesh;
    use crate::unfold::{UnfoldOptions, unfold};
    use glam::DVec3;

    fn outlines(mesh: &crate::mesh::Mesh) -> (crate::unfold::Sheet, Vec<Outline>) {
        let (sheet, _) = unfold(
            mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap();
        let spec = HingeSpec::default();
        let o = sheet
            .patches
            .iter()
            .map(|p| patch_outline(p, &spec, &mesh.face_edges))
            .collect();
        (sheet, o)
    }

    /// Closed polyline of a contour, without its repeated closing point.
    fn ring(p: &ArcPath) -> Vec<DVec2> {
        assert_eq!(p.last(), p.start, "contour closes exactly on its start");
        let mut pts = p.polyline(0.1);
        pts.pop();
        pts
    }

    /// No two non-adjacent segments of a closed ring share a point.
    fn assert_simple(pts: &[DVec2]) {
        let n = pts.len();
        for i in 0..n {
            for j in i + 2..n {
                if i == 0 && j == n - 1 {
                    continue;
                }
                let (a, b) = (pts[i], pts[(i + 1) % n]);
                let (c, d) = (pts[j], pts[(j + 1) % n]);
                assert!(
                    !segments_intersect(a, b, c, d),
                    "segments {i} and {j} of {n} cross at {a}–{b} / {c}–{d}"
                );
            }
        }
    }

    /// Ray-casting point-in-polygon (the point is well inside or outside in these tests).
    fn inside(p: DVec2, ring: &[DVec2]) -> bool {
        let mut c = false;
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) {
                c = !c;
            }
        }
        c
    }

    /// One equilateral face on its own: its outline is the triangle eroded by the fab margin
    /// on every (boundary) edge — three straight steps, counter-clockwise, with the area of
    /// the triangle shrunk about its incentre by (r − margin)/r.
    #[test]
    fn one_face_outline_is_its_eroded_triangle() {
        let a = 30.0;
        let v = vec![
            DVec3::ZERO,
            DVec3::new(a, 0.0, 0.0),
            DVec3::new(a / 2.0, a * 3f64.sqrt() / 2.0, 0.0),
        ];
        let mesh = testmesh::mesh(v, &[[0, 1, 2]]);
        let (sheet, o) = outlines(&mesh);
        assert_eq!(o.len(), 1);
        let o = &o[0];
        assert!(o.holes.is_empty());
        assert_eq!(o.outer.steps.len(), 3);
        assert!(o.outer.steps.iter().all(|s| s.mid.is_none()));
        let pts = ring(&o.outer);
        assert_eq!(pts.len(), 3);
        let r = a / (2.0 * 3f64.sqrt());
        let margin = UnfoldOptions::default().fab_margin;
        let want = 3f64.sqrt() / 4.0 * a * a * ((r - margin) / r).powi(2);
        assert!(
            (signed_area(&pts) - want).abs() < 1e-9,
            "{}",
            signed_area(&pts)
        );
        for q in sheet.patches[0].faces[0].trimmed {
            assert!(pts.iter().any(|p| (*p - q).length() < 1e-9));
        }
    }

    /// Every patch outline of real unfolds is one closed, simple, counter-clockwise contour
    /// with no step shorter than [`MIN_STEP`], holding every trimmed face; each hinge adds
    /// one closed slot inside it; the board (outline less slots) is at least the faces.
    #[test]
    fn patch_outlines_are_closed_simple_contours_around_their_faces() {
        for (name, mesh) in [
            ("tetrahedron", testmesh::regular_tetrahedron(40.0)),
            ("cube", testmesh::cube(40.0)),
            ("icosahedron", testmesh::icosahedron(35.0)),
        ] {
            let (sheet, outlines) = outlines(&mesh);
            for (p, o) in sheet.patches.iter().zip(&outlines) {
                let mut prev = o.outer.start;
                for s in &o.outer.steps {
                    assert!((s.end - prev).length() >= MIN_STEP, "{name}: short step");
                    prev = s.end;
                }
                let outer = ring(&o.outer);
                assert_simple(&outer);
                let area = signed_area(&outer);
                assert!(area > 0.0, "{name}: counter-clockwise");
                assert_eq!(o.holes.len(), p.hinges.len(), "{name}");
                let mut board = area;
                for h in &o.holes {
                    let hole = ring(h);
                    assert_simple(&hole);
                    board -= signed_area(&hole).abs();
                    let c = hole.iter().sum::<DVec2>() / hole.len() as f64;
                    assert!(inside(c, &outer), "{name}: slot inside the outline");
                }
                let mut faces = 0.0;
                for f in &p.faces {
                    faces += signed_area(&f.trimmed);
                    let c = (f.trimmed[0] + f.trimmed[1] + f.trimmed[2]) / 3.0;
                    assert!(inside(c, &outer), "{name}: face {} inside", f.face);
                }
                assert!(board > faces, "{name}: board {board} < faces {faces}");
            }
        }
    }
}
