//! The stability guard: the fixed checkpoint at the end of every step that stops a run with
//! a [`StepError`] naming the step, the body and the particle, rather than letting it write
//! a runaway or non-finite state.

use crate::{StepError, StepStats, World};
use peristalsis_sph::finite::first_non_finite;
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::ParticleKind;
use serde::{Deserialize, Serialize};

/// The stability guard's thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardParameters {
    /// Largest tolerated |ρ/ρ₀ − 1| of any fluid particle. Default 5 — a runaway detector,
    /// not an accuracy bound: the paper's low-viscosity liquid (c₀ = 0.005 m/s, Mach 20) is a
    /// compressible gas whose density errors are of order one (docs/model.md §2.2; the measured
    /// figures in docs/coupling.md, "Guard defaults"); range (0, ∞).
    pub max_density_error: f64,
    /// Largest tolerated fraction of the luminal liquid outside the membrane. Default 0.15:
    /// the paper's scene leaks through the mesh where the section closes (docs/model.md §1.4;
    /// the measured leak in docs/coupling.md, "Guard defaults"), so the guard stops a wall that no longer holds its
    /// contents, not the first leak; range [0, 1].
    pub max_leak_fraction: f64,
    /// Largest tolerated speed of any liquid or membrane particle, m/s. Default 10: a
    /// runaway detector (the paper's scene moves the wall at up to ~0.4 m/s and the wave at
    /// ≤ 0.1 m/s, docs/model.md §1.4), which catches an exploding explicit spring network before
    /// its speeds overflow to infinity; range (0, ∞).
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    /// Whether a leaked fraction above `max_leak_fraction` stops the run. Default true (a
    /// wall meant to seal); false for the paper's model, whose wall leaks by design
    /// (docs/model.md §1.4, LAMMPS leaks the same way): the leak is then measured
    /// ([`StepStats::leaked_fraction`]) and reported, never a stop. Non-finite and runaway
    /// states stop a run either way.
    #[serde(default = "default_stop_on_leak")]
    pub stop_on_leak: bool,
}

fn default_stop_on_leak() -> bool {
    true
}

fn default_max_speed() -> f64 {
    10.0
}

impl Default for GuardParameters {
    fn default() -> Self {
        Self { max_density_error: 5.0, max_leak_fraction: 0.15, max_speed: default_max_speed(), stop_on_leak: default_stop_on_leak() }
    }
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// Checks the state after a step and measures it: non-finite and runaway states of
    /// either body, in sealed mode a crossing of the wall (the swept check's first, as
    /// [`StepError::Crossing`]), then the liquid's density error and (when it stops runs) the
    /// leak.
    pub(crate) fn guard(&mut self) -> Result<StepStats, StepError> {
        let step = self.steps();
        let limit = self.params.guard.max_speed;
        let m = &self.membrane;
        if let Some(bad) = first_non_finite(&m.positions, &m.velocities, &[]) {
            return Err(StepError::NonFinite { step, body: "membrane", particle: bad.particle, quantity: bad.quantity });
        }
        if let Some((particle, v)) = m.velocities.iter().enumerate().find(|(_, v)| v.norm() > limit) {
            return Err(StepError::Runaway { step, body: "membrane", particle, speed: v.norm(), limit });
        }
        // A runaway anywhere in the liquid is reported before a non-finite state (a NaN
        // speed is not above the limit, so the runaway search skips it).
        let f = &self.fluid;
        if let Some(particle) = f.velocities.iter().position(|v| v.norm() > limit) {
            return Err(StepError::Runaway { step, body: "fluid", particle, speed: f.velocities[particle].norm(), limit });
        }
        if let Some(bad) = first_non_finite(&f.positions, &f.velocities, &f.densities) {
            return Err(StepError::NonFinite { step, body: "fluid", particle: bad.particle, quantity: bad.quantity });
        }
        if self.params.crossing_guard.sealed {
            if let Some(surface) = self.wall_surface() {
                self.params.crossing_guard.check(&self.scratch.crossings, surface, step)?;
            }
        }
        let stats = self.observe();
        if stats.density_error_max > self.params.guard.max_density_error {
            let rho0 = self.sph.eos.rest_density;
            let particle = (0..self.fluid.len())
                .filter(|&i| self.fluid.kinds[i] == ParticleKind::Fluid)
                .max_by(|&a, &b| (self.fluid.densities[a] / rho0 - 1.0).abs().total_cmp(&(self.fluid.densities[b] / rho0 - 1.0).abs()))
                .unwrap_or(0);
            return Err(StepError::DensityError {
                step,
                particle,
                error: stats.density_error_max,
                limit: self.params.guard.max_density_error,
            });
        }
        if self.params.guard.stop_on_leak {
            let fraction = stats.leaked_fraction;
            if fraction > self.params.guard.max_leak_fraction {
                let particle = self.leaked_particles().first().copied().unwrap_or(0);
                return Err(StepError::Leak { step, leaked: stats.leaks, fraction, limit: self.params.guard.max_leak_fraction, particle });
            }
        }
        Ok(stats)
    }
}
