//! Where each board goes: a grid of ⌈√n⌉ columns (KiKit's `grid` layout), each cell as wide
//! as its column's widest board and as tall as its row's tallest, boards centred in their
//! cells, `space` between cells and between the cells and the frame's inner edge.

use glam::DVec2;

use super::PanelSpec;
use crate::board::Board;
use crate::geom::Aabb;

/// The grid: each board's offset (added to its coordinates), the frame's inner and outer
/// boxes, and each board's cell (row, column); row 0 is the top one.
#[derive(Clone, Debug)]
pub struct Layout {
    pub offsets: Vec<DVec2>,
    pub cells: Vec<(usize, usize)>,
    pub inner: Aabb,
    pub outer: Aabb,
}

/// Rounded to 1 µm, so moved coordinates stay on the writer's nanometre grid.
fn um(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

pub fn grid(boards: &[&Board], spec: &PanelSpec) -> Layout {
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
    let height = row_h.iter().sum::<f64>() + spec.space * (rows + 1) as f64;
    let mut offsets = Vec::with_capacity(n);
    let mut cells = Vec::with_capacity(n);
    for k in 0..n {
        let (r, c) = (k / cols, k % cols);
        let x0 = spec.space * (c + 1) as f64 + col_w[..c].iter().sum::<f64>();
        // row 0 at the top: y grows upwards on the sheet
        let y1 = height - spec.space * (r + 1) as f64 - row_h[..r].iter().sum::<f64>();
        let cell_min = DVec2::new(x0, y1 - row_h[r]);
        let cell = DVec2::new(col_w[c], row_h[r]);
        let want = cell_min + (cell - size(k)) / 2.0;
        let off = want - boxes[k].min;
        offsets.push(DVec2::new(um(off.x), um(off.y)));
        cells.push((r, c));
    }
    let inner = Aabb {
        min: DVec2::ZERO,
        max: DVec2::new(width, height),
    };
    let outer = Aabb {
        min: inner.min - DVec2::splat(spec.rail),
        max: inner.max + DVec2::splat(spec.rail),
    };
    Layout {
        offsets,
        cells,
        inner,
        outer,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::Path;

    fn square(x: f64, y: f64, w: f64, h: f64) -> Board {
        let mut p = Path::new(DVec2::new(x, y));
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
        let placed: Vec<Aabb> = (0..3)
            .map(|k| {
                let b = bs[k].bbox();
                Aabb {
                    min: b.min + l.offsets[k],
                    max: b.max + l.offsets[k],
                }
            })
            .collect();
        for b in &placed {
            assert!(b.min.x >= l.inner.min.x + s.space - 1e-3);
            assert!(b.min.y >= l.inner.min.y + s.space - 1e-3);
            assert!(b.max.x <= l.inner.max.x - s.space + 1e-3);
            assert!(b.max.y <= l.inner.max.y - s.space + 1e-3);
        }
        assert!(placed[0].max.x + s.space <= placed[1].min.x + 1e-3);
        assert!(placed[2].max.y + s.space <= placed[0].min.y + 1e-3);
        assert_eq!(l.outer.max - l.inner.max, DVec2::splat(s.rail));
        // the first row is as tall as its tallest board (40) and the second as its (25)
        let h = l.inner.max.y - l.inner.min.y;
        assert!((h - (40.0 + 25.0 + 3.0 * s.space)).abs() < 1e-9);
    }
}
