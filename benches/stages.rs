//! `cargo bench --bench stages`: figures of single stages that need no paper mesh — the
//! placer on lone triangles (module counts, solver tries, time), its row lattice, and the
//! light runtime on a synthetic 2000-LED map. Plain timing loop, like `benches/pipeline.rs`.
//! (These were `#[ignore]`d tests that only printed.)

use std::rc::Rc;
use std::time::Instant;

use glam::DVec2;
use pcbend::light::{Geodesic, Preview, Shader, View, write_gif};
use pcbend::testing::circuit::place::{PlaceInput, lattice_counts, place};

const SMALL: DVec2 = DVec2::new(5.11, 3.46);
const BIG: DVec2 = DVec2::new(10.0, 5.8);

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Equilateral triangle of inradius `r` centred on the origin, counter-clockwise.
fn equi(r: f64) -> [DVec2; 3] {
    [0.0, 1.0, 2.0].map(|k: f64| {
        let a = std::f64::consts::FRAC_PI_2 + k * std::f64::consts::TAU / 3.0;
        DVec2::from_angle(a) * 2.0 * r
    })
}

fn input(domain: [DVec2; 3], size: DVec2, seed: u64) -> PlaceInput {
    PlaceInput {
        domain,
        spread_domain: domain,
        size,
        grow: 0.2,
        extra: None,
        spacing: None,
        seed,
        count: None,
    }
}

fn area(t: &[DVec2; 3]) -> f64 {
    (t[1] - t[0]).perp_dot(t[2] - t[0]).abs() / 2.0
}

fn placer() {
    println!("placer on one triangle (grow 0.2 mm, seed 7)");
    println!(
        "{:<24} {:>7} {:>6} {:>15} {:>8} {:>7} {:>9}",
        "triangle", "area", "module", "lattice/edge", "lattice", "placed", "ms"
    );
    let mut cases: Vec<(String, [DVec2; 3])> = [5.0, 7.3, 10.0, 15.0, 25.0]
        .iter()
        .map(|&r| (format!("equilateral r={r}"), equi(r)))
        .collect();
    cases.extend([
        (
            "thin obtuse".to_string(),
            [DVec2::ZERO, DVec2::new(40.0, 0.0), DVec2::new(10.0, 8.0)],
        ),
        (
            "right 30x20".to_string(),
            [DVec2::ZERO, DVec2::new(30.0, 0.0), DVec2::new(0.0, 20.0)],
        ),
        (
            "large ~3000".to_string(),
            [DVec2::ZERO, DVec2::new(84.0, 0.0), DVec2::new(40.0, 72.0)],
        ),
    ]);
    for (name, t) in &cases {
        for (sn, s) in [("small", SMALL), ("big", BIG)] {
            let (raw, kept) = lattice_counts(*t, (s + DVec2::splat(0.2)) * 0.5).unwrap_or_default();
            let inp = input(*t, s, 7);
            let t0 = Instant::now();
            let out = place(&inp);
            let took = ms(t0);
            println!(
                "{name:<24} {:>7.0} {sn:>6} {:>15} {kept:>8} {:>7} {took:>9.2}   ({} tries)",
                area(t),
                format!("{raw:?}"),
                out.rects.len(),
                out.tries
            );
        }
    }
    println!();
    for r in [7.3, 15.0, 25.0] {
        let mut inp = input(equi(r), SMALL, 3);
        inp.extra = Some(DVec2::new(11.2, 3.6));
        let t0 = Instant::now();
        let out = place(&inp);
        println!(
            "with the connector, equilateral r={r}: {} modules, {:.2} ms",
            out.rects.len() - 1,
            ms(t0)
        );
    }
}

fn light() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/shaders");
    let map = pcbend::testing::synthetic_led_map(2000, 6);
    println!();
    let t0 = Instant::now();
    let geo = Rc::new(Geodesic::new(&map));
    println!(
        "geodesic graph for {} LEDs / {} faces: {:.1} ms",
        map.len(),
        map.mesh.faces.len(),
        ms(t0)
    );
    let t0 = Instant::now();
    let _ = geo.from_led(0);
    println!("one Dijkstra: {:.2} ms", ms(t0));
    for name in [
        "geodesic-pulse",
        "plane-sweep",
        "face-colours",
        "sparkle",
        "chain-wind",
    ] {
        let mut s = Shader::with_geodesic(&map, geo.clone()).expect("shader runtime");
        let t0 = Instant::now();
        s.load_file(&root.join(format!("{name}.lua")))
            .expect("example shader loads");
        let load = ms(t0);
        let mut out = Vec::new();
        s.eval(0.0, &mut out).expect("frame");
        let n = 100;
        let t0 = Instant::now();
        for k in 0..n {
            s.eval(k as f64 / 30.0, &mut out).expect("frame");
        }
        let per = ms(t0) / n as f64;
        println!("{name:20} load {load:7.2} ms   frame {per:.3} ms  (2000 LEDs)");
    }
    let p = Preview::new(&map, View::Iso, 400, 400);
    let frames = vec![vec![[0.5f32, 0.2, 0.9]; map.len()]; 10];
    let t0 = Instant::now();
    let mut buf = Vec::new();
    write_gif(&mut buf, &p, &frames, 30.0).expect("gif");
    println!(
        "preview 400x400: {:.1} ms/frame incl. quantisation",
        ms(t0) / 10.0
    );
}

/// The self-intersection check of mesh validation (`mesh::intersect`): every input mesh goes
/// through it before any other work. Closed meshes from 20 to 20,480 faces, and the paper's
/// dome when the shared meshes are there.
fn validator() {
    use pcbend::testing::mesh::{closest_facing, first_crossing};
    use pcbend::testing::{icosahedron, icosphere, torus};
    println!(
        "mesh checks (sweep and prune + rayon), best of 5: self-intersection, proximity (3 mm)"
    );
    println!(
        "{:<34} {:>7} {:>9} {:>9}",
        "mesh", "faces", "cross ms", "near ms"
    );
    let mut cases = vec![
        ("icosahedron".to_string(), icosahedron(35.0)),
        (
            "icosphere, 4 subdivisions".to_string(),
            icosphere(60.0, 4, 0.0, 1),
        ),
        ("torus 100 x 50".to_string(), torus(60.0, 20.0, 100, 50)),
        (
            "icosphere, 5 subdivisions".to_string(),
            icosphere(60.0, 5, 0.0, 1),
        ),
    ];
    let shared = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/meshes");
    for name in ["dome-081.off", "sqtorus-048.off"] {
        if let Ok(l) = pcbend::load_mesh(&shared.join(name), 1.0) {
            cases.insert(1, (name.to_string(), l.mesh));
        }
    }
    for (name, m) in &cases {
        let (mut cross, mut near) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..5 {
            let t = Instant::now();
            let c = first_crossing(&m.vertices, &m.faces);
            cross = cross.min(ms(t));
            assert!(c.is_none(), "{name} crosses itself: {c:?}");
            let t = Instant::now();
            let n = closest_facing(m, 3.0);
            near = near.min(ms(t));
            assert!(n.is_none(), "{name}: faces too close: {n:?}");
        }
        println!("{name:<34} {:>7} {cross:>9.3} {near:>9.3}", m.faces.len());
    }
}

/// The nodal solve of one rail (`power::nodal`): random trees (each node's parent drawn from
/// the nodes before it) with a feed at every 200th node, best of 5.
fn power_network() {
    use pcbend::testing::power::{NodeIn, solve};
    println!("power network, one rail solved exactly (tree elimination), best of 5");
    println!("{:>9} {:>6} {:>10}", "nodes", "feeds", "solve ms");
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for n in [81usize, 2_500, 100_000, 1_000_000] {
        let nodes: Vec<NodeIn> = (0..n)
            .map(|i| NodeIn {
                parent: (i > 0).then(|| (next() % i as u64) as usize),
                g_parent: 50.0 + (next() % 100) as f64,
                g_source: if i % 200 == 0 { 200.0 } else { 0.0 },
                inject: -0.02,
            })
            .collect();
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t = Instant::now();
            let s = solve(&nodes, 5.0).expect("every tree has a feed");
            best = best.min(ms(t));
            let fed: f64 = s.from_source.iter().sum();
            assert!((fed - 0.02 * n as f64).abs() < 1e-6 * n as f64);
        }
        println!("{n:>9} {:>6} {best:>10.3}", n.div_ceil(200));
    }
}

fn main() {
    power_network();
    validator();
    placer();
    light();
}
