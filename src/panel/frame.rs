//! The frame (KiKit's `frame` framing: rails on all four sides) and the cutting of
//! contours where tabs join them. The frame's inner corners are rounded with the mill's
//! radius, as the router leaves them; three of its corners carry a tooling hole and a
//! fiducial (KiKit `3hole`, `3fid`: the empty fourth corner tells the panel's way round).

use glam::DVec2;

use super::PanelSpec;
use super::layout::Layout;
use super::tabs::Cut;
use crate::path::{ArcPath, Step};
use crate::rules::DesignRules;

/// The frame's Edge.Cuts and the centres of its tooling holes and fiducials.
#[derive(Clone, Debug, Default)]
pub(crate) struct FrameParts {
    pub edge_cuts: Vec<ArcPath>,
    pub tooling: Vec<DVec2>,
    pub fiducials: Vec<DVec2>,
}

/// A closed contour with the pieces `cuts` take out of its line steps (each cut lies on
/// the step numbered `step`): the open paths that are left, each cut's ends exactly on
/// the path ends (so the tab sides that start there join them).
pub(crate) fn cut_contour(c: &ArcPath, cuts: &[Cut]) -> Vec<ArcPath> {
    if cuts.is_empty() {
        return vec![c.clone()];
    }
    let mut out = Vec::new();
    let mut cur = ArcPath::new(c.start);
    let mut at = c.start;
    for (i, st) in c.steps.iter().enumerate() {
        let mut here: Vec<(DVec2, DVec2)> = (cuts.iter())
            .filter(|k| k.step == i && st.mid.is_none())
            .map(|k| {
                let t = |q: DVec2| (q - at).dot(st.end - at);
                if t(k.from) <= t(k.to) {
                    (k.from, k.to)
                } else {
                    (k.to, k.from)
                }
            })
            .collect();
        here.sort_by(|a, b| {
            let t = |q: DVec2| (q - at).dot(st.end - at);
            t(a.0).total_cmp(&t(b.0))
        });
        for (from, to) in here {
            cur.steps.push(Step {
                mid: None,
                end: from,
            });
            out.push(std::mem::replace(&mut cur, ArcPath::new(to)));
        }
        cur.steps.push(*st);
        at = st.end;
    }
    out.push(cur);
    out.retain(|p| !p.steps.is_empty());
    out
}

/// The frame of a layout: outer rectangle, each row's opening with rounded corners and the
/// tabs' cuts (`rail_cuts`, `step` = 4 × opening + the side's index in
/// [`super::tabs::DIRS`]), tooling holes and fiducials.
pub(crate) fn frame(
    lay: &Layout,
    spec: &PanelSpec,
    rules: &DesignRules,
    rail_cuts: &[Cut],
) -> FrameParts {
    let r = rules.mill / 2.0;
    let mut parts = FrameParts::default();
    let (olo, ohi) = (lay.outer.min, lay.outer.max);
    let mut outer = ArcPath::new(olo);
    for q in [DVec2::new(ohi.x, olo.y), ohi, DVec2::new(olo.x, ohi.y), olo] {
        outer.line(q);
    }
    parts.edge_cuts.push(outer);
    for (n, o) in lay.openings.iter().enumerate() {
        let mine: Vec<Cut> = (rail_cuts.iter())
            .filter(|c| c.step / 4 == n)
            .copied()
            .collect();
        parts.edge_cuts.extend(opening(o.min, o.max, r, &mine));
    }
    // three corners: top left, top right, bottom left
    let (h, v) = (spec.fiducial_offset.x, spec.fiducial_offset.y);
    let o = spec.tooling_offset;
    parts.tooling = vec![
        DVec2::new(olo.x + o, ohi.y - o),
        DVec2::new(ohi.x - o, ohi.y - o),
        DVec2::new(olo.x + o, olo.y + o),
    ];
    parts.fiducials = vec![
        DVec2::new(olo.x + h, ohi.y - v),
        DVec2::new(ohi.x - h, ohi.y - v),
        DVec2::new(olo.x + h, olo.y + v),
    ];
    parts
}

/// One opening of the frame: its sides in [`super::tabs::DIRS`] order (top, bottom, right,
/// left), cut where tabs join them (`cuts`, `step % 4` = the side), and its corners rounded
/// with the mill's radius `r`.
fn opening(lo: DVec2, hi: DVec2, r: f64, cuts: &[Cut]) -> Vec<ArcPath> {
    let mut out = Vec::new();
    let sides = [
        (DVec2::new(lo.x + r, hi.y), DVec2::new(hi.x - r, hi.y)),
        (DVec2::new(lo.x + r, lo.y), DVec2::new(hi.x - r, lo.y)),
        (DVec2::new(hi.x, lo.y + r), DVec2::new(hi.x, hi.y - r)),
        (DVec2::new(lo.x, lo.y + r), DVec2::new(lo.x, hi.y - r)),
    ];
    for (i, (a, b)) in sides.into_iter().enumerate() {
        let mut p = ArcPath::new(a);
        p.line(b);
        let mine: Vec<Cut> = (cuts.iter())
            .filter(|c| c.step % 4 == i)
            .map(|c| Cut { step: 0, ..*c })
            .collect();
        out.extend(cut_contour(&p, &mine));
    }
    // rounded corners: (corner, direction into the opening)
    for (c, inward) in [
        (DVec2::new(lo.x, hi.y), DVec2::new(1.0, -1.0)),
        (hi, DVec2::new(-1.0, -1.0)),
        (lo, DVec2::new(1.0, 1.0)),
        (DVec2::new(hi.x, lo.y), DVec2::new(-1.0, 1.0)),
    ] {
        let centre = c + inward * r;
        let mut p = ArcPath::new(DVec2::new(c.x + inward.x * r, c.y));
        p.arc(
            centre - inward.normalize() * r,
            DVec2::new(c.x, c.y + inward.y * r),
        );
        out.push(p);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square with two cuts on one side and one on another: the pieces left join end to
    /// end into the square less the cuts, and each cut's ends are path ends.
    #[test]
    fn cuts_leave_open_paths_ending_on_the_cuts() {
        let mut sq = ArcPath::new(DVec2::ZERO);
        for q in [(10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0)] {
            sq.line(DVec2::new(q.0, q.1));
        }
        let cuts = [
            Cut {
                step: 0,
                from: DVec2::new(7.0, 0.0),
                to: DVec2::new(8.0, 0.0),
            },
            Cut {
                step: 0,
                from: DVec2::new(3.0, 0.0),
                to: DVec2::new(2.0, 0.0),
            },
            Cut {
                step: 2,
                from: DVec2::new(6.0, 10.0),
                to: DVec2::new(4.0, 10.0),
            },
        ];
        let parts = cut_contour(&sq, &cuts);
        assert_eq!(parts.len(), 4);
        let len: f64 = parts
            .iter()
            .map(|p| {
                let pts = p.polyline(0.1);
                pts.windows(2).map(|w| (w[1] - w[0]).length()).sum::<f64>()
            })
            .sum();
        assert!((len - (40.0 - 1.0 - 1.0 - 2.0)).abs() < 1e-9);
        let ends: Vec<DVec2> = parts.iter().flat_map(|p| [p.start, p.last()]).collect();
        for c in &cuts {
            assert!(ends.contains(&c.from) && ends.contains(&c.to));
        }
        assert_eq!(cut_contour(&sq, &[]), vec![sq]);
    }
}
