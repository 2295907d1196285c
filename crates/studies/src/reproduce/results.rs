//! Everything the report needs, saved as `results.json` (and `results.toml` for `--resume`)
//! after each stage.
//!
//! The records are named structs in code; on disk each keeps the array form the files have
//! always had (`[viscosity, wave_speed, v_com]` and so on), so old results still resume.

use super::WallModel;
use serde::{Deserialize, Serialize};

/// Everything the report needs.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Results {
    /// One entry per wall model run, in the order they ran.
    #[serde(default)]
    pub models: Vec<ModelResults>,
    /// Wall seconds of every stage (`paper/sweep`, …, `report`), in the order they last ran.
    pub stage_seconds: Vec<StageTime>,
    /// The time estimate printed before the first stage, s (from the calibration).
    #[serde(default)]
    pub estimate_seconds: Option<f64>,
    /// The same per stage (`paper/sweep`, …), s.
    #[serde(default)]
    pub stage_estimates: Vec<StageTime>,
    /// What one simulated second of each scene cost in the calibration.
    #[serde(default)]
    pub calibration: Vec<SceneCost>,
    /// The LAMMPS-compatible viscosity's label over its effective value in 3D (shear wave).
    pub effective_viscosity_ratio_3d: Option<f64>,
    /// The same in 2D (not measured yet).
    pub effective_viscosity_ratio_2d: Option<f64>,
    /// The sound speed each viscosity label stands for.
    pub sound_speeds: Vec<SoundSpeed>,
}

impl Results {
    /// Records a stage's wall time (replacing an earlier one of the same stage).
    pub fn record(&mut self, stage: &str, seconds: f64) {
        self.stage_seconds.retain(|s| s.stage != stage);
        self.stage_seconds.push(StageTime { stage: stage.into(), seconds });
    }

    /// The results of `model`, created empty if it has none yet.
    pub fn model_mut(&mut self, model: WallModel) -> &mut ModelResults {
        if let Some(i) = self.models.iter().position(|m| m.model == model) {
            &mut self.models[i]
        } else {
            self.models.push(ModelResults::new(model));
            self.models.last_mut().expect("just pushed")
        }
    }

    /// The results of `model`, if it ran.
    pub fn model(&self, model: WallModel) -> Option<&ModelResults> {
        self.models.iter().find(|m| m.model == model)
    }
}

/// The stages of one wall model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelResults {
    /// Which model.
    pub model: WallModel,
    /// Stage 1.
    pub sweep: Option<SweepOut>,
    /// Stage 2.
    pub training: Option<TrainingOut>,
    /// Stage 3.
    #[serde(default)]
    pub healthy: Vec<RunOut>,
    /// Stage 4.
    #[serde(default)]
    pub inflamed: Vec<RunOut>,
}

impl ModelResults {
    /// No stage run yet.
    pub fn new(model: WallModel) -> Self {
        Self { model, sweep: None, training: None, healthy: Vec::new(), inflamed: Vec::new() }
    }
}

/// Declares that a named record is stored as the tuple `$tuple` with fields in this order.
macro_rules! stored_as_tuple {
    ($name:ident, ($($field:ident: $ty:ty),+)) => {
        impl From<$name> for ($($ty,)+) {
            fn from(r: $name) -> Self {
                ($(r.$field,)+)
            }
        }
        impl From<($($ty,)+)> for $name {
            fn from(($($field,)+): ($($ty,)+)) -> Self {
                $name { $($field),+ }
            }
        }
    };
}

/// One point of the sweep (stored as `[viscosity, wave_speed, v_com, strain, completed]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "(f64, f64, f64, f64, bool)", into = "(f64, f64, f64, f64, bool)")]
pub struct SweepPointOut {
    /// Pa·s.
    pub viscosity: f64,
    /// m/s.
    pub wave_speed: f64,
    /// Plateau v_COM, m/s.
    pub v_com: f64,
    /// Plateau ε.
    pub strain: f64,
    /// Whether the run reached its end.
    pub completed: bool,
}
stored_as_tuple!(SweepPointOut, (viscosity: f64, wave_speed: f64, v_com: f64, strain: f64, completed: bool));

/// The optimal fixed wave at one viscosity (stored as `[viscosity, wave_speed, v_com]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "(f64, f64, f64)", into = "(f64, f64, f64)")]
pub struct Optimum {
    /// Pa·s.
    pub viscosity: f64,
    /// v*, m/s.
    pub wave_speed: f64,
    /// v_COM at v*, m/s.
    pub v_com: f64,
}
stored_as_tuple!(Optimum, (viscosity: f64, wave_speed: f64, v_com: f64));

/// Stage 1: the sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepOut {
    /// Every point.
    pub points: Vec<SweepPointOut>,
    /// v* per viscosity.
    pub optimum: Vec<Optimum>,
    /// Largest leaked fraction of the luminal liquid per point, in `points` order.
    #[serde(default)]
    pub leaked_fraction_max: Vec<f64>,
    /// Liquid particles that crossed the wall per point, in `points` order (NaN: not counted).
    #[serde(default)]
    pub crossings: Vec<f64>,
    /// The scene preset the sweep ran on.
    #[serde(default)]
    pub preset: String,
    /// The points the guard stopped: why and when.
    #[serde(default)]
    pub stopped: Vec<StoppedPoint>,
}

/// A sweep point the guard stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoppedPoint {
    /// Pa·s.
    pub viscosity: f64,
    /// m/s.
    pub wave_speed: f64,
    /// Simulated seconds it ran after settling.
    pub at: f64,
    /// The guard's message.
    pub cause: String,
}

/// One training run (stored as `[name, seed, last, best, iterations]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "(String, u64, f64, f64, usize)", into = "(String, u64, f64, f64, usize)")]
pub struct TrainingRun {
    /// Its directory under `train/`.
    pub name: String,
    /// Run seed.
    pub seed: u64,
    /// Mean episode reward of the last iteration, m/s.
    pub last_mean_reward: f64,
    /// Best mean episode reward of any iteration, m/s.
    pub best_mean_reward: f64,
    /// Iterations completed.
    pub iterations: usize,
}
stored_as_tuple!(TrainingRun, (name: String, seed: u64, last_mean_reward: f64, best_mean_reward: f64, iterations: usize));

/// Stage 2: the training runs and the policy kept.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrainingOut {
    /// Every run.
    pub runs: Vec<TrainingRun>,
    /// The stretch-sensing run kept.
    pub chosen: String,
    /// The omniscient run.
    pub omniscient: String,
    /// The rule that chose, in words.
    pub rule: String,
    /// The episode preset trained on.
    #[serde(default)]
    pub preset: String,
}

/// One run of stage 3 or 4 and what it measured.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunOut {
    /// Its directory name.
    pub label: String,
    /// `adaptive`, `fixed-vstar` or `omniscient`.
    pub controller: String,
    /// Pa·s.
    pub viscosity: f64,
    /// Inflammation degree φ, %.
    pub degree: f64,
    /// Its output directory.
    pub dir: String,
    /// Plateau v_COM, m/s.
    pub v_com: f64,
    /// Plateau v_COM relative to the wall, m/s.
    pub v_com_relative: f64,
    /// Plateau ε.
    pub strain: f64,
    /// Mean wave speed, m/s.
    pub mean_wave_speed: f64,
    /// Mean wave speed after the inflammation's onset, m/s (NaN if none).
    pub mean_wave_after_onset: f64,
    /// Fraction of the time with ε < 6%.
    pub fraction_strain_below_6pct: f64,
    /// The learned stretch threshold (NaN where undefined).
    pub threshold: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// Simulated seconds it ran after settling (its stop time if it stopped).
    #[serde(default)]
    pub simulated_seconds: f64,
    /// The scene preset it ran on.
    #[serde(default)]
    pub preset: String,
}

/// The wall time of one stage (stored as `[stage, seconds]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "(String, f64)", into = "(String, f64)")]
pub struct StageTime {
    /// `sweep`, `train`, `healthy`, `inflamed` or `report`.
    pub stage: String,
    /// Wall seconds.
    pub seconds: f64,
}
stored_as_tuple!(StageTime, (stage: String, seconds: f64));

/// The cost of one scene in the calibration (stored as `[preset, seconds per simulated second]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "(String, f64)", into = "(String, f64)")]
pub struct SceneCost {
    /// The preset calibrated.
    pub preset: String,
    /// Wall seconds per simulated second, one run on this machine's threads.
    pub seconds_per_second: f64,
}
stored_as_tuple!(SceneCost, (preset: String, seconds_per_second: f64));

/// The sound speed a viscosity label stands for (stored as `[viscosity, sound_speed]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "(f64, f64)", into = "(f64, f64)")]
pub struct SoundSpeed {
    /// The label, Pa·s.
    pub viscosity: f64,
    /// c₀, m/s.
    pub sound_speed: f64,
}
stored_as_tuple!(SoundSpeed, (viscosity: f64, sound_speed: f64));

#[cfg(test)]
mod tests {
    use super::*;

    /// The named records keep the array form of the files written before they had names.
    #[test]
    fn records_round_trip_in_their_array_form() {
        let mut r = Results::default();
        r.record("sweep", 1.5);
        r.record("sweep", 2.5);
        r.sound_speeds.push(SoundSpeed { viscosity: 7.85e-3, sound_speed: 0.005 });
        let json = serde_json::to_value(&r).unwrap();
        assert_eq!(json["stage_seconds"], serde_json::json!([["sweep", 2.5]]));
        assert_eq!(json["sound_speeds"], serde_json::json!([[7.85e-3, 0.005]]));
        let back: Results = toml::from_str(&toml::to_string(&r).unwrap()).unwrap();
        assert_eq!(back.stage_seconds, r.stage_seconds);
        let p: SweepPointOut = serde_json::from_str("[0.1, 0.05, 0.01, 0.02, true]").unwrap();
        assert_eq!(p, SweepPointOut { viscosity: 0.1, wave_speed: 0.05, v_com: 0.01, strain: 0.02, completed: true });
    }
}
