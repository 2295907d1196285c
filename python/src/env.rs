//! The training environment behind `peristalsis.make_env`: the scene option, the episode
//! options, and the step the Gymnasium wrapper calls.
//!
//! **Scenes.** [`backend`] turns the `scene` option into a [`Backend`], in one `match`:
//! `channel-2d` is the `training-fast` preset (the 2D channel), `paper-3d` the `training`
//! preset (the paper's scene), `lumen-3d` and `coarse-3d` are `training-fast` with its scene
//! replaced (what `peristalsis train --scene` does), and any other name is a policy scenario
//! (preset or file). Each is the environment `peristalsis train` builds
//! ([`peristalsis_studies::train::training_factory`]): the same world builder, episode
//! settings and reward. Another kind of environment (e.g. a reduced-order model) is one
//! more arm returning its own [`Backend`]; one whose world is a
//! [`peristalsis_coupling::Simulation`] can reuse [`ParticleBackend`] as it is.
//!
//! **Gymnasium's semantics.** The Rust environment marks the end of an episode's time as
//! `terminated` and a guard trip as `truncated` (the trainer's view). Gymnasium's are the
//! other way round: reaching a state the episode cannot continue from (the guard tripped:
//! a leak, a runaway, a density error) *terminates*, running out of time *truncates*. The
//! step here reports Gymnasium's.
//!
//! **Observation.** The Rust observation `x` (the receiving segment's strains, or the
//! omniscient inputs) scaled as the policy network's first layer sees it: `(xᵢ − o)/s` with
//! the perception's normalisation (`control::Perception::normalisation`: every strain over
//! `STRAIN_SCALE` = 0.05, the position over 1, v_COM over `VELOCITY_SCALE` = 0.01 m/s). With
//! the network's mean pooling, the mean of the scaled strains is exactly the feature it
//! normalises.

use crate::errors::{anyhow_to_py, guarded, to_py, value_error, Kind};
use numpy::{PyArray1, PyArray2};
use peristalsis_coupling::Simulation;
use peristalsis_rl::{run_episode, ActionSelection, BoxError, Environment, EnvironmentFactory, Policy, Step};
use peristalsis_scenarios::calibrated::{CalibratedEnvironment, CalibratedFactory};
use peristalsis_scenarios::control::{Perception, Sensors};
use peristalsis_scenarios::environment::{PeristalsisEnvironment, PeristalsisFactory, Viscosity};
use peristalsis_scenarios::scenario::SceneKind;
use peristalsis_studies::train::{calibrated_factory, training_factory, training_scenario, TrainConfig};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

pub use crate::options::{EnvOptions, ViscosityChoice, OPTIONS};

/// Time, strain, speeds: what the `info` dict reports after a reset or a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Telemetry {
    /// Clock time since the episode started, s.
    pub time: f64,
    /// Mean radial strain ε of the receiving segment against R (the real one, not the
    /// inflamed perception of it).
    pub strain: f64,
    /// Wave speed v_WAVE after the action, m/s.
    pub wave_speed: f64,
    /// The episode's viscosity, Pa·s.
    pub viscosity: f64,
}

/// An episode of the Rust environment driven by a fixed action sequence, for the test that
/// the Gymnasium wrapper returns what the Rust environment does.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceEpisode {
    /// Reward of each step.
    pub rewards: Vec<f64>,
    /// The Rust observation after the reset and after each step (unscaled).
    pub observations: Vec<Vec<f64>>,
    /// The Rust `terminated` flag of each step (the episode's time ran out).
    pub terminated: Vec<bool>,
    /// The Rust `truncated` flag of each step (the guard tripped).
    pub truncated: Vec<bool>,
    /// The guard's message if it tripped.
    pub guard_trip: Option<String>,
    /// The return of the same episode as the trainer runs it (`peristalsis_rl::run_episode`
    /// with a policy playing the sequence).
    pub episode_return: f64,
    /// Its number of decisions.
    pub episode_len: usize,
}

/// One kind of environment behind the Gymnasium wrapper (module docs).
pub trait Backend: Send {
    /// Length of the observation.
    fn observation_size(&self) -> usize;
    /// `(offset, scale)` of each observation value (module docs, "Observation").
    fn normalisation(&self) -> Vec<(f64, f64)>;
    /// Episode duration, s, and decision interval, s.
    fn timing(&self) -> (f64, f64);
    /// Starts an episode; all its randomness derives from `seed`.
    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, BoxError>;
    /// One decision, with the Rust environment's flags.
    fn step(&mut self, action: usize) -> Result<Step, BoxError>;
    /// Why the last step tripped the guard, if it did.
    fn guard_trip(&self) -> Option<String>;
    /// The state the `info` dict reports.
    fn telemetry(&self) -> Telemetry;
    /// The episode of `seed` under `actions`, through the Rust API alone.
    fn reference_episode(&self, seed: u64, actions: &[usize]) -> Result<ReferenceEpisode, BoxError>;
}

/// The set-up of a particle scene: what `peristalsis train` builds for it.
pub struct ParticleSetup {
    factory: PeristalsisFactory,
    viscosity: ViscosityChoice,
    sensors: usize,
    perception: Perception,
}

impl ParticleSetup {
    /// The training set-up of the policy scenario `base` (preset or file), its scene replaced
    /// by `kind` if given, with `options`; every option is checked (errors name the field and
    /// its range).
    pub fn new(base: &str, kind: Option<SceneKind>, options: &EnvOptions) -> anyhow::Result<Self> {
        let cfg = TrainConfig {
            scenario: base.to_string(),
            scene: kind,
            episode_duration: options.episode_duration,
            decision_interval: options.decision_interval,
            delta_v: options.delta_v,
            initial_speed: options.initial_speed,
            perception: options.perception,
            ..TrainConfig::default()
        };
        let mut scenario = training_scenario(&cfg)?;
        if let Some(settle) = options.settle {
            scenario.settle = settle;
        }
        scenario.inflammation = options.inflammation.clone();
        let ends = match options.viscosity {
            ViscosityChoice::Fixed(v) => [v, v],
            ViscosityChoice::LogUniform(lo, hi) => [lo, hi],
        };
        for viscosity in ends {
            scenario.liquid.viscosity = viscosity;
            scenario.validate()?;
        }
        let mut factory = training_factory(&scenario, &cfg)?;
        factory.settings.sensors = Sensors::new(cfg.perception, scenario.inflammation.clone());
        if let ViscosityChoice::LogUniform(lo, hi) = options.viscosity {
            factory.viscosity_range = (lo, hi);
        }
        let mut probe = Vec::new();
        scenario.build()?.receiving_strains(&mut probe);
        Ok(Self { factory, viscosity: options.viscosity, sensors: cfg.perception.inputs(probe.len()), perception: cfg.perception })
    }

    /// The viscosity of the episode reset with `seed`: the fixed one, or a draw by the
    /// factory's own rule (log-uniform) from a stream seeded by `seed`.
    pub fn viscosity(&self, seed: u64) -> f64 {
        self.viscosity.draw(&self.factory, seed)
    }

    /// A fresh environment for the episode reset with `seed`, as the trainer creates one.
    pub fn environment(&self, seed: u64) -> Result<(PeristalsisEnvironment, f64), BoxError> {
        let viscosity = self.viscosity(seed);
        Ok((self.factory.create(&Viscosity(viscosity))?, viscosity))
    }
}

/// A particle world (any [`Simulation`] the scenario builds) behind the Gymnasium wrapper.
pub struct ParticleBackend {
    setup: ParticleSetup,
    env: Option<PeristalsisEnvironment>,
    viscosity: f64,
}

impl ParticleBackend {
    /// A backend for a set-up; no episode until the first reset.
    pub fn new(setup: ParticleSetup) -> Self {
        Self { setup, env: None, viscosity: f64::NAN }
    }

    fn simulation(&self) -> Option<&dyn Simulation> {
        self.env.as_ref().and_then(PeristalsisEnvironment::simulation)
    }
}

/// Plays a fixed action sequence: the probability 1 on the next action of the sequence (the
/// last one repeated past its end).
struct Scripted {
    actions: Vec<usize>,
    next: AtomicUsize,
}

impl Policy for Scripted {
    type Error = std::convert::Infallible;

    fn num_actions(&self) -> usize {
        3
    }

    fn action_probabilities(&self, _: &[f64]) -> Result<Vec<f64>, Self::Error> {
        let k = self.next.fetch_add(1, Ordering::Relaxed).min(self.actions.len().saturating_sub(1));
        let mut p = vec![0.0; 3];
        p[self.actions.get(k).copied().unwrap_or(1).min(2)] = 1.0;
        Ok(p)
    }
}

impl Backend for ParticleBackend {
    fn observation_size(&self) -> usize {
        self.setup.sensors
    }

    fn normalisation(&self) -> Vec<(f64, f64)> {
        let n = self.setup.perception.normalisation();
        let features = n.scale.len();
        (0..self.setup.sensors)
            .map(|i| {
                // Stretch: one pooled feature, the same scale for every sensor.
                let k = if features == 1 { 0 } else { i };
                (n.offset[k], n.scale[k])
            })
            .collect()
    }

    fn timing(&self) -> (f64, f64) {
        (self.setup.factory.settings.duration, self.setup.factory.settings.decision_interval)
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, BoxError> {
        self.env = None;
        let (mut env, viscosity) = self.setup.environment(seed)?;
        let obs = env.reset(seed)?;
        self.env = Some(env);
        self.viscosity = viscosity;
        Ok(obs)
    }

    fn step(&mut self, action: usize) -> Result<Step, BoxError> {
        let env = self.env.as_mut().ok_or("step called before reset")?;
        Ok(env.step(action)?)
    }

    fn guard_trip(&self) -> Option<String> {
        self.env.as_ref().and_then(|e| e.guard_trip())
    }

    fn telemetry(&self) -> Telemetry {
        let Some(sim) = self.simulation() else {
            return Telemetry { time: 0.0, strain: f64::NAN, wave_speed: f64::NAN, viscosity: self.viscosity };
        };
        let mut strains = Vec::new();
        sim.receiving_strains(&mut strains);
        let strain = strains.iter().sum::<f64>() / strains.len().max(1) as f64;
        Telemetry { time: sim.time(), strain, wave_speed: sim.actuator().wave_speed, viscosity: self.viscosity }
    }

    fn reference_episode(&self, seed: u64, actions: &[usize]) -> Result<ReferenceEpisode, BoxError> {
        reference_episode(|| Ok(self.setup.environment(seed)?.0), PeristalsisEnvironment::guard_trip, seed, actions)
    }
}

/// The episode of `seed` under `actions` through the Rust API alone: stepped by hand, and
/// again as the trainer runs it (`run_episode` with a policy playing the sequence), each on a
/// fresh environment from `make`.
fn reference_episode<E: Environment>(
    make: impl Fn() -> Result<E, BoxError>,
    guard_trip: impl Fn(&E) -> Option<String>,
    seed: u64,
    actions: &[usize],
) -> Result<ReferenceEpisode, BoxError> {
    let mut env = make()?;
    let mut reference = ReferenceEpisode {
        rewards: Vec::new(),
        observations: vec![env.reset(seed)?],
        terminated: Vec::new(),
        truncated: Vec::new(),
        guard_trip: None,
        episode_return: 0.0,
        episode_len: 0,
    };
    for &action in actions {
        let step = env.step(action)?;
        reference.rewards.push(step.reward);
        reference.observations.push(step.obs);
        reference.terminated.push(step.terminated);
        reference.truncated.push(step.truncated);
        if step.terminated || step.truncated {
            reference.guard_trip = guard_trip(&env);
            break;
        }
    }
    let mut env = make()?;
    let policy = Scripted { actions: actions.to_vec(), next: AtomicUsize::new(0) };
    let episode = run_episode(&mut env, &policy, seed, 0, ActionSelection::Greedy, actions.len())?;
    reference.episode_return = episode.total_reward;
    reference.episode_len = episode.len();
    Ok(reference)
}

/// The calibrated reduced-order environment (`peristalsis train --scene calibrated`): the
/// paper scene's response as fitted by `peristalsis calibrate`, microseconds a decision.
pub struct CalibratedBackend {
    factory: CalibratedFactory,
    viscosity: ViscosityChoice,
    env: Option<CalibratedEnvironment>,
    episode_viscosity: f64,
    decisions: usize,
}

impl CalibratedBackend {
    /// The environment `peristalsis train` builds from the calibration file `options.calibration`
    /// with the episode options; options the model does not have (inflammation, settling, a
    /// perception other than stretch) are refused, naming the option.
    pub fn new(options: &EnvOptions) -> anyhow::Result<Self> {
        let Some(path) = options.calibration.clone() else {
            anyhow::bail!("make_env option calibration: required by the `calibrated` scene (a file written by `peristalsis calibrate`)");
        };
        if options.inflammation.is_some() {
            anyhow::bail!("make_env option inflammation: the `calibrated` scene models the healthy tube only");
        }
        if options.settle.is_some() {
            anyhow::bail!("make_env option settle: the `calibrated` scene starts from the calibration's settled state (no settling)");
        }
        if options.perception != Perception::Stretch {
            anyhow::bail!("make_env option perception = {:?}: the `calibrated` scene models the stretch sensors only", options.perception);
        }
        let cfg = TrainConfig {
            scenario: "training".to_string(),
            episode_duration: options.episode_duration,
            decision_interval: options.decision_interval,
            delta_v: options.delta_v,
            initial_speed: options.initial_speed,
            calibration: Some(path),
            ..TrainConfig::default()
        };
        let (mut factory, _) = calibrated_factory(&cfg)?;
        let range = match options.viscosity {
            ViscosityChoice::Fixed(v) => (v, v),
            ViscosityChoice::LogUniform(lo, hi) => (lo, hi),
        };
        // The model's viscosity input is log μ; it is fitted over the paper's training range.
        let (lo, hi) = peristalsis_core::paper::TRAINING_VISCOSITY_RANGE;
        for v in [range.0, range.1] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                anyhow::bail!("make_env option viscosity = {v} Pa·s: the calibration covers [{lo}, {hi}] Pa·s");
            }
        }
        factory.viscosity_range = range;
        Ok(Self { factory, viscosity: options.viscosity, env: None, episode_viscosity: f64::NAN, decisions: 0 })
    }

    fn environment(&self, seed: u64) -> Result<(CalibratedEnvironment, f64), BoxError> {
        let viscosity = self.viscosity.draw(&self.factory, seed);
        Ok((self.factory.create(&Viscosity(viscosity))?, viscosity))
    }
}

impl Backend for CalibratedBackend {
    fn observation_size(&self) -> usize {
        self.factory.settings.sensors
    }

    fn normalisation(&self) -> Vec<(f64, f64)> {
        let n = Perception::Stretch.normalisation();
        vec![(n.offset[0], n.scale[0]); self.factory.settings.sensors]
    }

    fn timing(&self) -> (f64, f64) {
        (self.factory.settings.duration, self.factory.model.decision_interval)
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, BoxError> {
        self.env = None;
        let (mut env, viscosity) = self.environment(seed)?;
        let obs = env.reset(seed)?;
        self.env = Some(env);
        self.episode_viscosity = viscosity;
        self.decisions = 0;
        Ok(obs)
    }

    fn step(&mut self, action: usize) -> Result<Step, BoxError> {
        let env = self.env.as_mut().ok_or("step called before reset")?;
        let step = env.step(action)?;
        self.decisions += 1;
        Ok(step)
    }

    fn guard_trip(&self) -> Option<String> {
        None
    }

    fn telemetry(&self) -> Telemetry {
        let strain = self.env.as_ref().and_then(CalibratedEnvironment::state).map_or(f64::NAN, |s| s.strain());
        Telemetry {
            time: self.decisions as f64 * self.factory.model.decision_interval,
            strain,
            wave_speed: self.env.as_ref().map_or(f64::NAN, CalibratedEnvironment::wave_speed),
            viscosity: self.episode_viscosity,
        }
    }

    fn reference_episode(&self, seed: u64, actions: &[usize]) -> Result<ReferenceEpisode, BoxError> {
        reference_episode(|| Ok(self.environment(seed)?.0), |_| None, seed, actions)
    }
}

/// The backend of a `scene` option (module docs): the one place a new kind of environment
/// is added.
pub fn backend(scene: &str, options: &EnvOptions) -> anyhow::Result<Box<dyn Backend>> {
    let particles = |base: &str, kind: Option<SceneKind>| -> anyhow::Result<Box<dyn Backend>> {
        Ok(Box::new(ParticleBackend::new(ParticleSetup::new(base, kind, options)?)))
    };
    if scene != "calibrated" {
        if let Some(path) = &options.calibration {
            anyhow::bail!("make_env option calibration = {}: only the `calibrated` scene reads a calibration file", path.display());
        }
    }
    match scene {
        "calibrated" => Ok(Box::new(CalibratedBackend::new(options)?)),
        "channel-2d" => particles("training-fast", None),
        "paper-3d" => particles("training", None),
        "lumen-3d" => particles("training-fast", Some(SceneKind::Lumen3d)),
        "coarse-3d" => particles("training-fast", Some(SceneKind::Coarse3d)),
        scenario => particles(scenario, None).map_err(|e| {
            e.context(format!(
                "scene `{scenario}`: not one of calibrated, channel-2d, paper-3d, lumen-3d, coarse-3d, so read as a policy scenario"
            ))
        }),
    }
}

/// Where an environment is between calls.
struct State {
    backend: Box<dyn Backend>,
    /// An episode is running (reset, not yet ended).
    running: bool,
}

/// The Rust side of `peristalsis.PeristalsisEnv` (a `gymnasium.Env` in Python).
#[pyclass(module = "peristalsis._core", name = "Environment", frozen)]
pub struct PyEnvironment {
    state: Mutex<State>,
    normalisation: Vec<(f64, f64)>,
    observation_size: usize,
    scene: String,
    episode_duration: f64,
    decision_interval: f64,
}

impl PyEnvironment {
    /// Runs `f` on the state without the GIL, a panic caught (a panicked environment stays
    /// unusable: its state is unknown).
    fn with_state<T: Send>(&self, py: Python<'_>, what: &str, f: impl FnOnce(&mut State) -> PyResult<T> + Send) -> PyResult<T> {
        py.detach(|| {
            guarded(what, || {
                let mut state = self
                    .state
                    .lock()
                    .map_err(|_| PyRuntimeError::new_err("this environment failed with an internal error earlier; make a new one"))?;
                f(&mut state)
            })
        })
    }

    fn observation<'py>(&self, py: Python<'py>, raw: &[f64]) -> Bound<'py, PyArray1<f64>> {
        let scaled: Vec<f64> = raw.iter().zip(&self.normalisation).map(|(x, (o, s))| (x - o) / s).collect();
        PyArray1::from_vec(py, scaled)
    }

    fn info<'py>(&self, py: Python<'py>, t: Telemetry, v_com: f64, guard: Option<String>) -> PyResult<Bound<'py, PyDict>> {
        let info = PyDict::new(py);
        info.set_item("time", t.time)?;
        info.set_item("strain", t.strain)?;
        info.set_item("v_wave", t.wave_speed)?;
        info.set_item("v_com", v_com)?;
        info.set_item("viscosity", t.viscosity)?;
        info.set_item("guard_trip", guard)?;
        Ok(info)
    }
}

/// Gymnasium's `(obs, reward, terminated, truncated, info)`.
type StepTuple<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl PyEnvironment {
    /// The environment of `scene` with the options given as a JSON object (module docs).
    #[new]
    fn new(py: Python<'_>, scene: &str, options: &str) -> PyResult<Self> {
        let options = EnvOptions::from_json(options).map_err(value_error)?;
        let backend = py.detach(|| guarded("make_env", || backend(scene, &options).map_err(|e| anyhow_to_py(&e, Kind::Input))))?;
        let (episode_duration, decision_interval) = backend.timing();
        Ok(Self {
            normalisation: backend.normalisation(),
            observation_size: backend.observation_size(),
            state: Mutex::new(State { backend, running: false }),
            scene: scene.to_string(),
            episode_duration,
            decision_interval,
        })
    }

    /// Starts an episode from `seed`; returns the scaled observation and the info dict.
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let (obs, telemetry) = self.with_state(py, "reset", |state| {
            state.running = false;
            let obs = state.backend.reset(seed).map_err(|e| to_py(e.as_ref(), Kind::Runtime))?;
            state.running = true;
            Ok((obs, state.backend.telemetry()))
        })?;
        Ok((self.observation(py, &obs), self.info(py, telemetry, 0.0, None)?))
    }

    /// One decision: 0 = increase, 1 = keep, 2 = decrease v_WAVE by Δv. Returns Gymnasium's
    /// `(obs, reward, terminated, truncated, info)` (module docs: a guard trip terminates, the
    /// end of the episode's time truncates).
    fn step<'py>(&self, py: Python<'py>, action: i64) -> PyResult<StepTuple<'py>> {
        if !(0..3).contains(&action) {
            return Err(value_error(format!("action = {action}: must be 0 (increase), 1 (keep) or 2 (decrease)")));
        }
        let (step, guard, telemetry) = self.with_state(py, "step", |state| {
            if !state.running {
                return Err(PyRuntimeError::new_err(
                    "no episode is running: call reset() first (an episode ends when terminated or truncated)",
                ));
            }
            let step = state.backend.step(action as usize).map_err(|e| {
                state.running = false;
                to_py(e.as_ref(), Kind::Runtime)
            })?;
            if step.terminated || step.truncated {
                state.running = false;
            }
            let guard = if step.truncated { state.backend.guard_trip() } else { None };
            Ok((step, guard, state.backend.telemetry()))
        })?;
        // The COM displacement of this decision over the decision interval (the reward is it
        // over the episode duration).
        let v_com = step.reward * self.episode_duration / self.decision_interval;
        let info = self.info(py, telemetry, v_com, guard)?;
        Ok((self.observation(py, &step.obs), step.reward, step.truncated, step.terminated, info))
    }

    /// The episode of `seed` under `actions` through the Rust environment alone (tests).
    fn reference_episode<'py>(&self, py: Python<'py>, seed: u64, actions: Vec<i64>) -> PyResult<Bound<'py, PyDict>> {
        if let Some(a) = actions.iter().find(|a| !(0..3).contains(*a)) {
            return Err(value_error(format!("action = {a}: must be 0 (increase), 1 (keep) or 2 (decrease)")));
        }
        let actions: Vec<usize> = actions.iter().map(|&a| a as usize).collect();
        let r = self.with_state(py, "reference_episode", |state| {
            state.backend.reference_episode(seed, &actions).map_err(|e| to_py(e.as_ref(), Kind::Runtime))
        })?;
        let out = PyDict::new(py);
        out.set_item("rewards", PyArray1::from_vec(py, r.rewards))?;
        let observations = PyArray2::from_vec2(py, &r.observations).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        out.set_item("observations", observations)?;
        out.set_item("terminated", r.terminated)?;
        out.set_item("truncated", r.truncated)?;
        out.set_item("guard_trip", r.guard_trip)?;
        out.set_item("episode_return", r.episode_return)?;
        out.set_item("episode_len", r.episode_len)?;
        Ok(out)
    }

    /// Length of the observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.observation_size
    }

    /// `(offset, scale)` of each observation value: obs = (x − offset)/scale.
    #[getter]
    fn normalisation<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let offset = self.normalisation.iter().map(|p| p.0).collect();
        let scale = self.normalisation.iter().map(|p| p.1).collect();
        (PyArray1::from_vec(py, offset), PyArray1::from_vec(py, scale))
    }

    /// The scene option it was made with.
    #[getter]
    fn scene(&self) -> &str {
        &self.scene
    }

    /// Episode duration after settling, s.
    #[getter]
    fn episode_duration(&self) -> f64 {
        self.episode_duration
    }

    /// Time between decisions, s.
    #[getter]
    fn decision_interval(&self) -> f64 {
        self.decision_interval
    }
}
