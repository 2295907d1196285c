//! The runs of stages 3 and 4 and their figures (Fig. 4 and 5).

use super::figures::series_of;
use super::{Plan, RunOut, Scene, WallModel, VISCOSITIES};
use anyhow::{Context, Result};
use peristalsis_enteric_nn::{Network, Pooling};
use peristalsis_scenarios::control::{DECREASE, INCREASE};
use peristalsis_scenarios::execute::{execute, read_timeseries, ExecuteOptions};
use peristalsis_scenarios::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::read_csv;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{Scenario, WaveSpec};
use std::path::{Path, PathBuf};

/// The episode scenario of `model` on `scene` at a viscosity: policy control, greedy; on the
/// evaluation scene with the plan's settling; a policy starts at the plan's initial speed.
pub(super) fn episode_scenario(plan: &Plan, model: WallModel, scene: Scene, viscosity: f64, duration: f64) -> Result<Scenario> {
    let mut s = presets::get(&plan.episode_preset(model, scene)).context("episode preset")?;
    s.liquid.viscosity = viscosity;
    s.duration = duration;
    s.outputs.plots = true;
    if scene == Scene::Evaluation {
        if let Some(settle) = plan.evaluation_settle {
            s.settle = settle;
        }
    }
    if let WaveSpec::Policy { greedy, initial_speed, .. } = &mut s.wave {
        *greedy = true;
        *initial_speed = plan.run_initial_speed;
    }
    Ok(s)
}

/// The policy at `policy` made fit for `scenario`: a mean-pooled (stretch) network trained on
/// a scene with another number of sensors is moved to this scene's count
/// ([`Network::with_sensor_count`]: the same function of the mean stretch) and written to
/// `moved`; any other policy is used as it is.
pub(super) fn transfer_policy(policy: &Path, scenario: &Scenario, moved: &Path) -> Result<PathBuf> {
    let network = Network::load(policy).with_context(|| format!("reading {}", policy.display()))?;
    if network.config().pooling != Pooling::Mean {
        return Ok(policy.to_path_buf());
    }
    let mut strains = Vec::new();
    scenario.build().context("building the evaluation scene")?.receiving_strains(&mut strains);
    if strains.len() == network.config().inputs {
        return Ok(policy.to_path_buf());
    }
    network.with_sensor_count(strains.len())?.save(moved)?;
    Ok(moved.to_path_buf())
}

/// A progress bar over the `n` runs of a stage.
pub(super) fn stage_bar(n: usize, what: &str) -> indicatif::ProgressBar {
    crate::progress::bar(true, n as u64, &format!("{what} [{{bar:40}}] {{pos}}/{{len}} runs  elapsed {{elapsed}}  ETA {{eta}}"))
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
    let opts = ExecuteOptions { policy: spec.policy.map(Path::to_path_buf), progress: false, ..ExecuteOptions::default() };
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
        simulated_seconds: summary.simulated_seconds,
        preset: spec.scenario.name.clone(),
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

pub(super) fn figure4(runs: &[RunOut], dir: &Path, model: WallModel) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &VISCOSITIES {
        for (column, label, scale) in [("v_com", "v_COM [cm/s]", 100.0), ("strain", "ε [%]", 100.0), ("v_wave", "v_WAVE [cm/s]", 100.0)] {
            let series = runs
                .iter()
                .filter(|r| r.viscosity == mu)
                .map(|r| Series {
                    name: r.controller.clone(),
                    points: series_of(Path::new(&r.dir), column, scale),
                    style: SeriesStyle::Line,
                })
                .collect();
            charts.push(Chart {
                title: format!("{}, μ = {mu:.2e} Pa·s", model.title()),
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

pub(super) fn figure5(runs: &[RunOut], dir: &Path, onset: f64, model: WallModel) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        let series = runs
            .iter()
            .filter(|r| r.viscosity == mu)
            .map(|r| Series {
                name: format!("φ = {:.0}%", r.degree),
                points: series_of(Path::new(&r.dir), "v_wave", 100.0),
                style: SeriesStyle::Line,
            })
            .collect();
        charts.push(Chart {
            title: format!("{}, μ = {mu:.2e} Pa·s, inflamed from t = {onset} s", model.title()),
            x_label: "t [s]".into(),
            y_label: "v_WAVE [cm/s]".into(),
            series,
            ..Chart::default()
        });
    }
    multi_panel(dir.join("figure5"), &charts, 2)?;
    Ok(())
}
