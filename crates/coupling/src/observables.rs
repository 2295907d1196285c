//! The observables of a coupled world (docs/model.md §3 and §1.4): the wave, the luminal
//! liquid's and the wall's axial motion, the receiving segment's strain, the springs'
//! tension, the liquid's density error, the leak and the closed rings.

use crate::World;
use peristalsis_lsm::LatticeShape;
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::ParticleKind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What one step measured (cheap observables, docs/model.md §3 and §1.4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepStats {
    /// Steps since the clock started (settling excluded).
    pub step: u64,
    /// Time since the clock started, s.
    pub time: f64,
    /// Wave speed, m/s.
    pub wave_speed: f64,
    /// Start of the propulsive segment, m.
    pub wave_position: f64,
    /// Axial centre-of-mass velocity of the luminal liquid, m/s.
    pub luminal_velocity: f64,
    /// Axial centre-of-mass velocity of the membrane, m/s.
    pub wall_velocity: f64,
    /// Luminal liquid relative to the wall, m/s.
    pub relative_velocity: f64,
    /// Unwrapped axial centre of mass of the luminal liquid, m.
    pub luminal_com: f64,
    /// Mean radial strain of the receiving segment against R.
    pub strain: f64,
    /// Mean radial strain of the receiving segment against the radius after settling.
    pub strain_settled: f64,
    /// Mean spring tension over the membrane, N.
    pub tension_mean: f64,
    /// Largest spring tension, N.
    pub tension_max: f64,
    /// max |ρ/ρ₀ − 1| over the liquid.
    pub density_error_max: f64,
    /// mean |ρ/ρ₀ − 1| over the liquid.
    pub density_error_mean: f64,
    /// Luminal particles outside the local deformed wall.
    pub leaks: usize,
    /// `leaks` over the luminal particle count (0 without luminal liquid).
    pub leaked_fraction: f64,
    /// Rings whose lumen is closed (cross-section below 10% of πR²; channel gap below 10%).
    pub closed_rings: usize,
    /// Whether the receiving segment holds a ring that is closed and was propulsive on an
    /// earlier pass of the wave (the wave has wrapped around onto its own wake).
    pub receiving_reached_closed: bool,
    /// Kinetic energy of liquid and membrane, J.
    pub kinetic_energy: f64,
    /// Liquid particles the step's swept check found crossing the wall's surface
    /// (docs/sealed-wall.md §1; computed where the check runs: a sealed world, or
    /// [`WorldParameters::count_crossings`](crate::WorldParameters::count_crossings); else 0).
    #[serde(default)]
    pub crossings: usize,
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// Unwrapped axial centre of mass of the wall, m.
    pub(crate) fn wall_com(&self) -> f64 {
        let m = &self.membrane;
        let total: f64 = m.masses.iter().sum();
        (0..m.len()).map(|p| m.masses[p] * m.domain.unwrap(&m.positions[p], &m.images[p])[0]).sum::<f64>() / total
    }

    /// Unwrapped axial centre of mass of the luminal liquid, m.
    pub fn luminal_com(&self) -> f64 {
        let domain = &self.sph.domain;
        let (mut mx, mut m) = (0.0, 0.0);
        for i in 0..self.fluid.len() {
            if self.observers.luminal[i] {
                mx += self.fluid.masses[i] * self.fluid.unwrapped_position(domain, i)[0];
                m += self.fluid.masses[i];
            }
        }
        if m > 0.0 {
            mx / m
        } else {
            0.0
        }
    }

    /// Fills `out` with the receiving segment's radial strains against R (ring order).
    pub fn receiving_strains(&self, out: &mut Vec<f64>) {
        let first = self.actuator.receiving_ring(&self.membrane);
        // The span is always valid: the actuator was validated against the ring count.
        let _ = self.membrane.radial_strains_into(first, self.actuator.section_rings, out);
    }

    /// Axial drift of the wall since the start (it recoils when not anchored), m.
    fn wall_drift(&self) -> f64 {
        self.wall_com() - self.observers.wall_origin
    }

    /// Luminal particles outside the local deformed wall: farther from the axis than the
    /// outermost particle of the rings at their axial position (corrected for the wall's
    /// drift) plus the contact cutoff (docs/model.md §1.4: liquid outside follows a collapsing wall inward,
    /// so r > R would count it wrongly).
    pub fn leaked_particles(&self) -> Vec<usize> {
        let mut envelope = Vec::new();
        self.wall_envelope(&mut envelope);
        let drift = self.wall_drift();
        (0..self.fluid.len()).into_par_iter().filter(|&i| self.observers.luminal[i] && self.outside_wall(&envelope, drift, i)).collect()
    }

    /// The wall's envelope per ring: its farthest particle from the axis (a folded ring's
    /// mean radius would flag liquid that is still inside the fold), m.
    fn wall_envelope(&self, out: &mut Vec<f64>) {
        let m = &self.membrane;
        let ppr = m.layout.particles_per_ring;
        out.clear();
        out.extend((0..m.layout.rings).map(|r| (r * ppr..(r + 1) * ppr).map(|p| m.radial_distance(p)).fold(0.0, f64::max)));
    }

    /// Whether fluid particle `i` lies outside the wall's `envelope` (of
    /// [`World::wall_envelope`]) plus the contact cutoff, with the wall drifted by `drift`.
    #[inline]
    fn outside_wall(&self, envelope: &[f64], drift: f64, i: usize) -> bool {
        let m = &self.membrane;
        let x = self.fluid.positions[i];
        // The two rings around the particle's (drift-corrected) axial position.
        let ring = m.ring_at_axial_position(x[0] - drift - 0.5 * m.layout.axial_pitch);
        let next = (ring + 1) % envelope.len();
        m.axis.distance(&x) > envelope[ring].max(envelope[next]) + self.params.contact.cutoff
    }

    fn closed(&self, ring: usize, radius: f64) -> bool {
        let m = &self.membrane;
        let ppr = m.layout.particles_per_ring;
        match m.layout.shape {
            LatticeShape::Channel => {
                let gap: f64 = (ring * ppr..(ring + 1) * ppr).map(|p| m.axis.distance(&m.positions[p])).sum();
                gap < 0.1 * 2.0 * radius
            }
            _ => {
                // Shoelace area of the ring's cross-section (the two coordinates across the axis).
                let point = |k: usize| {
                    let r = m.axis.radial_vector(&m.positions[ring * ppr + k % ppr]);
                    if D == 3 {
                        (r[1], r[D - 1])
                    } else {
                        (r[0], r[D - 1])
                    }
                };
                let mut area = 0.0;
                let mut a = point(0);
                for k in 0..ppr {
                    let b = point(k + 1);
                    area += a.0 * b.1 - b.0 * a.1;
                    a = b;
                }
                0.5 * area.abs() < 0.1 * std::f64::consts::PI * radius * radius
            }
        }
    }

    /// The observables of the current state.
    ///
    /// One pass over the liquid gathers every liquid observable (each sum in particle
    /// order, as separate passes would), and nothing is allocated.
    pub fn observe(&mut self) -> StepStats {
        let mut envelope = std::mem::take(&mut self.scratch.envelope);
        self.wall_envelope(&mut envelope);
        let drift = self.wall_drift();
        let rho0 = self.sph.eos.rest_density;
        let domain = self.sph.domain;
        let fluid = &self.fluid;
        let (mut mv, mut mx, mut m) = (0.0, 0.0, 0.0);
        let (mut emax, mut esum, mut count, mut fluid_ke, mut leaks) = (0.0f64, 0.0, 0usize, 0.0, 0usize);
        for i in 0..fluid.len() {
            if fluid.kinds[i] == ParticleKind::Fluid {
                let e = (fluid.densities[i] / rho0 - 1.0).abs();
                emax = emax.max(e);
                esum += e;
                count += 1;
                fluid_ke += 0.5 * fluid.masses[i] * fluid.velocities[i].norm_squared();
            }
            if self.observers.luminal[i] {
                mv += fluid.masses[i] * fluid.velocities[i][0];
                mx += fluid.masses[i] * fluid.unwrapped_position(&domain, i)[0];
                m += fluid.masses[i];
                if self.outside_wall(&envelope, drift, i) {
                    leaks += 1;
                }
            }
        }
        self.scratch.envelope = envelope;
        let luminal_velocity = if m > 0.0 { mv / m } else { 0.0 };
        let luminal_com = if m > 0.0 { mx / m } else { 0.0 };
        let density_error_mean = if count > 0 { esum / count as f64 } else { 0.0 };
        let wm: f64 = self.membrane.masses.iter().sum();
        let wall_velocity = (0..self.membrane.len()).map(|p| self.membrane.masses[p] * self.membrane.velocities[p][0]).sum::<f64>() / wm;
        let mut strains = std::mem::take(&mut self.scratch.strains);
        self.receiving_strains(&mut strains);
        let strain = strains.iter().sum::<f64>() / strains.len().max(1) as f64;
        let r0 = self.membrane.reference_radius;
        // ε against the settled radius: (r − R_s)/R_s = (1 + ε)R/R_s − 1.
        let strain_settled = (1.0 + strain) * r0 / self.observers.settled_radius - 1.0;
        self.scratch.strains = strains;
        let (mut tension_sum, mut tension_max) = (0.0, f64::NEG_INFINITY);
        self.springs.for_each_tension(&self.membrane, |t| {
            tension_sum += t;
            tension_max = tension_max.max(t);
        });
        let tension_mean = tension_sum / self.membrane.bonds.len().max(1) as f64;
        let closed_rings = (0..self.membrane.layout.rings).filter(|&r| self.closed(r, r0)).count();
        let first = self.actuator.receiving_ring(&self.membrane);
        let receiving_reached_closed = (0..self.actuator.section_rings).any(|k| {
            let r = (first + k) % self.membrane.layout.rings;
            self.observers.visited[r] && self.closed(r, r0)
        });
        let fluid_ke = self.fluid_mass_factor() * fluid_ke;
        let leaked_fraction = if self.observers.luminal_count > 0 { leaks as f64 / self.observers.luminal_count as f64 } else { 0.0 };
        StepStats {
            step: self.clock().steps,
            time: self.clock().time,
            wave_speed: self.actuator.wave_speed,
            wave_position: self.actuator.position,
            luminal_velocity,
            wall_velocity,
            relative_velocity: luminal_velocity - wall_velocity,
            luminal_com,
            strain,
            strain_settled,
            tension_mean,
            tension_max,
            density_error_max: emax,
            density_error_mean,
            leaks,
            leaked_fraction,
            closed_rings,
            receiving_reached_closed,
            kinetic_energy: fluid_ke + self.membrane.kinetic_energy(),
            crossings: self.scratch.crossings.len(),
        }
    }
}
