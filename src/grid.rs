//! Boxes binned by the uniform cells they meet: the repair phase's links and modules
//! ([`crate::circuit::order`]).
//! Each cell lists the boxes in the order given, so a walk over a cell is deterministic.

use glam::DVec2;

use crate::geom::Aabb;

#[derive(Default)]
pub(crate) struct BoxGrid {
    min: DVec2,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Per cell, the indices of the boxes (grown by `grow` at build) that meet it.
    cells: Vec<Vec<u32>>,
}

impl BoxGrid {
    /// The boxes grown by `grow`, in cells sized for about one box each.
    pub(crate) fn build(boxes: &[Aabb], grow: f64) -> BoxGrid {
        let Some(all) = boxes.iter().copied().reduce(Aabb::union) else {
            return BoxGrid::default();
        };
        let ext = all.max - all.min + DVec2::splat(2.0 * grow);
        let cell = ((ext.x * ext.y) / boxes.len() as f64).sqrt().max(0.5);
        BoxGrid::with_cell(boxes, grow, cell)
    }

    /// The boxes grown by `grow`, in cells of side `cell` (empty without boxes).
    pub(crate) fn with_cell(boxes: &[Aabb], grow: f64, cell: f64) -> BoxGrid {
        let Some(all) = boxes.iter().copied().reduce(Aabb::union) else {
            return BoxGrid::default();
        };
        let ext = all.max - all.min + DVec2::splat(2.0 * grow);
        let min = all.min - DVec2::splat(grow);
        let nx = ((ext.x / cell) as usize + 1).min(256);
        let ny = ((ext.y / cell) as usize + 1).min(256);
        let mut g = BoxGrid {
            min,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
        };
        for (k, bb) in boxes.iter().enumerate() {
            let (x0, x1, y0, y1) = g.range(bb, grow);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    g.cells[y * nx + x].push(k as u32);
                }
            }
        }
        g
    }

    /// The cells a box grown by `grow` meets, clamped to the grid (so never too few).
    pub(crate) fn range(&self, bb: &Aabb, grow: f64) -> (usize, usize, usize, usize) {
        let at = |v: f64, lo: f64, n: usize| (((v - lo) / self.cell).max(0.0) as usize).min(n - 1);
        (
            at(bb.min.x - grow, self.min.x, self.nx),
            at(bb.max.x + grow, self.min.x, self.nx),
            at(bb.min.y - grow, self.min.y, self.ny),
            at(bb.max.y + grow, self.min.y, self.ny),
        )
    }

    /// Calls `f` with every entry of the cells a box grown by `grow` meets (an entry once
    /// per cell it is in: once each for points).
    pub(crate) fn each(&self, bb: &Aabb, grow: f64, mut f: impl FnMut(usize)) {
        if self.cells.is_empty() {
            return;
        }
        let (x0, x1, y0, y1) = self.range(bb, grow);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.cells[y * self.nx + x]
                    .iter()
                    .for_each(|&i| f(i as usize));
            }
        }
    }

    /// Whether the grid holds no box.
    pub(crate) fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The entries of cell (`x`, `y`), as [`Self::range`] numbers the cells.
    pub(crate) fn cell(&self, x: usize, y: usize) -> &[u32] {
        &self.cells[y * self.nx + x]
    }
}
