//! The nodal solve of one rail of a patch's power network. The network is a tree — one node
//! per face, joined through the hinges the way the faces are — with some nodes tied through
//! a resistance to a source at a fixed voltage (the headers' supply pins) and a current
//! injected at every node (its LEDs' load, negative on VCC, positive on GND). Kirchhoff's
//! current law at every node gives `G·v = b` with `G` the tree's weighted Laplacian plus the
//! source conductances: symmetric positive definite once a patch has a source. On a tree,
//! Gaussian elimination from the leaves up makes no fill-in, so the exact solution costs one
//! pass up and one down — O(n), no matrix, no dependency (a sparse-LU or conjugate-gradient
//! crate would solve the same few thousand unknowns with more code and a tolerance).

/// One node of the tree, in an order where every node comes after its parent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeIn {
    /// Index of the parent node (None for the root; earlier in the list otherwise).
    pub parent: Option<usize>,
    /// Conductance to the parent, S.
    pub g_parent: f64,
    /// Conductance to the fixed source, S (0 when the node has no feed).
    pub g_source: f64,
    /// Current injected into the node, A (a load drawing current is negative).
    pub inject: f64,
}

/// The solved rail: each node's voltage, the current from each node's parent into it, and
/// the current from the source into each node.
#[derive(Clone, Debug, PartialEq)]
pub struct Solved {
    pub v: Vec<f64>,
    pub from_parent: Vec<f64>,
    pub from_source: Vec<f64>,
}

/// Solves the rail with every source at `v_source`. None when some part of the tree has no
/// source (the system is singular there).
pub fn solve(nodes: &[NodeIn], v_source: f64) -> Option<Solved> {
    let n = nodes.len();
    let mut d = vec![0.0f64; n];
    let mut b = vec![0.0f64; n];
    for (i, x) in nodes.iter().enumerate() {
        d[i] += x.g_source;
        b[i] += x.g_source * v_source + x.inject;
        if let Some(p) = x.parent {
            d[i] += x.g_parent;
            d[p] += x.g_parent;
        }
    }
    let diag = d.clone();
    // leaves up: V_i = (b_i + g·V_p) / d_i folds into the parent's row (d_i > 0: a node
    // below the root keeps at least its conductance to the parent)
    for i in (0..n).rev() {
        if let Some(p) = nodes[i].parent {
            let g = nodes[i].g_parent;
            d[p] -= g * g / d[i];
            b[p] += g * b[i] / d[i];
        }
    }
    let mut v = vec![0.0f64; n];
    for i in 0..n {
        v[i] = match nodes[i].parent {
            // what is left of a root's row is zero when its tree has no source
            None if d[i] <= 1e-12 * diag[i] => return None,
            None => b[i] / d[i],
            Some(p) => (b[i] + nodes[i].g_parent * v[p]) / d[i],
        };
    }
    let from_parent = (0..n)
        .map(|i| {
            nodes[i]
                .parent
                .map_or(0.0, |p| nodes[i].g_parent * (v[p] - v[i]))
        })
        .collect();
    let from_source = (0..n)
        .map(|i| nodes[i].g_source * (v_source - v[i]))
        .collect();
    Some(Solved {
        v,
        from_parent,
        from_source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(parent: Option<usize>, r_parent: f64, r_source: Option<f64>, load: f64) -> NodeIn {
        NodeIn {
            parent,
            g_parent: 1.0 / r_parent,
            g_source: r_source.map_or(0.0, |r| 1.0 / r),
            inject: -load,
        }
    }

    /// A strip of three faces fed at the first, by hand: loads 1, 2, 3 A; the hinges 0.01 and
    /// 0.02 Ω, the feed 0.005 Ω. The second hinge carries 3 A, the first 5 A, the feed 6 A;
    /// v0 = 5 − 6·0.005 = 4.97, v1 = 4.97 − 5·0.01 = 4.92, v2 = 4.92 − 3·0.02 = 4.86.
    #[test]
    fn a_strip_fed_at_one_end_matches_the_hand_computation() {
        let nodes = [
            node(None, 1.0, Some(0.005), 1.0),
            node(Some(0), 0.01, None, 2.0),
            node(Some(1), 0.02, None, 3.0),
        ];
        let s = solve(&nodes, 5.0).unwrap();
        for (got, want) in s.v.iter().zip([4.97, 4.92, 4.86]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert!((s.from_parent[1] - 5.0).abs() < 1e-12);
        assert!((s.from_parent[2] - 3.0).abs() < 1e-12);
        assert!((s.from_source[0] - 6.0).abs() < 1e-12);
    }

    /// The same strip fed at both ends (0.005 Ω each): by superposition with the loads on
    /// the 0.005 + 0.01 + 0.02 + 0.005 = 0.04 Ω loop, the far feed supplies
    /// (1·0.005 + 2·0.015 + 3·0.035) / 0.04 = 3.5 A and the near one 2.5 A; the middle hinge
    /// carries 2.5 − 1 = 1.5 A toward the middle face and the last one 3 − 3.5 = −0.5 A.
    #[test]
    fn a_strip_fed_at_both_ends_shares_the_load_by_resistance() {
        let nodes = [
            node(None, 1.0, Some(0.005), 1.0),
            node(Some(0), 0.01, None, 2.0),
            node(Some(1), 0.02, Some(0.005), 3.0),
        ];
        let s = solve(&nodes, 5.0).unwrap();
        assert!((s.from_source[0] - 2.5).abs() < 1e-9, "{:?}", s.from_source);
        assert!((s.from_source[2] - 3.5).abs() < 1e-9);
        assert!((s.from_parent[1] - 1.5).abs() < 1e-9);
        assert!((s.from_parent[2] + 0.5).abs() < 1e-9);
        let fed: f64 = s.from_source.iter().sum();
        assert!((fed - 6.0).abs() < 1e-12);
    }

    /// A tree without a source has no solution.
    #[test]
    fn a_tree_without_a_source_is_refused() {
        let nodes = [node(None, 1.0, None, 1.0), node(Some(0), 0.01, None, 2.0)];
        assert_eq!(solve(&nodes, 5.0), None);
    }
}
