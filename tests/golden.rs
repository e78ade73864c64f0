//! Byte-exact golden of the example board. Regenerate with
//! `UPDATE_GOLDEN=1 cargo test --release --test golden` (then review the diff).

mod common;

#[test]
fn example_outline_board_matches_golden_on_any_thread_count() {
    let exts = ["kicad_pcb", "kicad_pro"];
    let outs = run_twice(
        "examples/icosahedron-35mm.off",
        "icosahedron-35mm",
        &["--outline-only"],
        &exts,
    );
    against_golden("icosahedron-35mm", &exts, &outs[0]);
}

#[test]
fn example_outline_board_is_drc_clean() {
    if !common::kicad_available("example_outline_board_is_drc_clean") {
        return;
    }
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let dir = common::scratch("drc-example");
    let board = dir.join("ico.kicad_pcb");
    common::run_ok(
        &[
            ex.to_str().unwrap(),
            "-o",
            board.to_str().unwrap(),
            "--drc",
            "--outline-only",
        ],
        "example DRC",
    );
    let d = pcbend::testing::kicad::parse_report(&String::from_utf8_lossy(&common::read(
        &board.with_extension("drc.json"),
    )))
    .unwrap();
    assert_eq!((d.violations, d.unconnected), (0, 0), "{:?}", d.by_type);
}

#[test]
fn big_module_led_board_matches_golden_on_any_thread_count() {
    let exts = ["kicad_pcb", "leds.json"];
    let outs = run_twice(
        "examples/tetrahedron-40mm.off",
        "tetrahedron-40mm-big",
        &["--module", "big"],
        &exts,
    );
    against_golden("tetrahedron-40mm-big", &exts, &outs[0]);
}

/// Runs pcbend on 1 and 2 threads, returns the bytes of `files` (extensions beside the
/// board) from each run.
fn run_twice(mesh: &str, board_name: &str, args: &[&str], exts: &[&str]) -> Vec<Vec<Vec<u8>>> {
    let ex = common::root().join(mesh);
    let dir = common::scratch(board_name);
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let board = dir.join(threads).join(format!("{board_name}.kicad_pcb"));
        std::fs::create_dir_all(board.parent().unwrap()).unwrap();
        let out = std::process::Command::new(common::bin())
            .env("RAYON_NUM_THREADS", threads)
            .args([ex.to_str().unwrap(), "-o", board.to_str().unwrap(), "-q"])
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        outs.push(
            exts.iter()
                .map(|e| common::read(&board.with_extension(e)))
                .collect(),
        );
    }
    assert!(
        outs[0] == outs[1],
        "{board_name}: output depends on the thread count"
    );
    outs
}

/// Compares with (or, with UPDATE_GOLDEN set, rewrites) golden/<name>.<ext>.
fn against_golden(name: &str, exts: &[&str], got: &[Vec<u8>]) {
    let golden = common::root().join("golden");
    for (ext, data) in exts.iter().zip(got) {
        let g = golden.join(format!("{name}.{ext}"));
        if std::env::var_os("UPDATE_GOLDEN").is_some() {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&g, data).unwrap();
        }
        assert!(
            *data == common::read(&g),
            "{} differs from golden (UPDATE_GOLDEN=1 cargo test --test golden to accept)",
            g.display()
        );
    }
}
