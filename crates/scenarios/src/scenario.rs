//! Scenario files: one run of the model, as data.
//!
//! A [`Scenario`] names a scene ([`SceneKind`]), the liquid ([`LiquidSpec`]), the wall
//! ([`MembraneSpec`]), the actuator ([`ActuatorSpec`]), how the wave speed is controlled
//! ([`WaveSpec`]), an optional digital inflammation ([`InflammationSpec`]) and what is
//! written ([`OutputSpec`]). It is read from TOML ([`Scenario::load`],
//! [`Scenario::from_toml_str`]), written back ([`Scenario::to_toml_string`]), written in code
//! ([`Scenario::builder`]) and turned into a runnable world ([`Scenario::build`]). Every
//! struct denies unknown fields, so a misspelt key is an error naming the key.
//!
//! **Viscosity → sound speed.** With `model = "lammps-compatible"` the paper's viscosity is a
//! label of the sound speed (model-spec 2.2): μ = ρ₀αHc₀/8 with α = 1 and H = 2·dL the SPH
//! support of the scene (dL = 2πR/particles_per_ring), so c₀ = 8μ/(ρ₀αH)
//! ([`lammps_sound_speed`]; μ = 7.85e-3 Pa·s at 25 particles per ring gives c₀ = 0.005 m/s).
//! With `model = "physical"` the Morris viscosity is μ itself and
//! c₀ = max(10·v_max, √(p_max/(0.01ρ₀))) (model-spec 2.3, [`physical_sound_speed`]), with
//! v_max the largest wave speed the control can reach and p_max = f/dL² the actuator's
//! pressure (f = 1e-3 N at dL = 6.2832e-3 m: p_max = 25.3 Pa, so c₀ = 1.59 m/s whenever
//! v_max ≤ 0.159 m/s). `liquid.sound_speed` overrides either rule.
//!
//! ```
//! use peristalsis_scenarios::scenario::{Scenario, SceneKind};
//!
//! # fn main() -> Result<(), peristalsis_scenarios::scenario::ScenarioError> {
//! let scenario = Scenario::builder()
//!     .name("channel-demo")
//!     .scene(SceneKind::Channel2d)
//!     .viscosity(7.85e-3)
//!     .fixed_wave(0.05)
//!     .duration(5.0)
//!     .build()?;
//! let text = scenario.to_toml_string()?;
//! assert_eq!(Scenario::from_toml_str(&text)?, scenario);
//! let mut simulation = scenario.build()?;
//! assert_eq!(simulation.dimension(), 2);
//! simulation.step().expect("one step of a fresh channel");
//! # Ok(())
//! # }
//! ```

use peristalsis_coupling::scenes::{self, Liquid, SceneParameters, ViscosityModel, PAPER_PARTICLES_PER_RING, PAPER_RADIUS};
use peristalsis_coupling::{CosineContact, CouplingError, Simulation, StabilityLimits, StepError, World};
use peristalsis_enteric_nn::Inflammation;
use peristalsis_sph::kernel::{AnyKernel, Kernel};
use peristalsis_sph::viscosity::{AnyViscosity, Viscosity};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::path::{Path, PathBuf};

/// Rest density ρ₀ of the liquid, kg/m³ (model-spec 1; not a scenario field).
pub const REST_DENSITY: f64 = 1000.0;
/// α of the LAMMPS-compatible artificial viscosity (model-spec 2.1; not a scenario field).
pub const LAMMPS_ALPHA: f64 = 1.0;
/// The auto time step as a fraction of the binding stability limit.
pub const AUTO_TIME_STEP_FRACTION: f64 = 0.9;
/// The auto time step never exceeds the paper's, s: stable is not accurate (measured on the
/// 2D channel at c₀ = 0.005 m/s: ε after 3 s is 0.111, 0.118, 0.142 and 0.197 at dt = 1, 2, 4
/// and 8.9 ms, the last being 0.9 × its stability limit).
pub const AUTO_TIME_STEP_MAX: f64 = 2e-3;

/// Why a scenario could not be read, checked, written or built.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// A field is out of its valid range.
    #[error("invalid {field} = {value}{}: valid range {range}", unit_suffix(.unit))]
    Invalid {
        /// Dotted path of the field, e.g. `liquid.viscosity`.
        field: String,
        /// The offending value as written.
        value: String,
        /// Its unit (empty for dimensionless values, flags and names).
        unit: &'static str,
        /// The valid range, with its unit.
        range: String,
    },
    /// A fixed time step past the binding stability limit of the built world (model-spec 6).
    #[error(
        "invalid time_step = {time_step} s: past the {binding} stability limit {limit:.4e} s of the built world \
         (valid range (0, {limit:.4e}] s; \"auto\" takes {AUTO_TIME_STEP_FRACTION} × the limit, at most {AUTO_TIME_STEP_MAX} s)"
    )]
    UnstableTimeStep {
        /// Requested time step, s.
        time_step: f64,
        /// Which limit binds (`"CFL"`, `"viscous"`, `"body force"`, `"spring"`, `"contact"`).
        binding: &'static str,
        /// Its value, s.
        limit: f64,
    },
    /// Not valid TOML, or not a scenario (the toml crate's message names the key, line and
    /// column; unknown fields and unknown variants come through here).
    #[error("{0}")]
    Parse(#[from] toml::de::Error),
    /// The scenario could not be written as TOML.
    #[error("cannot write the scenario as TOML: {0}")]
    Serialize(#[from] toml::ser::Error),
    /// A file could not be read or written.
    #[error("{}: {source}", .file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// An error in a scenario file (parse or validation), with the file's name.
    #[error("scenario file {}: {source}", .file.display())]
    File {
        /// The file.
        file: PathBuf,
        /// What was wrong in it.
        source: Box<ScenarioError>,
    },
    /// The coupled world refused the parameters (the scenario's own checks should catch
    /// every such case first).
    #[error("cannot build the world: {0}")]
    Build(#[from] CouplingError),
    /// The settling phase stopped (see [`Scenario::build_settled`]).
    #[error("settling failed: {0}")]
    Settle(#[from] StepError),
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

impl ScenarioError {
    /// The dotted path of the offending field, where the error is about one field.
    pub fn field(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { field, .. } => Some(field),
            ScenarioError::UnstableTimeStep { .. } => Some("time_step"),
            ScenarioError::File { source, .. } => source.field(),
            _ => None,
        }
    }
}

fn invalid(field: &str, value: impl fmt::Display, unit: &'static str, range: &str) -> ScenarioError {
    ScenarioError::Invalid { field: field.to_string(), value: value.to_string(), unit, range: range.to_string() }
}

/// Checks that `value` is finite and lies in the interval; `range` describes it for the error.
fn check(field: &str, value: f64, unit: &'static str, range: &str, ok: impl Fn(f64) -> bool) -> Result<(), ScenarioError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(invalid(field, value, unit, range))
    }
}

/// The time step: `"auto"` or a fixed value in s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TimeStep {
    /// 0.9 × the binding stability limit of the built world ([`AUTO_TIME_STEP_FRACTION`],
    /// [`Scenario::binding_limit`]), at most the paper's 2e-3 s ([`AUTO_TIME_STEP_MAX`]).
    #[default]
    Auto,
    /// A fixed time step, s; range (0, the binding stability limit], checked by
    /// [`Scenario::build`].
    Fixed(f64),
}

impl Serialize for TimeStep {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            TimeStep::Auto => s.serialize_str("auto"),
            TimeStep::Fixed(dt) => s.serialize_f64(*dt),
        }
    }
}

impl<'de> Deserialize<'de> for TimeStep {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = TimeStep;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"auto\" or a time step in s")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<TimeStep, E> {
                if v == "auto" {
                    Ok(TimeStep::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<TimeStep, E> {
                Ok(TimeStep::Fixed(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<TimeStep, E> {
                Ok(TimeStep::Fixed(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<TimeStep, E> {
                Ok(TimeStep::Fixed(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Which ready-made scene (`[scene] kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneKind {
    /// `"paper-3d"`: the paper's tube in a periodic bath, 25 particles per ring (model-spec 1.1).
    #[serde(rename = "paper-3d")]
    Paper3d,
    /// `"lumen-3d"`: the same tube with liquid inside only, 25 particles per ring.
    #[serde(rename = "lumen-3d")]
    Lumen3d,
    /// `"coarse-3d"`: the lumen-only tube at 12 particles per ring.
    #[serde(rename = "coarse-3d")]
    Coarse3d,
    /// `"channel-2d"`: a 2D channel between two membrane walls, 25 particles per "ring" pitch.
    #[serde(rename = "channel-2d")]
    Channel2d,
}

impl SceneKind {
    /// Every kind, in documentation order.
    pub const ALL: [SceneKind; 4] = [SceneKind::Paper3d, SceneKind::Lumen3d, SceneKind::Coarse3d, SceneKind::Channel2d];

    /// The name used in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            SceneKind::Paper3d => "paper-3d",
            SceneKind::Lumen3d => "lumen-3d",
            SceneKind::Coarse3d => "coarse-3d",
            SceneKind::Channel2d => "channel-2d",
        }
    }

    /// Particles per ring unless overridden (the lattice pitch is dL = 2πR/this).
    pub fn default_particles_per_ring(self) -> usize {
        match self {
            SceneKind::Coarse3d => 12,
            _ => PAPER_PARTICLES_PER_RING,
        }
    }

    /// 2 or 3.
    pub fn dimension(self) -> usize {
        match self {
            SceneKind::Channel2d => 2,
            _ => 3,
        }
    }

    /// Where the liquid of a tube scene is (`None` for the channel).
    pub fn liquid(self) -> Option<Liquid> {
        match self {
            SceneKind::Paper3d => Some(Liquid::Bath),
            SceneKind::Lumen3d | SceneKind::Coarse3d => Some(Liquid::LumenOnly),
            SceneKind::Channel2d => None,
        }
    }
}

/// `[scene]`: which scene and at what resolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// The scene. Required.
    pub kind: SceneKind,
    /// Membrane particles per ring (per wall column pitch in 2D). Default: the kind's (25, or
    /// 12 for coarse-3d); range [8, 200]. Quantities given "at paper resolution" (forces,
    /// contact) are rescaled by the scene builder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles_per_ring: Option<usize>,
    /// Rings along the axis. Default 4·particles_per_ring (keeps the paper's tube length
    /// L = 0.628 m); range [max(4, 2·actuator.section_rings), 100 000].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rings: Option<usize>,
    /// Axial length of a luminal bolus, m: the lumen holds liquid only over this length,
    /// starting at the receiving segment (ahead of the wave's start), and is empty elsewhere
    /// (a bath, if the scene has one, stays). Default none = the lumen is full; range
    /// (0, L] (L = rings·dL). The omniscient baseline's position input is informative only
    /// with a bolus.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bolus_length: Option<f64>,
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self { kind: SceneKind::Paper3d, particles_per_ring: None, rings: None, bolus_length: None }
    }
}

/// The liquid's viscosity model (`[liquid] model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LiquidModel {
    /// `"lammps-compatible"`: Monaghan Π with α = 1, the viscosity is a label of c₀ (model-spec 2.1–2.2).
    #[default]
    LammpsCompatible,
    /// `"physical"`: Morris 1997 laminar viscosity with μ, c₀ from Mach and density limits (model-spec 2.3).
    Physical,
}

/// `[liquid]`: the luminal content (and bath).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiquidSpec {
    /// Dynamic viscosity μ, Pa·s. Required; range (0, 100]. The paper's: 7.85e-3, 7.85e-2, 7.85e-1.
    pub viscosity: f64,
    /// Viscosity model. Default `"lammps-compatible"`.
    #[serde(default)]
    pub model: LiquidModel,
    /// Sound speed c₀, m/s, overriding the model's rule (module docs). Default none; range (0, 1000].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sound_speed: Option<f64>,
}

impl Default for LiquidSpec {
    fn default() -> Self {
        Self { viscosity: 7.85e-3, model: LiquidModel::LammpsCompatible, sound_speed: None }
    }
}

/// `[membrane]`: the lattice-spring wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MembraneSpec {
    /// Hookean spring stiffness k (F = k(r − r₀)), N/m. Default 0.5 (model-spec 1.2); range (0, 1000].
    pub stiffness: f64,
    /// Membrane–membrane cosine repulsion of non-bonded particles (model-spec 1.3), same form
    /// as the fluid contact. Default false: the paper's model has none (model-spec 1.3; what
    /// it changes is measured in docs/decisions.md).
    pub repulsion: bool,
    /// Axial anchor spring per particle (the mesentery), N/m. Default 0 (off, as the paper);
    /// range [0, 1000].
    pub anchor_stiffness: f64,
}

impl Default for MembraneSpec {
    fn default() -> Self {
        Self { stiffness: 0.5, repulsion: false, anchor_stiffness: 0.0 }
    }
}

/// `[actuator]`: the peristaltic contraction (model-spec 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// Rings of the propulsive (and of the receiving) segment ΔL. Default 10; range
    /// [1, rings/2].
    pub section_rings: usize,
    /// Inward force on each particle of ΔL at paper resolution, N (rescaled ∝ dL² at other
    /// resolutions). Default 1e-3; range [0, 1].
    pub force: f64,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { section_rings: 10, force: 1e-3 }
    }
}

fn default_decision_interval() -> f64 {
    0.1
}
fn default_delta_v() -> f64 {
    1e-3
}
fn default_speed_max() -> f64 {
    0.1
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
    /// keep or lower v_WAVE by `delta_v` (model-spec 4), v_WAVE clamped to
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

    /// The scheduled wave speed at clock time `t` (s) for fixed and ramp controls; `None`
    /// for a policy (the network decides).
    pub fn scheduled_speed(&self, t: f64) -> Option<f64> {
        match *self {
            WaveSpec::Fixed { speed } => Some(speed),
            WaveSpec::Ramp { ramp_from, ramp_to, ramp_duration } => {
                let s = (t / ramp_duration).clamp(0.0, 1.0);
                Some(ramp_from + s * (ramp_to - ramp_from))
            }
            WaveSpec::Policy { .. } => None,
        }
    }
}

/// `[inflammation]`: digital inflammation of the network's perception (model-spec 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InflammationSpec {
    /// Degree φ, percent: the network perceives ε/(1 − φ/100). Required; range [0, 100).
    pub degree: f64,
    /// `[x_start, x_end]`, m along the tube axis, where the perception is inflamed (a sensor
    /// counts when its axial position, wrapped into [0, L), lies in [x_start, x_end)).
    /// Default none = the whole tube; range 0 ≤ x_start < x_end ≤ L (L = rings·dL).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[f64; 2]>,
    /// Clock time from which the inflammation acts, s. Default 0; range [0, 1e6].
    #[serde(default)]
    pub onset: f64,
}

impl InflammationSpec {
    /// The perception transform of the network crate.
    pub fn perception(&self) -> Inflammation {
        Inflammation::new(self.degree).unwrap_or(Inflammation::HEALTHY)
    }

    /// Whether a sensor at axial position `x` (m) is inflamed at clock time `time` (s), on a
    /// tube of length `tube_length` (m).
    pub fn applies(&self, time: f64, x: f64, tube_length: f64) -> bool {
        if time < self.onset {
            return false;
        }
        match self.region {
            None => true,
            Some([a, b]) => {
                let x = x.rem_euclid(tube_length);
                a <= x && x < b
            }
        }
    }
}

/// `[outputs]`: what the run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Steps between time-series rows. Default 10; range [1, 1e9].
    pub every: u64,
    /// Steps between particle snapshots, 0 = none. Default 0; range [0, 1e9].
    pub snapshots: u64,
    /// Draw the plots at the end of the run. Default true.
    pub plots: bool,
    /// Plateau window, s: the summary's plateau values are means over the last this many
    /// seconds of the run. Default none = the second half of the run; range (0, duration].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plateau: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { every: 10, snapshots: 0, plots: true, plateau: None }
    }
}

fn default_settle() -> f64 {
    0.5
}

/// One run of the model, as data (module docs; every field is documented with unit, default
/// and range in `docs/scenarios.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (used for output folders). Required; 1–100 characters from `A–Z a–z 0–9 - _ .`.
    pub name: String,
    /// Free text. Default empty.
    #[serde(default)]
    pub description: String,
    /// Seeds every random stream of the run (policy sampling when `wave.greedy = false`,
    /// training). The physics itself is deterministic. Default 0; range [0, 2⁶³ − 1] (a TOML
    /// integer).
    #[serde(default)]
    pub seed: u64,
    /// Simulated time after settling, s. Required; range (0, 1e6].
    pub duration: f64,
    /// Settling time with the actuator off before the clock starts, s (model-spec 1.4).
    /// Default 0.5; range [0, 1e6].
    #[serde(default = "default_settle")]
    pub settle: f64,
    /// `"auto"` or a time step in s. Default `"auto"`; a fixed step must not exceed the
    /// binding stability limit of the built world.
    #[serde(default)]
    pub time_step: TimeStep,
    /// `[scene]`. Required (at least `kind`).
    pub scene: SceneSpec,
    /// `[liquid]`. Required (at least `viscosity`).
    pub liquid: LiquidSpec,
    /// `[membrane]`. Default: the paper's wall.
    #[serde(default)]
    pub membrane: MembraneSpec,
    /// `[actuator]`. Default: the paper's contraction.
    #[serde(default)]
    pub actuator: ActuatorSpec,
    /// `[wave]`. Required (at least `control` and what it needs).
    pub wave: WaveSpec,
    /// `[inflammation]`. Default none (healthy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inflammation: Option<InflammationSpec>,
    /// `[outputs]`. Default: a row every 10 steps, no snapshots, plots.
    #[serde(default)]
    pub outputs: OutputSpec,
}

impl Default for Scenario {
    /// The paper's scene at the low viscosity with a fixed 5 cm/s wave for 5 s; the starting
    /// point of [`Scenario::builder`].
    fn default() -> Self {
        Self {
            name: "custom".to_string(),
            description: String::new(),
            seed: 0,
            duration: 5.0,
            settle: default_settle(),
            time_step: TimeStep::Auto,
            scene: SceneSpec::default(),
            liquid: LiquidSpec::default(),
            membrane: MembraneSpec::default(),
            actuator: ActuatorSpec::default(),
            wave: WaveSpec::Fixed { speed: 0.05 },
            inflammation: None,
            outputs: OutputSpec::default(),
        }
    }
}

/// Sound speed of the LAMMPS-compatible liquid whose viscosity label is `viscosity`:
/// c₀ = 8μ/(ρ₀αH) (from μ = ρ₀αHc₀/8, model-spec 2.2), m/s. `support` is H, m.
pub fn lammps_sound_speed(viscosity: f64, rest_density: f64, alpha: f64, support: f64) -> f64 {
    8.0 * viscosity / (rest_density * alpha * support)
}

/// Sound speed of the physical liquid: c₀ = max(10·v_max, √(p_max/(0.01ρ₀))) (model-spec
/// 2.3: Mach ≤ 0.1 and density error ≤ 1%), m/s.
pub fn physical_sound_speed(max_speed: f64, max_pressure: f64, rest_density: f64) -> f64 {
    (10.0 * max_speed).max((max_pressure / (0.01 * rest_density)).sqrt())
}

const NAME_RANGE: &str = "1–100 characters from A–Z a–z 0–9 - _ .";
const SPEED_RANGE: &str = "[−1, 1] m/s";
const MAX_TIME: f64 = 1e6;
const MAX_COUNT: u64 = 1_000_000_000;

impl Scenario {
    /// A builder starting from [`Scenario::default`].
    ///
    /// ```
    /// use peristalsis_scenarios::scenario::{Scenario, SceneKind, TimeStep};
    ///
    /// # fn main() -> Result<(), peristalsis_scenarios::scenario::ScenarioError> {
    /// let scenario = Scenario::builder()
    ///     .name("coarse-ramp")
    ///     .scene(SceneKind::Coarse3d)
    ///     .viscosity(7.85e-2)
    ///     .ramp_wave(0.0, 0.1, 5.0)
    ///     .duration(5.0)
    ///     .time_step(TimeStep::Auto)
    ///     .inflammation(50.0, None, 2.0)
    ///     .build()?;
    /// assert_eq!(scenario.wave.initial_speed(), 0.0);
    /// # Ok(())
    /// # }
    /// ```
    pub fn builder() -> ScenarioBuilder {
        ScenarioBuilder { scenario: Scenario::default() }
    }

    /// Parses and validates a scenario from TOML text. Parse errors (unknown fields
    /// included) carry the toml crate's message, which names the key.
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        let scenario: Scenario = toml::from_str(text)?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Reads, parses and validates a scenario file; every error names the file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io { file: path.to_path_buf(), source })?;
        Scenario::from_toml_str(&text).map_err(|e| ScenarioError::File { file: path.to_path_buf(), source: Box::new(e) })
    }

    /// The scenario as TOML (parses back to an equal scenario).
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        Ok(toml::to_string(self)?)
    }

    /// Writes the scenario as a TOML file.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ScenarioError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_toml_string()?).map_err(|source| ScenarioError::Io { file: path.to_path_buf(), source })
    }

    /// Membrane particles per ring (the scene's default unless overridden).
    pub fn particles_per_ring(&self) -> usize {
        self.scene.particles_per_ring.unwrap_or(self.scene.kind.default_particles_per_ring())
    }

    /// Rings along the axis.
    pub fn ring_count(&self) -> usize {
        self.scene.rings.unwrap_or(4 * self.particles_per_ring())
    }

    /// Lattice pitch dL = 2πR/particles_per_ring, m (R = 0.025 m).
    pub fn pitch(&self) -> f64 {
        2.0 * std::f64::consts::PI * PAPER_RADIUS / self.particles_per_ring() as f64
    }

    /// SPH support H = 2·dL, m.
    pub fn support_radius(&self) -> f64 {
        2.0 * self.pitch()
    }

    /// Tube (channel) length L = rings·dL, m.
    pub fn tube_length(&self) -> f64 {
        self.ring_count() as f64 * self.pitch()
    }

    /// The actuator's pressure p_max = f/dL² at paper resolution, Pa (the force is rescaled
    /// ∝ dL², so p_max does not depend on the resolution).
    pub fn actuator_pressure(&self) -> f64 {
        let dl = 2.0 * std::f64::consts::PI * PAPER_RADIUS / PAPER_PARTICLES_PER_RING as f64;
        self.actuator.force / (dl * dl)
    }

    /// The sound speed c₀ the world gets, m/s: the override, or the model's rule (module docs).
    pub fn sound_speed(&self) -> f64 {
        if let Some(c0) = self.liquid.sound_speed {
            return c0;
        }
        match self.liquid.model {
            LiquidModel::LammpsCompatible => lammps_sound_speed(self.liquid.viscosity, REST_DENSITY, LAMMPS_ALPHA, self.support_radius()),
            LiquidModel::Physical => physical_sound_speed(self.wave.max_speed(), self.actuator_pressure(), REST_DENSITY),
        }
    }

    /// Checks every field; the error names the field (dotted path), its unit and the valid
    /// range. The time step against the stability limits is checked by [`Scenario::build`].
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let name_ok = !self.name.is_empty()
            && self.name.chars().count() <= 100
            && self.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !name_ok {
            return Err(invalid("name", format!("{:?}", self.name), "", NAME_RANGE));
        }
        if self.seed > i64::MAX as u64 {
            return Err(invalid("seed", self.seed, "", "[0, 9223372036854775807] (a TOML integer)"));
        }
        check("duration", self.duration, "s", "(0, 1e6] s", |v| v > 0.0 && v <= MAX_TIME)?;
        check("settle", self.settle, "s", "[0, 1e6] s", |v| (0.0..=MAX_TIME).contains(&v))?;
        if let TimeStep::Fixed(dt) = self.time_step {
            check("time_step", dt, "s", "\"auto\" or (0, the binding stability limit] s", |v| v > 0.0)?;
        }

        if let Some(n) = self.scene.particles_per_ring {
            if !(8..=200).contains(&n) {
                return Err(invalid("scene.particles_per_ring", n, "", "[8, 200]"));
            }
        }
        let rings = self.ring_count();
        let min_rings = 4.max(2 * self.actuator.section_rings);
        if !(min_rings..=100_000).contains(&rings) {
            let range = format!("[{min_rings}, 100000] (≥ 4 and ≥ 2·actuator.section_rings)");
            return Err(invalid("scene.rings", rings, "", &range));
        }

        if let Some(b) = self.scene.bolus_length {
            let range = format!("(0, L = {:.6}] m", self.tube_length());
            check("scene.bolus_length", b, "m", &range, |v| v > 0.0 && v <= self.tube_length() * (1.0 + 1e-9))?;
        }

        check("liquid.viscosity", self.liquid.viscosity, "Pa·s", "(0, 100] Pa·s", |v| v > 0.0 && v <= 100.0)?;
        if let Some(c0) = self.liquid.sound_speed {
            check("liquid.sound_speed", c0, "m/s", "(0, 1000] m/s", |v| v > 0.0 && v <= 1000.0)?;
        }

        check("membrane.stiffness", self.membrane.stiffness, "N/m", "(0, 1000] N/m", |v| v > 0.0 && v <= 1000.0)?;
        check("membrane.anchor_stiffness", self.membrane.anchor_stiffness, "N/m", "[0, 1000] N/m", |v| (0.0..=1000.0).contains(&v))?;

        let sr = self.actuator.section_rings;
        if sr == 0 || 2 * sr > rings {
            return Err(invalid("actuator.section_rings", sr, "", &format!("[1, {}] (rings/2)", rings / 2)));
        }
        check("actuator.force", self.actuator.force, "N", "[0, 1] N", |v| (0.0..=1.0).contains(&v))?;

        match &self.wave {
            WaveSpec::Fixed { speed } => check("wave.speed", *speed, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?,
            WaveSpec::Ramp { ramp_from, ramp_to, ramp_duration } => {
                check("wave.ramp_from", *ramp_from, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?;
                check("wave.ramp_to", *ramp_to, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?;
                check("wave.ramp_duration", *ramp_duration, "s", "(0, 1e6] s", |v| v > 0.0 && v <= MAX_TIME)?;
            }
            WaveSpec::Policy { policy, decision_interval, delta_v, speed_min, speed_max, greedy: _, initial_speed } => {
                if let Some(p) = policy {
                    if p.as_os_str().is_empty() {
                        return Err(invalid("wave.policy", "\"\"", "", "a non-empty path (or omit the key: supplied by the caller)"));
                    }
                }
                let range = format!("(0, duration = {}] s", self.duration);
                check("wave.decision_interval", *decision_interval, "s", &range, |v| v > 0.0 && v <= self.duration)?;
                check("wave.delta_v", *delta_v, "m/s", "(0, 1] m/s", |v| v > 0.0 && v <= 1.0)?;
                check("wave.speed_max", *speed_max, "m/s", "(0, 1] m/s", |v| v > 0.0 && v <= 1.0)?;
                let range = format!("[0, speed_max = {speed_max}) m/s");
                check("wave.speed_min", *speed_min, "m/s", &range, |v| v >= 0.0 && v < *speed_max)?;
                if let Some(v0) = initial_speed {
                    let range = format!("[speed_min = {speed_min}, speed_max = {speed_max}] m/s");
                    check("wave.initial_speed", *v0, "m/s", &range, |v| v >= *speed_min && v <= *speed_max)?;
                }
            }
        }

        if let Some(inf) = &self.inflammation {
            check("inflammation.degree", inf.degree, "%", "[0, 100) %", |v| (0.0..100.0).contains(&v))?;
            if let Some([a, b]) = inf.region {
                let length = self.tube_length();
                let range = format!("0 ≤ x_start < x_end ≤ L = {length:.6} m");
                let ok = a.is_finite() && b.is_finite() && 0.0 <= a && a < b && b <= length * (1.0 + 1e-9);
                if !ok {
                    return Err(invalid("inflammation.region", format!("[{a}, {b}]"), "m", &range));
                }
            }
            check("inflammation.onset", inf.onset, "s", "[0, 1e6] s", |v| (0.0..=MAX_TIME).contains(&v))?;
        }

        if !(1..=MAX_COUNT).contains(&self.outputs.every) {
            return Err(invalid("outputs.every", self.outputs.every, "steps", "[1, 1e9] steps"));
        }
        if self.outputs.snapshots > MAX_COUNT {
            return Err(invalid("outputs.snapshots", self.outputs.snapshots, "steps", "[0, 1e9] steps (0 = none)"));
        }
        if let Some(window) = self.outputs.plateau {
            let duration = self.duration;
            check("outputs.plateau", window, "s", &format!("(0, duration = {duration}] s"), |v| v > 0.0 && v <= duration)?;
        }
        Ok(())
    }

    /// The scene parameters this scenario maps onto (values at paper resolution where the
    /// scene builder rescales them). The time step is the world default, a placeholder:
    /// [`Scenario::build`] sets it from the built world's limits.
    pub fn scene_parameters(&self) -> SceneParameters {
        let mut p = SceneParameters {
            particles_per_ring: self.particles_per_ring(),
            rings: Some(self.ring_count()),
            radius: PAPER_RADIUS,
            rest_density: REST_DENSITY,
            sound_speed: self.sound_speed(),
            viscosity: match self.liquid.model {
                LiquidModel::LammpsCompatible => ViscosityModel::LammpsCompatible { alpha: LAMMPS_ALPHA },
                LiquidModel::Physical => ViscosityModel::Physical { dynamic_viscosity: self.liquid.viscosity },
            },
            spring_stiffness: self.membrane.stiffness,
            bolus_length: self.scene.bolus_length,
            ..SceneParameters::default()
        };
        p.world.membrane_repulsion = self.membrane.repulsion.then(CosineContact::default);
        p.world.anchor_stiffness = self.membrane.anchor_stiffness;
        // The paper's wall leaks by design (model-spec 1.4; LAMMPS leaks the same way): in its
        // model the leak is measured and reported, never a stop.
        p.world.guard.stop_on_leak = self.liquid.model != LiquidModel::LammpsCompatible;
        p.actuator.section_rings = self.actuator.section_rings;
        p.actuator.force = self.actuator.force;
        p.actuator.wave_speed = self.wave.initial_speed();
        p.actuator.position = 0.0;
        p.actuator.enabled = true;
        p
    }

    /// Validates, builds the world, and sets its time step (`"auto"`: 0.9 × the binding
    /// stability limit, at most 2e-3 s, [`Scenario::binding_limit`]: the world's own limits at rest and the
    /// [`Scenario::anticipated_limits`] of the running wave; a fixed step past that limit is
    /// an error naming `time_step` and the limit). The actuator is on, with the scenario's section and force, at x_c = 0 and
    /// the initial wave speed ([`WaveSpec::initial_speed`]); nothing else drives the
    /// speed: that is the wave controller's job. The world is not settled (the runner calls
    /// [`Simulation::settle`] with [`Scenario::settle`], or use [`Scenario::build_settled`]).
    pub fn build(&self) -> Result<Box<dyn Simulation>, ScenarioError> {
        self.validate()?;
        let mut params = self.scene_parameters();
        // Provisional: the limits are only known once the world exists; checked below.
        params.world.allow_unstable_time_step = true;
        Ok(match self.scene.kind.liquid() {
            Some(liquid) => Box::new(self.set_time_step(scenes::tube(&params, liquid)?)?),
            None => Box::new(self.set_time_step(scenes::channel(&params)?)?),
        })
    }

    /// The 3D tube world of a `paper-3d`, `lumen-3d` or `coarse-3d` scenario as its concrete
    /// type (what [`Scenario::build`] boxes), for code that needs the particle arrays, e.g.
    /// the LAMMPS export. A 2D scene is an error naming `scene.kind`.
    pub fn build_tube(&self) -> Result<World<3, AnyKernel, AnyViscosity>, ScenarioError> {
        self.validate()?;
        let Some(liquid) = self.scene.kind.liquid() else {
            return Err(invalid("scene.kind", self.scene.kind.name(), "", "a 3D tube scene (paper-3d, lumen-3d, coarse-3d)"));
        };
        let mut params = self.scene_parameters();
        params.world.allow_unstable_time_step = true;
        self.set_time_step(scenes::tube(&params, liquid)?)
    }

    /// [`Scenario::build`], then [`Simulation::settle`] for `settle` s, then the wave put
    /// back at x_c = 0 and the initial speed (the wave front moves during settling even
    /// with the force off). The clock then reads 0.
    pub fn build_settled(&self) -> Result<Box<dyn Simulation>, ScenarioError> {
        let mut sim = self.build()?;
        sim.actuator_mut().wave_speed = 0.0;
        sim.settle(self.settle)?;
        let actuator = sim.actuator_mut();
        actuator.position = 0.0;
        actuator.wave_speed = self.wave.initial_speed();
        Ok(sim)
    }

    /// Stability limits (model-spec 6) that the freshly built world, at rest, cannot see, s:
    /// the CFL limit with |v|max = the wave's top speed ([`WaveSpec::max_speed`]), and the
    /// body-force limit 0.25·√(ℓ/a) of the actuator's acceleration a = f/m on a membrane
    /// particle (ℓ = H/2, f and m at the scene's resolution).
    pub fn anticipated_limits(&self) -> [(&'static str, f64); 2] {
        let dl = self.pitch();
        let l = 0.5 * self.support_radius();
        let cfl = 0.25 * l / (self.sound_speed() + self.wave.max_speed());
        let paper_dl = 2.0 * std::f64::consts::PI * PAPER_RADIUS / PAPER_PARTICLES_PER_RING as f64;
        let force = self.actuator.force * (dl / paper_dl).powi(2);
        let acceleration = force / (REST_DENSITY * dl * dl * dl);
        let body_force = if acceleration > 0.0 { 0.25 * (l / acceleration).sqrt() } else { f64::INFINITY };
        [("CFL at the wave's top speed", cfl), ("actuator body force", body_force)]
    }

    /// The binding limit of a built world: the smallest of its own [`StabilityLimits`] and
    /// [`Scenario::anticipated_limits`], with its name, s.
    pub fn binding_limit(&self, limits: &StabilityLimits) -> (&'static str, f64) {
        self.anticipated_limits().into_iter().fold(limits.binding(), |best, x| if x.1 < best.1 { x } else { best })
    }

    fn set_time_step<const D: usize, K: Kernel, V: Viscosity>(&self, mut world: World<D, K, V>) -> Result<World<D, K, V>, ScenarioError> {
        let (binding, limit) = self.binding_limit(&world.stability_limits());
        let dt = match self.time_step {
            TimeStep::Auto if limit.is_finite() => (AUTO_TIME_STEP_FRACTION * limit).min(AUTO_TIME_STEP_MAX),
            TimeStep::Auto => return Err(invalid("time_step", "auto", "", "a fixed time step (this world has no finite stability limit)")),
            TimeStep::Fixed(dt) if dt > limit => return Err(ScenarioError::UnstableTimeStep { time_step: dt, binding, limit }),
            TimeStep::Fixed(dt) => dt,
        };
        world.params.time_step = dt;
        world.params.allow_unstable_time_step = false;
        world.check_time_step()?;
        Ok(world)
    }
}

/// Writes a [`Scenario`] in code; every setter takes the field's unit as documented on the
/// field, and [`ScenarioBuilder::build`] validates.
#[derive(Debug, Clone)]
pub struct ScenarioBuilder {
    scenario: Scenario,
}

impl ScenarioBuilder {
    /// `name`.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.scenario.name = name.into();
        self
    }
    /// `description`.
    pub fn description(mut self, description: impl Into<String>) -> Self {
        self.scenario.description = description.into();
        self
    }
    /// `seed`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.scenario.seed = seed;
        self
    }
    /// `duration`, s.
    pub fn duration(mut self, seconds: f64) -> Self {
        self.scenario.duration = seconds;
        self
    }
    /// `settle`, s.
    pub fn settle(mut self, seconds: f64) -> Self {
        self.scenario.settle = seconds;
        self
    }
    /// `time_step`.
    pub fn time_step(mut self, time_step: TimeStep) -> Self {
        self.scenario.time_step = time_step;
        self
    }
    /// `scene.kind`.
    pub fn scene(mut self, kind: SceneKind) -> Self {
        self.scenario.scene.kind = kind;
        self
    }
    /// `scene.particles_per_ring`.
    pub fn particles_per_ring(mut self, n: usize) -> Self {
        self.scenario.scene.particles_per_ring = Some(n);
        self
    }
    /// `scene.rings`.
    pub fn rings(mut self, n: usize) -> Self {
        self.scenario.scene.rings = Some(n);
        self
    }
    /// `liquid.viscosity`, Pa·s.
    pub fn viscosity(mut self, viscosity: f64) -> Self {
        self.scenario.liquid.viscosity = viscosity;
        self
    }
    /// `liquid.model`.
    pub fn liquid_model(mut self, model: LiquidModel) -> Self {
        self.scenario.liquid.model = model;
        self
    }
    /// `liquid.sound_speed`, m/s (override of the model's rule).
    pub fn sound_speed(mut self, c0: f64) -> Self {
        self.scenario.liquid.sound_speed = Some(c0);
        self
    }
    /// `[membrane]`.
    pub fn membrane(mut self, membrane: MembraneSpec) -> Self {
        self.scenario.membrane = membrane;
        self
    }
    /// `[actuator]`.
    pub fn actuator(mut self, actuator: ActuatorSpec) -> Self {
        self.scenario.actuator = actuator;
        self
    }
    /// `[wave]`, any control.
    pub fn wave(mut self, wave: WaveSpec) -> Self {
        self.scenario.wave = wave;
        self
    }
    /// `[wave] control = "fixed"` at `speed` m/s.
    pub fn fixed_wave(self, speed: f64) -> Self {
        self.wave(WaveSpec::Fixed { speed })
    }
    /// `[wave] control = "ramp"` from `from` to `to` m/s over `duration` s.
    pub fn ramp_wave(self, from: f64, to: f64, duration: f64) -> Self {
        self.wave(WaveSpec::Ramp { ramp_from: from, ramp_to: to, ramp_duration: duration })
    }
    /// `[wave] control = "policy"` with the defaults and an optional policy file.
    pub fn policy_wave(self, policy: Option<PathBuf>) -> Self {
        self.wave(WaveSpec::policy(policy))
    }
    /// `[inflammation]`: φ in percent, region in m (`None` = whole tube), onset in s.
    pub fn inflammation(mut self, degree: f64, region: Option<[f64; 2]>, onset: f64) -> Self {
        self.scenario.inflammation = Some(InflammationSpec { degree, region, onset });
        self
    }
    /// `[outputs]`.
    pub fn outputs(mut self, outputs: OutputSpec) -> Self {
        self.scenario.outputs = outputs;
        self
    }
    /// The scenario, validated.
    pub fn build(self) -> Result<Scenario, ScenarioError> {
        self.scenario.validate()?;
        Ok(self.scenario)
    }
}
