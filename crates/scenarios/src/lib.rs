//! Scenarios of the peristalsis model: scenario files (TOML), presets, runs, sweeps and the
//! outputs people look at.
#![warn(missing_docs)]

pub mod calibrated;
pub mod control;
pub mod environment;
pub mod execute;
pub mod inflammation;
pub mod lammps;
pub mod output;
pub mod policy_map;
pub mod presets;
pub mod run;
pub mod scenario;
