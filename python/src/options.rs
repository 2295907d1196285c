//! The options of `make_env`: each checked against its range, named in the error.

use peristalsis_rl::seed::{stream_seed, Stream};
use peristalsis_rl::EnvironmentFactory;
use peristalsis_scenarios::control::Perception;
use peristalsis_scenarios::environment::{InitialSpeed, Viscosity};
use peristalsis_scenarios::scenario::InflammationSpec;
use peristalsis_studies::train::TrainConfig;
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde_json::Value;
use std::path::PathBuf;

/// The options `make_env` accepts (docs/python.md gives each with its unit and range).
pub const OPTIONS: [&str; 9] = [
    "viscosity",
    "initial_speed",
    "inflammation",
    "episode_duration",
    "decision_interval",
    "delta_v",
    "perception",
    "settle",
    "calibration",
];

/// The viscosity of each episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViscosityChoice {
    /// Every episode at this viscosity, Pa·s.
    Fixed(f64),
    /// Drawn log-uniformly in [lo, hi] Pa·s per episode from its reset seed (as training
    /// draws one per iteration).
    LogUniform(f64, f64),
}

impl ViscosityChoice {
    /// The viscosity of the episode reset with `seed`: the fixed one, or a draw by `factory`'s
    /// own rule (its range set to this one) from a stream seeded by `seed`.
    pub(crate) fn draw<F: EnvironmentFactory<Context = Viscosity>>(self, factory: &F, seed: u64) -> f64 {
        match self {
            ViscosityChoice::Fixed(v) => v,
            ViscosityChoice::LogUniform(..) => {
                let mut rng = StdRng::seed_from_u64(stream_seed(Stream::Context, seed, &[]));
                factory.context(0, &mut rng).0
            }
        }
    }
}

/// The episode options of `make_env`.
#[derive(Debug, Clone)]
pub struct EnvOptions {
    /// Default: log-uniform in the training range [7.8e-3, 7.8e-1] Pa·s.
    pub viscosity: ViscosityChoice,
    /// Default 0 (from rest).
    pub initial_speed: InitialSpeed,
    /// Default none (healthy).
    pub inflammation: Option<InflammationSpec>,
    /// s; default 5.
    pub episode_duration: f64,
    /// s; default 0.1.
    pub decision_interval: f64,
    /// m/s; default 1e-3.
    pub delta_v: f64,
    /// Default stretch.
    pub perception: Perception,
    /// s; default the scenario's (0.5).
    pub settle: Option<f64>,
    /// The calibration file of the `calibrated` scene (written by `peristalsis calibrate`);
    /// required there, refused elsewhere.
    pub calibration: Option<PathBuf>,
}

impl Default for EnvOptions {
    fn default() -> Self {
        let cfg = TrainConfig::default();
        let (lo, hi) = peristalsis_core::paper::TRAINING_VISCOSITY_RANGE;
        Self {
            viscosity: ViscosityChoice::LogUniform(lo, hi),
            initial_speed: cfg.initial_speed,
            inflammation: None,
            episode_duration: cfg.episode_duration,
            decision_interval: cfg.decision_interval,
            delta_v: cfg.delta_v,
            perception: cfg.perception,
            settle: None,
            calibration: None,
        }
    }
}

fn number(value: &Value) -> Result<f64, String> {
    value.as_f64().ok_or_else(|| "expected a number".to_string())
}

/// `[a, b]` or `{"min": a, "max": b}` as a pair of numbers.
fn pair(value: &Value) -> Option<(f64, f64)> {
    match value {
        Value::Array(v) if v.len() == 2 => Some((v[0].as_f64()?, v[1].as_f64()?)),
        Value::Object(m) if m.len() == 2 => Some((m.get("min")?.as_f64()?, m.get("max")?.as_f64()?)),
        _ => None,
    }
}

impl EnvOptions {
    /// Reads the options from a JSON object (what the Python side sends); an unknown option or
    /// a value of the wrong type is an error naming the option.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let map: serde_json::Map<String, Value> = serde_json::from_str(text).map_err(|e| format!("options are not a JSON object: {e}"))?;
        let mut options = EnvOptions::default();
        for (key, value) in &map {
            let bad = |reason: String| format!("make_env option {key} = {value}: {reason}");
            match key.as_str() {
                "viscosity" => {
                    options.viscosity = match (value.as_f64(), pair(value)) {
                        (Some(v), _) => ViscosityChoice::Fixed(v),
                        (None, Some((lo, hi))) if lo <= hi => ViscosityChoice::LogUniform(lo, hi),
                        (None, Some(_)) => return Err(bad("need lo ≤ hi".into())),
                        _ => return Err(bad("expected a viscosity in Pa·s or a range (lo, hi) drawn log-uniformly per episode".into())),
                    }
                }
                "initial_speed" => {
                    options.initial_speed = match (value.as_f64(), pair(value)) {
                        (Some(v), _) => InitialSpeed::Fixed(v),
                        (None, Some((min, max))) => InitialSpeed::Uniform { min, max },
                        _ => return Err(bad("expected a speed in m/s or a range (min, max) drawn uniformly per episode".into())),
                    }
                }
                "inflammation" => {
                    options.inflammation = match value {
                        Value::Null => None,
                        Value::Number(_) => Some(InflammationSpec { degree: number(value).map_err(bad)?, region: None, onset: 0.0 }),
                        _ => Some(serde_json::from_value(value.clone()).map_err(|e| {
                            bad(format!("{e} (expected a degree φ in % or {{\"degree\": φ, \"region\": [x0, x1], \"onset\": t}})"))
                        })?),
                    }
                }
                "episode_duration" => options.episode_duration = number(value).map_err(bad)?,
                "decision_interval" => options.decision_interval = number(value).map_err(bad)?,
                "delta_v" => options.delta_v = number(value).map_err(bad)?,
                "settle" => options.settle = Some(number(value).map_err(bad)?),
                "calibration" => {
                    options.calibration =
                        Some(PathBuf::from(value.as_str().ok_or_else(|| bad("expected the path of a calibration file".into()))?))
                }
                "perception" => {
                    options.perception = serde_json::from_value(value.clone())
                        .map_err(|_| bad("expected \"stretch\", \"omniscient\" or \"omniscient-motion\"".into()))?
                }
                _ => return Err(format!("unknown make_env option `{key}`; the options are {}", OPTIONS.join(", "))),
            }
        }
        Ok(options)
    }
}
