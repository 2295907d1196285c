//! "Reach the target speed": a toy environment with a known optimal return.
//!
//! A speed `v ∈ {0, …, v_max}` starts at 0 (as the wave speed does); action 0 raises it by
//! one, 1 keeps it, 2 lowers it (clamped), the actions of the peristalsis network. Each
//! step pays `r = max(0, 1 − |v − v*|/w)` after the action, for a target `v*` drawn per
//! iteration (the stand-in for the iteration's viscosity). The observation is `N` noisy
//! sensors of the scaled error, `oᵢ = (v − v*)/w + σ ξᵢ`, `ξᵢ ~ N(0, 1)`, so the ENS
//! network's mean pooling has something to average.
//!
//! The optimal policy raises the speed until `v = v*` and keeps it: with horizon `H`,
//! `G* = Σ_{t=1}^{H} max(0, 1 − (v* − min(t, v*))/w)` ([`TargetSpeed::optimal_return`]).

use crate::env::{Environment, EnvironmentFactory, Observation, Step};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Parameters of [`TargetSpeed`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TargetSpeedConfig {
    /// Largest speed, in speed steps. Default 20. Range ≥ 1.
    pub max_speed: u32,
    /// Width `w` of the reward window, speed steps. Default 5. Range > 0.
    pub window: f64,
    /// Decisions per episode `H`. Default 30. Range ≥ 1.
    pub horizon: usize,
    /// Sensors `N` in the observation. Default 8. Range ≥ 1.
    pub sensors: usize,
    /// Sensor noise σ (in units of the scaled error). Default 0.05. Range ≥ 0.
    pub noise: f64,
}

impl Default for TargetSpeedConfig {
    fn default() -> Self {
        Self { max_speed: 20, window: 5.0, horizon: 30, sensors: 8, noise: 0.05 }
    }
}

/// Why the toy environment refused something.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ToyError {
    /// An action outside 0..3.
    #[error("action {0} is not one of 0 (increase), 1 (keep), 2 (decrease)")]
    InvalidAction(usize),
    /// A target above the largest speed.
    #[error("target speed {target} is above the largest speed {max_speed}")]
    TargetOutOfRange {
        /// Target asked for.
        target: u32,
        /// Largest speed.
        max_speed: u32,
    },
    /// A configuration field out of range.
    #[error("invalid toy configuration: {0}")]
    InvalidConfig(&'static str),
}

/// The target-speed environment (see the module docs).
#[derive(Debug, Clone)]
pub struct TargetSpeed {
    config: TargetSpeedConfig,
    target: u32,
    speed: u32,
    t: usize,
    rng: StdRng,
}

impl TargetSpeed {
    /// An environment with target speed `target`.
    pub fn new(config: TargetSpeedConfig, target: u32) -> Result<Self, ToyError> {
        if config.max_speed == 0 || config.horizon == 0 || config.sensors == 0 {
            return Err(ToyError::InvalidConfig("max_speed, horizon and sensors must be ≥ 1"));
        }
        if !(config.window.is_finite() && config.window > 0.0 && config.noise.is_finite() && config.noise >= 0.0) {
            return Err(ToyError::InvalidConfig("window must be > 0 and noise ≥ 0"));
        }
        if target > config.max_speed {
            return Err(ToyError::TargetOutOfRange { target, max_speed: config.max_speed });
        }
        Ok(Self { config, target, speed: 0, t: 0, rng: StdRng::seed_from_u64(0) })
    }

    fn reward_at(&self, speed: u32) -> f64 {
        (1.0 - (f64::from(speed) - f64::from(self.target)).abs() / self.config.window).max(0.0)
    }

    /// The optimal return `G*` (module docs).
    pub fn optimal_return(&self) -> f64 {
        (1..=self.config.horizon).map(|t| self.reward_at((t as u32).min(self.target))).sum()
    }

    fn observe(&mut self) -> Observation {
        let e = (f64::from(self.speed) - f64::from(self.target)) / self.config.window;
        (0..self.config.sensors)
            .map(|_| {
                let xi: f64 = StandardNormal.sample(&mut self.rng);
                e + self.config.noise * xi
            })
            .collect()
    }
}

impl Environment for TargetSpeed {
    type Error = ToyError;

    fn num_actions(&self) -> usize {
        3
    }

    fn reset(&mut self, seed: u64) -> Result<Observation, ToyError> {
        self.rng = StdRng::seed_from_u64(seed);
        self.speed = 0;
        self.t = 0;
        Ok(self.observe())
    }

    fn step(&mut self, action: usize) -> Result<Step, ToyError> {
        self.speed = match action {
            0 => (self.speed + 1).min(self.config.max_speed),
            1 => self.speed,
            2 => self.speed.saturating_sub(1),
            a => return Err(ToyError::InvalidAction(a)),
        };
        self.t += 1;
        let reward = self.reward_at(self.speed);
        Ok(Step { obs: self.observe(), reward, terminated: false, truncated: self.t >= self.config.horizon })
    }
}

/// The iteration context of [`TargetSpeedFactory`]: the target speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target(pub u32);

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "target={}", self.0)
    }
}

/// Builds [`TargetSpeed`] environments with a target drawn uniformly from
/// `min_target..=max_target` per iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetSpeedFactory {
    /// Environment parameters.
    pub config: TargetSpeedConfig,
    /// Smallest target drawn.
    pub min_target: u32,
    /// Largest target drawn.
    pub max_target: u32,
}

impl EnvironmentFactory for TargetSpeedFactory {
    type Env = TargetSpeed;
    type Context = Target;

    fn context(&self, _: usize, rng: &mut StdRng) -> Target {
        Target(rng.random_range(self.min_target..=self.max_target.max(self.min_target)))
    }

    fn create(&self, context: &Target) -> Result<TargetSpeed, ToyError> {
        TargetSpeed::new(self.config, context.0)
    }
}
