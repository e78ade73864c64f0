//! Property tests of the circuit stage on generated meshes and several seeds, checking the
//! geometry directly: modules inside their placement domain and never overlapping, each
//! module exactly once in its face's cycle, traces never crossing or closer than 0.2 mm
//! apart (edge to edge), and the chain of LEDs numbered once each.

mod common;

use common::meshgen as gen_;
use pcbend::testing::circuit::Item;
use pcbend::testing::circuit::place::{PlaceInput, valid};
use pcbend::testing::geom::{segment_distance, segments_intersect};
use pcbend::{Config, circuit, design};

fn check(mesh: pcbend::Mesh, label: &str, module: &str, seed: u64) {
    let mut cfg = Config::new("gen.off".into(), "gen.kicad_pcb".into());
    cfg.auto_scale = true;
    cfg.module = module.into();
    cfg.solve.seed = seed;
    let mut d = design(mesh, label, &cfg).unwrap_or_else(|e| panic!("{label}: {e}"));
    circuit(&mut d, &cfg).unwrap_or_else(|e| panic!("{label}: {e}"));
    let c = d.circuit.as_ref().unwrap();
    let m = pcbend::testing::pipeline::load_module(module).unwrap();
    let size = glam::DVec2::new(m.size[0], m.size[1]);
    let mut total = 0;
    for (task, lay) in c.tasks.iter().zip(&c.layouts) {
        assert_eq!(task.face, lay.face);
        let inp = PlaceInput {
            domain: task.domain,
            spread_domain: task.untrimmed,
            size,
            grow: 0.2,
            extra: None,
            spacing: None,
            seed: 0,
            count: None,
        };
        let mut rects = lay.modules.clone();
        rects.extend(lay.connector);
        assert!(
            valid(&inp, &rects),
            "{label} face {}: modules overlap or leave the domain",
            task.face
        );
        let mut seen: Vec<usize> = lay
            .tour
            .iter()
            .filter_map(|it| {
                if let Item::Mod(k, _) = it {
                    Some(*k)
                } else {
                    None
                }
            })
            .collect();
        seen.sort_unstable();
        assert_eq!(
            seen,
            (0..lay.modules.len()).collect::<Vec<_>>(),
            "{label} face {}",
            task.face
        );
        for i in 0..lay.links.len() {
            for j in i + 1..lay.links.len() {
                for a in lay.links[i].windows(2) {
                    for b in lay.links[j].windows(2) {
                        assert!(
                            !segments_intersect(a[0], a[1], b[0], b[1]),
                            "{label} face {}: crossing",
                            task.face
                        );
                        assert!(
                            segment_distance(a[0], a[1], b[0], b[1]) >= 0.4 - 1e-9,
                            "{label} face {}: traces too close",
                            task.face
                        );
                    }
                }
            }
        }
        total += lay.modules.len();
    }
    assert_eq!(total, c.counts.r#final);
    let idx: Vec<usize> = c.leds.iter().map(|l| l.index).collect();
    assert_eq!(
        idx,
        (0..total).collect::<Vec<_>>(),
        "{label}: LED numbering"
    );
    assert!(c.counts.max >= c.counts.r#final);
    eprintln!(
        "{label} {module} seed {seed}: {total} LEDs (max {})",
        c.counts.max
    );
}

#[test]
fn generated_meshes_many_seeds() {
    for seed in 1..=3 {
        check(
            gen_::icosphere(60.0, 1, 0.08, seed),
            "icosphere80",
            "small",
            seed,
        );
        check(
            gen_::icosphere(60.0, 1, 0.08, seed),
            "icosphere80",
            "big",
            seed,
        );
    }
    check(gen_::tube(50.0, 80.0, 10, 3), "tube", "small", 5);
    check(gen_::torus(90.0, 35.0, 12, 6), "torus", "big", 9);
}
