//! `peristalsis export-lammps`: a scenario as a LAMMPS deck (library: `peristalsis_scenarios::lammps`).

use anyhow::{Context, Result};
use peristalsis_studies::load_scenario;
use std::path::PathBuf;

/// Arguments of `peristalsis export-lammps`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Scenario file or preset (a 3D tube scene in lammps-compatible mode with a fixed wave).
    scenario: String,
    /// Output directory for data.<name> and in.<name>.
    #[arg(long)]
    out: PathBuf,
    /// Steps between particle dumps in the deck (for OVITO).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    dump_every: u64,
}

/// Writes the deck of the scenario's settled state.
pub fn export_cmd(args: &ExportArgs) -> Result<bool> {
    let scenario = load_scenario(&args.scenario)?;
    let (deck, steps) = peristalsis_scenarios::lammps::export_scenario(&scenario, &args.out, args.dump_every)
        .with_context(|| format!("exporting `{}` to LAMMPS", args.scenario))?;
    println!(
        "{} ({} liquid + {} membrane atoms, {steps} steps after settling) -> {} and {}",
        scenario.name,
        deck.ids.liquid,
        deck.ids.membrane,
        deck.data.display(),
        deck.input.display()
    );
    println!(
        "run it with: cd {} && lmp -in {}",
        deck.dir.display(),
        deck.input.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    );
    Ok(true)
}
