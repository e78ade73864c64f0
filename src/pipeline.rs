//! The whole run as the CLI performs it: load → unfold (auto-scaling on request) → fold-back
//! proof → support → board → files → optional DRC. Everything is computed before the first
//! file is written, so a failing run leaves nothing behind.

use std::path::PathBuf;
use std::time::Instant;

use crate::board::{Board, Note};
use crate::error::Error;
use crate::hinge::HingeKind;
use crate::mesh::{self, Mesh};
use crate::report::{Hinges, Report};
use crate::support::{SupportHinge, SupportOptions};
use crate::unfold::{self, Sheet, UnfoldError, UnfoldOptions};

#[derive(Clone, Debug)]
pub struct Config {
    pub input: PathBuf,
    pub output: PathBuf,
    pub scale: f64,
    pub auto_scale: bool,
    pub unfold: UnfoldOptions,
    pub support: Option<PathBuf>,
    pub support_thickness: f64,
    /// Hollow a closed support with this wall (mm); None = solid.
    pub support_shell: Option<f64>,
    pub report: Option<PathBuf>,
    pub dump_stages: Option<PathBuf>,
    pub drc: bool,
    /// Write the fabrication package (Gerbers, drill, zip, BOM, CPL) into this folder.
    pub fab: Option<PathBuf>,
    /// Put the LEDs on the other side of an open surface.
    pub flip: bool,
    /// `small`, `big` or a path to a module JSON file.
    pub module: String,
    pub solve: crate::circuit::solve::SolveOptions,
    /// Write only the foldable outline (no LEDs, no copper).
    pub outline_only: bool,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// Write the printable light diffuser (binary STL) here.
    pub diffuser: Option<PathBuf>,
    pub diffuser_options: crate::diffuser::DiffuserOptions,
    /// Also write the fab panel `NAME-panel.kicad_pcb` (rails, tabs, mouse bites, tooling
    /// holes, fiducials) holding every patch board.
    pub panel: bool,
}

/// The CLI's defaults (its `--help` shows these): no input yet, `board.kicad_pcb`.
impl Default for Config {
    fn default() -> Self {
        Config {
            input: PathBuf::new(),
            output: PathBuf::from("board.kicad_pcb"),
            scale: 1.0,
            auto_scale: false,
            unfold: UnfoldOptions::default(),
            support: None,
            support_thickness: SupportOptions::default().thickness,
            support_shell: None,
            report: None,
            dump_stages: None,
            drc: false,
            fab: None,
            flip: false,
            module: "small".into(),
            solve: crate::circuit::solve::SolveOptions::default(),
            outline_only: false,
            progress: false,
            diffuser: None,
            diffuser_options: crate::diffuser::DiffuserOptions::default(),
            panel: false,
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
}

/// The geometry of a run, before anything is written: plain data the writers and the report
/// read.
pub struct Design {
    pub mesh: Mesh,
    pub sheet: Sheet,
    /// The board model: outline and slots, plus the circuit once [`circuit`] ran.
    pub board: Board,
    pub stats: unfold::UnfoldStats,
    pub auto_scale: Option<f64>,
    /// The proofs that the sheet folds back onto the mesh, run right after unfolding.
    pub fold: crate::foldback::FoldReport,
    pub slabs: crate::slabs::SlabReport,
    /// The LEDs, their chain and copper; None for an outline-only board.
    pub circuit: Option<Circuit>,
    /// One board per patch when there are several, split from `board` after its fill.
    pub patch_boards: Vec<crate::patches::PatchBoard>,
    /// The fab panel of the patch boards (with `--panel`).
    pub panel: Option<crate::panel::Panel>,
}

/// The circuit stage's result.
pub struct Circuit {
    /// Per-face work (chain terminals, domains) and the solved faces.
    pub tasks: Vec<crate::circuit::chain::FaceTask>,
    pub layouts: Vec<crate::circuit::solve::FaceLayout>,
    /// Chain-ordered LEDs, as the LED map lists them (empty with --place-only).
    pub leds: Vec<crate::circuit::assemble::Led>,
    pub counts: crate::report::Leds,
    pub failures: crate::report::Failures,
    /// CPU seconds of placer, router and verifier summed over the faces.
    pub cpu: [f64; 3],
    /// The power budget (None with --place-only, or when the module has no LED data).
    pub power: Option<crate::power::PowerReport>,
}

/// Unfolds, scaling up by the suggested factor when `auto_scale` is set, then proves the
/// sheet folds back onto the mesh (as a sheet and as slabs of the board's thickness): a
/// failure there is a bug, reported before any circuit work.
pub fn design(mesh: Mesh, name: &str, cfg: &Config) -> Result<Design, Error> {
    let mut mesh = mesh;
    let mut applied = 1.0;
    let mut tries = 0;
    let (sheet, stats) = loop {
        match unfold::unfold(&mesh, &cfg.unfold) {
            Ok(x) => break x,
            Err(
                UnfoldError::HingeTooShort { scale, .. } | UnfoldError::FaceTooSmall { scale, .. },
            ) if cfg.auto_scale && tries < 6 => {
                let s = scale.max(1.01);
                mesh = mesh.scaled(s);
                applied *= s;
                tries += 1;
            }
            Err(e) => return Err(e.into()),
        }
    };
    let (fold, slabs) = prove(&mesh, &sheet, &cfg.unfold)?;
    let board = build_board(&mesh, &sheet, name, &cfg.unfold);
    Ok(Design {
        mesh,
        sheet,
        board,
        stats,
        auto_scale: (tries > 0).then_some(applied),
        fold,
        slabs,
        circuit: None,
        patch_boards: Vec::new(),
        panel: None,
    })
}

/// The fold-back proof and the folded-slab check, with a tolerance relative to the model.
fn prove(
    mesh: &Mesh,
    sheet: &Sheet,
    u: &UnfoldOptions,
) -> Result<(crate::foldback::FoldReport, crate::slabs::SlabReport), Error> {
    let tol = crate::foldback::tolerance(mesh);
    let fold = crate::foldback::check(mesh, sheet, &u.hinge, tol).map_err(Error::FoldBack)?;
    let slabs = crate::slabs::check(
        mesh,
        sheet,
        u.board_thickness,
        u.fab_margin,
        u.outline_tolerance,
        tol,
    )
    .map_err(Error::FoldBack)?;
    Ok((fold, slabs))
}

/// The EDA-neutral board of a sheet: outline and slots of every patch.
pub fn build_board(mesh: &Mesh, sheet: &Sheet, name: &str, opts: &UnfoldOptions) -> Board {
    let mut b = Board {
        name: name.to_string(),
        ..Board::default()
    };
    for p in &sheet.patches {
        let o = crate::outline::patch_outline(p, &opts.hinge, &mesh.face_edges);
        b.edge_cuts.push(o.outer);
        b.edge_cuts.extend(o.holes);
    }
    let bb = b.bbox();
    b.notes.push(Note {
        text: format!(
            "{name}: {} patches, {} full / {} half hinges (pcbend {})",
            sheet.patches.len(),
            sheet.hinge_count(HingeKind::Full),
            sheet.hinge_count(HingeKind::Half),
            env!("CARGO_PKG_VERSION")
        ),
        at: glam::DVec2::new(bb.min.x, bb.min.y - 4.0),
        size: 1.5,
        angle: 0.0,
    });
    b
}

/// Open surfaces have no inside: the LED side is chosen as the side their normals point to on
/// average, away from the centroid (the convex side of a dome or mask). `flip` reverses that.
/// Closed meshes are already outward-facing from the loader.
pub fn orient_open(m: Mesh, flip: bool, warnings: &mut Vec<String>) -> Result<Mesh, Error> {
    if m.is_closed() {
        if flip {
            return Err(Error::Options(
                "--flip only applies to open surfaces; a closed mesh always carries its LEDs outside"
                    .into(),
            ));
        }
        return Ok(m);
    }
    let c = m.vertices.iter().copied().sum::<glam::DVec3>() / m.vertices.len().max(1) as f64;
    let score: f64 = (0..m.faces.len())
        .map(|f| m.face_normal(f).dot(m.face_centroid(f) - c) * m.face_area(f))
        .sum();
    let want_flip = (score < 0.0) != flip;
    if !want_flip {
        return Ok(m);
    }
    warnings.push(if flip {
        "--flip: LEDs face the concave side of the open surface".to_string()
    } else {
        "open surface: oriented so the LEDs face its convex side (use --flip for the other)"
            .to_string()
    });
    let polys = m.faces.iter().map(|f| vec![f[0], f[2], f[1]]).collect();
    Ok(mesh::from_polygons(m.vertices.clone(), polys)?.mesh)
}

/// Loads the module named by `--module` (built-in name or JSON file).
pub fn load_module(name: &str) -> Result<crate::circuit::module::Module, Error> {
    if let Some(m) = crate::circuit::module::builtin(name) {
        return Ok(m);
    }
    crate::circuit::module::load(std::path::Path::new(name))
        .map_err(|e| Error::Options(format!("--module {name}: {e}")))
}

/// Places, orders, routes and verifies every face (in parallel), then assembles the board;
/// the result goes into `d.circuit`.
pub fn circuit(d: &mut Design, cfg: &Config) -> Result<(), Error> {
    use rayon::prelude::*;
    let module = load_module(&cfg.module)?;
    let connector = connector_module()?;
    let tasks = crate::circuit::chain::plan(&d.sheet, &cfg.unfold.hinge, &d.mesh.face_edges);
    let bar = if cfg.progress {
        let b = indicatif::ProgressBar::new(tasks.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix} [{bar:30}] {pos}/{len} faces {elapsed}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_prefix("placing and routing");
        Some(b)
    } else {
        None
    };
    let results: Vec<_> = tasks
        .par_iter()
        .map(|t| {
            let r = crate::circuit::solve::layout_face(t, &module, &connector, &cfg.solve);
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .collect::<Vec<_>>();
    // the first failing face in task order decides the error (not whichever thread was
    // first), a connector that does not fit before anything else: the caller can fix that
    let first_err = results
        .iter()
        .position(|r| {
            matches!(
                r,
                Err(crate::circuit::solve::SolveError::ConnectorDoesNotFit { .. })
            )
        })
        .or_else(|| results.iter().position(|r| r.is_err()));
    let mut layouts = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(l) => layouts.push(l),
            Err(e) if Some(i) == first_err => return Err(e.into()),
            Err(_) => {}
        }
    }
    if layouts.len() != tasks.len() {
        return Err(Error::Internal("a face failed without an error".into()));
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let counts = crate::report::Leds {
        max: layouts.iter().map(|l| l.max_placed).sum(),
        r#final: layouts.iter().map(|l| l.modules.len()).sum(),
    };
    let failures = crate::report::Failures {
        router: layouts.iter().map(|l| l.router_failures).sum(),
        verifier: layouts.iter().map(|l| l.verifier_failures).sum(),
    };
    let mut cpu = [0.0; 3];
    for l in &layouts {
        for (c, s) in cpu.iter_mut().zip(l.seconds) {
            *c += s;
        }
    }
    let mut leds = Vec::new();
    if !cfg.solve.place_only {
        let a = crate::circuit::assemble::assemble(
            &mut d.board,
            &d.sheet,
            &cfg.unfold.hinge,
            &tasks,
            &layouts,
            &module,
            &connector,
        );
        leds = a.leds;
    }
    let power = power_budget(d, cfg, &module, &connector, &layouts, &leds);
    d.circuit = Some(Circuit {
        tasks,
        layouts,
        leds,
        counts,
        failures,
        cpu,
        power,
    });
    Ok(())
}

/// The power budget of an assembled board, from the module data of its parts.
fn power_budget(
    d: &Design,
    cfg: &Config,
    module: &crate::circuit::module::Module,
    connector: &crate::circuit::module::Module,
    layouts: &[crate::circuit::solve::FaceLayout],
    leds: &[crate::circuit::assemble::Led],
) -> Option<crate::power::PowerReport> {
    let led = module.led_part()?.led.as_ref()?;
    let pin = connector.parts.iter().find_map(|p| p.pin_rating.as_ref())?;
    if leds.is_empty() {
        return None;
    }
    let mut connectors = vec![glam::DVec2::ZERO; d.sheet.patches.len()];
    for l in layouts {
        if let Some(r) = &l.connector {
            connectors[d.sheet.face_at[l.face].0] = r.centre;
        }
    }
    Some(crate::power::analyse(
        &d.sheet,
        &cfg.unfold.hinge,
        leds,
        &connectors,
        &crate::power::PartRatings {
            vdd_min: led.vdd_min,
            reset_us: led.reset_us,
            pin_rating: pin.amps,
        },
    ))
}

/// Checks the options that need no geometry, before anything runs or is written.
pub fn check_options(cfg: &Config) -> Result<(), Error> {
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
    if let Some(sp) = cfg.solve.spacing
        && !(sp.is_finite() && sp > 0.0 && sp < 1000.0)
    {
        return Err(Error::Options(format!(
            "--spacing must be a positive number of mm, got {sp}"
        )));
    }
    if !cfg.outline_only {
        let m = load_module(&cfg.module)?;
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
    Ok(())
}

/// Wall-clock seconds of the compute stages, for the report.
#[derive(Clone, Debug, Default)]
pub struct StageSeconds {
    pub unfold: f64,
    pub circuit: f64,
    pub fill: f64,
    pub support: f64,
}

/// Everything a run computes, nothing written: unfold + proofs, the circuit (with the
/// connector re-root rule), the zone fills, the support solid. Warnings collect what the user should know.
pub fn compute(
    mesh: Mesh,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<(Design, Option<crate::support::Support>, StageSeconds), Error> {
    let mut secs = StageSeconds::default();
    let t = Instant::now();
    let mut d = design(mesh, name, cfg)?;
    secs.unfold = t.elapsed().as_secs_f64();
    let t = Instant::now();
    if !cfg.outline_only {
        match circuit(&mut d, cfg) {
            Err(Error::Circuit(crate::circuit::solve::SolveError::ConnectorDoesNotFit {
                face,
                ..
            })) if cfg.unfold.connector_face.is_none() => {
                d = reroot_connector(d, face, name, cfg, warnings)?;
            }
            r => r?,
        }
    }
    if d.circuit.is_none() {
        crate::assembly::number_faces(&mut d.board, &d.sheet);
    }
    secs.circuit = t.elapsed().as_secs_f64();
    let t = Instant::now();
    d.board.zone_fills = crate::fill::fill_zones(&d.board, &cfg.unfold.hinge.rules);
    secs.fill = t.elapsed().as_secs_f64();
    d.patch_boards = crate::patches::split(&d.board, &d.sheet);
    if cfg.panel {
        d.panel = Some(panel_of(&d, name, cfg)?);
    }
    if let Some(p) = d.circuit.as_ref().and_then(|c| c.power.as_ref())
        && p.limit_a < p.full_white_a
    {
        warnings.push(format!(
            "full white draws {:.2} A, more than the board may carry ({:.2} A, limited by the {}): keep the brightness or --max-current of the light tools below it",
            p.full_white_a, p.limit_a, p.limited_by
        ));
    }
    if let Some(a) = d.auto_scale {
        warnings.push(format!("mesh scaled up by {a:.3} so every hinge can bend"));
    }
    if !d.sheet.shrinks.is_empty() {
        let max = d.sheet.shrinks.iter().map(|s| s.1).fold(0.0, f64::max);
        warnings.push(format!(
            "{} cut edges trimmed extra (up to {max:.1} mm) to keep pieces apart",
            d.sheet.shrinks.len()
        ));
    }
    let t = Instant::now();
    let support = match &cfg.support {
        Some(_) => {
            let s = build_support(&d, cfg)?;
            warnings.extend(s.warnings.iter().cloned());
            Some(s)
        }
        None => None,
    };
    secs.support = t.elapsed().as_secs_f64();
    Ok((d, support, secs))
}

/// The fab panel of a design's patch boards (of its one board when it has one patch).
fn panel_of(d: &Design, name: &str, cfg: &Config) -> Result<crate::panel::Panel, Error> {
    let boards: Vec<&Board> = if d.patch_boards.is_empty() {
        vec![&d.board]
    } else {
        d.patch_boards.iter().map(|p| &p.board).collect()
    };
    let name = format!("{name}-panel");
    Ok(crate::panel::build(
        &boards,
        &name,
        &cfg.unfold.hinge.rules,
    )?)
}

/// The connector re-root rule: when the connector does not fit on the default connector face
/// (the patch's largest leaf), the patch is rooted at its largest face instead — once, with a
/// warning — and unfolded and solved again. Any auto-scale of the first attempt is kept.
fn reroot_connector(
    d: Design,
    face: usize,
    name: &str,
    cfg: &Config,
    warnings: &mut Vec<String>,
) -> Result<Design, Error> {
    let (pi, _) = d.sheet.face_at[face];
    let big = d.sheet.patches[pi]
        .faces
        .iter()
        .map(|f| f.face)
        .max_by(|&a, &b| {
            d.mesh
                .face_area(a)
                .total_cmp(&d.mesh.face_area(b))
                .then(b.cmp(&a))
        })
        .unwrap_or(face);
    let mut cfg2 = cfg.clone();
    cfg2.unfold.connector_face = Some(big);
    warnings.push(format!(
        "the connector does not fit on face {face}; it went on face {big} (--connector-face to choose)"
    ));
    let first_scale = d.auto_scale;
    let mut d2 = design(d.mesh, name, &cfg2)?;
    d2.auto_scale = match (first_scale, d2.auto_scale) {
        (Some(a), Some(b)) => Some(a * b),
        (a, b) => a.or(b),
    };
    circuit(&mut d2, &cfg2)?;
    Ok(d2)
}

/// The chamfered support of the design's mesh (every hinge edge bevelled by its rigid width),
/// with every face's number engraved and a pocket under each connector.
fn build_support(d: &Design, cfg: &Config) -> Result<crate::support::Support, Error> {
    let hinges: Vec<SupportHinge> = (d.sheet.patches.iter())
        .flat_map(|p| &p.hinges)
        .map(|h| SupportHinge {
            edge: h.edge,
            rigid_width: cfg.unfold.hinge.rigid_width(h.kind),
        })
        .collect();
    let opts = SupportOptions {
        thickness: cfg.support_thickness,
        shell: cfg.support_shell,
        labels: crate::assembly::face_labels(&d.mesh, &d.sheet),
        pockets: crate::assembly::pockets(d, cfg.unfold.board_thickness)?,
        ..SupportOptions::default()
    };
    Ok(crate::support::build_assembly_support(
        &d.mesh, &hinges, &opts,
    )?)
}

/// The light diffuser of a computed design when `--diffuser` asked for one (its housings
/// over the design's modules, its plates and strips on the design's faces and hinges).
pub fn build_diffuser(
    d: &Design,
    cfg: &Config,
) -> Result<Option<crate::diffuser::Diffuser>, Error> {
    if cfg.diffuser.is_none() {
        return Ok(None);
    }
    let Some(c) = &d.circuit else {
        return Err(diffuser_without_modules());
    };
    let connector = connector_module()?;
    crate::diffuser::build(
        &d.mesh,
        &d.sheet,
        &cfg.unfold.hinge,
        &c.layouts,
        &load_module(&cfg.module)?,
        &connector,
        &cfg.diffuser_options,
        cfg.unfold.board_thickness,
    )
    .map(Some)
}

/// `--diffuser` on a board without LED modules (`--outline-only`): nothing to house.
fn diffuser_without_modules() -> Error {
    Error::Options("--diffuser houses the LED modules: it cannot go with --outline-only".into())
}

/// The built-in connector module (one per patch, `J1`, `J2`, …).
fn connector_module() -> Result<crate::circuit::module::Module, Error> {
    crate::circuit::module::builtin("connector")
        .ok_or_else(|| Error::Internal("built-in connector module missing".into()))
}

/// The report's figures of a computed design.
fn report_of(d: &Design, cfg: &Config, rep: &mut Report) -> Result<(), Error> {
    let connector = connector_module()?;
    rep.faces = d.mesh.faces.len();
    rep.closed = d.mesh.is_closed();
    rep.patches = d.sheet.patches.len();
    rep.hinges = Hinges {
        full: d.sheet.hinge_count(HingeKind::Full),
        half: d.sheet.hinge_count(HingeKind::Half),
    };
    rep.scale = cfg.scale * d.auto_scale.unwrap_or(1.0);
    rep.auto_scale = d.auto_scale;
    rep.shrunk_edges = d.sheet.shrinks.len();
    rep.max_shrink_mm = d.sheet.shrinks.iter().map(|s| s.1).fold(0.0, f64::max);
    rep.unfold = d.stats.clone();
    rep.foldback = Some(d.fold.clone());
    rep.slabs = Some(d.slabs.clone());
    rep.wiring = d.board.wiring.iter().map(|w| w.to_string()).collect();
    rep.patch_boards = (d.patch_boards.iter())
        .map(|pb| {
            let on: Vec<usize> = (d.circuit.iter())
                .flat_map(|c| &c.leds)
                .filter(|l| l.patch == pb.patch)
                .map(|l| l.index)
                .collect();
            crate::report::PatchBoardReport {
                patch: pb.patch + 1,
                file: crate::patches::board_path(&cfg.output, pb.patch)
                    .display()
                    .to_string(),
                width_mm: pb.size.x,
                height_mm: pb.size.y,
                connector: connector.reference(pb.patch + 1),
                first_led: on.iter().min().copied(),
                last_led: on.iter().max().copied(),
                leds: on.len(),
                drc: None,
            }
        })
        .collect();
    rep.panel = d.panel.as_ref().map(|p| crate::report::PanelReport {
        file: crate::panel::board_path(&cfg.output).display().to_string(),
        width_mm: p.size.x,
        height_mm: p.size.y,
        boards: p.boards,
        tabs: p.tabs,
        mouse_bites: p.mouse_bites,
        fiducials: p.fiducials,
        tooling_holes: p.tooling_holes,
        drc: None,
    });
    if let Some(c) = &d.circuit {
        rep.power = c.power.clone();
        rep.leds = Some(c.counts.clone());
        rep.failures = Some(c.failures.clone());
        [rep.seconds.placer, rep.seconds.router, rep.seconds.verifier] = c.cpu;
    }
    Ok(())
}

/// Runs everything and writes the outputs: options, load, compute, write, then DRC and the
/// fab package on the written board, and the report last (it holds their results).
pub fn run(cfg: &Config) -> Result<Report, Error> {
    let t0 = Instant::now();
    let mut rep = Report {
        input: cfg.input.display().to_string(),
        heuristic: format!("{:?}", cfg.unfold.heuristic).to_lowercase(),
        ..Report::default()
    };
    check_options(cfg)?;
    let mut loaded = mesh::load(&cfg.input, cfg.scale)?;
    rep.warnings.extend(std::mem::take(&mut loaded.warnings));
    let loaded_mesh = orient_open(loaded.mesh, cfg.flip, &mut rep.warnings)?;
    rep.seconds.load = t0.elapsed().as_secs_f64();
    let name = cfg
        .output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "board".into());

    let (d, support, secs) = compute(loaded_mesh, &name, cfg, &mut rep.warnings)?;
    rep.seconds.unfold = secs.unfold;
    rep.seconds.circuit = secs.circuit;
    rep.seconds.fill = secs.fill;
    rep.seconds.support = secs.support;
    report_of(&d, cfg, &mut rep)?;
    rep.support = support.as_ref().map(|s| crate::report::SupportSummary {
        triangles: s.mesh.triangles.len(),
        volume_mm3: s.mesh.signed_volume(),
        shell: cfg.support_shell,
        labels: s.labels.len(),
        pockets: (s.pockets.iter())
            .map(|p| crate::report::PocketSummary {
                face: p.face,
                channel: p.channel,
                depth: p.depth,
            })
            .collect(),
    });

    let diffuser = build_diffuser(&d, cfg)?;
    if let Some(df) = &diffuser {
        rep.seconds.diffuser = df.report.seconds;
        if df.report.thin_walls > 0 {
            rep.warnings.push(format!(
                "diffuser: {} housings have a wall thinner than one {} mm extrusion line (neighbours closer than twice the clearance plus a line): print with thin-wall detection (e.g. Arachne), or fewer LEDs (--spacing)",
                df.report.thin_walls, cfg.diffuser_options.min_wall
            ));
        }
        if df.report.fold_collisions > 0 {
            rep.warnings.push(format!(
                "diffuser: folded, {} pairs of plates/housings of neighbouring faces overlap (up to {:.2} mm) at concave folds or cuts: the part will not close there; a lower --diffuser-height shrinks the housings' share",
                df.report.fold_collisions, df.report.fold_worst_overlap
            ));
        }
        if df.report.unfit > 0 {
            rep.warnings.push(format!(
                "diffuser: {} housings sit too close to a concave fold even with their lid lowered onto the module's tallest part: kept at full height, they will meet the neighbouring face's diffuser when folded",
                df.report.unfit
            ));
        }
        rep.diffuser = Some(df.report.clone());
    }

    let t = Instant::now();
    let files = output_files(
        &d,
        cfg,
        support.as_ref().map(|s| &s.mesh),
        diffuser.as_ref(),
        &name,
    )?;
    crate::output::write_all(&files)?;
    rep.outputs
        .extend(files.iter().map(|(p, _)| p.display().to_string()));
    rep.seconds.write = t.elapsed().as_secs_f64();

    if cfg.drc {
        let t = Instant::now();
        // in `written_boards` order: the combined board, the patch boards, the panel
        let mut results = (written_boards(&d, cfg).iter())
            .map(|w| crate::kicad::cli::drc(&w.path))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter();
        rep.drc = results.next();
        for r in &mut rep.patch_boards {
            r.drc = results.next();
        }
        if let Some(p) = &mut rep.panel {
            p.drc = results.next();
        }
        rep.seconds.drc = t.elapsed().as_secs_f64();
    }
    if let Some(dir) = &cfg.fab {
        let t = Instant::now();
        let rules = &cfg.unfold.hinge.rules;
        let hint = crate::assembly::fold_order(&d.mesh, &d.sheet, support.as_ref());
        let panel_note = d
            .panel
            .as_ref()
            .map(|p| crate::panel::order_note(p) + &hint);
        let mut files = Vec::new();
        for (i, w) in written_boards(&d, cfg).iter().enumerate() {
            // the combined board's package in DIR, every other board's in a folder of its
            // own (their Gerbers share the prefix)
            let sub = if i == 0 {
                dir.clone()
            } else {
                dir.join(&w.board.name)
            };
            let note = if w.panel { panel_note.as_deref() } else { None };
            files.extend(crate::fab::write_package(
                &w.path,
                w.board,
                rules,
                note.unwrap_or(&hint),
                &sub,
            )?);
        }
        rep.outputs
            .extend(files.iter().map(|p| p.display().to_string()));
        rep.seconds.fab = t.elapsed().as_secs_f64();
    }
    rep.seconds.total = t0.elapsed().as_secs_f64();
    if let Some(path) = &cfg.report {
        let json = serde_json::to_string_pretty(&rep).unwrap_or_default() + "\n";
        crate::output::write_one(path, json.into_bytes())?;
    }
    let checked = (rep.drc.iter().map(|d| (d, cfg.output.clone()))).chain(
        rep.patch_boards.iter().filter_map(|b| {
            b.drc
                .as_ref()
                .map(|d| (d, std::path::PathBuf::from(&b.file)))
        }),
    );
    let panel = (rep.panel.iter()).filter_map(|p| {
        p.drc
            .as_ref()
            .map(|d| (d, std::path::PathBuf::from(&p.file)))
    });
    let checked = checked.chain(panel);
    for (d, board) in checked {
        if d.violations + d.unconnected > 0 {
            return Err(Error::DrcFailed {
                violations: d.violations,
                unconnected: d.unconnected,
                report: board.with_extension("drc.json").display().to_string(),
            });
        }
    }
    Ok(rep)
}

/// A board a run writes and its file.
struct WrittenBoard<'a> {
    board: &'a Board,
    path: PathBuf,
    /// The fab panel (its order notes say so).
    panel: bool,
}

/// Every board a run writes, in this order: the combined board, one per patch
/// (`NAME-pK`), the panel (`NAME-panel`). Writing, DRC and the fab packages all go by it.
fn written_boards<'a>(d: &'a Design, cfg: &Config) -> Vec<WrittenBoard<'a>> {
    let mut out = vec![WrittenBoard {
        board: &d.board,
        path: cfg.output.clone(),
        panel: false,
    }];
    out.extend(d.patch_boards.iter().map(|pb| WrittenBoard {
        board: &pb.board,
        path: crate::patches::board_path(&cfg.output, pb.patch),
        panel: false,
    }));
    out.extend(d.panel.iter().map(|p| WrittenBoard {
        board: &p.board,
        path: crate::panel::board_path(&cfg.output),
        panel: true,
    }));
    out
}

/// Every file a run writes besides the report and the fab package, in the order the report
/// lists them: the footprint library (boards with parts), the board and its project, the
/// support STL, the diffuser STL, the LED map, the debugging drawings. They are written together, all or
/// nothing ([`crate::output::write_all`]). An LED map left from an earlier run beside a board
/// that has no LEDs now is removed: it would describe LEDs that are not there.
fn output_files(
    d: &Design,
    cfg: &Config,
    support: Option<&crate::support::TriMesh>,
    diffuser: Option<&crate::diffuser::Diffuser>,
    name: &str,
) -> Result<Vec<crate::output::OutFile>, Error> {
    let leds: &[crate::circuit::assemble::Led] = d.circuit.as_ref().map_or(&[], |c| &c.leds);
    let mut files = Vec::new();
    if !d.board.footprints.is_empty() {
        let dir = (cfg.output.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."));
        files.extend(crate::kicad::footprint::library_files(dir));
    }
    for w in written_boards(d, cfg) {
        files.extend(crate::kicad::board_files(w.board, &w.path)?);
    }
    if let (Some(path), Some(m)) = (&cfg.support, support) {
        let data = crate::support::stl_bytes(m, name).map_err(Error::Internal)?;
        files.push((path.clone(), data));
    }
    if let (Some(path), Some(df)) = (&cfg.diffuser, diffuser) {
        let data = crate::support::stl_bytes_titled(&df.mesh, &format!("pcbend diffuser {name}"))
            .map_err(Error::Internal)?;
        files.push((path.clone(), data));
    }
    let stem = cfg.output.with_extension("");
    let j = std::path::PathBuf::from(format!("{}.leds.json", stem.display()));
    let c = std::path::PathBuf::from(format!("{}.leds.csv", stem.display()));
    if leds.is_empty() {
        for p in [&j, &c] {
            let _ = std::fs::remove_file(p);
        }
    } else {
        let limit = (d.circuit.as_ref())
            .and_then(|c| c.power.as_ref())
            .map(|p| p.limit_a);
        let m = crate::ledmap::build(&d.mesh, &d.sheet, leds, limit);
        files.push((j, crate::ledmap::json(&m).into_bytes()));
        files.push((c, crate::ledmap::csv(&m).into_bytes()));
    }
    if let Some(dir) = &cfg.dump_stages {
        let layouts = d.circuit.as_ref().map_or(&[][..], |c| &c.layouts[..]);
        let svg = crate::svg::sheet_svg(&d.sheet, &d.board, &cfg.unfold.hinge, layouts);
        files.push((dir.join(format!("{name}.sheet.svg")), svg.into_bytes()));
    }
    Ok(files)
}
