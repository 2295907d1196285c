//! Analytic validation cases of the membrane, for `peristalsis validate`.
//!
//! * `ring-breathing`: a free ring of `n` Hookean springs (stiffness k, mass m, radius R, rest
//!   length = chord). A uniform radial displacement δ lengthens every chord by 2δ sin(π/n), so
//!   each spring's tension is T = 2kδ sin(π/n), and the two springs at a particle pull it
//!   inward with 2T sin(π/n) = 4k sin²(π/n) δ. Hence m δ̈ = −4k sin²(π/n) δ:
//!   `ω² = (k/m)·4 sin²(π/n)`. The mode is exactly linear (a uniformly scaled ring stays a
//!   regular polygon), so only the integrator's phase error, (ω dt)²/24 for Verlet, separates
//!   the measurement from the formula.
//! * `ring-laplace`: the same ring under an internal pressure p. With the radial load per
//!   particle `F_p = p (2πR/n) d` (arc share × depth d) and the balance
//!   `F_p = 2T sin(π/n)`, `T = k(2R sin(π/n) − c0)`, the equilibrium radius is
//!   `R = 2k c0 sin(π/n) / (4k sin²(π/n) − 2πpd/n)`; no equilibrium exists (the ring
//!   bursts) when the denominator is ≤ 0. For large n this is Laplace's law `T = p R d` (hoop
//!   tension `pR` per unit length, docs/model.md §8).

use std::f64::consts::PI;
use std::time::Instant;

use peristalsis_core::{Check, ForceTerm, ValidationReport};

use crate::error::{at_least, finite, positive, LsmError};
use crate::lattice::RingParameters;
use crate::membrane::Membrane;
use crate::network::SpringNetwork;
use crate::pressure::UniformPressure;
use crate::verlet::{VelocityVerlet, VerletParameters};
use crate::MembraneIntegrator;

/// Tolerance of both ring cases: 1 % relative error, well above the Verlet phase error
/// ((ω dt)²/24 ≈ 2e-5 at 300 steps per period) and the settling residual (e^(−10π) after 10
/// damped periods), so a failure means a wrong force, load or formula, not noise.
pub const RING_TOLERANCE: f64 = 0.01;

/// Steps per breathing period in the validation runs.
const STEPS_PER_PERIOD: f64 = 300.0;
/// Periods simulated.
const PERIODS: f64 = 10.0;

/// Angular frequency of the uniform breathing mode of a ring, rad/s: `2√(k/m) sin(π/n)`.
pub fn breathing_angular_frequency(stiffness: f64, mass: f64, particles: usize) -> f64 {
    2.0 * (stiffness / mass).sqrt() * (PI / particles as f64).sin()
}

/// Equilibrium radius (m) of a ring of `particles` Hookean springs (stiffness N/m, rest
/// length m) under internal `pressure` (Pa) acting on `depth` (m) of out-of-plane length.
/// Errors when the pressure exceeds the burst pressure `4k n sin²(π/n) / (2π depth)`.
pub fn ring_laplace_radius(stiffness: f64, rest_length: f64, particles: usize, pressure: f64, depth: f64) -> Result<f64, LsmError> {
    positive("stiffness", stiffness)?;
    positive("rest_length", rest_length)?;
    positive("depth", depth)?;
    at_least("particles", particles, 3)?;
    finite("pressure", pressure)?;
    let n = particles as f64;
    let s = (PI / n).sin();
    let denominator = 4.0 * stiffness * s * s - 2.0 * PI * pressure * depth / n;
    if denominator <= 0.0 {
        return Err(LsmError::NoEquilibrium { pressure, limit: 4.0 * stiffness * n * s * s / (2.0 * PI * depth) });
    }
    Ok(2.0 * stiffness * rest_length * s / denominator)
}

/// Angular frequency (rad/s) of a sampled oscillation `(t, s(t))` about zero from its upward
/// zero crossings (linearly interpolated); `None` with fewer than two crossings.
pub fn zero_crossing_angular_frequency(samples: &[(f64, f64)]) -> Option<f64> {
    let crossings: Vec<f64> = samples
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * (-w[0].1) / (w[1].1 - w[0].1))
        .collect();
    if crossings.len() < 2 {
        return None;
    }
    let span = crossings[crossings.len() - 1] - crossings[0];
    Some(2.0 * PI * (crossings.len() - 1) as f64 / span)
}

/// A time step resolving the breathing period and below the explicit limit, s.
fn validation_time_step(membrane: &Membrane<2>, network: &SpringNetwork, omega: f64) -> f64 {
    (2.0 * PI / omega / STEPS_PER_PERIOD).min(0.5 * network.explicit_time_step_limit(membrane))
}

fn paper_ring(resolution: Option<usize>) -> Result<(RingParameters, Membrane<2>, SpringNetwork), LsmError> {
    let params = RingParameters { particles: resolution.unwrap_or(RingParameters::default().particles), ..RingParameters::default() };
    let membrane = params.build()?;
    Ok((params, membrane, SpringNetwork::default()))
}

/// The `ring-breathing` case: a paper ring (default 25 particles; `resolution` = particles)
/// released from a 1 % uniform expansion, ten periods of velocity Verlet; `error` is the
/// relative error of the measured angular frequency against `2√(k/m) sin(π/n)`.
pub fn ring_breathing(resolution: Option<usize>) -> Result<ValidationReport, LsmError> {
    let clock = Instant::now();
    let (params, mut membrane, network) = paper_ring(resolution)?;
    let analytic = breathing_angular_frequency(network.law.stiffness, params.particle_mass, params.particles);
    let amplitude = 0.01;
    for x in &mut membrane.positions {
        *x *= 1.0 + amplitude;
    }
    let dt = validation_time_step(&membrane, &network, analytic);
    let steps = (PERIODS * 2.0 * PI / analytic / dt).ceil() as u64;
    let mut verlet = VelocityVerlet::new(VerletParameters { time_step: dt, ..VerletParameters::default() }, &membrane, &network)?;
    let mut samples = Vec::with_capacity(steps as usize + 1);
    samples.push((0.0, membrane.mean_radius() - params.radius));
    for _ in 0..steps {
        verlet.step(&mut membrane, &network, &[])?;
        samples.push((membrane.time, membrane.mean_radius() - params.radius));
    }
    let measured = zero_crossing_angular_frequency(&samples).unwrap_or(f64::NAN);
    Ok(ValidationReport {
        case: "ring-breathing".into(),
        error: ((measured - analytic) / analytic).abs(),
        tolerance: RING_TOLERANCE,
        particles: membrane.len(),
        steps: steps as usize,
        wall_seconds: clock.elapsed().as_secs_f64(),
        details: vec![
            ("measured_angular_frequency".into(), measured),
            ("analytic_angular_frequency".into(), analytic),
            ("time_step".into(), dt),
            ("initial_strain".into(), amplitude),
            ("stiffness".into(), network.law.stiffness),
        ],
        checks: Vec::new(),
    })
}

/// The `ring-laplace` case: a paper ring (default 25 particles; `resolution` = particles)
/// under the internal pressure that the formula says stretches it by 5 %, settled by velocity
/// Verlet with damping (ζ = ½, ten breathing periods); `error` is the relative error of the
/// measured radial strain (R − R0)/R0 against the analytic one. (The strain, not the radius, is
/// compared: a 1 % error on the radius would hide a 20 % error in the deformation.)
pub fn ring_laplace(resolution: Option<usize>) -> Result<ValidationReport, LsmError> {
    let clock = Instant::now();
    let (params, mut membrane, network) = paper_ring(resolution)?;
    let (k, n, depth) = (network.law.stiffness, params.particles as f64, params.depth);
    let s = (PI / n).sin();
    // Pressure for a 5 % strain: R/R0 = 1/(1 − q), q = 2πpd/(4kns²).
    let target = 0.05;
    let q = 1.0 - 1.0 / (1.0 + target);
    let pressure = q * 4.0 * k * n * s * s / (2.0 * PI * depth);
    let analytic = ring_laplace_radius(k, params.chord(), params.particles, pressure, depth)?;
    let omega = breathing_angular_frequency(k, params.particle_mass, params.particles);
    let dt = validation_time_step(&membrane, &network, omega);
    let steps = (PERIODS * 2.0 * PI / omega / dt).ceil() as u64;
    let load = UniformPressure::new(pressure)?;
    let external: [&dyn ForceTerm<2, Membrane<2>>; 1] = [&load];
    let mut verlet =
        VelocityVerlet::new(VerletParameters { time_step: dt, damping_rate: omega, ..VerletParameters::default() }, &membrane, &network)?;
    verlet.run(&mut membrane, &network, &external, steps)?;
    let measured = membrane.mean_radius();
    let strain = |r: f64| (r - params.radius) / params.radius;
    let tension = network.tension_statistics(&membrane, 0, 1)?.mean;
    let laplace_tension = load.force(&membrane, 0).norm() / (2.0 * s);
    let continuum = params.radius / (1.0 - pressure * depth * n / (2.0 * PI * k));
    Ok(ValidationReport {
        case: "ring-laplace".into(),
        error: ((strain(measured) - strain(analytic)) / strain(analytic)).abs(),
        tolerance: RING_TOLERANCE,
        particles: membrane.len(),
        steps: steps as usize,
        wall_seconds: clock.elapsed().as_secs_f64(),
        details: vec![
            ("measured_radius".into(), measured),
            ("analytic_radius".into(), analytic),
            ("continuum_laplace_radius".into(), continuum),
            ("measured_strain".into(), strain(measured)),
            ("analytic_strain".into(), strain(analytic)),
            ("pressure".into(), pressure),
            ("mean_tension".into(), tension),
            ("laplace_tension".into(), laplace_tension),
            ("max_speed".into(), membrane.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max)),
        ],
        // The spring tension must carry the pressure load: F_p = 2T sin(pi/n).
        checks: vec![Check {
            name: "laplace_tension".into(),
            error: ((tension - laplace_tension) / laplace_tension).abs(),
            tolerance: RING_TOLERANCE,
        }],
    })
}
