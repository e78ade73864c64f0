//! Verifier (paper §4.5), independent of the router's bookkeeping: it rebuilds the B.Cu
//! ground copper of a face from the final geometry — the face inset by the plane inset,
//! minus every data trace and data via with its clearance — opens it by the minimum copper
//! width, and requires every gnd via and every hinge gnd entry to lie in one piece. It also
//! re-checks, segment by segment, that no two traces cross or come closer than the rules.

use crate::fmath::Det as _;
use glam::DVec2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::single::SingleFloatOverlay;
use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::stroke::offset::StrokeOffset;
use i_overlay::mesh::float::style::{LineCap, LineJoin, OutlineStyle, StrokeStyle};

use crate::geom::{segment_distance, segments_intersect};

type Shapes = Vec<Vec<Vec<[f64; 2]>>>;

/// How much more the verifier demands than the fill needs (mm): every clearance is cut this
/// much wider and every neck of plane must be twice this wider than the minimum width. The
/// verifier's polygons (inscribed 0.2 rad arcs) and the fill's (circumscribed within
/// `max_error`, KiCad's 0.5 µm extra clearance, its own opening) differ by a few µm, and a
/// neck within those µm of the minimum width was kept here and dropped by the fill and by
/// KiCad's refill: the corner where two hinges' gnd stubs meet a face then became a pour
/// island of its own, and the subtrees behind those hinges lost their ground (issue 23: a
/// 2,157-LED mesh at `--max-board 250x250`; a generated ellipsoid at 250x250, perimeter).
const MARGIN: f64 = 0.005;

#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Failure {
    /// Two traces cross or come closer than the trace clearance.
    Traces,
    /// Some gnd via or hinge gnd entry is cut off from the rest of the ground plane.
    Plane,
}

pub(crate) struct Input<'a> {
    pub face: [DVec2; 3],
    pub plane_inset: f64,
    pub traces: &'a [Vec<DVec2>],
    pub trace_width: f64,
    pub clearance: f64,
    /// Copper of other nets on B.Cu: (centre, radius) — data vias, connector pins.
    pub holes: &'a [(DVec2, f64)],
    /// Points the plane must join: gnd vias and hinge gnd entries.
    pub anchors: &'a [DVec2],
    /// Minimum copper width of the pour.
    pub min_width: f64,
}

fn disc(c: DVec2, r: f64) -> Vec<[f64; 2]> {
    (0..24)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 24.0;
            // circumscribed polygon: never smaller than the circle
            let rr = r / (std::f64::consts::PI / 24.0).cos_det();
            [c.x + rr * a.cos_det(), c.y + rr * a.sin_det()]
        })
        .collect()
}

fn inside(p: DVec2, contour: &[[f64; 2]]) -> bool {
    let mut c = false;
    let n = contour.len();
    for i in 0..n {
        let a = contour[i];
        let b = contour[(i + 1) % n];
        if (a[1] > p.y) != (b[1] > p.y) {
            let x = a[0] + (p.y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p.x < x {
                c = !c;
            }
        }
    }
    c
}

/// Index of the shape holding `p` (in its outer contour and none of its holes).
fn shape_of(p: DVec2, shapes: &Shapes) -> Option<usize> {
    shapes
        .iter()
        .position(|s| !s.is_empty() && inside(p, &s[0]) && !s[1..].iter().any(|h| inside(p, h)))
}

/// The opened ground copper of the face. The opening's erosion is folded into the cut:
/// eroding `face − ∪ cuts` by `h` is `(face ⊖ h) − ∪ (cut ⊕ h)`, and every cut grown by `h`
/// is again a stroke or a disc, `h` wider — one boolean, where eroding the cut plane's
/// outline took as long as the cut itself.
pub(crate) fn ground(inp: &Input) -> Shapes {
    let h = inp.min_width / 2.0 + MARGIN;
    let face: Vec<[f64; 2]> = match crate::geom::offset_triangle(inp.face, [inp.plane_inset + h; 3])
    {
        Some(t) => t.iter().map(|p| [p.x, p.y]).collect(),
        None => return Vec::new(),
    };
    let mut cut: Shapes = Vec::new();
    let r = inp.trace_width / 2.0 + inp.clearance + MARGIN + h;
    for t in inp.traces {
        if t.len() < 2 {
            continue;
        }
        let path: Vec<[f64; 2]> = t.iter().map(|p| [p.x, p.y]).collect();
        let style = StrokeStyle::new(2.0 * r)
            .line_join(LineJoin::Round(0.2))
            .start_cap(LineCap::Round(0.2))
            .end_cap(LineCap::Round(0.2));
        cut.extend(path.stroke(style, false));
    }
    for &(c, rad) in inp.holes {
        cut.push(vec![disc(c, rad + inp.clearance + MARGIN + h)]);
    }
    let flat: Vec<Vec<[f64; 2]>> = cut.into_iter().flatten().collect();
    let eroded = if flat.is_empty() {
        vec![vec![face]]
    } else {
        vec![face].overlay(&flat, OverlayRule::Difference, FillRule::NonZero)
    };
    eroded.outline(&OutlineStyle::new(h).line_join(LineJoin::Round(0.2)))
}

/// Checks traces and plane; Ok(()) when the face is good.
pub(crate) fn verify(inp: &Input) -> Result<(), Failure> {
    let min = inp.trace_width + inp.clearance;
    for i in 0..inp.traces.len() {
        for j in i + 1..inp.traces.len() {
            for a in inp.traces[i].windows(2) {
                for b in inp.traces[j].windows(2) {
                    if segments_intersect(a[0], a[1], b[0], b[1])
                        || segment_distance(a[0], a[1], b[0], b[1]) < min - 1e-9
                    {
                        return Err(Failure::Traces);
                    }
                }
            }
        }
    }
    let g = ground(inp);
    let mut comp = None;
    for &a in inp.anchors {
        // anchors sit on copper the plane reaches (via pads, trace ends): probe a tiny
        // neighbourhood so a point exactly on a contour still counts
        let found = [
            DVec2::ZERO,
            DVec2::new(0.05, 0.0),
            DVec2::new(-0.05, 0.0),
            DVec2::new(0.0, 0.05),
            DVec2::new(0.0, -0.05),
        ]
        .iter()
        .find_map(|d| shape_of(a + *d, &g));
        match (found, comp) {
            (None, _) => return Err(Failure::Plane),
            (Some(s), None) => comp = Some(s),
            (Some(s), Some(c)) if s != c => return Err(Failure::Plane),
            _ => {}
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> [DVec2; 3] {
        [
            DVec2::new(0.0, 0.0),
            DVec2::new(30.0, 0.0),
            DVec2::new(15.0, 25.0),
        ]
    }

    /// The test face at the paper's rules (0.2 mm traces, clearance and minimum width).
    fn input<'a>(
        traces: &'a [Vec<DVec2>],
        holes: &'a [(DVec2, f64)],
        anchors: &'a [DVec2],
    ) -> Input<'a> {
        Input {
            face: tri(),
            plane_inset: 0.25,
            traces,
            trace_width: 0.2,
            clearance: 0.2,
            holes,
            anchors,
            min_width: 0.2,
        }
    }

    #[test]
    fn a_wall_of_trace_splits_the_plane() {
        let traces = vec![vec![DVec2::new(-1.0, 8.0), DVec2::new(31.0, 8.0)]];
        let anchors = [DVec2::new(15.0, 3.0), DVec2::new(15.0, 15.0)];
        let inp = input(&traces, &[], &anchors);
        assert_eq!(verify(&inp), Err(Failure::Plane));
        // a gap in the wall joins the two halves again
        let traces = vec![
            vec![DVec2::new(-1.0, 8.0), DVec2::new(12.0, 8.0)],
            vec![DVec2::new(14.0, 8.0), DVec2::new(31.0, 8.0)],
        ];
        let inp = Input {
            traces: &traces,
            ..inp
        };
        assert_eq!(verify(&inp), Ok(()));
    }

    /// The opening as it was before the erosion was folded into the cut: the cut plane
    /// eroded by its outline, then dilated.
    fn ground_by_two_outlines(inp: &Input) -> Shapes {
        let face: Vec<[f64; 2]> = crate::geom::offset_triangle(inp.face, [inp.plane_inset; 3])
            .unwrap()
            .iter()
            .map(|p| [p.x, p.y])
            .collect();
        let r = inp.trace_width / 2.0 + inp.clearance + MARGIN;
        let mut cut: Vec<Vec<[f64; 2]>> = Vec::new();
        for t in inp.traces {
            let path: Vec<[f64; 2]> = t.iter().map(|p| [p.x, p.y]).collect();
            let style = StrokeStyle::new(2.0 * r)
                .line_join(LineJoin::Round(0.2))
                .start_cap(LineCap::Round(0.2))
                .end_cap(LineCap::Round(0.2));
            cut.extend(path.stroke(style, false).into_iter().flatten());
        }
        for &(c, rad) in inp.holes {
            cut.push(disc(c, rad + inp.clearance + MARGIN));
        }
        let plane = vec![face].overlay(&cut, OverlayRule::Difference, FillRule::NonZero);
        let h = inp.min_width / 2.0 + MARGIN;
        let eroded: Shapes = plane.outline(&OutlineStyle::new(-h).line_join(LineJoin::Round(0.2)));
        eroded.outline(&OutlineStyle::new(h).line_join(LineJoin::Round(0.2)))
    }

    fn area(shapes: &Shapes) -> f64 {
        let ring = |r: &Vec<[f64; 2]>| {
            (0..r.len())
                .map(|i| {
                    let (a, b) = (r[i], r[(i + 1) % r.len()]);
                    a[0] * b[1] - a[1] * b[0]
                })
                .sum::<f64>()
                / 2.0
        };
        shapes.iter().flatten().map(ring).sum::<f64>().abs()
    }

    /// The one-boolean erosion against the two outlines, on faces crossed by random traces
    /// and vias (necks of every width among them): the same pieces, the same area within
    /// the arcs' error, and the same verdict for random anchors.
    #[test]
    fn folded_erosion_matches_eroding_the_cut_plane() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut verdicts = [0usize; 2];
        for _ in 0..100 {
            // a point of the face (reflected into it when the draw falls outside)
            let mut pt = || {
                let (mut u, mut v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let [a, b, c] = tri();
                a + (b - a) * u + (c - a) * v
            };
            let traces: Vec<Vec<DVec2>> = (0..3).map(|_| vec![pt(), pt(), pt()]).collect();
            let holes: Vec<(DVec2, f64)> = (0..8).map(|_| (pt(), 0.4)).collect();
            let anchors: Vec<DVec2> = (0..2).map(|_| pt()).collect();
            let inp = input(&traces, &holes, &anchors);
            let (new, old) = (ground(&inp), ground_by_two_outlines(&inp));
            assert_eq!(new.len(), old.len(), "pieces");
            let (a, b) = (area(&new), area(&old));
            assert!((a - b).abs() < 1e-3 * b.max(1.0), "areas {a} vs {b}");
            let verdict = |g: &Shapes| {
                let pieces: Vec<Option<usize>> = anchors.iter().map(|&p| shape_of(p, g)).collect();
                pieces.iter().all(|p| p.is_some() && *p == pieces[0])
            };
            assert_eq!(verdict(&new), verdict(&old));
            verdicts[verdict(&new) as usize] += 1;
        }
        assert!(
            verdicts[0] > 5 && verdicts[1] > 5,
            "both verdicts met: {verdicts:?}"
        );
    }

    #[test]
    fn close_traces_fail() {
        let traces = vec![
            vec![DVec2::new(5.0, 5.0), DVec2::new(20.0, 5.0)],
            vec![DVec2::new(5.0, 5.3), DVec2::new(20.0, 5.3)],
        ];
        let inp = input(&traces, &[], &[]);
        assert_eq!(verify(&inp), Err(Failure::Traces));
    }
}
