//! `peristalsis presets`, `run`, `sweep`: scenario files and presets from the command line.

use anyhow::{bail, Result};
use peristalsis_scenarios::execute::{execute, paper_axes, sweep, ExecuteOptions};
use peristalsis_scenarios::presets;
use peristalsis_studies::{load_scenario, text};
use std::path::PathBuf;

/// Arguments of `peristalsis presets`.
#[derive(clap::Args)]
pub struct PresetsArgs {
    /// `show NAME` prints one preset resolved (its `extends` chain merged, defaults filled in).
    #[command(subcommand)]
    action: Option<PresetsAction>,
}

#[derive(clap::Subcommand)]
enum PresetsAction {
    /// Print a preset resolved: its `extends` chain merged, every default filled in.
    Show {
        /// Preset name.
        name: String,
        /// Print the preset file as written (with its `extends`) instead.
        #[arg(long)]
        raw: bool,
    },
}

/// Lists presets or prints one.
pub fn presets_cmd(args: &PresetsArgs) -> Result<()> {
    match &args.action {
        None => {
            print!("{}", text::presets_list()?);
            Ok(())
        }
        Some(PresetsAction::Show { name, raw: false }) => {
            print!("{}", text::preset_resolved(name)?);
            Ok(())
        }
        Some(PresetsAction::Show { name, raw: true }) => match presets::text(name) {
            Some(t) => {
                print!("{t}");
                Ok(())
            }
            None => bail!("no preset `{name}`; `peristalsis presets` lists them"),
        },
    }
}

/// Arguments of `peristalsis run`.
#[derive(clap::Args)]
pub struct RunArgs {
    /// A scenario TOML file or a preset name.
    scenario: String,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Override the simulated duration, s.
    #[arg(long)]
    duration: Option<f64>,
    /// Write particle snapshots (VTK .vtp + .pvd) every this many steps.
    #[arg(long)]
    snapshots: Option<u64>,
    /// Policy file for `wave.control = "policy"` scenarios.
    #[arg(long)]
    policy: Option<PathBuf>,
}

/// Runs one scenario.
pub fn run_cmd(args: &RunArgs) -> Result<bool> {
    let scenario = load_scenario(&args.scenario)?;
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            bail!("--duration {d} must be a positive number of seconds");
        }
    }
    let opts = ExecuteOptions { duration: args.duration, policy: args.policy.clone(), snapshots: args.snapshots, progress: true };
    let summary = execute(&scenario, &args.out, &opts)?;
    println!("{}", text::run_line(&scenario.name, &summary, &args.out));
    if let Some(e) = &summary.error {
        eprintln!("run stopped early: {e}");
        return Ok(false);
    }
    Ok(true)
}

/// Arguments of `peristalsis sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Base scenario (file or preset); its wave and viscosity are replaced per point.
    #[arg(default_value = "fixed-wave-sweep-fast")]
    scenario: String,
    /// Output directory (completed points there are reused).
    #[arg(long)]
    out: PathBuf,
    /// Override each point's duration, s.
    #[arg(long)]
    duration: Option<f64>,
    /// Fewer points (2, 5, 8 cm/s) for a smoke test.
    #[arg(long)]
    quick: bool,
    /// Plateau window, s: plateau values over the last this many seconds of each point
    /// (default: the second half of the run).
    #[arg(long)]
    plateau: Option<f64>,
}

/// Runs the fixed-wave sweep (paper Fig. 2).
pub fn sweep_cmd(args: &SweepArgs) -> Result<bool> {
    let mut base = load_scenario(&args.scenario)?;
    if let Some(d) = args.duration {
        base.duration = d;
    }
    if let Some(w) = args.plateau {
        base.outputs.plateau = Some(w);
    }
    let (mut speeds, viscosities) = paper_axes();
    if args.quick {
        speeds = vec![0.02, 0.05, 0.08];
    }
    let result = sweep(&base, &speeds, &viscosities, &args.out, true)?;
    println!("{}", text::sweep_table(&result, &args.out));
    Ok(true)
}
