//! Frame encoding and live outputs (DDP over UDP, Adalight over serial).
//!
//! Colour order: the LEDs are GRB on the wire, but DDP receivers (WLED, FPP, Falcon) and Adalight
//! sketches (FastLED `addLeds<WS2812B, PIN, GRB>`, WLED) expect **RGB** and reorder themselves,
//! so every output here sends R, G, B per LED in chain order.

use std::io::{self, Read as _, Write};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};
use std::ops::Range;

/// Current per colour channel at full brightness (A) assumed for maps that carry no
/// per-LED figures; ≈ 60 mA per LED at full white (a WS2812B's commonly quoted maximum).
pub const AMPS_PER_CHANNEL: f64 = 0.020;
/// DDP port.
pub const DDP_PORT: u16 = 4048;
/// Serial rate of the Adalight output unless `--baud` says otherwise.
/// WLED's serial default (its Adalight input starts at 115200 baud and only switches to faster
/// rates on request); FastLED Adalight sketches set their own rate in the sketch: pass it with
/// `--baud`.
pub const DEFAULT_BAUD: u32 = 115_200;
/// Maximum RGB payload per DDP packet (480 pixels).
pub const DDP_MAX_DATA: usize = 1440;

/// Converts float colours to RGB bytes, applying `brightness` (0..1) and then scaling the whole
/// frame down so that its estimated current (20 mA per channel at 255) stays under `max_current`
/// amps (if given).
pub fn encode_rgb(colors: &[[f32; 3]], brightness: f64, max_current: Option<f64>) -> Vec<u8> {
    encode_rgb_with(colors, brightness, max_current, &[])
}

/// [`encode_rgb`] with each LED's own channel currents at full brightness (A); LEDs beyond
/// `amps` use [`AMPS_PER_CHANNEL`].
pub fn encode_rgb_with(
    colors: &[[f32; 3]],
    brightness: f64,
    max_current: Option<f64>,
    amps: &[[f64; 3]],
) -> Vec<u8> {
    let limits: Vec<(Range<usize>, f64)> = max_current
        .map(|m| (0..colors.len(), m))
        .into_iter()
        .collect();
    encode_rgb_limited(colors, brightness, &limits, amps)
}

/// [`encode_rgb_with`] under several limits at once, each `(LEDs, amps)`: the whole frame is
/// scaled by the tightest one, so the picture keeps its balance while every range of LEDs
/// (the whole object, and each board of an assembly on its own feed) stays under its limit.
pub fn encode_rgb_limited(
    colors: &[[f32; 3]],
    brightness: f64,
    limits: &[(Range<usize>, f64)],
    amps: &[[f64; 3]],
) -> Vec<u8> {
    let b = brightness.clamp(0.0, 1.0);
    let mut scale = b;
    let per = |i: usize| amps.get(i).copied().unwrap_or([AMPS_PER_CHANNEL; 3]);
    for (range, max) in limits {
        let full: f64 = (range.clone())
            .filter_map(|i| colors.get(i).map(|c| (i, c)))
            .map(|(i, c)| {
                let a = per(i);
                (0..3)
                    .map(|k| (c[k] as f64).clamp(0.0, 1.0) * a[k])
                    .sum::<f64>()
            })
            .sum();
        let amps = full * b;
        if amps > *max && amps > 0.0 {
            scale = scale.min(b * (max.max(0.0) / amps));
        }
    }
    colors
        .iter()
        .flat_map(|c| c.iter())
        // Floor (not round) so the current limit is never exceeded by rounding up.
        .map(|&v| {
            ((v as f64).clamp(0.0, 1.0) * scale * 255.0)
                .floor()
                .min(255.0) as u8
        })
        .collect()
}

/// Estimated current (A) of an RGB byte frame.
pub fn frame_current(rgb: &[u8]) -> f64 {
    rgb.iter().map(|&v| v as f64 / 255.0).sum::<f64>() * AMPS_PER_CHANNEL
}

/// Builds the DDP packets of one frame: 10-byte header (version 1, RGB 8-bit, destination 1,
/// byte offset, length) + up to 1440 bytes each; push flag on the last packet only; `seq` is the
/// sequence number (1..=15) shared by all packets of the frame.
pub fn ddp_packets(rgb: &[u8], seq: u8) -> Vec<Vec<u8>> {
    let seq = seq & 0x0F;
    let n = rgb.len().div_ceil(DDP_MAX_DATA).max(1);
    (0..n)
        .map(|k| {
            let off = k * DDP_MAX_DATA;
            let data = &rgb[off.min(rgb.len())..(off + DDP_MAX_DATA).min(rgb.len())];
            let push = if k + 1 == n { 0x01 } else { 0x00 };
            let mut p = Vec::with_capacity(10 + data.len());
            p.push(0x40 | push);
            p.push(seq);
            p.push(0x0B);
            p.push(0x01);
            p.extend_from_slice(&(off as u32).to_be_bytes());
            p.extend_from_slice(&(data.len() as u16).to_be_bytes());
            p.extend_from_slice(data);
            p
        })
        .collect()
}

/// Builds one Adalight frame: `"Ada"`, (N-1) hi, lo, hi^lo^0x55, then N × RGB.
pub fn adalight_frame(rgb: &[u8]) -> Vec<u8> {
    let n = (rgb.len() / 3).max(1) - 1;
    let (hi, lo) = ((n >> 8) as u8, (n & 0xFF) as u8);
    let mut f = Vec::with_capacity(6 + rgb.len());
    f.extend_from_slice(b"Ada");
    f.extend_from_slice(&[hi, lo, hi ^ lo ^ 0x55]);
    f.extend_from_slice(rgb);
    f
}

/// What the live loop reports besides frames: the page of `--serve` shows it, devices have
/// no use for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LiveNote {
    /// The shader file changed and its new version loaded.
    Reloaded,
    /// The shader failed to load or run (`file:line: message`); the last good shader, or
    /// black, runs meanwhile.
    Error(String),
    /// The last error is gone: the shader runs again.
    Cleared,
}

/// Something a frame of RGB bytes can be sent to.
pub trait FrameSink {
    fn send(&mut self, rgb: &[u8]) -> io::Result<()>;
    /// Told of reloads and shader errors; ignored unless the sink can show them.
    fn note(&mut self, _note: &LiveNote) {}
}

/// DDP sender over UDP.
pub struct DdpSender {
    socket: UdpSocket,
    target: SocketAddr,
    seq: u8,
}

impl DdpSender {
    /// `target` is `HOST[:PORT]` (default port 4048).
    pub fn connect(target: &str) -> io::Result<Self> {
        let with_port = if target.parse::<SocketAddr>().is_ok()
            || (target.contains(':') && !target.contains("::") && !target.starts_with('['))
        {
            target.to_string()
        } else {
            format!("{target}:{DDP_PORT}")
        };
        let target = with_port.to_socket_addrs()?.next().ok_or_else(|| {
            io::Error::new(io::ErrorKind::NotFound, format!("cannot resolve {target}"))
        })?;
        let bind: SocketAddr = if target.is_ipv4() {
            "0.0.0.0:0".parse().unwrap()
        } else {
            "[::]:0".parse().unwrap()
        };
        Ok(Self {
            socket: UdpSocket::bind(bind)?,
            target,
            seq: 0,
        })
    }

    pub fn target(&self) -> SocketAddr {
        self.target
    }
}

impl FrameSink for DdpSender {
    fn send(&mut self, rgb: &[u8]) -> io::Result<()> {
        self.seq = self.seq % 15 + 1;
        for p in ddp_packets(rgb, self.seq) {
            self.socket.send_to(&p, self.target)?;
        }
        Ok(())
    }
}

/// Adalight over a serial port (or any writer).
pub struct AdalightSender<W: Write> {
    out: W,
}

impl<W: Write> AdalightSender<W> {
    pub fn new(out: W) -> Self {
        Self { out }
    }
}

impl AdalightSender<Box<dyn serialport::SerialPort>> {
    pub fn open(port: &str, baud: u32) -> io::Result<Self> {
        let p = serialport::new(port, baud)
            .timeout(std::time::Duration::from_secs(2))
            .open()
            .map_err(io::Error::other)?;
        Ok(Self::new(p))
    }
}

/// What an Adalight sketch says while it waits for data: `"Ada\n"` once from `setup()` and
/// again every second with no serial data (`timeouts()`; dmadison/Adalight-FastLED,
/// `Arduino/LEDstream_FastLED/LEDstream_FastLED.ino`). Opening the port resets most Arduinos
/// (DTR), and frames sent before the sketch is running are lost, so `--wait-ada` waits for it.
pub const ADA_GREETING: &[u8; 4] = b"Ada\n";

/// Finds [`ADA_GREETING`] in bytes that arrive in pieces (a read may end mid-word).
#[derive(Debug, Default, Clone)]
pub struct GreetingScanner {
    tail: Vec<u8>,
}

impl GreetingScanner {
    /// Feeds the next bytes read; true once the greeting has been seen.
    pub fn feed(&mut self, bytes: &[u8]) -> bool {
        self.tail.extend_from_slice(bytes);
        let found = self
            .tail
            .windows(ADA_GREETING.len())
            .any(|w| w == ADA_GREETING);
        let keep = self.tail.len().min(ADA_GREETING.len() - 1);
        self.tail.drain(..self.tail.len() - keep);
        found
    }
}

impl AdalightSender<Box<dyn serialport::SerialPort>> {
    /// Reads the port until the sketch's [`ADA_GREETING`] arrives; a `TimedOut` error if it
    /// has not within `within`.
    pub fn wait_for_greeting(&mut self, within: std::time::Duration) -> io::Result<()> {
        use std::time::{Duration, Instant};
        let deadline = Instant::now() + within;
        let mut scanner = GreetingScanner::default();
        let mut buf = [0u8; 256];
        let restore = self.out.timeout();
        let result = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break Err(io::Error::new(
                    io::ErrorKind::TimedOut,
                    "no greeting from the sketch",
                ));
            }
            self.out
                .set_timeout(left.min(Duration::from_millis(100)))
                .map_err(io::Error::other)?;
            match self.out.read(&mut buf) {
                Ok(n) if scanner.feed(&buf[..n]) => break Ok(()),
                Ok(_) => {}
                Err(e) if e.kind() == io::ErrorKind::TimedOut => {}
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => break Err(e),
            }
        };
        self.out.set_timeout(restore).map_err(io::Error::other)?;
        result
    }
}

/// `--wait-ada S`: waits for the sketch's greeting on `port`; a clear error (exit 6) when
/// none comes within `secs`.
pub fn wait_ada(
    sender: &mut AdalightSender<Box<dyn serialport::SerialPort>>,
    port: &str,
    secs: f64,
    baud: u32,
) -> Result<(), super::LightError> {
    let t0 = std::time::Instant::now();
    sender
        .wait_for_greeting(std::time::Duration::from_secs_f64(secs))
        .map_err(|e| super::LightError::Output {
            path: port.to_string(),
            msg: if e.kind() == io::ErrorKind::TimedOut {
                format!(
                    "no Adalight greeting (\"Ada\") within {secs} s (--wait-ada): is an Adalight/FastLED sketch running on it at {baud} baud (--baud)? It says \"Ada\" once a second while idle"
                )
            } else {
                format!("reading the Adalight greeting: {e}")
            },
        })?;
    eprintln!(
        "pcbend light: {port}: the sketch said \"Ada\" after {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}

impl<W: Write> FrameSink for AdalightSender<W> {
    fn send(&mut self, rgb: &[u8]) -> io::Result<()> {
        self.out.write_all(&adalight_frame(rgb))?;
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greeting_found_across_reads() {
        let mut s = GreetingScanner::default();
        assert!(!s.feed(b"xxA"));
        assert!(!s.feed(b"d"));
        assert!(s.feed(b"a\nyy"));
        let mut s = GreetingScanner::default();
        assert!(!s.feed(b"Ada"), "no newline yet");
        assert!(!s.feed(b"Ad\n"));
        assert!(s.feed(b"\x00Ada\n"));
    }

    #[test]
    fn ddp_chunking_boundaries() {
        assert_eq!(ddp_packets(&[7; 1440], 1).len(), 1);
        let p = ddp_packets(&[7; 1443], 15);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0][0], 0x40);
        assert_eq!(p[1][0], 0x41);
        assert_eq!(&p[1][4..10], &[0, 0, 0x05, 0xA0, 0, 3]);
        assert!(p.iter().all(|q| q[1] == 15));
    }

    #[test]
    fn ddp_target_parsing() {
        assert_eq!(
            DdpSender::connect("127.0.0.1").unwrap().target().port(),
            DDP_PORT
        );
        assert_eq!(
            DdpSender::connect("127.0.0.1:9999")
                .unwrap()
                .target()
                .port(),
            9999
        );
        assert_eq!(
            DdpSender::connect("localhost").unwrap().target().port(),
            DDP_PORT
        );
    }
}
