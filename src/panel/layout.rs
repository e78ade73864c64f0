//! Where each board goes: a grid of ⌈√n⌉ columns (KiKit's `grid` layout), each cell as wide
//! as its column's widest board and as tall as its row's tallest, boards centred in their
//! cells, `space` between cells and between the cells and the frame. Each row has an
//! opening of its own, with a backbone (KiKit's `hbackbone`) between rows: so every board
//! has a rail right above and below it to hang from, whatever its neighbours' shapes.

use glam::DVec2;

use super::PanelSpec;
use crate::board::Board;
use crate::geom::Aabb;

/// The grid: each board's offset (added to its coordinates), each row's opening in the
/// frame, the frame's outer box, and each board's cell (row, column); row 0 is the top one.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    pub offsets: Vec<DVec2>,
    pub cells: Vec<(usize, usize)>,
    pub openings: Vec<Aabb>,
    pub outer: Aabb,
}

impl Layout {
    /// The opening board `k` sits in.
    pub(crate) fn opening_of(&self, k: usize) -> &Aabb {
        &self.openings[self.cells[k].0]
    }
}

/// Rounded to 1 µm, so moved coordinates stay on the writer's nanometre grid.
fn um(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

pub(crate) fn grid(boards: &[&Board], spec: &PanelSpec) -> Layout {
    let n = boards.len();
    let cols = (n as f64).sqrt().ceil().max(1.0) as usize;
    let rows = n.div_ceil(cols);
    let boxes: Vec<Aabb> = boards.iter().map(|b| b.bbox()).collect();
    let size = |k: usize| boxes[k].max - boxes[k].min;
    let mut col_w = vec![0.0f64; cols];
    let mut row_h = vec![0.0f64; rows];
    for k in 0..n {
        let (r, c) = (k / cols, k % cols);
        col_w[c] = col_w[c].max(size(k).x);
        row_h[r] = row_h[r].max(size(k).y);
    }
    let width = col_w.iter().sum::<f64>() + spec.space * (cols + 1) as f64;
    let height = row_h.iter().sum::<f64>()
        + 2.0 * spec.space * rows as f64
        + spec.backbone * (rows - 1) as f64;
    // top of row r's opening
    let top = |r: usize| {
        height - row_h[..r].iter().sum::<f64>() - (2.0 * spec.space + spec.backbone) * r as f64
    };
    let mut offsets = Vec::with_capacity(n);
    let mut cells = Vec::with_capacity(n);
    for (k, bb) in boxes.iter().enumerate() {
        let (r, c) = (k / cols, k % cols);
        let x0 = spec.space * (c + 1) as f64 + col_w[..c].iter().sum::<f64>();
        // row 0 at the top: y grows upwards on the sheet
        let y1 = top(r) - spec.space;
        let cell_min = DVec2::new(x0, y1 - row_h[r]);
        let cell = DVec2::new(col_w[c], row_h[r]);
        let want = cell_min + (cell - (bb.max - bb.min)) / 2.0;
        let off = want - bb.min;
        offsets.push(DVec2::new(um(off.x), um(off.y)));
        cells.push((r, c));
    }
    let openings = (0..rows)
        .map(|r| Aabb {
            min: DVec2::new(0.0, top(r) - row_h[r] - 2.0 * spec.space),
            max: DVec2::new(width, top(r)),
        })
        .collect();
    let outer = Aabb {
        min: DVec2::splat(-spec.rail),
        max: DVec2::new(width, height) + DVec2::splat(spec.rail),
    };
    Layout {
        offsets,
        cells,
        openings,
        outer,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::ArcPath;

    fn square(x: f64, y: f64, w: f64, h: f64) -> Board {
        let mut p = ArcPath::new(DVec2::new(x, y));
        for q in [(x + w, y), (x + w, y + h), (x, y + h), (x, y)] {
            p.line(DVec2::new(q.0, q.1));
        }
        Board {
            edge_cuts: vec![p],
            ..Board::default()
        }
    }

    /// Three boards: two columns, two rows; the boards keep `space` from each other and
    /// from the frame, and the frame is `rail` wide all round.
    #[test]
    fn boards_sit_apart_inside_the_frame() {
        let bs = [
            square(-50.0, 7.0, 30.0, 20.0),
            square(3.0, 3.0, 10.0, 40.0),
            square(0.0, 0.0, 25.0, 25.0),
        ];
        let refs: Vec<&Board> = bs.iter().collect();
        let s = PanelSpec::KIKIT;
        let l = grid(&refs, &s);
        assert_eq!(l.cells, vec![(0, 0), (0, 1), (1, 0)]);
        assert_eq!(l.openings.len(), 2);
        // the backbone between the rows' openings
        assert!((l.openings[0].min.y - l.openings[1].max.y - s.backbone).abs() < 1e-9);
        let placed: Vec<Aabb> = (0..3)
            .map(|k| {
                let b = bs[k].bbox();
                Aabb {
                    min: b.min + l.offsets[k],
                    max: b.max + l.offsets[k],
                }
            })
            .collect();
        for (k, b) in placed.iter().enumerate() {
            let o = l.opening_of(k);
            assert!(b.min.x >= o.min.x + s.space - 1e-3);
            assert!(b.min.y >= o.min.y + s.space - 1e-3);
            assert!(b.max.x <= o.max.x - s.space + 1e-3);
            assert!(b.max.y <= o.max.y - s.space + 1e-3);
        }
        assert!(placed[0].max.x + s.space <= placed[1].min.x + 1e-3);
        assert!(placed[2].max.y + s.space <= placed[0].min.y + 1e-3);
        assert_eq!(l.outer.max - l.openings[0].max, DVec2::splat(s.rail));
        assert_eq!(l.openings[1].min - l.outer.min, DVec2::splat(s.rail));
        // the first row is as tall as its tallest board (40) and the second as its (25)
        let h = l.openings[0].max.y - l.openings[1].min.y;
        assert!((h - (40.0 + 25.0 + 4.0 * s.space + s.backbone)).abs() < 1e-9);
    }
}
