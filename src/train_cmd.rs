//! `peristalsis train` and `peristalsis evaluate`: arguments and printing (library:
//! `peristalsis_studies::train`).

use anyhow::{bail, Result};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use peristalsis_scenarios::control::Perception;
use peristalsis_scenarios::environment::InitialSpeed;
use peristalsis_scenarios::scenario::SceneKind;
use peristalsis_studies::text;
use peristalsis_studies::train::{evaluate, mpi_processes, train, EvaluationTarget, TrainConfig, TrainOutcome};
use std::path::PathBuf;

/// `--scene`: the scene names of scenario files.
fn scene_parser() -> impl clap::builder::TypedValueParser<Value = SceneKind> {
    PossibleValuesParser::new(SceneKind::ALL.map(SceneKind::name))
        .map(|name| SceneKind::ALL.into_iter().find(|k| k.name() == name).expect("a possible value"))
}

/// A training scene: a physics scene, or the calibrated reduced-order environment.
#[derive(Debug, Clone, Copy, PartialEq)]
enum TrainScene {
    Physics(SceneKind),
    Calibrated,
}

/// `train --scene`: the scene names of scenario files, or `calibrated`.
fn train_scene_parser() -> impl clap::builder::TypedValueParser<Value = TrainScene> {
    PossibleValuesParser::new(SceneKind::ALL.map(SceneKind::name).into_iter().chain(["calibrated"]))
        .map(|name| SceneKind::ALL.into_iter().find(|k| k.name() == name).map_or(TrainScene::Calibrated, TrainScene::Physics))
}

/// Arguments of `peristalsis train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Training configuration (TOML; fields of `TrainConfig`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Scene: channel-2d, coarse-3d, lumen-3d, paper-3d, or calibrated (the reduced-order
    /// environment of --calibration).
    #[arg(long, value_parser = train_scene_parser())]
    scene: Option<TrainScene>,
    /// Calibration file of `--scene calibrated` (written by `peristalsis calibrate`).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Greedy evaluation at the three viscosities every N iterations; the kept policy is the
    /// best of them (0: never, keep the last).
    #[arg(long)]
    evaluate_every: Option<usize>,
    /// Episodes of each greedy evaluation.
    #[arg(long)]
    evaluation_episodes: Option<usize>,
    /// Checkpoint and learning curve every N iterations.
    #[arg(long)]
    checkpoint_every: Option<usize>,
    /// Total iterations (with --resume: continue up to this total).
    #[arg(long)]
    iterations: Option<usize>,
    /// Episodes per iteration.
    #[arg(long)]
    episodes: Option<usize>,
    /// Episode duration, s (default 5, the paper).
    #[arg(long)]
    episode_duration: Option<f64>,
    /// Initial wave speed of every episode, m/s: `V`, or `MIN:MAX` drawn uniformly per
    /// episode (default 0: from rest, the paper).
    #[arg(long)]
    initial_speed: Option<InitialSpeed>,
    /// Train the omniscient baseline instead of the stretch-sensing network (the position
    /// input plus the content's v_COM: `omniscient-motion`; set `perception = "omniscient"`
    /// in a config for the position alone, on a bolus scene).
    #[arg(long)]
    omniscient: bool,
    /// Run seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    resume: bool,
    /// Output directory: policy.json, learning_curve.csv/.png/.svg, checkpoint.json.
    #[arg(long)]
    out: PathBuf,
    /// Spread every iteration's episodes over MPI ranks: `mpirun -np N peristalsis train
    /// --mpi ...` (a binary built with `--features mpi`; docs/distributed.md).
    #[arg(long)]
    mpi: bool,
    /// Testing the failure paths of `--mpi`: `RANK:ITERATION:exit` makes that rank exit
    /// abruptly when asked to run that iteration, `RANK:ITERATION:error` makes it report an
    /// error instead of its episodes.
    #[arg(long, hide = true)]
    mpi_fault: Option<String>,
}

/// The training config of the command line: the `--config` file (or the defaults) with the
/// options' overrides.
fn train_config(args: &TrainArgs) -> Result<TrainConfig> {
    let mut cfg = args.config.as_deref().map_or_else(|| Ok(TrainConfig::default()), TrainConfig::from_file)?;
    match args.scene {
        Some(TrainScene::Physics(kind)) => cfg.scene = Some(kind),
        Some(TrainScene::Calibrated) if args.calibration.is_none() && cfg.calibration.is_none() => {
            bail!("--scene calibrated needs --calibration FILE (or `calibration` in the training config)");
        }
        Some(TrainScene::Calibrated) | None => {}
    }
    if let Some(path) = &args.calibration {
        if matches!(args.scene, Some(TrainScene::Physics(_))) {
            bail!("--calibration trains on the calibrated environment: give --scene calibrated (or no --scene)");
        }
        cfg.calibration = Some(path.clone());
    }
    cfg.evaluate_every = args.evaluate_every.unwrap_or(cfg.evaluate_every);
    cfg.evaluation_episodes = args.evaluation_episodes.unwrap_or(cfg.evaluation_episodes);
    cfg.checkpoint_every = args.checkpoint_every.unwrap_or(cfg.checkpoint_every);
    cfg.iterations = args.iterations.unwrap_or(cfg.iterations);
    cfg.episodes = args.episodes.unwrap_or(cfg.episodes);
    cfg.episode_duration = args.episode_duration.unwrap_or(cfg.episode_duration);
    cfg.initial_speed = args.initial_speed.unwrap_or(cfg.initial_speed);
    cfg.seed = args.seed.unwrap_or(cfg.seed);
    if args.omniscient {
        cfg.perception = Perception::OmniscientMotion;
    }
    Ok(cfg)
}

#[cfg(feature = "mpi")]
fn train_mpi(args: &TrainArgs) -> Result<Option<TrainOutcome>> {
    use peristalsis_studies::distributed::{train_mpi, MpiTraining};
    let run = MpiTraining { out: &args.out, resume: args.resume, fault: args.mpi_fault.as_deref() };
    train_mpi(|| train_config(args), &run)
}

/// Without the `mpi` feature: the error saying how to get it.
#[cfg(not(feature = "mpi"))]
fn train_mpi(_: &TrainArgs) -> Result<Option<TrainOutcome>> {
    bail!(peristalsis_studies::train::NO_MPI)
}

/// Trains a policy.
pub fn train_cmd(args: &TrainArgs) -> Result<bool> {
    let outcome = if args.mpi {
        match train_mpi(args)? {
            Some(outcome) => outcome,
            None => return Ok(true), // a rank other than 0: rank 0 reports
        }
    } else {
        if let Some(n) = mpi_processes() {
            bail!(
                "started as one of {n} MPI processes without --mpi: each would train alone into the same --out; \
                 add --mpi to share the episodes (or start one process)"
            );
        }
        train(&train_config(args)?, &args.out, args.resume, true)?
    };
    println!("{}", text::trained_line(&outcome));
    Ok(true)
}

/// Arguments of `peristalsis evaluate`.
#[derive(clap::Args)]
pub struct EvaluateArgs {
    /// The policy file.
    #[arg(long)]
    policy: PathBuf,
    /// A scene to evaluate on (with the training-fast episode setup), instead of a scenario.
    #[arg(long, value_parser = scene_parser())]
    scene: Option<SceneKind>,
    /// A scenario file or preset (policy control).
    scenario: Option<String>,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Override the duration, s.
    #[arg(long)]
    duration: Option<f64>,
}

/// Runs a scenario steered by a policy: the run outputs plus `decisions.csv`.
pub fn evaluate_cmd(args: &EvaluateArgs) -> Result<bool> {
    let target = match (&args.scenario, args.scene) {
        (Some(s), None) => EvaluationTarget::Scenario(s.clone()),
        (None, Some(scene)) => EvaluationTarget::Scene(scene),
        (None, None) => bail!("give a scenario (file or preset) or --scene"),
        (Some(_), Some(_)) => bail!("give either a scenario or --scene, not both"),
    };
    let run = evaluate(&target, &args.policy, &args.out, args.duration)?;
    println!("{}", text::evaluated_line(&run, &args.out));
    Ok(run.summary.error.is_none())
}
