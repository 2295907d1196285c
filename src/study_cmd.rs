//! `peristalsis study`: studies of the methods themselves (where they fail, what they cost);
//! arguments and printing (library: `peristalsis_studies::{stability, speed_accuracy}`).

use anyhow::{Context, Result};
use peristalsis_studies::speed_accuracy::{self, SpeedAccuracyConfig};
use peristalsis_studies::stability::{boundaries_text, run_study, write_outputs, StabilityConfig};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `peristalsis study`.
#[derive(clap::Args)]
pub struct StudyArgs {
    /// Which study.
    #[command(subcommand)]
    study: Study,
}

#[derive(clap::Subcommand)]
enum Study {
    /// The stability map: short runs over (dt, c₀) and (dt, k) for both viscosity models,
    /// classified stable / inaccurate / unstable, against the predicted limits (docs/model.md §6).
    Stability {
        /// A handful of points (≤ 1 min on 2 cores; for CI).
        #[arg(long)]
        quick: bool,
        /// Output directory: stability.csv, stability.json, stability.md, stability_c0/k.{png,svg}.
        #[arg(long)]
        out: PathBuf,
    },
    /// Speed against accuracy: the fixed-wave observables (plateau v_COM, ε, v*) of every
    /// fidelity (2D channel, coarse/lumen/paper/finer 3D, time steps, viscosity models) against
    /// the paper fidelity and the finest run, and the analytic cases (Poiseuille, pumping)
    /// against their cost; chooses the default fast fidelity from the data.
    SpeedAccuracy {
        /// The tiny version (2D channel and coarse tube, ≤ 1 min on 2 cores; for CI).
        #[arg(long)]
        quick: bool,
        /// Output directory: speed_accuracy.{csv,md,json,png,svg}, points.csv, analytic.{csv,png,svg};
        /// the sweep points (reused on a rerun) under one sub-directory per fidelity.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs a study.
pub fn study_cmd(args: &StudyArgs) -> Result<bool> {
    match &args.study {
        Study::Stability { quick, out } => {
            let config = if *quick { StabilityConfig::quick() } else { StabilityConfig::full() };
            let start = Instant::now();
            let results = run_study(&config, true).context("running the stability map")?;
            let wall = start.elapsed().as_secs_f64();
            write_outputs(&config, &results, wall, out).context("writing the stability map")?;
            print!("{}", boundaries_text(&results));
            let non_finite = results.iter().filter(|r| !r.outputs_finite).count();
            println!("{} points in {wall:.1} s wall -> {}", results.len(), out.display());
            if non_finite > 0 {
                eprintln!("{non_finite} point(s) returned non-finite StepStats before the guard tripped");
                return Ok(false);
            }
            Ok(true)
        }
        Study::SpeedAccuracy { quick, out } => {
            let config = if *quick { SpeedAccuracyConfig::quick() } else { SpeedAccuracyConfig::full() };
            let start = Instant::now();
            let results = speed_accuracy::run_study(&config, out, true).context("running the speed-accuracy study")?;
            let wall = start.elapsed().as_secs_f64();
            speed_accuracy::write_outputs(&config, &results, wall, out).context("writing the speed-accuracy study")?;
            println!("{}", speed_accuracy::summary_markdown(&config, &results, wall));
            println!("{wall:.1} s wall -> {}", out.display());
            Ok(results.fidelities.iter().all(|r| r.error.is_none()))
        }
    }
}
