//! Integration tests of the studies crate (one test binary).

mod calibrate;
mod options;
mod speed_accuracy;
mod stability;
