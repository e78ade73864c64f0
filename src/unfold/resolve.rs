//! One unfolding attempt's repair loop: lay out the spanning forest, find the pieces that
//! overlap, cut the most-shared tree edge of each conflicting pair (or shrink a cut edge a
//! little), and re-merge patches across cut edges while the layout stays clear. [`super`]
//! chooses the trees; this file makes one of them clear.

use super::*;

/// A laid-out component, its clearance pieces and the conflicting pairs among them.
pub(super) type Evaluated = (
    layout::Component,
    Vec<overlap::SheetPiece>,
    Vec<(usize, usize)>,
);

/// The state of one attempt: which edges are in the tree, how much each cut edge was
/// shrunk, the weights, and what the report counts.
pub(super) struct Work<'a> {
    pub(super) mesh: &'a Mesh,
    pub(super) opts: &'a UnfoldOptions,
    /// The run's design rules: the mill (gap between pieces), the board thickness and the
    /// outline tolerance (cut-edge pull-back at concave folds).
    pub(super) rules: &'a DesignRules,
    pub(super) in_tree: Vec<bool>,
    pub(super) extra: Vec<f64>,
    pub(super) weights: Vec<f64>,
    pub(super) stats: UnfoldStats,
}

impl Work<'_> {
    fn state(&self) -> layout::EdgeState<'_> {
        layout::EdgeState {
            mesh: self.mesh,
            spec: &self.opts.hinge,
            in_tree: &self.in_tree,
            extra: &self.extra,
            fab_margin: self.opts.fab_margin,
            rules: self.rules,
        }
    }

    /// Connected components of the forest, each sorted, in order of their smallest face.
    pub(super) fn components(&self) -> Vec<Vec<usize>> {
        let n = self.mesh.faces.len();
        let mut comp = vec![usize::MAX; n];
        let mut out = Vec::new();
        for s in 0..n {
            if comp[s] != usize::MAX {
                continue;
            }
            let id = out.len();
            let mut stack = vec![s];
            comp[s] = id;
            let mut members = Vec::new();
            while let Some(f) = stack.pop() {
                members.push(f);
                for &e in &self.mesh.face_edges[f] {
                    if !self.in_tree[e] {
                        continue;
                    }
                    if let (a, Some(b)) = self.mesh.edges[e].faces {
                        let g = if a == f { b } else { a };
                        if comp[g] == usize::MAX {
                            comp[g] = id;
                            stack.push(g);
                        }
                    }
                }
            }
            members.sort_unstable();
            out.push(members);
        }
        out
    }

    /// The connector face of a component: the user's choice, else the largest leaf of the
    /// hinge tree (a leaf has one hinge, so the connector's chain start and end meet only
    /// one sub-chain there — the reference also starts its traversal at a leaf).
    fn root_of(&self, faces: &[usize]) -> usize {
        if let Some(c) = self.opts.connector_face
            && faces.binary_search(&c).is_ok()
        {
            return c;
        }
        let degree = |f: usize| {
            self.mesh.face_edges[f]
                .iter()
                .filter(|&&e| self.in_tree[e])
                .count()
        };
        let min_deg = faces.iter().map(|&f| degree(f)).min().unwrap_or(0);
        let mut best = usize::MAX;
        for &f in faces {
            if degree(f) != min_deg {
                continue;
            }
            if best == usize::MAX || self.mesh.face_area(f) > self.mesh.face_area(best) + 1e-9 {
                best = f;
            }
        }
        best
    }

    /// Lays out a component and lists its clearance conflicts.
    pub(super) fn evaluate(&mut self, faces: &[usize]) -> Result<Evaluated, layout::LayoutProblem> {
        self.stats.layouts += 1;
        let root = self.root_of(faces);
        let st = self.state();
        let tr = layout::trims(&st, faces);
        let c = layout::place(&st, &tr, root)?;
        let pcs = overlap::pieces(&c, &self.opts.hinge);
        let conf = overlap::conflicts(&pcs, self.rules.mill, &c);
        Ok((c, pcs, conf))
    }

    /// Bumps the extra trim of cut edges shared by conflicting faces. True if anything moved.
    fn shrink(&mut self, pcs: &[overlap::SheetPiece], conf: &[(usize, usize)]) -> bool {
        let mut bumped = BTreeSet::new();
        for &(i, j) in conf {
            if let (overlap::Owner::Face(f), overlap::Owner::Face(g)) = (pcs[i].owner, pcs[j].owner)
            {
                for &e in &self.mesh.face_edges[f] {
                    let (a, b) = self.mesh.edges[e].faces;
                    let shared = (a == g || b == Some(g)) && !self.in_tree[e];
                    if shared && self.extra[e] + 0.1 <= self.opts.max_shrink + 1e-9 {
                        bumped.insert(e);
                    }
                }
            }
        }
        for &e in &bumped {
            self.extra[e] += 0.1;
            self.stats.shrink_steps += 1;
        }
        !bumped.is_empty()
    }

    /// Tree edge used by the most conflicting pairs' paths (ties: most cuttable weight).
    fn pick_cut(
        &self,
        c: &layout::Component,
        pcs: &[overlap::SheetPiece],
        conf: &[(usize, usize)],
    ) -> Option<usize> {
        let n = self.mesh.faces.len();
        let mut parent = vec![(usize::MAX, usize::MAX); n]; // (parent face, edge)
        let mut depth = vec![0usize; n];
        for h in &c.hinges {
            parent[h.child] = (h.parent, h.edge);
        }
        for f in &c.faces {
            depth[f.face] = f.depth;
        }
        let face_of = |o: overlap::Owner| match o {
            overlap::Owner::Face(f) => (f, None),
            overlap::Owner::Hinge(e, _, child) => (child, Some(e)),
        };
        let mut count = std::collections::BTreeMap::<usize, usize>::new();
        for &(i, j) in conf {
            let (mut a, ea) = face_of(pcs[i].owner);
            let (mut b, eb) = face_of(pcs[j].owner);
            let mut path = BTreeSet::new();
            path.extend(ea);
            path.extend(eb);
            while a != b {
                if depth[a] >= depth[b] {
                    let (p, e) = parent[a];
                    if p == usize::MAX {
                        break;
                    }
                    path.insert(e);
                    a = p;
                } else {
                    let (p, e) = parent[b];
                    if p == usize::MAX {
                        break;
                    }
                    path.insert(e);
                    b = p;
                }
            }
            for e in path {
                *count.entry(e).or_default() += 1;
            }
        }
        count
            .into_iter()
            .max_by(|a, b| {
                a.1.cmp(&b.1)
                    .then(self.weights[a.0].total_cmp(&self.weights[b.0]))
                    .then(b.0.cmp(&a.0))
            })
            .map(|(e, _)| e)
    }

    /// Whether a laid-out component fits `--max-board` in some rotation (always without it).
    fn fits(&self, c: &layout::Component) -> bool {
        match self.opts.max_board {
            Some(m) => fit::fit(&corners(&c.faces), m).is_some(),
            None => true,
        }
    }

    /// The hinge to cut in a component too large for `--max-board`: the one whose subtree
    /// (the side away from the root) fits and is largest by area, preferring a cut that
    /// leaves a remainder that fits too. Greedy "largest piece that fits" keeps the patch
    /// count low; the merge pass afterwards re-joins pieces that fit together. Fails when a
    /// single face fits no board.
    fn pick_split(&self, c: &layout::Component) -> Result<usize, UnfoldError> {
        let max = (self.opts.max_board).ok_or_else(|| {
            UnfoldError::Internal("a size cut was asked for without --max-board".into())
        })?;
        for f in &c.faces {
            if fit::fit(&f.trimmed, max).is_none() {
                let w = fit::fit(&f.trimmed, MaxBoard { w: 1e9, h: 1e9 })
                    .map_or(DVec2::ZERO, |x| x.size);
                return Err(UnfoldError::FaceTooLargeForBoard {
                    face: f.face,
                    w: w.x.max(w.y),
                    h: w.x.min(w.y),
                    max,
                });
            }
        }
        // subtree of every face: faces are in DFS order, so a face's subtree is the run of
        // deeper faces right after it
        let n = c.faces.len();
        let mut best: Option<(bool, f64, usize)> = None;
        for i in 1..n {
            let mut j = i + 1;
            while j < n && c.faces[j].depth > c.faces[i].depth {
                j += 1;
            }
            let sub = &c.faces[i..j];
            if fit::fit(&corners(sub), max).is_none() {
                continue;
            }
            let rest: Vec<PlacedFace> = c.faces[..i].iter().chain(&c.faces[j..]).cloned().collect();
            let rest_fits = fit::fit(&corners(&rest), max).is_some();
            let area: f64 = sub.iter().map(|f| self.mesh.face_area(f.face)).sum();
            let Some(e) = c.faces[i].parent_edge else {
                continue;
            };
            let key = (rest_fits, area, e);
            let better = match best {
                None => true,
                Some(b) => {
                    (key.0, key.1) > (b.0, b.1 + 1e-9)
                        || (key.0 == b.0 && (key.1 - b.1).abs() <= 1e-9 && key.2 < b.2)
                }
            };
            if better {
                best = Some(key);
            }
        }
        // every face fits (checked above), so a leaf's subtree always fits: a component of
        // two or more faces always has a cut
        best.map(|b| b.2).ok_or_else(|| {
            UnfoldError::Internal(format!(
                "no fitting subtree in a component of {n} faces for a {max} mm board"
            ))
        })
    }

    /// Shrinks then cuts until every component is clear.
    pub(super) fn resolve(&mut self) -> Result<(), UnfoldError> {
        for _round in 0..100_000 {
            let mut dirty = false;
            for faces in self.components() {
                let (c, pcs, conf) = match self.evaluate(&faces) {
                    Ok(x) => x,
                    Err(p) => return Err(self.incompatible(p)),
                };
                if conf.is_empty() {
                    if !self.fits(&c) {
                        dirty = true;
                        let e = self.pick_split(&c)?;
                        self.in_tree[e] = false;
                        self.stats.cuts += 1;
                        self.stats.size_cuts += 1;
                    }
                    continue;
                }
                dirty = true;
                if self.shrink(&pcs, &conf) {
                    continue;
                }
                match self.pick_cut(&c, &pcs, &conf) {
                    Some(e) => {
                        self.in_tree[e] = false;
                        self.stats.cuts += 1;
                    }
                    None => break,
                }
            }
            if !dirty {
                return Ok(());
            }
        }
        Ok(())
    }

    /// Tries to join components across cut edges, smallest first.
    pub(super) fn merge(&mut self) {
        loop {
            let comps = self.components();
            if comps.len() <= 1 {
                return;
            }
            let mut comp_of = vec![0usize; self.mesh.faces.len()];
            for (i, c) in comps.iter().enumerate() {
                for &f in c {
                    comp_of[f] = i;
                }
            }
            let mut order: Vec<usize> = (0..comps.len()).collect();
            order.sort_by_key(|&i| (comps[i].len(), comps[i][0]));
            let mut merged = false;
            'outer: for &ci in &order {
                let mut cands: Vec<(usize, usize)> = Vec::new(); // (other comp, edge)
                for &f in &comps[ci] {
                    for &e in &self.mesh.face_edges[f] {
                        if self.in_tree[e] {
                            continue;
                        }
                        if let (a, Some(b)) = self.mesh.edges[e].faces {
                            let g = if a == f { b } else { a };
                            if comp_of[g] != ci {
                                cands.push((comp_of[g], e));
                            }
                        }
                    }
                }
                cands.sort_by(|x, y| {
                    comps[x.0]
                        .len()
                        .cmp(&comps[y.0].len())
                        .then(self.weights[x.1].total_cmp(&self.weights[y.1]))
                        .then(x.1.cmp(&y.1))
                });
                cands.dedup();
                for (cj, e) in cands {
                    let saved = self.extra.clone();
                    self.in_tree[e] = true;
                    let mut faces: Vec<usize> =
                        comps[ci].iter().chain(&comps[cj]).copied().collect();
                    faces.sort_unstable();
                    let mut ok = false;
                    for _ in 0..12 {
                        match self.evaluate(&faces) {
                            Ok((c, pcs, conf)) => {
                                if conf.is_empty() {
                                    ok = self.fits(&c);
                                    break;
                                }
                                if !self.shrink(&pcs, &conf) {
                                    break;
                                }
                            }
                            Err(_) => break,
                        }
                    }
                    if ok {
                        self.stats.merges += 1;
                        merged = true;
                        break 'outer;
                    }
                    self.in_tree[e] = false;
                    self.extra = saved;
                }
            }
            if !merged {
                return;
            }
        }
    }

    pub(super) fn incompatible(&self, p: layout::LayoutProblem) -> UnfoldError {
        let scale = required_scale(self.mesh, &self.in_tree, self.opts, self.rules);
        match p {
            layout::LayoutProblem::FaceTooSmall { face } => {
                UnfoldError::FaceTooSmall { face, scale }
            }
            layout::LayoutProblem::NoOverlap { edge } => {
                let [v0, v1] = self.mesh.edges[edge].v;
                UnfoldError::HingeTooShort {
                    edge,
                    v0,
                    v1,
                    length: 0.0,
                    needed: bend::safe_length(self.mesh.bend_angle(edge).to_degrees()),
                    angle: self.mesh.bend_angle(edge).to_degrees(),
                    scale,
                }
            }
        }
    }
}
