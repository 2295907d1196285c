//! Integration tests of the coupling crate (one test binary).

mod pumping;
mod reference;
mod sealed;
mod surface;
mod world;
