//! Global to local (paper §4.2): the LED chain is one data line that follows the patch's
//! contour walk — a depth-first traversal of the hinge tree from the connector face. Each
//! face therefore sees its hinges as *terminals* in counter-clockwise boundary order: the
//! chain leaves the face into a child through one hinge end and comes back through the
//! other, so each terminal is a pair (where the face's trace arrives, where the next trace
//! departs). Between consecutive terminals lies one sub-chain of modules.

use std::collections::BTreeSet;

use glam::DVec2;

use crate::hinge::{End, HingeKind, HingeNet, HingeSpec};
use crate::rules::DesignRules;
use crate::unfold::{Patch, PlacedHinge, Sheet};

/// Inset of data I/O points from the trimmed edge (narrow side; the wide half-hinge side's
/// is [`DATA_INSET_WIDE`], which the unfolder's wide-side shrink needs too).
pub(crate) const DATA_INSET: f64 = 0.55;
pub(crate) use crate::hinge::DATA_INSET_WIDE;
/// Inset of the module placement domain (narrow / wide side).
pub(crate) const LED_INSET: f64 = 0.95;
pub(crate) const LED_INSET_WIDE: f64 = 1.15;

/// A point where a data trace meets a hinge: `at` inside the face, `edge` where the short
/// stub from `at` meets the hinge's data trace on the trimmed edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IoPoint {
    pub at: DVec2,
    pub edge: Option<DVec2>,
}

/// What a terminal connects to outside the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outside {
    /// The hinge to the parent face (mesh edge).
    Parent(usize),
    /// A hinge to a child face (mesh edge, child face).
    Child(usize, usize),
    /// The connector of the patch (its pins are known after placement).
    Connector,
}

/// The chain leaves the face at `arrive` and re-enters at `depart`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terminal {
    pub outside: Outside,
    pub arrive: IoPoint,
    pub depart: IoPoint,
}

/// What a face's hinges give its task: the terminals in chain order, the gnd anchors the
/// plane must reach and the B.Cu copper the data traces must avoid.
#[derive(Default)]
struct FaceIo {
    terminals: Vec<Terminal>,
    gnd: Vec<DVec2>,
    obstacles: Vec<(DVec2, f64)>,
}

impl FaceIo {
    /// One hinge of the face: its data points (arrive, depart), `depth` inside the edge
    /// along `inward`, as a terminal; both ends of its gnd trace (`gnd[0]`, with the points
    /// on the edge `gnd[1]`) as anchors and obstacles of the trace's radius `gnd_r`.
    fn hinge(
        &mut self,
        outside: Outside,
        data: [DVec2; 2],
        depth: f64,
        gnd: [&[DVec2; 2]; 2],
        inward: DVec2,
        rules: &DesignRules,
        gnd_r: f64,
    ) {
        let io = |edge_pt: DVec2| IoPoint {
            at: edge_pt + inward * depth,
            edge: Some(edge_pt),
        };
        self.terminals.push(Terminal {
            outside,
            arrive: io(data[0]),
            depart: io(data[1]),
        });
        self.ground(gnd, inward, rules, gnd_r);
    }

    /// The gnd side of a hinge alone: a hinge whose data line is cut for an output of its
    /// own ([`crate::feeds`]) still carries power, so its gnd ends stay anchors and obstacles.
    fn ground(&mut self, gnd: [&[DVec2; 2]; 2], inward: DVec2, rules: &DesignRules, gnd_r: f64) {
        for (&inner, &edge) in gnd[0].iter().zip(gnd[1]) {
            self.gnd.push(inner + inward * rules.gnd_anchor_depth());
            self.obstacles.push((inner, gnd_r));
            self.obstacles.push((edge, gnd_r));
        }
    }
}

/// Everything the per-face solver needs, in sheet coordinates.
#[derive(Clone, Debug)]
pub struct FaceTask {
    pub face: usize,
    pub patch: usize,
    pub trimmed: [DVec2; 3],
    pub untrimmed: [DVec2; 3],
    /// Where module rectangles (grown) must lie.
    pub domain: [DVec2; 3],
    /// Cyclic order; `terminals[0]` is the parent hinge or the connector.
    pub terminals: Vec<Terminal>,
    /// Ends of the hinge gnd traces inside this face: the ground plane must reach them all.
    pub gnd_entries: Vec<DVec2>,
    /// B.Cu copper the data traces must avoid: (centre, radius of the copper).
    pub obstacles: Vec<(DVec2, f64)>,
    pub connector: bool,
}

fn hinge_side_points(spec: &HingeSpec, rules: &DesignRules, h: &PlacedHinge) -> HingeSides {
    let mut s = HingeSides::default();
    for t in spec.copper(rules, h.kind, h.length) {
        let first = h.to_sheet(t.path.start);
        let last = h.to_sheet(t.path.last());
        match (t.net, t.end) {
            (HingeNet::Data, End::Minus) => {
                s.data_parent[0] = first;
                s.data_child[0] = last;
            }
            (HingeNet::Data, End::Plus) => {
                s.data_parent[1] = first;
                s.data_child[1] = last;
            }
            (HingeNet::Gnd, e) => {
                let i = (e == End::Plus) as usize;
                s.gnd_parent[i] = first;
                s.gnd_child[i] = last;
                // where the trace crosses the trimmed edges
                let pts = t.path.polyline(0.3);
                s.gnd_parent_edge[i] = h.to_sheet(pts[1]);
                s.gnd_child_edge[i] = h.to_sheet(pts[pts.len() - 2]);
            }
            _ => {}
        }
    }
    s
}

#[derive(Default)]
struct HingeSides {
    data_parent: [DVec2; 2],
    data_child: [DVec2; 2],
    gnd_parent: [DVec2; 2],
    gnd_child: [DVec2; 2],
    gnd_parent_edge: [DVec2; 2],
    gnd_child_edge: [DVec2; 2],
}

fn inset_triangle(t: [DVec2; 3], off: [f64; 3]) -> Option<[DVec2; 3]> {
    crate::geom::offset_triangle(t, off)
}

/// Builds the task of every face, patch by patch (faces in the sheet's DFS order). The
/// hinges in `cuts` carry no data ([`crate::feeds`]): the face below one starts a chain of
/// its own at a connector, the face above closes its walk over the gap.
pub(crate) fn plan(
    sheet: &Sheet,
    spec: &HingeSpec,
    rules: &DesignRules,
    face_edges: &[[usize; 3]],
    cuts: &BTreeSet<usize>,
) -> Vec<FaceTask> {
    let mut out = Vec::new();
    for (pi, p) in sheet.patches.iter().enumerate() {
        out.extend(plan_patch(pi, p, spec, rules, face_edges, cuts));
    }
    out
}

/// The terminal of a face's connector: its pins are known after placement.
fn connector_terminal() -> Terminal {
    let none = IoPoint {
        at: DVec2::ZERO,
        edge: None,
    };
    Terminal {
        outside: Outside::Connector,
        arrive: none,
        depart: none,
    }
}

fn plan_patch(
    pi: usize,
    p: &Patch,
    spec: &HingeSpec,
    rules: &DesignRules,
    face_edges: &[[usize; 3]],
    cuts: &BTreeSet<usize>,
) -> Vec<FaceTask> {
    let sides: Vec<HingeSides> = p
        .hinges
        .iter()
        .map(|h| hinge_side_points(spec, rules, h))
        .collect();
    let mut tasks = Vec::new();
    for f in &p.faces {
        let local = |e: usize| face_edges[f.face].iter().position(|&x| x == e).unwrap_or(0);
        let mut io = FaceIo::default();
        let mut inset = [LED_INSET; 3];
        let inward = |k: usize| {
            let d = (f.trimmed[(k + 1) % 3] - f.trimmed[k]).normalize();
            d.perp()
        };
        let gnd_r = spec.gnd_width(rules) / 2.0;
        // the parent side first
        let parent = p.hinges.iter().position(|h| h.child == f.face);
        match parent {
            Some(hi) => {
                let h = &p.hinges[hi];
                let s = &sides[hi];
                let k = local(h.edge);
                let wide = h.kind == HingeKind::Half;
                let depth = if wide { DATA_INSET_WIDE } else { DATA_INSET };
                if wide {
                    inset[k] = LED_INSET_WIDE;
                }
                let data = [s.data_child[1], s.data_child[0]];
                let gnd = [&s.gnd_child, &s.gnd_child_edge];
                if cuts.contains(&h.edge) {
                    io.terminals.push(connector_terminal());
                    io.ground(gnd, inward(k), rules, gnd_r);
                } else {
                    io.hinge(
                        Outside::Parent(h.edge),
                        data,
                        depth,
                        gnd,
                        inward(k),
                        rules,
                        gnd_r,
                    );
                }
            }
            None => io.terminals.push(connector_terminal()),
        }
        // children in counter-clockwise order after the parent edge
        let start = parent.map(|hi| local(p.hinges[hi].edge) + 1).unwrap_or(0);
        for step in 0..3 {
            let k = (start + step) % 3;
            let e = face_edges[f.face][k];
            if let Some(hi) = p
                .hinges
                .iter()
                .position(|h| h.parent == f.face && h.edge == e)
            {
                let h = &p.hinges[hi];
                let s = &sides[hi];
                let outside = Outside::Child(h.edge, h.child);
                let gnd = [&s.gnd_parent, &s.gnd_parent_edge];
                if cuts.contains(&h.edge) {
                    io.ground(gnd, inward(k), rules, gnd_r);
                    continue;
                }
                io.hinge(
                    outside,
                    s.data_parent,
                    DATA_INSET,
                    gnd,
                    inward(k),
                    rules,
                    gnd_r,
                );
            }
        }
        let domain = inset_triangle(f.trimmed, inset).unwrap_or(f.trimmed);
        tasks.push(FaceTask {
            face: f.face,
            patch: pi,
            trimmed: f.trimmed,
            untrimmed: f.untrimmed,
            domain,
            terminals: io.terminals,
            gnd_entries: io.gnd,
            obstacles: io.obstacles,
            connector: parent.is_none_or(|hi| cuts.contains(&p.hinges[hi].edge)),
        });
    }
    tasks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{in_convex, point_segment_distance};
    use crate::testmesh;
    use crate::unfold::{UnfoldOptions, unfold};

    fn tasks_of(mesh: &crate::mesh::Mesh) -> (Sheet, Vec<FaceTask>) {
        let (sheet, _) = unfold(
            mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap();
        let tasks = plan(
            &sheet,
            &HingeSpec::default(),
            &crate::rules::DesignRules::default(),
            &mesh.face_edges,
            &BTreeSet::new(),
        );
        (sheet, tasks)
    }

    /// The terminals follow the hinge tree: one task per face in the sheet's DFS order; the
    /// patch root alone holds the connector (its first terminal); every other face starts
    /// with its parent hinge; each hinge is seen once from each end (as the child's parent,
    /// as one of the parent's children), and children come counter-clockwise after the
    /// parent edge.
    #[test]
    fn terminals_follow_the_hinge_tree() {
        for mesh in [
            testmesh::cube(40.0),
            testmesh::icosahedron(35.0),
            testmesh::star(40.0, 80.0),
        ] {
            let (sheet, tasks) = tasks_of(&mesh);
            let order: Vec<(usize, usize)> = sheet
                .patches
                .iter()
                .enumerate()
                .flat_map(|(pi, p)| p.faces.iter().map(move |f| (pi, f.face)))
                .collect();
            assert_eq!(
                tasks.iter().map(|t| (t.patch, t.face)).collect::<Vec<_>>(),
                order
            );
            let mut as_parent = vec![0; mesh.edges.len()];
            let mut as_child = vec![0; mesh.edges.len()];
            for t in &tasks {
                let p = &sheet.patches[t.patch];
                assert_eq!(t.connector, t.face == p.root);
                let connectors = t
                    .terminals
                    .iter()
                    .filter(|x| x.outside == Outside::Connector)
                    .count();
                assert_eq!(connectors, t.connector as usize);
                let children: Vec<&PlacedHinge> =
                    p.hinges.iter().filter(|h| h.parent == t.face).collect();
                assert_eq!(t.terminals.len(), 1 + children.len());
                let local = |e: usize| mesh.local_edge(t.face, e);
                let start = match t.terminals[0].outside {
                    Outside::Connector => 0,
                    Outside::Parent(e) => {
                        let h = p.hinges.iter().find(|h| h.edge == e).unwrap();
                        assert_eq!(h.child, t.face);
                        as_child[e] += 1;
                        local(e) + 1
                    }
                    Outside::Child(..) => panic!("face {}: starts with a child", t.face),
                };
                let mut last = None;
                for term in &t.terminals[1..] {
                    let Outside::Child(e, c) = term.outside else {
                        panic!("face {}: second parent or connector", t.face)
                    };
                    assert!(children.iter().any(|h| h.edge == e && h.child == c));
                    as_parent[e] += 1;
                    let k = (local(e) + 3 - start % 3) % 3;
                    assert!(
                        last < Some(k),
                        "face {}: children counter-clockwise",
                        t.face
                    );
                    last = Some(k);
                }
            }
            for h in sheet.patches.iter().flat_map(|p| &p.hinges) {
                assert_eq!(
                    (as_parent[h.edge], as_child[h.edge]),
                    (1, 1),
                    "hinge {}",
                    h.edge
                );
            }
        }
    }

    /// Every data I/O point lies inside its face, its inset (0.55 mm, 0.75 mm on the wide
    /// side of a half hinge) from the hinge's trimmed edge, and its stub starts on that
    /// edge; a terminal's two points are distinct; the hinge gnd ends (two per hinge) and
    /// the module domain lie inside the face.
    #[test]
    fn io_points_sit_at_their_insets_inside_the_face() {
        let mesh = testmesh::cube(40.0);
        let (sheet, tasks) = tasks_of(&mesh);
        let mut wide = 0;
        for t in &tasks {
            let tri = t.trimmed;
            let hinges = t.terminals.len() - t.connector as usize;
            assert_eq!(t.gnd_entries.len(), 2 * hinges);
            for &g in &t.gnd_entries {
                assert!(in_convex(g, &tri), "face {}: gnd end outside", t.face);
            }
            for q in t.domain {
                assert!(in_convex(q, &tri), "face {}: domain outside", t.face);
            }
            for term in &t.terminals {
                let (e, inset) = match term.outside {
                    Outside::Connector => continue,
                    Outside::Parent(e) => {
                        let h = sheet.patches[t.patch]
                            .hinges
                            .iter()
                            .find(|h| h.edge == e)
                            .unwrap();
                        if h.kind == HingeKind::Half {
                            wide += 1;
                            (e, DATA_INSET_WIDE)
                        } else {
                            (e, DATA_INSET)
                        }
                    }
                    Outside::Child(e, _) => (e, DATA_INSET),
                };
                let k = mesh.local_edge(t.face, e);
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                for io in [term.arrive, term.depart] {
                    assert!(in_convex(io.at, &tri), "face {}: I/O outside", t.face);
                    let stub = io.edge.expect("a hinge terminal has a stub");
                    assert!(
                        point_segment_distance(stub, a, b) < 1e-9,
                        "stub off the edge"
                    );
                    let d = (b - a).normalize().perp_dot(io.at - a);
                    assert!((d - inset).abs() < 1e-9, "face {}: inset {d}", t.face);
                }
                assert!((term.arrive.at - term.depart.at).length() > 1.0);
            }
        }
        assert!(wide > 0, "the cube's flat diagonals are half hinges");
    }
}
