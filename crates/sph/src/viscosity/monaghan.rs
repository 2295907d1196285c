//! Monaghan artificial viscosity, exactly as LAMMPS `pair_style sph/taitwater` computes it.
//!
//! For approaching pairs only (vᵢⱼ·rᵢⱼ < 0):
//! Πᵢⱼ = −α (cᵢ + cⱼ) H (vᵢⱼ·rᵢⱼ) / [(ρᵢ + ρⱼ)(rᵢⱼ² + 0.01H²)],
//! with H the support radius (LAMMPS' `h`) and α the LAMMPS "viscosity" coefficient; Π = 0 for
//! receding pairs. Note the (cᵢ + cⱼ)/(ρᵢ + ρⱼ) form: it is Monaghan's c̄/ρ̄ with the two
//! factors of ½ cancelled, so LAMMPS' α equals the textbook α.
//!
//! The label viscosity is ν = αHc₀/8 (docs/model.md §2.2); the effective shear viscosity of this Π
//! is lower (measured by `peristalsis validate poiseuille`, docs/validation.md, "The effective
//! viscosity of the LAMMPS-compatible viscosity").
//!
//! References: J. J. Monaghan, Annu. Rev. Astron. Astrophys. 30 (1992) 543;
//! LAMMPS `src/SPH/pair_sph_taitwater.cpp`.

use super::{LanePairs, PairContext, Viscosity, ViscousPair};
use crate::lanes::Lanes;
use crate::SphError;
use serde::{Deserialize, Serialize};

/// LAMMPS-compatible Monaghan artificial viscosity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Monaghan {
    /// α, dimensionless. Default 1 (the paper); range [0, 10].
    pub alpha: f64,
}

impl Default for Monaghan {
    fn default() -> Self {
        Self { alpha: 1.0 }
    }
}

impl Monaghan {
    /// A Monaghan viscosity with coefficient `alpha`.
    pub fn new(alpha: f64) -> Result<Self, SphError> {
        let model = Self { alpha };
        model.validate()?;
        Ok(model)
    }
}

impl Viscosity for Monaghan {
    const ALONG_VELOCITY: bool = false;

    #[inline]
    fn pair<const D: usize>(&self, p: &PairContext<D>) -> ViscousPair {
        // Branch-free "approaching pairs only": min(vᵢⱼ·rᵢⱼ, 0) makes Π = 0 for receding
        // pairs; a branch on a sign that is random from pair to pair would mispredict half
        // the time in the hot loop.
        let h = p.support_radius;
        let mu = h * p.velocity_dot_separation.min(0.0) / (p.distance_squared + 0.01 * h * h);
        let radial = -self.alpha * (p.sound_speeds.0 + p.sound_speeds.1) * mu / (p.densities.0 + p.densities.1);
        ViscousPair { radial, along_velocity: 0.0 }
    }

    #[inline(always)]
    fn pair_lanes<L: Lanes, const D: usize>(&self, p: &LanePairs<L, D>) -> (L, L) {
        let h = p.support_radius;
        let mu = L::splat(h) * p.velocity_dot_separation.min(L::splat(0.0)) / (p.distance_squared + L::splat(0.01 * h * h));
        let radial = L::splat(-self.alpha * (p.sound_speed + p.sound_speed)) * mu / (p.densities.0 + p.densities.1);
        (radial, L::splat(0.0))
    }
    fn kinematic_viscosity(&self, _rest_density: f64, sound_speed: f64, support_radius: f64) -> f64 {
        self.alpha * support_radius * sound_speed / 8.0
    }

    fn name(&self) -> &'static str {
        "monaghan-lammps"
    }

    fn validate(&self) -> Result<(), SphError> {
        let alpha = self.alpha;
        if !(alpha.is_finite() && (0.0..=10.0).contains(&alpha)) {
            return Err(SphError::InvalidParameter { field: "alpha", value: alpha, reason: "must lie in [0, 10]".into() });
        }
        Ok(())
    }
}
