//! What the maker needs to put a design together, besides the files a fab reads: the face
//! numbers shared by the support (engraved) and the board (bottom silkscreen), the connector
//! pockets the support gets, and a hinge-order hint for the fab notes.

use crate::fmath::Det as _;
use glam::DVec2;

use crate::board::{Board, Note};
use crate::mesh::Mesh;
use crate::support::{Channel, FaceLabel, Pocket, Support};
use crate::unfold::{PlacedFace, Sheet};

/// Height of the face numbers on the bottom silkscreen, mm (the LED runs below them keep
/// their 1 mm).
pub(crate) const SILK_NUMBER_SIZE: f64 = 1.0;

/// The number a face carries on the support and on the board: its 0-based mesh index, as in
/// every message and in `--dump-stages`.
pub(crate) fn face_number(face: usize) -> String {
    face.to_string()
}

/// The bottom-silkscreen label of face `f`: its number, then `runs` (the LEDs it carries,
/// one run a line; empty for none), at the trimmed triangle's centroid, upright in the
/// sheet (mirrored, as bottom text is). A label must stay clear of the board's edges and of
/// the silkscreen already there (`avoid`: the connector's pin labels) — KiCad's DRC flags
/// silkscreen clipped by the edge or overlapping. When the whole text does not fit at the
/// centroid it moves toward a corner, then turns along the face's longest edge, then drops
/// the runs, then goes (a long thin face).
pub(crate) fn face_note(f: &PlacedFace, runs: &str, avoid: &[Note]) -> Option<Note> {
    let c = (f.trimmed[0] + f.trimmed[1] + f.trimmed[2]) / 3.0;
    let number = face_number(f.face);
    let full = if runs.is_empty() {
        number.clone()
    } else {
        format!("{number}\n{runs}")
    };
    let room = crate::geom::offset_triangle(f.trimmed, [SILK_EDGE_MARGIN; 3])?;
    let along = longest_edge_angle(&f.trimmed);
    let spots: Vec<DVec2> = std::iter::once(c)
        .chain(
            [0.25, 0.5]
                .iter()
                .flat_map(|&t| f.trimmed.iter().map(move |&v| c.lerp(v, t))),
        )
        .collect();
    let others: Vec<[DVec2; 4]> = avoid
        .iter()
        .map(|n| text_box(&n.text, n.size, n.at, n.angle))
        .collect();
    for text in [&full, &number] {
        for angle in [0.0, along] {
            for &at in &spots {
                let b = text_box(text, SILK_NUMBER_SIZE, at, angle);
                let clear =
                    (others.iter()).all(|o| crate::geom::convex_distance(&b, o) >= SILK_GAP);
                if clear && inside(&b, &room) {
                    return Some(Note {
                        text: text.clone(),
                        at,
                        size: SILK_NUMBER_SIZE,
                        angle,
                    });
                }
            }
        }
    }
    None
}

/// Space kept between two silkscreen texts, mm.
const SILK_GAP: f64 = 0.2;

/// How far a face label stays inside the trimmed triangle, mm: the copper-to-edge margin
/// the fabs ask for, which also keeps silk off the cut.
const SILK_EDGE_MARGIN: f64 = 0.3;

/// Advance of one character of KiCad's stroke font and its line pitch, in text heights: a
/// generous bound of the glyph widths (digits and capitals are narrower) and KiCad's
/// interline ratio (`INTERLINE_PITCH_RATIO`, 1.61).
const CHAR_ADVANCE: f64 = 0.95;
const LINE_PITCH: f64 = 1.62;

/// The box of `text` of height `size` centred at `at` and turned by `angle` degrees, as a
/// counter-clockwise quad.
fn text_box(text: &str, size: f64, at: DVec2, angle: f64) -> [DVec2; 4] {
    let lines: Vec<&str> = text.lines().collect();
    let chars = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let pen = size * 0.15;
    let w = chars * size * CHAR_ADVANCE + pen;
    let h = size * (1.0 + LINE_PITCH * (lines.len().max(1) - 1) as f64) + pen;
    let (sn, cs) = angle.to_radians().sin_cos_det();
    let turn = |v: DVec2| DVec2::new(v.x * cs - v.y * sn, v.x * sn + v.y * cs);
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(sx, sy)| at + turn(DVec2::new(sx * w / 2.0, sy * h / 2.0)))
}

/// Whether every corner of `quad` lies in the triangle `room`.
fn inside(quad: &[DVec2; 4], room: &[DVec2; 3]) -> bool {
    let side = crate::geom::orient(room[0], room[1], room[2]).signum();
    quad.iter()
        .all(|&q| (0..3).all(|i| crate::geom::orient(room[i], room[(i + 1) % 3], q) * side >= 0.0))
}

/// The direction of the longest edge of `t`, in degrees within (-90, 90] (text reads left
/// to right or bottom to top).
fn longest_edge_angle(t: &[DVec2; 3]) -> f64 {
    let e = (0..3)
        .map(|i| t[(i + 1) % 3] - t[i])
        .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
        .unwrap_or(DVec2::X);
    let mut a = e.y.atan2_det(e.x).to_degrees();
    if a <= -90.0 {
        a += 180.0;
    } else if a > 90.0 {
        a -= 180.0;
    }
    a
}

/// Face numbers on a board without LEDs (outline only).
pub(crate) fn number_faces(board: &mut Board, sheet: &Sheet) {
    for p in &sheet.patches {
        for f in &p.faces {
            board.silk_bottom.extend(face_note(f, "", &[]));
        }
    }
}

/// The engraved number of every face, standing the way the board's bottom text on that
/// face does (the sheet's +y folded onto the face).
pub(crate) fn face_labels(mesh: &Mesh, sheet: &Sheet) -> Vec<FaceLabel> {
    (0..mesh.faces.len())
        .map(|f| {
            let t = sheet.face(f).trimmed;
            let c = (t[0] + t[1] + t[2]) / 3.0;
            let up = sheet.to_mesh(mesh, f, c + DVec2::Y) - sheet.to_mesh(mesh, f, c);
            FaceLabel {
                face: f,
                text: face_number(f),
                up,
            }
        })
        .collect()
}

/// The pocket under every patch's connector: its pins where the written board has them
/// (the connector footprint's pads, folded onto the connector face), each pin's pad size,
/// and `depth`, how far its pins and solder reach behind the board. `connectors` gives each
/// connector's face and reference (`J1`, …); one the board does not carry (`--place-only`)
/// gets no pocket.
pub(crate) fn pockets(
    mesh: &Mesh,
    sheet: &Sheet,
    board: &Board,
    connectors: &[(usize, String)],
    depth: f64,
) -> Result<Vec<Pocket>, String> {
    let mut out = Vec::new();
    for (face, reference) in connectors {
        let Some(fp) = board.footprints.iter().find(|f| &f.reference == reference) else {
            continue; // --place-only: nothing was assembled
        };
        let lib = crate::kicad::footprint::get(&fp.footprint)
            .ok_or_else(|| format!("no footprint {}", fp.footprint))?;
        let pins = crate::kicad::footprint::pad_positions(lib, fp.at, fp.angle)
            .into_iter()
            .map(|(_, p)| sheet.to_mesh(mesh, *face, p))
            .collect();
        let pad = (lib.pads.iter())
            .map(|p| p.size.max_element())
            .fold(0.0, f64::max);
        out.push(Pocket {
            face: *face,
            pins,
            pad,
            depth,
        });
    }
    Ok(out)
}

/// The hinge-order hint of the fab notes: per patch, glue the connector face first (its
/// header pins drop into the support's pocket, which locates it), then fold the hinges
/// breadth-first from it: every fold lays a face next to one already glued, nearest the
/// connector first (ties in the board's own face order). A hint, not a proof that no other
/// order is easier.
pub(crate) fn fold_order(mesh: &Mesh, sheet: &Sheet, support: Option<&Support>) -> String {
    let mut s = String::from(
        "\nAssembly (a hint)\n-----------------\n\
         Every face's number is engraved on the support and printed on the board's back \
         (bottom silkscreen, first line of the face's label): glue each face onto its number.\n",
    );
    for (pi, p) in sheet.patches.iter().enumerate() {
        let order_of = |face: usize| p.faces.iter().position(|f| f.face == face);
        let mut hinges: Vec<_> = p.hinges.iter().collect();
        hinges.sort_by_key(|h| {
            let child = order_of(h.child).unwrap_or(usize::MAX);
            (p.faces.get(child).map_or(usize::MAX, |f| f.depth), child)
        });
        s += &format!(
            "Patch {}: glue face {} first (it carries the connector J{}",
            pi + 1,
            p.root,
            pi + 1
        );
        if let Some(sp) = support
            && let Some(pk) = sp.pockets.iter().find(|k| k.face == p.root)
        {
            s += &match pk.channel {
                Channel::Back => {
                    ": its pins go into the support's pocket; the wires leave at the back"
                        .to_string()
                }
                Channel::Through { exit_face } => format!(
                    ": its pins go into the support's slot; lead the wires through it to face \
                     {exit_face} on the far side before gluing"
                ),
                Channel::Hollow { exit_face: Some(f) } => format!(
                    ": its pins go into the support's pocket; lead the wires through the hollow \
                     and out of face {f} before gluing"
                ),
                Channel::Hollow { exit_face: None } => {
                    ": its pins go into the support's pocket, the wires into the hollow".into()
                }
                Channel::Blind => ": its pins go into the support's (blind) pocket".into(),
            };
        }
        s += "), then fold the hinges in this order, each onto a face already glued:\n";
        for (i, h) in hinges.iter().enumerate() {
            s += &format!(
                "  {:>3}. edge {:>4}: face {} -> face {} ({:.1} deg, {:?} hinge)\n",
                i + 1,
                h.edge,
                h.parent,
                h.child,
                mesh.bend_angle(h.edge).to_degrees(),
                h.kind
            );
        }
    }
    s
}

/// How the parts of a support cut to fit the printer (`--max-print`) go together; `files`
/// names each part's STL.
pub(crate) fn support_parts(parts: &crate::support::parts::Parts, files: &[String]) -> String {
    use crate::support::print;
    let n = parts.parts.len();
    let mut s = format!(
        "\nThe support in {n} printed part{}, each file in its print pose\n\
         ------------------------------------------------------\n",
        if n == 1 { "" } else { "s" },
    );
    for (k, p) in parts.parts.iter().enumerate() {
        let joins: Vec<String> = p.joins.iter().map(|j| j.to_string()).collect();
        s += &format!(
            "Part {} ({}): {:.0} x {:.0} x {:.0} mm{}{}\n",
            k + 1,
            files.get(k).map_or("", |f| f.as_str()),
            p.size.x,
            p.size.y,
            p.size.z,
            if p.orientation.cut_face_down {
                ", printed on a cut face"
            } else {
                ""
            },
            if joins.is_empty() {
                String::new()
            } else {
                format!(", joins part {}", joins.join(", "))
            },
        );
    }
    if !parts.joints.is_empty() {
        s += &format!(
            "Joints: each pin hole takes a {:.1} mm piece of {} mm filament, glued into one \
             face; glue the faces together, matching the engraved numbers (\"3-5\" on part 3 \
             meets \"5-3\" on part 5). Joints without pins are glued face to face, lined up \
             by the outside.\n",
            print::PIN_LENGTH,
            print::PIN_DIAMETER,
        );
        for j in &parts.joints {
            s += &format!(
                "  part {} - part {}: {} pin{}{}\n",
                j.a,
                j.b,
                j.pins,
                if j.pins == 1 { "" } else { "s" },
                if j.labelled { ", numbered" } else { "" },
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_notes_list_each_part_with_its_file_and_each_joint_with_its_pins() {
        let mesh = crate::testmesh::icosahedron(35.0);
        let (solid, _) =
            crate::support::build_support(&mesh, &[], &crate::support::SupportOptions::default())
                .unwrap();
        let vol = "40x40x40".parse().unwrap();
        let parts = crate::support::parts::cut_to_fit(&solid, &mesh, vol).unwrap();
        let files: Vec<String> = (1..=parts.parts.len())
            .map(|k| format!("ico-support-p{k}.stl"))
            .collect();
        let text = support_parts(&parts, &files);
        for (k, f) in files.iter().enumerate() {
            assert!(text.contains(&format!("Part {} ({f}): ", k + 1)), "{text}");
        }
        assert!(text.contains("9.5 mm piece of 1.75 mm filament"), "{text}");
        let joint_lines = text.lines().filter(|l| l.starts_with("  part ")).count();
        assert_eq!(joint_lines, parts.joints.len());
    }

    use super::*;

    fn face(trimmed: [DVec2; 3]) -> PlacedFace {
        PlacedFace {
            face: 12,
            to_sheet: crate::unfold::Rigid2 {
                rot: DVec2::X,
                t: DVec2::ZERO,
            },
            untrimmed: trimmed,
            trimmed,
            offsets: [0.0; 3],
            parent_edge: None,
            depth: 0,
        }
    }

    /// A roomy face keeps its whole label upright; a long thin one turns it along its long
    /// edge, then keeps only the number; a sliver gets none. Every label kept fits.
    #[test]
    fn face_labels_stay_inside_their_face() {
        let runs = "D1-14\nD173-178\nJ1 DOUT -> J2 DIN";
        let roomy = face([DVec2::ZERO, DVec2::new(40.0, 0.0), DVec2::new(20.0, 35.0)]);
        let n = face_note(&roomy, runs, &[]).unwrap();
        assert_eq!((n.text.lines().count(), n.angle), (4, 0.0));
        let thin = face([DVec2::ZERO, DVec2::new(16.0, 0.0), DVec2::new(8.0, 110.0)]);
        let n = face_note(&thin, runs, &[]).unwrap();
        assert!(n.angle.abs() > 80.0, "{n:?}");
        let thinner = face([DVec2::ZERO, DVec2::new(6.0, 0.0), DVec2::new(3.0, 110.0)]);
        let n = face_note(&thinner, runs, &[]).unwrap();
        assert_eq!(n.text, "12");
        let sliver = face([DVec2::ZERO, DVec2::new(1.5, 0.0), DVec2::new(0.75, 30.0)]);
        assert_eq!(face_note(&sliver, runs, &[]), None);
        for f in [&roomy, &thin, &thinner] {
            let n = face_note(f, runs, &[]).unwrap();
            let room = crate::geom::offset_triangle(f.trimmed, [SILK_EDGE_MARGIN; 3]).unwrap();
            assert!(inside(&text_box(&n.text, n.size, n.at, n.angle), &room));
        }
        // a pin label at the centroid moves the face label off it
        let pin = Note {
            text: "VCC".into(),
            at: DVec2::new(20.0, 35.0 / 3.0),
            size: 0.6,
            angle: 0.0,
        };
        let n = face_note(&roomy, runs, std::slice::from_ref(&pin)).unwrap();
        assert_ne!(n.at, pin.at);
        let (a, b) = (
            text_box(&n.text, 1.0, n.at, n.angle),
            text_box("VCC", 0.6, pin.at, 0.0),
        );
        assert!(crate::geom::convex_distance(&a, &b) >= SILK_GAP);
    }

    #[test]
    fn fold_order_lists_every_hinge_parent_before_child() {
        let mesh = crate::testmesh::icosahedron(35.0);
        let (sheet, _) = crate::unfold::unfold(
            &mesh,
            &crate::unfold::UnfoldOptions::default(),
            &crate::rules::DesignRules::default(),
        )
        .unwrap();
        let text = fold_order(&mesh, &sheet, None);
        let mut glued = vec![sheet.patches[0].root];
        let mut n = 0;
        for line in text.lines().filter(|l| l.contains(" -> face ")) {
            let w: Vec<&str> = line.split_whitespace().collect();
            let parent: usize = w[4].parse().unwrap();
            let child: usize = w[7].parse().unwrap();
            assert!(glued.contains(&parent), "{line}: parent not glued yet");
            glued.push(child);
            n += 1;
        }
        assert_eq!(
            n,
            sheet.hinge_count(crate::hinge::HingeKind::Half)
                + sheet.hinge_count(crate::hinge::HingeKind::Full)
        );
        assert_eq!(glued.len(), mesh.faces.len());
    }
}
