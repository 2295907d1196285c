//! Integration tests of `peristalsis-lsm` (one test binary, one module per topic).

mod common;
mod lattice;
mod properties;
mod ring;
mod stability;
mod tube;
mod validation;
