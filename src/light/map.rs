//! The LED map (`<board>.leds.json`) as the light tools use it: the file's schema is
//! [`crate::ledmap`]'s (one set of types for writer and reader); this adds validation and
//! the per-face adjacency the geodesics need. An assembly file (`pcbend-assembly-1`, told
//! apart by its `format` key) loads as the same [`LedMap`]: its parts' maps joined by
//! [`crate::ledmap::object::union`], one LED sequence over the whole object.

use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;

use super::LightError;
use crate::ledmap::object::{self, AssemblyFile, PartInfo, PlacedMap};
pub use crate::ledmap::{LedMapFile, MapLed, MapMesh};

/// What a file passed as the LED map is, when it is not one: pcbend's CSV map, a board, a
/// mesh, the run report, an exported Pixelblaze map.
fn wrong_file_hint(path: &Path, text: &str) -> Option<String> {
    let name = path.file_name()?.to_string_lossy().to_lowercase();
    let stem_map = |suffix: &str| {
        let s = name.strip_suffix(suffix).unwrap_or(&name);
        format!("{s}.leds.json")
    };
    let head = text.trim_start();
    let hint = if name.ends_with(".leds.csv") {
        format!(
            "this is the CSV copy of the LED map: pass {}",
            stem_map(".leds.csv")
        )
    } else if name.ends_with(".kicad_pcb") || head.starts_with("(kicad_pcb") {
        format!(
            "this is the KiCad board: pass the LED map written beside it, {}",
            stem_map(".kicad_pcb")
        )
    } else if [".obj", ".off", ".stl"].iter().any(|e| name.ends_with(e))
        || head.starts_with("OFF")
        || head.starts_with("solid")
    {
        "this is a mesh: run `pcbend MESH -o BOARD.kicad_pcb` first and pass the BOARD.leds.json it writes".into()
    } else if head.starts_with('[') {
        "this looks like an exported Pixelblaze map (a bare list of points): pass the pcbend LED map (NAME.leds.json) it was exported from".into()
    } else if head.starts_with('{') && text.contains("\"hinges\"") && !text.contains("\"leds\": [")
    {
        "this is pcbend's run report (--report): pass the LED map NAME.leds.json written beside the board".into()
    } else {
        return None;
    };
    Some(hint)
}

/// The parts of a map whose LEDs carry their controller output (`pcbend --outputs`): one per
/// run of LEDs on one channel, each limited to its share of the board's limit (its LEDs'
/// full-white current over the whole board's, as the run's report gives each output), so
/// every output at its limit keeps the board's power network within its limits.
fn channel_parts(map: &LedMap, limit_a: Option<f64>) -> Vec<PartInfo> {
    let amps: Vec<f64> = map.channel_amps().iter().map(|c| c.iter().sum()).collect();
    let total: f64 = amps.iter().sum();
    let mut parts: Vec<PartInfo> = Vec::new();
    for (i, l) in map.leds.iter().enumerate() {
        let ch = l.channel.unwrap_or(0);
        match parts.last_mut() {
            Some(p) if p.channel == ch => p.leds.end = i + 1,
            _ => parts.push(PartInfo {
                leds: i..i + 1,
                channel: ch,
                limit_a: None,
            }),
        }
    }
    for p in &mut parts {
        let mine: f64 = amps[p.leds.clone()].iter().sum();
        p.limit_a = limit_a.map(|l| if total > 0.0 { l * mine / total } else { l });
    }
    parts
}

/// A position of the map as the renderer's single-precision vector.
pub fn v3(p: [f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// A validated LED map: LEDs in chain order plus the mesh with per-face adjacency.
#[derive(Debug, Clone)]
pub struct LedMap {
    pub leds: Vec<MapLed>,
    pub mesh: MapMesh,
    /// Colour order of the chip on the wire (informational; outputs send RGB).
    pub color_order: String,
    /// Per face, the neighbouring faces sharing an edge (up to 3).
    pub adjacency: Vec<Vec<usize>>,
    /// The board's current limit from its power budget, A (maps written by pcbend); of an
    /// assembly, the sum of its parts' limits.
    pub limit_a: Option<f64>,
    /// The boards the LEDs are on, in sequence order: one for an LED map, one per part for
    /// an assembly (its LEDs, controller channel and current limit).
    pub parts: Vec<PartInfo>,
}

impl LedMap {
    /// Reads and validates a map file. A file that is not an LED map but one of pcbend's
    /// other outputs (or its input) gets an error saying which file to pass instead.
    pub fn load(path: &Path) -> Result<Self, LightError> {
        let fail = |msg: String| LightError::Input {
            path: path.display().to_string(),
            msg,
        };
        let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
        let text = String::from_utf8_lossy(&bytes);
        if object::is_assembly(&text) {
            let asm = AssemblyFile::parse(&text).map_err(fail)?;
            let dir = path.parent().unwrap_or(Path::new(""));
            return Self::from_assembly(&asm, dir).map_err(|e| match e {
                LightError::Input { msg, .. } => fail(msg),
                other => other,
            });
        }
        if let Some(hint) = wrong_file_hint(path, &text) {
            return Err(fail(hint));
        }
        Self::parse(&text).map_err(|e| match e {
            LightError::Input { msg, .. } => fail(msg),
            other => other,
        })
    }

    /// Loads an assembly's parts (their `map` paths relative to `dir`) and joins them into
    /// one map. A part that is itself an assembly is refused (one level only).
    pub fn from_assembly(asm: &AssemblyFile, dir: &Path) -> Result<Self, LightError> {
        let bad = |msg: String| LightError::Input {
            path: "<assembly>".into(),
            msg,
        };
        // each distinct file read once (the copies of a tile share it)
        let mut files = std::collections::BTreeMap::<String, LedMapFile>::new();
        let mut rigid = Vec::with_capacity(asm.parts.len());
        for (k, part) in asm.parts.iter().enumerate() {
            let at = part
                .transform
                .rigid()
                .map_err(|e| bad(format!("part {k}: {e}")))?;
            rigid.push(at);
            if files.contains_key(&part.map) {
                continue;
            }
            let p = dir.join(&part.map);
            let within = |msg: String| bad(format!("part {k} ({}): {msg}", p.display()));
            let text = std::fs::read(&p).map_err(|e| within(e.to_string()))?;
            let text = String::from_utf8_lossy(&text);
            if object::is_assembly(&text) {
                return Err(within(
                    "an assembly cannot be a part of another: list its parts here instead".into(),
                ));
            }
            if let Some(hint) = wrong_file_hint(&p, &text) {
                return Err(within(hint));
            }
            let m = Self::parse(&text).map_err(|e| match e {
                LightError::Input { msg, .. } => within(msg),
                other => other,
            })?;
            files.insert(
                part.map.clone(),
                LedMapFile {
                    format: crate::ledmap::FORMAT.into(),
                    units: "mm".into(),
                    color_order: m.color_order,
                    limit_a: m.limit_a,
                    leds: m.leds,
                    mesh: m.mesh,
                },
            );
        }
        let placed: Vec<PlacedMap> = (asm.parts.iter().zip(&rigid))
            .map(|(part, &at)| PlacedMap {
                map: &files[&part.map],
                at,
                channel: part.channel,
            })
            .collect();
        let u = object::union(&placed).map_err(bad)?;
        let mut map = Self::from_parts(u.map.leds, u.map.mesh, u.map.color_order).map_err(bad)?;
        map.limit_a = u.map.limit_a;
        map.parts = u.parts;
        Ok(map)
    }

    /// Each LED's controller channel (0 for a plain LED map).
    pub fn channels(&self) -> Vec<usize> {
        let mut c = vec![0; self.leds.len()];
        for p in &self.parts {
            c[p.leds.clone()].fill(p.channel);
        }
        c
    }

    /// Parses and validates map JSON text.
    pub fn parse(text: &str) -> Result<Self, LightError> {
        let bad = |msg: String| LightError::Input {
            path: "<map>".into(),
            msg,
        };
        if object::is_assembly(text) {
            return Err(bad(
                "this is an assembly: load it from its file (LedMap::load), its parts are relative to it"
                    .into(),
            ));
        }
        let raw = LedMapFile::parse(text).map_err(bad)?;
        let mut leds = raw.leds;
        leds.sort_by_key(|l| l.index);
        for (i, l) in leds.iter().enumerate() {
            if l.index != i {
                return Err(bad(format!(
                    "LED indices must be 0..n-1 without gaps (found {} at position {i})",
                    l.index
                )));
            }
            if !raw.mesh.faces.is_empty() && l.face >= raw.mesh.faces.len() {
                return Err(bad(format!("LED {i} refers to missing face {}", l.face)));
            }
        }
        let mut map = Self::from_parts(leds, raw.mesh, raw.color_order).map_err(bad)?;
        map.limit_a = raw.limit_a;
        map.parts[0].limit_a = raw.limit_a;
        if map.leds.iter().any(|l| l.channel.is_some()) {
            map.parts = channel_parts(&map, raw.limit_a);
        }
        Ok(map)
    }

    /// Builds a map from LEDs and a mesh (computes missing face normals and adjacency).
    pub fn from_parts(
        leds: Vec<MapLed>,
        mut mesh: MapMesh,
        color_order: String,
    ) -> Result<Self, String> {
        let nv = mesh.vertices.len();
        for (fi, f) in mesh.faces.iter().enumerate() {
            if f.iter().any(|&v| v >= nv) {
                return Err(format!("face {fi} refers to a missing vertex"));
            }
        }
        if mesh.normals.len() != mesh.faces.len() {
            mesh.normals = mesh
                .faces
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|i| glam::DVec3::from(mesh.vertices[i]));
                    (b - a).cross(c - a).normalize_or_zero().to_array()
                })
                .collect();
        }
        let mut edges: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
        for (fi, f) in mesh.faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                edges.entry((a.min(b), a.max(b))).or_default().push(fi);
            }
        }
        let mut adjacency = vec![Vec::new(); mesh.faces.len()];
        for (fi, f) in mesh.faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                for &g in &edges[&(a.min(b), a.max(b))] {
                    if g != fi && !adjacency[fi].contains(&g) && adjacency[fi].len() < 3 {
                        adjacency[fi].push(g);
                    }
                }
            }
        }
        let parts = vec![PartInfo {
            leds: 0..leds.len(),
            channel: 0,
            limit_a: None,
        }];
        Ok(Self {
            leds,
            mesh,
            color_order,
            adjacency,
            limit_a: None,
            parts,
        })
    }

    /// Each LED's current per colour channel at full brightness, A: from the map's
    /// `channel_ma` (the module's datasheet figures), else the common 20 mA.
    pub fn channel_amps(&self) -> Vec<[f64; 3]> {
        self.leds
            .iter()
            .map(|l| {
                l.channel_ma
                    .map_or([super::output::AMPS_PER_CHANNEL; 3], |c| {
                        c.map(|ma| ma / 1000.0)
                    })
            })
            .collect()
    }

    pub fn len(&self) -> usize {
        self.leds.len()
    }

    pub fn is_empty(&self) -> bool {
        self.leds.is_empty()
    }

    /// Axis-aligned bounds of mesh vertices and LED positions.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in self
            .mesh
            .vertices
            .iter()
            .chain(self.leds.iter().map(|l| &l.position))
        {
            lo = lo.min(v3(*p));
            hi = hi.max(v3(*p));
        }
        if lo.x > hi.x {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            (lo, hi)
        }
    }
}

#[cfg(test)]
mod channel_tests {
    use super::*;

    /// A map whose LEDs carry their output loads as one part per channel, each limited to its
    /// LEDs' share of the board's limit.
    #[test]
    fn channels_become_parts_with_their_share_of_the_limit() {
        let led = |i: usize, ch: usize, ma: f64| MapLed {
            index: i,
            channel: Some(ch),
            channel_ma: Some([ma; 3]),
            ..MapLed::default()
        };
        let file = LedMapFile {
            format: crate::ledmap::FORMAT.into(),
            units: "mm".into(),
            color_order: "GRB".into(),
            limit_a: Some(1.0),
            leds: vec![led(0, 0, 10.0), led(1, 0, 10.0), led(2, 1, 20.0)],
            mesh: MapMesh::default(),
        };
        let m = LedMap::parse(&serde_json::to_string(&file).unwrap()).unwrap();
        assert_eq!(m.parts.len(), 2);
        assert_eq!((m.parts[0].leds.clone(), m.parts[0].channel), (0..2, 0));
        assert_eq!((m.parts[1].leds.clone(), m.parts[1].channel), (2..3, 1));
        assert!((m.parts[0].limit_a.unwrap() - 0.5).abs() < 1e-12);
        assert!((m.parts[1].limit_a.unwrap() - 0.5).abs() < 1e-12);
    }
}
