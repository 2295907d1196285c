//! `peristalsis train` and `peristalsis evaluate`: the ENS-shaped network learns the wave.

use crate::scenario_cmd::load_scenario;
use anyhow::{bail, Context, Result};
use peristalsis_enteric_nn::file::write_atomic;
use peristalsis_enteric_nn::{AdamParams, FitOptions, Network, NetworkConfig};
use peristalsis_rl::{CemConfig, CemTrainer, EntericPolicy, Episode, LocalExecutor, PlateauStop, RlError, RolloutBatch, RolloutExecutor};
use peristalsis_scenarios::control::{Perception, Sensors};
use peristalsis_scenarios::environment::{EpisodeSettings, InitialSpeed, PeristalsisFactory, WorldBuilder};
use peristalsis_scenarios::execute::{execute, ExecuteOptions};
use peristalsis_scenarios::output::plot::{line_chart, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::read_csv;
use peristalsis_scenarios::policy_map::{write_policy_map, InputRanges};
use peristalsis_scenarios::scenario::{Scenario, SceneKind, WaveSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The training configuration file (`--config`, TOML). Serialisable so that `train --mpi`
/// sends it to the other ranks.
///
/// The episode settings (`episode_duration`, `decision_interval`, `delta_v`,
/// `initial_speed`) default to the paper's protocol (model-spec 5: 5 s from rest, ±0.1 cm/s
/// every 0.1 s) and replace the scenario's `duration` and `wave.decision_interval` /
/// `wave.delta_v`; the speed range [`wave.speed_min`, `wave.speed_max`] stays the scenario's.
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
    /// What the network perceives: `stretch` (ENS), `omniscient` (content position relative
    /// to the wave; for a bolus scene) or `omniscient-motion` (position and the content's
    /// v_COM over the last decision interval; for a lumen full of liquid). Default stretch.
    pub perception: Perception,
    /// Episode duration after settling, s. Default 5 (the paper); range (0, 1e6], at least
    /// one decision interval.
    pub episode_duration: f64,
    /// Time between decisions, s. Default 0.1 (the paper); range (0, episode_duration].
    pub decision_interval: f64,
    /// Speed change of one increase/decrease action, m/s. Default 1e-3 (0.1 cm/s, the
    /// paper); range (0, 1].
    pub delta_v: f64,
    /// Wave speed at the start of each episode, m/s: a number, or `{ min = …, max = … }`
    /// drawn uniformly per episode (seeded by the run seed, iteration and episode index).
    /// Default 0 (from rest, the paper); range [wave.speed_min, wave.speed_max].
    pub initial_speed: InitialSpeed,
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
            episode_duration: 5.0,
            decision_interval: 0.1,
            delta_v: 1e-3,
            initial_speed: InitialSpeed::Fixed(0.0),
            patience: 0,
        }
    }
}

impl TrainConfig {
    /// Checks the episode settings; the error names the field and its limit.
    pub fn validate(&self) -> Result<()> {
        if !(self.episode_duration.is_finite() && self.episode_duration > 0.0 && self.episode_duration <= 1e6) {
            bail!("training config: episode_duration = {} s: must lie in (0, 1e6] s", self.episode_duration);
        }
        if !(self.decision_interval.is_finite() && self.decision_interval > 0.0 && self.decision_interval <= self.episode_duration) {
            bail!(
                "training config: decision_interval = {} s: must lie in (0, episode_duration = {}] s",
                self.decision_interval,
                self.episode_duration
            );
        }
        if !(self.delta_v.is_finite() && self.delta_v > 0.0 && self.delta_v <= 1.0) {
            bail!("training config: delta_v = {} m/s: must lie in (0, 1] m/s", self.delta_v);
        }
        if self.iterations == 0 || self.episodes < 2 {
            bail!("training config: need iterations ≥ 1 and episodes ≥ 2 (found {} and {})", self.iterations, self.episodes);
        }
        Ok(())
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
    /// Episode duration, s (default 5, the paper).
    #[arg(long)]
    episode_duration: Option<f64>,
    /// Initial wave speed of every episode, m/s: `V`, or `MIN:MAX` drawn uniformly per
    /// episode (default 0: from rest, the paper).
    #[arg(long, value_parser = parse_initial_speed)]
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

fn parse_initial_speed(text: &str) -> std::result::Result<InitialSpeed, String> {
    let num = |t: &str| t.trim().parse::<f64>().map_err(|e| format!("`{t}`: {e} (give V or MIN:MAX in m/s)"));
    match text.split_once(':') {
        Some((a, b)) => Ok(InitialSpeed::Uniform { min: num(a)?, max: num(b)? }),
        None => Ok(InitialSpeed::Fixed(num(text)?)),
    }
}

/// The episode scenario, the world builder and the episode settings of a training config.
pub fn training_setup(cfg: &TrainConfig) -> Result<(Scenario, PeristalsisFactory)> {
    let scenario = training_scenario(cfg)?;
    let factory = training_factory(&scenario, cfg)?;
    Ok((scenario, factory))
}

/// The episode scenario of a training config: loaded, with the config's scene and episode
/// settings (duration, decision interval, Δv), checked.
pub fn training_scenario(cfg: &TrainConfig) -> Result<Scenario> {
    cfg.validate()?;
    let mut scenario = load_scenario(&cfg.scenario)?;
    if let Some(scene) = &cfg.scene {
        scenario.scene.kind = scene_kind(scene)?;
        scenario.scene.particles_per_ring = None;
    }
    scenario.duration = cfg.episode_duration;
    match &mut scenario.wave {
        WaveSpec::Policy { decision_interval, delta_v, .. } => {
            *decision_interval = cfg.decision_interval;
            *delta_v = cfg.delta_v;
        }
        _ => bail!("scenario `{}` is not a policy scenario (wave.control must be \"policy\")", scenario.name),
    }
    scenario.validate()?;
    Ok(scenario)
}

/// The environment factory of a training scenario and config (no files read: the MPI ranks
/// build theirs from the scenario and config rank 0 sends).
pub fn training_factory(scenario: &Scenario, cfg: &TrainConfig) -> Result<PeristalsisFactory> {
    let Some(rule) = scenario.wave.rule() else {
        bail!("scenario `{}` is not a policy scenario (wave.control must be \"policy\")", scenario.name)
    };
    cfg.initial_speed.validate("initial_speed", rule.speed_min, rule.speed_max).map_err(|e| anyhow::anyhow!("training config: {e}"))?;
    let template = scenario.clone();
    let builder: WorldBuilder = Arc::new(move |viscosity| {
        let mut s = template.clone();
        s.liquid.viscosity = viscosity;
        s.build().map_err(|e| Box::new(e) as Box<dyn std::error::Error + Send + Sync>)
    });
    let settings = EpisodeSettings {
        duration: scenario.duration,
        settle: scenario.settle,
        decision_interval: cfg.decision_interval,
        initial_speed: cfg.initial_speed,
        rule,
        sensors: Sensors::new(cfg.perception, None),
    };
    Ok(PeristalsisFactory { builder, settings, viscosity_range: peristalsis_core::paper::TRAINING_VISCOSITY_RANGE })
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
        cfg.episode_duration = d;
    }
    if let Some(v) = args.initial_speed {
        cfg.initial_speed = v;
    }
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    if args.omniscient {
        cfg.perception = Perception::OmniscientMotion;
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

/// The file (in the training directory) holding the range of every pooled input the
/// training episodes saw, for the policy map; rewritten after every iteration.
const INPUT_RANGES_FILE: &str = "input_ranges.json";

/// Trains (or resumes) a policy into `out`: checkpoint after every iteration, learning
/// curve CSV and plot, `policy.json`, and the policy map over the inputs the episodes saw.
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
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let checkpoint = out.join("checkpoint.json");
    let ranges_path = out.join(INPUT_RANGES_FILE);
    let mut ranges = InputRanges::default();
    let mut trainer = if resume {
        let mut t: CemTrainer<EntericPolicy> =
            CemTrainer::resume(&checkpoint).with_context(|| format!("resuming from {}", checkpoint.display()))?;
        t.set_max_iterations(cfg.iterations)?;
        if let Ok(text) = std::fs::read_to_string(&ranges_path) {
            ranges = serde_json::from_str(&text).with_context(|| format!("parsing {}", ranges_path.display()))?;
        }
        t
    } else {
        new_trainer(cfg, scenario)?
    };
    let perception = Perception::of_network(&trainer.policy().network);
    let bar = if progress { indicatif::ProgressBar::new(cfg.iterations as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("train [{bar:40}] iteration {pos}/{len}  {msg}  elapsed {elapsed}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_position(trainer.completed_iterations() as u64);
    while trainer.completed_iterations() < cfg.iterations && trainer.stop_reason().is_none() {
        let mut recording = Recording { inner: &mut *executor, ranges: &mut ranges, perception };
        let rec = trainer.run_iteration_with(factory, &mut recording)?.clone();
        trainer.save_checkpoint(&checkpoint)?;
        write_atomic(&ranges_path, serde_json::to_string_pretty(&ranges)?.as_bytes())?;
        trainer.write_curve_csv(out.join("learning_curve.csv"))?;
        bar.set_position(trainer.completed_iterations() as u64);
        bar.set_message(format!(
            "reward {:.3} cm/s (max {:.3}), {} trips, μ = {}",
            100.0 * rec.reward_mean,
            100.0 * rec.reward_max,
            rec.guard_trips,
            rec.context
        ));
    }
    bar.finish_and_clear();
    trainer.policy().network.save(out.join("policy.json"))?;
    if !ranges.ranges.is_empty() {
        write_policy_map(&trainer.policy().network, perception, &ranges, out)?;
    }
    let curve = trainer.curve();
    let pts = |f: fn(&peristalsis_rl::IterationRecord) -> f64| curve.iter().map(|r| (r.iteration as f64, 100.0 * f(r))).collect::<Vec<_>>();
    line_chart(
        out.join("learning_curve"),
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
        policy: out.join("policy.json"),
    })
}

/// A fresh trainer for a training config: the network its perception asks for (seeded, with
/// the input scales), the CEM settings of the config (episodes, elite, epochs, the decision
/// count of one episode, the plateau stop). `scenario` is the config's episode scenario
/// ([`training_scenario`]), built once to count the sensors.
pub fn new_trainer(cfg: &TrainConfig, scenario: &Scenario) -> Result<CemTrainer<EntericPolicy>> {
    let mut probe = Vec::new();
    scenario.build()?.receiving_strains(&mut probe);
    let inputs = cfg.perception.inputs(probe.len());
    let shape = match cfg.perception {
        Perception::Stretch => NetworkConfig::ens(inputs),
        Perception::Omniscient | Perception::OmniscientMotion => NetworkConfig::omniscient(inputs),
    };
    let network = Network::new(shape, cfg.seed)?.with_normalisation(cfg.perception.normalisation())?;
    let policy = EntericPolicy::from_network(network, AdamParams::default())?;
    let config = CemConfig {
        seed: cfg.seed,
        episodes_per_iteration: cfg.episodes,
        elite_percentile: cfg.percentile,
        max_iterations: cfg.iterations,
        max_steps: ((cfg.episode_duration / cfg.decision_interval).round() as usize).max(1) + 1,
        fit: FitOptions { epochs: cfg.epochs, batch_size: 10, shuffle: true },
        plateau: (cfg.patience > 0).then_some(PlateauStop { patience: cfg.patience, min_delta: 0.0 }),
        ..CemConfig::default()
    };
    Ok(CemTrainer::new(config, policy)?)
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
    let network = check_policy(&args.policy)?;
    let opts = ExecuteOptions { duration: args.duration, policy: Some(args.policy.clone()), snapshots: None, progress: true };
    let summary = execute(&scenario, &args.out, &opts)?;
    // The policy map over the inputs this run's decisions saw (decisions.csv columns 3..).
    let (_, rows) = read_csv(args.out.join("decisions.csv")).with_context(|| format!("reading {}/decisions.csv", args.out.display()))?;
    let mut ranges = InputRanges::default();
    for row in &rows {
        ranges.add_features(&row[3..]);
    }
    if !ranges.ranges.is_empty() {
        write_policy_map(&network, Perception::of_network(&network), &ranges, &args.out)?;
    }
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

fn check_policy(path: &Path) -> Result<Network> {
    Network::load(path).with_context(|| format!("loading policy {}", path.display()))
}

/// An executor that passes the rollouts through and records the range of every input the
/// episodes saw (for the policy map).
struct Recording<'a, X> {
    inner: &'a mut X,
    ranges: &'a mut InputRanges,
    perception: Perception,
}

impl<X: RolloutExecutor<EntericPolicy, PeristalsisFactory>> RolloutExecutor<EntericPolicy, PeristalsisFactory> for Recording<'_, X> {
    fn run(
        &mut self,
        policy: &EntericPolicy,
        factory: &PeristalsisFactory,
        context: &<PeristalsisFactory as peristalsis_rl::EnvironmentFactory>::Context,
        batch: &RolloutBatch,
    ) -> std::result::Result<Vec<Episode>, RlError> {
        let episodes = self.inner.run(policy, factory, context, batch)?;
        for obs in episodes.iter().flat_map(|e| &e.observations) {
            self.ranges.add(self.perception, obs);
        }
        Ok(episodes)
    }
}
