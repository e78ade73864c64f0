//! Assemblies of N copies of one tile rotated about an axis (`pcbend assemble`): the paper's
//! torus is four *sqtorus* quarter tiles, each turned 90° about the torus axis (§5.3).
//!
//! The rotation's line can be left out: a tile meant to be repeated has boundary loops that
//! the rotation carries onto each other (the quarter torus's two end rings). For every
//! ordered pair of loops (A, B) the centre c that maps A's centroid onto B's is solved in
//! the plane across the axis (`(I − R)·c = g_B − R·g_A`, invertible for any angle that is
//! not a whole turn), and it is kept when every vertex of A then lands within
//! [`SEAM_TOLERANCE_MM`] of a vertex of B, running the opposite way round (as two
//! consistently oriented surfaces sharing a loop do) — so copy k+1's loop A lies on copy k's
//! loop B and the copies join. A closed tile (no boundary) needs the centre given.

use crate::fmath::Det as _;
use glam::DVec3;

use super::MapMesh;
use super::object::{AssemblyFile, FORMAT, Part, Rigid3, SEAM_TOLERANCE_MM, Transform};

/// Which controller output each copy's chain goes to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Channels {
    /// Copy k on channel k: the chains run in parallel (the paper's four boards).
    #[default]
    PerCopy,
    /// All on channel 0: the copies daisy-chained (DOUT of one to DIN of the next).
    One,
}

/// What `pcbend assemble` was asked for.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RingOptions {
    pub copies: usize,
    /// Direction of the rotation axis (any length > 0).
    pub axis: DVec3,
    /// Degrees between neighbouring copies (right-handed about `axis`); default 360 / copies.
    pub angle_deg: Option<f64>,
    /// A point on the axis; default: found from the tile's boundary loops.
    pub centre: Option<DVec3>,
    pub channels: Channels,
}

/// Where a copy meets the next: loop `from` of copy k+1 lies on loop `to` of copy k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Seam {
    pub from: usize,
    pub to: usize,
    /// Largest distance between a vertex of the one and the nearest vertex of the other, mm.
    pub gap_mm: f64,
}

/// An assembly of rotated copies and how it came out.
#[derive(Clone, Debug)]
pub(crate) struct Ring {
    pub file: AssemblyFile,
    /// Unit axis, angle between copies, and the point on the axis used.
    pub axis: DVec3,
    pub angle_deg: f64,
    pub centre: DVec3,
    /// True when the centre was found from the boundary loops (not given).
    pub centre_found: bool,
    /// The tile's boundary loops (vertex indices in order).
    pub loops: Vec<Vec<usize>>,
    /// How neighbouring copies join, if they do.
    pub seam: Option<Seam>,
    /// Seams between copies: copies − 1, or copies when they close a full turn.
    pub seams: usize,
}

/// The mesh's boundary loops, each a cycle of vertex indices in the faces' orientation,
/// starting at its smallest vertex, sorted by that vertex. Pieces that do not close (only
/// in a broken hand-made mesh) are left out.
pub fn boundary_loops(mesh: &MapMesh) -> Vec<Vec<usize>> {
    use std::collections::{BTreeMap, BTreeSet};
    let mut next = BTreeMap::<usize, Vec<usize>>::new();
    for (a, b) in super::object::boundary_edges(mesh) {
        next.entry(a).or_default().push(b);
    }
    let mut used = BTreeSet::<(usize, usize)>::new();
    let mut loops = Vec::new();
    for (&start, outs) in &next {
        for &first in outs {
            if used.contains(&(start, first)) {
                continue;
            }
            let mut lp = vec![start];
            let (mut a, mut b) = (start, first);
            let closed = loop {
                used.insert((a, b));
                if b == start {
                    break true;
                }
                lp.push(b);
                let Some(&c) = next
                    .get(&b)
                    .and_then(|o| o.iter().find(|&&c| !used.contains(&(b, c))))
                else {
                    break false;
                };
                (a, b) = (b, c);
            };
            if closed {
                loops.push(lp);
            }
        }
    }
    loops
}

fn points(mesh: &MapMesh, lp: &[usize]) -> Vec<DVec3> {
    lp.iter().map(|&v| DVec3::from(mesh.vertices[v])).collect()
}

fn centroid(p: &[DVec3]) -> DVec3 {
    p.iter().copied().sum::<DVec3>() / p.len().max(1) as f64
}

/// How well `a` (moved by `at`) lies on `b`: the largest distance from a point of `a` to
/// its nearest point of `b`, when the loops have as many points and run opposite ways
/// (a[i] ↦ b[j], a[i+1] ↦ b[j−1]). Two consistently oriented surfaces joined along a loop
/// traverse it in opposite directions; a copy folded back onto its neighbour (which can also
/// put a symmetric ring on a ring) traverses it the same way and is refused.
fn loop_gap(a: &[DVec3], b: &[DVec3], at: &Rigid3) -> Option<f64> {
    if a.len() != b.len() || a.is_empty() {
        return None;
    }
    let m = b.len();
    let nearest: Vec<(usize, f64)> = a
        .iter()
        .map(|&p| {
            let q = at.point(p);
            (0..m)
                .map(|j| (j, b[j].distance(q)))
                .fold((0, f64::INFINITY), |x, y| if y.1 < x.1 { y } else { x })
        })
        .collect();
    let opposite = (0..m).all(|i| nearest[(i + 1) % m].0 == (nearest[i].0 + m - 1) % m);
    opposite.then(|| nearest.iter().map(|x| x.1).fold(0.0, f64::max))
}

/// The first pair of loops (in order) that `step` carries one onto the other.
pub(crate) fn seam(mesh: &MapMesh, loops: &[Vec<usize>], step: &Rigid3) -> Option<Seam> {
    let pts: Vec<Vec<DVec3>> = loops.iter().map(|l| points(mesh, l)).collect();
    (0..pts.len())
        .flat_map(|i| (0..pts.len()).map(move |j| (i, j)))
        .filter(|(i, j)| i != j)
        .find_map(|(i, j)| {
            loop_gap(&pts[i], &pts[j], step)
                .filter(|&g| g <= SEAM_TOLERANCE_MM)
                .map(|gap_mm| Seam {
                    from: i,
                    to: j,
                    gap_mm,
                })
        })
}

/// A point of the axis (unit `axis`) about which a turn of `deg` carries one boundary loop
/// onto another (module docs), with that seam; None when no pair of loops fits.
pub(crate) fn find_centre(
    mesh: &MapMesh,
    loops: &[Vec<usize>],
    axis: DVec3,
    deg: f64,
) -> Option<(DVec3, Seam)> {
    let turn = Rigid3::about(axis, deg, DVec3::ZERO);
    // a right-handed (u, v, axis) frame, so R·u = cos·u + sin·v
    let u = axis.any_orthonormal_vector();
    let v = axis.cross(u);
    let (c, s) = (deg.to_radians().cos_det(), deg.to_radians().sin_det());
    let det = (1.0 - c) * (1.0 - c) + s * s;
    if det < 1e-12 {
        return None; // a whole turn: every centre works, none is found
    }
    let g: Vec<DVec3> = loops.iter().map(|l| centroid(&points(mesh, l))).collect();
    for i in 0..loops.len() {
        for j in (0..loops.len()).filter(|&j| j != i) {
            let d = g[j] - turn.point(g[i]);
            if d.dot(axis).abs() > SEAM_TOLERANCE_MM {
                continue; // a turn about the axis cannot move a loop along it
            }
            let (du, dv) = (d.dot(u), d.dot(v));
            // (I − R) in the (u, v) plane is [[1 − c, s], [−s, 1 − c]]
            let x = ((1.0 - c) * du - s * dv) / det;
            let y = (s * du + (1.0 - c) * dv) / det;
            let centre = x * u + y * v + g[i].dot(axis) * axis;
            let step = Rigid3::about(axis, deg, centre);
            let a = points(mesh, &loops[i]);
            let b = points(mesh, &loops[j]);
            if let Some(gap_mm) = loop_gap(&a, &b, &step).filter(|&g| g <= SEAM_TOLERANCE_MM) {
                return Some((
                    centre,
                    Seam {
                        from: i,
                        to: j,
                        gap_mm,
                    },
                ));
            }
        }
    }
    None
}

fn round(v: DVec3) -> [f64; 3] {
    v.to_array().map(crate::geom::round_nm)
}

/// The assembly of `opts.copies` copies of the tile whose map is at `map` (as the assembly
/// will name it) and whose mesh is `mesh`.
pub(crate) fn ring(map: &str, mesh: &MapMesh, opts: &RingOptions) -> Result<Ring, String> {
    let n = opts.copies;
    if n == 0 {
        return Err("--copies must be at least 1".into());
    }
    if !opts.axis.is_finite() || opts.axis.length() < 1e-12 {
        return Err(format!(
            "the axis {:?} is not a direction",
            opts.axis.to_array()
        ));
    }
    let axis = opts.axis.normalize();
    let deg = opts.angle_deg.unwrap_or(360.0 / n as f64);
    if !deg.is_finite() || (n > 1 && (deg / 360.0).fract().abs() < 1e-9) {
        return Err(format!(
            "--angle {deg}: the copies would lie on each other (give an angle that is not a whole turn)"
        ));
    }
    let loops = boundary_loops(mesh);
    let (centre, centre_found, seam) = match opts.centre {
        Some(c) if c.is_finite() => {
            let s = seam(mesh, &loops, &Rigid3::about(axis, deg, c));
            (c, false, s)
        }
        Some(_) => return Err("--centre is not a finite point".into()),
        None => match find_centre(mesh, &loops, axis, deg) {
            Some((c, s)) => (c, true, Some(s)),
            None if loops.is_empty() => {
                return Err(
                    "the tile is closed (it has no boundary to join at): give the rotation's line with --centre X,Y,Z"
                        .into(),
                );
            }
            None => {
                return Err(format!(
                    "no two of the tile's {} boundary loops are a {deg}° turn about {:?} of each other, so the copies would not join: give the rotation's line with --centre X,Y,Z (or check --axis and --angle)",
                    loops.len(),
                    round(axis)
                ));
            }
        },
    };
    let whole = ((n as f64 * deg) / 360.0).fract().abs();
    let closes = n > 1 && !(1e-9..=1.0 - 1e-9).contains(&whole);
    let parts = (0..n)
        .map(|k| Part {
            map: map.to_string(),
            transform: Transform {
                rotate_axis: Some(round(axis)),
                rotate_deg: Some(crate::geom::round_nm(k as f64 * deg)),
                centre: Some(round(centre)),
                ..Transform::default()
            },
            channel: match opts.channels {
                Channels::PerCopy => k,
                Channels::One => 0,
            },
        })
        .collect();
    Ok(Ring {
        file: AssemblyFile {
            format: FORMAT.into(),
            parts,
        },
        axis,
        angle_deg: deg,
        centre,
        centre_found,
        loops,
        seam,
        seams: if seam.is_none() {
            0
        } else if closes {
            n
        } else {
            n - 1
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quarter of a torus (axis z through `c`, radii 100 / 20) as rings of 8 vertices at
    /// 0°, 30°, 60°, 90°: open at the first and last ring, like the paper's sqtorus.
    fn quarter_torus(c: DVec3) -> MapMesh {
        let (rings, m) = (4, 8);
        let mut vertices = Vec::new();
        for i in 0..rings {
            let a = (i as f64 * 30.0).to_radians();
            for j in 0..m {
                let b = (j as f64 * 360.0 / m as f64).to_radians();
                let r = 100.0 + 20.0 * b.cos_det();
                vertices.push(
                    (c + DVec3::new(r * a.cos_det(), r * a.sin_det(), 20.0 * b.sin_det()))
                        .to_array(),
                );
            }
        }
        let mut faces = Vec::new();
        for i in 0..rings - 1 {
            for j in 0..m {
                let (a, b) = (i * m + j, i * m + (j + 1) % m);
                let (c2, d) = (a + m, b + m);
                faces.push([a, b, d]);
                faces.push([a, d, c2]);
            }
        }
        MapMesh {
            vertices,
            faces,
            normals: Vec::new(),
        }
    }

    #[test]
    fn loops_of_a_quarter_torus() {
        let m = quarter_torus(DVec3::ZERO);
        let loops = boundary_loops(&m);
        assert_eq!(loops.len(), 2);
        assert_eq!(loops[0].len(), 8);
        assert_eq!(loops[0][0], 0);
        assert!(loops[1].iter().all(|&v| v >= 24));
        // a closed surface has none
        let closed = MapMesh {
            vertices: vec![[0.0; 3]; 4],
            faces: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
            normals: Vec::new(),
        };
        assert!(boundary_loops(&closed).is_empty());
    }

    #[test]
    fn the_centre_is_found_from_the_end_rings() {
        let c = DVec3::new(52.9, 0.92, -14.1);
        let m = quarter_torus(c);
        let r = ring(
            "t.leds.json",
            &m,
            &RingOptions {
                copies: 4,
                axis: DVec3::new(0.0, 0.0, 3.0),
                angle_deg: None,
                centre: None,
                channels: Channels::PerCopy,
            },
        )
        .unwrap();
        assert!(r.centre_found);
        assert!(r.centre.distance(c) < 1e-9, "{:?}", r.centre);
        assert_eq!(r.angle_deg, 90.0);
        assert_eq!(r.seams, 4);
        let s = r.seam.unwrap();
        assert!(s.gap_mm < 1e-9);
        // the 0° ring (loop 0) of copy k+1 lies on the 90° ring (loop 1) of copy k
        assert_eq!((s.from, s.to), (0, 1));
        assert_eq!(r.file.parts.len(), 4);
        assert_eq!(r.file.parts[3].channel, 3);
        assert_eq!(r.file.parts[2].transform.rotate_deg, Some(180.0));
        // turning the other way round the axis, the other ring leads; the first pair tried
        // (ring 0 onto ring 90°) also fits a −90° turn about (c.x + 100, c.y + 100), mirrored
        // across the tube (r ↦ 200 − r): a copy folded back onto its neighbour, refused
        // because it runs the seam the same way
        let back = ring(
            "t.leds.json",
            &m,
            &RingOptions {
                copies: 4,
                axis: DVec3::NEG_Z,
                angle_deg: None,
                centre: None,
                channels: Channels::One,
            },
        )
        .unwrap();
        assert!(back.centre.distance(c) < 1e-9, "{:?}", back.centre);
        assert_eq!(back.seam.map(|s| (s.from, s.to)), Some((1, 0)));
        assert!(back.file.parts.iter().all(|p| p.channel == 0));
        // three copies of a quarter do not close: two seams
        let three = ring(
            "t.leds.json",
            &m,
            &RingOptions {
                copies: 3,
                axis: DVec3::Z,
                angle_deg: Some(90.0),
                centre: None,
                channels: Channels::PerCopy,
            },
        )
        .unwrap();
        assert_eq!(three.seams, 2);
    }

    #[test]
    fn wrong_axis_or_closed_tile_is_an_error_and_a_given_centre_is_checked() {
        let c = DVec3::new(10.0, 20.0, 0.0);
        let m = quarter_torus(c);
        let opts = RingOptions {
            copies: 4,
            axis: DVec3::X,
            angle_deg: None,
            centre: None,
            channels: Channels::PerCopy,
        };
        let e = ring("t", &m, &opts).unwrap_err();
        assert!(e.contains("--centre"), "{e}");
        // a wrong centre is accepted (the user's choice) but the copies do not join
        let off = ring(
            "t",
            &m,
            &RingOptions {
                axis: DVec3::Z,
                centre: Some(c + DVec3::X),
                ..opts
            },
        )
        .unwrap();
        assert_eq!(off.seam, None);
        assert_eq!(off.seams, 0);
        let closed = MapMesh {
            vertices: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            faces: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
            normals: Vec::new(),
        };
        let e = ring(
            "t",
            &closed,
            &RingOptions {
                axis: DVec3::Z,
                ..opts
            },
        )
        .unwrap_err();
        assert!(e.contains("closed"), "{e}");
        let e = ring(
            "t",
            &m,
            &RingOptions {
                axis: DVec3::Z,
                angle_deg: Some(360.0),
                ..opts
            },
        )
        .unwrap_err();
        assert!(e.contains("whole turn"), "{e}");
    }
}
