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
    // Chunks first, each with a branch-free scan (an OR of "not finite" over its values,
    // which vectorises), then the first particle of the first bad chunk: the same answer as
    // a search particle by particle, without a parallel task per particle.
    let n = positions.len();
    let chunk = |c: usize| c * CHECK_CHUNK..((c + 1) * CHECK_CHUNK).min(n);
    fn any_bad<'a>(values: impl IntoIterator<Item = &'a f64>) -> bool {
        values.into_iter().fold(false, |bad, v| bad | !v.is_finite())
    }
    let bad = |c: usize| {
        let r = chunk(c);
        let vectors = |x: &[Vector<D>]| any_bad(x[r.clone()].iter().flat_map(|v| v.iter()));
        densities.get(r.clone()).is_some_and(any_bad) || vectors(velocities) || vectors(positions)
    };
    let first = (0..n.div_ceil(CHECK_CHUNK)).into_par_iter().find_first(|&c| bad(c))?;
    let particle = chunk(first).find(|&i| quantity(i).is_some())?;
    quantity(particle).map(|quantity| NonFinite { particle, quantity })
}

/// Particles per task of [`first_non_finite`]'s scan.
const CHECK_CHUNK: usize = 2048;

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
