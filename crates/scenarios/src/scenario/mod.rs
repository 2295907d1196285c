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
//! **`extends`.** A file may name a base, `extends = "healthy-low"` (a preset) or
//! `extends = "base.toml"` (a file, relative to the extending file's directory), and state
//! only what differs: the base is resolved first (chains allowed), the file's keys replace
//! the base's, tables merge key by key, and a `[wave]` naming another `control` replaces the
//! base's. A cycle, an unknown preset or a missing file is a [`ScenarioError::Extends`]
//! naming the file, the value and the chain. Only the resolved scenario is validated.
//!
//! **Viscosity → sound speed.** With `model = "lammps-compatible"` the paper's viscosity is a
//! label of the sound speed (docs/model.md §2.2): μ = ρ₀αHc₀/8 with α = 1 and H = 2·dL the SPH
//! support of the scene (dL = 2πR/particles_per_ring), so c₀ = 8μ/(ρ₀αH)
//! ([`lammps_sound_speed`]; μ = 7.85e-3 Pa·s at 25 particles per ring gives c₀ = 0.005 m/s).
//! With `model = "physical"` the Morris viscosity is μ itself and
//! c₀ = max(10·v_max, √(p_max/(0.01ρ₀))) (docs/model.md §2.3, [`physical_sound_speed`]), with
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

mod build;
mod builder;
mod error;
mod extends;
mod spec;
mod validate;
mod wave;

pub use builder::ScenarioBuilder;
pub use error::ScenarioError;
pub(crate) use extends::preset_chain;
use extends::Origin;
/// ρ₀ and α of the liquid are the paper's (docs/model.md §2.1; not scenario fields).
pub use peristalsis_core::paper::{LAMMPS_ALPHA, REST_DENSITY};
pub use spec::{ActuatorSpec, InflammationSpec, LiquidModel, LiquidSpec, MembraneSpec, OutputSpec, SceneKind, SceneSpec, TimeStep};
pub use validate::{MAX_PARTICLES, MAX_PARTICLES_PER_RING, MAX_ROWS, MAX_SNAPSHOTS, MAX_STEPS, MAX_TUBE_PARTICLES_PER_RING};
pub use wave::WaveSpec;

use peristalsis_core::paper;
use peristalsis_coupling::scenes::Geometry;
pub use peristalsis_coupling::sealed::SealOptions;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The auto time step as a fraction of the binding stability limit.
pub const AUTO_TIME_STEP_FRACTION: f64 = 0.9;
/// The auto time step never exceeds the paper's, s: stable is not accurate (the strain's
/// dependence on the step near the stability limit is measured in docs/scenarios.md,
/// "Decisions", the "auto" time step).
pub const AUTO_TIME_STEP_MAX: f64 = 2e-3;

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
    /// Simulated time after settling, s. Required; range (0, 1e6], and at most
    /// [`MAX_STEPS`] steps with `settle` ([`Scenario::check_run_length`]).
    pub duration: f64,
    /// Settling time before the clock starts, s: the wall settles with the actuator's force off
    /// and the wave at rest, then the wave starts at x_c = 0 (docs/model.md §1.4;
    /// [`crate::control::start_episode`]). Default 0.5; range [0, 1e6].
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
    /// `[sealed]`: the sealed wall (docs/sealed-wall.md): a surface contact liquid cannot
    /// cross, the crossing guard, rings that reopen (tubes) or a transverse anchor (the
    /// channel), the wall's own time step. Its fields are
    /// [`SealOptions`](peristalsis_coupling::sealed::SealOptions)'; an empty `[sealed]` table
    /// takes every default. Default none: the paper's wall (`lammps-compatible`'s cosine
    /// contact, which leaks, docs/model.md §1.4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sealed: Option<SealOptions>,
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
            sealed: None,
        }
    }
}

/// Sound speed of the LAMMPS-compatible liquid whose viscosity label is `viscosity`:
/// c₀ = 8μ/(ρ₀αH) (from μ = ρ₀αHc₀/8, docs/model.md §2.2), m/s. `support` is H, m.
pub fn lammps_sound_speed(viscosity: f64, rest_density: f64, alpha: f64, support: f64) -> f64 {
    8.0 * viscosity / (rest_density * alpha * support)
}

/// Sound speed of the physical liquid: c₀ = max(10·v_max, √(p_max/(0.01ρ₀))) (docs/model.md
/// §2.3: Mach ≤ 0.1 and density error ≤ 1%), m/s.
pub fn physical_sound_speed(max_speed: f64, max_pressure: f64, rest_density: f64) -> f64 {
    (10.0 * max_speed).max((max_pressure / (0.01 * rest_density)).sqrt())
}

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

    /// Parses and validates a scenario from TOML text, resolving its `extends` (a preset
    /// name, or a path ending in `.toml` relative to the working directory; module
    /// `extends`). Parse errors (unknown fields included) carry the toml crate's message,
    /// which names the key.
    pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
        extends::resolve(text, &Origin::Text)
    }

    /// A shipped preset, resolved and validated (`None` for an unknown name).
    pub fn from_preset(name: &str) -> Option<Result<Scenario, ScenarioError>> {
        let text = crate::presets::text(name)?;
        Some(extends::resolve(text, &Origin::Preset(name.to_string())))
    }

    /// Reads, parses and validates a scenario file, resolving its `extends` (a preset name,
    /// or a path ending in `.toml` relative to the file's directory); every error names the
    /// file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io { file: path.to_path_buf(), source })?;
        extends::resolve(&text, &Origin::File(path.to_path_buf())).map_err(|e| match e {
            // It names the file already, and the chain.
            ScenarioError::Extends { .. } => e,
            e => ScenarioError::File { file: path.to_path_buf(), source: Box::new(e) },
        })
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

    /// The scene's geometry (pitch, support, length, resolution scaling), as the scene
    /// builder computes it.
    pub fn geometry(&self) -> Geometry {
        Geometry::new(self.particles_per_ring(), self.scene.rings)
    }

    /// Rings along the axis (default 4·particles_per_ring).
    pub fn ring_count(&self) -> usize {
        self.geometry().rings
    }

    /// Lattice pitch dL = 2πR/particles_per_ring, m (R = 0.025 m).
    pub fn pitch(&self) -> f64 {
        self.geometry().pitch()
    }

    /// SPH support H = 2·dL, m.
    pub fn support_radius(&self) -> f64 {
        self.geometry().support_radius()
    }

    /// Tube (channel) length L = rings·dL, m.
    pub fn tube_length(&self) -> f64 {
        self.geometry().length()
    }

    /// The actuator's pressure p_max = f/dL² at paper resolution, Pa (the force is rescaled
    /// ∝ dL², so p_max does not depend on the resolution).
    pub fn actuator_pressure(&self) -> f64 {
        let dl = paper::LATTICE_PITCH;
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
}
