//! The runs of stages 3 and 4 and their figures (Fig. 4 and 5).

use super::{Plan, RunOut, VISCOSITIES};
use anyhow::{Context, Result};
use peristalsis_scenarios::control::{DECREASE, INCREASE};
use peristalsis_scenarios::execute::{execute, read_timeseries, ExecuteOptions};
use peristalsis_scenarios::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::read_csv;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{Scenario, WaveSpec};
use std::path::{Path, PathBuf};

/// The episode scenario of this fidelity at a viscosity: policy control, greedy.
pub(super) fn episode_scenario(plan: &Plan, viscosity: f64, duration: f64) -> Result<Scenario> {
    let mut s = presets::get(&format!("training{}", plan.suffix())).context("training preset")?;
    s.liquid.viscosity = viscosity;
    s.duration = duration;
    s.outputs.plots = true;
    if let WaveSpec::Policy { greedy, .. } = &mut s.wave {
        *greedy = true;
    }
    Ok(s)
}

/// One run of stage 3 or 4.
pub(super) struct RunSpec<'a> {
    /// The scenario (its name becomes the label).
    pub scenario: Scenario,
    /// Output directory.
    pub dir: PathBuf,
    /// The policy steering it (`None`: the scenario's own wave).
    pub policy: Option<&'a Path>,
    /// Its label.
    pub label: String,
    /// `adaptive`, `fixed-vstar` or `omniscient`.
    pub controller: &'static str,
    /// Pa·s.
    pub viscosity: f64,
    /// Inflammation degree φ, %.
    pub degree: f64,
    /// Onset of the inflammation, s (infinite for a healthy run).
    pub onset: f64,
}

/// Runs one scenario and measures what the report needs.
pub(super) fn run_one(spec: &RunSpec<'_>) -> Result<RunOut> {
    let (dir, label, onset) = (spec.dir.as_path(), spec.label.as_str(), spec.onset);
    let mut s = spec.scenario.clone();
    s.name = label.into();
    let opts = ExecuteOptions { policy: spec.policy.map(Path::to_path_buf), progress: true, ..ExecuteOptions::default() };
    let summary = execute(&s, dir, &opts).with_context(|| format!("run {label}"))?;
    let (cols, rows) = read_timeseries(dir)?;
    let col = |name: &str| cols.iter().position(|c| c == name);
    let (it, iv, ie) = (col("t").unwrap_or(0), col("v_wave").unwrap_or(1), col("strain").unwrap_or(7));
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[it] >= onset).collect();
    let mean_after = if after.is_empty() { f64::NAN } else { after.iter().map(|r| r[iv]).sum::<f64>() / after.len() as f64 };
    let below = rows.iter().filter(|r| r[ie] < 0.06).count() as f64 / rows.len().max(1) as f64;
    let threshold = decision_threshold(dir, &rows, it, ie);
    Ok(RunOut {
        label: label.into(),
        controller: spec.controller.into(),
        viscosity: spec.viscosity,
        degree: spec.degree,
        dir: dir.display().to_string(),
        v_com: summary.plateau.v_com,
        v_com_relative: summary.plateau.v_com_relative,
        strain: summary.plateau.strain,
        mean_wave_speed: summary.mean_wave_speed,
        mean_wave_after_onset: mean_after,
        fraction_strain_below_6pct: below,
        threshold,
        error: summary.error,
    })
}

/// The stretch at which the policy switches from speeding up to slowing down: the midpoint
/// of the mean ε at "increase" decisions and at "decrease" decisions (NaN if one is absent).
fn decision_threshold(dir: &Path, rows: &[Vec<f64>], it: usize, ie: usize) -> f64 {
    let Ok((_, decisions)) = read_csv(dir.join("decisions.csv")) else { return f64::NAN };
    let strain_at = |t: f64| rows.iter().min_by(|a, b| (a[it] - t).abs().total_cmp(&(b[it] - t).abs())).map_or(f64::NAN, |r| r[ie]);
    let mean = |action: usize| {
        let v: Vec<f64> = decisions.iter().filter(|d| d[1] as usize == action).map(|d| strain_at(d[0])).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    0.5 * (mean(INCREASE) + mean(DECREASE))
}

fn series_of(dir: &str, column: &str, scale: f64) -> Vec<(f64, f64)> {
    let Ok((cols, rows)) = read_timeseries(Path::new(dir)) else { return Vec::new() };
    let (Some(it), Some(ic)) = (cols.iter().position(|c| c == "t"), cols.iter().position(|c| c == column)) else { return Vec::new() };
    rows.iter().map(|r| (r[it], scale * r[ic])).collect()
}

pub(super) fn figure4(runs: &[RunOut], dir: &Path) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &VISCOSITIES {
        for (column, label, scale) in [("v_com", "v_COM [cm/s]", 100.0), ("strain", "ε [%]", 100.0), ("v_wave", "v_WAVE [cm/s]", 100.0)] {
            let series = runs
                .iter()
                .filter(|r| r.viscosity == mu)
                .map(|r| Series { name: r.controller.clone(), points: series_of(&r.dir, column, scale), style: SeriesStyle::Line })
                .collect();
            charts.push(Chart {
                title: format!("μ = {mu:.2e} Pa·s"),
                x_label: "t [s]".into(),
                y_label: label.into(),
                series,
                ..Chart::default()
            });
        }
    }
    multi_panel(dir.join("figure4"), &charts, 3)?;
    Ok(())
}

pub(super) fn figure5(runs: &[RunOut], dir: &Path, onset: f64) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        let series = runs
            .iter()
            .filter(|r| r.viscosity == mu)
            .map(|r| Series {
                name: format!("φ = {:.0}%", r.degree), points: series_of(&r.dir, "v_wave", 100.0), style: SeriesStyle::Line
            })
            .collect();
        charts.push(Chart {
            title: format!("μ = {mu:.2e} Pa·s, inflamed from t = {onset} s"),
            x_label: "t [s]".into(),
            y_label: "v_WAVE [cm/s]".into(),
            series,
            ..Chart::default()
        });
    }
    multi_panel(dir.join("figure5"), &charts, 2)?;
    Ok(())
}
