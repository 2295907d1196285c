//! `peristalsis presets`, `run`, `sweep`: scenario files and presets from the command line.

use anyhow::{bail, Context, Result};
use peristalsis_scenarios::execute::{execute, paper_axes, sweep, ExecuteOptions};
use peristalsis_scenarios::presets;
use peristalsis_studies::load_scenario;
use std::path::PathBuf;

/// Arguments of `peristalsis presets`.
#[derive(clap::Args)]
pub struct PresetsArgs {
    /// `show NAME` prints one preset's TOML.
    #[command(subcommand)]
    action: Option<PresetsAction>,
}

#[derive(clap::Subcommand)]
enum PresetsAction {
    /// Print a preset's TOML.
    Show {
        /// Preset name.
        name: String,
    },
}

/// Lists presets or prints one.
pub fn presets_cmd(args: &PresetsArgs) -> Result<()> {
    match &args.action {
        None => {
            for name in presets::names() {
                let s = presets::get(name).with_context(|| format!("preset {name} does not parse"))?;
                println!("{name:<26} {}", s.description);
            }
            Ok(())
        }
        Some(PresetsAction::Show { name }) => match presets::text(name) {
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
    println!(
        "{}: {:.2} s simulated in {:.1} s wall ({:.2e} particle-steps/s); plateau v_COM {:.3} cm/s, ε {:.2}% (vs settled {:.2}%), mean v_WAVE {:.2} cm/s -> {}",
        scenario.name,
        summary.simulated_seconds,
        summary.wall_seconds,
        summary.particle_steps_per_second,
        100.0 * summary.plateau.v_com,
        100.0 * summary.plateau.strain,
        100.0 * summary.plateau.strain_settled,
        100.0 * summary.mean_wave_speed,
        args.out.display()
    );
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
    println!("{:<12} {:>10} {:>12} {:>12} {:>10} {:>10}", "μ [Pa·s]", "v [cm/s]", "v_COM [cm/s]", "rel. [cm/s]", "ε [%]", "leak max");
    for p in &result.points {
        println!(
            "{:<12.3e} {:>10.1} {:>12.4} {:>12.4} {:>10.2} {:>9.1}%{}",
            p.viscosity,
            100.0 * p.wave_speed,
            100.0 * p.v_com,
            100.0 * p.v_com_relative,
            100.0 * p.strain,
            100.0 * p.leaked_fraction_max,
            if p.completed { "" } else { "  (stopped early)" }
        );
    }
    for (mu, v, c) in &result.optimum {
        println!("v* at μ = {mu:.3e} Pa·s: {:.1} cm/s (v_COM {:.3} cm/s)", 100.0 * v, 100.0 * c);
    }
    println!("-> {}", args.out.display());
    Ok(true)
}
