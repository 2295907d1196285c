//! The paper end to end, for two wall models side by side, with an honest report
//! (`peristalsis reproduce`).
//!
//! The models ([`WallModel`]): **the paper's** (`lammps-compatible`, its contact and springs as
//! the paper has them, leaks measured and reported) and **the sealed wall** (
//! physical option, the `*-sealed` presets). Each runs the same stages, in its own folder
//! `<out>/<model>/` (each stage resumable):
//! 1. `sweep/`: the fixed-wave sweep (Fig. 2) and v* per viscosity;
//! 2. `train/`: the ENS-shaped policy (stretch input) for each seed, and the omniscient
//!    baseline; the policy kept is chosen by an explicit rule (highest best-iteration mean
//!    reward);
//! 3. `healthy/`: the final evaluation, always on the paper's scene: adaptive against the
//!    optimal fixed wave v* at the three viscosities, and the omniscient policy beside them
//!    (Fig. 4);
//! 4. `inflamed/`: healthy, then an inflamed section from the onset, φ = 25, 50, 75 % at the
//!    low and the high viscosity (Fig. 5);
//!
//! then `report.md` with its figures: every claim of the paper with each model's value and
//! verdict, every number from the run ([`report()`]). Which scene the cheap stages run on and
//! why is the [`Fidelity`]'s decision (docs/decisions.md, "reproduce v2").

mod figures;
mod report;
mod results;
mod runs;

pub use report::report;
pub use results::{
    ModelResults, Optimum, Results, RunOut, SceneCost, SoundSpeed, StageTime, StoppedPoint, SweepOut, SweepPointOut, TrainingOut,
    TrainingRun,
};

use crate::train::{train, TrainConfig};
use anyhow::{Context, Result};
use peristalsis_scenarios::control::Perception;
use peristalsis_scenarios::environment::InitialSpeed;
use peristalsis_scenarios::execute::{execute, sweep, ExecuteOptions, SweepResult};
use peristalsis_scenarios::output::write_atomic;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{InflammationSpec, WaveSpec};
use rayon::prelude::*;
use runs::{episode_scenario, figure4, figure5, run_one, stage_bar, transfer_policy, RunSpec};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

/// The three viscosities of the paper, Pa·s.
pub const VISCOSITIES: [f64; 3] = peristalsis_core::paper::VISCOSITIES;

/// Which wall a reproduction runs (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallModel {
    /// The paper's model: `lammps-compatible`, its soft contact and springs as the paper has
    /// them; its leaks are measured and reported, never a stop.
    Paper,
    /// The sealed wall (`[sealed]`: surface contact, the crossing guard, rings
    /// that reopen; docs/sealed-wall.md).
    Sealed,
}

impl WallModel {
    /// Both, in the order they run.
    pub const ALL: [WallModel; 2] = [WallModel::Paper, WallModel::Sealed];

    /// The name on the command line and of its folder.
    pub fn name(self) -> &'static str {
        match self {
            WallModel::Paper => "paper",
            WallModel::Sealed => "sealed",
        }
    }

    /// Its name in tables and figure titles.
    pub fn title(self) -> &'static str {
        match self {
            WallModel::Paper => "paper's model",
            WallModel::Sealed => "sealed wall",
        }
    }

    /// The suffix of its presets (`training-fast-sealed`; the paper's have none).
    pub fn preset_suffix(self) -> &'static str {
        match self {
            WallModel::Paper => "",
            WallModel::Sealed => "-sealed",
        }
    }
}

impl fmt::Display for WallModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `--model`: one wall model or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelSelection {
    /// One model.
    One(WallModel),
    /// Both, side by side (the default).
    Both,
}

impl ModelSelection {
    /// The spellings on the command line.
    pub const NAMES: [&'static str; 3] = ["paper", "sealed", "both"];

    /// The models it runs, in order.
    pub fn models(self) -> Vec<WallModel> {
        match self {
            ModelSelection::One(m) => vec![m],
            ModelSelection::Both => WallModel::ALL.to_vec(),
        }
    }
}

impl FromStr for ModelSelection {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "paper" => Ok(ModelSelection::One(WallModel::Paper)),
            "sealed" => Ok(ModelSelection::One(WallModel::Sealed)),
            "both" => Ok(ModelSelection::Both),
            _ => Err(format!("unknown model `{s}`; valid: paper, sealed, both")),
        }
    }
}

/// Which scenes the stages run on (`--fidelity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// `fast` (the default): the sweep, the training and the inflamed runs on the 2D channel
    /// (`*-fast` presets), the final evaluation (stage 3) on the paper's scene. The
    /// speed-accuracy study qualifies no cheap scene of the paper's wall at all three
    /// viscosities, and the one it qualifies for the sealed wall (`lumen-3d-sealed`) costs
    /// 0.7x the paper scene per simulated second, which buys nothing inside the budget
    /// (docs/decisions.md, "reproduce v2").
    Fast,
    /// `paper`: every stage on the paper's 3D scene at the paper's budget (days).
    Paper,
}

impl Fidelity {
    /// Every fidelity, in `--help` order.
    pub const ALL: [Fidelity; 2] = [Fidelity::Fast, Fidelity::Paper];

    /// The name on the command line and in `plan.json`.
    pub fn name(self) -> &'static str {
        match self {
            Fidelity::Fast => "fast",
            Fidelity::Paper => "paper",
        }
    }

    /// The suffix of the presets of the stages that may run on a cheap scene (sweep,
    /// training, inflamed): `-fast` for the channel, none for the paper's scene.
    pub fn preset_suffix(self) -> &'static str {
        match self {
            Fidelity::Fast => "-fast",
            Fidelity::Paper => "",
        }
    }
}

impl fmt::Display for Fidelity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Fidelity {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Fidelity::ALL.into_iter().find(|f| f.name() == s).ok_or_else(|| format!("unknown fidelity `{s}`; valid: fast, paper"))
    }
}

/// Which scene a stage runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scene {
    /// The fidelity's scene for the sweep, the training and the inflamed runs.
    Stages,
    /// The paper's scene: the final evaluation.
    Evaluation,
}

/// Sizes of every stage (`plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The scenes.
    pub fidelity: Fidelity,
    /// A smoke run of every stage (numbers not meaningful).
    pub quick: bool,
    /// The wall models, in the order they run.
    #[serde(default = "both_models")]
    pub models: Vec<WallModel>,
    /// Fixed wave speeds of the sweep, m/s.
    pub sweep_speeds: Vec<f64>,
    /// Simulated seconds of each sweep point.
    pub sweep_duration: f64,
    /// Seeds of the stretch-sensing training runs.
    pub train_seeds: Vec<u64>,
    /// CEM iterations per training run.
    pub train_iterations: usize,
    /// Episodes per iteration.
    pub train_episodes: usize,
    /// Simulated seconds of a training episode.
    pub episode_duration: f64,
    /// Wave speed at the start of a training episode, m/s (a number, or drawn uniformly).
    #[serde(default)]
    pub train_initial_speed: InitialSpeed,
    /// Simulated seconds of a healthy (evaluation) run.
    pub run_duration: f64,
    /// Wave speed at the start of an adaptive or omniscient evaluation run, m/s (`None`: from
    /// rest, the paper's protocol).
    #[serde(default)]
    pub run_initial_speed: Option<f64>,
    /// Settling time of the evaluation runs, s (`None`: the preset's).
    #[serde(default)]
    pub evaluation_settle: Option<f64>,
    /// Onset of the inflammation, s.
    pub inflamed_onset: f64,
    /// Simulated seconds of an inflamed run.
    pub inflamed_duration: f64,
}

fn both_models() -> Vec<WallModel> {
    WallModel::ALL.to_vec()
}

impl Plan {
    /// The plan of a fidelity, full or `quick` (≤ 2 minutes), for both models.
    ///
    /// `fast` is sized from measured costs to fit 15 minutes on a 2-core machine
    /// (docs/performance.md, "reproduce"): one simulated second of the paper scene costs
    /// ≈ 5.5 s (paper's wall, dt = 2e-3 s) and ≈ 11 s (sealed, dt = 1e-3 s) of one core, the
    /// channel 20–100x less; the final evaluation on the paper scene is most of the time.
    pub fn new(fidelity: Fidelity, quick: bool) -> Self {
        if quick {
            return Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: vec![0.03, 0.05, 0.08],
                sweep_duration: 1.0,
                train_seeds: vec![1],
                train_iterations: 2,
                train_episodes: 4,
                episode_duration: 0.5,
                train_initial_speed: InitialSpeed::Uniform { min: 0.0, max: 0.1 },
                run_duration: 0.3,
                run_initial_speed: Some(0.05),
                evaluation_settle: Some(0.1),
                inflamed_onset: 0.3,
                inflamed_duration: 0.8,
            };
        }
        match fidelity {
            Fidelity::Fast => Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 5.0,
                train_seeds: vec![1, 2],
                train_iterations: 9,
                train_episodes: 10,
                episode_duration: 5.0,
                // Random starts: from rest an episode cannot pass Δv·duration/interval
                // (5 cm/s), below the channel's v* (docs/learning.md).
                train_initial_speed: InitialSpeed::Uniform { min: 0.0, max: 0.1 },
                run_duration: 5.0,
                // The midpoint of the speed range [0, 10] cm/s the policy was trained over.
                run_initial_speed: Some(0.05),
                evaluation_settle: None,
                inflamed_onset: 5.0,
                inflamed_duration: 15.0,
            },
            Fidelity::Paper => Plan {
                fidelity,
                quick,
                models: both_models(),
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 10.0,
                train_seeds: vec![1, 2],
                train_iterations: 200,
                train_episodes: 10,
                episode_duration: 5.0,
                // The paper's protocol: from rest.
                train_initial_speed: InitialSpeed::Fixed(0.0),
                run_duration: 10.0,
                run_initial_speed: None,
                evaluation_settle: None,
                inflamed_onset: 10.0,
                inflamed_duration: 30.0,
            },
        }
    }

    /// The preset suffix of a stage's scene.
    pub(crate) fn suffix(&self, scene: Scene) -> &'static str {
        match scene {
            Scene::Stages => self.fidelity.preset_suffix(),
            Scene::Evaluation => "",
        }
    }

    /// The sweep preset of `model`.
    pub(crate) fn sweep_preset(&self, model: WallModel) -> String {
        format!("fixed-wave-sweep{}{}", self.suffix(Scene::Stages), model.preset_suffix())
    }

    /// The episode preset of `model` on `scene` (training, evaluation, inflamed runs).
    pub(crate) fn episode_preset(&self, model: WallModel, scene: Scene) -> String {
        format!("training{}{}", self.suffix(scene), model.preset_suffix())
    }
}

/// What to reproduce and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// The scenes.
    pub fidelity: Fidelity,
    /// The wall models.
    pub models: ModelSelection,
    /// A ≤ 2-minute smoke run of every stage.
    pub quick: bool,
    /// Output directory.
    pub out: PathBuf,
    /// Keep completed stages in `out` and run only the rest.
    pub resume: bool,
}

/// What a reproduction produced.
#[derive(Debug, Clone)]
pub struct ReproduceOutcome {
    /// `report.md`.
    pub report: PathBuf,
    /// Wall seconds of this invocation.
    pub wall_seconds: f64,
    /// Everything the report was made from (`results.json`).
    pub results: Results,
}

/// The stages of one model, in order.
const STAGES: [&str; 4] = ["sweep", "train", "healthy", "inflamed"];

fn stage_done(dir: &Path) -> bool {
    dir.join("stage.json").exists()
}

fn mark_done(dir: &Path, seconds: f64) -> Result<()> {
    write_atomic(dir.join("stage.json"), format!("{{\"done\": true, \"wall_seconds\": {seconds}}}\n").as_bytes())?;
    Ok(())
}

/// `results.json` for people and tools (NaN written as null), `results.toml` for `--resume`
/// (TOML keeps NaN, which JSON cannot represent).
fn save(results: &Results, out: &Path) -> Result<()> {
    write_atomic(out.join("results.json"), serde_json::to_string_pretty(results)?.as_bytes())?;
    write_atomic(out.join("results.toml"), toml::to_string(results).context("serialising results.toml")?.as_bytes())?;
    Ok(())
}

/// One stage in progress: its directory, its clock, and whether a resumed run skips it.
struct Stage<'a> {
    name: String,
    dir: PathBuf,
    started: Instant,
    out: &'a Path,
}

impl<'a> Stage<'a> {
    fn new(out: &'a Path, model: WallModel, stage: &str) -> Self {
        Stage { name: format!("{model}/{stage}"), dir: out.join(model.name()).join(stage), started: Instant::now(), out }
    }

    /// Records the stage's time, marks it done and saves the results.
    fn finish(&self, results: &mut Results) -> Result<()> {
        let seconds = self.started.elapsed().as_secs_f64();
        results.record(&self.name, seconds);
        mark_done(&self.dir, seconds)?;
        save(results, self.out)
    }
}

/// Runs every stage of every model and writes the report.
pub fn run(options: &ReproduceOptions) -> Result<ReproduceOutcome> {
    let started = Instant::now();
    let mut plan = Plan::new(options.fidelity, options.quick);
    plan.models = options.models.models();
    let out = &options.out;
    let resume = options.resume;
    let mut results = prepare(options, &plan)?;
    if !(resume && results.estimate_seconds.is_some()) {
        let (costs, stages) = estimate(&plan, out)?;
        results.calibration = costs;
        results.estimate_seconds = Some(stages.iter().map(|s| s.seconds).sum());
        results.stage_estimates = stages;
        save(&results, out)?;
    }
    if let Some(e) = results.estimate_seconds {
        let per_stage: Vec<String> = results.stage_estimates.iter().map(|s| format!("{} {}", s.stage, human(s.seconds))).collect();
        eprintln!(
            "reproduce: estimated {} on {} threads ({}; from a calibration of each scene, `results.json`: calibration)",
            human(e),
            rayon::current_num_threads(),
            per_stage.join(", ")
        );
    }
    let n = plan.models.len() * STAGES.len();
    for (m, &model) in plan.models.iter().enumerate() {
        let step = |k: usize| format!("[{}/{n}] {}", m * STAGES.len() + k + 1, model.title());
        let stage = Stage::new(out, model, "sweep");
        if !(resume && stage_done(&stage.dir) && results.model(model).is_some_and(|r| r.sweep.is_some())) {
            eprintln!("{}: fixed-wave sweep ({}), {} speeds x 3 viscosities", step(0), plan.sweep_preset(model), plan.sweep_speeds.len());
            results.model_mut(model).sweep = Some(sweep_stage(&plan, model, &stage.dir)?);
            stage.finish(&mut results)?;
        }

        let stage = Stage::new(out, model, "train");
        if !(resume && stage_done(&stage.dir) && results.model(model).is_some_and(|r| r.training.is_some())) {
            results.model_mut(model).training = Some(train_stage(&plan, model, &stage.dir, resume, &step(1))?);
            stage.finish(&mut results)?;
        }
        let training = results.model(model).and_then(|r| r.training.clone()).context("training results")?;
        let policies = Policies {
            ens: stage.dir.join(&training.chosen).join("policy.json"),
            omniscient: stage.dir.join(&training.omniscient).join("policy.json"),
        };

        let stage = Stage::new(out, model, "healthy");
        if !(resume && stage_done(&stage.dir) && results.model(model).is_some_and(|r| !r.healthy.is_empty())) {
            eprintln!(
                "{}: final evaluation on the paper scene ({}): adaptive, fixed v*, omniscient at 3 viscosities",
                step(2),
                plan.episode_preset(model, Scene::Evaluation)
            );
            let optimum = results.model(model).and_then(|r| r.sweep.as_ref()).map(|s| s.optimum.clone()).unwrap_or_default();
            results.model_mut(model).healthy = healthy_stage(&plan, model, &stage.dir, &policies, &optimum)?;
            stage.finish(&mut results)?;
        }

        let stage = Stage::new(out, model, "inflamed");
        if !(resume && stage_done(&stage.dir) && results.model(model).is_some_and(|r| !r.inflamed.is_empty())) {
            eprintln!(
                "{}: inflamed runs ({}): φ = 0, 25, 50, 75 % at low and high viscosity",
                step(3),
                plan.episode_preset(model, Scene::Stages)
            );
            results.model_mut(model).inflamed = inflamed_stage(&plan, model, &stage.dir, &policies.ens)?;
            stage.finish(&mut results)?;
        }
    }

    eprintln!("[report] figures and report.md");
    let t = Instant::now();
    let sw = peristalsis_sph::validation::shear_wave(Some(20))?;
    results.effective_viscosity_ratio_3d = sw.details.iter().find(|d| d.0 == "monaghan_label_over_effective_3d").map(|d| d.1);
    results.sound_speeds = VISCOSITIES
        .iter()
        .map(|&mu| SoundSpeed {
            viscosity: mu,
            sound_speed: episode_scenario(&plan, WallModel::Paper, Scene::Evaluation, mu, 1.0).map_or(f64::NAN, |s| s.sound_speed()),
        })
        .collect();
    let figures = figures::write_all(&results, out)?;
    results.record("report", t.elapsed().as_secs_f64());
    save(&results, out)?;
    let text = report(&results, &plan, &figures, started.elapsed().as_secs_f64());
    let path = out.join("report.md");
    write_atomic(&path, text.as_bytes())?;
    Ok(ReproduceOutcome { report: path, wall_seconds: started.elapsed().as_secs_f64(), results })
}

/// Clears the stages of a fresh run, creates the output directory, reads the results of a
/// resumed one, and writes `plan.json`.
fn prepare(options: &ReproduceOptions, plan: &Plan) -> Result<Results> {
    let out = &options.out;
    if !options.resume && out.exists() {
        // This run's model folders, and the single-model layout of before (`<out>/sweep`, …).
        let dirs =
            plan.models.iter().map(|m| out.join(m.name())).chain(STAGES.iter().map(|s| out.join(s))).chain([out.join("calibration")]);
        for d in dirs.filter(|d| d.exists()) {
            std::fs::remove_dir_all(&d).with_context(|| format!("clearing {}", d.display()))?;
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let results: Results = if options.resume {
        match std::fs::read_to_string(out.join("results.toml")) {
            Ok(t) => toml::from_str(&t).with_context(|| format!("reading {} for --resume", out.join("results.toml").display()))?,
            Err(_) => Results::default(),
        }
    } else {
        Results::default()
    };
    write_atomic(out.join("plan.json"), serde_json::to_string_pretty(plan)?.as_bytes())?;
    let models: Vec<&str> = plan.models.iter().map(|m| m.name()).collect();
    eprintln!(
        "reproduce: fidelity {}{}, models {} -> {}",
        plan.fidelity,
        if plan.quick { " (quick)" } else { "" },
        models.join(" and "),
        out.display()
    );
    Ok(results)
}

/// Simulated seconds (settling included) of every stage: (`model/stage`, scene preset, seconds).
fn planned_work(plan: &Plan) -> Result<Vec<(String, String, f64)>> {
    let mut work = Vec::new();
    for &model in &plan.models {
        let settle = |preset: &str| presets::get(preset).map(|s| s.settle).context("preset");
        let sweep = plan.sweep_preset(model);
        let points = (plan.sweep_speeds.len() * VISCOSITIES.len()) as f64;
        work.push((format!("{model}/sweep"), sweep.clone(), points * (settle(&sweep)? + plan.sweep_duration)));
        let stages = plan.episode_preset(model, Scene::Stages);
        let runs = (plan.train_seeds.len() + 1) as f64;
        let episodes = runs * (plan.train_iterations * plan.train_episodes) as f64;
        work.push((format!("{model}/train"), stages.clone(), episodes * (settle(&stages)? + plan.episode_duration)));
        let eval = plan.episode_preset(model, Scene::Evaluation);
        let eval_settle = match plan.evaluation_settle {
            Some(s) => s,
            None => settle(&eval)?,
        };
        work.push((format!("{model}/healthy"), eval, 9.0 * (eval_settle + plan.run_duration)));
        work.push((format!("{model}/inflamed"), stages.clone(), 8.0 * (settle(&stages)? + plan.inflamed_duration)));
    }
    Ok(work)
}

/// The time estimate printed before the first stage, per stage: each scene preset the plan
/// uses runs 0.05 simulated seconds on one thread (`<out>/calibration/`); a stage's estimate is
/// that preset's wall seconds per simulated second times the stage's simulated seconds, over
/// the worker threads (the stages run their independent runs side by side).
fn estimate(plan: &Plan, out: &Path) -> Result<(Vec<SceneCost>, Vec<StageTime>)> {
    let work = planned_work(plan)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().context("calibration thread pool")?;
    let mut costs: Vec<SceneCost> = Vec::new();
    let mut stages = Vec::new();
    for (stage, preset, seconds) in &work {
        if !costs.iter().any(|c| c.preset == *preset) {
            let mut s = presets::get(preset).context("calibration preset")?;
            // 50 steps at dt = 1e-3 s (25 at the channel's 2e-3 s).
            let settle = 0.02;
            s.settle = settle;
            s.duration = 0.03;
            s.wave = WaveSpec::Fixed { speed: 0.05 };
            s.outputs.plots = false;
            let dir = out.join("calibration").join(preset);
            let summary =
                pool.install(|| execute(&s, &dir, &ExecuteOptions::default())).with_context(|| format!("calibrating {preset}"))?;
            costs.push(SceneCost { preset: preset.clone(), seconds_per_second: summary.wall_seconds / (settle + s.duration) });
        }
        let per_second = costs.iter().find(|c| c.preset == *preset).map_or(f64::NAN, |c| c.seconds_per_second);
        stages.push(StageTime { stage: stage.clone(), seconds: per_second * seconds / rayon::current_num_threads() as f64 });
    }
    Ok((costs, stages))
}

/// A duration for people: seconds, minutes, hours or days.
fn human(seconds: f64) -> String {
    match seconds {
        s if s < 90.0 => format!("{s:.0} s"),
        s if s < 5400.0 => format!("{:.1} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86400.0),
    }
}

/// Stage 1: the fixed-wave sweep.
fn sweep_stage(plan: &Plan, model: WallModel, dir: &Path) -> Result<SweepOut> {
    let preset = plan.sweep_preset(model);
    let mut base = presets::get(&preset).context("sweep preset")?;
    base.duration = plan.sweep_duration;
    let r: SweepResult = sweep(&base, &plan.sweep_speeds, &VISCOSITIES, dir, true)?;
    Ok(SweepOut {
        points: r
            .points
            .iter()
            .map(|p| SweepPointOut {
                viscosity: p.viscosity,
                wave_speed: p.wave_speed,
                v_com: p.v_com,
                strain: p.strain,
                completed: p.completed,
            })
            .collect(),
        leaked_fraction_max: r.points.iter().map(|p| p.leaked_fraction_max).collect(),
        crossings: r.points.iter().map(|p| p.crossings).collect(),
        optimum: r.optimum.iter().map(|&(viscosity, wave_speed, v_com)| Optimum { viscosity, wave_speed, v_com }).collect(),
        preset,
        stopped: r
            .points
            .iter()
            .filter_map(|p| {
                p.error.as_ref().map(|e| StoppedPoint {
                    viscosity: p.viscosity,
                    wave_speed: p.wave_speed,
                    at: p.simulated_seconds,
                    cause: e.clone(),
                })
            })
            .collect(),
    })
}

/// Stage 2: the stretch-sensing runs and the omniscient baseline, and the rule's choice.
fn train_stage(plan: &Plan, model: WallModel, dir: &Path, resume: bool, step: &str) -> Result<TrainingOut> {
    let jobs: Vec<(String, u64, Perception)> = plan
        .train_seeds
        .iter()
        .map(|&s| (format!("ens-seed{s}"), s, Perception::Stretch))
        // Both scenes are lumens full of liquid: the omniscient input carries the
        // content's motion (docs/learning.md, "The omniscient baseline").
        .chain(std::iter::once(("omniscient-seed1".to_string(), 1, Perception::OmniscientMotion)))
        .collect();
    let preset = plan.episode_preset(model, Scene::Stages);
    let mut runs = Vec::new();
    for (k, (name, seed, perception)) in jobs.iter().enumerate() {
        eprintln!(
            "{step}: training {name} ({}/{}) on {preset}: {} iterations x {} episodes of {} s",
            k + 1,
            jobs.len(),
            plan.train_iterations,
            plan.train_episodes,
            plan.episode_duration
        );
        let cfg = TrainConfig {
            scenario: preset.clone(),
            iterations: plan.train_iterations,
            episodes: plan.train_episodes,
            seed: *seed,
            perception: *perception,
            episode_duration: plan.episode_duration,
            initial_speed: plan.train_initial_speed,
            ..TrainConfig::default()
        };
        let o = train(&cfg, &dir.join(name), resume, true)?;
        runs.push(TrainingRun {
            name: name.clone(),
            seed: *seed,
            last_mean_reward: o.last_mean_reward,
            best_mean_reward: o.best_mean_reward,
            iterations: o.iterations,
        });
    }
    // The rule: among the stretch-sensing runs, keep the one whose best iteration had
    // the highest mean episode reward (the paper trained four times and picked one).
    let chosen = runs
        .iter()
        .filter(|r| r.name.starts_with("ens"))
        .max_by(|a, b| a.best_mean_reward.total_cmp(&b.best_mean_reward))
        .map(|r| r.name.clone())
        .unwrap_or_default();
    Ok(TrainingOut {
        runs,
        chosen,
        omniscient: "omniscient-seed1".into(),
        rule: "the stretch-sensing run whose best iteration had the highest mean episode v_COM".into(),
        preset,
    })
}

/// The policies the runs use.
struct Policies {
    ens: PathBuf,
    omniscient: PathBuf,
}

/// Runs `specs` side by side (results in `specs` order) under one progress bar.
fn run_all(specs: &[RunSpec<'_>], what: &str) -> Result<Vec<RunOut>> {
    let bar = stage_bar(specs.len(), what);
    let runs: Vec<Result<RunOut>> = specs
        .par_iter()
        .map(|spec| {
            let r = run_one(spec);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    runs.into_iter().collect()
}

/// Stage 3, the final evaluation on the paper's scene: adaptive vs v* vs omniscient at the
/// three viscosities. The ENS policy moves to the paper scene's sensor count
/// ([`transfer_policy`]); v* is the sweep's.
fn healthy_stage(plan: &Plan, model: WallModel, dir: &Path, policies: &Policies, optimum: &[Optimum]) -> Result<Vec<RunOut>> {
    let probe = episode_scenario(plan, model, Scene::Evaluation, VISCOSITIES[0], plan.run_duration)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ens = transfer_policy(&policies.ens, &probe, &dir.join("policy-ens.json"))?;
    let mut specs = Vec::new();
    for (i, &mu) in VISCOSITIES.iter().enumerate() {
        let v_star = optimum.get(i).map_or(0.05, |o| if o.wave_speed.is_finite() { o.wave_speed } else { 0.05 });
        for (controller, policy) in
            [("adaptive", Some(ens.as_path())), ("fixed-vstar", None), ("omniscient", Some(policies.omniscient.as_path()))]
        {
            let label = format!("{controller}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, model, Scene::Evaluation, mu, plan.run_duration)?;
            if policy.is_none() {
                scenario.wave = WaveSpec::Fixed { speed: v_star };
            }
            specs.push(RunSpec {
                dir: dir.join(&label),
                scenario,
                policy,
                label,
                controller,
                viscosity: mu,
                degree: 0.0,
                onset: f64::INFINITY,
            });
        }
    }
    let runs = run_all(&specs, "healthy")?;
    figure4(&runs, dir, model)?;
    Ok(runs)
}

/// Stage 4: healthy, then inflamed from the onset, at the low and the high viscosity.
fn inflamed_stage(plan: &Plan, model: WallModel, dir: &Path, ens_policy: &Path) -> Result<Vec<RunOut>> {
    let mut specs = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        for degree in [0.0, 25.0, 50.0, 75.0] {
            let label = format!("phi{degree:.0}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, model, Scene::Stages, mu, plan.inflamed_duration)?;
            if degree > 0.0 {
                scenario.inflammation = Some(InflammationSpec { degree, region: None, onset: plan.inflamed_onset });
            }
            specs.push(RunSpec {
                dir: dir.join(&label),
                scenario,
                policy: Some(ens_policy),
                label,
                controller: "adaptive",
                viscosity: mu,
                degree,
                onset: plan.inflamed_onset,
            });
        }
    }
    let runs = run_all(&specs, "inflamed")?;
    figure5(&runs, dir, plan.inflamed_onset, model)?;
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Estimates read in the unit that suits them.
    #[test]
    fn durations_for_people() {
        assert_eq!([human(42.0), human(726.0), human(36_000.0), human(369_000.0)], ["42 s", "12.1 min", "10.0 h", "4.3 days"]);
    }

    /// The plan of each fidelity, and its `plan.json` spelling (unchanged from the string era).
    #[test]
    fn plan_sizes_and_spelling() {
        let fast = Plan::new(Fidelity::Fast, false);
        let paper = Plan::new(Fidelity::Paper, false);
        assert_eq!((fast.train_iterations, paper.train_iterations), (9, 200));
        assert_eq!(fast.sweep_speeds.len(), 10);
        assert_eq!((fast.suffix(Scene::Stages), paper.suffix(Scene::Stages), fast.suffix(Scene::Evaluation)), ("-fast", "", ""));
        assert_eq!(fast.sweep_preset(WallModel::Sealed), "fixed-wave-sweep-fast-sealed");
        assert_eq!(fast.episode_preset(WallModel::Paper, Scene::Evaluation), "training");
        assert_eq!(paper.episode_preset(WallModel::Sealed, Scene::Stages), "training-sealed");
        // Every preset a plan names exists.
        for plan in [&fast, &paper] {
            for m in WallModel::ALL {
                for name in [plan.sweep_preset(m), plan.episode_preset(m, Scene::Stages), plan.episode_preset(m, Scene::Evaluation)] {
                    assert!(presets::get(&name).is_some(), "{name}");
                }
            }
        }
        assert_eq!("both".parse::<ModelSelection>().map(ModelSelection::models), Ok(WallModel::ALL.to_vec()));
        assert!("leaky".parse::<ModelSelection>().is_err());
        let quick = Plan::new(Fidelity::Paper, true);
        assert_eq!((quick.train_iterations, quick.train_seeds.clone()), (2, vec![1]));
        let json = serde_json::to_value(&quick).unwrap();
        assert_eq!(json["fidelity"], "paper");
        assert_eq!(serde_json::from_value::<Plan>(json).unwrap(), quick);
        assert_eq!("fast".parse::<Fidelity>(), Ok(Fidelity::Fast));
        assert!("slow".parse::<Fidelity>().is_err());
    }
}
