//! Where the explicit methods fail: the stability map (issue 7).
//!
//! Short runs of the coarse lumen-only tube ([`tube`] with [`Liquid::LumenOnly`], 12 particles
//! per ring: ~1000 particles, the paper's 3D geometry, kernel and lattice, so the SPH limits and
//! the spring Gershgorin bound are the ones a paper run meets) over two maps:
//!
//! * (time step, sound speed c₀) at the default spring stiffness;
//! * (time step, spring stiffness k) at c₀ = 0.5 m/s;
//!
//! for the LAMMPS-compatible Monaghan viscosity (ν = αHc₀/8, model-spec 2.2) and the physical
//! Morris viscosity at the paper's three viscosities (model-spec 2.3). Each point settles a few
//! steps with the actuator off, then runs a fixed wave; the time step is a multiple of the
//! predicted binding limit of model-spec 6 ([`World::stability_limits`] of the rest state, the
//! limit the up-front check [`World::check_time_step`] applies). The up-front check is bypassed
//! (`allow_unstable_time_step = true`) so that the runs measure where the methods really fail.
//!
//! A point is
//! * [`Class::Unstable`] if the world's guard stopped it (any [`StepError`]);
//! * [`Class::Inaccurate`] if it ran but its max |ρ/ρ₀ − 1| exceeded 1% or its Mach number
//!   max|v|/c₀ exceeded 0.1 (weakly compressible SPH out of its valid range, model-spec 2.3);
//! * [`Class::Stable`] otherwise.

use crate::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use crate::output::{write_atomic, OutputError};
use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters, ViscosityModel};
use peristalsis_coupling::{CouplingError, StabilityLimits, StepError, StepStats};
use peristalsis_sph::ParticleKind;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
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
    pub viscosity: ViscosityModel,
}

impl ModelSpec {
    /// LAMMPS-compatible Monaghan Π with α = 1.
    pub fn lammps() -> Self {
        Self { label: "lammps".into(), viscosity: ViscosityModel::LammpsCompatible { alpha: 1.0 } }
    }

    /// Physical Morris 1997 viscosity μ, Pa·s.
    pub fn morris(mu: f64) -> Self {
        Self { label: format!("morris-{mu:.2e}"), viscosity: ViscosityModel::Physical { dynamic_viscosity: mu } }
    }

    /// μ of a physical model, NaN for the LAMMPS one (set by c₀).
    pub fn dynamic_viscosity(&self) -> f64 {
        match self.viscosity {
            ViscosityModel::Physical { dynamic_viscosity } => dynamic_viscosity,
            ViscosityModel::LammpsCompatible { .. } => f64::NAN,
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
    /// Spring stiffness of the (dt, c₀) map, N/m. Default 0.5 (model-spec 1.2).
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
            models: vec![ModelSpec::lammps(), ModelSpec::morris(7.85e-3), ModelSpec::morris(7.85e-2), ModelSpec::morris(7.85e-1)],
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
            models: vec![ModelSpec::lammps(), ModelSpec::morris(7.85e-2)],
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
    #[error("building the scene ({map} map, {model}, c0 = {sound_speed} m/s, k = {stiffness} N/m): {source}")]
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
    #[error("serialising: {0}")]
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
    crate::run::row(s).iter().all(|v| v.is_finite())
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
    let bar = if progress { indicatif::ProgressBar::new(points.len() as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("stability [{bar:40}] {pos}/{len} points  elapsed {elapsed}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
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

/// A CSV field: quoted if it holds a comma, quote or line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `stability.csv`: one row per point.
pub fn csv_text(results: &[PointResult]) -> String {
    let mut s = String::from(
        "map,model,dynamic_viscosity,dt,dt_factor,c0,k,predicted_limit,predicted_binding,cfl,viscous,body_force,spring,contact,\
         flagged_up_front,class,cause,steps_completed,steps_planned,max_density_error,mach,max_speed,min_limit_during_run,\
         outputs_finite,wall_seconds,error\n",
    );
    for r in results {
        let p = &r.point;
        let l = &r.limits;
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{},{},{},{:e},{},{:e},{:e},{:e},{:e},{:e},{},{},{},{},{},{:e},{:e},{:e},{:e},{},{:.3},{}",
            p.map.name(),
            p.model.label,
            p.model.dynamic_viscosity(),
            r.time_step,
            p.dt_factor,
            p.sound_speed,
            p.stiffness,
            r.binding_limit,
            r.binding,
            l.cfl,
            l.viscous,
            l.body_force,
            l.springs,
            l.contact,
            u8::from(r.flagged_up_front),
            r.class.name(),
            r.cause,
            r.steps_completed,
            r.steps_planned,
            r.max_density_error,
            r.mach,
            r.max_speed,
            r.min_limit_during_run,
            u8::from(r.outputs_finite),
            r.wall_seconds,
            csv_field(r.error.as_deref().unwrap_or("")),
        );
    }
    s
}

/// `stability.md`: one table row per (map, model, y).
pub fn summary_markdown(config: &StabilityConfig, results: &[PointResult], wall_seconds: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Stability map\n");
    let _ = writeln!(
        s,
        "Coarse lumen tube ({} particles per ring), wave {} cm/s after {} settling steps with the actuator off, then {} \
         steps with the wave; dt = f × the predicted binding limit, f = {:?}. {} points in {:.1} s wall.\n",
        config.particles_per_ring,
        100.0 * config.wave_speed,
        config.settle_steps,
        config.run_steps,
        config.dt_factors.iter().map(|f| (f * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        results.len(),
        wall_seconds
    );
    let _ = writeln!(
        s,
        "Classes in dt order: s = stable, i = inaccurate (max |ρ/ρ₀−1| > {}% or Mach > {}), U = unstable (guard tripped). \
         \"Runs to\" is the largest dt factor that ran to the end, \"fails from\" the smallest one the guard stopped.\n",
        100.0 * config.density_tolerance,
        config.mach_tolerance
    );
    let _ = writeln!(s, "| map | model | c₀ or k | binding limit | limit [s] | classes | runs to | fails from | cause |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    let fmt = |x: f64| if x.is_nan() { "–".to_string() } else { format!("{x:.2}x") };
    for b in boundaries(results) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2e} | `{}` | {} | {} | {} |",
            b.map.name(),
            b.model,
            b.y,
            b.binding,
            b.binding_limit,
            b.pattern,
            fmt(b.largest_running),
            fmt(b.smallest_unstable),
            if b.causes.is_empty() { "–".to_string() } else { b.causes.join(", ") }
        );
    }
    let bad: Vec<&PointResult> = results.iter().filter(|r| !r.outputs_finite).collect();
    if !bad.is_empty() {
        let _ = writeln!(s, "\n**{} point(s) returned non-finite StepStats before the guard tripped.**", bad.len());
    }
    s
}

/// The charts of one map: a panel per model, x = log10 dt, y = log10 c₀ or k, one point series
/// per class and the predicted limits as curves (the plot module has linear axes only).
pub fn map_charts(config: &StabilityConfig, results: &[PointResult], map: MapKind) -> Vec<Chart> {
    let y_label = match map {
        MapKind::SoundSpeed => "log10 c₀ [m/s]",
        MapKind::Stiffness => "log10 k [N/m]",
    };
    config
        .models
        .iter()
        .filter_map(|model| {
            let rows: Vec<&PointResult> = results.iter().filter(|r| r.point.map == map && r.point.model.label == model.label).collect();
            if rows.is_empty() {
                return None;
            }
            let pts =
                |c: Class| rows.iter().filter(|r| r.class == c).map(|r| (r.time_step.log10(), r.point.y().log10())).collect::<Vec<_>>();
            // One limit value per row of the map (the first point of each y).
            let mut ys: Vec<(f64, StabilityLimits)> = Vec::new();
            for r in &rows {
                if !ys.iter().any(|(y, _)| *y == r.point.y()) {
                    ys.push((r.point.y(), r.limits));
                }
            }
            ys.sort_by(|a, b| a.0.total_cmp(&b.0));
            let curve = |name: &str, f: fn(&StabilityLimits) -> f64| {
                Series::line(name, ys.iter().map(|(y, l)| (f(l).log10(), y.log10())).collect())
            };
            let dts = rows.iter().map(|r| r.time_step.log10());
            let (lo, hi) = dts.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            // Palette order (plot module): blue, orange, green, red, purple, brown, pink.
            let series = vec![
                curve("CFL limit", |l| l.cfl),
                Series { name: "inaccurate".into(), points: pts(Class::Inaccurate), style: SeriesStyle::Points },
                Series { name: "stable".into(), points: pts(Class::Stable), style: SeriesStyle::Points },
                Series { name: "unstable".into(), points: pts(Class::Unstable), style: SeriesStyle::Points },
                curve("viscous limit", |l| l.viscous),
                curve("spring limit", |l| l.springs),
                curve("contact limit", |l| l.contact),
            ];
            let (ylo, yhi) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (y, _)| (a.min(y.log10()), b.max(y.log10())));
            let ypad = 0.1 * (yhi - ylo).max(1.0);
            Some(Chart {
                title: format!("{} map, {}", map.name(), model.label),
                x_label: "log10 dt [s]".into(),
                y_label: y_label.into(),
                series,
                reference_lines: Vec::new(),
                x_range: Some((lo - 0.4, hi + 0.4)),
                y_range: Some((ylo - ypad, yhi + 2.0 * ypad)),
            })
        })
        .collect()
}

/// Writes `stability.csv`, `stability.json`, `stability.md` and the charts
/// `stability_c0.{png,svg}` and `stability_k.{png,svg}` into `out` (created). Returns the paths.
pub fn write_outputs(
    config: &StabilityConfig,
    results: &[PointResult],
    wall_seconds: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, StabilityError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::Io { path: out.to_path_buf(), op: "create directory", source: e })?;
    let mut paths = Vec::new();
    let csv = out.join("stability.csv");
    write_atomic(&csv, csv_text(results).as_bytes())?;
    paths.push(csv);
    let json = out.join("stability.json");
    write_atomic(&json, serde_json::to_string_pretty(&serde_json::json!({ "config": config, "points": results }))?.as_bytes())?;
    paths.push(json);
    let md = out.join("stability.md");
    write_atomic(&md, summary_markdown(config, results, wall_seconds).as_bytes())?;
    paths.push(md);
    for map in [MapKind::SoundSpeed, MapKind::Stiffness] {
        let charts = map_charts(config, results, map);
        if !charts.is_empty() {
            let columns = charts.len().min(2);
            paths.extend(multi_panel(out.join(format!("stability_{}", map.name())), &charts, columns)?);
        }
    }
    Ok(paths)
}
