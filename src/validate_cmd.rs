//! `peristalsis validate`: arguments and printing (library: `peristalsis_studies::validate`).

use anyhow::Result;
use peristalsis_studies::validate::{list_text, run_selected, CaseOptions};

/// Arguments of `peristalsis validate`.
#[derive(clap::Args)]
pub struct Args {
    /// Case to run (`all` runs every case marked for it); see `--list`.
    #[arg(default_value = "all")]
    case: String,
    /// Print one JSON object per line per case instead of a table.
    #[arg(long)]
    json: bool,
    /// Resolution (particles across the gap / column height / ring size; case-specific).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1000))]
    resolution: Option<u64>,
    /// `sealed-tube`, `ring-reopens`: the full-size case (paper scene, every viscosity).
    #[arg(long)]
    full: bool,
    /// List the cases and exit.
    #[arg(long)]
    list: bool,
    /// `peristaltic-pumping` only: the geometry (default channel).
    #[arg(long, value_parser = ["channel", "tube"])]
    geometry: Option<String>,
    /// `peristaltic-pumping` only: the wall amplitude ratio φ in [0, 0.9] (default: the
    /// channel at 0.4 and 0.6, the tube at 0.4).
    #[arg(long)]
    amplitude: Option<f64>,
    /// `lammps-paper-scene` only: steps compared (default 500 = 1 s).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    steps: Option<u64>,
    /// `lammps-paper-scene` only: keep the decks and LAMMPS outputs in this directory
    /// (default: a temporary directory, removed afterwards).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

/// Runs the requested cases; `Ok(false)` if any failed.
pub fn validate_cmd(args: &Args) -> Result<bool> {
    if args.list {
        print!("{}", list_text());
        return Ok(true);
    }
    let options = CaseOptions {
        resolution: args.resolution.map(|r| r as usize),
        geometry: args.geometry.clone(),
        amplitude: args.amplitude,
        steps: args.steps,
        out: args.out.clone(),
        full: args.full,
    };
    run_selected(&args.case, &options, args.json, |text| print!("{text}"))
}
