//! A written `.kicad_pcb` read back as parts and nets, and the checks on its LED chain that
//! several tests share: data nets point to point, connector DIN → every LED once → DOUT.

use std::collections::{BTreeMap, BTreeSet};

use std::path::Path;
use std::process::Command;

use super::sx::parse;

pub struct Parsed {
    /// reference → (footprint name, pad number → net name)
    pub parts: BTreeMap<String, (String, BTreeMap<String, String>)>,
    /// reference → footprint origin (KiCad page mm)
    pub at: BTreeMap<String, [f64; 2]>,
    pub nets: BTreeSet<String>,
}

pub fn read_board(p: &std::path::Path) -> Parsed {
    let text = String::from_utf8(super::read(p)).unwrap();
    let root = parse(&text);
    assert_eq!(root.head(), Some("kicad_pcb"));
    let mut nets = BTreeSet::new();
    let mut parts = BTreeMap::new();
    let mut at = BTreeMap::new();
    for it in root.items() {
        match it.head() {
            Some("net") => {
                nets.insert(it.atom(2).to_string());
            }
            Some("footprint") => {
                let name = it.atom(1).to_string();
                let reference = it
                    .items()
                    .iter()
                    .find(|c| c.head() == Some("fp_text") && c.atom(1) == "reference")
                    .map(|c| c.atom(2).to_string())
                    .expect("reference");
                let xy = it.child("at").expect("footprint at");
                at.insert(
                    reference.clone(),
                    [xy.atom(1).parse().unwrap(), xy.atom(2).parse().unwrap()],
                );
                let mut pads = BTreeMap::new();
                for pad in it.items().iter().filter(|c| c.head() == Some("pad")) {
                    let net = pad
                        .child("net")
                        .map(|n| n.atom(2).to_string())
                        .unwrap_or_default();
                    pads.insert(pad.atom(1).to_string(), net);
                }
                assert!(
                    parts.insert(reference, (name, pads)).is_none(),
                    "duplicate reference"
                );
            }
            _ => {}
        }
    }
    Parsed { parts, nets, at }
}

/// Pad numbers of (DIN, DOUT, VDD, GND) of a footprint, from the module data that names its
/// source: an LED's `pinout` (its pin functions as its datasheet and KiCad's library give
/// them, not the pad roles the generator used), the connector's pad roles.
pub fn roles(footprint: &str) -> (String, String, String, String) {
    use pcbend::testing::circuit::module::{PinFunction, builtin};
    let name = footprint.rsplit(':').next().unwrap();
    for m in ["small", "big", "connector"] {
        for p in builtin(m).unwrap().parts {
            if p.footprint != name {
                continue;
            }
            let pad = |f: PinFunction| -> String {
                match &p.pinout {
                    Some(po) => po
                        .pins
                        .iter()
                        .find(|(_, g)| **g == f)
                        .map(|(n, _)| n.clone()),
                    None => p
                        .pads
                        .iter()
                        .find(|(_, r)| *r == f.role())
                        .map(|(n, _)| n.clone()),
                }
                .unwrap_or_else(|| panic!("{name} has no {f:?} pin"))
            };
            return (
                pad(PinFunction::Din),
                pad(PinFunction::Dout),
                pad(PinFunction::Vdd),
                pad(PinFunction::Gnd),
            );
        }
    }
    panic!("unknown footprint {footprint}")
}

/// Every data net joins exactly one driver (an LED's DOUT or the connector's DIN pin, which
/// feeds the board) to exactly one receiver (an LED's DIN or the connector's DOUT pin), and
/// carries no other pad.
pub fn data_nets_are_point_to_point(b: &Parsed) {
    let mut ends: BTreeMap<&str, (Vec<String>, Vec<String>)> = BTreeMap::new();
    for (r, (fp, pads)) in &b.parts {
        if r.starts_with('C') {
            continue;
        }
        let (din, dout, ..) = roles(fp);
        let conn = r.starts_with('J');
        for (num, net) in pads {
            if net.starts_with("VCC") || net.starts_with("GND") || net.is_empty() {
                continue;
            }
            let e = ends.entry(net.as_str()).or_default();
            let drives = if conn { *num == din } else { *num == dout };
            let receives = if conn { *num == dout } else { *num == din };
            assert!(drives || receives, "{r} pad {num} on data net {net}");
            if drives {
                e.0.push(format!("{r}.{num}"));
            } else {
                e.1.push(format!("{r}.{num}"));
            }
        }
    }
    for (net, (drivers, receivers)) in ends {
        assert!(
            drivers.len() == 1 && receivers.len() == 1,
            "data net {net}: drivers {drivers:?}, receivers {receivers:?}"
        );
    }
}

/// Every connector's chain read back (see [`chains`]); the number of LEDs on all of them.
pub fn follow_chain(b: &Parsed) -> usize {
    chains(b).values().sum()
}

/// Each connector's chain from its DIN pin through its LEDs' DIN/DOUT to its DOUT pin, every
/// LED on exactly one chain, every pad on the net of its function (a module's VDD/GND on its
/// connector's supply, each capacitor across a supply): LEDs per connector reference.
pub fn chains(b: &Parsed) -> BTreeMap<String, usize> {
    let leds: Vec<&String> = b.parts.keys().filter(|r| r.starts_with('D')).collect();
    let conns: Vec<&String> = b.parts.keys().filter(|r| r.starts_with('J')).collect();
    assert!(!conns.is_empty(), "no connector");
    // LED by the net of its DIN pad
    let mut by_din: BTreeMap<String, &String> = BTreeMap::new();
    for r in &leds {
        let (fp, pads) = &b.parts[*r];
        let (din, ..) = roles(fp);
        assert!(
            by_din.insert(pads[&din].clone(), r).is_none(),
            "two LEDs share a DIN net"
        );
    }
    // capacitors across a patch's supply: VCC and GND, or VCC_Pk and GND_Pk
    for (r, (fp, pads)) in &b.parts {
        if r.starts_with('C') {
            let nets: BTreeSet<&str> = pads.values().map(|s| s.as_str()).collect();
            let vcc = nets
                .iter()
                .find(|n| n.starts_with("VCC"))
                .copied()
                .unwrap_or("");
            let gnd = vcc.replacen("VCC", "GND", 1);
            assert!(
                nets.len() == 2 && !vcc.is_empty() && nets.contains(gnd.as_str()),
                "{r} ({fp}): {nets:?}"
            );
        }
    }
    let mut seen = BTreeSet::new();
    let mut out = BTreeMap::new();
    for j in conns {
        let before = seen.len();
        let (fp, pads) = &b.parts[j];
        let (din, dout, vcc, gnd) = roles(fp);
        // every LED of this connector's chain is on this connector's supply
        let (vcc, gnd) = (&pads[&vcc], &pads[&gnd]);
        assert!(
            vcc.starts_with("VCC") && gnd.starts_with("GND"),
            "{j}: {vcc} {gnd}"
        );
        let end = &pads[&dout];
        let mut net = pads[&din].clone();
        while &net != end {
            let r = by_din
                .get(&net)
                .unwrap_or_else(|| panic!("net {net} leads to no LED"));
            assert!(seen.insert((*r).clone()), "{r} visited twice");
            let (fp, pads) = &b.parts[*r];
            let (_, dout, vdd, lgnd) = roles(fp);
            assert_eq!(&pads[&vdd], vcc, "{r} VDD");
            assert_eq!(&pads[&lgnd], gnd, "{r} GND");
            net = pads[&dout].clone();
        }
        out.insert(j.clone(), seen.len() - before);
    }
    assert_eq!(seen.len(), leds.len(), "LEDs not on the chain");
    out
}

/// `kicad-cli` as the tests run it (a HOME for its settings).
pub fn kicad_cli() -> Command {
    let mut c = Command::new(pcbend::testing::kicad::find().unwrap());
    if std::env::var_os("HOME").is_none() {
        c.env("HOME", std::env::temp_dir());
    }
    c
}

/// Plain `kicad-cli pcb drc --severity-all --format json` on the file.
pub fn drc(board: &Path) -> pcbend::DrcSummary {
    let report = board.with_extension("drc.json");
    let out = kicad_cli()
        .args(["pcb", "drc", "--severity-all", "--format", "json", "-o"])
        .arg(&report)
        .arg(board)
        .output()
        .unwrap();
    let text = std::fs::read_to_string(&report).unwrap_or_else(|e| {
        panic!(
            "no DRC report for {}: {e}; {}",
            board.display(),
            String::from_utf8_lossy(&out.stderr)
        )
    });
    pcbend::testing::kicad::parse_report(&text).unwrap()
}
