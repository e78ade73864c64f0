//! `--glb FILE`: the folded object as glTF 2.0 binary, read back here with nothing but the
//! spec (header, JSON chunk, BIN chunk): its nodes, every LED where the LED map puts it, every
//! board piece on its mesh face (within the fold-back tolerance plus f32's rounding, glTF's
//! only float type) and one board thickness above it, the support and the diffuser as nodes.

mod common;

use common::{bin, root, run_ok, scratch};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

struct Glb {
    doc: Value,
    bin: Vec<u8>,
}

fn read_glb(p: &Path) -> Glb {
    let b = std::fs::read(p).unwrap();
    let u32_at = |i: usize| u32::from_le_bytes(b[i..i + 4].try_into().unwrap()) as usize;
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(u32_at(4), 2, "glTF version 2");
    assert_eq!(u32_at(8), b.len(), "the header's length is the file's");
    let jlen = u32_at(12);
    assert_eq!(&b[16..20], b"JSON");
    assert_eq!(jlen % 4, 0, "chunks are 4-byte aligned");
    let doc: Value = serde_json::from_slice(&b[20..20 + jlen]).unwrap();
    let at = 20 + jlen;
    let blen = u32_at(at);
    assert_eq!(&b[at + 4..at + 8], b"BIN\0");
    assert_eq!(at + 8 + blen, b.len());
    assert_eq!(
        doc["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
        blen
    );
    Glb {
        doc,
        bin: b[at + 8..].to_vec(),
    }
}

impl Glb {
    /// The f32 triples of a mesh's POSITION accessor.
    fn positions(&self, mesh: usize) -> Vec<[f64; 3]> {
        let prim = &self.doc["meshes"][mesh]["primitives"][0];
        let acc = &self.doc["accessors"][prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
        assert_eq!(acc["componentType"], 5126);
        assert_eq!(acc["type"], "VEC3");
        let view = &self.doc["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap() as usize;
        let n = acc["count"].as_u64().unwrap() as usize;
        (0..n)
            .map(|i| {
                let f = |k: usize| {
                    let j = off + 12 * i + 4 * k;
                    f32::from_le_bytes(self.bin[j..j + 4].try_into().unwrap()) as f64
                };
                [f(0), f(1), f(2)]
            })
            .collect()
    }
}

fn v3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|k| a[k].as_f64().unwrap())
}

#[test]
fn the_folded_object_reads_back() {
    let dir = scratch("glb");
    let mesh = root().join("examples/icosahedron-35mm.off");
    let board = dir.join("ico.kicad_pcb");
    let glb = dir.join("ico.glb");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    run_ok(
        &[
            &s(&mesh),
            "-o",
            &s(&board),
            "--support",
            &s(&dir.join("ico-support.stl")),
            "--diffuser",
            &s(&dir.join("ico-diffuser.stl")),
            "--glb",
            &s(&glb),
            "-q",
        ],
        "the example with --glb",
    );
    let g = read_glb(&glb);
    let map: Value =
        serde_json::from_slice(&std::fs::read(dir.join("ico.leds.json")).unwrap()).unwrap();
    let leds = map["leds"].as_array().unwrap();
    let m = pcbend::load_mesh(&mesh, 1.0).unwrap().mesh;
    let faces = m.faces.len();

    let nodes = g.doc["nodes"].as_array().unwrap();
    // root, board group + a node per face, LED group + a node per LED, support, diffuser
    assert_eq!(nodes.len(), 1 + 1 + faces + 1 + leds.len() + 2);
    let root_node = &g.doc["nodes"][g.doc["scenes"][0]["nodes"][0].as_u64().unwrap() as usize];
    assert_eq!(
        root_node["scale"],
        serde_json::json!([0.001, 0.001, 0.001]),
        "mm in a metre scene"
    );
    let named = |n: &str| {
        nodes
            .iter()
            .find(|x| x["name"] == n)
            .unwrap_or_else(|| panic!("no node {n}"))
    };
    for n in ["board", "LEDs", "support", "diffuser"] {
        named(n);
    }

    // every LED where the map says, in chain order
    let led_nodes: Vec<&Value> = (named("LEDs")["children"].as_array().unwrap().iter())
        .map(|i| &nodes[i.as_u64().unwrap() as usize])
        .collect();
    assert_eq!(led_nodes.len(), leds.len());
    for (n, l) in led_nodes.iter().zip(leds) {
        assert_eq!(n["name"], l["reference"]);
        assert_eq!(
            v3(&n["translation"]),
            v3(&l["position"]),
            "{}",
            l["reference"]
        );
        // its package stands on the board along the face's normal: local z = the normal
        let q = v3(&n["rotation"]);
        let w = n["rotation"][3].as_f64().unwrap();
        let q = glam::DQuat::from_xyzw(q[0], q[1], q[2], w);
        let z = q * glam::DVec3::Z;
        let normal = glam::DVec3::from(v3(&l["normal"]));
        assert!(
            (z - normal).length() < 1e-5,
            "{}: {z} vs {normal}",
            l["reference"]
        );
    }

    // every board piece on its face and one board thickness (0.6 mm) out
    let tol = pcbend::testing::foldback::tolerance(&m);
    let mut pieces = 0;
    for i in named("board")["children"].as_array().unwrap() {
        let n = &nodes[i.as_u64().unwrap() as usize];
        let face: usize = n["name"].as_str().unwrap()["face ".len()..]
            .parse()
            .unwrap();
        let origin = glam::DVec3::from(v3(&n["translation"]));
        let pts = g.positions(n["mesh"].as_u64().unwrap() as usize);
        assert_eq!(pts.len(), 6);
        let [a, b, c] = m.face_points(face);
        let normal = m.face_normal(face);
        for (k, p) in pts.iter().enumerate() {
            let local = glam::DVec3::from(*p);
            let p = origin + local;
            // f32 keeps 24 bits: a local coordinate x is off by up to |x|·2⁻²⁴
            let slack = tol + local.abs().max_element() * 2f64.powi(-23);
            let height = (p - a).dot(normal);
            let want = if k < 3 { 0.0 } else { 0.6 };
            assert!(
                (height - want).abs() <= slack,
                "face {face} vertex {k}: {height} mm off its face"
            );
            // and inside the face's triangle (barycentric)
            let q = p - normal * height;
            for (u, v) in [(a, b), (b, c), (c, a)] {
                let side = (v - u).cross(q - u).dot(normal) / (v - u).length();
                assert!(
                    side >= -slack,
                    "face {face} vertex {k} outside the face by {side}"
                );
            }
        }
        pieces += 1;
    }
    assert_eq!(pieces, faces);

    // the support and the diffuser are the STLs' meshes (same triangle counts)
    let tris = |n: &str| {
        let prim = &g.doc["meshes"][named(n)["mesh"].as_u64().unwrap() as usize]["primitives"][0];
        g.doc["accessors"][prim["indices"].as_u64().unwrap() as usize]["count"]
            .as_u64()
            .unwrap()
            / 3
    };
    for (n, stl) in [
        ("support", "ico-support.stl"),
        ("diffuser", "ico-diffuser.stl"),
    ] {
        let s = std::fs::read(dir.join(stl)).unwrap();
        let count = u32::from_le_bytes(s[80..84].try_into().unwrap()) as u64;
        assert_eq!(tris(n), count, "{n}");
    }
}

#[test]
fn a_glb_path_must_end_in_glb() {
    let dir = scratch("glb-name");
    let out = Command::new(bin())
        .arg(root().join("examples/icosahedron-35mm.off"))
        .arg("-o")
        .arg(dir.join("ico.kicad_pcb"))
        .arg("--glb")
        .arg(dir.join("ico.gltf"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(pcbend::exit::OUTPUT), "{out:?}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("must end in .glb"));
    assert!(
        std::fs::read_dir(&dir).unwrap().next().is_none(),
        "nothing written"
    );
}
