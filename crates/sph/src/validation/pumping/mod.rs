//! Prescribed-wall peristaltic pumping against Shapiro, Jaffrin & Weinberg (1969).
//!
//! A kinematic wall
//!
//! h(x, t) = a [1 + φ sin(2π(x − ct)/λ)]
//!
//! (a the mean half-width of a planar channel or the mean radius of a tube, φ the amplitude
//! ratio, c the wave speed, λ the wavelength) pumps a viscous liquid. In the long-wave,
//! Stokes limit (λ ≫ a, Re = ca/ν → 0) lubrication theory in the wave frame, where the flow
//! is steady and the walls move at −c, gives the wave-frame flux q from the condition that the
//! pressure rise over one wavelength vanishes:
//!
//! * tube: q = −cπ⟨h⁻²⟩/⟨h⁻⁴⟩, and the lab-frame time-mean flux Q̄ = q + cπ⟨h²⟩, so with
//!   Θ = Q̄/(πa²c): **Θ₀ = φ²(16 − φ²)/(4 + 6φ²)**;
//! * channel (per unit width): q = −2c⟨h⁻²⟩/⟨h⁻³⟩, Q̄ = q + 2c⟨h⟩, so with Θ = Q̄/(2ac):
//!   **Θ₀ = 3φ²/(2 + φ²)**
//!
//! (⟨·⟩ the mean over a wavelength; Shapiro, Jaffrin & Weinberg, J. Fluid Mech. 37 (1969)
//! 799, the Δp = 0 point of their pumping curves). Corrections are O((2πa/λ)²) in the
//! wavenumber and O(Re·2πa/λ) in inertia (Jaffrin, Int. J. Eng. Sci. 11 (1973) 681).
//!
//! **Measurement.** For a periodic wave train the flow is steady in the wave frame, so the
//! lab-frame flux at a section is Q(x, t) = q + 2c h(x − ct) (channel) and its spatial mean at
//! any instant equals its time mean at a fixed x: Q̄ = (1/λ) Σᵢ Vᵢ uₓ,ᵢ over the fluid
//! particles (Vᵢ = mᵢ/ρᵢ, per unit depth in 2D). The run lets the start-up transient decay
//! (its slowest viscous mode decays in ~(2a(1 + φ))²/(π²ν), a few hundredths of a period at
//! Re = 0.5) and averages this instantaneous flux over a window.
//!
//! **Method.** The liquid is weakly compressible SPH ([`crate::Solver`], Wendland C2
//! kernel of support 3 spacings, Morris 1997 viscosity), periodic along x over exactly one
//! wavelength, so the mean pressure gradient is zero. The wall is `layers` (⌈support/spacing⌉)
//! layers of [`ParticleKind::Boundary`] particles outside the surface, moving with ∂h/∂t
//! radially (no axial motion). Channel: material points, layer k at h(x, t) + (k + ½)·spacing
//! from the axis. Tube: rings at r = h(x, t) + (k + ½)·spacing, one per layer and axial
//! column, **laid out afresh** every few steps (whenever the wall has moved half the Verlet
//! skin) with round(2πr/spacing) evenly spaced particles, so the arc spacing stays ≈ one
//! spacing while the radius changes by up to (1 + φ)/(1 − φ); each ring has a fixed pool of
//! slots sized for its widest state and parks the unused ones on circles beyond the support,
//! where nothing sees them. A ring whose count changes jumps by up to an arc: the solver's
//! neighbour list then rebuilds through its skin check, and the wall pressure of that step is
//! extrapolated from a fresh cell list of the fluid. The tube's fluid starts on a polar
//! lattice that fills each column's disc exactly (round(h/Δx) rings), the rings of fluid and
//! wall at pseudo-random angular offsets. The no-slip condition comes from the mirrored fluid
//! velocity of [`crate::WallVelocity::Adami2012`]. Wall positions are exact at
//! every step: the wall velocity is set to its value at t + dt/2 before the drift and the
//! positions are overwritten with the exact h(x, t + dt) before the force evaluation.
//!
//! The wall's pressure ([`WallDensity`]): by default it is extrapolated from the fluid as in
//! Adami, Hu & Adams (J. Comput. Phys. 231 (2012) 7057, eq. 27),
//! p_w = [Σ_f p_f W_wf − a_w·Σ_f ρ_f r_wf W_wf] / Σ_f W_wf with a_w = ∂²h/∂t² the wall
//! acceleration, and the wall particle's density is set from the equation of state and its
//! mass to ρ_w V_w with V_w its current volume (2πr/count · spacing · axial spacing for a
//! tube ring). A wall density integrated by continuity (the solver's default,
//! [`WallDensity::Continuity`]) would follow the motion of the wall particles instead of the
//! fluid's pressure; it is only offered for the channel.
//!
//! **Fluid density by summation.** The fluid's density is ρᵢ = Σⱼ mⱼWᵢⱼ over fluid and wall
//! particles, self included ([`DensityMethod::FluidSummation`], as Adami et al. 2012), so
//! it is a function of where the particles are: the wall layers fill the kernel support,
//! so a fluid particle that approaches the wall sees its density, hence its pressure, rise.
//! It is read by the wall extrapolation one step late (the sum is evaluated with the forces);
//! over one step the fluid moves by ~10⁻³ spacings. With integrated (continuity) densities,
//! [`PumpingParameters::fluid_density`] = [`DensityMethod::Continuity`], the tube leaks: in
//! a conduit of constant volume the fluid's volume Σ mᵢ/ρᵢ grows, the density near the
//! widest section falls below the background, the pressure there and the extrapolated wall
//! pressure with it turn negative, and the wall attracts the fluid through its layers where
//! it expands; summation keeps every particle inside. The channel gives the same Θ with
//! either. The measured figures: docs/validation.md, "Peristaltic pumping".
//! [`PumpingSample::volume_ratio`] reports the fluid's volume.
//!
//! Units are SI: a = 1 mm, ν = 1e-6 m²/s, ρ₀ = 1000 kg/m³; c = Re·ν/a.

mod params;
mod wall;

use crate::finite::first_non_finite;
use crate::kernel::WendlandC2;
use crate::neighbour::CellList;
use crate::viscosity::Morris1997;
use crate::{DensityMethod, ParticleKind, Particles, Solver, SphError, Tait, TimeStepLimits};
pub use params::{Geometry, PumpingParameters, WallDensity};
use peristalsis_core::{ValidationReport, Vector};
use std::f64::consts::PI;
use std::time::Instant;
use wall::{build_scene, escaped_count, extrapolate_wall, instantaneous_theta, layout_rings, wall_state, FluidSearch, Scene, Wave};

/// Mean half-width (channel) or mean radius (tube) a, m.
pub const MEAN_RADIUS: f64 = 1e-3;
/// Kinematic viscosity of the liquid, m²/s.
pub const KINEMATIC_VISCOSITY: f64 = 1e-6;
/// Rest density of the liquid, kg/m³.
pub const REST_DENSITY: f64 = peristalsis_core::paper::REST_DENSITY;
/// Kernel support radius in particle spacings (as the plate flows of `peristalsis_sph`).
pub const SUPPORT_IN_SPACINGS: f64 = 3.0;
/// Verlet skin as a fraction of the support.
const SKIN: f64 = 0.1;
/// Fraction of the binding explicit time-step limit used (as the plate flows).
const TIME_STEP_SAFETY: f64 = 0.9;
/// The largest fraction of the fluid that may be outside the wall in a passing validation run.
pub const MAX_ESCAPED_FRACTION: f64 = 0.005;
/// Samples of the instantaneous flux kept in [`PumpingRun::flux_series`] (about).
const SERIES_SAMPLES: usize = 400;

/// What can go wrong in a pumping run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PumpingError {
    /// A parameter is outside its documented range.
    #[error("invalid pumping parameter {field} = {value}: {reason}")]
    InvalidParameter {
        /// Field name as in [`PumpingParameters`].
        field: &'static str,
        /// The offending value (NaN for non-numeric fields).
        value: f64,
        /// The valid range.
        reason: String,
    },
    /// The SPH solver failed (an unstable or non-finite state, a bad setup).
    #[error(transparent)]
    Sph(#[from] SphError),
}

/// The outcome of a pumping run.
#[derive(Debug, Clone, PartialEq)]
pub struct PumpingRun {
    /// Measured dimensionless time-mean flux Θ (Q̄/(2ac) or Q̄/(πa²c)).
    pub theta: f64,
    /// The long-wave Stokes value Θ₀ ([`theta_theory`]).
    pub theta_theory: f64,
    /// Standard deviation of the instantaneous Θ over the averaging window.
    pub theta_std: f64,
    /// Θ averaged over the first and the second half of the window (a drift check).
    pub theta_halves: (f64, f64),
    /// Particles (fluid and wall).
    pub particles: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Time steps taken.
    pub steps: usize,
    /// Time step, s.
    pub time_step: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Fluid volume at the start over the conduit's volume (2aλ or πa²λ(1 + φ²/2)): how well
    /// the lattice fills the initial shape.
    pub fill_volume_ratio: f64,
    /// Largest |ρ/ρ_b − 1| of the fluid at the end (ρ_b the initial, background density).
    pub density_error_max: f64,
    /// Fluid particles more than half a spacing outside the wall surface at the end (a leak
    /// check; should be 0).
    pub escaped_particles: usize,
    /// The largest [`PumpingRun::escaped_particles`] count over the samples of the flux series
    /// and the end.
    pub escaped_peak: usize,
    /// The largest relative change of the fluid's volume Σ mᵢ/ρᵢ over the samples, from
    /// the first (after one step): the conduit's volume is constant, so this measures how
    /// far the densities drift from the space the fluid fills. (Summation starts below the
    /// conduit's volume: the wall layers' mass raises the density of the first fluid layer;
    /// docs/validation.md, "Peristaltic pumping".)
    pub volume_deviation_max: f64,
    /// The instantaneous Θ sampled over the whole run: (time in wave periods, Θ).
    pub flux_series: Vec<(f64, f64)>,
    /// Diagnostics at the times of [`PumpingRun::flux_series`].
    pub samples: Vec<PumpingSample>,
}

/// The state of a pumping run at one sample time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PumpingSample {
    /// Time in wave periods.
    pub periods: f64,
    /// Instantaneous Θ.
    pub theta: f64,
    /// Fluid particles more than half a spacing outside the wall surface.
    pub escaped: usize,
    /// Smallest fluid density over the initial (background) density.
    pub density_min: f64,
    /// Largest fluid density over the initial (background) density.
    pub density_max: f64,
    /// The fluid's volume Σ mᵢ/ρᵢ over the conduit's (constant) volume: stays ≈ 1 unless
    /// the densities drift away from the space the fluid fills.
    pub volume_ratio: f64,
}

/// The long-wave, Re → 0, zero-pressure-rise dimensionless flux Θ₀ of Shapiro et al. (1969):
/// 3φ²/(2 + φ²) for the channel, φ²(16 − φ²)/(4 + 6φ²) for the tube.
pub fn theta_theory(geometry: Geometry, amplitude: f64) -> f64 {
    let p2 = amplitude * amplitude;
    match geometry {
        Geometry::Channel => 3.0 * p2 / (2.0 + p2),
        Geometry::Tube => p2 * (16.0 - p2) / (4.0 + 6.0 * p2),
    }
}

/// The workspace's one finiteness check ([`first_non_finite`]) as this case's error.
fn non_finite<const D: usize>(particles: &Particles<D>, step: usize) -> Option<SphError> {
    first_non_finite(&particles.positions, &particles.velocities, &particles.densities).map(|bad| SphError::NonFinite {
        step: step as u64,
        particle: bad.particle,
        quantity: bad.quantity,
    })
}

/// The time stepping of a run: equal steps no longer than the stability limit allows, the
/// settling steps and the sampling interval of the Θ series.
struct Schedule {
    dt: f64,
    steps: usize,
    settle_steps: usize,
    sample_every: usize,
}

impl Schedule {
    fn new(p: &PumpingParameters, eos: &Tait, support: f64) -> Self {
        let c = p.wave_speed();
        // The largest flow speed is about the wave speed (the lab-frame centreline speed under a
        // crest is ≈ c at φ = 0.6); the wall itself moves at ≤ 2πφac/λ < c.
        // The compressed fluid is stiffer: take the local sound speed 5% of ρ₀c₀² above the
        // background pressure.
        let stiffness_pressure = eos.rest_density * eos.sound_speed * eos.sound_speed;
        let sound_speed = eos.local_sound_speed(eos.density((p.background_pressure + 0.05) * stiffness_pressure));
        let limits = TimeStepLimits::new(support, sound_speed, c, KINEMATIC_VISCOSITY, 0.0);
        let max_dt = TIME_STEP_SAFETY * limits.max_time_step();
        let period = p.period();
        let settle_time = p.settling_periods * period;
        let total_time = settle_time + p.averaging_periods * period;
        let steps = (total_time / max_dt).ceil().max(1.0) as usize;
        let dt = total_time / steps as f64;
        let settle_steps = ((settle_time / dt).round() as usize).min(steps - 1);
        Self { dt, steps, settle_steps, sample_every: (steps / SERIES_SAMPLES).max(1) }
    }
}

/// Mean, standard deviation and the means of the two halves of the averaging window.
fn window_statistics(window: &[f64]) -> (f64, f64, (f64, f64)) {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let theta = mean(window);
    let theta_std = (window.iter().map(|x| (x - theta).powi(2)).sum::<f64>() / window.len().max(1) as f64).sqrt();
    let half = window.len() / 2;
    (theta, theta_std, (mean(&window[..half]), mean(&window[half..])))
}

/// Smallest and largest fluid density over `density0`.
fn density_range<const D: usize>(particles: &Particles<D>, density0: f64) -> (f64, f64) {
    (0..particles.len())
        .filter(|&i| particles.kinds[i] == ParticleKind::Fluid)
        .map(|i| particles.densities[i] / density0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r), hi.max(r)))
}

fn run_dimension<const D: usize>(p: &PumpingParameters) -> Result<PumpingRun, PumpingError> {
    let started = Instant::now();
    let a = MEAN_RADIUS;
    let c = p.wave_speed();
    let wave = Wave { a, phi: p.amplitude, k: 2.0 * PI / p.wavelength(), c };
    let c0 = p.sound_speed_ratio * c;
    let eos = Tait::new(REST_DENSITY, c0)?;
    let stiffness_pressure = REST_DENSITY * c0 * c0;
    let density0 = eos.density(p.background_pressure * stiffness_pressure);
    let Scene { mut particles, mut wall, mut rings, domain, spacing, axial_spacing } = build_scene::<D>(p, &wave, density0)?;
    let support = SUPPORT_IN_SPACINGS * spacing;
    let kernel = WendlandC2::new(support, D)?;
    let viscosity = Morris1997::new(REST_DENSITY * KINEMATIC_VISCOSITY)?;
    let mut solver = Solver::new(kernel, eos, viscosity, domain)?.with_skin(SKIN)?.with_density_method(p.fluid_density);

    let Schedule { dt, steps, settle_steps, sample_every } = Schedule::new(p, &eos, support);
    let period = p.period();

    let fluid_indices: Vec<usize> = (0..particles.len()).filter(|&i| particles.kinds[i] == ParticleKind::Fluid).collect();
    // The fluid's volume Σ mᵢ/ρᵢ (per unit depth in 2D).
    let volume_of = |particles: &Particles<D>| fluid_indices.iter().map(|&i| particles.masses[i] / particles.densities[i]).sum::<f64>();
    let fluid_volume = volume_of(&particles);
    let conduit_volume = if D == 2 { 2.0 * a * p.wavelength() } else { PI * a * a * (1.0 + 0.5 * p.amplitude.powi(2)) * p.wavelength() };

    // Tube: the wall rings are laid out afresh every `relayout_every` steps, over which the
    // wall moves at most half the Verlet skin (its radial speed is ≤ φa·2πc/λ), so a ring's
    // arc spacing stays within a fraction of a percent of 2πr/round(2πr/Δx).
    let wall_speed = (wave.phi * wave.a * wave.k * wave.c).max(1e-300);
    let relayout_every = ((0.5 * SKIN * support / (wall_speed * dt)).floor() as usize).clamp(1, steps);

    let extrapolate = p.wall_density == WallDensity::Extrapolated;
    let mut series = Vec::new();
    let mut window = Vec::with_capacity(steps - settle_steps);
    let mut escaped_peak = 0usize;
    let mut samples = Vec::new();
    for step in 0..steps {
        let t = step as f64 * dt;
        // Rings whose count changes jump: the solver's neighbour list is stale for them until
        // the force evaluation rebuilds it (its skin check sees the jump), so the wall
        // pressure is then extrapolated from a fresh cell list of the fluid.
        let relaid = !rings.is_empty() && step > 0 && step % relayout_every == 0 && layout_rings(&mut rings, &mut wall, &wave, t, spacing);
        for w in &wall {
            particles.velocities[w.index] = wall_state(w, &wave, t + 0.5 * dt).1;
        }
        solver.initial_integrate(&mut particles, dt)?;
        for w in &wall {
            particles.positions[w.index] = wall_state(w, &wave, t + dt).0;
        }
        if extrapolate {
            if relaid {
                let fluid_positions: Vec<Vector<D>> = fluid_indices.iter().map(|&i| particles.positions[i]).collect();
                let cells = CellList::build(&domain, &fluid_positions, support)?;
                let search = FluidSearch::Cells(&cells, &fluid_indices);
                extrapolate_wall(&solver, &mut particles, &wall, &wave, t + dt, (spacing, axial_spacing), search);
            } else {
                extrapolate_wall(&solver, &mut particles, &wall, &wave, t + dt, (spacing, axial_spacing), FluidSearch::Solver);
            }
        }
        solver.compute_forces_extrapolated(&mut particles)?;
        solver.final_integrate(&mut particles, dt);
        let theta = instantaneous_theta(&particles, p);
        if !theta.is_finite() {
            return Err(non_finite(&particles, step + 1)
                .unwrap_or(SphError::NonFinite { step: step as u64 + 1, particle: 0, quantity: "velocity" })
                .into());
        }
        if step + 1 > settle_steps {
            window.push(theta);
        }
        if (step + 1) % sample_every == 0 {
            series.push(((t + dt) / period, theta));
            let escaped_now = escaped_count(&particles, &wave, t + dt, spacing);
            escaped_peak = escaped_peak.max(escaped_now);
            let (lo, hi) = density_range(&particles, density0);
            let volume = volume_of(&particles);
            samples.push(PumpingSample {
                periods: (t + dt) / period,
                theta,
                escaped: escaped_now,
                density_min: lo,
                density_max: hi,
                volume_ratio: volume / conduit_volume,
            });
        }
    }
    if let Some(e) = non_finite(&particles, steps) {
        return Err(e.into());
    }
    let (theta, theta_std, theta_halves) = window_statistics(&window);
    let t_end = steps as f64 * dt;
    let (lo, hi) = density_range(&particles, density0);
    // The largest |ρ/ρ_b − 1| is at the smallest or the largest ratio (0 without fluid).
    let density_error_max = if lo <= hi { (lo - 1.0).abs().max((hi - 1.0).abs()) } else { 0.0 };
    let escaped = escaped_count(&particles, &wave, t_end, spacing);
    Ok(PumpingRun {
        theta,
        theta_theory: theta_theory(p.geometry, p.amplitude),
        theta_std,
        theta_halves,
        particles: particles.len(),
        fluid_particles: particles.fluid_count(),
        steps,
        time_step: dt,
        wall_seconds: started.elapsed().as_secs_f64(),
        fill_volume_ratio: fluid_volume / conduit_volume,
        density_error_max,
        escaped_particles: escaped,
        escaped_peak: escaped_peak.max(escaped),
        volume_deviation_max: samples.iter().map(|s| (s.volume_ratio / samples[0].volume_ratio - 1.0).abs()).fold(0.0, f64::max),
        flux_series: series,
        samples,
    })
}

/// Runs the prescribed-wall pumping case and measures Θ.
pub fn run(params: &PumpingParameters) -> Result<PumpingRun, PumpingError> {
    params.validate()?;
    match params.geometry {
        Geometry::Channel => run_dimension::<2>(params),
        Geometry::Tube => run_dimension::<3>(params),
    }
}

/// The `peristaltic-pumping` validation case: Θ against Θ₀ at amplitude `amplitude`, with
/// `resolution` spacings per a (default 12 for the channel, 8 for the tube) and the other
/// parameters at their defaults (λ = 10a, Re = 0.5, c₀ = 40c).
///
/// `error` = |Θ − Θ₀|/Θ₀ (the absolute difference when Θ₀ = 0), with the check
/// `escaped_fraction` (the largest fraction of the fluid outside the wall over the run, at
/// most [`MAX_ESCAPED_FRACTION`]); tolerance 10% (channel) or
/// 15% (tube): the budget of the O((2πa/λ)²) long-wave and O(Re) inertia corrections, which
/// the Stokes theory omits, plus the resolution of the throat (a(1 − φ) is only
/// (1 − φ)·resolution spacings wide). The details also report the drift of Θ between the two
/// halves of the averaging window over Θ₀ (`theta_drift`: the instantaneous flux fluctuates
/// as the wall particles pass the wave; its size: docs/validation.md, "Peristaltic pumping").
pub fn validate(geometry: Geometry, amplitude: f64, resolution: Option<usize>) -> Result<ValidationReport, PumpingError> {
    let mut params = PumpingParameters::new(geometry, amplitude);
    if let Some(n) = resolution {
        params.particles_across = n;
    }
    let run = run(&params)?;
    let scale = if run.theta_theory > 0.0 { run.theta_theory } else { 1.0 };
    let error = (run.theta - run.theta_theory).abs() / scale;
    let drift = (run.theta_halves.1 - run.theta_halves.0).abs() / scale;
    Ok(ValidationReport {
        case: "peristaltic-pumping".into(),
        error,
        tolerance: geometry.tolerance(),
        particles: run.particles,
        steps: run.steps,
        wall_seconds: run.wall_seconds,
        details: vec![
            ("theta".into(), run.theta),
            ("theta_theory".into(), run.theta_theory),
            ("theta_std".into(), run.theta_std),
            ("amplitude".into(), amplitude),
            ("reynolds".into(), params.reynolds),
            ("wavelength_over_radius".into(), params.wavelength_over_radius),
            ("geometry".into(), geometry.dimension() as f64),
            ("particles_across".into(), params.particles_across as f64),
            ("sound_speed_ratio".into(), params.sound_speed_ratio),
            ("time_step".into(), run.time_step),
            ("fill_volume_ratio".into(), run.fill_volume_ratio),
            ("density_error_max".into(), run.density_error_max),
            ("fluid_particles".into(), run.fluid_particles as f64),
            ("escaped_particles".into(), run.escaped_particles as f64),
            ("escaped_peak".into(), run.escaped_peak as f64),
            ("theta_drift".into(), drift),
            ("volume_deviation_max".into(), run.volume_deviation_max),
        ],
        // A leak invalidates Θ whatever its value: at most 0.5% of the fluid may be outside
        // the wall, at the end or at any sample time.
        checks: vec![peristalsis_core::Check {
            name: "escaped_fraction".into(),
            error: run.escaped_peak as f64 / run.fluid_particles.max(1) as f64,
            tolerance: MAX_ESCAPED_FRACTION,
        }],
    })
}
