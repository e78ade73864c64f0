//! A tiny built-in seven-segment font for the face numbers engraved on the support. Every
//! segment is a separate rectangle with a rib of material between neighbours, so each
//! becomes its own groove (the support stays a closed 2-manifold without any boolean
//! operation: see [`super::holes`]).

use glam::DVec2;

use super::print::{MIN_RIB, MIN_STROKE};

/// Segments of each digit: bit 0 = a (top), 1 = b (top right), 2 = c (bottom right),
/// 3 = d (bottom), 4 = e (bottom left), 5 = f (top left), 6 = g (middle); the usual
/// seven-segment encoding.
const DIGITS: [u8; 10] = [0x3f, 0x06, 0x5b, 0x4f, 0x66, 0x6d, 0x7d, 0x07, 0x7f, 0x6f];

/// Digit width, stroke, rib and digit spacing as fractions of the digit height.
const WIDTH: f64 = 0.62;
const STROKE: f64 = 0.15;
const RIB: f64 = 0.075;
const ADVANCE_GAP: f64 = 0.25;

/// Smallest digit height whose strokes and ribs the printer can make, mm.
pub(crate) fn min_height() -> f64 {
    (MIN_STROKE / STROKE).max(MIN_RIB / RIB)
}

/// The segments (bit set) of digit character `c` or of `-` (the middle bar, for the part
/// numbers of a joint, "3-5"), None for anything else.
pub(crate) fn segments(c: char) -> Option<u8> {
    match c {
        '-' => Some(0x40),
        _ => c.to_digit(10).map(|d| DIGITS[d as usize]),
    }
}

/// Width over height of a label of `n` digits.
pub(crate) fn aspect(n: usize) -> f64 {
    let n = n.max(1) as f64;
    n * WIDTH + (n - 1.0) * ADVANCE_GAP
}

/// The strokes of `text` (digits and `-` only) at digit height `h`, as counter-clockwise rectangles
/// in the label frame: x to the right, y up, the label's centre at the origin. None if the
/// text has anything but digits.
pub(crate) fn strokes(text: &str, h: f64) -> Option<Vec<[DVec2; 4]>> {
    let n = text.chars().count();
    if n == 0 {
        return None;
    }
    let (w, s, g) = (WIDTH * h, STROKE * h, RIB * h);
    let origin = DVec2::new(-aspect(n) * h / 2.0, -h / 2.0);
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64, at: DVec2| {
        [
            at + DVec2::new(x0, y0),
            at + DVec2::new(x1, y0),
            at + DVec2::new(x1, y1),
            at + DVec2::new(x0, y1),
        ]
    };
    let mut out = Vec::new();
    for (i, c) in text.chars().enumerate() {
        let bits = segments(c)?;
        let at = origin + DVec2::new(i as f64 * (w + ADVANCE_GAP * h), 0.0);
        // horizontals sit between the verticals, a rib away from them; verticals run the
        // full half height, a rib apart at the middle
        let (hx0, hx1) = (s + g, w - s - g);
        let (mid0, mid1) = (h / 2.0 - g / 2.0, h / 2.0 + g / 2.0);
        let seg = [
            rect(hx0, h - s, hx1, h, at),                             // a
            rect(w - s, mid1, w, h, at),                              // b
            rect(w - s, 0.0, w, mid0, at),                            // c
            rect(hx0, 0.0, hx1, s, at),                               // d
            rect(0.0, 0.0, s, mid0, at),                              // e
            rect(0.0, mid1, s, h, at),                                // f
            rect(hx0, h / 2.0 - s / 2.0, hx1, h / 2.0 + s / 2.0, at), // g
        ];
        for (k, r) in seg.into_iter().enumerate() {
            if bits & (1 << k) != 0 {
                out.push(r);
            }
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect_gap(a: &[DVec2; 4], b: &[DVec2; 4]) -> f64 {
        let (amin, amax) = (a[0], a[2]);
        let (bmin, bmax) = (b[0], b[2]);
        let dx = (bmin.x - amax.x).max(amin.x - bmax.x).max(0.0);
        let dy = (bmin.y - amax.y).max(amin.y - bmax.y).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }

    #[test]
    fn strokes_are_printable_apart_and_inside_the_box() {
        let h = min_height();
        for text in ["0", "8", "18", "80", "1234567890"] {
            let st = strokes(text, h).unwrap();
            let want: u32 = text
                .chars()
                .map(|c| segments(c).unwrap().count_ones())
                .sum();
            assert_eq!(st.len(), want as usize, "{text}");
            let half = DVec2::new(aspect(text.len()) * h, h) / 2.0;
            for (i, a) in st.iter().enumerate() {
                let size = a[2] - a[0];
                assert!(
                    size.min_element() >= MIN_STROKE - 1e-9,
                    "{text}: stroke {size}"
                );
                for p in a {
                    assert!(p.abs().cmple(half + 1e-9).all(), "{text}: {p} outside");
                }
                for b in &st[i + 1..] {
                    assert!(rect_gap(a, b) >= MIN_RIB - 1e-9, "{text}: strokes touch");
                }
            }
        }
        assert!(strokes("7a", 8.0).is_none());
    }

    #[test]
    fn eight_has_seven_segments_and_one_two() {
        assert_eq!(segments('8').unwrap().count_ones(), 7);
        assert_eq!(segments('1').unwrap().count_ones(), 2);
        assert_eq!(segments('x'), None);
        assert_eq!(strokes("3-5", 8.0).unwrap().len(), 5 + 1 + 5);
    }
}
