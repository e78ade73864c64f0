//! `pcbend light --serve`: the live preview page in a real headless browser (Chromium over the
//! DevTools protocol, `common::browser`), together with DDP to a local UDP socket; and the
//! server's command line and error paths without a browser.

mod common;

use common::browser::{Browser, chromium};
use common::{bin, root, run, run_ok, scratch};
use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant, SystemTime};

/// The example icosahedron's LED map (225 LEDs), built into `dir`.
fn ico_map(dir: &Path) -> PathBuf {
    let board = dir.join("ico.kicad_pcb");
    let ex = root().join("examples/icosahedron-35mm.off");
    run_ok(
        &[ex.to_str().unwrap(), "-o", board.to_str().unwrap(), "-q"],
        "pcbend on the example",
    );
    dir.join("ico.leds.json")
}

fn led_count(map: &Path) -> usize {
    let v: Value = serde_json::from_slice(&std::fs::read(map).unwrap()).unwrap();
    v["leds"].as_array().unwrap().len()
}

/// Saves a shader as editors do (a new file renamed over the old, so the live loop never
/// reads half of it), its mtime `step` seconds ahead so the change shows even within one
/// mtime tick.
fn write_shader(path: &Path, src: &str, step: u64) {
    let tmp = path.with_extension("lua.new");
    std::fs::write(&tmp, src).unwrap();
    let f = std::fs::File::options().write(true).open(&tmp).unwrap();
    f.set_modified(SystemTime::now() + Duration::from_secs(step))
        .unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

/// A running `pcbend light ... --serve`, killed when dropped; its stderr lines arrive on `err`.
struct Server {
    child: Child,
    url: String,
    err: Receiver<String>,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let mut child = Command::new(bin())
            .arg("light")
            .args(args)
            .stderr(Stdio::piped())
            .stdout(Stdio::null())
            .spawn()
            .expect("start pcbend light");
        let (tx, err) = channel();
        let stderr = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    return;
                }
            }
        });
        let deadline = Instant::now() + Duration::from_secs(20);
        let url = loop {
            let line = err
                .recv_timeout(deadline.saturating_duration_since(Instant::now()))
                .expect("pcbend prints the preview's URL");
            if let Some(i) = line.find("http://") {
                break line[i..].split_whitespace().next().unwrap().to_string();
            }
        };
        Server { child, url, err }
    }

    fn addr(&self) -> String {
        self.url
            .trim_start_matches("http://")
            .trim_end_matches('/')
            .to_string()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// FNV-1a (32 bit) of a frame, as the page's `data-hash`.
fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u32 = 0x811c_9dc5;
    for &b in bytes {
        h ^= b as u32;
        h = h.wrapping_mul(0x0100_0193);
    }
    format!("{h:08x}")
}

/// The newest complete DDP frame on `rx` (waits up to 5 s for one).
fn ddp_frame(rx: &UdpSocket, leds: usize) -> Vec<u8> {
    let mut buf = vec![0u8; 2000];
    let mut frame = vec![0u8; 3 * leds];
    let mut last = None;
    let deadline = Instant::now() + Duration::from_secs(5);
    rx.set_read_timeout(Some(Duration::from_millis(100)))
        .unwrap();
    while Instant::now() < deadline {
        match rx.recv(&mut buf) {
            Ok(n) => {
                let off = u32::from_be_bytes(buf[4..8].try_into().unwrap()) as usize;
                frame[off..off + n - 10].copy_from_slice(&buf[10..n]);
                if buf[0] & 1 == 1 {
                    last = Some(frame.clone());
                }
            }
            Err(_) if last.is_some() => break,
            Err(_) => {}
        }
    }
    last.expect("DDP frames arrive")
}

/// Counts canvas pixels whose colour passes a test (`r`, `g`, `b` in scope).
fn pixels(b: &mut Browser, test: &str) -> u64 {
    let expr = format!(
        "(() => {{ const c = document.getElementById('view'); \
         const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data; let n = 0; \
         for (let i = 0; i < d.length; i += 4) {{ const r = d[i], g = d[i + 1], b = d[i + 2]; \
         if ({test}) n++; }} return n; }})()"
    );
    b.eval(&expr).as_u64().unwrap()
}

/// The page's `document.body.dataset` (what app.js reports for tests) as a JSON object.
const DATASET: &str = "Object.assign({}, document.body.dataset)";

fn dataset(b: &mut Browser) -> Value {
    b.eval(DATASET)
}

/// Waits until the page's dataset satisfies `ok`.
fn wait_page(b: &mut Browser, secs: f64, what: &str, ok: impl Fn(&Value) -> bool) -> Value {
    b.wait_for(DATASET, secs, what, ok)
}

#[test]
fn live_page_draws_the_leds_and_follows_shader_edits() {
    let test = "live_page_draws_the_leds_and_follows_shader_edits";
    let Some(exe) = chromium(test) else { return };
    let dir = scratch("serve-live");
    let map = ico_map(&dir);
    let n = led_count(&map);
    assert_eq!(n, 225, "the example's LED count");
    let shader = dir.join("live.lua");
    write_shader(&shader, "function shade(led, t) return 1, 0, 0 end", 0);
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let ddp = rx.local_addr().unwrap().to_string();
    let (m, s) = (map.to_str().unwrap(), shader.to_str().unwrap());
    let server = Server::start(&[m, s, "--serve", "127.0.0.1:0", "--ddp", &ddp]);
    assert!(
        !server.url.ends_with(":0/"),
        "the real port: {}",
        server.url
    );

    let mut b = Browser::open(&exe, &dir, &server.url);
    let frames = |v: &Value| v["frames"].as_str().unwrap_or("0").parse::<u64>().unwrap();
    // the page loads, draws every LED of the map, and frames arrive
    let d = wait_page(&mut b, 30.0, "page live", |v| {
        frames(v) >= 3 && v["drawn"].as_str().unwrap_or("0") != "0"
    });
    assert_eq!(d["leds"], n.to_string(), "LEDs drawn: {d}");
    // what the page got is what the LEDs got: all red
    let red: Vec<u8> = (0..n).flat_map(|_| [255, 0, 0]).collect();
    assert_eq!(ddp_frame(&rx, n), red, "DDP: all red");
    assert_eq!(d["hash"], fnv1a(&red), "page frame = the red frame: {d}");
    let reds = pixels(&mut b, "r > 150 && g < 60 && b < 60");
    assert!(reds > 2000, "the canvas glows red: {reds} red pixels");
    assert_eq!(pixels(&mut b, "g > 150 && r < 60"), 0, "nothing green yet");

    // the shader file changes: the page follows without a reload
    write_shader(
        &shader,
        "function shade(led, t) return 0, led.index % 2, 0.5 end",
        2,
    );
    let green: Vec<u8> = (0..n)
        .flat_map(|i| [0, if i % 2 == 1 { 255 } else { 0 }, 127])
        .collect();
    let want = fnv1a(&green);
    let d = wait_page(&mut b, 20.0, "new shader", |v| v["hash"] == want.as_str());
    assert_eq!(d["reloads"], "1", "one reload event: {d}");
    assert_eq!(d["leds"], n.to_string());
    // let the picture catch up with the frame, then look at it
    let drawn = |v: &Value| v["drawn"].as_str().unwrap_or("0").parse::<u64>().unwrap();
    let d0 = drawn(&d);
    wait_page(&mut b, 5.0, "redrawn", |v| drawn(v) > d0 + 1);
    let greens = pixels(&mut b, "g > 150 && r < 60");
    assert!(greens > 500, "the canvas glows green: {greens}");
    assert!(
        pixels(&mut b, "r > 150 && g < 60 && b < 60") < reds / 50,
        "the red is gone"
    );
    assert_eq!(ddp_frame(&rx, n), green, "DDP follows too");

    // a syntax error: the page shows it, the last good shader keeps running
    write_shader(&shader, "function shade(led, t)\n  return 1,, 0\nend\n", 4);
    let e = b.wait_for("document.body.dataset.error", 20.0, "error banner", |v| {
        v.as_str().is_some_and(|s| s.contains("live.lua:2:"))
    });
    let e = e.as_str().unwrap();
    assert!(e.contains("live.lua:2:"), "file:line in the banner: {e}");
    let shown = b.eval("getComputedStyle(document.getElementById('banner')).display");
    assert_eq!(shown, "block");
    let before = frames(&dataset(&mut b));
    std::thread::sleep(Duration::from_millis(500));
    let d = dataset(&mut b);
    assert!(frames(&d) > before, "frames keep coming: {d}");
    assert_eq!(d["hash"], want.as_str(), "the last good shader runs");

    // fixed: the banner goes, the new effect shows
    write_shader(&shader, "function shade(led, t) return 0, 0, 1 end", 6);
    let blue: Vec<u8> = (0..n).flat_map(|_| [0, 0, 255]).collect();
    let want = fnv1a(&blue);
    let d = wait_page(&mut b, 20.0, "fixed", |v| v["hash"] == want.as_str());
    assert_eq!(d["error"], "", "banner cleared: {d}");
    let shown = b.eval("getComputedStyle(document.getElementById('banner')).display");
    assert_eq!(shown, "none");
    drop(b);
    drop(server);
    std::fs::remove_dir_all(&dir).ok();
}

/// An open event stream of the server at `addr`.
fn events(addr: &str) -> BufReader<TcpStream> {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    s.write_all(b"GET /events HTTP/1.1\r\nHost: test\r\n\r\n")
        .unwrap();
    BufReader::new(s)
}

/// Reads an event stream until `want` appears (fails after 10 s of silence).
fn read_until(r: &mut BufReader<TcpStream>, want: &str) -> String {
    let mut all = String::new();
    let mut line = String::new();
    while !all.contains(want) {
        line.clear();
        let n = r.read_line(&mut line).unwrap_or(0);
        assert!(n > 0, "stream ended before {want:?}: {all}");
        all.push_str(&line);
    }
    all
}

#[test]
fn broken_shader_at_start_is_on_the_page_and_the_run_waits() {
    let dir = scratch("serve-broken");
    let map = root().join("tests/fixtures/light/tetrahedron-40mm-big.leds.json");
    let shader = dir.join("bad.lua");
    write_shader(&shader, "function shade(led, t)\n  return (( end\n", 0);
    let server = Server::start(&[
        map.to_str().unwrap(),
        shader.to_str().unwrap(),
        "--serve",
        "127.0.0.1:0",
    ]);
    // the page's first news is the reason, not just "no shader loaded"; frames are black
    let mut first = events(&server.addr());
    let ev = read_until(&mut first, "event: frame\nid: ");
    assert!(ev.contains("event: error\ndata: "), "{ev}");
    assert!(ev.contains("bad.lua:2:"), "{ev}");
    let black = format!("data: {}\n", "A".repeat(40)); // 30 zero bytes in base64
    let ev = read_until(&mut first, "\n\n");
    assert!(ev.contains(&black), "black while broken: {ev}");
    // a page connecting later hears it first too
    let ev = read_until(&mut events(&server.addr()), "event: frame\nid: ");
    assert!(
        ev.contains("event: error") && ev.contains("bad.lua:2:"),
        "{ev}"
    );
    // fixed on disk: a reload event, and no error for pages connecting now
    write_shader(&shader, "function shade(led, t) return 0, 1, 0 end", 2);
    read_until(&mut first, "event: reload\n");
    let ev = read_until(&mut events(&server.addr()), "event: frame\nid: ");
    assert!(!ev.contains("event: error"), "no error after the fix: {ev}");
    let mut stderr = Vec::new();
    while let Ok(l) = server.err.try_recv() {
        stderr.push(l);
    }
    assert!(
        stderr.iter().any(|l| l.contains("bad.lua:2:")),
        "the terminal says it too: {stderr:?}"
    );
    drop(server);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn serve_command_line_errors() {
    let map = root().join("tests/fixtures/light/tetrahedron-40mm-big.leds.json");
    let shader = root().join("examples/shaders/face-colours.lua");
    let (m, s) = (map.to_str().unwrap(), shader.to_str().unwrap());
    let out = run(&["light", m, s, "--serve", "nowhere", "--duration", "1"]);
    assert_eq!(out.status.code(), Some(pcbend::exit::USAGE));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ADDR:PORT"));
    // a port already taken: an output error naming the address
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let out = run(&["light", m, s, "--serve", &addr, "--duration", "1"]);
    assert_eq!(out.status.code(), Some(pcbend::exit::OUTPUT));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&addr), "{err}");
    // the default address is in the help
    let out = run(&["light", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(
        help.contains("--serve") && help.contains("127.0.0.1:8080"),
        "{help}"
    );
    // --duration ends a served run like any live run
    let t0 = Instant::now();
    let args = ["light", m, s, "--serve", "127.0.0.1:0", "--duration", "0.5"];
    run_ok(&args, "a served run with --duration");
    assert!(t0.elapsed() < Duration::from_secs(20));
}

/// The live page's frame rate on a large map, measured in the browser over 10 s: frames
/// received and pictures drawn. `PCBEND_SERVE_MAP` picks the map (default: the example's),
/// `PCBEND_SERVE_FPS` the loop's rate (default 30), `PCBEND_SERVE_SHOT` a file for a
/// base64 PNG of the page:
/// `PCBEND_SERVE_MAP=/tmp/dome/dome.leds.json cargo test --release --test serve -- --ignored --nocapture`
#[test]
#[ignore = "a measurement (10 s); run with --ignored"]
fn page_frame_rate() {
    let test = "page_frame_rate";
    let Some(exe) = chromium(test) else { return };
    let dir = scratch("serve-fps");
    let map = std::env::var_os("PCBEND_SERVE_MAP")
        .map(PathBuf::from)
        .unwrap_or_else(|| ico_map(&dir));
    let fps = std::env::var("PCBEND_SERVE_FPS").unwrap_or("30".into());
    let n = led_count(&map);
    let shader = root().join("examples/shaders/geodesic-pulse.lua");
    let args = [map.to_str().unwrap(), shader.to_str().unwrap()];
    // the loop's own rate: count the DDP frames it sends at the same time
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    let ddp = rx.local_addr().unwrap().to_string();
    let server = Server::start(&[
        args[0],
        args[1],
        "--serve",
        "127.0.0.1:0",
        "--fps",
        &fps,
        "--ddp",
        &ddp,
    ]);
    let mut b = Browser::open(&exe, &dir, &server.url);
    let num = |v: &Value, k: &str| v[k].as_str().unwrap_or("0").parse::<f64>().unwrap_or(0.0);
    wait_page(&mut b, 30.0, "page live", |v| num(v, "drawn") >= 2.0);
    // the browser's own picture rate, for comparison
    b.eval("window.rafs = 0; (function tick() { window.rafs++; requestAnimationFrame(tick); })()");
    let (t0, d0) = (Instant::now(), dataset(&mut b));
    let mut sent = 0u64;
    let mut buf = [0u8; 2000];
    rx.set_read_timeout(Some(Duration::from_millis(50)))
        .unwrap();
    while t0.elapsed() < Duration::from_secs(10) {
        if let Ok(k) = rx.recv(&mut buf) {
            sent += (k > 0 && buf[0] & 1 == 1) as u64;
        }
    }
    let (dt, d1) = (t0.elapsed().as_secs_f64(), dataset(&mut b));
    let rafs = b.eval("window.rafs").as_f64().unwrap_or(0.0) / dt;
    let got = (num(&d1, "frames") - num(&d0, "frames")) / dt;
    let drew = (num(&d1, "drawn") - num(&d0, "drawn")) / dt;
    println!(
        "page_frame_rate: {n} LEDs, loop at {fps} fps sent {:.1} frames/s over DDP; page received {got:.1} frames/s, drew {drew:.1} pictures/s ({} ms each; the browser ran {rafs:.1} animation frames/s), {} LEDs drawn",
        sent as f64 / dt,
        d1["drawms"].as_str().unwrap_or("?"),
        d1["leds"].as_str().unwrap_or("?")
    );
    if let Some(p) = std::env::var_os("PCBEND_SERVE_SHOT") {
        std::fs::write(p, b.screenshot_base64()).unwrap();
    }
    assert_eq!(d1["leds"], n.to_string());
    assert!(
        got > 5.0 && drew > 5.0,
        "the page keeps up: {got:.1} / {drew:.1}"
    );
}
