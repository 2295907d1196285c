//! The one place where the physics meets the learning: a coupled world as a
//! [`peristalsis_rl::Environment`] (docs/model.md §5).
//!
//! An episode: build the world for the iteration's viscosity, settle it and start the wave
//! ([`crate::control::start_episode`], as a run does: wave at rest and force off while the
//! wall settles, then x_c = 0) at the episode's initial wave speed ([`InitialSpeed`]: from rest, v_WAVE = 0, in
//! the paper; or drawn uniformly per episode from the reset seed, i.e. from the run seed,
//! the iteration and the episode index), then one decision every `decision_interval` (0.1 s;
//! [`crate::control::DecisionStep`], the one a run takes): the action changes v_WAVE by ±Δv
//! or keeps it, the world advances to the next decision, and the
//! reward is the luminal centre of mass's axial displacement over that interval divided by
//! the episode duration — so an episode's return is v_COM over the episode. The observation
//! is the receiving segment's (perceived) strains, or the omniscient input.
//!
//! The iteration's context is the viscosity, drawn log-uniformly in
//! [`paper::TRAINING_VISCOSITY_RANGE`] = [7.8e-3, 7.8e-1] Pa·s (docs/model.md §5: the paper
//! says only "random").
//!
//! A guard trip of the world (any [`StepError`]: leak, runaway, density error, non-finite
//! state) ends only its episode: `step` returns a truncated [`Step`] with the reward earned
//! up to the last good physics step, and [`Environment::guard_trip`] says why.

use crate::control::{start_episode, DecisionStep, Sensors, SpeedRule};
use peristalsis_coupling::{Simulation, StepError};
use peristalsis_enteric_nn::NnError;
use peristalsis_rl::{Environment, EnvironmentFactory, Observation, Step};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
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

/// The wave speed an episode starts at (after settling), m/s.
///
/// In a training config: a number (`initial_speed = 0.0`) or a range
/// (`initial_speed = { min = 0.0, max = 0.1 }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum InitialSpeed {
    /// Every episode starts at this speed, m/s. The paper: 0 (from rest).
    Fixed(f64),
    /// Each episode draws its speed uniformly in [min, max] m/s from its reset seed
    /// (run seed, iteration, episode index), rounded to a whole number of Δv so that the
    /// ±Δv actions reach the same speed grid as from rest.
    Uniform {
        /// Lowest initial speed, m/s.
        min: f64,
        /// Highest initial speed, m/s.
        max: f64,
    },
}

impl Default for InitialSpeed {
    fn default() -> Self {
        InitialSpeed::Fixed(0.0)
    }
}

impl std::str::FromStr for InitialSpeed {
    type Err = String;

    /// `V` (a fixed speed) or `MIN:MAX` (uniform), m/s, as the command line spells it.
    fn from_str(text: &str) -> Result<Self, String> {
        let num = |t: &str| t.trim().parse::<f64>().map_err(|e| format!("`{t}`: {e} (give V or MIN:MAX in m/s)"));
        match text.split_once(':') {
            Some((a, b)) => Ok(InitialSpeed::Uniform { min: num(a)?, max: num(b)? }),
            None => Ok(InitialSpeed::Fixed(num(text)?)),
        }
    }
}

impl InitialSpeed {
    /// The initial speed of an episode reset with `seed`, on the grid of `rule.delta_v`,
    /// clamped to [`rule.speed_min`, `rule.speed_max`].
    pub fn draw(&self, seed: u64, rule: &SpeedRule) -> f64 {
        let v = match *self {
            InitialSpeed::Fixed(v) => return v.clamp(rule.speed_min, rule.speed_max),
            InitialSpeed::Uniform { min, max } => {
                let u: f64 = StdRng::seed_from_u64(seed).random();
                min + u * (max - min)
            }
        };
        ((v / rule.delta_v).round() * rule.delta_v).clamp(rule.speed_min, rule.speed_max)
    }

    /// The highest speed it can give, m/s.
    pub fn max(&self) -> f64 {
        match *self {
            InitialSpeed::Fixed(v) => v,
            InitialSpeed::Uniform { max, .. } => max,
        }
    }

    /// Checks the values against the speed range [`speed_min`, `speed_max`] of the wave;
    /// the error names `field` and the limit.
    pub fn validate(&self, field: &str, speed_min: f64, speed_max: f64) -> Result<(), String> {
        let in_range = |v: f64| v.is_finite() && (speed_min..=speed_max).contains(&v);
        match *self {
            InitialSpeed::Fixed(v) if !in_range(v) => {
                Err(format!("{field} = {v} m/s: must lie in the wave's speed range [{speed_min}, {speed_max}] m/s"))
            }
            InitialSpeed::Uniform { min, max } if !(in_range(min) && in_range(max) && min <= max) => Err(format!(
                "{field} = {{ min = {min}, max = {max} }} m/s: need speed_min = {speed_min} ≤ min ≤ max ≤ speed_max = {speed_max} m/s"
            )),
            _ => Ok(()),
        }
    }
}

impl fmt::Display for InitialSpeed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            InitialSpeed::Fixed(v) => write!(f, "{} cm/s", 100.0 * v),
            InitialSpeed::Uniform { min, max } => write!(f, "uniform in [{}, {}] cm/s", 100.0 * min, 100.0 * max),
        }
    }
}

/// The episode settings shared by all episodes.
#[derive(Debug, Clone)]
pub struct EpisodeSettings {
    /// Episode duration after settling, s. Default 5 (docs/model.md §5).
    pub duration: f64,
    /// Settling before the clock starts, s.
    pub settle: f64,
    /// Decision interval, s. Default 0.1.
    pub decision_interval: f64,
    /// The wave speed each episode starts at. Default 0 (from rest, the paper).
    pub initial_speed: InitialSpeed,
    /// Speed rule.
    pub rule: SpeedRule,
    /// What the network sees.
    pub sensors: Sensors,
}

impl EpisodeSettings {
    /// The decision step of an episode: the speed rule and the decision interval (the
    /// one a run takes too, [`crate::control`]).
    pub fn decision_step(&self) -> DecisionStep {
        DecisionStep { rule: self.rule, interval: self.decision_interval }
    }
}

/// A coupled world as an RL environment.
pub struct PeristalsisEnvironment {
    builder: WorldBuilder,
    viscosity: f64,
    settings: EpisodeSettings,
    sim: Option<Box<dyn Simulation>>,
    com: f64,
    trip: Option<String>,
}

impl PeristalsisEnvironment {
    /// An environment for one viscosity.
    pub fn new(builder: WorldBuilder, viscosity: f64, settings: EpisodeSettings) -> Self {
        Self { builder, viscosity, settings, sim: None, com: 0.0, trip: None }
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

    fn reset(&mut self, seed: u64) -> Result<Observation, EnvironmentError> {
        // The physics is deterministic: the episode's randomness is its initial speed (drawn
        // from `seed`) and the sampled actions, which the trainer draws from its own stream.
        // A failure here (the world cannot be built, or trips at rest while settling) is not
        // something a policy caused: it stays an error.
        let mut sim = (self.builder)(self.viscosity).map_err(|source| EnvironmentError::Build { viscosity: self.viscosity, source })?;
        start_episode(sim.as_mut(), self.settings.settle, self.settings.initial_speed.draw(seed, &self.settings.rule))?;
        self.com = sim.luminal_com();
        self.trip = None;
        self.settings.sensors.restart();
        let obs = self.settings.sensors.observe(sim.as_ref())?;
        self.sim = Some(sim);
        Ok(obs)
    }

    fn step(&mut self, action: usize) -> Result<Step, EnvironmentError> {
        let sim = self.sim.as_mut().ok_or(EnvironmentError::NotReset)?;
        let decision = self.settings.decision_step();
        decision.act(sim.as_mut(), action);
        let steps = decision.steps(sim.time_step());
        let mut last_good_com = self.com;
        for _ in 0..steps {
            match sim.step() {
                Ok(stats) => last_good_com = stats.luminal_com,
                Err(e) => {
                    // The guard tripped: the world is no longer trustworthy, but what it did
                    // up to the last good step stands. The observation is never acted on (the
                    // episode ends): zeros of the sensors' length.
                    self.trip = Some(e.to_string());
                    let reward = (last_good_com - self.com) / self.settings.duration;
                    let obs = vec![0.0; self.settings.sensors.len()];
                    return Ok(Step { obs, reward, terminated: false, truncated: true });
                }
            }
        }
        let com = sim.luminal_com();
        let reward = (com - self.com) / self.settings.duration;
        self.com = com;
        let terminated = sim.time() >= self.settings.duration - 0.5 * sim.time_step();
        let obs = self.settings.sensors.observe(sim.as_ref())?;
        Ok(Step { obs, reward, terminated, truncated: false })
    }

    fn guard_trip(&self) -> Option<String> {
        self.trip.clone()
    }
}

/// The viscosity of a training iteration (displayed in the learning curve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viscosity(pub f64);

impl Viscosity {
    /// A draw log-uniform in `range` = (lo, hi) Pa·s: ln μ uniform in [ln lo, ln hi].
    pub fn log_uniform(range: (f64, f64), rng: &mut StdRng) -> Self {
        let (lo, hi) = range;
        let u: f64 = rng.random();
        Viscosity((lo.ln() + u * (hi.ln() - lo.ln())).exp())
    }
}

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
    /// Viscosity range drawn log-uniformly, Pa·s. The paper's:
    /// [`paper::TRAINING_VISCOSITY_RANGE`].
    pub viscosity_range: (f64, f64),
}

impl EnvironmentFactory for PeristalsisFactory {
    type Env = PeristalsisEnvironment;
    type Context = Viscosity;

    fn context(&self, _iteration: usize, rng: &mut StdRng) -> Viscosity {
        Viscosity::log_uniform(self.viscosity_range, rng)
    }

    fn create(&self, context: &Viscosity) -> Result<PeristalsisEnvironment, EnvironmentError> {
        Ok(PeristalsisEnvironment::new(self.builder.clone(), context.0, self.settings.clone()))
    }
}
