//! The one finiteness check of the workspace's particle states.
//!
//! Every integrator (the SPH [`Solver`](crate::Solver), the coupled world's guard, the
//! prescribed-wall pumping validation) stops at a fixed checkpoint once a position, velocity
//! or density is NaN or infinite, and names the first such particle: the state is then not
//! trustworthy, and writing it out would spread garbage.

use peristalsis_core::Vector;
use rayon::prelude::*;

/// The first particle with a non-finite value, and which value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NonFinite {
    /// Particle index.
    pub particle: usize,
    /// `"density"`, `"velocity"` or `"position"`: the first non-finite of them, checked in
    /// that order.
    pub quantity: &'static str,
}

/// The lowest index i whose density, velocity or position is not finite, or `None`.
///
/// `densities` may be empty (a membrane has none); otherwise it has one entry per particle,
/// as `positions` and `velocities` do. The search runs on the rayon pool but its answer is
/// the lowest such index, the same on any number of threads.
pub fn first_non_finite<const D: usize>(positions: &[Vector<D>], velocities: &[Vector<D>], densities: &[f64]) -> Option<NonFinite> {
    let finite = |x: &Vector<D>| x.iter().all(|c| c.is_finite());
    let quantity = |i: usize| {
        if densities.get(i).is_some_and(|rho| !rho.is_finite()) {
            Some("density")
        } else if !finite(&velocities[i]) {
            Some("velocity")
        } else if !finite(&positions[i]) {
            Some("position")
        } else {
            None
        }
    };
    let particle = (0..positions.len()).into_par_iter().find_first(|&i| quantity(i).is_some())?;
    quantity(particle).map(|quantity| NonFinite { particle, quantity })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_first_particle_and_its_first_bad_value() {
        let x = vec![Vector::<2>::zeros(); 4];
        let mut v = x.clone();
        let mut rho = vec![1.0; 4];
        assert_eq!(first_non_finite(&x, &v, &rho), None);
        v[2][1] = f64::NAN;
        rho[3] = f64::INFINITY;
        assert_eq!(first_non_finite(&x, &v, &rho), Some(NonFinite { particle: 2, quantity: "velocity" }));
        rho[2] = f64::NAN;
        assert_eq!(first_non_finite(&x, &v, &rho), Some(NonFinite { particle: 2, quantity: "density" }));
        assert_eq!(first_non_finite(&x, &v, &[]), Some(NonFinite { particle: 2, quantity: "velocity" }));
    }
}
