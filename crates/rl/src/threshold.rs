//! "Speed up below a strain threshold, slow down above it": a test environment whose
//! optimal policy is a threshold on the sensed stretch, the behaviour the paper's network
//! learned (cut the speed when ε reaches ~6 %, docs/model.md §7).
//!
//! A speed `v ∈ {0, …, n}` (in steps of Δv) starts uniformly at random in `0..=n` (drawn from
//! the reset seed, as the peristalsis environment's random initial speed); actions 0/1/2
//! raise, keep, lower it by one step (clamped). The wall's strain grows with the speed,
//! `ε(v) = ε_max · v/n`, and `N` sensors report `oᵢ = ε + σ ξᵢ`, `ξᵢ ~ N(0, 1)`. Each step
//! pays the transport `v/n` while the wall is within its threshold, `ε ≤ ε*`, and `−v/n`
//! beyond it (an overstretched wall lets content flow back, the paper's "past v* backflow
//! lowers v_COM"). The optimum is therefore to raise the speed while `ε < ε*` and lower it
//! while `ε > ε*` ([`StrainThreshold::threshold_speed`] is kept): a policy map
//! P(increase) − P(decrease) against ε that changes sign at `ε*`.

use crate::env::{Environment, EnvironmentFactory, NoContext, Observation, Step};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Parameters of [`StrainThreshold`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StrainThresholdConfig {
    /// Largest speed `n`, in speed steps. Default 20. Range ≥ 2.
    pub max_speed: u32,
    /// Strain at the largest speed, ε_max. Default 0.12. Range > 0.
    pub max_strain: f64,
    /// Threshold ε*. Default 0.06 (the paper's ~6 %). Range (0, max_strain).
    pub threshold: f64,
    /// Decisions per episode. Default 30. Range ≥ 1.
    pub horizon: usize,
    /// Decisions at the start of an episode that pay no reward. Default 10 (the largest
    /// distance from a start to the threshold speed). Range [0, horizon).
    pub reward_delay: usize,
    /// Sensors `N`. Default 8. Range ≥ 1.
    pub sensors: usize,
    /// Sensor noise σ (strain). Default 0.002. Range ≥ 0.
    pub noise: f64,
}

impl Default for StrainThresholdConfig {
    fn default() -> Self {
        Self { max_speed: 20, max_strain: 0.12, threshold: 0.06, horizon: 30, reward_delay: 10, sensors: 8, noise: 0.002 }
    }
}

/// Why the environment refused something.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThresholdError {
    /// An action outside 0..3.
    #[error("action {0} is not one of 0 (increase), 1 (keep), 2 (decrease)")]
    InvalidAction(usize),
    /// A configuration field out of range.
    #[error("invalid threshold-environment configuration: {0}")]
    InvalidConfig(&'static str),
}

/// The strain-threshold environment (see the module docs).
#[derive(Debug, Clone)]
pub struct StrainThreshold {
    config: StrainThresholdConfig,
    speed: u32,
    t: usize,
    rng: StdRng,
}

impl StrainThreshold {
    /// A new environment (call `reset` before `step`).
    pub fn new(config: StrainThresholdConfig) -> Result<Self, ThresholdError> {
        let c = config;
        if c.max_speed < 2 || c.horizon == 0 || c.sensors == 0 || c.reward_delay >= c.horizon {
            return Err(ThresholdError::InvalidConfig("max_speed must be ≥ 2, horizon and sensors ≥ 1, reward_delay < horizon"));
        }
        if !(c.max_strain.is_finite() && c.max_strain > 0.0 && c.threshold > 0.0 && c.threshold < c.max_strain) {
            return Err(ThresholdError::InvalidConfig("need 0 < threshold < max_strain"));
        }
        if !(c.noise.is_finite() && c.noise >= 0.0) {
            return Err(ThresholdError::InvalidConfig("noise must be finite and ≥ 0"));
        }
        Ok(Self { config, speed: 0, t: 0, rng: StdRng::seed_from_u64(0) })
    }

    /// The wall strain at speed step `v`.
    pub fn strain(&self, v: u32) -> f64 {
        self.config.max_strain * f64::from(v) / f64::from(self.config.max_speed)
    }

    /// The speed the optimal policy settles at: the largest with ε ≤ ε*.
    pub fn threshold_speed(&self) -> u32 {
        (0..=self.config.max_speed).filter(|&v| self.strain(v) <= self.config.threshold).max().unwrap_or(0)
    }

    fn observe(&mut self) -> Observation {
        let e = self.strain(self.speed);
        (0..self.config.sensors)
            .map(|_| {
                let xi: f64 = StandardNormal.sample(&mut self.rng);
                e + self.config.noise * xi
            })
            .collect()
    }
}

impl Environment for StrainThreshold {
    type Error = ThresholdError;

    fn num_actions(&self) -> usize {
        3
    }

    fn reset(&mut self, seed: u64) -> Result<Observation, ThresholdError> {
        self.rng = StdRng::seed_from_u64(seed);
        self.speed = self.rng.random_range(0..=self.config.max_speed);
        self.t = 0;
        Ok(self.observe())
    }

    fn step(&mut self, action: usize) -> Result<Step, ThresholdError> {
        self.speed = match action {
            0 => (self.speed + 1).min(self.config.max_speed),
            1 => self.speed,
            2 => self.speed.saturating_sub(1),
            a => return Err(ThresholdError::InvalidAction(a)),
        };
        self.t += 1;
        let transport = f64::from(self.speed) / f64::from(self.config.max_speed);
        let reward = if self.t <= self.config.reward_delay {
            0.0
        } else if self.strain(self.speed) <= self.config.threshold {
            transport
        } else {
            -transport
        };
        Ok(Step { obs: self.observe(), reward, terminated: false, truncated: self.t >= self.config.horizon })
    }
}

/// Builds [`StrainThreshold`] environments (no per-iteration context).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StrainThresholdFactory {
    /// Environment parameters.
    pub config: StrainThresholdConfig,
}

impl EnvironmentFactory for StrainThresholdFactory {
    type Env = StrainThreshold;
    type Context = NoContext;

    fn context(&self, _: usize, _: &mut StdRng) -> NoContext {
        NoContext
    }

    fn create(&self, _: &NoContext) -> Result<StrainThreshold, ThresholdError> {
        StrainThreshold::new(self.config)
    }
}
