//! Integration tests of the coupling crate (one test binary).

mod reference;
mod sealed;
mod surface;
mod world;
