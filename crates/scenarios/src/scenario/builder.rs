//! [`ScenarioBuilder`]: a scenario written in code.

use super::{
    ActuatorSpec, InflammationSpec, LiquidModel, MembraneSpec, OutputSpec, Scenario, ScenarioError, SceneKind, TimeStep, WaveSpec,
};
use peristalsis_sph::kernel::KernelKind;
use std::path::PathBuf;

/// Writes a [`Scenario`] in code; every setter takes the field's unit as documented on the
/// field, and [`ScenarioBuilder::build`] validates.
#[derive(Debug, Clone)]
pub struct ScenarioBuilder {
    pub(super) scenario: Scenario,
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
    /// `liquid.kernel`.
    pub fn kernel(mut self, kernel: KernelKind) -> Self {
        self.scenario.liquid.kernel = kernel;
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
    /// `[sealed]`: the sealed wall with these options (`None`: the paper's wall).
    pub fn sealed(mut self, options: Option<super::SealOptions>) -> Self {
        self.scenario.sealed = options;
        self
    }
    /// The scenario, validated.
    pub fn build(self) -> Result<Scenario, ScenarioError> {
        self.scenario.validate()?;
        Ok(self.scenario)
    }
}
