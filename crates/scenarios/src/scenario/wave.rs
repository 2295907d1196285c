//! `[wave]`: how the wave speed is controlled, and the controller it builds
//! ([`WaveSpec::controller`]; the whole path is in the [`crate::control`] module docs).

use super::InflammationSpec;
use crate::control::{DecisionStep, Perception, PolicyController, Sensors, SpeedRule, WaveControl};
use peristalsis_core::paper;
use peristalsis_enteric_nn::Network;
use peristalsis_rl::ActionSelection;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

fn default_decision_interval() -> f64 {
    paper::DECISION_INTERVAL
}
fn default_delta_v() -> f64 {
    paper::WAVE_SPEED_STEP
}
fn default_speed_max() -> f64 {
    paper::MAX_WAVE_SPEED
}
fn default_true() -> bool {
    true
}

/// `[wave]`: how the wave speed v_WAVE is controlled, tagged by `control`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "control", rename_all = "kebab-case", deny_unknown_fields)]
pub enum WaveSpec {
    /// `control = "fixed"`: a constant wave speed.
    Fixed {
        /// v_WAVE, m/s. Required; range [−1, 1] (negative: the wave runs backwards).
        speed: f64,
    },
    /// `control = "ramp"`: v_WAVE goes linearly from `ramp_from` to `ramp_to` over
    /// `ramp_duration`, then stays at `ramp_to`.
    Ramp {
        /// Start speed, m/s. Required; range [−1, 1].
        ramp_from: f64,
        /// End speed, m/s. Required; range [−1, 1].
        ramp_to: f64,
        /// Ramp length, s. Required; range (0, 1e6].
        ramp_duration: f64,
    },
    /// `control = "policy"`: the ENS network decides every `decision_interval` to raise,
    /// keep or lower v_WAVE by `delta_v` (docs/model.md §4), v_WAVE clamped to
    /// [`speed_min`, `speed_max`] and starting at `speed_min` (0 by default: from rest).
    Policy {
        /// Path of the policy JSON file (relative paths: relative to the working directory of
        /// the run). Default none = supplied by the caller (the trainer during training; a
        /// runner must be given one).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        policy: Option<PathBuf>,
        /// Time between decisions, s. Default 0.1; range (0, duration].
        #[serde(default = "default_decision_interval")]
        decision_interval: f64,
        /// Speed change of one action, m/s. Default 1e-3; range (0, 1].
        #[serde(default = "default_delta_v")]
        delta_v: f64,
        /// Lowest wave speed, m/s. Default 0; range [0, speed_max).
        #[serde(default)]
        speed_min: f64,
        /// Highest wave speed, m/s. Default 0.1; range (speed_min, 1].
        #[serde(default = "default_speed_max")]
        speed_max: f64,
        /// Take the most probable action (true) or sample the softmax with the scenario's
        /// seed (false, as during training). Default true.
        #[serde(default = "default_true")]
        greedy: bool,
        /// Wave speed at the start of the clock, m/s (e.g. to evaluate a policy trained
        /// from random initial speeds at one of them). Default none = `speed_min` (from
        /// rest, the paper); range [speed_min, speed_max].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        initial_speed: Option<f64>,
    },
}

impl WaveSpec {
    /// A policy control with every optional field at its default and the given policy file.
    pub fn policy(policy: Option<PathBuf>) -> Self {
        WaveSpec::Policy {
            policy,
            decision_interval: default_decision_interval(),
            delta_v: default_delta_v(),
            speed_min: 0.0,
            speed_max: default_speed_max(),
            greedy: true,
            initial_speed: None,
        }
    }

    /// The wave speed at the start of the clock, m/s: the fixed speed, the ramp start, or
    /// for a policy its `initial_speed`, by default `speed_min` (0 by default).
    pub fn initial_speed(&self) -> f64 {
        match *self {
            WaveSpec::Fixed { speed } => speed,
            WaveSpec::Ramp { ramp_from, .. } => ramp_from,
            WaveSpec::Policy { speed_min, initial_speed, .. } => initial_speed.unwrap_or(speed_min),
        }
    }

    /// The largest |v_WAVE| this control can reach, m/s.
    pub fn max_speed(&self) -> f64 {
        match *self {
            WaveSpec::Fixed { speed } => speed.abs(),
            WaveSpec::Ramp { ramp_from, ramp_to, .. } => ramp_from.abs().max(ramp_to.abs()),
            WaveSpec::Policy { speed_max, .. } => speed_max,
        }
    }

    /// The speed rule of a policy control (`None` for fixed and ramp controls).
    pub fn rule(&self) -> Option<SpeedRule> {
        match *self {
            WaveSpec::Policy { delta_v, speed_min, speed_max, .. } => Some(SpeedRule { delta_v, speed_min, speed_max }),
            _ => None,
        }
    }

    /// The controller of this `[wave]` (the start of the path in the [`crate::control`]
    /// module docs). A policy control gets its network from `network`, which is given the
    /// file the spec names (if any) and is called for policy controls only; its sensors are
    /// those the network's shape implies ([`Perception::of_network`]: pooled stretch sensors
    /// for the ENS network, the position input for an unpooled one-input network, position and
    /// motion for an unpooled two-input one) under `inflammation`, and `seed` drives sampled
    /// decisions (`greedy = false`).
    pub fn controller<E>(
        &self,
        network: impl FnOnce(Option<&Path>) -> Result<Network, E>,
        inflammation: Option<&InflammationSpec>,
        seed: u64,
    ) -> Result<WaveControl, E> {
        Ok(match self {
            WaveSpec::Fixed { speed } => WaveControl::Fixed(*speed),
            WaveSpec::Ramp { ramp_from, ramp_to, ramp_duration } => {
                WaveControl::Ramp { from: *ramp_from, to: *ramp_to, duration: *ramp_duration }
            }
            WaveSpec::Policy { policy, greedy, decision_interval, .. } => {
                let network = network(policy.as_deref())?;
                let sensors = Sensors::new(Perception::of_network(&network), inflammation.cloned());
                let selection = if *greedy { ActionSelection::Greedy } else { ActionSelection::Sample };
                let rule = self.rule().unwrap_or_default();
                WaveControl::Policy {
                    controller: Box::new(PolicyController::new(network, sensors, selection, seed)),
                    decisions: DecisionStep { rule, interval: *decision_interval },
                    initial_speed: self.initial_speed(),
                }
            }
        })
    }
}
