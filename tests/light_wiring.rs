//! The wiring users have: the xLights export read back, seamless `--period` previews and
//! their stated GIF timing, and the Adalight `--wait-ada` handshake through a pseudo-terminal.

mod common;

use common::{bin, root, scratch};
use pcbend::light::xlights::{XMODEL_MAX_SIDE, grid_of};
use pcbend::light::*;
use std::process::Command;

fn fixture_map_path() -> std::path::PathBuf {
    root().join("tests/fixtures/light/tetrahedron-40mm-big.leds.json")
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

// ---------------------------------------------------------------- xLights

/// The root element of an XML document as xLights' pugixml sees it: its name and attributes
/// (entities decoded). Panics on anything malformed for this one-element format.
fn parse_root(xml: &str) -> (String, Vec<(String, String)>) {
    let body = xml
        .strip_prefix("<?xml version=\"1.0\" encoding=\"UTF-8\"?>")
        .expect("XML declaration")
        .trim_start();
    let body = body.strip_prefix('<').expect("root element");
    let name_end = body.find(char::is_whitespace).expect("attributes");
    let name = body[..name_end].to_string();
    let mut rest = &body[name_end..];
    let mut attrs = Vec::new();
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix('>') {
            let close = format!("</{name}>");
            assert_eq!(r.trim(), close, "only a closing tag after the attributes");
            break;
        }
        let eq = rest.find('=').expect("attribute =");
        let key = rest[..eq].trim().to_string();
        assert!(
            key.chars().all(|c| c.is_ascii_alphanumeric()),
            "attribute name {key:?}"
        );
        let after = rest[eq + 1..].strip_prefix('"').expect("quoted value");
        let end = after.find('"').expect("closing quote");
        let raw = &after[..end];
        assert!(!raw.contains('<'), "raw < in attribute {key}");
        let value = raw
            .replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&apos;", "'")
            .replace("&amp;", "&");
        assert!(
            attrs.iter().all(|(k, _): &(String, String)| *k != key),
            "duplicate attribute {key}"
        );
        attrs.push((key, value));
        rest = &after[end + 1..];
    }
    (name, attrs)
}

fn attr<'a>(attrs: &'a [(String, String)], key: &str) -> &'a str {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no {key} attribute"))
}

/// Reads an .xmodel back the way xLights' `ParseCustomModel` does and checks it against the
/// map: dimensions as declared, every LED exactly once, node n = LED n-1, cells monotone in
/// x (columns), z (rows, top first) and y (layers, front first). Returns (width, height, depth).
fn check_xmodel(xml: &str, map: &LedMap) -> (usize, usize, usize) {
    let (root_name, attrs) = parse_root(xml);
    assert_eq!(root_name, "custommodel");
    for key in [
        "name",
        "StringType",
        "Transparency",
        "PixelSize",
        "ModelBrightness",
        "Antialias",
        "StrandNames",
        "NodeNames",
    ] {
        attr(&attrs, key);
    }
    assert_eq!(attr(&attrs, "StringType"), "RGB Nodes");
    let w: usize = attr(&attrs, "parm1").parse().unwrap();
    let h: usize = attr(&attrs, "parm2").parse().unwrap();
    let d: usize = attr(&attrs, "Depth").parse().unwrap();
    assert!(w.max(h).max(d) <= XMODEL_MAX_SIDE);
    let data = attr(&attrs, "CustomModel");
    let n = map.len();
    let mut at: Vec<Option<(usize, usize, usize)>> = vec![None; n];
    let layers: Vec<&str> = data.split('|').collect();
    assert_eq!(layers.len(), d, "Depth layers");
    for (l, layer) in layers.iter().enumerate() {
        let rows: Vec<&str> = layer.split(';').collect();
        assert_eq!(rows.len(), h, "layer {l}: parm2 rows");
        for (r, row) in rows.iter().enumerate() {
            let cells: Vec<&str> = row.split(',').collect();
            assert_eq!(cells.len(), w, "layer {l} row {r}: parm1 cells");
            for (c, cell) in cells.iter().enumerate() {
                if cell.is_empty() {
                    continue;
                }
                let node: usize = cell.parse().expect("a node number");
                assert!((1..=n).contains(&node), "node {node} of {n}");
                assert!(at[node - 1].is_none(), "node {node} twice");
                at[node - 1] = Some((l, r, c));
            }
        }
    }
    let at: Vec<(usize, usize, usize)> = at
        .iter()
        .enumerate()
        .map(|(i, a)| a.unwrap_or_else(|| panic!("LED {i} (node {}) missing", i + 1)))
        .collect();
    for (i, a) in map.leds.iter().enumerate() {
        for (j, b) in map.leds.iter().enumerate() {
            let (pa, pb) = (a.position, b.position);
            if pa[0] < pb[0] {
                assert!(at[i].2 <= at[j].2, "x order: LEDs {i}, {j}");
            }
            if pa[2] < pb[2] {
                assert!(
                    at[i].1 >= at[j].1,
                    "z order (rows top first): LEDs {i}, {j}"
                );
            }
            if pa[1] < pb[1] {
                assert!(
                    at[i].0 <= at[j].0,
                    "y order (layers front first): LEDs {i}, {j}"
                );
            }
        }
    }
    (w, h, d)
}

#[test]
fn xlights_export_reads_back_in_chain_order() {
    // through the binary, on the fixture board's map
    let dir = scratch("xmodel");
    let out = dir.join("tetra.xmodel");
    let o = common::run_ok(
        &[
            "light",
            fixture_map_path().to_str().unwrap(),
            "--export-xlights",
            out.to_str().unwrap(),
        ],
        "export xlights",
    );
    let map = LedMap::load(&fixture_map_path()).unwrap();
    let xml = std::fs::read_to_string(&out).unwrap();
    let (w, h, d) = check_xmodel(&xml, &map);
    assert!(
        stderr(&o).contains(&format!("{} nodes on a {w}x{h}x{d} grid", map.len())),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        parse_root(&xml).1[0],
        ("name".into(), "tetrahedron-40mm-big".into())
    );
    // the smallest grid: one cell less on the longest side puts two LEDs in one cell
    let side = w.max(h).max(d);
    assert!(side > 1);
    assert!(
        grid_of(&map, side - 1).clash().is_some(),
        "{side} is not minimal"
    );

    // a denser map (300 LEDs over a 40 mm cube) through the library
    let dense = pcbend::testing::synthetic_led_map(300, 3);
    let (grid, xml) = xlights_xmodel(&dense, "cube").unwrap();
    let dims = check_xmodel(&xml, &dense);
    assert_eq!(dims, (grid.width, grid.height, grid.depth));
    assert!(grid_of(&dense, grid.side() - 1).clash().is_some());
}

#[test]
fn xlights_export_of_coincident_leds_is_a_clear_error() {
    let dir = scratch("xmodel-bad");
    let text = std::fs::read_to_string(fixture_map_path()).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["leds"][3]["position"] = v["leds"][1]["position"].clone();
    let map = dir.join("twins.leds.json");
    std::fs::write(&map, v.to_string()).unwrap();
    let out = dir.join("twins.xmodel");
    let o = common::run(&[
        "light",
        map.to_str().unwrap(),
        "--export-xlights",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(6), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("LEDs 1 and 3 share a cell"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing half-written");
}

// ---------------------------------------------------------------- previews

/// (frame count, each frame's delay in cs) of a GIF file.
fn gif_delays(path: &std::path::Path) -> Vec<u16> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut dec = opts
        .read_info(std::fs::File::open(path).unwrap())
        .expect("a GIF");
    let mut delays = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        delays.push(f.delay);
    }
    delays
}

#[test]
fn preview_states_its_timing_and_the_gif_has_it() {
    let dir = scratch("period-gif");
    let gif = dir.join("p.gif");
    let shader = root().join("examples/shaders/chain-wind.lua");
    let map = fixture_map_path();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "light",
            map.to_str().unwrap(),
            shader.to_str().unwrap(),
            "--preview",
            gif.to_str().unwrap(),
            "--size",
            "32x24",
        ];
        args.extend_from_slice(extra);
        common::run_ok(&args, "preview")
    };
    // 30 fps cannot be stored: 3 cs = 33.33 fps, one 1 s period = 33 frames = 0.99 s
    let o = run(&["--period", "1", "--fps", "30"]);
    let e = stderr(&o);
    assert!(
        e.contains("30 fps asked, GIF delays are centiseconds: 3 cs = 33.33 fps"),
        "{e}"
    );
    assert!(
        e.contains(
            "33 frames, 32x24, 3 cs per frame (33.33 fps), loop 0.99 s (one 1 s period, seamless)"
        ),
        "{e}"
    );
    assert_eq!(gif_delays(&gif), vec![3; 33]);
    // 25 fps is exact: no note, 4 cs, 2.4 s = 60 frames
    let o = run(&["--period", "2.4", "--fps", "25"]);
    let e = stderr(&o);
    assert!(!e.contains("GIF delays are centiseconds"), "{e}");
    assert!(
        e.contains("60 frames, 32x24, 4 cs per frame (25 fps), loop 2.4 s"),
        "{e}"
    );
    assert_eq!(gif_delays(&gif), vec![4; 60]);
    // without a period: --frames at --fps, stated the same way
    let o = run(&["--frames", "7", "--fps", "12"]);
    let e = stderr(&o);
    assert!(
        e.contains("12 fps asked, GIF delays are centiseconds: 8 cs = 12.5 fps"),
        "{e}"
    );
    assert!(
        e.contains("7 frames, 32x24, 8 cs per frame (12.5 fps), loop 0.56 s"),
        "{e}"
    );
    assert_eq!(gif_delays(&gif), vec![8; 7]);
}

#[test]
fn period_preview_loops_seamlessly() {
    let map = LedMap::load(&fixture_map_path()).unwrap();
    let period = 1.3;
    let mut shader = Shader::new(&map).unwrap();
    shader.set_period(Some(period)).unwrap();
    shader
        .load_source(
            "loop.lua",
            "function shade(led, t)
               local v = 0.5 + 0.5 * math.sin(2 * math.pi * t / period + led.index)
               return v, 1 - v, 0.5 + 0.4 * math.cos(2 * math.pi * t / period)
             end",
        )
        .unwrap();
    let timing = PreviewTiming::period(period, 30.0);
    assert_eq!(timing.frames, 43, "round(1.3 s × 33.33 fps)");
    let preview = Preview::new(&map, View::Iso, 64, 64);
    let image = |shader: &mut Shader, t: f64| {
        let mut c = Vec::new();
        shader.eval(t, &mut c).unwrap();
        preview.render(&c)
    };
    let first = image(&mut shader, timing.time(0));
    let after_last = image(&mut shader, timing.time(timing.frames));
    let last = image(&mut shader, timing.time(timing.frames - 1));
    assert_eq!(after_last, first, "the frame after the last is the first");
    assert_ne!(last, first, "the last frame is not a repeat of the first");
    assert!((0..timing.frames).all(|i| timing.time(i) < period));
    // the wrap is one ordinary step
    let step = timing.time(1) - timing.time(0);
    let wrap = period - timing.time(timing.frames - 1);
    assert!((wrap - step).abs() < 1e-12, "wrap {wrap} vs step {step}");
    // and the GIF holds exactly those frames
    let gif = preview_gif_timed(&map, &mut shader, &timing, (64, 64), View::Iso).unwrap();
    let dir = scratch("period-lib");
    std::fs::write(dir.join("l.gif"), &gif).unwrap();
    assert_eq!(gif_delays(&dir.join("l.gif")), vec![3; 43]);
}

#[test]
fn period_is_nil_without_one() {
    let map = LedMap::load(&fixture_map_path()).unwrap();
    let src =
        "function shade(led, t) if period == nil then return 1, 0, 0 end return 0, period, 0 end";
    let mut s = Shader::new(&map).unwrap();
    s.load_source("p.lua", src).unwrap();
    let mut c = Vec::new();
    s.eval(0.0, &mut c).unwrap();
    assert_eq!(c[0], [1.0, 0.0, 0.0]);
    s.set_period(Some(0.5)).unwrap();
    s.load_source("p.lua", src).unwrap();
    s.eval(0.0, &mut c).unwrap();
    assert_eq!(c[0], [0.0, 0.5, 0.0]);
}

// ---------------------------------------------------------------- Adalight through a pty

#[cfg(unix)]
mod pty {
    use super::*;
    use std::time::{Duration, Instant};

    /// A pseudo-terminal pair: the test plays the Arduino on the master side, pcbend opens
    /// the slave's /dev/pts path as its serial port. Both ends raw (no echo, no CR/LF
    /// translation), as a USB serial port is.
    pub struct Pty {
        pub master: i32,
        slave: i32,
        pub path: String,
    }

    impl Pty {
        pub fn open() -> Pty {
            let (mut master, mut slave) = (0, 0);
            let rc = unsafe {
                libc::openpty(
                    &mut master,
                    &mut slave,
                    std::ptr::null_mut(),
                    std::ptr::null(),
                    std::ptr::null(),
                )
            };
            assert_eq!(rc, 0, "openpty: {}", std::io::Error::last_os_error());
            let mut name = [0 as libc::c_char; 128];
            let rc = unsafe { libc::ttyname_r(slave, name.as_mut_ptr(), name.len()) };
            assert_eq!(rc, 0, "ttyname_r");
            let path = unsafe { std::ffi::CStr::from_ptr(name.as_ptr()) }
                .to_string_lossy()
                .into_owned();
            for fd in [master, slave] {
                unsafe {
                    let mut t: libc::termios = std::mem::zeroed();
                    assert_eq!(libc::tcgetattr(fd, &mut t), 0);
                    libc::cfmakeraw(&mut t);
                    assert_eq!(libc::tcsetattr(fd, libc::TCSANOW, &t), 0);
                }
            }
            Pty {
                master,
                slave,
                path,
            }
        }

        pub fn write(&self, bytes: &[u8]) {
            let n = unsafe { libc::write(self.master, bytes.as_ptr().cast(), bytes.len()) };
            assert_eq!(n, bytes.len() as isize, "write to the pty");
        }

        /// Whatever arrives within `wait`.
        pub fn read(&self, wait: Duration) -> Vec<u8> {
            let mut pfd = libc::pollfd {
                fd: self.master,
                events: libc::POLLIN,
                revents: 0,
            };
            let ready = unsafe { libc::poll(&mut pfd, 1, wait.as_millis() as i32) };
            if ready <= 0 || pfd.revents & libc::POLLIN == 0 {
                return Vec::new();
            }
            let mut buf = [0u8; 4096];
            let n = unsafe { libc::read(self.master, buf.as_mut_ptr().cast(), buf.len()) };
            if n <= 0 {
                return Vec::new();
            }
            buf[..n as usize].to_vec()
        }
    }

    impl Drop for Pty {
        fn drop(&mut self) {
            unsafe {
                libc::close(self.master);
                libc::close(self.slave);
            }
        }
    }

    fn shader() -> std::path::PathBuf {
        let dir = scratch("ada-shader");
        let p = dir.join("orange.lua");
        std::fs::write(&p, "function shade(led, t) return 1, 0.5, 0 end").unwrap();
        p
    }

    /// `pcbend light` streaming a constant orange to the pty, waiting `wait` s for "Ada".
    fn pcbend_on(pty: &Pty, wait: &str, duration: &str) -> Command {
        let mut c = Command::new(bin());
        c.args([
            "light",
            fixture_map_path().to_str().unwrap(),
            shader().to_str().unwrap(),
            "--serial",
            &pty.path,
            "--wait-ada",
            wait,
            "--duration",
            duration,
            "--fps",
            "10",
        ]);
        c
    }

    #[test]
    fn waits_for_the_greeting_then_streams_adalight() {
        let pty = Pty::open();
        let t0 = Instant::now();
        let mut child = pcbend_on(&pty, "5", "0.3")
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // the sketch is still "booting": nothing may arrive before its greeting
        let early = pty.read(Duration::from_millis(800));
        assert!(early.is_empty(), "sent before the greeting: {early:?}");
        // boot noise, then the greeting split over two writes
        pty.write(b"\x00\xffA");
        pty.write(b"da\n");
        let greeted = Instant::now();
        let n = 10;
        let want = 6 + 3 * n;
        let mut got = Vec::new();
        while got.len() < want && greeted.elapsed() < Duration::from_secs(5) {
            got.extend(pty.read(Duration::from_millis(100)));
        }
        assert!(
            got.len() >= want,
            "only {} bytes after the greeting",
            got.len()
        );
        // header: 'A' 'd' 'a', LED count − 1 (hi, lo), hi ^ lo ^ 0x55
        let (hi, lo) = (((n - 1) >> 8) as u8, ((n - 1) & 0xFF) as u8);
        assert_eq!(&got[..6], &[b'A', b'd', b'a', hi, lo, hi ^ lo ^ 0x55]);
        // RGB per LED (1, 0.5, 0 → 255, 127, 0), as the library encodes it
        let rgb: Vec<u8> = (0..n).flat_map(|_| [255u8, 127, 0]).collect();
        assert_eq!(&got[6..want], &rgb[..]);
        assert_eq!(&got[..want], &adalight_frame(&rgb)[..]);
        // let it finish (keep draining so its writes never block)
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            let _ = pty.read(Duration::from_millis(50));
            assert!(t0.elapsed() < Duration::from_secs(20), "pcbend did not end");
        };
        let mut err = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
        assert!(status.success(), "{err}");
        assert!(err.contains("the sketch said \"Ada\""), "{err}");
    }

    #[test]
    fn no_greeting_times_out_with_exit_6() {
        let pty = Pty::open();
        let t0 = Instant::now();
        let o = pcbend_on(&pty, "0.5", "1").output().unwrap();
        let waited = t0.elapsed();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(6), "{e}");
        assert!(
            e.contains(&format!(
                "{}: no Adalight greeting (\"Ada\") within 0.5 s (--wait-ada)",
                pty.path
            )),
            "{e}"
        );
        assert!(
            waited >= Duration::from_millis(500),
            "gave up after {waited:?}"
        );
        assert!(
            pty.read(Duration::from_millis(50)).is_empty(),
            "no frame sent"
        );
    }
}
