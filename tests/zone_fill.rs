//! pcbend's own zone fills: the boards as written (no refill) are DRC-clean and plot both
//! planes, and the fills agree with KiCad's own filler run on the same board.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::board::{drc, kicad_cli};
use common::sx::{Sx, parse};
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::single::SingleFloatOverlay;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

type Ring = Vec<[f64; 2]>;

/// Writes a board with pcbend (no `--drc`: the file is checked here as written).
fn build(mesh: &Path, module: &str, name: &str) -> PathBuf {
    let dir = common::scratch(&format!("fill-{name}"));
    let board = dir.join(format!("{name}.kicad_pcb"));
    common::run_ok(
        &[
            mesh.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--module",
            module,
            "-q",
        ],
        name,
    );
    board
}

fn assert_clean(name: &str, board: &Path) {
    let d = drc(board);
    eprintln!(
        "{name}: DRC on the file as written: {} violations, {} unconnected {:?}",
        d.violations, d.unconnected, d.by_type
    );
    // a mesh unfolded into several patches is several boards, each with its own connector
    // and its own power nets (VCC/GND, VCC_P2/GND_P2, ...): nothing may be unconnected
    let text = String::from_utf8(common::read(board)).unwrap();
    let patches = text.matches("(fp_text reference \"J").count();
    assert_eq!(
        d.violations,
        0,
        "{name}: {:?} ({})",
        d.by_type,
        board.display()
    );
    assert!(
        d.unconnected == 0,
        "{name}: {} unconnected on {patches} patches: {:?} ({})",
        d.unconnected,
        d.by_type,
        board.display()
    );
}

/// The generated torus as an OFF file.
fn torus_off(dir: &Path) -> PathBuf {
    let m = common::meshgen::torus(90.0, 35.0, 12, 6);
    let mut s = format!("OFF\n{} {} 0\n", m.vertices.len(), m.faces.len());
    for v in &m.vertices {
        s += &format!("{} {} {}\n", v.x, v.y, v.z);
    }
    for f in &m.faces {
        s += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    let p = dir.join("torus-90-35.off");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn example_and_torus_are_drc_clean_as_written() {
    if !common::kicad_available("example_and_torus_are_drc_clean_as_written") {
        return;
    }
    let ex = common::root().join("examples/icosahedron-35mm.off");
    assert_clean("icosahedron-35mm small", &build(&ex, "small", "ico-small"));
    let off = torus_off(&common::scratch("torus-mesh"));
    // big modules: the small ones put ~2,800 LEDs on this torus, whose DRC takes minutes
    let torus = build(&off, "big", "torus");
    let text = String::from_utf8(common::read(&torus)).unwrap();
    // two patches, two boards: their power nets must be apart
    assert_eq!(text.matches("(fp_text reference \"J").count(), 2);
    assert!(text.contains("\"VCC_P2\"") && text.contains("\"GND_P2\""));
    assert_clean("torus(90, 35, 12, 6) big", &torus);
}

#[test]
fn paper_meshes_are_drc_clean_as_written() {
    if !common::kicad_available("paper_meshes_are_drc_clean_as_written") {
        return;
    }
    for (m, module) in [
        ("icosa-020", "small"),
        ("icosa-020", "big"),
        ("star-024", "big"),
        ("sqtorus-048", "small"),
    ] {
        let Some(p) = common::paper_mesh(m) else {
            common::skip_no_mesh("paper_meshes_are_drc_clean_as_written", m);
            continue;
        };
        let name = format!("{m}-{module}");
        assert_clean(&name, &build(&p, module, &name));
    }
}

#[test]
fn written_board_plots_both_planes() {
    if !common::kicad_available("written_board_plots_both_planes") {
        return;
    }
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let board = build(&ex, "small", "ico-gerbers");
    let dir = board.parent().unwrap().join("gerbers");
    std::fs::create_dir_all(&dir).unwrap();
    let out = kicad_cli()
        .args(["pcb", "export", "gerbers", "-l", "F.Cu,B.Cu", "-o"])
        .arg(format!("{}/", dir.display()))
        .arg(&board)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for g in ["ico-gerbers-F_Cu.gtl", "ico-gerbers-B_Cu.gbl"] {
        let t = String::from_utf8(common::read(&dir.join(g))).unwrap();
        let regions = t.matches("G36").count();
        assert!(regions > 0, "{g}: no plane plotted");
        eprintln!("{g}: {regions} G36 regions, {} bytes", t.len());
    }
}

// ------------------------------------------------------------------ comparison with KiCad

/// KiCad's own zone filler through its Python module (kicad-cli 9 cannot fill).
const FILL_PY: &str = r#"import sys, pcbnew
b = pcbnew.LoadBoard(sys.argv[1])
pcbnew.ZONE_FILLER(b).Fill(b.Zones())
pcbnew.SaveBoard(sys.argv[1], b)
"#;

/// Copies the board with its project, fp-lib-table and library under the same base name
/// into a scratch folder (so KiCad fills with the project's rules) and refills it there.
fn kicad_refill(board: &Path) -> PathBuf {
    let src = board.parent().unwrap();
    let name = board.file_name().unwrap().to_string_lossy().into_owned();
    let dir = common::scratch(&format!("refill-{name}"));
    for f in [
        name.clone(),
        name.replace(".kicad_pcb", ".kicad_pro"),
        "fp-lib-table".into(),
    ] {
        std::fs::copy(src.join(&f), dir.join(&f)).unwrap();
    }
    let lib = Path::new("footprints/pcbend.pretty");
    std::fs::create_dir_all(dir.join(lib)).unwrap();
    for e in std::fs::read_dir(src.join(lib)).unwrap().flatten() {
        std::fs::copy(e.path(), dir.join(lib).join(e.file_name())).unwrap();
    }
    std::fs::write(dir.join("fill.py"), FILL_PY).unwrap();
    let python =
        std::env::var_os("PCBEND_KICAD_PYTHON").unwrap_or_else(|| "/usr/bin/python3".into());
    let refilled = dir.join(&name);
    let out = Command::new(python)
        .arg(dir.join("fill.py"))
        .arg(&refilled)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "pcbnew refill failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    refilled
}

/// Zone id (`tstamp` as pcbend writes it, `uuid` as KiCad 9 saves it) → its filled rings.
fn fills(board: &Path) -> BTreeMap<String, Vec<Ring>> {
    let text = String::from_utf8(common::read(board)).unwrap();
    let root = parse(&text);
    let mut out = BTreeMap::new();
    for z in root.items().iter().filter(|c| c.head() == Some("zone")) {
        let id = z
            .child("tstamp")
            .or_else(|| z.child("uuid"))
            .map(|c| c.atom(1).to_string())
            .expect("zone id");
        let rings = z
            .items()
            .iter()
            .filter(|c| c.head() == Some("filled_polygon"))
            .map(|fp| {
                fp.child("pts")
                    .expect("pts")
                    .items()
                    .iter()
                    .filter(|p| p.head() == Some("xy"))
                    .map(|p: &Sx| [p.atom(1).parse().unwrap(), p.atom(2).parse().unwrap()])
                    .collect()
            })
            .collect();
        out.insert(id, rings);
    }
    out
}

fn area(shapes: &[Vec<Ring>]) -> f64 {
    shapes
        .iter()
        .flatten()
        .map(|r| {
            let n = r.len();
            (0..n)
                .map(|i| r[i][0] * r[(i + 1) % n][1] - r[(i + 1) % n][0] * r[i][1])
                .sum::<f64>()
                / 2.0
        })
        .sum::<f64>()
        .abs()
}

/// Fractured rings → proper polygons with holes (the zero-width cuts cancel).
fn unfracture(rings: &[Ring]) -> Vec<Vec<Ring>> {
    rings.overlay(&Vec::<Ring>::new(), OverlayRule::Subject, FillRule::NonZero)
}

/// Per-zone comparison figures: (relative area differences, area of ours lying more than `tol`
/// outside KiCad's fill, summed over the zones, and KiCad's total fill area).
fn compare(ours: &Path, theirs: &Path, tol: f64) -> (Vec<f64>, f64, f64) {
    let (a, b) = (fills(ours), fills(theirs));
    assert_eq!(a.len(), b.len(), "zone count");
    let mut diffs = Vec::new();
    let (mut outside_sum, mut total) = (0.0, 0.0);
    for (id, ra) in &a {
        let rb = b
            .get(id)
            .unwrap_or_else(|| panic!("zone {id} missing after refill"));
        let (sa, sb) = (unfracture(ra), unfracture(rb));
        let (aa, ab) = (area(&sa), area(&sb));
        assert!(ab > 0.0, "zone {id}: KiCad left it empty");
        diffs.push((aa - ab).abs() / ab);
        let grown = sb.outline(&OutlineStyle::new(tol).line_join(LineJoin::Round(0.1)));
        let outside = sa.overlay(&grown, OverlayRule::Difference, FillRule::NonZero);
        outside_sum += area(&outside);
        total += ab;
    }
    (diffs, outside_sum, total)
}

#[test]
fn fills_agree_with_kicads_refill() {
    if !common::kicad_available("fills_agree_with_kicads_refill") {
        return;
    }
    let mut boards = vec![(
        "icosahedron-35mm small".to_string(),
        build(
            &common::root().join("examples/icosahedron-35mm.off"),
            "small",
            "ico-cmp",
        ),
    )];
    if let Some(p) = common::paper_mesh("icosa-020") {
        boards.push(("icosa-020 big".into(), build(&p, "big", "icosa-cmp")));
    } else {
        common::skip_no_mesh("fills_agree_with_kicads_refill", "icosa-020");
    }
    for (name, board) in boards {
        let refilled = kicad_refill(&board);
        let (diffs, outside, total) = compare(&board, &refilled, 0.01);
        let max = diffs.iter().cloned().fold(0.0, f64::max);
        let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
        eprintln!(
            "{name}: {} zones, area vs KiCad's refill: max {:.3} %, mean {:.3} %; ours beyond theirs + 0.01 mm: {outside:.2e} mm² of {total:.0} mm²",
            diffs.len(),
            max * 100.0,
            mean * 100.0
        );
        assert!(
            max < 0.01,
            "{name}: a zone's area differs by {:.2} %",
            max * 100.0
        );
        // Both fillers round the minimum-width opening's arcs, differently: at an acute tip of
        // a pour the opening's tip moves by (radius difference) / sin(half the tip angle), so
        // a few µm of difference give slivers of some 0.04 mm at a few tips (5e-4 mm² over the example's 40 zones,
        // 4.5e-8 of their area). A clearance misplaced by 0.01 mm along 1 mm of edge is
        // 1e-2 mm² and fails.
        assert!(
            outside < 1e-7 * total,
            "{name}: {outside} mm² of our copper (of {total} mm²) lies more than 0.01 mm outside KiCad's fill"
        );
        let d = drc(&refilled);
        assert_eq!(
            (d.violations, d.unconnected),
            (0, 0),
            "{name} after KiCad's refill: {:?}",
            d.by_type
        );
    }
}
