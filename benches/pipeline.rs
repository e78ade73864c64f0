//! `cargo bench`: wall-clock time of each stage per mesh (median of repeated runs).
//! Plain timing loop (no criterion): the numbers to quote are the medians printed here.

use std::path::PathBuf;
use std::time::Instant;

use pcbend::Heuristic;
use pcbend::testing::pipeline::build_board;
use pcbend::{Config, circuit, design};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn time<T>(reps: usize, mut f: impl FnMut() -> T) -> f64 {
    let mut v = Vec::new();
    for _ in 0..reps {
        let t = Instant::now();
        std::hint::black_box(f());
        v.push(t.elapsed().as_secs_f64() * 1e3);
    }
    median(v)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let shared = std::env::var_os("PCBEND_SHARED_MESHES")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/meshes"));
    let mut cases: Vec<(String, PathBuf, Heuristic)> = vec![(
        "icosahedron-35mm (example)".into(),
        root.join("examples/icosahedron-35mm.off"),
        Heuristic::Dihedral,
    )];
    for (m, h) in [
        ("icosa-020", Heuristic::Dihedral),
        ("star-024", Heuristic::Perimeter),
        ("star-024", Heuristic::Dihedral),
        ("sqtorus-048", Heuristic::Perimeter),
        ("sqtorus-048", Heuristic::Dihedral),
        ("dome-081", Heuristic::Dihedral),
    ] {
        let p = shared.join(format!("{m}.off"));
        if p.is_file() {
            cases.push((format!("{m} {h:?}").to_lowercase(), p, h));
        } else {
            eprintln!("(paper mesh {m} not found; set PCBEND_SHARED_MESHES)");
        }
    }
    println!(
        "{:<32} {:>6} {:>8} {:>10} {:>10} {:>10} {:>10}",
        "mesh", "faces", "patches", "load ms", "unfold ms", "board ms", "kicad ms"
    );
    for (label, path, h) in cases {
        let mut cfg = Config::new(path.clone(), "bench.kicad_pcb".into());
        cfg.unfold.heuristic = h;
        let load = time(20, || pcbend::load_mesh(&path, 1.0).unwrap());
        let mesh = pcbend::load_mesh(&path, 1.0).unwrap().mesh;
        let unfold = time(10, || {
            pcbend::testing::unfold(&mesh, &cfg.unfold, &pcbend::DesignRules::default()).unwrap()
        });
        let d = design(mesh.clone(), "bench", &cfg).unwrap();
        let board = time(20, || {
            build_board(&d.mesh, &d.sheet, "bench", &cfg.unfold.hinge)
        });
        let text = time(20, || {
            pcbend::testing::kicad::board_text(&d.board, &cfg.rules)
        });
        println!(
            "{:<32} {:>6} {:>8} {:>10.3} {:>10.3} {:>10.3} {:>10.3}",
            label,
            d.mesh.faces.len(),
            d.sheet.patches.len(),
            load,
            unfold,
            board,
            text
        );
    }

    // the whole pipeline with LEDs, and the KiCad writer on the resulting boards
    println!();
    println!(
        "{:<24} {:>6} {:>7} {:>11} {:>11} {:>12} {:>10}",
        "mesh", "module", "LEDs", "unfold ms", "circuit s", "kicad-text ms", "MB"
    );
    for (m, h) in [
        ("icosa-020", Heuristic::Dihedral),
        ("star-024", Heuristic::Perimeter),
        ("sqtorus-048", Heuristic::Perimeter),
        ("dome-081", Heuristic::Dihedral),
    ] {
        let path = shared.join(format!("{m}.off"));
        if !path.is_file() {
            continue;
        }
        for module in ["big", "small"] {
            let mut cfg = Config::new(path.clone(), "bench.kicad_pcb".into());
            cfg.unfold.heuristic = h;
            cfg.module = module.into();
            let mesh = pcbend::load_mesh(&path, 1.0).unwrap().mesh;
            let t = Instant::now();
            let mut d = design(mesh, "bench", &cfg).unwrap();
            let unfold = t.elapsed().as_secs_f64() * 1e3;
            let t = Instant::now();
            circuit(&mut d, &cfg).unwrap();
            let c = d.circuit.as_ref().unwrap();
            let circ = t.elapsed().as_secs_f64();
            let text_ms = time(3, || {
                pcbend::testing::kicad::board_text(&d.board, &cfg.rules)
            });
            if module == "small" && m == "dome-081" {
                light_bench(&d, c);
            }
            let mb = pcbend::testing::kicad::board_text(&d.board, &cfg.rules).len() as f64 / 1e6;
            println!(
                "{:<24} {:>6} {:>7} {:>11.1} {:>11.2} {:>12.1} {:>10.1}",
                m, module, c.counts.r#final, unfold, circ, text_ms, mb
            );
        }
    }
}

/// A frame of each example shader on a real 2000+ LED map (dome-081, small modules).
fn light_bench(d: &pcbend::Design, c: &pcbend::Circuit) {
    use pcbend::light::map::LedMap;
    use pcbend::light::shader::Shader;
    let json = pcbend::testing::ledmap::json(&pcbend::testing::ledmap::build(
        &d.mesh, &d.sheet, &c.leds, None,
    ))
    .expect("LED map serialises");
    let map = LedMap::parse(&json).expect("LED map parses");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/shaders");
    let mut rows = Vec::new();
    for name in [
        "geodesic-pulse",
        "plane-sweep",
        "face-colours",
        "sparkle",
        "chain-wind",
    ] {
        let mut s = Shader::new(&map).expect("shader runtime");
        s.load_file(&root.join(format!("{name}.lua")))
            .expect("example shader loads");
        let mut out = Vec::new();
        let mut k = 0.0;
        let ms = time(50, || {
            k += 1.0 / 30.0;
            s.eval(k, &mut out).expect("frame");
        });
        rows.push((name, ms));
    }
    eprintln!();
    for (name, ms) in rows {
        println!("light {name:<16} {} LEDs: {ms:.3} ms per frame", map.len());
    }
}
