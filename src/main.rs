//! The `peristalsis` command-line program.
//!
//! `peristalsis validate <case>` runs the analytic validation cases; `peristalsis bench sph`
//! measures the SPH step. See the README.

mod bench;
mod validate;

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
    /// Run validation cases against analytic solutions.
    Validate(validate::Args),
    /// Measure the speed of a solver.
    Bench(bench::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Validate(args) => validate::run(&args),
        Command::Bench(args) => bench::run(&args).map(|()| true),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
