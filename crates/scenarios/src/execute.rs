//! From a [`Scenario`] to a finished run, and the fixed-wave sweep (paper Fig. 2).

use crate::control::WaveControl;
use crate::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use crate::output::{read_csv, write_atomic, OutputError, TimeSeriesWriter};
use crate::run::{run, RunError, RunSpec, RunSummary};
use crate::scenario::{Scenario, ScenarioError, WaveSpec};
use peristalsis_core::paper;
use peristalsis_enteric_nn::{Network, NnError};
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why a scenario run failed before or while writing outputs.
#[derive(Debug, thiserror::Error)]
pub enum ExecuteError {
    /// The scenario is invalid or its world could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The policy file could not be used.
    #[error("policy {path}: {source}")]
    Policy {
        /// The file.
        path: PathBuf,
        /// Why.
        source: NnError,
    },
    /// A policy scenario without a policy file.
    #[error("scenario `{0}` uses wave.control = \"policy\" but names no policy file (set wave.policy or pass --policy)")]
    NoPolicy(String),
    /// Writing outputs failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// Writing sweep outputs failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A sweep point failed.
    #[error("sweep point μ = {viscosity} Pa·s, v_WAVE = {speed} m/s: {source}")]
    Point {
        /// Viscosity, Pa·s.
        viscosity: f64,
        /// Wave speed, m/s.
        speed: f64,
        /// Why.
        source: Box<ExecuteError>,
    },
    /// JSON serialisation.
    #[error("serialising: {0}")]
    Json(#[from] serde_json::Error),
}

/// The wave control of a scenario ([`WaveSpec::controller`]; `policy` overrides the
/// scenario's policy file).
pub fn wave_control(scenario: &Scenario, policy: Option<&Path>) -> Result<WaveControl, ExecuteError> {
    let load = |file: Option<&Path>| {
        let path = policy.or(file).map(Path::to_path_buf).ok_or_else(|| ExecuteError::NoPolicy(scenario.name.clone()))?;
        Network::load(&path).map_err(|source| ExecuteError::Policy { path, source })
    };
    scenario.wave.controller(load, scenario.inflammation.as_ref(), scenario.seed)
}

/// Options of a scenario run.
#[derive(Debug, Clone, Default)]
pub struct ExecuteOptions {
    /// Override of the scenario's duration, s.
    pub duration: Option<f64>,
    /// Override of the policy file.
    pub policy: Option<PathBuf>,
    /// Override of the snapshot interval (steps; 0 = none).
    pub snapshots: Option<u64>,
    /// Show a progress bar.
    pub progress: bool,
}

/// Runs a scenario into `out`: builds the world, sets up the wave control and writes every
/// output of [`crate::run`]. The scenario as run is written to `out/scenario.toml` too.
pub fn execute(scenario: &Scenario, out: &Path, options: &ExecuteOptions) -> Result<RunSummary, ExecuteError> {
    let mut scenario = scenario.clone();
    if let Some(d) = options.duration {
        scenario.duration = d;
    }
    if let Some(s) = options.snapshots {
        scenario.outputs.snapshots = s;
    }
    scenario.validate()?;
    let sim = with_build_progress(options.progress, &scenario, || scenario.build())?;
    let control = wave_control(&scenario, options.policy.as_deref())?;
    std::fs::create_dir_all(out).map_err(|source| RunError::Directory { path: out.to_path_buf(), source })?;
    write_atomic(out.join("scenario.toml"), scenario.to_toml_string()?.as_bytes())?;
    let spec = RunSpec {
        simulation: sim,
        control,
        duration: scenario.duration,
        settle: scenario.settle,
        every: scenario.outputs.every,
        snapshots: scenario.outputs.snapshots,
        plots: scenario.outputs.plots,
        count_crossings: scenario.sealed.is_some() || scenario.outputs.count_crossings,
        scenario: serde_json::to_value(&scenario)?,
        progress: options.progress,
        plateau_window: scenario.outputs.plateau,
    };
    Ok(run(spec, out)?)
}

/// Runs `build` under a spinner on stderr when `show`: a build can take seconds (a sealed
/// tube searches its occlusion depth, docs/sealed-wall.md §2), and the run's
/// own bar starts after it.
fn with_build_progress<T>(show: bool, scenario: &Scenario, build: impl FnOnce() -> T) -> T {
    let searches = scenario.scene.kind.liquid().is_some()
        && scenario.sealed.as_ref().is_some_and(|o| o.bounded_occlusion && o.occlusion_fraction.is_none());
    let what = if searches { "building the world (the sealed tube's occlusion depth: the statics search)" } else { "building the world" };
    with_spinner(show, what, build)
}

/// Runs `work` under a spinner on stderr saying `what` when `show`, then leaves the line
/// with its wall time: for a step that may take over a second before any bar can move (a
/// world's build, its settling).
pub fn with_spinner<T>(show: bool, what: &str, work: impl FnOnce() -> T) -> T {
    if !show {
        return work();
    }
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message(what.to_string());
    spinner.enable_steady_tick(STEADY_TICK);
    let start = std::time::Instant::now();
    let done = work();
    spinner.finish_with_message(format!("{what}: {:.1} s", start.elapsed().as_secs_f64()));
    done
}

/// How often a progress bar redraws by itself, so that its elapsed time moves while a long
/// item (a sweep point, a training iteration) runs.
pub const STEADY_TICK: std::time::Duration = std::time::Duration::from_millis(200);

/// One point of the fixed-wave sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Viscosity, Pa·s.
    pub viscosity: f64,
    /// Wave speed, m/s.
    pub wave_speed: f64,
    /// Plateau v_COM, m/s.
    pub v_com: f64,
    /// Plateau v_COM relative to the wall, m/s.
    pub v_com_relative: f64,
    /// Plateau ε against R.
    pub strain: f64,
    /// Plateau ε against the settled radius.
    pub strain_settled: f64,
    /// Whether the point ran to its end (no guard trip).
    pub completed: bool,
    /// Largest leaked fraction of the luminal liquid during the run.
    pub leaked_fraction_max: f64,
    /// Liquid particles that crossed the wall during the run (NaN: not measured, the paper's
    /// wall without `outputs.count_crossings`; docs/sealed-wall.md §1).
    pub crossings: f64,
    /// Wall seconds of the point.
    pub wall_seconds: f64,
    /// Why the guard stopped it, if it did (`None` for a point that ran to its end).
    pub error: Option<String>,
    /// Simulated seconds it ran after settling (its stop time if it stopped).
    pub simulated_seconds: f64,
}

/// The sweep's result: every point and v* per viscosity.
#[derive(Debug, Clone, Serialize)]
pub struct SweepResult {
    /// Every point, ordered by viscosity then speed.
    pub points: Vec<SweepPoint>,
    /// (viscosity, v*, v_COM at v*): the wave speed of the largest plateau v_COM.
    pub optimum: Vec<(f64, f64, f64)>,
}

/// The paper's sweep axes (Fig. 2): 1–10 cm/s × the three viscosities ([`paper::VISCOSITIES`]).
pub fn paper_axes() -> (Vec<f64>, Vec<f64>) {
    ((1..=10).map(|k| k as f64 * 0.01).collect(), paper::VISCOSITIES.to_vec())
}

/// Runs (or reuses) every point of a fixed-wave sweep based on `base`: a point whose
/// `summary.json` exists under `out/points/` is read back, not recomputed. Points run in
/// parallel over the cores.
pub fn sweep(base: &Scenario, speeds: &[f64], viscosities: &[f64], out: &Path, progress: bool) -> Result<SweepResult, ExecuteError> {
    let jobs: Vec<(f64, f64)> = viscosities.iter().flat_map(|&mu| speeds.iter().map(move |&v| (mu, v))).collect();
    let bar = if progress { indicatif::ProgressBar::new(jobs.len() as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("sweep [{bar:40}] {pos}/{len} points  elapsed {elapsed}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    if progress {
        bar.enable_steady_tick(STEADY_TICK);
    }
    let points: Vec<Result<SweepPoint, ExecuteError>> = jobs
        .par_iter()
        .map(|&(mu, v)| {
            let dir = sweep_point_dir(out, mu, v);
            let summary_path = dir.join("summary.json");
            let result = if let Some(p) = read_point(&summary_path, mu, v) {
                Ok(p)
            } else {
                let mut s = base.clone();
                s.name = format!("{}-mu{mu:.3e}-v{:.1}", base.name, v * 100.0);
                s.liquid.viscosity = mu;
                s.wave = WaveSpec::Fixed { speed: v };
                s.outputs.plots = false;
                execute(&s, &dir, &ExecuteOptions::default()).map(|summary| SweepPoint {
                    viscosity: mu,
                    wave_speed: v,
                    v_com: summary.plateau.v_com,
                    v_com_relative: summary.plateau.v_com_relative,
                    strain: summary.plateau.strain,
                    strain_settled: summary.plateau.strain_settled,
                    completed: summary.error.is_none(),
                    leaked_fraction_max: summary.leaked_fraction_max,
                    crossings: summary.crossings_total.map_or(f64::NAN, |c| c as f64),
                    wall_seconds: summary.wall_seconds,
                    error: summary.error.clone(),
                    simulated_seconds: summary.simulated_seconds,
                })
            };
            bar.inc(1);
            result.map_err(|e| ExecuteError::Point { viscosity: mu, speed: v, source: Box::new(e) })
        })
        .collect();
    bar.finish_and_clear();
    let points: Vec<SweepPoint> = points.into_iter().collect::<Result<_, _>>()?;
    let optimum = viscosities
        .iter()
        .map(|&mu| {
            points
                .iter()
                .filter(|p| p.viscosity == mu && p.completed)
                .max_by(|a, b| a.v_com.total_cmp(&b.v_com))
                .map_or((mu, f64::NAN, f64::NAN), |p| (mu, p.wave_speed, p.v_com))
        })
        .collect();
    let result = SweepResult { points, optimum };
    write_sweep(&result, viscosities, out)?;
    Ok(result)
}

fn read_point(path: &Path, mu: f64, v: f64) -> Option<SweepPoint> {
    let text = std::fs::read_to_string(path).ok()?;
    let json: serde_json::Value = serde_json::from_str(&text).ok()?;
    let plateau = json.get("plateau")?;
    let f = |k: &str| plateau.get(k).and_then(serde_json::Value::as_f64);
    Some(SweepPoint {
        viscosity: mu,
        wave_speed: v,
        v_com: f("v_com")?,
        v_com_relative: f("v_com_relative")?,
        strain: f("strain")?,
        strain_settled: f("strain_settled")?,
        completed: json.get("error").is_none_or(serde_json::Value::is_null),
        leaked_fraction_max: json.get("leaked_fraction_max").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN),
        crossings: json.get("crossings_total").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN),
        wall_seconds: json.get("wall_seconds").and_then(serde_json::Value::as_f64).unwrap_or(0.0),
        error: json.get("error").and_then(serde_json::Value::as_str).map(String::from),
        simulated_seconds: json.get("simulated_seconds").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN),
    })
}

fn write_sweep(result: &SweepResult, viscosities: &[f64], out: &Path) -> Result<(), ExecuteError> {
    let mut csv = TimeSeriesWriter::create(
        out.join("sweep.csv"),
        &[
            "viscosity",
            "v_wave",
            "v_com",
            "v_com_relative",
            "strain",
            "strain_settled",
            "completed",
            "leaked_fraction_max",
            "crossings",
            "wall_seconds",
        ],
    )?;
    for p in &result.points {
        csv.push_row(&[
            p.viscosity,
            p.wave_speed,
            p.v_com,
            p.v_com_relative,
            p.strain,
            p.strain_settled,
            f64::from(u8::from(p.completed)),
            p.leaked_fraction_max,
            p.crossings,
            p.wall_seconds,
        ])?;
    }
    csv.finish()?;
    write_atomic(out.join("sweep.json"), serde_json::to_string_pretty(result)?.as_bytes())?;
    // Laid out like the paper's Fig. 2b–d: one column per viscosity, v_COM (top row) and ε
    // (bottom row) against v_WAVE (separate panels: their scales differ by 10–100x).
    let panel = |mu: f64, f: fn(&SweepPoint) -> f64, name: &str, unit: &str| {
        let points = result.points.iter().filter(|p| p.viscosity == mu).map(|p| (100.0 * p.wave_speed, f(p))).collect::<Vec<_>>();
        Chart {
            title: format!("μ = {mu:.2e} Pa·s"),
            x_label: "v_WAVE [cm/s]".into(),
            y_label: format!("{name} [{unit}]"),
            series: vec![Series { name: name.into(), points, style: SeriesStyle::Line }],
            ..Chart::default()
        }
    };
    let mut charts: Vec<Chart> = viscosities.iter().map(|&mu| panel(mu, |p| 100.0 * p.v_com, "v_COM", "cm/s")).collect();
    charts.extend(viscosities.iter().map(|&mu| panel(mu, |p| 100.0 * p.strain, "ε", "%")));
    let columns = viscosities.len().max(1);
    multi_panel(out.join("sweep"), &charts, columns)?;
    Ok(())
}

/// The folder of one sweep point under a sweep's output directory (`points/mu…_v…cm`).
pub fn sweep_point_dir(out: &Path, viscosity: f64, speed: f64) -> std::path::PathBuf {
    out.join("points").join(format!("mu{viscosity:.3e}_v{:.1}cm", speed * 100.0))
}

/// Reads `timeseries.csv` of a run directory (for reports and tests).
pub fn read_timeseries(dir: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), OutputError> {
    read_csv(dir.join("timeseries.csv"))
}
