//! Spring laws: the scalar tension of one bond as a function of its length.
//!
//! A [`SpringLaw`] maps a bond length `r` and rest length `r0` to a tension `T(r)` (N, positive
//! when stretched, i.e. pulling the two ends together), its energy and its tangent stiffness
//! `dT/dr` (for the implicit integrator's Jacobian). The network turns the tension into the
//! pair force `F_i = T(r) (x_j − x_i)/r`, `F_j = −F_i`.

use serde::{Deserialize, Serialize};

use crate::error::{positive, LsmError};

/// The scalar force law of one bond.
///
/// Implementations must be even in the sense that only the length matters (so forces are
/// central, rotate with the lattice and conserve momentum) and must give `tension(r0, r0) = 0`.
pub trait SpringLaw: Send + Sync + std::fmt::Debug {
    /// Tension T(r), N; positive when stretched (`length > rest_length`).
    fn tension(&self, length: f64, rest_length: f64) -> f64;

    /// Stored energy E(r) with E(r0) = 0, J; `tension = dE/dr`.
    fn energy(&self, length: f64, rest_length: f64) -> f64;

    /// Tangent stiffness dT/dr at `length`, N/m (used to linearise the forces).
    fn tangent_stiffness(&self, length: f64, rest_length: f64) -> f64;

    /// An upper bound of the stiffness over the lengths the bond visits, N/m: sets the
    /// explicit stability limit `dt < 2/ω_max`.
    fn stiffness_bound(&self, rest_length: f64) -> f64;
}

/// Linear (Hookean) spring: `T = stiffness·(r − rest_length)`, `E = ½·stiffness·(r − rest_length)²`.
///
/// Convention (docs/model.md §1.2): the paper's Table 1 writes `F = k(r − r0)` with k = 0.5 N/m;
/// LAMMPS `bond_style harmonic` writes `E = K(r − r0)²`, so a LAMMPS `K` equals `stiffness/2`
/// (the paper's k = 0.5 N/m is LAMMPS `K = 0.25`; a LAMMPS `K = 0.5` is stiffness 1.0 N/m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Hookean {
    /// Spring constant k, N/m. Default 0.5 (paper Table 1). Valid: positive and finite.
    pub stiffness: f64,
}

impl Default for Hookean {
    fn default() -> Self {
        Self { stiffness: peristalsis_core::paper::SPRING_CONSTANT }
    }
}

impl Hookean {
    /// A Hookean spring of the given stiffness (N/m), validated.
    pub fn new(stiffness: f64) -> Result<Self, LsmError> {
        let law = Self { stiffness };
        law.validate()?;
        Ok(law)
    }

    /// The spring built from a LAMMPS `bond_style harmonic` coefficient `K` (J/m²): `k = 2K`.
    pub fn from_lammps_harmonic(k_lammps: f64) -> Result<Self, LsmError> {
        Self::new(2.0 * k_lammps)
    }

    /// Checks the stiffness range.
    pub fn validate(&self) -> Result<(), LsmError> {
        positive("stiffness", self.stiffness)
    }
}

impl SpringLaw for Hookean {
    #[inline]
    fn tension(&self, length: f64, rest_length: f64) -> f64 {
        self.stiffness * (length - rest_length)
    }

    #[inline]
    fn energy(&self, length: f64, rest_length: f64) -> f64 {
        let e = length - rest_length;
        0.5 * self.stiffness * e * e
    }

    #[inline]
    fn tangent_stiffness(&self, _length: f64, _rest_length: f64) -> f64 {
        self.stiffness
    }

    fn stiffness_bound(&self, _rest_length: f64) -> f64 {
        self.stiffness
    }
}
