//! A fab panel (`NAME-panel.kicad_pcb`, `--panel`): every patch board of a design in one
//! frame that a fab can route, drill and assemble as one piece, then break apart.
//!
//! KiKit's conventions are the anchor (its `frame` framing, `spacing` tabs and `mousebites`
//! cuts, `3hole` tooling and `3fid` fiducials; the numbers in [`PanelSpec::KIKIT`] name their
//! source). The boards are unfolded, non-convex polygons with hinge slots, so the tabs are
//! found on the geometry ([`tabs`]): each lands on a straight piece of a board's outer edge
//! that faces a rail or a neighbour, with nothing of any board in its way, and its mouse
//! bites lie outside the board, so no copper rule of the board changes.
//!
//! Stages, one file each: [`layout`] places the boards in a grid inside the frame; [`tabs`]
//! finds the tabs and their mouse bites; [`frame`] draws the rails (with tooling holes and
//! fiducials) and cuts every outline where a tab joins it. Every board item (copper, zones
//! with their fills, footprints, silk, slots) is moved unchanged: the fills stay valid
//! because nothing new comes near the copper (tabs and holes lie outside the outlines).

pub(crate) mod frame;
pub(crate) mod layout;
pub(crate) mod tabs;

use glam::DVec2;

use crate::board::{Board, Note, PlacedFootprint};
use crate::path::ArcPath;
use crate::rules::DesignRules;

/// The panel's dimensions (mm), each from KiKit (`kikit/resources/panelizePresets/`
/// `default.json`, the defaults every `kikit panelize` option starts from, and the
/// `jlcTooling.json` preset) unless it says otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PanelSpec {
    /// Rail (frame) width: KiKit `framing.width` 5 mm.
    pub rail: f64,
    /// Backbone between two rows of boards: KiKit's `layout.hbackbone` (0 there, i.e. none,
    /// by default); pcbend uses one as wide as the rails, so every board has a rail right
    /// above and below it.
    pub backbone: f64,
    /// Gap between boards and between a board and the frame: KiKit `framing.hspace` /
    /// `vspace` 2 mm (at least the mill, so the router passes).
    pub space: f64,
    /// Tab width: KiKit `tabs.hwidth` / `vwidth` 3 mm.
    pub tab_width: f64,
    /// Mouse-bite drill and pitch: KiKit `cuts.drill` 0.5 mm, `cuts.spacing` 0.8 mm (the
    /// holes keep 0.3 mm of material between them, above the rules' 0.25 mm hole-to-hole).
    pub bite_drill: f64,
    pub bite_spacing: f64,
    /// Tooling holes: KiKit `jlcTooling.json` `tooling.size` 1.152 mm (JLCPCB's tooling
    /// hole) with `soldermaskmargin` 1.3 mm (in the footprint), on the rail's centre line
    /// 2.5 mm in from each of three corners (KiKit `3hole` as in its documentation's
    /// examples, `hoffset`/`voffset` 2.5 mm).
    pub tooling_diameter: f64,
    pub tooling_offset: f64,
    /// Fiducials near three corners like the tooling holes (KiKit `3fid`), on the rail's
    /// centre line (KiKit's documentation examples: `voffset` 2.5 mm) and 7.5 mm along it
    /// from the corner — the examples' 5 mm would put the fiducial's 2 mm mask opening
    /// into the tooling hole's 1.3 mm mask margin. The copper and mask are KiCad 9's
    /// `Fiducial_1mm_Mask2mm` (KiKit `fiducials.coppersize` 1 mm; the 2 mm opening is
    /// KiCad's Level A fiducial); its 2.5 mm courtyard stays on the 5 mm rail.
    pub fiducial_offset: DVec2,
    /// Longest tab pcbend uses (its own choice, not KiKit's: KiKit's tabs reach the next
    /// board or the frame whatever it takes): a thin tab much longer than the gap bends
    /// under the pick-and-place.
    pub max_tab_length: f64,
    /// Tabs per side of a board, at most, and the least distance between two on one side
    /// as a share of the side's length (KiKit `tabs.spacing` puts one every 10 mm; pcbend
    /// keeps two well apart so a board cannot pivot).
    pub tabs_per_side: usize,
    pub tab_spread: f64,
}

impl PanelSpec {
    pub(crate) const KIKIT: PanelSpec = PanelSpec {
        rail: 5.0,
        backbone: 5.0,
        space: 2.0,
        tab_width: 3.0,
        bite_drill: 0.5,
        bite_spacing: 0.8,
        tooling_diameter: 1.152,
        tooling_offset: 2.5,
        fiducial_offset: DVec2::new(7.5, 2.5),
        max_tab_length: 15.0,
        tabs_per_side: 2,
        tab_spread: 0.4,
    };
}

impl Default for PanelSpec {
    fn default() -> Self {
        Self::KIKIT
    }
}

/// Footprints of the panel's marks and holes in the embedded library.
pub(crate) const FIDUCIAL: &str = "Fiducial_1mm_Mask2mm";
pub(crate) const MOUSE_BITE: &str = "MouseBite_NPTH_0.5mm";
pub(crate) const TOOLING_HOLE: &str = "ToolingHole_NPTH_1.152mm";

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PanelError {
    #[error(
        "--panel: board {board} has {found} place(s) for a tab (a straight edge of at least {need:.1} mm facing a rail or a neighbour, clear of every other outline), it needs 2"
    )]
    TooFewTabs {
        board: usize,
        found: usize,
        need: f64,
    },
    #[error(
        "--panel: board {board} is not held by the frame (its tabs only reach boards that are not)"
    )]
    Loose { board: usize },
    #[error("--panel: nothing to panelise")]
    Empty,
}

/// The panel and what the report says of it.
#[derive(Clone, Debug)]
pub struct Panel {
    pub board: Board,
    pub size: DVec2,
    pub boards: usize,
    pub tabs: usize,
    pub mouse_bites: usize,
    pub fiducials: usize,
    pub tooling_holes: usize,
}

/// One board of the panel: its items moved into place, its outer contour (as a path and
/// as segments) and its box.
#[derive(Clone, Debug)]
pub(crate) struct PlacedBoard {
    pub board: Board,
    /// Index of the outer contour in `board.edge_cuts`.
    pub outer: usize,
}

impl PlacedBoard {
    pub(crate) fn outer_path(&self) -> &ArcPath {
        &self.board.edge_cuts[self.outer]
    }
}

/// Moves every item of a board by `off`.
pub(crate) fn translate(b: &Board, off: DVec2) -> Board {
    let mv = |p: &ArcPath| p.map(|q| q + off);
    let note = |n: &Note| Note {
        at: n.at + off,
        ..n.clone()
    };
    let mut out = b.clone();
    out.edge_cuts = b.edge_cuts.iter().map(mv).collect();
    out.notes = b.notes.iter().map(note).collect();
    out.silk_bottom = b.silk_bottom.iter().map(note).collect();
    for f in &mut out.footprints {
        f.at += off;
    }
    for t in &mut out.tracks {
        t.path = mv(&t.path);
    }
    for v in &mut out.vias {
        v.at += off;
    }
    for z in &mut out.zones {
        for q in &mut z.outline {
            *q += off;
        }
    }
    for f in &mut out.zone_fills {
        for poly in &mut f.polygons {
            for q in poly {
                *q += off;
            }
        }
    }
    out
}

/// The contour of a board with the largest area: its outline (the rest are slots).
pub(crate) fn outer_contour(b: &Board) -> Option<usize> {
    (0..b.edge_cuts.len()).max_by(|&i, &j| {
        let a = |k: usize| crate::geom::signed_area(&b.edge_cuts[k].polyline(0.2)).abs();
        a(i).total_cmp(&a(j))
    })
}

/// A footprint of the panel (no nets, nothing to buy).
fn mark(footprint: &str, reference: String, at: DVec2) -> PlacedFootprint {
    PlacedFootprint {
        footprint: footprint.into(),
        reference,
        value: footprint.into(),
        at,
        angle: 0.0,
        pad_nets: Default::default(),
        properties: Default::default(),
        bom: crate::board::BomData {
            board_only: true,
            ..Default::default()
        },
    }
}

/// Builds the panel of `boards` (each a board of its own, e.g. the patch boards), named
/// `name`: grid layout, tabs with mouse bites, frame with tooling holes and fiducials, every
/// outline cut where a tab joins it.
pub(crate) fn build(
    boards: &[&Board],
    name: &str,
    rules: &DesignRules,
) -> Result<Panel, PanelError> {
    let spec = PanelSpec::KIKIT;
    if boards.is_empty() {
        return Err(PanelError::Empty);
    }
    let lay = layout::grid(boards, &spec);
    let placed: Vec<PlacedBoard> = (boards.iter().zip(&lay.offsets))
        .map(|(b, &off)| {
            let board = translate(b, off);
            let outer = outer_contour(&board).unwrap_or(0);
            PlacedBoard { board, outer }
        })
        .collect();
    let found = tabs::find(&placed, &lay, &spec, rules)?;
    let mut out = Board {
        name: name.to_string(),
        ..Board::default()
    };
    // the boards' outlines, cut where tabs join them; everything else as it was
    for (k, p) in placed.iter().enumerate() {
        for (i, c) in p.board.edge_cuts.iter().enumerate() {
            if i == p.outer {
                out.edge_cuts
                    .extend(frame::cut_contour(c, &found.cuts_on_board(k)));
            } else {
                out.edge_cuts.push(c.clone());
            }
        }
        out.notes.extend(p.board.notes.iter().cloned());
        out.silk_bottom.extend(p.board.silk_bottom.iter().cloned());
        out.footprints.extend(p.board.footprints.iter().cloned());
        out.tracks.extend(p.board.tracks.iter().cloned());
        out.vias.extend(p.board.vias.iter().cloned());
        out.zones.extend(p.board.zones.iter().cloned());
        out.zone_fills.extend(p.board.zone_fills.iter().cloned());
        // each cable is on the two boards it joins: once on the panel
        for w in &p.board.wiring {
            if !out.wiring.contains(w) {
                out.wiring.push(w.clone());
            }
        }
    }
    for t in &found.tabs {
        out.edge_cuts.extend(t.sides.iter().cloned());
    }
    let fr = frame::frame(&lay, &spec, rules, &found.rail_cuts());
    out.edge_cuts.extend(fr.edge_cuts);
    let bites: Vec<DVec2> = found.tabs.iter().flat_map(|t| t.bites.clone()).collect();
    for (i, &at) in bites.iter().enumerate() {
        out.footprints
            .push(mark(MOUSE_BITE, format!("MB{}", i + 1), at));
    }
    for (i, &at) in fr.tooling.iter().enumerate() {
        out.footprints
            .push(mark(TOOLING_HOLE, format!("TH{}", i + 1), at));
    }
    for (i, &at) in fr.fiducials.iter().enumerate() {
        out.footprints
            .push(mark(FIDUCIAL, format!("FID{}", i + 1), at));
    }
    let size = lay.outer.max - lay.outer.min;
    out.notes.push(Note {
        text: format!(
            "{name}: fab panel of {} boards, {:.1} x {:.1} mm, {} tabs, {} mouse bites (pcbend {})",
            boards.len(),
            size.x,
            size.y,
            found.tabs.len(),
            bites.len(),
            env!("CARGO_PKG_VERSION")
        ),
        at: DVec2::new(lay.outer.min.x, lay.outer.min.y - 4.0),
        size: 1.5,
        angle: 0.0,
    });
    Ok(Panel {
        board: out,
        size,
        boards: boards.len(),
        tabs: found.tabs.len(),
        mouse_bites: bites.len(),
        fiducials: fr.fiducials.len(),
        tooling_holes: fr.tooling.len(),
    })
}

/// What the fab's order notes say of a panel.
pub(crate) fn order_note(p: &Panel) -> String {
    format!(
        "\nPanel: {} boards in one {:.1} x {:.1} mm frame (panelised by the customer: order it \
         as one board of that size), held by {} tabs with {} mouse-bite holes; {} tooling holes \
         and {} fiducials on the rails. Break the boards out at the mouse bites after assembly.\n",
        p.boards, p.size.x, p.size.y, p.tabs, p.mouse_bites, p.tooling_holes, p.fiducials
    )
}

/// The panel's file beside the combined board: `NAME-panel.kicad_pcb`.
pub(crate) fn board_path(combined: &std::path::Path) -> std::path::PathBuf {
    crate::patches::sibling(combined, "-panel")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmath::Det as _;
    use crate::geom::point_segment_distance;

    /// A counter-clockwise polygon as a closed board outline, with one via of net `net`
    /// at its centre.
    fn board(pts: &[(f64, f64)], net: &str) -> Board {
        let q: Vec<DVec2> = pts.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        let mut p = ArcPath::new(q[0]);
        for &v in &q[1..] {
            p.line(v);
        }
        p.line(q[0]);
        let c = q.iter().sum::<DVec2>() / q.len() as f64;
        Board {
            edge_cuts: vec![p],
            vias: vec![crate::board::Via {
                at: c,
                size: 0.8,
                drill: 0.4,
                net: net.into(),
            }],
            ..Board::default()
        }
    }

    fn ring(p: &ArcPath) -> Vec<DVec2> {
        let mut v = p.polyline(0.05);
        v.pop();
        v
    }

    fn dist(q: DVec2, ring: &[DVec2]) -> f64 {
        (0..ring.len())
            .map(|i| point_segment_distance(q, ring[i], ring[(i + 1) % ring.len()]))
            .fold(f64::INFINITY, f64::min)
    }

    /// A triangle, a square and an L: each gets two tabs or more, every mouse bite lies
    /// outside every board (disk clear of the outline) and a routing tolerance inside its
    /// tab's sides, the items keep their nets, and the panel carries three tooling holes
    /// and three fiducials on its rails.
    #[test]
    fn three_shapes_hang_from_the_frame() {
        let boards = [
            board(&[(0.0, 0.0), (40.0, 0.0), (20.0, 34.6)], "A"),
            board(&[(0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0)], "B"),
            board(
                &[
                    (0.0, 0.0),
                    (40.0, 0.0),
                    (40.0, 15.0),
                    (15.0, 15.0),
                    (15.0, 40.0),
                    (0.0, 40.0),
                ],
                "C",
            ),
        ];
        let refs: Vec<&Board> = boards.iter().collect();
        let rules = DesignRules::default();
        let spec = PanelSpec::KIKIT;
        let p = build(&refs, "t-panel", &rules).expect("panel");
        assert_eq!((p.boards, p.fiducials, p.tooling_holes), (3, 3, 3));
        let lay = layout::grid(&refs, &spec);
        let outlines: Vec<Vec<DVec2>> = (boards.iter().zip(&lay.offsets))
            .map(|(b, &o)| ring(&translate(b, o).edge_cuts[0]))
            .collect();
        let rh = spec.bite_drill / 2.0;
        let bites: Vec<DVec2> = (p.board.footprints.iter())
            .filter(|f| f.footprint == MOUSE_BITE)
            .map(|f| f.at)
            .collect();
        assert_eq!(bites.len(), p.mouse_bites);
        assert!(p.tabs >= 6, "{} tabs", p.tabs);
        let mut per_board = [0usize; 3];
        for &b in &bites {
            for (k, o) in outlines.iter().enumerate() {
                let d = dist(b, o);
                assert!(d >= rh - 1e-9, "bite {b} reaches into board {k} ({d})");
                if d < rh + 0.01 {
                    per_board[k] += 1;
                }
            }
            // inside its tab: a hole radius plus the routing tolerance from every cut
            // that is left (the board edge under the tab is gone)
            for c in &p.board.edge_cuts {
                let pts = c.polyline(0.05);
                for w in pts.windows(2) {
                    let d = point_segment_distance(b, w[0], w[1]);
                    assert!(
                        d >= rh + rules.outline_tolerance - 1e-6,
                        "bite {b} is {d} mm from a cut"
                    );
                }
            }
        }
        // each board's bites: at least two tabs' worth
        let per_tab = bites.len() / p.tabs.max(1);
        for (k, &n) in per_board.iter().enumerate() {
            assert!(n >= 2 * per_tab.min(3), "board {k}: {n} bites");
        }
        assert_eq!(p.board.nets(), vec!["A", "B", "C"]);
        // every board hangs from the rail or backbone right below it (the first row's
        // strips must not look past the backbone for the second row's boards)
        let placed: Vec<PlacedBoard> = (boards.iter().zip(&lay.offsets))
            .map(|(b, &o)| PlacedBoard {
                board: translate(b, o),
                outer: 0,
            })
            .collect();
        let found = tabs::find(&placed, &lay, &spec, &rules).unwrap();
        assert_eq!(found.tabs.len(), p.tabs);
        for k in 0..3 {
            assert!(
                found.tabs.iter().any(|t| t.board == k && t.dir == 1),
                "board {k} has no tab down"
            );
        }
        let rail = |q: DVec2| {
            let o = &lay.outer;
            let edge = (q.x - o.min.x)
                .min(o.max.x - q.x)
                .min(q.y - o.min.y)
                .min(o.max.y - q.y);
            edge > 0.0 && edge < spec.rail
        };
        for f in &p.board.footprints {
            if f.footprint == FIDUCIAL || f.footprint == TOOLING_HOLE {
                assert!(rail(f.at), "{} at {} is on the rail", f.reference, f.at);
            }
        }
    }

    /// A board with no straight edge long enough for a tab (a many-sided polygon of 2 mm
    /// sides) is refused by name.
    #[test]
    fn a_board_without_straight_edges_is_refused() {
        let round: Vec<(f64, f64)> = (0..60)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 60.0;
                (20.0 * a.cos_det(), 20.0 * a.sin_det())
            })
            .collect();
        let b = board(&round, "A");
        let sq = board(&[(0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0)], "B");
        match build(&[&sq, &b], "t", &DesignRules::default()) {
            Err(PanelError::TooFewTabs {
                board: 2, found: 0, ..
            }) => {}
            other => panic!("{other:?}"),
        }
    }
}
