//! Integration tests of the scenarios crate (one test binary).

mod scenario;
mod output;
mod stability;
