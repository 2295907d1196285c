//! The one place where the physics meets the learning: a coupled world as a
//! [`peristalsis_rl::Environment`] (model-spec 5).
//!
//! An episode: build the world for the iteration's viscosity, settle it (actuator off),
//! start from rest (v_WAVE = 0), then one decision every `decision_interval` (0.1 s): the
//! action changes v_WAVE by ±Δv or keeps it, the world advances to the next decision, and the
//! reward is the luminal centre of mass's axial displacement over that interval divided by
//! the episode duration — so an episode's return is v_COM over the episode. The observation
//! is the receiving segment's (perceived) strains, or the omniscient input.
//!
//! The iteration's context is the viscosity, drawn log-uniformly in [7.8e-3, 7.8e-1] Pa·s
//! (the paper says only "random").

use crate::control::{Sensors, SpeedRule};
use peristalsis_coupling::{Simulation, StepError};
use peristalsis_enteric_nn::NnError;
use peristalsis_rl::{Environment, EnvironmentFactory, Observation, Step};
use rand::rngs::StdRng;
use rand::Rng;
use std::fmt;
use std::sync::Arc;

/// Builds a world for a viscosity (Pa·s); the error is boxed so any builder fits.
pub type WorldBuilder = Arc<dyn Fn(f64) -> Result<Box<dyn Simulation>, Box<dyn std::error::Error + Send + Sync>> + Send + Sync>;

/// Why an episode failed.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    /// The world could not be built.
    #[error("building the world (viscosity {viscosity} Pa·s): {source}")]
    Build {
        /// The viscosity.
        viscosity: f64,
        /// The builder's error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The physics stopped (guard tripped, non-finite state).
    #[error("physics: {0}")]
    Step(#[from] StepError),
    /// The network's input was invalid.
    #[error("sensors: {0}")]
    Sensors(#[from] NnError),
    /// `step` before `reset`.
    #[error("step called before reset")]
    NotReset,
}

/// The episode settings shared by all episodes.
#[derive(Debug, Clone)]
pub struct EpisodeSettings {
    /// Episode duration after settling, s. Default 5 (model-spec 5).
    pub duration: f64,
    /// Settling before the clock starts, s.
    pub settle: f64,
    /// Decision interval, s. Default 0.1.
    pub decision_interval: f64,
    /// Speed rule.
    pub rule: SpeedRule,
    /// What the network sees.
    pub sensors: Sensors,
}

/// A coupled world as an RL environment.
pub struct PeristalsisEnvironment {
    builder: WorldBuilder,
    viscosity: f64,
    settings: EpisodeSettings,
    sim: Option<Box<dyn Simulation>>,
    com: f64,
}

impl PeristalsisEnvironment {
    /// An environment for one viscosity.
    pub fn new(builder: WorldBuilder, viscosity: f64, settings: EpisodeSettings) -> Self {
        Self { builder, viscosity, settings, sim: None, com: 0.0 }
    }

    /// The world of the current episode.
    pub fn simulation(&self) -> Option<&dyn Simulation> {
        self.sim.as_deref()
    }
}

impl Environment for PeristalsisEnvironment {
    type Error = EnvironmentError;

    fn num_actions(&self) -> usize {
        3
    }

    fn reset(&mut self, _seed: u64) -> Result<Observation, EnvironmentError> {
        // The physics is deterministic: the episode's randomness is in the sampled actions,
        // which the trainer draws from its own seeded stream.
        let mut sim = (self.builder)(self.viscosity).map_err(|source| EnvironmentError::Build { viscosity: self.viscosity, source })?;
        sim.settle(self.settings.settle)?;
        sim.actuator_mut().wave_speed = 0.0;
        self.com = sim.luminal_com();
        let obs = self.settings.sensors.observe(sim.as_ref())?;
        self.sim = Some(sim);
        Ok(obs)
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvironmentError> {
        let sim = self.sim.as_mut().ok_or(EnvironmentError::NotReset)?;
        let v = self.settings.rule.apply(action, sim.actuator().wave_speed);
        sim.actuator_mut().wave_speed = v;
        let steps = ((self.settings.decision_interval / sim.time_step()).round() as u64).max(1);
        for _ in 0..steps {
            sim.step()?;
        }
        let com = sim.luminal_com();
        let reward = (com - self.com) / self.settings.duration;
        self.com = com;
        let terminated = sim.time() >= self.settings.duration - 0.5 * sim.time_step();
        let obs = self.settings.sensors.observe(sim.as_ref())?;
        Ok(Step { obs, reward, terminated, truncated: false })
    }
}

/// The viscosity of a training iteration (displayed in the learning curve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscosity(pub f64);

impl fmt::Display for Viscosity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.4e} Pa·s", self.0)
    }
}

/// Creates one environment per episode; draws one viscosity per iteration.
pub struct PeristalsisFactory {
    /// World builder.
    pub builder: WorldBuilder,
    /// Episode settings.
    pub settings: EpisodeSettings,
    /// Viscosity range drawn log-uniformly, Pa·s. Default [7.8e-3, 7.8e-1].
    pub viscosity_range: (f64, f64),
}

impl EnvironmentFactory for PeristalsisFactory {
    type Env = PeristalsisEnvironment;
    type Context = Viscosity;

    fn context(&self, _iteration: usize, rng: &mut StdRng) -> Viscosity {
        let (lo, hi) = self.viscosity_range;
        let u: f64 = rng.random();
        Viscosity((lo.ln() + u * (hi.ln() - lo.ln())).exp())
    }

    fn create(&self, context: &Viscosity) -> Result<PeristalsisEnvironment, EnvironmentError> {
        Ok(PeristalsisEnvironment::new(self.builder.clone(), context.0, self.settings.clone()))
    }
}
