//! The axial anchor: the mesentery holding the gut in place (docs/model.md §1.4, "the wall
//! is not anchored": an option, off in the paper).
//!
//! A spring of stiffness k ties each membrane particle's unwrapped axial position x to its
//! initial one x⁰: aₓ = −k(x − x⁰)/m. Transverse motion is free.

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_lsm::Membrane;

/// Axial springs from each membrane particle to its initial axial position.
#[derive(Debug, Clone, Copy)]
pub struct AxialAnchor<'a> {
    /// Stiffness k, N/m; range [0, ∞) (0 is off).
    pub stiffness: f64,
    /// Unwrapped initial axial position x⁰ of each membrane particle, m.
    pub origin: &'a [f64],
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for AxialAnchor<'_> {
    fn name(&self) -> &str {
        "axial-anchor"
    }

    /// k: each particle's axial spring.
    fn max_stiffness(&self, _membrane: &Membrane<D>) -> f64 {
        self.stiffness
    }

    fn add_accelerations(&self, m: &Membrane<D>, acc: &mut [Vector<D>]) {
        let k = self.stiffness;
        for p in 0..m.len() {
            let x = m.domain.unwrap(&m.positions[p], &m.images[p])[0];
            acc[p][0] -= k * (x - self.origin[p]) / m.masses[p];
        }
    }
}
