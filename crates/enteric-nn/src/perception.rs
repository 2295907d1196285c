//! What the network perceives: inflamed stretch, and the omniscient baseline's input.

use crate::error::NnError;
use serde::{Deserialize, Serialize};

/// Inflammation of a tube region as the network perceives it (docs/model.md §4).
///
/// An inflamed wall reports `ε + ε_φ` instead of `ε`, with degree
/// `φ = 100 ε_φ/(ε + ε_φ)`, so the perceived stretch is `ε' = ε/(1 − φ/100)`,
/// `0 ≤ φ < 100`. It changes the perception only, never the physics; the caller applies it
/// to the sensors that lie in the inflamed region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "InflammationRepr", into = "InflammationRepr")]
pub struct Inflammation {
    degree: f64,
}

#[derive(Serialize, Deserialize)]
struct InflammationRepr {
    /// Degree φ, percent.
    degree_percent: f64,
}

impl TryFrom<InflammationRepr> for Inflammation {
    type Error = NnError;
    fn try_from(r: InflammationRepr) -> Result<Self, NnError> {
        Inflammation::new(r.degree_percent)
    }
}

impl From<Inflammation> for InflammationRepr {
    fn from(i: Inflammation) -> Self {
        Self { degree_percent: i.degree }
    }
}

impl Inflammation {
    /// Healthy tissue, φ = 0 (perception unchanged).
    pub const HEALTHY: Inflammation = Inflammation { degree: 0.0 };

    /// Inflammation of degree `degree_percent` = φ ∈ [0, 100).
    pub fn new(degree_percent: f64) -> Result<Self, NnError> {
        if (0.0..100.0).contains(&degree_percent) {
            Ok(Self { degree: degree_percent })
        } else {
            Err(NnError::InvalidInflammation { degree: degree_percent })
        }
    }

    /// The degree φ, percent.
    pub fn degree_percent(&self) -> f64 {
        self.degree
    }

    /// The gain `1/(1 − φ/100)` applied to the stretch.
    pub fn gain(&self) -> f64 {
        1.0 / (1.0 - self.degree / 100.0)
    }

    /// Perceived stretch `ε' = ε/(1 − φ/100)`.
    pub fn perceive(&self, strain: f64) -> f64 {
        strain * self.gain()
    }

    /// Replaces each stretch in `strains` by its perception.
    pub fn perceive_all(&self, strains: &mut [f64]) {
        let g = self.gain();
        strains.iter_mut().for_each(|e| *e *= g);
    }
}

/// The omniscient baseline's input: the luminal content's axial position relative to the
/// wave, `d = x_content − x_wave` taken by the minimum image on a periodic tube of length
/// `tube_length` (so `d ∈ [−L/2, L/2)`), divided by `scale` (e.g. the segment length ΔL,
/// so the network sees values of order 1). Positions and lengths in metres.
pub fn omniscient_input(content_position: f64, wave_position: f64, tube_length: f64, scale: f64) -> Result<Vec<f64>, NnError> {
    let bad = |field: &str, v: f64| NnError::InvalidConfig { field: field.into(), reason: format!("must be finite and > 0, found {v}") };
    if !(tube_length.is_finite() && tube_length > 0.0) {
        return Err(bad("tube_length", tube_length));
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(bad("scale", scale));
    }
    for (index, value) in [content_position, wave_position].into_iter().enumerate() {
        if !value.is_finite() {
            return Err(NnError::NonFiniteInput { sample: 0, index, value });
        }
    }
    let d = (content_position - wave_position).rem_euclid(tube_length);
    let d = if d >= 0.5 * tube_length { d - tube_length } else { d };
    Ok(vec![d / scale])
}
