//! Feeds: where the chain is cut into controller outputs (`--outputs`). Each output is a
//! segment of the chain with its own 1×4 header on the face where the segment starts; power
//! still crosses every hinge (one VCC and one GND net per patch board), only the data line
//! is cut.
//!
//! A segment is a subtree of a patch's hinge tree: the chain is the depth-first contour walk
//! of the tree, so a subtree is one stretch of it that leaves and re-enters through one hinge.
//! Cutting that hinge's data line and putting a header on the subtree's top face makes the
//! stretch a chain of its own that starts and ends at that header (DIN in, the last LED's DOUT
//! back on the header's DOUT pin, as on the patch's own connector), and the rest of the walk
//! closes over the gap. Choosing the cuts is the min–max partition of a weighted tree into
//! `n` connected parts: for a bound `T`, the fewest parts whose loads stay within `T` come
//! from a leaves-up pass that cuts a face's heaviest child subtrees until the face's load is
//! within `T` (optimal for trees); a bisection over `T` finds the smallest bound that needs
//! at most `n` parts.

use std::collections::BTreeSet;

use crate::unfold::{Patch, Sheet};

/// One controller output: its channel (0-based, in chain order), the patch board it is on,
/// the face of its header and the hinge whose data line was cut above it (None: the patch's
/// own connector face, the root).
#[derive(Clone, Debug, PartialEq)]
pub struct Feed {
    pub channel: usize,
    pub patch: usize,
    pub face: usize,
    pub cut: Option<usize>,
}

/// Every output of a design, in chain order (channel = index), and whether they were asked
/// for (`--outputs`): with one implicit output per patch the patches' headers are cabled
/// DOUT → DIN into one chain as before; explicit outputs each go to a controller output.
#[derive(Clone, Debug, PartialEq)]
pub struct Feeds {
    pub feeds: Vec<Feed>,
    pub explicit: bool,
}

impl Feeds {
    /// One output per patch at its root: the design without `--outputs`.
    pub fn per_patch(sheet: &Sheet) -> Feeds {
        Feeds {
            feeds: (sheet.patches.iter().enumerate())
                .map(|(pi, p)| Feed {
                    channel: pi,
                    patch: pi,
                    face: p.root,
                    cut: None,
                })
                .collect(),
            explicit: false,
        }
    }

    /// The hinges (mesh edges) whose data line is cut.
    pub fn cuts(&self) -> BTreeSet<usize> {
        self.feeds.iter().filter_map(|f| f.cut).collect()
    }

    /// The output each mesh face's LEDs are on: a header's face starts its output's subtree,
    /// every other face is on its parent's.
    pub fn owners(&self, sheet: &Sheet) -> Vec<usize> {
        let mut owner = vec![0usize; sheet.face_at.len()];
        for p in &sheet.patches {
            // faces in DFS pre-order: a parent's owner is known before its children's
            for f in &p.faces {
                owner[f.face] = match self.at_face(f.face) {
                    Some(x) => x.channel,
                    None => (p.hinges.iter())
                        .find(|h| h.child == f.face)
                        .map_or(0, |h| owner[h.parent]),
                };
            }
        }
        owner
    }

    /// The output whose header is on face `f`.
    pub fn at_face(&self, f: usize) -> Option<&Feed> {
        self.feeds.iter().find(|x| x.face == f)
    }
}

/// Why the outputs cannot be laid out.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FeedError {
    #[error(
        "--outputs {asked}: the design has {patches} patch boards and each needs an output of its own; ask for at least {patches}"
    )]
    FewerThanPatches { asked: usize, patches: usize },
    #[error(
        "--outputs {asked}: only {possible} faces can take a header of their own (a face needs room for the 1x4 header and a hinge above it); ask for at most {possible}"
    )]
    TooMany { asked: usize, possible: usize },
    #[error(
        "--outputs auto: no number of outputs up to {tried} meets {goal}: the {limit} binds (with {tried} outputs the object reaches {best:.2} of full white and {fps:.0} frames/s)"
    )]
    Unreachable {
        goal: String,
        limit: String,
        tried: usize,
        best: f64,
        fps: f64,
    },
}

/// Cuts the design's chain into `n` outputs balanced by `weight` (per mesh face, e.g. its
/// LEDs' current or its area), each patch getting at least one and the rest shared by the
/// patches' weights. `eligible(face)` says whether a face can take a header.
pub(crate) fn choose(
    sheet: &Sheet,
    n: usize,
    weight: &[f64],
    eligible: &dyn Fn(usize) -> bool,
) -> Result<Feeds, FeedError> {
    let np = sheet.patches.len();
    if n < np {
        return Err(FeedError::FewerThanPatches {
            asked: n,
            patches: np,
        });
    }
    let room: Vec<usize> = (sheet.patches.iter())
        .map(|p| {
            1 + p
                .faces
                .iter()
                .filter(|f| f.face != p.root && eligible(f.face))
                .count()
        })
        .collect();
    let possible: usize = room.iter().sum();
    if n > possible {
        return Err(FeedError::TooMany { asked: n, possible });
    }
    let load: Vec<f64> = (sheet.patches.iter())
        .map(|p| p.faces.iter().map(|f| weight[f.face]).sum())
        .collect();
    let share = share_out(n, &load, &room);
    let mut feeds = Vec::new();
    for (pi, p) in sheet.patches.iter().enumerate() {
        let cuts = partition(p, share[pi], weight, eligible);
        // channels in chain order: the walk meets a segment's top face in the patch's DFS order
        for f in &p.faces {
            let cut = if f.face == p.root {
                None
            } else if cuts.contains(&f.face) {
                f.parent_edge
            } else {
                continue;
            };
            feeds.push(Feed {
                channel: feeds.len(),
                patch: pi,
                face: f.face,
                cut,
            });
        }
    }
    Ok(Feeds {
        feeds,
        explicit: true,
    })
}

/// `n` outputs over the patches: one each, then one at a time to the patch whose load per
/// output is largest (ties to the lower patch) while it has room.
fn share_out(n: usize, load: &[f64], room: &[usize]) -> Vec<usize> {
    let mut share = vec![1usize; load.len()];
    for _ in load.len()..n {
        let best = (0..load.len())
            .filter(|&p| share[p] < room[p])
            .max_by(|&a, &b| {
                (load[a] / share[a] as f64)
                    .total_cmp(&(load[b] / share[b] as f64))
                    .then(b.cmp(&a))
            });
        if let Some(p) = best {
            share[p] += 1;
        }
    }
    share
}

/// The faces of patch `p` that start a segment of their own (besides the root) when it is cut
/// into at most `n` subtrees with the largest load as small as the bisection finds.
fn partition(
    p: &Patch,
    n: usize,
    weight: &[f64],
    eligible: &dyn Fn(usize) -> bool,
) -> BTreeSet<usize> {
    if n <= 1 {
        return BTreeSet::new();
    }
    let total: f64 = p.faces.iter().map(|f| weight[f.face]).sum();
    let (mut lo, mut hi) = (0.0f64, total);
    let mut best = greedy_cuts(p, hi, weight, eligible).unwrap_or_default();
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        match greedy_cuts(p, mid, weight, eligible) {
            Some(c) if c.len() < n => {
                hi = mid;
                best = c;
            }
            _ => lo = mid,
        }
    }
    // the bound left room for fewer cuts than outputs asked (a light tree): spend the rest
    // on the heaviest segments' heaviest eligible subtrees, one bisection step at a time
    let mut t = hi;
    while best.len() + 1 < n && t > 0.0 {
        t *= 0.97;
        if let Some(c) = greedy_cuts(p, t, weight, eligible)
            && c.len() < n
        {
            best = c;
        }
        if t < 1e-12 * total.max(1e-300) {
            break;
        }
    }
    // weights too uneven for the bound to part them further (zero-load faces): the remaining
    // outputs start at eligible faces in the walk's order
    for f in &p.faces {
        if best.len() + 1 >= n {
            break;
        }
        if f.face != p.root && eligible(f.face) {
            best.insert(f.face);
        }
    }
    best
}

/// The fewest cuts that keep every segment's load within `bound`: faces deepest first, a
/// face's load is its own plus its children's kept loads; while over the bound, its heaviest
/// child subtree whose top face can take a header is cut off. None when some face cannot get
/// within the bound.
fn greedy_cuts(
    p: &Patch,
    bound: f64,
    weight: &[f64],
    eligible: &dyn Fn(usize) -> bool,
) -> Option<BTreeSet<usize>> {
    let index = p.face_index();
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); p.faces.len()];
    for h in &p.hinges {
        children[index[&h.parent]].push(index[&h.child]);
    }
    let mut kept = vec![0.0f64; p.faces.len()];
    let mut cuts = BTreeSet::new();
    // DFS pre-order reversed: every child before its parent
    for i in (0..p.faces.len()).rev() {
        let f = p.faces[i].face;
        let mut subs: Vec<(f64, usize)> = (children[i].iter()).map(|&c| (kept[c], c)).collect();
        let mut load = weight[f] + subs.iter().map(|s| s.0).sum::<f64>();
        subs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        for (w, c) in subs {
            if load <= bound {
                break;
            }
            if eligible(p.faces[c].face) {
                load -= w;
                cuts.insert(p.faces[c].face);
            }
        }
        if load > bound {
            return None;
        }
        kept[i] = load;
    }
    Some(cuts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unfold::{UnfoldOptions, unfold};

    fn sheet_of(mesh: &crate::mesh::Mesh) -> Sheet {
        unfold(
            mesh,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap()
        .0
    }

    /// The loads of each segment: the faces below each header up to the next cut.
    fn segment_loads(sheet: &Sheet, feeds: &Feeds, weight: &[f64]) -> Vec<f64> {
        let owner = feeds.owners(sheet);
        let mut loads = vec![0.0; feeds.feeds.len()];
        for (f, &o) in owner.iter().enumerate() {
            loads[o] += weight[f];
        }
        loads
    }

    /// On the icosahedron with equal weights, 1..=5 outputs: exactly that many, channels in
    /// the walk's order, the largest segment no more than twice the mean (the bound the
    /// min-max partition of a tree of unit loads and degree ≤ 3 gives), and each cut is the
    /// parent hinge of its face.
    #[test]
    fn outputs_are_balanced_subtrees_in_chain_order() {
        let mesh = crate::testmesh::icosahedron(60.0);
        let sheet = sheet_of(&mesh);
        let w = vec![1.0; mesh.faces.len()];
        for n in 1..=5 {
            let feeds = choose(&sheet, n, &w, &|_| true).unwrap();
            assert_eq!(feeds.feeds.len(), n);
            let p = &sheet.patches[0];
            let order: Vec<usize> = p.faces.iter().map(|f| f.face).collect();
            let pos: Vec<usize> = (feeds.feeds.iter())
                .map(|f| order.iter().position(|&x| x == f.face).unwrap())
                .collect();
            assert!(pos.windows(2).all(|w| w[0] < w[1]), "{pos:?}");
            assert_eq!(feeds.feeds[0].face, p.root);
            for f in &feeds.feeds[1..] {
                let h = p.hinges.iter().find(|h| h.child == f.face).unwrap();
                assert_eq!(f.cut, Some(h.edge));
            }
            let loads = segment_loads(&sheet, &feeds, &w);
            let mean = 20.0 / n as f64;
            let max = loads.iter().cloned().fold(0.0, f64::max);
            assert!(max <= 2.0 * mean + 1.0, "n {n}: {loads:?}");
            assert_eq!(loads.iter().sum::<f64>(), 20.0);
        }
    }

    /// Faces that cannot take a header are never a segment's top; asking for more outputs
    /// than faces that can, or fewer than patches, is refused with the number that works.
    #[test]
    fn only_eligible_faces_take_headers() {
        let mesh = crate::testmesh::icosahedron(60.0);
        let sheet = sheet_of(&mesh);
        let w = vec![1.0; mesh.faces.len()];
        let even = |f: usize| f.is_multiple_of(2);
        let feeds = choose(&sheet, 4, &w, &even).unwrap();
        for f in &feeds.feeds[1..] {
            assert!(even(f.face));
        }
        let root = sheet.patches[0].root;
        let room = 1 + (0..20).filter(|&f| f != root && even(f)).count();
        assert_eq!(
            choose(&sheet, room + 1, &w, &even),
            Err(FeedError::TooMany {
                asked: room + 1,
                possible: room
            })
        );
        assert_eq!(
            choose(&sheet, 0, &w, &even),
            Err(FeedError::FewerThanPatches {
                asked: 0,
                patches: 1
            })
        );
    }
}
