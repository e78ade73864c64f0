//! The board emitter, local to global: walks each patch's hinge tree in the chain's order (the contour walk),
//! numbers the LEDs and data nets, instantiates modules and the connector, lays the hinge
//! copper, and adds the per-face vcc (F.Cu) and gnd (B.Cu) pours.

use crate::fmath::Det as _;
use std::collections::BTreeMap;

use glam::DVec2;

use super::Led;
use super::chain::{FaceTask, Outside};
use super::module::{Module, Roles};
use super::order::Item;
use super::place::Rect;
use super::solve::FaceLayout;
use crate::board::{Board, CopperLayer, Track, Zone};
use crate::feeds::Feeds;
use crate::hinge::{End, HingeNet, HingeSpec};
use crate::rules::DesignRules;
use crate::unfold::{Patch, Sheet};

/// Silkscreen gap between a connector pin label and the pad it names.
const LABEL_GAP: f64 = 0.3;

/// The power nets of patch `pi` (0-based): `VCC`/`GND` on the first, `VCC_P2`/`GND_P2`, … on
/// the others. Each patch is its own board with its own connector: one net name across them
/// would make KiCad report the pieces as unconnected.
pub(crate) fn power_nets(pi: usize) -> (String, String) {
    if pi == 0 {
        ("VCC".into(), "GND".into())
    } else {
        (format!("VCC_P{}", pi + 1), format!("GND_P{}", pi + 1))
    }
}

pub(crate) fn net_name(i: usize) -> String {
    format!("D{i:04}")
}

struct Walk<'a> {
    tasks: &'a BTreeMap<usize, &'a FaceTask>,
    layouts: &'a BTreeMap<usize, &'a FaceLayout>,
    module: &'a Module,
    net: usize,
    leds: Vec<Led>,
    board: &'a mut Board,
    /// data net of each hinge end: (edge, end)
    hinge_nets: BTreeMap<(usize, u8), String>,
    patch: usize,
    /// The controller output this stretch of the chain belongs to.
    channel: usize,
    /// Width of the data tracks (the rules').
    trace_width: f64,
}

impl Walk<'_> {
    fn face(&mut self, f: usize) {
        let task = self.tasks[&f];
        let lay = self.layouts[&f];
        let n = lay.tour.len();
        for k in 0..n {
            // link k leaves tour[k] and reaches tour[k+1]
            let from = lay.tour[k];
            let to = lay.tour[(k + 1) % n];
            if let Item::Term(t) = from
                && let Outside::Child(e, _) = task.terminals[t].outside
            {
                // coming back from the child on its Plus end: same net continues
                self.hinge_nets.insert((e, 1), net_name(self.net));
            }
            let link = &lay.links[k];
            if link.len() >= 2 {
                let mut path = crate::path::ArcPath::new(link[0]);
                for &p in &link[1..] {
                    path.steps.push(crate::path::Step { mid: None, end: p });
                }
                self.board.tracks.push(Track {
                    layer: CopperLayer::B,
                    width: self.trace_width,
                    net: net_name(self.net),
                    path,
                });
            }
            match to {
                Item::Mod(m, _) => {
                    let r = lay.modules[m];
                    let idx = self.leds.len() + 1;
                    let (vcc, gnd) = power_nets(self.patch);
                    let roles = Roles {
                        vcc,
                        gnd,
                        din: net_name(self.net),
                        dout: net_name(self.net + 1),
                    };
                    let inst = self.module.instantiate(r.centre, r.angle, &roles, idx);
                    self.board.footprints.extend(inst.footprints);
                    self.board.tracks.extend(inst.tracks);
                    self.board.vias.extend(inst.vias);
                    self.leds.push(Led {
                        index: idx - 1,
                        patch: self.patch,
                        channel: self.channel,
                        face: f,
                        reference: format!("D{idx}"),
                        at: [r.centre.x, r.centre.y],
                        angle: r.angle.to_degrees().rem_euclid(360.0),
                        light: self.module.light_source(r.centre, r.angle).to_array(),
                        channel_ma: self
                            .module
                            .led_part()
                            .and_then(|p| p.led.as_ref())
                            .map(|l| l.channel_ma),
                    });
                    self.net += 1;
                }
                Item::Term(t) => match task.terminals[t].outside {
                    Outside::Child(e, child) => {
                        self.hinge_nets.insert((e, 0), net_name(self.net));
                        self.face(child);
                    }
                    // back at the parent hinge or the connector: this face is done
                    _ => return,
                },
            }
        }
    }
}

/// What the emitter adds besides the board's items: the LEDs in chain order.
pub(crate) struct Emitted {
    pub leds: Vec<Led>,
}

/// Adds modules, connectors, traces, hinge copper and pours to `board`: the chain of each
/// output ([`Feeds`]) walked from its header's face, one after the other in channel order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn emit(
    board: &mut Board,
    sheet: &Sheet,
    spec: &HingeSpec,
    rules: &DesignRules,
    tasks: &[FaceTask],
    layouts: &[FaceLayout],
    module: &Module,
    connector: &Module,
    feeds: &Feeds,
) -> Emitted {
    let tmap: BTreeMap<usize, &FaceTask> = tasks.iter().map(|t| (t.face, t)).collect();
    let lmap: BTreeMap<usize, &FaceLayout> = layouts.iter().map(|l| (l.face, l)).collect();
    let mut leds = Vec::new();
    let mut net = 0usize;
    let mut hinge_nets = BTreeMap::new();
    let refs: Vec<String> = (feeds.feeds.iter())
        .map(|f| connector.reference(f.channel + 1))
        .collect();
    // without --outputs the patches make one chain: patch k's DOUT is cabled to patch k+1's
    // DIN; explicit outputs each go to a controller output of their own
    if !feeds.explicit {
        board.wiring = refs
            .windows(2)
            .map(|w| crate::board::Wire {
                from: w[0].clone(),
                to: w[1].clone(),
            })
            .collect();
    }
    let cuts = feeds.cuts();
    for (pi, p) in sheet.patches.iter().enumerate() {
        let mut cables: BTreeMap<usize, Vec<String>> = BTreeMap::new();
        for feed in feeds.feeds.iter().filter(|f| f.patch == pi) {
            let ch = feed.channel;
            let start_net = net;
            let mut w = Walk {
                tasks: &tmap,
                layouts: &lmap,
                module,
                net,
                leds: std::mem::take(&mut leds),
                board,
                hinge_nets: std::mem::take(&mut hinge_nets),
                patch: pi,
                channel: ch,
                trace_width: rules.trace_width,
            };
            w.face(feed.face);
            net = w.net;
            leds = w.leds;
            hinge_nets = w.hinge_nets;
            if let Some(c) = &lmap[&feed.face].connector {
                let (vcc, gnd) = power_nets(pi);
                let roles = Roles {
                    vcc,
                    gnd,
                    din: net_name(start_net),
                    dout: net_name(net),
                };
                add_connector(board, connector, c, &roles, ch, tmap[&feed.face].trimmed);
            }
            net += 1;
            let cable = cables.entry(feed.face).or_default();
            if feeds.explicit {
                cable.push(format!("{} <- channel {ch}", refs[ch]));
            } else {
                if ch > 0 {
                    cable.push(format!("{} DIN <- {} DOUT", refs[ch], refs[ch - 1]));
                }
                if ch + 1 < refs.len() {
                    cable.push(format!("{} DOUT -> {} DIN", refs[ch], refs[ch + 1]));
                }
            }
        }
        add_hinge_copper(board, spec, rules, p, pi, &hinge_nets, &cuts);
        add_face_labels(board, p, &leds, &cables);
        add_pours(board, p, pi);
    }
    Emitted { leds }
}

/// The connector of output `ch` (0-based; at rectangle `c` on the face `root_face`) with its
/// pin names on the bottom silkscreen, beside the pins.
fn add_connector(
    board: &mut Board,
    connector: &Module,
    c: &Rect,
    roles: &Roles,
    ch: usize,
    root_face: [DVec2; 3],
) {
    let inst = connector.instantiate(c.centre, c.angle, roles, ch + 1);
    let face_c = (root_face[0] + root_face[1] + root_face[2]) / 3.0;
    for fpi in &inst.footprints {
        if let Some(fp) = crate::kicad::footprint::get(&fpi.footprint) {
            let pads = crate::kicad::footprint::pad_positions(fp, fpi.at, fpi.angle);
            if pads.len() < 2 {
                continue;
            }
            let row = (pads[pads.len() - 1].1 - pads[0].1).normalize_or_zero();
            let mut side = row.perp();
            // toward the face's middle: the edge side has no room
            if side.dot(face_c - c.centre) < 0.0 {
                side = -side;
            }
            for (num, pos) in &pads {
                let net = fpi.pad_nets.get(num).cloned().unwrap_or_default();
                let label: String = match net.as_str() {
                    n if n == roles.vcc => "VCC".into(),
                    n if n == roles.gnd => "GND".into(),
                    n if n == roles.din => "DIN".into(),
                    n if n == roles.dout => "DOUT".into(),
                    _ => continue,
                };
                // text runs outward, perpendicular to the pin row, clear of the pads
                let half_len = 0.3 * label.len() as f64;
                let ang = side.y.atan2_det(side.x).to_degrees();
                board.silk_bottom.push(crate::board::Note {
                    text: label,
                    at: *pos + side * (connector.pad_reach() + LABEL_GAP + half_len),
                    size: 0.6,
                    angle: ang,
                });
            }
        }
    }
    board.footprints.extend(inst.footprints);
    board.tracks.extend(inst.tracks);
    board.vias.extend(inst.vias);
}

/// The copper of every hinge of patch `p`: power on fixed nets, the data track on the net the
/// chain walk gave that hinge end; a hinge in `cuts` (an output starts below it) has no data
/// track.
fn add_hinge_copper(
    board: &mut Board,
    spec: &HingeSpec,
    rules: &DesignRules,
    p: &Patch,
    pi: usize,
    hinge_nets: &BTreeMap<(usize, u8), String>,
    cuts: &std::collections::BTreeSet<usize>,
) {
    let (vcc, gnd) = power_nets(pi);
    for h in &p.hinges {
        for t in spec.copper(rules, h.kind, h.length) {
            if t.net == HingeNet::Data && cuts.contains(&h.edge) {
                continue;
            }
            let netname = match t.net {
                HingeNet::Vcc => vcc.clone(),
                HingeNet::Gnd => gnd.clone(),
                HingeNet::Data => hinge_nets
                    .get(&(h.edge, (t.end == End::Plus) as u8))
                    .cloned()
                    .unwrap_or_default(),
            };
            board.tracks.push(Track {
                layer: t.layer,
                width: t.width,
                net: netname,
                path: t.path.map(|q| h.to_sheet(q)),
            });
        }
    }
}

/// Bottom silkscreen: every face of patch `p` gets its number (the one engraved on the
/// support, [`crate::guide::face_note`]) and the LEDs it carries in chain order, as
/// contiguous runs of chain indices (the chain visits a face once per sub-chain), so a folded
/// board can be checked against the LED map. A header's face also says where its cable goes
/// (`cables` by face; none on a one-patch board without --outputs).
fn add_face_labels(
    board: &mut Board,
    p: &Patch,
    leds: &[Led],
    cables: &BTreeMap<usize, Vec<String>>,
) {
    for f in &p.faces {
        let on: Vec<usize> = leds
            .iter()
            .filter(|l| l.face == f.face)
            .map(|l| l.index + 1)
            .collect();
        let cable: &[String] = cables.get(&f.face).map_or(&[], |c| c.as_slice());
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for &i in &on {
            match runs.last_mut() {
                Some(r) if r.1 + 1 == i => r.1 = i,
                _ => runs.push((i, i)),
            }
        }
        let text = runs
            .iter()
            .map(|&(a, b)| {
                if a == b {
                    format!("D{a}")
                } else {
                    format!("D{a}-{b}")
                }
            })
            .chain(cable.iter().cloned())
            .collect::<Vec<_>>()
            .join("\n");
        let note = crate::guide::face_note(f, &text, &board.silk_bottom);
        board.silk_bottom.extend(note);
    }
}

/// The VCC (front) and GND (back) pours of every face of patch `p` (number `pi`).
fn add_pours(board: &mut Board, p: &Patch, pi: usize) {
    let (vcc, gnd) = power_nets(pi);
    for f in &p.faces {
        for (layer, netn) in [(CopperLayer::F, &vcc), (CopperLayer::B, &gnd)] {
            board.zones.push(Zone {
                layer,
                net: netn.clone(),
                outline: f.trimmed.to_vec(),
                priority: 0,
            });
        }
    }
}

#[cfg(test)]
mod tests;
