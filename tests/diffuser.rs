//! The light diffuser, read back from its STL bytes against the board it was made for: a
//! closed 2-manifold; one lidded housing over every LED module, centred on the parts it
//! covers; nothing of the diffuser within the clearance of any part below the lids (and
//! nothing at all over the connector); nothing higher than the strips outside the trimmed
//! faces (no housing crosses a hinge line); the flat outline on the board's own trims;
//! every lid high enough for its module's tallest part; at concave folds, everything above
//! the strips on its face's side of the bisector plane, so that folded it closes.
//! Run on the shipped example, the paper's dome (81 faces, 2000+ LEDs) and star (concave
//! folds), through the library, and on the example through the CLI (flags, report, errors,
//! determinism).
// checks on the host: std's trigonometry is fine here (clippy.toml)
#![allow(clippy::disallowed_methods)]

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DVec2, DVec3};
use pcbend::DiffuserOptions;
use pcbend::TriMesh;
use pcbend::testing::kicad::footprint;
use pcbend::testing::pipeline;
use pcbend::{Config, Design};

type Tri = [DVec3; 3];

fn read_stl(bytes: &[u8]) -> Vec<Tri> {
    assert!(bytes.len() >= 84, "STL too short");
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "STL size");
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as f64;
    (0..n)
        .map(|i| {
            let o = 84 + 50 * i + 12;
            [0, 1, 2].map(|k| DVec3::new(f(o + 12 * k), f(o + 12 * k + 4), f(o + 12 * k + 8)))
        })
        .collect()
}

/// Vertices welded where the file's coordinates are equal.
fn welded(tris: &[Tri]) -> TriMesh {
    let mut index = BTreeMap::new();
    let mut m = TriMesh::default();
    for t in tris {
        let ids = t.map(|v| {
            let key = [v.x, v.y, v.z].map(|x| (x as f32).to_bits());
            *index.entry(key).or_insert_with(|| {
                m.vertices.push(v);
                m.vertices.len() - 1
            })
        });
        m.triangles.push(ids);
    }
    m
}

/// Triangles bucketed by the 1 mm cells their footprint covers.
struct Grid {
    tris: Vec<Tri>,
    cells: BTreeMap<(i64, i64), Vec<usize>>,
}

const CELL: f64 = 1.0;

impl Grid {
    fn new(tris: Vec<Tri>) -> Grid {
        let mut cells: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
        for (i, t) in tris.iter().enumerate() {
            let (lo, hi) = bbox(t);
            for x in (lo.x / CELL).floor() as i64..=(hi.x / CELL).floor() as i64 {
                for y in (lo.y / CELL).floor() as i64..=(hi.y / CELL).floor() as i64 {
                    cells.entry((x, y)).or_default().push(i);
                }
            }
        }
        Grid { tris, cells }
    }

    fn near(&self, lo: DVec2, hi: DVec2) -> Vec<usize> {
        let mut out = Vec::new();
        for x in (lo.x / CELL).floor() as i64..=(hi.x / CELL).floor() as i64 {
            for y in (lo.y / CELL).floor() as i64..=(hi.y / CELL).floor() as i64 {
                if let Some(v) = self.cells.get(&(x, y)) {
                    out.extend(v);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The material above point `p`: sorted (bottom, top) intervals, from the heights where
    /// the vertical line through `p` crosses the surface.
    fn column(&self, p: DVec2) -> Vec<(f64, f64)> {
        let mut z = Vec::new();
        for i in self.near(p, p) {
            let [a, b, c] = self.tris[i];
            let (a2, b2, c2) = (a.truncate(), b.truncate(), c.truncate());
            let d = (b2 - a2).perp_dot(c2 - a2);
            if d.abs() < 1e-12 {
                continue; // vertical
            }
            let wb = (p - a2).perp_dot(c2 - a2) / d;
            let wc = (b2 - a2).perp_dot(p - a2) / d;
            let wa = 1.0 - wb - wc;
            if wa >= 0.0 && wb >= 0.0 && wc >= 0.0 {
                z.push(a.z * wa + b.z * wb + c.z * wc);
            }
        }
        z.sort_by(f64::total_cmp);
        z.dedup_by(|x, y| (*x - *y).abs() < 1e-6);
        assert!(z.len() % 2 == 0, "odd crossings at {p}: {z:?}");
        z.chunks(2).map(|c| (c[0], c[1])).collect()
    }
}

fn bbox(t: &Tri) -> (DVec2, DVec2) {
    let lo = t[0].min(t[1]).min(t[2]).truncate();
    let hi = t[0].max(t[1]).max(t[2]).truncate();
    (lo, hi)
}

fn rot(v: DVec2, a: f64) -> DVec2 {
    DVec2::from_angle(a).rotate(v)
}

/// The part of triangle `t` below height `zc`, as a polygon.
fn below(t: &Tri, zc: f64) -> Vec<DVec3> {
    let mut out = Vec::new();
    for k in 0..3 {
        let (p, q) = (t[k], t[(k + 1) % 3]);
        let (pin, qin) = (p.z < zc, q.z < zc);
        if pin {
            out.push(p);
        }
        if pin != qin {
            let s = (zc - p.z) / (q.z - p.z);
            out.push(p + (q - p) * s);
        }
    }
    out
}

/// Whether the xy projection of convex polygon `poly` overlaps the interior of the convex
/// counter-clockwise polygon `rect` (separating axes; touching is not overlapping).
fn overlaps(poly: &[DVec2], rect: &[DVec2; 4]) -> bool {
    if poly.is_empty() {
        return false;
    }
    let mut axes = Vec::new();
    for ring in [poly, &rect[..]] {
        for k in 0..ring.len() {
            let e = ring[(k + 1) % ring.len()] - ring[k];
            if e.length() > 1e-9 {
                axes.push(e.perp().normalize());
            }
        }
    }
    !axes.iter().any(|n| {
        let (a0, a1) = span(poly, *n);
        let (b0, b1) = span(rect, *n);
        a1 <= b0 + 1e-9 || b1 <= a0 + 1e-9
    })
}

fn span(pts: &[DVec2], n: DVec2) -> (f64, f64) {
    pts.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let d = p.dot(n);
            (lo.min(d), hi.max(d))
        })
}

/// A part's courtyard on the sheet, grown by `by` (counter-clockwise corners).
fn courtyard(fp: &pcbend::testing::board::PlacedFootprint, by: f64) -> [DVec2; 4] {
    let (a, b) = footprint::get(&fp.footprint)
        .and_then(|f| f.courtyard())
        .unwrap_or_else(|| panic!("{} has no courtyard", fp.footprint));
    let (a, b) = (a - DVec2::splat(by), b + DVec2::splat(by));
    // KiCad's local frame is y down: this order is counter-clockwise on the sheet
    [a, DVec2::new(a.x, b.y), b, DVec2::new(b.x, a.y)]
        .map(|c| footprint::local_to_sheet(c, fp.at, fp.angle))
}

/// One LED module as the board holds it: its footprints and the cavity the module data
/// asks for (the box of its parts' courtyards in the module's frame).
struct ModuleOnBoard {
    reference: String,
    centre: DVec2,
    angle: f64,
    half: DVec2,
}

fn modules(d: &Design, module: &pcbend::testing::circuit::module::Module) -> Vec<ModuleOnBoard> {
    let led = module.led_part().unwrap();
    let mut by_index: BTreeMap<String, Vec<&pcbend::testing::board::PlacedFootprint>> =
        BTreeMap::new();
    for f in &d.board.footprints {
        let num = f
            .reference
            .trim_start_matches(|c: char| c.is_ascii_uppercase());
        if !f.reference.starts_with('J') {
            by_index.entry(num.to_string()).or_default().push(f);
        }
    }
    by_index
        .into_iter()
        .map(|(num, fps)| {
            assert_eq!(fps.len(), module.parts.len(), "module {num}");
            let d_fp = fps.iter().find(|f| f.footprint == led.footprint).unwrap();
            let angle = (d_fp.angle - led.rotation).to_radians();
            let pts: Vec<DVec2> = fps
                .iter()
                .flat_map(|f| courtyard(f, 0.0))
                .map(|p| rot(p, -angle))
                .collect();
            let lo = pts.iter().fold(DVec2::INFINITY, |a, p| a.min(*p));
            let hi = pts.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p));
            ModuleOnBoard {
                reference: d_fp.reference.clone(),
                centre: rot((lo + hi) / 2.0, angle),
                angle,
                half: (hi - lo) / 2.0,
            }
        })
        .collect()
}

fn design(mesh: &Path, module: &str) -> (Design, Config) {
    let mut cfg = Config::new(mesh.to_path_buf(), "d.kicad_pcb".into());
    cfg.module = module.into();
    cfg.diffuser = Some("d-diffuser.stl".into());
    let mut warnings = Vec::new();
    let m = pcbend::load_mesh(mesh, 1.0).unwrap().mesh;
    let m = pipeline::orient_open(m, false, &mut warnings).unwrap();
    let (d, _, _) = pipeline::compute(m, "d", &cfg, &mut warnings).unwrap();
    (d, cfg)
}

/// How far sheet point `p` of face `f` keeps from the bisector line of each concave fold of
/// the face for material `z` above the board (negative: past it), mm; infinite without
/// one. Folded, face A's material at distance x from the mesh edge and z above a board t
/// thick stays on A's side of the plane bisecting the free angle π − θ when
/// x ≥ (t + z)·tan(θ/2).
fn bisector_room(d: &Design, board: f64, f: usize, p: DVec2, z: f64) -> f64 {
    let u = d.sheet.face(f).untrimmed;
    (0..3)
        .filter_map(|k| {
            let e = d.mesh.face_edges[f][k];
            if d.mesh.edges[e].faces.1.is_none() || d.mesh.is_convex(e) {
                return None;
            }
            let theta = d.mesh.bend_angle(e);
            let (a, b) = (u[k], u[(k + 1) % 3]);
            let x = (b - a).normalize().perp_dot(p - a);
            Some(x - (board + z) * (theta / 2.0).tan())
        })
        .fold(f64::INFINITY, f64::min)
}

/// Whether face `f` has a concave fold with another face.
fn has_concave(d: &Design, f: usize) -> bool {
    d.mesh.face_edges[f].iter().any(|&e| {
        d.mesh.edges[e].faces.1.is_some() && !d.mesh.is_convex(e) && d.mesh.bend_angle(e) > 1e-9
    })
}

/// Every property, on the STL bytes the CLI would write for design `d`. Returns how many
/// housings stand lower than the diffuser's height (read from the STL).
fn check(label: &str, d: &Design, cfg: &Config) -> usize {
    let df = pipeline::build_diffuser(d, cfg).unwrap().unwrap();
    let bytes =
        pcbend::testing::support::stl_bytes_titled(&df.mesh, "pcbend diffuser test").unwrap();
    let tris = read_stl(&bytes);
    let o: DiffuserOptions = cfg.diffuser_options;
    let board = cfg.rules.board_thickness;

    // closed, consistently oriented 2-manifold with positive volume, as written
    welded(&tris)
        .check_closed_manifold()
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    assert_eq!(df.report.triangles, tris.len());
    // folded, nothing meets (convex folds open away; concave ones were given room)
    assert_eq!(df.report.fold_collisions, 0, "{label}: {:?}", df.report);
    assert_eq!(df.report.unfit, 0, "{label}: {:?}", df.report);

    let module = pipeline::load_module(&cfg.module).unwrap();
    // the lowest a lid may come: its underside over the module's tallest part (module data)
    let tall = module
        .parts
        .iter()
        .map(|p| p.height.as_ref().unwrap().mm)
        .fold(0.0, f64::max);
    let mods = modules(d, &module);
    assert!(mods.len() > 5, "{label}: {} modules", mods.len());
    assert_eq!(
        df.report.housings,
        mods.len(),
        "{label}: one housing per module"
    );
    let grid = Grid::new(tris);

    // a lid and nothing else over every module's centre, at the full height or lower but
    // clear of the tallest part; the cavity's walls where the module data puts them, so the
    // cavity is centred on the module's parts
    let top_at = |p: DVec2| -> Option<f64> {
        let c = grid.column(p);
        (c.len() == 1 && (c[0].1 - c[0].0 - o.lid).abs() < 1e-4).then_some(c[0].1)
    };
    let tops: Vec<f64> = mods
        .iter()
        .map(|m| {
            let t = top_at(m.centre).unwrap_or_else(|| {
                panic!(
                    "{label}: {} has no lidded cavity over it: {:?}",
                    m.reference,
                    grid.column(m.centre)
                )
            });
            assert!(
                t - o.lid >= tall - 1e-4 && t <= o.height + 1e-4,
                "{label}: {} lid at {t} mm: its underside must clear the {tall} mm part",
                m.reference
            );
            t
        })
        .collect();
    let lowered = tops.iter().filter(|&&t| t < o.height - 1e-4).count();
    let in_other_cavity = |p: DVec2, me: usize| {
        mods.iter().enumerate().any(|(j, m)| {
            let q = rot(p - m.centre, -m.angle);
            j != me
                && q.x.abs() < m.half.x + o.clearance + 0.05
                && q.y.abs() < m.half.y + o.clearance + 0.05
        })
    };
    let (mut measured, mut sides) = (0, 0);
    let mut worst = 0.0f64;
    for (i, m) in mods.iter().enumerate() {
        let top = tops[i];
        let lid_only = |p: DVec2| top_at(p).is_some_and(|t| (t - top).abs() < 1e-4);
        for axis in [DVec2::X, DVec2::Y] {
            let want = m.half.dot(axis) + o.clearance;
            // the edge of the lid-only region along ±axis, by bisection
            let edge = |sign: f64| {
                let at = |t: f64| m.centre + rot(axis * sign * t, m.angle);
                let (mut lo, mut hi) = (want - 0.2, want + 0.2);
                if !lid_only(at(lo)) || lid_only(at(hi)) || in_other_cavity(at(hi), i) {
                    return None;
                }
                for _ in 0..30 {
                    let mid = (lo + hi) / 2.0;
                    if lid_only(at(mid)) {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                // past the edge stands the wall (a neighbour's may be lower or higher), unless
                // a concave fold's bisector clipped it there
                let q = at(hi + 0.02);
                let c = grid.column(q);
                let clipped = (0..d.mesh.faces.len())
                    .any(|f| bisector_room(d, board, f, q, top) < 0.05 && has_concave(d, f));
                assert!(
                    (c.len() == 1 && c[0].0.abs() < 1e-4 && c[0].1 - o.lid >= tall - 1e-4)
                        || clipped,
                    "{label}: {} has no wall beside its cavity: {c:?}",
                    m.reference
                );
                Some(lo)
            };
            sides += 1;
            if let (Some(a), Some(b)) = (edge(1.0), edge(-1.0)) {
                measured += 1;
                let off = (a - b) / 2.0;
                worst = worst.max(off.abs());
                assert!(
                    off.abs() <= 0.05,
                    "{label}: {} housing off centre by {off} mm",
                    m.reference
                );
                assert!(
                    ((a + b) / 2.0 - want).abs() <= 0.05,
                    "{label}: {} cavity {} wide, want {}",
                    m.reference,
                    a + b,
                    2.0 * want
                );
            }
        }
    }
    assert!(
        measured * 10 >= sides * 9,
        "{label}: only {measured} of {sides} cavity widths measurable"
    );
    eprintln!(
        "{label}: {} housings ({lowered} lowered), {measured}/{sides} cavity widths measured, worst centre offset {worst:.4} mm",
        mods.len()
    );
    assert_eq!(df.report.lowered, lowered, "{label}");

    // clearance: below the lids nothing comes within the clearance of any part's courtyard;
    // over the connector nothing at all
    for f in &d.board.footprints {
        let r = courtyard(f, o.clearance - 0.002);
        let connector = f.reference.starts_with('J');
        // up to the underside of the lid over the part (read back: its housing's own)
        let zc = if connector {
            f64::INFINITY
        } else {
            top_at(f.at).map_or(o.height, |t| t) - o.lid - 1e-4
        };
        let lo = r.iter().fold(DVec2::INFINITY, |a, p| a.min(*p));
        let hi = r.iter().fold(DVec2::NEG_INFINITY, |a, p| a.max(*p));
        for i in grid.near(lo, hi) {
            let poly: Vec<DVec2> = below(&grid.tris[i], zc)
                .iter()
                .map(|v| v.truncate())
                .collect();
            assert!(
                !overlaps(&poly, &r),
                "{label}: diffuser material within {} mm of {} ({}): {:?}",
                o.clearance,
                f.reference,
                f.footprint,
                grid.tris[i]
            );
        }
    }

    // no housing crosses a hinge line: everything above the strips lies in one trimmed face
    let faces: Vec<[DVec2; 3]> = (0..d.mesh.faces.len())
        .map(|f| d.sheet.face(f).trimmed)
        .collect();
    let in_face = |t: &[DVec2; 3], p: DVec2| {
        (0..3).all(|k| (t[(k + 1) % 3] - t[k]).normalize().perp_dot(p - t[k]) > -2e-3)
    };
    for t in &grid.tris {
        if t.iter().all(|v| v.z <= o.strip + 1e-4) {
            continue;
        }
        let p = t.map(|v| v.truncate());
        assert!(
            faces.iter().any(|f| p.iter().all(|&q| in_face(f, q))),
            "{label}: material above the strips outside every trimmed face: {t:?}"
        );
    }

    // folded, it closes at concave folds: every vertex above the strips (which bend, and are
    // not modelled) keeps its face's side of the bisector plane
    let mut worst_room = f64::INFINITY;
    for t in &grid.tris {
        for v in t.iter().filter(|v| v.z > o.strip + 1e-4) {
            let p = v.truncate();
            if let Some(f) = (0..faces.len()).find(|&f| in_face(&faces[f], p)) {
                let r = bisector_room(d, board, f, p, v.z);
                worst_room = worst_room.min(r);
                assert!(
                    r > -1e-3,
                    "{label}: material at {v} is {:.4} mm past face {f}'s bisector",
                    -r
                );
            }
        }
    }
    if worst_room.is_finite() {
        eprintln!("{label}: closest to a concave fold's bisector: {worst_room:.4} mm");
    }

    // the flat outline: the board's trimmed corners and hinge strip corners are corners of the
    // part's bottom (where no concave fold pulled the plates back), and its bottom lies on
    // faces and strips only
    let spec = &cfg.unfold.hinge;
    let mut strips = Vec::new();
    let mut kept_corners: Vec<DVec2> = (0..faces.len())
        .filter(|&f| !has_concave(d, f))
        .flat_map(|f| faces[f])
        .collect();
    for h in d.sheet.patches.iter().flat_map(|p| &p.hinges) {
        let (a, w) = (h.length / 2.0, spec.width(h.kind));
        let s = [(0.0, -a), (w, -a), (w, a), (0.0, a)].map(|(u, s)| h.to_sheet(DVec2::new(u, s)));
        if !has_concave(d, h.parent) && !has_concave(d, h.child) {
            kept_corners.extend(s);
        }
        // a strip widened over pulled-back plates still lies on those faces
        strips.push(s);
    }
    let bottom: Vec<DVec2> = grid
        .tris
        .iter()
        .flat_map(|t| t.iter())
        .filter(|v| v.z == 0.0)
        .map(|v| v.truncate())
        .collect();
    let corner = |q: DVec2| bottom.iter().any(|p| (*p - q).length() < 2e-3);
    for c in &kept_corners {
        assert!(
            corner(*c),
            "{label}: no corner of the part at the board's corner {c}"
        );
    }
    let in_strip = |s: &[DVec2; 4], p: DVec2| {
        (0..4).all(|k| (s[(k + 1) % 4] - s[k]).normalize().perp_dot(p - s[k]) > -2e-3)
    };
    for t in grid.tris.iter().filter(|t| t.iter().all(|v| v.z == 0.0)) {
        let c = (t[0] + t[1] + t[2]).truncate() / 3.0;
        assert!(
            faces.iter().any(|f| in_face(f, c)) || strips.iter().any(|s| in_strip(s, c)),
            "{label}: the part's bottom reaches off the board's faces and hinges at {c}"
        );
    }
    lowered
}

/// The example with the defaults, and with 1.5 mm walls: those reach past the trimmed edges
/// of the modules nearest them (1.0 mm away) and must be clipped there.
#[test]
fn example_diffuser_reads_back_right() {
    let (d, mut cfg) = design(
        &common::root().join("examples/icosahedron-35mm.off"),
        "small",
    );
    assert_eq!(check("example", &d, &cfg), 0, "convex: nothing lowered");
    cfg.diffuser_options.wall = 1.5;
    check("example, 1.5 mm walls", &d, &cfg);
}

/// The paper's star: 12 of its edges are 53° concave folds (9 hinged, 3 cut). Folded, the
/// diffuser must close there: plates pulled back, housings near a fold lowered (read back
/// from the STL: some are, and none below its module's tallest part plus the lid), and the
/// fold test and the bisector read-back clean — for both modules and a taller diffuser.
#[test]
fn star_diffuser_folds_shut_at_concave_folds() {
    let Some(path) = common::paper_mesh("star-024") else {
        common::skip_no_mesh("star_diffuser_folds_shut_at_concave_folds", "star-024");
        return;
    };
    for module in ["small", "big"] {
        let (d, mut cfg) = design(&path, module);
        let label = format!("star-024 {module}");
        assert!(check(&label, &d, &cfg) > 0, "{label}: no housing lowered");
        cfg.diffuser_options.height = 5.0;
        assert!(check(&format!("{label}, 5 mm"), &d, &cfg) > 0);
    }
}

#[test]
fn dome_diffuser_reads_back_right() {
    let Some(path) = common::paper_mesh("dome-081") else {
        common::skip_no_mesh("dome_diffuser_reads_back_right", "dome-081");
        return;
    };
    let (d, cfg) = design(&path, "small");
    assert_eq!(check("dome-081", &d, &cfg), 0, "convex: nothing lowered");
}

/// The CLI: the file and its report entry, the summary line, and the same bytes on one
/// thread as on all.
#[test]
fn cli_writes_the_diffuser_and_reports_it() {
    let dir = common::scratch("diffuser-cli");
    let mesh = common::root().join("examples/icosahedron-35mm.off");
    let run = |threads: Option<&str>, stl: &str| {
        let mut c = std::process::Command::new(common::bin());
        c.args([
            mesh.to_str().unwrap(),
            "-o",
            dir.join("ico.kicad_pcb").to_str().unwrap(),
            "--diffuser",
            dir.join(stl).to_str().unwrap(),
            "--diffuser-height",
            "2.5",
            "--report",
            dir.join("r.json").to_str().unwrap(),
        ]);
        if let Some(t) = threads {
            c.env("RAYON_NUM_THREADS", t);
        }
        let out = c.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let summary = run(None, "a.stl");
    let a = common::read(&dir.join("a.stl"));
    assert!(a.starts_with(b"pcbend diffuser ico"));
    let r: serde_json::Value = serde_json::from_slice(&common::read(&dir.join("r.json"))).unwrap();
    let df = &r["diffuser"];
    let tris = read_stl(&a);
    assert_eq!(df["triangles"].as_u64().unwrap() as usize, tris.len());
    assert_eq!(df["housings"], r["leds"]["final"]);
    assert_eq!(df["parts"], r["patches"]);
    assert_eq!(df["height"].as_f64(), Some(2.5));
    let top = tris
        .iter()
        .flat_map(|t| t.iter())
        .map(|v| v.z)
        .fold(0.0, f64::max);
    assert!((top - 2.5).abs() < 1e-6, "{top}");
    assert!(df["print_minutes"].as_f64().unwrap() > 0.0);
    assert!(
        r["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|o| o.as_str().unwrap().ends_with("a.stl")),
        "{}",
        r["files"]
    );
    assert!(summary.contains("diffuser: 1 part,"), "{summary}");
    run(Some("1"), "b.stl");
    assert!(
        a == common::read(&dir.join("b.stl")),
        "the STL differs on one thread"
    );
}

/// Bad diffuser options exit 2 with a message naming the problem, and write nothing.
#[test]
fn bad_diffuser_options_exit_2_and_write_nothing() {
    let mesh = common::root().join("examples/icosahedron-35mm.off");
    for (extra, says) in [
        (
            &["--diffuser-height", "1.2"][..],
            "the module's 100n (C_0603_1608Metric) stands 0.9 mm",
        ),
        (
            &["--diffuser-height", "2.2", "--module", "big"][..],
            "WS2812B",
        ),
        (&["--diffuser-strip", "-0.4"][..], "--diffuser-strip"),
        (&["--diffuser-clearance", "nan"][..], "--diffuser-clearance"),
        (&["--outline-only"][..], "--outline-only"),
    ] {
        let dir = common::scratch("diffuser-bad");
        let mut args = vec![
            mesh.to_str().unwrap().to_string(),
            "-o".into(),
            dir.join("b.kicad_pcb").to_str().unwrap().into(),
            "--diffuser".into(),
            dir.join("b.stl").to_str().unwrap().into(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = common::run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(says), "{extra:?}: {err}");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "{extra:?} wrote files"
        );
    }
}
