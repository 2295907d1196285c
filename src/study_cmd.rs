//! `peristalsis study`: studies of the methods themselves (where they fail, what they cost);
//! arguments and printing (library: `peristalsis_studies::{stability, speed_accuracy}`).

use anyhow::Result;
use peristalsis_studies::text;
use std::path::PathBuf;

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
    let outcome = match &args.study {
        Study::Stability { quick, out } => text::stability_study(*quick, out)?,
        Study::SpeedAccuracy { quick, out } => text::speed_accuracy_study(*quick, out)?,
    };
    print!("{}", outcome.text);
    if let Some(w) = &outcome.warning {
        eprintln!("{w}");
    }
    Ok(outcome.warning.is_none())
}
