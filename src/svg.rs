//! Debug drawing of the sheet (`--dump-stages DIR`): trimmed faces with their mesh index,
//! hinge tracks, and the Edge.Cuts outline, in millimetres (y up flipped for SVG).

use crate::fmath::Det as _;
use std::fmt::Write;

use glam::DVec2;

use crate::board::Board;
use crate::hinge::HingeSpec;
use crate::unfold::Sheet;

/// `layouts`: placed modules (blue rectangles) and data traces (red) of the circuit stage.
pub(crate) fn sheet_svg(
    sheet: &Sheet,
    board: &Board,
    spec: &HingeSpec,
    layouts: &[crate::circuit::solve::FaceLayout],
) -> String {
    let bb = board.bbox();
    let (w, h) = (bb.max.x - bb.min.x + 10.0, bb.max.y - bb.min.y + 10.0);
    let p = |q: DVec2| format!("{:.3},{:.3}", q.x - bb.min.x + 5.0, bb.max.y - q.y + 5.0);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.1}mm\" height=\"{h:.1}mm\" viewBox=\"0 0 {w:.3} {h:.3}\">\n"
    );
    for patch in &sheet.patches {
        for f in &patch.faces {
            let pts: Vec<String> = f.trimmed.iter().map(|&q| p(q)).collect();
            writeln!(
                s,
                "<polygon points=\"{}\" fill=\"#cde\" stroke=\"none\"/>",
                pts.join(" ")
            )
            .ok();
            let c = (f.trimmed[0] + f.trimmed[1] + f.trimmed[2]) / 3.0;
            let (x, y) = p(c)
                .split_once(',')
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .unwrap_or_default();
            writeln!(
                s,
                "<text x=\"{x}\" y=\"{y}\" font-size=\"3\" text-anchor=\"middle\">{}</text>",
                f.face
            )
            .ok();
        }
        for hg in &patch.hinges {
            let pts: Vec<String> = spec
                .track_hull(hg.kind, hg.length)
                .into_iter()
                .map(|q| p(hg.to_sheet(q)))
                .collect();
            let col = match hg.kind {
                crate::hinge::HingeKind::Full => "#f96",
                crate::hinge::HingeKind::Half => "#9c6",
            };
            writeln!(
                s,
                "<polygon points=\"{}\" fill=\"{col}\" opacity=\"0.6\"/>",
                pts.join(" ")
            )
            .ok();
        }
    }
    for l in layouts {
        for r in l.modules.iter().chain(l.connector.iter()) {
            let (c, sn) = (r.angle.cos_det(), r.angle.sin_det());
            let h = r.size / 2.0;
            let pts: Vec<String> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(a, b)| {
                    let q = DVec2::new(a * h.x, b * h.y);
                    p(r.centre + DVec2::new(q.x * c - q.y * sn, q.x * sn + q.y * c))
                })
                .collect();
            writeln!(
                s,
                "<polygon points=\"{}\" fill=\"none\" stroke=\"#36c\" stroke-width=\"0.1\"/>",
                pts.join(" ")
            )
            .ok();
        }
        for link in &l.links {
            let pts: Vec<String> = link.iter().map(|&q| p(q)).collect();
            writeln!(
                s,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"#c33\" stroke-width=\"0.2\"/>",
                pts.join(" ")
            )
            .ok();
        }
    }
    for c in &board.edge_cuts {
        let pts: Vec<String> = c.polyline(0.1).into_iter().map(p).collect();
        writeln!(
            s,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"#000\" stroke-width=\"0.1\"/>",
            pts.join(" ")
        )
        .ok();
    }
    s.push_str("</svg>\n");
    s
}
