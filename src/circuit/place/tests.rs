//! Tests of the placer: validity, determinism, density on the reference faces, forcing.

use super::*;
use crate::fmath::Det as _;

fn equi(r: f64) -> [DVec2; 3] {
    // inradius r, centred at origin, CCW
    let rc = 2.0 * r;
    let mut p = [DVec2::ZERO; 3];
    for (k, q) in p.iter_mut().enumerate() {
        let a = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::TAU / 3.0;
        *q = DVec2::new(a.cos_det(), a.sin_det()) * rc;
    }
    p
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

const SMALL: DVec2 = DVec2::new(5.11, 3.46);
const BIG: DVec2 = DVec2::new(10.0, 5.8);

/// Icosahedron-like face: 35 mm edges trimmed (1.9, 1.9, 0.5) then inset 0.95.
fn icosa_face() -> ([DVec2; 3], [DVec2; 3]) {
    let f = equi(35.0 / (2.0 * 3f64.sqrt()));
    let ft = Tri::new(f).unwrap();
    let off = [1.9 + 0.95, 1.9 + 0.95, 0.5 + 0.95];
    // intersect inset lines
    let line = |i: usize| (ft.p[i] - ft.n[i] * off[i], ft.t[i]);
    let inter = |a: (DVec2, DVec2), b: (DVec2, DVec2)| {
        let t = (b.0 - a.0).perp_dot(b.1) / a.1.perp_dot(b.1);
        a.0 + a.1 * t
    };
    let mut d = [DVec2::ZERO; 3];
    for (i, q) in d.iter_mut().enumerate() {
        *q = inter(line((i + 2) % 3), line(i));
    }
    (d, f)
}

#[test]
fn property_valid_many() {
    let tris = [
        equi(5.0),
        equi(7.3),
        equi(12.0),
        [
            DVec2::new(0.0, 0.0),
            DVec2::new(40.0, 0.0),
            DVec2::new(10.0, 6.0),
        ],
        [
            DVec2::new(0.0, 0.0),
            DVec2::new(30.0, 0.0),
            DVec2::new(0.0, 20.0),
        ],
        [
            DVec2::new(3.0, -2.0),
            DVec2::new(20.0, 9.0),
            DVec2::new(-5.0, 15.0),
        ],
    ];
    for (k, t) in tris.iter().enumerate() {
        for seed in 0..6u64 {
            for size in [SMALL, BIG, DVec2::new(3.0, 3.0)] {
                let mut inp = input(*t, size, seed * 31 + k as u64);
                if seed % 3 == 1 {
                    inp.extra = Some(DVec2::new(11.2, 3.6));
                }
                let out = place(&inp);
                assert!(valid(&inp, &out.rects), "tri {k} seed {seed} size {size}");
                if out.rects.is_empty() {
                    continue;
                }
                let n_mod = out.rects.len() - inp.extra.map_or(0, |_| 1);
                assert_eq!(out.max_tried, n_mod);
            }
        }
    }
}

#[test]
fn valid_detects_problems() {
    let t = equi(10.0);
    let inp = input(t, SMALL, 0);
    let r = Rect {
        centre: DVec2::ZERO,
        angle: 0.3,
        size: SMALL,
    };
    assert!(valid(&inp, &[r]));
    assert!(!valid(&inp, &[r, r]));
    let far = Rect {
        centre: DVec2::new(100.0, 0.0),
        ..r
    };
    assert!(!valid(&inp, &[far]));
    // touching (exactly the grown size apart) is allowed
    let a = Rect {
        centre: DVec2::new(-2.655, -3.0),
        angle: 0.0,
        size: SMALL,
    };
    let b = Rect {
        centre: DVec2::new(2.655, -3.0),
        ..a
    };
    assert!(valid(&inp, &[a, b]));
    let b2 = Rect {
        centre: DVec2::new(2.6, -3.0),
        ..a
    };
    assert!(!valid(&inp, &[a, b2]));
}

#[test]
fn deterministic() {
    let (d, f) = icosa_face();
    let mut inp = input(d, SMALL, 42);
    inp.spread_domain = f;
    let a = place(&inp);
    let b = place(&inp);
    assert_eq!(a.rects, b.rects);
    assert_eq!(a.tries, b.tries);
}

#[test]
fn density_icosa() {
    // the brief's reference domain: equilateral, inradius 7.3 mm (≈ 277 mm²) inside the
    // untrimmed 35 mm face (inradius 10.1 mm)
    let d = equi(7.3);
    let f = equi(35.0 / (2.0 * 3f64.sqrt()));
    let area = Tri::new(d).unwrap().area();
    assert!((area - 275.0).abs() < 5.0, "area {area}");
    let mut tot = 0;
    let mut mn = usize::MAX;
    for seed in 0..16 {
        let mut inp = input(d, SMALL, seed);
        inp.spread_domain = f;
        let t0 = std::time::Instant::now();
        let out = place(&inp);
        let dt = t0.elapsed();
        assert!(valid(&inp, &out.rects));
        eprintln!(
            "icosa small seed {seed}: {} modules, {} tries, {:?}",
            out.rects.len(),
            out.tries,
            dt
        );
        tot += out.rects.len();
        mn = mn.min(out.rects.len());
    }
    eprintln!("icosa small mean {}", tot as f64 / 16.0);
    assert!(mn >= 10, "min {mn}");
    for seed in 0..4 {
        let mut inp = input(d, BIG, seed);
        inp.spread_domain = f;
        let out = place(&inp);
        assert!(valid(&inp, &out.rects));
        eprintln!("icosa big seed {seed}: {}", out.rects.len());
        assert!(out.rects.len() >= 2);
    }
}

#[test]
fn density_trimmed_face() {
    let (d, f) = icosa_face();
    for seed in 0..4 {
        let mut inp = input(d, SMALL, seed);
        inp.spread_domain = f;
        let out = place(&inp);
        assert!(valid(&inp, &out.rects));
        eprintln!(
            "trimmed face (area {:.0}) seed {seed}: {}",
            Tri::new(d).unwrap().area(),
            out.rects.len()
        );
        assert!(out.rects.len() >= 10);
    }
}

#[test]
fn density_large() {
    // sqtorus-like large face: inradius 25 mm (≈ 3250 mm²); the CVT solver alone reached 102
    // small modules (61 %), the row lattice ~150 (90 %)
    let d = equi(25.0);
    let f = equi(26.5);
    for seed in 0..3 {
        let mut inp = input(d, SMALL, seed);
        inp.spread_domain = f;
        let t0 = std::time::Instant::now();
        let out = place(&inp);
        assert!(valid(&inp, &out.rects));
        eprintln!(
            "large small seed {seed}: {} ({:?})",
            out.rects.len(),
            t0.elapsed()
        );
        assert!(out.rects.len() >= 148, "{}", out.rects.len());
        let mut inp = input(d, BIG, seed);
        inp.spread_domain = f;
        let out = place(&inp);
        assert!(valid(&inp, &out.rects));
        assert!(out.rects.len() >= 44, "{}", out.rects.len());
        // forcing fewer (routing retry) keeps the lattice density available
        inp.count = Some(out.rects.len() - 1);
        let out2 = place(&inp);
        assert!(valid(&inp, &out2.rects));
        assert_eq!(out2.rects.len(), out.rects.len() - 1);
    }
}

#[test]
fn count_forcing() {
    let (d, f) = icosa_face();
    let mut inp = input(d, SMALL, 3);
    inp.spread_domain = f;
    for n in [0, 1, 4, 7] {
        inp.count = Some(n);
        let out = place(&inp);
        assert_eq!(out.rects.len(), n);
        assert!(valid(&inp, &out.rects));
    }
    // too many: falls back to what fits
    inp.count = Some(40);
    let out = place(&inp);
    assert!(out.rects.len() < 40 && !out.rects.is_empty());
    assert!(valid(&inp, &out.rects));
}

#[test]
fn extra_body() {
    let (d, f) = icosa_face();
    let mut inp = input(d, SMALL, 5);
    inp.spread_domain = f;
    inp.extra = Some(DVec2::new(11.2, 3.6));
    let out = place(&inp);
    assert!(valid(&inp, &out.rects));
    assert!(out.rects.len() >= 2);
    assert_eq!(out.rects[0].size, DVec2::new(11.2, 3.6));
    assert!(out.rects[1..].iter().all(|r| r.size == SMALL));
    eprintln!("with connector: {} modules", out.rects.len() - 1);
    // extra too big: empty
    inp.extra = Some(DVec2::new(40.0, 30.0));
    let out = place(&inp);
    assert!(out.rects.is_empty());
    // from a face that barely holds the connector to a large one (was `extra_diag`)
    for r in [7.3, 15.0, 25.0] {
        let mut inp = input(equi(r), SMALL, 3);
        inp.extra = Some(DVec2::new(11.2, 3.6));
        let out = place(&inp);
        assert!(valid(&inp, &out.rects), "r = {r}");
        assert!(
            out.rects.len() >= 2,
            "r = {r}: the connector and a module at least"
        );
        assert_eq!(out.rects[0].size, DVec2::new(11.2, 3.6));
    }
}

#[test]
fn spacing_reduces_count() {
    let t = equi(15.0);
    let inp = input(t, SMALL, 1);
    let a = place(&inp);
    let mut inp2 = inp.clone();
    inp2.spacing = Some(9.0);
    let b = place(&inp2);
    assert!(valid(&inp2, &b.rects));
    assert!(
        b.rects.len() < a.rects.len(),
        "{} {}",
        b.rects.len(),
        a.rects.len()
    );
    assert!(mean_nn(&b.rects) >= 9.0);
}

#[test]
fn degenerate_inputs() {
    let z = DVec2::ZERO;
    let cases = [
        [z, z, z],
        [z, DVec2::X, DVec2::X * 2.0],
        [z, DVec2::new(f64::NAN, 0.0), DVec2::Y],
        [z, DVec2::new(f64::INFINITY, 0.0), DVec2::Y],
        [z, DVec2::new(1e-9, 0.0), DVec2::new(0.0, 1e-9)],
        // clockwise
        [z, DVec2::new(0.0, 20.0), DVec2::new(20.0, 0.0)],
        equi(1.0),
    ];
    for t in cases {
        for size in [
            SMALL,
            DVec2::ZERO,
            DVec2::new(-1.0, 2.0),
            DVec2::splat(f64::NAN),
        ] {
            let mut inp = input(t, size, 0);
            let out = place(&inp);
            assert!(valid(&inp, &out.rects) || out.rects.is_empty());
            inp.count = Some(3);
            inp.extra = Some(DVec2::new(1.0, 1.0));
            inp.spacing = Some(f64::NAN);
            let _ = place(&inp);
        }
    }
    // module larger than the triangle
    let out = place(&input(equi(2.0), BIG, 0));
    assert!(out.rects.is_empty());
}
