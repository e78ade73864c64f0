//! `--panel`: the fab panel `NAME-panel.kicad_pcb` read back. Every patch board is in it
//! whole (each footprint once, with its nets, all moved by one offset per board), every board
//! hangs from the frame by two tabs or more, every mouse bite lies outside every board, in
//! its tab's material and clear of the boards' copper by the copper-to-edge rule, three
//! tooling holes sit in the rail corners and three fiducials on the rails, asymmetric; the
//! Edge.Cuts close into contours with one outer contour around everything; KiCad's DRC
//! passes on the file as written.

mod common;

use std::collections::BTreeMap;

use common::board::{Parsed, drc, read_board};
use common::sx::{Sx, parse};
use glam::DVec2;
use pcbend::DesignRules;

fn xy(s: &Sx) -> DVec2 {
    DVec2::new(s.atom(1).parse().unwrap(), s.atom(2).parse().unwrap())
}

/// The Edge.Cuts of a written board chained into closed contours (each a polygon: line
/// ends and arc mid points), by their exactly written end points. Panics on a dangling end.
fn contours(root: &Sx) -> Vec<Vec<DVec2>> {
    // pieces: (start key, end key, points from start to end)
    let mut pieces: Vec<(String, String, Vec<DVec2>)> = Vec::new();
    for it in root.items() {
        let edge = it.child("layer").is_some_and(|l| l.atom(1) == "Edge.Cuts");
        if !edge || !matches!(it.head(), Some("gr_line" | "gr_arc")) {
            continue;
        }
        let (s, e) = (it.child("start").unwrap(), it.child("end").unwrap());
        let key = |p: &Sx| format!("{} {}", p.atom(1), p.atom(2));
        let mut pts = vec![xy(s)];
        if let Some(m) = it.child("mid") {
            pts.push(xy(m));
        }
        pts.push(xy(e));
        pieces.push((key(s), key(e), pts));
    }
    let mut at: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (i, (a, b, _)) in pieces.iter().enumerate() {
        at.entry(a.as_str()).or_default().push(i);
        at.entry(b.as_str()).or_default().push(i);
    }
    for (k, v) in &at {
        assert_eq!(v.len(), 2, "Edge.Cuts end {k} joins {} pieces", v.len());
    }
    let mut used = vec![false; pieces.len()];
    let mut out = Vec::new();
    for first in 0..pieces.len() {
        if used[first] {
            continue;
        }
        let mut ring: Vec<DVec2> = Vec::new();
        let (mut i, mut from) = (first, pieces[first].0.clone());
        loop {
            used[i] = true;
            let (a, b, pts) = &pieces[i];
            let (next_key, seq): (String, Vec<DVec2>) = if *a == from {
                (b.clone(), pts.clone())
            } else {
                (a.clone(), pts.iter().rev().copied().collect())
            };
            ring.extend(&seq[..seq.len() - 1]);
            let nexts = &at[next_key.as_str()];
            let j = if nexts[0] == i { nexts[1] } else { nexts[0] };
            from = next_key;
            if used[j] {
                break;
            }
            i = j;
        }
        out.push(ring);
    }
    out
}

fn area(p: &[DVec2]) -> f64 {
    (0..p.len())
        .map(|i| p[i].perp_dot(p[(i + 1) % p.len()]))
        .sum::<f64>()
        / 2.0
}

fn inside(q: DVec2, ring: &[DVec2]) -> bool {
    let mut c = false;
    for i in 0..ring.len() {
        let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
        if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) * (b.x - a.x) / (b.y - a.y) {
            c = !c;
        }
    }
    c
}

fn seg_dist(q: DVec2, a: DVec2, b: DVec2) -> f64 {
    pcbend::testing::geom::point_segment_distance(q, a, b)
}

fn ring_dist(q: DVec2, ring: &[DVec2]) -> f64 {
    (0..ring.len())
        .map(|i| seg_dist(q, ring[i], ring[(i + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Centres of the footprints named `name` (page mm).
fn placed(root: &Sx, name: &str) -> Vec<DVec2> {
    (root.items().iter())
        .filter(|f| f.head() == Some("footprint") && f.atom(1) == name)
        .map(|f| xy(f.child("at").unwrap()))
        .collect()
}

/// The copper a hole must keep the copper-to-edge rule from: tracks (as segments with their
/// half width) and zone fills (their polygon edges).
fn copper(root: &Sx) -> Vec<(DVec2, DVec2, f64)> {
    let mut out = Vec::new();
    for it in root.items() {
        match it.head() {
            Some("segment" | "arc") => {
                let w: f64 = it.child("width").unwrap().atom(1).parse().unwrap();
                let (s, e) = (xy(it.child("start").unwrap()), xy(it.child("end").unwrap()));
                match it.child("mid") {
                    Some(m) => {
                        out.push((s, xy(m), w / 2.0));
                        out.push((xy(m), e, w / 2.0));
                    }
                    None => out.push((s, e, w / 2.0)),
                }
            }
            Some("zone") => {
                for f in it
                    .items()
                    .iter()
                    .filter(|c| c.head() == Some("filled_polygon"))
                {
                    let pts: Vec<DVec2> = (f.child("pts").unwrap().items().iter())
                        .filter(|c| c.head() == Some("xy"))
                        .map(xy)
                        .collect();
                    for i in 0..pts.len() {
                        out.push((pts[i], pts[(i + 1) % pts.len()], 0.0));
                    }
                }
            }
            _ => {}
        }
    }
    out
}

/// The example icosahedron in two patches at 100x100, with its fab package.
#[test]
fn icosahedron_panel_of_two_patch_boards() {
    check(
        "examples/icosahedron-35mm.off",
        "100x100",
        2,
        "icosahedron_panel_of_two_patch_boards",
        true,
    );
}

/// The paper's dome in seven patches at 150x150 (KiCad's DRC of the 447 x 461 mm panel
/// takes about 3 minutes).
#[test]
fn dome_panel_of_seven_patch_boards() {
    let test = "dome_panel_of_seven_patch_boards";
    let Some(p) = common::paper_mesh("dome-081") else {
        common::skip_no_mesh(test, "dome-081");
        return;
    };
    check(p.to_str().unwrap(), "150x150", 7, test, false);
}

fn check(mesh: &str, max: &str, patches: usize, test: &str, fab: bool) {
    let kicad = common::kicad_available(test);
    let dir = common::scratch(test);
    let board = dir.join("pan.kicad_pcb");
    let rep = dir.join("r.json");
    let mesh = common::root().join(mesh);
    let fab_dir = dir.join("fab");
    let mut args = vec![
        mesh.to_str().unwrap(),
        "-o",
        board.to_str().unwrap(),
        "--max-board",
        max,
        "--panel",
        "--report",
        rep.to_str().unwrap(),
        "-q",
    ];
    if fab && kicad {
        args.extend(["--fab", fab_dir.to_str().unwrap()]);
    }
    common::run_ok(&args, test);
    let r: serde_json::Value = serde_json::from_slice(&common::read(&rep)).unwrap();
    let n = r["patch_boards"].as_array().unwrap().len();
    assert_eq!(n, patches, "{test}: {patches} patches at {max}");
    let pfile = dir.join("pan-panel.kicad_pcb");
    let rp = &r["panel"];
    assert_eq!(rp["file"], pfile.to_str().unwrap());
    assert!(dir.join("pan-panel.kicad_pro").is_file());
    let root = parse(&String::from_utf8(common::read(&pfile)).unwrap());
    let panel: Parsed = read_board(&pfile);

    // every patch board whole: each footprint once, same nets, one offset per board
    let rules = DesignRules::default();
    let mut outlines: Vec<Vec<DVec2>> = Vec::new();
    let mut parts = 0;
    for k in 1..=n {
        let pk = dir.join(format!("pan-p{k}.kicad_pcb"));
        let b = read_board(&pk);
        let conn = format!("J{k}");
        let off = DVec2::from(panel.at[&conn]) - DVec2::from(b.at[&conn]);
        for (reference, part) in &b.parts {
            assert_eq!(
                panel.parts.get(reference),
                Some(part),
                "{reference} of p{k}"
            );
            let d = DVec2::from(panel.at[reference]) - DVec2::from(b.at[reference]);
            assert!(
                (d - off).length() < 1e-5,
                "{reference} moved apart from its board"
            );
        }
        parts += b.parts.len();
        assert!(b.nets.is_subset(&panel.nets));
        // its outline, where the panel has it
        let own = contours(&parse(&String::from_utf8(common::read(&pk)).unwrap()));
        let outer = (own.iter())
            .max_by(|a, b| area(a).abs().total_cmp(&area(b).abs()))
            .unwrap();
        outlines.push(outer.iter().map(|&q| q + off).collect());
    }
    let bites = placed(&root, "pcbend:MouseBite_NPTH_0.5mm");
    let tooling = placed(&root, "pcbend:ToolingHole_NPTH_1.152mm");
    let fids = placed(&root, "pcbend:Fiducial_1mm_Mask2mm");
    assert_eq!(
        panel.parts.len(),
        parts + bites.len() + tooling.len() + fids.len()
    );
    assert_eq!(rp["boards"], n);
    assert_eq!(rp["mouse_bites"], bites.len());
    assert_eq!(rp["tooling_holes"], tooling.len());
    assert_eq!(rp["fiducials"], fids.len());

    // the outline: closed contours, one of them around all the others
    let cs = contours(&root);
    let outer = (0..cs.len())
        .max_by(|&a, &b| area(&cs[a]).abs().total_cmp(&area(&cs[b]).abs()))
        .unwrap();
    for (i, c) in cs.iter().enumerate() {
        if i != outer {
            assert!(
                inside(c[0], &cs[outer]),
                "contour {i} outside the outer one"
            );
        }
    }
    let (lo, hi) = cs[outer].iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), &q| (a.min(q), b.max(q)),
    );
    assert!((hi.x - lo.x - rp["width_mm"].as_f64().unwrap()).abs() < 1e-3);
    assert!((hi.y - lo.y - rp["height_mm"].as_f64().unwrap()).abs() < 1e-3);
    // no board is a closed contour of its own any more: each is joined to a tab
    for (k, o) in outlines.iter().enumerate() {
        let alone = cs
            .iter()
            .any(|c| c.len() > 3 && c.iter().all(|&q| ring_dist(q, o) < 1e-3));
        assert!(!alone, "board {} is not joined to anything", k + 1);
    }

    // mouse bites: outside every board, in material a hole radius plus the routing
    // tolerance from every cut, the copper-to-edge rule from the boards' copper
    let rh = 0.25;
    let cu = copper(&root);
    let mut per_board: Vec<Vec<DVec2>> = vec![Vec::new(); n];
    for &b in &bites {
        for (k, o) in outlines.iter().enumerate() {
            let d = ring_dist(b, o);
            assert!(
                !inside(b, o) && d >= rh - 1e-6,
                "bite {b} reaches into board {}",
                k + 1
            );
            if d < rh + 0.01 {
                per_board[k].push(b);
            }
        }
        let cover = cs.iter().filter(|c| inside(b, c)).count();
        assert_eq!(cover % 2, 1, "bite {b} is not in the panel's material");
        for c in &cs {
            let d = ring_dist(b, c);
            assert!(
                d >= rh + DesignRules::default().outline_tolerance - 1e-6,
                "bite {b} is {d:.3} mm from a cut"
            );
        }
        for &(a, e, hw) in &cu {
            let d = seg_dist(b, a, e) - hw - rh;
            assert!(
                d >= rules.edge_clearance - 1e-6,
                "bite {b}: copper {d:.3} mm away"
            );
        }
    }
    // tabs: the bites along one board edge come in rows; two rows or more per board
    for (k, bs) in per_board.iter().enumerate() {
        let mut rows: Vec<Vec<DVec2>> = Vec::new();
        for &b in bs {
            match rows
                .iter_mut()
                .find(|r| r.iter().any(|&q| (q - b).length() < 1.0))
            {
                Some(r) => r.push(b),
                None => rows.push(vec![b]),
            }
        }
        assert!(rows.len() >= 2, "board {}: {} tab(s)", k + 1, rows.len());
    }
    assert!(rp["tabs"].as_u64().unwrap() >= 2 * n as u64);

    // tooling holes in three rail corners, three fiducials on the rails, asymmetric
    let rail = 5.0;
    assert_eq!(tooling.len(), 3);
    let corners: std::collections::BTreeSet<(bool, bool)> = tooling
        .iter()
        .map(|q| {
            let (l, rt) = (q.x - lo.x, hi.x - q.x);
            let (t, bt) = (q.y - lo.y, hi.y - q.y);
            assert!(l.min(rt) < rail && t.min(bt) < rail, "{q} not in a corner");
            (l < rt, t < bt)
        })
        .collect();
    assert_eq!(corners.len(), 3, "three different corners");
    assert!(fids.len() >= 3);
    for q in &fids {
        let edge = (q.x - lo.x).min(hi.x - q.x).min(q.y - lo.y).min(hi.y - q.y);
        assert!(
            edge > 1.25 && edge < rail - 1.25,
            "fiducial {q} off the rail"
        );
    }
    let centre = (lo + hi) / 2.0;
    let turned = fids.iter().all(|&q| {
        fids.iter()
            .any(|&p| (p - (2.0 * centre - q)).length() < 1e-3)
    });
    assert!(!turned, "fiducials look the same turned round");
    let text = String::from_utf8(common::read(&pfile)).unwrap();
    assert!(text.contains("(solder_mask_margin 0.5) (clearance 0.6)"));

    eprintln!(
        "{test}: panel {:.1} x {:.1} mm, {n} boards, {} tabs, {} mouse bites",
        rp["width_mm"].as_f64().unwrap(),
        rp["height_mm"].as_f64().unwrap(),
        rp["tabs"],
        bites.len()
    );
    if fab && kicad {
        // the panel's own package: its marks and holes drilled, in no assembly file
        let pkg = fab_dir.join("pan-panel");
        let cpl = String::from_utf8(common::read(&pkg.join("pan-panel-cpl-jlcpcb.csv"))).unwrap();
        let smt: usize = (1..=n)
            .map(|k| {
                let f = fab_dir.join(format!("pan-p{k}/pan-p{k}-cpl-jlcpcb.csv"));
                String::from_utf8(common::read(&f)).unwrap().lines().count() - 1
            })
            .sum();
        assert_eq!(
            cpl.lines().count() - 1,
            smt,
            "panel CPL = the boards' parts"
        );
        assert!(!cpl.contains("\nMB") && !cpl.contains("\nFID") && !cpl.contains("\nTH"));
        let drl = String::from_utf8(common::read(&pkg.join("gerbers/pan-panel-NPTH.drl"))).unwrap();
        let hits = drl.lines().filter(|l| l.starts_with('X')).count();
        assert_eq!(hits, bites.len() + tooling.len(), "NPTH drill hits");
        assert!(pkg.join("pan-panel-gerbers.zip").is_file());
    }
    if kicad {
        let d = drc(&pfile);
        assert_eq!(
            (d.violations, d.unconnected),
            (0, 0),
            "{}: {:?}",
            pfile.display(),
            d.by_type
        );
    }
}

/// A patch board the frame cannot hold (star-024 at 150×150, dihedral: patch 2 has no
/// straight edge for two tabs) is left out of the panel with a warning naming it; the run
/// succeeds and every patch board is still written.
#[test]
fn a_board_the_frame_cannot_hold_is_left_out_with_a_warning() {
    let test = "panel_leaves_out";
    // the OBJ copy: its vertex order unfolds to the board that breaks
    let Some(mesh) = common::paper_mesh("star-024").map(|p| p.with_extension("obj")) else {
        common::skip_no_mesh(test, "star-024");
        return;
    };
    let dir = common::scratch(test);
    let board = dir.join("s.kicad_pcb");
    let r = common::run_report(
        &mesh,
        &board,
        &[
            "--max-board",
            "150x150",
            "--heuristic",
            "dihedral",
            "--panel",
        ],
        test,
    );
    let n = r["patches"].as_u64().unwrap();
    let warned: Vec<&str> = (r["warnings"].as_array().unwrap().iter())
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("left out of the panel"))
        .collect();
    assert_eq!(warned.len(), 1, "{}", r["warnings"]);
    assert!(warned[0].contains("patch board 2"), "{}", warned[0]);
    assert_eq!(r["panel"]["boards"].as_u64(), Some(n - 1));
    for k in 1..=n {
        assert!(dir.join(format!("s-p{k}.kicad_pcb")).is_file());
    }
    assert!(dir.join("s-panel.kicad_pcb").is_file());
}
