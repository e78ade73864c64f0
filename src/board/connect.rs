//! Connectivity of a board's copper as written, fills included: which items of each net
//! touch, counted the way KiCad's connectivity counts them, so a net left in two pieces is
//! found before the board is written rather than by `kicad-cli pcb drc` ("Missing
//! connection between items") after it.
//!
//! Two items of one net join, on a copper layer both are on, as KiCad 9's `CN_VISITOR`
//! joins them: pads, vias and tracks when their shapes touch (a track crossing a pour
//! mid-segment joins it); two fills when a vertex of one lies inside the other. The shapes
//! are the fill's own ([`crate::fill::knockout::copper_pieces`]) without clearance: exact
//! for pads, segments and vias, circumscribed within the fill's error for arcs, whose chords
//! of one track are one item.

use std::collections::{BTreeMap, HashMap};

use glam::DVec2;
use rayon::prelude::*;

use super::Board;
use crate::fill::knockout::{self, CopperPiece, Layers};
use crate::geom::Aabb;
use crate::unfold::tree::UnionFind;

/// Two shapes closer than this touch (mm): the writer's 1 nm grid and the fill's rounding
/// leave gaps of a few nm on copper that is drawn to meet.
const TOUCH: f64 = 1e-5;

/// Side of the grid cells the search runs on (mm): near the size of a pad.
const CELL: f64 = 1.0;

/// A net of a board found in more than one piece of copper.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SplitNet {
    pub net: String,
    /// Pieces of copper the net is in (2 or more).
    pub pieces: usize,
    /// A point of copper in the smallest piece (sheet coordinates, mm).
    pub at: DVec2,
}

/// What the check looked at.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Connectivity {
    /// Nets with two or more items.
    pub nets: usize,
    /// Items: pads, vias, tracks and fill polygons.
    pub items: usize,
    /// The nets in more than one piece, by name.
    pub split: Vec<SplitNet>,
}

/// A piece of copper of the check: a pad, a via, a segment of a track, or a fill polygon.
struct Item {
    layers: Layers,
    net: String,
    shape: Shape,
    bbox: Aabb,
}

enum Shape {
    /// A pad, a via or a track segment (an arc: one chord): a convex core grown by a radius.
    Copper(CopperPiece),
    /// A fill polygon (one ring, holes bridged in by the fracture).
    Fill(usize),
}

/// The connectivity of `b`'s copper (see the module doc).
pub(crate) fn check(b: &Board, max_error: f64) -> Connectivity {
    let sag = max_error / 2.0;
    let mut items = Vec::new();
    for mut p in knockout::copper_pieces(b, sag) {
        // the distance tests take polygons counter-clockwise
        if p.core.len() >= 3 && crate::geom::signed_area(&p.core) < 0.0 {
            p.core.reverse();
        }
        let bbox = grown_box(&p.core, p.radius);
        items.push(Item {
            layers: p.layers,
            net: p.net.clone(),
            shape: Shape::Copper(p),
            bbox,
        });
    }
    let rings: Vec<(&super::Zone, &Vec<DVec2>)> = (b.zones.iter().zip(&b.zone_fills))
        .flat_map(|(z, f)| f.polygons.iter().map(move |p| (z, p)))
        .filter(|(_, p)| p.len() >= 3)
        .collect();
    let fills: Vec<FillIndex> = rings.par_iter().map(|(_, p)| FillIndex::new(p)).collect();
    for (k, (z, poly)) in rings.iter().enumerate() {
        items.push(Item {
            layers: Layers::of(z.layer),
            net: z.net.clone(),
            shape: Shape::Fill(k),
            bbox: Aabb::of(poly),
        });
    }
    let mut uf = UnionFind::new(items.len());
    // the chords of one track are one piece
    let mut first_of_track: BTreeMap<usize, usize> = BTreeMap::new();
    for (i, it) in items.iter().enumerate() {
        if let Shape::Copper(CopperPiece { track: Some(t), .. }) = it.shape {
            let f = *first_of_track.entry(t).or_insert(i);
            uf.union(f, i);
        }
    }
    let joins: Vec<(usize, usize)> = (candidate_pairs(&items).into_par_iter())
        .filter(|&(i, j)| {
            let (a, b) = (&items[i], &items[j]);
            !a.net.is_empty()
                && a.net == b.net
                && shares_layer(a.layers, b.layers)
                && joined(a, b, &fills)
        })
        .collect();
    for (i, j) in joins {
        uf.union(i, j);
    }
    // pieces per net: root → (items, a point)
    let mut by_net: BTreeMap<&str, BTreeMap<usize, (usize, DVec2)>> = BTreeMap::new();
    for (i, it) in items.iter().enumerate() {
        if it.net.is_empty() {
            continue;
        }
        let r = uf.find(i);
        let e = (by_net.entry(&it.net).or_default())
            .entry(r)
            .or_insert((0, it.bbox.min.lerp(it.bbox.max, 0.5)));
        e.0 += 1;
    }
    let mut out = Connectivity {
        items: items.len(),
        ..Connectivity::default()
    };
    for (net, pieces) in &by_net {
        if pieces.values().map(|p| p.0).sum::<usize>() < 2 {
            continue;
        }
        out.nets += 1;
        if pieces.len() > 1 {
            let smallest = (pieces.values())
                .min_by(|a, b| a.0.cmp(&b.0).then(a.1.x.total_cmp(&b.1.x)))
                .map_or(DVec2::ZERO, |p| p.1);
            out.split.push(SplitNet {
                net: net.to_string(),
                pieces: pieces.len(),
                at: smallest,
            });
        }
    }
    out
}

fn grown_box(core: &[DVec2], r: f64) -> Aabb {
    let b = Aabb::of(core);
    Aabb {
        min: b.min - DVec2::splat(r),
        max: b.max + DVec2::splat(r),
    }
}

fn shares_layer(a: Layers, b: Layers) -> bool {
    (a.front && b.front) || (a.back && b.back)
}

/// Whether two items of one net on a common layer join (see the module doc).
fn joined(a: &Item, b: &Item, fills: &[FillIndex]) -> bool {
    match (&a.shape, &b.shape) {
        (Shape::Fill(f), Shape::Fill(g)) => {
            let (f, g) = (&fills[*f], &fills[*g]);
            (f.ring.iter()).any(|&p| b.bbox.near(&point_box(p), 0.0) && g.contains(p))
                || (g.ring.iter()).any(|&p| a.bbox.near(&point_box(p), 0.0) && f.contains(p))
        }
        (Shape::Fill(f), Shape::Copper(p)) | (Shape::Copper(p), Shape::Fill(f)) => {
            fills[*f].overlaps(&p.core, p.radius)
        }
        (Shape::Copper(p), Shape::Copper(q)) => p.gap(q) <= TOUCH,
    }
}

fn point_box(p: DVec2) -> Aabb {
    Aabb { min: p, max: p }
}

/// Pairs of items whose boxes overlap, each once, in a deterministic order.
fn candidate_pairs(items: &[Item]) -> Vec<(usize, usize)> {
    let cell = |p: DVec2| ((p.x / CELL).floor() as i64, (p.y / CELL).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, it) in items.iter().enumerate() {
        if matches!(it.shape, Shape::Fill(_)) {
            continue;
        }
        let (lo, hi) = (cell(it.bbox.min), cell(it.bbox.max));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                grid.entry((x, y)).or_default().push(i);
            }
        }
    }
    let mut out = Vec::new();
    for (&c, list) in &grid {
        for (k, &i) in list.iter().enumerate() {
            for &j in &list[k + 1..] {
                let (a, b) = (&items[i].bbox, &items[j].bbox);
                if !a.near(b, TOUCH) {
                    continue;
                }
                // counted in the one cell holding the low corner of the boxes' overlap
                // (boxes only within TOUCH of each other: clamped into both)
                let low = DVec2::new(
                    a.min.x.max(b.min.x).min(a.max.x.min(b.max.x)),
                    a.min.y.max(b.min.y).min(a.max.y.min(b.max.y)),
                );
                if cell(low) == c {
                    out.push((i, j));
                }
            }
        }
    }
    // fills against the items and the fills their boxes meet (a fill is large: one box
    // test each)
    for (i, it) in items.iter().enumerate() {
        if !matches!(it.shape, Shape::Fill(_)) {
            continue;
        }
        for (j, o) in items.iter().enumerate() {
            let other_fill = matches!(o.shape, Shape::Fill(_));
            if (!other_fill || j < i) && it.net == o.net && it.bbox.near(&o.bbox, 0.0) {
                out.push((j.min(i), j.max(i)));
            }
        }
    }
    out.sort_unstable();
    out
}

/// A fill polygon with its edges by grid cell and by row, for the queries of [`joined`].
struct FillIndex {
    ring: Vec<DVec2>,
    cells: HashMap<(i64, i64), Vec<u32>>,
    rows: HashMap<i64, Vec<u32>>,
}

impl FillIndex {
    fn new(ring: &[DVec2]) -> FillIndex {
        let mut cells: HashMap<(i64, i64), Vec<u32>> = HashMap::new();
        let mut rows: HashMap<i64, Vec<u32>> = HashMap::new();
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let lo = Self::cell(a.min(b));
            let hi = Self::cell(a.max(b));
            for x in lo.0..=hi.0 {
                for y in lo.1..=hi.1 {
                    cells.entry((x, y)).or_default().push(i as u32);
                }
            }
            for y in lo.1..=hi.1 {
                rows.entry(y).or_default().push(i as u32);
            }
        }
        FillIndex {
            ring: ring.to_vec(),
            cells,
            rows,
        }
    }

    fn cell(p: DVec2) -> (i64, i64) {
        ((p.x / CELL).floor() as i64, (p.y / CELL).floor() as i64)
    }

    fn edge(&self, i: u32) -> (DVec2, DVec2) {
        let i = i as usize;
        (self.ring[i], self.ring[(i + 1) % self.ring.len()])
    }

    /// Whether the convex `core` grown by `r` overlaps the polygon: an edge within `r` of
    /// the core, or the core inside.
    fn overlaps(&self, core: &[DVec2], r: f64) -> bool {
        let b = grown_box(core, r + TOUCH);
        let (lo, hi) = (Self::cell(b.min), Self::cell(b.max));
        for x in lo.0..=hi.0 {
            for y in lo.1..=hi.1 {
                for &e in self.cells.get(&(x, y)).map_or(&[][..], Vec::as_slice) {
                    let (a, c) = self.edge(e);
                    if knockout::core_distance(core, &[a, c]) <= r + TOUCH {
                        return true;
                    }
                }
            }
        }
        self.contains(core[0])
    }

    /// Even–odd test of `p` against the ring, over the edges of its row.
    fn contains(&self, p: DVec2) -> bool {
        let row = Self::cell(p).1;
        let mut inside = false;
        for &e in self.rows.get(&row).map_or(&[][..], Vec::as_slice) {
            let (a, b) = self.edge(e);
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if x > p.x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::board::{CopperLayer, Track, Via, Zone, ZoneFill};
    use crate::path::ArcPath;

    fn via(x: f64, y: f64) -> Via {
        Via {
            at: DVec2::new(x, y),
            size: 0.8,
            drill: 0.4,
            net: "GND".into(),
        }
    }

    fn track(a: DVec2, b: DVec2) -> Track {
        let mut path = ArcPath::new(a);
        path.line(b);
        Track {
            layer: CopperLayer::B,
            width: 0.2,
            net: "GND".into(),
            path,
        }
    }

    fn square(lo: f64, hi: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(lo, lo),
            DVec2::new(hi, lo),
            DVec2::new(hi, hi),
            DVec2::new(lo, hi),
        ]
    }

    fn with_fill(b: &mut Board, ring: Vec<DVec2>) {
        b.zones.push(Zone {
            layer: CopperLayer::B,
            net: "GND".into(),
            outline: ring.clone(),
            priority: 0,
        });
        b.zone_fills.push(ZoneFill {
            polygons: vec![ring],
        });
    }

    #[test]
    fn a_track_joins_two_vias_and_without_it_they_are_apart() {
        let mut b = Board {
            vias: vec![via(0.0, 0.0), via(10.0, 0.0)],
            ..Board::default()
        };
        let apart = check(&b, 0.005);
        assert_eq!(apart.split.len(), 1);
        assert_eq!(
            (apart.split[0].net.as_str(), apart.split[0].pieces),
            ("GND", 2)
        );
        b.tracks.push(track(DVec2::ZERO, DVec2::new(10.0, 0.0)));
        let joined = check(&b, 0.005);
        assert_eq!(joined.split, vec![]);
        assert_eq!((joined.nets, joined.items), (1, 3));
    }

    #[test]
    fn a_fill_joins_the_vias_it_covers() {
        let mut b = Board {
            vias: vec![via(1.0, 1.0), via(9.0, 9.0)],
            ..Board::default()
        };
        with_fill(&mut b, square(0.0, 10.0));
        assert_eq!(check(&b, 0.005).split, vec![]);
    }

    /// As KiCad 9 counts it: a track that crosses a pour joins it, ends outside or not.
    #[test]
    fn a_track_crossing_a_fill_joins_it() {
        let mut b = Board {
            vias: vec![via(-5.0, 5.0), via(15.0, 5.0), via(5.0, 8.0)],
            ..Board::default()
        };
        with_fill(&mut b, square(2.0, 8.5));
        assert_eq!(check(&b, 0.005).split[0].pieces, 3);
        b.tracks
            .push(track(DVec2::new(-5.0, 5.0), DVec2::new(15.0, 5.0)));
        assert_eq!(check(&b, 0.005).split, vec![]);
    }

    /// Two pours of one net join where one's vertex lies inside the other, and only then.
    #[test]
    fn overlapping_fills_join_and_apart_they_do_not() {
        let mut b = Board {
            vias: vec![via(1.0, 1.0), via(9.0, 9.0)],
            ..Board::default()
        };
        with_fill(&mut b, square(0.0, 5.0));
        with_fill(&mut b, square(6.0, 10.0));
        assert_eq!(check(&b, 0.005).split.len(), 1);
        b.zone_fills[1].polygons[0] = square(4.0, 10.0);
        assert_eq!(check(&b, 0.005).split, vec![]);
    }

    /// A fill polygon with a hole bridged in: a via in the hole is not on the fill.
    #[test]
    fn a_via_in_a_fills_hole_is_not_on_it() {
        let mut b = Board {
            vias: vec![via(1.0, 1.0), via(5.0, 5.0)],
            ..Board::default()
        };
        // outer 0..10 with a 3..7 hole, joined by a zero-width cut along y = 3 from x = 0
        let ring = vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(0.0, 10.0),
            DVec2::new(0.0, 3.0),
            DVec2::new(3.0, 3.0),
            DVec2::new(3.0, 7.0),
            DVec2::new(7.0, 7.0),
            DVec2::new(7.0, 3.0),
            DVec2::new(3.0, 3.0),
            DVec2::new(0.0, 3.0),
        ];
        with_fill(&mut b, ring);
        let c = check(&b, 0.005);
        assert_eq!(c.split.len(), 1, "{c:?}");
        assert!(c.split[0].at.distance(DVec2::new(5.0, 5.0)) < 1e-9);
    }
}
