//! What a run is asked to do ([`Config`], the CLI's defaults) and the checks on it that need
//! no geometry, run before anything is computed or written.

use std::path::PathBuf;

use crate::circuit::module::{self, Module};
use crate::circuit::solve::SolveOptions;
use crate::diffuser::DiffuserOptions;
use crate::error::Error;
use crate::rules::DesignRules;
use crate::support::SupportOptions;
use crate::unfold::UnfoldOptions;

#[derive(Clone, Debug)]
pub struct Config {
    pub input: PathBuf,
    pub output: PathBuf,
    pub scale: f64,
    pub auto_scale: bool,
    /// The run's one set of design rules (`--rules`): every stage, the board, its
    /// `.kicad_pro`, the panel and the fab notes read this value.
    pub rules: DesignRules,
    pub unfold: UnfoldOptions,
    pub support: Option<PathBuf>,
    pub support_thickness: f64,
    /// Hollow a closed support with this wall (mm); None = solid.
    pub support_shell: Option<f64>,
    /// `--max-print WxDxH`: cut the support into parts that fit this build volume (each
    /// written as `STEM-pK.stl` beside the support, in its print pose), and check the
    /// diffuser's parts against it.
    pub max_print: Option<crate::support::PrintVolume>,
    pub report: Option<PathBuf>,
    pub dump_stages: Option<PathBuf>,
    pub drc: bool,
    /// Write the fabrication package (Gerbers, drill, zip, BOM, CPL) into this folder.
    pub fab: Option<PathBuf>,
    /// Put the LEDs on the other side of an open surface.
    pub flip: bool,
    /// `small`, `big` or a path to a module JSON file.
    pub module: String,
    pub solve: SolveOptions,
    /// Write only the foldable outline (no LEDs, no copper).
    pub outline_only: bool,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Told each stage as it starts and how far the per-face work is (`stage`, `done`,
    /// `total`; 0 of 0 for a stage without steps): the web page's progress bar. A plain
    /// function, so a run stays `Send` and the page's import needs no state.
    pub on_progress: Option<fn(stage: &str, done: usize, total: usize)>,
    /// Write the printable light diffuser (binary STL) here.
    pub diffuser: Option<PathBuf>,
    /// Write the folded object (board pieces, LED packages, support, diffuser) as glTF 2.0
    /// binary here.
    pub glb: Option<PathBuf>,
    pub diffuser_options: DiffuserOptions,
    /// Also write the fab panel `NAME-panel.kicad_pcb` (rails, tabs, mouse bites, tooling
    /// holes, fiducials) holding every patch board.
    pub panel: bool,
    /// `--outputs`: cut the chain into controller outputs, each with its own header (None:
    /// one per patch board, cabled into one chain).
    pub outputs: Option<Outputs>,
    /// `--brightness`: the share of full white `--outputs auto` must reach (0–1).
    pub brightness: Option<f64>,
    /// `--min-fps`: the frame rate every output must reach with `--outputs auto`.
    pub min_fps: Option<f64>,
}

/// How many controller outputs `--outputs` asks for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outputs {
    Count(usize),
    /// The fewest that meet `--brightness` and `--min-fps`.
    Auto,
}

impl std::str::FromStr for Outputs {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Outputs::Auto);
        }
        match s.parse::<usize>() {
            Ok(n) if n >= 1 => Ok(Outputs::Count(n)),
            _ => Err(format!(
                "expected a number of outputs (1 or more) or `auto`, got {s:?}"
            )),
        }
    }
}

/// The CLI's defaults (its `--help` shows these): no input yet, `board.kicad_pcb`.
impl Default for Config {
    fn default() -> Self {
        Config {
            input: PathBuf::new(),
            output: PathBuf::from("board.kicad_pcb"),
            scale: 1.0,
            auto_scale: false,
            rules: DesignRules::default(),
            unfold: UnfoldOptions::default(),
            support: None,
            support_thickness: SupportOptions::default().thickness,
            support_shell: None,
            max_print: None,
            report: None,
            dump_stages: None,
            drc: false,
            fab: None,
            flip: false,
            module: "small".into(),
            solve: SolveOptions::default(),
            outline_only: false,
            progress: false,
            on_progress: None,
            diffuser: None,
            glb: None,
            diffuser_options: DiffuserOptions::default(),
            panel: false,
            outputs: None,
            brightness: None,
            min_fps: None,
        }
    }
}

impl Config {
    pub fn new(input: PathBuf, output: PathBuf) -> Config {
        Config {
            input,
            output,
            ..Config::default()
        }
    }

    /// Tells [`Config::on_progress`], if set, that `stage` is `done` of `total` steps on.
    pub(crate) fn tell(&self, stage: &str, done: usize, total: usize) {
        if let Some(f) = self.on_progress {
            f(stage, done, total);
        }
    }

    /// The base name of every output: the board file's stem.
    pub(crate) fn name(&self) -> String {
        (self.output.file_stem())
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "board".into())
    }
}

/// Checks the options that need no geometry, before anything runs or is written.
pub(crate) fn check_options(cfg: &Config) -> Result<(), Error> {
    cfg.rules.validate()?;
    cfg.unfold
        .hinge
        .check(&cfg.rules)
        .map_err(|e| Error::Options(format!("design rules: {e}")))?;
    if !(cfg.support_thickness.is_finite() && cfg.support_thickness > 0.0) {
        return Err(Error::Options(format!(
            "--support-thickness must be a positive number of mm, got {}",
            cfg.support_thickness
        )));
    }
    if let Some(w) = cfg.support_shell {
        if !(w.is_finite() && w > 0.0) {
            return Err(Error::Options(format!(
                "--support-shell must be a positive number of mm, got {w}"
            )));
        }
        if cfg.support.is_none() {
            return Err(Error::Options(
                "--support-shell hollows the support: it needs --support FILE.stl".into(),
            ));
        }
    }
    if cfg.max_print.is_some() && cfg.support.is_none() && cfg.diffuser.is_none() {
        return Err(Error::Options(
            "--max-print sizes the printed parts: it needs --support FILE.stl or --diffuser \
             FILE.stl"
                .into(),
        ));
    }
    if let Some(b) = cfg.brightness
        && !(b.is_finite() && b > 0.0 && b <= 1.0)
    {
        return Err(Error::Options(format!(
            "--brightness is a share of full white, more than 0 and at most 1, got {b}"
        )));
    }
    if let Some(r) = cfg.min_fps
        && !(r.is_finite() && r > 0.0)
    {
        return Err(Error::Options(format!(
            "--min-fps must be a positive number of frames per second, got {r}"
        )));
    }
    match cfg.outputs {
        Some(Outputs::Auto) if cfg.brightness.is_none() && cfg.min_fps.is_none() => {
            return Err(Error::Options(
                "--outputs auto needs a goal: --brightness F (share of full white) and/or --min-fps R".into(),
            ));
        }
        Some(Outputs::Count(_)) | None if cfg.brightness.is_some() || cfg.min_fps.is_some() => {
            return Err(Error::Options(
                "--brightness and --min-fps are goals for --outputs auto".into(),
            ));
        }
        Some(_) if cfg.outline_only => {
            return Err(Error::Options(
                "--outputs cuts the LED chain: it cannot go with --outline-only".into(),
            ));
        }
        _ => {}
    }
    if let Some(sp) = cfg.solve.spacing
        && !(sp.is_finite() && sp > 0.0 && sp < 1000.0)
    {
        return Err(Error::Options(format!(
            "--spacing must be a positive number of mm, got {sp}"
        )));
    }
    if !cfg.outline_only {
        let m = load_module(&cfg.module)?;
        for (name, module) in [
            (cfg.module.as_str(), &m),
            ("connector", &connector_module()?),
        ] {
            module
                .check_rules(name, &cfg.rules)
                .map_err(|e| Error::Options(format!("--rules: {e}")))?;
        }
        if cfg.diffuser.is_some() {
            cfg.diffuser_options.validate(&m).map_err(Error::Options)?;
        }
    } else if cfg.diffuser.is_some() {
        return Err(diffuser_without_modules());
    }
    if (cfg.drc || cfg.fab.is_some()) && crate::kicad::cli::find().is_none() {
        return Err(crate::kicad::cli::CliError::NotInstalled.into());
    }
    crate::kicad::check_board_name(&cfg.output)?;
    if let Some(p) = &cfg.glb
        && p.extension().is_none_or(|e| e != "glb")
    {
        return Err(crate::output::OutputError::BadName {
            path: p.clone(),
            extension: "glb".into(),
        }
        .into());
    }
    Ok(())
}

/// Loads the module named by `--module` (built-in name or JSON file).
pub fn load_module(name: &str) -> Result<Module, Error> {
    if let Some(m) = module::builtin(name) {
        return Ok(m);
    }
    module::load(std::path::Path::new(name)).map_err(|source| Error::Module {
        name: name.to_string(),
        source,
    })
}

/// How far the tallest part of the run's LED module rises above the board, mm (0 for an
/// outline-only board, or parts without a height).
pub(crate) fn parts_height(cfg: &Config) -> Result<f64, Error> {
    if cfg.outline_only {
        return Ok(0.0);
    }
    let m = load_module(&cfg.module)?;
    Ok((m.parts.iter())
        .filter_map(|p| p.height.as_ref().map(|h| h.mm))
        .fold(0.0, f64::max))
}

/// The built-in connector module (one per patch, `J1`, `J2`, …).
pub(crate) fn connector_module() -> Result<Module, Error> {
    module::builtin("connector")
        .ok_or_else(|| Error::Internal("built-in connector module missing".into()))
}

/// `--diffuser` on a board without LED modules (`--outline-only`): nothing to house.
pub(crate) fn diffuser_without_modules() -> Error {
    Error::Options("--diffuser houses the LED modules: it cannot go with --outline-only".into())
}
