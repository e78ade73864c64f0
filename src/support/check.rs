//! The closed-2-manifold checker of the support solid: the builder's last step and what the
//! tests hold every support to.

use super::{DEGENERATE_REL, TriMesh};
use glam::DVec3;

impl TriMesh {
    /// Closed, consistently oriented, 2-manifold (edge-wise), no degenerate triangles,
    /// positive signed volume.
    pub fn check_closed_manifold(&self) -> Result<(), String> {
        if self.triangles.is_empty() {
            return Err("no triangles".into());
        }
        if let Some(i) = self.vertices.iter().position(|v| !v.is_finite()) {
            return Err(format!("vertex {i} is not finite"));
        }
        let n = self.vertices.len();
        let mut directed = Vec::with_capacity(3 * self.triangles.len());
        for (ti, t) in self.triangles.iter().enumerate() {
            if t.iter().any(|&i| i >= n) {
                return Err(format!("triangle {ti} has an out-of-range vertex index"));
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return Err(format!("triangle {ti} repeats a vertex"));
            }
            if is_degenerate(
                self.vertices[t[0]],
                self.vertices[t[1]],
                self.vertices[t[2]],
                DEGENERATE_REL,
            ) {
                return Err(format!("triangle {ti} is degenerate"));
            }
            for k in 0..3 {
                directed.push((t[k], t[(k + 1) % 3]));
            }
        }
        // sorted once, the edge list answers both questions by search (a set of all edges
        // was several times slower on the 100k-triangle diffusers)
        directed.sort_unstable();
        if let Some(w) = directed.windows(2).find(|w| w[0] == w[1]) {
            let (a, b) = w[0];
            return Err(format!(
                "directed edge {a}->{b} used twice (non-manifold or inconsistent orientation)"
            ));
        }
        if let Some(&(a, b)) = directed
            .iter()
            .find(|&&(a, b)| directed.binary_search(&(b, a)).is_err())
        {
            return Err(format!("edge {a}-{b} is used by only one triangle (hole)"));
        }
        let vol = self.signed_volume();
        if vol.is_nan() || vol <= 0.0 {
            return Err(format!("signed volume {vol} is not positive (inside out?)"));
        }
        Ok(())
    }

    /// Signed volume (positive for an outward-oriented closed surface).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .filter_map(|t| {
                let a = self.vertices.get(t[0])?;
                let b = self.vertices.get(t[1])?;
                let c = self.vertices.get(t[2])?;
                Some(a.dot(b.cross(*c)))
            })
            .sum::<f64>()
            / 6.0
    }
}

/// Whether a triangle is degenerate: |cross| at most `rel` times its longest edge squared.
pub(crate) fn is_degenerate(a: DVec3, b: DVec3, c: DVec3, rel: f64) -> bool {
    let l = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let cr = (b - a).cross(c - a).length();
    cr.is_nan() || cr <= rel * l || cr <= 1e-300
}
