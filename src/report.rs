//! The run report: what `--report FILE` writes as JSON and the terminal summary shows.
//! Key names are a public interface (scripts read them): only ever add keys.

use serde::Serialize;

use crate::foldback::FoldbackReport;
use crate::kicad::cli::DrcSummary;
use crate::unfold::UnfoldStats;

#[derive(Clone, Debug, Default, Serialize)]
pub struct Hinges {
    pub full: usize,
    pub half: usize,
}

/// LED counts as in the paper's Table 2: the most ever placed, and the final count.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Leds {
    pub max: usize,
    #[serde(rename = "final")]
    pub r#final: usize,
}

/// Faces sent back to the placer, by who rejected them.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Failures {
    pub router: usize,
    pub verifier: usize,
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct Seconds {
    pub total: f64,
    pub load: f64,
    pub unfold: f64,
    pub foldback: f64,
    pub circuit: f64,
    /// CPU seconds summed over faces (they run in parallel).
    pub placer: f64,
    pub router: f64,
    pub verifier: f64,
    pub support: f64,
    /// The light diffuser (`--diffuser`).
    pub diffuser: f64,
    /// Zone fills (part of `write`).
    pub fill: f64,
    pub write: f64,
    pub drc: f64,
    pub fab: f64,
    /// The connectivity check of every board built.
    pub connectivity: f64,
}

/// The connectivity check of every board built (the combined board, each patch board, the
/// panel): every net of each in one piece of copper, fills included, counted as KiCad
/// counts it. A board that fails stops the run (exit 1) before anything is written, so a
/// report only ever holds a passed check.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ConnectivityReport {
    /// Boards checked.
    pub boards: usize,
    /// Nets with two or more items, summed over the boards.
    pub nets: usize,
    /// Pads, vias, track segments and fill polygons, summed over the boards.
    pub items: usize,
}

/// One connector pocket of the support and where its cable goes.
#[derive(Clone, Debug, Serialize)]
pub struct PocketSummary {
    pub face: usize,
    pub channel: crate::support::Channel,
    /// Depth of a blind pocket, mm (None when it goes through).
    pub depth: Option<f64>,
}

/// The support solid: its size, its shell, its engraved face numbers and pockets.
#[derive(Clone, Debug, Default, Serialize)]
pub struct SupportSummary {
    pub triangles: usize,
    pub volume_mm3: f64,
    /// Wall of a hollow closed support, mm (None: solid, or an open surface's shell).
    pub shell: Option<f64>,
    /// Faces with their number engraved.
    pub labels: usize,
    pub pockets: Vec<PocketSummary>,
    /// The build volume the support was cut for (`--max-print`).
    pub max_print: Option<crate::support::PrintVolume>,
    /// The printable parts (`--max-print`), by number: each file holds one, in its pose.
    pub parts: Vec<PrintedPart>,
    /// Where two parts meet: their pins and engraved numbers.
    pub joints: Vec<crate::support::Joint>,
}

/// One printable part of a support cut to fit a printer, or of a diffuser (one per patch),
/// with `--max-print`.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct PrintedPart {
    pub file: String,
    pub triangles: usize,
    /// As printed (pin holes and numbers cut), mm³.
    pub volume_mm3: f64,
    /// Before its pin holes and numbers: the parts' sum is the support's `volume_mm3`.
    pub solid_mm3: f64,
    /// Its box in the print pose (x, y on the bed; z up), mm.
    pub size_mm: [f64; 3],
    pub orientation: Option<crate::support::Orientation>,
    /// The rigid motion from the model's coordinates to the file's: rows `[a, b, c, t]`, a
    /// point `p` of the model lands at `(a·p + t₀, b·p + t₁, c·p + t₂)` (mm).
    pub transform: [[f64; 4]; 3],
    /// The parts it joins.
    pub joins: Vec<usize>,
    /// Pin holes cut into it.
    pub pins: usize,
}

/// What a run measured, as `--report` writes it. New keys are added over time, so the
/// struct cannot be built or matched exhaustively outside pcbend.
#[derive(Clone, Debug, Default, Serialize)]
#[non_exhaustive]
pub struct Report {
    pub input: String,
    pub faces: usize,
    pub patches: usize,
    pub hinges: Hinges,
    pub heuristic: String,
    /// The design rules every stage used (`--rules`).
    pub rules: crate::rules::DesignRules,
    /// Uniform scale applied to the input (the --scale value times any --auto-scale factor).
    pub scale: f64,
    pub auto_scale: Option<f64>,
    pub closed: bool,
    /// Extra trims of the overlap shrink fix: total edges and largest, mm.
    pub shrunk_edges: usize,
    pub max_shrink_mm: f64,
    pub unfold: UnfoldStats,
    pub foldback: Option<FoldbackReport>,
    /// The power budget: full white, the limit and what sets it, drop, fps.
    pub power: Option<crate::power::PowerReport>,
    /// The folded boards as slabs of the board's thickness: none collide.
    pub slabs: Option<crate::slabs::SlabReport>,
    /// Every file the run wrote (was `outputs` before `--outputs` gave that word to the
    /// controller outputs).
    pub files: Vec<String>,
    pub drc: Option<DrcSummary>,
    /// Our own connectivity check of the boards built (see [`ConnectivityReport`]).
    pub connectivity: Option<ConnectivityReport>,
    /// One board per patch when there are several (`NAME-pK.kicad_pcb`), in chain order.
    pub patch_boards: Vec<PatchBoardReport>,
    /// The controller outputs (`--outputs`; one per patch board without it), in chain order.
    pub outputs: Vec<OutputReport>,
    /// The cables that make the patches' chains one: `J1 DOUT -> J2 DIN`, …
    pub wiring: Vec<String>,
    /// The support STL: size and what was built into it (with --support).
    pub support: Option<SupportSummary>,
    /// The fab panel (with --panel).
    pub panel: Option<PanelReport>,
    pub leds: Option<Leds>,
    pub failures: Option<Failures>,
    /// The light diffuser (`--diffuser`): parts, housings, triangles, print estimate.
    pub diffuser: Option<crate::diffuser::DiffuserReport>,
    pub warnings: Vec<String>,
    pub seconds: Seconds,
}

/// One controller output: a stretch of the chain with its own header.
#[derive(Clone, Debug, Default, Serialize)]
pub struct OutputReport {
    /// 0-based, as the LED map's and the assembly file's `channel` count outputs (header
    /// `J<channel+1>`).
    pub channel: usize,
    pub connector: String,
    /// 1-based patch board the header is on.
    pub patch: usize,
    pub face: usize,
    pub first_led: Option<usize>,
    pub last_led: Option<usize>,
    pub leds: usize,
    /// Its LEDs at full white, A.
    pub full_white_a: f64,
    /// Its share of the object's limit, A.
    pub limit_a: f64,
    /// What its header's VCC (or GND) pin carries at full white of the whole object, A.
    pub feed_a: Option<f64>,
    /// Highest frame rate of its chain, Hz.
    pub fps_max: f64,
}

/// One patch's own board.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PatchBoardReport {
    /// 1-based, as in the file name.
    pub patch: usize,
    pub file: String,
    /// Outline bounding box, mm.
    pub width_mm: f64,
    pub height_mm: f64,
    pub connector: String,
    /// Chain indices (0-based, as in the LED map) of its first and last LED; None without LEDs.
    pub first_led: Option<usize>,
    pub last_led: Option<usize>,
    pub leds: usize,
    pub drc: Option<DrcSummary>,
}

/// The fab panel `NAME-panel.kicad_pcb`: its size and what it holds.
#[derive(Clone, Debug, Default, Serialize)]
pub struct PanelReport {
    pub file: String,
    /// Outer frame, mm.
    pub width_mm: f64,
    pub height_mm: f64,
    pub boards: usize,
    pub tabs: usize,
    pub mouse_bites: usize,
    pub fiducials: usize,
    pub tooling_holes: usize,
    pub drc: Option<DrcSummary>,
}

impl Report {
    /// The human summary printed at the end of a run.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{}: {} faces → {} patch{}, hinges {} full / {} half",
            self.input,
            self.faces,
            self.patches,
            if self.patches == 1 { "" } else { "es" },
            self.hinges.full,
            self.hinges.half
        );
        if let Some(a) = self.auto_scale {
            s += &format!(", auto-scaled ×{a:.2}");
        }
        if let Some(f) = &self.foldback {
            s += &format!(
                "\n  fold-back: ok (vertex error {:.1e} mm, smallest gap {:.2} mm)",
                f.max_vertex_error, f.min_gap
            );
        }
        if let Some(l) = &self.leds {
            let f = self.failures.clone().unwrap_or_default();
            s += &format!(
                "\n  LEDs: {} placed ({} at most, {} lost), failures: router {} / verifier {}",
                l.r#final,
                l.max,
                l.max.saturating_sub(l.r#final),
                f.router,
                f.verifier
            );
        }
        if let Some(p) = &self.power {
            s += &format!(
                "\n  power: full white {:.2} A, limit {:.2} A ({}), worst drop {:.2} V, worst hinge {:.2} A, up to {:.0} fps",
                p.full_white_a, p.limit_a, p.limited_by, p.worst_drop_v, p.worst_hinge_a, p.fps_max
            );
        }
        if self.outputs.len() > self.patch_boards.len().max(1) {
            let most = (self.outputs.iter())
                .filter_map(|o| o.feed_a)
                .fold(0.0, f64::max);
            s += &format!(
                "\n  outputs: {} headers (J1-J{}), {}-{} LEDs each, feeds up to {:.2} A at full white",
                self.outputs.len(),
                self.outputs.len(),
                self.outputs.iter().map(|o| o.leds).min().unwrap_or(0),
                self.outputs.iter().map(|o| o.leds).max().unwrap_or(0),
                most
            );
        }
        if let Some(sp) = &self.support {
            s += &format!(
                "\n  support: {} triangles, {:.1} cm³{}, {} face numbers engraved",
                sp.triangles,
                sp.volume_mm3 / 1000.0,
                sp.shell
                    .map(|w| format!(" (hollow, {w} mm wall)"))
                    .unwrap_or_default(),
                sp.labels
            );
            for p in &sp.pockets {
                let way = match p.channel {
                    crate::support::Channel::Back => "cable out the back".to_string(),
                    crate::support::Channel::Through { exit_face } => {
                        format!("cable through to face {exit_face}")
                    }
                    crate::support::Channel::Hollow { exit_face: Some(f) } => {
                        format!("cable through the hollow to face {f}")
                    }
                    crate::support::Channel::Hollow { exit_face: None } => {
                        "cable into the hollow".to_string()
                    }
                    crate::support::Channel::Blind => "blind".to_string(),
                };
                s += &format!("; connector pocket on face {} ({way})", p.face);
            }
            if let Some(vol) = &sp.max_print {
                let pinned = sp.joints.iter().filter(|j| j.pins > 0).count();
                s += &format!(
                    "\n  printed parts: {} for {vol} mm ({} joint{}, {pinned} pinned)",
                    sp.parts.len(),
                    sp.joints.len(),
                    if sp.joints.len() == 1 { "" } else { "s" },
                );
            }
        }
        if let Some(d) = &self.diffuser {
            s += &format!(
                "\n  diffuser: {} part{}, {} housings, {} triangles, {:.1} cm³ (about {:.0} min to print)",
                d.parts,
                if d.parts == 1 { "" } else { "s" },
                d.housings,
                d.triangles,
                d.volume_mm3 / 1000.0,
                d.print_minutes
            );
        }
        if let Some(c) = &self.connectivity {
            s += &format!(
                "\n  connectivity: every net in one piece ({} nets on {} board{})",
                c.nets,
                c.boards,
                if c.boards == 1 { "" } else { "s" }
            );
        }
        if let Some(d) = &self.drc {
            let over = match d.boards.len() {
                1 => String::new(),
                n => format!(" over {n} boards"),
            };
            s += &format!(
                "\n  DRC: {} violations, {} unconnected{over} ({:.1} s)",
                d.violations, d.unconnected, d.seconds
            );
        }
        for b in &self.patch_boards {
            s += &format!(
                "\n  patch {} ({}): {:.1} x {:.1} mm, {} LEDs, connector {}",
                b.patch, b.file, b.width_mm, b.height_mm, b.leds, b.connector
            );
            if let Some(d) = &b.drc {
                s += &format!(", DRC {} / {}", d.violations, d.unconnected);
            }
        }
        if !self.wiring.is_empty() {
            s += &format!("\n  wiring: {}", self.wiring.join(", "));
        }
        if let Some(p) = &self.panel {
            s += &format!(
                "\n  panel ({}): {:.1} x {:.1} mm, {} boards, {} tabs, {} mouse bites, {} fiducials, {} tooling holes",
                p.file,
                p.width_mm,
                p.height_mm,
                p.boards,
                p.tabs,
                p.mouse_bites,
                p.fiducials,
                p.tooling_holes
            );
            if let Some(d) = &p.drc {
                s += &format!(", DRC {} / {}", d.violations, d.unconnected);
            }
        }
        for w in &self.warnings {
            s += &format!("\n  warning: {w}");
        }
        for o in &self.files {
            s += &format!("\n  wrote {o}");
        }
        s += &format!("\n  time {:.3} s", self.seconds.total);
        s
    }
}
