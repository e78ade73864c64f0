//! Every kind of bad input: a clear message, the documented exit code, no panic, and no
//! output file left behind.

mod common;

fn fixture(name: &str) -> String {
    common::root()
        .join("tests/fixtures/meshes")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn expect_failure(args: &[&str], code: i32, needle: &str) {
    let out = common::run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "args {args:?}: stderr {err}");
    assert!(
        err.to_lowercase().contains(&needle.to_lowercase()),
        "args {args:?}: stderr {err:?} lacks {needle:?}"
    );
    assert!(!err.contains("panicked"), "panic: {err}");
}

#[test]
fn each_bad_mesh_has_its_error_and_exit_code() {
    let dir = common::scratch("bad");
    let board = dir.join("b.kicad_pcb");
    let b = board.to_str().unwrap();
    let cases: &[(&str, i32, &str)] = &[
        ("does-not-exist.off", 3, "cannot read mesh file"),
        ("parse-error.off", 3, "line 5"),
        ("bad.xyz", 3, "bad.xyz"),
        ("empty.off", 4, "no faces"),
        ("nan.off", 4, "vertex 2"),
        ("missing-vertex.off", 4, "face 3"),
        ("degenerate.off", 4, "face 1"),
        ("sliver.off", 4, "face 1"),
        ("duplicate-face.off", 4, "face 4"),
        ("nonmanifold-edge.off", 4, "edge"),
        ("nonmanifold-vertex.off", 4, "vertex 0"),
        ("mobius.off", 4, "orient"),
        ("self-intersecting.off", 4, "passes through itself"),
    ];
    for (f, code, needle) in cases {
        expect_failure(&[&fixture(f), "-o", b], *code, needle);
        assert!(!board.exists(), "{f}: board written despite the error");
        assert!(!dir.join("b.kicad_pro").exists());
    }
    // nothing half-written, not even temporaries
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

/// Swapping the positions of any two of the example icosahedron's 12 vertices (all 66 pairs:
/// 30 neighbours, 30 second neighbours, 6 antipodes) pulls faces through the solid: each is
/// refused with exit 4, naming two faces, before anything is written.
#[test]
fn every_vertex_swap_of_the_icosahedron_is_named_self_intersecting() {
    let text =
        std::fs::read_to_string(common::root().join("examples/icosahedron-35mm.off")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let first = lines.iter().position(|l| l.starts_with("12 20")).unwrap() + 1;
    let dir = common::scratch("swaps");
    let board = dir.join("b.kicad_pcb");
    let mut refused = 0;
    for i in 0..12 {
        for j in i + 1..12 {
            let mut l = lines.clone();
            l.swap(first + i, first + j);
            let mesh = dir.join(format!("swap-{i}-{j}.off"));
            std::fs::write(&mesh, l.join("\n")).unwrap();
            let out = common::run(&[mesh.to_str().unwrap(), "-o", board.to_str().unwrap()]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(4), "swap {i}<->{j}: {err}");
            assert!(
                err.contains("faces ") && err.contains(" cross or touch at "),
                "swap {i}<->{j}: {err}"
            );
            assert!(!board.exists());
            std::fs::remove_file(&mesh).unwrap();
            refused += 1;
        }
    }
    assert_eq!(refused, 66);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn repairable_meshes_load_with_warnings() {
    let dir = common::scratch("repair");
    for (f, warn) in [
        ("flipped-icosa.off", "re-oriented"),
        ("quad-cube.obj", "triangulated"),
    ] {
        let out = common::run(&[
            &fixture(f),
            "-o",
            dir.join("b.kicad_pcb").to_str().unwrap(),
            "--auto-scale",
            "--outline-only",
        ]);
        let so = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(so.contains(warn), "{f}: {so}");
    }
}

#[test]
fn bad_flags_are_usage_errors() {
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let ex = ex.to_str().unwrap();
    let dir = common::scratch("flags");
    let b = dir.join("b.kicad_pcb");
    let b = b.to_str().unwrap();
    expect_failure(&[ex, "-o", b, "--no-such-flag"], 2, "--no-such-flag");
    expect_failure(&[ex, "-o", b, "--heuristic", "random"], 2, "random");
    expect_failure(&[ex, "-o", b, "--scale", "-1"], 2, "scale");
    expect_failure(&[ex, "-o", b, "--scale", "nan"], 2, "scale");
    expect_failure(&[ex, "-o", b, "--fab-margin", "-3"], 2, "fab-margin");
    expect_failure(
        &[ex, "-o", b, "--connector-face", "99"],
        2,
        "connector-face",
    );
    expect_failure(
        &[ex, "-o", b, "--support-thickness", "0"],
        2,
        "support-thickness",
    );
    // a --module file is an input file: missing or unparsable is 3, like the mesh's
    let missing = dir.join("no-such-module.json");
    expect_failure(
        &[ex, "-o", b, "--module", missing.to_str().unwrap()],
        3,
        "no-such-module",
    );
    let garbled = dir.join("garbled-module.json");
    std::fs::write(&garbled, "{ not json").unwrap();
    expect_failure(
        &[ex, "-o", b, "--module", garbled.to_str().unwrap()],
        3,
        "garbled-module",
    );
    std::fs::remove_file(&garbled).unwrap();
    let bad_name = dir.join("board.txt");
    expect_failure(&[ex, "-o", bad_name.to_str().unwrap()], 6, ".kicad_pcb");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn too_small_mesh_says_how_much_to_scale_and_auto_scale_fixes_it() {
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let ex = ex.to_str().unwrap();
    let dir = common::scratch("small");
    let b = dir.join("b.kicad_pcb");
    let b = b.to_str().unwrap();
    let out = common::run(&[ex, "-o", b, "--scale", "0.3", "--outline-only"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(5), "{err}");
    assert!(err.contains("scale the mesh by"), "{err}");
    assert!(!std::path::Path::new(b).exists());
    // the suggested factor really works
    let factor: f64 = err
        .split("scale the mesh by ")
        .nth(1)
        .and_then(|s| s.split(|c: char| !(c.is_ascii_digit() || c == '.')).next())
        .and_then(|s| s.parse().ok())
        .expect("a factor");
    let scale = format!("{}", 0.3 * factor);
    let ok = common::run(&[ex, "-o", b, "--scale", &scale, "--outline-only"]);
    assert!(
        ok.status.success(),
        "scale {scale}: {}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // and --auto-scale gets there alone and reports it
    let rep = dir.join("r.json");
    let out = common::run(&[
        ex,
        "-o",
        b,
        "--scale",
        "0.3",
        "--auto-scale",
        "--outline-only",
        "--report",
        rep.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&common::read(&rep)).unwrap();
    assert!(r["auto_scale"].as_f64().unwrap() > 1.0);
}

#[test]
fn drc_and_fab_without_kicad_fail_before_writing() {
    let ex = common::root().join("examples/tetrahedron-40mm.off");
    let dir = common::scratch("nokicad");
    let b = dir.join("b.kicad_pcb");
    for flag in [
        vec!["--drc"],
        vec!["--fab", dir.join("fab").to_str().unwrap()],
    ] {
        let mut args = vec![ex.to_str().unwrap(), "-o", b.to_str().unwrap()];
        args.extend(flag.iter().copied());
        let out = std::process::Command::new(common::bin())
            .env("PCBEND_KICAD_CLI", "/nonexistent/kicad-cli")
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(7), "{err}");
        assert!(err.contains("Install KiCad 9"), "{err}");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "files written without KiCad"
        );
    }
}

#[test]
fn mesh_too_large_for_any_panel_is_incompatible_and_writes_nothing() {
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let ex = ex.to_str().unwrap();
    let dir = common::scratch("huge");
    let b = dir.join("b.kicad_pcb");
    let b = b.to_str().unwrap();
    let sup = dir.join("s.stl");
    let rep = dir.join("r.json");
    // 35 mm edges × 3e9: 1e11 mm coordinates (a mesh in the wrong units)
    let args = [
        ex,
        "-o",
        b,
        "--scale",
        "3e9",
        "--support",
        sup.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
    ];
    expect_failure(&args, 5, "too large for any PCB panel");
    let out = common::run(&args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1.699e11 mm across"), "the size: {err}");
    assert!(err.contains("at most 2000 mm"), "the panel: {err}");
    assert!(
        !err.contains("fold-back"),
        "an input error, not a bug: {err}"
    );
    // the same from an OFF written with huge coordinates
    let off = dir.join("huge.off");
    std::fs::write(
        &off,
        "OFF\n4 4 0\n0 0 0\n3e11 0 0\n0 3e11 0\n0 0 3e11\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    )
    .unwrap();
    expect_failure(
        &[off.to_str().unwrap(), "-o", b, "--outline-only"],
        5,
        "too large for any PCB panel",
    );
    std::fs::remove_file(&off).unwrap();
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "files written for a mesh too large"
    );
}

#[test]
fn a_mesh_just_under_the_panel_bound_folds_back() {
    // 1.7 m across: a big but real board is not caught by the panel bound
    let ex = common::root().join("examples/icosahedron-35mm.off");
    let dir = common::scratch("big");
    let b = dir.join("b.kicad_pcb");
    let out = common::run(&[
        ex.to_str().unwrap(),
        "-o",
        b.to_str().unwrap(),
        "--scale",
        "30",
        "--outline-only",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(b.exists());
}

/// An outline-only run makes an earlier run's LED map wrong, so it is removed, but only
/// once the new files are all written: a run that fails while writing leaves the map (and
/// the board it belongs to) as they were.
#[test]
fn a_stale_led_map_is_removed_only_after_a_good_write() {
    let dir = common::scratch("stale-map");
    let ico = common::root().join("examples/icosahedron-35mm.off");
    let board = dir.join("ico.kicad_pcb");
    let map = dir.join("ico.leds.json");
    let (i, b) = (ico.to_str().unwrap(), board.to_str().unwrap());
    common::run_ok(&[i, "-o", b], "ico with LEDs");
    let before = std::fs::read(&map).unwrap();
    // a support path under a regular file cannot be written: exit 6, nothing touched
    let blocked = dir.join("ico.kicad_pro").join("s.stl");
    let out = common::run(&[
        i,
        "-o",
        b,
        "--outline-only",
        "--support",
        blocked.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(6),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&map).unwrap(),
        before,
        "the map changed on a failed run"
    );
    common::run_ok(&[i, "-o", b, "--outline-only"], "ico outline only");
    assert!(
        !map.exists() && !dir.join("ico.leds.csv").exists(),
        "stale map kept"
    );
}

/// Two example icosahedra side by side, 1 mm apart at their nearest edges: the faces there
/// look at each other with no room for two 0.6 mm boards (1.2 mm), still less with the
/// parts on them. Exit 5 naming both faces and the scale that makes room, before anything
/// is written; at that scale the outline-only board is built.
#[test]
fn faces_too_close_to_fold_say_how_far_to_scale() {
    let text =
        std::fs::read_to_string(common::root().join("examples/icosahedron-35mm.off")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let first = lines.iter().position(|l| l.starts_with("12 20")).unwrap() + 1;
    let v: Vec<Vec<f64>> = (lines[first..first + 12].iter())
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    let r = v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    let mut off = String::from("OFF\n24 40 0\n");
    for dx in [0.0, 2.0 * r + 1.0] {
        for p in &v {
            off += &format!("{} {} {}\n", p[0] + dx, p[1], p[2]);
        }
    }
    for k in [0, 12] {
        for l in &lines[first + 12..first + 32] {
            let t: Vec<usize> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
            off += &format!("3 {} {} {}\n", t[1] + k, t[2] + k, t[3] + k);
        }
    }
    let dir = common::scratch("too-close");
    let mesh = dir.join("two-icosahedra.off");
    std::fs::write(&mesh, off).unwrap();
    let board = dir.join("b.kicad_pcb");
    let (m, b) = (mesh.to_str().unwrap(), board.to_str().unwrap());
    expect_failure(&[m, "-o", b, "--outline-only"], 5, "1.00 mm apart");
    expect_failure(
        &[m, "-o", b, "--outline-only"],
        5,
        "scale the mesh by at least 1.20",
    );
    // with the LED modules' parts (the small module's tallest part) more room is needed
    expect_failure(&[m, "-o", b], 5, "need 3.00 mm");
    assert!(!board.exists());
    common::run_ok(
        &[m, "-o", b, "--outline-only", "--scale", "1.21", "-q"],
        "scaled apart",
    );
}
