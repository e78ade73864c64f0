//! Assembly files (`pcbend-assembly-1`): several LED maps placed in space by a rigid
//! transform each, lit as one object — the paper's torus of four *sqtorus* tiles (§5.3),
//! "driven in parallel by the controller, but \[appearing\] as a single sequence of 2712 LEDs
//! to the shader interface". This module owns the schema and the union of the parts' maps;
//! `crate::light::map` reads the part files and validates the result, `ring` writes
//! assemblies of N rotated copies (`pcbend assemble`).
//!
//! ```json
//! { "format": "pcbend-assembly-1",
//!   "parts": [
//!     { "map": "tile.leds.json", "channel": 0 },
//!     { "map": "tile.leds.json", "channel": 1,
//!       "transform": { "rotate_axis": [0, 0, 1], "rotate_deg": 90,
//!                      "centre": [52.9, 0.92, -14.1], "translate": [0, 0, 0] } } ] }
//! ```
//!
//! `map` is relative to the assembly file's folder (or absolute). A transform is either
//! `rotate_axis` + `rotate_deg` (right-handed, about the line through `centre`, default the
//! origin) then `translate`, or `matrix`: three rows `[r0, r1, r2, t]` of a rigid map
//! `p' = R p + t` (R a rotation). `channel` is the controller output the part's chain is
//! wired to (default 0); parts on one channel are daisy-chained in parts order.
//!
//! The union keeps the parts' order: part k's LEDs follow part k−1's, so the sequence (and
//! the shader's `led.index`) is 0..N−1 over the whole object. Positions, module positions and
//! normals are transformed; board positions and references stay those of the LED's own
//! board; faces and patches are renumbered into the union. The union mesh joins the parts
//! where their boundaries meet: a boundary vertex within [`SEAM_TOLERANCE_MM`] of an earlier
//! part's boundary vertex becomes that vertex, so geodesics cross the seams (the four tiles
//! of the torus make one closed surface). The current limit is the sum of the parts' limits
//! (each tile has its own feed); the light tools also keep every part under its own limit.

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use std::ops::Range;

use super::{LedMapFile, MapLed, MapMesh};

/// The format this version writes and reads.
pub const FORMAT: &str = "pcbend-assembly-1";

/// Two parts' boundary vertices closer than this are one vertex of the union mesh, and two
/// copies' boundary loops closer than this join (`ring`). The paper meshes are written to
/// 6 significant digits (≈ 1e-4 mm at 200 mm), well inside it; LEDs sit at least a mill
/// clearance (1 mm) from any edge, far outside it.
pub const SEAM_TOLERANCE_MM: f64 = 0.01;

/// A whole assembly file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssemblyFile {
    pub format: String,
    pub parts: Vec<Part>,
}

/// One part: an LED map, where it goes, and the controller output its chain is on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// The part's LED map (`NAME.leds.json`), relative to the assembly file's folder.
    pub map: String,
    #[serde(default)]
    pub transform: Transform,
    #[serde(default)]
    pub channel: usize,
}

/// A part's rigid transform as written (see the module docs); the identity when empty.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transform {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_axis: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate_deg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translate: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<[[f64; 4]; 3]>,
}

/// A rigid map `p ↦ r·p + t` (r a proper rotation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid3 {
    pub r: DMat3,
    pub t: DVec3,
}

impl Rigid3 {
    pub const IDENTITY: Rigid3 = Rigid3 {
        r: DMat3::IDENTITY,
        t: DVec3::ZERO,
    };

    /// The rotation by `deg` degrees (right-handed) about the line through `centre` along
    /// `axis` (unit length).
    pub fn about(axis: DVec3, deg: f64, centre: DVec3) -> Rigid3 {
        let r = DMat3::from_axis_angle(axis, deg.to_radians());
        Rigid3 {
            r,
            t: centre - r * centre,
        }
    }

    pub fn point(&self, p: DVec3) -> DVec3 {
        self.r * p + self.t
    }

    pub fn vector(&self, v: DVec3) -> DVec3 {
        self.r * v
    }
}

/// Largest deviation of a matrix from a rotation accepted in `matrix` (entries of `RᵀR − I`).
const ROTATION_TOLERANCE: f64 = 1e-6;

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Transform {
    /// The rigid map this transform describes, or what is wrong with it.
    pub fn rigid(&self) -> Result<Rigid3, String> {
        if let Some(m) = &self.matrix {
            if self.rotate_axis.is_some()
                || self.rotate_deg.is_some()
                || self.centre.is_some()
                || self.translate.is_some()
            {
                return Err(
                    "give either `matrix` or rotate_axis/rotate_deg/centre/translate, not both"
                        .into(),
                );
            }
            if !m.iter().all(|row| finite(row)) {
                return Err("`matrix` has a non-finite entry".into());
            }
            let r = DMat3::from_cols_array_2d(&[
                [m[0][0], m[1][0], m[2][0]],
                [m[0][1], m[1][1], m[2][1]],
                [m[0][2], m[1][2], m[2][2]],
            ]);
            let dev = (r.transpose() * r - DMat3::IDENTITY)
                .to_cols_array()
                .iter()
                .fold(0.0f64, |a, x| a.max(x.abs()));
            if dev > ROTATION_TOLERANCE || r.determinant() <= 0.0 {
                return Err(format!(
                    "`matrix` is not a rigid transform: its 3×3 part must be a rotation (RᵀR = I within {ROTATION_TOLERANCE}, determinant +1; found deviation {dev:.2e}, determinant {:.6})",
                    r.determinant()
                ));
            }
            return Ok(Rigid3 {
                r,
                t: DVec3::new(m[0][3], m[1][3], m[2][3]),
            });
        }
        let deg = self.rotate_deg.unwrap_or(0.0);
        let centre = DVec3::from(self.centre.unwrap_or([0.0; 3]));
        let translate = DVec3::from(self.translate.unwrap_or([0.0; 3]));
        if !deg.is_finite() || !centre.is_finite() || !translate.is_finite() {
            return Err("the transform has a non-finite number".into());
        }
        let rot = match self.rotate_axis {
            Some(a) => {
                let a = DVec3::from(a);
                if !a.is_finite() || a.length() < 1e-12 {
                    return Err(format!("rotate_axis {:?} is not a direction", a.to_array()));
                }
                Rigid3::about(a.normalize(), deg, centre)
            }
            None if deg != 0.0 => {
                return Err("rotate_deg needs a rotate_axis".into());
            }
            None => Rigid3::IDENTITY,
        };
        Ok(Rigid3 {
            r: rot.r,
            t: rot.t + translate,
        })
    }
}

impl AssemblyFile {
    /// Parses assembly JSON text (format [`FORMAT`], at least one part).
    pub fn parse(text: &str) -> Result<Self, String> {
        let a: AssemblyFile =
            serde_json::from_str(text).map_err(|e| format!("invalid assembly JSON: {e}"))?;
        if a.format != FORMAT {
            return Err(format!(
                "unsupported assembly format {:?} (this pcbend reads {FORMAT})",
                a.format
            ));
        }
        if a.parts.is_empty() {
            return Err("the assembly lists no parts".into());
        }
        Ok(a)
    }

    /// The assembly file's text (an error, never an empty file, if serialising failed).
    pub fn json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self).map(|s| s + "\n")
    }
}

/// True when JSON text names an assembly format, this one or another version (how `pcbend
/// light` tells an assembly from an LED map: by its `format` key, not its file name; another
/// version then fails in [`AssemblyFile::parse`] saying which one this pcbend reads).
pub fn is_assembly(text: &str) -> bool {
    #[derive(Deserialize)]
    struct Head {
        #[serde(default)]
        format: String,
    }
    serde_json::from_str::<Head>(text).is_ok_and(|h| h.format.starts_with("pcbend-assembly"))
}

/// A part as the union places it: its map (LEDs in chain order, indices 0..n−1), where it
/// goes, and its channel.
#[derive(Clone, Copy, Debug)]
pub struct PlacedMap<'a> {
    pub map: &'a LedMapFile,
    pub at: Rigid3,
    pub channel: usize,
}

/// What the union remembers of each part: its LEDs in the sequence, its channel, its limit.
#[derive(Clone, Debug, PartialEq)]
pub struct PartInfo {
    pub leds: Range<usize>,
    pub channel: usize,
    pub limit_a: Option<f64>,
}

/// The parts' maps as one map, plus what each part contributed.
#[derive(Clone, Debug)]
pub struct Union {
    pub map: LedMapFile,
    pub parts: Vec<PartInfo>,
}

fn r3(v: DVec3) -> [f64; 3] {
    v.to_array().map(crate::geom::round_nm)
}

/// The mesh's boundary edges (those of one face), directed as that face runs them, in face
/// order.
pub fn boundary_edges(mesh: &MapMesh) -> Vec<(usize, usize)> {
    let mut count = std::collections::BTreeMap::<(usize, usize), usize>::new();
    let directed = || {
        mesh.faces
            .iter()
            .flat_map(|f| (0..3).map(move |k| (f[k], f[(k + 1) % 3])))
    };
    for (a, b) in directed() {
        *count.entry((a.min(b), a.max(b))).or_default() += 1;
    }
    directed()
        .filter(|&(a, b)| count[&(a.min(b), a.max(b))] == 1)
        .collect()
}

/// Vertices on the mesh boundary, as a mask.
pub fn boundary_vertices(mesh: &MapMesh) -> Vec<bool> {
    let mut on = vec![false; mesh.vertices.len()];
    for (a, b) in boundary_edges(mesh) {
        on[a] = true;
        on[b] = true;
    }
    on
}

/// Joins the parts into one map (see the module docs). The parts' LEDs must be in chain
/// order with indices 0..n−1 (as `crate::light::map` validates them).
pub fn union(parts: &[PlacedMap]) -> Result<Union, String> {
    let first = parts.first().ok_or("the assembly lists no parts")?;
    let mut out = LedMapFile {
        format: super::FORMAT.into(),
        units: first.map.units.clone(),
        color_order: first.map.color_order.clone(),
        limit_a: Some(0.0),
        leds: Vec::new(),
        mesh: MapMesh::default(),
    };
    let mut infos = Vec::with_capacity(parts.len());
    // boundary vertices of the parts so far, in the union's numbering (joined in order)
    let mut seam: Vec<(DVec3, usize)> = Vec::new();
    let mut patches = 0;
    for (k, p) in parts.iter().enumerate() {
        let m = p.map;
        if m.units != out.units || m.color_order != out.color_order {
            return Err(format!(
                "part {k} is in {} / {} but part 0 in {} / {}: the parts must share units and colour order",
                m.units, m.color_order, out.units, out.color_order
            ));
        }
        let f0 = out.mesh.faces.len();
        let on_boundary = boundary_vertices(&m.mesh);
        let mut index = Vec::with_capacity(m.mesh.vertices.len());
        let mut new_seam = Vec::new();
        for (i, v) in m.mesh.vertices.iter().enumerate() {
            let q = p.at.point(DVec3::from(*v));
            let joined = on_boundary[i]
                .then(|| {
                    seam.iter()
                        .find(|(s, _)| s.distance(q) <= SEAM_TOLERANCE_MM)
                        .map(|&(_, j)| j)
                })
                .flatten();
            index.push(joined.unwrap_or_else(|| {
                out.mesh.vertices.push(r3(q));
                let j = out.mesh.vertices.len() - 1;
                if on_boundary[i] {
                    new_seam.push((q, j));
                }
                j
            }));
        }
        seam.extend(new_seam);
        out.mesh
            .faces
            .extend(m.mesh.faces.iter().map(|f| f.map(|v| index[v])));
        if m.mesh.normals.len() == m.mesh.faces.len() {
            out.mesh
                .normals
                .extend((m.mesh.normals.iter()).map(|n| r3(p.at.vector(DVec3::from(*n)))));
        }
        let start = out.leds.len();
        for l in &m.leds {
            let pt = |v: [f64; 3]| r3(p.at.point(DVec3::from(v)));
            out.leds.push(MapLed {
                index: out.leds.len(),
                patch: patches + l.patch,
                face: f0 + l.face,
                position: pt(l.position),
                normal: r3(p.at.vector(DVec3::from(l.normal))),
                module_position: l.module_position.map(pt),
                ..l.clone()
            });
        }
        patches += m.leds.iter().map(|l| l.patch + 1).max().unwrap_or(0);
        out.limit_a = out.limit_a.zip(m.limit_a).map(|(a, b)| a + b);
        infos.push(PartInfo {
            leds: start..out.leds.len(),
            channel: p.channel,
            limit_a: m.limit_a,
        });
    }
    if out.mesh.normals.len() != out.mesh.faces.len() {
        out.mesh.normals.clear(); // some part had none: the reader computes them all
    }
    Ok(Union {
        map: out,
        parts: infos,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square of two triangles in the z = 0 plane with one LED each, from x0 to x0 + 10.
    fn square(x0: f64, limit: f64) -> LedMapFile {
        let led = |i: usize, x: f64| MapLed {
            index: i,
            reference: format!("D{}", i + 1),
            face: i,
            position: [x, 5.0, 0.0],
            normal: [0.0, 0.0, 1.0],
            module_position: Some([x, 4.0, 0.0]),
            ..MapLed::default()
        };
        LedMapFile {
            format: super::super::FORMAT.into(),
            units: "mm".into(),
            color_order: "GRB".into(),
            limit_a: Some(limit),
            leds: vec![led(0, x0 + 3.0), led(1, x0 + 7.0)],
            mesh: MapMesh {
                vertices: vec![
                    [x0, 0.0, 0.0],
                    [x0 + 10.0, 0.0, 0.0],
                    [x0 + 10.0, 10.0, 0.0],
                    [x0, 10.0, 0.0],
                ],
                faces: vec![[0, 1, 2], [0, 2, 3]],
                normals: vec![[0.0, 0.0, 1.0]; 2],
            },
        }
    }

    #[test]
    fn transforms_parse_and_refuse_non_rigid_matrices() {
        let t: Transform = serde_json::from_str(
            r#"{"rotate_axis":[0,0,2],"rotate_deg":90,"centre":[1,0,0],"translate":[0,0,5]}"#,
        )
        .unwrap();
        let r = t.rigid().unwrap();
        // (2,0,0) is 1 from the centre along x: a quarter turn puts it at (1,1,0), then up 5
        assert!(
            r.point(DVec3::new(2.0, 0.0, 0.0))
                .distance(DVec3::new(1.0, 1.0, 5.0))
                < 1e-12
        );
        assert!(r.vector(DVec3::X).distance(DVec3::Y) < 1e-12);
        let m: Transform =
            serde_json::from_str(r#"{"matrix":[[0,-1,0,1],[1,0,0,2],[0,0,1,3]]}"#).unwrap();
        let r = m.rigid().unwrap();
        assert!(r.point(DVec3::X).distance(DVec3::new(1.0, 3.0, 3.0)) < 1e-12);
        let scaled: Transform =
            serde_json::from_str(r#"{"matrix":[[2,0,0,0],[0,1,0,0],[0,0,1,0]]}"#).unwrap();
        assert!(scaled.rigid().unwrap_err().contains("not a rigid"));
        let mirror: Transform =
            serde_json::from_str(r#"{"matrix":[[-1,0,0,0],[0,1,0,0],[0,0,1,0]]}"#).unwrap();
        assert!(mirror.rigid().unwrap_err().contains("determinant"));
        let no_axis: Transform = serde_json::from_str(r#"{"rotate_deg":10}"#).unwrap();
        assert!(no_axis.rigid().unwrap_err().contains("rotate_axis"));
        assert_eq!(Transform::default().rigid().unwrap(), Rigid3::IDENTITY);
        assert!(serde_json::from_str::<Transform>(r#"{"rotate":[1,0,0]}"#).is_err());
    }

    #[test]
    fn files_parse_and_are_told_apart_from_maps() {
        let text = r#"{"format":"pcbend-assembly-1","parts":[{"map":"a.leds.json"}]}"#;
        assert!(is_assembly(text));
        let a = AssemblyFile::parse(text).unwrap();
        assert_eq!(a.parts[0].channel, 0);
        assert_eq!(AssemblyFile::parse(&a.json().unwrap()).unwrap(), a);
        assert!(!is_assembly(r#"{"format":"pcbend-ledmap-2","leds":[]}"#));
        assert!(AssemblyFile::parse(r#"{"format":"pcbend-assembly-1","parts":[]}"#).is_err());
        let v7 = text.replace("-1\"", "-7\"");
        assert!(is_assembly(&v7));
        assert!(
            AssemblyFile::parse(&v7)
                .unwrap_err()
                .contains("reads pcbend-assembly-1")
        );
    }

    /// The union of `a` where it is and `b` moved by `at` on `channel` (`a` on channel 0).
    fn pair(a: &LedMapFile, b: &LedMapFile, at: Rigid3, channel: usize) -> Result<Union, String> {
        union(&[
            PlacedMap {
                map: a,
                at: Rigid3::IDENTITY,
                channel: 0,
            },
            PlacedMap {
                map: b,
                at,
                channel,
            },
        ])
    }

    #[test]
    fn union_concatenates_transforms_and_joins_seams() {
        // two squares side by side: the second is the first moved 10 mm along x, so they
        // share an edge (two vertices) and the union has 6 vertices, not 8
        let a = square(0.0, 1.5);
        let moved = Rigid3 {
            r: DMat3::IDENTITY,
            t: DVec3::new(10.0, 0.0, 0.0),
        };
        let u = pair(&a, &a, moved, 1).unwrap();
        let m = &u.map;
        assert_eq!(m.leds.len(), 4);
        assert_eq!(
            m.leds.iter().map(|l| l.index).collect::<Vec<_>>(),
            vec![0, 1, 2, 3]
        );
        assert_eq!(m.leds[2].position, [13.0, 5.0, 0.0]);
        assert_eq!(m.leds[2].module_position, Some([13.0, 4.0, 0.0]));
        assert_eq!(m.leds[3].face, 3);
        assert_eq!(m.leds[3].patch, 1);
        assert_eq!(m.leds[3].reference, "D2");
        assert_eq!(m.mesh.vertices.len(), 6);
        assert_eq!(m.mesh.faces.len(), 4);
        assert_eq!(m.mesh.faces[2], [1, 4, 5]);
        assert_eq!(m.mesh.faces[3], [1, 5, 2]);
        assert_eq!(m.limit_a, Some(3.0));
        assert_eq!(u.parts[1].leds, 2..4);
        assert_eq!(u.parts[1].channel, 1);
        // apart by more than the tolerance: no join
        let apart = Rigid3 {
            r: DMat3::IDENTITY,
            t: DVec3::new(10.0 + 2.0 * SEAM_TOLERANCE_MM, 0.0, 0.0),
        };
        let u = pair(&a, &a, apart, 0).unwrap();
        assert_eq!(u.map.mesh.vertices.len(), 8);
        // a part without a limit: the assembly has none
        let mut b = square(0.0, 1.0);
        b.limit_a = None;
        let u = pair(&a, &b, moved, 0).unwrap();
        assert_eq!(u.map.limit_a, None);
        b.color_order = "RGB".into();
        let e = pair(&a, &b, moved, 0).unwrap_err();
        assert!(e.contains("colour order"), "{e}");
    }
}
