//! What accuracy each fidelity buys for its cost: the speed–accuracy study.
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

mod compare;
mod output;
mod run;
mod summary;

pub use compare::*;
pub use output::*;
pub use run::*;
pub use summary::summary_markdown;

use peristalsis_scenarios::execute::SweepPoint;
use peristalsis_scenarios::output::OutputError;
use peristalsis_scenarios::scenario::{LiquidModel, Scenario, SceneKind, SealOptions, TimeStep};
use serde::Serialize;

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

/// One rung of the fidelity ladder: a scene, a resolution, a time step and a viscosity model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rung {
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
    /// The sealed wall (`[sealed]` with its defaults, docs/sealed-wall.md) instead of the
    /// paper's. Sealed rungs are compared with the sealed paper fidelity
    /// ([`SpeedAccuracyConfig::paper_sealed`]), never with the paper's wall.
    pub sealed: bool,
}

impl Rung {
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
            sealed: false,
        }
    }

    /// The ladder rung `kind` with the sealed wall, labelled `<kind>-sealed` (auto time step:
    /// at most the wall's 1e-3 s).
    pub fn sealed(kind: SceneKind) -> Self {
        Self { sealed: true, ..Self::ladder(&format!("{}-sealed", kind.name()), kind, None) }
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
        self.model.name()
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
            .sealed(self.sealed.then(SealOptions::default))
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
    pub fidelities: Vec<Rung>,
    /// Label of the paper fidelity (the target of the fast-fidelity choice).
    pub paper: String,
    /// Label of the finest run (the reference of the "vs finest" errors).
    pub finest: String,
    /// Label of the sealed paper fidelity: the reference of the sealed rungs (both "vs paper"
    /// and "vs finest") and the target of their fast-fidelity choice ([`model_view`]). Empty:
    /// no sealed rungs.
    pub paper_sealed: String,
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
pub const PAPER_VISCOSITIES: [f64; 3] = peristalsis_core::paper::VISCOSITIES;

impl SpeedAccuracyConfig {
    /// The (reduced) full study: 3, 5, 7 cm/s × the three viscosities, 2 s after 0.5 s
    /// settling, on the ladder `channel-2d`, `coarse-3d`, `lumen-3d`, `paper-3d`, `lumen-3d-32`
    /// (auto time step: 2e-3 s, or 0.9 × the binding limit where smaller); the paper scene at
    /// dt = 1e-3 and 5e-4 s (low viscosity only: 2x and 4x the paper's cost per point); the
    /// coarse tube at dt = 1e-3, 5e-4, 2.5e-4 s; the physical viscosity on the coarse and the
    /// lumen tube; the sealed wall on `channel-2d`, `coarse-3d`, `lumen-3d` and `paper-3d`
    /// (each `-sealed` rung against `paper-3d-sealed`). The paper fidelity is
    /// `paper-3d`, the finest run `lumen-3d-32`. Its runs and cost: docs/speed-accuracy.md.
    pub fn full() -> Self {
        let low = Some(vec![PAPER_VISCOSITIES[0]]);
        Self {
            speeds: vec![0.03, 0.05, 0.07],
            viscosities: PAPER_VISCOSITIES.to_vec(),
            duration: 2.0,
            settle: 0.5,
            fidelities: vec![
                Rung::ladder("channel-2d", SceneKind::Channel2d, None),
                Rung::ladder("coarse-3d", SceneKind::Coarse3d, None),
                Rung::ladder("lumen-3d", SceneKind::Lumen3d, None),
                Rung::ladder("paper-3d", SceneKind::Paper3d, None),
                Rung::ladder("lumen-3d-32", SceneKind::Lumen3d, Some(32)),
                Rung::with_time_step(SceneKind::Paper3d, 1e-3, low.clone()),
                Rung::with_time_step(SceneKind::Paper3d, 5e-4, low),
                Rung::with_time_step(SceneKind::Coarse3d, 1e-3, None),
                Rung::with_time_step(SceneKind::Coarse3d, 5e-4, None),
                Rung::with_time_step(SceneKind::Coarse3d, 2.5e-4, None),
                Rung::physical(SceneKind::Coarse3d),
                Rung::physical(SceneKind::Lumen3d),
                Rung::sealed(SceneKind::Channel2d),
                Rung::sealed(SceneKind::Coarse3d),
                Rung::sealed(SceneKind::Lumen3d),
                Rung::sealed(SceneKind::Paper3d),
            ],
            paper: "paper-3d".into(),
            finest: "lumen-3d-32".into(),
            paper_sealed: "paper-3d-sealed".into(),
            tolerance_v_com: 0.25,
            tolerance_v_star: 0.02,
            poiseuille_resolutions: vec![10, 20, 30, 40],
            pumping_resolutions: vec![8, 12, 16],
            pumping_amplitude: 0.4,
        }
    }

    /// A tiny version for CI (≤ 60 s on 2 cores): the channel and the coarse tube, each with
    /// the paper's and the sealed wall, 2 speeds, 1 viscosity, 1 s runs, Poiseuille at 2
    /// resolutions, no pumping. The coarse tube stands in for the paper fidelity and the finest
    /// run (`coarse-3d-sealed` for the sealed rungs).
    pub fn quick() -> Self {
        Self {
            speeds: vec![0.03, 0.05],
            viscosities: vec![PAPER_VISCOSITIES[1]],
            duration: 1.0,
            settle: 0.2,
            fidelities: vec![
                Rung::ladder("channel-2d", SceneKind::Channel2d, None),
                Rung::ladder("coarse-3d", SceneKind::Coarse3d, None),
                Rung::sealed(SceneKind::Channel2d),
                Rung::sealed(SceneKind::Coarse3d),
            ],
            paper: "coarse-3d".into(),
            finest: "coarse-3d".into(),
            paper_sealed: "coarse-3d-sealed".into(),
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
    pub fidelity: Rung,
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
    #[error("serialising the study's JSON")]
    Json(#[from] serde_json::Error),
}

/// One wall model's part of the study: its rungs, and the config whose `paper` (and `finest`)
/// is that model's paper fidelity (the sealed rungs against `paper-3d-sealed`, the paper's
/// wall against `paper-3d`). `None` when no rung of that model ran.
pub fn model_view(
    config: &SpeedAccuracyConfig,
    results: &SpeedAccuracyResults,
    sealed: bool,
) -> Option<(SpeedAccuracyConfig, SpeedAccuracyResults)> {
    let fidelities: Vec<FidelityResult> = results.fidelities.iter().filter(|r| r.fidelity.sealed == sealed).cloned().collect();
    if fidelities.is_empty() {
        return None;
    }
    let mut view = config.clone();
    view.fidelities.retain(|f| f.sealed == sealed);
    if sealed {
        view.paper.clone_from(&config.paper_sealed);
        view.finest.clone_from(&config.paper_sealed);
    }
    Some((
        view,
        SpeedAccuracyResults { fidelities, analytic: results.analytic.clone(), analytic_wall_seconds: results.analytic_wall_seconds },
    ))
}

/// The fast-fidelity choice.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Choice {
    /// The chosen fidelity's label (`None`: none within tolerance).
    pub fidelity: Option<String>,
    /// Why, in words.
    pub reason: String,
}
