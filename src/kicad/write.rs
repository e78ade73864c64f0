//! Board writer: the `.kicad_pcb` and its `.kicad_pro` as bytes in memory; the pipeline
//! writes them with every other output through [`crate::output::write_all`].

use std::fmt::Write as _;
use std::path::Path as FsPath;

use glam::DVec2;

use super::sexpr::{num, string, uuid};
use crate::board::Board;
use crate::hinge::HingeSpec;
use crate::rules::DesignRules;

use crate::output::{OutFile, OutputError};

/// Maps sheet millimetres (y up) to KiCad page coordinates (y down), with a margin.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub x0: f64,
    pub y0: f64,
}

impl Frame {
    pub(crate) fn for_board(b: &Board) -> Frame {
        let bb = b.bbox();
        Frame {
            x0: 20.0 - bb.min.x,
            y0: 20.0 + bb.max.y,
        }
    }
    pub(crate) fn p(&self, q: DVec2) -> String {
        let mut s = String::with_capacity(24);
        self.push_p(&mut s, q);
        s
    }

    /// [`Frame::p`] appended to `s` (the zones' many vertices).
    pub(crate) fn push_p(&self, s: &mut String, q: DVec2) {
        super::sexpr::push_num(s, q.x + self.x0);
        s.push(' ');
        super::sexpr::push_num(s, self.y0 - q.y);
    }
}

const LAYERS: &str = r#"  (layers
    (0 "F.Cu" signal)
    (31 "B.Cu" signal)
    (32 "B.Adhes" user "B.Adhesive")
    (33 "F.Adhes" user "F.Adhesive")
    (34 "B.Paste" user)
    (35 "F.Paste" user)
    (36 "B.SilkS" user "B.Silkscreen")
    (37 "F.SilkS" user "F.Silkscreen")
    (38 "B.Mask" user)
    (39 "F.Mask" user)
    (40 "Dwgs.User" user "User.Drawings")
    (41 "Cmts.User" user "User.Comments")
    (42 "Eco1.User" user "User.Eco1")
    (43 "Eco2.User" user "User.Eco2")
    (44 "Edge.Cuts" user)
    (45 "Margin" user)
    (46 "B.CrtYd" user "B.Courtyard")
    (47 "F.CrtYd" user "F.Courtyard")
    (48 "B.Fab" user)
    (49 "F.Fab" user)
  )
"#;

/// The `.kicad_pcb` text: the board's stack and zone clearances are the run's `rules`.
pub fn board_text(b: &Board, rules: &DesignRules) -> String {
    let fr = Frame::for_board(b);
    let mut s = String::with_capacity(1 << 16);
    s.push_str("(kicad_pcb (version 20211014) (generator pcbend)\n");
    writeln!(
        s,
        "  (general (thickness {}))\n  (paper \"A3\")",
        num(rules.board_thickness)
    )
    .ok();
    s.push_str(LAYERS);
    s.push_str("  (setup (pad_to_mask_clearance 0))\n");
    s.push_str("  (net 0 \"\")\n");
    let nets = b.nets();
    let net_ids: std::collections::BTreeMap<String, usize> = nets
        .iter()
        .enumerate()
        .map(|(i, n)| (n.clone(), i + 1))
        .collect();
    for (i, n) in nets.iter().enumerate() {
        writeln!(s, "  (net {} {})", i + 1, string(n)).ok();
    }
    let page = |q: DVec2| DVec2::new(q.x + fr.x0, fr.y0 - q.y);
    for (i, f) in b.footprints.iter().enumerate() {
        if let Some(fp) = super::footprint::get(&f.footprint) {
            s.push_str(&super::footprint::emit(
                fp,
                f,
                &page,
                &net_ids,
                &format!("fp {i} {}", f.reference),
            ));
        }
    }
    for (ci, c) in b.edge_cuts.iter().enumerate() {
        let mut cur = c.start;
        for (si, st) in c.steps.iter().enumerate() {
            let id = uuid(&format!("edge {ci} {si}"));
            match st.mid {
                None => writeln!(
                    s,
                    "  (gr_line (start {}) (end {}) (layer \"Edge.Cuts\") (width 0.1) (tstamp {id}))",
                    fr.p(cur),
                    fr.p(st.end)
                ),
                Some(m) => writeln!(
                    s,
                    "  (gr_arc (start {}) (mid {}) (end {}) (layer \"Edge.Cuts\") (width 0.1) (tstamp {id}))",
                    fr.p(cur),
                    fr.p(m),
                    fr.p(st.end)
                ),
            }
            .ok();
            cur = st.end;
        }
    }
    for (ti, t) in b.tracks.iter().enumerate() {
        let net = net_ids.get(&t.net).copied().unwrap_or(0);
        let layer = layer_name(t.layer);
        let mut cur = t.path.start;
        for (si, st) in t.path.steps.iter().enumerate() {
            let id = uuid(&format!("track {ti} {si}"));
            match st.mid {
                None => writeln!(
                    s,
                    "  (segment (start {}) (end {}) (width {}) (layer \"{layer}\") (net {net}) (tstamp {id}))",
                    fr.p(cur),
                    fr.p(st.end),
                    num(t.width)
                ),
                Some(m) => writeln!(
                    s,
                    "  (arc (start {}) (mid {}) (end {}) (width {}) (layer \"{layer}\") (net {net}) (tstamp {id}))",
                    fr.p(cur),
                    fr.p(m),
                    fr.p(st.end),
                    num(t.width)
                ),
            }
            .ok();
            cur = st.end;
        }
    }
    for (i, v) in b.vias.iter().enumerate() {
        let net = net_ids.get(&v.net).copied().unwrap_or(0);
        writeln!(
            s,
            "  (via (at {}) (size {}) (drill {}) (layers \"F.Cu\" \"B.Cu\") (net {net}) (tstamp {}))",
            fr.p(v.at),
            num(v.size),
            num(v.drill),
            uuid(&format!("via {i}"))
        )
        .ok();
    }
    let xy = |s: &mut String, pts: &[DVec2]| {
        for (k, &q) in pts.iter().enumerate() {
            s.push_str(if k == 0 { "(xy " } else { " (xy " });
            fr.push_p(s, q);
            s.push(')');
        }
    };
    for (i, z) in b.zones.iter().enumerate() {
        let net = net_ids.get(&z.net).copied().unwrap_or(0);
        // `connect_pads yes` = solid pad connections: what crate::fill computes
        let fill = b.zone_fills.get(i);
        write!(
            s,
            "  (zone (net {net}) (net_name {}) (layer \"{}\") (tstamp {}) (hatch edge 0.508)\n    (priority {})\n    (connect_pads yes (clearance {}))\n    (min_thickness {}) (filled_areas_thickness no)\n    (fill{} (thermal_gap 0.5) (thermal_bridge_width 0.5))\n    (polygon (pts ",
            string(&z.net),
            layer_name(z.layer),
            uuid(&format!("zone {i}")),
            z.priority,
            num(rules.clearance),
            num(rules.zone_min_thickness),
            if fill.is_some() { " yes" } else { "" },
        )
        .ok();
        xy(&mut s, &z.outline);
        s.push_str("))");
        for poly in fill.map(|f| f.polygons.as_slice()).unwrap_or_default() {
            write!(
                s,
                "\n    (filled_polygon (layer \"{}\") (pts ",
                layer_name(z.layer)
            )
            .ok();
            xy(&mut s, poly);
            s.push_str("))");
        }
        s.push_str(")\n");
    }
    for (i, n) in b.silk_bottom.iter().enumerate() {
        writeln!(
            s,
            "  (gr_text {} (at {} {}) (layer \"B.SilkS\") (tstamp {})\n    (effects (font (size {} {}) (thickness {})) (justify mirror)))",
            string(&n.text),
            fr.p(n.at),
            num(n.angle),
            uuid(&format!("silk {i}")),
            num(n.size),
            num(n.size),
            num(n.size * 0.15)
        )
        .ok();
    }
    for (i, n) in b.notes.iter().enumerate() {
        writeln!(
            s,
            "  (gr_text {} (at {}) (layer \"Cmts.User\") (tstamp {})\n    (effects (font (size {} {}) (thickness {})) (justify left)))",
            string(&n.text),
            fr.p(n.at),
            uuid(&format!("note {i}")),
            num(n.size),
            num(n.size),
            num(n.size * 0.15)
        )
        .ok();
    }
    s.push_str(")\n");
    s
}

fn layer_name(l: crate::board::CopperLayer) -> &'static str {
    match l {
        crate::board::CopperLayer::F => "F.Cu",
        crate::board::CopperLayer::B => "B.Cu",
    }
}

/// The `.kicad_pro` for a board file name: KiCad's DRC checks the board against the same
/// `rules` the layout was made with, and offers the widths it uses (data trace, the hinges'
/// gnd and vcc tracks) as presets.
pub(crate) fn project_text(
    board_file_name: &str,
    rules: &DesignRules,
    hinge: &HingeSpec,
) -> String {
    let pro = board_file_name.trim_end_matches(".kicad_pcb").to_string() + ".kicad_pro";
    let fields = [
        ("@FILENAME@", pro),
        ("@CLEARANCE@", num(rules.clearance)),
        ("@TRACK_WIDTH@", num(rules.trace_width)),
        ("@EDGE_CLEARANCE@", num(rules.edge_clearance)),
        ("@VIA_DIAMETER@", num(rules.via_diameter)),
        ("@VIA_DRILL@", num(rules.via_drill)),
        (
            "@VIA_ANNULAR@",
            num((rules.via_diameter - rules.via_drill) / 2.0),
        ),
        ("@MAX_ERROR@", num(rules.max_error)),
        ("@GND_WIDTH@", num(hinge.gnd_width(rules))),
        ("@VCC_WIDTH@", num(hinge.vcc_width(rules))),
    ];
    let mut text = include_str!("../../templates/board.kicad_pro").to_string();
    for (key, value) in fields {
        text = text.replace(key, &value);
    }
    text
}

/// Checks that a board path names a `.kicad_pcb` file.
pub(crate) fn check_board_name(path: &FsPath) -> Result<String, OutputError> {
    let fname = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if !fname.ends_with(".kicad_pcb") || fname.len() <= ".kicad_pcb".len() {
        return Err(OutputError::BadName {
            path: path.to_path_buf(),
            extension: "kicad_pcb".into(),
        });
    }
    Ok(fname)
}

/// `board.kicad_pcb` and `board.kicad_pro` beside it (KiCad reads the project only under the
/// board's own base name).
pub(crate) fn board_files(
    b: &Board,
    path: &FsPath,
    rules: &DesignRules,
    hinge: &HingeSpec,
) -> Result<Vec<OutFile>, OutputError> {
    let fname = check_board_name(path)?;
    Ok(vec![
        (path.to_path_buf(), board_text(b, rules).into_bytes()),
        (
            path.with_extension("kicad_pro"),
            project_text(&fname, rules, hinge).into_bytes(),
        ),
    ])
}

#[cfg(test)]
mod tests;
