//! Weakly compressible smoothed-particle hydrodynamics (SPH) in 2D and 3D.
//!
//! One code base for both dimensions (a const generic `D`), computing what LAMMPS
//! `pair_style sph/taitwater` + `fix sph` compute, plus a physical (Morris 1997) viscosity:
//!
//! * **Kernels** ([`kernel`]): Lucy (LAMMPS), cubic spline, Wendland C2, LAMMPS quartic; each
//!   carries its support radius H and normalisation. F(r) = W'(r)/r, ∇ᵢWᵢⱼ = F rᵢⱼ.
//! * **Equation of state** ([`Tait`]): p = B[(ρ/ρ₀)⁷ − 1], B = c₀²ρ₀/7.
//! * **Density**: continuity dρᵢ/dt = Σⱼ mⱼ vᵢⱼ·rᵢⱼ F(rᵢⱼ), or summation ρᵢ = Σⱼ mⱼ Wᵢⱼ.
//! * **Momentum**: dvᵢ/dt = −Σⱼ mⱼ (Pᵢ/ρᵢ² + Pⱼ/ρⱼ² + Πᵢⱼ) F rᵢⱼ + Σⱼ mⱼ Kᵢⱼ vᵢⱼ + g,
//!   with the viscosity ([`viscosity`]) giving Π (Monaghan, as LAMMPS) or K (Morris 1997).
//! * **Time step** ([`Solver::step`]): the velocity Verlet of LAMMPS `fix sph`; the explicit
//!   limits ([`TimeStepLimits`]) with the one that binds.
//! * **Neighbours** ([`neighbour`]): cell list with cell = cutoff, periodic along any axes,
//!   deterministic order; Verlet lists with a skin.
//! * **Boundary particles** ([`ParticleKind::Boundary`]) move with a prescribed velocity and
//!   take part in the density, pressure and viscous sums.
//!
//! Results do not depend on the number of rayon threads (the pair sums are gathered per
//! particle in a fixed order). With the `testing` feature, [`testing`] exports proptest
//! strategies and invariant checks for kernels and pair forces.
//!
//! ```
//! use peristalsis_core::{Domain, Vector};
//! use peristalsis_sph::{kernel::WendlandC2, viscosity::Morris1997, ParticleKind, Particles, Solver, Tait};
//!
//! // A small periodic 2D box of water at rest.
//! let spacing = 1e-3;
//! let domain = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::new(0.02, 0.02), [true, true]).unwrap();
//! let mut particles = Particles::<2>::new();
//! for x in peristalsis_sph::lattice(domain.lower, domain.upper, spacing) {
//!     particles.push(ParticleKind::Fluid, x, Vector::<2>::zeros(), 1000.0 * spacing * spacing, 1000.0);
//! }
//! let kernel = WendlandC2::new(3.0 * spacing, 2).unwrap();
//! let eos = Tait::new(1000.0, 1.0).unwrap();
//! let mut solver = Solver::new(kernel, eos, Morris1997::new(1e-3).unwrap(), domain).unwrap();
//! let dt = solver.time_step_limits(&particles).max_time_step();
//! let stats = solver.step(&mut particles, dt).unwrap();
//! assert!(stats.density_error_max < 1e-9); // a uniform lattice stays at rest
//! ```
#![warn(missing_docs)]

mod eos;
mod error;
pub mod finite;
pub mod kernel;
pub mod lanes;
pub mod neighbour;
mod particles;
pub mod scenes;
mod solver;
#[cfg(feature = "testing")]
pub mod testing;
mod timestep;
pub mod validation;
pub mod viscosity;

pub use eos::Tait;
pub use error::SphError;
pub use particles::{lattice, ParticleKind, Particles};
pub use solver::{DensityMethod, Solver, StepStats, WallVelocity};
pub use timestep::{LimitKind, TimeStepLimits};
