//! `peristalsis calibrate`: records the paper-scene runs of a calibration (or reads them
//! from the cache), fits the reduced-order training environment and prints its
//! qualification (library: `peristalsis_studies::calibrate`).

use anyhow::{Context, Result};
use peristalsis_scenarios::calibrated::Calibration;
use peristalsis_studies::calibrate::{
    cached, check_options, cross_validate, default_form, fit_and_qualify, held_out_table, plan, qualification_tables, record, record_on,
    save_trace, transfer_rows, WallModel, DEFAULT_RIDGE,
};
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
    /// Evaluate these trained policies (comma-separated files) greedily on the paper scene and
    /// on the model of the calibration --out (5 s from rest at the three viscosities) and store
    /// the transfer rows in it; nothing is refitted.
    #[arg(long, value_delimiter = ',')]
    transfer: Vec<PathBuf>,
    /// Initial wave speed of the transfer episodes, m/s.
    #[arg(long, default_value_t = 0.0)]
    transfer_initial_speed: f64,
    /// Record the runs named by --only with this training scenario (file or preset) into
    /// `<data>/<scenario>/` instead (e.g. `training-fast`, the 2D channel: the deliberately
    /// wrong environment of the qualification test); nothing is fitted.
    #[arg(long)]
    record_scenario: Option<String>,
    /// Only cross-validate: leave each fitting run out in turn, fit on the others and print
    /// how the model does on it (the held-out runs are not used); nothing is written.
    #[arg(long)]
    cross_validate: bool,
    /// Ridge λ of the fit.
    #[arg(long, default_value_t = DEFAULT_RIDGE)]
    ridge: f64,
    /// The model form to fit (a JSON file of the form's fields, as a calibration file holds
    /// them under `model.form`) instead of the default one.
    #[arg(long)]
    form: Option<PathBuf>,
}

/// Records, fits and qualifies.
pub fn calibrate_cmd(args: &CalibrateArgs) -> Result<bool> {
    check_options(args.ridge, args.transfer_initial_speed)?;
    if !args.transfer.is_empty() {
        let out = args.out.as_ref().context("--transfer needs --out: the calibration file to check and update")?;
        let mut calibration = Calibration::load(out, Some(args.model.name()))?;
        for policy in &args.transfer {
            let rows = transfer_rows(&calibration, policy, 5.0, args.transfer_initial_speed)?;
            let tag = format!("{} (from {} cm/s)", policy.display(), 100.0 * args.transfer_initial_speed);
            calibration.qualification.transfer.retain(|r| r.policy != tag);
            calibration.qualification.transfer.extend(rows);
        }
        println!("{}", qualification_tables(&calibration.qualification));
        calibration.save(out)?;
        println!("wrote {}", out.display());
        return Ok(calibration.qualification.passed());
    }
    if let Some(scenario) = &args.record_scenario {
        for run in plan().iter().filter(|r| args.only.contains(&r.name)) {
            let trace = record_on(scenario, run, true)?;
            let path = args.data.join(scenario).join(format!("{}.json", run.name));
            std::fs::create_dir_all(args.data.join(scenario))?;
            save_trace(&path, &trace)?;
            eprintln!("{}: {} decisions, {:.0} s wall -> {}", run.name, trace.intervals(), trace.wall_seconds, path.display());
        }
        return Ok(true);
    }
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
    let form = match &args.form {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("reading --form {}", path.display()))?;
            serde_json::from_str(&text).with_context(|| format!("--form {}: not a model form", path.display()))?
        }
        None => default_form(),
    };
    if args.cross_validate {
        let rows = cross_validate(&traces, &form, args.ridge)?;
        println!("leave-one-run-out over the {} fitting runs (ridge {:e})\n\n{}", rows.len(), args.ridge, held_out_table(&rows));
        let mut strain: Vec<f64> = rows.iter().map(|r| r.strain_rms_pp).collect();
        strain.sort_by(f64::total_cmp);
        let mean = strain.iter().sum::<f64>() / strain.len().max(1) as f64;
        let passed = rows.iter().filter(|r| r.velocity_rms <= r.velocity_tolerance).count();
        println!(
            "ε RMS [pp]: mean {mean:.2}, median {:.2}, max {:.2}; v_COM within tolerance on {passed} of {}",
            strain.get(strain.len() / 2).copied().unwrap_or(f64::NAN),
            strain.last().copied().unwrap_or(f64::NAN),
            rows.len()
        );
        return Ok(true);
    }
    let mut calibration = fit_and_qualify(args.model, &traces, &form, args.ridge)?;
    if let Some(out) = &args.out {
        // A refit of the same model keeps the transfer rows measured for it.
        if let Ok(previous) = Calibration::load(out, Some(args.model.name())) {
            if previous.model == calibration.model {
                calibration.qualification.transfer = previous.qualification.transfer;
            }
        }
    }
    println!(
        "fitted on {} runs ({}), held out {} ({})",
        calibration.fitted_on.len(),
        calibration.fitted_on.join(", "),
        calibration.held_out.len(),
        calibration.held_out.join(", ")
    );
    println!("{}", qualification_tables(&calibration.qualification));
    // The cost of a decision of the model (no network): 100,000 decisions at a wandering speed.
    let speeds: Vec<f64> = (0..100_000).map(|k| 0.05 + 0.04 * (k as f64 * 0.01).sin()).collect();
    let started = std::time::Instant::now();
    let (_, w) = calibration.model.simulate(COST_VISCOSITY, &speeds);
    let per = started.elapsed().as_secs_f64() / speeds.len() as f64;
    println!("model: {:.2} µs per decision (100,000 decisions; checksum {:.3e})", 1e6 * per, w.iter().sum::<f64>());
    if let Some(out) = &args.out {
        calibration.save(out).with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(calibration.qualification.passed())
}

/// The viscosity of the cost measurement: the paper's intermediate one, Pa·s.
const COST_VISCOSITY: f64 = 7.85e-2;
