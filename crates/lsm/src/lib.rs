//! Lattice-spring membrane (LSM) of the peristalsis workspace: the intestinal wall.
//!
//! The wall of the paper (Alexiadis et al. 2021, docs/model.md §1.2) is a lattice of particles
//! joined by springs: a tube of `rings × particles_per_ring` particles (100 × 25, R = 0.025 m,
//! axial pitch 2πR/25, 2.5e-4 kg each), periodic along its axis (x). This crate builds such
//! lattices ([`TubeParameters`], [`RingParameters`] for 2D rings, [`ChannelParameters`] for
//! 2D planar channel walls), computes their spring forces ([`SpringNetwork`], a
//! [`peristalsis_core::ForceTerm`]), reads their observables and steps them alone
//! ([`VelocityVerlet`], [`BackwardEuler`]).
//!
//! # Equations
//! * Bond `(i, j)`, `d = x_j − x_i` (minimum image across the periodic axis), `r = |d|`:
//!   `F_i = T(r) d/r`, `F_j = −F_i`, with the Hookean law `T = k (r − r0)`,
//!   `E = ½ k (r − r0)²` ([`Hookean`]; default k = 0.5 N/m, paper Table 1; a LAMMPS
//!   `bond_style harmonic` `K` is `k/2`).
//! * Optional bending of a triple (i, j, k): `E = ½ k_b (θ − θ0)²` ([`SpringNetwork`]).
//! * Radial Cauchy strain of particle i: `εi = (ri − R)/R`, ri its distance from the axis
//!   ([`Membrane::radial_strains`]; docs/model.md §3).
//! * Uniform internal pressure: `F_i = p (2π ri/n) depth r̂_i` ([`UniformPressure`]).
//! * Explicit stability: `dt < 2/ω_max`, `ω_max ≈ √(z k/m)` ([`explicit_time_step_limit`];
//!   docs/model.md §6), or the conservative Gershgorin bound of a given network
//!   ([`SpringNetwork::explicit_time_step_limit`]).
//! * Ring checks ([`validation`]): breathing mode `ω² = (k/m) 4 sin²(π/n)`; Laplace
//!   equilibrium `p (2πR/n) depth = 2 k (2R sin(π/n) − c0) sin(π/n)`.
//!
//! # Example
//! ```
//! use peristalsis_core::{ForceTerm, Vector};
//! use peristalsis_lsm::{SpringNetwork, TubeParameters};
//!
//! // The paper's tube, stress-free as built.
//! let tube = TubeParameters::default().build().unwrap();
//! assert_eq!(tube.len(), 2500);
//! let springs = SpringNetwork::hookean(0.5).unwrap();
//! let mut acc = vec![Vector::<3>::zeros(); tube.len()];
//! springs.add_accelerations(&tube, &mut acc);
//! assert!(acc.iter().all(|a| a.norm() < 1e-9));
//!
//! // The receiving segment: 10 rings starting at ring 95, wrapping past the periodic end.
//! let strains = tube.radial_strains(95, 10).unwrap();
//! assert_eq!(strains.len(), 250);
//! assert!(strains.iter().all(|e| e.abs() < 1e-12));
//! ```
//!
//! # References
//! * A. Alexiadis et al., "Using discrete multi-physics for studying the effect of
//!   peristalsis...", J. R. Soc. Interface 18:20201024 (2021).
//! * D. Baraff, A. Witkin, "Large steps in cloth simulation", SIGGRAPH 1998 (linearised
//!   backward Euler).
//! * K.-J. Choi, H.-S. Ko, "Stable but responsive cloth", SIGGRAPH 2002 (dropping the
//!   compressive geometric stiffness).
//! * W. C. Swope et al., J. Chem. Phys. 76:637 (1982) (velocity Verlet).
#![warn(missing_docs)]

pub mod error;
pub mod implicit;
pub mod lattice;
pub mod lumen;
pub mod membrane;
pub mod network;
pub mod pressure;
pub mod shape;
pub mod spring;
pub mod transverse;
pub mod validation;
pub mod verlet;

pub use error::{LsmError, StepError};
pub use implicit::{BackwardEuler, ImplicitParameters, ImplicitStepStats, LinearSolver};
pub use lattice::{ChannelParameters, RingParameters, TubeParameters};
pub use lumen::{LumenParameters, LumenSupport};
pub use membrane::{Angle, Bond, BondKind, LatticeShape, Membrane, MembraneFrame, RadialAxis, RingLayout, Statistics};
pub use network::{explicit_time_step_limit, SpringNetwork};
pub use pressure::UniformPressure;
pub use spring::{Hookean, SpringLaw};
pub use transverse::{TransverseAnchor, TransverseAnchorParameters};
pub use verlet::{VelocityVerlet, VerletParameters};

use peristalsis_core::ForceTerm;

/// A time integrator of a membrane alone (explicit [`VelocityVerlet`] or implicit
/// [`BackwardEuler`]), so a scene can pick one without changing its loop.
pub trait MembraneIntegrator<const D: usize> {
    /// Advances `membrane` by one step under `network` and the `external` force terms.
    fn advance<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) -> Result<(), StepError>;

    /// Takes `steps` steps, stopping at the first error.
    fn run<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
        steps: u64,
    ) -> Result<(), StepError> {
        for _ in 0..steps {
            self.advance(membrane, network, external)?;
        }
        Ok(())
    }
}
