//! Preview timing: how many frames a preview has, the shader time of each, and the GIF frame
//! delay, so that a `--period` preview loops seamlessly and every preview says how fast it
//! really plays.
//!
//! GIF frame delays are whole centiseconds (GIF89a, Graphic Control Extension "Delay Time":
//! "the number of hundredths (1/100) of a second to wait"), so a rate whose 100/fps is not an
//! integer cannot be stored: 30 fps becomes 3 cs = 33.3 fps. [`PreviewTiming::note`] says so.

/// The GIF delay (centiseconds, 1..=65535) nearest to one frame at `fps`.
pub fn gif_delay_cs(fps: f64) -> u16 {
    (100.0 / fps.max(0.01)).round().clamp(1.0, 65535.0) as u16
}

/// The frames of a preview and their times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewTiming {
    /// Frames in the GIF.
    pub frames: usize,
    /// The rate asked for (`--fps`).
    pub fps_asked: f64,
    /// Delay of every GIF frame, centiseconds.
    pub delay_cs: u16,
    /// The loop period (`--period`), if the preview is one seamless period.
    pub period: Option<f64>,
}

impl PreviewTiming {
    /// `frames` frames at `t = i / fps` (no period: the preview is `frames / fps` seconds of
    /// the shader, as before `--period` existed).
    pub fn frames(frames: usize, fps: f64) -> Self {
        Self {
            frames: frames.max(1),
            fps_asked: fps,
            delay_cs: gif_delay_cs(fps),
            period: None,
        }
    }

    /// Exactly one period: `frames = round(period × real fps)` (the rate the GIF can store,
    /// so the loop plays in the period's real time, within half a frame), shader time
    /// `t = i × period / frames`, so `t` never reaches the period and the frame after the
    /// last would be frame 0 again.
    pub fn period(period: f64, fps: f64) -> Self {
        let delay_cs = gif_delay_cs(fps);
        let real_fps = 100.0 / delay_cs as f64;
        Self {
            frames: ((period * real_fps).round() as usize).max(1),
            fps_asked: fps,
            delay_cs,
            period: Some(period),
        }
    }

    /// Shader time of frame `i` (seconds). `i == frames` is the frame after the last: one
    /// period after frame 0 when looping.
    pub fn time(&self, i: usize) -> f64 {
        match self.period {
            Some(p) => i as f64 * p / self.frames as f64,
            None => i as f64 / self.fps_asked,
        }
    }

    /// The rate the GIF plays at (100 / delay).
    pub fn real_fps(&self) -> f64 {
        100.0 / self.delay_cs as f64
    }

    /// How long one pass of the GIF plays, seconds.
    pub fn loop_seconds(&self) -> f64 {
        self.frames as f64 * self.delay_cs as f64 / 100.0
    }

    /// Shader seconds the preview covers (the period, or frames / fps).
    pub fn shader_seconds(&self) -> f64 {
        self.period.unwrap_or(self.frames as f64 / self.fps_asked)
    }

    /// Whether `--fps` is stored exactly (100 / fps is a whole number of centiseconds).
    pub fn exact(&self) -> bool {
        (self.real_fps() - self.fps_asked).abs() <= 1e-9 * self.fps_asked.max(1.0)
    }

    /// The stated delay when the asked rate cannot be stored, e.g. `30 fps asked, GIF
    /// delays are centiseconds: 3 cs = 33.3 fps`.
    pub fn note(&self) -> Option<String> {
        (!self.exact()).then(|| {
            format!(
                "{} fps asked, GIF delays are centiseconds: {} cs = {} fps",
                trim(self.fps_asked),
                self.delay_cs,
                trim(self.real_fps())
            )
        })
    }

    /// One line saying what a preview file holds.
    pub fn summary(&self, path: &str, bytes: usize, size: (usize, usize)) -> String {
        let span = match self.period {
            Some(p) => format!("one {} s period, seamless", trim(p)),
            None => format!("{} s of shader time", trim(self.shader_seconds())),
        };
        format!(
            "wrote {path}: {} frames, {}x{}, {} cs per frame ({} fps), loop {} s ({span}), {}",
            self.frames,
            size.0,
            size.1,
            self.delay_cs,
            trim(self.real_fps()),
            trim(self.loop_seconds()),
            human_bytes(bytes)
        )
    }
}

/// A number with at most 2 decimals, trailing zeros dropped (33.333 → "33.33", 2.0 → "2").
fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn human_bytes(n: usize) -> String {
    if n >= 1 << 20 {
        format!("{:.1} MB", n as f64 / (1u64 << 20) as f64)
    } else if n >= 1 << 10 {
        format!("{:.1} kB", n as f64 / 1024.0)
    } else {
        format!("{n} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_and_notes() {
        assert_eq!(gif_delay_cs(25.0), 4);
        assert_eq!(gif_delay_cs(30.0), 3);
        assert_eq!(gif_delay_cs(1000.0), 1);
        let t = PreviewTiming::frames(10, 25.0);
        assert!(t.exact() && t.note().is_none());
        let t = PreviewTiming::frames(10, 30.0);
        assert_eq!(
            t.note().unwrap(),
            "30 fps asked, GIF delays are centiseconds: 3 cs = 33.33 fps"
        );
    }

    #[test]
    fn a_period_is_whole_frames_that_never_reach_it() {
        // 2 s at 30 fps asked: the GIF plays 33.3 fps, so 67 frames make a 2.01 s loop
        let t = PreviewTiming::period(2.0, 30.0);
        assert_eq!((t.frames, t.delay_cs), (67, 3));
        assert!((t.loop_seconds() - 2.01).abs() < 1e-9);
        assert!((0..t.frames).all(|i| t.time(i) < 2.0));
        assert!((t.time(t.frames) - 2.0).abs() < 1e-12);
        // exact rates: round(period × fps)
        let t = PreviewTiming::period(1.5, 20.0);
        assert_eq!((t.frames, t.delay_cs), (30, 5));
        assert!((t.time(1) - 0.05).abs() < 1e-12);
        assert_eq!(PreviewTiming::period(0.001, 10.0).frames, 1);
    }

    #[test]
    fn summary_line() {
        let t = PreviewTiming::period(2.0, 25.0);
        assert_eq!(
            t.summary("a.gif", 2048, (64, 48)),
            "wrote a.gif: 50 frames, 64x48, 4 cs per frame (25 fps), loop 2 s (one 2 s period, seamless), 2.0 kB"
        );
    }
}
