//! The LED map written beside the board (`<board>.leds.json` and `.csv`): every LED in chain
//! order with its place on the flat board and on the folded object. This module owns the
//! file's schema: the writer here and the light tools (`crate::light::map`) use the same
//! types, so a field can only be added in one place.
//!
//! Positions are those of the LED itself (the light source), not of its module: the 3D
//! position comes from the fold-back map — barycentric coordinates of the LED centre in its
//! face's untrimmed flat triangle, applied to the mesh triangle; the normal is the face's
//! outward normal. The module centre is kept as `module_board` / `module_position`. The
//! mesh is included so effects can use the surface.
//!
//! Format versions: `pcbend-ledmap-2` (this writer) added `module_board`,
//! `module_position`, `channel_ma` and the board's `limit_a`, and moved `board`/`position` from the module centre to
//! the LED centre. `pcbend-ledmap-1` files still read (the new fields are then absent).
//!
//! Several maps placed in space and lit as one object are an assembly file
//! (`pcbend-assembly-1`, [`object`]); [`ring`] makes one of N rotated copies of a tile.

use serde::{Deserialize, Serialize};

pub mod object;
// `pcbend assemble` (light::tile) is its only user: a command-line tool
#[cfg(feature = "cli")]
pub(crate) mod ring;

use crate::circuit::Led;
use crate::mesh::Mesh;
use crate::unfold::Sheet;

/// The format this version writes.
pub(crate) const FORMAT: &str = "pcbend-ledmap-2";
/// Every format this version reads.
pub(crate) const READS: [&str; 2] = ["pcbend-ledmap-1", FORMAT];

/// One LED of the chain (positions in mm, 0-based indices).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapLed {
    pub index: usize,
    #[serde(default)]
    pub reference: String,
    #[serde(default)]
    pub patch: usize,
    pub face: usize,
    /// Board position of the LED centre (sheet mm, y up; KiCad's page coordinates differ by
    /// the writer's offset and the flipped y).
    #[serde(default)]
    pub board: [f64; 2],
    /// Module angle on the board, degrees CCW in [0, 360).
    #[serde(default)]
    pub angle: f64,
    /// The LED centre on the folded object.
    pub position: [f64; 3],
    /// Outward normal of its face.
    pub normal: [f64; 3],
    /// Module centre on the board and on the object.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub module_board: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub module_position: Option<[f64; 3]>,
    /// Current of each colour channel (R, G, B) at full brightness, mA (module data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel_ma: Option<[f64; 3]>,
    /// The controller output (0-based, as the assembly file's `channel` counts them; header
    /// `J<channel+1>`) and the LED's 0-based index on it; written when the board has
    /// `--outputs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel_index: Option<usize>,
}

/// The triangle mesh the LEDs sit on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MapMesh {
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<[usize; 3]>,
    /// Outward face normals (computed by readers when absent).
    #[serde(default)]
    pub normals: Vec<[f64; 3]>,
}

/// A whole map file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LedMapFile {
    /// [`FORMAT`] when written; empty when a hand-made file leaves it out.
    #[serde(default)]
    pub format: String,
    #[serde(default = "millimetres")]
    pub units: String,
    /// Colour order of the chip on the wire.
    #[serde(default = "grb")]
    pub color_order: String,
    /// The most current the board may draw (its power budget), A: the light tools' default
    /// current limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_a: Option<f64>,
    pub leds: Vec<MapLed>,
    #[serde(default)]
    pub mesh: MapMesh,
}

fn millimetres() -> String {
    "mm".into()
}

/// Colour order on the wire of both supported LEDs.
fn grb() -> String {
    "GRB".into()
}

impl LedMapFile {
    /// Parses map JSON text of any format in [`READS`] (or none named).
    pub fn parse(text: &str) -> Result<Self, String> {
        let m: LedMapFile =
            serde_json::from_str(text).map_err(|e| format!("invalid LED map JSON: {e}"))?;
        if !m.format.is_empty() && !READS.contains(&m.format.as_str()) {
            return Err(format!(
                "unsupported map format {:?} (this pcbend reads {})",
                m.format,
                READS.join(", ")
            ));
        }
        Ok(m)
    }
}

fn r6(x: f64) -> f64 {
    crate::geom::round_nm(x)
}

fn r6_3(v: glam::DVec3) -> [f64; 3] {
    [r6(v.x), r6(v.y), r6(v.z)]
}

/// Gives every LED its index on its channel (the map lists them in chain order, each
/// channel's LEDs one after the other).
pub(crate) fn number_channels(m: &mut LedMapFile) {
    let mut next = std::collections::BTreeMap::<usize, usize>::new();
    for l in &mut m.leds {
        if let Some(ch) = l.channel {
            let k = next.entry(ch).or_default();
            l.channel_index = Some(*k);
            *k += 1;
        }
    }
}

/// Strips the channels from a map of a board without `--outputs`: its patches are cabled
/// into one chain, so every LED is on one output and the file stays as it was.
pub(crate) fn without_channels(m: &mut LedMapFile) {
    for l in &mut m.leds {
        l.channel = None;
        l.channel_index = None;
    }
}

pub fn build(mesh: &Mesh, sheet: &Sheet, leds: &[Led], limit_a: Option<f64>) -> LedMapFile {
    let out = leds
        .iter()
        .map(|l| {
            let n = mesh.face_normal(l.face);
            MapLed {
                index: l.index,
                reference: l.reference.clone(),
                patch: l.patch,
                face: l.face,
                board: [r6(l.light[0]), r6(l.light[1])],
                angle: r6(l.angle.rem_euclid(360.0)),
                position: r6_3(sheet.to_mesh(mesh, l.face, l.light.into())),
                normal: r6_3(n),
                module_board: Some([r6(l.at[0]), r6(l.at[1])]),
                module_position: Some(r6_3(sheet.to_mesh(mesh, l.face, l.at.into()))),
                channel_ma: l.channel_ma,
                channel: Some(l.channel),
                channel_index: None,
            }
        })
        .collect();
    LedMapFile {
        format: FORMAT.into(),
        units: millimetres(),
        color_order: grb(),
        limit_a,
        leds: out,
        mesh: MapMesh {
            vertices: mesh.vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
            faces: mesh.faces.clone(),
            normals: (0..mesh.faces.len())
                .map(|f| r6_3(mesh.face_normal(f)))
                .collect(),
        },
    }
}

/// The map as the JSON file holds it. (Serialising plain numbers and strings does not fail;
/// if it ever did, the caller says so rather than writing an empty map.)
pub fn json(m: &LedMapFile) -> Result<String, serde_json::Error> {
    serde_json::to_string_pretty(m).map(|s| s + "\n")
}

pub(crate) fn csv(m: &LedMapFile) -> String {
    let mut s = String::from("index,reference,patch,face,board_x,board_y,angle,x,y,z,nx,ny,nz\n");
    for l in &m.leds {
        s += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            l.index,
            l.reference,
            l.patch,
            l.face,
            l.board[0],
            l.board[1],
            l.angle,
            l.position[0],
            l.position[1],
            l.position[2],
            l.normal[0],
            l.normal[1],
            l.normal[2]
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_version_1_and_2_and_refuses_others() {
        let v1 = r#"{"format":"pcbend-ledmap-1","units":"mm","color_order":"GRB",
            "leds":[{"index":0,"reference":"D1","patch":0,"face":0,"board":[1,2],"angle":0,
            "position":[0,0,0],"normal":[0,0,1]}],"mesh":{"vertices":[],"faces":[]}}"#;
        let m = LedMapFile::parse(v1).unwrap();
        assert_eq!(m.leds[0].module_board, None);
        let back = LedMapFile::parse(
            &json(&LedMapFile {
                format: FORMAT.into(),
                ..m.clone()
            })
            .unwrap(),
        )
        .unwrap();
        assert_eq!(back.leds, m.leds);
        assert!(LedMapFile::parse(&v1.replace("ledmap-1", "ledmap-9")).is_err());
        // a bare list of LEDs (hand-made) reads with the defaults
        let bare = LedMapFile::parse(
            r#"{"leds":[{"index":0,"face":0,"position":[0,0,0],"normal":[0,0,1]}]}"#,
        )
        .unwrap();
        assert_eq!(bare.color_order, "GRB");
        assert_eq!(bare.units, "mm");
    }
}
