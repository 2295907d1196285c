//! The Tait equation of state of weakly compressible SPH.
//!
//! p(ρ) = B[(ρ/ρ₀)^γ − 1], B = c₀²ρ₀/γ, γ = 7 (Batchelor 1967; Monaghan 1994).
//! The paper prints B = c₀ρ₀/7, a typo (docs/model.md §2.1): with B = c₀²ρ₀/γ the sound speed
//! at rest is √(dp/dρ) = c₀.
//!
//! Negative pressures (ρ < ρ₀) drive the tensile instability; `clamp_negative` sets them to
//! zero, as many free-surface codes do. LAMMPS does not clamp; the default follows LAMMPS.

use crate::SphError;
use serde::{Deserialize, Serialize};

/// Tait equation of state parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tait {
    /// Rest density ρ₀, kg/m³. Default 1000; range (0, ∞).
    pub rest_density: f64,
    /// Sound speed at rest c₀, m/s. Default 0.5 (the paper's fastest); range (0, ∞).
    pub sound_speed: f64,
    /// Polytropic exponent γ. Default 7; range [1, 10].
    pub gamma: f64,
    /// Set negative pressures to zero. Default false (as LAMMPS).
    pub clamp_negative: bool,
}

impl Default for Tait {
    fn default() -> Self {
        Self {
            rest_density: peristalsis_core::paper::REST_DENSITY,
            sound_speed: peristalsis_core::paper::SOUND_SPEEDS[2],
            gamma: 7.0,
            clamp_negative: false,
        }
    }
}

impl Tait {
    /// A Tait EOS with γ = 7 and no clamp.
    pub fn new(rest_density: f64, sound_speed: f64) -> Result<Self, SphError> {
        let eos = Self { rest_density, sound_speed, ..Self::default() };
        eos.validate()?;
        Ok(eos)
    }

    /// Checks every field against its documented range.
    pub fn validate(&self) -> Result<(), SphError> {
        let positive = |field: &'static str, value: f64, unit: &str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SphError::InvalidParameter { field, value, reason: format!("must be positive and finite ({unit})") })
            }
        };
        positive("rest_density", self.rest_density, "kg/m³")?;
        positive("sound_speed", self.sound_speed, "m/s")?;
        if !(1.0..=10.0).contains(&self.gamma) {
            return Err(SphError::InvalidParameter { field: "gamma", value: self.gamma, reason: "must lie in [1, 10]".into() });
        }
        Ok(())
    }

    /// The pressure scale B = c₀²ρ₀/γ, Pa.
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.sound_speed * self.sound_speed * self.rest_density / self.gamma
    }

    /// Pressure at density `density` (kg/m³), Pa.
    #[inline]
    pub fn pressure(&self, density: f64) -> f64 {
        let x = density / self.rest_density;
        let pow = if self.gamma == 7.0 {
            let x2 = x * x;
            let x3 = x2 * x;
            x3 * x3 * x
        } else {
            x.powf(self.gamma)
        };
        let p = self.stiffness() * (pow - 1.0);
        if self.clamp_negative && p < 0.0 {
            0.0
        } else {
            p
        }
    }

    /// The density at which the pressure is `pressure` (Pa): the inverse of [`Tait::pressure`]
    /// (for initialising hydrostatic states). Requires `pressure > −B`.
    pub fn density(&self, pressure: f64) -> f64 {
        self.rest_density * (1.0 + pressure / self.stiffness()).powf(1.0 / self.gamma)
    }

    /// Local sound speed c = √(dp/dρ), m/s.
    pub fn local_sound_speed(&self, density: f64) -> f64 {
        let x = density / self.rest_density;
        (self.sound_speed * self.sound_speed * x.powf(self.gamma - 1.0)).sqrt()
    }
}
