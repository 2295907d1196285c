//! The coupled intestine model: SPH chyme ([`peristalsis_sph`]), a lattice-spring wall
//! ([`peristalsis_lsm`]), the cosine contact between them ([`CosineContact`]), the
//! peristaltic actuator ([`PeristalticActuator`]), the [`World`] that advances them with one
//! velocity-Verlet integrator, its observables ([`StepStats`]) and stability guard
//! ([`StepError`]), and ready-made [`scenes`]; the prescribed-wall [`pumping`] validation is re-exported from
//! [`peristalsis_sph::validation`].
#![warn(missing_docs)]

pub mod actuator;
pub mod contact;
mod error;
mod guard;
mod limits;
mod observables;
pub mod scenes;
pub mod simulation;
pub mod terms;
pub mod world;

pub use actuator::PeristalticActuator;
pub use contact::CosineContact;
pub use error::{CouplingError, StepError};
/// The prescribed-wall pumping validation, now [`peristalsis_sph::validation::pumping`]
/// (it needs only the liquid); re-exported so `peristalsis_coupling::pumping` still names it.
pub use peristalsis_sph::validation::pumping;
pub use simulation::{Simulation, Snapshot, SnapshotKind};
pub use world::{GuardParameters, StabilityLimits, StepStats, World, WorldParameters};
