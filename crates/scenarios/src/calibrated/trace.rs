//! Recorded paper-scene runs: what the reduced-order model is fitted on and qualified
//! against, one sample per decision interval.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::control::{DECREASE, INCREASE, KEEP};

/// How the wave speed of a recorded run moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ActionPlan {
    /// Every decision keeps the speed: a fixed wave at the run's initial speed.
    Fixed,
    /// A random action sequence drawn from `seed` ([`random_actions`]).
    Random {
        /// Seed of the sequence.
        seed: u64,
    },
    /// A scripted sequence: each segment repeats one action; the decisions after the last
    /// segment keep the speed.
    Scripted {
        /// The segments, in order.
        segments: Vec<ActionSegment>,
    },
}

/// A stretch of a scripted action sequence: one action repeated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ActionSegment {
    /// The action ([`INCREASE`], [`KEEP`] or [`DECREASE`]).
    pub action: usize,
    /// How many decisions it is repeated for.
    pub decisions: usize,
}

/// One paper-scene run to record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunPlan {
    /// Name (unique within a calibration; also the cache file's stem).
    pub name: String,
    /// Liquid viscosity, Pa·s.
    pub viscosity: f64,
    /// Simulated time after settling, s.
    pub duration: f64,
    /// Wave speed at the start of the clock, m/s.
    pub initial_speed: f64,
    /// The actions.
    pub actions: ActionPlan,
    /// Whether the run is held out of the fit (qualification only).
    pub held_out: bool,
}

impl RunPlan {
    /// The action of every decision of the run (`decisions` of them).
    pub fn action_sequence(&self, decisions: usize) -> Vec<usize> {
        match &self.actions {
            ActionPlan::Fixed => vec![KEEP; decisions],
            ActionPlan::Random { seed } => random_actions(*seed, decisions),
            ActionPlan::Scripted { segments } => {
                let mut out: Vec<usize> = segments.iter().flat_map(|s| std::iter::repeat_n(s.action, s.decisions)).collect();
                out.resize(decisions, KEEP);
                out
            }
        }
    }
}

/// A random action sequence that explores the speed range: segments of 5–30 decisions, each
/// with its own drift (up, down or none: P(increase), P(decrease) of 0.7/0.1, 0.1/0.7 or
/// 1/3/1/3), so that within 10 s the speed wanders over several cm/s instead of the ±0.8 cm/s
/// of a uniform random walk.
pub fn random_actions(seed: u64, decisions: usize) -> Vec<usize> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(decisions);
    while out.len() < decisions {
        let length = rng.random_range(5..=30);
        let (up, down) = match rng.random_range(0..3) {
            0 => (0.7, 0.1),
            1 => (0.1, 0.7),
            _ => (1.0 / 3.0, 1.0 / 3.0),
        };
        for _ in 0..length {
            let u: f64 = rng.random();
            out.push(if u < up {
                INCREASE
            } else if u < up + down {
                DECREASE
            } else {
                KEEP
            });
        }
    }
    out.truncate(decisions);
    out
}

/// A recorded run: sample `k` is taken at decision `k` (time `k·decision_interval`), just
/// before its action; the last sample is the end of the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// What was run.
    pub plan: RunPlan,
    /// Time between decisions, s.
    pub decision_interval: f64,
    /// Axial pitch of the rings, m (the actuator's section advances by whole rings).
    pub axial_pitch: f64,
    /// Number of stretch sensors of the receiving segment.
    pub sensors: usize,
    /// The action of each decision (one fewer than the samples).
    pub actions: Vec<usize>,
    /// Wave speed during the interval after each decision, m/s (one fewer than the samples).
    pub wave_speed: Vec<f64>,
    /// Wave front position x_c at each sample, m.
    pub wave_position: Vec<f64>,
    /// Mean receiving-segment strain at each sample (the stretch sensors' mean).
    pub strain: Vec<f64>,
    /// Luminal centre of mass (axial) at each sample, m.
    pub com: Vec<f64>,
    /// Wall-clock seconds the run took.
    pub wall_seconds: f64,
}

impl Trace {
    /// Number of decision intervals.
    pub fn intervals(&self) -> usize {
        self.wave_speed.len()
    }

    /// v_COM over each decision interval, m/s.
    pub fn com_velocity(&self) -> Vec<f64> {
        self.com.windows(2).map(|w| (w[1] - w[0]) / self.decision_interval).collect()
    }
}
