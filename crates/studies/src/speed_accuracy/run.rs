//! Running the study: the sweep of every rung and the analytic cases.

use super::{AnalyticPoint, FidelityPoint, FidelityResult, Rung, SpeedAccuracyConfig, SpeedAccuracyError, SpeedAccuracyResults};
use peristalsis_coupling::pumping::{self, Geometry};
use peristalsis_scenarios::execute::{sweep, ExecuteError, SweepPoint};
use peristalsis_scenarios::output::OutputError;
use peristalsis_sph::validation::{run_plate_flow, PlateFlow, PlateViscosity};
use rayon::prelude::*;
use std::path::Path;

fn read_cost(dir: &Path, p: &SweepPoint) -> FidelityPoint {
    let path = dir.join("points").join(format!("mu{:.3e}_v{:.1}cm", p.viscosity, p.wave_speed * 100.0)).join("summary.json");
    let json: serde_json::Value =
        std::fs::read_to_string(path).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or(serde_json::Value::Null);
    let u = |k: &str| json.get(k).and_then(serde_json::Value::as_u64).unwrap_or(0);
    FidelityPoint {
        point: p.clone(),
        particles: u("particles") as usize,
        steps: u("steps"),
        time_step: json.get("time_step").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN),
        leaks_max: u("leaks_max") as usize,
    }
}

/// Runs (or reuses, from `out/<fidelity>/`) one fidelity's sweep. A failed sweep is recorded,
/// not propagated.
pub fn run_fidelity(config: &SpeedAccuracyConfig, fidelity: &Rung, out: &Path, progress: bool) -> FidelityResult {
    let dir = out.join(&fidelity.label);
    let viscosities = fidelity.viscosities.clone().unwrap_or_else(|| config.viscosities.clone());
    match sweep(&fidelity.scenario(config), &config.speeds, &viscosities, &dir, progress) {
        Ok(result) => FidelityResult {
            fidelity: fidelity.clone(),
            points: result.points.iter().map(|p| read_cost(&dir, p)).collect(),
            v_star: result.optimum.iter().filter(|o| o.1.is_finite()).map(|o| (o.0, o.1)).collect(),
            error: None,
        },
        Err(e) => {
            let e: ExecuteError = e;
            FidelityResult { fidelity: fidelity.clone(), points: Vec::new(), v_star: Vec::new(), error: Some(e.to_string()) }
        }
    }
}

/// Runs the analytic cases, in parallel over the resolutions.
pub fn run_analytic(config: &SpeedAccuracyConfig) -> Result<Vec<AnalyticPoint>, SpeedAccuracyError> {
    let jobs: Vec<(&'static str, usize)> = config
        .poiseuille_resolutions
        .iter()
        .map(|&n| ("poiseuille", n))
        .chain(config.pumping_resolutions.iter().map(|&n| ("pumping", n)))
        .collect();
    jobs.par_iter()
        .map(|&(case, n)| {
            let err = |message: String| SpeedAccuracyError::Analytic { case, resolution: n, message };
            if case == "poiseuille" {
                let steady = [peristalsis_sph::validation::STARTUP_TIMES[2]];
                let run =
                    run_plate_flow(PlateFlow::Poiseuille, PlateViscosity::Physical, n, &steady, true).map_err(|e| err(e.to_string()))?;
                Ok(AnalyticPoint {
                    case: case.into(),
                    resolution: n,
                    spacing: 1.0 / n as f64,
                    error: run.profiles.last().map_or(f64::NAN, |p| p.error),
                    particles: run.particles,
                    steps: run.steps,
                    wall_seconds: run.wall_seconds,
                })
            } else {
                let r = pumping::validate(Geometry::Channel, config.pumping_amplitude, Some(n)).map_err(|e| err(e.to_string()))?;
                Ok(AnalyticPoint {
                    case: case.into(),
                    resolution: n,
                    spacing: 1.0 / n as f64,
                    error: r.error,
                    particles: r.particles,
                    steps: r.steps,
                    wall_seconds: r.wall_seconds,
                })
            }
        })
        .collect()
}

/// Runs the whole study into `out` (the sweeps' points are kept there and reused).
pub fn run_study(config: &SpeedAccuracyConfig, out: &Path, progress: bool) -> Result<SpeedAccuracyResults, SpeedAccuracyError> {
    std::fs::create_dir_all(out).map_err(|e| OutputError::Io { path: out.to_path_buf(), op: "create directory", source: e })?;
    let start = std::time::Instant::now();
    let analytic = run_analytic(config)?;
    let analytic_wall_seconds = start.elapsed().as_secs_f64();
    let mut fidelities = Vec::new();
    for f in &config.fidelities {
        let t = std::time::Instant::now();
        let r = run_fidelity(config, f, out, progress);
        if progress {
            eprintln!(
                "{}: {} points, {:.1} s{}",
                f.label,
                r.points.len(),
                t.elapsed().as_secs_f64(),
                r.error.as_deref().map_or(String::new(), |e| format!(" — {e}"))
            );
        }
        fidelities.push(r);
    }
    Ok(SpeedAccuracyResults { fidelities, analytic, analytic_wall_seconds })
}
