//! Integration tests of the studies crate (one test binary).

mod speed_accuracy;
mod stability;
