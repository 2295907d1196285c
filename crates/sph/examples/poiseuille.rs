//! Poiseuille start-up flow between two plates, against the series solution of Morris,
//! Fox & Zhu (1997). Prints the velocity profile at t = 0.1 s, 0.5 s and steady state.
//!
//! `cargo run --release -p peristalsis-sph --example poiseuille [PARTICLES_ACROSS]`

use peristalsis_sph::validation::{run_plate_flow, PlateFlow, PlateViscosity, STARTUP_TIMES};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let across = std::env::args().nth(1).map(|a| a.parse()).transpose()?.unwrap_or(30);
    let run = run_plate_flow(PlateFlow::Poiseuille, PlateViscosity::Physical, across, &STARTUP_TIMES, true)?;
    for p in &run.profiles {
        println!("# t = {} s, relative L2 error {:.3e}", p.time, p.error);
        println!("# y [m]      u_sph [m/s]   u_exact [m/s]");
        for ((y, m), a) in p.heights.iter().zip(&p.measured).zip(&p.analytic) {
            println!("{y:.6e} {m:.6e} {a:.6e}");
        }
    }
    println!("# {} particles, {} steps, dt = {:.3e} s, {:.2} s wall", run.particles, run.steps, run.time_step, run.wall_seconds);
    Ok(())
}
