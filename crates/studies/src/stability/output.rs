//! The stability map's files: `stability.csv`, `stability.md`, `stability.json` and the charts.

use super::{boundaries, Class, MapKind, PointResult, StabilityConfig, StabilityError};
use peristalsis_core::table::Table;
use peristalsis_coupling::StabilityLimits;
use peristalsis_scenarios::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::{write_atomic, OutputError};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Columns of `stability.csv`.
pub const COLUMNS: [&str; 26] = [
    "map",
    "model",
    "dynamic_viscosity",
    "dt",
    "dt_factor",
    "c0",
    "k",
    "predicted_limit",
    "predicted_binding",
    "cfl",
    "viscous",
    "body_force",
    "spring",
    "contact",
    "flagged_up_front",
    "class",
    "cause",
    "steps_completed",
    "steps_planned",
    "max_density_error",
    "mach",
    "max_speed",
    "min_limit_during_run",
    "outputs_finite",
    "wall_seconds",
    "error",
];

/// `stability.csv`: one row per point ([`COLUMNS`]).
pub fn csv_text(results: &[PointResult]) -> String {
    let e = |x: f64| format!("{x:e}");
    let mut t = Table::new(COLUMNS);
    for r in results {
        let (p, l) = (&r.point, &r.limits);
        t.push([
            p.map.name().to_string(),
            p.model.label.clone(),
            e(p.model.dynamic_viscosity()),
            e(r.time_step),
            p.dt_factor.to_string(),
            p.sound_speed.to_string(),
            p.stiffness.to_string(),
            e(r.binding_limit),
            r.binding.to_string(),
            e(l.cfl),
            e(l.viscous),
            e(l.body_force),
            e(l.springs),
            e(l.contact),
            u8::from(r.flagged_up_front).to_string(),
            r.class.name().to_string(),
            r.cause.to_string(),
            r.steps_completed.to_string(),
            r.steps_planned.to_string(),
            e(r.max_density_error),
            e(r.mach),
            e(r.max_speed),
            e(r.min_limit_during_run),
            u8::from(r.outputs_finite).to_string(),
            format!("{:.3}", r.wall_seconds),
            r.error.clone().unwrap_or_default(),
        ]);
    }
    t.to_csv()
}

/// The boundaries of the map as a plain-text table for a terminal (what `peristalsis study
/// stability` prints): one line per (map, model, y).
pub fn boundaries_text(results: &[PointResult]) -> String {
    let mut s = format!(
        "{:<4} {:<16} {:>8} {:<8} {:>10} {:<10} {:>8} {:>10}  cause\n",
        "map", "model", "c0|k", "binding", "limit [s]", "classes", "runs to", "fails from"
    );
    let fmt = |x: f64| if x.is_nan() { "-".to_string() } else { format!("{x:.2}x") };
    for b in boundaries(results) {
        let _ = writeln!(
            s,
            "{:<4} {:<16} {:>8} {:<8} {:>10.3e} {:<10} {:>8} {:>10}  {}",
            b.map.name(),
            b.model,
            b.y,
            b.binding,
            b.binding_limit,
            b.pattern,
            fmt(b.largest_running),
            fmt(b.smallest_unstable),
            b.causes.join(", ")
        );
    }
    s
}

/// `stability.md`: one table row per (map, model, y).
pub fn summary_markdown(config: &StabilityConfig, results: &[PointResult], wall_seconds: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Stability map\n");
    let _ = writeln!(
        s,
        "Coarse lumen tube ({} particles per ring), wave {} cm/s after {} settling steps with the actuator off, then {} \
         steps with the wave; dt = f × the predicted binding limit, f = {:?}. {} points in {:.1} s wall.\n",
        config.particles_per_ring,
        100.0 * config.wave_speed,
        config.settle_steps,
        config.run_steps,
        config.dt_factors.iter().map(|f| (f * 1000.0).round() / 1000.0).collect::<Vec<_>>(),
        results.len(),
        wall_seconds
    );
    let _ = writeln!(
        s,
        "Classes in dt order: s = stable, i = inaccurate (max |ρ/ρ₀−1| > {}% or Mach > {}), U = unstable (guard tripped). \
         \"Runs to\" is the largest dt factor that ran to the end, \"fails from\" the smallest one the guard stopped.\n",
        100.0 * config.density_tolerance,
        config.mach_tolerance
    );
    let mut table = Table::new(["map", "model", "c₀ or k", "binding limit", "limit [s]", "classes", "runs to", "fails from", "cause"]);
    let fmt = |x: f64| if x.is_nan() { "–".to_string() } else { format!("{x:.2}x") };
    for b in boundaries(results) {
        table.push([
            b.map.name().to_string(),
            b.model.clone(),
            b.y.to_string(),
            b.binding.to_string(),
            format!("{:.2e}", b.binding_limit),
            format!("`{}`", b.pattern),
            fmt(b.largest_running),
            fmt(b.smallest_unstable),
            if b.causes.is_empty() { "–".to_string() } else { b.causes.join(", ") },
        ]);
    }
    s.push_str(&table.to_markdown());
    let bad: Vec<&PointResult> = results.iter().filter(|r| !r.outputs_finite).collect();
    if !bad.is_empty() {
        let _ = writeln!(s, "\n**{} point(s) returned non-finite StepStats before the guard tripped.**", bad.len());
    }
    s
}

/// The charts of one map: a panel per model, x = log10 dt, y = log10 c₀ or k, one point series
/// per class and the predicted limits as curves (the plot module has linear axes only).
pub fn map_charts(config: &StabilityConfig, results: &[PointResult], map: MapKind) -> Vec<Chart> {
    let y_label = match map {
        MapKind::SoundSpeed => "log10 c₀ [m/s]",
        MapKind::Stiffness => "log10 k [N/m]",
    };
    config
        .models
        .iter()
        .filter_map(|model| {
            let rows: Vec<&PointResult> = results.iter().filter(|r| r.point.map == map && r.point.model.label == model.label).collect();
            if rows.is_empty() {
                return None;
            }
            let pts =
                |c: Class| rows.iter().filter(|r| r.class == c).map(|r| (r.time_step.log10(), r.point.y().log10())).collect::<Vec<_>>();
            // One limit value per row of the map (the first point of each y).
            let mut ys: Vec<(f64, StabilityLimits)> = Vec::new();
            for r in &rows {
                if !ys.iter().any(|(y, _)| *y == r.point.y()) {
                    ys.push((r.point.y(), r.limits));
                }
            }
            ys.sort_by(|a, b| a.0.total_cmp(&b.0));
            let curve = |name: &str, f: fn(&StabilityLimits) -> f64| {
                Series::line(name, ys.iter().map(|(y, l)| (f(l).log10(), y.log10())).collect())
            };
            let dts = rows.iter().map(|r| r.time_step.log10());
            let (lo, hi) = dts.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
            // Palette order (plot module): blue, orange, green, red, purple, brown, pink.
            let series = vec![
                curve("CFL limit", |l| l.cfl),
                Series { name: "inaccurate".into(), points: pts(Class::Inaccurate), style: SeriesStyle::Points },
                Series { name: "stable".into(), points: pts(Class::Stable), style: SeriesStyle::Points },
                Series { name: "unstable".into(), points: pts(Class::Unstable), style: SeriesStyle::Points },
                curve("viscous limit", |l| l.viscous),
                curve("spring limit", |l| l.springs),
                curve("contact limit", |l| l.contact),
            ];
            let (ylo, yhi) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (y, _)| (a.min(y.log10()), b.max(y.log10())));
            let ypad = 0.1 * (yhi - ylo).max(1.0);
            Some(Chart {
                title: format!("{} map, {}", map.name(), model.label),
                x_label: "log10 dt [s]".into(),
                y_label: y_label.into(),
                series,
                reference_lines: Vec::new(),
                x_range: Some((lo - 0.4, hi + 0.4)),
                y_range: Some((ylo - ypad, yhi + 2.0 * ypad)),
            })
        })
        .collect()
}

/// Writes `stability.csv`, `stability.json`, `stability.md` and the charts
/// `stability_c0.{png,svg}` and `stability_k.{png,svg}` into `out` (created). Returns the paths.
pub fn write_outputs(
    config: &StabilityConfig,
    results: &[PointResult],
    wall_seconds: f64,
    out: &Path,
) -> Result<Vec<PathBuf>, StabilityError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::Io { path: out.to_path_buf(), op: "create directory", source: e })?;
    let mut paths = Vec::new();
    let csv = out.join("stability.csv");
    write_atomic(&csv, csv_text(results).as_bytes())?;
    paths.push(csv);
    let json = out.join("stability.json");
    write_atomic(&json, serde_json::to_string_pretty(&serde_json::json!({ "config": config, "points": results }))?.as_bytes())?;
    paths.push(json);
    let md = out.join("stability.md");
    write_atomic(&md, summary_markdown(config, results, wall_seconds).as_bytes())?;
    paths.push(md);
    for map in [MapKind::SoundSpeed, MapKind::Stiffness] {
        let charts = map_charts(config, results, map);
        if !charts.is_empty() {
            let columns = charts.len().min(2);
            paths.extend(multi_panel(out.join(format!("stability_{}", map.name())), &charts, columns)?);
        }
    }
    Ok(paths)
}
