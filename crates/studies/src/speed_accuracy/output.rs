//! The study's files: the CSV tables, the charts and [`write_outputs`].

use super::compare::{fidelity_rows, reference_of};
use super::{
    analytic_orders, choose_fast, choose_per_viscosity, compare, model_view, pareto_front, summary_markdown, AnalyticPoint,
    SpeedAccuracyConfig, SpeedAccuracyError, SpeedAccuracyResults, ANALYTIC_COLUMNS, FIDELITY_COLUMNS, POINT_COLUMNS,
};
use peristalsis_core::table::Table;
use peristalsis_scenarios::output::plot::{line_chart, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::{write_atomic, OutputError};
use std::path::{Path, PathBuf};

/// `speed_accuracy.csv`: one row per fidelity ([`FIDELITY_COLUMNS`]).
pub fn fidelity_csv(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) -> String {
    let mut t = Table::new(FIDELITY_COLUMNS);
    for (r, cp, cf, ok) in fidelity_rows(config, results) {
        let f = &r.fidelity;
        t.push([
            f.label.clone(),
            f.group.name().to_string(),
            f.kind.name().to_string(),
            f.particles_per_ring.unwrap_or(f.kind.default_particles_per_ring()).to_string(),
            f.model_name().to_string(),
            format!("{:e}", r.time_step()),
            r.points.len().to_string(),
            r.completed().to_string(),
            r.particles().to_string(),
            format!("{:e}", r.particle_steps()),
            format!("{:e}", r.planned_particle_steps(config.duration)),
            format!("{:.3}", r.wall_seconds()),
            format!("{:e}", cp.v_com),
            format!("{:e}", cp.strain),
            format!("{:e}", cp.v_star),
            format!("{:e}", cf.v_com),
            format!("{:e}", cf.strain),
            format!("{:e}", cf.v_star),
            u8::from(ok).to_string(),
            r.error.clone().unwrap_or_default(),
        ]);
    }
    t.to_csv()
}

/// `points.csv`: one row per fidelity and point ([`POINT_COLUMNS`]).
pub fn points_csv(results: &SpeedAccuracyResults) -> String {
    let mut t = Table::new(POINT_COLUMNS);
    for r in &results.fidelities {
        for p in &r.points {
            t.push([
                r.fidelity.label.clone(),
                format!("{:e}", p.point.viscosity),
                format!("{:e}", p.point.wave_speed),
                format!("{:e}", p.point.v_com),
                format!("{:e}", p.point.strain),
                u8::from(p.point.completed).to_string(),
                p.particles.to_string(),
                p.steps.to_string(),
                format!("{:e}", p.time_step),
                format!("{:.3}", p.point.wall_seconds),
                p.leaks_max.to_string(),
            ]);
        }
    }
    t.to_csv()
}

/// `analytic.csv` ([`ANALYTIC_COLUMNS`]).
pub fn analytic_csv(analytic: &[AnalyticPoint]) -> String {
    let orders = analytic_orders(analytic);
    let mut t = Table::new(ANALYTIC_COLUMNS);
    for a in analytic {
        let order = orders.iter().find(|(c, _)| *c == a.case).map_or(f64::NAN, |o| o.1);
        t.push([
            a.case.clone(),
            a.resolution.to_string(),
            format!("{:e}", a.spacing),
            format!("{:e}", a.error),
            a.particles.to_string(),
            a.steps.to_string(),
            format!("{:e}", a.particles as f64 * a.steps as f64),
            format!("{:.3}", a.wall_seconds),
            format!("{order:.3}"),
        ]);
    }
    t.to_csv()
}

fn log_chart(title: &str, x_label: &str, y_label: &str, studies: Vec<(String, Vec<(f64, f64)>)>) -> Chart {
    let all: Vec<(f64, f64)> = studies.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    let front: Vec<(f64, f64)> = pareto_front(&all).into_iter().map(|i| all[i]).collect();
    let lg = |pts: &[(f64, f64)]| pts.iter().map(|(c, e)| (c.log10(), e.log10())).collect::<Vec<_>>();
    let mut series: Vec<Series> =
        studies.iter().map(|(name, pts)| Series { name: name.clone(), points: lg(pts), style: SeriesStyle::Points }).collect();
    series.push(Series::line("Pareto front", lg(&front)));
    // Padded ranges (the points would sit on the frame otherwise); extra room on top for the legend.
    let logs: Vec<(f64, f64)> = lg(&all).into_iter().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    let range = |f: fn(&(f64, f64)) -> f64| logs.iter().map(f).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let (x_range, y_range) = if logs.is_empty() {
        (None, None)
    } else {
        let ((x0, x1), (y0, y1)) = (range(|p| p.0), range(|p| p.1));
        let (px, py) = (0.1 * (x1 - x0).max(1.0), 0.1 * (y1 - y0).max(1.0));
        (Some((x0 - px, x1 + px)), Some((y0 - py, y1 + 3.0 * py)))
    };
    Chart { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series, reference_lines: Vec::new(), x_range, y_range }
}

/// The reproduction chart: the mean relative v_COM error against the paper fidelity vs the
/// planned particle-steps per run, one series per fidelity (the paper fidelity itself, error 0,
/// is left out), and the Pareto front.
pub fn reproduction_chart(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) -> Chart {
    let studies = results
        .fidelities
        .iter()
        .filter(|r| r.fidelity.label != config.paper && r.fidelity.label != config.paper_sealed)
        .filter_map(|r| {
            reference_of(config, results, r)
                .map(|p| (r.fidelity.label.clone(), vec![(r.planned_particle_steps(config.duration), compare(r, p).v_com)]))
        })
        .collect();
    log_chart(
        &format!("reproduction: v_COM error vs `{}` (sealed rungs: vs `{}`) against cost", config.paper, config.paper_sealed),
        "log10 particle-steps per run",
        "log10 mean relative error of plateau v_COM",
        studies,
    )
}

/// The analytic chart: error against particle-steps, one series per case.
pub fn analytic_chart(analytic: &[AnalyticPoint]) -> Chart {
    let mut cases: Vec<String> = analytic.iter().map(|a| a.case.clone()).collect();
    cases.dedup();
    let studies = cases
        .into_iter()
        .map(|c| {
            let pts = analytic.iter().filter(|a| a.case == c).map(|a| (a.particles as f64 * a.steps as f64, a.error)).collect();
            (c, pts)
        })
        .collect();
    log_chart("analytic cases: error against cost", "log10 particle-steps", "log10 relative error vs analytic", studies)
}

/// Writes `speed_accuracy.csv`, `points.csv`, `analytic.csv`, `speed_accuracy.json`,
/// `speed_accuracy.md` and the charts `speed_accuracy.{png,svg}` and `analytic.{png,svg}` into
/// `out`. Returns the paths.
pub fn write_outputs(
    config: &SpeedAccuracyConfig,
    results: &SpeedAccuracyResults,
    wall_seconds: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, SpeedAccuracyError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::Io { path: out.to_path_buf(), op: "create directory", source: e })?;
    let mut paths = Vec::new();
    for (name, text) in [
        ("speed_accuracy.csv", fidelity_csv(config, results)),
        ("points.csv", points_csv(results)),
        ("analytic.csv", analytic_csv(&results.analytic)),
        ("speed_accuracy.md", summary_markdown(config, results, wall_seconds)),
    ] {
        let p = out.join(name);
        write_atomic(&p, text.as_bytes())?;
        paths.push(p);
    }
    let json = out.join("speed_accuracy.json");
    let mut doc = serde_json::json!({ "config": config, "results": results });
    for (sealed, suffix) in [(false, ""), (true, "_sealed")] {
        if let Some((c, r)) = model_view(config, results, sealed) {
            doc[format!("choice{suffix}")] = serde_json::to_value(choose_fast(&c, &r))?;
            doc[format!("choice_per_viscosity{suffix}")] = serde_json::to_value(choose_per_viscosity(&c, &r))?;
        }
    }
    write_atomic(&json, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    paths.push(json);
    paths.extend(line_chart(out.join("speed_accuracy"), &reproduction_chart(config, results))?);
    paths.extend(line_chart(out.join("analytic"), &analytic_chart(&results.analytic))?);
    Ok(paths)
}
