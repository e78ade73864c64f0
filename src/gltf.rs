//! The folded object as a glTF 2.0 binary file (`--glb FILE`, Khronos glTF 2.0 §4.4 "GLB File
//! Format Specification"): what a maker opens in any 3D viewer to check fit and look before
//! ordering. One node per face holds that face's board piece at its folded pose — the trimmed
//! triangle on the mesh, thickened by the board's thickness outward (the support is inside) —
//! one node per LED holds the LED package (its footprint's courtyard box, the part's height)
//! on the board's top, and the support and the diffuser are nodes of their own.
//!
//! Units: the file's scene is in millimetres under one root node scaled by 0.001, since glTF
//! counts metres. Normals are left out: glTF's viewers then shade flat (spec §3.7.2.1), which is
//! what a faceted board is. The same inputs give the same bytes (no time stamps, f32 rounding
//! is deterministic, JSON keys in a fixed order).

use glam::{DMat3, DQuat, DVec2, DVec3};
use serde_json::{Value, json};

use crate::ledmap::LedMapFile;
use crate::mesh::Mesh;
use crate::support::TriMesh;
use crate::unfold::Sheet;

/// The LED package as drawn: a box `size` (mm, in the module's frame: x along the module's
/// angle) and `height` above the board's top.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Package {
    pub min: DVec2,
    pub max: DVec2,
    pub height: f64,
}

/// What goes into the file.
pub(crate) struct Object<'a> {
    pub mesh: &'a Mesh,
    pub sheet: &'a Sheet,
    pub leds: &'a LedMapFile,
    pub package: Package,
    pub thickness: f64,
    pub support: Option<&'a TriMesh>,
    pub diffuser: Option<&'a TriMesh>,
}

/// Vertex positions and triangles of one glTF mesh.
struct Geometry {
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
}

fn f32s(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.y as f32, p.z as f32]
}

/// A face's board piece: the trimmed triangle on the mesh (bottom) and `t` further out (top),
/// relative to the returned origin (the bottom's centroid, which the face's node carries in
/// full precision: glTF stores vertices as f32, and small local coordinates keep its rounding
/// to a few 1e-7 mm).
fn slab(o: &Object, face: usize, trimmed: &[DVec2; 3]) -> (DVec3, Geometry) {
    let n = o.mesh.face_normal(face);
    let bottom = trimmed.map(|q| o.sheet.to_mesh(o.mesh, face, q));
    let origin = (bottom[0] + bottom[1] + bottom[2]) / 3.0;
    let top = bottom.map(|p| p + n * o.thickness);
    let g = Geometry {
        positions: (bottom.iter().chain(&top))
            .map(|&p| f32s(p - origin))
            .collect(),
        indices: prism(3),
    };
    (origin, g)
}

/// The triangles of a prism over an `n`-gon whose bottom ring (vertices 0..n) runs
/// counter-clockwise seen from outside the top, top ring n..2n above it: all facing out —
/// the top fanned, the bottom reversed, each side as two.
fn prism(n: u32) -> Vec<u32> {
    let mut t = Vec::new();
    for k in 1..n - 1 {
        t.extend([n, n + k, n + k + 1]);
        t.extend([0, k + 1, k]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        t.extend([i, j, j + n, i, j + n, i + n]);
    }
    t
}

/// The package box in its own frame: x, y on the board, z up from the board's top (which the
/// node puts at the board's thickness).
fn package_box(p: Package, thickness: f64) -> Geometry {
    let (lo, hi) = (p.min, p.max);
    let z = [thickness, thickness + p.height];
    let mut positions = Vec::new();
    for &zz in &z {
        for (x, y) in [(lo.x, lo.y), (hi.x, lo.y), (hi.x, hi.y), (lo.x, hi.y)] {
            positions.push([x as f32, y as f32, zz as f32]);
        }
    }
    Geometry {
        positions,
        indices: prism(4),
    }
}

fn trimesh(m: &TriMesh) -> Geometry {
    Geometry {
        positions: m.vertices.iter().map(|&p| f32s(p)).collect(),
        indices: (m.triangles.iter())
            .flat_map(|t| t.map(|i| i as u32))
            .collect(),
    }
}

/// The rotation that takes the package's frame to the LED's: z along the face's outward
/// normal, x along the module's angle on the sheet, folded with the face.
fn led_rotation(o: &Object, face: usize, board: DVec2, angle_deg: f64) -> DQuat {
    use crate::fmath::Det as _;
    let (s, c) = angle_deg.to_radians().sin_cos_det();
    let at = o.sheet.to_mesh(o.mesh, face, board);
    let z = o.mesh.face_normal(face);
    let x = (o.sheet.to_mesh(o.mesh, face, board + DVec2::new(c, s)) - at).normalize();
    let x = (x - z * x.dot(z)).normalize();
    DQuat::from_mat3(&DMat3::from_cols(x, z.cross(x), z))
}

/// Buffers, views and accessors of the meshes, in the order given.
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(json!({
            "buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target,
        }));
        self.views.len() - 1
    }

    /// A mesh of `g` with `material`; its index.
    fn mesh(&mut self, name: &str, g: &Geometry, material: usize) -> usize {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        let mut pos = Vec::with_capacity(12 * g.positions.len());
        for p in &g.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
                pos.extend(p[k].to_le_bytes());
            }
        }
        let idx: Vec<u8> = g.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        // 34962 ARRAY_BUFFER, 34963 ELEMENT_ARRAY_BUFFER; 5126 FLOAT, 5125 UNSIGNED_INT
        let pv = self.view(&pos, 34962);
        let iv = self.view(&idx, 34963);
        self.accessors.push(json!({
            "bufferView": pv, "componentType": 5126, "count": g.positions.len(),
            "type": "VEC3", "min": lo, "max": hi,
        }));
        self.accessors.push(json!({
            "bufferView": iv, "componentType": 5125, "count": g.indices.len(), "type": "SCALAR",
        }));
        let n = self.accessors.len();
        self.meshes.push(json!({
            "name": name,
            "primitives": [{ "attributes": { "POSITION": n - 2 }, "indices": n - 1,
                             "material": material, "mode": 4 }],
        }));
        self.meshes.len() - 1
    }
}

/// Material indices.
const BOARD: usize = 0;
const LED: usize = 1;
const SUPPORT: usize = 2;
const DIFFUSER: usize = 3;

fn materials() -> Value {
    json!([
        { "name": "board (green solder mask)",
          "pbrMetallicRoughness": { "baseColorFactor": [0.05, 0.32, 0.12, 1.0],
                                    "metallicFactor": 0.0, "roughnessFactor": 0.6 } },
        { "name": "LED package",
          "pbrMetallicRoughness": { "baseColorFactor": [0.92, 0.92, 0.88, 1.0],
                                    "metallicFactor": 0.0, "roughnessFactor": 0.4 } },
        { "name": "support (printed)",
          "pbrMetallicRoughness": { "baseColorFactor": [0.55, 0.55, 0.58, 1.0],
                                    "metallicFactor": 0.0, "roughnessFactor": 0.8 } },
        { "name": "diffuser (printed, translucent)", "alphaMode": "BLEND", "doubleSided": true,
          "pbrMetallicRoughness": { "baseColorFactor": [0.95, 0.95, 0.95, 0.35],
                                    "metallicFactor": 0.0, "roughnessFactor": 0.9 } },
    ])
}

/// The GLB file's bytes.
pub(crate) fn glb(o: &Object) -> Vec<u8> {
    let mut b = Builder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
        meshes: Vec::new(),
    };
    let mut nodes: Vec<Value> = Vec::new();
    // node 0: the root (mm → m); its children are the groups
    nodes.push(Value::Null);
    let mut groups = Vec::new();

    let mut faces = Vec::new();
    for patch in &o.sheet.patches {
        for f in &patch.faces {
            let (origin, g) = slab(o, f.face, &f.trimmed);
            let m = b.mesh(&format!("face {}", f.face), &g, BOARD);
            faces.push(nodes.len());
            nodes.push(json!({
                "name": format!("face {}", f.face),
                "mesh": m,
                "translation": [origin.x, origin.y, origin.z],
            }));
        }
    }
    groups.push(nodes.len());
    nodes.push(json!({ "name": "board", "children": faces }));

    if !o.leds.leds.is_empty() {
        let m = b.mesh("LED package", &package_box(o.package, o.thickness), LED);
        let mut leds = Vec::new();
        for l in &o.leds.leds {
            let q = led_rotation(o, l.face, DVec2::from(l.board), l.angle);
            leds.push(nodes.len());
            nodes.push(json!({
                "name": if l.reference.is_empty() { format!("LED {}", l.index) } else { l.reference.clone() },
                "mesh": m,
                "translation": l.position,
                "rotation": [q.x, q.y, q.z, q.w],
            }));
        }
        groups.push(nodes.len());
        nodes.push(json!({ "name": "LEDs", "children": leds }));
    }
    for (name, part, material) in [
        ("support", o.support, SUPPORT),
        ("diffuser", o.diffuser, DIFFUSER),
    ] {
        if let Some(t) = part {
            let m = b.mesh(name, &trimesh(t), material);
            groups.push(nodes.len());
            nodes.push(json!({ "name": name, "mesh": m }));
        }
    }
    nodes[0] = json!({ "name": "pcbend (mm)", "scale": [0.001, 0.001, 0.001], "children": groups });

    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    let doc = json!({
        "asset": { "version": "2.0", "generator": concat!("pcbend ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "name": "folded object", "nodes": [0] }],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": materials(),
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{ "byteLength": b.bin.len() }],
    });
    let mut text = serde_json::to_vec(&doc).unwrap_or_default();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + b.bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend((b.bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(b.bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prisms_are_closed_and_consistently_oriented() {
        // every edge of the triangles is used once each way
        for n in [3, 4] {
            let mut edges = std::collections::BTreeMap::new();
            let t = prism(n);
            assert_eq!(t.len() as u32, 3 * (2 * (n - 2) + 2 * n));
            for t in t.chunks(3) {
                for k in 0..3 {
                    *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
                }
            }
            for (&(a, b), &c) in &edges {
                assert_eq!(c, 1, "edge {a}-{b}");
                assert_eq!(edges.get(&(b, a)), Some(&1), "edge {b}-{a}");
            }
        }
    }

    #[test]
    fn the_top_faces_up_and_a_side_faces_out() {
        let p = package_box(
            Package {
                min: DVec2::splat(-0.5),
                max: DVec2::splat(0.5),
                height: 0.7,
            },
            0.6,
        );
        let v = |i: u32| {
            let q = p.positions[i as usize];
            DVec3::new(q[0] as f64, q[1] as f64, q[2] as f64)
        };
        let normal = |t: &[u32]| (v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0]));
        assert!(normal(&p.indices[0..3]).z > 0.0, "the top faces up");
        assert!(normal(&p.indices[3..6]).z < 0.0, "the bottom faces down");
        let side = &p.indices[12..15]; // the side over the edge at y = −0.5
        assert!(normal(side).y < 0.0, "the side faces out");
        // the package rests on the board's top and rises by its height
        assert!((v(0).z - 0.6).abs() < 1e-6 && (v(4).z - 1.3).abs() < 1e-6);
    }
}
