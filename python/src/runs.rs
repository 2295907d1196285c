//! Scenario runs for `peristalsis.run`: the run `peristalsis run` does
//! ([`peristalsis_scenarios::execute::execute`]), its time series handed back as arrays.
//!
//! The run writes its usual outputs into `out` (or a temporary directory, removed after,
//! without plots or snapshots); `timeseries.csv` and `decisions.csv` are read back (every
//! value is written in Rust's shortest round-trip form, so the arrays hold exactly the
//! numbers the run computed) and the summary is `summary.json`'s object.

use crate::errors::{anyhow_to_py, guarded, to_py, value_error, Kind};
use numpy::PyArray1;
use peristalsis_scenarios::execute::{execute, read_timeseries, ExecuteOptions};
use peristalsis_scenarios::output::read_csv;
use peristalsis_scenarios::presets as shipped;
use peristalsis_scenarios::scenario::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// Every preset name, in documentation order.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    shipped::names().collect()
}

/// A scenario (file path or preset name), parsed and validated, as JSON text.
#[pyfunction]
pub fn load_scenario_json(py: Python<'_>, spec: &str) -> PyResult<String> {
    py.detach(|| {
        guarded("load_scenario", || {
            let scenario = peristalsis_studies::load_scenario(spec).map_err(|e| anyhow_to_py(&e, Kind::Input))?;
            serde_json::to_string(&scenario).map_err(|e| to_py(&e, Kind::Input))
        })
    })
}

/// A scenario from its JSON form; a field of the wrong type is an error naming its dotted
/// path, a value out of range one naming the field and its range.
fn scenario_from_json(text: &str) -> PyResult<Scenario> {
    let mut de = serde_json::Deserializer::from_str(text);
    let scenario: Scenario = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." {
            value_error(format!("scenario: {inner}"))
        } else {
            value_error(format!("scenario field {path}: {inner}"))
        }
    })?;
    scenario.validate().map_err(|e| to_py(&e, Kind::Input))?;
    Ok(scenario)
}

/// A CSV's columns as a dict of float arrays, in file order.
fn columns<'py>(py: Python<'py>, header: Vec<String>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (k, name) in header.into_iter().enumerate() {
        out.set_item(name, PyArray1::from_vec(py, rows.iter().map(|r| r[k]).collect()))?;
    }
    Ok(out)
}

/// What one run hands back before conversion.
struct Finished {
    series: (Vec<String>, Vec<Vec<f64>>),
    decisions: Option<(Vec<String>, Vec<Vec<f64>>)>,
    summary: String,
}

fn run_into(scenario: &Scenario, out: &Path, options: &ExecuteOptions) -> PyResult<Finished> {
    let summary = execute(scenario, out, options).map_err(|e| to_py(&e, Kind::Input))?;
    let series = read_timeseries(out).map_err(|e| to_py(&e, Kind::Runtime))?;
    let decisions_file = out.join("decisions.csv");
    let decisions = if decisions_file.exists() { Some(read_csv(&decisions_file).map_err(|e| to_py(&e, Kind::Runtime))?) } else { None };
    Ok(Finished { series, decisions, summary: serde_json::to_string(&summary).map_err(|e| to_py(&e, Kind::Runtime))? })
}

/// Runs a scenario (JSON text); returns `(timeseries, summary JSON, decisions or None)`.
#[pyfunction]
#[pyo3(signature = (scenario, duration=None, policy=None, out=None, progress=false))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &str,
    duration: Option<f64>,
    policy: Option<PathBuf>,
    out: Option<PathBuf>,
    progress: bool,
) -> PyResult<(Bound<'py, PyDict>, String, Option<Bound<'py, PyDict>>)> {
    let mut scenario = scenario_from_json(scenario)?;
    let options = ExecuteOptions { duration, policy, snapshots: None, progress };
    let finished = py.detach(|| {
        guarded("run", || match &out {
            Some(dir) => run_into(&scenario, dir, &options),
            None => {
                scenario.outputs.plots = false;
                scenario.outputs.snapshots = 0;
                let dir = tempfile::tempdir().map_err(|e| to_py(&e, Kind::Runtime))?;
                run_into(&scenario, dir.path(), &options)
            }
        })
    })?;
    let (header, rows) = finished.series;
    let series = columns(py, header, &rows)?;
    let decisions = match finished.decisions {
        Some((header, rows)) => Some(columns(py, header, &rows)?),
        None => None,
    };
    Ok((series, finished.summary, decisions))
}
