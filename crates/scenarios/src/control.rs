//! Wave control: fixed, ramped, or decided by a policy network (model-spec 4).
//!
//! The policy sees the receiving segment's radial strains (the ENS network's stretch
//! sensors) or, for the omniscient baseline, the luminal content's position relative to the
//! wave (meaningful where the content is a bolus) and, for a lumen full of liquid, also the
//! content's motion (its v_COM over the last decision interval). Every decision interval (0.1 s) it picks one of three actions: 0 = v_WAVE + Δv,
//! 1 = keep, 2 = v_WAVE − Δv; the speed is clamped to [v_min, v_max].
//!
//! Inflammation acts on the perception only (model-spec 4): where the inflamed region is
//! and after the onset, a sensor reports ε' = ε/(1 − φ/100) instead of ε.

use crate::scenario::InflammationSpec;
use peristalsis_coupling::Simulation;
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
/// the ~6 % at which the paper's network cuts the speed (model-spec 7), so the first layer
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

/// The speed rule of the three actions.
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
        Self { delta_v: 1e-3, speed_min: 0.0, speed_max: 0.1 }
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

/// A policy network steering the wave.
#[derive(Debug, Clone)]
pub struct PolicyController {
    /// The network.
    pub network: Network,
    /// Its sensors.
    pub sensors: Sensors,
    /// The speed rule.
    pub rule: SpeedRule,
    /// Argmax or sampled decisions.
    pub selection: ActionSelection,
    rng: StdRng,
    features: Vec<f64>,
}

impl PolicyController {
    /// A controller; `seed` drives sampled decisions.
    pub fn new(network: Network, sensors: Sensors, rule: SpeedRule, selection: ActionSelection, seed: u64) -> Self {
        Self { network, sensors, rule, selection, rng: StdRng::seed_from_u64(seed), features: Vec::new() }
    }

    /// The pooled inputs of the last decision ([`crate::policy_map::features`]).
    pub fn last_features(&self) -> &[f64] {
        &self.features
    }

    /// Observes, decides and returns (action, new speed).
    pub fn decide(&mut self, sim: &dyn Simulation) -> Result<(usize, f64), NnError> {
        let obs = self.sensors.observe(sim)?;
        self.features = crate::policy_map::features(self.sensors.perception, &obs);
        let p = self.network.probabilities(&obs)?;
        let action = select_action(&p, self.selection, &mut self.rng);
        Ok((action, self.rule.apply(action, sim.actuator().wave_speed)))
    }
}

/// How the wave speed is set during a run.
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
    /// A policy network, deciding every `interval` s.
    Policy {
        /// The controller.
        controller: Box<PolicyController>,
        /// Decision interval, s.
        interval: f64,
    },
}

impl WaveControl {
    /// Speed at t = 0 of the schedule (a policy has none: 0; a policy run starts at the
    /// speed the world was built with, the scenario's `wave.initial_speed`).
    pub fn initial_speed(&self) -> f64 {
        match self {
            WaveControl::Fixed(v) => *v,
            WaveControl::Ramp { from, .. } => *from,
            WaveControl::Policy { .. } => 0.0,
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
            WaveControl::Policy { controller, interval } => {
                let every = ((*interval / sim.time_step()).round() as u64).max(1);
                if step % every == 0 {
                    let (action, v) = controller.decide(sim)?;
                    sim.actuator_mut().wave_speed = v;
                    Ok(Some(action))
                } else {
                    Ok(None)
                }
            }
        }
    }
}
