//! `[inflammation]` of a scenario: where and from when the network's perception is inflamed.

use peristalsis_enteric_nn::Inflammation;
use serde::{Deserialize, Serialize};

/// `[inflammation]`: digital inflammation of the network's perception (docs/model.md §4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InflammationSpec {
    /// Degree φ, percent: the network perceives ε/(1 − φ/100). Required; range [0, 100).
    pub degree: f64,
    /// `[x_start, x_end]`, m along the tube axis, where the perception is inflamed (a sensor
    /// counts when its axial position, wrapped into [0, L), lies in [x_start, x_end)).
    /// Default none = the whole tube; range 0 ≤ x_start < x_end ≤ L (L = rings·dL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[f64; 2]>,
    /// Clock time from which the inflammation acts, s. Default 0; range [0, 1e6].
    #[serde(default)]
    pub onset: f64,
}

impl InflammationSpec {
    /// The perception transform of the network crate.
    pub fn perception(&self) -> Inflammation {
        Inflammation::new(self.degree).unwrap_or(Inflammation::HEALTHY)
    }

    /// Whether a sensor at axial position `x` (m) is inflamed at clock time `time` (s), on a
    /// tube of length `tube_length` (m).
    pub fn applies(&self, time: f64, x: f64, tube_length: f64) -> bool {
        if time < self.onset {
            return false;
        }
        match self.region {
            None => true,
            Some([a, b]) => {
                let x = x.rem_euclid(tube_length);
                a <= x && x < b
            }
        }
    }
}
