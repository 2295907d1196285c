//! `peristalsis bench`: throughput of the solvers in particle-steps per second.

use anyhow::{Context, Result};
use serde_json::json;
use std::time::Instant;

/// Arguments of `peristalsis bench`.
#[derive(clap::Args)]
pub struct Args {
    /// What to measure: `sph` (one 3D SPH step of a periodic liquid box at the paper's pitch).
    #[arg(value_parser = ["sph"])]
    target: String,
    /// Number of particles (rounded to a whole cube).
    #[arg(long, default_value_t = 12_000, value_parser = clap::value_parser!(u64).range(125..=20_000_000))]
    particles: u64,
    /// Timed steps (after one warm-up step).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    steps: u64,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    threads: Option<u64>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs the benchmark.
pub fn run(args: &Args) -> Result<()> {
    let threads = args.threads.map(|t| t as usize).unwrap_or_else(rayon::current_num_threads);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("building the thread pool")?;
    let (n, seconds, neighbours) = pool.install(|| -> Result<(usize, f64, f64)> {
        let (mut particles, mut solver) = peristalsis_sph::scenes::paper_fluid_box(args.particles as usize, 1)?;
        let dt = 1e-3;
        solver.step(&mut particles, dt)?;
        let start = Instant::now();
        for _ in 0..args.steps {
            solver.step(&mut particles, dt)?;
        }
        let secs = start.elapsed().as_secs_f64();
        let list = solver.neighbour_list();
        let h2 = solver.kernel_support().powi(2);
        let mut within = 0usize;
        for (i, j) in list.pairs() {
            if solver.domain.minimum_image(particles.positions[i] - particles.positions[j]).norm_squared() < h2 {
                // Each pair is a neighbour of both its particles.
                within += 2;
            }
        }
        Ok((particles.len(), secs, within as f64 / particles.len() as f64))
    })?;
    let rate = (n as f64 * args.steps as f64) / seconds;
    if args.json {
        println!(
            "{}",
            json!({"target": args.target, "particle_steps_per_second": rate, "threads": threads, "particles": n, "steps": args.steps,
                   "wall_seconds": seconds, "neighbours_per_particle": neighbours})
        );
    } else {
        println!(
            "{}: {n} particles, {} steps on {threads} thread(s): {rate:.3e} particle-steps/s ({neighbours:.1} neighbours per particle)",
            args.target, args.steps
        );
    }
    Ok(())
}
