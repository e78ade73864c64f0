//! The embedded `pcbend` footprint library: four KiCad 6 (`(version 20211014)`) `.kicad_mod`
//! files authored for this project from datasheet dimensions (`footprints/pcbend.pretty/`),
//! parsed once with `lexpr`, placed on the board by [`emit`], and copied next to the board
//! with an `fp-lib-table` by [`write_library`] so KiCad's DRC finds an identical library copy
//! (no `lib_footprint_issues` / `lib_footprint_mismatch`).
//!
//! Frames: footprint-local coordinates are KiCad's (y down). [`pad_positions`] returns
//! sheet coordinates (y up, the board model's frame); [`emit`] writes page coordinates
//! through the caller's `to_page` map. KiCad keeps pad and text *positions* library-relative
//! and un-rotated, while their *angles* are absolute (library angle + footprint angle).
//! A footprint at sheet angle θ (CCW, y up) is written `(at X Y θ)`: KiCad's +θ is also CCW on
//! screen, so the number is the same.

use crate::fmath::Det as _;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use glam::DVec2;
use lexpr::Value;

use super::sexpr::{num, string, uuid};

/// Library nickname used in the `fp-lib-table` and in every board footprint's `LIB:NAME` link.
pub const LIB_NAME: &str = "pcbend";

/// `(file stem, file text)` of every embedded footprint. The last three are the fab panel's
/// ([`crate::panel`]): KiCad 9's `Fiducial.pretty/Fiducial_1mm_Mask2mm` in this library's
/// KiCad 6 syntax (same pad), and two bare NPTH holes (mouse bites, tooling holes) that have
/// no counterpart in KiCad's library.
pub const FILES: [(&str, &str); 7] = [
    (
        "C_0603_1608Metric",
        include_str!("../../footprints/pcbend.pretty/C_0603_1608Metric.kicad_mod"),
    ),
    (
        "LED_SK6805-EC15_1.5x1.5mm",
        include_str!("../../footprints/pcbend.pretty/LED_SK6805-EC15_1.5x1.5mm.kicad_mod"),
    ),
    (
        "LED_WS2812B_PLCC4_5.0x5.0mm_P3.2mm",
        include_str!("../../footprints/pcbend.pretty/LED_WS2812B_PLCC4_5.0x5.0mm_P3.2mm.kicad_mod"),
    ),
    (
        "PinHeader_1x04_P2.54mm_Vertical",
        include_str!("../../footprints/pcbend.pretty/PinHeader_1x04_P2.54mm_Vertical.kicad_mod"),
    ),
    (
        "Fiducial_1mm_Mask2mm",
        include_str!("../../footprints/pcbend.pretty/Fiducial_1mm_Mask2mm.kicad_mod"),
    ),
    (
        "MouseBite_NPTH_0.5mm",
        include_str!("../../footprints/pcbend.pretty/MouseBite_NPTH_0.5mm.kicad_mod"),
    ),
    (
        "ToolingHole_NPTH_1.152mm",
        include_str!("../../footprints/pcbend.pretty/ToolingHole_NPTH_1.152mm.kicad_mod"),
    ),
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PadKind {
    Smd,
    ThruHole,
    NpThruHole,
    Connect,
}

impl PadKind {
    pub fn token(self) -> &'static str {
        match self {
            PadKind::Smd => "smd",
            PadKind::ThruHole => "thru_hole",
            PadKind::NpThruHole => "np_thru_hole",
            PadKind::Connect => "connect",
        }
    }
    fn from_token(s: &str) -> Option<PadKind> {
        Some(match s {
            "smd" => PadKind::Smd,
            "thru_hole" => PadKind::ThruHole,
            "np_thru_hole" => PadKind::NpThruHole,
            "connect" => PadKind::Connect,
            _ => return None,
        })
    }
}

/// One pad, in footprint-local coordinates (KiCad frame, y down).
#[derive(Clone, Debug, PartialEq)]
pub struct Pad {
    pub number: String,
    pub kind: PadKind,
    /// `rect`, `roundrect`, `oval`, `circle`, …
    pub shape: String,
    pub at: DVec2,
    /// Library angle of the pad (degrees).
    pub angle: f64,
    pub size: DVec2,
    /// Round drill diameter (THT pads).
    pub drill: Option<f64>,
    pub layers: Vec<String>,
    pub roundrect_rratio: Option<f64>,
    /// Pad-local solder-mask expansion (mm), e.g. a fiducial's bare ring around its copper.
    pub solder_mask_margin: Option<f64>,
    /// Pad-local copper clearance (mm), e.g. a fiducial's keep-away from other copper.
    pub clearance: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    Line {
        start: DVec2,
        end: DVec2,
    },
    Rect {
        start: DVec2,
        end: DVec2,
    },
    Circle {
        center: DVec2,
        end: DVec2,
    },
    Arc {
        start: DVec2,
        mid: DVec2,
        end: DVec2,
    },
    Poly {
        pts: Vec<DVec2>,
    },
}

/// A drawn item (`fp_line`, `fp_rect`, `fp_circle`, `fp_arc`, `fp_poly`).
#[derive(Clone, Debug, PartialEq)]
pub struct Graphic {
    pub shape: Shape,
    pub layer: String,
    pub width: f64,
    /// `(fill none|solid)` when the item carries one.
    pub fill: Option<String>,
}

/// An `fp_text` (`reference`, `value` or `user`).
#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    pub kind: String,
    pub text: String,
    pub at: DVec2,
    pub angle: f64,
    pub layer: String,
    /// Font size (width, height).
    pub size: DVec2,
    pub thickness: f64,
    pub hide: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub path: String,
    pub offset: [f64; 3],
    pub scale: [f64; 3],
    pub rotate: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// Footprint name without the library nickname.
    pub name: String,
    pub layer: String,
    pub descr: String,
    pub tags: String,
    /// `(attr …)` tokens, e.g. `["smd"]`.
    pub attr: Vec<String>,
    pub texts: Vec<Text>,
    pub graphics: Vec<Graphic>,
    pub pads: Vec<Pad>,
    pub model: Option<Model>,
}

#[derive(Debug, thiserror::Error)]
pub enum ParseError {
    #[error("s-expression syntax: {0}")]
    Syntax(#[from] lexpr::parse::Error),
    #[error("not a footprint: {0}")]
    Format(String),
}

impl Footprint {
    pub fn pad(&self, number: &str) -> Option<&Pad> {
        self.pads.iter().find(|p| p.number == number)
    }
    /// Axis-aligned courtyard box in local coordinates (min, max), from the F.CrtYd items.
    pub fn courtyard(&self) -> Option<(DVec2, DVec2)> {
        let mut pts = Vec::new();
        for g in self.graphics.iter().filter(|g| g.layer == "F.CrtYd") {
            match &g.shape {
                Shape::Line { start, end } | Shape::Rect { start, end } => {
                    pts.extend([*start, *end])
                }
                Shape::Circle { center, end } => {
                    let r = (*end - *center).length();
                    pts.extend([*center - DVec2::splat(r), *center + DVec2::splat(r)])
                }
                Shape::Arc { start, mid, end } => pts.extend([*start, *mid, *end]),
                Shape::Poly { pts: p } => pts.extend(p.iter().copied()),
            }
        }
        let first = *pts.first()?;
        Some(
            pts.iter()
                .fold((first, first), |(a, b), p| (a.min(*p), b.max(*p))),
        )
    }
}

// ---------------------------------------------------------------- parsing

fn items(v: &Value) -> Vec<&Value> {
    v.list_iter().map(|it| it.collect()).unwrap_or_default()
}

fn head(v: &Value) -> Option<&str> {
    v.as_cons()?.car().as_symbol()
}

fn text_of(v: &Value) -> Option<&str> {
    v.as_str().or_else(|| v.as_symbol())
}

fn child<'a>(v: &'a Value, name: &str) -> Option<&'a Value> {
    items(v).into_iter().skip(1).find(|c| head(c) == Some(name))
}

fn nums(v: &Value) -> Vec<f64> {
    items(v).iter().skip(1).filter_map(|x| x.as_f64()).collect()
}

fn xy(v: Option<&Value>, what: &str) -> Result<DVec2, ParseError> {
    let n = v.map(nums).unwrap_or_default();
    if n.len() < 2 {
        return Err(ParseError::Format(format!("{what}: expected two numbers")));
    }
    Ok(DVec2::new(n[0], n[1]))
}

fn at_of(v: &Value) -> Result<(DVec2, f64), ParseError> {
    let n = child(v, "at").map(nums).unwrap_or_default();
    if n.len() < 2 {
        return Err(ParseError::Format("missing (at x y)".into()));
    }
    Ok((DVec2::new(n[0], n[1]), n.get(2).copied().unwrap_or(0.0)))
}

fn str_child(v: &Value, name: &str) -> Option<String> {
    child(v, name)
        .and_then(|c| items(c).get(1).copied())
        .and_then(text_of)
        .map(str::to_string)
}

fn width_of(v: &Value) -> f64 {
    child(v, "width")
        .or_else(|| child(v, "stroke").and_then(|s| child(s, "width")))
        .map(nums)
        .and_then(|n| n.first().copied())
        .unwrap_or(0.0)
}

fn xyz(v: Option<&Value>, default: f64) -> [f64; 3] {
    let n = v
        .and_then(|c| child(c, "xyz"))
        .map(nums)
        .unwrap_or_default();
    if n.len() >= 3 {
        [n[0], n[1], n[2]]
    } else {
        [default; 3]
    }
}

/// Parses one `(footprint …)` (or legacy `(module …)`) s-expression. A `LIB:` prefix on the
/// name is dropped. `tstamp`/`uuid` tokens must be absent or quoted (lexpr cannot read
/// unquoted uuids).
pub fn parse(text: &str) -> Result<Footprint, ParseError> {
    let v = lexpr::from_str(text)?;
    match head(&v) {
        Some("footprint") | Some("module") => {}
        _ => return Err(ParseError::Format("expected (footprint …)".into())),
    }
    let all = items(&v);
    let name = all
        .get(1)
        .and_then(|x| text_of(x))
        .ok_or_else(|| ParseError::Format("footprint without a name".into()))?;
    let name = name.rsplit(':').next().unwrap_or(name).to_string();
    let mut fp = Footprint {
        name,
        layer: "F.Cu".into(),
        descr: String::new(),
        tags: String::new(),
        attr: Vec::new(),
        texts: Vec::new(),
        graphics: Vec::new(),
        pads: Vec::new(),
        model: None,
    };
    for it in all.iter().skip(2) {
        let Some(h) = head(it) else { continue };
        let args = items(it);
        let arg = |k: usize, default: &'static str| -> String {
            args.get(k)
                .and_then(|x| text_of(x))
                .unwrap_or(default)
                .to_string()
        };
        match h {
            "layer" => fp.layer = arg(1, "F.Cu"),
            "descr" => fp.descr = arg(1, ""),
            "tags" => fp.tags = arg(1, ""),
            "attr" => {
                fp.attr = args
                    .iter()
                    .skip(1)
                    .filter_map(|x| text_of(x))
                    .map(String::from)
                    .collect()
            }
            "fp_text" => fp.texts.push(parse_text(it, arg(1, "user"), arg(2, ""))?),
            "fp_line" | "fp_rect" | "fp_circle" | "fp_arc" | "fp_poly" => {
                fp.graphics.push(parse_graphic(it, h)?)
            }
            "pad" => fp.pads.push(parse_pad(it, &args, arg(1, ""))?),
            "model" => {
                fp.model = Some(Model {
                    path: arg(1, ""),
                    offset: xyz(child(it, "offset"), 0.0),
                    scale: xyz(child(it, "scale"), 1.0),
                    rotate: xyz(child(it, "rotate"), 0.0),
                })
            }
            _ => {}
        }
    }
    Ok(fp)
}

/// One `(fp_text KIND "TEXT" …)`: position, layer, font size and thickness (KiCad's
/// defaults when absent), hidden flag.
fn parse_text(it: &Value, kind: String, text: String) -> Result<Text, ParseError> {
    let (at, angle) = at_of(it)?;
    let font = child(it, "effects").and_then(|e| child(e, "font"));
    let size = font
        .and_then(|f| child(f, "size"))
        .map(nums)
        .filter(|n| n.len() >= 2)
        .map(|n| DVec2::new(n[0], n[1]))
        .unwrap_or(DVec2::ONE);
    let thickness = font
        .and_then(|f| child(f, "thickness"))
        .map(nums)
        .and_then(|n| n.first().copied())
        .unwrap_or(0.15);
    let hide = items(it).iter().any(|x| x.as_symbol() == Some("hide"));
    Ok(Text {
        kind,
        text,
        at,
        angle,
        layer: str_child(it, "layer").unwrap_or_default(),
        size,
        thickness,
        hide,
    })
}

/// One graphic item (`fp_line`, `fp_rect`, `fp_circle`, `fp_arc`, `fp_poly`, named by `h`);
/// a missing coordinate is an error naming the item.
fn parse_graphic(it: &Value, h: &str) -> Result<Graphic, ParseError> {
    let shape = match h {
        "fp_line" => Shape::Line {
            start: xy(child(it, "start"), "fp_line start")?,
            end: xy(child(it, "end"), "fp_line end")?,
        },
        "fp_rect" => Shape::Rect {
            start: xy(child(it, "start"), "fp_rect start")?,
            end: xy(child(it, "end"), "fp_rect end")?,
        },
        "fp_circle" => Shape::Circle {
            center: xy(child(it, "center"), "fp_circle center")?,
            end: xy(child(it, "end"), "fp_circle end")?,
        },
        "fp_arc" => Shape::Arc {
            start: xy(child(it, "start"), "fp_arc start")?,
            mid: xy(
                child(it, "mid"),
                "fp_arc mid (KiCad 6 three-point arcs only)",
            )?,
            end: xy(child(it, "end"), "fp_arc end")?,
        },
        _ => Shape::Poly {
            pts: child(it, "pts")
                .map(|p| {
                    items(p)
                        .iter()
                        .skip(1)
                        .filter(|q| head(q) == Some("xy"))
                        .map(|q| xy(Some(q), "fp_poly xy"))
                        .collect::<Result<Vec<_>, _>>()
                })
                .transpose()?
                .unwrap_or_default(),
        },
    };
    Ok(Graphic {
        shape,
        layer: str_child(it, "layer").unwrap_or_default(),
        width: width_of(it),
        fill: str_child(it, "fill"),
    })
}

/// One `(pad NUMBER TYPE SHAPE …)`; an unknown pad type is an error (it decides drilling).
fn parse_pad(it: &Value, args: &[&Value], number: String) -> Result<Pad, ParseError> {
    let kind = args
        .get(2)
        .and_then(|x| text_of(x))
        .and_then(PadKind::from_token)
        .ok_or_else(|| ParseError::Format(format!("pad {number}: bad type")))?;
    let shape = args
        .get(3)
        .and_then(|x| text_of(x))
        .unwrap_or("rect")
        .to_string();
    let (at, angle) = at_of(it)?;
    let size = xy(child(it, "size"), "pad size")?;
    let drill = child(it, "drill").and_then(|d| nums(d).first().copied());
    let layers = child(it, "layers")
        .map(|l| {
            items(l)
                .iter()
                .skip(1)
                .filter_map(|x| text_of(x))
                .map(String::from)
                .collect()
        })
        .unwrap_or_default();
    let roundrect_rratio = child(it, "roundrect_rratio").and_then(|r| nums(r).first().copied());
    let local = |k: &str| child(it, k).and_then(|r| nums(r).first().copied());
    Ok(Pad {
        solder_mask_margin: local("solder_mask_margin"),
        clearance: local("clearance"),
        number,
        kind,
        shape,
        at,
        angle,
        size,
        drill,
        layers,
        roundrect_rratio,
    })
}

/// The parsed embedded library (parsed once).
pub fn library() -> &'static [Footprint] {
    static LIB: OnceLock<Vec<Footprint>> = OnceLock::new();
    LIB.get_or_init(|| {
        FILES
            .iter()
            .map(|(stem, text)| {
                let fp = parse(text)
                    .unwrap_or_else(|e| panic!("embedded footprint {stem} does not parse: {e}"));
                assert_eq!(&fp.name, stem, "footprint name must match its file name");
                fp
            })
            .collect()
    })
}

/// A footprint of the embedded library by name (with or without the `pcbend:` prefix).
pub fn get(name: &str) -> Option<&'static Footprint> {
    let name = name.strip_prefix("pcbend:").unwrap_or(name);
    library().iter().find(|f| f.name == name)
}

// ---------------------------------------------------------------- placement

/// Local (KiCad, y down) footprint point → sheet (y up) for a footprint at `at`, `angle_deg`.
pub fn local_to_sheet(local: DVec2, at: DVec2, angle_deg: f64) -> DVec2 {
    let (s, c) = angle_deg.to_radians().sin_cos_det();
    DVec2::new(
        at.x + local.x * c + local.y * s,
        at.y + local.x * s - local.y * c,
    )
}

/// Absolute pad centres in SHEET coordinates (y up; the board model's frame) for a placed
/// footprint, in library pad order.
pub fn pad_positions(fp: &Footprint, at: DVec2, angle_deg: f64) -> Vec<(String, DVec2)> {
    fp.pads
        .iter()
        .map(|p| (p.number.clone(), local_to_sheet(p.at, at, angle_deg)))
        .collect()
}

/// Angle in (−180, 180].
fn norm_angle(a: f64) -> f64 {
    let mut a = a.rem_euclid(360.0);
    if a > 180.0 + 1e-9 {
        a -= 360.0;
    }
    if a.abs() < 1e-9 { 0.0 } else { a }
}

fn at_str(p: DVec2, angle: f64) -> String {
    let a = norm_angle(angle);
    if num(a) == "0" {
        format!("(at {} {})", num(p.x), num(p.y))
    } else {
        format!("(at {} {} {})", num(p.x), num(p.y), num(a))
    }
}

fn xy_str(p: DVec2) -> String {
    format!("{} {}", num(p.x), num(p.y))
}

/// The `(footprint ...)` s-expression of one instance, in KiCad page coordinates via `to_page`
/// (maps sheet→page, e.g. (x + x0, y0 − y)), nets looked up by name in `net_ids`, uuids from
/// `uuid_key`. Pads and graphics are those of the library copy, so DRC sees no mismatch.
pub fn emit(
    fp: &Footprint,
    inst: &crate::board::PlacedFootprint,
    to_page: &dyn Fn(DVec2) -> DVec2,
    net_ids: &BTreeMap<String, usize>,
    uuid_key: &str,
) -> String {
    let id = |k: &str| uuid(&format!("{uuid_key} {k}"));
    let a = inst.angle;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "  (footprint {} (layer {})\n    (tstamp {}) {}",
        string(&format!("{LIB_NAME}:{}", fp.name)),
        string(&fp.layer),
        id("fp"),
        at_str(to_page(inst.at), a)
    );
    if !fp.descr.is_empty() {
        let _ = writeln!(s, "    (descr {})", string(&fp.descr));
    }
    if !fp.tags.is_empty() {
        let _ = writeln!(s, "    (tags {})", string(&fp.tags));
    }
    for (k, v) in &inst.properties {
        let _ = writeln!(s, "    (property {} {})", string(k), string(v));
    }
    if !fp.attr.is_empty() {
        let _ = writeln!(s, "    (attr {})", fp.attr.join(" "));
    }
    for (i, t) in fp.texts.iter().enumerate() {
        let txt = match t.kind.as_str() {
            "reference" => inst.reference.as_str(),
            "value" => inst.value.as_str(),
            _ => t.text.as_str(),
        };
        let _ = writeln!(
            s,
            "    (fp_text {} {} {} (layer {}){} (effects (font (size {} {}) (thickness {}))) (tstamp {}))",
            t.kind,
            string(txt),
            at_str(t.at, t.angle + a),
            string(&t.layer),
            if t.hide { " hide" } else { "" },
            num(t.size.x),
            num(t.size.y),
            num(t.thickness),
            id(&format!("t{i}"))
        );
    }
    for (i, g) in fp.graphics.iter().enumerate() {
        let (kw, geo) = match &g.shape {
            Shape::Line { start, end } => (
                "fp_line",
                format!("(start {}) (end {})", xy_str(*start), xy_str(*end)),
            ),
            Shape::Rect { start, end } => (
                "fp_rect",
                format!("(start {}) (end {})", xy_str(*start), xy_str(*end)),
            ),
            Shape::Circle { center, end } => (
                "fp_circle",
                format!("(center {}) (end {})", xy_str(*center), xy_str(*end)),
            ),
            Shape::Arc { start, mid, end } => (
                "fp_arc",
                format!(
                    "(start {}) (mid {}) (end {})",
                    xy_str(*start),
                    xy_str(*mid),
                    xy_str(*end)
                ),
            ),
            Shape::Poly { pts } => (
                "fp_poly",
                format!(
                    "(pts {})",
                    pts.iter()
                        .map(|p| format!("(xy {})", xy_str(*p)))
                        .collect::<Vec<_>>()
                        .join(" ")
                ),
            ),
        };
        let fill = g
            .fill
            .as_ref()
            .map(|f| format!(" (fill {f})"))
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "    ({kw} {geo} (layer {}) (width {}){fill} (tstamp {}))",
            string(&g.layer),
            num(g.width),
            id(&format!("g{i}"))
        );
    }
    for (i, p) in fp.pads.iter().enumerate() {
        let layers: Vec<String> = p.layers.iter().map(|l| string(l)).collect();
        let mut line = format!(
            "    (pad {} {} {} {} (size {})",
            string(&p.number),
            p.kind.token(),
            p.shape,
            at_str(p.at, p.angle + a),
            xy_str(p.size)
        );
        if let Some(d) = p.drill {
            let _ = write!(line, " (drill {})", num(d));
        }
        let _ = write!(line, " (layers {})", layers.join(" "));
        if let Some(r) = p.roundrect_rratio {
            let _ = write!(line, " (roundrect_rratio {})", num(r));
        }
        if let Some(m) = p.solder_mask_margin {
            let _ = write!(line, " (solder_mask_margin {})", num(m));
        }
        if let Some(c) = p.clearance {
            let _ = write!(line, " (clearance {})", num(c));
        }
        if let Some(net) = inst.pad_nets.get(&p.number)
            && let Some(n) = net_ids.get(net)
        {
            let _ = write!(line, " (net {n} {})", string(net));
        }
        let _ = writeln!(s, "{line} (tstamp {}))", id(&format!("p{i}")));
    }
    if let Some(m) = &fp.model {
        let v = |x: [f64; 3]| format!("(xyz {} {} {})", num(x[0]), num(x[1]), num(x[2]));
        let _ = writeln!(
            s,
            "    (model {} (offset {}) (scale {}) (rotate {}))",
            string(&m.path),
            v(m.offset),
            v(m.scale),
            v(m.rotate)
        );
    }
    s.push_str("  )\n");
    s
}

/// The project `fp-lib-table` text naming the library at `${KIPRJMOD}/footprints/pcbend.pretty`.
pub fn fp_lib_table() -> String {
    format!(
        "(fp_lib_table\n  (version 7)\n  (lib (name \"{LIB_NAME}\")(type \"KiCad\")(uri \"${{KIPRJMOD}}/footprints/{LIB_NAME}.pretty\")(options \"\")(descr \"pcbend embedded footprints\"))\n)\n"
    )
}

/// footprints/pcbend.pretty/*.kicad_mod (byte-identical to the embedded files) and the
/// fp-lib-table for `dir` (the board's folder), as files to write.
pub fn library_files(dir: &Path) -> Vec<crate::output::OutFile> {
    let lib = dir.join("footprints").join(format!("{LIB_NAME}.pretty"));
    let mut out: Vec<crate::output::OutFile> = FILES
        .iter()
        .map(|(stem, text)| {
            (
                lib.join(format!("{stem}.kicad_mod")),
                text.as_bytes().to_vec(),
            )
        })
        .collect();
    let t = dir.join("fp-lib-table");
    // a project table already there keeps its libraries: add ours if it is missing
    let table = match std::fs::read_to_string(&t) {
        Ok(old) if old.contains(&format!("(name \"{LIB_NAME}\")")) => old,
        Ok(old) if old.trim_end().ends_with(')') => {
            let body = old.trim_end();
            let ours = fp_lib_table();
            let line = ours.lines().find(|l| l.contains("(lib ")).unwrap_or("");
            format!("{}\n{line}\n)\n", &body[..body.len() - 1].trim_end())
        }
        _ => fp_lib_table(),
    };
    out.push((t, table.into_bytes()));
    out
}

/// Writes [`library_files`] into `dir`; returns the paths written.
pub fn write_library(dir: &Path) -> Result<Vec<PathBuf>, crate::output::OutputError> {
    let files = library_files(dir);
    crate::output::write_all(&files)?;
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

#[cfg(test)]
mod tests;
