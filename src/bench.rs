//! `peristalsis bench`: throughput of the solvers in particle-steps per second.

use anyhow::{Context, Result};
use serde_json::json;
use std::time::Instant;

/// Arguments of `peristalsis bench`.
#[derive(clap::Args)]
pub struct Args {
    /// What to measure: `sph` (one 3D SPH step of a periodic liquid box at the paper's
    /// pitch) or `paper` (one coupled step of the paper's scene, beside the bare SPH step of
    /// the same liquid).
    #[arg(value_parser = ["sph", "paper"])]
    target: String,
    /// Number of particles (rounded to a whole cube; `sph` only).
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
    if args.target == "paper" {
        return pool.install(|| paper(args, threads));
    }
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

/// One coupled step of the paper's scene, and the bare SPH step of the same liquid.
fn paper(args: &Args, threads: usize) -> Result<()> {
    use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
    let mut world = tube(&SceneParameters::default(), Liquid::Bath)?;
    world.actuator.wave_speed = 0.05;
    world.step()?;
    let rebuilds_before = world.sph.neighbour_rebuilds();
    let start = Instant::now();
    for _ in 0..args.steps {
        world.step()?;
    }
    let coupled = start.elapsed().as_secs_f64();
    let coupled_rebuilds = world.sph.neighbour_rebuilds() - rebuilds_before;
    // The bare SPH step of the same liquid: the same solver continuing from the same moving
    // state without the wall, so neighbour rebuilds (set by the liquid's motion) are alike.
    let dt = world.params.time_step;
    let start = Instant::now();
    for _ in 0..args.steps {
        world.sph.step(&mut world.fluid, dt)?;
    }
    let sph = start.elapsed().as_secs_f64();
    let bare_rebuilds = world.sph.neighbour_rebuilds() - rebuilds_before - coupled_rebuilds;
    let n = world.particle_count();
    let rate = n as f64 * args.steps as f64 / coupled;
    let ratio = coupled / sph;
    if args.json {
        println!(
            "{}",
            json!({"target": "paper", "particle_steps_per_second": rate, "threads": threads, "particles": n, "steps": args.steps,
                   "membrane_particles": world.membrane.len(), "liquid_particles": world.fluid.len(),
                   "coupled_step_seconds": coupled / args.steps as f64, "bare_sph_step_seconds": sph / args.steps as f64,
                   "coupled_over_bare_sph": ratio, "coupled_neighbour_rebuilds": coupled_rebuilds,
                   "bare_sph_neighbour_rebuilds": bare_rebuilds})
        );
    } else {
        println!(
            "paper: {} membrane + {} liquid particles, {} steps on {threads} thread(s): {rate:.3e} particle-steps/s; coupled step {:.2} ms = {ratio:.2} x the bare SPH step ({:.2} ms); neighbour-list builds {coupled_rebuilds} and {bare_rebuilds}",
            world.membrane.len(),
            world.fluid.len(),
            args.steps,
            coupled * 1e3 / args.steps as f64,
            sph * 1e3 / args.steps as f64
        );
    }
    Ok(())
}
