//! Particle storage: a struct of arrays.

use crate::SphError;
use peristalsis_core::{Domain, Vector};
use serde::{Deserialize, Serialize};

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParticleKind {
    /// Moves under the SPH forces.
    Fluid,
    /// Moves with its prescribed velocity (a wall or a moving lid); takes part in the
    /// density, pressure and viscous sums, and its density evolves like a fluid particle's
    /// (LAMMPS `fix sph/stationary`), which is what keeps fluid from passing through.
    Boundary,
}

/// SPH particles as a struct of arrays: index `i` of every array is particle `i`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles<const D: usize> {
    /// Positions (wrapped into the domain along periodic axes), m.
    pub positions: Vec<Vector<D>>,
    /// Velocities, m/s (prescribed for boundary particles).
    pub velocities: Vec<Vector<D>>,
    /// Densities, kg/m³.
    pub densities: Vec<f64>,
    /// Masses, kg.
    pub masses: Vec<f64>,
    /// Pressures from the equation of state (updated with every force evaluation), Pa.
    pub pressures: Vec<f64>,
    /// Fluid or boundary.
    pub kinds: Vec<ParticleKind>,
    /// Periodic image counters: how many box lengths each particle has crossed per axis.
    pub images: Vec<[i32; D]>,
}

impl<const D: usize> Particles<D> {
    /// No particles.
    pub fn new() -> Self {
        Self {
            positions: Vec::new(),
            velocities: Vec::new(),
            densities: Vec::new(),
            masses: Vec::new(),
            pressures: Vec::new(),
            kinds: Vec::new(),
            images: Vec::new(),
        }
    }

    /// Appends a particle and returns its index.
    pub fn push(&mut self, kind: ParticleKind, position: Vector<D>, velocity: Vector<D>, mass: f64, density: f64) -> usize {
        self.positions.push(position);
        self.velocities.push(velocity);
        self.densities.push(density);
        self.masses.push(mass);
        self.pressures.push(0.0);
        self.kinds.push(kind);
        self.images.push([0; D]);
        self.positions.len() - 1
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Number of fluid particles.
    pub fn fluid_count(&self) -> usize {
        self.kinds.iter().filter(|k| **k == ParticleKind::Fluid).count()
    }

    /// Checks that all arrays have the same length and that masses and densities are positive.
    pub fn validate(&self) -> Result<(), SphError> {
        let n = self.positions.len();
        let lens = [
            ("velocities", self.velocities.len()),
            ("densities", self.densities.len()),
            ("masses", self.masses.len()),
            ("pressures", self.pressures.len()),
            ("kinds", self.kinds.len()),
            ("images", self.images.len()),
        ];
        for (field, found) in lens {
            if found != n {
                return Err(SphError::LengthMismatch { field, found, expected: n });
            }
        }
        // In parallel (this runs at every step): find the first offending particle, then
        // build the error serially.
        use rayon::prelude::*;
        let bad = (0..n).into_par_iter().find_first(|&i| {
            !(self.positions[i].iter().all(|c| c.is_finite())
                && self.velocities[i].iter().all(|c| c.is_finite())
                && self.masses[i].is_finite()
                && self.masses[i] > 0.0
                && self.densities[i].is_finite()
                && self.densities[i] > 0.0)
        });
        let Some(i) = bad else { return Ok(()) };
        let (x, v) = (&self.positions[i], &self.velocities[i]);
        {
            if let Some(c) = x.iter().find(|c| !c.is_finite()) {
                return Err(SphError::InvalidParameter {
                    field: "positions",
                    value: *c,
                    reason: format!("particle {i}: position must be finite (m)"),
                });
            }
            if let Some(c) = v.iter().find(|c| !c.is_finite()) {
                return Err(SphError::InvalidParameter {
                    field: "velocities",
                    value: *c,
                    reason: format!("particle {i}: velocity must be finite (m/s)"),
                });
            }
        }
        for (i, (&m, &rho)) in self.masses.iter().zip(&self.densities).enumerate() {
            if !(m.is_finite() && m > 0.0) {
                return Err(SphError::InvalidParameter {
                    field: "masses",
                    value: m,
                    reason: format!("particle {i}: mass must be positive (kg)"),
                });
            }
            if !(rho.is_finite() && rho > 0.0) {
                return Err(SphError::InvalidParameter {
                    field: "densities",
                    value: rho,
                    reason: format!("particle {i}: density must be positive (kg/m³)"),
                });
            }
        }
        Ok(())
    }

    /// Total linear momentum of the fluid particles, kg·m/s.
    pub fn fluid_momentum(&self) -> Vector<D> {
        let mut p = Vector::<D>::zeros();
        for i in 0..self.len() {
            if self.kinds[i] == ParticleKind::Fluid {
                p += self.velocities[i] * self.masses[i];
            }
        }
        p
    }

    /// Kinetic energy of the fluid particles, J.
    pub fn fluid_kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&i| self.kinds[i] == ParticleKind::Fluid)
            .map(|i| 0.5 * self.masses[i] * self.velocities[i].norm_squared())
            .sum()
    }

    /// Unwrapped position of particle `i` (undoing periodic wraps), m.
    pub fn unwrapped_position(&self, domain: &Domain<D>, i: usize) -> Vector<D> {
        domain.unwrap(&self.positions[i], &self.images[i])
    }
}

/// Fills a box `[lower, upper)` with a lattice of pitch `spacing` (first site at
/// `lower + spacing/2` on every axis), returning the site positions in row-major order
/// (last axis fastest).
pub fn lattice<const D: usize>(lower: Vector<D>, upper: Vector<D>, spacing: f64) -> Vec<Vector<D>> {
    let mut counts = [0usize; D];
    for a in 0..D {
        counts[a] = (((upper[a] - lower[a]) / spacing) + 1e-9).floor().max(0.0) as usize;
    }
    let total: usize = counts.iter().product();
    let mut out = Vec::with_capacity(total);
    for flat in 0..total {
        let mut rem = flat;
        let mut x = Vector::<D>::zeros();
        for a in (0..D).rev() {
            let c = rem % counts[a];
            rem /= counts[a];
            x[a] = lower[a] + (c as f64 + 0.5) * spacing;
        }
        out.push(x);
    }
    out
}
