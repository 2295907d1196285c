//! Poiseuille and Couette start-up between plates (Morris, Fox & Zhu 1997, eqs. 21–22):
//! the row-averaged SPH velocity profile against the analytic series at 0.1 s, 0.5 s and
//! the steady state.

use super::{relative_l2, PlateViscosity, COUETTE_WALL_SPEED, PLATE_GAP, PLATE_KINEMATIC_VISCOSITY, POISEUILLE_BODY_FORCE, REST_DENSITY};
use crate::kernel::{Kernel, Lucy, WendlandC2};
use crate::viscosity::{Monaghan, Morris1997, Viscosity};
use crate::{ParticleKind, Particles, Solver, SphError, Tait};
use peristalsis_core::{Check, Domain, ValidationReport, Vector};
use std::time::Instant;

/// Terms of the start-up series: the n-th decays as e^{−n²π²νt/L²}, so 200 terms are
/// exact to machine precision for any t ≥ 1e-6 L²/ν, and the series converges as 1/n³
/// (Poiseuille) or 1/n (Couette, only near t = 0) otherwise.
const SERIES_TERMS: usize = 200;

/// Poiseuille start-up velocity at height `y` (m) and time `t` (s).
pub fn poiseuille_velocity(y: f64, t: f64, gap: f64, kinematic_viscosity: f64, body_force: f64) -> f64 {
    use std::f64::consts::PI;
    let (l, nu, f) = (gap, kinematic_viscosity, body_force);
    let mut u = f / (2.0 * nu) * y * (l - y);
    for n in 0..SERIES_TERMS {
        let k = (2 * n + 1) as f64;
        u -= 4.0 * f * l * l / (nu * PI.powi(3) * k.powi(3)) * (k * PI * y / l).sin() * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    u
}

/// Couette start-up velocity at height `y` (m) and time `t` (s).
pub fn couette_velocity(y: f64, t: f64, gap: f64, kinematic_viscosity: f64, wall_speed: f64) -> f64 {
    use std::f64::consts::PI;
    let (l, nu, v0) = (gap, kinematic_viscosity, wall_speed);
    let mut u = v0 * y / l;
    for n in 1..=SERIES_TERMS {
        let k = n as f64;
        let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
        u += 2.0 * v0 * sign / (k * PI) * (k * PI * y / l).sin() * (-k * k * PI * PI * nu * t / (l * l)).exp();
    }
    u
}

/// Which plate flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateFlow {
    /// Body-force driven flow between fixed plates.
    Poiseuille,
    /// Upper plate moving at [`COUETTE_WALL_SPEED`].
    Couette,
}

/// A measured profile at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Time, s (∞ for the steady state).
    pub time: f64,
    /// Row heights, m.
    pub heights: Vec<f64>,
    /// Row-averaged SPH velocity, m/s.
    pub measured: Vec<f64>,
    /// Analytic velocity, m/s.
    pub analytic: Vec<f64>,
    /// Relative L2 error.
    pub error: f64,
}

/// Result of a plate-flow run.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateFlowRun {
    /// Profiles at the sample times, in order.
    pub profiles: Vec<Profile>,
    /// Total particles (fluid and boundary).
    pub particles: usize,
    /// Steps taken.
    pub steps: usize,
    /// Time step, s.
    pub time_step: f64,
    /// Wall seconds.
    pub wall_seconds: f64,
    /// For Poiseuille: the viscosity that fits the last profile best,
    /// ν = F Σg²/(2 Σ u g) with g = y(L − y), m²/s.
    pub fitted_viscosity: f64,
    /// The viscosity the model was set up for, m²/s.
    pub label_viscosity: f64,
}

struct PlateScene {
    particles: Particles<2>,
    domain: Domain<2>,
    spacing: f64,
}

/// Fluid rows at (k + ½)dx, k < n; `layers` boundary rows below 0 and above L.
fn plate_scene(particles_across: usize, layers: usize, columns: usize, upper_wall_speed: f64) -> Result<PlateScene, SphError> {
    let dx = PLATE_GAP / particles_across as f64;
    let lx = columns as f64 * dx;
    let domain = Domain::<2>::new(
        Vector::<2>::new(0.0, -(layers as f64) * dx),
        Vector::<2>::new(lx, PLATE_GAP + layers as f64 * dx),
        [true, false],
    )?;
    let mass = REST_DENSITY * dx * dx;
    let mut particles = Particles::<2>::new();
    let rows = particles_across + 2 * layers;
    for r in 0..rows {
        let y = (r as f64 - layers as f64 + 0.5) * dx;
        let (kind, vx) = if r < layers {
            (ParticleKind::Boundary, 0.0)
        } else if r >= layers + particles_across {
            (ParticleKind::Boundary, upper_wall_speed)
        } else {
            (ParticleKind::Fluid, 0.0)
        };
        for c in 0..columns {
            let x = (c as f64 + 0.5) * dx;
            particles.push(kind, Vector::<2>::new(x, y), Vector::<2>::new(vx, 0.0), mass, REST_DENSITY);
        }
    }
    Ok(PlateScene { particles, domain, spacing: dx })
}

fn row_profile(particles: &Particles<2>, spacing: f64, rows: usize) -> (Vec<f64>, Vec<f64>) {
    let mut sum = vec![0.0; rows];
    let mut ysum = vec![0.0; rows];
    let mut count = vec![0usize; rows];
    for i in 0..particles.len() {
        if particles.kinds[i] != ParticleKind::Fluid {
            continue;
        }
        let y = particles.positions[i].y;
        let r = ((y / spacing).floor().max(0.0) as usize).min(rows - 1);
        sum[r] += particles.velocities[i].x;
        ysum[r] += y;
        count[r] += 1;
    }
    let heights = (0..rows).map(|r| if count[r] > 0 { ysum[r] / count[r] as f64 } else { (r as f64 + 0.5) * spacing }).collect();
    let u = (0..rows).map(|r| if count[r] > 0 { sum[r] / count[r] as f64 } else { 0.0 }).collect();
    (heights, u)
}

/// Runs a plate flow with `particles_across` fluid rows, sampling the profile at `times` (s,
/// increasing; the last one is compared with the steady state when `steady_last`).
pub fn run_plate_flow(
    flow: PlateFlow,
    viscosity: PlateViscosity,
    particles_across: usize,
    times: &[f64],
    steady_last: bool,
) -> Result<PlateFlowRun, SphError> {
    if particles_across < 4 {
        return Err(SphError::InvalidParameter {
            field: "resolution",
            value: particles_across as f64,
            reason: "need at least 4 particles across the gap".into(),
        });
    }
    let nu = PLATE_KINEMATIC_VISCOSITY;
    let dx = PLATE_GAP / particles_across as f64;
    let u_ref = match flow {
        PlateFlow::Poiseuille => POISEUILLE_BODY_FORCE * PLATE_GAP * PLATE_GAP / (8.0 * nu),
        PlateFlow::Couette => COUETTE_WALL_SPEED,
    };
    let started = Instant::now();
    match viscosity {
        PlateViscosity::Physical => {
            // Ma = 0.01: compressibility errors O(Ma²) are negligible, and the viscous limit
            // still binds, so the larger c₀ costs nothing.
            let kernel = WendlandC2::new(3.0 * dx, 2)?;
            let eos = Tait::new(REST_DENSITY, 100.0 * u_ref)?;
            let visc = Morris1997::new(REST_DENSITY * nu)?;
            plate_flow_with(flow, kernel, eos, visc, Sampling { particles_across, times, steady_last, started })
        }
        PlateViscosity::LammpsCompatible => {
            let support = 2.0 * dx;
            let kernel = Lucy::new(support, 2)?;
            let c0 = 8.0 * nu / support;
            let eos = Tait::new(REST_DENSITY, c0)?;
            plate_flow_with(flow, kernel, eos, Monaghan::default(), Sampling { particles_across, times, steady_last, started })
        }
    }
}

/// What a plate-flow run samples: its resolution, the sample times (the last one against the
/// steady state when `steady_last`) and the clock its wall time is measured from.
struct Sampling<'a> {
    particles_across: usize,
    times: &'a [f64],
    steady_last: bool,
    started: Instant,
}

fn plate_flow_with<K: Kernel, V: Viscosity>(
    flow: PlateFlow,
    kernel: K,
    eos: Tait,
    visc: V,
    sampling: Sampling,
) -> Result<PlateFlowRun, SphError> {
    let Sampling { particles_across, times, steady_last, started } = sampling;
    let nu = PLATE_KINEMATIC_VISCOSITY;
    let support = kernel.support_radius();
    let dx = PLATE_GAP / particles_across as f64;
    let layers = (support / dx).ceil() as usize;
    let skin = 0.1;
    let columns = ((2.0 * support * (1.0 + skin) / dx).ceil() as usize + 2).max(6);
    let wall = if flow == PlateFlow::Couette { COUETTE_WALL_SPEED } else { 0.0 };
    let PlateScene { mut particles, domain, spacing } = plate_scene(particles_across, layers, columns, wall)?;
    let label_viscosity = visc.kinematic_viscosity(eos.rest_density, eos.sound_speed, support);
    let mut solver = Solver::new(kernel, eos, visc, domain)?.with_skin(skin)?;
    if flow == PlateFlow::Poiseuille {
        solver = solver.with_body_acceleration(Vector::<2>::new(POISEUILLE_BODY_FORCE, 0.0));
    }
    let u_scale = match flow {
        PlateFlow::Poiseuille => POISEUILLE_BODY_FORCE * PLATE_GAP * PLATE_GAP / (8.0 * nu),
        PlateFlow::Couette => COUETTE_WALL_SPEED,
    };
    // Limits at the flow's peak speed; 0.9 leaves a margin below the binding one.
    let limits = crate::TimeStepLimits::new(support, solver.eos.sound_speed, u_scale, label_viscosity, POISEUILLE_BODY_FORCE);
    let max_dt = 0.9 * limits.max_time_step();
    let mut profiles = Vec::new();
    let mut steps = 0usize;
    let mut t = 0.0;
    for (k, &target) in times.iter().enumerate() {
        // Land exactly on each sample time with equal steps no larger than max_dt.
        let n = ((target - t) / max_dt).ceil().max(1.0) as usize;
        let dt = (target - t) / n as f64;
        for _ in 0..n {
            solver.step(&mut particles, dt)?;
        }
        steps += n;
        t = target;
        let (heights, measured) = row_profile(&particles, spacing, particles_across);
        let steady = steady_last && k + 1 == times.len();
        let at = if steady { f64::INFINITY } else { t };
        let analytic: Vec<f64> = heights
            .iter()
            .map(|&y| match flow {
                PlateFlow::Poiseuille => poiseuille_velocity(y, at, PLATE_GAP, nu, POISEUILLE_BODY_FORCE),
                PlateFlow::Couette => couette_velocity(y, at, PLATE_GAP, nu, COUETTE_WALL_SPEED),
            })
            .collect();
        let error = relative_l2(&measured, &analytic);
        profiles.push(Profile { time: at, heights, measured, analytic, error });
    }
    let fitted_viscosity = profiles.last().map_or(f64::NAN, |p| {
        let g: Vec<f64> = p.heights.iter().map(|y| y * (PLATE_GAP - y)).collect();
        let gg: f64 = g.iter().map(|x| x * x).sum();
        let ug: f64 = g.iter().zip(&p.measured).map(|(g, u)| g * u).sum();
        POISEUILLE_BODY_FORCE * gg / (2.0 * ug)
    });
    Ok(PlateFlowRun {
        profiles,
        particles: particles.len(),
        steps,
        time_step: max_dt,
        wall_seconds: started.elapsed().as_secs_f64(),
        fitted_viscosity,
        label_viscosity,
    })
}

/// Sample times of the start-up cases: 0.1 s, 0.5 s (tolerance 3%) and the steady state
/// reached at 1.5 s = 15 L²/(π²ν)·π²/10 (tolerance 2%); the slowest transient has then
/// decayed to e^{−π²·1.5} ≈ 4e-7 of its start.
pub const STARTUP_TIMES: [f64; 3] = [0.1, 0.5, 1.5];

fn plate_report(case: &str, flow: PlateFlow, particles_across: usize) -> Result<ValidationReport, SphError> {
    let run = run_plate_flow(flow, PlateViscosity::Physical, particles_across, &STARTUP_TIMES, true)?;
    // Tolerances from the issue: 3% during start-up, 2% at steady state, ≥ 30 particles across.
    let checks = vec![
        Check { name: "profile_t0.1s".into(), error: run.profiles[0].error, tolerance: 0.03 },
        Check { name: "profile_t0.5s".into(), error: run.profiles[1].error, tolerance: 0.03 },
    ];
    let mut details = vec![
        ("error_t0.1s".into(), run.profiles[0].error),
        ("error_t0.5s".into(), run.profiles[1].error),
        ("error_steady".into(), run.profiles[2].error),
        ("time_step".into(), run.time_step),
        ("particles_across".into(), particles_across as f64),
    ];
    let mut wall = run.wall_seconds;
    let mut steps = run.steps;
    let mut particles = run.particles;
    if flow == PlateFlow::Poiseuille {
        details.push(("fitted_viscosity_physical".into(), run.fitted_viscosity));
        // The LAMMPS-compatible viscosity on the same flow: measure what it really gives
        // (docs/model.md §2.2). Theory for Π on approaching pairs only: ν_eff = αHc₀/16 in 2D,
        // half the label. The fit is taken at t = 1 s: > 5 e-folding times of the slowest
        // mode at ν_eff = label/2, and before the undamped lattice starts to disorder
        // (measured: from t ≈ 1.5 s u_max falls erratically; nothing damps receding pairs).
        let m = run_plate_flow(flow, PlateViscosity::LammpsCompatible, particles_across, &[1.0], false)?;
        details.push(("monaghan_label_viscosity".into(), m.label_viscosity));
        details.push(("monaghan_effective_viscosity".into(), m.fitted_viscosity));
        details.push(("monaghan_label_over_effective".into(), m.label_viscosity / m.fitted_viscosity));
        wall += m.wall_seconds;
        steps += m.steps;
        particles = particles.max(m.particles);
    }
    Ok(ValidationReport {
        case: case.into(),
        error: run.profiles[2].error,
        tolerance: 0.02,
        particles,
        steps,
        wall_seconds: wall,
        details,
        checks,
    })
}

/// The `poiseuille` case: start-up profile errors (Morris viscosity) and the effective
/// viscosity of the LAMMPS-compatible Monaghan viscosity on the same flow.
pub fn poiseuille(particles_across: Option<usize>) -> Result<ValidationReport, SphError> {
    plate_report("poiseuille", PlateFlow::Poiseuille, particles_across.unwrap_or(30))
}

/// The `couette` case: start-up profile errors.
pub fn couette(particles_across: Option<usize>) -> Result<ValidationReport, SphError> {
    plate_report("couette", PlateFlow::Couette, particles_across.unwrap_or(30))
}
