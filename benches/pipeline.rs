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
    whole_runs(&shared);
}

/// Runs of the whole command (`pcbend::run`, files written) per paper mesh and module:
/// median seconds of each stage over `RUNS` runs, and the zone fill beside KiCad 9's own
/// filler (`pcbnew.ZONE_FILLER`, timed inside KiCad's Python) refilling the same board (the
/// median of as many fills, each after one of our runs), with both fills' polygon vertex
/// counts. Skips KiCad's side when its Python module is missing.
const RUNS: usize = 3;

fn whole_runs(shared: &std::path::Path) {
    let python = kicad_python();
    if python.is_none() {
        eprintln!("(KiCad's Python module pcbnew not found: no ZONE_FILLER column)");
    }
    println!();
    println!(
        "{:<12} {:>6} {:>5} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>9} {:>9} {:>9} {:>6}",
        "mesh",
        "module",
        "LEDs",
        "unfold",
        "circuit",
        "rt/LED",
        "fill",
        "write",
        "conn",
        "total",
        "verts",
        "KiCad s",
        "KiCad v",
        "fill×"
    );
    for m in ["icosa-020", "star-024", "sqtorus-048", "dome-081"] {
        let path = shared.join(format!("{m}.off"));
        if !path.is_file() {
            continue;
        }
        for module in ["big", "small"] {
            let dir = std::env::temp_dir().join(format!("pcbend-bench-{m}-{module}"));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).expect("scratch folder");
            let board = dir.join(format!("{m}.kicad_pcb"));
            let mut cfg = Config::new(path.clone(), board.clone());
            cfg.module = module.into();
            // ours and KiCad's in turn, so both are timed in the same minutes of a shared
            // machine (its speed drifts by a fifth and more between minutes)
            let mut reps = vec![pcbend::run(&cfg).expect("the paper mesh runs")];
            let mut kicad = python.and_then(|py| KicadFiller::start(py, &board));
            let mut ks = Vec::new();
            for i in 0..RUNS {
                if i > 0 {
                    reps.push(pcbend::run(&cfg).expect("the paper mesh runs"));
                }
                if let Some(t) = kicad.as_mut().and_then(|k| k.fill()) {
                    ks.push(t);
                }
            }
            let med = |f: fn(&pcbend::Report) -> f64| median(reps.iter().map(f).collect());
            let leds = reps[0].leds.as_ref().map_or(0, |l| l.r#final);
            let text = std::fs::read_to_string(&board).expect("board written");
            let ours = fill_vertices(&text);
            let kv = kicad
                .and_then(|k| k.save())
                .map_or(0, |t| fill_vertices(&t));
            let ks = if ks.len() == RUNS {
                median(ks)
            } else {
                f64::NAN
            };
            let fill = med(|r| r.seconds.fill);
            println!(
                "{:<12} {:>6} {:>5} {:>7.2} {:>7.2} {:>7.3} {:>7.2} {:>7.2} {:>7.2} {:>7.2} {:>9} {:>9.2} {:>9} {:>6.1}",
                m,
                module,
                leds,
                med(|r| r.seconds.unfold),
                med(|r| r.seconds.circuit),
                med(|r| r.seconds.router) * 1e3 / leds.max(1) as f64,
                fill,
                med(|r| r.seconds.write),
                med(|r| r.seconds.connectivity),
                med(|r| r.seconds.total),
                ours,
                ks,
                kv,
                ks / fill,
            );
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
    println!(
        "(seconds, medians of {RUNS} runs; rt/LED: the router's CPU milliseconds (summed over faces) per LED; verts: filled-polygon vertices as written; fill×: KiCad's fill time over ours, each the median of {RUNS})"
    );
}

/// Vertices of every `(filled_polygon …)` of a board file, ours (one line each) or as KiCad
/// saves it (over many lines): the points inside each block, up to its closing parenthesis.
fn fill_vertices(text: &str) -> usize {
    let mut n = 0;
    let mut rest = text;
    while let Some(i) = rest.find("(filled_polygon") {
        rest = &rest[i..];
        let mut depth = 0usize;
        let end = (rest.char_indices())
            .find(|&(_, c)| {
                match c {
                    '(' => depth += 1,
                    ')' => depth -= 1,
                    _ => {}
                }
                depth == 0
            })
            .map_or(rest.len(), |(k, _)| k);
        n += rest[..end].matches("(xy ").count();
        rest = &rest[end..];
    }
    n
}

/// The Python that has KiCad's `pcbnew` module: Debian's (KiCad installs it there), else the
/// one on `PATH`.
fn kicad_python() -> Option<&'static str> {
    ["/usr/bin/python3", "python3"].into_iter().find(|py| {
        std::process::Command::new(py)
            .args(["-c", "import pcbnew"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

/// KiCad 9's `ZONE_FILLER` in a Python of its own that keeps `board` loaded: each `fill`
/// refills every zone and tells the seconds inside KiCad; `save` writes the refilled board
/// beside it for its vertices, counted as ours are.
struct KicadFiller {
    child: std::process::Child,
    out: std::io::BufReader<std::process::ChildStdout>,
    refilled: PathBuf,
}

impl KicadFiller {
    const SCRIPT: &str = "import sys, time, pcbnew\n\
        b = pcbnew.LoadBoard(sys.argv[1])\n\
        for line in sys.stdin:\n\
        \x20   if line.strip() == 'save':\n\
        \x20       pcbnew.SaveBoard(sys.argv[2], b)\n\
        \x20       print('saved', flush=True)\n\
        \x20       break\n\
        \x20   t = time.perf_counter()\n\
        \x20   pcbnew.ZONE_FILLER(b).Fill(b.Zones())\n\
        \x20   print(time.perf_counter() - t, flush=True)\n";

    fn start(python: &str, board: &std::path::Path) -> Option<KicadFiller> {
        use std::process::{Command, Stdio};
        let refilled = board.with_extension("kicad-refill.kicad_pcb");
        let mut child = Command::new(python)
            .arg("-c")
            .arg(Self::SCRIPT)
            .arg(board)
            .arg(&refilled)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| eprintln!("(KiCad's filler did not start: {e})"))
            .ok()?;
        let out = std::io::BufReader::new(child.stdout.take()?);
        Some(KicadFiller {
            child,
            out,
            refilled,
        })
    }

    /// One line to KiCad's Python, its one-line answer.
    fn ask(&mut self, line: &str) -> Option<String> {
        use std::io::{BufRead, Write};
        let stdin = self.child.stdin.as_mut()?;
        writeln!(stdin, "{line}").ok()?;
        stdin.flush().ok()?;
        let mut answer = String::new();
        self.out.read_line(&mut answer).ok()?;
        let answer = answer.trim().to_string();
        if answer.is_empty() {
            eprintln!("(KiCad's filler stopped answering)");
            return None;
        }
        Some(answer)
    }

    fn fill(&mut self) -> Option<f64> {
        self.ask("fill")?.parse().ok()
    }

    /// The refilled board's text.
    fn save(mut self) -> Option<String> {
        self.ask("save")?;
        let _ = self.child.wait();
        std::fs::read_to_string(&self.refilled).ok()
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
