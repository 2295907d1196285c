//! Per-particle passes of a force evaluation around the pair pass: summation densities,
//! pressures from the equation of state, and mirrored wall velocities.

use super::{DensityMethod, Solver, WallVelocity};
use crate::kernel::Kernel;
use crate::particles::{ParticleKind, Particles};
use crate::viscosity::Viscosity;
use peristalsis_core::Vector;
use rayon::prelude::*;

impl<const D: usize, K: Kernel, V: Viscosity> Solver<D, K, V> {
    /// Summation densities ρᵢ = Σⱼ mⱼWᵢⱼ + mᵢW(0) (all particles, or the fluid only), when
    /// the density method sums.
    pub(super) fn sum_densities(&mut self, particles: &mut Particles<D>) {
        let n = particles.len();
        let kernel = &self.kernel;
        let neighbours = &self.neighbours;
        let domain = self.domain;
        if !matches!(self.density_method, DensityMethod::Summation | DensityMethod::FluidSummation) {
            return;
        }
        let fluid_only = self.density_method == DensityMethod::FluidSummation;
        let kinds = &particles.kinds;
        let positions = &particles.positions;
        let masses = &particles.masses;
        // Pairs and sums by rank (the list's cell order); `order` maps a rank to its particle.
        let order = neighbours.order();
        let ranks = neighbours.ranks();
        let mut sums = vec![0.0; n];
        let mut buffer = std::mem::take(&mut self.pair_weights);
        neighbours.symmetric_sum(
            &mut sums,
            &mut buffer,
            |k, l| kernel.value(domain.minimum_image(positions[order[k] as usize] - positions[order[l] as usize]).norm()),
            |w, l| masses[order[l] as usize] * w,
            |w, k| masses[order[k] as usize] * w,
        );
        self.pair_weights = buffer;
        for (i, rho) in particles.densities.iter_mut().enumerate() {
            if !fluid_only || kinds[i] == ParticleKind::Fluid {
                *rho = sums[ranks[i] as usize] + masses[i] * kernel.value(0.0);
            }
        }
    }

    /// Per-particle pressure and P/ρ² once, not once per pair.
    pub(super) fn update_pressures(&mut self, particles: &mut Particles<D>) {
        let eos = self.eos;
        particles.pressures.par_iter_mut().zip(self.scratch.par_iter_mut()).zip(particles.densities.par_iter()).for_each(
            |((p, s), &rho)| {
                *p = eos.pressure(rho);
                *s = (*p / (rho * rho), eos.sound_speed);
            },
        );
    }

    /// Adami et al. (2012) boundary velocities mirrored from the fluid around each boundary
    /// particle, when that wall model is on and there are boundary particles; returns
    /// whether it was.
    pub(super) fn mirror_wall_velocities(&mut self, particles: &Particles<D>) -> bool {
        let n = particles.len();
        let h = self.kernel.support_radius();
        let h2 = h * h;
        let kernel = &self.kernel;
        let neighbours = &self.neighbours;
        let domain = self.domain;
        let mirror = self.wall_velocity == WallVelocity::Adami2012 && particles.kinds.contains(&ParticleKind::Boundary);
        if mirror {
            let positions = &particles.positions;
            let kinds = &particles.kinds;
            let vest = &self.velocity_estimates;
            self.viscous_velocities.resize(n, Vector::<D>::zeros());
            self.viscous_velocities.par_iter_mut().enumerate().for_each(|(b, out)| {
                if kinds[b] == ParticleKind::Fluid {
                    *out = vest[b];
                    return;
                }
                let xb = positions[b];
                let (mut num, mut den) = (Vector::<D>::zeros(), 0.0);
                neighbours.for_each_neighbour(b, |f| {
                    if kinds[f] == ParticleKind::Fluid {
                        let r2 = domain.minimum_image(xb - positions[f]).norm_squared();
                        if r2 < h2 {
                            let w = kernel.value(r2.sqrt());
                            num += vest[f] * w;
                            den += w;
                        }
                    }
                });
                // No fluid in reach: nothing to mirror, the wall velocity itself is exact.
                *out = if den > 0.0 { vest[b] * 2.0 - num / den } else { vest[b] };
            });
        }
        mirror
    }
}
