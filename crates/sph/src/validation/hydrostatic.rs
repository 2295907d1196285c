//! The hydrostatic column: a Tait liquid at rest under gravity against its exact pressure
//! p(y) = B[(1 + 6ρ₀g(H − y)/(7B))^{7/6} − 1].

use super::REST_DENSITY;
use crate::kernel::WendlandC2;
use crate::viscosity::{Monaghan, Viscosity};
use crate::{ParticleKind, Particles, Solver, SphError, Tait};
use peristalsis_core::{Domain, ValidationReport, Vector};
use std::time::Instant;

/// Exact hydrostatic pressure of a Tait liquid at depth `depth` (m) below a free surface.
pub fn hydrostatic_pressure(eos: &Tait, gravity: f64, depth: f64) -> f64 {
    let b = eos.stiffness();
    let g = eos.gamma;
    b * ((1.0 + (g - 1.0) * eos.rest_density * gravity * depth / (g * b)).powf(g / (g - 1.0)) - 1.0)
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
/// transients (α = 0.1 lets the free surface go unstable: docs/decisions.md, "Validation set-ups"); run for `duration` s (sound crosses the column ~100 times per second).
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
