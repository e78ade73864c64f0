//! Bounded mutation fuzzing of every input file pcbend reads: meshes (OFF, OBJ, binary and
//! ASCII STL, and the OFF with only its shape changed), a `--module` file, an LED map, an
//! assembly file and a shader. Each case takes
//! a good file, applies one to three seeded mutations (a byte changed, a line deleted,
//! duplicated or swapped, a number replaced by an extreme, the file cut short, garbage
//! inserted) and runs the command that reads it. Every case must end with 0 or a documented
//! input-side exit code (2, 3, 4, 5, 6, 9) — never 1 (internal error), never a panic or a
//! signal — and a failed board run must leave its output folder empty (no half-written
//! file, no temporary).
//!
//! `PCBEND_FUZZ_CASES` sets the cases per kind (default 60 in the test suite; the longer run
//! in docs/testing.md uses 750, 6,750 in all); `PCBEND_FUZZ_SEED` shifts the seeds;
//! `PCBEND_FUZZ_VERBOSE=1` prints every case's exit code and first line of error.
//! The same cases run on every machine.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The exit codes an input can earn (README, "Exit codes"): 0 success, 2 option, 3 input
/// file, 4 invalid mesh, 5 incompatible mesh, 6 output, 9 shader.
const DOCUMENTED: [i32; 7] = [0, 2, 3, 4, 5, 6, 9];

/// splitmix64: a tiny, well-mixed generator, so the cases do not depend on a crate's
/// version.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers that break naive parsers and geometry.
const EXTREMES: [&str; 12] = [
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "1e-300",
    "99999999999",
    "3",
    "0.5",
    "-7.25",
];

/// One mutation of `data`: text-aware where the file is text (lines, number tokens), byte
/// level otherwise.
fn mutate(data: &mut Vec<u8>, rng: &mut Rng) {
    let text = std::str::from_utf8(data).is_ok();
    // text files mostly get mutations that keep them parsable (lines swapped, numbers moved),
    // so the cases reach the geometry and the circuit, not only the parsers
    const TEXT_OPS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 6, 6, 7, 7, 8, 8, 8, 8, 8];
    let op = if text {
        TEXT_OPS[rng.below(TEXT_OPS.len())]
    } else {
        rng.below(4)
    };
    match op {
        0 if !data.is_empty() => {
            let i = rng.below(data.len());
            data[i] = rng.next() as u8;
        }
        1 => {
            let cut = rng.below(data.len() + 1);
            data.truncate(cut);
        }
        2 => {
            let i = rng.below(data.len() + 1);
            let junk: Vec<u8> = (0..1 + rng.below(8)).map(|_| rng.next() as u8).collect();
            data.splice(i..i, junk);
        }
        3 if data.len() > 1 => {
            // a run of bytes repeated (binary: a facet or a count duplicated)
            let i = rng.below(data.len());
            let n = 1 + rng.below(50.min(data.len() - i));
            let chunk = data[i..i + n].to_vec();
            data.splice(i..i, chunk);
        }
        k if text => {
            let s = String::from_utf8(std::mem::take(data)).unwrap();
            let mut lines: Vec<String> = s.lines().map(String::from).collect();
            if lines.is_empty() {
                lines.push(String::new());
            }
            let n = lines.len();
            match k {
                4 => {
                    lines.remove(rng.below(n));
                }
                5 => {
                    let i = rng.below(n);
                    let l = lines[i].clone();
                    lines.insert(rng.below(n + 1), l);
                }
                6 => lines.swap(rng.below(n), rng.below(n)),
                8 => {
                    // a number moved: scaled, shifted or taken from elsewhere in the file
                    let i = rng.below(n);
                    let toks = number_spans(&lines[i]);
                    if !toks.is_empty() {
                        let (a, b) = toks[rng.below(toks.len())];
                        let x: f64 = lines[i][a..b].parse().unwrap_or(1.0);
                        let with = match rng.below(3) {
                            0 => x * (0.5 + (rng.below(1000) as f64) / 1000.0),
                            1 => x + (rng.below(2001) as f64 - 1000.0) / 100.0,
                            _ => {
                                let j = rng.below(n);
                                let other = number_spans(&lines[j]);
                                other
                                    .first()
                                    .map_or(0.0, |&(c, d)| lines[j][c..d].parse().unwrap_or(0.0))
                            }
                        };
                        let integer = !lines[i][a..b].contains(['.', 'e', 'E']);
                        let with = if integer {
                            format!("{}", with.round() as i64)
                        } else {
                            format!("{with}")
                        };
                        lines[i].replace_range(a..b, &with);
                    }
                }
                _ => {
                    // a number token replaced by an extreme
                    let i = rng.below(n);
                    let toks: Vec<(usize, usize)> = number_spans(&lines[i]);
                    if !toks.is_empty() {
                        let (a, b) = toks[rng.below(toks.len())];
                        let with = EXTREMES[rng.below(EXTREMES.len())];
                        lines[i].replace_range(a..b, with);
                    }
                }
            }
            *data = (lines.join("\n") + "\n").into_bytes();
        }
        _ => {}
    }
}

/// A mutation that keeps the file valid as a file and changes the shape: two vertex lines
/// swapped, or a coordinate moved (scaled by 0.5-1.5 or shifted up to 10 mm), on the lines
/// `vertices` of the file.
fn mutate_vertices(data: &mut Vec<u8>, rng: &mut Rng, vertices: std::ops::Range<usize>) {
    let s = String::from_utf8(std::mem::take(data)).unwrap();
    let mut lines: Vec<String> = s.lines().map(String::from).collect();
    let pick = |rng: &mut Rng| vertices.start + rng.below(vertices.len());
    if rng.below(2) == 0 {
        let (i, j) = (pick(rng), pick(rng));
        lines.swap(i, j);
    } else {
        let i = pick(rng);
        let toks = number_spans(&lines[i]);
        let (a, b) = toks[rng.below(toks.len())];
        let x: f64 = lines[i][a..b].parse().unwrap();
        let y = if rng.below(2) == 0 {
            x * (0.5 + rng.below(1001) as f64 / 1000.0)
        } else {
            x + (rng.below(2001) as f64 - 1000.0) / 100.0
        };
        lines[i].replace_range(a..b, &format!("{y:.6}"));
    }
    *data = (lines.join("\n") + "\n").into_bytes();
}

/// Byte ranges of the number-like tokens of a line.
fn number_spans(line: &str) -> Vec<(usize, usize)> {
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if starts {
            let a = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || b"._eE+-".contains(&b[i])) {
                i += 1;
            }
            out.push((a, i));
        } else {
            i += 1;
        }
    }
    out
}

/// An input kind: its good file, the name the mutated copy is saved under, and the command
/// that reads it (`{}` is the mutated file, `{out}` a fresh output folder).
struct Kind {
    name: &'static str,
    seed: Vec<u8>,
    /// The mutated copy's file name in the kind's input folder, or an absolute path.
    file: String,
    args: Vec<String>,
    /// A failed run must leave `{out}` empty (board runs); light runs write nothing.
    writes: bool,
    /// Mutate only the shape: these lines hold the vertices ([`mutate_vertices`]).
    vertex_lines: Option<std::ops::Range<usize>>,
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The example's icosahedron (35 mm edges) as OBJ text and as binary and ASCII STL.
fn icosahedron_as() -> (String, Vec<u8>, String) {
    let (vertices, f) = pcbend::testing::icosahedron_table(35.0);
    let v: Vec<[f64; 3]> = vertices.iter().map(|p| p.to_array()).collect();
    let mut obj = String::from("# icosahedron\n");
    for p in &v {
        obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    for t in &f {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let mesh = pcbend::TriMesh {
        vertices,
        triangles: f.clone(),
    };
    let stl = pcbend::testing::support::stl_bytes_titled(&mesh, "icosahedron").unwrap();
    let mut ascii = String::from("solid ico\n");
    for t in &f {
        ascii += " facet normal 0 0 0\n  outer loop\n";
        for &i in t {
            ascii += &format!("   vertex {} {} {}\n", v[i][0], v[i][1], v[i][2]);
        }
        ascii += "  endloop\n endfacet\n";
    }
    ascii += "endsolid ico\n";
    (obj, stl, ascii)
}

fn kinds(work: &Path) -> Vec<Kind> {
    let root = common::root();
    let off = std::fs::read_to_string(root.join("examples/icosahedron-35mm.off")).unwrap();
    let (obj, stl, ascii) = icosahedron_as();
    // a good map and assembly to mutate, and a shader to run on them
    let good = work.join("good");
    std::fs::create_dir_all(&good).unwrap();
    let board = good.join("ico.kicad_pcb");
    let ico = root.join("examples/icosahedron-35mm.off");
    common::run_ok(&[&s(&ico), "-o", &s(&board), "-q"], "the map to fuzz");
    let map = good.join("ico.leds.json");
    let asm = good.join("ring.json");
    common::run_ok(
        &[
            "assemble",
            &s(&map),
            "--copies",
            "3",
            "--axis",
            "z",
            "--centre",
            "0,0,-60",
            "-o",
            &s(&asm),
        ],
        "the assembly to fuzz",
    );
    let shader_path = root.join("examples/shaders/face-colours.lua");
    let shader = s(&shader_path);
    let board_run = |extra: &[&str]| -> Vec<String> {
        let mut a = vec![
            "{}".to_string(),
            "-o".into(),
            "{out}/b.kicad_pcb".into(),
            "-q".into(),
        ];
        a.extend(extra.iter().map(|x| x.to_string()));
        a
    };
    let light = |rest: &[&str]| -> Vec<String> {
        let mut a = vec!["light".to_string()];
        a.extend(rest.iter().map(|x| x.to_string()));
        a.extend(["--frames".to_string(), "2".to_string()]);
        a
    };
    let first_vertex = 1 + off.lines().position(|l| l.starts_with("12 20")).unwrap();
    vec![
        Kind {
            name: "OFF shape",
            seed: off.clone().into_bytes(),
            file: "m.off".into(),
            args: board_run(&["--support", "{out}/s.stl"]),
            writes: true,
            vertex_lines: Some(first_vertex..first_vertex + 12),
        },
        Kind {
            name: "OFF mesh",
            seed: off.clone().into_bytes(),
            file: "m.off".into(),
            args: board_run(&["--support", "{out}/s.stl"]),
            writes: true,
            vertex_lines: None,
        },
        Kind {
            name: "OBJ mesh",
            seed: obj.into_bytes(),
            file: "m.obj".into(),
            args: board_run(&["--outline-only"]),
            writes: true,
            vertex_lines: None,
        },
        Kind {
            name: "binary STL mesh",
            seed: stl,
            file: "m.stl".into(),
            args: board_run(&["--outline-only"]),
            writes: true,
            vertex_lines: None,
        },
        Kind {
            name: "ASCII STL mesh",
            seed: ascii.into_bytes(),
            file: "m.stl".into(),
            args: board_run(&["--outline-only"]),
            writes: true,
            vertex_lines: None,
        },
        Kind {
            name: "module JSON",
            seed: std::fs::read(root.join("templates/module-small.json")).unwrap(),
            file: "module.json".into(),
            args: vec![
                s(&ico),
                "-o".into(),
                "{out}/b.kicad_pcb".into(),
                "-q".into(),
                "--module".into(),
                "{}".into(),
            ],
            writes: true,
            vertex_lines: None,
        },
        Kind {
            name: "LED map",
            seed: std::fs::read(&map).unwrap(),
            file: "map.leds.json".into(),
            args: light(&["{}", &shader]),
            writes: false,
            vertex_lines: None,
        },
        Kind {
            name: "assembly file",
            seed: std::fs::read(&asm).unwrap(),
            // beside the good map, so its relative map paths resolve
            file: s(&good.join("asm.json")),
            args: light(&["{}", &shader]),
            writes: false,
            vertex_lines: None,
        },
        Kind {
            name: "shader",
            seed: std::fs::read(&shader_path).unwrap(),
            file: "shader.lua".into(),
            args: light(&[&s(&map), "{}"]),
            writes: false,
            vertex_lines: None,
        },
    ]
}

/// What one kind's cases ended with.
#[derive(Default)]
struct Tally {
    codes: BTreeMap<i32, usize>,
    seconds: f64,
    bad: Vec<String>,
}

fn run_kind(k: &Kind, cases: usize, base: u64, work: &Path) -> Tally {
    let mut t = Tally::default();
    let dir = work.join(k.name.replace(' ', "-"));
    let input_dir = dir.join("in");
    std::fs::create_dir_all(&input_dir).unwrap();
    let input = input_dir.join(&k.file);
    for case in 0..cases {
        let seed = base ^ (case as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93) ^ fnv(k.name);
        let mut rng = Rng(seed);
        let mut data = k.seed.clone();
        for _ in 0..1 + rng.below(3) {
            match &k.vertex_lines {
                Some(lines) => mutate_vertices(&mut data, &mut rng, lines.clone()),
                None => mutate(&mut data, &mut rng),
            }
        }
        std::fs::write(&input, &data).unwrap();
        let out = dir.join(format!("out-{case}"));
        std::fs::create_dir_all(&out).unwrap();
        let args: Vec<String> = (k.args.iter())
            .map(|a| a.replace("{}", &s(&input)).replace("{out}", &s(&out)))
            .collect();
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let t0 = Instant::now();
        let res = common::run(&argv);
        t.seconds += t0.elapsed().as_secs_f64();
        let err = String::from_utf8_lossy(&res.stderr);
        let code = res.status.code().unwrap_or(-1);
        *t.codes.entry(code).or_default() += 1;
        let left: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        let name = Path::new(&k.file)
            .file_name()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let keep = dir.join(format!("failing-{case}-{name}"));
        let what = format!(
            "{} case {case} (seed {seed:#x}, input kept as {})",
            k.name,
            s(&keep)
        );
        let first_line = err.lines().next().unwrap_or("").to_string();
        if std::env::var_os("PCBEND_FUZZ_VERBOSE").is_some() {
            eprintln!("{} {case}: {code} {first_line}", k.name);
        }
        if !DOCUMENTED.contains(&code) || err.contains("panicked") || err.contains("internal error")
        {
            t.bad.push(format!("{what}: exit {code}: {first_line}"));
        } else if k.writes && code != 0 && !left.is_empty() {
            t.bad.push(format!("{what}: exit {code} but left {left:?}"));
        } else if left.iter().any(|f| f.contains("pcbend-tmp")) {
            t.bad
                .push(format!("{what}: a temporary was left: {left:?}"));
        }
        if t.bad.last().is_some_and(|b| b.starts_with(&what)) {
            // keep the failing input for the report
            std::fs::write(&keep, &data).unwrap();
        }
        let _ = std::fs::remove_dir_all(&out);
        if t.bad.len() > 10 {
            break;
        }
    }
    t
}

/// FNV-1a of a kind's name, so each kind gets its own seeds.
fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn mutated_inputs_end_with_documented_codes_and_leave_nothing_half_written() {
    let cases: usize = std::env::var("PCBEND_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60);
    let base: u64 = std::env::var("PCBEND_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2023);
    let work: PathBuf = common::scratch("fuzz");
    let kinds = kinds(&work);
    let mut bad = Vec::new();
    let mut total = 0;
    eprintln!("fuzz: {cases} cases per kind, seed {base}");
    eprintln!(
        "{:<16} {:>6} {:>9}  exit codes (code: cases)",
        "kind", "cases", "ms/case"
    );
    for k in &kinds {
        let t = run_kind(k, cases, base, &work);
        let n: usize = t.codes.values().sum();
        total += n;
        let codes: Vec<String> = t.codes.iter().map(|(c, n)| format!("{c}: {n}")).collect();
        eprintln!(
            "{:<16} {:>6} {:>9.1}  {}",
            k.name,
            n,
            1000.0 * t.seconds / n.max(1) as f64,
            codes.join(", ")
        );
        bad.extend(t.bad);
    }
    eprintln!("fuzz: {total} cases, {} bad", bad.len());
    assert!(
        bad.is_empty(),
        "{} bad cases:\n{}",
        bad.len(),
        bad.join("\n")
    );
    let _ = std::fs::remove_dir_all(&work);
}
