//! The `peristalsis` command-line program: argument parsing and printing; the work is done
//! by the library crates (`peristalsis_studies`, `peristalsis_scenarios`).
//!
//! Commands: `reproduce` (the paper end to end, with a report), `validate` (analytic
//! validation cases), `bench` (throughput of the solvers, the network and training),
//! `presets`, `run` (a scenario file or preset), `sweep` (the fixed-wave sweep), `train`
//! (the ENS-shaped policy by the cross-entropy method, `--mpi` across ranks), `evaluate` (a
//! run steered by a trained policy), `export-lammps` (a scenario as a LAMMPS deck) and
//! `study` (`stability`, `speed-accuracy`). See the README.

mod bench_cmd;
mod calibrate_cmd;
mod lammps_cmd;
mod reproduce_cmd;
mod scenario_cmd;
mod study_cmd;
mod train_cmd;
mod validate_cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "peristalsis",
    version,
    about = "Simulate intestinal peristalsis: SPH chyme, lattice-spring wall, enteric-nervous-system control"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper end to end (sweep, training, healthy and inflamed runs, report).
    Reproduce(reproduce_cmd::Args),
    /// Run validation cases against analytic solutions.
    Validate(validate_cmd::Args),
    /// Fit the reduced-order training environment to paper-scene runs and qualify it.
    Calibrate(calibrate_cmd::CalibrateArgs),
    /// Measure the speed of a solver.
    Bench(bench_cmd::Args),
    /// List the shipped scenario presets, or print one (`presets show NAME`).
    Presets(scenario_cmd::PresetsArgs),
    /// Run a scenario file or preset: time series, summary, plots, snapshots.
    Run(scenario_cmd::RunArgs),
    /// The fixed-wave sweep (paper Fig. 2): v_COM and ε against v_WAVE for three viscosities.
    Sweep(scenario_cmd::SweepArgs),
    /// Train the ENS-shaped policy by the cross-entropy method.
    Train(train_cmd::TrainArgs),
    /// Run a scenario steered by a trained policy.
    Evaluate(train_cmd::EvaluateArgs),
    /// Write a scenario (3D tube, lammps-compatible, fixed wave) as a LAMMPS deck: data.<name> and in.<name>.
    ExportLammps(lammps_cmd::ExportArgs),
    /// Studies of the methods: `study stability` maps where the explicit time stepping fails.
    Study(study_cmd::StudyArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Reproduce(args) => reproduce_cmd::reproduce_cmd(&args),
        Command::Validate(args) => validate_cmd::validate_cmd(&args),
        Command::Calibrate(args) => calibrate_cmd::calibrate_cmd(&args),
        Command::Bench(args) => bench_cmd::bench_cmd(&args).map(|()| true),
        Command::Presets(args) => scenario_cmd::presets_cmd(&args).map(|()| true),
        Command::Run(args) => scenario_cmd::run_cmd(&args),
        Command::Sweep(args) => scenario_cmd::sweep_cmd(&args),
        Command::Train(args) => train_cmd::train_cmd(&args),
        Command::Evaluate(args) => train_cmd::evaluate_cmd(&args),
        Command::Study(args) => study_cmd::study_cmd(&args),
        Command::ExportLammps(args) => lammps_cmd::export_cmd(&args),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {}", peristalsis_studies::error_chain(&e));
            ExitCode::from(2)
        }
    }
}
