//! Integration tests of `peristalsis-sph`, in one test binary (as parry does).
//!
//! Every tolerance is justified where it is used. The CI-sized validation cases dominate the
//! run time; everything else is property tests with case counts chosen to keep the whole
//! binary well under a minute and a half in release on two loaded cores.

mod common;
mod density;
mod eos;
mod errors;
mod kernel;
mod lanes;
mod momentum;
mod neighbour;
mod pumping;
mod registry;
mod rest;
mod threads;
mod timestep;
mod validation;
mod viscosity;
