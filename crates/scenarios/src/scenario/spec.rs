//! The sections of a scenario file other than `[wave]`: `[scene]`, `[liquid]`, `[membrane]`,
//! `[actuator]`, `[inflammation]`, `[outputs]`, and the time step.

pub use crate::inflammation::InflammationSpec;
use peristalsis_core::paper;
use peristalsis_coupling::scenes::Liquid;
use peristalsis_sph::kernel::KernelKind;
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Morris1997};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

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
    /// `"paper-3d"`: the paper's tube in a periodic bath, 25 particles per ring (docs/model.md §1.1).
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
            _ => paper::PARTICLES_PER_RING,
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
    /// 12 for coarse-3d); range [8, 34] in 3D (the tube fits its box of 11 pitches,
    /// [`MAX_TUBE_PARTICLES_PER_RING`](super::MAX_TUBE_PARTICLES_PER_RING)), [8, 200] in 2D.
    /// Quantities given "at paper resolution" (forces, contact) are rescaled by the scene
    /// builder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub particles_per_ring: Option<usize>,
    /// Rings along the axis. Default 4·particles_per_ring (keeps the paper's tube length
    /// L = 0.628 m); range [max(4, 2·actuator.section_rings), 100 000] and at most
    /// [`MAX_PARTICLES`](super::MAX_PARTICLES) particles ([`Scenario::particle_bound`](super::Scenario::particle_bound)).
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
    /// `"lammps-compatible"`: Monaghan Π with α = 1, the viscosity is a label of c₀ (docs/model.md §2.1–2.2).
    #[default]
    LammpsCompatible,
    /// `"physical"`: Morris 1997 laminar viscosity with μ, c₀ from Mach and density limits (docs/model.md §2.3).
    Physical,
}

impl LiquidModel {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::LammpsCompatible => "lammps-compatible",
            Self::Physical => "physical",
        }
    }

    /// The viscosity of this model for the scenario's `liquid.viscosity` μ (Pa·s): Monaghan Π
    /// with the LAMMPS α (μ is only a label of c₀ there), or Morris 1997 with μ itself.
    pub fn viscosity(self, dynamic_viscosity: f64) -> AnyViscosity {
        match self {
            Self::LammpsCompatible => AnyViscosity::Monaghan(Monaghan { alpha: paper::LAMMPS_ALPHA }),
            Self::Physical => AnyViscosity::Morris1997(Morris1997 { dynamic_viscosity, regularisation: 0.0 }),
        }
    }

    /// The kernels the model can use: `lammps-compatible` is LAMMPS `sph/taitwater`, whose kernel
    /// is Lucy (docs/model.md §2.1); `physical` takes any kernel of the registry.
    pub fn kernels(self) -> &'static [KernelKind] {
        match self {
            Self::LammpsCompatible => &[KernelKind::Lucy],
            Self::Physical => KernelKind::ALL,
        }
    }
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
    /// SPH kernel, support H = 2·dL: a name of the sph crate's registry ([`KernelKind::ALL`]).
    /// Default `"lucy"`; [`LiquidModel::kernels`] are the ones the model admits.
    #[serde(default)]
    pub kernel: KernelKind,
    /// Sound speed c₀, m/s, overriding the model's rule (module docs). Default none; range (0, 1000].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sound_speed: Option<f64>,
}

impl Default for LiquidSpec {
    fn default() -> Self {
        Self { viscosity: paper::VISCOSITIES[0], model: LiquidModel::LammpsCompatible, kernel: KernelKind::Lucy, sound_speed: None }
    }
}

/// `[membrane]`: the lattice-spring wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MembraneSpec {
    /// Hookean spring stiffness k (F = k(r − r₀)), N/m. Default 0.5 (docs/model.md §1.2); range (0, 1000].
    pub stiffness: f64,
    /// Membrane–membrane cosine repulsion of non-bonded particles (docs/model.md §1.3), same form
    /// as the fluid contact. Default false: the paper's model has none (docs/model.md §1.3; what
    /// it changes is measured in docs/decisions.md).
    pub repulsion: bool,
    /// Axial anchor spring per particle (the mesentery), N/m. Default 0 (off, as the paper);
    /// range [0, 1000].
    pub anchor_stiffness: f64,
}

impl Default for MembraneSpec {
    fn default() -> Self {
        Self { stiffness: paper::SPRING_CONSTANT, repulsion: false, anchor_stiffness: 0.0 }
    }
}

/// `[actuator]`: the peristaltic contraction (docs/model.md §3).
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
        Self { section_rings: paper::SECTION_RINGS, force: paper::CONTRACTION_FORCE }
    }
}

/// `[outputs]`: what the run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Steps between time-series rows. Default 10; range [1, 1e9], at most
    /// [`MAX_ROWS`](super::MAX_ROWS) rows a run.
    pub every: u64,
    /// Steps between particle snapshots, 0 = none. Default 0; range [0, 1e9], at most
    /// [`MAX_SNAPSHOTS`](super::MAX_SNAPSHOTS) snapshots a run.
    pub snapshots: u64,
    /// Draw the plots at the end of the run. Default true.
    pub plots: bool,
    /// Plateau window, s: the summary's plateau values are means over the last this many
    /// seconds of the run. Default none = the second half of the run; range (0, duration].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub plateau: Option<f64>,
    /// Run the swept crossing check (docs/sealed-wall.md §1) on the paper's wall too, so
    /// `timeseries.csv`'s `crossings` column counts the liquid that crossed it. Default false:
    /// it costs ~30% of a paper-scene step, and the leak count already measures that wall;
    /// without it the column reads `nan` (not measured). A sealed scenario always counts.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub count_crossings: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self { every: 10, snapshots: 0, plots: true, plateau: None, count_crossings: false }
    }
}
