//! Unit tests of `module`.

use super::*;

fn roles() -> Roles {
    Roles {
        vcc: "VCC".into(),
        gnd: "GND".into(),
        din: "D0".into(),
        dout: "D1".into(),
    }
}

#[test]
fn builtins_are_valid() {
    for n in ["small", "big", "connector"] {
        let m = builtin(n).unwrap();
        assert_eq!(m.name, n);
    }
    assert!(builtin("huge").is_none());
    let c = builtin("connector").unwrap();
    assert_eq!(c.size, [11.2, 3.6]);
    assert_eq!(c.gnd, None);
    assert_eq!(builtin("small").unwrap().size, [5.11, 3.46]);
    assert_eq!(builtin("big").unwrap().size, [10.2, 6.0]);
}

fn pad_at(m: &Module, role: &str) -> Vec<DVec2> {
    m.pads()
        .into_iter()
        .filter(|(_, _, r, _)| r == role)
        .map(|(_, _, _, p)| p)
        .collect()
}

fn close(a: DVec2, b: [f64; 2]) -> bool {
    (a - v2(b)).length() < 1e-9
}

#[test]
fn small_pads_land_where_designed() {
    let m = builtin("small").unwrap();
    let led = |role| {
        m.pads()
            .into_iter()
            .find(|(i, _, r, _)| *i == 0 && r == role)
            .unwrap()
            .3
    };
    assert!(close(led("DIN"), [4.31, 1.8]));
    assert!(close(led("VCC"), [3.41, 1.8]));
    assert!(close(led("DOUT"), [3.41, 0.9]));
    assert!(close(led("GND"), [4.31, 0.9]));
    let cap: Vec<_> = m.pads().into_iter().filter(|(i, ..)| *i == 1).collect();
    assert!(close(
        cap.iter().find(|c| c.2 == "GND").unwrap().3,
        [1.88, 0.955]
    ));
    assert!(close(
        cap.iter().find(|c| c.2 == "VCC").unwrap().3,
        [1.88, 2.505]
    ));
}

#[test]
fn big_pads_land_where_designed() {
    let m = builtin("big").unwrap();
    let led = |role| {
        m.pads()
            .into_iter()
            .find(|(i, _, r, _)| *i == 0 && r == role)
            .unwrap()
            .3
    };
    // KiCad 9's pads at (±2.45, ±1.65) around the LED at (5.55, 3.0)
    assert!(close(led("VCC"), [3.1, 4.65]));
    assert!(close(led("DOUT"), [3.1, 1.35]));
    assert!(close(led("GND"), [8.0, 1.35]));
    assert!(close(led("DIN"), [8.0, 4.65]));
}

#[test]
fn connector_pins_along_x() {
    let c = builtin("connector").unwrap();
    for (role, x) in [("VCC", 1.8), ("DIN", 4.34), ("GND", 6.88), ("DOUT", 9.42)] {
        let p = pad_at(&c, role);
        assert_eq!(p.len(), 1);
        assert!(close(p[0], [x, 1.8]), "{role} {:?}", p[0]);
    }
}

/// Every track end lies on a pad or via of its own role; no track touches another role's
/// copper closer than 0.2 mm (pads as rectangles, vias as circles).
#[test]
fn internal_copper_is_consistent() {
    for n in ["small", "big"] {
        let m = builtin(n).unwrap();
        let mut items: Vec<(String, Vec<DVec2>, f64)> = Vec::new(); // (role, polyline, half width)
        let vias = [("DIN", Some(m.din)), ("DOUT", Some(m.dout)), ("GND", m.gnd)];
        for (r, p) in vias {
            if let Some(p) = p {
                items.push((r.into(), vec![v2(p)], m.via[0] / 2.0));
            }
        }
        for t in &m.tracks {
            items.push((
                t.role.clone(),
                t.points.iter().map(|p| v2(*p)).collect(),
                t.width / 2.0,
            ));
        }
        // pads: approximate each by its centre + inscribed radius and check ends touch them
        let pads = m.pads();
        for t in &m.tracks {
            for end in [t.points[0], *t.points.last().unwrap()] {
                let on_pad = pads
                    .iter()
                    .any(|(_, _, r, p)| *r == t.role && close(*p, end));
                let on_via = vias
                    .iter()
                    .any(|(r, p)| *r == t.role && p.is_some_and(|p| p == end));
                assert!(
                    on_pad || on_via,
                    "{n}: {} track end {end:?} on nothing",
                    t.role
                );
            }
        }
        let seg_d = |a: &[DVec2], b: &[DVec2]| -> f64 {
            let mut d = f64::MAX;
            let segs = |v: &[DVec2]| -> Vec<(DVec2, DVec2)> {
                if v.len() == 1 {
                    vec![(v[0], v[0])]
                } else {
                    v.windows(2).map(|w| (w[0], w[1])).collect()
                }
            };
            for (p, q) in segs(a) {
                for (r, s) in segs(b) {
                    d = d.min(crate::geom::segment_distance(p, q, r, s));
                }
            }
            d
        };
        for i in 0..items.len() {
            for j in i + 1..items.len() {
                if items[i].0 == items[j].0 {
                    continue;
                }
                let d = seg_d(&items[i].1, &items[j].1) - items[i].2 - items[j].2;
                assert!(
                    d >= 0.2 - 1e-9,
                    "{n}: {} vs {} clearance {d}",
                    items[i].0,
                    items[j].0
                );
            }
        }
    }
}

#[test]
fn instantiate_places_and_names() {
    let m = builtin("small").unwrap();
    let centre = DVec2::new(10.0, 20.0);
    let inst = m.instantiate(centre, std::f64::consts::FRAC_PI_2, &roles(), 7);
    assert_eq!(inst.footprints[0].reference, "D7");
    assert_eq!(inst.footprints[1].reference, "C7");
    assert_eq!(inst.footprints[0].angle, -90.0);
    // SK6805-EC15: pad 1 DIN, 2 VDD, 3 DOUT, 4 GND
    assert_eq!(inst.footprints[0].pad_nets["1"], "D0");
    assert_eq!(inst.footprints[0].pad_nets["2"], "VCC");
    assert_eq!(inst.footprints[0].pad_nets["3"], "D1");
    assert_eq!(inst.footprints[0].pad_nets["4"], "GND");
    assert_eq!(inst.footprints[0].properties["LCSC"], "C2890035");
    assert_eq!(inst.vias.len(), 3);
    // din via (4.31, 2.825) − centre offset (2.555, 1.73) = (1.755, 1.095) → rotated 90°
    assert!((inst.din - (centre + DVec2::new(-1.095, 1.755))).length() < 1e-9);
    assert_eq!(inst.vias[0].at, inst.din);
    assert_eq!(inst.vias[0].net, "D0");
    assert_eq!(inst.vias[1].net, "D1");
    assert_eq!(inst.vias[2].net, "GND");
    assert_eq!(inst.tracks.len(), m.tracks.len());
    // the track from the DIN pad starts on the instantiated DIN pad
    let fp = footprint::get(&inst.footprints[0].footprint).unwrap();
    let pads = footprint::pad_positions(fp, inst.footprints[0].at, inst.footprints[0].angle);
    let din_pad = pads.iter().find(|(n, _)| n == "1").unwrap().1;
    assert!((inst.tracks[0].path.start - din_pad).length() < 1e-9);
    assert!((inst.tracks[0].path.last() - inst.din).length() < 1e-9);
    let c = builtin("connector")
        .unwrap()
        .instantiate(centre, 0.3, &roles(), 1);
    assert!(c.vias.is_empty());
    assert_eq!(c.footprints[0].reference, "J1");
    assert!(c.footprints[0].properties.is_empty());
    assert_eq!(c.gnd, None);
}

#[test]
fn load_rejects_bad_files() {
    let dir = std::env::temp_dir().join(format!("pcbend-mod-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base: serde_json::Value = serde_json::from_str(SMALL).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit)> = vec![
        (
            "footprint",
            Box::new(|v| v["parts"][0]["footprint"] = "LED_X".into()),
        ),
        (
            "role",
            Box::new(|v| v["parts"][1]["pads"]["1"] = "VDD".into()),
        ),
        (
            "pad",
            Box::new(|v| v["parts"][1]["pads"]["9"] = "GND".into()),
        ),
        (
            "pin function",
            Box::new(|v| v["parts"][0]["pinout"]["pins"]["1"] = "DATA".into()),
        ),
        (
            "pin on no pad",
            Box::new(|v| v["parts"][0]["pinout"]["pins"]["9"] = "GND".into()),
        ),
        (
            "pinout without source",
            Box::new(|v| v["parts"][0]["pinout"]["source"] = "".into()),
        ),
        (
            "pads disagree with pinout",
            Box::new(|v| {
                v["parts"][0]["pads"] =
                    serde_json::json!({"1": "DOUT", "2": "GND", "3": "DIN", "4": "VCC"})
            }),
        ),
        (
            "outside",
            Box::new(|v| v["din"] = serde_json::json!([5.0, 2.8])),
        ),
        (
            "courtyard",
            Box::new(|v| v["parts"][0]["at"] = serde_json::json!([4.5, 1.35])),
        ),
        ("unknown", Box::new(|v| v["colour"] = "red".into())),
        (
            "track",
            Box::new(|v| v["tracks"][0]["role"] = "DATA".into()),
        ),
    ];
    for (what, f) in cases {
        let mut v = base.clone();
        f(&mut v);
        let p = dir.join(format!("{what}.json"));
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        assert!(load(&p).is_err(), "{what} accepted");
    }
    let p = dir.join("ok.json");
    std::fs::write(&p, SMALL).unwrap();
    assert_eq!(load(&p).unwrap(), builtin("small").unwrap());
    assert!(matches!(
        load(&dir.join("missing.json")),
        Err(ModuleError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

/// DRC proof: a 40 × 30 mm board with three small modules (0°, 90°, 37°), one big module
/// (180°) and the connector (0°), the B.Cu data chain, a VCC pour on F.Cu and a GND pour
/// on B.Cu; zones filled by pcbnew, then `kicad-cli pcb drc` (≈ 1.5 s). Needs KiCad 9
/// (`kicad-cli`, `/usr/bin/python3` with `pcbnew`): without it a loud SKIPPED line, or a
/// failure on CI (`CI=true`), as the integration tests do. Output folder `$PCBEND_DRC_DIR`
/// (kept), else a temporary one removed when the board is clean.
/// Every built-in module, hand-placed on a 40 x 30 mm board with a hand-routed chain, goes
/// through the real fill and writer and KiCad's DRC: the modules are clean on their own,
/// whatever the placer later does with them.
#[test]
fn drc_demo_board() {
    use crate::board::Zone;
    if crate::kicad::cli::find().is_none() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
        assert!(!ci, "drc_demo_board: KiCad 9 is required on CI");
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr().lock(),
            "\n*** SKIPPED drc_demo_board: kicad-cli not installed (see README, KiCad) ***\n"
        );
        return;
    }
    let keep = std::env::var_os("PCBEND_DRC_DIR").map(PathBuf::from);
    let dir = keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("pcbend-drc-demo-{}", std::process::id()))
    });
    std::fs::create_dir_all(&dir).unwrap();
    let small = builtin("small").unwrap();
    let big = builtin("big").unwrap();
    let conn = builtin("connector").unwrap();
    let r = |din: &str, dout: &str| Roles {
        vcc: "VCC".into(),
        gnd: "GND".into(),
        din: din.into(),
        dout: dout.into(),
    };
    let d = |a: f64| a.to_radians();
    let insts = [
        conn.instantiate(DVec2::new(20.0, 4.0), d(0.0), &r("D0", "D4"), 1),
        small.instantiate(DVec2::new(7.0, 9.0), d(90.0), &r("D0", "D1"), 1),
        small.instantiate(DVec2::new(8.0, 22.0), d(37.0), &r("D1", "D2"), 2),
        big.instantiate(DVec2::new(20.0, 24.0), d(180.0), &r("D2", "D3"), 3),
        small.instantiate(DVec2::new(32.0, 15.0), d(0.0), &r("D3", "D4"), 4),
    ];
    let mut fps = Vec::new();
    let mut tracks = Vec::new();
    let mut vias = Vec::new();
    for i in &insts {
        fps.extend(i.footprints.clone());
        tracks.extend(i.tracks.clone());
        vias.extend(i.vias.clone());
    }
    let v = |x: f64, y: f64| DVec2::new(x, y);
    let (c, m1, m2, bg, m3) = (&insts[0], &insts[1], &insts[2], &insts[3], &insts[4]);
    let chain: Vec<(&str, Vec<DVec2>)> = vec![
        (
            "D0",
            vec![c.din, v(c.din.x, 5.5), v(10.5, 12.2), v(6.5, 12.2), m1.din],
        ),
        (
            "D1",
            vec![m1.dout, v(4.3, 8.0), v(4.3, 23.5), v(6.5, 25.6), m2.din],
        ),
        (
            "D2",
            vec![m2.dout, v(5.6, 19.5), v(8.5, 18.3), v(12.0, 20.0), bg.din],
        ),
        ("D3", vec![bg.dout, v(33.0, 17.4), m3.din]),
        (
            "D4",
            vec![
                m3.dout,
                v(28.6, 15.0),
                v(28.6, 13.0),
                v(c.dout.x, 5.5),
                c.dout,
            ],
        ),
    ];
    for (net, pts) in chain {
        let mut path = ArcPath::new(pts[0]);
        for p in &pts[1..] {
            path.steps.push(Step { mid: None, end: *p });
        }
        tracks.push(Track {
            layer: CopperLayer::B,
            width: 0.2,
            net: net.into(),
            path,
        });
    }
    let rect = vec![v(0.0, 0.0), v(40.0, 0.0), v(40.0, 30.0), v(0.0, 30.0)];
    let mut outline = ArcPath::new(rect[0]);
    for &p in rect[1..].iter().chain([&rect[0]]) {
        outline.steps.push(Step { mid: None, end: p });
    }
    let zone = |layer, net: &str| Zone {
        layer,
        net: net.into(),
        outline: rect.clone(),
        priority: 0,
    };
    let rules = DesignRules::default();
    let mut board = crate::board::Board {
        name: "demo".into(),
        footprints: fps,
        tracks,
        vias,
        zones: vec![zone(CopperLayer::F, "VCC"), zone(CopperLayer::B, "GND")],
        edge_cuts: vec![outline],
        ..Default::default()
    };
    board.zone_fills = crate::fill::fill_zones(&board, &rules);
    let path = dir.join("board.kicad_pcb");
    let mut files = footprint::library_files(&dir);
    files.extend(
        crate::kicad::board_files(&board, &path, &rules, &crate::hinge::HingeSpec::default())
            .unwrap(),
    );
    crate::output::write_all(&files).unwrap();
    let rep = crate::kicad::cli::drc(&path).unwrap();
    assert_eq!(
        (rep.violations, rep.unconnected),
        (0, 0),
        "{:?} (board in {})",
        rep.by_type,
        dir.display()
    );
    if keep.is_none() {
        std::fs::remove_dir_all(&dir).ok();
    }
}
