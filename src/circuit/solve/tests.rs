//! Unit tests of the per-face solver.

use super::*;
use crate::testmesh::{self, solved};

/// Each module and each terminal once in the tour, the parent (or connector) first, one link
/// per step, every trace inside its face by the rules' trace edge inset, no more modules than
/// were ever placed.
fn check_layouts(s: &testmesh::Solved) {
    let inset = s.rules.trace_edge_inset();
    for (t, l) in s.tasks.iter().zip(&s.layouts) {
        assert_eq!(t.face, l.face);
        assert_eq!(l.tour.first(), Some(&Item::Term(0)), "face {}", l.face);
        assert_eq!(l.links.len(), l.tour.len(), "face {}", l.face);
        let mut mods: Vec<usize> = (l.tour.iter())
            .filter_map(|i| match i {
                Item::Mod(m, _) => Some(*m),
                Item::Term(_) => None,
            })
            .collect();
        mods.sort_unstable();
        assert_eq!(
            mods,
            (0..l.modules.len()).collect::<Vec<_>>(),
            "face {}",
            l.face
        );
        let terms = (l.tour.iter())
            .filter(|i| matches!(i, Item::Term(_)))
            .count();
        assert_eq!(terms, t.terminals.len(), "face {}", l.face);
        assert!(l.modules.len() <= l.max_placed);
        assert!(
            inside_face(&l.links, &t.trimmed, inset - 1e-9),
            "face {}",
            l.face
        );
        assert_eq!(l.connector.is_some(), t.connector);
    }
}

#[test]
fn every_face_of_a_tetrahedron_is_solved_with_each_module_once() {
    let s = solved(
        testmesh::regular_tetrahedron(40.0),
        "small",
        DesignRules::default(),
    );
    check_layouts(&s);
    assert!(s.layouts.iter().map(|l| l.modules.len()).sum::<usize>() > 20);
    assert_eq!(
        s.layouts.iter().filter(|l| l.connector.is_some()).count(),
        1
    );
}

/// The rules reach the router: a wider copper-to-edge rule keeps every trace further in.
#[test]
fn traces_keep_the_edge_clearance_of_the_rules_they_are_given() {
    let rules = DesignRules {
        edge_clearance: 0.45,
        ..DesignRules::default()
    };
    let s = solved(testmesh::regular_tetrahedron(40.0), "small", rules);
    check_layouts(&s);
    let wide = rules.trace_edge_inset();
    assert!(s.tasks.iter().zip(&s.layouts).all(|(t, l)| inside_face(
        &l.links,
        &t.trimmed,
        wide - 1e-9
    )));
}

/// The same task and seed give the same layout (the parallel run depends on it).
#[test]
fn a_face_solves_the_same_way_twice() {
    let s = solved(
        testmesh::regular_tetrahedron(40.0),
        "small",
        DesignRules::default(),
    );
    let again = layout_face(
        &s.tasks[0],
        &s.module,
        &s.connector,
        &SolveOptions::default(),
        &s.rules,
    )
    .unwrap();
    assert_eq!(again.tour, s.layouts[0].tour);
    assert_eq!(again.links, s.layouts[0].links);
}
