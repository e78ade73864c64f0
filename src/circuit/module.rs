//! LED modules as data: a small rectangle holding an addressable LED and its decoupling
//! capacitor (or the board connector), with the vias where the chain's data traces and the
//! ground plane attach, and the module's internal F.Cu tracks.
//!
//! # File format (JSON)
//!
//! Built-ins: `small` (SK6805-EC15 + 0603), `big` (WS2812B 5050 + 0603), `connector`
//! (1×4 pin header); see `templates/module-*.json` and `templates/connector.json`. A user file
//! has the same shape:
//!
//! ```json
//! {
//!   "name": "small",
//!   "description": "free text",
//!   "size": [5.11, 3.46],
//!   "din": [4.31, 2.825], "dout": [0.655, 2.825], "gnd": [0.655, 0.63],
//!   "via": [0.8, 0.4],
//!   "io": "vias",
//!   "parts": [
//!     { "footprint": "LED_SK6805-EC15_1.5x1.5mm", "prefix": "D", "value": "SK6805-EC15",
//!       "lcsc": "C2890035", "at": [3.86, 1.35], "rotation": 180,
//!       "pinout": { "source": "datasheet / KiCad library it comes from",
//!                   "pins": { "1": "DIN", "2": "VDD", "3": "DOUT", "4": "GND" } } }
//!   ],
//!   "tracks": [ { "role": "DIN", "width": 0.2, "points": [[4.31, 1.8], [4.31, 2.825]] } ]
//! }
//! ```
//!
//! * Module frame: millimetres, origin at the module's **lower-left corner**, x along the
//!   length (`size[0]`), **y up** (`size[1]` is the width) — the sheet's orientation, not
//!   KiCad's.
//! * `din`, `dout`, `gnd`: via centres (`via` = [pad diameter, drill], default 0.8/0.4).
//!   `gnd` may be `null`. With `"io": "pads"` (the connector) no vias are made: `din`/`dout`
//!   must be the centres of the pads with roles `DIN`/`DOUT`.
//! * `parts`: `footprint` is a name from the embedded library (`crate::kicad::footprint`);
//!   `prefix` the reference prefix (`D`, `C`, `J`; the module index is appended, so prefixes
//!   must differ within a module); `value`, `lcsc` (LCSC part number, may be empty,
//!   written as the `LCSC` footprint property); `at` the footprint origin in the module frame;
//!   `rotation` degrees CCW in the module frame (added to the module's angle); `pads` maps pad
//!   numbers to roles `VCC`, `GND`, `DIN`, `DOUT` (pads not listed stay unconnected).
//!   `height` (optional): `{"mm": …, "source": …}`, how far the part's body rises above the
//!   board at its datasheet's largest tolerance; the diffuser's housings must clear the
//!   tallest part (`--diffuser` needs it on every part).
//!   An LED gives its `pinout` instead: the part's own pin functions (`DIN`, `DOUT`, `VDD`,
//!   `GND`) by pad number, with the `source` they come from (datasheet, KiCad library); the
//!   pad roles follow from it (`VDD` → `VCC`), so the pin map is written once, beside its
//!   source, and a test reads the written board back against it. Giving both is allowed only
//!   when they agree.
//! * `tracks`: internal F.Cu polylines, `role` as above, `width` (default 0.2).
//!
//! [`load`] and [`builtin`] validate: known footprints and pad numbers, valid roles, vias,
//! courtyards and tracks inside the outline, a DIN and a DOUT pad.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::board::{BomData, CopperLayer, PlacedFootprint, Track, Via};
use crate::geom::rotate as rot;
use crate::kicad::footprint;
use crate::path::{ArcPath, Step};
use crate::rules::DesignRules;

/// Net roles inside a module.
pub const ROLES: [&str; 4] = ["VCC", "GND", "DIN", "DOUT"];

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Io {
    /// `din`/`dout`/`gnd` are vias of the module (LED modules).
    #[default]
    Vias,
    /// `din`/`dout` are pad centres; no vias (the connector).
    Pads,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    pub footprint: String,
    pub prefix: String,
    pub value: String,
    #[serde(default)]
    pub lcsc: String,
    /// Footprint origin, module frame (mm, y up).
    pub at: [f64; 2],
    /// Degrees CCW, module frame.
    #[serde(default)]
    pub rotation: f64,
    /// Pad number → role (`VCC`, `GND`, `DIN`, `DOUT`); derived from `pinout` when given.
    #[serde(default)]
    pub pads: BTreeMap<String, String>,
    /// The part's pin functions, for parts that have them (LEDs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pinout: Option<Pinout>,
    /// Manufacturer and manufacturer part number: what PCBWay buys by.
    #[serde(default)]
    pub manufacturer: String,
    #[serde(default)]
    pub mpn: String,
    /// One line for the BOM's description column.
    #[serde(default)]
    pub description: String,
    /// Degrees JLCPCB's placement model of the part needs on top of KiCad's footprint angle
    /// (JLC orients parts as they sit on the reel, not as KiCad's library draws them).
    #[serde(default)]
    pub jlc_rotation: f64,
    /// A through-hole part the maker solders by hand: left out of the SMT assembly files.
    #[serde(default)]
    pub tht: bool,
    /// An LED's electrical data (what a power budget needs), with its source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub led: Option<LedData>,
    /// A connector's current rating per pin, with its source.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pin_rating: Option<PinRating>,
    /// How far a through-hole part's pins reach behind the board, with its source (the
    /// support's pocket under it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tail: Option<PinTail>,
    /// How far the part's body rises above the board, with its source: what a diffuser
    /// housing over it must clear ([`crate::diffuser`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<PartHeight>,
}

/// A part's height above the board (the body's top at the datasheet's largest tolerance), mm.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PartHeight {
    pub source: String,
    pub mm: f64,
}

/// An addressable LED's electrical figures from its datasheet.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LedData {
    /// Where the figures come from.
    pub source: String,
    /// Current of each colour channel (R, G, B) at full brightness, mA.
    pub channel_ma: [f64; 3],
    /// Supply range the part works in, V.
    pub vdd_min: f64,
    pub vdd_max: f64,
    /// Shortest data-low time that latches a frame, µs.
    pub reset_us: f64,
}

/// The pins of a through-hole part behind the board it sits on.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PinTail {
    pub source: String,
    /// Pin length below the part's body (which rests on the board's top), mm.
    pub below_body: f64,
    /// Solder on the tail's end, beyond the pin, mm.
    pub solder: f64,
}

impl PinTail {
    /// How far pins and solder reach behind a board `thickness` thick.
    pub fn behind_board(&self, thickness: f64) -> f64 {
        (self.below_body - thickness).max(0.0) + self.solder
    }
}

/// Current one contact of a connector may carry, A.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PinRating {
    pub source: String,
    pub amps: f64,
}

/// What a pin of an addressable LED does, as its datasheet names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Deserialize, Serialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum PinFunction {
    /// Data input.
    Din,
    /// Data output (to the next LED's DIN).
    Dout,
    /// Supply (the vcc plane).
    Vdd,
    /// Ground (WS2812B datasheets call it VSS).
    Gnd,
}

impl PinFunction {
    /// The module role (net) a pin of this function belongs on.
    pub fn role(self) -> &'static str {
        match self {
            PinFunction::Din => "DIN",
            PinFunction::Dout => "DOUT",
            PinFunction::Vdd => "VCC",
            PinFunction::Gnd => "GND",
        }
    }
}

/// A part's pin-function table with the document it was taken from.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Pinout {
    /// Where the table comes from: datasheet, KiCad library footprint.
    pub source: String,
    /// Pad number → function.
    pub pins: BTreeMap<String, PinFunction>,
}

impl Part {
    /// The assembly data of this part, as the fab files need it.
    pub fn bom(&self) -> BomData {
        BomData {
            manufacturer: self.manufacturer.clone(),
            mpn: self.mpn.clone(),
            description: self.description.clone(),
            lcsc: self.lcsc.clone(),
            jlc_rotation: self.jlc_rotation,
            tht: self.tht,
            board_only: false,
        }
    }

    /// Fills `pads` from `pinout`, or checks that the two agree when both are given.
    fn resolve_pads(&mut self) -> Result<(), String> {
        let Some(pinout) = &self.pinout else {
            return Ok(());
        };
        if pinout.source.trim().is_empty() {
            return Err(format!("{}: the pinout names no source", self.footprint));
        }
        let derived: BTreeMap<String, String> = pinout
            .pins
            .iter()
            .map(|(n, f)| (n.clone(), f.role().to_string()))
            .collect();
        if self.pads.is_empty() {
            self.pads = derived;
        } else if self.pads != derived {
            return Err(format!(
                "{}: pads {:?} disagree with the pinout {:?}",
                self.footprint, self.pads, pinout.pins
            ));
        }
        Ok(())
    }
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModTrack {
    pub role: String,
    #[serde(default = "default_width")]
    pub width: f64,
    pub points: Vec<[f64; 2]>,
}

fn default_width() -> f64 {
    DesignRules::default().trace_width
}

fn default_via() -> [f64; 2] {
    let r = DesignRules::default();
    [r.via_diameter, r.via_drill]
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Module {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Outline: length along local +x, width along local +y (mm).
    pub size: [f64; 2],
    pub din: [f64; 2],
    pub dout: [f64; 2],
    #[serde(default)]
    pub gnd: Option<[f64; 2]>,
    /// Via pad diameter and drill.
    #[serde(default = "default_via")]
    pub via: [f64; 2],
    #[serde(default)]
    pub io: Io,
    pub parts: Vec<Part>,
    #[serde(default)]
    pub tracks: Vec<ModTrack>,
}

/// Role → net name for one module instance.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Roles {
    pub vcc: String,
    pub gnd: String,
    pub din: String,
    pub dout: String,
}

impl Roles {
    pub fn net(&self, role: &str) -> &str {
        match role {
            "VCC" => &self.vcc,
            "GND" => &self.gnd,
            "DIN" => &self.din,
            "DOUT" => &self.dout,
            _ => "",
        }
    }
}

/// A placed module: board items plus the sheet positions of its attachment points.
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    pub footprints: Vec<PlacedFootprint>,
    pub tracks: Vec<Track>,
    pub vias: Vec<Via>,
    /// Sheet positions of the din/dout/gnd via centres (pad centres for the connector).
    pub din: DVec2,
    pub dout: DVec2,
    pub gnd: Option<DVec2>,
}

#[derive(Debug, thiserror::Error)]
pub enum ModuleError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Json {
        path: PathBuf,
        source: serde_json::Error,
    },
    #[error("module {name}: {msg}")]
    Invalid { name: String, msg: String },
}

const SMALL: &str = include_str!("../../templates/module-small.json");
const BIG: &str = include_str!("../../templates/module-big.json");
const CONNECTOR: &str = include_str!("../../templates/connector.json");

/// A built-in module: `"small"`, `"big"` or `"connector"`.
pub fn builtin(name: &str) -> Option<Module> {
    let text = match name {
        "small" => SMALL,
        "big" => BIG,
        "connector" => CONNECTOR,
        _ => return None,
    };
    Some(
        from_json(text, Path::new(name))
            .unwrap_or_else(|e| panic!("built-in module {name} is invalid: {e}")),
    )
}

/// Parses and validates a module from JSON text (`origin` names it in errors).
pub fn from_json(text: &str, origin: &Path) -> Result<Module, ModuleError> {
    let mut m: Module = serde_json::from_str(text).map_err(|source| ModuleError::Json {
        path: origin.to_path_buf(),
        source,
    })?;
    for p in &mut m.parts {
        p.resolve_pads().map_err(|msg| ModuleError::Invalid {
            name: m.name.clone(),
            msg,
        })?;
    }
    m.validate()?;
    Ok(m)
}

/// Reads and validates a module file.
pub fn load(path: &Path) -> Result<Module, ModuleError> {
    let text = std::fs::read_to_string(path).map_err(|source| ModuleError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    from_json(&text, path)
}

fn v2(p: [f64; 2]) -> DVec2 {
    DVec2::new(p[0], p[1])
}

fn norm_deg(a: f64) -> f64 {
    let mut a = a.rem_euclid(360.0);
    if a > 180.0 + 1e-9 {
        a -= 360.0;
    }
    if a.abs() < 1e-9 { 0.0 } else { a }
}

impl Module {
    pub fn size(&self) -> DVec2 {
        v2(self.size)
    }

    /// Module-frame point → sheet for a module centred at `centre`, rotated `angle_rad` CCW.
    pub fn to_sheet(&self, centre: DVec2, angle_rad: f64, q: [f64; 2]) -> DVec2 {
        centre + rot(v2(q) - self.size() / 2.0, angle_rad)
    }

    /// The part that emits the light: the first with LED data, else the first with a pinout.
    pub fn led_part(&self) -> Option<&Part> {
        (self.parts.iter().find(|p| p.led.is_some()))
            .or_else(|| self.parts.iter().find(|p| p.pinout.is_some()))
    }

    /// Sheet position of the LED's own centre for a module centred at `centre`, rotated
    /// `angle_rad`: where the light comes from (the module centre if no part is an LED).
    pub fn light_source(&self, centre: DVec2, angle_rad: f64) -> DVec2 {
        match self.led_part() {
            Some(p) => self.to_sheet(centre, angle_rad, p.at),
            None => centre,
        }
    }

    /// Radius of a circle about any pad centre that covers the pad: half the diagonal of a
    /// square of the largest pad side (the connector's square pin 1 sets it). Router and
    /// silkscreen keep clear of pads by it.
    pub fn pad_reach(&self) -> f64 {
        let side = (self.parts.iter())
            .filter_map(|p| footprint::get(&p.footprint))
            .flat_map(|fp| fp.pads.iter().map(|pad| pad.size.max_element()))
            .fold(0.0, f64::max);
        side / 2.0 * std::f64::consts::SQRT_2
    }

    /// Pad centres of every part in the module frame: (part index, pad number, role, position).
    pub fn pads(&self) -> Vec<(usize, String, String, DVec2)> {
        let mut out = Vec::new();
        for (i, p) in self.parts.iter().enumerate() {
            if let Some(fp) = footprint::get(&p.footprint) {
                for (num, pos) in footprint::pad_positions(fp, v2(p.at), p.rotation) {
                    let role = p.pads.get(&num).cloned().unwrap_or_default();
                    out.push((i, num, role, pos));
                }
            }
        }
        out
    }

    pub fn validate(&self) -> Result<(), ModuleError> {
        let bad = |msg: String| ModuleError::Invalid {
            name: self.name.clone(),
            msg,
        };
        let eps = 1e-6;
        let [w, h] = self.size;
        if self.name.is_empty() {
            return Err(bad("empty name".into()));
        }
        if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
            return Err(bad(format!("size {w} x {h} must be positive")));
        }
        let inside = |p: DVec2, margin: f64| {
            p.is_finite()
                && p.x >= margin - eps
                && p.y >= margin - eps
                && p.x <= w - margin + eps
                && p.y <= h - margin + eps
        };
        if self.io == Io::Vias {
            let [d, drill] = self.via;
            if !(drill > 0.0 && d > drill) {
                return Err(bad(format!("via {d}/{drill}: need diameter > drill > 0")));
            }
            let mut vias = vec![("din", self.din), ("dout", self.dout)];
            vias.extend(self.gnd.map(|g| ("gnd", g)));
            for (what, p) in vias {
                if !inside(v2(p), d / 2.0) {
                    return Err(bad(format!("{what} via {p:?} is not inside the outline")));
                }
            }
        }
        if self.parts.is_empty() {
            return Err(bad("no parts".into()));
        }
        let mut prefixes = std::collections::BTreeSet::new();
        for p in &self.parts {
            let Some(fp) = footprint::get(&p.footprint) else {
                return Err(bad(format!(
                    "footprint {} is not in the library (known: {})",
                    p.footprint,
                    footprint::library()
                        .iter()
                        .map(|f| f.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            if p.prefix.is_empty() || !p.prefix.chars().all(|c| c.is_ascii_uppercase()) {
                return Err(bad(format!(
                    "reference prefix {:?} must be capital letters",
                    p.prefix
                )));
            }
            if !prefixes.insert(p.prefix.clone()) {
                return Err(bad(format!("reference prefix {} used twice", p.prefix)));
            }
            if !(p.at[0].is_finite() && p.at[1].is_finite() && p.rotation.is_finite()) {
                return Err(bad(format!("{}: bad position", p.footprint)));
            }
            for (num, role) in &p.pads {
                if fp.pad(num).is_none() {
                    return Err(bad(format!("{} has no pad {num}", p.footprint)));
                }
                if !ROLES.contains(&role.as_str()) {
                    return Err(bad(format!(
                        "{} pad {num}: role {role:?} is not one of {ROLES:?}",
                        p.footprint
                    )));
                }
            }
            if let Some(h) = &p.height
                && !(h.mm.is_finite() && h.mm > 0.0 && h.mm < 100.0 && !h.source.trim().is_empty())
            {
                return Err(bad(format!(
                    "{}: height {} mm must be positive and name its source",
                    p.footprint, h.mm
                )));
            }
            if let Some((a, b)) = fp.courtyard() {
                for c in [a, DVec2::new(a.x, b.y), b, DVec2::new(b.x, a.y)] {
                    let q = footprint::local_to_sheet(c, v2(p.at), p.rotation);
                    if !inside(q, 0.0) {
                        return Err(bad(format!(
                            "{} courtyard corner {q} is outside the outline",
                            p.footprint
                        )));
                    }
                }
            }
        }
        let pads = self.pads();
        for role in ["DIN", "DOUT"] {
            if !pads.iter().any(|(_, _, r, _)| r == role) {
                return Err(bad(format!("no pad has role {role}")));
            }
        }
        if self.io == Io::Pads {
            for (role, at) in [("DIN", self.din), ("DOUT", self.dout)] {
                if !pads
                    .iter()
                    .any(|(_, _, r, p)| r == role && (*p - v2(at)).length() < 1e-6)
                {
                    return Err(bad(format!("{role} point {at:?} is not on a {role} pad")));
                }
            }
        }
        for t in &self.tracks {
            if !ROLES.contains(&t.role.as_str()) {
                return Err(bad(format!(
                    "track role {:?} is not one of {ROLES:?}",
                    t.role
                )));
            }
            if !(t.width > 0.0 && t.width.is_finite()) {
                return Err(bad(format!("track width {}", t.width)));
            }
            if t.points.len() < 2 {
                return Err(bad("a track needs two points".into()));
            }
            for p in &t.points {
                if !inside(v2(*p), t.width / 2.0) {
                    return Err(bad(format!("track point {p:?} is outside the outline")));
                }
            }
        }
        Ok(())
    }

    /// The smallest gap between copper of different nets inside one instance (pads, its
    /// tracks, its vias): the module's layout is fixed, so a rule set asking more clearance
    /// than this cannot be met by it ([`Module::check_rules`]).
    pub fn internal_clearance(&self) -> f64 {
        let roles = Roles {
            vcc: "VCC".into(),
            gnd: "GND".into(),
            din: "DIN".into(),
            dout: "DOUT".into(),
        };
        let inst = self.instantiate(DVec2::ZERO, 0.0, &roles, 1);
        let board = crate::board::Board {
            footprints: inst.footprints,
            tracks: inst.tracks,
            vias: inst.vias,
            ..crate::board::Board::default()
        };
        let pieces = crate::fill::knockout::copper_pieces(&board, 1e-4);
        let mut best = f64::INFINITY;
        for (i, a) in pieces.iter().enumerate() {
            for b in &pieces[i + 1..] {
                if a.net != b.net && !a.net.is_empty() && !b.net.is_empty() && a.shares_layer(b) {
                    best = best.min(a.gap(b));
                }
            }
        }
        best
    }

    /// Refuses a rule set the module's fixed layout breaks: more clearance between its own
    /// copper than it keeps, or a wider trace than its tracks.
    pub fn check_rules(&self, name: &str, r: &DesignRules) -> Result<(), String> {
        // its own copper is written to the nm: 1 nm of slack
        let own = self.internal_clearance();
        if r.clearance > own + 1e-6 {
            return Err(format!(
                "module {name} keeps only {own:.3} mm between its own copper of different nets, less than the rules' {} mm clearance: use a clearance of at most {:.3} mm, or a module laid out for it (--module FILE.json)",
                r.clearance,
                (own * 1000.0).floor() / 1000.0
            ));
        }
        if let Some(t) = self.tracks.iter().find(|t| t.width < r.trace_width - 1e-9) {
            return Err(format!(
                "module {name} has a {} mm track, narrower than the rules' {} mm trace width",
                t.width, r.trace_width
            ));
        }
        if self.io == Io::Vias
            && (self.via[0] < r.via_diameter - 1e-9 || self.via[1] < r.via_drill - 1e-9)
        {
            return Err(format!(
                "module {name} has {} / {} mm vias, smaller than the rules' {} / {} mm",
                self.via[0], self.via[1], r.via_diameter, r.via_drill
            ));
        }
        Ok(())
    }

    /// The reference of the module's first part for instance `index` (1-based): `J2` for the
    /// second connector. [`Module::instantiate`] names its parts the same way.
    pub fn reference(&self, index: usize) -> String {
        self.parts
            .first()
            .map_or_else(String::new, |p| format!("{}{index}", p.prefix))
    }

    /// Place the module with its CENTRE at `centre` (sheet mm, y up) rotated `angle_rad` CCW;
    /// `nets` maps roles to net names. Reference numbers: `index` (1-based) gives D{index},
    /// C{index}, J{index} (the part's prefix followed by `index`).
    pub fn instantiate(
        &self,
        centre: DVec2,
        angle_rad: f64,
        nets: &Roles,
        index: usize,
    ) -> Instance {
        let at = |q: [f64; 2]| self.to_sheet(centre, angle_rad, q);
        let deg = angle_rad.to_degrees();
        let footprints = self
            .parts
            .iter()
            .map(|p| PlacedFootprint {
                footprint: p.footprint.clone(),
                reference: format!("{}{index}", p.prefix),
                value: p.value.clone(),
                at: at(p.at),
                angle: norm_deg(deg + p.rotation),
                pad_nets: p
                    .pads
                    .iter()
                    .map(|(n, r)| (n.clone(), nets.net(r).to_string()))
                    .filter(|(_, net)| !net.is_empty())
                    .collect(),
                properties: if p.lcsc.is_empty() {
                    BTreeMap::new()
                } else {
                    BTreeMap::from([("LCSC".to_string(), p.lcsc.clone())])
                },
                bom: p.bom(),
            })
            .collect();
        let tracks = self
            .tracks
            .iter()
            .map(|t| {
                let mut path = ArcPath::new(at(t.points[0]));
                for p in &t.points[1..] {
                    path.steps.push(Step {
                        mid: None,
                        end: at(*p),
                    });
                }
                Track {
                    layer: CopperLayer::F,
                    width: t.width,
                    net: nets.net(&t.role).to_string(),
                    path,
                }
            })
            .collect();
        let mut vias = Vec::new();
        if self.io == Io::Vias {
            let mut list = vec![(self.din, &nets.din), (self.dout, &nets.dout)];
            list.extend(self.gnd.map(|g| (g, &nets.gnd)));
            for (p, net) in list {
                vias.push(Via {
                    at: at(p),
                    size: self.via[0],
                    drill: self.via[1],
                    net: net.clone(),
                });
            }
        }
        Instance {
            footprints,
            tracks,
            vias,
            din: at(self.din),
            dout: at(self.dout),
            gnd: self.gnd.map(at),
        }
    }
}

#[cfg(test)]
mod tests;
