//! The explicit stability limits of a coupled world (docs/model.md §6) and the time-step
//! check against them.

use crate::{CouplingError, World};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use serde::{Deserialize, Serialize};

/// The explicit stability limits of a coupled world (docs/model.md §6), s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityLimits {
    /// Acoustic CFL limit of the liquid.
    pub cfl: f64,
    /// Viscous diffusion limit.
    pub viscous: f64,
    /// Body-force limit.
    pub body_force: f64,
    /// Spring network: 2/ω_max (Gershgorin bound of the network, with the contact and
    /// anchor stiffness added to each particle).
    pub springs: f64,
    /// Contact: 2/√(k_c/m) with k_c = Aπ²/r_c² and the lightest fluid particle.
    pub contact: f64,
    /// Sealed wall ([`WorldParameters::surface`](crate::WorldParameters::surface)): the wall
    /// force's limit `WallForceLaw::time_step_limit(m, v_ref)` (docs/sealed-wall.md §1, "Time
    /// step": the stiffness where a particle of the lightest liquid mass arriving at the
    /// reference speed turns; 2.08e-3 s for the paper scene). ∞ without a surface.
    #[serde(default = "unlimited")]
    pub wall_force: f64,
}

fn unlimited() -> f64 {
    f64::INFINITY
}

impl StabilityLimits {
    /// The binding limit and its value.
    pub fn binding(&self) -> (&'static str, f64) {
        let all = [
            ("CFL", self.cfl),
            ("viscous", self.viscous),
            ("body force", self.body_force),
            ("spring", self.springs),
            ("contact", self.contact),
            ("wall force", self.wall_force),
        ];
        all.into_iter().fold(("CFL", f64::INFINITY), |best, x| if x.1 < best.1 { x } else { best })
    }
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// The explicit stability limits at the current state.
    pub fn stability_limits(&self) -> StabilityLimits {
        let sph = self.sph.time_step_limits(&self.fluid);
        // Per-particle stiffness of the springs (Gershgorin) plus contact and anchor.
        let contact_k = self.params.contact.max_stiffness();
        let repulsion_k = self.params.membrane_repulsion.map_or(0.0, |c| c.max_stiffness());
        let w_springs = self.springs.max_angular_frequency(&self.membrane);
        let m_min = self.membrane.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        // The lumen support's shape stiffness κ joins the bound (docs/sealed-wall.md §4).
        let lumen_k = self.params.lumen.as_ref().map_or(0.0, |_| self.lumen_shape_stiffness());
        let extra = (contact_k + repulsion_k + self.params.anchor_stiffness + lumen_k) / m_min;
        let w = (w_springs * w_springs + extra).sqrt();
        let fluid_mass = self.fluid_mass_factor() * self.fluid.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        StabilityLimits {
            cfl: sph.cfl,
            viscous: sph.viscous,
            body_force: sph.body_force,
            springs: if w > 0.0 { 2.0 / w } else { f64::INFINITY },
            contact: 2.0 / (contact_k / fluid_mass).sqrt(),
            wall_force: self.sealed_contact().map_or(f64::INFINITY, |s| {
                s.contact.law.time_step_limit(fluid_mass, self.params.surface.map_or(0.0, |p| p.reference_speed))
            }),
        }
    }

    /// Errors if the time step is past the binding limit, unless overridden.
    pub fn check_time_step(&self) -> Result<(), CouplingError> {
        let (binding, limit) = self.stability_limits().binding();
        if self.params.time_step > limit && !self.params.allow_unstable_time_step {
            return Err(CouplingError::UnstableTimeStep { time_step: self.params.time_step, binding, limit });
        }
        Ok(())
    }
}
