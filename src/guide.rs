//! What the maker needs to put a design together, besides the files a fab reads: the face
//! numbers shared by the support (engraved) and the board (bottom silkscreen), the connector
//! pockets the support gets, and a hinge-order hint for the fab notes.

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
/// sheet (mirrored, as bottom text is).
pub(crate) fn face_note(f: &PlacedFace, runs: &str) -> Note {
    let c = (f.trimmed[0] + f.trimmed[1] + f.trimmed[2]) / 3.0;
    let text = if runs.is_empty() {
        face_number(f.face)
    } else {
        format!("{}\n{runs}", face_number(f.face))
    };
    Note {
        text,
        at: c,
        size: SILK_NUMBER_SIZE,
        angle: 0.0,
    }
}

/// Face numbers on a board without LEDs (outline only).
pub(crate) fn number_faces(board: &mut Board, sheet: &Sheet) {
    for p in &sheet.patches {
        for f in &p.faces {
            board.silk_bottom.push(face_note(f, ""));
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

#[cfg(test)]
mod tests {
    use super::*;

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
