//! The fluid–membrane (and optional membrane–membrane) contact force.
//!
//! LAMMPS `pair_style soft`: U(r) = A[1 + cos(πr/r_c)] for r < r_c, zero beyond, so
//! F(r) = −dU/dr = (Aπ/r_c) sin(πr/r_c) ≥ 0, a purely repulsive, bounded force that vanishes
//! smoothly at r = 0 and at r_c. The paper uses A = 2e-6 J, r_c = 6e-3 m (docs/model.md §1).
//! Its largest stiffness |dF/dr| = Aπ²/r_c² (at r = 0) sets the contact time-step limit.

use crate::CouplingError;
use peristalsis_core::paper;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The cosine soft repulsion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CosineContact {
    /// Energy scale A, J. Default 2e-6 (the paper); range (0, 1].
    pub strength: f64,
    /// Cutoff r_c, m. Default 6e-3 (the paper); range (0, 1].
    pub cutoff: f64,
}

impl Default for CosineContact {
    fn default() -> Self {
        Self { strength: paper::CONTACT_ENERGY, cutoff: paper::CONTACT_CUTOFF }
    }
}

impl CosineContact {
    /// Checks both fields against their ranges.
    pub fn validate(&self, field: &'static str) -> Result<(), CouplingError> {
        if !(self.strength.is_finite() && self.strength > 0.0 && self.strength <= 1.0) {
            return Err(CouplingError::Invalid { field, value: self.strength, limit: "strength must lie in (0, 1] J" });
        }
        if !(self.cutoff.is_finite() && self.cutoff > 0.0 && self.cutoff <= 1.0) {
            return Err(CouplingError::Invalid { field, value: self.cutoff, limit: "cutoff must lie in (0, 1] m" });
        }
        Ok(())
    }

    /// Repulsive force magnitude at distance `r`, N.
    #[inline]
    pub fn force(&self, r: f64) -> f64 {
        if r >= self.cutoff {
            0.0
        } else {
            self.strength * PI / self.cutoff * (PI * r / self.cutoff).sin()
        }
    }

    /// Potential energy at distance `r`, J.
    #[inline]
    pub fn energy(&self, r: f64) -> f64 {
        if r >= self.cutoff {
            0.0
        } else {
            self.strength * (1.0 + (PI * r / self.cutoff).cos())
        }
    }

    /// Largest stiffness |dF/dr| = Aπ²/r_c², N/m.
    pub fn max_stiffness(&self) -> f64 {
        self.strength * PI * PI / (self.cutoff * self.cutoff)
    }
}
