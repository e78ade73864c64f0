//! Spanning forest of the dual graph (faces = nodes, interior edges = arcs), built with
//! Kruskal over one of the paper's two heuristics. Low weight = kept as a hinge.

use crate::mesh::Mesh;

/// How the unfolder ranks edges to keep as hinges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Heuristic {
    /// Cut sharp folds first: hinges stay on flat edges, where half hinges fit.
    Dihedral,
    /// Cut short edges first: long hinges bend more and give fewer patches.
    Perimeter,
}

/// Weight per mesh edge (boundary edges get `f64::INFINITY`: never a hinge).
pub(crate) fn weights(mesh: &Mesh, h: Heuristic) -> Vec<f64> {
    let n = mesh.edges.len();
    let lens: Vec<f64> = (0..n).map(|e| mesh.edge_length(e)).collect();
    let (lmin, lmax) = (0..n)
        .filter(|&e| !mesh.is_boundary(e))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
            (a.min(lens[e]), b.max(lens[e]))
        });
    (0..n)
        .map(|e| {
            if mesh.is_boundary(e) {
                return f64::INFINITY;
            }
            match h {
                // the normals' bend angle in [0, 1]: 0 flat, 1 folded back
                Heuristic::Dihedral => mesh.bend_angle(e) / std::f64::consts::PI,
                Heuristic::Perimeter => {
                    if lmax - lmin < 1e-12 {
                        -1.0
                    } else {
                        2.0 * (lmax - lens[e]) / (lmax - lmin) - 1.0
                    }
                }
            }
        })
        .collect()
}

/// Kruskal: returns for every edge whether it is in the spanning forest. Ties break on edge
/// index so the result is deterministic.
pub(crate) fn spanning_forest(mesh: &Mesh, w: &[f64]) -> Vec<bool> {
    let mut order: Vec<usize> = (0..mesh.edges.len())
        .filter(|&e| !mesh.is_boundary(e))
        .collect();
    order.sort_by(|&a, &b| w[a].total_cmp(&w[b]).then(a.cmp(&b)));
    let mut uf = UnionFind::new(mesh.faces.len());
    let mut in_tree = vec![false; mesh.edges.len()];
    for e in order {
        if let (f0, Some(f1)) = mesh.edges[e].faces
            && uf.union(f0, f1)
        {
            in_tree[e] = true;
        }
    }
    in_tree
}

pub(crate) struct UnionFind {
    parent: Vec<usize>,
    rank: Vec<u8>,
}

impl UnionFind {
    pub(crate) fn new(n: usize) -> Self {
        UnionFind {
            parent: (0..n).collect(),
            rank: vec![0; n],
        }
    }
    pub(crate) fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    pub(crate) fn union(&mut self, a: usize, b: usize) -> bool {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return false;
        }
        match self.rank[ra].cmp(&self.rank[rb]) {
            std::cmp::Ordering::Less => self.parent[ra] = rb,
            std::cmp::Ordering::Greater => self.parent[rb] = ra,
            std::cmp::Ordering::Equal => {
                self.parent[rb] = ra;
                self.rank[ra] += 1;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;

    fn faces_of_edge(mesh: &Mesh, e: usize) -> (usize, usize) {
        match mesh.edges[e].faces {
            (a, Some(b)) => (a, b),
            _ => unreachable!("interior edge"),
        }
    }

    /// Tree edges on the path between faces `a` and `b` of the forest (None: not connected).
    fn tree_path(mesh: &Mesh, in_tree: &[bool], a: usize, b: usize) -> Option<Vec<usize>> {
        let mut via = vec![None; mesh.faces.len()];
        let mut seen = vec![false; mesh.faces.len()];
        let mut queue = std::collections::VecDeque::from([a]);
        seen[a] = true;
        while let Some(f) = queue.pop_front() {
            for &e in &mesh.face_edges[f] {
                if !in_tree[e] {
                    continue;
                }
                let (x, y) = faces_of_edge(mesh, e);
                let g = if x == f { y } else { x };
                if !seen[g] {
                    seen[g] = true;
                    via[g] = Some((f, e));
                    queue.push_back(g);
                }
            }
        }
        if !seen[b] {
            return None;
        }
        let mut path = Vec::new();
        let mut f = b;
        while let Some((p, e)) = via[f] {
            path.push(e);
            f = p;
        }
        Some(path)
    }

    /// Dihedral ranks edges by bend (flat first), perimeter by length (longest first), both
    /// onto the documented ranges; boundary edges are never hinges.
    #[test]
    fn weights_rank_edges_as_documented() {
        for mesh in [testmesh::star(20.0, 15.0), testmesh::tube(15.0, 40.0, 7, 3)] {
            let interior: Vec<usize> = (0..mesh.edges.len())
                .filter(|&e| !mesh.is_boundary(e))
                .collect();
            let d = weights(&mesh, Heuristic::Dihedral);
            let p = weights(&mesh, Heuristic::Perimeter);
            for e in 0..mesh.edges.len() {
                if mesh.is_boundary(e) {
                    assert_eq!(d[e], f64::INFINITY);
                    assert_eq!(p[e], f64::INFINITY);
                } else {
                    assert!((0.0..=1.0).contains(&d[e]));
                    assert!((-1.0 - 1e-12..=1.0 + 1e-12).contains(&p[e]));
                }
            }
            for &a in &interior {
                for &b in &interior {
                    if mesh.bend_angle(a) < mesh.bend_angle(b) - 1e-12 {
                        assert!(d[a] < d[b], "sharper edge {b} ranks after flatter {a}");
                    }
                    if mesh.edge_length(a) > mesh.edge_length(b) + 1e-12 {
                        assert!(p[a] < p[b], "longer edge {a} ranks before shorter {b}");
                    }
                }
            }
            let lo = interior.iter().map(|&e| p[e]).fold(f64::INFINITY, f64::min);
            let hi = interior
                .iter()
                .map(|&e| p[e])
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((lo + 1.0).abs() < 1e-12 && (hi - 1.0).abs() < 1e-12);
        }
    }

    /// Kruskal gives a minimum spanning forest: one tree per connected piece (faces − pieces
    /// edges, no boundary edge) and the cycle property — every edge left out weighs at least
    /// as much as each tree edge on the path it would close.
    #[test]
    fn spanning_forest_is_minimal() {
        let two = testmesh::twice(testmesh::icosahedron_table(30.0), 100.0);
        for (mesh, pieces) in [
            (testmesh::star(20.0, 15.0), 1),
            (testmesh::tube(15.0, 40.0, 7, 3), 1),
            (two, 2),
        ] {
            for h in [Heuristic::Dihedral, Heuristic::Perimeter] {
                let w = weights(&mesh, h);
                let t = spanning_forest(&mesh, &w);
                let count = t.iter().filter(|&&x| x).count();
                assert_eq!(count, mesh.faces.len() - pieces, "{h:?}");
                for e in 0..mesh.edges.len() {
                    if mesh.is_boundary(e) {
                        assert!(!t[e]);
                        continue;
                    }
                    if t[e] {
                        continue;
                    }
                    let (a, b) = faces_of_edge(&mesh, e);
                    let path = tree_path(&mesh, &t, a, b).expect("a spanning forest");
                    assert!(!path.is_empty());
                    for g in path {
                        assert!(w[g] <= w[e], "{h:?}: tree edge {g} heavier than cut {e}");
                    }
                }
                assert_eq!(spanning_forest(&mesh, &w), t, "deterministic");
            }
        }
    }

    /// Ties break on the edge index: with equal weights the first edges are kept.
    #[test]
    fn ties_keep_the_lower_edge() {
        let mesh = testmesh::cube(40.0);
        let w = vec![0.0; mesh.edges.len()];
        let t = spanning_forest(&mesh, &w);
        // Kruskal over edges in index order: an edge is skipped only when it closes a cycle
        let mut uf = UnionFind::new(mesh.faces.len());
        for (e, &kept) in t.iter().enumerate() {
            let (a, b) = faces_of_edge(&mesh, e);
            assert_eq!(kept, uf.union(a, b), "edge {e}");
        }
        assert!(t[0]);
    }
}
