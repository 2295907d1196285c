//! The coupled intestine model: SPH chyme ([`peristalsis_sph`]), a lattice-spring wall
//! ([`peristalsis_lsm`]), and the [`World`] that advances them with one velocity-Verlet
//! integrator. Every interaction is a [`ForceTerm`](peristalsis_core::ForceTerm): the
//! peristaltic actuator ([`PeristalticActuator`]), and in [`terms`] the fluid–membrane
//! contact with its reaction (law [`CosineContact`]), the membrane–membrane repulsion and the
//! axial anchor. The world's stability guard ([`StepError`], [`GuardParameters`]), its
//! observables ([`StepStats`]) and limits ([`StabilityLimits`]) are modules of their own;
//! [`scenes`] builds ready-made worlds, [`Simulation`] is their object-safe view; the
//! prescribed-wall [`pumping`] validation is re-exported from [`peristalsis_sph::validation`].
#![warn(missing_docs)]

pub mod actuator;
pub mod contact;
mod error;
mod guard;
mod limits;
mod observables;
mod parameters;
pub mod scenes;
pub mod sealed;
pub mod simulation;
pub mod surface;
pub mod terms;
pub mod validation_sealed;
pub mod world;

pub use actuator::PeristalticActuator;
pub use contact::CosineContact;
pub use error::{CouplingError, StepError};
/// The prescribed-wall pumping validation, now [`peristalsis_sph::validation::pumping`]
/// (it needs only the liquid); re-exported so `peristalsis_coupling::pumping` still names it.
pub use peristalsis_sph::validation::pumping;
pub use simulation::{Simulation, Snapshot, SnapshotKind};
pub use world::{Clock, CoupledTerm, GuardParameters, StabilityLimits, StepStats, TermStiffness, World, WorldBuilder, WorldParameters};
