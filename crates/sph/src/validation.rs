//! Validation against analytic solutions (model-spec 8).
//!
//! * **Poiseuille start-up** between plates at y = 0 and y = L driven by a body force F
//!   (Morris, Fox & Zhu 1997, eq. 21):
//!   u(y,t) = F/(2ν) y(L − y) − Σₙ 4FL²/(νπ³(2n+1)³) sin((2n+1)πy/L) e^{−(2n+1)²π²νt/L²}.
//! * **Couette start-up**, upper plate moving at V₀ from t = 0 (Morris et al. 1997, eq. 22):
//!   u(y,t) = V₀y/L + Σₙ₌₁ 2V₀(−1)ⁿ/(nπ) sin(nπy/L) e^{−n²π²νt/L²}.
//! * **Hydrostatic column** of height H under gravity g: for the Tait EOS the exact pressure
//!   is p(y) = B[(1 + 6ρ₀g(H − y)/(7B))^{7/6} − 1], which is ρ₀g(H − y) to first order in
//!   g H/c₀²; the test compares with the exact form.
//!
//! The plate flows use the defaults of the issue: gap 1e-3 m, ν = 1e-6 m²/s, F = 2e-4 m/s²
//! (steady u_max = FL²/(8ν) = 2.5e-5 m/s), Couette V₀ = 2.5e-5 m/s. The error is the
//! relative L2 norm of the row-averaged velocity profile against the series solution.
//!
//! Walls are layers of [`ParticleKind::Boundary`] particles (as many as the support needs)
//! moving with the wall velocity.

use crate::kernel::{Kernel, Lucy, WendlandC2};
use crate::viscosity::{Monaghan, Morris1997, Viscosity};
use crate::{ParticleKind, Particles, Solver, SphError, Tait};
use peristalsis_core::{Check, Domain, ValidationReport, Vector};
use std::time::Instant;

/// Gap between the plates, m.
pub const PLATE_GAP: f64 = 1e-3;
/// Kinematic viscosity of the plate flows, m²/s.
pub const PLATE_KINEMATIC_VISCOSITY: f64 = 1e-6;
/// Body force driving Poiseuille flow, m/s².
pub const POISEUILLE_BODY_FORCE: f64 = 2e-4;
/// Upper-plate speed of Couette flow, m/s.
pub const COUETTE_WALL_SPEED: f64 = 2.5e-5;
/// Rest density, kg/m³.
pub const REST_DENSITY: f64 = 1000.0;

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

/// Exact hydrostatic pressure of a Tait liquid at depth `depth` (m) below a free surface.
pub fn hydrostatic_pressure(eos: &Tait, gravity: f64, depth: f64) -> f64 {
    let b = eos.stiffness();
    let g = eos.gamma;
    b * ((1.0 + (g - 1.0) * eos.rest_density * gravity * depth / (g * b)).powf(g / (g - 1.0)) - 1.0)
}

/// Which plate flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlateFlow {
    /// Body-force driven flow between fixed plates.
    Poiseuille,
    /// Upper plate moving at [`COUETTE_WALL_SPEED`].
    Couette,
}

/// Which viscosity a plate flow uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlateViscosity {
    /// Morris 1997 with μ = ρ₀ν (Wendland C2 kernel, support 3 spacings).
    Physical,
    /// LAMMPS Monaghan viscosity (Lucy kernel, support 2 spacings as in the paper) with
    /// α = 1 and the sound speed chosen so that the label ν = αHc₀/8 equals the target ν.
    LammpsCompatible,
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

fn relative_l2(measured: &[f64], analytic: &[f64]) -> f64 {
    let num: f64 = measured.iter().zip(analytic).map(|(m, a)| (m - a) * (m - a)).sum();
    let den: f64 = analytic.iter().map(|a| a * a).sum();
    (num / den).sqrt()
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
            plate_flow_with(flow, kernel, eos, visc, particles_across, times, steady_last, started)
        }
        PlateViscosity::LammpsCompatible => {
            let support = 2.0 * dx;
            let kernel = Lucy::new(support, 2)?;
            let c0 = 8.0 * nu / support;
            let eos = Tait::new(REST_DENSITY, c0)?;
            plate_flow_with(flow, kernel, eos, Monaghan::default(), particles_across, times, steady_last, started)
        }
    }
}

fn plate_flow_with<K: Kernel, V: Viscosity>(
    flow: PlateFlow,
    kernel: K,
    eos: Tait,
    visc: V,
    particles_across: usize,
    times: &[f64],
    steady_last: bool,
    started: Instant,
) -> Result<PlateFlowRun, SphError> {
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
        // (model-spec 2.2). Theory for Π on approaching pairs only: ν_eff = αHc₀/16 in 2D,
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

/// Result of a hydrostatic run.
#[derive(Debug, Clone, PartialEq)]
pub struct HydrostaticRun {
    /// max |p − p_exact| / (ρ₀gH) over interior fluid particles, averaged over the last
    /// fifth of the run.
    pub error: f64,
    /// Total particles.
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall seconds.
    pub wall_seconds: f64,
}

/// A 2D column `rows` particles high (H = 0.1 m), 20 wide, periodic sideways, on a wall of
/// boundary particles, under g = 9.81 m/s²; Monaghan viscosity α = 1 damps the acoustic
/// transients (α = 0.1 lets the free surface go unstable: measured); run for `duration` s (sound crosses the column ~100 times per second).
pub fn run_hydrostatic(rows: usize, duration: f64) -> Result<HydrostaticRun, SphError> {
    if rows < 8 {
        return Err(SphError::InvalidParameter { field: "resolution", value: rows as f64, reason: "need at least 8 particle rows".into() });
    }
    let started = Instant::now();
    let height = 0.1;
    let g = 9.81;
    let dx = height / rows as f64;
    let support = 3.0 * dx;
    // c₀ = 10 √(gH): Mach ≤ 0.1 for any motion a column of this height can make.
    let c0 = 10.0 * (g * height).sqrt();
    let eos = Tait::new(REST_DENSITY, c0)?;
    let layers = (support / dx).ceil() as usize;
    let columns = ((2.0 * support * 1.1 / dx).ceil() as usize + 2).max(20);
    let domain =
        Domain::<2>::new(Vector::<2>::new(0.0, -(layers as f64) * dx), Vector::<2>::new(columns as f64 * dx, 2.0 * height), [true, false])?;
    let mut particles = Particles::<2>::new();
    for r in 0..rows + layers {
        let y = (r as f64 - layers as f64 + 0.5) * dx;
        let kind = if r < layers { ParticleKind::Boundary } else { ParticleKind::Fluid };
        // Start in hydrostatic balance (boundary rows continue the profile below y = 0), and
        // give each particle the mass of its compressed cell, so the column starts settled.
        let rho = eos.density(hydrostatic_pressure(&eos, g, height - y));
        for c in 0..columns {
            particles.push(kind, Vector::<2>::new((c as f64 + 0.5) * dx, y), Vector::<2>::zeros(), REST_DENSITY * dx * dx, rho);
        }
    }
    let kernel = WendlandC2::new(support, 2)?;
    let mut solver = Solver::new(kernel, eos, Monaghan::new(1.0)?, domain)?.with_body_acceleration(Vector::<2>::new(0.0, -g));
    let nu = solver.viscosity.kinematic_viscosity(REST_DENSITY, c0, support);
    let dt = 0.8 * crate::TimeStepLimits::new(support, c0, (g * height).sqrt(), nu, g).max_time_step();
    let steps = (duration / dt).ceil() as usize;
    let average_from = steps - steps / 5;
    let mut sum = vec![0.0; particles.len()];
    let mut samples = 0usize;
    for s in 0..steps {
        solver.step(&mut particles, dt)?;
        if s >= average_from {
            for (acc, p) in sum.iter_mut().zip(&particles.pressures) {
                *acc += p;
            }
            samples += 1;
        }
    }
    let scale = REST_DENSITY * g * height;
    let mut error = 0.0f64;
    for i in 0..particles.len() {
        let y = particles.positions[i].y;
        // Interior: a support away from the wall and from the free surface.
        if particles.kinds[i] == ParticleKind::Fluid && y > support && y < height - support {
            let p = sum[i] / samples as f64;
            error = error.max((p - hydrostatic_pressure(&solver.eos, g, height - y)).abs() / scale);
        }
    }
    Ok(HydrostaticRun { error, particles: particles.len(), steps, wall_seconds: started.elapsed().as_secs_f64() })
}

/// The `hydrostatic` case: interior pressure error ≤ 2% of ρ₀gH after settling.
pub fn hydrostatic(rows: Option<usize>) -> Result<ValidationReport, SphError> {
    let rows = rows.unwrap_or(40);
    let run = run_hydrostatic(rows, 1.0)?;
    Ok(ValidationReport {
        case: "hydrostatic".into(),
        error: run.error,
        tolerance: 0.02,
        particles: run.particles,
        steps: run.steps,
        wall_seconds: run.wall_seconds,
        details: vec![("rows".into(), rows as f64)],
        checks: Vec::new(),
    })
}

/// Result of a decaying shear wave.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearWaveRun {
    /// Viscosity fitted from the decay of the wave's amplitude, m²/s.
    pub fitted_viscosity: f64,
    /// Viscosity the model was set up for (Monaghan: the label αHc₀/8), m²/s.
    pub label_viscosity: f64,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall seconds.
    pub wall_seconds: f64,
}

/// A decaying shear wave in a fully periodic 3D box: u_x = U sin(2πy/L) decays as
/// e^{−νk²t}, k = 2π/L (no walls, so it measures the bulk viscosity of a model alone).
///
/// `particles_along` lattice sites along y (L = 1e-3 m), the box as thin in x and z as the
/// cutoff allows. Runs until the amplitude would have fallen to e^{−1} at the label viscosity
/// and fits ν from ln(A(t)/A(0)) = −νk²t by least squares through the origin over 20 samples.
pub fn run_shear_wave(viscosity: PlateViscosity, particles_along: usize) -> Result<ShearWaveRun, SphError> {
    if particles_along < 8 {
        return Err(SphError::InvalidParameter {
            field: "resolution",
            value: particles_along as f64,
            reason: "need at least 8 particles along the wave".into(),
        });
    }
    let started = Instant::now();
    let l = 1e-3;
    let nu = PLATE_KINEMATIC_VISCOSITY;
    let dx = l / particles_along as f64;
    let amplitude = 1e-5;
    match viscosity {
        PlateViscosity::Physical => {
            let kernel = WendlandC2::new(3.0 * dx, 3)?;
            let eos = Tait::new(REST_DENSITY, 100.0 * amplitude)?;
            shear_wave_with(kernel, eos, Morris1997::new(REST_DENSITY * nu)?, particles_along, l, amplitude, started)
        }
        PlateViscosity::LammpsCompatible => {
            let support = 2.0 * dx;
            let eos = Tait::new(REST_DENSITY, 8.0 * nu / support)?;
            shear_wave_with(Lucy::new(support, 3)?, eos, Monaghan::default(), particles_along, l, amplitude, started)
        }
    }
}

fn shear_wave_with<K: Kernel, V: Viscosity>(
    kernel: K,
    eos: Tait,
    visc: V,
    particles_along: usize,
    l: f64,
    amplitude: f64,
    started: Instant,
) -> Result<ShearWaveRun, SphError> {
    use std::f64::consts::PI;
    let support = kernel.support_radius();
    let dx = l / particles_along as f64;
    let skin = 0.1;
    let thin = ((2.0 * support * (1.0 + skin) / dx).ceil() as usize + 1).max(4);
    let upper = Vector::<3>::new(thin as f64 * dx, l, thin as f64 * dx);
    let domain = Domain::<3>::new(Vector::<3>::zeros(), upper, [true; 3])?;
    let k = 2.0 * PI / l;
    let mut particles = Particles::<3>::new();
    for x in crate::lattice(domain.lower, domain.upper, dx) {
        let v = Vector::<3>::new(amplitude * (k * x.y).sin(), 0.0, 0.0);
        particles.push(ParticleKind::Fluid, x, v, REST_DENSITY * dx * dx * dx, REST_DENSITY);
    }
    let label = visc.kinematic_viscosity(eos.rest_density, eos.sound_speed, support);
    let mut solver = Solver::new(kernel, eos, visc, domain)?.with_skin(skin)?;
    let dt = 0.9 * crate::TimeStepLimits::new(support, eos.sound_speed, amplitude, label, 0.0).max_time_step();
    let duration = 1.0 / (label * k * k);
    let samples = 20;
    let per_sample = ((duration / samples as f64) / dt).ceil() as usize;
    let measure = |p: &Particles<3>| -> f64 {
        2.0 * p.velocities.iter().zip(&p.positions).map(|(v, x)| v.x * (k * x.y).sin()).sum::<f64>() / p.len() as f64
    };
    let a0 = measure(&particles);
    let (mut st, mut ss) = (0.0, 0.0);
    let mut t = 0.0;
    for _ in 0..samples {
        for _ in 0..per_sample {
            solver.step(&mut particles, dt)?;
        }
        t += per_sample as f64 * dt;
        let y = (measure(&particles) / a0).ln();
        // Least squares of y = −νk²t through the origin.
        st += t * t;
        ss += t * y;
    }
    Ok(ShearWaveRun {
        fitted_viscosity: -ss / st / (k * k),
        label_viscosity: label,
        particles: particles.len(),
        steps: samples * per_sample,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

/// The `shear-wave` case: the 3D decay rate of a shear wave with the Morris viscosity against
/// e^{−νk²t} (tolerance 2%), and the 3D effective viscosity of the LAMMPS-compatible
/// Monaghan viscosity (reported, not asserted; theory: label/2.5, model-spec 2.2).
pub fn shear_wave(particles_along: Option<usize>) -> Result<ValidationReport, SphError> {
    let n = particles_along.unwrap_or(30);
    let physical = run_shear_wave(PlateViscosity::Physical, n)?;
    let monaghan = run_shear_wave(PlateViscosity::LammpsCompatible, n)?;
    let error = (physical.fitted_viscosity - physical.label_viscosity).abs() / physical.label_viscosity;
    Ok(ValidationReport {
        case: "shear-wave".into(),
        error,
        tolerance: 0.02,
        particles: physical.particles.max(monaghan.particles),
        steps: physical.steps + monaghan.steps,
        wall_seconds: physical.wall_seconds + monaghan.wall_seconds,
        details: vec![
            ("fitted_viscosity_physical".into(), physical.fitted_viscosity),
            ("monaghan_label_viscosity_3d".into(), monaghan.label_viscosity),
            ("monaghan_effective_viscosity_3d".into(), monaghan.fitted_viscosity),
            ("monaghan_label_over_effective_3d".into(), monaghan.label_viscosity / monaghan.fitted_viscosity),
        ],
        checks: Vec::new(),
    })
}
