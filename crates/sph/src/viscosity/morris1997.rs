//! Laminar viscosity of Morris, Fox & Zhu (1997).
//!
//! dvᵢ/dt += Σⱼ mⱼ (μᵢ + μⱼ) (rᵢⱼ·∇ᵢWᵢⱼ) / [ρᵢρⱼ(rᵢⱼ² + η²)] vᵢⱼ,
//! and with ∇ᵢWᵢⱼ = F rᵢⱼ: K = (μᵢ + μⱼ) rᵢⱼ² F / [ρᵢρⱼ(rᵢⱼ² + η²)]
//! (F < 0, so relative motion is damped).
//!
//! η only guards the division for kernels given as ∇W; our kernels give F = W'/r in closed
//! form, finite at r = 0, so η = 0 is safe and is the default (it is also what LAMMPS
//! `sph/taitwater/morris` computes). Morris et al. used η = 0.1h with h their smoothing
//! length (a third of the support); docs/model.md §2.3 writes 0.01h² with h the *support*, which
//! lowers the viscosity of nearest neighbours at support = 3 spacings (the Poiseuille error it
//! causes is measured in docs/decisions.md, "Morris viscosity without the regulariser"). Set [`Morris1997::regularisation`] to
//! reproduce either.
//!
//! Reference: J. P. Morris, P. J. Fox & Y. Zhu, J. Comput. Phys. 136 (1997) 214, eq. (8).

use super::{LanePairs, PairContext, Viscosity, ViscousPair};
use crate::lanes::Lanes;
use crate::SphError;
use serde::{Deserialize, Serialize};

/// Morris 1997 laminar viscosity with one dynamic viscosity for all particles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Morris1997 {
    /// Dynamic viscosity μ, Pa·s. Default 1e-3 (water); range [0, 1e3].
    pub dynamic_viscosity: f64,
    /// η/H, the regularisation length as a fraction of the support radius H. Default 0;
    /// range [0, 1]. (Model-spec 2.3's 0.01H² is η/H = 0.1.)
    #[serde(default)]
    pub regularisation: f64,
}

impl Default for Morris1997 {
    fn default() -> Self {
        Self { dynamic_viscosity: 1e-3, regularisation: 0.0 }
    }
}

impl Morris1997 {
    /// A Morris viscosity of dynamic viscosity `dynamic_viscosity` (Pa·s).
    pub fn new(dynamic_viscosity: f64) -> Result<Self, SphError> {
        let model = Self { dynamic_viscosity, regularisation: 0.0 };
        model.validate()?;
        Ok(model)
    }
}

impl Viscosity for Morris1997 {
    const RADIAL: bool = false;

    #[inline]
    fn pair<const D: usize>(&self, p: &PairContext<D>) -> ViscousPair {
        let eta = self.regularisation * p.support_radius;
        let along_velocity = 2.0 * self.dynamic_viscosity * p.distance_squared * p.kernel_factor
            / (p.densities.0 * p.densities.1 * (p.distance_squared + eta * eta));
        ViscousPair { radial: 0.0, along_velocity }
    }

    #[inline(always)]
    fn pair_lanes<L: Lanes, const D: usize>(&self, p: &LanePairs<L, D>) -> (L, L) {
        let eta = self.regularisation * p.support_radius;
        let along = L::splat(2.0 * self.dynamic_viscosity) * p.distance_squared * p.kernel_factor
            / (p.densities.0 * p.densities.1 * (p.distance_squared + L::splat(eta * eta)));
        (L::splat(0.0), along)
    }
    fn kinematic_viscosity(&self, rest_density: f64, _sound_speed: f64, _support_radius: f64) -> f64 {
        self.dynamic_viscosity / rest_density
    }

    fn name(&self) -> &'static str {
        "morris1997"
    }

    fn validate(&self) -> Result<(), SphError> {
        let mu = self.dynamic_viscosity;
        if !(mu.is_finite() && (0.0..=1e3).contains(&mu)) {
            return Err(SphError::InvalidParameter { field: "dynamic_viscosity", value: mu, reason: "must lie in [0, 1000] Pa·s".into() });
        }
        let eta = self.regularisation;
        if !(eta.is_finite() && (0.0..=1.0).contains(&eta)) {
            return Err(SphError::InvalidParameter { field: "regularisation", value: eta, reason: "must lie in [0, 1]".into() });
        }
        Ok(())
    }
}
