//! Where the assembly features go on the support: the connector's pocket and the cable's
//! channel, then every face's engraved number clear of them. Plain planning on the support's
//! face regions (the clipped, convex face polygons the bevel builder made, and the inner
//! triangles of a shell); [`super::holes`] builds what is planned here.
//!
//! * **Pocket**: the rectangle around the header's pins (each pin's pad square, where its
//!   solder stays, grown by the clearance). Under an open surface's shell it is a window
//!   through the shell (the wires leave at the back). Under a closed solid it is a slot
//!   straight through the solid, along the connector face's inward normal, out of the face
//!   that ray leaves by ([`Channel::Through`]); in a hollow closed support (`--support-shell`)
//!   it is a window into the hollow and an exit window in the far wall. When no straight
//!   channel fits inside one far face, the pocket is blind (pins' depth plus clearance) and a
//!   warning says so.
//! * **Labels**: the face number in the seven-segment font of [`super::glyph`], upright as
//!   the board's bottom text is, as large as fits (up to [`MAX_LABEL_HEIGHT`]) inside the face
//!   region less [`FEATURE_MARGIN`] and clear of pockets and channel openings by it; the
//!   centre is chosen among the region's centroid and a grid of points, largest label first,
//!   nearest the centroid on ties. Every groove and pocket floor keeps [`MIN_WALL`] of
//!   material before the ray straight down leaves the solid.

use crate::fmath::Det as _;
use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::glyph;
use super::print::{ENGRAVE_DEPTH, FEATURE_MARGIN, MAX_LABEL_HEIGHT, MIN_WALL};
use super::{Channel, FaceLabel, PlacedLabel, PlacedPocket, Pocket, SupportError};
use crate::geom::{convex_distance, in_convex, ray_triangle};
use crate::mesh::Mesh;

/// Pockets must stay this far inside their face region (mm): the connector's place is
/// decided by the board, so only a little margin is asked of it.
const POCKET_MARGIN: f64 = 0.2;

/// A surface of the support: the outer (chamfered) surface of a face, or a shell's inner copy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Surf {
    Outer(usize),
    Inner(usize),
}

/// Where a cut's walls end.
#[derive(Clone, Debug)]
pub(crate) enum Bottom {
    /// A floor this deep below the top loop.
    Floor(f64),
    /// The same loop projected onto another surface (a channel).
    Surface(Surf, Vec<DVec3>),
}

/// One hole in a surface and its walls: the top loop on `top`, walls along `dir` (into the
/// solid) down to `bottom`; with `bend`, the walls go `depth` along `dir` first, then along
/// the bend's direction to `bottom` (a channel that turns once, below the pins).
#[derive(Clone, Debug)]
pub(crate) struct Cut {
    pub top: Surf,
    pub pts: Vec<DVec3>,
    pub dir: DVec3,
    pub bend: Option<(f64, DVec3)>,
    pub bottom: Bottom,
}

/// A placed label and the grooves of its strokes.
type LabelCuts = (PlacedLabel, Vec<Cut>);

/// What the planner reads: the face regions of the support.
pub(crate) struct Surfaces<'a> {
    pub mesh: &'a Mesh,
    /// Clipped outer polygon of every face, counter-clockwise about its normal.
    pub outer: Vec<Vec<DVec3>>,
    /// The inner triangle of every shelled face (any orientation).
    pub inner: Vec<Option<[DVec3; 3]>>,
}

/// The plan: cuts to build, and what they are for the report.
pub(crate) struct Plan {
    pub cuts: Vec<Cut>,
    pub labels: Vec<PlacedLabel>,
    pub pockets: Vec<PlacedPocket>,
    pub warnings: Vec<String>,
}

/// A plane region in 2D: origin, axes (`e1 × e2 = n`), convex CCW polygon.
struct Frame {
    o: DVec3,
    e1: DVec3,
    e2: DVec3,
}

impl Frame {
    fn new(o: DVec3, e1: DVec3, n: DVec3) -> Frame {
        let e1 = (e1 - n * e1.dot(n)).normalize();
        Frame {
            o,
            e1,
            e2: n.cross(e1),
        }
    }
    fn to2(&self, p: DVec3) -> DVec2 {
        DVec2::new((p - self.o).dot(self.e1), (p - self.o).dot(self.e2))
    }
    fn to3(&self, q: DVec2) -> DVec3 {
        self.o + self.e1 * q.x + self.e2 * q.y
    }
}

/// Least distance of `q` inside the convex CCW polygon (negative outside).
fn depth_inside(q: DVec2, poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            (b - a).perp_dot(q - a) / (b - a).length()
        })
        .fold(f64::INFINITY, f64::min)
}

fn ccw(mut p: Vec<DVec2>) -> Vec<DVec2> {
    if crate::geom::signed_area(&p) < 0.0 {
        p.reverse();
    }
    p
}

impl Surfaces<'_> {
    fn normal(&self, f: usize) -> DVec3 {
        self.mesh.face_normal(f)
    }

    /// The first mesh face (other than `skip`) the ray `o + t·d`, t > 0, meets, and t.
    fn first_hit(&self, o: DVec3, d: DVec3, skip: usize) -> Option<(usize, f64)> {
        (0..self.mesh.faces.len())
            .filter(|&g| g != skip)
            .filter_map(|g| ray_triangle(o, d, self.mesh.face_points(g), 1e-9).map(|t| (g, t)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    }

    /// The first inner triangle (other than `skip`) the ray meets.
    fn first_inner_hit(&self, o: DVec3, d: DVec3, skip: usize) -> Option<(usize, f64)> {
        (self.inner.iter().enumerate())
            .filter(|&(g, _)| g != skip)
            .filter_map(|(g, t)| t.and_then(|t| ray_triangle(o, d, t, 1e-9)).map(|x| (g, x)))
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
    }

    /// Do the rays down from `pts` (along `d`) keep at least `depth + MIN_WALL` of material
    /// under face `f` (the mesh, and the shell's inner surface of `f` when it has one)?
    fn solid_below(&self, f: usize, pts: &[DVec3], d: DVec3, depth: f64) -> bool {
        let need = depth + MIN_WALL;
        pts.iter().all(|&p| {
            let mesh_ok = self.first_hit(p, d, f).is_none_or(|(_, t)| t >= need);
            let inner_ok = self.inner[f]
                .is_none_or(|tri| project(p, d, tri[0], tri_normal(tri)).is_none_or(|t| t >= need));
            mesh_ok && inner_ok
        })
    }

    /// The outer region of face `f` in its own frame.
    fn outer_region(&self, f: usize, fr: &Frame) -> Vec<DVec2> {
        self.outer[f].iter().map(|&p| fr.to2(p)).collect()
    }
}

fn tri_normal(t: [DVec3; 3]) -> DVec3 {
    (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero()
}

/// Distance along `d` from `p` to the plane through `a` with normal `m`.
fn project(p: DVec3, d: DVec3, a: DVec3, m: DVec3) -> Option<f64> {
    let den = d.dot(m);
    (den.abs() > 1e-9).then(|| (a - p).dot(m) / den)
}

/// Projects loop `pts` along `d` onto the plane through `a` with normal `m`.
fn project_loop(pts: &[DVec3], d: DVec3, a: DVec3, m: DVec3) -> Option<Vec<DVec3>> {
    pts.iter()
        .map(|&p| project(p, d, a, m).map(|t| p + d * t))
        .collect()
}

/// Is loop `pts` (on the plane of the convex triangle `tri`) inside it by `margin`?
fn inside_triangle(pts: &[DVec3], tri: [DVec3; 3], margin: f64) -> bool {
    let n = tri_normal(tri);
    let fr = Frame::new(tri[0], tri[1] - tri[0], n);
    let poly = ccw(tri.iter().map(|&p| fr.to2(p)).collect());
    pts.iter()
        .all(|&p| depth_inside(fr.to2(p), &poly) >= margin)
}

/// Plans the pockets and channels first (they must be where the connector is), then the
/// labels around them.
pub(crate) fn plan(
    s: &Surfaces,
    labels: &[FaceLabel],
    pockets: &[Pocket],
    clearance: f64,
    closed_shell: bool,
) -> Result<Plan, SupportError> {
    let nf = s.mesh.faces.len();
    let mut plan = Plan {
        cuts: Vec::new(),
        labels: Vec::new(),
        pockets: Vec::new(),
        warnings: Vec::new(),
    };
    // loops (3D, on the outer face) the labels must keep clear of
    let mut keep_out: Vec<Vec<Vec<DVec3>>> = vec![Vec::new(); nf];
    // every pocket first, so no channel comes out where another connector sits; a pocket
    // that cannot be built is left to the user with a warning (it is a convenience: the
    // board and the support are still right without it)
    let mut rects = Vec::with_capacity(pockets.len());
    for pk in pockets {
        check_pocket(s, pk)?;
        match pocket_rect(s, pk, clearance) {
            Ok(rect) => {
                keep_out[pk.face].push(rect.clone());
                rects.push(Some(rect));
            }
            Err(why) => {
                plan.warnings.push(no_pocket(pk, clearance, &why));
                rects.push(None);
            }
        }
    }
    for (pk, rect) in pockets.iter().zip(rects) {
        let Some(rect) = rect else { continue };
        let planned = plan_pocket(
            s,
            labels,
            pk,
            rect,
            clearance,
            closed_shell,
            &mut plan,
            &mut keep_out,
        );
        if let Err(why) = planned {
            plan.warnings.push(no_pocket(pk, clearance, &why));
        }
    }
    let placed: Vec<Result<Option<LabelCuts>, SupportError>> = labels
        .par_iter()
        .map(|l| place_label(s, l, &keep_out[l.face.min(nf.saturating_sub(1))]))
        .collect();
    for (l, r) in labels.iter().zip(placed) {
        match r? {
            Some((p, cuts)) => {
                plan.labels.push(p);
                plan.cuts.extend(cuts);
            }
            None => plan.warnings.push(format!(
                "face {}: no room for its engraved number (digits need {:.1} mm)",
                l.face,
                glyph::min_height()
            )),
        }
    }
    Ok(plan)
}

/// Does face `b`'s number (if it gets one) still fit with the opening `extra` on it?
fn label_fits(
    s: &Surfaces,
    labels: &[FaceLabel],
    b: usize,
    extra: &[DVec3],
    keep_out: &[Vec<Vec<DVec3>>],
) -> bool {
    let Some(l) = labels.iter().find(|l| l.face == b) else {
        return true;
    };
    let mut k = keep_out[b].clone();
    k.push(extra.to_vec());
    matches!(place_label(s, l, &k), Ok(Some(_)))
}

/// The pocket data the circuit hands over is consistent: a face of the mesh, pins with a size.
/// (A failure here is a bug upstream, not the geometry's: it stays an error.)
fn check_pocket(s: &Surfaces, pk: &Pocket) -> Result<(), SupportError> {
    let nf = s.mesh.faces.len();
    let bad = |reason: String| SupportError::Pocket {
        face: pk.face,
        reason,
    };
    if pk.face >= nf {
        return Err(bad(format!("no such face (mesh has {nf})")));
    }
    if pk.pins.is_empty() || !(pk.pad > 0.0 && pk.depth > 0.0) {
        return Err(bad("no pins, or a pin without size or depth".into()));
    }
    Ok(())
}

/// The warning for a pocket left out: why, and the recess to cut by hand (the pins' pad
/// squares grown by the clearance, as deep as pins and solder reach plus the clearance).
fn no_pocket(pk: &Pocket, clearance: f64, why: &str) -> String {
    format!(
        "face {}: no connector pocket in the support ({why}); cut a {} recess {:.1} mm deep \
         under the header's pins by hand, or the board will not lie flat",
        pk.face,
        no_pocket_size(pk, clearance),
        pk.depth + clearance
    )
}

/// The pocket's opening on its face: the pins' pad squares grown by the clearance, as a
/// rectangle along the pin row; the reason when it leaves the face's flat region.
fn pocket_rect(s: &Surfaces, pk: &Pocket, clearance: f64) -> Result<Vec<DVec3>, String> {
    let a = pk.face;
    let n = s.normal(a);
    let row = if pk.pins.len() > 1 {
        pk.pins[pk.pins.len() - 1] - pk.pins[0]
    } else {
        n.any_orthonormal_vector()
    };
    let fr = Frame::new(s.outer[a][0], row, n);
    let q: Vec<DVec2> = pk.pins.iter().map(|&p| fr.to2(p)).collect();
    let grow = pk.pad / 2.0 + clearance;
    let lo = q.iter().fold(DVec2::splat(f64::INFINITY), |m, &p| m.min(p)) - grow;
    let hi = q
        .iter()
        .fold(DVec2::splat(f64::NEG_INFINITY), |m, &p| m.max(p))
        + grow;
    let rect2 = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let rect: Vec<DVec3> = rect2.iter().map(|&p| fr.to3(p)).collect();
    let region = s.outer_region(a, &fr);
    if let Some(m) = rect2
        .iter()
        .map(|&p| depth_inside(p, &region))
        .reduce(f64::min)
        && m < POCKET_MARGIN
    {
        return Err(format!(
            "the pocket around the connector's pins would reach {:.2} mm past the face's flat \
             region, into chamfers and corners",
            POCKET_MARGIN - m
        ));
    }
    Ok(rect)
}

/// A shell's window cut down to what the inner face has room for: the pocket rectangle
/// clipped by the inner triangle (seen along the face normal) shrunk by twice the margin,
/// with its image on the inner face and how many pins' pad squares lie wholly inside it.
/// None when no pad-sized window is left.
fn clipped_window(
    s: &Surfaces,
    pk: &Pocket,
    rect: &[DVec3],
    tri: [DVec3; 3],
) -> Option<(Vec<DVec3>, Vec<DVec3>, usize)> {
    let n = s.normal(pk.face);
    let fr = Frame::new(rect[0], rect[1] - rect[0], n);
    let t2 = ccw(tri.iter().map(|&p| fr.to2(p)).collect());
    let mut poly = ccw(rect.iter().map(|&p| fr.to2(p)).collect());
    for i in 0..3 {
        let (p, e) = (t2[i], t2[(i + 1) % 3] - t2[i]);
        let len = e.length();
        poly = crate::geom::clip_convex(&poly, |x| e.perp_dot(x - p) / len - 2.0 * POCKET_MARGIN);
    }
    if poly.len() < 3 || crate::geom::signed_area(&poly) < pk.pad * pk.pad {
        return None;
    }
    let top: Vec<DVec3> = poly.iter().map(|&p| fr.to3(p)).collect();
    let win = project_loop(&top, -n, tri[0], tri_normal(tri))
        .filter(|w| inside_triangle(w, tri, POCKET_MARGIN))?;
    let h = pk.pad / 2.0;
    let corners = [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, y)| DVec2::new(x, y));
    let free = (pk.pins.iter())
        .filter(|&&c| corners.iter().all(|&d| in_convex(fr.to2(c) + d, &poly)))
        .count();
    Some((top, win, free))
}

/// Plans one pocket and the cable's way out, falling back to a blind pocket, then (in a
/// shell) to a window cut down to the inner face, each with a warning; the reason when no
/// pocket at all can be built.
#[allow(clippy::too_many_arguments)]
fn plan_pocket(
    s: &Surfaces,
    labels: &[FaceLabel],
    pk: &Pocket,
    rect: Vec<DVec3>,
    clearance: f64,
    closed_shell: bool,
    plan: &mut Plan,
    keep_out: &mut [Vec<Vec<DVec3>>],
) -> Result<(), String> {
    let a = pk.face;
    let n = s.normal(a);
    let down = -n;
    let mut top = rect;
    let blind = |plan: &mut Plan, top: &[DVec3], why: &str| -> Result<Channel, String> {
        let depth = pk.depth + clearance;
        if !s.solid_below(a, top, down, depth) {
            return Err(format!(
                "{why}, and the support is too thin under the connector for a {depth:.1} mm \
                 blind pocket"
            ));
        }
        plan.warnings.push(format!(
            "face {a}: {why}; the connector's pocket is blind ({depth:.1} mm deep): drill the \
             cable's way out by hand"
        ));
        plan.cuts.push(Cut {
            top: Surf::Outer(a),
            pts: top.to_vec(),
            dir: down,
            bend: None,
            bottom: Bottom::Floor(depth),
        });
        Ok(Channel::Blind)
    };
    let channel = if let Some(tri) = s.inner[a] {
        // a shell: a window through it; when the inner face is too small for it, a blind
        // pocket in the wall, else the window cut down to the inner face
        let full = project_loop(&top, down, tri[0], tri_normal(tri))
            .filter(|w| inside_triangle(w, tri, POCKET_MARGIN));
        let misfit = "the window under the connector does not fit the shell's inner face";
        let win = match full {
            Some(win) => Some(win),
            None if s.solid_below(a, &top, down, pk.depth + clearance) => None,
            None => {
                let (cut, win, free) = clipped_window(s, pk, &top, tri)
                    .ok_or_else(|| format!("{misfit}, not even cut down to it"))?;
                let n = pk.pins.len();
                plan.warnings.push(if free == n {
                    format!(
                        "face {a}: {misfit}; the window is cut down to it: all {n} pins' pads \
                         pass, with less than the {clearance} mm clearance around them"
                    )
                } else {
                    format!(
                        "face {a}: {misfit}; the window is cut down to it and only {free} of \
                         the {n} pins' pads pass: file the opening out to {} by hand",
                        no_pocket_size(pk, clearance)
                    )
                });
                top = cut;
                Some(win)
            }
        };
        match win {
            None => blind(plan, &top, misfit)?,
            Some(win) => shell_window(s, labels, a, &top, win, closed_shell, plan, keep_out),
        }
    } else {
        // straight down first; else down past the pins, then turned toward a far face
        let rect = &top;
        let depth = pk.depth + clearance;
        let kink: Vec<DVec3> = rect.iter().map(|&p| p + down * depth).collect();
        let room = s.solid_below(a, rect, down, depth);
        let dirs = exit_directions(s, a, &kink, down);
        // a way out that leaves the far face room for its number first, any way out next
        let found = [true, false].into_iter().find_map(|keep_label| {
            let ok =
                |x: &(usize, Vec<DVec3>)| !keep_label || label_fits(s, labels, x.0, &x.1, keep_out);
            far_exit_solid(s, a, rect, down, keep_out)
                .filter(ok)
                .map(|x| (None, x))
                .or_else(|| {
                    dirs.iter().filter(|_| room).find_map(|&d| {
                        far_exit_solid(s, a, &kink, d, keep_out)
                            .filter(ok)
                            .map(|x| (Some((depth, d)), x))
                    })
                })
        });
        match found {
            Some((bend, (b, exit))) => {
                keep_out[b].push(exit.clone());
                plan.cuts.push(Cut {
                    top: Surf::Outer(a),
                    pts: rect.clone(),
                    dir: down,
                    bend,
                    bottom: Bottom::Surface(Surf::Outer(b), exit),
                });
                Channel::Through { exit_face: b }
            }
            None => blind(
                plan,
                rect,
                "no straight channel through the solid fits one far face",
            )?,
        }
    };
    plan.pockets.push(PlacedPocket {
        face: a,
        outline: top,
        depth: matches!(channel, Channel::Blind).then_some(pk.depth + clearance),
        channel,
    });
    Ok(())
}

/// The recess a header needs, as "L x W mm" (see [`no_pocket`]).
fn no_pocket_size(pk: &Pocket, clearance: f64) -> String {
    let span = pk
        .pins
        .last()
        .zip(pk.pins.first())
        .map_or(0.0, |(a, b)| a.distance(*b));
    let across = pk.pad + 2.0 * clearance;
    format!("{:.1} x {across:.1} mm", span + across)
}

/// The window `top` (on outer face `a`) through a shell to `win` on its inner face, and in a
/// hollow closed support the cable's way out of the hollow.
#[allow(clippy::too_many_arguments)]
fn shell_window(
    s: &Surfaces,
    labels: &[FaceLabel],
    a: usize,
    top: &[DVec3],
    win: Vec<DVec3>,
    closed_shell: bool,
    plan: &mut Plan,
    keep_out: &mut [Vec<Vec<DVec3>>],
) -> Channel {
    let down = -s.normal(a);
    plan.cuts.push(Cut {
        top: Surf::Outer(a),
        pts: top.to_vec(),
        dir: down,
        bend: None,
        bottom: Bottom::Surface(Surf::Inner(a), win.clone()),
    });
    {
        if !closed_shell {
            Channel::Back
        } else {
            let dirs = exit_directions(s, a, &win, down);
            let found = [true, false].into_iter().find_map(|keep_label| {
                dirs.iter().find_map(|&d| {
                    far_exit_hollow(s, a, &win, d, keep_out)
                        .filter(|x| !keep_label || label_fits(s, labels, x.0, &x.2, keep_out))
                        .map(|x| (d, x))
                })
            });
            match found {
                Some((d, (b, inner_loop, outer_loop))) => {
                    keep_out[b].push(outer_loop.clone());
                    plan.cuts.push(Cut {
                        top: Surf::Inner(b),
                        pts: inner_loop,
                        dir: d,
                        bend: None,
                        bottom: Bottom::Surface(Surf::Outer(b), outer_loop),
                    });
                    Channel::Hollow { exit_face: Some(b) }
                }
                None => {
                    plan.warnings.push(format!(
                        "face {a}: the cable reaches the hollow, but no straight way out of \
                         it fits one face on the far side: drill it by hand"
                    ));
                    Channel::Hollow { exit_face: None }
                }
            }
        }
    }
}

/// Does `lp` (on outer face `b`) fit its region by `FEATURE_MARGIN` and keep clear of what is
/// there already?
fn fits_outer(s: &Surfaces, b: usize, lp: &[DVec3], keep_out: &[Vec<Vec<DVec3>>]) -> bool {
    let n = s.normal(b);
    let fr = Frame::new(s.outer[b][0], s.outer[b][1] - s.outer[b][0], n);
    let region = s.outer_region(b, &fr);
    let q = ccw(lp.iter().map(|&p| fr.to2(p)).collect());
    q.iter()
        .all(|&p| depth_inside(p, &region) >= FEATURE_MARGIN)
        && keep_out[b].iter().all(|k| {
            let kq = ccw(k.iter().map(|&p| fr.to2(p)).collect());
            convex_distance(&q, &kq) >= FEATURE_MARGIN
        })
}

/// Largest angle between a turned channel and the connector face's inward normal: steeper
/// channels would run along under the surface.
const MAX_TURN_DEG: f64 = 50.0;

/// The directions a channel from loop `from` may take out of the far side: straight `down`
/// first, then toward the centroid of every face that looks away from `down`'s start
/// (nearest to straight first, face index on ties).
fn exit_directions(s: &Surfaces, a: usize, from: &[DVec3], down: DVec3) -> Vec<DVec3> {
    let c = from.iter().copied().sum::<DVec3>() / from.len() as f64;
    let mut out: Vec<(f64, usize, DVec3)> = (0..s.mesh.faces.len())
        .filter(|&b| b != a && s.normal(b).dot(down) > 0.1)
        .filter_map(|b| {
            let d = (s.mesh.face_centroid(b) - c).normalize_or_zero();
            let ang = d.dot(down).clamp(-1.0, 1.0).acos_det();
            (ang <= MAX_TURN_DEG.to_radians()).then_some((ang, b, d))
        })
        .collect();
    out.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    std::iter::once(down)
        .chain(out.into_iter().map(|x| x.2))
        .collect()
}

/// The face a straight slot from loop `rect` (inside the solid under face `a`, or on it)
/// along `d` leaves the solid by, and the slot's opening there: every corner and the centre
/// must leave by the same face, and the opening must fit it.
fn far_exit_solid(
    s: &Surfaces,
    a: usize,
    rect: &[DVec3],
    d: DVec3,
    keep_out: &[Vec<Vec<DVec3>>],
) -> Option<(usize, Vec<DVec3>)> {
    let centre = rect.iter().copied().sum::<DVec3>() / rect.len() as f64;
    let mut face = None;
    for &p in rect.iter().chain(std::iter::once(&centre)) {
        let (g, _) = s.first_hit(p, d, a)?;
        if *face.get_or_insert(g) != g {
            return None;
        }
    }
    let b = face?;
    let nb = s.normal(b);
    if nb.dot(d) <= 0.1 {
        return None;
    }
    let exit = project_loop(rect, d, s.mesh.face_points(b)[0], nb)?;
    fits_outer(s, b, &exit, keep_out).then_some((b, exit))
}

/// From the window `win` on the inner surface of face `a`, straight along `d` across the
/// hollow: the inner face it meets, and the exit window's loops on that face's inner and
/// outer surfaces.
fn far_exit_hollow(
    s: &Surfaces,
    a: usize,
    win: &[DVec3],
    d: DVec3,
    keep_out: &[Vec<Vec<DVec3>>],
) -> Option<(usize, Vec<DVec3>, Vec<DVec3>)> {
    let mut face = None;
    for &p in win {
        let (g, _) = s.first_inner_hit(p, d, a)?;
        if *face.get_or_insert(g) != g {
            return None;
        }
    }
    let b = face?;
    let tri = s.inner[b]?;
    let inner_loop = project_loop(win, d, tri[0], tri_normal(tri))?;
    if !inside_triangle(&inner_loop, tri, POCKET_MARGIN) {
        return None;
    }
    // the outer surface the inner window's rays then leave by must be the same face
    for &p in &inner_loop {
        if s.first_hit(p, d, usize::MAX)?.0 != b {
            return None;
        }
    }
    let nb = s.normal(b);
    let outer_loop = project_loop(&inner_loop, d, s.mesh.face_points(b)[0], nb)?;
    fits_outer(s, b, &outer_loop, keep_out).then_some((b, inner_loop, outer_loop))
}

/// Places one face's number; None when even the smallest printable digits do not fit.
fn place_label(
    s: &Surfaces,
    l: &FaceLabel,
    keep_out: &[Vec<DVec3>],
) -> Result<Option<LabelCuts>, SupportError> {
    let nf = s.mesh.faces.len();
    let f = l.face;
    if f >= nf {
        return Err(SupportError::Label {
            face: f,
            reason: format!("no such face (mesh has {nf})"),
        });
    }
    let digits = l.text.chars().count();
    if glyph::strokes(&l.text, 1.0).is_none() {
        return Err(SupportError::Label {
            face: f,
            reason: format!("{:?} is not a number", l.text),
        });
    }
    let n = s.normal(f);
    let up = l.up - n * l.up.dot(n);
    if up.length() < 1e-9 {
        return Err(SupportError::Label {
            face: f,
            reason: "its up direction is normal to the face".into(),
        });
    }
    // x to the right, y up, seen from outside
    let right = up.normalize().cross(n);
    let fr = Frame::new(s.outer[f][0], right, n);
    let region = s.outer_region(f, &fr);
    let holes: Vec<Vec<DVec2>> = keep_out
        .iter()
        .map(|k| ccw(k.iter().map(|&p| fr.to2(p)).collect()))
        .collect();
    let asp = glyph::aspect(digits);
    let fits = |c: DVec2, h: f64| {
        let half = DVec2::new(asp * h, h) / 2.0;
        let r = [
            c - half,
            c + DVec2::new(half.x, -half.y),
            c + half,
            c + DVec2::new(-half.x, half.y),
        ];
        r.iter()
            .all(|&p| depth_inside(p, &region) >= FEATURE_MARGIN)
            && holes
                .iter()
                .all(|k| convex_distance(&r, k) >= FEATURE_MARGIN)
    };
    let centroid = region.iter().copied().sum::<DVec2>() / region.len() as f64;
    let bb = crate::geom::Aabb::of(&region);
    let mut cands = vec![centroid];
    const GRID: usize = 12;
    for j in 0..=GRID {
        for i in 0..=GRID {
            let t = DVec2::new(i as f64, j as f64) / GRID as f64;
            let c = bb.min + (bb.max - bb.min) * t;
            if in_convex(c, &region) {
                cands.push(c);
            }
        }
    }
    cands.sort_by(|a, b| {
        (*a - centroid)
            .length_squared()
            .total_cmp(&(*b - centroid).length_squared())
    });
    let hmin = glyph::min_height();
    let biggest = |c: DVec2| {
        if !fits(c, hmin) {
            return 0.0;
        }
        if fits(c, MAX_LABEL_HEIGHT) {
            return MAX_LABEL_HEIGHT;
        }
        let (mut lo, mut hi) = (hmin, MAX_LABEL_HEIGHT);
        for _ in 0..24 {
            let m = 0.5 * (lo + hi);
            if fits(c, m) { lo = m } else { hi = m }
        }
        lo
    };
    let mut best: Option<(DVec2, f64)> = None;
    for &c in &cands {
        let h = biggest(c);
        if h > best.map_or(0.0, |b| b.1) + 1e-9 {
            best = Some((c, h));
            if h >= MAX_LABEL_HEIGHT {
                break;
            }
        }
    }
    let Some((c, mut h)) = best else {
        return Ok(None);
    };
    while h >= hmin {
        let strokes = glyph::strokes(&l.text, h).unwrap_or_default();
        let loops: Vec<Vec<DVec3>> = strokes
            .iter()
            .map(|r| r.iter().map(|&p| fr.to3(c + p)).collect())
            .collect();
        if loops
            .iter()
            .all(|lp| s.solid_below(f, lp, -n, ENGRAVE_DEPTH))
        {
            let placed = PlacedLabel {
                face: f,
                text: l.text.clone(),
                height: h,
                strokes: loops.len(),
            };
            let cuts = loops
                .into_iter()
                .map(|pts| Cut {
                    top: Surf::Outer(f),
                    pts,
                    dir: -n,
                    bend: None,
                    bottom: Bottom::Floor(ENGRAVE_DEPTH),
                })
                .collect();
            return Ok(Some((placed, cuts)));
        }
        h *= 0.85;
    }
    Ok(None)
}
