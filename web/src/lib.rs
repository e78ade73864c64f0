//! pcbend in a web page: the library's in-memory run ([`pcbend::run_in_memory`]) behind a
//! WebAssembly interface small enough to drive from a page's own JavaScript (no generated
//! glue, no wasm-bindgen): bytes in, bytes out.
//!
//! [`run`] is plain Rust and tested on the host; `abi` (wasm32 only) is the module's
//! interface: `pcbend_alloc`/`pcbend_free` for the page to hand in the mesh and the options,
//! `pcbend_run`, and `pcbend_result_ptr`/`pcbend_result_len` for the answer. The module
//! imports `env.pcbend_now_ms` (the clock), `env.pcbend_progress` (stage, done, total) and
//! `env.pcbend_panic` (an internal error's message before the trap).
//!
//! The answer is one buffer: a little-endian `u32` header length, the header (JSON, see
//! [`Header`]), then the blobs the header points into (every file, the zip, the drawing).

use std::path::PathBuf;

use pcbend::{Config, Error, Heuristic, MaxBoard};
use serde::{Deserialize, Serialize};

#[cfg(target_arch = "wasm32")]
mod abi;

/// What the page lets a maker choose: the command line's options of the same names.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Options {
    /// The mesh's file name (its stem names every output, its extension helps tell the format).
    pub mesh: String,
    /// `--module`: `small` or `big` (the default: small).
    pub module: Option<String>,
    /// `--heuristic`: `dihedral` or `perimeter`.
    pub heuristic: Option<Heuristic>,
    /// `--max-board WxH` (mm).
    pub max_board: Option<String>,
    /// `--support NAME-support.stl`.
    pub support: bool,
    /// `--support-shell W` (mm).
    pub support_shell: Option<f64>,
    /// `--diffuser NAME-diffuser.stl`.
    pub diffuser: bool,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--flip`.
    pub flip: bool,
    /// `--scale` (mm per input unit).
    pub scale: Option<f64>,
    /// `--auto-scale`.
    pub auto_scale: bool,
}

impl Options {
    /// The outputs' base name: the mesh file's stem.
    pub fn name(&self) -> String {
        let p = PathBuf::from(&self.mesh);
        (p.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "board".into())
    }

    /// The command line that writes the same files (the zip's README quotes it).
    pub fn command_line(&self) -> String {
        let n = self.name();
        let mut c = format!("pcbend {} -o {n}.kicad_pcb", self.mesh);
        if let Some(m) = &self.module {
            c += &format!(" --module {m}");
        }
        if let Some(h) = self.heuristic {
            c += &format!(" --heuristic {}", format!("{h:?}").to_lowercase());
        }
        if let Some(b) = &self.max_board {
            c += &format!(" --max-board {b}");
        }
        if self.support {
            c += &format!(" --support {n}-support.stl");
        }
        if let Some(w) = self.support_shell {
            c += &format!(" --support-shell {w}");
        }
        if self.diffuser {
            c += &format!(" --diffuser {n}-diffuser.stl");
        }
        if let Some(s) = self.seed {
            c += &format!(" --seed {s}");
        }
        if self.flip {
            c += " --flip";
        }
        if let Some(s) = self.scale {
            c += &format!(" --scale {s}");
        }
        if self.auto_scale {
            c += " --auto-scale";
        }
        c + &format!(" --glb {n}.glb --report {n}.json")
    }

    /// The run's configuration, as the command line would build it from those options.
    pub fn config(&self) -> Result<Config, Error> {
        let n = self.name();
        let mut cfg = Config::new(
            PathBuf::from(&self.mesh),
            PathBuf::from(format!("{n}.kicad_pcb")),
        );
        if let Some(m) = &self.module {
            cfg.module = m.clone();
        }
        if let Some(h) = self.heuristic {
            cfg.unfold.heuristic = h;
        }
        if let Some(b) = &self.max_board {
            let b: MaxBoard = b
                .parse()
                .map_err(|e| Error::Options(format!("--max-board: {e}")))?;
            cfg.unfold.max_board = Some(b);
        }
        cfg.support = self
            .support
            .then(|| PathBuf::from(format!("{n}-support.stl")));
        cfg.support_shell = self.support_shell;
        cfg.diffuser = self
            .diffuser
            .then(|| PathBuf::from(format!("{n}-diffuser.stl")));
        if let Some(s) = self.seed {
            cfg.solve.seed = s;
        }
        cfg.flip = self.flip;
        if let Some(s) = self.scale {
            cfg.scale = s;
        }
        cfg.auto_scale = self.auto_scale;
        cfg.glb = Some(PathBuf::from(format!("{n}.glb")));
        cfg.report = Some(PathBuf::from(format!("{n}.json")));
        Ok(cfg)
    }
}

/// Where a blob lies in the answer, after the header.
#[derive(Clone, Debug, Serialize)]
pub struct Span {
    pub name: String,
    pub offset: usize,
    pub len: usize,
}

/// The answer's header.
#[derive(Debug, Default, Serialize)]
pub struct Header {
    /// `done` or `error`.
    pub status: String,
    /// The command line's error line (`pcbend: error: …`) when it failed.
    pub error: String,
    /// The command line's exit code for that error (0 when done).
    pub exit_code: i32,
    pub name: String,
    pub command: String,
    pub leds: usize,
    /// The command line's closing summary.
    pub summary: String,
    pub warnings: Vec<String>,
    /// Every file the command line writes (the zip holds them), by name.
    pub files: Vec<Span>,
    /// The download: every file above plus the zip's README.
    pub zip: Option<Span>,
    /// The unfolded sheet as SVG (outline, slots, modules, data traces): the page's 2D view.
    pub sheet_svg: Option<Span>,
}

/// Runs pcbend on `mesh` with the options (JSON of [`Options`]); the answer's header and
/// blobs. Never fails: an error is the header's `status: error` with the command line's text.
pub fn run(options_json: &[u8], mesh: &[u8]) -> (Header, Vec<u8>) {
    run_with(options_json, mesh, None)
}

/// [`run`], telling `progress` each stage and the faces done (see `Config::on_progress`).
pub fn run_with_progress(
    options_json: &[u8],
    mesh: &[u8],
    progress: fn(&str, usize, usize),
) -> (Header, Vec<u8>) {
    run_with(options_json, mesh, Some(progress))
}

fn run_with(
    options_json: &[u8],
    mesh: &[u8],
    progress: Option<fn(&str, usize, usize)>,
) -> (Header, Vec<u8>) {
    let options: Options = match serde_json::from_slice(options_json) {
        Ok(o) => o,
        Err(e) => return failed(Error::Options(format!("the page's options: {e}"))),
    };
    match run_options(&options, mesh, progress) {
        Ok(x) => x,
        Err(e) => failed(e),
    }
}

fn failed(e: Error) -> (Header, Vec<u8>) {
    let h = Header {
        status: "error".into(),
        error: e.line(),
        exit_code: e.exit_code(),
        ..Header::default()
    };
    (h, Vec::new())
}

fn run_options(
    options: &Options,
    mesh: &[u8],
    progress: Option<fn(&str, usize, usize)>,
) -> Result<(Header, Vec<u8>), Error> {
    let mut cfg = options.config()?;
    cfg.on_progress = progress;
    let pcbend::InMemory {
        report: rep,
        files,
        sheet_svg,
    } = pcbend::run_in_memory(&cfg, mesh)?;
    let mut blob = Vec::new();
    let span = |name: &str, data: &[u8], blob: &mut Vec<u8>| {
        let s = Span {
            name: name.to_string(),
            offset: blob.len(),
            len: data.len(),
        };
        blob.extend_from_slice(data);
        s
    };
    let mut header = Header {
        status: "done".into(),
        name: options.name(),
        command: options.command_line(),
        leds: rep.leds.as_ref().map_or(0, |l| l.r#final),
        summary: rep.summary(),
        warnings: rep.warnings.clone(),
        ..Header::default()
    };
    for (n, d) in &files {
        header.files.push(span(n, d, &mut blob));
    }
    let mut entries = files;
    entries.push(("README.txt".into(), readme(options).into_bytes()));
    let zip = pcbend::zip_archive(&entries);
    header.zip = Some(span(&format!("{}.zip", options.name()), &zip, &mut blob));
    header.sheet_svg = Some(span("sheet.svg", sheet_svg.as_bytes(), &mut blob));
    Ok((header, blob))
}

/// The zip's README: what is in it, the command line that writes the same, and what only
/// KiCad makes.
fn readme(o: &Options) -> String {
    let n = o.name();
    format!(
        "{n}: made by pcbend in a web page\n\
         \n\
         These are the files the command line writes for the same mesh and options:\n\
         \n    {cmd}\n\n\
         (the board file is byte-identical). {n}.kicad_pcb is a KiCad 6+ board with its zones\n\
         filled; open it with {n}.kicad_pro (fp-lib-table and footprints/ hold its footprints).\n\
         {n}.leds.json / .csv give every LED's 3D position in chain order; {n}.glb is the\n\
         folded object for any 3D viewer (board pieces, LEDs, support, diffuser); {n}.json is\n\
         the report. fab/ has the assembly files for JLCPCB (BOM, CPL) and PCBWay, and the order\n\
         notes.\n\
         \n\
         Not here: Gerbers, drill files and the DRC. They come from KiCad: run\n\
         \n    kicad-cli pcb drc --severity-all {n}.kicad_pcb\n\
         \x20   kicad-cli pcb export gerbers {n}.kicad_pcb\n\
         \x20   kicad-cli pcb export drill {n}.kicad_pcb\n\n\
         or, with pcbend on the command line, add `--drc --fab fab` to the command above.\n",
        cmd = o.command_line()
    )
}

/// The answer as one buffer: header length, header, blobs.
pub fn answer(header: &Header, blob: &[u8]) -> Vec<u8> {
    let h = serde_json::to_vec(header).unwrap_or_else(|e| {
        let e = Error::Internal(format!("the page's answer does not serialise: {e}"));
        let text = serde_json::to_string(&e.line()).unwrap_or_else(|_| "\"\"".into());
        format!(
            "{{\"status\":\"error\",\"error\":{text},\"exit_code\":{}}}",
            e.exit_code()
        )
        .into_bytes()
    });
    let mut out = Vec::with_capacity(4 + h.len() + blob.len());
    out.extend((h.len() as u32).to_le_bytes());
    out.extend(h);
    out.extend_from_slice(blob);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example(name: &str) -> Vec<u8> {
        std::fs::read(format!("{}/../examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    #[test]
    fn the_icosahedron_gives_every_file_and_a_zip() {
        let opts = br#"{"mesh": "icosahedron-35mm.off"}"#;
        let (h, blob) = run(opts, &example("icosahedron-35mm.off"));
        assert_eq!(h.status, "done", "{}", h.error);
        assert!(h.leds > 100, "{}", h.leds);
        let names: Vec<&str> = h.files.iter().map(|f| f.name.as_str()).collect();
        for want in [
            "icosahedron-35mm.kicad_pcb",
            "icosahedron-35mm.kicad_pro",
            "fp-lib-table",
            "icosahedron-35mm.leds.json",
            "icosahedron-35mm.leds.csv",
            "icosahedron-35mm.json",
            "icosahedron-35mm.glb",
            "fab/icosahedron-35mm-bom-jlcpcb.csv",
            "fab/icosahedron-35mm-cpl-pcbway.csv",
            "fab/icosahedron-35mm-order.txt",
        ] {
            assert!(names.contains(&want), "{want} missing from {names:?}");
        }
        assert!(names.iter().any(|n| n.starts_with("footprints/")));
        let svg = h.sheet_svg.as_ref().unwrap();
        assert!(blob[svg.offset..svg.offset + svg.len].starts_with(b"<svg"));
        let z = h.zip.as_ref().unwrap();
        assert_eq!(&blob[z.offset..z.offset + 4], b"PK\x03\x04");
        let report = h
            .files
            .iter()
            .find(|f| f.name == "icosahedron-35mm.json")
            .unwrap();
        let r: serde_json::Value =
            serde_json::from_slice(&blob[report.offset..report.offset + report.len]).unwrap();
        assert_eq!(r["leds"]["final"].as_u64(), Some(h.leds as u64));
        let listed: Vec<&str> = (r["files"].as_array().unwrap().iter())
            .map(|f| f.as_str().unwrap())
            .collect();
        assert_eq!(listed, names, "the report lists the files");
    }

    #[test]
    fn a_bad_mesh_gives_the_command_lines_error() {
        let (h, _) = run(
            br#"{"mesh": "x.off"}"#,
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n",
        );
        assert_eq!(h.status, "error");
        assert!(h.error.starts_with("pcbend: error: "), "{}", h.error);
        assert_ne!(h.exit_code, 0);
    }

    #[test]
    fn bad_options_are_the_command_lines_usage_errors() {
        let (h, _) = run(br#"{"mesh": "a.off", "max_board": "wide"}"#, b"");
        assert_eq!(h.status, "error");
        assert!(h.error.contains("--max-board"), "{}", h.error);
        assert_eq!(h.exit_code, pcbend::exit::USAGE);
        let (h, _) = run(br#"{"mesh": "a.off", "colour": 1}"#, b"");
        assert!(h.error.contains("colour"), "{}", h.error);
    }

    #[test]
    fn the_command_line_names_every_option() {
        let o: Options = serde_json::from_str(
            r#"{"mesh": "dome.obj", "module": "big", "max_board": "150x150", "support": true, "diffuser": true}"#,
        )
        .unwrap();
        assert_eq!(
            o.command_line(),
            "pcbend dome.obj -o dome.kicad_pcb --module big --max-board 150x150 --support dome-support.stl --diffuser dome-diffuser.stl --glb dome.glb --report dome.json"
        );
    }
}
