//! A ring of the paper's wall inflating under internal pressure: radius against time, settled
//! radius against the Laplace prediction.
//!
//! Run: `cargo run -p peristalsis-lsm --release --example ring_inflation`

use peristalsis_core::ForceTerm;
use peristalsis_lsm::validation::{breathing_angular_frequency, ring_laplace_radius};
use peristalsis_lsm::{
    LsmError, Membrane, MembraneIntegrator, RingParameters, SpringNetwork, UniformPressure, VelocityVerlet, VerletParameters,
};

fn main() -> Result<(), LsmError> {
    let params = RingParameters::default();
    let mut ring = params.build()?;
    let springs = SpringNetwork::default();
    let pressure = 1.0; // Pa
    let predicted = ring_laplace_radius(springs.law.stiffness, params.chord(), params.particles, pressure, params.depth)?;
    let load = UniformPressure::new(pressure)?;
    let external: [&dyn ForceTerm<2, Membrane<2>>; 1] = [&load];
    // Damping at half the critical rate of the breathing mode settles it in a few periods.
    let omega = breathing_angular_frequency(springs.law.stiffness, params.particle_mass, params.particles);
    let mut verlet = VelocityVerlet::new(VerletParameters { damping_rate: omega, ..VerletParameters::default() }, &ring, &springs)?;
    println!("# p = {pressure} Pa, k = {} N/m, n = {}, R0 = {} m", springs.law.stiffness, params.particles, params.radius);
    println!("# time_s  radius_m  strain");
    for _ in 0..30 {
        verlet.run(&mut ring, &springs, &external, 100)?;
        let r = ring.mean_radius();
        println!("{:7.3}  {:.8}  {:+.5}", ring.time, r, (r - params.radius) / params.radius);
    }
    let r = ring.mean_radius();
    println!("settled radius {r:.8} m, Laplace prediction {predicted:.8} m, relative difference {:.2e}", (r - predicted).abs() / predicted);
    let tension = springs.tension_statistics(&ring, 0, 1)?;
    println!("hoop tension {:.6e} N per spring; continuum Laplace p·R·depth = {:.6e} N", tension.mean, pressure * r * params.depth);
    Ok(())
}
