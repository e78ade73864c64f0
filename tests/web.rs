//! The web page (`web/`, built by `web/build.sh` into `web/dist/`) in a real headless
//! Chromium: the repository served on loopback (a small static server here), the page opened
//! with its test hook `?mesh=URL`, and what it made compared with the command line's run on the
//! same mesh — the same board bytes (SHA-256), the same LED count, the same error line for a
//! bad mesh.

mod common;

use common::browser::{Browser, chromium};
use common::{bin, loud, root, run_ok, scratch};
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The built page, or None (loudly skipped; on CI a failure: `.ci/run` builds it).
fn dist(test: &str) -> Option<PathBuf> {
    let d = root().join("web/dist");
    if d.join("pcbend.wasm").is_file() {
        return Some(d);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true" || v == "1") {
        panic!("{test}: web/dist/pcbend.wasm missing on CI (.ci/run runs bash web/build.sh)");
    }
    loud(&format!(
        "SKIPPED {test}: the web page is not built (bash web/build.sh)"
    ));
    None
}

/// Serves the files under `dir` on 127.0.0.1 (GET only, one thread per connection) until the
/// test ends; returns the address.
fn serve(dir: PathBuf) -> String {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    std::thread::spawn(move || {
        for s in l.incoming().flatten() {
            let dir = dir.clone();
            std::thread::spawn(move || {
                let _ = answer(s, &dir);
            });
        }
    });
    addr
}

fn answer(mut s: TcpStream, dir: &Path) -> std::io::Result<()> {
    let mut line = String::new();
    let mut r = BufReader::new(s.try_clone()?);
    r.read_line(&mut line)?;
    loop {
        let mut h = String::new();
        if r.read_line(&mut h)? == 0 || h.trim().is_empty() {
            break;
        }
    }
    let path = line.split_whitespace().nth(1).unwrap_or("/");
    let path = path.split('?').next().unwrap_or("/");
    let file = dir.join(path.trim_start_matches('/'));
    let ok = !path.contains("..") && file.is_file();
    let (status, body) = if ok {
        ("200 OK", std::fs::read(&file)?)
    } else {
        ("404 Not Found", b"not found".to_vec())
    };
    let kind = match file.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        _ => "application/octet-stream",
    };
    write!(
        s,
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    s.write_all(&body)
}

fn sha256(p: &Path) -> String {
    let out = Command::new("sha256sum")
        .arg(p)
        .output()
        .expect("sha256sum");
    String::from_utf8_lossy(&out.stdout)
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

/// Waits until the page is done or failed; its dataset.
fn finished(b: &mut Browser, what: &str) -> serde_json::Value {
    b.wait_for("document.body.dataset.status", 300.0, what, |v| {
        v == "done" || v == "error"
    });
    b.eval("Object.assign({}, document.body.dataset)")
}

/// Opens the page on `query` and waits until it is done or failed; its dataset.
fn page_run(exe: &Path, dir: &Path, addr: &str, query: &str) -> serde_json::Value {
    let url = format!("http://{addr}/web/dist/index.html?{query}");
    let mut b = Browser::open(exe, dir, &url);
    finished(&mut b, &format!("the page on {query}"))
}

#[test]
fn the_page_makes_the_command_lines_board_and_its_errors() {
    let test = "the_page_makes_the_command_lines_board_and_its_errors";
    let Some(_) = dist(test) else { return };
    let Some(exe) = chromium(test) else { return };
    let dir = scratch("web-page");
    let addr = serve(root());

    // the command line on the shipped icosahedron, default options
    let mesh = root().join("examples/icosahedron-35mm.off");
    let board = dir.join("icosahedron-35mm.kicad_pcb");
    let report = dir.join("icosahedron-35mm.json");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run_ok(
        &[&s(&mesh), "-o", &s(&board), "-q", "--report", &s(&report)],
        "the example",
    );
    let rep: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();

    let url = format!("http://{addr}/web/dist/index.html?mesh=/examples/icosahedron-35mm.off");
    let mut b = Browser::open(&exe, &dir, &url);
    let d = finished(&mut b, "the page on the example");
    assert_eq!(d["status"], "done", "{d}");
    // the progress bar went through the stages, and over every face
    let stages: Vec<&str> = d["stages"].as_str().unwrap().split(',').collect();
    for s in [
        "unfolding",
        "placing and routing",
        "filling zones",
        "building the support",
        "building the diffuser",
    ] {
        assert!(stages.contains(&s), "{s} not in {stages:?}");
    }
    assert_eq!(d["faces"], "20");
    assert_eq!(
        d["boardSha256"].as_str().unwrap(),
        sha256(&board),
        "the page's board is the command line's, byte for byte"
    );
    assert_eq!(
        d["leds"].as_str().unwrap().parse::<u64>().unwrap(),
        rep["leds"]["final"].as_u64().unwrap()
    );
    eprintln!("the page: {} LEDs in {} s", d["leds"], d["seconds"]);
    // Cancel stops a run (the worker is ended); the next run gives the same board
    b.eval("document.getElementById('run').click(); document.getElementById('cancel').click(); 1");
    let s = b.eval("[document.body.dataset.status, document.getElementById('stage').textContent]");
    assert_eq!(s, serde_json::json!(["idle", "cancelled"]));
    b.eval("document.getElementById('run').click(); 1");
    let again = finished(&mut b, "the page's second run");
    assert_eq!(again["boardSha256"], d["boardSha256"]);
    drop(b); // one browser per profile folder

    // a bad mesh: the command line's error line, word for word
    let fixtures = root().join("tests/fixtures/meshes");
    let cli = Command::new(bin())
        .current_dir(&fixtures)
        .args(["nonmanifold-edge.off", "-o"])
        .arg(dir.join("bad.kicad_pcb"))
        .output()
        .unwrap();
    assert!(!cli.status.success());
    let stderr = String::from_utf8_lossy(&cli.stderr);
    let line = stderr
        .lines()
        .rfind(|l| l.starts_with("pcbend: error:"))
        .unwrap();
    let d = page_run(
        &exe,
        &dir,
        &addr,
        "mesh=/tests/fixtures/meshes/nonmanifold-edge.off",
    );
    assert_eq!(d["status"], "error", "{d}");
    assert_eq!(d["error"].as_str().unwrap(), line);
}

/// The README's screenshot of the page after a run on the example (by hand: writes
/// `docs/web-page.png`).
#[test]
#[ignore]
fn screenshot_for_the_readme() {
    let test = "screenshot_for_the_readme";
    let Some(_) = dist(test) else { return };
    let Some(exe) = chromium(test) else { return };
    let dir = scratch("web-shot");
    let addr = serve(root());
    let url = format!("http://{addr}/web/dist/index.html?mesh=/examples/icosahedron-35mm.off");
    let mut b = Browser::open(&exe, &dir, &url);
    b.call(
        "Emulation.setDeviceMetricsOverride",
        serde_json::json!({ "width": 1280, "height": 720, "deviceScaleFactor": 1, "mobile": false }),
    );
    b.wait_for("document.body.dataset.status", 300.0, "the page", |v| {
        v == "done"
    });
    std::thread::sleep(std::time::Duration::from_millis(500));
    let b64 = dir.join("shot.b64");
    std::fs::write(&b64, b.screenshot_base64()).unwrap();
    let png = Command::new("base64").arg("-d").arg(&b64).output().unwrap();
    assert!(png.status.success());
    std::fs::write(root().join("docs/web-page.png"), png.stdout).unwrap();
}

/// Seconds in the page against the command line on one thread, same options (by hand:
/// `cargo test --release --test web -- --ignored --nocapture page_against_the_command_line`).
/// The paper meshes are copied into `web/dist/meshes/` to be served beside the page.
#[test]
#[ignore]
fn page_against_the_command_line() {
    let test = "page_against_the_command_line";
    let Some(dist) = dist(test) else { return };
    let Some(exe) = chromium(test) else { return };
    let dir = scratch("web-timing");
    let addr = serve(root());
    let mut meshes = vec![root().join("examples/icosahedron-35mm.off")];
    meshes.extend(common::paper_mesh("dome-081"));
    std::fs::create_dir_all(dist.join("meshes")).unwrap();
    for m in meshes {
        let name = m.file_name().unwrap().to_string_lossy().into_owned();
        std::fs::copy(&m, dist.join("meshes").join(&name)).unwrap();
        let stem = m.file_stem().unwrap().to_string_lossy().into_owned();
        let report = dir.join(format!("{stem}.json"));
        let t = std::time::Instant::now();
        let out = Command::new(bin())
            .env("RAYON_NUM_THREADS", "1")
            .arg(&m)
            .arg("-o")
            .arg(dir.join(format!("{stem}.kicad_pcb")))
            .arg("--support")
            .arg(dir.join(format!("{stem}-support.stl")))
            .arg("--diffuser")
            .arg(dir.join(format!("{stem}-diffuser.stl")))
            .arg("--glb")
            .arg(dir.join(format!("{stem}.glb")))
            .arg("--report")
            .arg(&report)
            .arg("-q")
            .output()
            .unwrap();
        let cli = t.elapsed().as_secs_f64();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let d = page_run(&exe, &dir, &addr, &format!("mesh=/web/dist/meshes/{name}"));
        assert_eq!(d["status"], "done", "{d}");
        assert_eq!(
            d["boardSha256"].as_str().unwrap(),
            sha256(&dir.join(format!("{stem}.kicad_pcb")))
        );
        eprintln!(
            "{name}: {} LEDs; the page {} s, the command line on 1 thread {cli:.2} s (same options: support, diffuser, glb)",
            d["leds"], d["seconds"]
        );
    }
}
