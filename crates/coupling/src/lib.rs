//! The coupled intestine model: SPH chyme ([`peristalsis_sph`]), a lattice-spring wall
//! ([`peristalsis_lsm`]), the cosine contact between them ([`CosineContact`]), the
//! peristaltic actuator ([`PeristalticActuator`]), the [`World`] that advances them with one
//! velocity-Verlet integrator, its observables ([`StepStats`]) and stability guard
//! ([`StepError`]), ready-made [`scenes`], and the prescribed-wall [`pumping`] validation.
#![warn(missing_docs)]

pub mod actuator;
pub mod contact;
mod error;
pub mod pumping;
pub mod scenes;
pub mod simulation;
pub mod surface;
pub mod world;

pub use actuator::PeristalticActuator;
pub use contact::CosineContact;
pub use error::{CouplingError, StepError};
pub use simulation::{Simulation, Snapshot};
pub use world::{GuardParameters, StabilityLimits, StepStats, World, WorldParameters};
