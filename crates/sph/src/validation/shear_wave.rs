//! The decaying shear wave of a fully periodic 3D box against e^{−νk²t}.

use super::{PlateViscosity, PLATE_KINEMATIC_VISCOSITY, REST_DENSITY};
use crate::kernel::{Kernel, Lucy, WendlandC2};
use crate::viscosity::{Monaghan, Morris1997, Viscosity};
use crate::{ParticleKind, Particles, Solver, SphError, Tait};
use peristalsis_core::{Domain, ValidationReport, Vector};
use std::time::Instant;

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
/// Monaghan viscosity (reported, not asserted; theory: label/2.5, docs/model.md §2.2).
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
