//! Unit tests of `footprint`.

use super::*;
use crate::board::PlacedFootprint;

/// Removes `(tstamp …)` groups (unquoted uuids are not lexpr-readable).
fn strip_tstamps(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find("(tstamp ") {
        out.push_str(&rest[..i]);
        let j = rest[i..].find(')').unwrap();
        rest = &rest[i + j + 1..];
    }
    out.push_str(rest);
    out
}

fn inst(fp: &Footprint, at: DVec2, angle: f64) -> PlacedFootprint {
    PlacedFootprint {
        footprint: fp.name.clone(),
        reference: "REF**".into(),
        value: fp
            .texts
            .iter()
            .find(|t| t.kind == "value")
            .map(|t| t.text.clone())
            .unwrap_or_default(),
        at,
        angle,
        pad_nets: fp
            .pads
            .iter()
            .map(|p| (p.number.clone(), "GND".to_string()))
            .collect(),
        properties: [("LCSC".to_string(), "C1".to_string())].into(),
        bom: Default::default(),
    }
}

#[test]
fn library_parses() {
    let lib = library();
    assert_eq!(lib.len(), FILES.len());
    let c = get("C_0603_1608Metric").unwrap();
    assert_eq!(c.pads.len(), 2);
    assert_eq!(c.pads[0].roundrect_rratio, Some(0.25));
    assert_eq!(c.pads[1].at, DVec2::new(0.775, 0.0));
    let h = get("pcbend:PinHeader_1x04_P2.54mm_Vertical").unwrap();
    assert_eq!(h.pads[3].at, DVec2::new(0.0, 7.62));
    assert_eq!(h.pads[0].shape, "rect");
    assert_eq!(h.pads[1].shape, "oval");
    assert_eq!(h.pads[2].drill, Some(1.0));
    assert_eq!(h.pads[2].kind, PadKind::ThruHole);
    let w = get("LED_WS2812B_PLCC4_5.0x5.0mm_P3.2mm").unwrap();
    assert_eq!(w.pad("1").unwrap().at, DVec2::new(-2.45, -1.65));
    assert_eq!(w.pad("1").unwrap().size, DVec2::new(1.5, 0.9));
    for f in lib {
        // parts have a model and a courtyard; the panel's marks and holes (no numbered
        // pad) have neither, as in KiCad's own fiducials
        if f.pads.iter().any(|p| !p.number.is_empty()) {
            assert!(
                f.model
                    .as_ref()
                    .unwrap()
                    .path
                    .starts_with("${KICAD9_3DMODEL_DIR}/")
            );
            assert!(f.courtyard().is_some(), "{} has a courtyard", f.name);
        }
        for t in &f.texts {
            assert!(t.size.y >= 0.3 && t.thickness >= 0.075);
            assert_ne!(t.layer, "F.SilkS");
        }
    }
    assert!(get("nope").is_none());
}

/// Silkscreen keeps >= 0.15 mm from every pad (pads as rectangles, silk as thick lines).
#[test]
fn silk_clears_pads() {
    for f in library() {
        for g in f.graphics.iter().filter(|g| g.layer == "F.SilkS") {
            let segs: Vec<(DVec2, DVec2)> = match &g.shape {
                Shape::Line { start, end } => vec![(*start, *end)],
                _ => panic!("only silk lines expected"),
            };
            for (a, b) in segs {
                for p in &f.pads {
                    let h = p.size / 2.0;
                    // distance from segment to rectangle: sample the segment finely
                    let mut dmin = f64::MAX;
                    for k in 0..=1000 {
                        let q = a + (b - a) * (k as f64 / 1000.0) - p.at;
                        let d = (q.abs() - h).max(DVec2::ZERO).length();
                        dmin = dmin.min(d);
                    }
                    assert!(
                        dmin - g.width / 2.0 >= 0.15 - 1e-9,
                        "{}: silk {a:?}-{b:?} is {dmin} from pad {}",
                        f.name,
                        p.number
                    );
                }
            }
        }
    }
}

#[test]
fn emit_round_trips() {
    for f in library() {
        let i = inst(f, DVec2::ZERO, 0.0);
        let nets = BTreeMap::from([("GND".to_string(), 1usize)]);
        let text = emit(f, &i, &|p| p, &nets, "t");
        assert!(text.contains("(net 1 \"GND\")"));
        assert!(text.contains("(property \"LCSC\" \"C1\")"));
        let back = parse(&strip_tstamps(&text)).unwrap();
        assert_eq!(back.name, f.name);
        assert_eq!(back.pads, f.pads);
        assert_eq!(back.graphics, f.graphics);
        assert_eq!(back.texts, f.texts);
        assert_eq!(back.attr, f.attr);
        assert_eq!(back.model, f.model);
        assert_eq!(back.descr, f.descr);
    }
}

#[test]
fn emit_angles_are_absolute_positions_local() {
    let c = get("C_0603_1608Metric").unwrap();
    let i = inst(c, DVec2::new(3.0, 4.0), 90.0);
    let text = emit(
        c,
        &i,
        &|p| DVec2::new(p.x + 100.0, 50.0 - p.y),
        &BTreeMap::new(),
        "k",
    );
    assert!(text.contains("(at 103 46 90)"), "{text}");
    assert!(
        text.contains("(pad \"1\" smd roundrect (at -0.775 0 90)"),
        "{text}"
    );
    let i = inst(c, DVec2::ZERO, -45.0);
    let text = emit(c, &i, &|p| p, &BTreeMap::new(), "k");
    assert!(
        text.contains("(pad \"2\" smd roundrect (at 0.775 0 -45)"),
        "{text}"
    );
    assert!(!text.contains("(net "));
}

#[test]
fn pad_positions_match_kicad_formula() {
    let (x0, y0) = (100.0, 80.0);
    let to_page = |p: DVec2| DVec2::new(p.x + x0, y0 - p.y);
    let at = DVec2::new(12.5, -3.25);
    for f in library() {
        for ang in [0.0f64, 90.0, 30.0, -45.0, 180.0] {
            let got = pad_positions(f, at, ang);
            let fpage = to_page(at);
            let (s, c) = ang.to_radians().sin_cos_det();
            for (p, (num_, pos)) in f.pads.iter().zip(&got) {
                assert_eq!(&p.number, num_);
                // KICAD-NOTES §6: X = fx + px·cosθ + py·sinθ, Y = fy − px·sinθ + py·cosθ
                let want = DVec2::new(
                    fpage.x + p.at.x * c + p.at.y * s,
                    fpage.y - p.at.x * s + p.at.y * c,
                );
                assert!((to_page(*pos) - want).length() < 1e-9, "{} {ang}", f.name);
            }
        }
    }
    // NOTES example: C at page (20,10) rot 90 → pad 1 at page (20, 10.775)
    let c = get("C_0603_1608Metric").unwrap();
    let sheet_at = DVec2::new(20.0 - x0, y0 - 10.0);
    let p = pad_positions(c, sheet_at, 90.0);
    assert!((to_page(p[0].1) - DVec2::new(20.0, 10.775)).length() < 1e-9);
    assert!((to_page(p[1].1) - DVec2::new(20.0, 9.225)).length() < 1e-9);
}

#[test]
fn library_written_byte_identical() {
    let dir = std::env::temp_dir().join(format!("pcbend-fplib-{}", std::process::id()));
    let files = write_library(&dir).unwrap();
    assert_eq!(files.len(), FILES.len() + 1);
    for (stem, text) in FILES {
        let p = dir.join(format!("footprints/pcbend.pretty/{stem}.kicad_mod"));
        assert_eq!(std::fs::read_to_string(p).unwrap(), text);
    }
    let t = std::fs::read_to_string(dir.join("fp-lib-table")).unwrap();
    assert!(t.contains("${KIPRJMOD}/footprints/pcbend.pretty"));
    std::fs::remove_dir_all(&dir).ok();
}
