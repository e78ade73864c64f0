//! Unit tests of the board emitter.

use super::*;
use crate::testmesh::{self, solved};

#[test]
fn emitted_board_has_every_module_in_chain_order_on_its_nets() {
    let s = solved(
        testmesh::regular_tetrahedron(40.0),
        "small",
        DesignRules::default(),
    );
    let mut board = Board::default();
    let out = emit(
        &mut board,
        &s.sheet,
        &s.hinge,
        &s.rules,
        &s.tasks,
        &s.layouts,
        &s.module,
        &s.connector,
        &crate::feeds::Feeds::per_patch(&s.sheet),
    );
    let n: usize = s.layouts.iter().map(|l| l.modules.len()).sum();
    assert_eq!(out.leds.len(), n);
    // LEDs numbered in chain order, each LED's DIN on the net the previous one's DOUT drives
    for (i, l) in out.leds.iter().enumerate() {
        assert_eq!(l.index, i);
        assert_eq!(l.reference, format!("D{}", i + 1));
        let fp = board
            .footprints
            .iter()
            .find(|f| f.reference == l.reference)
            .unwrap();
        let nets: Vec<&String> = fp.pad_nets.values().collect();
        assert!(nets.contains(&&net_name(i)), "{}: {nets:?}", l.reference);
        assert!(
            nets.contains(&&net_name(i + 1)),
            "{}: {nets:?}",
            l.reference
        );
    }
    // one LED and one capacitor per module, one connector
    assert_eq!(board.footprints.len(), 2 * n + 1);
    assert_eq!(
        board
            .footprints
            .iter()
            .filter(|f| f.reference == "J1")
            .count(),
        1
    );
    // a vcc and a gnd pour per face
    assert_eq!(board.zones.len(), 2 * s.mesh.faces.len());
    // data tracks at the rules' width; every hinge's copper at the hinge's widths
    assert!(
        board
            .tracks
            .iter()
            .filter(|t| t.net.starts_with('D'))
            .all(|t| t.width == s.rules.trace_width)
    );
    let hinges: usize = s.sheet.patches.iter().map(|p| p.hinges.len()).sum();
    let gnd_w = s.hinge.gnd_width(&s.rules);
    let vcc_w = s.hinge.vcc_width(&s.rules);
    assert_eq!(
        board
            .tracks
            .iter()
            .filter(|t| t.width == gnd_w && t.net == "GND")
            .count(),
        2 * hinges
    );
    assert_eq!(
        board
            .tracks
            .iter()
            .filter(|t| t.width == vcc_w && t.net == "VCC")
            .count(),
        2 * hinges
    );
}
