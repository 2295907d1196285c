//! A Rust-trained policy (a `policy.json` of `peristalsis train`) acting on the observations
//! of the Gymnasium environment.
//!
//! The environment's observation is the Rust observation scaled by the perception's
//! normalisation, `(x − o)/s` (crate `env` module docs); the network normalises its pooled
//! features itself, so the policy maps an observation back, `x = obs·s + o`, and evaluates
//! the network on `x`: the probabilities are those the Rust controller computes on the same
//! state (to rounding of the scaling, ~1 ulp). A mean-pooled (stretch) network evaluates
//! observations of any sensor count (`Network::with_sensor_count`: a policy trained on the
//! channel's 20 sensors acts on the paper scene's 250).

use crate::errors::{anyhow_to_py, guarded, to_py, value_error, Kind};
use numpy::{PyArray2, PyReadonlyArray2};
use peristalsis_enteric_nn::{Network, Pooling};
use peristalsis_scenarios::control::Perception;
use peristalsis_studies::train::{new_trainer, training_scenario, TrainConfig};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Mutex;

/// The Rust side of `peristalsis.Policy`.
#[pyclass(module = "peristalsis._core", name = "Policy", frozen)]
pub struct PyPolicy {
    network: Network,
    perception: Perception,
    /// The network resized to the last observation length seen (pooled networks only).
    resized: Mutex<Option<Network>>,
}

fn perception_name(p: Perception) -> &'static str {
    match p {
        Perception::Stretch => "stretch",
        Perception::Omniscient => "omniscient",
        Perception::OmniscientMotion => "omniscient-motion",
    }
}

impl PyPolicy {
    /// The probabilities of a batch of raw observations (row-major `batch × outputs`).
    fn probabilities_raw(&self, rows: &[Vec<f64>]) -> Result<Vec<f64>, PyErr> {
        let n = rows.first().map_or(self.network.config().inputs, Vec::len);
        let same = n == self.network.config().inputs || self.network.config().pooling != Pooling::Mean;
        let mut cache = self.resized.lock().map_err(|_| value_error("policy poisoned by an earlier internal error"))?;
        let network = if same {
            &self.network
        } else {
            if cache.as_ref().is_none_or(|net| net.config().inputs != n) {
                *cache = Some(self.network.with_sensor_count(n).map_err(|e| to_py(&e, Kind::Input))?);
            }
            cache.as_ref().unwrap_or(&self.network)
        };
        let batch = network.batch_matrix(rows).map_err(|e| to_py(&e, Kind::Input))?;
        let p = network.predict_batch(&batch).map_err(|e| to_py(&e, Kind::Input))?;
        Ok(p.as_slice().to_vec())
    }
}

#[pymethods]
impl PyPolicy {
    /// Reads a policy file written by `peristalsis train` (`Network::save`).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let network = py.detach(|| guarded("load_policy", || Network::load(&path).map_err(|e| to_py(&e, Kind::Input))))?;
        Ok(Self { perception: Perception::of_network(&network), network, resized: Mutex::new(None) })
    }

    /// The network `peristalsis train` starts from for the training scenario `scenario`
    /// (preset or file), `perception` and `seed` (`peristalsis_studies::train::new_trainer`):
    /// Glorot-initialised from the seed, with the perception's input normalisation.
    #[staticmethod]
    fn initial(py: Python<'_>, scenario: &str, perception: &str, seed: u64) -> PyResult<Self> {
        let perception: Perception = serde_json::from_value(serde_json::Value::String(perception.to_string())).map_err(|_| {
            value_error(format!("perception = {perception:?}: expected \"stretch\", \"omniscient\" or \"omniscient-motion\""))
        })?;
        let cfg = TrainConfig { scenario: scenario.to_string(), perception, seed, ..TrainConfig::default() };
        let network = py.detach(|| {
            guarded("initial_policy", || {
                let scenario = training_scenario(&cfg).map_err(|e| anyhow_to_py(&e, Kind::Input))?;
                let trainer = new_trainer(&cfg, &scenario).map_err(|e| anyhow_to_py(&e, Kind::Input))?;
                Ok(trainer.policy().network.clone())
            })
        })?;
        Ok(Self { perception: Perception::of_network(&network), network, resized: Mutex::new(None) })
    }

    /// Action probabilities `(batch, 3)` of a batch of environment observations `(batch, n)`.
    fn probabilities<'py>(&self, py: Python<'py>, observations: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let view = observations.as_array();
        let norm = self.perception.normalisation();
        let features = norm.scale.len();
        let rows: Vec<Vec<f64>> = view
            .outer_iter()
            .map(|row| {
                row.iter()
                    .enumerate()
                    .map(|(i, &x)| {
                        let k = if features == 1 { 0 } else { i.min(features - 1) };
                        x * norm.scale[k] + norm.offset[k]
                    })
                    .collect()
            })
            .collect();
        let outputs = self.network.config().outputs;
        let flat = py.detach(|| guarded("Policy.probabilities", || self.probabilities_raw(&rows)))?;
        let nested: Vec<Vec<f64>> = flat.chunks(outputs).map(<[f64]>::to_vec).collect();
        if nested.is_empty() {
            return Ok(PyArray2::zeros(py, [0, outputs], false));
        }
        PyArray2::from_vec2(py, &nested).map_err(|e| value_error(e.to_string()))
    }

    /// Writes the policy file (atomically).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| guarded("Policy.save", || self.network.save(&path).map_err(|e| to_py(&e, Kind::Input))))
    }

    /// Observation length the network was trained on (a pooled network takes any).
    #[getter]
    fn inputs(&self) -> usize {
        self.network.config().inputs
    }

    /// What it perceives: "stretch", "omniscient" or "omniscient-motion".
    #[getter]
    fn perception(&self) -> &'static str {
        perception_name(self.perception)
    }

    /// Number of actions (3).
    #[getter]
    fn num_actions(&self) -> usize {
        self.network.config().outputs
    }

    /// Whether its inputs are mean-pooled (the ENS network).
    #[getter]
    fn pooled(&self) -> bool {
        self.network.config().pooling == Pooling::Mean
    }

    fn __repr__(&self) -> String {
        let c = self.network.config();
        format!(
            "Policy(perception={:?}, inputs={}, hidden={:?}, parameters={})",
            self.perception(),
            c.inputs,
            c.hidden,
            self.network.num_parameters()
        )
    }
}
