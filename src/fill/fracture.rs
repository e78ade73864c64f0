//! Fracturing: one polygon with holes → one closed ring, each hole joined to the outer
//! boundary by a zero-width cut. KiCad stores zone fills this way (one `pts` list per filled
//! polygon, no holes), and so does its own filler.
//!
//! Works on the 1 nm integer grid KiCad stores, so both sides of a cut are the very same
//! numbers. Holes are taken by their leftmost vertex, left to right; a horizontal ray from
//! that vertex to the left can then only meet the outer ring or holes already joined to it
//! (a hole not yet joined lies wholly to the right), and the nearest edge it meets is where
//! the cut lands. KiCad's `SHAPE_POLY_SET::Fracture` cuts the same way.

/// A point on the nm grid.
pub(crate) type P = [i64; 2];

/// Joins `holes` into `outer` (counter-clockwise outer, clockwise holes, no repeated first
/// point). Returns the single ring.
pub(crate) fn fracture(outer: &[P], holes: &[Vec<P>]) -> Vec<P> {
    let mut ring: Vec<P> = outer.to_vec();
    let mut hs: Vec<Vec<P>> = holes
        .iter()
        .filter(|h| h.len() >= 3)
        .map(|h| {
            let k = (0..h.len()).min_by_key(|&i| (h[i][0], h[i][1])).unwrap();
            let mut r = h[k..].to_vec();
            r.extend_from_slice(&h[..k]);
            r
        })
        .collect();
    hs.sort_by_key(|h| (h[0][0], h[0][1]));
    for h in hs {
        let o = h[0];
        // nearest crossing of the ray y = o.y, x <= o.x
        let mut best: Option<(usize, i64)> = None;
        let n = ring.len();
        for i in 0..n {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            if (a[1] > o[1]) == (b[1] > o[1]) {
                continue;
            }
            // x of the edge at y = o.y, rounded to the grid
            let num = (o[1] - a[1]) as i128 * (b[0] - a[0]) as i128;
            let den = (b[1] - a[1]) as i128;
            let x = a[0] as i128 + div_round(num, den);
            let x = x as i64;
            if x <= o[0] && best.is_none_or(|(_, bx)| x > bx) {
                best = Some((i, x));
            }
        }
        let Some((i, x)) = best else {
            // no edge to the left: the hole is not inside the ring; drop it
            continue;
        };
        let p = [x, o[1]];
        let mut next = Vec::with_capacity(ring.len() + h.len() + 3);
        next.extend_from_slice(&ring[..=i]);
        next.push(p);
        next.extend_from_slice(&h);
        next.push(o);
        next.push(p);
        next.extend_from_slice(&ring[i + 1..]);
        ring = next;
    }
    ring.dedup();
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    ring
}

/// `num / den` rounded to the nearest integer (halves away from zero).
fn div_round(num: i128, den: i128) -> i128 {
    let (num, den) = if den < 0 { (-num, -den) } else { (num, den) };
    if num >= 0 {
        (2 * num + den) / (2 * den)
    } else {
        -((-2 * num + den) / (2 * den))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(r: &[P]) -> i128 {
        let mut s = 0i128;
        for i in 0..r.len() {
            let (a, b) = (r[i], r[(i + 1) % r.len()]);
            s += a[0] as i128 * b[1] as i128 - b[0] as i128 * a[1] as i128;
        }
        s / 2
    }

    /// A square with two square holes side by side: one ring, area of square minus holes.
    #[test]
    fn two_holes_are_cut_into_one_ring() {
        let outer = vec![[0, 0], [100, 0], [100, 100], [0, 100]];
        let h1 = vec![[10, 10], [10, 30], [30, 30], [30, 10]];
        let h2 = vec![[50, 20], [50, 40], [70, 40], [70, 20]];
        let r = fracture(&outer, &[h2.clone(), h1.clone()]);
        assert_eq!(area(&r), 100 * 100 - 2 * 400);
        assert_eq!(r.len(), 4 + 2 * (4 + 3));
        // the second hole's cut lands on the first hole (nearest edge to its left)
        assert!(r.contains(&[30, 20]));
    }

    #[test]
    fn rounding_halves() {
        assert_eq!(div_round(5, 2), 3);
        assert_eq!(div_round(-5, 2), -3);
        assert_eq!(div_round(4, -3), -1);
    }
}
