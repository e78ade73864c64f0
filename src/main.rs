//! `pcbend` command line. Parses flags, runs the library pipeline, prints the summary and
//! maps errors to the documented exit codes (README, "Exit codes").

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use pcbend::DiffuserOptions;
use pcbend::SolveOptions;
use pcbend::SupportOptions;
use pcbend::exit;
use pcbend::{Config, run};
use pcbend::{Heuristic, UnfoldOptions};

/// Turn a triangle mesh into a foldable LED circuit board (KiCad), its support and a report.
/// The defaults are those of the library's `Default` impls.
#[derive(Parser, Debug)]
#[command(
    version,
    about,
    long_about = None,
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true,
    disable_help_subcommand = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    board: BoardArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    // `pcbend light MAP SHADER.lua ...`: light effects on a finished design (its help text is
    // that of `LightArgs`)
    Light(Box<pcbend::light::LightArgs>),
    // `pcbend assemble MAP --copies N --axis A -o ASSEMBLY.json`: N rotated copies of a tile as
    // one object for `pcbend light`
    Assemble(pcbend::light::tile::AssembleArgs),
}

/// The main command: `pcbend MESH -o BOARD ...`.
#[derive(clap::Args, Debug)]
struct BoardArgs {
    /// Input mesh: .obj, .off or .stl (ASCII or binary), in millimetres unless --scale.
    #[arg(required = true)]
    mesh: Option<PathBuf>,
    /// Output board, must end in .kicad_pcb; the .kicad_pro with the design rules is written beside it.
    #[arg(short, long, default_value_os_t = Config::default().output)]
    output: PathBuf,
    /// Multiply input coordinates by this (mm per input unit; 25.4 for inches).
    #[arg(long, default_value_t = Config::default().scale, allow_negative_numbers = true)]
    scale: f64,
    /// If a hinge is too short to bend, scale the mesh up just enough (reported) instead of failing.
    #[arg(long)]
    auto_scale: bool,
    /// Spanning-tree heuristic of the unfolder.
    #[arg(long, value_enum, default_value_t = UnfoldOptions::default().heuristic)]
    heuristic: Heuristic,
    /// Face (0-based) that carries the connector and roots its patch's hinge tree.
    #[arg(long)]
    connector_face: Option<usize>,
    /// Largest board, WxH mm (e.g. 150x150): the unfolder makes patches that each fit, in
    /// any rotation, with as few patches as it can; each is also written as NAME-pK.kicad_pcb.
    #[arg(long, value_name = "WxH")]
    max_board: Option<pcbend::MaxBoard>,
    /// Controller outputs: cut the LED chain into N segments balanced by current, each with
    /// its own 1x4 header J1..JN (VCC, GND, DIN, DOUT) on the face where it starts; or `auto`,
    /// the fewest that reach --brightness and --min-fps within every power limit.
    #[arg(long, value_name = "N|auto")]
    outputs: Option<pcbend::Outputs>,
    /// With --outputs auto: the share of full white (0-1) the object must be able to show.
    #[arg(long, value_name = "F")]
    brightness: Option<f64>,
    /// With --outputs auto: the frame rate (Hz) every output must refresh at.
    #[arg(long, value_name = "R")]
    min_fps: Option<f64>,
    /// Also write NAME-panel.kicad_pcb: every patch board in a fab panel (5 mm rails, tabs
    /// with mouse bites, tooling holes, fiducials), checked by --drc.
    #[arg(long)]
    panel: bool,
    /// Design rules of the fab: `jlcpcb` (0.3 mm copper to edge), `pcbway` (the paper's
    /// 0.25 mm), or a JSON file giving every field of the built-in sets (docs/rules.md).
    /// Every stage, the board and its .kicad_pro follow them.
    #[arg(long, value_name = "SET|FILE.json", default_value = "jlcpcb")]
    rules: String,
    /// Fabrication erosion of cut and boundary edges, mm.
    #[arg(long, default_value_t = UnfoldOptions::default().fab_margin, allow_negative_numbers = true)]
    fab_margin: f64,
    /// Write the chamfered 3D-printable support as binary STL.
    #[arg(long, value_name = "FILE.stl")]
    support: Option<PathBuf>,
    /// Shell thickness of the support for open meshes, mm.
    #[arg(long, default_value_t = SupportOptions::default().thickness)]
    support_thickness: f64,
    /// Hollow a closed mesh's support, with a wall of at least this many mm (less plastic and print time).
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    support_shell: Option<f64>,
    /// The printer's build volume, mm (bed width x depth x height, e.g. 250x210x210): a support
    /// that does not fit is cut into parts that do (NAME-p1.stl, ... beside it, each in its
    /// print pose, pinned and numbered at the joints); the diffuser's parts are checked too.
    #[arg(long, value_name = "WxDxH")]
    max_print: Option<pcbend::PrintVolume>,
    /// Write the run report as JSON.
    #[arg(long, value_name = "FILE.json")]
    report: Option<PathBuf>,
    /// Write debugging drawings of the intermediate stages into DIR.
    #[arg(long, value_name = "DIR")]
    dump_stages: Option<PathBuf>,
    /// Run `kicad-cli pcb drc` on the written board (needs KiCad 9); exit 8 if not clean.
    #[arg(long)]
    drc: bool,
    /// Write the fabrication package into DIR: Gerbers, Excellon drill, a zip to upload, JLCPCB BOM + CPL, PCBWay BOM (needs KiCad 9).
    #[arg(long, value_name = "DIR")]
    fab: Option<PathBuf>,
    /// Put the LEDs on the other side (open surfaces: the concave side; closed: inside).
    #[arg(long)]
    flip: bool,
    /// LED module: `small` (SK6805-EC15 + 0603), `big` (WS2812B 5050 + 0603) or a module JSON file.
    #[arg(long, default_value_t = Config::default().module)]
    module: String,
    /// Target average LED spacing in mm (fewer LEDs where they would be closer).
    #[arg(long, allow_negative_numbers = true)]
    spacing: Option<f64>,
    /// Seed of the placer; the same seed gives the same board.
    #[arg(long, default_value_t = SolveOptions::default().seed)]
    seed: u64,
    /// Only place modules (no ordering, routing or verification): a quick density preview.
    #[arg(long)]
    place_only: bool,
    /// Write only the foldable outline (no LEDs, no copper).
    #[arg(long)]
    outline_only: bool,
    /// Write the folded object as glTF 2.0 binary (any 3D viewer): every board piece at its
    /// folded pose, every LED package, the support and the diffuser as their own nodes.
    #[arg(long, value_name = "FILE.glb")]
    glb: Option<PathBuf>,
    /// Write a printable light diffuser (binary STL): plates and folding strips in the board's outline, a housing over every LED module.
    #[arg(long, value_name = "FILE.stl")]
    diffuser: Option<PathBuf>,
    /// Height of the diffuser's housings above the board (top of the lid), mm.
    #[arg(long, value_name = "MM", default_value_t = DiffuserOptions::default().height, allow_negative_numbers = true)]
    diffuser_height: f64,
    /// Thickness of the diffuser's folding strips across the hinges, mm.
    #[arg(long, value_name = "MM", default_value_t = DiffuserOptions::default().strip, allow_negative_numbers = true)]
    diffuser_strip: f64,
    /// Gap between a housing and the part courtyards it covers, mm.
    #[arg(long, value_name = "MM", default_value_t = DiffuserOptions::default().clearance, allow_negative_numbers = true)]
    diffuser_clearance: f64,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return ExitCode::from(exit::of_clap(&e) as u8),
    };
    let code = match cli.command {
        Some(Command::Light(args)) => pcbend::light::run_args(&args),
        Some(Command::Assemble(args)) => pcbend::light::tile::run_args(&args),
        None => make_board(cli.board),
    };
    ExitCode::from(code.clamp(0, 255) as u8)
}

/// `pcbend MESH -o BOARD ...`; returns the exit code.
fn make_board(cli: BoardArgs) -> i32 {
    let mesh = cli.mesh.clone().unwrap_or_default(); // required by clap without a subcommand
    let mut cfg = Config::new(mesh, cli.output.clone());
    cfg.rules = match pcbend::DesignRules::from_arg(&cli.rules) {
        Ok(r) => r,
        Err(e) => {
            let e = pcbend::Error::from(e);
            eprintln!("{}", e.line());
            return e.exit_code();
        }
    };
    cfg.scale = cli.scale;
    cfg.auto_scale = cli.auto_scale;
    cfg.unfold.heuristic = cli.heuristic;
    cfg.unfold.connector_face = cli.connector_face;
    cfg.unfold.fab_margin = cli.fab_margin;
    cfg.unfold.max_board = cli.max_board;
    cfg.support = cli.support.clone();
    cfg.support_thickness = cli.support_thickness;
    cfg.support_shell = cli.support_shell;
    cfg.max_print = cli.max_print;
    cfg.report = cli.report.clone();
    cfg.dump_stages = cli.dump_stages.clone();
    cfg.drc = cli.drc;
    cfg.fab = cli.fab.clone();
    cfg.flip = cli.flip;
    cfg.module = cli.module.clone();
    cfg.solve.spacing = cli.spacing;
    cfg.solve.seed = cli.seed;
    cfg.solve.place_only = cli.place_only;
    cfg.outline_only = cli.outline_only;
    cfg.diffuser = cli.diffuser.clone();
    cfg.glb = cli.glb.clone();
    cfg.diffuser_options.height = cli.diffuser_height;
    cfg.diffuser_options.strip = cli.diffuser_strip;
    cfg.diffuser_options.clearance = cli.diffuser_clearance;
    cfg.panel = cli.panel;
    cfg.outputs = cli.outputs;
    cfg.brightness = cli.brightness;
    cfg.min_fps = cli.min_fps;
    cfg.progress = !cli.quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
    match run(&cfg) {
        Ok(rep) => {
            if !cli.quiet {
                println!("{}", rep.summary());
            }
            exit::OK
        }
        Err(e) => {
            eprintln!("{}", e.line());
            e.exit_code()
        }
    }
}
