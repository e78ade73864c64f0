//! Assemblies (`pcbend assemble`, `pcbend light ASSEMBLY.json`): several LED maps lit as one
//! object — one LED sequence, one union mesh, one preview, DDP per channel, limits added up;
//! and the paper's torus of four sqtorus tiles (§5.3).
// checks on the host: std's trigonometry is fine here (clippy.toml)
#![allow(clippy::disallowed_methods)]

mod common;

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::{paper_mesh, read, root, run, run_ok, scratch, skip_no_mesh};
use glam::DVec3;
use pcbend::light::{Geodesic, LedMap, Shader, output};
use pcbend::testing::ledmap::boundary_loops;
use pcbend::testing::ledmap::object::{AssemblyFile, Rigid3, SEAM_TOLERANCE_MM};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Builds `mesh` with `--module big` into `dir`; returns the LED map's path.
/// `pcbend light ASSEMBLY geodesic-pulse.lua --preview GIF` (plus `extra`): a GIF is written.
fn preview(asm: &Path, gif: &Path, frames: &str, size: &str, extra: &[&str]) {
    let shader = root().join("examples/shaders/geodesic-pulse.lua");
    let mut args = vec!["light", s(asm), s(&shader), "--preview", s(gif)];
    args.extend(["--frames", frames, "--size", size]);
    args.extend(extra);
    run_ok(&args, "light preview of an assembly");
    assert!(read(gif).starts_with(b"GIF89a"));
}

fn build_map(mesh: &Path, dir: &Path, name: &str) -> PathBuf {
    let board = dir.join(format!("{name}.kicad_pcb"));
    run_ok(
        &[s(mesh), "--module", "big", "-o", s(&board), "-q"],
        "build the tile",
    );
    dir.join(format!("{name}.leds.json"))
}

fn icosahedron_map(dir: &Path) -> PathBuf {
    build_map(&root().join("examples/icosahedron-35mm.off"), dir, "ico")
}

/// `pcbend assemble` with the given arguments after the map; returns what it printed.
fn assemble(map: &Path, args: &[&str]) -> String {
    let mut all = vec!["assemble", s(map)];
    all.extend_from_slice(args);
    let out = run_ok(&all, "pcbend assemble");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Rotation by `deg` about the z-parallel line through `c`.
fn turn_z(p: [f64; 3], deg: f64, c: [f64; 3]) -> [f64; 3] {
    let (sn, cs) = deg.to_radians().sin_cos();
    let (x, y) = (p[0] - c[0], p[1] - c[1]);
    [c[0] + cs * x - sn * y, c[1] + sn * x + cs * y, p[2]]
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

#[test]
fn four_copies_preview_and_export_4n_leds_in_order() {
    let dir = scratch("asm-four");
    let tile_path = icosahedron_map(&dir);
    let tile = LedMap::load(&tile_path).unwrap();
    let n = tile.len();
    assert!(n > 40, "the big-module icosahedron has {n} LEDs");
    // the assembly in a sub-folder: its part paths are relative to it
    let asm = dir.join("sub/ico4.assembly.json");
    let said = assemble(
        &tile_path,
        &[
            "--copies",
            "4",
            "--axis",
            "z",
            "--centre",
            "60,0,0",
            "-o",
            s(&asm),
        ],
    );
    assert!(
        said.contains(&format!("{} LEDs in one sequence", 4 * n)),
        "{said}"
    );
    let file = AssemblyFile::parse(&String::from_utf8(read(&asm)).unwrap()).unwrap();
    assert_eq!(file.parts.len(), 4);
    assert!(file.parts.iter().all(|p| p.map == "../ico.leds.json"));
    assert_eq!(
        file.parts.iter().map(|p| p.channel).collect::<Vec<_>>(),
        vec![0, 1, 2, 3]
    );

    // preview and CSV export of the whole: 4 × N rows, copy k = the tile turned k × 90°
    let csv = dir.join("ico4.csv");
    preview(
        &asm,
        &dir.join("ico4.gif"),
        "3",
        "96x96",
        &["--export-csv", s(&csv)],
    );
    let text = String::from_utf8(read(&csv)).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 4 * n);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string(), "row {i} is LED {i}");
        let (k, j) = (i / n, i % n);
        let want = turn_z(tile.leds[j].position, 90.0 * k as f64, [60.0, 0.0, 0.0]);
        let got = [2, 3, 4].map(|c| r[c].parse::<f64>().unwrap());
        assert!(close(got, want, 1e-3), "LED {i}: {got:?} vs {want:?}");
        let face: usize = r[8].parse().unwrap();
        assert_eq!(face, tile.leds[j].face + k * tile.mesh.faces.len());
    }

    // the library sees the same: one index space, the part and channel of each LED
    let whole = LedMap::load(&asm).unwrap();
    assert_eq!(whole.len(), 4 * n);
    assert_eq!(whole.mesh.faces.len(), 4 * tile.mesh.faces.len());
    let normal = turn_z(tile.leds[3].normal, 270.0, [0.0; 3]);
    assert!(close(whole.leds[3 * n + 3].normal, normal, 1e-5));
    let mut sh = Shader::new(&whole).unwrap();
    sh.load_source(
        "t.lua",
        "function shade(led, t) return led.index / 1000, led.part / 10, led.channel / 10 end",
    )
    .unwrap();
    let mut c = Vec::new();
    sh.eval(0.0, &mut c).unwrap();
    assert_eq!(c.len(), 4 * n);
    for (i, px) in c.iter().enumerate() {
        assert!((px[0] - i as f32 / 1000.0).abs() < 1e-6);
        assert!((px[1] - (i / n) as f32 / 10.0).abs() < 1e-6);
        assert!((px[2] - (i / n) as f32 / 10.0).abs() < 1e-6);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn power_limit_is_the_sum_and_each_board_keeps_its_own() {
    let dir = scratch("asm-power");
    let tile_path = icosahedron_map(&dir);
    let tile = LedMap::load(&tile_path).unwrap();
    let single = tile.limit_a.expect("pcbend writes the board's limit");
    let asm = dir.join("ico4.assembly.json");
    let said = assemble(
        &tile_path,
        &[
            "--copies",
            "4",
            "--axis",
            "0,0,1",
            "--centre",
            "0,60,0",
            "-o",
            s(&asm),
        ],
    );
    let whole = LedMap::load(&asm).unwrap();
    assert_eq!(whole.limit_a, Some(4.0 * single));
    assert!(said.contains(&format!("{:.2} A", 4.0 * single)), "{said}");
    // full white on the first board only: under the sum, but over its own limit (its LEDs'
    // 3 × 20 mA each exceed the 3 A connector pin), so the frame is scaled to that board's limit
    let n = tile.len();
    let white: Vec<[f32; 3]> = (0..4 * n)
        .map(|i| if i < n { [1.0; 3] } else { [0.0; 3] })
        .collect();
    let amps = whole.channel_amps();
    let draw = |rgb: &[u8]| -> f64 {
        (0..rgb.len())
            .map(|b| rgb[b] as f64 / 255.0 * amps[b / 3][b % 3])
            .sum()
    };
    let full: f64 = amps[..n].iter().map(|a| a.iter().sum::<f64>()).sum();
    assert!(
        full > single,
        "one board at full white ({full} A) is over its limit"
    );
    let limits = pcbend::light::part_limits(&whole, false);
    assert_eq!(limits.len(), 4);
    let mut all = limits.clone();
    all.push((0..4 * n, whole.limit_a.unwrap()));
    let rgb = output::encode_rgb_limited(&white, 1.0, &all, &amps);
    let got = draw(&rgb);
    assert!(got <= single + 1e-9 && got > 0.97 * single, "{got} A");
    // the sum alone would have let it through unscaled
    let rgb = output::encode_rgb_limited(&white, 1.0, &all[4..], &amps);
    assert!((draw(&rgb) - full).abs() < 1e-9);
    assert!(pcbend::light::part_limits(&whole, true).is_empty());
    // over the sum needs --over-limit
    let shader = root().join("examples/shaders/sparkle.lua");
    let out = run(&[
        "light",
        s(&asm),
        s(&shader),
        "--duration",
        "0.1",
        "--max-current",
        &format!("{}", 4.0 * single + 1.0),
    ]);
    assert_eq!(out.status.code(), Some(pcbend::exit::USAGE));
    std::fs::remove_dir_all(&dir).ok();
}

/// One DDP frame from `sock`: (payload by offset, (offset, length, push) per packet).
fn recv_frame(sock: &UdpSocket) -> (Vec<u8>, Vec<(u32, u16, bool)>) {
    let mut buf = vec![0u8; 2000];
    let mut data = Vec::new();
    let mut headers = Vec::new();
    loop {
        let got = sock.recv(&mut buf).expect("a DDP packet");
        let h = &buf[..10];
        assert_eq!(h[0] & 0xC0, 0x40, "DDP version 1");
        let off = u32::from_be_bytes([h[4], h[5], h[6], h[7]]);
        let len = u16::from_be_bytes([h[8], h[9]]);
        assert_eq!(got, 10 + len as usize);
        let end = off as usize + len as usize;
        if data.len() < end {
            data.resize(end, 0);
        }
        data[off as usize..end].copy_from_slice(&buf[10..got]);
        let push = h[0] & 1 == 1;
        headers.push((off, len, push));
        if push {
            return (data, headers);
        }
    }
}

#[test]
fn ddp_sends_each_destination_its_leds_from_offset_0() {
    let dir = scratch("asm-ddp");
    let tile_path = icosahedron_map(&dir);
    let n = LedMap::load(&tile_path).unwrap().len();
    // twelve copies, one channel each: destination A gets channel 0 (n LEDs, one packet),
    // B the other eleven (more than 1440 bytes: several packets)
    let asm = dir.join("ring.assembly.json");
    assemble(
        &tile_path,
        &[
            "--copies",
            "12",
            "--axis",
            "z",
            "--centre",
            "150,0,0",
            "-o",
            s(&asm),
        ],
    );
    let shader = dir.join("index.lua");
    // red = index mod 256, green = channel: bytes that say which LED they are
    std::fs::write(
        &shader,
        "function shade(led, t) return (led.index % 256 + 0.5) / 255, (led.channel + 0.5) / 255, 0 end",
    )
    .unwrap();
    let rx: Vec<UdpSocket> = (0..2)
        .map(|_| {
            let u = UdpSocket::bind("127.0.0.1:0").unwrap();
            u.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            u
        })
        .collect();
    let host = |k: usize| format!("127.0.0.1:{}", rx[k].local_addr().unwrap().port());
    let (a, b) = (
        format!("ch0={}", host(0)),
        format!("{}-{}={}", n, 12 * n - 1, host(1)),
    );
    let live = |ddp: &[&str]| {
        let mut args = vec!["light", s(&asm), s(&shader)];
        for d in ddp {
            args.extend_from_slice(&["--ddp", d]);
        }
        args.extend_from_slice(&[
            "--duration",
            "0.3",
            "--fps",
            "10",
            "--max-current",
            "1000",
            "--over-limit",
        ]);
        run(&args)
    };
    let out = live(&[&a, &b]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (da, ha) = recv_frame(&rx[0]);
    let (db, hb) = recv_frame(&rx[1]);
    assert_eq!(
        ha,
        vec![(0, (3 * n) as u16, true)],
        "A: its n LEDs from offset 0"
    );
    let bytes = 3 * 11 * n;
    assert_eq!(hb.len(), bytes.div_ceil(1440), "{hb:?}");
    assert_eq!(hb[0].0, 0, "B starts at offset 0, not at LED {n}");
    assert_eq!(
        hb.iter().map(|h| h.0).collect::<Vec<_>>(),
        (0..hb.len()).map(|k| (k * 1440) as u32).collect::<Vec<_>>()
    );
    assert_eq!(
        hb.iter().map(|h| h.2).collect::<Vec<_>>(),
        (0..hb.len()).map(|k| k + 1 == hb.len()).collect::<Vec<_>>(),
        "push on the last packet only"
    );
    assert_eq!((da.len(), db.len()), (3 * n, bytes));
    for j in 0..n {
        assert_eq!((da[3 * j], da[3 * j + 1]), ((j % 256) as u8, 0));
    }
    for j in 0..11 * n {
        let i = n + j;
        assert_eq!(
            (db[3 * j], db[3 * j + 1]),
            ((i % 256) as u8, (i / n) as u8),
            "B's LED {j} is LED {i}"
        );
    }
    // plain hosts: one per channel, so two for twelve channels is refused (exit 2)
    let out = live(&[&host(0), &host(1)]);
    assert_eq!(out.status.code(), Some(pcbend::exit::USAGE));
    assert!(String::from_utf8_lossy(&out.stderr).contains("12 channel"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_assemblies_name_the_problem() {
    let dir = scratch("asm-bad");
    let tile_path = build_map(&root().join("examples/tetrahedron-40mm.off"), &dir, "tet");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let shader = root().join("examples/shaders/sparkle.lua");
    let fails = |p: &Path, want: &str| {
        let out = run(&["light", s(p), s(&shader), "--frames", "1"]);
        assert_eq!(
            out.status.code(),
            Some(pcbend::exit::INPUT),
            "{}",
            p.display()
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{}: {err}", p.display());
    };
    let head = r#"{"format":"pcbend-assembly-1","parts":["#;
    fails(
        &write(
            "missing.json",
            &format!(r#"{head}{{"map":"nope.leds.json"}}]}}"#),
        ),
        "part 0",
    );
    fails(
        &write(
            "scaled.json",
            &format!(
                r#"{head}{{"map":"tet.leds.json","transform":{{"matrix":[[2,0,0,0],[0,1,0,0],[0,0,1,0]]}}}}]}}"#
            ),
        ),
        "not a rigid transform",
    );
    let inner = write(
        "inner.json",
        &format!(r#"{head}{{"map":"tet.leds.json"}}]}}"#),
    );
    fails(
        &write(
            "nested.json",
            &format!(r#"{head}{{"map":"inner.json"}}]}}"#),
        ),
        "cannot be a part of another",
    );
    fails(
        &write(
            "board.json",
            &format!(r#"{head}{{"map":"tet.kicad_pcb"}}]}}"#),
        ),
        "KiCad board",
    );
    // a one-part assembly of the tile is the tile
    run_ok(
        &["light", s(&inner), "--export-csv", s(&dir.join("one.csv"))],
        "one part",
    );
    run_ok(
        &[
            "light",
            s(&tile_path),
            "--export-csv",
            s(&dir.join("tile.csv")),
        ],
        "the tile",
    );
    assert_eq!(read(&dir.join("one.csv")), read(&dir.join("tile.csv")));
    // `assemble` refuses a closed tile without --centre, and an assembly as its tile
    let out = run(&[
        "assemble",
        s(&tile_path),
        "--copies",
        "3",
        "--axis",
        "x",
        "-o",
        s(&dir.join("x.json")),
    ]);
    assert_eq!(out.status.code(), Some(pcbend::exit::USAGE));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--centre"));
    assert!(!dir.join("x.json").exists(), "nothing written");
    let out = run(&[
        "assemble",
        s(&inner),
        "--copies",
        "2",
        "--axis",
        "x",
        "--centre",
        "0,0,0",
        "-o",
        s(&dir.join("y.json")),
    ]);
    assert_eq!(out.status.code(), Some(pcbend::exit::INPUT));
    std::fs::remove_dir_all(&dir).ok();
}

/// The paper's torus: four sqtorus tiles turned 90° about the torus axis, found from the
/// tile's end rings.
#[test]
fn the_paper_torus_from_four_sqtorus_tiles() {
    let Some(mesh) = paper_mesh("sqtorus-048") else {
        skip_no_mesh("the_paper_torus_from_four_sqtorus_tiles", "sqtorus-048");
        return;
    };
    let dir = scratch("asm-torus");
    let tile_path = build_map(&mesh, &dir, "sqtorus");
    let tile = LedMap::load(&tile_path).unwrap();
    let asm = dir.join("torus.assembly.json");
    let said = assemble(&tile_path, &["--copies", "4", "--axis", "z", "-o", s(&asm)]);
    assert!(
        said.contains("found from the tile's boundary loops"),
        "{said}"
    );
    assert!(said.contains("4 seams, a closed ring"), "{said}");
    let whole = LedMap::load(&asm).unwrap();
    common::loud(&format!(
        "torus of four sqtorus-048 tiles (big modules): {} LEDs ({} per tile; the paper: 2712 = 4 × 678), limit {:?} A",
        whole.len(),
        tile.len(),
        whole.limit_a
    ));
    assert_eq!(whole.len(), 4 * tile.len());

    // the boundary loops of copy k and copy k+1 coincide: each of the tile's two end rings,
    // moved by copy k+1's transform, lies on the other ring moved by copy k's
    let file = AssemblyFile::parse(&String::from_utf8(read(&asm)).unwrap()).unwrap();
    let at: Vec<Rigid3> = file
        .parts
        .iter()
        .map(|p| p.transform.rigid().unwrap())
        .collect();
    let loops = boundary_loops(&tile.mesh);
    assert_eq!(
        loops.len(),
        2,
        "a quarter torus is open at its two end rings"
    );
    let ring = |l: &[usize], r: &Rigid3| -> Vec<DVec3> {
        l.iter()
            .map(|&v| r.point(DVec3::from(tile.mesh.vertices[v])))
            .collect()
    };
    for k in 0..4 {
        let (this, next) = (&at[k], &at[(k + 1) % 4]);
        let gap = |a: &[DVec3], b: &[DVec3]| {
            a.iter()
                .map(|p| {
                    b.iter()
                        .map(|q| p.distance(*q))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(0.0, f64::max)
        };
        let best = [(0, 1), (1, 0)]
            .map(|(i, j)| gap(&ring(&loops[i], next), &ring(&loops[j], this)))
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= SEAM_TOLERANCE_MM,
            "copies {k} and {}: gap {best} mm",
            (k + 1) % 4
        );
    }
    // so the union is one closed surface: the paper's 192 faces, 4 × 32 − 4 × 8 vertices
    assert!(boundary_loops(&whole.mesh).is_empty());
    assert_eq!(whole.mesh.faces.len(), 192);
    assert_eq!(whole.mesh.vertices.len(), 96);
    // and geodesics go round it: to the LED farthest from LED 0 (straight through the hole)
    // the way over the surface is much longer than the straight line (an unjoined mesh
    // would fall back to the straight line for the tiles it cannot reach)
    let geo = Geodesic::new(&whole);
    let p0 = DVec3::from(whole.leds[0].position);
    let (far, straight) = (0..whole.len())
        .map(|i| (i, p0.distance(DVec3::from(whole.leds[i].position))))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_ne!(
        whole.parts.iter().position(|p| p.leds.contains(&far)),
        Some(0)
    );
    let over = geo.between(0, far).unwrap() as f64;
    assert!(
        over > 1.2 * straight,
        "{over} mm over the surface vs {straight} mm straight"
    );

    // a preview of the whole torus
    preview(&asm, &dir.join("torus.gif"), "4", "160x160", &[]);
    std::fs::remove_dir_all(&dir).ok();
}
