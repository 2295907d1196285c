//! The paper end to end, for two wall models side by side, with an honest report
//! (`peristalsis reproduce`).
//!
//! The models ([`WallModel`]): **the paper's** (`lammps-compatible`, its contact and springs as
//! the paper has them, leaks measured and reported) and **the sealed wall** (the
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

mod claims;
mod estimate;
mod figures;
mod plan;
mod report;
mod results;
mod runs;
mod stages;

use estimate::*;
pub use plan::*;
pub use report::report;
pub use results::{
    ModelResults, Optimum, Results, RunOut, SceneCost, SoundSpeed, StageTime, StoppedPoint, SweepOut, SweepPointOut, TrainingOut,
    TrainingRun,
};
use stages::*;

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
