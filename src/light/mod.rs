//! `pcbend light`: run Lua light shaders on an LED map (`<board>.leds.json`), preview them as an
//! animated GIF, stream them live (DDP over UDP, Adalight over serial) with live reload, and
//! export position maps for Pixelblaze, WLED, xLights and spreadsheets.
//!
//! Entry point: [`run_cli`]; `pcbend assemble` is [`tile`] (an assembly of several maps
//! loads as one [`LedMap`]; [`routes`] splits its sequence over several DDP destinations).
//! The pieces are usable directly: [`LedMap`], [`Shader`], [`Geodesic`],
//! [`Preview`]/[`write_gif`] with [`PreviewTiming`], [`ddp_packets`], [`adalight_frame`],
//! [`encode_rgb`], [`xlights_xmodel`].
//!
//! Colour order: the LEDs are GRB on the wire, but the DDP and Adalight receivers (WLED, FastLED
//! sketches) expect RGB and reorder themselves, so all outputs send RGB.

pub mod export;
pub mod geodesic;
pub mod map;
pub mod output;
pub mod render;
pub mod routes;
pub mod serve;
pub mod shader;
pub mod tile;
pub mod timing;
pub mod xlights;

pub use export::{csv, pixelblaze_json, wled_ledmap};
pub use geodesic::Geodesic;
pub use map::{LedMap, MapLed, MapMesh, v3};
pub use output::{
    AdalightSender, DdpSender, FrameSink, LiveNote, adalight_frame, ddp_packets, encode_rgb,
    frame_current,
};
pub use render::{Preview, View, write_gif};
pub use serve::ServeSink;
pub use shader::Shader;
pub use timing::PreviewTiming;
pub use xlights::{NodeGrid, xlights_xmodel};

use crate::error::exit;
use clap::Parser;
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Errors of the light tools; each maps to a process exit code ([`LightError::exit_code`]).
#[derive(Debug, thiserror::Error)]
pub enum LightError {
    /// Bad command line (exit 2).
    #[error("{0}")]
    Usage(String),
    /// Unreadable or invalid map / shader file (exit 3).
    #[error("{path}: {msg}")]
    Input { path: String, msg: String },
    /// Shader syntax / runtime error, `file:line: message` (exit 9).
    #[error("shader error: {0}")]
    Shader(String),
    /// Cannot write an output file or send to a device (exit 6).
    #[error("{path}: {msg}")]
    Output { path: String, msg: String },
}

impl LightError {
    /// The process exit code, from the one table in [`crate::error::exit`].
    pub fn exit_code(&self) -> i32 {
        match self {
            LightError::Usage(_) => exit::USAGE,
            LightError::Input { .. } => exit::INPUT,
            LightError::Shader(_) => exit::SHADER,
            LightError::Output { .. } => exit::OUTPUT,
        }
    }
}

/// A preview image size in pixels, `WxH` on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Size(pub usize, pub usize);

impl std::fmt::Display for Size {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}", self.0, self.1)
    }
}

/// What a preview renders unless told otherwise (`--frames`, `--size`, `--view`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewOptions {
    /// Frames of a preview, or evaluated in batch mode.
    pub frames: usize,
    pub size: Size,
    pub view: View,
}

impl Default for PreviewOptions {
    fn default() -> Self {
        PreviewOptions {
            frames: 60,
            size: Size(400, 400),
            view: View::Iso,
        }
    }
}

fn parse_size(s: &str) -> Result<Size, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size must be WxH, got {s:?}"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (8..=4096).contains(n))
            .ok_or_else(|| format!("size components must be 8..4096, got {s:?}"))
    };
    Ok(Size(p(w)?, p(h)?))
}

fn parse_unit(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("not a number: {s:?}"))?;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("must be in 0..1, got {v}"))
    }
}

fn parse_pos(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("not a number: {s:?}"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be > 0, got {s}"))
    }
}

fn parse_nonneg(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("not a number: {s:?}"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("must be >= 0, got {s}"))
    }
}

/// Command line of `pcbend light` (the `light` subcommand of `pcbend`; [`run_cli`] parses it
/// alone). Defaults come from [`LiveOptions`], [`PreviewOptions`] and [`output::DEFAULT_BAUD`].
#[derive(Debug, clap::Args)]
#[command(
    about = "Run a Lua light shader on an LED map: preview (GIF), stream (DDP/Adalight), export maps",
    after_help = "Modes: --preview writes a GIF; --ddp/--serial/--serve/--duration run live (the \
                  shader reloads on save; --serve shows it in the browser); --frames N alone \
                  evaluates N frames (batch). Exports can be combined with any mode; the shader \
                  may be omitted when only exporting."
)]
pub struct LightArgs {
    /// LED map written by pcbend (`<board>.leds.json`), or an assembly of several
    /// (`pcbend assemble`, format pcbend-assembly-1).
    pub map: PathBuf,
    /// Lua shader defining `function shade(led, t) return r, g, b end`.
    pub shader: Option<PathBuf>,
    /// Write an animated GIF preview.
    #[arg(long, value_name = "OUT.gif")]
    pub preview: Option<PathBuf>,
    /// Frames to render (preview) or evaluate (batch).
    #[arg(
        long,
        value_name = "N",
        help = format!(
            "Frames to render (preview) or evaluate (batch). Default {}",
            PreviewOptions::default().frames
        )
    )]
    pub frames: Option<usize>,
    /// Preview exactly one loop of S seconds (frames from --fps; the last frame wraps onto the
    /// first); shaders see it as the global `period`.
    #[arg(long, value_name = "S", value_parser = parse_pos, conflicts_with = "frames")]
    pub period: Option<f64>,
    /// Frames per second (preview timing and live rate).
    #[arg(long, default_value_t = LiveOptions::default().fps, value_parser = parse_pos)]
    pub fps: f64,
    /// Preview size WxH.
    #[arg(long, default_value_t = PreviewOptions::default().size, value_parser = parse_size)]
    pub size: Size,
    /// Preview camera: front|back|left|right|top|bottom|iso (also the WLED export projection).
    #[arg(long, default_value_t = PreviewOptions::default().view)]
    pub view: View,
    /// Stream DDP to HOST[:PORT]; repeatable (see `routes`).
    #[arg(
        long,
        value_name = "[WHICH=]HOST[:PORT]",
        help = format!(
            "Stream DDP to HOST[:PORT] (default port {}). Repeat for several destinations: one per \
             channel of an assembly, or WHICH=HOST with WHICH = A-B (LEDs A..B) or chN (channel N); \
             each gets its LEDs with offsets from 0",
            output::DDP_PORT
        )
    )]
    pub ddp: Vec<String>,
    /// Stream Adalight frames to a serial port.
    #[arg(long, value_name = "PORT")]
    pub serial: Option<String>,
    /// Before streaming to --serial, wait up to S seconds for the sketch's "Ada" greeting.
    #[arg(long, value_name = "S", value_parser = parse_pos, requires = "serial")]
    pub wait_ada: Option<f64>,
    /// Serve a live 3D preview in the browser at ADDR:PORT (or PORT).
    #[arg(
        long,
        value_name = "ADDR:PORT",
        num_args = 0..=1,
        default_missing_value = serve::DEFAULT_ADDR,
        value_parser = serve::parse_addr,
        help = format!(
            "Serve a live 3D preview of the object in the browser (default {}; port 0 picks \
             a free one; the URL is printed). Runs with --ddp/--serial at the same time",
            serve::DEFAULT_ADDR
        )
    )]
    pub serve: Option<std::net::SocketAddr>,
    /// Serial baud rate.
    #[arg(long, default_value_t = output::DEFAULT_BAUD)]
    pub baud: u32,
    /// Global brightness 0..1.
    #[arg(long, default_value_t = LiveOptions::default().brightness, value_parser = parse_unit)]
    pub brightness: f64,
    /// Scale frames down to stay under this current (A), counting each LED's channel currents
    /// from the map (20 mA per channel if it has none). Default: the board's limit from the
    /// map's power budget.
    #[arg(long, value_name = "A", value_parser = parse_nonneg)]
    pub max_current: Option<f64>,
    /// Allow a --max-current above the board's limit.
    #[arg(long)]
    pub over_limit: bool,
    /// Give the shader every Lua library (files, processes, modules): only for shaders you
    /// trust. By default shaders run sandboxed.
    #[arg(long)]
    pub unsafe_lua: bool,
    /// Live run time in seconds (0 = until interrupted).
    #[arg(long, value_name = "S", value_parser = parse_nonneg)]
    pub duration: Option<f64>,
    /// Write the Pixelblaze map (JSON array of [x,y,z], mm, chain order).
    #[arg(long, value_name = "FILE")]
    pub export_pixelblaze: Option<PathBuf>,
    /// Write a CSV of LED positions and normals.
    #[arg(long, value_name = "FILE")]
    pub export_csv: Option<PathBuf>,
    /// Write a WLED 2D ledmap.json (projection along --view); a map on several controller
    /// outputs (`pcbend --outputs`, an assembly) also gets FILE-buses.json, the bus table
    /// (start and length per output) of WLED's cfg.json, GPIOs left to fill in.
    #[arg(long, value_name = "FILE")]
    pub export_wled: Option<PathBuf>,
    /// Write an xLights 3D custom model (.xmodel; node numbers in chain order).
    #[arg(long, value_name = "FILE.xmodel")]
    pub export_xlights: Option<PathBuf>,
}

/// `pcbend light` parsed on its own (what [`run_cli`] reads).
#[derive(Debug, Parser)]
#[command(name = "pcbend light", bin_name = "pcbend light")]
struct Standalone {
    #[command(flatten)]
    args: LightArgs,
}

/// `pcbend light` from its own argument list; `args[0]` is "light". Returns the exit code
/// ([`crate::error::exit`]): OK, USAGE, INPUT (unreadable map/shader), OUTPUT (write or send
/// error), SHADER (shader error in batch/preview mode).
pub fn run_cli(args: Vec<OsString>) -> i32 {
    match Standalone::try_parse_from(args) {
        Ok(a) => run_args(&a.args),
        Err(e) => exit::of_clap(&e),
    }
}

/// Runs `pcbend light` on parsed arguments, printing any error; returns the exit code.
pub fn run_args(args: &LightArgs) -> i32 {
    match run(args) {
        Ok(()) => exit::OK,
        Err(e) => {
            eprintln!("pcbend light: {e}");
            e.exit_code()
        }
    }
}

/// The name exports give the object: the map's file name without `.leds.json`.
fn map_name(map_path: &Path) -> String {
    map_path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("pcbend")
        .trim_end_matches(".json")
        .trim_end_matches(".leds")
        .to_string()
}

fn write_file(path: &Path, data: &[u8]) -> Result<(), LightError> {
    crate::output::write_one(path, data.to_vec()).map_err(|e| LightError::Output {
        path: path.display().to_string(),
        msg: e.to_string(),
    })
}

/// Evaluates `n` frames at `t = k / fps` (strict: the first error aborts).
pub fn eval_frames(
    shader: &mut Shader,
    n: usize,
    fps: f64,
) -> Result<Vec<Vec<[f32; 3]>>, LightError> {
    eval_at(shader, (0..n).map(|k| k as f64 / fps))
}

/// Evaluates the frames of a preview at their [`PreviewTiming::time`]s.
pub fn eval_timed(
    shader: &mut Shader,
    timing: &PreviewTiming,
) -> Result<Vec<Vec<[f32; 3]>>, LightError> {
    eval_at(shader, (0..timing.frames).map(|k| timing.time(k)))
}

fn eval_at(
    shader: &mut Shader,
    times: impl Iterator<Item = f64>,
) -> Result<Vec<Vec<[f32; 3]>>, LightError> {
    times
        .map(|t| {
            let mut c = Vec::new();
            shader.eval(t, &mut c)?;
            Ok(c)
        })
        .collect()
}

/// Renders a preview GIF into memory: `frames` frames at `t = k / fps`.
pub fn preview_gif(
    map: &LedMap,
    shader: &mut Shader,
    frames: usize,
    fps: f64,
    size: (usize, usize),
    view: View,
) -> Result<Vec<u8>, LightError> {
    preview_gif_timed(map, shader, &PreviewTiming::frames(frames, fps), size, view)
}

/// Renders a preview GIF into memory with the given timing (e.g. one seamless period).
pub fn preview_gif_timed(
    map: &LedMap,
    shader: &mut Shader,
    timing: &PreviewTiming,
    size: (usize, usize),
    view: View,
) -> Result<Vec<u8>, LightError> {
    let colors = eval_timed(shader, timing)?;
    let preview = Preview::new(map, view, size.0, size.1);
    let mut out = Vec::new();
    write_gif(&mut out, &preview, &colors, timing.fps_asked).map_err(|e| LightError::Output {
        path: "<gif>".into(),
        msg: e.to_string(),
    })?;
    Ok(out)
}

/// Options of the live loop.
#[derive(Debug, Clone)]
pub struct LiveOptions {
    pub fps: f64,
    /// Seconds; 0 = until interrupted.
    pub duration: f64,
    pub brightness: f64,
    pub max_current: Option<f64>,
    /// Each LED's channel currents at full brightness (A), for the current limit; empty: the
    /// default 20 mA per channel.
    pub channel_amps: Vec<[f64; 3]>,
    /// Limits of ranges of LEDs besides `max_current` (A): each board of an assembly under
    /// its own power budget.
    pub part_limits: Vec<(std::ops::Range<usize>, f64)>,
}

impl Default for LiveOptions {
    fn default() -> Self {
        LiveOptions {
            fps: 30.0,
            duration: 0.0,
            brightness: 1.0,
            max_current: None,
            channel_amps: Vec::new(),
            part_limits: Vec::new(),
        }
    }
}

/// The current limit a run uses: the user's `--max-current`, else the board's own limit from
/// the map's power budget. A value above the board's limit needs `--over-limit`: the copper
/// and the connector were rated for the limit, not for more.
pub fn current_limit(
    asked: Option<f64>,
    board: Option<f64>,
    over_limit: bool,
) -> Result<Option<f64>, LightError> {
    match (asked, board) {
        (Some(a), Some(b)) if a > b && !over_limit => Err(LightError::Usage(format!(
            "--max-current {a} A is above this board's limit of {b} A (its power budget: connector pin, hinge tracks, voltage drop); pass --over-limit to allow it"
        ))),
        (Some(a), _) => Ok(Some(a)),
        (None, b) => Ok(b),
    }
}

/// Each board's own limit when the map is an assembly of several (each board has its own
/// feed and connector, so the sum alone would let one board draw the others' share); none
/// with `--over-limit`, where the user takes the boards' ratings on themselves.
pub fn part_limits(map: &LedMap, over_limit: bool) -> Vec<(std::ops::Range<usize>, f64)> {
    if over_limit || map.parts.len() < 2 {
        return Vec::new();
    }
    (map.parts.iter())
        .filter_map(|p| p.limit_a.map(|l| (p.leds.clone(), l)))
        .collect()
}

/// Set by Ctrl-C (SIGINT) while the live loop runs.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Catches Ctrl-C so the live loop can turn the LEDs off before it exits (a process killed
/// mid-stream leaves the LEDs showing its last frame). Installing twice is harmless.
fn catch_interrupt() {
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst));
}

/// Runs the live loop: each frame polls the shader file for changes (reloading it; errors are
/// printed with file:line and the last good shader keeps running), evaluates it, and sends it to
/// every sink at a steady rate (sleeping to the next frame deadline). Ctrl-C ends it after one
/// black frame to every sink. Returns the frame count.
pub fn run_live(
    shader: &mut Shader,
    sinks: &mut [(String, Box<dyn FrameSink>)],
    opts: &LiveOptions,
) -> Result<u64, LightError> {
    let period = Duration::from_secs_f64(1.0 / opts.fps);
    let start = Instant::now();
    let mut next = start;
    let mut colors = Vec::new();
    let mut last_msg: Option<String> = None;
    let mut frames = 0u64;
    catch_interrupt();
    loop {
        let now = Instant::now();
        if INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst) {
            let black = vec![0u8; 3 * colors.len().max(shader.len())];
            for (name, sink) in sinks.iter_mut() {
                sink.send(&black).map_err(|e| LightError::Output {
                    path: name.clone(),
                    msg: e.to_string(),
                })?;
            }
            eprintln!("pcbend light: interrupted; sent a black frame");
            break;
        }
        if opts.duration > 0.0 && (now - start).as_secs_f64() >= opts.duration {
            break;
        }
        if let Some(r) = shader.poll_reload() {
            let note = match r {
                Ok(()) => {
                    eprintln!("pcbend light: shader reloaded");
                    LiveNote::Reloaded
                }
                Err(e) => {
                    let m = format!("{e} (keeping the last good shader)");
                    eprintln!("pcbend light: {m}");
                    LiveNote::Error(m)
                }
            };
            sinks.iter_mut().for_each(|(_, s)| s.note(&note));
            last_msg = None;
        }
        let t = (now - start).as_secs_f64();
        let msg = shader.eval_live(t, &mut colors);
        if msg != last_msg {
            let note = match &msg {
                Some(m) => {
                    eprintln!("pcbend light: {m}");
                    LiveNote::Error(m.clone())
                }
                None => LiveNote::Cleared,
            };
            sinks.iter_mut().for_each(|(_, s)| s.note(&note));
        }
        last_msg = msg;
        let mut limits = opts.part_limits.clone();
        if let Some(m) = opts.max_current {
            limits.push((0..colors.len(), m));
        }
        let rgb = output::encode_rgb_limited(&colors, opts.brightness, &limits, &opts.channel_amps);
        for (name, sink) in sinks.iter_mut() {
            sink.send(&rgb).map_err(|e| LightError::Output {
                path: name.clone(),
                msg: e.to_string(),
            })?;
        }
        frames += 1;
        next += period;
        let now = Instant::now();
        if next > now {
            std::thread::sleep(next - now);
        } else if now - next > period {
            next = now; // fell behind: don't burst to catch up
        }
    }
    Ok(frames)
}

fn run(a: &LightArgs) -> Result<(), LightError> {
    let map = LedMap::load(&a.map)?;
    if let Some(p) = &a.export_pixelblaze {
        write_file(p, pixelblaze_json(&map).as_bytes())?;
    }
    if let Some(p) = &a.export_csv {
        write_file(p, csv(&map).as_bytes())?;
    }
    if let Some(p) = &a.export_wled {
        write_file(p, wled_ledmap(&map, a.view, &map_name(&a.map)).as_bytes())?;
        // a map on several outputs also gets WLED's bus table, FILE-buses.json beside it
        if map.parts.len() > 1 {
            let buses = export::wled_buses(&map).ok_or_else(|| {
                LightError::Usage(
                    "--export-wled: a channel's LEDs are not one stretch of the sequence, so no WLED bus table fits; list the assembly's parts channel by channel".into(),
                )
            })?;
            let stem = p
                .file_stem()
                .map_or("wled".into(), |s| s.to_string_lossy().into_owned());
            write_file(
                &p.with_file_name(format!("{stem}-buses.json")),
                buses.as_bytes(),
            )?;
        }
    }
    if let Some(p) = &a.export_xlights {
        xlights::write_xmodel(&map, &map_name(&a.map), p)?;
    }
    let exporting = a.export_pixelblaze.is_some()
        || a.export_csv.is_some()
        || a.export_wled.is_some()
        || a.export_xlights.is_some();
    let live = !a.ddp.is_empty() || a.serial.is_some() || a.serve.is_some() || a.duration.is_some();
    let Some(shader_path) = &a.shader else {
        if exporting && !live && a.preview.is_none() && a.frames.is_none() {
            return Ok(());
        }
        return Err(LightError::Usage(
            "a SHADER.lua is required (except when only exporting maps); see --help".into(),
        ));
    };
    if a.unsafe_lua {
        eprintln!(
            "pcbend light: warning: --unsafe-lua: the shader may read and write files and run programs"
        );
    }
    let mut shader =
        Shader::with_options(&map, std::rc::Rc::new(Geodesic::new(&map)), a.unsafe_lua)?;
    shader.set_period(a.period)?;
    if !shader_path.is_file() {
        return Err(LightError::Input {
            path: shader_path.display().to_string(),
            msg: "cannot read shader file".into(),
        });
    }
    match shader.load_file(shader_path) {
        Ok(()) => {}
        Err(e @ LightError::Shader(_)) if live && a.preview.is_none() => {
            eprintln!("pcbend light: {e} (waiting for a fix)");
        }
        Err(e) => return Err(e),
    }
    let timing = match a.period {
        Some(period) => PreviewTiming::period(period, a.fps),
        None => PreviewTiming::frames(a.frames.unwrap_or(PreviewOptions::default().frames), a.fps),
    };
    if let Some(p) = &a.preview {
        let size = (a.size.0, a.size.1);
        let gif = preview_gif_timed(&map, &mut shader, &timing, size, a.view)?;
        write_file(p, &gif)?;
        if let Some(note) = timing.note() {
            eprintln!("pcbend light: {note}");
        }
        eprintln!(
            "pcbend light: {}",
            timing.summary(&p.display().to_string(), gif.len(), size)
        );
    }
    if live {
        // refuse an over-limit current before any device is opened
        let max_current = current_limit(a.max_current, map.limit_a, a.over_limit)?;
        let mut sinks: Vec<(String, Box<dyn FrameSink>)> = Vec::new();
        let (routes, warnings) = routes::plan(&a.ddp, &map).map_err(LightError::Usage)?;
        for w in warnings {
            eprintln!("pcbend light: warning: {w}");
        }
        for r in &routes {
            let s = routes::RoutedDdp::connect(r).map_err(|e| LightError::Output {
                path: format!("ddp://{}", r.host),
                msg: e.to_string(),
            })?;
            sinks.push((format!("ddp://{}", s.target()), Box::new(s)));
        }
        if let Some(port) = &a.serial {
            let mut s = AdalightSender::open(port, a.baud).map_err(|e| LightError::Output {
                path: port.clone(),
                msg: e.to_string(),
            })?;
            if let Some(secs) = a.wait_ada {
                output::wait_ada(&mut s, port, secs, a.baud)?;
            }
            sinks.push((port.clone(), Box::new(s)));
        }
        if let Some(addr) = a.serve {
            let name = a.map.file_name().map(|n| n.to_string_lossy());
            let s =
                ServeSink::start(addr, &map, name.as_deref().unwrap_or("pcbend")).map_err(|e| {
                    LightError::Output {
                        path: format!("http://{addr}/"),
                        msg: e.to_string(),
                    }
                })?;
            eprintln!("pcbend light: live preview at {} (Ctrl-C to stop)", s.url());
            sinks.push((s.url(), Box::new(s)));
        }
        let opts = LiveOptions {
            fps: a.fps,
            duration: a.duration.unwrap_or(LiveOptions::default().duration),
            brightness: a.brightness,
            max_current,
            channel_amps: map.channel_amps(),
            part_limits: part_limits(&map, a.over_limit),
        };
        run_live(&mut shader, &mut sinks, &opts)?;
    } else if a.preview.is_none() && (a.frames.is_some() || a.period.is_some() || !exporting) {
        let t0 = Instant::now();
        let n = match a.period {
            Some(_) => eval_timed(&mut shader, &timing)?.len(),
            None => {
                let n = a.frames.unwrap_or(PreviewOptions::default().frames);
                eval_frames(&mut shader, n, a.fps)?.len()
            }
        };
        let dt = t0.elapsed().as_secs_f64();
        eprintln!(
            "pcbend light: evaluated {n} frames of {} LEDs in {:.1} ms ({:.3} ms/frame)",
            map.len(),
            dt * 1e3,
            dt * 1e3 / n.max(1) as f64
        );
    }
    Ok(())
}
