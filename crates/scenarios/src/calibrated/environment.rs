//! The reduced-order model as a training environment, with the interface of
//! [`crate::environment::PeristalsisEnvironment`]: the same observation (the receiving
//! segment's stretch sensors: every sensor reports the model's mean strain ε, which is exactly
//! what the ENS network's mean pooling sees), the same actions (0/1/2: v_WAVE + Δv, keep,
//! − Δv, through [`SpeedRule::apply`]), the same reward (the content's displacement over the
//! decision divided by the episode duration, so the return is v_COM over the episode), the same
//! initial speeds ([`InitialSpeed::draw`] from the reset seed) and the same context (the
//! iteration's viscosity, log-uniform in the factory's range).
//!
//! A step costs one dot product per output (about a hundred regressors): microseconds, where
//! the paper scene costs minutes of one core per decision. The model is deterministic: an
//! episode depends on its reset seed only through the initial speed, as the physics does.

use super::model::{ModelState, ReducedModel};
use crate::control::SpeedRule;
use crate::environment::{InitialSpeed, Viscosity};
use peristalsis_rl::{Environment, EnvironmentFactory, Observation, Step};
use rand::rngs::StdRng;
use std::sync::Arc;

/// Why a calibrated episode failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CalibratedError {
    /// `step` before `reset`.
    #[error("step called before reset")]
    NotReset,
    /// The episode settings do not fit the model.
    #[error("{0}")]
    Settings(String),
}

/// The episode settings of a calibrated environment.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibratedSettings {
    /// Episode duration, s (a whole number of the model's decision intervals).
    pub duration: f64,
    /// The wave speed each episode starts at.
    pub initial_speed: InitialSpeed,
    /// The speed rule.
    pub rule: SpeedRule,
    /// Number of stretch sensors the observation has (the paper scene's receiving segment).
    pub sensors: usize,
}

/// One episode of the reduced-order model.
#[derive(Debug, Clone)]
pub struct CalibratedEnvironment {
    model: Arc<ReducedModel>,
    viscosity: f64,
    settings: CalibratedSettings,
    decisions: usize,
    state: Option<(ModelState, f64, usize)>,
}

impl CalibratedEnvironment {
    /// An environment for one viscosity (Pa·s); the duration must be a whole number of the
    /// model's decision intervals.
    pub fn new(model: Arc<ReducedModel>, viscosity: f64, settings: CalibratedSettings) -> Result<Self, CalibratedError> {
        let ratio = settings.duration / model.decision_interval;
        if !(ratio.is_finite() && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-9) {
            return Err(CalibratedError::Settings(format!(
                "episode duration {} s is not a whole number of the calibration's decision interval {} s",
                settings.duration, model.decision_interval
            )));
        }
        if settings.sensors == 0 {
            return Err(CalibratedError::Settings("sensors = 0: the observation needs at least one stretch sensor".into()));
        }
        Ok(Self { model, viscosity, settings, decisions: ratio.round() as usize, state: None })
    }

    /// The wave speed now, m/s (0 before a reset).
    pub fn wave_speed(&self) -> f64 {
        self.state.as_ref().map_or(0.0, |s| s.1)
    }

    /// The model state now.
    pub fn state(&self) -> Option<&ModelState> {
        self.state.as_ref().map(|s| &s.0)
    }

    fn observation(&self, strain: f64) -> Observation {
        vec![strain; self.settings.sensors]
    }
}

impl Environment for CalibratedEnvironment {
    type Error = CalibratedError;

    fn num_actions(&self) -> usize {
        3
    }

    fn reset(&mut self, seed: u64) -> Result<Observation, CalibratedError> {
        let state = self.model.start(self.viscosity);
        let speed = self.settings.initial_speed.draw(seed, &self.settings.rule);
        let obs = self.observation(state.strain());
        self.state = Some((state, speed, 0));
        Ok(obs)
    }

    fn step(&mut self, action: usize) -> Result<Step, CalibratedError> {
        let (state, speed, done) = self.state.as_mut().ok_or(CalibratedError::NotReset)?;
        *speed = self.settings.rule.apply(action, *speed);
        let w = self.model.advance(state, *speed);
        *done += 1;
        let reward = w * self.model.decision_interval / self.settings.duration;
        let terminated = *done >= self.decisions;
        let strain = state.strain();
        Ok(Step { obs: self.observation(strain), reward, terminated, truncated: false })
    }
}

/// Creates calibrated episodes; draws one viscosity per iteration, log-uniformly.
#[derive(Debug, Clone)]
pub struct CalibratedFactory {
    /// The model.
    pub model: Arc<ReducedModel>,
    /// Episode settings.
    pub settings: CalibratedSettings,
    /// Viscosity range drawn log-uniformly, Pa·s.
    pub viscosity_range: (f64, f64),
}

impl EnvironmentFactory for CalibratedFactory {
    type Env = CalibratedEnvironment;
    type Context = Viscosity;

    fn context(&self, _iteration: usize, rng: &mut StdRng) -> Viscosity {
        Viscosity::log_uniform(self.viscosity_range, rng)
    }

    fn create(&self, context: &Viscosity) -> Result<CalibratedEnvironment, CalibratedError> {
        CalibratedEnvironment::new(self.model.clone(), context.0, self.settings.clone())
    }
}
