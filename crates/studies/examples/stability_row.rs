//! One row of the stability map: the coarse tube with the LAMMPS-compatible viscosity at
//! c₀ = 0.5 m/s, a few time steps around the predicted limit (docs/model.md §6), printed as
//! the study's Markdown table.
//!
//! `cargo run --release -p peristalsis-studies --example stability_row`

use peristalsis_studies::stability::{run_study, summary_markdown, ModelSpec, StabilityConfig};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = StabilityConfig::quick();
    config.models = vec![ModelSpec::lammps()];
    config.sound_speeds = vec![0.5];
    config.stiffnesses = Vec::new();
    config.dt_factors = vec![0.5, 1.0, 2.0];
    let start = std::time::Instant::now();
    let results = run_study(&config, false)?;
    print!("{}", summary_markdown(&config, &results, start.elapsed().as_secs_f64()));
    Ok(())
}
