//! Integration tests of the coupling crate (one test binary).

mod laws;
mod limits;
mod reference;
mod sealed;
mod sealed_scene;
mod surface;
mod terms;
mod world;
mod world_state;
