//! Unit tests of the board writer.

use super::*;
use crate::board::{CopperLayer, Zone};
use crate::path::{ArcPath, Step};

fn square_board() -> Board {
    let pts = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)].map(|(x, y)| DVec2::new(x, y));
    let mut outline = ArcPath::new(pts[0]);
    for &p in pts[1..].iter().chain([&pts[0]]) {
        outline.steps.push(Step { mid: None, end: p });
    }
    Board {
        name: "sq".into(),
        edge_cuts: vec![outline],
        zones: vec![Zone {
            layer: CopperLayer::B,
            net: "GND".into(),
            outline: pts.to_vec(),
            priority: 0,
        }],
        ..Board::default()
    }
}

/// The stack and the zone clearances come from the rules the writer is given; the
/// outline's four sides are four Edge.Cuts lines; the text's parentheses balance.
#[test]
fn board_text_carries_the_rules_and_the_outline() {
    let rules = DesignRules {
        board_thickness: 0.8,
        clearance: 0.25,
        zone_min_thickness: 0.3,
        ..DesignRules::default()
    };
    let text = board_text(&square_board(), &rules);
    assert!(text.starts_with("(kicad_pcb (version 20211014) (generator pcbend)"));
    assert!(text.contains("(general (thickness 0.8))"), "{text}");
    assert!(text.contains("(connect_pads yes (clearance 0.25))"));
    assert!(text.contains("(min_thickness 0.3)"));
    assert!(text.contains("(net 1 \"GND\")"));
    assert_eq!(text.matches("(layer \"Edge.Cuts\")").count(), 4);
    let depth = text.chars().try_fold(0i64, |d, c| {
        let d = d + (c == '(') as i64 - (c == ')') as i64;
        (d >= 0).then_some(d)
    });
    assert_eq!(depth, Some(0));
    // unfilled zones are written without a fill, filled ones with it
    assert!(!text.contains("filled_polygon"));
}

/// Only `NAME.kicad_pcb` is a board name; the project goes beside it under the same base.
#[test]
fn board_files_are_the_board_and_its_project() {
    assert!(check_board_name(FsPath::new("out/x.kicad_pcb")).is_ok());
    for bad in ["out/x.txt", "out/.kicad_pcb", "out/"] {
        assert!(check_board_name(FsPath::new(bad)).is_err(), "{bad}");
    }
    let files = board_files(
        &square_board(),
        FsPath::new("out/sq.kicad_pcb"),
        &DesignRules::default(),
        &HingeSpec::default(),
    )
    .unwrap();
    let names: Vec<String> = files.iter().map(|(p, _)| p.display().to_string()).collect();
    assert_eq!(names, ["out/sq.kicad_pcb", "out/sq.kicad_pro"]);
    let pro = String::from_utf8(files[1].1.clone()).unwrap();
    assert!(pro.contains("\"filename\": \"sq.kicad_pro\""));
    assert!(!pro.contains('@'), "a placeholder was left: {pro}");
}
