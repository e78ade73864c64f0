//! Every footprint pcbend ships against its counterpart in KiCad 9's official library
//! (`kicad-footprints`): same pad count, the same pad numbers at the same positions (so the
//! numbering order and pitch agree), the same pad sizes, kinds and drills. An assembler puts
//! a part's pin 1 on the pad numbered 1: a footprint that numbers its pads differently from
//! KiCad's builds a dead board.

mod common;

use pcbend::testing::kicad::footprint::{self, Footprint};

/// Ours → KiCad 9's library footprint (`LIBRARY.pretty/NAME`).
const COUNTERPARTS: [(&str, &str); 5] = [
    (
        "LED_SK6805-EC15_1.5x1.5mm",
        "LED_SMD.pretty/LED_SK6812_EC15_1.5x1.5mm",
    ),
    (
        "LED_WS2812B_PLCC4_5.0x5.0mm_P3.2mm",
        "LED_SMD.pretty/LED_WS2812B_PLCC4_5.0x5.0mm_P3.2mm",
    ),
    (
        "C_0603_1608Metric",
        "Capacitor_SMD.pretty/C_0603_1608Metric",
    ),
    (
        "PinHeader_1x04_P2.54mm_Vertical",
        "Connector_PinHeader_2.54mm.pretty/PinHeader_1x04_P2.54mm_Vertical",
    ),
    (
        "Fiducial_1mm_Mask2mm",
        "Fiducial.pretty/Fiducial_1mm_Mask2mm",
    ),
];

/// The fab panel's bare holes, which KiCad's library has no footprint for: one unnumbered
/// non-plated pad each, as large as its drill (no copper), with the drill in the name.
const OWN_HOLES: [(&str, f64); 2] = [
    ("MouseBite_NPTH_0.5mm", 0.5),
    ("ToolingHole_NPTH_1.152mm", 1.152),
];

#[test]
fn panel_holes_are_bare_npth_drills() {
    for (name, drill) in OWN_HOLES {
        let f = footprint::get(name).unwrap_or_else(|| panic!("{name} not shipped"));
        assert_eq!(f.pads.len(), 1, "{name}");
        let p = &f.pads[0];
        assert_eq!(p.kind, footprint::PadKind::NpThruHole, "{name}");
        assert_eq!(p.number, "", "{name}: no net can reach it");
        assert_eq!(p.drill, Some(drill), "{name}");
        assert_eq!(p.size, glam::DVec2::splat(drill), "{name}: no copper ring");
    }
}

fn kicad(dir: &std::path::Path, rel: &str) -> Footprint {
    let p = dir.join(format!("{rel}.kicad_mod"));
    let text = String::from_utf8(common::read(&p)).unwrap();
    footprint::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn every_shipped_footprint_matches_kicad_9s_library() {
    let Some(dir) = common::kicad_footprints("every_shipped_footprint_matches_kicad_9s_library")
    else {
        return;
    };
    let ours = footprint::library();
    assert_eq!(
        ours.len(),
        COUNTERPARTS.len() + OWN_HOLES.len(),
        "a shipped footprint has no counterpart"
    );
    for (name, rel) in COUNTERPARTS {
        let a = footprint::get(name).unwrap_or_else(|| panic!("{name} not shipped"));
        let k = kicad(&dir, rel);
        assert_eq!(a.pads.len(), k.pads.len(), "{name}: pad count");
        for (pa, pk) in a.pads.iter().zip(&k.pads) {
            assert_eq!(pa.number, pk.number, "{name}: pad order");
            let d = (pa.at - pk.at).length();
            assert!(
                d < 1e-6,
                "{name} pad {}: at {} vs KiCad {}",
                pa.number,
                pa.at,
                pk.at
            );
            // KiCad 9 stores some pads turned 90 degrees with their size swapped: compare
            // the copper's extent on the board, not the stored numbers
            let ext = |p: &footprint::Pad| {
                if (p.angle.rem_euclid(180.0) - 90.0).abs() < 1e-9 {
                    glam::DVec2::new(p.size.y, p.size.x)
                } else {
                    p.size
                }
            };
            assert!(
                (ext(pa) - ext(pk)).length() < 1e-6,
                "{name} pad {}: size {} vs KiCad {}",
                pa.number,
                ext(pa),
                ext(pk)
            );
            assert_eq!(pa.kind, pk.kind, "{name} pad {}: kind", pa.number);
            assert_eq!(pa.drill, pk.drill, "{name} pad {}: drill", pa.number);
            assert_eq!(
                (pa.solder_mask_margin, pa.clearance),
                (pk.solder_mask_margin, pk.clearance),
                "{name} pad {}: local mask margin and clearance",
                pa.number
            );
        }
        let model = |f: &Footprint| f.model.as_ref().map(|m| (m.path.clone(), m.rotate));
        assert_eq!(model(a), model(&k), "{name}: 3D model and its rotation");
    }
}
