//! Unit tests of `load`.

use super::*;
use std::path::PathBuf;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/meshes/");

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(FIXTURES).join(name)
}

/// A fresh scratch directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pcbend-mesh-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn tetra() -> (Vec<DVec3>, Vec<[usize; 3]>) {
    crate::testmesh::corner_tetrahedron()
}

fn write_binary_stl(path: &Path, tris: &[[DVec3; 3]]) {
    let mut b = vec![0u8; 80];
    b[..5].copy_from_slice(b"solid"); // some exporters do this; must still read as binary
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
        for p in std::iter::once(n).chain(t.iter().copied()) {
            for c in p.to_array() {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    std::fs::write(path, b).unwrap();
}

fn write_ascii_stl(path: &Path, tris: &[[DVec3; 3]]) {
    let mut s = String::from("solid test\n");
    for t in tris {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for p in t {
            s += &format!("      vertex {} {} {}\n", p.x, p.y, p.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid test\n";
    std::fs::write(path, s).unwrap();
}

fn tetra_tris() -> Vec<[DVec3; 3]> {
    let (vs, fs) = tetra();
    fs.iter().map(|f| f.map(|i| vs[i])).collect()
}

#[test]
fn stl_binary_round_trip() {
    let d = temp_dir("bin");
    // Extension deliberately wrong-cased; content decides ascii vs binary.
    let p = d.join("tetra.STL");
    write_binary_stl(&p, &tetra_tris());
    let l = load(&p, 2.0).unwrap();
    assert_eq!(l.mesh.vertices.len(), 4, "welded");
    assert_eq!(l.mesh.faces.len(), 4);
    assert!(l.mesh.is_closed());
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    let (lo, hi) = l.mesh.bbox();
    assert_eq!(lo, DVec3::ZERO);
    assert_eq!(hi, DVec3::splat(20.0));
    // Truncated file: parse error at line 0 with a byte offset.
    let bytes = std::fs::read(&p).unwrap();
    let q = d.join("trunc.stl");
    std::fs::write(&q, &bytes[..bytes.len() - 7]).unwrap();
    let e = load(&q, 1.0).unwrap_err();
    assert!(matches!(e, MeshError::Parse { line: 0, .. }), "{e}");
    assert!(e.to_string().contains("byte offset"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn stl_ascii_round_trip_and_weld_tolerance() {
    let d = temp_dir("ascii");
    let p = d.join("tetra.stl");
    let mut tris = tetra_tris();
    // Perturb one corner by far less than 1e-9 of the diagonal: still welds.
    tris[3][0].x += 1e-12;
    write_ascii_stl(&p, &tris);
    let l = load(&p, 1.0).unwrap();
    assert_eq!(l.mesh.vertices.len(), 4);
    assert_eq!(l.mesh.faces.len(), 4);
    assert!(l.mesh.is_closed());
    // Without extension: detected by content.
    let p2 = d.join("tetra");
    write_ascii_stl(&p2, &tetra_tris());
    assert_eq!(load(&p2, 1.0).unwrap().mesh.faces.len(), 4);
    // Bad number.
    let p3 = d.join("bad.stl");
    std::fs::write(
        &p3,
        "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 oops\n",
    )
    .unwrap();
    let e = load(&p3, 1.0).unwrap_err();
    assert!(matches!(e, MeshError::Parse { line: 5, .. }), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn off_with_quad_and_comments() {
    let d = temp_dir("off");
    let p = d.join("pyramid.off");
    std::fs::write(
        &p,
        "# a square pyramid\nOFF\n5 5 0  # counts\n\n0 0 0\n10 0 0\n10 10 0\n0 10 0\n5 5 5 # apex\n\
         4 0 3 2 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n",
    )
    .unwrap();
    let l = load(&p, 1.0).unwrap();
    assert_eq!(l.mesh.faces.len(), 6);
    assert!(l.mesh.is_closed());
    assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
    assert!(l.warnings[0].starts_with("triangulated 1 polygons"));
    // Counts on the header line.
    let p2 = d.join("tetra.off");
    std::fs::write(
        &p2,
        "OFF 4 4 0\n0 0 0\n10 0 0\n0 10 0\n0 0 10\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    )
    .unwrap();
    assert_eq!(load(&p2, 1.0).unwrap().mesh.faces.len(), 4);
    // Truncated.
    let p3 = d.join("short.off");
    std::fs::write(&p3, "OFF\n4 4 0\n0 0 0\n10 0 0\n").unwrap();
    let e = load(&p3, 1.0).unwrap_err();
    assert!(matches!(e, MeshError::Parse { line: 4, .. }), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn obj_via_tobj() {
    let d = temp_dir("obj");
    let p = d.join("t.obj");
    std::fs::write(
        &p,
        "mtllib nothing.mtl\no a\nv 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 3 2\nf 1 2 4\n\
         o b\nf 1 4 3\nf 2/1 3/1 4/1\nl 1 2\n",
    )
    .unwrap();
    let l = load(&p, 1.0).unwrap();
    // Objects re-joined at shared vertices.
    assert_eq!(l.mesh.vertices.len(), 4);
    assert_eq!(l.mesh.faces.len(), 4);
    assert!(l.mesh.is_closed());
    assert!(l.warnings.is_empty(), "{:?}", l.warnings);
    // Out-of-range index maps to BadIndex, garbage to a located parse error.
    let p2 = d.join("bad.obj");
    std::fs::write(&p2, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n").unwrap();
    let e = load(&p2, 1.0).unwrap_err();
    assert!(
        matches!(e, MeshError::BadIndex { face: 1, index: 8 }),
        "{e}"
    );
    let p3 = d.join("bad2.obj");
    std::fs::write(&p3, "v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = load(&p3, 1.0).unwrap_err();
    assert!(matches!(e, MeshError::Parse { line: 2, .. }), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn scale_and_io() {
    let e = load(&fixture("does-not-exist.off"), 1.0).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }), "{e}");
    for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = load(&fixture("quad-cube.obj"), s).unwrap_err();
        assert!(matches!(e, MeshError::BadScale { .. }), "{e}");
    }
    // Scaling overflows to infinity.
    let e = load(&fixture("quad-cube.obj"), 1e308).unwrap_err();
    assert!(matches!(e, MeshError::NonFinite { .. }), "{e}");
}

#[test]
fn fixtures() {
    type Check = fn(&MeshError) -> bool;
    let cases: &[(&str, Check)] = &[
        ("missing-vertex.off", |e| {
            matches!(e, MeshError::BadIndex { face: 3, index: 7 })
        }),
        ("nan.off", |e| {
            matches!(e, MeshError::NonFinite { vertex: 2 })
        }),
        ("degenerate.off", |e| {
            matches!(e, MeshError::DegenerateFace { face: 1, .. })
        }),
        ("sliver.off", |e| {
            matches!(e, MeshError::SliverFace { face: 1, .. })
        }),
        ("duplicate-face.off", |e| {
            matches!(e, MeshError::DuplicateFace { face: 4, other: 0 })
        }),
        (
            "nonmanifold-edge.off",
            |e| matches!(e, MeshError::NonManifoldEdge { v0: 0, v1: 1, faces } if faces == &[0, 1, 2]),
        ),
        ("nonmanifold-vertex.off", |e| {
            matches!(e, MeshError::NonManifoldVertex { vertex: 0 })
        }),
        ("mobius.off", |e| {
            matches!(e, MeshError::Unorientable { .. })
        }),
        ("parse-error.off", |e| {
            matches!(e, MeshError::Parse { line: 5, .. })
        }),
        ("empty.off", |e| matches!(e, MeshError::Empty)),
        ("bad.xyz", |e| matches!(e, MeshError::UnknownFormat { .. })),
    ];
    for (name, check) in cases {
        match load(&fixture(name), 1.0) {
            Ok(_) => panic!("{name}: loaded but should fail"),
            Err(e) => assert!(check(&e), "{name}: unexpected error {e:?}"),
        }
    }
    let l = load(&fixture("flipped-icosa.off"), 1.0).unwrap();
    assert!(l.mesh.is_closed() && l.mesh.faces.len() == 20);
    assert!(
        l.warnings
            .iter()
            .any(|w| w.starts_with("re-oriented 10 faces")),
        "{:?}",
        l.warnings
    );
    let l = load(&fixture("quad-cube.obj"), 1.0).unwrap();
    assert_eq!(l.mesh.faces.len(), 12);
    assert_eq!(l.warnings.len(), 1, "{:?}", l.warnings);
    assert!(l.warnings[0].starts_with("triangulated 6 polygons"));
    assert_eq!(l.mesh.bbox().1, DVec3::splat(40.0));
}

#[test]
fn shared_meshes_load() {
    let dir = Path::new("/work/shared/meshes");
    let Ok(rd) = std::fs::read_dir(dir) else {
        eprintln!("skipping: {} not present", dir.display());
        return;
    };
    let mut paths: Vec<PathBuf> = rd.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        let l = load(&p, 1.0).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let closed = name.starts_with("icosa") || name.starts_with("star");
        assert_eq!(l.mesh.is_closed(), closed, "{name}");
        eprintln!(
            "{name}: {} faces, warnings {:?}",
            l.mesh.faces.len(),
            l.warnings
        );
    }
}

#[test]
fn garbage_never_panics() {
    let d = temp_dir("garbage");
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut rnd = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for (i, ext) in ["stl", "off", "obj", "bin"]
        .iter()
        .cycle()
        .take(40)
        .enumerate()
    {
        let len = (rnd() % 400) as usize;
        let mut bytes: Vec<u8> = (0..len).map(|_| rnd() as u8).collect();
        if i % 3 == 0 {
            let prefix: &[u8] = match *ext {
                "off" => b"OFF\n3 1 0\n",
                "obj" => b"v 1 2 3\nf 1 2 3\n",
                _ => b"solid x\n",
            };
            bytes.splice(0..0, prefix.iter().copied());
        }
        let p = d.join(format!("g{i}.{ext}"));
        std::fs::write(&p, &bytes).unwrap();
        let _ = load(&p, 1.0);
    }
    let p = d.join("huge.off");
    std::fs::write(
        &p,
        "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n18446744073709551615 0 1 2\n",
    )
    .unwrap();
    assert!(matches!(
        load(&p, 1.0),
        Err(MeshError::Parse { line: 6, .. })
    ));
    std::fs::remove_dir_all(&d).ok();
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// An OFF icosahedron, scaled, its vertices jittered by up to 5 % of an edge, its faces
    /// shuffled, each face's corners rotated and possibly the whole surface inside out,
    /// always loads as a closed, outward 20-face mesh with the scaled coordinates.
    #[test]
    fn perturbed_icosahedron_off_always_validates(
        scale in 0.01f64..1000.0,
        jitter in proptest::collection::vec(-0.05f64..0.05, 36),
        order in proptest::strategy::Strategy::prop_shuffle(proptest::strategy::Just((0..20usize).collect::<Vec<_>>())),
        turns in proptest::collection::vec(0..3usize, 20),
        inside_out: bool,
    ) {
        use proptest::prelude::*;
        let (mut v, f) = crate::testmesh::icosahedron_table(1.0);
        for (i, p) in v.iter_mut().enumerate() {
            *p += DVec3::new(jitter[3 * i], jitter[3 * i + 1], jitter[3 * i + 2]);
        }
        let mut text = format!("OFF\n{} 20 0\n", v.len());
        for p in &v {
            text += &format!("{} {} {}\n", p.x, p.y, p.z);
        }
        for (&i, &r) in order.iter().zip(&turns) {
            let mut t = f[i];
            if inside_out {
                t.swap(1, 2);
            }
            t.rotate_left(r);
            text += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
        }
        let path = std::env::temp_dir().join(format!(
            "pcbend-prop-ico-{}-{}.off",
            std::process::id(),
            scale.to_bits()
        ));
        std::fs::write(&path, text).unwrap();
        let l = load(&path, scale);
        std::fs::remove_file(&path).ok();
        let m = l.map_err(|e| TestCaseError::fail(e.to_string()))?.mesh;
        prop_assert_eq!(m.faces.len(), 20);
        prop_assert_eq!(m.edges.len(), 30);
        prop_assert!(m.is_closed());
        let vol: f64 = m
            .faces
            .iter()
            .map(|&[a, b, c]| m.vertices[a].dot(m.vertices[b].cross(m.vertices[c])))
            .sum();
        prop_assert!(vol > 0.0, "outward");
        for (p, q) in v.iter().zip(&m.vertices) {
            prop_assert!((*p * scale - *q).length() <= 1e-12 * scale);
        }
    }
}
