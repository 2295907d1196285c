//! The figures of `report.md` that the stages do not draw themselves: Fig. 2a, Fig. 2b–d with
//! v* marked and both models in each panel, and the learning curves. Fig. 4 and 5 are drawn by
//! their stages (`runs.rs`), the policy maps by the trainer; this module lists them all, with
//! the paths `report.md` embeds (relative to the output directory).

use super::{ModelResults, Results, WallModel, VISCOSITIES};
use anyhow::Result;
use peristalsis_rl::{CemTrainer, EntericPolicy};
use peristalsis_scenarios::execute::{read_timeseries, sweep_point_dir};
use peristalsis_scenarios::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use std::path::Path;

/// Wave speed of Fig. 2a, m/s (the paper's: 3 cm/s at the low viscosity).
pub(super) const FIG2A_SPEED: f64 = 0.03;

/// One figure of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The wall model it shows (`None`: both).
    pub model: Option<WallModel>,
    /// What it is, as a reader compares it with the paper ("Fig. 2a …").
    pub caption: String,
    /// Its PNG, relative to the output directory (an SVG lies beside it).
    pub png: String,
}

/// (t, scale · column) of a run's `timeseries.csv` (empty if absent).
pub(super) fn series_of(dir: &Path, column: &str, scale: f64) -> Vec<(f64, f64)> {
    let Ok((cols, rows)) = read_timeseries(dir) else { return Vec::new() };
    let (Some(it), Some(ic)) = (cols.iter().position(|c| c == "t"), cols.iter().position(|c| c == column)) else { return Vec::new() };
    rows.iter().map(|r| (r[it], scale * r[ic])).collect()
}

/// Draws the figures of every model that ran and lists them with the stages' own figures,
/// those that exist, in the order the report shows them.
pub fn write_all(results: &Results, out: &Path) -> Result<Vec<Figure>> {
    let mut figures = Vec::new();
    let rel = |p: &Path| p.strip_prefix(out).unwrap_or(p).display().to_string();
    for m in &results.models {
        let model = m.model;
        let dir = out.join(model.name());
        if m.sweep.is_some() && figure_2a(&dir.join("sweep"), model, &dir.join("sweep").join("figure2a"))? {
            figures.push(Figure {
                model: Some(model),
                caption: format!(
                    "Fig. 2a ({}): v_COM and ε against time, fixed wave {:.0} cm/s, μ = {:.2e} Pa·s",
                    model.title(),
                    100.0 * FIG2A_SPEED,
                    VISCOSITIES[0]
                ),
                png: rel(&dir.join("sweep").join("figure2a.png")),
            });
        }
    }
    if results.models.iter().any(|m| m.sweep.is_some()) {
        let stem = out.join("figure2");
        figure_2bcd(&results.models, &stem)?;
        figures.push(Figure {
            model: None,
            caption: format!(
                "Fig. 2b–d (both models, {}): plateau v_COM and ε against the fixed wave speed, v* marked",
                results
                    .models
                    .iter()
                    .filter_map(|m| m.sweep.as_ref().map(|s| format!("{}: `{}`", m.model.title(), s.preset)))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            png: rel(&stem.with_extension("png")),
        });
    }
    for m in &results.models {
        let model = m.model;
        let dir = out.join(model.name());
        for (path, caption) in [
            (
                dir.join("healthy").join("figure4.png"),
                format!("Fig. 4 ({}, paper scene): adaptive, fixed v* and omniscient: v_COM, ε and v_WAVE against time", model.title()),
            ),
            (
                dir.join("inflamed").join("figure5.png"),
                format!("Fig. 5 ({}): v_WAVE of the ENS policy, inflamed φ = 25, 50, 75 % against healthy", model.title()),
            ),
        ] {
            if path.exists() {
                figures.push(Figure { model: Some(model), caption, png: rel(&path) });
            }
        }
        if let Some(t) = &m.training {
            let stem = dir.join("train").join("learning_curves");
            if learning_curves(&dir.join("train"), t, model, &stem)? {
                figures.push(Figure {
                    model: Some(model),
                    caption: format!("Learning curves ({}, `{}`): mean episode v_COM per CEM iteration", model.title(), t.preset),
                    png: rel(&stem.with_extension("png")),
                });
            }
            for run in &t.runs {
                let path = dir.join("train").join(&run.name).join("policy_map.png");
                if path.exists() {
                    figures.push(Figure {
                        model: Some(model),
                        caption: format!(
                            "Policy map ({}, `{}`): action probabilities against each input over the range training saw",
                            model.title(),
                            run.name
                        ),
                        png: rel(&path),
                    });
                }
            }
        }
    }
    Ok(figures)
}

/// Fig. 2a: v_COM and ε against time of the sweep point at [`FIG2A_SPEED`] and the low
/// viscosity. `false` if the sweep has no such point.
fn figure_2a(sweep_dir: &Path, model: WallModel, stem: &Path) -> Result<bool> {
    let dir = sweep_point_dir(sweep_dir, VISCOSITIES[0], FIG2A_SPEED);
    let (v, e) = (series_of(&dir, "v_com", 100.0), series_of(&dir, "strain", 100.0));
    if v.is_empty() {
        return Ok(false);
    }
    let chart = |y: &str, s: Vec<(f64, f64)>, name: &str| Chart {
        title: format!("{}, {:.0} cm/s, μ = {:.2e} Pa·s", model.title(), 100.0 * FIG2A_SPEED, VISCOSITIES[0]),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series: vec![Series { name: name.into(), points: s, style: SeriesStyle::Line }],
        ..Chart::default()
    };
    multi_panel(stem, &[chart("v_COM [cm/s]", v, "v_COM"), chart("ε [%]", e, "ε")], 2)?;
    Ok(true)
}

/// Fig. 2b–d: one column per viscosity, plateau v_COM (top) and ε (bottom) against v_WAVE,
/// a line per model over its finished points, v* as a dot, points the guard stopped as dots.
fn figure_2bcd(models: &[ModelResults], stem: &Path) -> Result<()> {
    let mut charts = Vec::new();
    for (label, value) in [("v_COM [cm/s]", 0usize), ("ε [%]", 1)] {
        for &mu in &VISCOSITIES {
            let mut series = Vec::new();
            for m in models {
                let Some(sw) = &m.sweep else { continue };
                let pick = |p: &super::SweepPointOut| 100.0 * if value == 0 { p.v_com } else { p.strain };
                let at: Vec<_> = sw.points.iter().filter(|p| p.viscosity == mu).collect();
                let done: Vec<(f64, f64)> = at.iter().filter(|p| p.completed).map(|p| (100.0 * p.wave_speed, pick(p))).collect();
                let stopped: Vec<(f64, f64)> = at.iter().filter(|p| !p.completed).map(|p| (100.0 * p.wave_speed, pick(p))).collect();
                series.push(Series::line(m.model.title(), done));
                if let Some(o) = sw.optimum.iter().find(|o| o.viscosity == mu).filter(|o| o.wave_speed.is_finite()) {
                    let star = at.iter().find(|p| p.wave_speed == o.wave_speed).map(|p| (100.0 * p.wave_speed, pick(p)));
                    series.push(Series::points(format!("v* ({})", m.model.title()), star.into_iter().collect()));
                }
                if !stopped.is_empty() {
                    series.push(Series::points(format!("stopped ({})", m.model.title()), stopped));
                }
            }
            charts.push(Chart {
                title: format!("μ = {mu:.2e} Pa·s"),
                x_label: "v_WAVE [cm/s]".into(),
                y_label: label.into(),
                series,
                ..Chart::default()
            });
        }
    }
    multi_panel(stem, &charts, VISCOSITIES.len())?;
    Ok(())
}

/// The learning curves of a model's training runs (mean episode reward per iteration) in one
/// chart. `false` if no run has a curve.
fn learning_curves(train_dir: &Path, training: &super::TrainingOut, model: WallModel, stem: &Path) -> Result<bool> {
    let mut series = Vec::new();
    for run in &training.runs {
        // The run's checkpoint holds its learning curve (written after every iteration).
        let Ok(trainer) = CemTrainer::<EntericPolicy>::resume(train_dir.join(&run.name).join("checkpoint.json")) else { continue };
        let points = trainer.curve().iter().map(|r| (r.iteration as f64, 100.0 * r.reward_mean)).collect();
        series.push(Series::line(run.name.clone(), points));
    }
    if series.is_empty() {
        return Ok(false);
    }
    let chart = Chart {
        title: format!("{}: cross-entropy training on `{}`", model.title(), training.preset),
        x_label: "iteration".into(),
        y_label: "mean episode v_COM [cm/s]".into(),
        series,
        ..Chart::default()
    };
    multi_panel(stem, &[chart], 1)?;
    Ok(true)
}
