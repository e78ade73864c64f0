//! `--outputs`: the chain cut into controller outputs, each read back from its own header in
//! the board as written; `--outputs auto` meeting its brightness and frame-rate goal within
//! the solved power network's limits; the flags' errors.

mod common;

use common::board::{chains, data_nets_are_point_to_point, read_board};

fn icosahedron() -> std::path::PathBuf {
    common::root().join("examples/icosahedron-35mm.off")
}

/// Every output of the report is one header's chain in the written board, its LEDs a
/// contiguous stretch of the LED map numbered 0.. on its channel; the outputs' LEDs and
/// currents add up to the whole object's.
fn check_outputs(board: &std::path::Path, r: &serde_json::Value) -> usize {
    let parsed = read_board(board);
    data_nets_are_point_to_point(&parsed);
    let per = chains(&parsed);
    let outs = r["outputs"].as_array().unwrap();
    assert_eq!(per.len(), outs.len(), "one header per output: {per:?}");
    let map: serde_json::Value =
        serde_json::from_slice(&common::read(&board.with_extension("leds.json"))).unwrap();
    let leds = map["leds"].as_array().unwrap();
    let mut next = 0;
    let mut full = 0.0;
    for (k, o) in outs.iter().enumerate() {
        let j = format!("J{}", k + 1);
        assert_eq!(o["channel"].as_u64(), Some(k as u64));
        assert_eq!(o["connector"], j.as_str());
        let n = o["leds"].as_u64().unwrap() as usize;
        assert_eq!(per[&j], n, "{j}: the chain read back from its header");
        assert!(n > 0, "{j} drives no LED");
        assert_eq!(o["first_led"].as_u64(), Some(next as u64));
        assert_eq!(o["last_led"].as_u64(), Some((next + n - 1) as u64));
        for (i, l) in leds[next..next + n].iter().enumerate() {
            assert_eq!(l["channel"].as_u64(), Some(k as u64));
            assert_eq!(l["channel_index"].as_u64(), Some(i as u64));
        }
        next += n;
        full += o["full_white_a"].as_f64().unwrap();
    }
    assert_eq!(next, leds.len());
    let p = &r["power"];
    assert_eq!(p["solver"], "nodal");
    assert!((full - p["full_white_a"].as_f64().unwrap()).abs() < 1e-3 * outs.len() as f64);
    outs.len()
}

/// The icosahedron example cut into 3 outputs: three headers, each its own chain from DIN
/// back to DOUT, every header with its support pocket, the board DRC 0/0 as written.
#[test]
fn three_outputs_each_read_back_from_their_header() {
    let test = "three_outputs";
    let kicad = common::kicad_available(test);
    let dir = common::scratch(test);
    let board = dir.join("ico.kicad_pcb");
    let support = dir.join("ico-support.stl");
    let fab = dir.join("fab");
    let mut extra = vec!["--outputs", "3", "--support", support.to_str().unwrap()];
    if kicad {
        extra.extend(["--drc", "--fab", fab.to_str().unwrap()]);
    }
    let r = common::run_report(&icosahedron(), &board, &extra, test);
    assert_eq!(check_outputs(&board, &r), 3);
    assert_eq!(r["support"]["pockets"].as_array().unwrap().len(), 3);
    // explicit outputs are not cabled into one chain: each goes to a controller output
    assert_eq!(r["wiring"].as_array().unwrap().len(), 0);
    if kicad {
        assert_eq!(r["drc"]["violations"], 0, "{}", r["drc"]);
        assert_eq!(r["drc"]["unconnected"], 0, "{}", r["drc"]);
        // the order notes say which controller output goes to which header, and the feeds
        let notes = String::from_utf8(common::read(&fab.join("ico-order.txt"))).unwrap();
        for k in 0..3 {
            assert!(
                notes.contains(&format!(
                    "channel {k} (a controller output) -> J{} DIN",
                    k + 1
                )),
                "{notes}"
            );
        }
        assert!(notes.contains("wired in a star"), "{notes}");
    }
    // the light tools see the three outputs: WLED's bus table, one bus per output
    let map = board.with_extension("leds.json");
    let wled = dir.join("wled.json");
    common::run_ok(
        &[
            "light",
            map.to_str().unwrap(),
            "--export-wled",
            wled.to_str().unwrap(),
        ],
        test,
    );
    let buses: serde_json::Value =
        serde_json::from_slice(&common::read(&dir.join("wled-buses.json"))).unwrap();
    let ins = buses["hw"]["led"]["ins"].as_array().unwrap();
    assert_eq!(ins.len(), 3);
    let mut start = 0;
    for (b, o) in ins.iter().zip(r["outputs"].as_array().unwrap()) {
        assert_eq!(b["start"].as_u64(), Some(start));
        assert_eq!(b["len"], o["leds"]);
        assert_eq!(b["type"], 22);
        start += o["leds"].as_u64().unwrap();
    }
}

/// Without `--outputs` the map has no channel keys (the file is as it was).
#[test]
fn one_output_writes_no_channels() {
    let test = "one_output";
    let dir = common::scratch(test);
    let board = dir.join("ico.kicad_pcb");
    let r = common::run_report(&icosahedron(), &board, &[], test);
    assert_eq!(r["outputs"].as_array().unwrap().len(), 1);
    let map = String::from_utf8(common::read(&board.with_extension("leds.json"))).unwrap();
    assert!(!map.contains("\"channel\""));
}

/// Bad `--outputs`, `--brightness` and `--min-fps` values and combinations exit 2 with
/// the flag named, and nothing is written.
#[test]
fn output_flags_are_checked() {
    let dir = common::scratch("output_flags");
    let board = dir.join("b.kicad_pcb");
    let ico = icosahedron();
    for (args, says) in [
        (vec!["--outputs", "0"], "--outputs"),
        (vec!["--outputs", "two"], "--outputs"),
        (vec!["--outputs", "auto"], "needs a goal"),
        (vec!["--brightness", "0.5"], "goals for --outputs auto"),
        (
            vec!["--outputs", "auto", "--brightness", "1.5"],
            "--brightness",
        ),
        (vec!["--outputs", "auto", "--min-fps", "0"], "--min-fps"),
        (vec!["--outputs", "500"], "ask for at most"),
        (vec!["--outputs", "2", "--outline-only"], "--outline-only"),
    ] {
        let mut all = vec![ico.to_str().unwrap(), "-o", board.to_str().unwrap()];
        all.extend(&args);
        let out = common::run(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!board.exists(), "{args:?} wrote the board");
    }
}

/// A goal no number of outputs reaches (more frames per second than one LED allows) exits 5
/// naming the binding limit.
#[test]
fn an_unreachable_goal_names_its_limit() {
    let dir = common::scratch("unreachable_goal");
    let board = dir.join("b.kicad_pcb");
    let out = common::run(&[
        icosahedron().to_str().unwrap(),
        "-o",
        board.to_str().unwrap(),
        "--outputs",
        "auto",
        "--min-fps",
        "10000",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(err.contains("frame rate"), "{err}");
    assert!(!board.exists());
}

/// `--outputs auto --brightness 0.5 --min-fps 60` (small modules) on a paper mesh: the
/// object may draw half of full white, every output refreshes at 60 Hz or more, and at that
/// brightness no hinge track is over its ampacity and every LED has its minimum supply;
/// every output reads back from its header.
fn auto_half_white_at_60_fps(name: &str) {
    let test = format!("auto_outputs_{name}");
    let Some(mesh) = common::paper_mesh(name) else {
        common::skip_no_mesh(&test, name);
        return;
    };
    let dir = common::scratch(&test);
    let board = dir.join(format!("{name}.kicad_pcb"));
    let r = common::run_report(
        &mesh,
        &board,
        &[
            "--outputs",
            "auto",
            "--brightness",
            "0.5",
            "--min-fps",
            "60",
        ],
        &test,
    );
    let n = check_outputs(&board, &r);
    let p = &r["power"];
    let f = |k: &str| p[k].as_f64().unwrap();
    let full = f("full_white_a");
    assert!(f("limit_a") >= 0.5 * full - 1e-3, "{p}");
    for o in r["outputs"].as_array().unwrap() {
        assert!(o["fps_max"].as_f64().unwrap() >= 60.0, "{o}");
        // at its share of the limit, each header's pins within their rating
        let k = f("limit_a") / full;
        assert!(
            o["feed_a"].as_f64().unwrap() * k <= f("pin_rating_a") + 1e-3,
            "{o}"
        );
    }
    // currents scale with brightness: at half white the worst hinge within its two tracks,
    // the lowest LED above its minimum supply
    let k = 0.5;
    assert!(
        f("worst_hinge_a") * k <= 2.0 * f("gnd_track_a").min(f("vcc_track_a")),
        "{p}"
    );
    assert!(
        f("supply_v") - k * f("worst_drop_v") >= f("vdd_min_v"),
        "{p}"
    );
    assert!(n > 1);
}

#[test]
fn auto_outputs_bring_the_dome_to_half_white_at_60_fps() {
    auto_half_white_at_60_fps("dome-081");
}

/// The same on sqtorus-048 (2,400 LEDs, about two minutes): run by hand.
#[test]
#[ignore]
fn auto_outputs_bring_the_square_torus_to_half_white_at_60_fps() {
    auto_half_white_at_60_fps("sqtorus-048");
}
