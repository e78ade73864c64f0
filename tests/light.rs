//! Tests of `pcbend light` (shader runtime, reload, outputs, preview, CLI) via the library API.

use pcbend::light::*;
use std::ffi::OsString;
use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixture_map_path() -> PathBuf {
    root().join("tests/fixtures/light/tetrahedron-40mm-big.leds.json")
}

fn fixture_map() -> LedMap {
    LedMap::load(&fixture_map_path()).expect("fixture map")
}

fn shader_path(name: &str) -> PathBuf {
    root().join("examples/shaders").join(name)
}

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pcbend-light-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn shader_from(map: &LedMap, src: &str) -> Shader {
    let mut s = Shader::new(map).unwrap();
    s.load_source("test.lua", src).unwrap();
    s
}

fn frame(s: &mut Shader, t: f64) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    s.eval(t, &mut out).unwrap();
    out
}

use pcbend::testing::synthetic_led_map as synthetic_map;

// ---------------------------------------------------------------- shader API

#[test]
fn shader_sees_positions_normals_faces() {
    let map = fixture_map();
    assert_eq!(map.len(), 10);
    let mut s = shader_from(
        &map,
        "function shade(led, t) return led.position.x / 100 + 0.5, led.normal.y * 0.5 + 0.5, led.face / 10 end",
    );
    let out = frame(&mut s, 0.0);
    assert_eq!(out.len(), 10);
    for (l, c) in map.leds.iter().zip(&out) {
        assert!(
            (c[0] as f64 - (l.position[0] / 100.0 + 0.5)).abs() < 1e-5,
            "{c:?} {l:?}"
        );
        assert!((c[1] as f64 - (l.normal[1] * 0.5 + 0.5)).abs() < 1e-5);
        assert!((c[2] - l.face as f32 / 10.0).abs() < 1e-6);
    }
}

#[test]
fn shader_sees_mesh_and_adjacency() {
    let map = fixture_map();
    assert_eq!(
        map.adjacency.iter().map(|a| a.len()).collect::<Vec<_>>(),
        vec![3; 4]
    );
    let mut s = shader_from(
        &map,
        r#"
        function shade(led, t)
          local adj = mesh.adjacency[led.face]
          local v = mesh.vertices[mesh.faces[led.face][1]]
          return #adj / 3, adj[1] / 10, mesh.count / 100 + (v.z - v.z)
        end"#,
    );
    let out = frame(&mut s, 0.0);
    for (l, c) in map.leds.iter().zip(&out) {
        assert_eq!(c[0], 1.0);
        assert!((c[1] - map.adjacency[l.face][0] as f32 / 10.0).abs() < 1e-6);
        assert!((c[2] - 0.1).abs() < 1e-6);
    }
}

#[test]
fn shader_time_clamping_and_helpers() {
    let map = fixture_map();
    let mut s = shader_from(
        &map,
        "function shade(led, t) local r, g, b = hsv(0, 1, 1); return r * 5, g - 3, t end",
    );
    let out = frame(&mut s, 0.25);
    assert!(out.iter().all(|c| *c == [1.0, 0.0, 0.25]));
    let mut s = shader_from(
        &map,
        "function shade(led, t) local h = hash(led.index, 3); assert(h == hash(led.index, 3.0)); return h, noise(led.position.x, 1, 2), 0 end",
    );
    let a = frame(&mut s, 0.0);
    let b = frame(&mut s, 0.0);
    assert_eq!(a, b);
    assert!(a.iter().all(|c| c[0] >= 0.0 && c[0] < 1.0));
    assert!(
        a.windows(2).any(|w| w[0][0] != w[1][0]),
        "hash varies with index"
    );
}

#[test]
fn bad_return_values_are_errors() {
    let map = fixture_map();
    let mut s = shader_from(&map, "function shade(led, t) return 1, 'x' end");
    let mut out = Vec::new();
    let e = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(e.contains("must return 3 numbers"), "{e}");
    let mut s = Shader::new(&map).unwrap();
    let e = s
        .load_source("noshade.lua", "x = 1")
        .unwrap_err()
        .to_string();
    assert!(e.contains("function shade"), "{e}");
}

#[test]
fn geodesic_distances() {
    let map = fixture_map();
    let g = Geodesic::new(&map);
    for i in 0..map.len() {
        assert_eq!(g.between(i, i), Some(0.0));
        for j in 0..map.len() {
            let d = g.between(i, j).unwrap();
            let e = v3(map.leds[i].position).distance(v3(map.leds[j].position));
            assert!(d + 1e-3 >= e, "geodesic {d} shorter than straight line {e}");
            assert!((d - g.between(j, i).unwrap()).abs() < 1e-3);
            if map.leds[i].face == map.leds[j].face {
                assert!((d - e).abs() < 1e-2, "same face: {d} vs {e}");
            }
        }
    }
    // On a cube, corner-to-opposite-corner over the surface: exact sqrt(40² + 80²) = 89.44.
    let cube = synthetic_map(0, 4);
    let g = Geodesic::new(&cube);
    let d = g.from_point(glam::Vec3::splat(20.0));
    assert!(d.is_empty());
    let mut cube = synthetic_map(0, 4);
    cube.leds = [[20.0, 20.0, 20.0], [-20.0, -20.0, -20.0]]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let f = cube
                .mesh
                .faces
                .iter()
                .position(|f| f.iter().any(|&v| cube.mesh.vertices[v] == *p))
                .unwrap();
            MapLed {
                index: i,
                reference: String::new(),
                patch: 0,
                face: f,
                position: *p,
                normal: cube.mesh.normals[f],
                ..Default::default()
            }
        })
        .collect();
    let g = Geodesic::new(&cube);
    let d = g.between(0, 1).unwrap();
    let exact = (40f32 * 40.0 + 80.0 * 80.0).sqrt();
    assert!(
        d >= exact - 1e-3 && d < exact * 1.05,
        "cube geodesic {d} vs {exact}"
    );
}

#[test]
fn geodesic_from_in_lua() {
    let map = fixture_map();
    let p = map.leds[3].position;
    let src = format!(
        "local d = geodesic_from({}, {}, {})\nfunction shade(led, t) return d(led) / 100, d[led.index] / 100, geodesic(3, led.index) / 100 end",
        p[0], p[1], p[2]
    );
    let mut s = shader_from(&map, &src);
    let out = frame(&mut s, 0.0);
    assert_eq!(out[3][0], 0.0);
    for c in &out {
        assert_eq!(c[0], c[1]);
        assert!((c[0] - c[2]).abs() < 1e-4, "{c:?}");
    }
}

// ---------------------------------------------------------------- errors, runaway, reload

#[test]
fn syntax_error_has_file_and_line() {
    let map = fixture_map();
    let dir = tmp_dir("syntax");
    let f = dir.join("broken.lua");
    std::fs::write(&f, "-- ok\nfunction shade(led, t)\n  return 1 +\nend\n").unwrap();
    let mut s = Shader::new(&map).unwrap();
    let e = s.load_file(&f).unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.exit_code(), 9);
    assert!(msg.contains("broken.lua:4:"), "{msg}");
    assert!(msg.contains("syntax error"), "{msg}");
}

#[test]
fn runtime_error_has_file_and_line() {
    let map = fixture_map();
    let mut s = Shader::new(&map).unwrap();
    s.load_source(
        "rt.lua",
        "function shade(led, t)\n  local x = nil\n  return x + 1, 0, 0\nend",
    )
    .unwrap();
    let mut out = Vec::new();
    let msg = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(msg.contains("rt.lua:3:"), "{msg}");
    assert!(msg.contains("nil"), "{msg}");
    assert!(!msg.contains("stack traceback"), "{msg}");
}

#[test]
fn infinite_loop_is_stopped() {
    let map = fixture_map();
    let mut s = Shader::new(&map).unwrap();
    s.load_source(
        "loop.lua",
        "function shade(led, t)\n  while true do end\nend",
    )
    .unwrap();
    let t0 = Instant::now();
    let mut out = Vec::new();
    let msg = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert!(msg.contains("loop.lua:2:"), "{msg}");
    assert!(msg.contains("instruction limit"), "{msg}");
    // The runtime is still usable afterwards.
    s.load_source("ok.lua", "function shade(led, t) return 0.5, 0.5, 0.5 end")
        .unwrap();
    s.eval(0.0, &mut out).unwrap();
    // A runaway top-level chunk is stopped too.
    let e = s
        .load_source("top.lua", "while true do end")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("top.lua:1:") && e.contains("instruction limit"),
        "{e}"
    );
    // The previous shader stays current.
    s.eval(0.0, &mut out).unwrap();
    assert_eq!(out[0], [0.5; 3]);
    // Loops inside coroutines and deep recursion are stopped too.
    s.load_source(
        "co.lua",
        "function shade(led, t)\n  coroutine.wrap(function() while true do end end)()\nend",
    )
    .unwrap();
    let e = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(e.contains("co.lua:2:"), "{e}");
    s.load_source(
        "rec.lua",
        "local function f(n) return f(n + 1) + 1 end\nfunction shade(led, t) return f(0) end",
    )
    .unwrap();
    let e = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(e.contains("rec.lua:1:"), "{e}");
    // Runaway memory is an error, not an abort.
    s.load_source(
        "mem.lua",
        "function shade(led, t)\n local s = 'x'\n while true do s = s .. s end\nend",
    )
    .unwrap();
    let e = s.eval(0.0, &mut out).unwrap_err().to_string();
    assert!(e.contains("memory"), "{e}");
    s.load_source("ok.lua", "function shade(led, t) return 0.5, 0.5, 0.5 end")
        .unwrap();
    s.eval(0.0, &mut out).unwrap();
}

/// Collects frames sent by the live loop.
struct Collect(std::sync::Arc<std::sync::Mutex<Vec<Vec<u8>>>>);
impl FrameSink for Collect {
    fn send(&mut self, rgb: &[u8]) -> std::io::Result<()> {
        self.0.lock().unwrap().push(rgb.to_vec());
        Ok(())
    }
}

#[test]
fn live_loop_reloads_and_survives_errors() {
    let map = fixture_map();
    let dir = tmp_dir("liveloop");
    let f = dir.join("live.lua");
    std::fs::write(&f, "function shade(led, t) return 1, 0, 0 end").unwrap();
    let mut s = Shader::new(&map).unwrap();
    s.load_file(&f).unwrap();
    let frames = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut sinks: Vec<(String, Box<dyn FrameSink>)> =
        vec![("mem".into(), Box::new(Collect(frames.clone())))];
    let f2 = f.clone();
    let editor = std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(150));
        std::fs::write(&f2, "function shade(led, t)\n  return oops(\nend").unwrap();
        touch_later(&f2, 1);
        std::thread::sleep(Duration::from_millis(150));
        std::fs::write(&f2, "function shade(led, t) return 0, 0, 1 end").unwrap();
        touch_later(&f2, 2);
    });
    let opts = LiveOptions {
        fps: 50.0,
        duration: 0.6,
        brightness: 1.0,
        max_current: None,
        ..Default::default()
    };
    let t0 = Instant::now();
    let n = run_live(&mut s, &mut sinks, &opts).unwrap();
    editor.join().unwrap();
    let el = t0.elapsed().as_secs_f64();
    assert!((0.55..5.0).contains(&el), "duration respected: {el}");
    let frames = frames.lock().unwrap();
    assert_eq!(frames.len() as u64, n);
    assert!((8..=40).contains(&n), "≈30 frames at 50 fps, got {n}");
    assert!(frames.iter().all(|f| f.len() == 30));
    assert_eq!(&frames[0][..3], &[255, 0, 0]);
    assert_eq!(&frames.last().unwrap()[..3], &[0, 0, 255]);
    // Every frame is either the red or the blue shader: the syntax error never blanked it.
    assert!(
        frames
            .iter()
            .all(|f| f[..3] == [255, 0, 0] || f[..3] == [0, 0, 255])
    );
}

fn touch_later(path: &Path, secs: u64) {
    let f = std::fs::File::options().write(true).open(path).unwrap();
    f.set_modified(SystemTime::now() + Duration::from_secs(secs))
        .unwrap();
}

#[test]
fn reload_on_file_change_keeps_last_good() {
    let map = fixture_map();
    let dir = tmp_dir("reload");
    let f = dir.join("live.lua");
    std::fs::write(&f, "function shade(led, t) return 0.25, 0, 0 end").unwrap();
    let mut s = Shader::new(&map).unwrap();
    s.load_file(&f).unwrap();
    assert!(s.poll_reload().is_none(), "no change yet");
    let mut out = Vec::new();
    assert!(s.eval_live(0.0, &mut out).is_none());
    assert_eq!(out[0], [0.25, 0.0, 0.0]);

    std::fs::write(&f, "function shade(led, t) return 0, 0.5, 0 end").unwrap();
    touch_later(&f, 1);
    assert!(matches!(s.poll_reload(), Some(Ok(()))));
    assert!(s.eval_live(0.0, &mut out).is_none());
    assert_eq!(out[0], [0.0, 0.5, 0.0]);

    // Syntax error: reported with file:line, the last good shader keeps running.
    std::fs::write(&f, "function shade(led, t)\n return 1,, 2\nend").unwrap();
    touch_later(&f, 2);
    let e = s.poll_reload().unwrap().unwrap_err().to_string();
    assert!(e.contains("live.lua:2:"), "{e}");
    assert!(s.eval_live(0.0, &mut out).is_none());
    assert_eq!(out[0], [0.0, 0.5, 0.0]);

    // Runtime error in a new version: reported, falls back to the last good one.
    std::fs::write(&f, "function shade(led, t)\n return led.nope.x, 0, 0\nend").unwrap();
    touch_later(&f, 3);
    assert!(matches!(s.poll_reload(), Some(Ok(()))));
    let msg = s.eval_live(0.0, &mut out).expect("runtime error reported");
    assert!(msg.contains("live.lua:2:"), "{msg}");
    assert_eq!(out[0], [0.0, 0.5, 0.0]);
    assert!(
        s.eval_live(0.1, &mut out).is_none(),
        "now running the good one again"
    );

    // Fixed version is picked up.
    std::fs::write(&f, "function shade(led, t) return 0, 0, 1 end").unwrap();
    touch_later(&f, 4);
    assert!(matches!(s.poll_reload(), Some(Ok(()))));
    assert!(s.eval_live(0.0, &mut out).is_none());
    assert_eq!(out[9], [0.0, 0.0, 1.0]);
}

// ---------------------------------------------------------------- outputs

#[test]
fn encode_brightness_and_current_limit() {
    let white = vec![[1.0f32; 3]; 10];
    assert_eq!(encode_rgb(&white, 1.0, None), vec![255; 30]);
    assert_eq!(encode_rgb(&white, 0.5, None), vec![127; 30]);
    // 10 LEDs full white ≈ 0.6 A; limit to 0.3 A.
    let rgb = encode_rgb(&white, 1.0, Some(0.3));
    assert!(frame_current(&rgb) <= 0.3 + 1e-9, "{}", frame_current(&rgb));
    assert!(frame_current(&rgb) > 0.28);
    // Under the limit: untouched.
    assert_eq!(encode_rgb(&white, 1.0, Some(1.0)), vec![255; 30]);
}

#[test]
fn adalight_three_leds() {
    let rgb = [255, 0, 0, 0, 255, 0, 1, 2, 3];
    let expected = [
        0x41, 0x64, 0x61, // "Ada"
        0x00, 0x02, 0x57, // N-1 = 2: hi 0, lo 2, 0 ^ 2 ^ 0x55
        255, 0, 0, 0, 255, 0, 1, 2, 3,
    ];
    assert_eq!(adalight_frame(&rgb), expected);
    let mut sink = AdalightSender::new(Vec::new());
    sink.send(&rgb).unwrap();
    sink.send(&rgb).unwrap();
    // 300 LEDs: N-1 = 299 = 0x012B → hi 1, lo 0x2B, chk 1 ^ 0x2B ^ 0x55 = 0x7F.
    let f = adalight_frame(&vec![0; 900]);
    assert_eq!(&f[..6], &[0x41, 0x64, 0x61, 0x01, 0x2B, 0x7F]);
    assert_eq!(f.len(), 906);
}

/// (flags, seq, offset, length) of a received DDP packet.
type DdpHeader = (u8, u8, u32, u16);

fn recv_frame(sock: &UdpSocket, leds: usize) -> (Vec<u8>, Vec<DdpHeader>) {
    let mut buf = vec![0u8; 2000];
    let mut data = vec![0u8; leds * 3];
    let mut headers = Vec::new();
    loop {
        let n = sock.recv(&mut buf).expect("DDP packet");
        assert!(n >= 10);
        let h = &buf[..10];
        assert_eq!(h[0] & 0xC0, 0x40, "version 1");
        assert_eq!(h[2], 0x0B, "RGB 8-bit");
        assert_eq!(h[3], 0x01, "destination");
        let off = u32::from_be_bytes([h[4], h[5], h[6], h[7]]);
        let len = u16::from_be_bytes([h[8], h[9]]);
        assert_eq!(n, 10 + len as usize);
        assert!(len as usize <= 1440);
        data[off as usize..off as usize + len as usize].copy_from_slice(&buf[10..n]);
        headers.push((h[0], h[1], off, len));
        if h[0] & 1 == 1 {
            return (data, headers);
        }
    }
}

#[test]
fn ddp_packets_over_udp() {
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let port = rx.local_addr().unwrap().port();
    let mut tx = DdpSender::connect(&format!("127.0.0.1:{port}")).unwrap();
    let leds = 1000;
    for frame_no in 0..17u32 {
        let rgb: Vec<u8> = (0..leds * 3)
            .map(|i| ((i as u32 * 7 + frame_no) % 251) as u8)
            .collect();
        tx.send(&rgb).unwrap();
        let (data, headers) = recv_frame(&rx, leds);
        assert_eq!(data, rgb, "exactly 3 × LEDs bytes, reassembled");
        assert_eq!(
            headers.iter().map(|h| h.3 as usize).sum::<usize>(),
            leds * 3
        );
        assert_eq!(headers.len(), 3); // ceil(3000 / 1440)
        assert_eq!(
            headers.iter().map(|h| h.2).collect::<Vec<_>>(),
            vec![0, 1440, 2880]
        );
        assert_eq!(
            headers.iter().map(|h| h.0 & 1).collect::<Vec<_>>(),
            vec![0, 0, 1],
            "push on the last packet only"
        );
        let seq = (frame_no % 15 + 1) as u8;
        assert!(headers.iter().all(|h| h.1 == seq), "seq {seq}: {headers:?}");
    }
    // A small frame is one packet with push.
    let p = ddp_packets(&[1, 2, 3], 5);
    assert_eq!(p, vec![vec![0x41, 5, 0x0B, 1, 0, 0, 0, 0, 0, 3, 1, 2, 3]]);
}

// ---------------------------------------------------------------- preview

#[test]
fn preview_is_deterministic_and_matches_golden() {
    let map = fixture_map();
    let render = || {
        let mut s = Shader::new(&map).unwrap();
        s.load_file(&shader_path("chain-wind.lua")).unwrap();
        preview_gif(&map, &mut s, 4, 10.0, (48, 40), View::Iso).unwrap()
    };
    let a = render();
    let b = render();
    assert_eq!(a, b, "same input, same bytes");
    assert_eq!(&a[..6], b"GIF89a");
    let golden = root().join("tests/fixtures/light/tetra-chain-wind.gif");
    if std::env::var_os("UPDATE_GOLDEN").is_some() || !golden.exists() {
        std::fs::write(&golden, &a).unwrap();
        eprintln!("wrote {}", golden.display());
    }
    assert_eq!(
        a,
        std::fs::read(&golden).unwrap(),
        "golden GIF (UPDATE_GOLDEN=1 to regenerate)"
    );
}

#[test]
fn preview_hides_back_facing_leds() {
    let map = fixture_map();
    let mut seen = 0;
    for v in [
        View::Front,
        View::Back,
        View::Left,
        View::Right,
        View::Top,
        View::Bottom,
        View::Iso,
    ] {
        let p = Preview::new(&map, v, 100, 100);
        assert!(p.visible_count() < map.len(), "{v:?}: some LEDs face away");
        seen += p.visible_count();
        let img = p.render(&vec![[1.0, 0.0, 0.0]; map.len()]);
        assert_eq!(img.len(), 100 * 100 * 3);
    }
    assert!(seen > 0);
}

// ---------------------------------------------------------------- CLI

fn cli(args: &[&str]) -> i32 {
    let mut v: Vec<OsString> = vec!["light".into()];
    v.extend(args.iter().map(OsString::from));
    run_cli(v)
}

#[test]
fn cli_exit_codes_and_exports() {
    let map = fixture_map_path();
    let m = map.to_str().unwrap();
    let dir = tmp_dir("cli");
    let bad = dir.join("bad.lua");
    std::fs::write(&bad, "function shade(led, t) return (( end").unwrap();
    let bad = bad.to_str().unwrap();
    let good = shader_path("sparkle.lua");
    let good = good.to_str().unwrap();

    assert_eq!(cli(&[]), 2);
    assert_eq!(cli(&["--help"]), 0);
    assert_eq!(cli(&[m, good, "--bogus"]), 2);
    assert_eq!(cli(&[m, good, "--brightness", "3"]), 2);
    assert_eq!(cli(&[m, good, "--size", "12"]), 2);
    assert_eq!(cli(&[m, good, "--view", "sideways"]), 2);
    assert_eq!(cli(&["/nonexistent/map.json", good, "--frames", "2"]), 3);
    assert_eq!(cli(&[m, "/nonexistent/shader.lua", "--frames", "2"]), 3);
    assert_eq!(cli(&[m, bad, "--frames", "2"]), 9);
    let gif = dir.join("p.gif");
    assert_eq!(cli(&[m, bad, "--preview", gif.to_str().unwrap()]), 9);
    assert_eq!(cli(&[m, good, "--frames", "3"]), 0);
    assert_eq!(
        cli(&[
            m,
            good,
            "--preview",
            gif.to_str().unwrap(),
            "--frames",
            "3",
            "--size",
            "64x48",
            "--view",
            "top"
        ]),
        0
    );
    let g = std::fs::read(&gif).unwrap();
    assert_eq!(&g[..6], b"GIF89a");
    assert_eq!(
        cli(&[
            m,
            good,
            "--preview",
            // a folder that cannot be made (its parent is a file), even as root
            gif.join("dir/p.gif").to_str().unwrap(),
            "--frames",
            "1"
        ]),
        6
    );

    let (pb, csvp, wled) = (
        dir.join("pb.json"),
        dir.join("leds.csv"),
        dir.join("ledmap.json"),
    );
    assert_eq!(
        cli(&[
            m,
            "--export-pixelblaze",
            pb.to_str().unwrap(),
            "--export-csv",
            csvp.to_str().unwrap(),
            "--export-wled",
            wled.to_str().unwrap()
        ]),
        0
    );
    let pbv: Vec<[f64; 3]> = serde_json::from_str(&std::fs::read_to_string(&pb).unwrap()).unwrap();
    let mm = fixture_map();
    assert_eq!(pbv.len(), 10);
    for (p, l) in pbv.iter().zip(&mm.leds) {
        for (a, b) in p.iter().zip(l.position) {
            assert!((a - b).abs() < 1e-3);
        }
    }
    let c = std::fs::read_to_string(&csvp).unwrap();
    assert_eq!(c.lines().count(), 11);
    assert!(c.starts_with("index,reference,x,y,z,nx,ny,nz,face,patch\n0,D1,"));
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&wled).unwrap()).unwrap();
    let (ww, hh) = (w["width"].as_u64().unwrap(), w["height"].as_u64().unwrap());
    let cells = w["map"].as_array().unwrap();
    assert_eq!(cells.len() as u64, ww * hh);
    let mut idx: Vec<i64> = cells
        .iter()
        .map(|v| v.as_i64().unwrap())
        .filter(|&v| v >= 0)
        .collect();
    idx.sort();
    assert_eq!(idx, (0..10).collect::<Vec<_>>(), "each LED exactly once");
    let file = dir.join("p.gif");
    let csv = file.join("x.csv");
    assert_eq!(cli(&[m, "--export-csv", csv.to_str().unwrap()]), 6);
}

/// `pcbend light` is a subcommand of the `pcbend` binary, with the same codes as [`run_cli`].
#[test]
fn light_subcommand_of_the_binary() {
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_pcbend"))
            .args(args)
            .output()
            .expect("run pcbend")
    };
    let map = fixture_map_path();
    let m = map.to_str().unwrap();
    let good = shader_path("sparkle.lua");
    let good = good.to_str().unwrap();
    let help = run(&["light", "--help"]);
    assert_eq!(help.status.code(), Some(0));
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(
        text.contains("Usage: pcbend light [OPTIONS] <MAP> [SHADER]"),
        "{text}"
    );
    assert!(text.contains("[default: 400x400]"), "{text}");
    let main_help = String::from_utf8_lossy(&run(&["--help"]).stdout).into_owned();
    assert!(
        main_help.contains("Usage: pcbend [OPTIONS] <MESH>"),
        "{main_help}"
    );
    assert!(main_help.contains("light"), "{main_help}");
    // the defaults, read from the library's Default impls, still show
    for d in [
        "[default: board.kicad_pcb]",
        "[default: 0.5]",
        "[default: small]",
    ] {
        assert!(main_help.contains(d), "{d}: {main_help}");
    }
    assert_eq!(run(&["light"]).status.code(), Some(2));
    assert_eq!(run(&["light", m, good, "--bogus"]).status.code(), Some(2));
    assert_eq!(
        run(&["light", m, good, "--frames", "2"]).status.code(),
        Some(0)
    );
    assert_eq!(
        run(&["light", "/nonexistent/map.json", good]).status.code(),
        Some(cli(&["/nonexistent/map.json", good]))
    );
    let dir = tmp_dir("subcommand");
    let bad = dir.join("bad.lua");
    std::fs::write(&bad, "function shade(led, t) return (( end").unwrap();
    let out = run(&["light", m, bad.to_str().unwrap(), "--frames", "2"]);
    assert_eq!(out.status.code(), Some(pcbend::exit::SHADER));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.lua:1"));
}

#[test]
fn cli_live_ddp_for_a_short_duration() {
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let port = rx.local_addr().unwrap().port();
    let map = fixture_map_path();
    let sh = shader_path("face-colours.lua");
    let target = format!("127.0.0.1:{port}");
    let code = cli(&[
        map.to_str().unwrap(),
        sh.to_str().unwrap(),
        "--ddp",
        &target,
        "--duration",
        "0.25",
        "--fps",
        "20",
        "--brightness",
        "0.5",
    ]);
    assert_eq!(code, 0);
    let mut frames = 0;
    rx.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let mut buf = [0u8; 2000];
    while let Ok(n) = rx.recv(&mut buf) {
        assert_eq!(n, 10 + 30);
        assert_eq!(buf[0], 0x41);
        assert!(buf[10..n].iter().all(|&v| v <= 128), "brightness 0.5");
        frames += 1;
    }
    assert!(
        (2..=7).contains(&frames),
        "≈5 frames at 20 fps in 0.25 s, got {frames}"
    );
}

#[test]
fn example_shaders_run() {
    let map = fixture_map();
    let big = synthetic_map(300, 3);
    for name in [
        "geodesic-pulse.lua",
        "plane-sweep.lua",
        "face-colours.lua",
        "sparkle.lua",
        "chain-wind.lua",
    ] {
        for m in [&map, &big] {
            let mut s = Shader::new(m).unwrap();
            s.load_file(&shader_path(name))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let frames = eval_frames(&mut s, 20, 10.0).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(
                frames.iter().flatten().any(|c| c.iter().any(|&v| v > 0.05)),
                "{name} lights something"
            );
            assert!(frames.windows(2).any(|w| w[0] != w[1]), "{name} animates");
        }
    }
}
/// The board's own limit (LED map `limit_a`) is the default current limit; a higher
/// `--max-current` is refused without `--over-limit`; each LED's channel currents count.
#[test]
fn current_limit_follows_the_boards_power_budget() {
    assert_eq!(current_limit(None, Some(3.0), false).unwrap(), Some(3.0));
    assert_eq!(
        current_limit(Some(2.0), Some(3.0), false).unwrap(),
        Some(2.0)
    );
    assert!(matches!(
        current_limit(Some(5.0), Some(3.0), false),
        Err(LightError::Usage(_))
    ));
    assert_eq!(
        current_limit(Some(5.0), Some(3.0), true).unwrap(),
        Some(5.0)
    );
    assert_eq!(current_limit(None, None, false).unwrap(), None);
    // ten white LEDs at 6.3 mA per channel draw 0.189 A: a 0.1 A limit scales them to about half
    let white = vec![[1.0f32; 3]; 10];
    let amps = vec![[0.0063; 3]; 10];
    let rgb = pcbend::light::output::encode_rgb_with(&white, 1.0, Some(0.1), &amps);
    let drawn: f64 = rgb.iter().map(|&v| v as f64 / 255.0 * 0.0063).sum();
    assert!(drawn <= 0.1 + 1e-9 && drawn > 0.095, "{drawn}");
    // under the limit nothing changes
    assert_eq!(
        pcbend::light::output::encode_rgb_with(&white, 1.0, Some(0.2), &amps),
        vec![255; 30]
    );
}

/// Shared shaders run sandboxed: files, processes and modules are refused with an error that
/// names the call, and nothing is created on disk; `--unsafe-lua` lifts it.
#[test]
fn shaders_are_sandboxed() {
    let map = fixture_map();
    let dir = tmp_dir("sandbox");
    let victim = dir.join("created.txt");
    let v = victim.display().to_string().replace('\\', "/");
    let cases = [
        ("os.execute", format!("os.execute('touch {v}')")),
        ("io.open", format!("io.open('{v}', 'w')")),
        ("require", "require('os')".to_string()),
        ("dofile", format!("dofile('{v}')")),
        ("loadfile", format!("loadfile('{v}')")),
        ("os.remove", format!("os.remove('{v}')")),
    ];
    for (call, stmt) in &cases {
        let src = format!("{stmt}\nfunction shade(led, t) return 1, 0, 0 end");
        let mut s = Shader::new(&map).unwrap();
        let err = s.load_source("evil.lua", &src).unwrap_err().to_string();
        assert!(
            err.contains(call) && err.contains("sandbox"),
            "{call}: {err}"
        );
        // called inside shade too
        let src = format!("function shade(led, t) {stmt} return 1, 0, 0 end");
        let mut s = Shader::new(&map).unwrap();
        s.load_source("evil2.lua", &src).unwrap();
        let mut out = Vec::new();
        let err = s.eval(0.0, &mut out).unwrap_err().to_string();
        assert!(err.contains(call), "{call} in shade: {err}");
    }
    assert!(!victim.exists(), "a sandboxed shader created a file");
    // what shaders need still works
    let mut s = Shader::new(&map).unwrap();
    s.load_source(
        "ok.lua",
        "local c = os.clock() local d = os.date('%Y') local t = os.time()\n\
         function shade(led, t) return math.sin(t) * 0 + 1, string.len('ab') / 2, #table.pack(1, 2) / 2 end",
    )
    .unwrap();
    let mut out = Vec::new();
    s.eval(0.5, &mut out).unwrap();
    assert_eq!(out[0], [1.0, 1.0, 1.0]);
    // --unsafe-lua: the full library
    let mut s = pcbend::light::shader::Shader::with_options(
        &map,
        std::rc::Rc::new(Geodesic::new(&map)),
        true,
    )
    .unwrap();
    s.load_source(
        "trusted.lua",
        &format!("local f = io.open('{v}', 'w') f:write('x') f:close()\nfunction shade(led, t) return 0, 0, 0 end"),
    )
    .unwrap();
    assert!(victim.exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// Passing one of pcbend's other files as the map says which file to pass instead.
#[test]
fn wrong_map_files_name_the_right_one() {
    let dir = tmp_dir("wrongmap");
    let cases: [(&str, &str, &str); 5] = [
        ("ico.leds.csv", "index,reference\n0,D1\n", "ico.leds.json"),
        (
            "ico.kicad_pcb",
            "(kicad_pcb (version 20211014))",
            "ico.leds.json",
        ),
        (
            "ico.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            "pcbend MESH",
        ),
        (
            "report.json",
            "{\"patches\": 1, \"hinges\": {\"full\": 0}, \"leds\": {\"max\": 1}}",
            "run report",
        ),
        ("pixelmap.json", "[[0,0,0],[1,2,3]]", "Pixelblaze"),
    ];
    for (name, body, want) in cases {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let err = LedMap::load(&p).unwrap_err().to_string();
        assert!(err.contains(want), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Ctrl-C (SIGINT) during a live run sends one black frame and exits cleanly.
#[test]
fn ctrl_c_sends_a_black_frame_and_exits_cleanly() {
    let rx = UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let target = format!("127.0.0.1:{}", rx.local_addr().unwrap().port());
    let map = fixture_map_path();
    let sh = shader_path("face-colours.lua");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pcbend"))
        .args(["light", map.to_str().unwrap(), sh.to_str().unwrap()])
        .args(["--ddp", &target, "--fps", "30", "--brightness", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut buf = [0u8; 2000];
    // it is streaming: lit frames arrive
    let n = rx.recv(&mut buf).expect("a live frame");
    assert!(buf[10..n].iter().any(|&v| v > 0), "first frame lit");
    let kill = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert!(status.success(), "exit after Ctrl-C: {status:?}");
    // the last frame received is black
    rx.set_read_timeout(Some(Duration::from_millis(300)))
        .unwrap();
    let mut last = Vec::new();
    while let Ok(n) = rx.recv(&mut buf) {
        last = buf[10..n].to_vec();
    }
    assert!(
        !last.is_empty() && last.iter().all(|&v| v == 0),
        "last frame {last:?}"
    );
    let mut err = String::new();
    use std::io::Read;
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(err.contains("black frame"), "{err}");
}
