//! The design rules and the board's physical stack: one owner for every clearance, width and
//! thickness the placer, router, hinge builder, KiCad writer and fab notes use.
//!
//! A run has exactly one [`DesignRules`] value (`--rules`, [`DesignRules::from_arg`]): the
//! unfolder, the chain planner (which hands the placer its domain, inset by these rules),
//! the module check, router, ground verifier, hinge copper, fill, board writer, `.kicad_pro`,
//! panel and fab notes all read that one value, so changing a rule changes every stage. The
//! placer itself packs module rectangles whose copper was checked against the rules.
//!
//! The default set, [`DesignRules::jlcpcb`], is the paper's rules (reference-facts §11):
//! 0.2 mm traces and clearance, 0.8/0.4 mm vias, a 1.0 mm mill, on 0.6 mm FR4 with 1 oz
//! copper — checked against the fabs' published capabilities ([`FAB_CHECKS`], which also
//! give `--rules FILE.json` its lower bounds). Where a fab
//! asks for more than the paper, the rule follows the fab: copper to a routed edge is 0.3 mm,
//! not the paper's 0.25 mm, because JLCPCB routes to ±0.2 mm and asks for "at least a 0.3 mm
//! safety margin between any copper and a milled edge"
//! (jlcpcb.com/blog/how-to-avoid-damaged-traces-and-pads). [`DesignRules::pcbway`] is the
//! paper's own set as its boards were ordered from PCBWay (0.25 mm copper to edge).

use std::path::Path;

use serde::{Deserialize, Serialize};

/// Clearances and widths the copper is laid out and checked with (mm). A `--rules FILE.json`
/// gives every field by these names (no field may be left out, none added).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignRules {
    /// Width of data traces and module tracks.
    pub trace_width: f64,
    /// Copper to copper of another net.
    pub clearance: f64,
    /// Copper to a routed edge (outline and every slot): JLCPCB's recommended 0.3 mm (the
    /// paper: 0.25 mm; JLCPCB's hard minimum: 0.2 mm).
    pub edge_clearance: f64,
    /// Via pad diameter and drill.
    pub via_diameter: f64,
    pub via_drill: f64,
    /// Diameter of the milling tool: the narrowest slot and twice the smallest inner radius.
    pub mill: f64,
    /// Board (FR4) thickness: the hinges were measured on it.
    pub board_thickness: f64,
    /// Copper foil thickness of both layers (1 oz = 35 µm).
    pub copper_thickness: f64,
    /// Narrowest neck a vcc/gnd pour keeps (KiCad's zone `min_thickness`): thinner copper
    /// is removed by the filler, so no pour strand is narrower than a trace.
    pub zone_min_thickness: f64,
    /// How far a polygon standing in for an arc or circle may stray from it (KiCad's
    /// `max_error`): pour clearances are built with the error outside the true shape.
    pub max_error: f64,
    /// How far a routed edge may come out of place (± mm, the fab's CNC routing tolerance):
    /// cut edges at concave folds and panel tabs allow for it.
    pub outline_tolerance: f64,
}

/// Why a `--rules` value could not be used.
#[derive(Debug, thiserror::Error)]
pub enum RulesError {
    #[error("--rules {0}: not a built-in set (jlcpcb, pcbway) and not a .json file")]
    Unknown(String),
    #[error("--rules {path}: cannot read it: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("--rules {path}: {source}")]
    Parse {
        path: String,
        source: serde_json::Error,
    },
    #[error("design rule {name} = {value} mm: {why}")]
    Invalid {
        name: &'static str,
        value: f64,
        why: String,
    },
}

impl Default for DesignRules {
    fn default() -> Self {
        Self::jlcpcb()
    }
}

impl DesignRules {
    /// JLCPCB's set, the default: the paper's rules with copper 0.3 mm from every routed
    /// edge (JLCPCB's safety margin, see the module doc).
    pub fn jlcpcb() -> Self {
        DesignRules {
            trace_width: 0.2,
            clearance: 0.2,
            edge_clearance: 0.3,
            via_diameter: 0.8,
            via_drill: 0.4,
            mill: 1.0,
            board_thickness: 0.6,
            copper_thickness: 0.035,
            zone_min_thickness: 0.2,
            max_error: 0.005,
            // jlcpcb.com/capabilities/pcb-capabilities: "±0.2mm for CNC routing"
            outline_tolerance: 0.2,
        }
    }

    /// PCBWay's set: the paper's rules exactly as its boards were ordered there
    /// (reference-facts §11: 0.25 mm copper to slot and board edge, which gives the paper's
    /// 1.2 mm vcc and 0.8 mm gnd hinge tracks). PCBWay publishes 0.1 mm minimum trace and
    /// spacing, 0.6 mm boards and ±0.2 mm CNC routing (pcbway.com PCB capabilities).
    pub fn pcbway() -> Self {
        DesignRules {
            edge_clearance: 0.25,
            ..Self::jlcpcb()
        }
    }

    /// The set a `--rules` value names: a built-in set, or a JSON file of every field.
    pub fn from_arg(arg: &str) -> Result<Self, RulesError> {
        let r = match arg {
            "jlcpcb" => Self::jlcpcb(),
            "pcbway" => Self::pcbway(),
            _ if arg.ends_with(".json") => Self::load(Path::new(arg))?,
            _ => return Err(RulesError::Unknown(arg.to_string())),
        };
        r.validate()?;
        Ok(r)
    }

    fn load(path: &Path) -> Result<Self, RulesError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| RulesError::Read {
            path: name.clone(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| RulesError::Parse { path: name, source })
    }

    /// Checks that every figure is one a board can be made with: none below the fabs'
    /// published minimums ([`FAB_CHECKS`]), a via's drill inside its pad. The upper bounds
    /// only catch values in the wrong unit (mil or µm for mm). Whether the hinge's shared
    /// track still holds gnd and data is the hinge's check ([`crate::hinge::HingeSpec::check`]).
    pub fn validate(&self) -> Result<(), RulesError> {
        let bad = |name: &'static str, value: f64, why: &str| RulesError::Invalid {
            name,
            value,
            why: why.to_string(),
        };
        // (field, value, lower bound, upper bound); a lower bound of 0.0 is a field the fabs
        // publish a minimum for, and the least strict fab's figure is used.
        let fields = [
            ("trace_width", self.trace_width, 0.0, 2.0),
            ("clearance", self.clearance, 0.0, 2.0),
            ("edge_clearance", self.edge_clearance, 0.0, 2.0),
            ("via_diameter", self.via_diameter, 0.3, 3.0),
            ("via_drill", self.via_drill, 0.0, 2.0),
            ("mill", self.mill, 0.0, 3.0),
            ("board_thickness", self.board_thickness, 0.2, 3.2),
            ("copper_thickness", self.copper_thickness, 0.012, 0.21),
            ("zone_min_thickness", self.zone_min_thickness, 0.1, 2.0),
            ("max_error", self.max_error, 0.001, 0.1),
            ("outline_tolerance", self.outline_tolerance, 0.0, 1.0),
        ];
        for (name, v, sane, hi) in fields {
            let (lo, why) = match fab_minimum(name) {
                Some(m) => (
                    m,
                    "the lower end is the fabs' published minimum, rules::FAB_CHECKS",
                ),
                None => (
                    sane,
                    "outside it the value is in the wrong unit or cannot be built",
                ),
            };
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(bad(name, v, &format!("must lie in {lo}..={hi} mm ({why})")));
            }
        }
        if self.via_drill >= self.via_diameter {
            return Err(bad(
                "via_drill",
                self.via_drill,
                "must be smaller than via_diameter",
            ));
        }
        Ok(())
    }

    /// How far a trace's centre line stays inside a board edge: edge clearance plus half
    /// the trace width.
    pub fn trace_edge_inset(&self) -> f64 {
        self.edge_clearance + self.trace_width / 2.0
    }

    /// How far the vcc/gnd planes stay inside a board edge.
    pub fn plane_inset(&self) -> f64 {
        self.edge_clearance
    }

    /// Where the ground-plane verifier asks the plane to reach a hinge's gnd track: half a
    /// trace width inside the plane's edge, so a plane that reaches it overlaps the track's
    /// end (which starts at the plane inset) by a real width, not a touching point.
    pub fn gnd_anchor_depth(&self) -> f64 {
        self.plane_inset() + self.trace_width / 2.0
    }

    /// How far the corner detours and the wide-side data stubs keep a trace's centre from
    /// a board edge: the trace edge inset plus [`ROUTING_MARGIN`].
    pub fn detour_inset(&self) -> f64 {
        self.trace_edge_inset() + ROUTING_MARGIN
    }

    pub fn via_radius(&self) -> f64 {
        self.via_diameter / 2.0
    }

    /// Centre-to-centre distance two parallel traces of another net keep.
    pub fn trace_pitch(&self) -> f64 {
        self.trace_width + self.clearance
    }

    /// Copper weight in ounces per square foot, as fabs' order forms ask for it.
    pub fn copper_oz(&self) -> f64 {
        self.copper_thickness / 0.035
    }
}

/// The published minimum for a [`DesignRules`] field: the least strict fab's figure, or `None`
/// where no fab in [`FAB_CHECKS`] publishes one.
fn fab_minimum(field: &str) -> Option<f64> {
    FAB_CHECKS
        .iter()
        .filter(|c| c.rules.contains(&field))
        .map(|c| c.minimum)
        .reduce(f64::min)
}

/// Slack the router keeps on top of a clearance where it builds geometry from offsets (corner
/// detours, stubs), so rounding of the written coordinates cannot eat into the rule.
pub(crate) const ROUTING_MARGIN: f64 = 0.05;

/// One published fab figure the rules were checked against.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub(crate) struct FabCheck {
    pub fab: &'static str,
    /// The [`DesignRules`] fields the figure bounds from below.
    pub rules: &'static [&'static str],
    /// What is limited, in the fab's words.
    pub item: &'static str,
    /// The fab's minimum (mm).
    pub minimum: f64,
    /// Where the figure is published.
    pub source: &'static str,
}

/// The fabs' published limits that bear on pcbend's rules. [`DesignRules::default`] meets or
/// exceeds every one (a test checks it).
pub(crate) const FAB_CHECKS: [FabCheck; 7] = [
    FabCheck {
        fab: "JLCPCB",
        rules: &["trace_width", "clearance"],
        item: "min. track width and spacing, 1 oz, 2 layers",
        minimum: 0.10,
        source: "jlcpcb.com/capabilities/pcb-capabilities",
    },
    FabCheck {
        fab: "JLCPCB",
        rules: &["edge_clearance"],
        item: "copper clearance from routed board edges",
        minimum: 0.20,
        source: "jlcpcb.com/capabilities/pcb-capabilities (Board Outlines: trace to outline >= 0.2 mm)",
    },
    FabCheck {
        fab: "JLCPCB",
        rules: &["edge_clearance"],
        item: "safety margin between any copper and a milled edge",
        minimum: 0.30,
        source: "jlcpcb.com/blog/how-to-avoid-damaged-traces-and-pads (regular milling tolerance ±0.2 mm)",
    },
    FabCheck {
        fab: "JLCPCB",
        rules: &["mill"],
        item: "min. non-plated slot width",
        minimum: 1.0,
        source: "jlcpcb.com/capabilities/pcb-capabilities (Min. Non-Plated Slots 1.0 mm)",
    },
    FabCheck {
        fab: "JLCPCB",
        rules: &["via_drill"],
        item: "min. via hole size, 2 layers",
        minimum: 0.15,
        source: "jlcpcb.com/capabilities/pcb-capabilities",
    },
    FabCheck {
        fab: "PCBWay",
        rules: &["trace_width", "clearance"],
        item: "min. track width and spacing",
        minimum: 0.10,
        source: "pcbway.com capabilities (min. manufacturable trace 4 mil / 0.1 mm)",
    },
    FabCheck {
        fab: "PCBWay",
        rules: &["mill"],
        item: "min. non-plated milled slot width (slot longer than 5 mm)",
        minimum: 0.8,
        source: "pcbway.com help centre: 'The spacing from one hole to another is too narrow'",
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    /// A set that differs from both built-ins in every field that reaches the copper.
    fn custom() -> DesignRules {
        DesignRules {
            clearance: 0.25,
            edge_clearance: 0.35,
            trace_width: 0.22,
            via_diameter: 0.9,
            via_drill: 0.45,
            ..DesignRules::jlcpcb()
        }
    }

    /// Both built-in sets meet every published fab minimum they correspond to.
    #[test]
    fn rules_meet_the_fabs_minimums() {
        for r in [DesignRules::jlcpcb(), DesignRules::pcbway()] {
            r.validate().unwrap();
            let fields = serde_json::to_value(r).unwrap();
            for c in FAB_CHECKS {
                if c.fab == "JLCPCB"
                    && c.item.contains("safety margin")
                    && r == DesignRules::pcbway()
                {
                    continue; // JLCPCB's own margin; the PCBWay set is the paper's 0.25 mm
                }
                assert!(!c.rules.is_empty(), "{} bounds no rule", c.item);
                for &name in c.rules {
                    let ours = fields[name].as_f64().unwrap();
                    assert!(
                        ours >= c.minimum,
                        "{} {}: {ours} < {}",
                        c.fab,
                        c.item,
                        c.minimum
                    );
                }
            }
        }
    }

    /// validate's lower bounds are the fabs' published figures where there are some.
    #[test]
    fn lower_bounds_come_from_the_fab_table() {
        assert_eq!(fab_minimum("edge_clearance"), Some(0.2));
        assert_eq!(fab_minimum("mill"), Some(0.8));
        assert_eq!(fab_minimum("trace_width"), Some(0.1));
        assert_eq!(fab_minimum("board_thickness"), None);
        let thin = DesignRules {
            mill: 0.79,
            ..DesignRules::jlcpcb()
        };
        let e = thin.validate().unwrap_err().to_string();
        assert!(e.contains("0.8..=3") && e.contains("FAB_CHECKS"), "{e}");
    }

    /// The PCBWay set is the paper's: its hinge copper is the paper's 1.2 mm vcc and 0.8 mm
    /// gnd tracks (reference-facts §11).
    #[test]
    fn pcbway_set_gives_the_papers_hinge_tracks() {
        let h = crate::hinge::HingeSpec::default();
        let r = DesignRules::pcbway();
        assert!((h.vcc_width(&r) - 1.2).abs() < 1e-9);
        assert!((h.gnd_width(&r) - 0.8).abs() < 1e-9);
        h.check(&r).unwrap();
    }

    /// `--rules` names a built-in set or a JSON file of every field; anything else, a file
    /// missing a field or naming an unknown one, or a value off the fabs' limits is refused
    /// with the field named.
    #[test]
    fn rules_argument_reads_sets_and_files() {
        assert_eq!(
            DesignRules::from_arg("jlcpcb").unwrap(),
            DesignRules::default()
        );
        assert_eq!(
            DesignRules::from_arg("pcbway").unwrap().edge_clearance,
            0.25
        );
        assert!(matches!(
            DesignRules::from_arg("oshpark"),
            Err(RulesError::Unknown(_))
        ));
        let dir = std::env::temp_dir().join(format!("pcbend-rules-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("r.json");
        std::fs::write(&file, serde_json::to_string(&custom()).unwrap()).unwrap();
        assert_eq!(
            DesignRules::from_arg(file.to_str().unwrap()).unwrap(),
            custom()
        );
        let mut v = serde_json::to_value(custom()).unwrap();
        v.as_object_mut().unwrap().remove("mill");
        std::fs::write(&file, v.to_string()).unwrap();
        let e = DesignRules::from_arg(file.to_str().unwrap()).unwrap_err();
        assert!(e.to_string().contains("mill"), "{e}");
        let mut v = serde_json::to_value(custom()).unwrap();
        v["clearence"] = 0.2.into();
        std::fs::write(&file, v.to_string()).unwrap();
        assert!(matches!(
            DesignRules::from_arg(file.to_str().unwrap()),
            Err(RulesError::Parse { .. })
        ));
        let thin = DesignRules {
            clearance: 0.05,
            ..custom()
        };
        std::fs::write(&file, serde_json::to_string(&thin).unwrap()).unwrap();
        let e = DesignRules::from_arg(file.to_str().unwrap()).unwrap_err();
        assert!(
            matches!(
                e,
                RulesError::Invalid {
                    name: "clearance",
                    ..
                }
            ),
            "{e}"
        );
        let missing = dir.join("none.json");
        assert!(matches!(
            DesignRules::from_arg(missing.to_str().unwrap()),
            Err(RulesError::Read { .. })
        ));
        std::fs::remove_dir_all(&dir).ok();
    }

    /// The written `.kicad_pro` carries the rules the layout used, for every set.
    #[test]
    fn kicad_project_agrees_with_the_rules() {
        let h = crate::hinge::HingeSpec::default();
        for r in [DesignRules::jlcpcb(), DesignRules::pcbway(), custom()] {
            let text = crate::kicad::write::project_text("b.kicad_pcb", &r, &h);
            let pro: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(pro["meta"]["filename"], "b.kicad_pro");
            let rules = &pro["board"]["design_settings"]["rules"];
            let class = &pro["net_settings"]["classes"][0];
            let f = |v: &serde_json::Value| v.as_f64().unwrap();
            let near = |a: f64, b: f64| assert!((a - b).abs() < 1e-9, "{a} != {b}");
            near(f(&rules["min_clearance"]), r.clearance);
            near(f(&rules["min_track_width"]), r.trace_width);
            near(f(&rules["min_copper_edge_clearance"]), r.edge_clearance);
            near(f(&rules["min_via_diameter"]), r.via_diameter);
            near(f(&rules["min_through_hole_diameter"]), r.via_drill);
            near(f(&rules["max_error"]), r.max_error);
            near(
                f(&rules["min_via_annular_width"]),
                (r.via_diameter - r.via_drill) / 2.0,
            );
            near(f(&class["clearance"]), r.clearance);
            near(f(&class["track_width"]), r.trace_width);
            near(f(&class["via_diameter"]), r.via_diameter);
            near(f(&class["via_drill"]), r.via_drill);
            let vias = &pro["board"]["design_settings"]["via_dimensions"][1];
            near(f(&vias["diameter"]), r.via_diameter);
            near(f(&vias["drill"]), r.via_drill);
            let widths = &pro["board"]["design_settings"]["track_widths"];
            near(f(&widths[1]), r.trace_width);
            near(f(&widths[2]), h.gnd_width(&r));
            near(f(&widths[3]), h.vcc_width(&r));
        }
    }
}
