//! Deterministic software preview renderer (orthographic camera, flat-shaded mesh with a
//! z-buffer, LEDs as additive glowing dots) and animated GIF writer.

use super::map::{LedMap, v3};
use glam::Vec3;
use rayon::prelude::*;
use std::io::Write;

/// Camera presets. `front` looks along +Y (camera on the −Y side), `right` along −X, `top` down
/// along −Z; `iso` looks from (+1, −1, +1) towards the centre. Z is up except for top/bottom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    Front,
    Back,
    Left,
    Right,
    Top,
    Bottom,
    Iso,
}

impl std::str::FromStr for View {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "front" => View::Front,
            "back" => View::Back,
            "left" => View::Left,
            "right" => View::Right,
            "top" => View::Top,
            "bottom" => View::Bottom,
            "iso" => View::Iso,
            _ => {
                return Err(format!(
                    "unknown view {s:?} (front|back|left|right|top|bottom|iso)"
                ));
            }
        })
    }
}

impl std::fmt::Display for View {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            View::Front => "front",
            View::Back => "back",
            View::Left => "left",
            View::Right => "right",
            View::Top => "top",
            View::Bottom => "bottom",
            View::Iso => "iso",
        })
    }
}

impl View {
    /// (right, up, forward) unit vectors; forward points from the camera into the scene.
    pub fn basis(self) -> (Vec3, Vec3, Vec3) {
        let (f, u) = match self {
            View::Front => (Vec3::Y, Vec3::Z),
            View::Back => (Vec3::NEG_Y, Vec3::Z),
            View::Left => (Vec3::X, Vec3::Z),
            View::Right => (Vec3::NEG_X, Vec3::Z),
            View::Top => (Vec3::NEG_Z, Vec3::Y),
            View::Bottom => (Vec3::Z, Vec3::Y),
            View::Iso => (Vec3::new(-1.0, 1.0, -1.0).normalize(), Vec3::Z),
        };
        let r = f.cross(u).normalize();
        (r, r.cross(f), f)
    }
}

/// A static scene: the mesh rendered once into a colour + depth buffer, and the LEDs' projected
/// positions and visibility. Frames only add the LED glows.
pub struct Preview {
    pub width: usize,
    pub height: usize,
    base: Vec<[f32; 3]>,
    /// (x, y, weight) of each visible LED, `None` if hidden.
    dots: Vec<Option<(f32, f32, f32)>>,
    sigma: f32,
}

const BACKGROUND: [f32; 3] = [0.02, 0.02, 0.025];

impl Preview {
    pub fn new(map: &LedMap, view: View, width: usize, height: usize) -> Self {
        let (right, up, fwd) = view.basis();
        let (lo, hi) = map.bounds();
        let c = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let s = 0.9 * width.min(height) as f32 / (2.0 * radius);
        let (w, h) = (width as f32, height as f32);
        let proj = |p: Vec3| {
            let d = p - c;
            (
                w * 0.5 + s * d.dot(right),
                h * 0.5 - s * d.dot(up),
                d.dot(fwd),
            )
        };
        let mut base = vec![BACKGROUND; width * height];
        let mut zbuf = vec![f32::INFINITY; width * height];
        let light = (-fwd + up * 0.6 + right * 0.3).normalize();
        for (fi, f) in map.mesh.faces.iter().enumerate() {
            let [a, b, cc] = f.map(|i| proj(v3(map.mesh.vertices[i])));
            let n = v3(map.mesh.normals[fi]);
            let shade = 0.07 + 0.20 * n.dot(light).abs();
            let col = [shade, shade, shade * 1.05];
            let area = (b.0 - a.0) * (cc.1 - a.1) - (b.1 - a.1) * (cc.0 - a.0);
            if area.abs() < 1e-9 {
                continue;
            }
            let x0 = a.0.min(b.0).min(cc.0).floor().max(0.0) as usize;
            let x1 = (a.0.max(b.0).max(cc.0).ceil() as isize).min(width as isize - 1);
            let y0 = a.1.min(b.1).min(cc.1).floor().max(0.0) as usize;
            let y1 = (a.1.max(b.1).max(cc.1).ceil() as isize).min(height as isize - 1);
            if x1 < 0 || y1 < 0 {
                continue;
            }
            for py in y0..=y1 as usize {
                for px in x0..=x1 as usize {
                    let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                    let w0 = ((b.0 - x) * (cc.1 - y) - (b.1 - y) * (cc.0 - x)) / area;
                    let w1 = ((cc.0 - x) * (a.1 - y) - (cc.1 - y) * (a.0 - x)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = w0 * a.2 + w1 * b.2 + w2 * cc.2;
                    let k = py * width + px;
                    if z < zbuf[k] {
                        zbuf[k] = z;
                        base[k] = col;
                    }
                }
            }
        }
        // Median nearest-neighbour LED spacing sets the glow size.
        let pos: Vec<Vec3> = map.leds.iter().map(|l| v3(l.position)).collect();
        let mut nn: Vec<f32> = pos
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                pos.iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, q)| p.distance(*q))
                    .fold(f32::MAX, f32::min)
            })
            .filter(|d| *d < f32::MAX)
            .collect();
        nn.sort_by(|a, b| a.total_cmp(b));
        let spacing = nn.get(nn.len() / 2).copied().unwrap_or(radius * 0.3);
        // at least 1 px; at most 3 % of the image (not less than 1 px: --size allows 8 px)
        let sigma = (spacing * s * 0.3).clamp(1.0, (0.03 * width.min(height) as f32).max(1.0));
        let bias = radius * 0.03;
        let dots = map
            .leds
            .iter()
            .map(|l| {
                let n = v3(l.normal);
                let facing = -n.dot(fwd);
                if facing <= 0.02 {
                    return None;
                }
                let (x, y, z) = proj(v3(l.position));
                if x < 0.0 || y < 0.0 || x >= w || y >= h {
                    return None;
                }
                let k = (y as usize) * width + x as usize;
                if zbuf[k].is_finite() && z > zbuf[k] + bias {
                    return None;
                }
                Some((x, y, 0.45 + 0.55 * facing))
            })
            .collect();
        Self {
            width,
            height,
            base,
            dots,
            sigma,
        }
    }

    /// Number of LEDs visible in this view.
    pub fn visible_count(&self) -> usize {
        self.dots.iter().flatten().count()
    }

    /// Renders one frame to RGB8 (row-major, 3 bytes per pixel).
    pub fn render(&self, colors: &[[f32; 3]]) -> Vec<u8> {
        let mut img = self.base.clone();
        let (w, h) = (self.width as isize, self.height as isize);
        let s2 = 2.0 * self.sigma * self.sigma;
        let rad = (self.sigma * 3.0).ceil() as isize;
        for (dot, c) in self.dots.iter().zip(colors) {
            let Some((x, y, wt)) = *dot else { continue };
            if c[0] + c[1] + c[2] <= 0.0 {
                continue;
            }
            let (cx, cy) = (x as isize, y as isize);
            for py in (cy - rad).max(0)..=(cy + rad).min(h - 1) {
                for px in (cx - rad).max(0)..=(cx + rad).min(w - 1) {
                    let dx = px as f32 + 0.5 - x;
                    let dy = py as f32 + 0.5 - y;
                    let g = wt * 1.6 * (-(dx * dx + dy * dy) / s2).exp();
                    let p = &mut img[(py * w + px) as usize];
                    for k in 0..3 {
                        p[k] += c[k] * g;
                    }
                }
            }
        }
        img.iter()
            .flat_map(|p| p.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8))
            .collect()
    }
}

/// Writes an animated GIF (looping) of the given frames (each a colour per LED), every frame
/// [`gif_delay_cs`](super::timing::gif_delay_cs)`(fps)` long. Each frame is
/// quantised with the gif crate's NeuQuant (deterministic); frames are rendered in parallel.
pub fn write_gif<W: Write>(
    out: W,
    preview: &Preview,
    frames: &[Vec<[f32; 3]>],
    fps: f64,
) -> Result<(), gif::EncodingError> {
    let (w, h) = (preview.width as u16, preview.height as u16);
    let delay = super::timing::gif_delay_cs(fps);
    let encoded: Vec<gif::Frame<'static>> = frames
        .par_iter()
        .map(|c| {
            let rgb = preview.render(c);
            let mut f = gif::Frame::from_rgb_speed(w, h, &rgb, 10);
            f.delay = delay;
            f
        })
        .collect();
    let mut enc = gif::Encoder::new(out, w, h, &[])?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    for f in &encoded {
        enc.write_frame(f)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_bases_are_orthonormal_and_right_handed() {
        for v in ["front", "back", "left", "right", "top", "bottom", "iso"] {
            let view: View = v.parse().unwrap();
            let (r, u, f) = view.basis();
            assert!((r.length() - 1.0).abs() < 1e-5 && (u.length() - 1.0).abs() < 1e-5);
            assert!(r.dot(u).abs() < 1e-5 && r.dot(f).abs() < 1e-5 && u.dot(f).abs() < 1e-5);
            assert!((f.cross(u) - r).length() < 1e-5, "{v}");
        }
        assert_eq!(View::Front.basis().0, Vec3::X);
        assert!("up".parse::<View>().is_err());
    }

    #[test]
    fn the_smallest_preview_renders() {
        // --size allows 8 px; the glow size limit must not fall below its 1 px floor
        let map = crate::testmesh::synthetic_led_map(20, 2);
        for (w, h) in [(8, 8), (32, 24), (8, 400)] {
            let p = Preview::new(&map, View::Iso, w, h);
            assert_eq!(p.render(&vec![[1.0; 3]; map.len()]).len(), w * h * 3);
        }
    }
}
