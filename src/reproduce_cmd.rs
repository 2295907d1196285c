//! `peristalsis reproduce`: arguments and printing (library: `peristalsis_studies::reproduce`).

use anyhow::Result;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use peristalsis_studies::reproduce::{run, Fidelity, ModelSelection, ReproduceOptions};
use std::path::PathBuf;

/// `--fidelity`: `fast` or `paper`.
fn fidelity_parser() -> impl TypedValueParser<Value = Fidelity> {
    PossibleValuesParser::new(Fidelity::ALL.map(Fidelity::name)).map(|name| name.parse::<Fidelity>().expect("a possible value"))
}

/// `--model`: `paper`, `sealed` or `both`.
fn model_parser() -> impl TypedValueParser<Value = ModelSelection> {
    PossibleValuesParser::new(ModelSelection::NAMES).map(|name| name.parse::<ModelSelection>().expect("a possible value"))
}

/// Arguments of `peristalsis reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// `fast` (sweep, training and inflamed runs on the 2D channel, the final evaluation on
    /// the paper's scene; ≤ 15 min on 2 cores) or `paper` (every stage on the paper's 3D scene
    /// at the paper's budget; days, resumable stage by stage).
    #[arg(long, default_value = "fast", value_parser = fidelity_parser())]
    fidelity: Fidelity,
    /// `paper` (the paper's wall, `lammps-compatible`), `sealed` (the sealed wall) or `both`,
    /// side by side.
    #[arg(long, default_value = "both", value_parser = model_parser())]
    model: ModelSelection,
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
    let options =
        ReproduceOptions { fidelity: args.fidelity, models: args.model, quick: args.quick, out: args.out.clone(), resume: args.resume };
    let outcome = run(&options)?;
    println!("report: {} ({:.0} s)", outcome.report.display(), outcome.wall_seconds);
    Ok(true)
}
