//! From a validated scenario to a world: scene parameters, time step, settling.

use super::error::invalid;
use super::{LiquidModel, Scenario, ScenarioError, TimeStep, AUTO_TIME_STEP_FRACTION, AUTO_TIME_STEP_MAX, REST_DENSITY};
use crate::control::start_episode;
use peristalsis_coupling::scenes::{self, SceneParameters, PAPER_RADIUS};
use peristalsis_coupling::{CosineContact, Simulation, StabilityLimits, World, WorldBuilder};
use peristalsis_sph::kernel::{AnyKernel, Kernel};
use peristalsis_sph::viscosity::{AnyViscosity, Viscosity};

impl Scenario {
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
            kernel: self.liquid.kernel,
            viscosity: self.liquid.model.viscosity(self.liquid.viscosity),
            spring_stiffness: self.membrane.stiffness,
            bolus_length: self.scene.bolus_length,
            ..SceneParameters::default()
        };
        p.world.membrane_repulsion = self.membrane.repulsion.then(CosineContact::default);
        p.world.anchor_stiffness = self.membrane.anchor_stiffness;
        p.world.count_crossings = self.outputs.count_crossings;
        // The paper's wall leaks by design (docs/model.md §1.4; LAMMPS leaks the same way): in its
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
    /// stability limit, at most 2e-3 s, [`Scenario::binding_limit`]: the world's own limits at
    /// rest and the [`Scenario::anticipated_limits`] of the running wave; a fixed step past that
    /// limit is an error naming `time_step` and the limit). The actuator is on, with the
    /// scenario's section and force, at x_c = 0 and the initial wave speed
    /// ([`crate::scenario::WaveSpec::initial_speed`]); after that only the wave controller
    /// sets the speed ([`crate::control`]). The world is not settled: a run, a training episode
    /// and [`Scenario::build_settled`] start it with [`crate::control::start_episode`]
    /// (settled for [`Scenario::settle`] s with the wave at rest, then the wave at x_c = 0).
    pub fn build(&self) -> Result<Box<dyn Simulation>, ScenarioError> {
        self.validate()?;
        let mut params = self.scene_parameters();
        // Provisional: the limits are only known once the world exists; checked below.
        params.world.allow_unstable_time_step = true;
        Ok(match self.scene.kind.liquid() {
            Some(liquid) => Box::new(self.finish(scenes::tube_builder(&params, liquid)?)?),
            None => Box::new(self.finish(scenes::channel_builder(&params)?)?),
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
        self.finish(scenes::tube_builder(&params, liquid)?)
    }

    /// [`Scenario::build`], then the episode start every run and training episode takes
    /// ([`crate::control::start_episode`]): settled for `settle` s with the wave at rest,
    /// then the wave at x_c = 0 with its initial speed ([`crate::scenario::WaveSpec::initial_speed`]). The
    /// clock then reads 0.
    pub fn build_settled(&self) -> Result<Box<dyn Simulation>, ScenarioError> {
        let mut sim = self.build()?;
        start_episode(sim.as_mut(), self.settle, self.wave.initial_speed())?;
        Ok(sim)
    }

    /// Stability limits (docs/model.md §6) that the freshly built world, at rest, cannot see, s:
    /// the CFL limit with |v|max = the wave's top speed ([`WaveSpec::max_speed`]), and the
    /// body-force limit 0.25·√(ℓ/a) of the actuator's acceleration a = f/m on a membrane
    /// particle (ℓ = H/2, f and m at the scene's resolution).
    pub fn anticipated_limits(&self) -> [(&'static str, f64); 2] {
        let geometry = self.geometry();
        let l = 0.5 * geometry.support_radius();
        let cfl = 0.25 * l / (self.sound_speed() + self.wave.max_speed());
        let force = self.actuator.force * geometry.force_scale();
        let acceleration = force / geometry.particle_mass(REST_DENSITY);
        let body_force = if acceleration > 0.0 { 0.25 * (l / acceleration).sqrt() } else { f64::INFINITY };
        [("CFL at the wave's top speed", cfl), ("actuator body force", body_force)]
    }

    /// The binding limit of a built world: the smallest of its own [`StabilityLimits`] and
    /// [`Scenario::anticipated_limits`], with its name, s.
    pub fn binding_limit(&self, limits: &StabilityLimits) -> (&'static str, f64) {
        self.anticipated_limits().into_iter().fold(limits.binding(), |best, x| if x.1 < best.1 { x } else { best })
    }

    /// A scene's world as this scenario runs it: built sealed when `[sealed]` is given
    /// ([`WorldBuilder::sealed`]: the liquid within the wall force's range removed and the
    /// sealed terms set before the world is assembled), then its time step set.
    fn finish<const D: usize, K: Kernel, V: Viscosity>(&self, builder: WorldBuilder<D, K, V>) -> Result<World<D, K, V>, ScenarioError> {
        let builder = match &self.sealed {
            Some(options) => builder.sealed(options.clone()),
            None => builder,
        };
        self.set_time_step(builder.build()?)
    }

    fn set_time_step<const D: usize, K: Kernel, V: Viscosity>(&self, mut world: World<D, K, V>) -> Result<World<D, K, V>, ScenarioError> {
        let (binding, limit) = self.binding_limit(&world.stability_limits());
        // A sealed wall's `auto` step is also at most its own (`sealed.time_step`, 1e-3 s by
        // default: the wall force's limit holds for particles at the reference speed only,
        // docs/sealed-wall.md §1 "Time step").
        let largest = self.sealed.as_ref().map_or(AUTO_TIME_STEP_MAX, |o| o.time_step.min(AUTO_TIME_STEP_MAX));
        let dt = match self.time_step {
            TimeStep::Auto if limit.is_finite() => (AUTO_TIME_STEP_FRACTION * limit).min(largest),
            TimeStep::Auto => return Err(invalid("time_step", "auto", "", "a fixed time step (this world has no finite stability limit)")),
            TimeStep::Fixed(dt) if dt > limit => return Err(ScenarioError::UnstableTimeStep { time_step: dt, binding, limit }),
            TimeStep::Fixed(dt) => dt,
        };
        self.check_run_length(dt)?;
        world.params.time_step = dt;
        world.params.allow_unstable_time_step = false;
        world.check_time_step()?;
        Ok(world)
    }
}
