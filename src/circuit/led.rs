//! The LED as the later stages see it: the circuit's result that the LED map, the power
//! budget and the patch boards read.

use serde::Serialize;

/// One LED in chain order.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Led {
    pub index: usize,
    pub patch: usize,
    /// The controller output (0-based) whose chain the LED is on ([`crate::feeds`]).
    pub channel: usize,
    pub face: usize,
    pub reference: String,
    /// Module centre on the sheet (mm, y up) and its angle (degrees, CCW).
    pub at: [f64; 2],
    pub angle: f64,
    /// Centre of the LED itself (the light source) on the sheet.
    pub light: [f64; 2],
    /// Current of each colour channel at full brightness (mA), from the module data.
    pub channel_ma: Option<[f64; 3]>,
}

impl Led {
    /// Its current at full white, A (0 without module data): what the power budget and
    /// each output's report add up.
    pub fn full_white_a(&self) -> f64 {
        self.channel_ma.map_or(0.0, |c| c.iter().sum::<f64>()) / 1000.0
    }
}
