//! Unit tests of `unfold`.

use super::*;
use crate::testmesh;

fn sheet_of(mesh: &Mesh, opts: &UnfoldOptions) -> Sheet {
    unfold(mesh, opts, &crate::rules::DesignRules::default())
        .expect("unfolds")
        .0
}

/// Distance from `p` to the line through `a` and `b`.
fn line_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    (b - a).normalize().perp_dot(p - a).abs()
}

/// The platonic solids (and a star) become one patch, every face on it once, and each face's trims
/// are what the hinge geometry prescribes: `HingeSpec::offset` of the hinge kind and bend
/// on a hinge edge, the cut pull-back (plus any shrink fix) on a cut edge; the placed
/// untrimmed triangle is the mesh face, and the trimmed edges sit those trims inside it.
#[test]
fn platonic_solids_unfold_to_one_patch_with_documented_trims() {
    let opts = UnfoldOptions::default();
    for (name, mesh) in [
        ("tetrahedron", testmesh::regular_tetrahedron(40.0)),
        ("cube", testmesh::cube(40.0)),
        ("icosahedron", testmesh::icosahedron(35.0)),
        // concave valleys: their cut edges take the thickness pull-back
        ("star", testmesh::star(40.0, 80.0)),
    ] {
        let sheet = sheet_of(&mesh, &opts);
        assert_eq!(sheet.patches.len(), 1, "{name}");
        let p = &sheet.patches[0];
        assert_eq!(p.faces.len(), mesh.faces.len(), "{name}");
        assert_eq!(p.hinges.len(), mesh.faces.len() - 1, "{name}: a tree");
        let mut seen: Vec<usize> = p.faces.iter().map(|f| f.face).collect();
        seen.sort_unstable();
        assert_eq!(seen, (0..mesh.faces.len()).collect::<Vec<_>>(), "{name}");
        let mut pulled = 0;
        let extra = |e: usize| sheet.shrinks.iter().find(|s| s.0 == e).map_or(0.0, |s| s.1);
        for f in &p.faces {
            let pts = mesh.face_points(f.face);
            for k in 0..3 {
                let e = mesh.face_edges[f.face][k];
                let want = match sheet.roles[e] {
                    Role::Hinge(kind) => opts.hinge.offset(kind, mesh.bend_angle(e)),
                    Role::Cut => {
                        let pb = layout::thickness_pullback(
                            &mesh,
                            e,
                            DesignRules::default().board_thickness,
                            DesignRules::default().outline_tolerance,
                        );
                        pulled += (pb > opts.fab_margin) as usize;
                        opts.fab_margin.max(pb) + extra(e)
                    }
                    Role::Boundary => panic!("{name}: closed mesh has a boundary edge"),
                };
                assert!(
                    (f.offsets[k] - want).abs() < 1e-12,
                    "{name} face {} edge {e}: trim {} ≠ {want}",
                    f.face,
                    f.offsets[k]
                );
                let (u, t) = (f.untrimmed, f.trimmed);
                let l2 = (u[(k + 1) % 3] - u[k]).length();
                let l3 = (pts[(k + 1) % 3] - pts[k]).length();
                assert!((l2 - l3).abs() < 1e-9, "{name}: flat face is the mesh face");
                for q in [t[k], t[(k + 1) % 3]] {
                    let d = line_distance(q, u[k], u[(k + 1) % 3]);
                    assert!((d - want).abs() < 1e-9, "{name}: trimmed edge {d} inside");
                }
            }
        }
        assert_eq!(
            pulled > 0,
            name == "star",
            "{name}: {pulled} pulled-back cut edges"
        );
        // a hinge joins its faces' trimmed edges exactly one hinge width apart
        for h in &p.hinges {
            let pf = sheet.face(h.parent);
            let cf = sheet.face(h.child);
            let kp = mesh.local_edge(h.parent, h.edge);
            let kc = mesh.local_edge(h.child, h.edge);
            for q in [cf.trimmed[kc], cf.trimmed[(kc + 1) % 3]] {
                let d = line_distance(q, pf.trimmed[kp], pf.trimmed[(kp + 1) % 3]);
                assert!((d - opts.hinge.width(h.kind)).abs() < 1e-9, "{name}");
            }
            assert!(h.length >= needed_length(&opts.hinge, h.kind, mesh.bend_angle(h.edge)));
        }
    }
}

/// Half hinges go where the bend is small: the cube's flat diagonals that are hinges are
/// all half hinges, its 90° edges full ones (90° is more than 40 % of the 180° a hinge
/// of that length bends safely).
#[test]
fn flat_edges_get_half_hinges() {
    let mesh = testmesh::cube(40.0);
    let sheet = sheet_of(&mesh, &UnfoldOptions::default());
    let mut flat = 0;
    for h in &sheet.patches[0].hinges {
        let alpha = mesh.bend_angle(h.edge).to_degrees();
        if alpha < 1e-6 {
            flat += 1;
            assert_eq!(h.kind, HingeKind::Half, "flat edge {}", h.edge);
        } else {
            assert!((alpha - 90.0).abs() < 1e-6);
            assert_eq!(h.kind, HingeKind::Full, "90° edge {}", h.edge);
        }
    }
    assert_eq!(flat, 6, "the dihedral tree keeps every flat diagonal");
}

/// Without `--connector-face` the root is a leaf of the hinge tree (one hinge); with it,
/// the chosen face roots the patch and comes first in its DFS order.
#[test]
fn the_root_is_a_leaf_or_the_connector_face() {
    let mesh = testmesh::icosahedron(35.0);
    let sheet = sheet_of(&mesh, &UnfoldOptions::default());
    let p = &sheet.patches[0];
    let touching = |f: usize| {
        p.hinges
            .iter()
            .filter(|h| h.parent == f || h.child == f)
            .count()
    };
    assert_eq!(touching(p.root), 1);
    assert_eq!(p.faces[0].face, p.root);
    assert_eq!(p.faces[0].parent_edge, None);
    for c in [0, 7, 19] {
        let opts = UnfoldOptions {
            connector_face: Some(c),
            ..UnfoldOptions::default()
        };
        let s = sheet_of(&mesh, &opts);
        assert_eq!(s.patches.len(), 1);
        assert_eq!(s.patches[0].root, c);
        assert_eq!(s.patches[0].faces[0].face, c);
    }
    let opts = UnfoldOptions {
        connector_face: Some(20),
        ..UnfoldOptions::default()
    };
    assert!(matches!(
        unfold(&mesh, &opts, &crate::rules::DesignRules::default()),
        Err(UnfoldError::NoSuchFace {
            face: 20,
            faces: 20
        })
    ));
}

/// A mesh too small for its hinges is refused with a scale, and that scale is enough.
#[test]
fn too_small_names_a_scale_that_fixes_it() {
    let mesh = testmesh::regular_tetrahedron(12.0);
    let scale = match unfold(
        &mesh,
        &UnfoldOptions::default(),
        &crate::rules::DesignRules::default(),
    ) {
        Err(UnfoldError::HingeTooShort { scale, .. })
        | Err(UnfoldError::FaceTooSmall { scale, .. }) => scale,
        other => panic!("expected too short / too small, got {other:?}"),
    };
    assert!(scale > 1.0);
    let s = sheet_of(&mesh.scaled(scale), &UnfoldOptions::default());
    assert_eq!(s.patches.len(), 1);
}

/// Two pieces of mesh give two patches, side by side on the sheet without touching;
/// a mesh larger than any panel is refused before any layout.
#[test]
fn components_and_panel_size() {
    let mesh = testmesh::twice(testmesh::regular_tetrahedron_table(40.0), 100.0);
    let sheet = sheet_of(&mesh, &UnfoldOptions::default());
    assert_eq!(sheet.patches.len(), 2);
    let bb = |p: &Patch| {
        let pts: Vec<DVec2> = p.faces.iter().flat_map(|f| f.trimmed).collect();
        crate::geom::Aabb::of(&pts)
    };
    let (a, b) = (bb(&sheet.patches[0]), bb(&sheet.patches[1]));
    assert!(b.min.x - a.max.x >= 10.0, "patches 10 mm apart at least");
    let big = testmesh::cube(2500.0);
    assert!(matches!(
        unfold(
            &big,
            &UnfoldOptions::default(),
            &crate::rules::DesignRules::default()
        ),
        Err(UnfoldError::TooLarge { .. })
    ));
}
