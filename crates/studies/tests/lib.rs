//! Integration tests of the studies crate (one test binary).

mod calibrate;
mod speed_accuracy;
mod stability;
