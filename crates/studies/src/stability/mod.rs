//! Where the explicit methods fail: the stability map.
//!
//! Short runs of the coarse lumen-only tube ([`tube`] with [`Liquid::LumenOnly`], 12 particles
//! per ring: ~1000 particles, the paper's 3D geometry, kernel and lattice, so the SPH limits and
//! the spring Gershgorin bound are the ones a paper run meets) over two maps:
//!
//! * (time step, sound speed c₀) at the default spring stiffness;
//! * (time step, spring stiffness k) at c₀ = 0.5 m/s;
//!
//! for the LAMMPS-compatible Monaghan viscosity (ν = αHc₀/8, docs/model.md §2.2) and the physical
//! Morris viscosity at the paper's three viscosities (docs/model.md §2.3). Each point settles a few
//! steps with the actuator off, then runs a fixed wave; the time step is a multiple of the
//! predicted binding limit of docs/model.md §6 ([`World::stability_limits`] of the rest state, the
//! limit the up-front check [`World::check_time_step`] applies). The up-front check is bypassed
//! (`allow_unstable_time_step = true`) so that the runs measure where the methods really fail.
//!
//! A point is
//! * [`Class::Unstable`] if the world's guard stopped it (any [`StepError`]);
//! * [`Class::Inaccurate`] if it ran but its max |ρ/ρ₀ − 1| exceeded 1% or its Mach number
//!   max|v|/c₀ exceeded 0.1 (weakly compressible SPH out of its valid range, docs/model.md §2.3);
//! * [`Class::Stable`] otherwise.

mod output;

pub use output::{boundaries_text, csv_text, map_charts, summary_markdown, write_outputs, COLUMNS};

use peristalsis_core::paper;
use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
use peristalsis_coupling::{CouplingError, StabilityLimits, StepError, StepStats};
use peristalsis_scenarios::output::OutputError;
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Morris1997};
use peristalsis_sph::ParticleKind;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Which map a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapKind {
    /// (time step, sound speed c₀).
    SoundSpeed,
    /// (time step, spring stiffness k).
    Stiffness,
}

impl MapKind {
    /// Short name (the `map` column of `stability.csv`).
    pub fn name(self) -> &'static str {
        match self {
            MapKind::SoundSpeed => "c0",
            MapKind::Stiffness => "k",
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Class {
    /// Ran to the end within the accuracy bounds.
    Stable,
    /// Ran to the end, but max density error > 1% or Mach > 0.1.
    Inaccurate,
    /// The guard stopped it (a [`StepError`]).
    Unstable,
}

impl Class {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Class::Stable => "stable",
            Class::Inaccurate => "inaccurate",
            Class::Unstable => "unstable",
        }
    }
}

/// A viscosity model of the map, with its label.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelSpec {
    /// Label in the outputs ("lammps", "morris-7.85e-2", ...).
    pub label: String,
    /// The viscosity model.
    pub viscosity: AnyViscosity,
}

impl ModelSpec {
    /// LAMMPS-compatible Monaghan Π with α = 1.
    pub fn lammps() -> Self {
        Self { label: "lammps".into(), viscosity: AnyViscosity::Monaghan(Monaghan { alpha: 1.0 }) }
    }

    /// Physical Morris 1997 viscosity μ, Pa·s.
    pub fn morris(mu: f64) -> Self {
        Self {
            label: format!("morris-{mu:.2e}"),
            viscosity: AnyViscosity::Morris1997(Morris1997 { dynamic_viscosity: mu, regularisation: 0.0 }),
        }
    }

    /// μ of a Morris model, NaN for the others (Monaghan's is set by c₀).
    pub fn dynamic_viscosity(&self) -> f64 {
        if let AnyViscosity::Morris1997(m) = self.viscosity {
            m.dynamic_viscosity
        } else {
            f64::NAN
        }
    }
}

/// What the study runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityConfig {
    /// Membrane particles per ring of the tube. Default 12 (the coarse tube).
    pub particles_per_ring: usize,
    /// Fixed wave speed after settling, m/s. Default 0.05.
    pub wave_speed: f64,
    /// Steps with the actuator off before the wave starts. Default 50. (The counts are fixed,
    /// not scaled by dt: an instability grows per step. Scaling them to one simulated time was
    /// tried: the short runs at 4x then end before a spring blow-up is caught, and the long runs
    /// at 0.25x leak through the coarse mesh, so the boundary measured time, not dt.)
    pub settle_steps: u64,
    /// Steps with the wave on. Default 300.
    pub run_steps: u64,
    /// Time steps as multiples of the predicted binding limit. Default 2^(j/2), j = −4..4
    /// (0.25x to 4x, log-spaced).
    pub dt_factors: Vec<f64>,
    /// Sound speeds of the (dt, c₀) map, m/s. Default 0.005, 0.05, 0.5, 2.
    pub sound_speeds: Vec<f64>,
    /// Spring stiffness of the (dt, c₀) map, N/m. Default 0.5 (docs/model.md §1.2).
    pub sound_speed_map_stiffness: f64,
    /// Stiffnesses of the (dt, k) map, N/m. Default 0.1, 0.5, 2, 10, 50.
    pub stiffnesses: Vec<f64>,
    /// Sound speed of the (dt, k) map, m/s. Default 0.5.
    pub stiffness_map_sound_speed: f64,
    /// Viscosity models. Default LAMMPS (α = 1) and Morris at 7.85e-3, 7.85e-2, 7.85e-1 Pa·s.
    pub models: Vec<ModelSpec>,
    /// Largest max |ρ/ρ₀ − 1| of an accurate run. Default 0.01.
    pub density_tolerance: f64,
    /// Largest Mach number max|v|/c₀ of an accurate run. Default 0.1.
    pub mach_tolerance: f64,
}

impl StabilityConfig {
    /// The full map (see the field defaults).
    pub fn full() -> Self {
        Self {
            particles_per_ring: 12,
            wave_speed: 0.05,
            settle_steps: 50,
            run_steps: 300,
            dt_factors: (-4..=4).map(|j| 2f64.powf(f64::from(j) / 2.0)).collect(),
            sound_speeds: vec![0.005, 0.05, 0.5, 2.0],
            sound_speed_map_stiffness: 0.5,
            stiffnesses: vec![0.1, 0.5, 2.0, 10.0, 50.0],
            stiffness_map_sound_speed: 0.5,
            models: std::iter::once(ModelSpec::lammps()).chain(paper::VISCOSITIES.map(ModelSpec::morris)).collect(),
            density_tolerance: 0.01,
            mach_tolerance: 0.1,
        }
    }

    /// A handful of points for CI (≤ 1 min on 2 cores): both model families, two sound speeds,
    /// two stiffnesses, inside (0.5x) and past (4x) the limit, shorter runs.
    pub fn quick() -> Self {
        Self {
            settle_steps: 20,
            run_steps: 100,
            dt_factors: vec![0.5, 4.0],
            sound_speeds: vec![0.05, 2.0],
            stiffnesses: vec![0.5, 50.0],
            models: vec![ModelSpec::lammps(), ModelSpec::morris(paper::VISCOSITIES[1])],
            ..Self::full()
        }
    }

    /// The scene of one point: the coarse lumen tube, wave on at `wave_speed`, time step `dt`,
    /// the up-front time-step check bypassed.
    pub fn scene(&self, model: &ModelSpec, sound_speed: f64, stiffness: f64, dt: f64) -> SceneParameters {
        let mut p = SceneParameters {
            particles_per_ring: self.particles_per_ring,
            sound_speed,
            spring_stiffness: stiffness,
            viscosity: model.viscosity,
            ..SceneParameters::default()
        };
        p.world.time_step = dt;
        p.world.allow_unstable_time_step = true;
        p.actuator.wave_speed = self.wave_speed;
        p
    }

    /// Every point of the study, ordered by map, model, axis value, dt factor.
    pub fn points(&self) -> Vec<Point> {
        let mut out = Vec::new();
        for (map, values) in [(MapKind::SoundSpeed, &self.sound_speeds), (MapKind::Stiffness, &self.stiffnesses)] {
            for model in &self.models {
                for &y in values.iter() {
                    let (sound_speed, stiffness) = match map {
                        MapKind::SoundSpeed => (y, self.sound_speed_map_stiffness),
                        MapKind::Stiffness => (self.stiffness_map_sound_speed, y),
                    };
                    for &dt_factor in &self.dt_factors {
                        out.push(Point { map, model: model.clone(), sound_speed, stiffness, dt_factor });
                    }
                }
            }
        }
        out
    }
}

/// One point of a map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Point {
    /// The map.
    pub map: MapKind,
    /// The viscosity model.
    pub model: ModelSpec,
    /// c₀, m/s.
    pub sound_speed: f64,
    /// k, N/m.
    pub stiffness: f64,
    /// dt / predicted binding limit.
    pub dt_factor: f64,
}

impl Point {
    /// The map's y value: c₀ or k.
    pub fn y(&self) -> f64 {
        match self.map {
            MapKind::SoundSpeed => self.sound_speed,
            MapKind::Stiffness => self.stiffness,
        }
    }
}

/// What one point measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// The point.
    pub point: Point,
    /// Time step, s.
    pub time_step: f64,
    /// The predicted limits of the rest state, s.
    pub limits: StabilityLimits,
    /// Name of the binding limit.
    pub binding: &'static str,
    /// Its value, s.
    pub binding_limit: f64,
    /// Whether the up-front check would have refused the time step
    /// ([`CouplingError::UnstableTimeStep`]).
    pub flagged_up_front: bool,
    /// The class.
    pub class: Class,
    /// What stopped an unstable run ([`step_error_cause`]); empty otherwise.
    pub cause: &'static str,
    /// Steps completed (settling included).
    pub steps_completed: u64,
    /// Steps planned (settling included).
    pub steps_planned: u64,
    /// Largest max |ρ/ρ₀ − 1| over the completed steps with the wave on.
    pub max_density_error: f64,
    /// Largest fluid speed over the completed steps with the wave on, m/s.
    pub max_speed: f64,
    /// max_speed / c₀.
    pub mach: f64,
    /// Smallest binding limit met with the wave on (sampled every 10 steps; it tightens as the
    /// liquid moves), s.
    pub min_limit_during_run: f64,
    /// The guard's message, if any.
    pub error: Option<String>,
    /// Whether every `Ok(StepStats)` had only finite fields (the guard's promise).
    pub outputs_finite: bool,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// Why the study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    /// A scene could not be built.
    #[error("building the scene ({map} map, {model}, c0 = {sound_speed} m/s, k = {stiffness} N/m)")]
    Scene {
        /// The map's name.
        map: &'static str,
        /// The model's label.
        model: String,
        /// c₀, m/s.
        sound_speed: f64,
        /// k, N/m.
        stiffness: f64,
        /// Why.
        source: CouplingError,
    },
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// JSON serialisation.
    #[error("serialising the stability map")]
    Json(#[from] serde_json::Error),
}

/// A short name of what stopped a run: `non-finite-fluid`, `non-finite-membrane`,
/// `runaway-fluid`, `runaway-membrane`, `density`, `leak`, `sph` or `crossing` (a sealed wall crossed).
pub fn step_error_cause(e: &StepError) -> &'static str {
    match e {
        StepError::NonFinite { body: "fluid", .. } => "non-finite-fluid",
        StepError::NonFinite { .. } => "non-finite-membrane",
        StepError::Runaway { body: "fluid", .. } => "runaway-fluid",
        StepError::Runaway { .. } => "runaway-membrane",
        StepError::DensityError { .. } => "density",
        StepError::Leak { .. } => "leak",
        StepError::Sph { .. } => "sph",
        StepError::Crossing { .. } => "crossing",
    }
}

/// Whether every floating-point field of `s` is finite.
pub fn stats_are_finite(s: &StepStats) -> bool {
    peristalsis_scenarios::run::row(s, 0.0).iter().all(|v| v.is_finite())
}

/// The predicted limits of a scene's rest state (what the up-front check uses).
pub fn predicted_limits(params: &SceneParameters) -> Result<StabilityLimits, CouplingError> {
    let mut p = params.clone();
    p.world.allow_unstable_time_step = true;
    Ok(tube(&p, Liquid::LumenOnly)?.stability_limits())
}

/// Runs one point whose time step is `dt` (the point's `dt_factor` is only recorded).
pub fn run_point_at(config: &StabilityConfig, point: &Point, dt: f64) -> Result<PointResult, CouplingError> {
    let start = Instant::now();
    let params = config.scene(&point.model, point.sound_speed, point.stiffness, dt);
    let mut world = tube(&params, Liquid::LumenOnly)?;
    let limits = world.stability_limits();
    let (binding, binding_limit) = limits.binding();
    let flagged_up_front = dt > binding_limit;
    let c0 = point.sound_speed;
    let settle_steps = config.settle_steps;
    let planned = settle_steps + config.run_steps;
    let (mut max_density_error, mut max_speed, mut min_limit) = (0.0f64, 0.0f64, binding_limit);
    let mut outputs_finite = true;
    let mut error = None;
    let mut completed = 0;
    world.actuator.enabled = false;
    for n in 0..planned {
        if n == settle_steps {
            // The wave starts: the actuator force enters the stored accelerations.
            world.actuator.enabled = true;
            if let Err(e) = world.initialize() {
                error = Some(e);
                break;
            }
        }
        match world.step() {
            Ok(stats) => {
                completed += 1;
                outputs_finite &= stats_are_finite(&stats);
                if n < settle_steps {
                    // Accuracy is judged on the wave only: the settling transient (the wall's
                    // contact pushing the lattice-filled liquid) is an artefact of the start.
                    continue;
                }
                max_density_error = max_density_error.max(stats.density_error_max);
                let speed = world
                    .fluid
                    .velocities
                    .iter()
                    .zip(&world.fluid.kinds)
                    .filter(|(_, k)| **k == ParticleKind::Fluid)
                    .map(|(v, _)| v.norm())
                    .fold(0.0, f64::max);
                max_speed = max_speed.max(speed);
                if (n + 1) % 10 == 0 {
                    min_limit = min_limit.min(world.stability_limits().binding().1);
                }
            }
            Err(e) => {
                error = Some(e);
                break;
            }
        }
    }
    let mach = max_speed / c0;
    let class = if error.is_some() {
        Class::Unstable
    } else if max_density_error > config.density_tolerance || mach > config.mach_tolerance {
        Class::Inaccurate
    } else {
        Class::Stable
    };
    Ok(PointResult {
        point: point.clone(),
        time_step: dt,
        limits,
        binding,
        binding_limit,
        flagged_up_front,
        class,
        cause: error.as_ref().map_or("", step_error_cause),
        steps_completed: completed,
        steps_planned: planned,
        max_density_error,
        max_speed,
        mach,
        min_limit_during_run: min_limit,
        error: error.map(|e| e.to_string()),
        outputs_finite,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Runs one point at `dt_factor` × its predicted binding limit.
pub fn run_point(config: &StabilityConfig, point: &Point) -> Result<PointResult, CouplingError> {
    let probe = config.scene(&point.model, point.sound_speed, point.stiffness, 1e-4);
    let (_, limit) = predicted_limits(&probe)?.binding();
    run_point_at(config, point, point.dt_factor * limit)
}

/// Runs every point of `config` in parallel (rayon).
pub fn run_study(config: &StabilityConfig, progress: bool) -> Result<Vec<PointResult>, StabilityError> {
    let points = config.points();
    let bar = crate::progress::bar(progress, points.len() as u64, "stability [{bar:40}] {pos}/{len} points  elapsed {elapsed}  ETA {eta}");
    let results: Vec<Result<PointResult, StabilityError>> = points
        .par_iter()
        .map(|p| {
            let r = run_point(config, p).map_err(|source| StabilityError::Scene {
                map: p.map.name(),
                model: p.model.label.clone(),
                sound_speed: p.sound_speed,
                stiffness: p.stiffness,
                source,
            });
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    results.into_iter().collect()
}

/// The measured boundary of one row of a map (one model, one c₀ or k).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// The map.
    pub map: MapKind,
    /// The model's label.
    pub model: String,
    /// c₀ or k.
    pub y: f64,
    /// The predicted binding limit's name.
    pub binding: &'static str,
    /// Its value, s.
    pub binding_limit: f64,
    /// Largest dt factor that ran to the end (stable or inaccurate); NaN if none did.
    pub largest_running: f64,
    /// Smallest dt factor the guard stopped; NaN if none.
    pub smallest_unstable: f64,
    /// Causes of the unstable points, deduplicated.
    pub causes: Vec<&'static str>,
    /// Classes of the points in dt order, one letter each (s, i, U).
    pub pattern: String,
}

/// The boundary of every (map, model, y) row, in the results' order.
pub fn boundaries(results: &[PointResult]) -> Vec<Boundary> {
    let mut out: Vec<Boundary> = Vec::new();
    for r in results {
        let p = &r.point;
        let pos = out.iter().position(|b| b.map == p.map && b.model == p.model.label && b.y == p.y());
        let b = match pos {
            Some(i) => &mut out[i],
            None => {
                out.push(Boundary {
                    map: p.map,
                    model: p.model.label.clone(),
                    y: p.y(),
                    binding: r.binding,
                    binding_limit: r.binding_limit,
                    largest_running: f64::NAN,
                    smallest_unstable: f64::NAN,
                    causes: Vec::new(),
                    pattern: String::new(),
                });
                out.last_mut().expect("just pushed")
            }
        };
        let f = p.dt_factor;
        match r.class {
            Class::Unstable => {
                b.smallest_unstable = if b.smallest_unstable.is_nan() { f } else { b.smallest_unstable.min(f) };
                if !b.causes.contains(&r.cause) {
                    b.causes.push(r.cause);
                }
                b.pattern.push('U');
            }
            c => {
                b.largest_running = if b.largest_running.is_nan() { f } else { b.largest_running.max(f) };
                b.pattern.push(if c == Class::Stable { 's' } else { 'i' });
            }
        }
    }
    out
}
