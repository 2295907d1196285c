//! `peristalsis._core`: the native module of the Python package `peristalsis` (docs/python.md).
//!
//! * [`env::PyEnvironment`]: the training environment `peristalsis train` builds, stepped one
//!   decision at a time (wrapped as a `gymnasium.Env` by `peristalsis.make_env`);
//! * [`runs::run`]: a scenario run, its time series as NumPy arrays and its summary;
//! * [`policy::PyPolicy`]: a trained policy acting on the environment's observations;
//! * [`runs::presets`], [`runs::load_scenario_json`]: the shipped scenarios.
//!
//! Every call that computes releases the GIL (`Python::detach`), every error arrives as a
//! Python exception carrying the Rust message ([`errors`]), and no panic unwinds into Python.

pub mod env;
pub mod errors;
pub mod options;
pub mod policy;
pub mod runs;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::PyEnvironment>()?;
    m.add_class::<policy::PyPolicy>()?;
    m.add_function(wrap_pyfunction!(runs::presets, m)?)?;
    m.add_function(wrap_pyfunction!(runs::load_scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add("ENV_OPTIONS", env::OPTIONS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
