//! A support a printer can take (`--max-print WxDxH`): when the solid fits the build volume
//! in no orientation, it is cut by planes into the fewest parts that each fit, every part
//! closed, laid on the bed in its own orientation (a cut face down where that fits), with
//! pin holes and engraved part numbers on the faces where two parts meet.
//!
//! # Cutting
//! Planes are perpendicular to the model's x, y or z axis. A part that does not fit is first
//! tried as 2, 3, … [`MAX_SLABS`] equal slabs along each axis, the fewest pieces that all fit
//! winning (ties: x before y before z); when none does, it is halved across its longest side
//! and each half planned the same way. Each plane is moved, within a sixth of a slab, to the
//! position that crosses the fewest faces of the input mesh — in practice through a row of face
//! corners, so whole faces stay on one part where the mesh allows — and then off the support's
//! vertices by [`split::GAP`].
//!
//! # Orientation
//! For each part the downward directions tried are its cut faces' outward normals (largest
//! face first: a flat face on the bed, no support material under it), then −z (as modelled),
//! +z, ±x, ±y; for each, the part's footprint is turned about the vertical by the
//! [`crate::unfold::fit`] search (every hull edge direction and every quarter degree), and the
//! first direction that fits under the height wins.
//!
//! # Joints
//! Where a part's cut face meets another's, two pin holes ([`print::PIN_HOLE`] wide,
//! [`print::PIN_DEPTH`] deep, for pins of 1.75 mm filament) go into both faces at the same
//! places, as far apart as the face allows, and each face gets its part numbers engraved, its
//! own first ("3-5" on part 3, "5-3" on part 5), upright as the model stands. Both need
//! material: a hole keeps [`print::MIN_WALL`] to every edge of the face and stays inside the
//! solid all the way down; a thin shell's cut (an open mesh's 2 mm support) has room for
//! neither, and the run says so (glue those joints; a thicker `--support-thickness` takes
//! pins).

use std::collections::{BTreeMap, BTreeSet};

use glam::{DMat3, DVec2, DVec3};
use serde::Serialize;

use super::holes::{emit_floor, emit_loops, emit_walls};
use super::shell::winding;
use super::split::{self, Cap, Piece, Plane};
use super::{SupportError, TriMesh, glyph, print};
use crate::fmath::Det as _;
use crate::mesh::Mesh;
use crate::unfold::fit::{MaxBoard, fit};

/// The most equal slabs a part is cut into along one axis before it is halved instead.
pub(crate) const MAX_SLABS: usize = 6;
/// How many times a part may be halved (each halving at least halves its longest side).
const MAX_HALVINGS: usize = 8;
/// Places tried for each pin (each try tests the solid below it).
const PIN_TRIES: usize = 48;
/// Sides of the polygon a pin hole is cut as.
const PIN_SIDES: usize = 16;

/// A printer's build volume, mm (`--max-print WxDxH`: bed width and depth, print height).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PrintVolume {
    pub w: f64,
    pub d: f64,
    pub h: f64,
}

impl std::fmt::Display for PrintVolume {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}x{}x{}", self.w, self.d, self.h)
    }
}

impl std::str::FromStr for PrintVolume {
    type Err = String;
    /// `WxDxH` in mm, e.g. `250x210x210`.
    fn from_str(s: &str) -> Result<Self, String> {
        let [w, d, h] = crate::unfold::fit::sizes(
            s,
            "WxDxH",
            "250x210x210",
            "print volume sides",
            crate::unfold::MAX_PANEL_MM,
        )?;
        Ok(PrintVolume { w, d, h })
    }
}

/// How a part lies on the bed, as its STL is written.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Orientation {
    /// The direction, in the model's coordinates, that faces the bed.
    pub down: [f64; 3],
    /// Whether that is a cut face (flat on the bed).
    pub cut_face_down: bool,
    /// The turn about the vertical that makes its footprint fit the bed, degrees.
    pub turn_deg: f64,
}

/// One printable part.
#[derive(Clone, Debug)]
pub(crate) struct PrintPart {
    /// In its print pose: on the bed (z from 0), inside `[0, w] × [0, d] × [0, h]` less
    /// [`print::BED_MARGIN`] on every side of the bed.
    pub mesh: TriMesh,
    pub size: DVec3,
    pub orientation: Orientation,
    /// Its volume before the pin holes and numbers were cut, mm³ (the parts' sum is the
    /// support's volume).
    pub solid_mm3: f64,
    /// The parts it joins (1-based numbers), ascending.
    pub joins: Vec<usize>,
    /// Pin holes cut into it.
    pub pins: usize,
    /// The rigid motion from the model's coordinates to the print pose.
    pub placement: Placement,
}

/// A rigid motion: `rot · p + shift`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Placement {
    pub rot: DMat3,
    pub shift: DVec3,
}

impl Placement {
    #[cfg(test)]
    pub(crate) fn apply(&self, p: DVec3) -> DVec3 {
        self.rot * p + self.shift
    }

    /// Rows `[r0, r1, r2, shift]` of the motion (the report's `transform`), rounded to the
    /// nanometre and 1e-12 so the JSON is the same on every machine.
    pub(crate) fn rows(&self) -> [[f64; 4]; 3] {
        let r = |x: f64, q: f64| (x * q).round() / q + 0.0;
        let m = self.rot.transpose();
        std::array::from_fn(|i| {
            let row = m.col(i);
            [
                r(row.x, 1e12),
                r(row.y, 1e12),
                r(row.z, 1e12),
                r(self.shift[i], 1e6),
            ]
        })
    }
}

/// Where two parts meet.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Joint {
    /// Part numbers (1-based), `a < b`.
    pub a: usize,
    pub b: usize,
    /// Pins (pin holes in each face).
    pub pins: usize,
    /// Whether the part numbers are engraved on both faces.
    pub labelled: bool,
    /// How wide the joint's face is where it is widest, mm: twice the largest distance from
    /// its edge (for a shell, the wall the cut crosses).
    pub width_mm: f64,
}

/// The support cut to fit.
#[derive(Clone, Debug, Default)]
pub(crate) struct Parts {
    pub parts: Vec<PrintPart>,
    pub joints: Vec<Joint>,
    pub warnings: Vec<String>,
}

/// Cuts `support` (a closed solid built on `mesh`) into parts that fit `vol`; a support that
/// fits as it is comes back as one part, laid on the bed.
pub(crate) fn cut_to_fit(
    support: &TriMesh,
    mesh: &Mesh,
    vol: PrintVolume,
) -> Result<Parts, SupportError> {
    check_faces(mesh, vol)?;
    let mut planner = Planner {
        mesh,
        vol,
        planes: Vec::new(),
    };
    let mut planned = Vec::new();
    planner.plan(Piece::whole(support.clone()), 0, &mut planned)?;
    let planes = planner.planes;
    let (pieces, poses): (Vec<Piece>, Vec<Pose>) = planned.into_iter().unzip();
    let mut warnings = Vec::new();
    let (features, joints) = plan_joints(&pieces, &planes, &mut warnings);
    let mut parts = Vec::with_capacity(pieces.len());
    for (i, (piece, pose)) in pieces.iter().zip(poses).enumerate() {
        let mut jobs = features.get(&i).cloned().unwrap_or_default();
        let mesh = match finish(piece, &jobs, &planes) {
            Ok(m) => m,
            Err(e) => {
                jobs.clear();
                warnings.push(format!(
                    "part {}: its pin holes and part numbers could not be cut ({e}); it is \
                     written without them",
                    i + 1
                ));
                piece.mesh.clone()
            }
        };
        // the pose the planner found: the holes leave the outside as it was
        let mut joins: Vec<usize> = (joints.iter())
            .filter_map(|j| {
                (j.a == i + 1)
                    .then_some(j.b)
                    .or((j.b == i + 1).then_some(j.a))
            })
            .collect();
        joins.sort_unstable();
        joins.dedup();
        let pins = jobs
            .iter()
            .flat_map(|(_, f)| f.iter())
            .filter(|f| f.pin)
            .count();
        let (placed, placement) = pose.place(&mesh);
        parts.push(PrintPart {
            mesh: placed,
            size: pose.size,
            orientation: pose.orientation(),
            solid_mm3: piece.mesh.signed_volume(),
            joins,
            pins,
            placement,
        });
    }
    Ok(Parts {
        parts,
        joints,
        warnings,
    })
}

/// A face whose triangle fits the volume in no orientation cannot be printed whole (exit 5,
/// naming it): cutting through faces is what the planes avoid, and the board lies on it.
fn check_faces(mesh: &Mesh, vol: PrintVolume) -> Result<(), SupportError> {
    for f in 0..mesh.faces.len() {
        let [a, b, c] = mesh.face_points(f);
        let n = (b - a).cross(c - a).normalize_or_zero();
        let (e1, e2) = super::holes::plane_frame(n);
        let flat: Vec<DVec2> = [a, b, c]
            .iter()
            .map(|p| DVec2::new(p.dot(e1), p.dot(e2)))
            .collect();
        let fits = [(vol.w, vol.d), (vol.w, vol.h), (vol.d, vol.h)]
            .iter()
            .any(|&(w, h)| fit(&flat, MaxBoard { w, h }).is_some());
        if !fits {
            let size = fit(
                &flat,
                MaxBoard {
                    w: f64::INFINITY,
                    h: f64::INFINITY,
                },
            )
            .map_or(DVec2::ZERO, |f| f.size);
            return Err(SupportError::FaceTooLargeToPrint {
                face: f,
                size: [size.x.max(size.y), size.x.min(size.y)],
                volume: vol.to_string(),
            });
        }
    }
    Ok(())
}

/// The cut planner: the planes it has made (indexed by the caps' `cut`).
struct Planner<'m> {
    mesh: &'m Mesh,
    vol: PrintVolume,
    planes: Vec<Plane>,
}

const AXES: [DVec3; 3] = [DVec3::X, DVec3::Y, DVec3::Z];

impl Planner<'_> {
    /// Appends to `out` the parts `piece` is cut into (the module documentation's rule),
    /// each with the pose it fits in.
    fn plan(
        &mut self,
        piece: Piece,
        halvings: usize,
        out: &mut Vec<(Piece, Pose)>,
    ) -> Result<(), SupportError> {
        if let Some(p) = pose(&piece, &self.planes, self.vol) {
            out.push((piece, p));
            return Ok(());
        }
        for k in 2..=MAX_SLABS {
            let mut best: Option<Vec<(Piece, Pose)>> = None;
            for axis in AXES {
                let Some(pieces) = self.slabs(&piece, axis, k) else {
                    continue;
                };
                let posed: Option<Vec<(Piece, Pose)>> = (pieces.into_iter())
                    .map(|p| pose(&p, &self.planes, self.vol).map(|o| (p, o)))
                    .collect();
                if let Some(posed) = posed
                    && best.as_ref().is_none_or(|b| posed.len() < b.len())
                {
                    best = Some(posed);
                }
            }
            if let Some(b) = best {
                out.extend(b);
                return Ok(());
            }
        }
        let size = extent(&piece.mesh);
        if halvings >= MAX_HALVINGS {
            return Err(SupportError::Print(format!(
                "a part of {:.0} x {:.0} x {:.0} mm still does not fit {} mm after {} cuts",
                size.x, size.y, size.z, self.vol, MAX_HALVINGS
            )));
        }
        let longest = (0..3)
            .max_by(|&a, &b| size[a].total_cmp(&size[b]).then(b.cmp(&a)))
            .unwrap_or(0);
        let halves = self.slabs(&piece, AXES[longest], 2).ok_or_else(|| {
            SupportError::Print("no plane could cut the support without grazing it".into())
        })?;
        for h in halves {
            self.plan(h, halvings + 1, out)?;
        }
        Ok(())
    }

    /// `piece` cut into `k` slabs along `axis` (every connected piece its own part), or None
    /// when a plane could not be placed or cut cleanly.
    fn slabs(&mut self, piece: &Piece, axis: DVec3, k: usize) -> Option<Vec<Piece>> {
        let (lo, hi) = span(&piece.mesh.vertices, axis);
        let step = (hi - lo) / k as f64;
        let mut done = Vec::new();
        let mut rest = vec![piece.clone()];
        for j in 1..k {
            let want = lo + j as f64 * step;
            let c = self.position(&piece.mesh.vertices, axis, want, step / 6.0)?;
            let plane = Plane { n: axis, c };
            let cut = self.planes.len();
            self.planes.push(plane);
            let mut next = Vec::new();
            for p in &rest {
                let (below, above) = split::split(p, plane, cut).ok()?;
                done.extend(below);
                next.extend(above);
            }
            rest = next;
        }
        done.extend(rest);
        Some(done)
    }

    /// Where near `want` a plane across `axis` crosses the fewest input faces (a face
    /// touched only within [`FACE_TOUCH`] of its corner does not count), nearest `want`
    /// among those, then moved clear of the support's vertices.
    fn position(&self, verts: &[DVec3], axis: DVec3, want: f64, reach: f64) -> Option<f64> {
        let spans: Vec<(f64, f64)> = (0..self.mesh.faces.len())
            .map(|f| {
                let p = self.mesh.face_points(f).map(|v| v.dot(axis));
                (p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]))
            })
            .collect();
        let crossed = |c: f64| {
            spans
                .iter()
                .filter(|&&(a, b)| a + FACE_TOUCH < c && c < b - FACE_TOUCH)
                .count()
        };
        let mut cands: Vec<f64> = (self.mesh.vertices.iter())
            .map(|v| v.dot(axis))
            .filter(|x| (x - want).abs() <= reach)
            .collect();
        cands.push(want);
        cands.sort_by(f64::total_cmp);
        cands.dedup();
        let best = cands.into_iter().min_by(|&a, &b| {
            crossed(a)
                .cmp(&crossed(b))
                .then((a - want).abs().total_cmp(&(b - want).abs()))
                .then(a.total_cmp(&b))
        })?;
        split::free_offset(verts, axis, best, reach)
    }
}

/// A plane within this distance of a face's corner (along the cut's axis) is not counted as
/// crossing that face, mm.
const FACE_TOUCH: f64 = 0.5;

fn span(verts: &[DVec3], axis: DVec3) -> (f64, f64) {
    verts
        .iter()
        .map(|v| v.dot(axis))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
}

fn extent(m: &TriMesh) -> DVec3 {
    let s = AXES.map(|a| {
        let (lo, hi) = span(&m.vertices, a);
        hi - lo
    });
    DVec3::from_array(s)
}

/// A part's print pose.
#[derive(Clone, Copy, Debug)]
struct Pose {
    down: DVec3,
    cut_face: bool,
    angle: f64,
    size: DVec3,
}

impl Pose {
    /// The frame of the bed: two horizontal axes and up.
    fn frame(&self) -> (DVec3, DVec3, DVec3) {
        let up = -self.down;
        let (a, b) = super::holes::plane_frame(up);
        (a, b, up)
    }

    fn orientation(&self) -> Orientation {
        let r = |x: f64| (x * 1e6).round() / 1e6 + 0.0;
        Orientation {
            down: self.down.to_array().map(r),
            cut_face_down: self.cut_face,
            turn_deg: r(self.angle.to_degrees()),
        }
    }

    /// `m` moved into its pose: turned, then on the bed with its box's corner
    /// [`print::BED_MARGIN`] in from the bed's corner.
    fn place(&self, m: &TriMesh) -> (TriMesh, Placement) {
        let (a, b, up) = self.frame();
        let (s, c) = self.angle.sin_cos_det();
        // the rows: the bed's x and y (the footprint turned by `angle`), then up
        let rot = DMat3::from_cols(a * c - b * s, a * s + b * c, up).transpose();
        let moved: Vec<DVec3> = m.vertices.iter().map(|&p| rot * p).collect();
        let lo = moved
            .iter()
            .fold(DVec3::splat(f64::INFINITY), |l, p| l.min(*p));
        let shift = DVec3::new(print::BED_MARGIN, print::BED_MARGIN, 0.0) - lo;
        let placed = TriMesh {
            vertices: moved.into_iter().map(|p| p + shift).collect(),
            triangles: m.triangles.clone(),
        };
        (placed, Placement { rot, shift })
    }
}

/// The first pose (in the module documentation's order) in which `piece` fits `vol`.
fn pose(piece: &Piece, planes: &[Plane], vol: PrintVolume) -> Option<Pose> {
    // the cut faces, largest first: outward normal and area
    let mut caps: BTreeMap<Cap, f64> = BTreeMap::new();
    for (t, cap) in piece.mesh.triangles.iter().zip(&piece.cap) {
        if let Some(c) = cap {
            let [p, q, r] = t.map(|i| piece.mesh.vertices[i]);
            *caps.entry(*c).or_default() += (q - p).cross(r - p).length() / 2.0;
        }
    }
    let mut by_area: Vec<(Cap, f64)> = caps.into_iter().collect();
    by_area.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
    let cap_downs = by_area.iter().map(|(c, _)| {
        let n = planes[c.cut].n;
        (if c.above { -n } else { n }, true)
    });
    let axis_downs = [
        -DVec3::Z,
        DVec3::Z,
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
    ]
    .into_iter()
    .map(|d| (d, false));
    first_fit(&piece.mesh.vertices, cap_downs.chain(axis_downs), vol)
}

/// The first of `downs` (direction, a cut face?) in which `verts` fit `vol`.
fn first_fit(
    verts: &[DVec3],
    downs: impl Iterator<Item = (DVec3, bool)>,
    vol: PrintVolume,
) -> Option<Pose> {
    for (down, cut_face) in downs {
        let mut p = Pose {
            down,
            cut_face,
            angle: 0.0,
            size: DVec3::ZERO,
        };
        let (a, b, up) = p.frame();
        let (lo, hi) = span(verts, up);
        if hi - lo > vol.h + 1e-9 {
            continue;
        }
        let flat: Vec<DVec2> = verts
            .iter()
            .map(|v| DVec2::new(v.dot(a), v.dot(b)))
            .collect();
        let bed = MaxBoard {
            w: vol.w - 2.0 * print::BED_MARGIN,
            h: vol.d - 2.0 * print::BED_MARGIN,
        };
        if let Some(f) = fit(&flat, bed) {
            p.angle = f.angle;
            p.size = DVec3::new(f.size.x, f.size.y, hi - lo);
            return Some(p);
        }
    }
    None
}

/// A flat part (a diffuser's, printed on its flat bottom) turned to fit `vol` and laid on
/// the bed; `what` names it in the error when it cannot fit.
pub(crate) fn lay_flat(
    m: &TriMesh,
    vol: PrintVolume,
    what: &str,
) -> Result<PrintPart, SupportError> {
    let pose =
        first_fit(&m.vertices, std::iter::once((-DVec3::Z, false)), vol).ok_or_else(|| {
            let e = extent(m);
            SupportError::PartTooLarge {
                what: what.to_string(),
                size: e.to_array(),
                volume: vol.to_string(),
            }
        })?;
    let (mesh, placement) = pose.place(m);
    Ok(PrintPart {
        mesh,
        size: pose.size,
        orientation: pose.orientation(),
        solid_mm3: m.signed_volume(),
        joins: Vec::new(),
        pins: 0,
        placement,
    })
}

/// A hole cut into a cap: its loop on the cut plane and its depth into the part.
#[derive(Clone, Debug)]
struct Hole {
    pts: Vec<DVec3>,
    depth: f64,
    /// A pin hole (else an engraved stroke).
    pin: bool,
}

/// Per part index: per cap, the holes to cut into it.
type Features = BTreeMap<usize, Vec<(Cap, Vec<Hole>)>>;

/// The cut plane's 2D frame, the same for both sides: `e1 × e2 = n`, `e2` as near the
/// model's up (+z, else +y) as the plane allows, so numbers stand as the model does.
struct CapFrame {
    o: DVec3,
    e1: DVec3,
    e2: DVec3,
    n: DVec3,
}

impl CapFrame {
    fn new(plane: Plane) -> CapFrame {
        let n = plane.n;
        let up = [DVec3::Z, DVec3::Y, DVec3::X]
            .into_iter()
            .map(|u| u - n * u.dot(n))
            .find(|u| u.length() > 0.1)
            .unwrap_or(DVec3::Y)
            .normalize();
        CapFrame {
            o: n * plane.c,
            e1: up.cross(n),
            e2: up,
            n,
        }
    }
    fn to2(&self, p: DVec3) -> DVec2 {
        DVec2::new((p - self.o).dot(self.e1), (p - self.o).dot(self.e2))
    }
    fn to3(&self, q: DVec2) -> DVec3 {
        self.o + self.e1 * q.x + self.e2 * q.y
    }
}

/// The boundary loops of the triangles of `piece` tagged `cap`, as vertex ids (directed as
/// the triangles run).
fn cap_loops(piece: &Piece, cap: Cap) -> Result<Vec<Vec<usize>>, String> {
    let mut edges = BTreeSet::new();
    for (t, c) in piece.mesh.triangles.iter().zip(&piece.cap) {
        if *c == Some(cap) {
            for k in 0..3 {
                edges.insert((t[k], t[(k + 1) % 3]));
            }
        }
    }
    let mut next: BTreeMap<usize, usize> = BTreeMap::new();
    for &(a, b) in &edges {
        if !edges.contains(&(b, a)) && next.insert(a, b).is_some() {
            return Err(format!(
                "the cut face's outline touches itself at vertex {a}"
            ));
        }
    }
    let mut loops = Vec::new();
    let mut seen = BTreeSet::new();
    for &start in next.keys() {
        if seen.contains(&start) {
            continue;
        }
        let mut lp = Vec::new();
        let mut v = start;
        loop {
            if !seen.insert(v) {
                break;
            }
            lp.push(v);
            v = *next
                .get(&v)
                .ok_or_else(|| "the cut face's outline is not closed".to_string())?;
        }
        if v != start {
            return Err("the cut face's outline is not a simple loop".into());
        }
        loops.push(lp);
    }
    Ok(loops)
}

/// A cap's region in its plane's frame: loops of 2D points (inside = odd crossings).
struct Region {
    loops: Vec<Vec<DVec2>>,
}

impl Region {
    fn contains(&self, q: DVec2) -> bool {
        let mut inside = false;
        for lp in &self.loops {
            for i in 0..lp.len() {
                let (a, b) = (lp[i], lp[(i + 1) % lp.len()]);
                if (a.y > q.y) != (b.y > q.y) && q.x < a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x)
                {
                    inside = !inside;
                }
            }
        }
        inside
    }
    fn segments(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        self.loops
            .iter()
            .flat_map(|lp| (0..lp.len()).map(move |i| (lp[i], lp[(i + 1) % lp.len()])))
    }
    fn distance(&self, q: DVec2) -> f64 {
        self.segments()
            .map(|(a, b)| seg_point(a, b, q))
            .fold(f64::INFINITY, f64::min)
    }
    fn bounds(&self) -> (DVec2, DVec2) {
        self.loops.iter().flatten().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(l, h), p| (l.min(*p), h.max(*p)),
        )
    }
}

fn seg_point(a: DVec2, b: DVec2, q: DVec2) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((q - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - q).length()
}

/// Distance from segment `a b` to the axis-aligned box `lo..hi` (0 when they meet).
fn seg_box(a: DVec2, b: DVec2, lo: DVec2, hi: DVec2) -> f64 {
    let inside = |p: DVec2| p.cmpge(lo).all() && p.cmple(hi).all();
    if inside(a) || inside(b) {
        return 0.0;
    }
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let crosses = |p: DVec2, q: DVec2| {
        let o = |u: DVec2, v: DVec2, w: DVec2| (v - u).perp_dot(w - u);
        let (d1, d2) = (o(a, b, p), o(a, b, q));
        let (d3, d4) = (o(p, q, a), o(p, q, b));
        d1 * d2 < 0.0 && d3 * d4 < 0.0
    };
    let mut best = f64::INFINITY;
    for i in 0..4 {
        let (p, q) = (corners[i], corners[(i + 1) % 4]);
        if crosses(p, q) {
            return 0.0;
        }
        best = best
            .min(seg_point(p, q, a))
            .min(seg_point(p, q, b))
            .min(seg_point(a, b, p));
    }
    best
}

/// Whether the solid `tris` holds every point below the cap point `at` (along `into`, down
/// to `depth`, in 1 mm steps) and on a ring of radius `r` around them.
fn solid_under(
    tris: &[[DVec3; 3]],
    at: DVec3,
    into: DVec3,
    fr: &CapFrame,
    r: f64,
    depth: f64,
) -> bool {
    let steps = depth.ceil().max(1.0) as usize;
    (1..=steps).all(|s| {
        let d = depth * s as f64 / steps as f64;
        let ring = if r > 0.0 { 8 } else { 1 };
        (0..ring).all(|k| {
            let a = k as f64 * std::f64::consts::TAU / ring as f64;
            let (sn, cs) = a.sin_cos_det();
            let p = at + into * d + (fr.e1 * cs + fr.e2 * sn) * r;
            winding(p, tris) > 0.5
        })
    })
}

/// The pin holes and engraved numbers of every joint, per part and cap; the joints.
fn plan_joints(
    pieces: &[Piece],
    planes: &[Plane],
    warnings: &mut Vec<String>,
) -> (Features, Vec<Joint>) {
    // which pieces carry each side of each cut
    let mut sides: BTreeMap<Cap, Vec<usize>> = BTreeMap::new();
    for (i, p) in pieces.iter().enumerate() {
        let caps: BTreeSet<Cap> = p.cap.iter().flatten().copied().collect();
        for c in caps {
            sides.entry(c).or_default().push(i);
        }
    }
    let mut features: Features = BTreeMap::new();
    let mut joints = Vec::new();
    let mut thin = Vec::new();
    for (cap, below) in sides.range(..) {
        if cap.above {
            continue;
        }
        let above_cap = Cap {
            cut: cap.cut,
            above: true,
        };
        let Some(above) = sides.get(&above_cap) else {
            continue;
        };
        let fr = CapFrame::new(planes[cap.cut]);
        // each side's cap region once, then every pair of the cut
        let regions = |ids: &[usize], c: Cap| -> Vec<(usize, Region)> {
            (ids.iter())
                .filter_map(|&k| region(&pieces[k], c, &fr).map(|r| (k, r)))
                .collect()
        };
        let (below, above) = (regions(below, *cap), regions(above, above_cap));
        for (i, ri) in &below {
            let i = *i;
            for (j, rj) in &above {
                let j = *j;
                let (a, b) = (i.min(j) + 1, i.max(j) + 1);
                let text_len = format!("{a}-{b}").len();
                let Some(jp) = joint_plan(
                    [(&pieces[i], *cap, ri), (&pieces[j], above_cap, rj)],
                    &fr,
                    text_len,
                ) else {
                    continue;
                };
                if jp.pins.is_empty() {
                    thin.push(format!("{a}-{b} ({:.1} mm wide)", jp.width));
                }
                let hole_loop = |q: DVec2| -> Vec<DVec3> {
                    let r =
                        print::PIN_HOLE / 2.0 / (std::f64::consts::PI / PIN_SIDES as f64).cos_det();
                    (0..PIN_SIDES)
                        .map(|k| {
                            let t = k as f64 * std::f64::consts::TAU / PIN_SIDES as f64;
                            let (s, c) = t.sin_cos_det();
                            fr.to3(q + DVec2::new(c, s) * r)
                        })
                        .collect()
                };
                for (k, cap_k, own, other, mirror) in [
                    (i, *cap, i + 1, j + 1, false),
                    (j, above_cap, j + 1, i + 1, true),
                ] {
                    let mut holes: Vec<Hole> = (jp.pins.iter())
                        .map(|&q| Hole {
                            pts: hole_loop(q),
                            depth: print::PIN_DEPTH,
                            pin: true,
                        })
                        .collect();
                    if let Some((at, h)) = jp.label {
                        holes.extend(label_holes(&format!("{own}-{other}"), at, h, &fr, mirror));
                    }
                    if holes.is_empty() {
                        continue;
                    }
                    let list = features.entry(k).or_default();
                    match list.iter_mut().find(|(c, _)| *c == cap_k) {
                        Some((_, v)) => v.extend(holes),
                        None => list.push((cap_k, holes)),
                    }
                }
                joints.push(Joint {
                    a,
                    b,
                    pins: jp.pins.len(),
                    labelled: jp.label.is_some(),
                    width_mm: (jp.width * 100.0).round() / 100.0,
                });
            }
        }
    }
    if !thin.is_empty() {
        warnings.push(format!(
            "the support's joints {} have no room for pin holes (a {} mm hole needs {} mm of \
             material around it, {} mm deep into both parts): glue them face to face, lined \
             up by the outside; a thicker support (--support-thickness, --support-shell) takes \
             pins",
            thin.join(", "),
            print::PIN_HOLE,
            print::MIN_WALL,
            print::PIN_DEPTH + print::MIN_WALL,
        ));
    }
    joints.sort_by_key(|j| (j.a, j.b));
    (features, joints)
}

/// The 2D region of `piece`'s cap `cap` in `fr`, or None when it has none.
fn region(piece: &Piece, cap: Cap, fr: &CapFrame) -> Option<Region> {
    let loops = cap_loops(piece, cap).ok()?;
    (!loops.is_empty()).then(|| Region {
        loops: (loops.iter())
            .map(|lp| lp.iter().map(|&v| fr.to2(piece.mesh.vertices[v])).collect())
            .collect(),
    })
}

/// Most grid points a joint's face is searched on for its pins and numbers.
const GRID_POINTS: f64 = 250_000.0;

/// Whether two parts' faces of one cut overlap: a cut face triangle's centre of one lies
/// inside the other's face (the faces of one cut are the same cross-section, or parts of it).
fn touch(sides: [(&Piece, Cap, &Region); 2], fr: &CapFrame) -> bool {
    let centres_in = |p: &Piece, cap: Cap, r: &Region| {
        (p.mesh.triangles.iter().zip(&p.cap))
            .filter(|(_, c)| **c == Some(cap))
            .any(|(t, _)| {
                let c = t.map(|v| p.mesh.vertices[v]).iter().sum::<DVec3>() / 3.0;
                r.contains(fr.to2(c))
            })
    };
    let [(pi, ci, ri), (pj, cj, rj)] = sides;
    centres_in(pi, ci, rj) || centres_in(pj, cj, ri)
}

/// Where a joint's pins and numbers go.
struct JointPlan {
    pins: Vec<DVec2>,
    /// The number's centre and digit height.
    label: Option<(DVec2, f64)>,
    /// Twice the largest distance from the shared face's edge (its wall width), mm.
    width: f64,
}

/// Pins and label on the face two parts share (None when they do not touch).
fn joint_plan(
    [(pi, ci, ri), (pj, cj, rj)]: [(&Piece, Cap, &Region); 2],
    fr: &CapFrame,
    text_len: usize,
) -> Option<JointPlan> {
    if !touch([(pi, ci, ri), (pj, cj, rj)], fr) {
        return None;
    }
    let (li, hi) = ri.bounds();
    let (lj, hj) = rj.bounds();
    let (lo, hi) = (li.max(lj), hi.min(hj));
    // candidate points on a grid over the shared box, with their distance to either edge
    let size = (hi - lo).max(DVec2::ZERO);
    let step = (size.max_element() / 400.0)
        .max((size.x * size.y / GRID_POINTS).sqrt())
        .clamp(0.1, 2.0);
    let (nx, ny) = ((size.x / step) as usize + 1, (size.y / step) as usize + 1);
    let mut cands: Vec<(DVec2, f64)> = Vec::new();
    for iy in 0..ny {
        for ix in 0..nx {
            let q = lo + DVec2::new((ix as f64 + 0.5) * step, (iy as f64 + 0.5) * step);
            if ri.contains(q) && rj.contains(q) {
                cands.push((q, ri.distance(q).min(rj.distance(q))));
            }
        }
    }
    if cands.is_empty() {
        // they meet at a point or along a line: nothing to pin or glue
        return None;
    }
    let width = 2.0 * cands.iter().map(|c| c.1).fold(0.0, f64::max);
    let tris = |p: &Piece| -> Vec<[DVec3; 3]> {
        (p.mesh.triangles.iter())
            .map(|t| t.map(|v| p.mesh.vertices[v]))
            .collect()
    };
    let (ti, tj) = (tris(pi), tris(pj));
    // into each part from the plane: the below part lies against the normal
    let deep_enough = |q: DVec2, r: f64, depth: f64| {
        let at = fr.to3(q);
        solid_under(&ti, at, -fr.n, fr, r, depth) && solid_under(&tj, at, fr.n, fr, r, depth)
    };
    let r_pin = print::PIN_HOLE / 2.0 + print::MIN_WALL;
    let mut ok: Vec<(DVec2, f64)> = cands.iter().copied().filter(|c| c.1 >= r_pin).collect();
    ok.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut pins = Vec::new();
    // the first pin where the face is widest, the second as far from it as it can be
    let mut tries = 0;
    while pins.is_empty() && tries < ok.len().min(PIN_TRIES) {
        let q = ok[tries].0;
        if deep_enough(q, r_pin, print::PIN_DEPTH + print::MIN_WALL) {
            pins.push(q);
        }
        tries += 1;
    }
    if let Some(&p0) = pins.first() {
        let mut far: Vec<DVec2> = (ok.iter())
            .map(|c| c.0)
            .filter(|q| q.distance(p0) >= 4.0 * print::PIN_HOLE)
            .collect();
        far.sort_by(|a, b| b.distance(p0).total_cmp(&a.distance(p0)));
        // the farthest first, then evenly through the rest (the farthest often lie where
        // the solid thins below the face)
        let stride = (far.len() / PIN_TRIES).max(1);
        if let Some(q) = far
            .into_iter()
            .step_by(stride)
            .take(PIN_TRIES)
            .find(|&q| deep_enough(q, r_pin, print::PIN_DEPTH + print::MIN_WALL))
        {
            pins.push(q);
        }
    }
    // the numbers: the largest height that fits clear of the edges and the pins
    let mut label = None;
    let mut h = print::MAX_LABEL_HEIGHT;
    let segs: Vec<(DVec2, DVec2)> = ri.segments().chain(rj.segments()).collect();
    'sizes: while h >= glyph::min_height() - 1e-9 {
        let half = DVec2::new(glyph::aspect(text_len) * h, h) / 2.0;
        let margin = print::FEATURE_MARGIN;
        for &(q, d) in &cands {
            if d < half.y + margin {
                continue;
            }
            let (blo, bhi) = (q - half, q + half);
            let clear_edges = segs.iter().all(|&(a, b)| seg_box(a, b, blo, bhi) >= margin);
            let clear_pins = pins
                .iter()
                .all(|&p| seg_box(p, p, blo, bhi) >= print::PIN_HOLE / 2.0 + margin);
            if clear_edges
                && clear_pins
                && deep_enough(q, 0.0, print::ENGRAVE_DEPTH + print::MIN_WALL)
                && [blo, bhi, DVec2::new(blo.x, bhi.y), DVec2::new(bhi.x, blo.y)]
                    .iter()
                    .all(|&c| deep_enough(c, 0.0, print::ENGRAVE_DEPTH + print::MIN_WALL))
            {
                label = Some((q, h));
                break 'sizes;
            }
        }
        h -= 1.0;
    }
    Some(JointPlan { pins, label, width })
}

/// The grooves of `text` at `at`, digit height `h`, upright in `fr` — mirrored for the face
/// that looks the other way, so both read correctly from their own side.
fn label_holes(text: &str, at: DVec2, h: f64, fr: &CapFrame, mirror: bool) -> Vec<Hole> {
    let Some(strokes) = glyph::strokes(text, h) else {
        return Vec::new();
    };
    strokes
        .into_iter()
        .map(|r| Hole {
            pts: r
                .iter()
                .map(|&p| {
                    let p = if mirror { DVec2::new(-p.x, p.y) } else { p };
                    fr.to3(at + p)
                })
                .collect(),
            depth: print::ENGRAVE_DEPTH,
            pin: false,
        })
        .collect()
}

/// `piece` with its caps' holes cut: each cap re-triangulated with the holes' loops, every
/// hole walled down to its floor.
fn finish(piece: &Piece, jobs: &[(Cap, Vec<Hole>)], planes: &[Plane]) -> Result<TriMesh, String> {
    if jobs.is_empty() {
        return Ok(piece.mesh.clone());
    }
    let mut m = TriMesh {
        vertices: piece.mesh.vertices.clone(),
        triangles: Vec::new(),
    };
    let redone: BTreeSet<Cap> = jobs.iter().map(|(c, _)| *c).collect();
    for (t, c) in piece.mesh.triangles.iter().zip(&piece.cap) {
        if !c.is_some_and(|c| redone.contains(&c)) {
            m.triangles.push(*t);
        }
    }
    for (cap, holes) in jobs {
        let n = planes[cap.cut].n;
        let out = if cap.above { -n } else { n };
        let outline = cap_loops(piece, *cap)?;
        let tops: Vec<Vec<usize>> = (holes.iter())
            .map(|h| {
                (h.pts.iter())
                    .map(|&p| {
                        m.vertices.push(p);
                        m.vertices.len() - 1
                    })
                    .collect()
            })
            .collect();
        let loops: Vec<&[usize]> = (outline.iter().chain(&tops))
            .map(|l| l.as_slice())
            .collect();
        emit_loops(&m.vertices, &mut m.triangles, &loops, out)?;
        for (h, top) in holes.iter().zip(&tops) {
            let floor: Vec<usize> = (h.pts.iter())
                .map(|&p| {
                    m.vertices.push(p - out * h.depth);
                    m.vertices.len() - 1
                })
                .collect();
            let axis = h.pts.iter().copied().sum::<DVec3>() / h.pts.len() as f64;
            emit_walls(&m.vertices, &mut m.triangles, top, &floor, axis, out)?;
            emit_floor(&m.vertices, &mut m.triangles, &floor, out)?;
        }
    }
    m.check_closed_manifold()?;
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;

    fn solid(mesh: &Mesh) -> TriMesh {
        super::super::build_support(mesh, &[], &super::super::SupportOptions::default())
            .unwrap()
            .0
    }

    fn inside(p: &PrintPart, vol: PrintVolume) {
        let lo = p
            .mesh
            .vertices
            .iter()
            .fold(DVec3::INFINITY, |l, v| l.min(*v));
        let hi = (p.mesh.vertices.iter()).fold(DVec3::NEG_INFINITY, |h, v| h.max(*v));
        let m = print::BED_MARGIN;
        assert!(
            lo.x >= m - 1e-9 && lo.y >= m - 1e-9 && lo.z.abs() < 1e-9,
            "{lo}"
        );
        assert!(
            hi.x <= vol.w - m + 1e-9 && hi.y <= vol.d - m + 1e-9 && hi.z <= vol.h + 1e-9,
            "{hi}"
        );
        assert!(
            ((hi - lo) - p.size).abs().max_element() < 1e-6,
            "{}",
            p.size
        );
    }

    #[test]
    fn an_icosahedron_cut_for_a_small_printer_gives_pinned_parts_of_its_volume() {
        let mesh = testmesh::icosahedron(35.0);
        let whole = solid(&mesh);
        let vol: PrintVolume = "40x40x40".parse().unwrap();
        let cut = cut_to_fit(&whole, &mesh, vol).unwrap();
        // 57 mm across, 38 mm of bed: at least two slabs along each axis (the two tips
        // along the long axis come off as parts of their own)
        assert!((8..=10).contains(&cut.parts.len()), "{}", cut.parts.len());
        let sum: f64 = cut.parts.iter().map(|p| p.solid_mm3).sum();
        let v = whole.signed_volume();
        assert!((sum - v).abs() < 1e-9 * v, "{sum} vs {v}");
        for p in &cut.parts {
            p.mesh.check_closed_manifold().unwrap();
            inside(p, vol);
            assert!(p.orientation.cut_face_down);
            // the holes take volume: two pins of each joint and the numbers
            let holes = p.solid_mm3 - p.mesh.signed_volume();
            let pin = std::f64::consts::PI * (print::PIN_HOLE / 2.0).powi(2) * print::PIN_DEPTH;
            assert!(
                holes > p.pins as f64 * pin * 0.99,
                "{holes} for {} pins",
                p.pins
            );
        }
        assert!(cut.joints.len() >= cut.parts.len() - 1, "{:?}", cut.joints);
        for j in &cut.joints {
            assert!(j.pins >= 1, "{j:?}");
            assert!(cut.parts[j.a - 1].joins.contains(&j.b));
        }
        // a 6 mm high "1-4" (14 mm wide) does not fit every face beside two pins
        let labelled = cut.joints.iter().filter(|j| j.labelled).count();
        assert!(2 * labelled >= cut.joints.len(), "{:?}", cut.joints);
        assert!(cut.warnings.is_empty(), "{:?}", cut.warnings);
        // the same input gives the same parts
        let again = cut_to_fit(&whole, &mesh, vol).unwrap();
        for (a, b) in cut.parts.iter().zip(&again.parts) {
            assert_eq!(a.mesh.vertices, b.mesh.vertices);
            assert_eq!(a.mesh.triangles, b.mesh.triangles);
        }
    }

    #[test]
    fn a_support_that_fits_is_one_part_laid_on_the_bed() {
        let mesh = testmesh::icosahedron(35.0);
        let whole = solid(&mesh);
        let vol: PrintVolume = "250x210x210".parse().unwrap();
        let cut = cut_to_fit(&whole, &mesh, vol).unwrap();
        assert_eq!(cut.parts.len(), 1);
        assert!(cut.joints.is_empty());
        inside(&cut.parts[0], vol);
        assert_eq!(cut.parts[0].orientation.down, [0.0, 0.0, -1.0]);
    }

    #[test]
    fn a_face_larger_than_the_printer_is_named() {
        let mesh = testmesh::icosahedron(35.0);
        let whole = solid(&mesh);
        let e = cut_to_fit(&whole, &mesh, "20x20x20".parse().unwrap()).unwrap_err();
        assert!(
            matches!(e, SupportError::FaceTooLargeToPrint { face: 0, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("35.0 x 30.3 mm"), "{e}");
    }

    #[test]
    fn print_volumes_parse_as_three_sizes() {
        let v: PrintVolume = "250x210X200.5".parse().unwrap();
        assert_eq!((v.w, v.d, v.h), (250.0, 210.0, 200.5));
        assert_eq!(v.to_string(), "250x210x200.5");
        for bad in ["250x210", "250x210x0", "axbxc", "250x210x210x1", "-1x2x3"] {
            assert!(bad.parse::<PrintVolume>().is_err(), "{bad}");
        }
    }
}
