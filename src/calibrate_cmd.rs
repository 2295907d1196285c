//! `peristalsis calibrate`: records the paper-scene runs of a calibration (or reads them
//! from the cache), fits the reduced-order training environment and prints its
//! qualification (library: `peristalsis_studies::calibrate`).

use anyhow::{Context, Result};
use peristalsis_studies::calibrate::{cached, default_form, fit_and_qualify, plan, qualification_tables, record, WallModel, DEFAULT_RIDGE};
use std::path::PathBuf;

/// Arguments of `peristalsis calibrate`.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Wall model: `paper` (the paper's wall) or `sealed`.
    #[arg(long, default_value = "paper")]
    model: WallModel,
    /// The calibration file to write (versioned JSON).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Directory of the recorded paper-scene runs (read when present, written otherwise).
    #[arg(long, default_value = "target/calib-data")]
    data: PathBuf,
    /// Only record the runs (those named by --only, or all), do not fit.
    #[arg(long)]
    record_only: bool,
    /// Record only the runs whose names are given (comma-separated).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Fit on the runs already recorded, without recording the missing ones.
    #[arg(long)]
    cached_only: bool,
    /// Also hold these fitting runs out of the fit (comma-separated names; cross-validation).
    #[arg(long, value_delimiter = ',')]
    hold_out: Vec<String>,
    /// Ridge λ of the fit.
    #[arg(long, default_value_t = DEFAULT_RIDGE)]
    ridge: f64,
}

/// Records, fits and qualifies.
pub fn calibrate_cmd(args: &CalibrateArgs) -> Result<bool> {
    let mut traces = Vec::new();
    for run in plan().iter().filter(|r| args.only.is_empty() || args.only.contains(&r.name)) {
        let trace = if args.cached_only {
            match cached(&args.data, args.model, run) {
                Some(t) => t,
                None => continue,
            }
        } else {
            let t = record(&args.data, args.model, run, true)?;
            eprintln!("{}: {} decisions, {:.0} s wall", run.name, t.intervals(), t.wall_seconds);
            t
        };
        let mut trace = trace;
        trace.plan.held_out |= args.hold_out.contains(&trace.plan.name);
        traces.push(trace);
    }
    if args.record_only {
        return Ok(true);
    }
    let calibration = fit_and_qualify(args.model, &traces, &default_form(), args.ridge)?;
    println!(
        "fitted on {} runs ({}), held out {} ({})",
        calibration.fitted_on.len(),
        calibration.fitted_on.join(", "),
        calibration.held_out.len(),
        calibration.held_out.join(", ")
    );
    println!("{}", qualification_tables(&calibration.qualification));
    if let Some(out) = &args.out {
        calibration.save(out).with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(calibration.qualification.passed())
}
