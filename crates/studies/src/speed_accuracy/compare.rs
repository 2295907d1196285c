//! Comparisons of the rungs: errors against a reference, the Pareto front, orders of
//! convergence and the fast-fidelity choice.

use super::{AnalyticPoint, Choice, FidelityResult, Group, SpeedAccuracyConfig, SpeedAccuracyResults};
use peristalsis_scenarios::execute::SweepPoint;
use peristalsis_scenarios::scenario::SceneKind;
use serde::Serialize;

/// Errors of one fidelity against a reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Comparison {
    /// Mean relative error of plateau v_COM (see [`compare`]).
    pub v_com: f64,
    /// Mean absolute error of plateau ε (strain units; see [`compare`]).
    pub strain: f64,
    /// Largest |v* − v*_ref| over the viscosities, m/s.
    pub v_star: f64,
    /// Points compared.
    pub points: usize,
}

/// Compares `a` with `reference` on the (viscosity, speed) points both completed. Per
/// viscosity, the relative error of v_COM is mean|Δv_COM| / mean|v_COM,ref| over the speeds
/// (normalised by the reference's mean magnitude, not pointwise: v_COM nears zero at high
/// viscosity), then averaged over the viscosities. ε is compared absolutely (mean |Δε| over
/// all compared points, strain units: ε changes sign across the sweep, so a relative error
/// is meaningless). v*: the largest |Δv*| over the viscosities both have. NaN where nothing is
/// comparable.
pub fn compare(a: &FidelityResult, reference: &FidelityResult) -> Comparison {
    compare_at(a, reference, None)
}

/// [`compare`] restricted to one viscosity (`Some(μ)`), or over all (`None`).
pub fn compare_at(a: &FidelityResult, reference: &FidelityResult, only: Option<f64>) -> Comparison {
    let mut ev = Vec::new();
    let mut es = Vec::new();
    let mut viscosities: Vec<f64> = a.points.iter().map(|p| p.point.viscosity).filter(|mu| only.is_none_or(|m| m == *mu)).collect();
    viscosities.dedup();
    for &mu in &viscosities {
        let pairs: Vec<(&SweepPoint, &SweepPoint)> = a
            .points
            .iter()
            .filter(|p| p.point.viscosity == mu && p.point.completed)
            .filter_map(|p| {
                reference
                    .points
                    .iter()
                    .find(|r| r.point.viscosity == mu && r.point.wave_speed == p.point.wave_speed && r.point.completed)
                    .map(|r| (&p.point, &r.point))
            })
            .collect();
        if pairs.is_empty() {
            continue;
        }
        let num: f64 = pairs.iter().map(|(p, r)| (p.v_com - r.v_com).abs()).sum();
        let den: f64 = pairs.iter().map(|(_, r)| r.v_com.abs()).sum();
        ev.push(num / den);
        es.extend(pairs.iter().map(|(p, r)| (p.strain - r.strain).abs()));
    }
    let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    let v_star = a
        .v_star
        .iter()
        .filter(|(mu, _)| only.is_none_or(|m| m == *mu))
        .filter_map(|(mu, v)| reference.v_star.iter().find(|(m, _)| m == mu).map(|(_, r)| (v - r).abs()))
        .fold(f64::NAN, f64::max);
    Comparison { v_com: mean(&ev), strain: mean(&es), v_star, points: es.len() }
}

/// Indices of the non-dominated points of (cost, error) pairs, by increasing cost: a point is
/// dominated if another is no more costly and no less accurate, and strictly better in one.
/// Non-finite points are never on the front.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&i| finite(&points[i]))
        .filter(|&i| {
            let (c, e) = points[i];
            !points.iter().any(|q| finite(q) && q.0 <= c && q.1 <= e && (q.0 < c || q.1 < e))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    front
}

/// The observed order of convergence: the least-squares slope of log(error) against
/// log(spacing) over the positive finite pairs (NaN with fewer than two).
pub fn convergence_order(spacing: &[f64], error: &[f64]) -> f64 {
    let xy: Vec<(f64, f64)> = spacing
        .iter()
        .zip(error)
        .filter(|(h, e)| **h > 0.0 && **e > 0.0 && h.is_finite() && e.is_finite())
        .map(|(h, e)| (h.ln(), e.ln()))
        .collect();
    if xy.len() < 2 {
        return f64::NAN;
    }
    let n = xy.len() as f64;
    let mx = xy.iter().map(|p| p.0).sum::<f64>() / n;
    let my = xy.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx == 0.0 {
        f64::NAN
    } else {
        sxy / sxx
    }
}

/// Each fidelity with its comparison against the paper scene and against the finest one
/// (NaN where that reference did not run) and whether it is a ladder fidelity within
/// tolerance of the paper scene: the rows of the CSV and of the report's table.
pub(super) fn fidelity_rows<'a>(
    config: &'a SpeedAccuracyConfig,
    results: &'a SpeedAccuracyResults,
) -> impl Iterator<Item = (&'a FidelityResult, Comparison, Comparison, bool)> + 'a {
    let nan = Comparison { v_com: f64::NAN, strain: f64::NAN, v_star: f64::NAN, points: 0 };
    results.fidelities.iter().map(move |r| {
        let paper = reference_of(config, results, r);
        let finest = if r.fidelity.sealed { paper } else { find(results, &config.finest) };
        let cp = paper.map_or(nan, |p| compare(r, p));
        let cf = finest.map_or(nan, |p| compare(r, p));
        let ok = paper.is_some_and(|p| r.fidelity.group == Group::Ladder && within_tolerance(config, r, p));
        (r, cp, cf, ok)
    })
}

/// The paper fidelity of `r`'s wall model: `paper_sealed` for a sealed rung, else `paper`.
pub(super) fn reference_of<'a>(
    config: &SpeedAccuracyConfig,
    results: &'a SpeedAccuracyResults,
    r: &FidelityResult,
) -> Option<&'a FidelityResult> {
    find(results, if r.fidelity.sealed { &config.paper_sealed } else { &config.paper })
}

pub(super) fn find<'a>(results: &'a SpeedAccuracyResults, label: &str) -> Option<&'a FidelityResult> {
    results.fidelities.iter().find(|r| r.fidelity.label == label)
}

/// Whether a fidelity is within the tolerances of the paper fidelity (all its points ran).
pub fn within_tolerance(config: &SpeedAccuracyConfig, r: &FidelityResult, paper: &FidelityResult) -> bool {
    let c = compare(r, paper);
    r.error.is_none()
        && !r.points.is_empty()
        && r.completed() == r.points.len()
        && c.v_com <= config.tolerance_v_com
        && c.v_star <= config.tolerance_v_star + 1e-12
}

/// The cheapest ladder fidelity (by particle-steps per point) within the tolerances of the
/// paper fidelity on every viscosity.
pub fn choose_fast(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) -> Choice {
    let Some(paper) = find(results, &config.paper) else {
        return Choice { fidelity: None, reason: format!("the paper fidelity `{}` did not run", config.paper) };
    };
    let full = config.viscosities.len() * config.speeds.len();
    let per_run = |r: &FidelityResult| r.planned_particle_steps(config.duration);
    let paper_cost = per_run(paper);
    // Candidates: the ladder rungs cheaper than the paper fidelity (the paper fidelity itself
    // is the fallback, not a "fast" choice; in the quick study it stands in for itself).
    let mut candidates: Vec<&FidelityResult> = results
        .fidelities
        .iter()
        .filter(|r| r.fidelity.group == Group::Ladder && r.points.len() == full)
        .filter(|r| config.paper == config.finest || (r.fidelity.label != config.paper && per_run(r) < paper_cost))
        .collect();
    candidates.sort_by(|a, b| per_run(a).total_cmp(&per_run(b)));
    let mut rejected = Vec::new();
    for r in candidates {
        let c = compare(r, paper);
        if within_tolerance(config, r, paper) {
            let speedup = paper.particle_steps() / r.particle_steps();
            let reason = format!(
                "`{}` is the cheapest fidelity within tolerance of `{}`: v_COM error {:.1}% ≤ {:.0}%, max |Δv*| {:.1} cm/s ≤ {:.1} cm/s, \
                 {:.1}x fewer particle-steps{}",
                r.fidelity.label,
                paper.fidelity.label,
                100.0 * c.v_com,
                100.0 * config.tolerance_v_com,
                100.0 * c.v_star,
                100.0 * config.tolerance_v_star,
                speedup,
                if rejected.is_empty() { String::new() } else { format!(" (cheaper ones rejected: {})", rejected.join("; ")) }
            );
            return Choice { fidelity: Some(r.fidelity.label.clone()), reason };
        }
        rejected.push(format!(
            "{}: v_COM error {:.1}%, |Δv*| {:.1} cm/s, {}/{} points ran",
            r.fidelity.label,
            100.0 * c.v_com,
            100.0 * c.v_star,
            r.completed(),
            r.points.len()
        ));
    }
    Choice {
        fidelity: None,
        reason: format!("no cheaper fidelity within tolerance of `{}`, which stays the default: {}", config.paper, rejected.join("; ")),
    }
}

/// Per viscosity: the cheapest ladder fidelity cheaper than the paper fidelity whose v_COM
/// error at that viscosity is within tolerance, |Δv*| within tolerance, and every point at that
/// viscosity ran; `None` where no cheaper one qualifies.
pub fn choose_per_viscosity(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) -> Vec<(f64, Option<String>)> {
    let Some(paper) = find(results, &config.paper) else {
        return config.viscosities.iter().map(|&mu| (mu, None)).collect();
    };
    let per_run = |r: &FidelityResult| r.planned_particle_steps(config.duration);
    let mut ladder: Vec<&FidelityResult> = results
        .fidelities
        .iter()
        .filter(|r| r.fidelity.group == Group::Ladder && r.fidelity.label != config.paper && per_run(r) < per_run(paper))
        .collect();
    ladder.sort_by(|a, b| per_run(a).total_cmp(&per_run(b)));
    config
        .viscosities
        .iter()
        .map(|&mu| {
            let ok = ladder.iter().find(|r| {
                let c = compare_at(r, paper, Some(mu));
                let at: Vec<_> = r.points.iter().filter(|p| p.point.viscosity == mu).collect();
                at.len() == config.speeds.len()
                    && at.iter().all(|p| p.point.completed)
                    && c.v_com <= config.tolerance_v_com
                    && c.v_star <= config.tolerance_v_star + 1e-12
            });
            (mu, ok.map(|r| r.fidelity.label.clone()))
        })
        .collect()
}

/// The observed order of each analytic case: (case, order).
pub fn analytic_orders(analytic: &[AnalyticPoint]) -> Vec<(String, f64)> {
    let mut cases: Vec<String> = analytic.iter().map(|a| a.case.clone()).collect();
    cases.dedup();
    cases
        .into_iter()
        .map(|c| {
            let (h, e): (Vec<f64>, Vec<f64>) = analytic.iter().filter(|a| a.case == c).map(|a| (a.spacing, a.error)).unzip();
            let order = convergence_order(&h, &e);
            (c, order)
        })
        .collect()
}

/// The order in time of the time-step series of one scene: the error of each run against the
/// smallest time step of that scene's LAMMPS runs (ladder rung included), by v_COM.
pub fn time_order(results: &SpeedAccuracyResults, kind: SceneKind) -> Option<(Vec<(f64, f64)>, f64)> {
    let mut runs: Vec<&FidelityResult> = results
        .fidelities
        .iter()
        .filter(|r| {
            r.fidelity.kind == kind
                && r.fidelity.particles_per_ring.is_none()
                && r.fidelity.group != Group::Model
                && !r.fidelity.sealed
                && !r.points.is_empty()
        })
        .collect();
    if runs.len() < 3 {
        return None;
    }
    runs.sort_by(|a, b| a.time_step().total_cmp(&b.time_step()));
    let reference = runs[0];
    let pairs: Vec<(f64, f64)> = runs[1..].iter().map(|r| (r.time_step(), compare(r, reference).v_com)).collect();
    let (h, e): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
    Some((pairs, convergence_order(&h, &e)))
}
