//! `peristalsis train` and `peristalsis evaluate`: the ENS-shaped network learns the wave.

use crate::scenario_cmd::load_scenario;
use anyhow::{bail, Context, Result};
use peristalsis_enteric_nn::{AdamParams, FitOptions, NetworkConfig};
use peristalsis_rl::{CemConfig, CemTrainer, EntericPolicy, LocalExecutor, PlateauStop, RolloutExecutor};
use peristalsis_scenarios::control::{Perception, Sensors, SpeedRule};
use peristalsis_scenarios::environment::{EpisodeSettings, PeristalsisFactory, WorldBuilder};
use peristalsis_scenarios::execute::{execute, ExecuteOptions};
use peristalsis_scenarios::output::plot::{line_chart, Chart, Series, SeriesStyle};
use peristalsis_scenarios::scenario::{Scenario, SceneKind, WaveSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The training configuration file (`--config`, TOML). Serialisable so that `train --mpi`
/// sends it to the other ranks.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Scenario (file or preset) of one episode. Default `training-fast`.
    pub scenario: String,
    /// Scene override (`channel-2d`, `coarse-3d`, `lumen-3d`, `paper-3d`).
    pub scene: Option<String>,
    /// Total CEM iterations. Default 20.
    pub iterations: usize,
    /// Episodes per iteration M. Default 10 (model-spec 5).
    pub episodes: usize,
    /// Elite percentile. Default 70 (the elite 30%).
    pub percentile: f64,
    /// Run seed. Default 1.
    pub seed: u64,
    /// Fit epochs per iteration. Default 5.
    pub epochs: usize,
    /// What the network perceives: `stretch` (ENS) or `omniscient`. Default stretch.
    pub perception: Perception,
    /// Episode duration override, s.
    pub episode_duration: Option<f64>,
    /// Stop after this many iterations without improvement of the mean reward (0 = never).
    pub patience: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            scenario: "training-fast".into(),
            scene: None,
            iterations: 20,
            episodes: 10,
            percentile: 70.0,
            seed: 1,
            epochs: 5,
            perception: Perception::Stretch,
            episode_duration: None,
            patience: 0,
        }
    }
}

/// Arguments of `peristalsis train`.
#[derive(clap::Args)]
pub struct TrainArgs {
    /// Training configuration (TOML; fields of [`TrainConfig`]).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Scene: channel-2d, coarse-3d, lumen-3d, paper-3d.
    #[arg(long)]
    scene: Option<String>,
    /// Total iterations (with --resume: continue up to this total).
    #[arg(long)]
    iterations: Option<usize>,
    /// Episodes per iteration.
    #[arg(long)]
    episodes: Option<usize>,
    /// Episode duration, s (default: the scenario's, 5 s).
    #[arg(long)]
    episode_duration: Option<f64>,
    /// Train the omniscient baseline instead of the stretch-sensing network.
    #[arg(long)]
    omniscient: bool,
    /// Run seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Continue the run in --out from its last checkpoint.
    #[arg(long)]
    pub(crate) resume: bool,
    /// Output directory: policy.json, learning_curve.csv/.png/.svg, checkpoint.json.
    #[arg(long)]
    pub(crate) out: PathBuf,
    /// Spread every iteration's episodes over MPI ranks: `mpirun -np N peristalsis train
    /// --mpi ...` (a binary built with `--features mpi`; docs/distributed.md).
    #[arg(long)]
    pub(crate) mpi: bool,
    /// Testing the failure paths of `--mpi`: `RANK:ITERATION:exit` makes that rank exit
    /// abruptly when asked to run that iteration, `RANK:ITERATION:error` makes it report an
    /// error instead of its episodes.
    #[arg(long, hide = true)]
    pub(crate) mpi_fault: Option<String>,
}

/// Why a binary without the `mpi` feature refuses `train --mpi`.
#[cfg(not(feature = "mpi"))]
const NO_MPI: &str = "this peristalsis binary was built without MPI, so `train --mpi` is not available; \
rebuild it with `cargo build --release --features mpi` (needs an MPI library and libclang, on Debian: \
`apt-get install libopenmpi-dev openmpi-bin libclang-dev`) and start it with `mpirun -np N peristalsis train --mpi ...` \
(docs/distributed.md)";

#[cfg(feature = "mpi")]
use crate::distributed::train_mpi;

/// Without the `mpi` feature: the error saying how to get it.
#[cfg(not(feature = "mpi"))]
fn train_mpi(_: &TrainArgs) -> Result<Option<TrainOutcome>> {
    bail!(NO_MPI)
}

fn scene_kind(name: &str) -> Result<SceneKind> {
    Ok(match name {
        "channel-2d" => SceneKind::Channel2d,
        "coarse-3d" => SceneKind::Coarse3d,
        "lumen-3d" => SceneKind::Lumen3d,
        "paper-3d" => SceneKind::Paper3d,
        other => bail!("unknown scene `{other}`; valid: channel-2d, coarse-3d, lumen-3d, paper-3d"),
    })
}

/// The episode scenario, the world builder and the episode settings of a training config.
pub fn training_setup(cfg: &TrainConfig) -> Result<(Scenario, PeristalsisFactory)> {
    let scenario = training_scenario(cfg)?;
    let factory = training_factory(&scenario, cfg)?;
    Ok((scenario, factory))
}

/// The episode scenario of a training config: loaded, with the config's overrides, checked.
pub fn training_scenario(cfg: &TrainConfig) -> Result<Scenario> {
    let mut scenario = load_scenario(&cfg.scenario)?;
    if let Some(scene) = &cfg.scene {
        scenario.scene.kind = scene_kind(scene)?;
        scenario.scene.particles_per_ring = None;
    }
    if let Some(d) = cfg.episode_duration {
        scenario.duration = d;
    }
    scenario.validate()?;
    Ok(scenario)
}

/// The environment factory of a training scenario and config (no files read: the MPI ranks
/// build theirs from the scenario and config rank 0 sends).
pub fn training_factory(scenario: &Scenario, cfg: &TrainConfig) -> Result<PeristalsisFactory> {
    let (interval, rule) = match &scenario.wave {
        WaveSpec::Policy { decision_interval, delta_v, speed_min, speed_max, .. } => {
            (*decision_interval, SpeedRule { delta_v: *delta_v, speed_min: *speed_min, speed_max: *speed_max })
        }
        _ => bail!("scenario `{}` is not a policy scenario (wave.control must be \"policy\")", scenario.name),
    };
    let template = scenario.clone();
    let builder: WorldBuilder = Arc::new(move |viscosity| {
        let mut s = template.clone();
        s.liquid.viscosity = viscosity;
        s.build().map_err(|e| Box::new(e) as Box<dyn std::error::Error + Send + Sync>)
    });
    let settings = EpisodeSettings {
        duration: scenario.duration,
        settle: scenario.settle,
        decision_interval: interval,
        rule,
        sensors: Sensors::new(cfg.perception, None),
    };
    Ok(PeristalsisFactory { builder, settings, viscosity_range: (7.8e-3, 7.8e-1) })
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
    println!(
        "trained {} iterations ({}): last mean reward {:.3} cm/s -> {}",
        outcome.iterations,
        outcome.stop,
        100.0 * outcome.last_mean_reward,
        outcome.policy.display()
    );
    Ok(true)
}

/// The number of processes of the MPI job this process belongs to, when it is more than one
/// (read from what Open MPI, MPICH and Slurm's PMI put in the environment).
fn mpi_processes() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"].iter().filter_map(|v| std::env::var(v).ok()?.parse::<usize>().ok()).find(|&n| n > 1)
}

/// The training config of the command line: the `--config` file (or the defaults) with the
/// options' overrides, checked.
pub(crate) fn train_config(args: &TrainArgs) -> Result<TrainConfig> {
    let mut cfg: TrainConfig = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
            toml::from_str(&text).with_context(|| format!("parsing training config {}", path.display()))?
        }
        None => TrainConfig::default(),
    };
    if let Some(s) = &args.scene {
        cfg.scene = Some(s.clone());
    }
    if let Some(n) = args.iterations {
        cfg.iterations = n;
    }
    if let Some(m) = args.episodes {
        cfg.episodes = m;
    }
    if let Some(d) = args.episode_duration {
        cfg.episode_duration = Some(d);
    }
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    if args.omniscient {
        cfg.perception = Perception::Omniscient;
    }
    if cfg.iterations == 0 || cfg.episodes < 2 {
        bail!("need --iterations ≥ 1 and --episodes ≥ 2 (found {} and {})", cfg.iterations, cfg.episodes);
    }
    Ok(cfg)
}

/// What a training run produced.
#[derive(Debug, Clone)]
pub struct TrainOutcome {
    /// Iterations completed.
    pub iterations: usize,
    /// Why it stopped.
    pub stop: String,
    /// Mean episode reward (v_COM, m/s) of the last iteration.
    pub last_mean_reward: f64,
    /// Best mean episode reward of any iteration, m/s.
    pub best_mean_reward: f64,
    /// The policy file.
    pub policy: PathBuf,
}

/// Trains (or resumes) a policy into `out`: checkpoint after every iteration, learning
/// curve CSV and plot, `policy.json`.
pub fn train(cfg: &TrainConfig, out: &Path, resume: bool, progress: bool) -> Result<TrainOutcome> {
    let (scenario, factory) = training_setup(cfg)?;
    train_with(cfg, &scenario, &factory, out, resume, progress, &mut LocalExecutor)
}

/// [`train`] from a set-up made by [`training_setup`], with the rollouts of every iteration
/// run by `executor` (this process's threads, or MPI ranks).
pub fn train_with<X>(
    cfg: &TrainConfig,
    scenario: &Scenario,
    factory: &PeristalsisFactory,
    out: &Path,
    resume: bool,
    progress: bool,
    executor: &mut X,
) -> Result<TrainOutcome>
where
    X: RolloutExecutor<EntericPolicy, PeristalsisFactory>,
{
    let args_out = out;
    std::fs::create_dir_all(args_out).with_context(|| format!("creating {}", args_out.display()))?;
    let checkpoint = args_out.join("checkpoint.json");
    let mut trainer = if resume {
        let mut t: CemTrainer<EntericPolicy> =
            CemTrainer::resume(&checkpoint).with_context(|| format!("resuming from {}", checkpoint.display()))?;
        t.set_max_iterations(cfg.iterations)?;
        t
    } else {
        let sensors = match cfg.perception {
            Perception::Stretch => {
                let mut probe = Vec::new();
                let sim = scenario.build()?;
                sim.receiving_strains(&mut probe);
                NetworkConfig::ens(probe.len())
            }
            Perception::Omniscient => NetworkConfig::omniscient(1),
        };
        let policy = EntericPolicy::new(sensors, AdamParams::default(), cfg.seed)?;
        let config = CemConfig {
            seed: cfg.seed,
            episodes_per_iteration: cfg.episodes,
            elite_percentile: cfg.percentile,
            max_iterations: cfg.iterations,
            max_steps: ((scenario.duration / factory.settings.decision_interval).round() as usize).max(1) + 1,
            fit: FitOptions { epochs: cfg.epochs, batch_size: 10, shuffle: true },
            plateau: (cfg.patience > 0).then_some(PlateauStop { patience: cfg.patience, min_delta: 0.0 }),
            ..CemConfig::default()
        };
        CemTrainer::new(config, policy)?
    };
    let bar = if progress { indicatif::ProgressBar::new(cfg.iterations as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("train [{bar:40}] iteration {pos}/{len}  {msg}  elapsed {elapsed}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_position(trainer.completed_iterations() as u64);
    while trainer.completed_iterations() < cfg.iterations && trainer.stop_reason().is_none() {
        let rec = trainer.run_iteration_with(factory, executor)?.clone();
        trainer.save_checkpoint(&checkpoint)?;
        trainer.write_curve_csv(args_out.join("learning_curve.csv"))?;
        bar.set_position(trainer.completed_iterations() as u64);
        bar.set_message(format!("reward {:.3} cm/s (max {:.3}), μ = {}", 100.0 * rec.reward_mean, 100.0 * rec.reward_max, rec.context));
    }
    bar.finish_and_clear();
    trainer.policy().network.save(args_out.join("policy.json"))?;
    let curve = trainer.curve();
    let pts = |f: fn(&peristalsis_rl::IterationRecord) -> f64| curve.iter().map(|r| (r.iteration as f64, 100.0 * f(r))).collect::<Vec<_>>();
    line_chart(
        args_out.join("learning_curve"),
        &Chart {
            title: "cross-entropy training".into(),
            x_label: "iteration".into(),
            y_label: "episode v_COM [cm/s]".into(),
            series: vec![
                Series { name: "mean".into(), points: pts(|r| r.reward_mean), style: SeriesStyle::Line },
                Series { name: "max".into(), points: pts(|r| r.reward_max), style: SeriesStyle::Line },
                Series { name: "elite bound".into(), points: pts(|r| r.elite_bound), style: SeriesStyle::Line },
            ],
            ..Chart::default()
        },
    )?;
    Ok(TrainOutcome {
        iterations: trainer.completed_iterations(),
        stop: trainer.stop_reason().map_or("iteration limit".to_string(), |r| r.to_string()),
        last_mean_reward: curve.last().map_or(f64::NAN, |r| r.reward_mean),
        best_mean_reward: curve.iter().map(|r| r.reward_mean).fold(f64::NEG_INFINITY, f64::max),
        policy: args_out.join("policy.json"),
    })
}

/// Arguments of `peristalsis evaluate`.
#[derive(clap::Args)]
pub struct EvaluateArgs {
    /// The policy file.
    #[arg(long)]
    policy: PathBuf,
    /// A scene to evaluate on (with the training-fast episode setup), instead of a scenario.
    #[arg(long)]
    scene: Option<String>,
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
    let mut scenario = match (&args.scenario, &args.scene) {
        (Some(s), None) => load_scenario(s)?,
        (None, Some(scene)) => {
            let mut s = load_scenario("training-fast")?;
            s.scene.kind = scene_kind(scene)?;
            s.scene.particles_per_ring = None;
            s
        }
        (None, None) => bail!("give a scenario (file or preset) or --scene"),
        (Some(_), Some(_)) => bail!("give either a scenario or --scene, not both"),
    };
    if let WaveSpec::Policy { greedy, .. } = &mut scenario.wave {
        // Evaluation is greedy unless the scenario file says otherwise explicitly.
        if args.scene.is_some() {
            *greedy = true;
        }
    } else {
        bail!("scenario `{}` does not use wave.control = \"policy\"", scenario.name);
    }
    check_policy(&args.policy)?;
    let opts = ExecuteOptions { duration: args.duration, policy: Some(args.policy.clone()), snapshots: None, progress: true };
    let summary = execute(&scenario, &args.out, &opts)?;
    println!(
        "{}: plateau v_COM {:.3} cm/s, ε {:.2}%, mean v_WAVE {:.2} cm/s -> {}",
        scenario.name,
        100.0 * summary.plateau.v_com,
        100.0 * summary.plateau.strain,
        100.0 * summary.mean_wave_speed,
        args.out.display()
    );
    Ok(summary.error.is_none())
}

fn check_policy(path: &Path) -> Result<()> {
    peristalsis_enteric_nn::Network::load(path).with_context(|| format!("loading policy {}", path.display()))?;
    Ok(())
}
