//! DDP to several destinations at once: one shader sequence (LEDs 0..N−1 over a whole
//! assembly) split over several controllers or controller outputs, each receiving only its
//! LEDs, in sequence order, with DDP offsets starting at 0 (a receiver's buffer begins at its
//! own first LED; WLED adds its configured start address itself).
//!
//! `--ddp` may be given several times; each value is `[WHICH=]HOST[:PORT]`:
//!
//! * one `HOST` alone: the whole sequence to it (any number of channels: a controller with
//!   several outputs, such as FPP or a Falcon, maps one DDP stream onto them itself);
//! * several plain `HOST`s: the k-th gets channel k of the assembly (the parts' `channel`,
//!   in increasing order); their count must equal the number of channels;
//! * `A-B=HOST`: LEDs A to B (inclusive, 0-based sequence indices); `chN=HOST`: the LEDs of
//!   channel N. Ranges may not overlap; LEDs no range covers are not sent (a warning).
//!
//! Plain and `WHICH=` forms cannot be mixed, and a destination may be named once.

use std::io;
use std::ops::Range;

use super::map::LedMap;
use super::output::{DdpSender, FrameSink};

/// One destination and the LEDs it receives, in sequence order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Route {
    pub host: String,
    pub leds: Vec<Range<usize>>,
}

/// The LEDs of `channel`, as ranges in sequence order (adjacent parts merged).
fn channel_leds(map: &LedMap, channel: usize) -> Vec<Range<usize>> {
    let mut out: Vec<Range<usize>> = Vec::new();
    for p in map.parts.iter().filter(|p| p.channel == channel) {
        match out.last_mut() {
            Some(last) if last.end == p.leds.start => last.end = p.leds.end,
            _ => out.push(p.leds.clone()),
        }
    }
    out
}

fn parse_which(which: &str, map: &LedMap) -> Result<Vec<Range<usize>>, String> {
    let n = map.len();
    if let Some(c) = which.strip_prefix("ch") {
        let c: usize = c
            .parse()
            .map_err(|_| format!("--ddp {which}=…: chN needs a channel number"))?;
        let leds = channel_leds(map, c);
        if leds.is_empty() {
            return Err(format!(
                "--ddp {which}=…: no part is on channel {c} (channels: {:?})",
                channels(map)
            ));
        }
        return Ok(leds);
    }
    let (a, b) = which
        .split_once('-')
        .ok_or_else(|| format!("--ddp {which}=…: expected A-B (LED indices) or chN"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<usize>()
            .map_err(|_| format!("--ddp {which}=…: {s:?} is not an LED index"))
    };
    let (a, b) = (num(a)?, num(b)?);
    if a > b || b >= n {
        return Err(format!(
            "--ddp {which}=…: the range must lie in 0-{} with A ≤ B",
            n.saturating_sub(1)
        ));
    }
    Ok(std::iter::once(a..b + 1).collect())
}

/// The map's channels, increasing.
fn channels(map: &LedMap) -> Vec<usize> {
    let mut c: Vec<usize> = map.parts.iter().map(|p| p.channel).collect();
    c.sort_unstable();
    c.dedup();
    c
}

/// The destinations the `--ddp` values name (module docs), and warnings (LEDs sent nowhere).
pub fn plan(specs: &[String], map: &LedMap) -> Result<(Vec<Route>, Vec<String>), String> {
    let n = map.len();
    let explicit = specs.iter().filter(|s| s.contains('=')).count();
    if explicit != 0 && explicit != specs.len() {
        return Err(
            "--ddp: give every destination as WHICH=HOST (A-B=HOST, chN=HOST) or none of them"
                .into(),
        );
    }
    let routes: Vec<Route> = if specs.is_empty() {
        Vec::new()
    } else if explicit == 0 && specs.len() == 1 {
        vec![Route {
            host: specs[0].clone(),
            leds: std::iter::once(0..n).collect(),
        }]
    } else if explicit == 0 {
        let ch = channels(map);
        if ch.len() != specs.len() {
            return Err(format!(
                "{} --ddp destinations but the map has {} channel(s) {:?}: give one destination per channel, one for the whole sequence, or say which LEDs go where (A-B=HOST, chN=HOST)",
                specs.len(),
                ch.len(),
                ch
            ));
        }
        (specs.iter().zip(ch))
            .map(|(h, c)| Route {
                host: h.clone(),
                leds: channel_leds(map, c),
            })
            .collect()
    } else {
        (specs.iter())
            .map(|s| {
                let (which, host) = s.split_once('=').unwrap_or_default();
                Ok(Route {
                    host: host.to_string(),
                    leds: parse_which(which, map)?,
                })
            })
            .collect::<Result<_, String>>()?
    };
    let mut owner: Vec<Option<usize>> = vec![None; n];
    for (k, r) in routes.iter().enumerate() {
        if r.host.is_empty() {
            return Err("--ddp: a destination has no host".into());
        }
        if let Some(j) = routes[..k].iter().position(|o| o.host == r.host) {
            return Err(format!(
                "--ddp: {} is named twice (destinations {j} and {k}); give it one range",
                r.host
            ));
        }
        for i in r.leds.iter().flat_map(|l| l.clone()) {
            if let Some(j) = owner[i] {
                return Err(format!(
                    "--ddp: LED {i} would go to both {} and {}",
                    routes[j].host, r.host
                ));
            }
            owner[i] = Some(k);
        }
    }
    let nowhere = owner.iter().filter(|o| o.is_none()).count();
    let warnings = if !routes.is_empty() && nowhere > 0 {
        vec![format!(
            "{nowhere} of {n} LEDs are in no --ddp range and are not sent"
        )]
    } else {
        Vec::new()
    };
    Ok((routes, warnings))
}

/// A DDP sender that sends only its route's LEDs (offsets from 0).
pub struct RoutedDdp {
    sender: DdpSender,
    leds: Vec<Range<usize>>,
    buf: Vec<u8>,
}

impl RoutedDdp {
    pub fn connect(route: &Route) -> io::Result<Self> {
        Ok(Self {
            sender: DdpSender::connect(&route.host)?,
            leds: route.leds.clone(),
            buf: Vec::new(),
        })
    }

    pub fn target(&self) -> std::net::SocketAddr {
        self.sender.target()
    }
}

impl FrameSink for RoutedDdp {
    fn send(&mut self, rgb: &[u8]) -> io::Result<()> {
        self.buf.clear();
        for r in &self.leds {
            let (a, b) = ((3 * r.start).min(rgb.len()), (3 * r.end).min(rgb.len()));
            self.buf.extend_from_slice(&rgb[a..b]);
        }
        self.sender.send(&self.buf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ledmap::object::PartInfo;

    /// 40 LEDs on four parts of 10, channels as given.
    fn map(ch: [usize; 4]) -> LedMap {
        let mut m = crate::testmesh::synthetic_led_map(40, 4);
        m.parts = (0..4)
            .map(|k| PartInfo {
                leds: 10 * k..10 * (k + 1),
                channel: ch[k],
                limit_a: None,
            })
            .collect();
        m
    }

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn one_host_gets_everything_several_get_a_channel_each() {
        let m = map([0, 1, 2, 3]);
        let (r, w) = plan(&s(&["a"]), &m).unwrap();
        assert_eq!(
            r,
            vec![Route {
                host: "a".into(),
                leds: std::iter::once(0..40).collect()
            }]
        );
        assert!(w.is_empty());
        let (r, _) = plan(&s(&["a", "b", "c", "d"]), &m).unwrap();
        assert_eq!(r[2].leds, vec![20..30]);
        assert!(plan(&s(&["a", "b"]), &m).unwrap_err().contains("4 channel"));
        // channels shared by non-adjacent parts: both ranges, in order
        let m = map([0, 1, 1, 0]);
        let (r, _) = plan(&s(&["a", "b"]), &m).unwrap();
        assert_eq!(r[0].leds, vec![0..10, 30..40]);
        assert_eq!(r[1].leds, vec![10..30]);
    }

    #[test]
    fn ranges_and_channels_by_name() {
        let m = map([0, 0, 1, 1]);
        let (r, w) = plan(&s(&["0-9=a", "ch1=b"]), &m).unwrap();
        assert_eq!(r[0].leds, vec![0..10]);
        assert_eq!(r[1].leds, vec![20..40]);
        assert_eq!(w.len(), 1, "LEDs 10..19 go nowhere");
        assert!(
            plan(&s(&["0-20=a", "ch1=b"]), &m)
                .unwrap_err()
                .contains("LED 20")
        );
        assert!(plan(&s(&["0-40=a"]), &m).unwrap_err().contains("0-39"));
        assert!(plan(&s(&["ch5=a"]), &m).unwrap_err().contains("channel 5"));
        assert!(
            plan(&s(&["0-1=a", "b"]), &m)
                .unwrap_err()
                .contains("none of them")
        );
        assert!(
            plan(&s(&["0-1=a", "2-3=a"]), &m)
                .unwrap_err()
                .contains("twice")
        );
        assert!(plan(&s(&["x-1=a"]), &m).is_err());
    }
}
