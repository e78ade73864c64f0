//! Small 2D geometry kernel: robust orientation, segment and convex-polygon distances,
//! line offsets, and the few 3D queries the support needs (ray and point against a triangle).
//! Accept/reject decisions (do two pieces of board touch?) use Shewchuk's
//! adaptive predicates through the `robust` crate so they are exact for the given doubles.

use crate::fmath::Det as _;
use glam::{DVec2, DVec3};

/// Sign of the turn a→b→c: > 0 counter-clockwise, < 0 clockwise, 0 collinear (exact).
pub fn orient(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    )
}

/// Signed area of a polygon (positive when counter-clockwise).
pub fn signed_area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| poly[i].perp_dot(poly[(i + 1) % n]))
        .sum::<f64>()
        * 0.5
}

/// Distance from point `p` to segment `ab`.
pub fn point_segment_distance(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 == 0.0 {
        return (p - a).length();
    }
    let t = ((p - a).dot(ab) / l2).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

/// Exact test whether closed segments `ab` and `cd` share a point.
pub fn segments_intersect(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

pub fn segment_distance(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Exact point-in-convex-polygon test (polygon counter-clockwise; boundary counts as inside).
pub fn in_convex(p: DVec2, poly: &[DVec2]) -> bool {
    let n = poly.len();
    (0..n).all(|i| orient(poly[i], poly[(i + 1) % n], p) >= 0.0)
}

/// Exact point-in-polygon test for a simple ring of either orientation (crossing number; a
/// point on the boundary may go either way).
pub fn in_polygon(p: DVec2, ring: &[DVec2]) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            // the edge crosses the horizontal through p: is the crossing right of p?
            let o = orient(a, b, p);
            if (o > 0.0) == (b.y > a.y) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance between two convex counter-clockwise polygons; 0 when they touch or overlap
/// (decided exactly).
pub fn convex_distance(p: &[DVec2], q: &[DVec2]) -> f64 {
    if p.iter().any(|&v| in_convex(v, q)) || q.iter().any(|&v| in_convex(v, p)) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for i in 0..p.len() {
        let (a, b) = (p[i], p[(i + 1) % p.len()]);
        for j in 0..q.len() {
            let d = segment_distance(a, b, q[j], q[(j + 1) % q.len()]);
            if d < best {
                best = d;
                if best == 0.0 {
                    return 0.0;
                }
            }
        }
    }
    best
}

/// Axis-aligned bounding box of a point set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: DVec2,
    pub max: DVec2,
}

impl Aabb {
    pub fn of(pts: &[DVec2]) -> Aabb {
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        for p in pts {
            min = min.min(*p);
            max = max.max(*p);
        }
        Aabb { min, max }
    }
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    /// True when the point lies in the box grown by `margin`.
    pub fn near_point(&self, p: DVec2, margin: f64) -> bool {
        self.near(&Aabb { min: p, max: p }, margin)
    }
    /// True when the boxes, each grown by `margin`, overlap.
    pub fn near(&self, o: &Aabb, margin: f64) -> bool {
        self.min.x - margin <= o.max.x
            && o.min.x - margin <= self.max.x
            && self.min.y - margin <= o.max.y
            && o.min.y - margin <= self.max.y
    }
}

/// The part of the convex polygon `poly` where `side(p) >= 0` (Sutherland–Hodgman, one
/// half-plane; `side` is an affine function of the point). Empty when nothing is left.
pub fn clip_convex(poly: &[DVec2], side: impl Fn(DVec2) -> f64) -> Vec<DVec2> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

/// Intersection of the lines `p + t·d` and `q + s·e` (None when parallel).
pub fn line_intersection(p: DVec2, d: DVec2, q: DVec2, e: DVec2) -> Option<DVec2> {
    let den = d.perp_dot(e);
    if den.abs() < 1e-15 * d.length() * e.length() {
        return None;
    }
    let t = (q - p).perp_dot(e) / den;
    Some(p + d * t)
}

/// Moves every edge of a counter-clockwise triangle inward by its own distance and returns
/// the smaller triangle, or None when the offsets swallow it.
pub fn offset_triangle(t: [DVec2; 3], off: [f64; 3]) -> Option<[DVec2; 3]> {
    let mut lines = [(DVec2::ZERO, DVec2::ZERO); 3];
    for k in 0..3 {
        let a = t[k];
        let b = t[(k + 1) % 3];
        let d = (b - a).normalize();
        let inward = d.perp(); // left of a→b is inside for CCW
        lines[k] = (a + inward * off[k], d);
    }
    let mut out = [DVec2::ZERO; 3];
    for k in 0..3 {
        // vertex k is shared by edge k-1 and edge k
        let (p, d) = lines[(k + 2) % 3];
        let (q, e) = lines[k];
        out[k] = line_intersection(p, d, q, e)?;
    }
    if signed_area(&out) <= 1e-9 {
        return None;
    }
    // orientation must be kept edge by edge (an inverted triangle also has positive area
    // only if all edges flipped; check the direction of each edge)
    for k in 0..3 {
        let d0 = t[(k + 1) % 3] - t[k];
        let d1 = out[(k + 1) % 3] - out[k];
        if d0.dot(d1) <= 0.0 {
            return None;
        }
    }
    Some(out)
}

/// Rounds to the 1 nm grid KiCad stores.
pub fn round_nm(x: f64) -> f64 {
    let r = (x * 1e6).round() / 1e6;
    if r == 0.0 { 0.0 } else { r }
}

/// Centre and radius of the circle through three points (None when collinear).
pub fn circle_through(a: DVec2, b: DVec2, c: DVec2) -> Option<(DVec2, f64)> {
    let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
    if d.abs() < 1e-15 {
        return None;
    }
    let a2 = a.length_squared();
    let b2 = b.length_squared();
    let c2 = c.length_squared();
    let ux = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
    let uy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
    let centre = DVec2::new(ux, uy);
    Some((centre, (a - centre).length()))
}

/// `v` turned `a` radians counter-clockwise.
pub fn rotate(v: DVec2, a: f64) -> DVec2 {
    let (s, c) = a.sin_cos_det();
    DVec2::new(v.x * c - v.y * s, v.x * s + v.y * c)
}

/// The SplitMix64 finaliser (Steele, Lea, Flood 2014): a cheap bijective mix that spreads
/// every input bit over the output. Seeds, hashes and ids are built on it.
pub fn splitmix64_mix(mut x: u64) -> u64 {
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

/// SplitMix64's increment (2^64 / φ).
pub const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// Andrew's monotone chain; counter-clockwise, no repeated points.
pub fn convex_hull(mut pts: Vec<DVec2>) -> Vec<DVec2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut lower: Vec<DVec2> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && orient(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<DVec2> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && orient(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Distance along the ray `o + t·d` (`d` need not be unit) to triangle `tri`, if it hits it
/// at some `t > t_min` (Möller–Trumbore; edges count as hits).
pub fn ray_triangle(o: DVec3, d: DVec3, tri: [DVec3; 3], t_min: f64) -> Option<f64> {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-15 * e1.length() * e2.length() * d.length() {
        return None;
    }
    let s = o - tri[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let eps = 1e-12;
    if u < -eps || v < -eps || u + v > 1.0 + eps {
        return None;
    }
    let t = e2.dot(q) / det;
    (t > t_min).then_some(t)
}

/// Distance from point `p` to triangle `tri` (3D).
pub fn point_triangle_distance(p: DVec3, tri: [DVec3; 3]) -> f64 {
    let [a, b, c] = tri;
    let n = (b - a).cross(c - a);
    let nl = n.length();
    if nl > 0.0 {
        let nn = n / nl;
        let q = p - nn * (p - a).dot(nn);
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|&(u, v)| (v - u).cross(q - u).dot(nn) >= 0.0);
        if inside {
            return (p - q).length();
        }
    }
    let seg = |u: DVec3, v: DVec3| {
        let d = v - u;
        let t = ((p - u).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
        (p - (u + d * t)).length()
    };
    seg(a, b).min(seg(b, c)).min(seg(c, a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_equilateral() {
        let s = 3f64.sqrt();
        let t = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0 * s, 0.0),
            DVec2::new(s, 3.0),
        ];
        // inradius is 1
        let o = offset_triangle(t, [0.5, 0.5, 0.5]).unwrap();
        assert!((signed_area(&o) - signed_area(&t) * 0.25).abs() < 1e-12);
        assert!(offset_triangle(t, [1.0, 1.0, 1.0]).is_none());
    }

    /// An L-shaped ring, both orientations: the notch is outside, the arms inside.
    #[test]
    fn in_polygon_concave_ring() {
        let l = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .map(|(x, y)| DVec2::new(x, y));
        let mut rev = l;
        rev.reverse();
        for ring in [&l[..], &rev[..]] {
            assert!(in_polygon(DVec2::new(0.5, 0.5), ring));
            assert!(in_polygon(DVec2::new(1.5, 0.5), ring));
            assert!(in_polygon(DVec2::new(0.5, 1.5), ring));
            assert!(!in_polygon(DVec2::new(1.5, 1.5), ring));
            assert!(!in_polygon(DVec2::new(-0.5, 0.5), ring));
            assert!(!in_polygon(DVec2::new(2.5, 0.5), ring));
        }
    }

    #[test]
    fn convex_distance_cases() {
        let a = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        let b = [
            DVec2::new(3.0, 0.0),
            DVec2::new(4.0, 0.0),
            DVec2::new(3.0, 1.0),
        ];
        assert!((convex_distance(&a, &b) - 2.0).abs() < 1e-12);
        let c = [
            DVec2::new(0.5, 0.0),
            DVec2::new(1.5, 0.0),
            DVec2::new(0.5, 1.0),
        ];
        assert_eq!(convex_distance(&a, &c), 0.0);
        // touching at one point counts as touching
        let d = [
            DVec2::new(1.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
        ];
        assert_eq!(convex_distance(&a, &d), 0.0);
    }

    proptest::proptest! {
        /// Any counter-clockwise triangle (angles ≥ 10°) with edge offsets below its inradius
        /// shrinks to a triangle inside it whose edges are parallel to the old ones at exactly
        /// their offsets; offsets of the inradius or more on every edge swallow it.
        #[test]
        fn offset_triangle_moves_each_edge_by_its_offset(
            pts in proptest::array::uniform3((-50.0f64..50.0, -50.0f64..50.0)),
            frac in proptest::array::uniform3(0.0f64..0.9),
            over in 1.0f64..3.0,
        ) {
            let mut t = pts.map(|(x, y)| DVec2::new(x, y));
            if signed_area(&t) < 0.0 {
                t.swap(1, 2);
            }
            let angle = |k: usize| {
                (t[(k + 1) % 3] - t[k]).angle_to(t[(k + 2) % 3] - t[k]).abs()
            };
            proptest::prop_assume!((0..3).all(|k| angle(k) > 10f64.to_radians()));
            let perimeter: f64 = (0..3).map(|k| (t[(k + 1) % 3] - t[k]).length()).sum();
            let r = 2.0 * signed_area(&t) / perimeter;
            let off = frac.map(|f| f * r);
            let o = offset_triangle(t, off).expect("offsets below the inradius");
            for k in 0..3 {
                proptest::prop_assert!(in_convex(o[k], &t));
                let d = (t[(k + 1) % 3] - t[k]).normalize();
                proptest::prop_assert!(d.perp_dot((o[(k + 1) % 3] - o[k]).normalize()).abs() < 1e-9);
                for q in [o[k], o[(k + 1) % 3]] {
                    proptest::prop_assert!((d.perp_dot(q - t[k]) - off[k]).abs() < 1e-9 * r.max(1.0));
                }
            }
            proptest::prop_assert!(offset_triangle(t, [r * over; 3]).is_none());
        }
    }

    #[test]
    fn ray_and_point_against_a_triangle() {
        let t = [DVec3::ZERO, DVec3::X * 2.0, DVec3::Y * 2.0];
        let down = DVec3::new(0.5, 0.5, 3.0);
        assert_eq!(ray_triangle(down, -DVec3::Z, t, 0.0), Some(3.0));
        assert_eq!(ray_triangle(down, DVec3::Z, t, 0.0), None);
        assert_eq!(
            ray_triangle(DVec3::new(3.0, 3.0, 1.0), -DVec3::Z, t, 0.0),
            None
        );
        assert!((point_triangle_distance(down, t) - 3.0).abs() < 1e-12);
        // beyond the hypotenuse: the distance to the edge
        let p = DVec3::new(2.0, 2.0, 0.0);
        assert!((point_triangle_distance(p, t) - 2f64.sqrt()).abs() < 1e-12);
    }
}
