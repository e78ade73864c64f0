//! Position-map exports for other LED tools (Pixelblaze, CSV, WLED ledmap.json).

use super::map::{LedMap, v3};
use super::render::View;
use std::fmt::Write as _;

fn num(v: f64) -> String {
    let s = format!("{:.4}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Pixelblaze mapper JSON: `[[x,y,z], ...]` in mm, chain order.
pub fn pixelblaze_json(map: &LedMap) -> String {
    let items: Vec<String> = map
        .leds
        .iter()
        .map(|l| {
            let [x, y, z] = l.position;
            format!("[{},{},{}]", num(x), num(y), num(z))
        })
        .collect();
    format!("[{}]\n", items.join(","))
}

/// CSV: `index,reference,x,y,z,nx,ny,nz,face,patch` (mm), chain order.
pub fn csv(map: &LedMap) -> String {
    let mut s = String::from("index,reference,x,y,z,nx,ny,nz,face,patch\n");
    for l in &map.leds {
        let [x, y, z] = l.position;
        let [nx, ny, nz] = l.normal;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            l.index,
            l.reference,
            num(x),
            num(y),
            num(z),
            num(nx),
            num(ny),
            num(nz),
            l.face,
            l.patch
        );
    }
    s
}

/// Largest grid side of the WLED map.
pub const WLED_MAX_SIDE: usize = 128;

/// WLED 2D `ledmap.json`: LED positions projected with `view` (orthographic), rasterised to a
/// grid with pitch ≈ ½ the median nearest-neighbour distance in the projection (grid side capped
/// at [`WLED_MAX_SIDE`]); each cell holds one LED index or −1; collisions move to the nearest
/// free cell (in increasing ring distance, deterministic order). Returns compact JSON.
pub fn wled_ledmap(map: &LedMap, view: View, name: &str) -> String {
    let (right, up, _) = view.basis();
    let pts: Vec<(f32, f32)> = map
        .leds
        .iter()
        .map(|l| {
            let p = v3(l.position);
            (p.dot(right), -p.dot(up))
        })
        .collect();
    if pts.is_empty() {
        return format!(
            "{{\"n\":{},\"width\":0,\"height\":0,\"map\":[]}}",
            json_str(name)
        );
    }
    let (mut x0, mut y0, mut x1, mut y1) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for &(x, y) in &pts {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    }
    let mut nn: Vec<f32> = pts
        .iter()
        .enumerate()
        .map(|(i, a)| {
            pts.iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
                .filter(|d| *d > 1e-3)
                .fold(f32::MAX, f32::min)
        })
        .filter(|d| *d < f32::MAX)
        .collect();
    nn.sort_by(|a, b| a.total_cmp(b));
    let ext = (x1 - x0).max(y1 - y0).max(1e-3);
    let mut pitch = nn.get(nn.len() / 2).copied().unwrap_or(ext) * 0.5;
    pitch = pitch.max(ext / (WLED_MAX_SIDE - 1) as f32);
    let w = ((x1 - x0) / pitch).round() as usize + 1;
    let h = ((y1 - y0) / pitch).round() as usize + 1;
    let (w, h) = (w.min(WLED_MAX_SIDE), h.min(WLED_MAX_SIDE));
    let mut grid = vec![-1i64; w * h];
    for (i, &(x, y)) in pts.iter().enumerate() {
        let cx = (((x - x0) / pitch).round() as i64).clamp(0, w as i64 - 1);
        let cy = (((y - y0) / pitch).round() as i64).clamp(0, h as i64 - 1);
        'search: for r in 0..(w.max(h) as i64) {
            let mut best: Option<(i64, i64, i64)> = None;
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx.abs().max(dy.abs()) != r {
                        continue;
                    }
                    let (gx, gy) = (cx + dx, cy + dy);
                    if gx < 0 || gy < 0 || gx >= w as i64 || gy >= h as i64 {
                        continue;
                    }
                    if grid[(gy as usize) * w + gx as usize] == -1 {
                        let d2 = dx * dx + dy * dy;
                        if best.is_none_or(|b| d2 < b.0) {
                            best = Some((d2, gx, gy));
                        }
                    }
                }
            }
            if let Some((_, gx, gy)) = best {
                grid[(gy as usize) * w + gx as usize] = i as i64;
                break 'search;
            }
        }
    }
    let cells: Vec<String> = grid.iter().map(|v| v.to_string()).collect();
    format!(
        "{{\"n\":{},\"width\":{w},\"height\":{h},\"map\":[{}]}}",
        json_str(name),
        cells.join(",")
    )
}

fn json_str(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"pcbend\"".into())
}

/// WLED's LED type of a WS2812B/SK6805 chain and its colour order GRB (WLED `wled00/const.h`:
/// `TYPE_WS2812_RGB` 22, `COL_ORDER_GRB` 0).
const WLED_TYPE_WS2812_RGB: u32 = 22;
const WLED_ORDER_GRB: u32 = 0;

/// The bus table of WLED's configuration (`cfg.json` `hw.led.ins`, as WLED's `cfg.cpp` reads
/// it: `start`, `len`, `pin`, `order`, `rev`, `skip`, `type`) for a map whose LEDs are on
/// several controller outputs: one bus per channel in channel order, starting where the
/// previous one ends, so one DDP stream in the map's order lands on the right outputs. The
/// `pin` lists are left empty for the user's GPIOs (WLED skips a bus without one). None when
/// a channel's LEDs are not one stretch of the sequence (such an order cannot be one stream).
pub fn wled_buses(map: &LedMap) -> Option<String> {
    let mut runs: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
    for p in &map.parts {
        match runs.last_mut() {
            Some((c, r)) if *c == p.channel && r.end == p.leds.start => r.end = p.leds.end,
            _ => runs.push((p.channel, p.leds.clone())),
        }
    }
    // each channel once, in increasing order
    if runs.windows(2).any(|w| w[0].0 >= w[1].0) {
        return None;
    }
    let ins: Vec<String> = (runs.iter())
        .map(|(_, r)| {
            format!(
                "{{\"start\":{},\"len\":{},\"pin\":[],\"order\":{WLED_ORDER_GRB},\"rev\":false,\"skip\":0,\"type\":{WLED_TYPE_WS2812_RGB}}}",
                r.start,
                r.len()
            )
        })
        .collect();
    Some(format!(
        "{{\"hw\":{{\"led\":{{\"total\":{},\"ins\":[{}]}}}}}}\n",
        map.len(),
        ins.join(",")
    ))
}
