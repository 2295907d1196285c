//! The velocity-Verlet step of LAMMPS `fix sph` (see the module docs of the solver) and the
//! checks and statistics after it.

use super::{DensityMethod, Solver, StepStats};
use crate::kernel::Kernel;
use crate::particles::{ParticleKind, Particles};
use crate::viscosity::Viscosity;
use crate::SphError;
use peristalsis_core::Vector;
use rayon::prelude::*;

impl<const D: usize, K: Kernel, V: Viscosity> Solver<D, K, V> {
    /// First half of the velocity-Verlet step: half kick, density half step, drift.
    pub fn initial_integrate(&mut self, particles: &mut Particles<D>, dt: f64) -> Result<(), SphError> {
        if !self.forces_current {
            self.compute_forces(particles)?;
        }
        let half = 0.5 * dt;
        let domain = self.domain;
        // Fluid summation integrates the boundary particles' densities (the fluid's rates are 0).
        let continuity = self.density_method != DensityMethod::Summation;
        self.velocity_estimates.resize(particles.len(), Vector::<D>::zeros());
        let acc = &self.accelerations;
        let drho = &self.density_rates;
        let kinds = &particles.kinds;
        particles
            .positions
            .par_iter_mut()
            .zip(particles.velocities.par_iter_mut())
            .zip(particles.densities.par_iter_mut())
            .zip(particles.images.par_iter_mut())
            .zip(self.velocity_estimates.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((((x, v), rho), image), vest))| {
                if continuity {
                    *rho += half * drho[i];
                }
                if kinds[i] == ParticleKind::Fluid {
                    *vest = *v + acc[i] * dt;
                    *v += acc[i] * half;
                } else {
                    *vest = *v;
                }
                *x += *v * dt;
                domain.wrap(x, image);
            });
        self.forces_current = false;
        Ok(())
    }

    /// Second half of the step: half kick and density half step with the new forces.
    pub fn final_integrate(&mut self, particles: &mut Particles<D>, dt: f64) {
        let half = 0.5 * dt;
        let continuity = self.density_method != DensityMethod::Summation;
        let acc = &self.accelerations;
        let drho = &self.density_rates;
        let kinds = &particles.kinds;
        particles.velocities.par_iter_mut().zip(particles.densities.par_iter_mut()).enumerate().for_each(|(i, (v, rho))| {
            if kinds[i] == ParticleKind::Fluid {
                *v += acc[i] * half;
            }
            if continuity {
                *rho += half * drho[i];
            }
        });
    }

    /// Advances the particles by one velocity-Verlet step of `dt` seconds.
    ///
    /// Fails with [`SphError::NonFinite`] (naming the step and the particle) as soon as a
    /// position, velocity or density is not finite: the state is then not trustworthy.
    pub fn step(&mut self, particles: &mut Particles<D>, dt: f64) -> Result<StepStats, SphError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SphError::InvalidParameter { field: "time_step", value: dt, reason: "must be positive and finite (s)".into() });
        }
        self.rebuilt = false;
        particles.validate()?;
        self.initial_integrate(particles, dt)?;
        self.compute_forces_extrapolated(particles)?;
        self.final_integrate(particles, dt);
        self.step += 1;
        self.time += dt;
        self.check_finite(particles)?;
        Ok(self.stats(particles))
    }

    fn check_finite(&self, particles: &Particles<D>) -> Result<(), SphError> {
        let bad = crate::finite::first_non_finite(&particles.positions, &particles.velocities, &particles.densities);
        if let Some(i) = (0..particles.len()).into_par_iter().find_first(|&i| particles.densities[i] <= 0.0).filter(|_| bad.is_none()) {
            return Err(SphError::NonPositiveDensity { step: self.step, particle: i, density: particles.densities[i] });
        }
        if let Some(bad) = bad {
            return Err(SphError::NonFinite { step: self.step, particle: bad.particle, quantity: bad.quantity });
        }
        Ok(())
    }

    /// Density-error and speed statistics of the current state.
    pub fn stats(&self, particles: &Particles<D>) -> StepStats {
        let rho0 = self.eos.rest_density;
        let (mut emax, mut esum, mut vmax, mut count) = (0.0f64, 0.0, 0.0f64, 0usize);
        for i in 0..particles.len() {
            if particles.kinds[i] == ParticleKind::Fluid {
                let e = (particles.densities[i] / rho0 - 1.0).abs();
                emax = emax.max(e);
                esum += e;
                vmax = vmax.max(particles.velocities[i].norm());
                count += 1;
            }
        }
        StepStats {
            step: self.step,
            time: self.time,
            density_error_max: emax,
            density_error_mean: if count > 0 { esum / count as f64 } else { 0.0 },
            max_speed: vmax,
            rebuilt_neighbours: self.rebuilt,
        }
    }
}
