//! Wave control: fixed, ramped, or decided by a policy network (docs/model.md §3–§5).
//!
//! # The path of v_WAVE, from a policy's action to the actuator force
//!
//! 1. **Built.** A scenario's `[wave]` ([`crate::scenario::WaveSpec`]) builds the
//!    controller, [`WaveSpec::controller`](crate::scenario::WaveSpec::controller): a
//!    [`WaveControl`] (fixed, ramp, or a [`PolicyController`] with its [`DecisionStep`]: the
//!    [`SpeedRule`] and the decision interval) and the speed the clock starts at,
//!    [`WaveControl::initial_speed`]. The training environment builds the same
//!    [`DecisionStep`] from its [`EpisodeSettings`](crate::environment::EpisodeSettings).
//! 2. **Episode start.** [`start_episode`] (used by [`crate::run::run`], the training
//!    environment's reset, [`Scenario::build_settled`](crate::scenario::Scenario::build_settled)
//!    and the LAMMPS export): the wall settles with the wave at rest and the force off
//!    (docs/model.md §1.4), then the wave is put at x_c = 0 with its initial speed and the
//!    clock reads 0.
//! 3. **Decision.** Every [`DecisionStep::steps`] physics steps (0.1 s = 50 steps in the paper,
//!    docs/model.md §4) the policy observes ([`Sensors`]: the receiving segment's perceived
//!    strains, or the omniscient input), its network gives three probabilities, and
//!    [`peristalsis_rl::select_action`] picks an action: in a run [`PolicyController::decide`],
//!    in training the trainer, which hands it to the environment's `step`.
//! 4. **Rule.** [`DecisionStep::act`] applies the action through [`SpeedRule::apply`]:
//!    0 = v_WAVE + Δv, 1 = keep, 2 = v_WAVE − Δv, clamped to [v_min, v_max], and writes the
//!    result to `actuator.wave_speed` (fixed and ramp controls write their schedule there in
//!    [`WaveControl::before_step`]). These are the only writes of the speed after the world
//!    is built.
//! 5. **Force.** Each physics step the coupled world moves the propulsive section,
//!    x_c += v_WAVE·dt (wrapping), and pushes each of its particles toward the axis with
//!    f = 1e-3 N (docs/model.md §3; `peristalsis_coupling::PeristalticActuator`).
//!
//! The policy sees the receiving segment's radial strains (the ENS network's stretch
//! sensors) or, for the omniscient baseline, the luminal content's position relative to the
//! wave (meaningful where the content is a bolus) and, for a lumen full of liquid, also the
//! content's motion (its v_COM over the last decision interval).
//!
//! Inflammation acts on the perception only (docs/model.md §4): where the inflamed region is
//! and after the onset, a sensor reports ε' = ε/(1 − φ/100) instead of ε.

use crate::inflammation::InflammationSpec;
use peristalsis_core::paper;
use peristalsis_coupling::{Simulation, StepError};
use peristalsis_enteric_nn::{omniscient_input, InputNormalisation, Network, NnError};
use peristalsis_rl::{select_action, ActionSelection};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// Action numbers of the three-way output.
pub const INCREASE: usize = 0;
/// Keep the wave speed.
pub const KEEP: usize = 1;
/// Decrease the wave speed.
pub const DECREASE: usize = 2;

/// What the network perceives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Perception {
    /// The receiving segment's strains (the ENS-shaped network).
    Stretch,
    /// The luminal content's axial position relative to the wave, over ΔL (the omniscient
    /// baseline of the group's earlier work). Informative where the content is a bolus
    /// (`scene.bolus_length`); in a lumen full of liquid it is only the wave's phase.
    Omniscient,
    /// `[position relative to the wave over ΔL, luminal v_COM over the last decision
    /// interval]`: the omniscient input for a lumen full of liquid, where the position alone
    /// carries nothing about the content's motion. v_COM is 0 at an episode's first decision.
    OmniscientMotion,
}

/// Strain that the stretch sensors' pooled input is divided by: 0.05 (5 %), the order of
/// the ~6 % at which the paper's network cuts the speed (docs/model.md §7), so the first layer
/// sees O(1) numbers where raw strains are ~1e-2.
pub const STRAIN_SCALE: f64 = 0.05;

/// Velocity the omniscient v_COM input is divided by, m/s: 0.01 (1 cm/s, the order of the
/// paper's best v_COM, 1.2 cm/s).
pub const VELOCITY_SCALE: f64 = 0.01;

impl Perception {
    /// Number of observation values for a scene whose receiving segment has `sensors`
    /// wall particles.
    pub fn inputs(self, sensors: usize) -> usize {
        match self {
            Perception::Stretch => sensors,
            Perception::Omniscient => 1,
            Perception::OmniscientMotion => 2,
        }
    }

    /// The input normalisation a new policy network gets (stored in its file): the mean
    /// strain over [`STRAIN_SCALE`]; the position is already over ΔL (scale 1); v_COM over
    /// [`VELOCITY_SCALE`].
    pub fn normalisation(self) -> InputNormalisation {
        match self {
            Perception::Stretch => InputNormalisation::scaled(vec![STRAIN_SCALE]),
            Perception::Omniscient => InputNormalisation::scaled(vec![1.0]),
            Perception::OmniscientMotion => InputNormalisation::scaled(vec![1.0, VELOCITY_SCALE]),
        }
    }

    /// The perception a network's shape implies: unpooled with one input = the position
    /// input, unpooled with two = position and motion, otherwise stretch sensors.
    pub fn of_network(network: &Network) -> Perception {
        match (network.config().pooling, network.config().inputs) {
            (peristalsis_enteric_nn::Pooling::None, 1) => Perception::Omniscient,
            (peristalsis_enteric_nn::Pooling::None, 2) => Perception::OmniscientMotion,
            _ => Perception::Stretch,
        }
    }
}

/// Builds the observation of a policy: perceived strains or the omniscient input.
#[derive(Debug, Clone)]
pub struct Sensors {
    /// What is perceived.
    pub perception: Perception,
    /// Inflammation, if any (where and from when, as the scenario file gives it).
    pub inflamed: Option<InflammationSpec>,
    strains: Vec<f64>,
    positions: Vec<f64>,
    /// (time, luminal COM) at the previous observation, for the motion input.
    previous: Option<(f64, f64)>,
    len: usize,
}

impl Sensors {
    /// Sensors of the given kind.
    pub fn new(perception: Perception, inflamed: Option<InflammationSpec>) -> Self {
        Self { perception, inflamed, strains: Vec::new(), positions: Vec::new(), previous: None, len: perception.inputs(0) }
    }

    /// Forgets the previous observation (a new episode starts: its first v_COM input is 0).
    pub fn restart(&mut self) {
        self.previous = None;
    }

    /// Length of the last observation (0 for stretch sensors before the first).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no observation values are produced yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The observation now.
    pub fn observe(&mut self, sim: &dyn Simulation) -> Result<Vec<f64>, NnError> {
        let obs = self.observe_now(sim)?;
        self.len = obs.len();
        Ok(obs)
    }

    fn observe_now(&mut self, sim: &dyn Simulation) -> Result<Vec<f64>, NnError> {
        match self.perception {
            Perception::Stretch => {
                sim.receiving_strains(&mut self.strains);
                if let Some(inf) = &self.inflamed {
                    if sim.time() >= inf.onset {
                        sim.receiving_positions(&mut self.positions);
                        let (length, perception) = (sim.tube_length(), inf.perception());
                        for (e, &x) in self.strains.iter_mut().zip(&self.positions) {
                            if inf.applies(sim.time(), x, length) {
                                *e = perception.perceive(*e);
                            }
                        }
                    }
                }
                Ok(self.strains.clone())
            }
            Perception::Omniscient => position_input(sim),
            Perception::OmniscientMotion => {
                let mut obs = position_input(sim)?;
                let (t, com) = (sim.time(), sim.luminal_com());
                let v = match self.previous {
                    Some((t0, c0)) if t > t0 => (com - c0) / (t - t0),
                    _ => 0.0,
                };
                self.previous = Some((t, com));
                obs.push(v);
                Ok(obs)
            }
        }
    }
}

/// The luminal content's position relative to the wave, over ΔL.
fn position_input(sim: &dyn Simulation) -> Result<Vec<f64>, NnError> {
    let a = sim.actuator();
    let length = sim.tube_length();
    let section = a.section_rings as f64 * sim.axial_pitch();
    omniscient_input(sim.luminal_com().rem_euclid(length), a.position, length, section)
}

/// The speed rule of the three actions (docs/model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedRule {
    /// Δv, m/s. Default 1e-3 (0.1 cm/s).
    pub delta_v: f64,
    /// Lowest speed, m/s. Default 0.
    pub speed_min: f64,
    /// Highest speed, m/s. Default 0.1.
    pub speed_max: f64,
}

impl Default for SpeedRule {
    fn default() -> Self {
        Self { delta_v: paper::WAVE_SPEED_STEP, speed_min: 0.0, speed_max: paper::MAX_WAVE_SPEED }
    }
}

impl SpeedRule {
    /// The speed after `action` from `speed`.
    pub fn apply(&self, action: usize, speed: f64) -> f64 {
        let v = match action {
            INCREASE => speed + self.delta_v,
            DECREASE => speed - self.delta_v,
            _ => speed,
        };
        v.clamp(self.speed_min, self.speed_max)
    }
}

/// One decision of a policy, as a run and a training episode both take it: the cadence and
/// what an action does to the actuator (module docs, steps 3–4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecisionStep {
    /// The speed rule.
    pub rule: SpeedRule,
    /// Time between decisions, s (the paper: 0.1).
    pub interval: f64,
}

impl DecisionStep {
    /// Physics steps per decision at time step `time_step`: round(interval/dt), at least 1.
    pub fn steps(&self, time_step: f64) -> u64 {
        ((self.interval / time_step).round() as u64).max(1)
    }

    /// Applies `action` to the wave: the rule's new speed from the current one, written to
    /// `actuator.wave_speed`. Returns the new speed, m/s.
    pub fn act(&self, sim: &mut dyn Simulation, action: usize) -> f64 {
        let v = self.rule.apply(action, sim.actuator().wave_speed);
        sim.actuator_mut().wave_speed = v;
        v
    }
}

/// Starts an episode (module docs, step 2): settles the wall for `settle` s with the wave at
/// rest and the force off (docs/model.md §1.4: the wave front would otherwise move during
/// settling), then puts the wave at x_c = 0 with `initial_speed` (m/s); the clock then reads 0.
pub fn start_episode(sim: &mut dyn Simulation, settle: f64, initial_speed: f64) -> Result<(), StepError> {
    sim.actuator_mut().wave_speed = 0.0;
    sim.settle(settle)?;
    let actuator = sim.actuator_mut();
    actuator.position = 0.0;
    actuator.wave_speed = initial_speed;
    Ok(())
}

/// A policy network steering the wave.
#[derive(Debug, Clone)]
pub struct PolicyController {
    /// The network.
    pub network: Network,
    /// Its sensors.
    pub sensors: Sensors,
    /// Argmax or sampled decisions.
    pub selection: ActionSelection,
    rng: StdRng,
    features: Vec<f64>,
}

impl PolicyController {
    /// A controller; `seed` drives sampled decisions.
    pub fn new(network: Network, sensors: Sensors, selection: ActionSelection, seed: u64) -> Self {
        Self { network, sensors, selection, rng: StdRng::seed_from_u64(seed), features: Vec::new() }
    }

    /// The pooled inputs of the last decision ([`features`]).
    pub fn last_features(&self) -> &[f64] {
        &self.features
    }

    /// Observes and decides: the action (module docs, step 3).
    pub fn decide(&mut self, sim: &dyn Simulation) -> Result<usize, NnError> {
        let obs = self.sensors.observe(sim)?;
        self.features = features(self.sensors.perception, &obs);
        let p = self.network.probabilities(&obs)?;
        Ok(select_action(&p, self.selection, &mut self.rng))
    }
}

/// How the wave speed is set during a run (built by
/// [`WaveSpec::controller`](crate::scenario::WaveSpec::controller)).
#[derive(Debug, Clone)]
pub enum WaveControl {
    /// A constant speed, m/s.
    Fixed(f64),
    /// Linear from `from` to `to` over `duration` s, then constant.
    Ramp {
        /// Start speed, m/s.
        from: f64,
        /// End speed, m/s.
        to: f64,
        /// Ramp duration, s.
        duration: f64,
    },
    /// A policy network, deciding every `decisions.interval` s.
    Policy {
        /// The controller.
        controller: Box<PolicyController>,
        /// The cadence and the speed rule.
        decisions: DecisionStep,
        /// The speed at the start of the clock, m/s (before the first decision).
        initial_speed: f64,
    },
}

impl WaveControl {
    /// Speed at the start of the clock, m/s: the fixed speed, the ramp's start, or the
    /// policy's initial speed.
    pub fn initial_speed(&self) -> f64 {
        match self {
            WaveControl::Fixed(v) => *v,
            WaveControl::Ramp { from, .. } => *from,
            WaveControl::Policy { initial_speed, .. } => *initial_speed,
        }
    }

    /// Called before every step; sets the actuator's speed. Returns the policy's action when
    /// a decision was taken at this step.
    pub fn before_step(&mut self, sim: &mut dyn Simulation, step: u64) -> Result<Option<usize>, NnError> {
        match self {
            WaveControl::Fixed(v) => {
                sim.actuator_mut().wave_speed = *v;
                Ok(None)
            }
            WaveControl::Ramp { from, to, duration } => {
                let f = if *duration > 0.0 { (sim.time() / *duration).min(1.0) } else { 1.0 };
                sim.actuator_mut().wave_speed = *from + (*to - *from) * f;
                Ok(None)
            }
            WaveControl::Policy { controller, decisions, .. } => {
                if step % decisions.steps(sim.time_step()) == 0 {
                    let action = controller.decide(sim)?;
                    decisions.act(sim, action);
                    Ok(Some(action))
                } else {
                    Ok(None)
                }
            }
        }
    }
}

/// The pooled inputs of an observation: the mean strain for stretch sensors, the values
/// themselves for the omniscient inputs.
pub fn features(perception: Perception, observation: &[f64]) -> Vec<f64> {
    match perception {
        Perception::Stretch => vec![observation.iter().sum::<f64>() / observation.len().max(1) as f64],
        Perception::Omniscient | Perception::OmniscientMotion => observation.to_vec(),
    }
}
