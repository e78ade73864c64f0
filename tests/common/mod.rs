//! Shared helpers of the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_pcbend"))
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn run(args: &[&str]) -> Output {
    Command::new(bin()).args(args).output().expect("run pcbend")
}

/// Runs pcbend and fails the test, with `label` and everything it printed, unless it
/// succeeded.
pub fn run_ok(args: &[&str], label: &str) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{label}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs pcbend on `mesh`, writing `board` and the report `r.json` beside it, with `extra`
/// flags and `-q`; fails the test (with `label`) unless it succeeded; returns the report.
pub fn run_report(mesh: &Path, board: &Path, extra: &[&str], label: &str) -> serde_json::Value {
    let rep = board.with_file_name("r.json");
    let mut args = vec![
        mesh.to_str().unwrap(),
        "-o",
        board.to_str().unwrap(),
        "--report",
        rep.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    run_ok(&args, label);
    serde_json::from_slice(&read(&rep)).unwrap()
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pcbend-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper's four test meshes live in the shared folder next to the repository (they are
/// not redistributed here). `PCBEND_SHARED_MESHES` points elsewhere.
pub fn paper_mesh(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("PCBEND_SHARED_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared/meshes"));
    let p = dir.join(format!("{name}.off"));
    p.is_file().then_some(p)
}

/// True when `kicad-cli` can run. When it cannot: on CI (`CI=true`) this fails the test;
/// elsewhere it prints a loud SKIPPED line and the caller returns.
pub fn kicad_available(test: &str) -> bool {
    if pcbend::testing::kicad::find().is_some() {
        return true;
    }
    if on_ci() {
        panic!("{test}: kicad-cli is required on CI but was not found");
    }
    loud(&format!(
        "SKIPPED {test}: kicad-cli not installed (see README, KiCad)"
    ));
    false
}

/// KiCad's official footprint library (Debian package `kicad-footprints`; `KICAD9_FOOTPRINT_DIR`
/// points elsewhere). Missing: fails on CI, a loud SKIPPED line elsewhere.
pub fn kicad_footprints(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("KICAD9_FOOTPRINT_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/share/kicad/footprints"));
    if dir.join("LED_SMD.pretty").is_dir() {
        return Some(dir);
    }
    if on_ci() {
        panic!(
            "{test}: KiCad's footprint library is required on CI but {} has none",
            dir.display()
        );
    }
    loud(&format!(
        "SKIPPED {test}: KiCad's footprint library not found (install kicad-footprints or set KICAD9_FOOTPRINT_DIR)"
    ));
    None
}

fn on_ci() -> bool {
    std::env::var("CI")
        .map(|v| v == "true" || v == "1")
        .unwrap_or(false)
}

pub fn skip_no_mesh(test: &str, name: &str) {
    loud(&format!(
        "SKIPPED {test}: paper mesh {name} not found (set PCBEND_SHARED_MESHES)"
    ));
}

/// Writes straight to the process's stderr: the test harness captures `eprintln!` of
/// passing tests, and a skip must be seen.
pub fn loud(msg: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "\n*** {msg} ***\n");
}

pub fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("read {}: {e}", p.display()))
}
pub mod board;
pub mod browser;
pub mod copper;
pub mod meshgen;
pub mod sx;

/// Binary STL reader for the test (welds exact duplicates).
pub fn read_stl(p: &std::path::Path) -> pcbend::TriMesh {
    let b = read(p);
    let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
    assert_eq!(b.len(), 84 + 50 * n, "binary STL size");
    let mut m = pcbend::TriMesh::default();
    let mut idx = std::collections::HashMap::new();
    for t in 0..n {
        let base = 84 + 50 * t + 12;
        let mut tri = [0usize; 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            let o = base + 12 * k;
            let f = |i: usize| f32::from_le_bytes(b[o + 4 * i..o + 4 * i + 4].try_into().unwrap());
            let key = (f(0).to_bits(), f(1).to_bits(), f(2).to_bits());
            let next = m.vertices.len();
            *slot = *idx.entry(key).or_insert_with(|| {
                m.vertices
                    .push(glam::DVec3::new(f(0) as f64, f(1) as f64, f(2) as f64));
                next
            });
        }
        m.triangles.push(tri);
    }
    m
}
