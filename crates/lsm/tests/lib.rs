//! Integration tests of `peristalsis-lsm` (one test binary, one module per topic).

mod common;
mod lattice;
mod lumen;
mod properties;
mod ring;
mod stability;
mod transverse;
mod tube;
mod validation;
