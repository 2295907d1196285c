//! Shared vocabulary of the peristalsis workspace.
//!
//! Every physics crate (`peristalsis-sph`, `peristalsis-lsm`, `peristalsis-coupling`) speaks in
//! the same few types so that they compose without glue:
//!
//! * [`Vector<D>`]: a point or vector in `D` = 2 or 3 dimensions, SI units, `f64`.
//! * [`Domain<D>`]: the simulation box, optionally periodic along any axis, with the
//!   minimum-image convention
//!   `r_ij = x_i − x_j − L·round((x_i − x_j)/L)` along periodic axes.
//! * [`ForceTerm`]: the one contract of every interaction: a force term **adds** its
//!   accelerations (m/s²) into an array, one entry per particle of the state it reads.
//!   A new interaction is a new `impl`, never an edit of a step loop.
//!
//! ```
//! use peristalsis_core::{Domain, Vector};
//! let domain = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::new(1.0, 1.0), [true, false]).unwrap();
//! let d = domain.minimum_image(Vector::<2>::new(0.9, 0.5));
//! assert!((d.x + 0.1).abs() < 1e-12 && (d.y - 0.5).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

pub mod io;
pub mod paper;
pub mod table;

/// A vector in `D` dimensions (metres, metres per second, ... as the field says).
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;

/// Why a [`Domain`] could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// Only 2D and 3D are supported.
    #[error("dimension {0} is not supported (only 2 and 3)")]
    UnsupportedDimension(usize),
    /// An upper bound is not above the lower bound, or is not finite.
    #[error("domain axis {axis}: upper bound {upper} m must be finite and above lower bound {lower} m")]
    InvalidExtent {
        /// Axis index (0 = x).
        axis: usize,
        /// Lower bound, m.
        lower: f64,
        /// Upper bound, m.
        upper: f64,
    },
}

/// Returns an error unless `D` is 2 or 3.
pub fn check_dimension<const D: usize>() -> Result<(), DomainError> {
    if D == 2 || D == 3 {
        Ok(())
    } else {
        Err(DomainError::UnsupportedDimension(D))
    }
}

/// An axis-aligned simulation box `[lower, upper)`, periodic along the flagged axes.
///
/// Along a non-periodic axis the bounds are informative only (particles may leave them);
/// along a periodic axis positions are wrapped into `[lower, upper)` and the image counter
/// records how many times a particle crossed, so unwrapped displacements stay available.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain<const D: usize> {
    /// Lower corner, m.
    pub lower: Vector<D>,
    /// Upper corner, m.
    pub upper: Vector<D>,
    /// Which axes are periodic.
    pub periodic: [bool; D],
}

impl<const D: usize> Domain<D> {
    /// A box from its corners; every extent must be positive and finite.
    pub fn new(lower: Vector<D>, upper: Vector<D>, periodic: [bool; D]) -> Result<Self, DomainError> {
        check_dimension::<D>()?;
        for axis in 0..D {
            let (lo, hi) = (lower[axis], upper[axis]);
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(DomainError::InvalidExtent { axis, lower: lo, upper: hi });
            }
        }
        Ok(Self { lower, upper, periodic })
    }

    /// Edge lengths of the box, m.
    pub fn lengths(&self) -> Vector<D> {
        self.upper - self.lower
    }

    /// Applies the minimum-image convention to a separation vector along periodic axes.
    #[inline]
    pub fn minimum_image(&self, mut d: Vector<D>) -> Vector<D> {
        for axis in 0..D {
            if self.periodic[axis] {
                let l = self.upper[axis] - self.lower[axis];
                // Separations of wrapped positions are within (-L, L): one correction
                // suffices. Written without branches: it runs for every pair, and which
                // pairs straddle the boundary is data-dependent.
                let x = d[axis];
                d[axis] = x - l * f64::from(u8::from(x > 0.5 * l)) + l * f64::from(u8::from(x < -0.5 * l));
            }
        }
        d
    }

    /// Wraps a position into the box along periodic axes and counts the crossings.
    #[inline]
    pub fn wrap(&self, x: &mut Vector<D>, image: &mut [i32; D]) {
        for axis in 0..D {
            if self.periodic[axis] && x[axis].is_finite() {
                let l = self.upper[axis] - self.lower[axis];
                if x[axis] >= self.upper[axis] || x[axis] < self.lower[axis] {
                    // One floor, not a loop: a runaway particle must not hang the run (a
                    // non-finite coordinate is left for the caller's finiteness check).
                    let mut n = ((x[axis] - self.lower[axis]) / l).floor();
                    x[axis] -= n * l;
                    // Rounding can land exactly on the upper bound (a coordinate a hair below
                    // the lower one: x + l rounds to the upper bound); one more box length
                    // back, and one more crossing counted, so the unwrapped position stays.
                    if x[axis] >= self.upper[axis] {
                        x[axis] -= l;
                        n += 1.0;
                    }
                    image[axis] = image[axis].saturating_add(n as i32);
                }
            }
        }
    }

    /// The unwrapped position of a wrapped position with its image counter.
    #[inline]
    pub fn unwrap(&self, x: &Vector<D>, image: &[i32; D]) -> Vector<D> {
        let mut u = *x;
        let l = self.lengths();
        for axis in 0..D {
            u[axis] += f64::from(image[axis]) * l[axis];
        }
        u
    }
}

/// The one contract of every interaction in the workspace.
///
/// A force term reads a state `S` (SPH particles, a membrane, a coupled world) and **adds**
/// the accelerations it causes, in m/s², into `accelerations` (one entry per particle, same
/// order as the state). It must not overwrite or clear the array: the integrator clears it
/// once per step and every term adds in turn, so terms compose by summation.
///
/// Terms are `Send + Sync` and take `&self`: they hold parameters, not per-step scratch, so
/// many worlds can share one term on different threads.
pub trait ForceTerm<const D: usize, S: ?Sized>: Send + Sync {
    /// A short name for diagnostics and the docs (e.g. `"gravity"`, `"hookean-springs"`).
    fn name(&self) -> &str;

    /// Adds this term's accelerations (m/s²) into `accelerations`.
    fn add_accelerations(&self, state: &S, accelerations: &mut [Vector<D>]);

    /// The largest stiffness this term gives any one particle of `state`, N/m: a bound on
    /// `k_i = ‖∂F_i/∂x_i‖`, the restoring force F_i per metre when particle i alone moves
    /// (a spring or an anchor of stiffness k: k; a pair force of largest slope |dF/dr| = s:
    /// s; summed over the pairs one particle can be in at once where they add).
    ///
    /// The world's time-step check sums these over every term acting on a body and bounds
    /// the step by the harmonic limit `dt < 2/ω`, `ω² = Σ_terms k / m_min` (m_min the body's
    /// lightest particle; docs/model.md §6). The default, 0, is right for a force that does
    /// not depend on positions (a constant push, a body force); a term whose force does must
    /// report it, or a stiff term passes the time-step check unseen.
    fn max_stiffness(&self, state: &S) -> f64 {
        let _ = state;
        0.0
    }
}

/// The outcome of one validation case (an analytic or published reference against a run).
///
/// Every crate's validation functions return this, and the `peristalsis validate` command
/// prints it (one JSON object per case with `--json`), so all cases share one contract.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationReport {
    /// Case name as the CLI spells it (e.g. `"poiseuille"`, `"ring-laplace"`).
    pub case: String,
    /// The relative error the case defines (documented per case).
    pub error: f64,
    /// The tolerance `error` is held to.
    pub tolerance: f64,
    /// Number of particles simulated.
    pub particles: usize,
    /// Number of time steps taken.
    pub steps: usize,
    /// Wall-clock seconds the case took.
    pub wall_seconds: f64,
    /// Further measured numbers, named (e.g. `("effective_viscosity", 3.1e-7)`).
    pub details: Vec<(String, f64)>,
    /// Further pass/fail checks of the case beyond the headline `error` (e.g. the error at
    /// intermediate times); empty for single-number cases.
    pub checks: Vec<Check>,
}

/// One named pass/fail criterion of a validation case.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is compared (e.g. `"profile_t0.1s"`).
    pub name: String,
    /// Measured relative error.
    pub error: f64,
    /// Tolerance it is held to.
    pub tolerance: f64,
}

impl Check {
    /// Whether the check passed: a finite error within the tolerance.
    pub fn passed(&self) -> bool {
        self.error.is_finite() && self.error <= self.tolerance
    }
}

impl ValidationReport {
    /// Whether the case passed: a finite headline error within the tolerance and every
    /// further check passed.
    pub fn passed(&self) -> bool {
        self.error.is_finite() && self.error <= self.tolerance && self.checks.iter().all(Check::passed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_counts_images_and_unwrap_inverts() {
        let d = Domain::<3>::new(Vector::<3>::zeros(), Vector::<3>::new(1.0, 2.0, 3.0), [true, true, false]).unwrap();
        let mut x = Vector::<3>::new(2.5, -0.5, 7.0);
        let original = x;
        let mut img = [0; 3];
        d.wrap(&mut x, &mut img);
        assert_eq!(img, [2, -1, 0]);
        assert!((x - Vector::<3>::new(0.5, 1.5, 7.0)).norm() < 1e-12);
        assert!((d.unwrap(&x, &img) - original).norm() < 1e-12);
    }

    /// A coordinate a hair below the lower bound, where `x + L` rounds to the upper bound:
    /// the wrapped coordinate is the lower bound and the unwrapped one stays where it was
    /// (within one rounding of the box length, 2.2e-16·L; a lost crossing would put it a
    /// whole box length away).
    #[test]
    fn wrap_just_below_the_lower_bound_keeps_the_unwrapped_position() {
        let d = Domain::<3>::new(Vector::<3>::zeros(), Vector::<3>::new(0.6283185307179586, 0.3, 1.0), [true, true, false]).unwrap();
        for below in [-1e-18, -1e-17, -5e-17] {
            let mut x = Vector::<3>::new(below, 0.1, 0.5);
            assert_eq!(x[0] + 0.6283185307179586, 0.6283185307179586, "the case under test: x + L rounds to L");
            let original = x;
            let mut img = [0; 3];
            d.wrap(&mut x, &mut img);
            assert_eq!(img, [0, 0, 0], "no crossing is counted for a position the wrap leaves in place");
            assert!(x[0] >= 0.0 && x[0] < 0.6283185307179586);
            assert!((d.unwrap(&x, &img) - original).norm() < 1e-15);
        }
    }

    #[test]
    fn rejects_bad_extent_and_dimension() {
        assert!(Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::new(1.0, 0.0), [false; 2]).is_err());
        assert_eq!(check_dimension::<4>(), Err(DomainError::UnsupportedDimension(4)));
    }
}
