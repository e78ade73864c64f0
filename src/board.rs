//! EDA-neutral board model: what the KiCad writer (and any other) turns into a file.
//! Coordinates are sheet millimetres, y up, seen from the top (LED) side. Angles are degrees,
//! counter-clockwise in that frame (which is also KiCad's on-screen sense).

use std::collections::BTreeMap;

use glam::DVec2;

use crate::path::ArcPath;

pub(crate) mod connect;

/// Free text on a user layer (board name, run facts): informational, never fabricated.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    pub text: String,
    pub at: DVec2,
    pub size: f64,
    /// Degrees, counter-clockwise.
    pub angle: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CopperLayer {
    F,
    B,
}

/// A footprint instance from the embedded `pcbend` library.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedFootprint {
    /// Footprint name in the library (e.g. `C_0603_1608Metric`).
    pub footprint: String,
    /// Reference designator (`D12`, `C12`, `J1`).
    pub reference: String,
    pub value: String,
    pub at: DVec2,
    pub angle: f64,
    /// Pad number → net name; pads not listed get no net.
    pub pad_nets: BTreeMap<String, String>,
    /// Extra properties written with the footprint (e.g. `LCSC`).
    pub properties: BTreeMap<String, String>,
    /// What an assembly house needs to buy and place the part.
    pub bom: BomData,
}

/// Assembly data of a placed part, from its module file (manufacturer, part numbers, the
/// JLCPCB rotation offset, whether it is hand-soldered).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BomData {
    pub manufacturer: String,
    pub mpn: String,
    pub description: String,
    pub lcsc: String,
    /// Degrees added to the footprint angle in JLCPCB's CPL.
    pub jlc_rotation: f64,
    /// Through-hole, soldered by hand: not in the SMT files.
    pub tht: bool,
    /// Made with the board, nothing to buy or place (a fab panel's fiducials, mouse bites
    /// and tooling holes): in no BOM or placement file.
    pub board_only: bool,
}

/// A copper track: lines and arcs of one width on one layer.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    pub layer: CopperLayer,
    pub width: f64,
    pub net: String,
    pub path: ArcPath,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Via {
    pub at: DVec2,
    pub size: f64,
    pub drill: f64,
    pub net: String,
}

/// A copper pour (filled by KiCad's filler or ours before DRC and plotting).
#[derive(Clone, Debug, PartialEq)]
pub struct Zone {
    pub layer: CopperLayer,
    pub net: String,
    /// Counter-clockwise outline.
    pub outline: Vec<DVec2>,
    pub priority: u32,
}

/// The computed copper of one zone: what a zone filler leaves of the outline (see
/// [`crate::fill`]). Each polygon is one closed ring, holes already joined to the outer
/// boundary by zero-width cuts ("fractured", the form KiCad stores), vertices on the 1 nm grid.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ZoneFill {
    pub polygons: Vec<Vec<DVec2>>,
}

#[derive(Clone, Debug, PartialEq, Default)]
pub struct Board {
    pub name: String,
    /// Closed contours: each patch outline and every hinge slot.
    pub edge_cuts: Vec<ArcPath>,
    pub notes: Vec<Note>,
    /// Bottom silkscreen labels (mirrored text): which LEDs each face carries, the board name.
    pub silk_bottom: Vec<Note>,
    pub footprints: Vec<PlacedFootprint>,
    pub tracks: Vec<Track>,
    pub vias: Vec<Via>,
    pub zones: Vec<Zone>,
    /// Fills of `zones`, index for index; empty while the zones are unfilled (the writer
    /// then writes them without fill).
    pub zone_fills: Vec<ZoneFill>,
    /// Cables between the connectors of separate patches that make their chains one
    /// (`J1 DOUT → J2 DIN`, …), in chain order; empty for a one-patch board.
    pub wiring: Vec<Wire>,
}

/// One cable of the data chain between two patches: the `from` connector's DOUT pin to the
/// `to` connector's DIN pin (and their VCC/GND to the same supply).
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Wire {
    /// Reference of the connector whose DOUT feeds the next patch (`J1`).
    pub from: String,
    /// Reference of the connector whose DIN it feeds (`J2`).
    pub to: String,
}

impl std::fmt::Display for Wire {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} DOUT -> {} DIN", self.from, self.to)
    }
}

impl Board {
    /// Bounding box of the outline.
    pub fn bbox(&self) -> crate::geom::Aabb {
        let pts: Vec<DVec2> = self
            .edge_cuts
            .iter()
            .flat_map(|p| p.polyline(0.2))
            .collect();
        crate::geom::Aabb::of(&pts)
    }

    /// Every net name used, sorted (`""` excluded): the order the writer numbers them in,
    /// with `GND` and `VCC` first.
    pub fn nets(&self) -> Vec<String> {
        let mut set = std::collections::BTreeSet::new();
        for f in &self.footprints {
            set.extend(f.pad_nets.values().cloned());
        }
        set.extend(self.tracks.iter().map(|t| t.net.clone()));
        set.extend(self.vias.iter().map(|v| v.net.clone()));
        set.extend(self.zones.iter().map(|z| z.net.clone()));
        set.remove("");
        let mut out: Vec<String> = ["GND", "VCC"]
            .iter()
            .filter(|n| set.remove(**n))
            .map(|n| n.to_string())
            .collect();
        out.extend(set);
        out
    }
}
