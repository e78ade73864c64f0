//! A design of several patches as one board per patch (`NAME-p1.kicad_pcb`, …).
//!
//! Separate patches share no copper: each has its own connector, power nets and chain
//! (cabled into one by [`Board::wiring`]). A fab prices, panelises and assembles each as a
//! board of its own, and `--max-board` promises each fits the size asked for, so each is also
//! written alone. The unfolder lays the patches out left to right with gaps
//! ([`crate::unfold::Sheet`]), so every item of the combined board belongs to the patch whose
//! x-range holds it; the split cuts halfway between neighbouring patches.

use glam::DVec2;

use crate::board::{Board, Note};
use crate::unfold::Sheet;

/// One patch's board and what the report says of it.
#[derive(Clone, Debug)]
pub struct PatchBoard {
    /// 0-based patch number.
    pub patch: usize,
    pub board: Board,
    /// Size of its outline's bounding box, mm.
    pub size: DVec2,
}

/// The x coordinates that separate neighbouring patches on the sheet.
fn separators(sheet: &Sheet) -> Vec<f64> {
    let ranges: Vec<(f64, f64)> = sheet
        .patches
        .iter()
        .map(|p| {
            let bb = crate::geom::Aabb::of(&p.corners());
            (bb.min.x, bb.max.x)
        })
        .collect();
    ranges.windows(2).map(|w| (w[0].1 + w[1].0) / 2.0).collect()
}

/// Splits the combined board into one board per patch (none for a one-patch design: the
/// combined board is that board). Each keeps its items, zone fills and the cables that reach
/// its connector, and is named `NAME-pK`.
pub(crate) fn split(board: &Board, sheet: &Sheet) -> Vec<PatchBoard> {
    let n = sheet.patches.len();
    if n < 2 {
        return Vec::new();
    }
    let cuts = separators(sheet);
    let of = |x: f64| cuts.partition_point(|&c| c < x);
    let mut out: Vec<Board> = (0..n)
        .map(|k| Board {
            name: format!("{}-p{}", board.name, k + 1),
            ..Board::default()
        })
        .collect();
    for p in &board.edge_cuts {
        out[of(p.start.x)].edge_cuts.push(p.clone());
    }
    for t in &board.silk_bottom {
        out[of(t.at.x)].silk_bottom.push(t.clone());
    }
    for f in &board.footprints {
        out[of(f.at.x)].footprints.push(f.clone());
    }
    for t in &board.tracks {
        out[of(t.path.start.x)].tracks.push(t.clone());
    }
    for v in &board.vias {
        out[of(v.at.x)].vias.push(v.clone());
    }
    for (i, z) in board.zones.iter().enumerate() {
        let k = of(z.outline.first().map_or(0.0, |p| p.x));
        out[k].zones.push(z.clone());
        if let Some(f) = board.zone_fills.get(i) {
            out[k].zone_fills.push(f.clone());
        }
    }
    out.into_iter()
        .enumerate()
        .map(|(k, mut b)| {
            b.wiring = (board.wiring.iter())
                .filter(|w| {
                    b.footprints
                        .iter()
                        .any(|f| f.reference == w.from || f.reference == w.to)
                })
                .cloned()
                .collect();
            let bb = b.bbox();
            b.notes.push(Note {
                text: format!(
                    "{}: patch {} of {n} of {} (pcbend {})",
                    b.name,
                    k + 1,
                    board.name,
                    env!("CARGO_PKG_VERSION")
                ),
                at: DVec2::new(bb.min.x, bb.min.y - 4.0),
                size: 1.5,
                angle: 0.0,
            });
            PatchBoard {
                patch: k,
                size: bb.max - bb.min,
                board: b,
            }
        })
        .collect()
}

/// The file of patch `k` (0-based) beside the combined board: `NAME-p{k+1}.kicad_pcb`.
pub(crate) fn board_path(combined: &std::path::Path, k: usize) -> std::path::PathBuf {
    sibling(combined, &format!("-p{}", k + 1))
}

/// A board file beside the combined `NAME.kicad_pcb`: `NAME{suffix}.kicad_pcb`.
pub(crate) fn sibling(combined: &std::path::Path, suffix: &str) -> std::path::PathBuf {
    let stem = combined
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "board".into());
    combined.with_file_name(format!("{stem}{suffix}.kicad_pcb"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;
    use crate::unfold::{UnfoldOptions, unfold};

    /// Two tetrahedra give two patches: the split gives each its own outline, and every
    /// item of the combined board lands in exactly one patch board, the one it lies in.
    #[test]
    fn every_item_goes_to_the_patch_it_lies_in() {
        let mesh = testmesh::twice(testmesh::regular_tetrahedron_table(40.0), 100.0);
        let opts = UnfoldOptions::default();
        let (sheet, _) =
            unfold(&mesh, &opts, &crate::rules::DesignRules::default()).expect("unfolds");
        let mut board = crate::outline::build_board(&mesh, &sheet, "t", &opts.hinge);
        for (k, p) in sheet.patches.iter().enumerate() {
            let c = p.corners().iter().copied().sum::<DVec2>() / p.corners().len() as f64;
            board.vias.push(crate::board::Via {
                at: c,
                size: 0.8,
                drill: 0.4,
                net: format!("N{k}"),
            });
        }
        let parts = split(&board, &sheet);
        assert_eq!(parts.len(), 2);
        let total: usize = parts.iter().map(|p| p.board.edge_cuts.len()).sum();
        assert_eq!(total, board.edge_cuts.len());
        for (k, p) in parts.iter().enumerate() {
            assert_eq!(p.board.name, format!("t-p{}", k + 1));
            assert_eq!(p.board.vias.len(), 1);
            assert_eq!(p.board.vias[0].net, format!("N{k}"));
            let bb = crate::geom::Aabb::of(&sheet.patches[k].corners());
            let ob = p.board.bbox();
            assert!(ob.min.x >= bb.min.x - 1.0 && ob.max.x <= bb.max.x + 1.0);
        }
        assert!(
            split(
                &board,
                &unfold(
                    &testmesh::cube(40.0),
                    &opts,
                    &crate::rules::DesignRules::default()
                )
                .unwrap()
                .0
            )
            .is_empty()
        );
    }
}
