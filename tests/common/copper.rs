//! The copper and outline of a written `.kicad_pcb` read back as geometry: track pieces,
//! vias, zone fills and the Edge.Cuts, all flattened to segments, and the smallest gaps
//! between them — what a test compares with the design rules the board was made with.
// a reader of the written board on the host: std's trigonometry is fine here (clippy.toml)
#![allow(clippy::disallowed_methods)]

use std::collections::BTreeMap;

use super::sx::{Sx, parse};

/// A straight piece of copper: a track segment, a piece of a flattened track arc, or a
/// via (a = b, on both layers).
#[derive(Clone, Debug)]
pub struct Stroke {
    pub a: [f64; 2],
    pub b: [f64; 2],
    pub width: f64,
    pub net: usize,
    /// "F.Cu", "B.Cu", or "*" for a via.
    pub layer: String,
}

/// One zone: its net, layer, clearance and minimum width as written, and its filled
/// polygons' edges.
#[derive(Clone, Debug)]
pub struct ZoneFill {
    pub net: usize,
    pub layer: String,
    pub clearance: f64,
    pub min_thickness: f64,
    pub edges: Vec<([f64; 2], [f64; 2])>,
}

pub struct Copper {
    pub strokes: Vec<Stroke>,
    pub zones: Vec<ZoneFill>,
    /// Edge.Cuts flattened to segments (arcs to 0.01 mm).
    pub edges: Vec<([f64; 2], [f64; 2])>,
    /// `(general (thickness …))`.
    pub thickness: f64,
}

fn xy(s: &Sx, name: &str) -> [f64; 2] {
    let c = s
        .child(name)
        .unwrap_or_else(|| panic!("no {name} in {s:?}"));
    [c.atom(1).parse().unwrap(), c.atom(2).parse().unwrap()]
}

fn num(s: &Sx, name: &str) -> f64 {
    s.child(name).unwrap().atom(1).parse().unwrap()
}

/// The three-point arc start → mid → end as a polyline whose chords stray at most `sag`.
pub fn flatten_arc(a: [f64; 2], m: [f64; 2], b: [f64; 2], sag: f64) -> Vec<[f64; 2]> {
    let (ax, ay, bx, by, cx, cy) = (a[0], a[1], m[0], m[1], b[0], b[1]);
    let d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
    if d.abs() < 1e-12 {
        return vec![a, b];
    }
    let sq = |x: f64, y: f64| x * x + y * y;
    let ux = (sq(ax, ay) * (by - cy) + sq(bx, by) * (cy - ay) + sq(cx, cy) * (ay - by)) / d;
    let uy = (sq(ax, ay) * (cx - bx) + sq(bx, by) * (ax - cx) + sq(cx, cy) * (bx - ax)) / d;
    let r = sq(ax - ux, ay - uy).sqrt();
    let ang = |p: [f64; 2]| (p[1] - uy).atan2(p[0] - ux);
    let (t0, tm, t1) = (ang(a), ang(m), ang(b));
    let tau = std::f64::consts::TAU;
    // sweep from t0 through tm to t1, in whichever direction passes tm
    let ccw = |x: f64| (x - t0).rem_euclid(tau);
    let sweep = if ccw(tm) <= ccw(t1) {
        ccw(t1)
    } else {
        -(tau - ccw(t1))
    };
    let step = 2.0 * (1.0 - sag.min(r) / r).acos().max(1e-3);
    let n = (sweep.abs() / step).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| {
            let t = t0 + sweep * i as f64 / n as f64;
            [ux + r * t.cos(), uy + r * t.sin()]
        })
        .collect()
}

fn polyline_edges(pts: &[[f64; 2]]) -> Vec<([f64; 2], [f64; 2])> {
    pts.windows(2).map(|w| (w[0], w[1])).collect()
}

pub fn read(p: &std::path::Path) -> Copper {
    let text = String::from_utf8(super::read(p)).unwrap();
    let root = parse(&text);
    let mut c = Copper {
        strokes: Vec::new(),
        zones: Vec::new(),
        edges: Vec::new(),
        thickness: 0.0,
    };
    for it in root.items() {
        match it.head() {
            Some("general") => c.thickness = num(it, "thickness"),
            Some("segment") | Some("arc") => {
                let (a, b) = (xy(it, "start"), xy(it, "end"));
                let pts = if it.head() == Some("arc") {
                    flatten_arc(a, xy(it, "mid"), b, 0.001)
                } else {
                    vec![a, b]
                };
                for (a, b) in polyline_edges(&pts) {
                    c.strokes.push(Stroke {
                        a,
                        b,
                        width: num(it, "width"),
                        net: num(it, "net") as usize,
                        layer: it.child("layer").unwrap().atom(1).to_string(),
                    });
                }
            }
            Some("via") => {
                let at = xy(it, "at");
                c.strokes.push(Stroke {
                    a: at,
                    b: at,
                    width: num(it, "size"),
                    net: num(it, "net") as usize,
                    layer: "*".into(),
                });
            }
            Some("gr_line") | Some("gr_arc")
                if it.child("layer").map(|l| l.atom(1)) == Some("Edge.Cuts") =>
            {
                let (a, b) = (xy(it, "start"), xy(it, "end"));
                let pts = if it.head() == Some("gr_arc") {
                    flatten_arc(a, xy(it, "mid"), b, 0.001)
                } else {
                    vec![a, b]
                };
                c.edges.extend(polyline_edges(&pts));
            }
            Some("zone") => {
                let mut edges = Vec::new();
                for f in it
                    .items()
                    .iter()
                    .filter(|x| x.head() == Some("filled_polygon"))
                {
                    let pts: Vec<[f64; 2]> = (f.child("pts").unwrap().items().iter())
                        .filter(|q| q.head() == Some("xy"))
                        .map(|q| [q.atom(1).parse().unwrap(), q.atom(2).parse().unwrap()])
                        .collect();
                    for i in 0..pts.len() {
                        edges.push((pts[i], pts[(i + 1) % pts.len()]));
                    }
                }
                let pads = it.child("connect_pads").unwrap();
                c.zones.push(ZoneFill {
                    net: num(it, "net") as usize,
                    layer: it.child("layer").unwrap().atom(1).to_string(),
                    clearance: num(pads, "clearance"),
                    min_thickness: num(it, "min_thickness"),
                    edges,
                });
            }
            _ => {}
        }
    }
    c
}

/// Distance between segments pq and rs.
pub fn segment_distance(p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]) -> f64 {
    fn point_seg(x: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        let t = if l2 > 0.0 {
            (((x[0] - a[0]) * dx + (x[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((x[0] - a[0] - t * dx).powi(2) + (x[1] - a[1] - t * dy).powi(2)).sqrt()
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let (d1, d2, d3, d4) = (
        cross(r, s, p),
        cross(r, s, q),
        cross(p, q, r),
        cross(p, q, s),
    );
    if ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0)) {
        return 0.0;
    }
    point_seg(p, r, s)
        .min(point_seg(q, r, s))
        .min(point_seg(r, p, q))
        .min(point_seg(s, p, q))
}

/// A uniform grid over segments for near-neighbour queries.
pub struct Grid {
    cell: f64,
    map: BTreeMap<(i64, i64), Vec<usize>>,
}

impl Grid {
    pub fn new(segs: impl Iterator<Item = ([f64; 2], [f64; 2], f64)>, cell: f64) -> Grid {
        let mut g = Grid {
            cell,
            map: BTreeMap::new(),
        };
        for (i, (a, b, grow)) in segs.enumerate() {
            for k in g.cells(a, b, grow) {
                g.map.entry(k).or_default().push(i);
            }
        }
        g
    }

    fn cells(&self, a: [f64; 2], b: [f64; 2], grow: f64) -> Vec<(i64, i64)> {
        let lo = |i: usize| ((a[i].min(b[i]) - grow) / self.cell).floor() as i64;
        let hi = |i: usize| ((a[i].max(b[i]) + grow) / self.cell).floor() as i64;
        let mut out = Vec::new();
        for x in lo(0)..=hi(0) {
            for y in lo(1)..=hi(1) {
                out.push((x, y));
            }
        }
        out
    }

    /// Indices of segments whose grown box shares a cell with segment ab grown by `grow`.
    pub fn near(&self, a: [f64; 2], b: [f64; 2], grow: f64) -> Vec<usize> {
        let mut out: Vec<usize> = (self.cells(a, b, grow).iter())
            .filter_map(|k| self.map.get(k))
            .flatten()
            .copied()
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// The smallest copper-to-copper gap between strokes of different nets on a shared layer
/// (edge to edge: centre-line distance less the half widths).
pub fn min_track_gap(c: &Copper) -> f64 {
    let grid = Grid::new(c.strokes.iter().map(|s| (s.a, s.b, s.width)), 2.0);
    let mut best = f64::INFINITY;
    for (i, s) in c.strokes.iter().enumerate() {
        for j in grid.near(s.a, s.b, s.width + 1.0) {
            let t = &c.strokes[j];
            if j <= i || t.net == s.net || !(s.layer == t.layer || s.layer == "*" || t.layer == "*")
            {
                continue;
            }
            let gap = segment_distance(s.a, s.b, t.a, t.b) - (s.width + t.width) / 2.0;
            best = best.min(gap);
        }
    }
    best
}

/// The smallest gap from any stroke's copper to the Edge.Cuts.
pub fn min_track_to_edge(c: &Copper) -> f64 {
    let grid = Grid::new(c.edges.iter().map(|&(a, b)| (a, b, 0.0)), 2.0);
    let mut best = f64::INFINITY;
    for s in &c.strokes {
        for j in grid.near(s.a, s.b, s.width + 1.0) {
            let (a, b) = c.edges[j];
            best = best.min(segment_distance(s.a, s.b, a, b) - s.width / 2.0);
        }
    }
    best
}

/// The smallest gap from any zone fill's outline to copper of another net on its layer, and
/// to the Edge.Cuts.
pub fn min_fill_gaps(c: &Copper) -> (f64, f64) {
    let strokes = Grid::new(c.strokes.iter().map(|s| (s.a, s.b, s.width)), 2.0);
    let edges = Grid::new(c.edges.iter().map(|&(a, b)| (a, b, 0.0)), 2.0);
    let (mut to_copper, mut to_edge) = (f64::INFINITY, f64::INFINITY);
    for z in &c.zones {
        for &(p, q) in &z.edges {
            for j in strokes.near(p, q, 1.5) {
                let s = &c.strokes[j];
                if s.net != z.net && (s.layer == z.layer || s.layer == "*") {
                    to_copper = to_copper.min(segment_distance(p, q, s.a, s.b) - s.width / 2.0);
                }
            }
            for j in edges.near(p, q, 1.0) {
                let (a, b) = c.edges[j];
                to_edge = to_edge.min(segment_distance(p, q, a, b));
            }
        }
    }
    (to_copper, to_edge)
}
