//! `peristalsis reproduce`: arguments and printing (library: `peristalsis_studies::reproduce`).

use anyhow::Result;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use peristalsis_studies::reproduce::{run, Fidelity, ReproduceOptions};
use std::path::PathBuf;

/// `--fidelity`: `fast` or `paper`.
fn fidelity_parser() -> impl TypedValueParser<Value = Fidelity> {
    PossibleValuesParser::new(Fidelity::ALL.map(Fidelity::name)).map(|name| name.parse::<Fidelity>().expect("a possible value"))
}

/// Arguments of `peristalsis reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// `fast` (the 2D channel; the speed-accuracy study finds it within tolerance of the paper
    /// scene at the low viscosity only) or `paper` (the paper's 3D scene; hours).
    #[arg(long, default_value = "fast", value_parser = fidelity_parser())]
    fidelity: Fidelity,
    /// A ≤ 2-minute smoke run of every stage (short runs, tiny training).
    #[arg(long)]
    quick: bool,
    /// Output directory.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// Keep completed stages in --out and run only the rest.
    #[arg(long)]
    resume: bool,
}

/// Runs every stage and writes the report.
pub fn reproduce_cmd(args: &Args) -> Result<bool> {
    let options = ReproduceOptions { fidelity: args.fidelity, quick: args.quick, out: args.out.clone(), resume: args.resume };
    let outcome = run(&options)?;
    println!("report: {} ({:.0} s)", outcome.report.display(), outcome.wall_seconds);
    Ok(true)
}
