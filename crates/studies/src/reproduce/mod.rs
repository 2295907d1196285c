//! The paper end to end, with an honest report (`peristalsis reproduce`).
//!
//! Stages (each in its own folder under the output directory, resumable):
//! 1. `sweep/`: the fixed-wave sweep (Fig. 2) and v* per viscosity;
//! 2. `train/`: the ENS-shaped policy (stretch input) for several seeds, and the omniscient
//!    baseline; the policy kept is chosen by an explicit rule (highest best-iteration mean
//!    reward);
//! 3. `healthy/`: adaptive against the optimal fixed wave v* at the three viscosities, and
//!    the omniscient policy beside them (Fig. 4);
//! 4. `inflamed/`: healthy, then an inflamed section from the onset, φ = 25, 50, 75 % at the
//!    low and the high viscosity (Fig. 5);
//! 5. `report.md` and its figures: every reproduction target of docs/model.md §7 with the
//!    paper's statement, our value and whether they agree — every number from the run
//!    ([`report()`]).

mod report;
mod results;
mod runs;

pub use report::report;
pub use results::{Optimum, Results, RunOut, SoundSpeed, StageTime, SweepOut, SweepPointOut, TrainingOut, TrainingRun};

use crate::train::{train, TrainConfig};
use anyhow::{Context, Result};
use peristalsis_scenarios::control::Perception;
use peristalsis_scenarios::environment::InitialSpeed;
use peristalsis_scenarios::execute::{sweep, SweepResult};
use peristalsis_scenarios::output::write_atomic;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{InflammationSpec, WaveSpec};
use runs::{episode_scenario, figure4, figure5, run_one, RunSpec};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::time::Instant;

/// The three viscosities of the paper, Pa·s.
pub const VISCOSITIES: [f64; 3] = peristalsis_core::paper::VISCOSITIES;

/// Which scene the reproduction runs (`--fidelity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Fidelity {
    /// `fast`: the 2D channel (the speed-accuracy study finds it within tolerance of the
    /// paper scene at the low viscosity only).
    Fast,
    /// `paper`: the paper's 3D scene (hours).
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

    /// The suffix of this fidelity's presets (`training-fast`, `fixed-wave-sweep-fast`; the
    /// paper's have none).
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

/// Sizes of every stage (`plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The scene.
    pub fidelity: Fidelity,
    /// A smoke run of every stage (numbers not meaningful).
    pub quick: bool,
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
    /// Simulated seconds of a healthy run.
    pub run_duration: f64,
    /// Onset of the inflammation, s.
    pub inflamed_onset: f64,
    /// Simulated seconds of an inflamed run.
    pub inflamed_duration: f64,
}

impl Plan {
    /// The plan of a fidelity, full or `quick` (≤ 2 minutes).
    pub fn new(fidelity: Fidelity, quick: bool) -> Self {
        if quick {
            Plan {
                fidelity,
                quick,
                sweep_speeds: vec![0.02, 0.05, 0.08],
                sweep_duration: 1.0,
                train_seeds: vec![1],
                train_iterations: 2,
                train_episodes: 4,
                episode_duration: 1.0,
                run_duration: 1.0,
                inflamed_onset: 0.5,
                inflamed_duration: 1.5,
            }
        } else {
            Plan {
                fidelity,
                quick,
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 5.0,
                train_seeds: vec![1, 2],
                train_iterations: if fidelity == Fidelity::Paper { 200 } else { 15 },
                train_episodes: 10,
                episode_duration: 5.0,
                run_duration: 10.0,
                inflamed_onset: 10.0,
                inflamed_duration: 30.0,
            }
        }
    }

    fn suffix(&self) -> &'static str {
        self.fidelity.preset_suffix()
    }
}

/// What to reproduce and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ReproduceOptions {
    /// The scene.
    pub fidelity: Fidelity,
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
    name: &'static str,
    dir: PathBuf,
    started: Instant,
    out: &'a Path,
}

impl<'a> Stage<'a> {
    fn new(out: &'a Path, name: &'static str) -> Self {
        Stage { name, dir: out.join(name), started: Instant::now(), out }
    }

    /// Records the stage's time, marks it done and saves the results.
    fn finish(&self, results: &mut Results) -> Result<()> {
        let seconds = self.started.elapsed().as_secs_f64();
        results.record(self.name, seconds);
        mark_done(&self.dir, seconds)?;
        save(results, self.out)
    }
}

/// Runs every stage and writes the report.
pub fn run(options: &ReproduceOptions) -> Result<ReproduceOutcome> {
    let started = Instant::now();
    let plan = Plan::new(options.fidelity, options.quick);
    let out = &options.out;
    let resume = options.resume;
    let mut results = prepare(options, &plan)?;

    let stage = Stage::new(out, "sweep");
    if !(resume && stage_done(&stage.dir) && results.sweep.is_some()) {
        results.sweep = Some(sweep_stage(&plan, &stage.dir)?);
        stage.finish(&mut results)?;
    }

    let stage = Stage::new(out, "train");
    if !(resume && stage_done(&stage.dir) && results.training.is_some()) {
        results.training = Some(train_stage(&plan, &stage.dir, resume)?);
        stage.finish(&mut results)?;
    }
    let training = results.training.clone().context("training results")?;
    let policies = Policies {
        ens: stage.dir.join(&training.chosen).join("policy.json"),
        omniscient: stage.dir.join(&training.omniscient).join("policy.json"),
    };

    let stage = Stage::new(out, "healthy");
    if !(resume && stage_done(&stage.dir) && !results.healthy.is_empty()) {
        let optimum = results.sweep.as_ref().map(|s| s.optimum.clone()).unwrap_or_default();
        results.healthy = healthy_stage(&plan, &stage.dir, &policies, &optimum)?;
        stage.finish(&mut results)?;
    }

    let stage = Stage::new(out, "inflamed");
    if !(resume && stage_done(&stage.dir) && !results.inflamed.is_empty()) {
        results.inflamed = inflamed_stage(&plan, &stage.dir, &policies.ens)?;
        stage.finish(&mut results)?;
    }

    eprintln!("[5/5] report");
    let t = Instant::now();
    let sw = peristalsis_sph::validation::shear_wave(Some(20))?;
    results.effective_viscosity_ratio_3d = sw.details.iter().find(|d| d.0 == "monaghan_label_over_effective_3d").map(|d| d.1);
    results.sound_speeds = VISCOSITIES
        .iter()
        .map(|&mu| SoundSpeed { viscosity: mu, sound_speed: episode_scenario(&plan, mu, 1.0).map_or(f64::NAN, |s| s.sound_speed()) })
        .collect();
    results.record("report", t.elapsed().as_secs_f64());
    save(&results, out)?;
    let text = report(&results, &plan, started.elapsed().as_secs_f64());
    let path = out.join("report.md");
    write_atomic(&path, text.as_bytes())?;
    Ok(ReproduceOutcome { report: path, wall_seconds: started.elapsed().as_secs_f64(), results })
}

/// Clears the stages of a fresh run, creates the output directory, reads the results of a
/// resumed one, and writes `plan.json`.
fn prepare(options: &ReproduceOptions, plan: &Plan) -> Result<Results> {
    let out = &options.out;
    if !options.resume && out.exists() {
        for stage in ["sweep", "train", "healthy", "inflamed"] {
            let d = out.join(stage);
            if d.exists() {
                std::fs::remove_dir_all(&d).with_context(|| format!("clearing {}", d.display()))?;
            }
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
    eprintln!("reproduce: fidelity {}{} -> {}", plan.fidelity, if plan.quick { " (quick)" } else { "" }, out.display());
    Ok(results)
}

/// Stage 1: the fixed-wave sweep.
fn sweep_stage(plan: &Plan, dir: &Path) -> Result<SweepOut> {
    eprintln!("[1/5] fixed-wave sweep: {} speeds x 3 viscosities", plan.sweep_speeds.len());
    let mut base = presets::get(&format!("fixed-wave-sweep{}", plan.suffix())).context("sweep preset")?;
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
        optimum: r.optimum.iter().map(|&(viscosity, wave_speed, v_com)| Optimum { viscosity, wave_speed, v_com }).collect(),
    })
}

/// Stage 2: the stretch-sensing runs and the omniscient baseline, and the rule's choice.
fn train_stage(plan: &Plan, dir: &Path, resume: bool) -> Result<TrainingOut> {
    let jobs: Vec<(String, u64, Perception)> = plan
        .train_seeds
        .iter()
        .map(|&s| (format!("ens-seed{s}"), s, Perception::Stretch))
        // Both scenes are lumens full of liquid: the omniscient input carries the
        // content's motion (docs/learning.md, "The omniscient baseline").
        .chain(std::iter::once(("omniscient-seed1".to_string(), 1, Perception::OmniscientMotion)))
        .collect();
    let mut runs = Vec::new();
    for (k, (name, seed, perception)) in jobs.iter().enumerate() {
        eprintln!(
            "[2/5] training {} ({}/{}): {} iterations x {} episodes",
            name,
            k + 1,
            jobs.len(),
            plan.train_iterations,
            plan.train_episodes
        );
        let cfg = TrainConfig {
            scenario: format!("training{}", plan.suffix()),
            iterations: plan.train_iterations,
            episodes: plan.train_episodes,
            seed: *seed,
            perception: *perception,
            episode_duration: plan.episode_duration,
            // The paper's protocol (from rest) where it can reach v* (the paper scene);
            // a uniform initial speed on the fast fidelity, whose v* (7 cm/s) is beyond
            // the 5 cm/s an episode from rest can reach (docs/learning.md).
            initial_speed: match plan.fidelity {
                Fidelity::Paper => InitialSpeed::Fixed(0.0),
                Fidelity::Fast => InitialSpeed::Uniform { min: 0.0, max: 0.1 },
            },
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
    })
}

/// The policies the runs use.
struct Policies {
    ens: PathBuf,
    omniscient: PathBuf,
}

/// Stage 3: adaptive vs v* vs omniscient at the three viscosities.
fn healthy_stage(plan: &Plan, dir: &Path, policies: &Policies, optimum: &[Optimum]) -> Result<Vec<RunOut>> {
    eprintln!("[3/5] healthy runs: adaptive, fixed v*, omniscient at 3 viscosities");
    let mut runs = Vec::new();
    for (i, &mu) in VISCOSITIES.iter().enumerate() {
        let v_star = optimum.get(i).map_or(0.05, |o| if o.wave_speed.is_finite() { o.wave_speed } else { 0.05 });
        for (controller, policy) in [("adaptive", Some(&policies.ens)), ("fixed-vstar", None), ("omniscient", Some(&policies.omniscient))] {
            let label = format!("{controller}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, mu, plan.run_duration)?;
            if policy.is_none() {
                scenario.wave = WaveSpec::Fixed { speed: v_star };
            }
            let spec = RunSpec {
                dir: dir.join(&label),
                scenario,
                policy: policy.map(|p| p.as_path()),
                label,
                controller,
                viscosity: mu,
                degree: 0.0,
                onset: f64::INFINITY,
            };
            runs.push(run_one(&spec)?);
        }
    }
    figure4(&runs, dir)?;
    Ok(runs)
}

/// Stage 4: healthy, then inflamed from the onset, at the low and the high viscosity.
fn inflamed_stage(plan: &Plan, dir: &Path, ens_policy: &Path) -> Result<Vec<RunOut>> {
    eprintln!("[4/5] inflamed runs: φ = 0, 25, 50, 75 % at low and high viscosity");
    let mut runs = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        for degree in [0.0, 25.0, 50.0, 75.0] {
            let label = format!("phi{degree:.0}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, mu, plan.inflamed_duration)?;
            if degree > 0.0 {
                scenario.inflammation = Some(InflammationSpec { degree, region: None, onset: plan.inflamed_onset });
            }
            let spec = RunSpec {
                dir: dir.join(&label),
                scenario,
                policy: Some(ens_policy),
                label,
                controller: "adaptive",
                viscosity: mu,
                degree,
                onset: plan.inflamed_onset,
            };
            runs.push(run_one(&spec)?);
        }
    }
    figure5(&runs, dir, plan.inflamed_onset)?;
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plan of each fidelity, and its `plan.json` spelling (unchanged from the string era).
    #[test]
    fn plan_sizes_and_spelling() {
        let fast = Plan::new(Fidelity::Fast, false);
        let paper = Plan::new(Fidelity::Paper, false);
        assert_eq!((fast.train_iterations, paper.train_iterations), (15, 200));
        assert_eq!(fast.sweep_speeds.len(), 10);
        assert_eq!((fast.suffix(), paper.suffix()), ("-fast", ""));
        let quick = Plan::new(Fidelity::Paper, true);
        assert_eq!((quick.train_iterations, quick.train_seeds.clone()), (2, vec![1]));
        let json = serde_json::to_value(&quick).unwrap();
        assert_eq!(json["fidelity"], "paper");
        assert_eq!(serde_json::from_value::<Plan>(json).unwrap(), quick);
        assert_eq!("fast".parse::<Fidelity>(), Ok(Fidelity::Fast));
        assert!("slow".parse::<Fidelity>().is_err());
    }
}
