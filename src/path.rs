//! The path type of every outline, slot and track: lines and circular arcs (3-point), in
//! hinge-local or sheet coordinates. Hinges build them, the board model stores them, the
//! writers flatten or emit them.

use glam::DVec2;

use crate::geom::{circle_through, rotate};

/// A piece of a path: straight to `end`, or a circular arc through `mid` to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub mid: Option<DVec2>,
    pub end: DVec2,
}

/// A path of lines and arcs (hinge-local or sheet coordinates).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ArcPath {
    pub start: DVec2,
    pub steps: Vec<Step>,
}

impl ArcPath {
    pub fn new(start: DVec2) -> ArcPath {
        ArcPath {
            start,
            steps: Vec::new(),
        }
    }
    pub fn last(&self) -> DVec2 {
        self.steps.last().map_or(self.start, |s| s.end)
    }
    pub(crate) fn line(&mut self, end: DVec2) {
        if (end - self.last()).length() > 1e-12 {
            self.steps.push(Step { mid: None, end });
        }
    }
    pub(crate) fn arc(&mut self, mid: DVec2, end: DVec2) {
        self.steps.push(Step {
            mid: Some(mid),
            end,
        });
    }
    /// Arc around `centre` from the current point, sweeping `sweep` radians (CCW positive).
    pub(crate) fn arc_around(&mut self, centre: DVec2, sweep: f64) {
        let p = self.last() - centre;
        let mid = centre + rotate(p, sweep * 0.5);
        let end = centre + rotate(p, sweep);
        self.arc(mid, end);
    }
    pub fn map(&self, f: impl Fn(DVec2) -> DVec2) -> ArcPath {
        ArcPath {
            start: f(self.start),
            steps: self
                .steps
                .iter()
                .map(|s| Step {
                    mid: s.mid.map(&f),
                    end: f(s.end),
                })
                .collect(),
        }
    }
    pub fn reversed(&self) -> ArcPath {
        let mut pts: Vec<(DVec2, Option<DVec2>)> = vec![(self.start, None)];
        for s in &self.steps {
            pts.push((s.end, s.mid));
        }
        let mut out = ArcPath::new(pts.last().unwrap().0);
        for i in (1..pts.len()).rev() {
            out.steps.push(Step {
                mid: pts[i].1,
                end: pts[i - 1].0,
            });
        }
        out
    }
    /// Polyline approximation (arcs sampled every `max_angle` radians at most).
    pub fn polyline(&self, max_angle: f64) -> Vec<DVec2> {
        let mut out = vec![self.start];
        let mut cur = self.start;
        for s in &self.steps {
            if let Some(m) = s.mid
                && let Some((c, r)) = circle_through(cur, m, s.end)
            {
                let a0 = (cur - c).to_angle();
                let a1 = (s.end - c).to_angle();
                let ccw = crate::geom::orient(cur, m, s.end) > 0.0;
                let norm = |x: f64| x.rem_euclid(std::f64::consts::TAU);
                let sweep = if ccw { norm(a1 - a0) } else { -norm(a0 - a1) };
                let n = ((sweep.abs() / max_angle).ceil() as usize).max(1);
                for i in 1..n {
                    let a = a0 + sweep * i as f64 / n as f64;
                    out.push(c + DVec2::from_angle(a) * r);
                }
            }
            out.push(s.end);
            cur = s.end;
        }
        out
    }
}
