//! The incremental scores against the full score, on every candidate of random searches:
//! equal to the last bit, or the search would choose other tours than before.

use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Incremental;
use crate::circuit::order::{Item, ModGeom, OrderProblem, Score, TermGeom, better, reverse};
use crate::rules::DesignRules;

/// No candidate is pruned against this.
const WORST: Score = Score {
    crossings: usize::MAX / 4,
    violations: usize::MAX / 4,
    length: f64::INFINITY,
};

/// A crowded face: modules jittered on a grid tighter than their traces can clear, with
/// ground vias, two hinge terminals on the boundary, a connector with pads and stubs, and
/// obstacles — so crossings, near-misses, detours along the boundary and every kind of
/// copper all occur.
fn problem(rng: &mut ChaCha8Rng, n: usize) -> (Vec<ModGeom>, Vec<TermGeom>, Vec<(DVec2, f64)>) {
    let mods = (0..n)
        .map(|i| {
            let c = DVec2::new((i % 6) as f64 * 4.2 + 6.0, (i / 6) as f64 * 3.6 + 3.0)
                + DVec2::new(rng.random_range(-0.8..0.8), rng.random_range(-0.8..0.8));
            let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let (s, co) = (libm::sin(a), libm::cos(a));
            let rot = |v: DVec2| DVec2::new(co * v.x - s * v.y, s * v.x + co * v.y);
            ModGeom {
                centre: c,
                din: c + rot(DVec2::new(1.6, 0.9)),
                dout: c + rot(DVec2::new(-1.6, 0.9)),
                gnd: (i % 3 != 0).then(|| c + rot(DVec2::new(-1.6, -1.0))),
            }
        })
        .collect();
    let terms = vec![
        TermGeom {
            entry: DVec2::new(8.0, 0.5),
            exit: DVec2::new(11.0, 0.5),
            entry_stub: Some(DVec2::new(8.0, 0.0)),
            exit_stub: Some(DVec2::new(11.0, 0.0)),
            boundary: true,
            pad_r: None,
        },
        TermGeom {
            entry: DVec2::new(20.0, 12.0),
            exit: DVec2::new(21.5, 12.0),
            entry_stub: Some(DVec2::new(20.0, 13.0)),
            exit_stub: Some(DVec2::new(21.5, 13.0)),
            boundary: false,
            pad_r: Some(0.6),
        },
        TermGeom {
            entry: DVec2::new(33.0, 9.0),
            exit: DVec2::new(32.0, 11.0),
            entry_stub: None,
            exit_stub: None,
            boundary: true,
            pad_r: None,
        },
    ];
    let obstacles = vec![(DVec2::new(14.0, 6.0), 0.5), (DVec2::new(25.0, 4.0), 0.8)];
    (mods, terms, obstacles)
}

/// The problem of [`problem`]'s parts, on a face around them, at the default rules.
fn order_problem<'a>(
    mods: &'a [ModGeom],
    terms: &'a [TermGeom],
    obstacles: &'a [(DVec2, f64)],
) -> OrderProblem<'a> {
    OrderProblem {
        mods,
        terms,
        obstacles,
        rules: DesignRules::default(),
        via_radius: DesignRules::default().via_radius(),
        face: Some([
            DVec2::new(0.0, 0.0),
            DVec2::new(40.0, 0.0),
            DVec2::new(20.0, 30.0),
        ]),
    }
}

/// A random tour: terminals in order, modules shuffled in between, flips at random.
fn random_tour(rng: &mut ChaCha8Rng, n_mods: usize, n_terms: usize) -> Vec<Item> {
    let mut mods: Vec<usize> = (0..n_mods).collect();
    for k in (1..mods.len()).rev() {
        mods.swap(k, rng.random_range(0..=k));
    }
    let mut tour: Vec<Item> = (0..n_terms).map(Item::Term).collect();
    for m in mods {
        let at = rng.random_range(1..=tour.len());
        tour.insert(at, Item::Mod(m, rng.random_range(0..2) == 1));
    }
    tour
}

fn same(a: &Score, b: &Score) -> bool {
    a.crossings == b.crossings
        && a.violations == b.violations
        && a.length.to_bits() == b.length.to_bits()
}

#[test]
fn move_scores_equal_the_full_score() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    for n in [3, 12, 30] {
        let (mods, terms, obstacles) = problem(&mut rng, n);
        let p = order_problem(&mods, &terms, &obstacles);
        let mut tour = random_tour(&mut rng, n, terms.len());
        let mut eval = Incremental::new(&p, &tour);
        assert!(same(&eval.current(), &p.score(&tour)));
        let (mut bad, mut pruned) = (0, 0);
        for step in 0..400 {
            // a flip or a move of one module (either way round), as the search makes them
            let mut cand = tour.clone();
            let mods_at: Vec<usize> = (0..cand.len())
                .filter(|&k| matches!(cand[k], Item::Mod(..)))
                .collect();
            let k = mods_at[rng.random_range(0..mods_at.len())];
            let Item::Mod(m, f) = cand.remove(k) else {
                unreachable!()
            };
            let (at, nf) = if step % 3 == 0 {
                (k, !f)
            } else {
                (
                    rng.random_range(1..=cand.len()),
                    rng.random_range(0..2) == 1,
                )
            };
            cand.insert(at, Item::Mod(m, nf));
            let full = p.score(&cand);
            let got = eval
                .move_score(k, at, nf, &WORST)
                .expect("nothing is pruned");
            assert!(same(&got, &full), "n={n} step {step}: {got:?} vs {full:?}");
            // against the current tour: the same verdict, the same score when kept
            let cur = eval.current();
            match eval.move_score(k, at, nf, &cur) {
                Some(s) => assert!(better(&full, &cur) && same(&s, &full)),
                None => {
                    assert!(!better(&full, &cur));
                    pruned += 1;
                }
            }
            bad += (full.crossings + full.violations > 0) as usize;
            if rng.random_range(0..3) == 0 {
                tour = cand;
                let s = eval.accept(&tour);
                assert!(same(&s, &p.score(&tour)));
            }
        }
        assert!(
            bad > 100 && pruned > 10,
            "n={n}: the test must meet bad tours ({bad}, {pruned})"
        );
    }
}

#[test]
fn run_scores_equal_the_full_score() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut checked, mut declined) = (0, 0);
    for n in [4, 16, 30] {
        let (mods, terms, obstacles) = problem(&mut rng, n);
        let p = order_problem(&mods, &terms, &obstacles);
        let tour = random_tour(&mut rng, n, terms.len());
        let mut eval = Incremental::new(&p, &tour);
        let mut run = eval.new_run();
        for i in 1..tour.len() {
            if matches!(tour[i], Item::Term(_)) {
                continue;
            }
            eval.begin_run(&mut run, &tour, i);
            for j in i + 1..tour.len() {
                if matches!(tour[j], Item::Term(_)) {
                    break;
                }
                eval.extend_run(&mut run, &tour);
                let mut cand = tour.clone();
                reverse(&mut cand, i, j);
                let full = p.score(&cand);
                let got = eval
                    .run_score(&run, &tour, &WORST)
                    .expect("nothing is pruned");
                assert!(
                    same(&got, &full),
                    "n={n} run {i}..={j}: {got:?} vs {full:?}"
                );
                let cur = eval.current();
                let verdict = eval.run_score(&run, &tour, &cur);
                assert_eq!(
                    verdict.is_some(),
                    better(&full, &cur),
                    "n={n} run {i}..={j}"
                );
                checked += 1;
                declined += verdict.is_none() as usize;
            }
        }
    }
    assert!(
        checked > 100 && declined > 10,
        "{checked} runs, {declined} declined"
    );
}
