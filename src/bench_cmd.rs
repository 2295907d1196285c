//! `peristalsis bench`: arguments and printing (library: `peristalsis_studies::bench`).

use anyhow::Result;
use peristalsis_studies::bench::{describe, run, BenchOptions};

/// Arguments of `peristalsis bench`.
#[derive(clap::Args)]
pub struct Args {
    /// What to measure: `sph` (one 3D SPH step of a periodic liquid box at the paper's
    /// pitch), `springs` (the spring forces of the paper's tube), `contact` (the wall's
    /// forces: springs, actuator, membrane repulsion and fluid–membrane contact, as one
    /// coupled step evaluates them), `paper` (the coupled step of the paper's scene from its
    /// lattice, as `peristalsis run` steps it, observables and guard included, at each of
    /// the three sound speeds), `paper-sealed` (the same with the sealed wall, built as
    /// `peristalsis run` builds its `healthy-*-sealed` presets, dt = 1e-3 s), `network` (forward and backward pass of the ENS network on
    /// a minibatch of 10), `cem-fast` (one CEM iteration of 10 episodes on the 2D channel),
    /// `cem-paper` (one CEM iteration of 10 shortened episodes of the paper's scene), or
    /// `all` (every case, in that order).
    #[arg(value_parser = ["sph", "springs", "contact", "paper", "paper-sealed", "network", "cem-fast", "cem-paper", "all"])]
    target: String,
    /// Number of particles (rounded to a whole cube; `sph` only).
    #[arg(long, default_value_t = 12_000, value_parser = clap::value_parser!(u64).range(125..=20_000_000))]
    particles: u64,
    /// Timed steps (repetitions for `springs`, `contact` and `network`). Default: 50 for
    /// `sph`, 500 for `paper` (the case: 1 s of the paper's scene), 2000 for
    /// `springs`, 200 for `contact`, 1000 for `network`.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    steps: Option<u64>,
    /// `paper`, `paper-sealed` only: one sound speed, m/s (0.005, 0.05 or 0.5); default all three.
    #[arg(long)]
    sound_speed: Option<f64>,
    /// `cem-paper`: simulated seconds per episode after settling (the paper's 5 s costs
    /// minutes per iteration on this machine's class). Default 0.1, at least the
    /// 0.1 s decision interval.
    #[arg(long, default_value_t = 0.1)]
    episode_duration: f64,
    /// `cem-fast`: simulated seconds per episode. Default: the `training-fast` scenario's 5 s.
    #[arg(long)]
    fast_episode_duration: Option<f64>,
    /// `paper`, `contact`: the liquid's Verlet skin as a fraction of the SPH support
    /// (default: the scene's; a performance knob, the interacting pairs are the same).
    #[arg(long)]
    neighbour_skin: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
    threads: Option<u64>,
    /// Print one JSON object per case.
    #[arg(long)]
    json: bool,
    /// `paper`: right after each of our runs, run the same scene (the same world, exported
    /// by `export-lammps`'s writer) for the same steps in LAMMPS, serially, and report its
    /// loop time, its rate and ours over it. Needs LAMMPS (`PERISTALSIS_LAMMPS` or `lmp` on
    /// PATH; `scripts/install-lammps.sh` installs it).
    #[arg(long)]
    lammps: bool,
}

/// Runs the benchmark: one line (or one JSON object) per result.
pub fn bench_cmd(args: &Args) -> Result<()> {
    let options = BenchOptions {
        target: args.target.clone(),
        particles: args.particles,
        steps: args.steps,
        sound_speed: args.sound_speed,
        episode_duration: args.episode_duration,
        fast_episode_duration: args.fast_episode_duration,
        neighbour_skin: args.neighbour_skin,
        threads: args.threads,
        lammps: args.lammps,
    };
    run(&options, |r| if args.json { println!("{r}") } else { println!("{}", describe(r)) })
}
