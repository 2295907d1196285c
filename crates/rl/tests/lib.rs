//! Integration tests of `peristalsis-rl` (one test binary).

mod common;
mod determinism;
mod executor;
mod files;
mod learning;
mod semantics;
