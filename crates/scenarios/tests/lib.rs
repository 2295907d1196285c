//! Integration tests of the scenarios crate (one test binary).

mod bounds;
mod calibrated;
mod environment;
mod extends;
mod lammps;
mod output;
mod scenario;
mod sealed;
