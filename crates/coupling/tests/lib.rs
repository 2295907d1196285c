//! Integration tests of the coupling crate (one test binary).

mod pumping;
mod reference;
mod surface;
mod world;
