//! What accuracy each fidelity buys for its cost: the speed–accuracy study (issue 7).
//!
//! Two parts:
//!
//! * **Reproduction observables.** The fixed-wave sweep ([`sweep`]) at a few wave speeds and the
//!   paper's three viscosities (LAMMPS-compatible), for every fidelity of the ladder:
//!   `channel-2d`, `coarse-3d` (12 per ring, lumen only), `lumen-3d` (25, lumen only),
//!   `paper-3d` (25, bath), a finer lumen-only tube, the paper fidelity at a smaller time step,
//!   the coarse tube at several time steps, and the physical (Morris) viscosity model. Each
//!   fidelity is compared with the paper fidelity and with the finest run ([`compare`]): plateau
//!   v_COM (relative error), ε (absolute, it changes sign) and v* (argmax of v_COM over the
//!   speeds), over the points both runs completed. Cost = wall seconds, particles and
//!   particle-steps, read from each point's `summary.json`; fidelities are ranked by the
//!   planned particle-steps per run ([`FidelityResult::planned_particle_steps`]).
//! * **Analytic cases.** Poiseuille flow between plates ([`run_plate_flow`], Morris viscosity,
//!   steady state) and prescribed-wall peristaltic pumping in the channel ([`pumping::validate`])
//!   at several resolutions: error against the analytic value, cost, and the observed order of
//!   convergence in space ([`convergence_order`], the log-log slope of error against spacing).
//!
//! The default fast fidelity is chosen from the data ([`choose_fast`]): the cheapest fidelity
//! cheaper than the paper fidelity whose plateau v_COM stays within
//! [`SpeedAccuracyConfig::tolerance_v_com`] of it (mean relative error), whose v* lies within
//! [`SpeedAccuracyConfig::tolerance_v_star`] of it at every viscosity, and whose every point ran
//! (no guard trip); [`choose_per_viscosity`] applies the same test one viscosity at a time.
//! Results of the full study: `docs/speed-accuracy.md`.
//!
//! Points already in the output directory are reused (per point, by [`sweep`]).

use crate::execute::{sweep, ExecuteError, SweepPoint};
use crate::output::plot::{line_chart, Chart, Series, SeriesStyle};
use crate::output::{write_atomic, OutputError};
use crate::scenario::{LiquidModel, Scenario, SceneKind, TimeStep};
use peristalsis_coupling::pumping::{self, Geometry};
use peristalsis_sph::validation::{run_plate_flow, PlateFlow, PlateViscosity};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Columns of `speed_accuracy.csv` (one row per fidelity).
pub const FIDELITY_COLUMNS: [&str; 20] = [
    "fidelity",
    "group",
    "kind",
    "particles_per_ring",
    "model",
    "time_step",
    "points",
    "completed",
    "particles",
    "particle_steps",
    "particle_steps_per_run",
    "wall_seconds",
    "err_v_com_vs_paper",
    "abs_err_strain_vs_paper",
    "dv_star_vs_paper",
    "err_v_com_vs_finest",
    "abs_err_strain_vs_finest",
    "dv_star_vs_finest",
    "within_tolerance",
    "error",
];

/// Columns of `points.csv` (one row per fidelity and sweep point).
pub const POINT_COLUMNS: [&str; 11] =
    ["fidelity", "viscosity", "v_wave", "v_com", "strain", "completed", "particles", "steps", "time_step", "wall_seconds", "leaks_max"];

/// Columns of `analytic.csv` (one row per analytic case and resolution).
pub const ANALYTIC_COLUMNS: [&str; 9] =
    ["case", "resolution", "spacing", "error", "particles", "steps", "particle_steps", "wall_seconds", "order"];

/// Which part of the ladder a fidelity belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Group {
    /// Spatial resolution and geometry (LAMMPS-compatible, the default time step).
    Ladder,
    /// The same scene at another time step.
    TimeStep,
    /// The physical (Morris) viscosity model.
    Model,
}

impl Group {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Group::Ladder => "ladder",
            Group::TimeStep => "time-step",
            Group::Model => "model",
        }
    }
}

/// One fidelity of the study: a scene, a resolution, a time step and a viscosity model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fidelity {
    /// Label (the sub-directory of its sweep).
    pub label: String,
    /// Where it belongs.
    pub group: Group,
    /// The scene.
    pub kind: SceneKind,
    /// Particles per ring (`None`: the kind's default).
    pub particles_per_ring: Option<usize>,
    /// Time step.
    #[serde(skip)]
    pub time_step: TimeStep,
    /// Viscosity model.
    #[serde(skip)]
    pub model: LiquidModel,
    /// Viscosities to run (`None`: all of the study's).
    pub viscosities: Option<Vec<f64>>,
}

impl Fidelity {
    /// A LAMMPS-compatible fidelity of the ladder with the auto time step.
    pub fn ladder(label: &str, kind: SceneKind, particles_per_ring: Option<usize>) -> Self {
        Self {
            label: label.into(),
            group: Group::Ladder,
            kind,
            particles_per_ring,
            time_step: TimeStep::Auto,
            model: LiquidModel::LammpsCompatible,
            viscosities: None,
        }
    }

    /// The same scene at a fixed time step dt (s), on `viscosities` only (`None`: all).
    pub fn with_time_step(kind: SceneKind, dt: f64, viscosities: Option<Vec<f64>>) -> Self {
        Self {
            label: format!("{}-dt{dt:.1e}", kind.name()),
            group: Group::TimeStep,
            time_step: TimeStep::Fixed(dt),
            viscosities,
            ..Self::ladder("", kind, None)
        }
    }

    /// The physical viscosity model on `kind` (auto time step, c₀ from the Mach and density rules).
    pub fn physical(kind: SceneKind) -> Self {
        Self {
            label: format!("{}-physical", kind.name()),
            group: Group::Model,
            model: LiquidModel::Physical,
            ..Self::ladder("", kind, None)
        }
    }

    /// Name of the viscosity model.
    pub fn model_name(&self) -> &'static str {
        match self.model {
            LiquidModel::LammpsCompatible => "lammps-compatible",
            LiquidModel::Physical => "physical",
        }
    }

    /// The sweep base scenario of this fidelity.
    pub fn scenario(&self, config: &SpeedAccuracyConfig) -> Scenario {
        let mut s = Scenario::builder()
            .name(format!("speed-accuracy-{}", self.label))
            .scene(self.kind)
            .viscosity(config.viscosities[0])
            .liquid_model(self.model)
            .fixed_wave(config.speeds[0])
            .duration(config.duration)
            .settle(config.settle)
            .time_step(self.time_step)
            .build()
            .expect("the study's scenarios are valid");
        s.scene.particles_per_ring = self.particles_per_ring;
        s
    }
}

/// What the study runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedAccuracyConfig {
    /// Fixed wave speeds, m/s.
    pub speeds: Vec<f64>,
    /// Viscosities, Pa·s.
    pub viscosities: Vec<f64>,
    /// Simulated seconds after settling (the plateau is the second half).
    pub duration: f64,
    /// Settling, s.
    pub settle: f64,
    /// The fidelities, cheapest ladder rung first.
    pub fidelities: Vec<Fidelity>,
    /// Label of the paper fidelity (the target of the fast-fidelity choice).
    pub paper: String,
    /// Label of the finest run (the reference of the "vs finest" errors).
    pub finest: String,
    /// Largest mean relative error of plateau v_COM against the paper fidelity for the fast
    /// fidelity. Default 0.25.
    pub tolerance_v_com: f64,
    /// Largest |Δv*| against the paper fidelity at any viscosity, m/s. Default one speed step.
    pub tolerance_v_star: f64,
    /// Poiseuille: particles across the gap.
    pub poiseuille_resolutions: Vec<usize>,
    /// Peristaltic pumping (channel): spacings per half-width.
    pub pumping_resolutions: Vec<usize>,
    /// Pumping amplitude ratio φ.
    pub pumping_amplitude: f64,
}

/// The paper's three viscosities, Pa·s.
pub const PAPER_VISCOSITIES: [f64; 3] = [7.85e-3, 7.85e-2, 7.85e-1];

impl SpeedAccuracyConfig {
    /// The (reduced) full study: 3, 5, 7 cm/s × the three viscosities, 2 s after 0.5 s
    /// settling, on the ladder `channel-2d`, `coarse-3d`, `lumen-3d`, `paper-3d`, `lumen-3d-32`
    /// (auto time step: 2e-3 s, or 0.9 × the binding limit where smaller); the paper scene at
    /// dt = 1e-3 and 5e-4 s (low viscosity only: 2x and 4x the paper's cost per point); the
    /// coarse tube at dt = 1e-3, 5e-4, 2.5e-4 s; the physical viscosity on the coarse and the
    /// lumen tube. The paper fidelity is `paper-3d`, the finest run `lumen-3d-32`. Measured:
    /// 96 runs and 7 analytic cases in 546 s on 2 cores.
    pub fn full() -> Self {
        let low = Some(vec![PAPER_VISCOSITIES[0]]);
        Self {
            speeds: vec![0.03, 0.05, 0.07],
            viscosities: PAPER_VISCOSITIES.to_vec(),
            duration: 2.0,
            settle: 0.5,
            fidelities: vec![
                Fidelity::ladder("channel-2d", SceneKind::Channel2d, None),
                Fidelity::ladder("coarse-3d", SceneKind::Coarse3d, None),
                Fidelity::ladder("lumen-3d", SceneKind::Lumen3d, None),
                Fidelity::ladder("paper-3d", SceneKind::Paper3d, None),
                Fidelity::ladder("lumen-3d-32", SceneKind::Lumen3d, Some(32)),
                Fidelity::with_time_step(SceneKind::Paper3d, 1e-3, low.clone()),
                Fidelity::with_time_step(SceneKind::Paper3d, 5e-4, low),
                Fidelity::with_time_step(SceneKind::Coarse3d, 1e-3, None),
                Fidelity::with_time_step(SceneKind::Coarse3d, 5e-4, None),
                Fidelity::with_time_step(SceneKind::Coarse3d, 2.5e-4, None),
                Fidelity::physical(SceneKind::Coarse3d),
                Fidelity::physical(SceneKind::Lumen3d),
            ],
            paper: "paper-3d".into(),
            finest: "lumen-3d-32".into(),
            tolerance_v_com: 0.25,
            tolerance_v_star: 0.02,
            poiseuille_resolutions: vec![10, 20, 30, 40],
            pumping_resolutions: vec![8, 12, 16],
            pumping_amplitude: 0.4,
        }
    }

    /// A tiny version for CI (≤ 60 s on 2 cores): the channel and the coarse tube, 2 speeds,
    /// 1 viscosity, 1 s runs, Poiseuille at 2 resolutions, no pumping. The coarse tube stands
    /// in for the paper fidelity and the finest run.
    pub fn quick() -> Self {
        Self {
            speeds: vec![0.03, 0.05],
            viscosities: vec![PAPER_VISCOSITIES[1]],
            duration: 1.0,
            settle: 0.2,
            fidelities: vec![
                Fidelity::ladder("channel-2d", SceneKind::Channel2d, None),
                Fidelity::ladder("coarse-3d", SceneKind::Coarse3d, None),
            ],
            paper: "coarse-3d".into(),
            finest: "coarse-3d".into(),
            tolerance_v_com: 0.25,
            tolerance_v_star: 0.02,
            poiseuille_resolutions: vec![10, 20],
            pumping_resolutions: Vec::new(),
            pumping_amplitude: 0.4,
        }
    }
}

/// One sweep point of one fidelity, with its cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FidelityPoint {
    /// The sweep's point.
    pub point: SweepPoint,
    /// Liquid + membrane particles.
    pub particles: usize,
    /// Steps after settling.
    pub steps: u64,
    /// Time step, s.
    pub time_step: f64,
    /// Most luminal particles outside the wall at any row.
    pub leaks_max: usize,
}

/// What one fidelity measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FidelityResult {
    /// The fidelity.
    pub fidelity: Fidelity,
    /// Its points (empty if the sweep failed).
    pub points: Vec<FidelityPoint>,
    /// (viscosity, v*) over the completed points.
    pub v_star: Vec<(f64, f64)>,
    /// The sweep's error, if it failed.
    pub error: Option<String>,
}

impl FidelityResult {
    /// Points run.
    pub fn completed(&self) -> usize {
        self.points.iter().filter(|p| p.point.completed).count()
    }
    /// Wall seconds over the points (settling included).
    pub fn wall_seconds(&self) -> f64 {
        self.points.iter().map(|p| p.point.wall_seconds).sum()
    }
    /// Particle-steps over the points (particles × steps after settling).
    pub fn particle_steps(&self) -> f64 {
        self.points.iter().map(|p| p.particles as f64 * p.steps as f64).sum()
    }
    /// Particles of one run (the largest over the points).
    pub fn particles(&self) -> usize {
        self.points.iter().map(|p| p.particles).max().unwrap_or(0)
    }
    /// Cost of one full run: particles × duration / dt (the planned steps after settling; a
    /// run the guard stopped early costs less, so the planned count compares fidelities).
    pub fn planned_particle_steps(&self, duration: f64) -> f64 {
        self.particles() as f64 * (duration / self.time_step()).round()
    }
    /// Time step of the runs (the smallest over the points), s.
    pub fn time_step(&self) -> f64 {
        self.points.iter().map(|p| p.time_step).fold(f64::NAN, f64::min)
    }
}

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

/// One analytic case at one resolution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalyticPoint {
    /// `poiseuille` or `pumping`.
    pub case: String,
    /// Particles across the gap (Poiseuille) or spacings per half-width (pumping).
    pub resolution: usize,
    /// Spacing, in units of the gap (Poiseuille) or the half-width (pumping).
    pub spacing: f64,
    /// Relative error against the analytic value.
    pub error: f64,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: usize,
    /// Wall seconds.
    pub wall_seconds: f64,
}

/// Everything the study measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedAccuracyResults {
    /// Per fidelity.
    pub fidelities: Vec<FidelityResult>,
    /// The analytic cases.
    pub analytic: Vec<AnalyticPoint>,
    /// Wall seconds of the analytic part.
    pub analytic_wall_seconds: f64,
}

/// Why the study could not run.
#[derive(Debug, thiserror::Error)]
pub enum SpeedAccuracyError {
    /// An analytic case failed.
    #[error("{case} at resolution {resolution}: {message}")]
    Analytic {
        /// The case.
        case: &'static str,
        /// Its resolution.
        resolution: usize,
        /// Why.
        message: String,
    },
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// JSON serialisation.
    #[error("serialising: {0}")]
    Json(#[from] serde_json::Error),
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

fn read_cost(dir: &Path, p: &SweepPoint) -> FidelityPoint {
    let path = dir.join("points").join(format!("mu{:.3e}_v{:.1}cm", p.viscosity, p.wave_speed * 100.0)).join("summary.json");
    let json: serde_json::Value =
        std::fs::read_to_string(path).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or(serde_json::Value::Null);
    let u = |k: &str| json.get(k).and_then(serde_json::Value::as_u64).unwrap_or(0);
    FidelityPoint {
        point: *p,
        particles: u("particles") as usize,
        steps: u("steps"),
        time_step: json.get("time_step").and_then(serde_json::Value::as_f64).unwrap_or(f64::NAN),
        leaks_max: u("leaks_max") as usize,
    }
}

/// Runs (or reuses, from `out/<fidelity>/`) one fidelity's sweep. A failed sweep is recorded,
/// not propagated.
pub fn run_fidelity(config: &SpeedAccuracyConfig, fidelity: &Fidelity, out: &Path, progress: bool) -> FidelityResult {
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

/// The fast-fidelity choice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Choice {
    /// The chosen fidelity's label (`None`: none within tolerance).
    pub fidelity: Option<String>,
    /// Why, in words.
    pub reason: String,
}

/// Each fidelity with its comparison against the paper scene and against the finest one
/// (NaN where that reference did not run) and whether it is a ladder fidelity within
/// tolerance of the paper scene: the rows of the CSV and of the report's table.
fn fidelity_rows<'a>(
    config: &'a SpeedAccuracyConfig,
    results: &'a SpeedAccuracyResults,
) -> impl Iterator<Item = (&'a FidelityResult, Comparison, Comparison, bool)> + 'a {
    let paper = find(results, &config.paper);
    let finest = find(results, &config.finest);
    let nan = Comparison { v_com: f64::NAN, strain: f64::NAN, v_star: f64::NAN, points: 0 };
    results.fidelities.iter().map(move |r| {
        let cp = paper.map_or(nan, |p| compare(r, p));
        let cf = finest.map_or(nan, |p| compare(r, p));
        let ok = paper.is_some_and(|p| r.fidelity.group == Group::Ladder && within_tolerance(config, r, p));
        (r, cp, cf, ok)
    })
}

fn find<'a>(results: &'a SpeedAccuracyResults, label: &str) -> Option<&'a FidelityResult> {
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

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `speed_accuracy.csv`: one row per fidelity ([`FIDELITY_COLUMNS`]).
pub fn fidelity_csv(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults) -> String {
    let mut s = FIDELITY_COLUMNS.join(",");
    s.push('\n');
    for (r, cp, cf, ok) in fidelity_rows(config, results) {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:e},{},{},{},{:e},{:e},{:.3},{:e},{:e},{:e},{:e},{:e},{:e},{},{}",
            r.fidelity.label,
            r.fidelity.group.name(),
            r.fidelity.kind.name(),
            r.fidelity.particles_per_ring.unwrap_or(r.fidelity.kind.default_particles_per_ring()),
            r.fidelity.model_name(),
            r.time_step(),
            r.points.len(),
            r.completed(),
            r.particles(),
            r.particle_steps(),
            r.planned_particle_steps(config.duration),
            r.wall_seconds(),
            cp.v_com,
            cp.strain,
            cp.v_star,
            cf.v_com,
            cf.strain,
            cf.v_star,
            u8::from(ok),
            csv_field(r.error.as_deref().unwrap_or("")),
        );
    }
    s
}

/// `points.csv`: one row per fidelity and point ([`POINT_COLUMNS`]).
pub fn points_csv(results: &SpeedAccuracyResults) -> String {
    let mut s = POINT_COLUMNS.join(",");
    s.push('\n');
    for r in &results.fidelities {
        for p in &r.points {
            let _ = writeln!(
                s,
                "{},{:e},{:e},{:e},{:e},{},{},{},{:e},{:.3},{}",
                r.fidelity.label,
                p.point.viscosity,
                p.point.wave_speed,
                p.point.v_com,
                p.point.strain,
                u8::from(p.point.completed),
                p.particles,
                p.steps,
                p.time_step,
                p.point.wall_seconds,
                p.leaks_max
            );
        }
    }
    s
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

/// `analytic.csv` ([`ANALYTIC_COLUMNS`]).
pub fn analytic_csv(analytic: &[AnalyticPoint]) -> String {
    let orders = analytic_orders(analytic);
    let mut s = ANALYTIC_COLUMNS.join(",");
    s.push('\n');
    for a in analytic {
        let order = orders.iter().find(|(c, _)| *c == a.case).map_or(f64::NAN, |o| o.1);
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{},{},{:e},{:.3},{:.3}",
            a.case,
            a.resolution,
            a.spacing,
            a.error,
            a.particles,
            a.steps,
            a.particles as f64 * a.steps as f64,
            a.wall_seconds,
            order
        );
    }
    s
}

/// The order in time of the time-step series of one scene: the error of each run against the
/// smallest time step of that scene's LAMMPS runs (ladder rung included), by v_COM.
pub fn time_order(results: &SpeedAccuracyResults, kind: SceneKind) -> Option<(Vec<(f64, f64)>, f64)> {
    let mut runs: Vec<&FidelityResult> = results
        .fidelities
        .iter()
        .filter(|r| {
            r.fidelity.kind == kind && r.fidelity.particles_per_ring.is_none() && r.fidelity.group != Group::Model && !r.points.is_empty()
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
    let paper = find(results, &config.paper);
    let studies = results
        .fidelities
        .iter()
        .filter(|r| r.fidelity.label != config.paper)
        .filter_map(|r| paper.map(|p| (r.fidelity.label.clone(), vec![(r.planned_particle_steps(config.duration), compare(r, p).v_com)])))
        .collect();
    log_chart(
        &format!("reproduction: v_COM error vs `{}` against cost", config.paper),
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

fn fmt_pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "–".into()
    }
}

fn fmt_pp(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} pp", 100.0 * x)
    } else {
        "–".into()
    }
}

fn fmt_cm(x: f64) -> String {
    if x.is_finite() {
        format!("{:.0}", 100.0 * x)
    } else {
        "–".into()
    }
}

/// `speed_accuracy.md`: the fidelity table, v* per fidelity, bath vs lumen, the viscosity
/// models, the analytic cases and the choice.
pub fn summary_markdown(config: &SpeedAccuracyConfig, results: &SpeedAccuracyResults, wall_seconds: f64) -> String {
    let mut s = String::new();
    let choice = choose_fast(config, results);
    let _ = writeln!(s, "# Speed and accuracy\n");
    let _ = writeln!(
        s,
        "Fixed waves at {:?} cm/s × μ = {:?} Pa·s (LAMMPS-compatible unless noted), {} s after {} s settling; plateau = the \
         second half. Errors, over the points both runs completed (a run the guard stopped is excluded): relative error of \
         plateau v_COM (per viscosity mean|Δ|/mean|ref| over the speeds, then averaged), mean |Δε| in percentage points (ε \
         changes sign, so absolute), and the largest |Δv*|, against the paper fidelity `{}` and the finest run `{}`. Cost per run: particles \
         and planned particle-steps (particles × duration/dt); wall = all points, settling included. {:.0} s wall in all.\n",
        config.speeds.iter().map(|v| (v * 1e4).round() / 100.0).collect::<Vec<_>>(),
        config.viscosities,
        config.duration,
        config.settle,
        config.paper,
        config.finest,
        wall_seconds
    );
    let _ = writeln!(
        s,
        "| fidelity | group | particles | dt [s] | points ran | particle-steps / run (planned) | wall [s] | v_COM err vs paper | |Δε| vs paper [pp] | |Δv*| vs paper [cm/s] | v_COM err vs finest | |Δε| vs finest [pp] | |Δv*| vs finest [cm/s] | within tol. |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (r, cp, cf, ok) in fidelity_rows(config, results) {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {:.1e} | {}/{} | {:.2e} | {:.0} | {} | {} | {} | {} | {} | {} | {} |",
            r.fidelity.label,
            r.fidelity.group.name(),
            r.particles(),
            r.time_step(),
            r.completed(),
            r.points.len(),
            r.planned_particle_steps(config.duration),
            r.wall_seconds(),
            fmt_pct(cp.v_com),
            fmt_pp(cp.strain),
            fmt_cm(cp.v_star),
            fmt_pct(cf.v_com),
            fmt_pp(cf.strain),
            fmt_cm(cf.v_star),
            if r.fidelity.group != Group::Ladder {
                "–"
            } else if ok {
                "yes"
            } else {
                "no"
            }
        );
        if let Some(e) = &r.error {
            let _ = writeln!(s, "\n`{}` failed: {e}\n", r.fidelity.label);
        }
    }
    let _ = writeln!(
        s,
        "\n**Fast fidelity.** Tolerance: mean v_COM error ≤ {:.0}% of the paper fidelity and |Δv*| ≤ {:.0} cm/s (one speed step) at \
         every viscosity, every point run. Choice: **{}**. {}.\n",
        100.0 * config.tolerance_v_com,
        100.0 * config.tolerance_v_star,
        choice.fidelity.as_deref().unwrap_or("none"),
        choice.reason
    );

    if let Some(paper) = find(results, &config.paper) {
        let _ = writeln!(s, "## Per viscosity, against `{}`\n", paper.fidelity.label);
        let _ = write!(s, "| fidelity |");
        for mu in &config.viscosities {
            let _ = write!(s, " μ = {mu:.2e}: v_COM err, |Δε|, |Δv*| [cm/s], ran |");
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "|---|{}", "---|".repeat(config.viscosities.len()));
        for r in &results.fidelities {
            let _ = write!(s, "| `{}` |", r.fidelity.label);
            for &mu in &config.viscosities {
                let at: Vec<_> = r.points.iter().filter(|p| p.point.viscosity == mu).collect();
                if at.is_empty() {
                    let _ = write!(s, " – |");
                    continue;
                }
                let c = compare_at(r, paper, Some(mu));
                let ran = at.iter().filter(|p| p.point.completed).count();
                let _ = write!(s, " {}, {}, {}, {}/{} |", fmt_pct(c.v_com), fmt_pp(c.strain), fmt_cm(c.v_star), ran, at.len());
            }
            let _ = writeln!(s);
        }
        let per = choose_per_viscosity(config, results);
        let _ = writeln!(
            s,
            "\nCheapest fidelity within tolerance per viscosity (same tolerance, on that viscosity's points): {}.\n",
            per.iter()
                .map(|(mu, f)| format!("μ = {mu:.2e}: {}", f.as_deref().map_or("none".to_string(), |f| format!("`{f}`"))))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    let _ = writeln!(s, "## v* and plateau values [cm/s, %]\n");
    let _ = write!(s, "| fidelity |");
    for mu in &config.viscosities {
        let _ = write!(s, " v* μ={mu:.2e} |");
    }
    for mu in &config.viscosities {
        for v in &config.speeds {
            let _ = write!(s, " v_COM, ε at μ={mu:.1e}, {:.0} cm/s |", 100.0 * v);
        }
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|---|{}", "---|".repeat(config.viscosities.len() * (1 + config.speeds.len())));
    for r in &results.fidelities {
        let _ = write!(s, "| `{}` |", r.fidelity.label);
        for mu in &config.viscosities {
            let v = r.v_star.iter().find(|(m, _)| m == mu).map_or(f64::NAN, |x| x.1);
            let _ = write!(s, " {} |", fmt_cm(v));
        }
        for mu in &config.viscosities {
            for v in &config.speeds {
                match r.points.iter().find(|p| p.point.viscosity == *mu && p.point.wave_speed == *v) {
                    Some(p) => {
                        let _ = write!(
                            s,
                            " {:.2}, {:.1}{} |",
                            100.0 * p.point.v_com,
                            100.0 * p.point.strain,
                            if p.point.completed { "" } else { " (stopped)" }
                        );
                    }
                    None => {
                        let _ = write!(s, " – |");
                    }
                }
            }
        }
        let _ = writeln!(s);
    }

    if let (Some(bath), Some(lumen)) = (find(results, "paper-3d"), find(results, "lumen-3d")) {
        let c = compare(lumen, bath);
        let _ = writeln!(
            s,
            "\n**Bath vs lumen only** (`lumen-3d` against `paper-3d`, same resolution and dt): v_COM differs by {} on average, ε by {}, \
             max |Δv*| = {} cm/s; the lumen-only tube costs {:.1}x fewer particle-steps.",
            fmt_pct(c.v_com),
            fmt_pp(c.strain),
            fmt_cm(c.v_star),
            bath.particle_steps() / lumen.particle_steps()
        );
    }
    for phys in results.fidelities.iter().filter(|r| r.fidelity.group == Group::Model) {
        if let Some(lammps) = results.fidelities.iter().find(|r| {
            r.fidelity.group == Group::Ladder
                && r.fidelity.kind == phys.fidelity.kind
                && r.fidelity.particles_per_ring == phys.fidelity.particles_per_ring
        }) {
            let c = compare(phys, lammps);
            let _ = writeln!(
                s,
                "\n**Viscosity models** (`{}` against `{}`): {}/{} points ran; v_COM differs by {}, ε by {}; v* per viscosity \
                 physical {:?} vs LAMMPS-compatible {:?} cm/s; dt {:.2e} vs {:.2e} s; wall {:.0} vs {:.0} s.",
                phys.fidelity.label,
                lammps.fidelity.label,
                phys.completed(),
                phys.points.len(),
                fmt_pct(c.v_com),
                fmt_pp(c.strain),
                phys.v_star.iter().map(|x| (100.0 * x.1).round()).collect::<Vec<_>>(),
                lammps.v_star.iter().map(|x| (100.0 * x.1).round()).collect::<Vec<_>>(),
                phys.time_step(),
                lammps.time_step(),
                phys.wall_seconds(),
                lammps.wall_seconds()
            );
        }
    }
    for ts in results.fidelities.iter().filter(|r| r.fidelity.group == Group::TimeStep) {
        if let Some(base) = results.fidelities.iter().find(|r| {
            r.fidelity.group == Group::Ladder
                && r.fidelity.kind == ts.fidelity.kind
                && r.fidelity.particles_per_ring == ts.fidelity.particles_per_ring
        }) {
            let c = compare(base, ts);
            let _ = writeln!(
                s,
                "\n**Time step** `{}` (dt {:.1e} s) against `{}` (dt {:.1e} s), {} common points: v_COM differs by {}, ε by {}, max |Δv*| {} cm/s; \
                 {}/{} points ran at the smaller dt, {}/{} at the larger.",
                ts.fidelity.label,
                ts.time_step(),
                base.fidelity.label,
                base.time_step(),
                c.points,
                fmt_pct(c.v_com),
                fmt_pp(c.strain),
                fmt_cm(c.v_star),
                ts.completed(),
                ts.points.len(),
                base.completed(),
                base.points.len()
            );
        }
    }
    for kind in [SceneKind::Coarse3d, SceneKind::Paper3d] {
        if let Some((pairs, order)) = time_order(results, kind) {
            let _ = writeln!(
                s,
                "\n**Time step, {}**: v_COM error against the smallest dt: {}; observed order in time {:.2}.",
                kind.name(),
                pairs.iter().map(|(dt, e)| format!("dt {dt:.1e} s: {}", fmt_pct(*e))).collect::<Vec<_>>().join(", "),
                order
            );
        }
    }

    let _ = writeln!(s, "\n## Analytic cases ({:.0} s wall)\n", results.analytic_wall_seconds);
    let _ = writeln!(s, "| case | resolution | error | particles | steps | particle-steps | wall [s] |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for a in &results.analytic {
        let _ = writeln!(
            s,
            "| {} | {} | {:.3e} | {} | {} | {:.2e} | {:.2} |",
            a.case,
            a.resolution,
            a.error,
            a.particles,
            a.steps,
            a.particles as f64 * a.steps as f64,
            a.wall_seconds
        );
    }
    for (case, order) in analytic_orders(&results.analytic) {
        let _ = writeln!(s, "\nObserved order in space, {case}: {order:.2} (log-log slope of error against spacing).");
    }
    let _ = writeln!(
        s,
        "\nOrder in time of the analytic cases: not measured — `run_plate_flow` and `pumping::validate` choose their own time step \
         (0.9 × the binding limit); the time-step series above (reproduction runs) stands in for it."
    );
    s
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
    let choice = choose_fast(config, results);
    write_atomic(
        &json,
        serde_json::to_string_pretty(&serde_json::json!({ "config": config, "results": results, "choice": choice, "choice_per_viscosity": choose_per_viscosity(config, results) }))?.as_bytes(),
    )?;
    paths.push(json);
    paths.extend(line_chart(out.join("speed_accuracy"), &reproduction_chart(config, results))?);
    paths.extend(line_chart(out.join("analytic"), &analytic_chart(&results.analytic))?);
    Ok(paths)
}
