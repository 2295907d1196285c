//! Integration tests of the coupling crate (one test binary).

mod laws;
mod reference;
mod sealed;
mod sealed_scene;
mod surface;
mod world;
