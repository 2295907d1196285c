//! Training the ENS-shaped network by the cross-entropy method (docs/model.md §5), and
//! evaluating a trained policy: what `peristalsis train` and `peristalsis evaluate` run.
//!
//! [`training_scenario`] and [`training_factory`] turn a [`TrainConfig`] into the episode set-up,
//! [`new_trainer`] makes the network and the CEM trainer, [`train_with`] runs the iterations
//! through any [`RolloutExecutor`] (this process's threads, or MPI ranks) with a progress bar,
//! checkpoints, the learning curve (CSV and chart) and the policy map.

pub use crate::evaluation::{evaluate, EvaluationOutcome, EvaluationTarget};
use crate::load_scenario;
use anyhow::{bail, Context, Result};
use peristalsis_enteric_nn::{AdamParams, FitOptions, Network, NetworkConfig};
use peristalsis_rl::{
    ActionSelection, CemConfig, CemTrainer, EntericPolicy, EnvironmentFactory, Episode, EvaluationConfig, LocalExecutor, PlateauStop,
    RlError, RolloutBatch, RolloutExecutor,
};
use peristalsis_scenarios::calibrated::environment::CalibratedSettings;
use peristalsis_scenarios::calibrated::{CalibratedFactory, Calibration};
use peristalsis_scenarios::control::{Perception, Sensors};
use peristalsis_scenarios::environment::{EpisodeSettings, InitialSpeed, PeristalsisFactory, Viscosity, WorldBuilder};
use peristalsis_scenarios::output::plot::{line_chart, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::write_atomic;
use peristalsis_scenarios::policy_map::{write_policy_map, InputRanges};
use peristalsis_scenarios::scenario::{Scenario, SceneKind, WaveSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The training configuration file (`--config`, TOML). Serialisable so that `train --mpi`
/// sends it to the other ranks.
///
/// The episode settings (`episode_duration`, `decision_interval`, `delta_v`,
/// `initial_speed`) default to the paper's protocol (docs/model.md §5: 5 s from rest, ±0.1 cm/s
/// every 0.1 s) and replace the scenario's `duration` and `wave.decision_interval` /
/// `wave.delta_v`; the speed range [`wave.speed_min`, `wave.speed_max`] stays the scenario's.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Scenario (file or preset) of one episode. Default `training-fast`.
    pub scenario: String,
    /// Scene override (`channel-2d`, `coarse-3d`, `lumen-3d`, `paper-3d`).
    pub scene: Option<SceneKind>,
    /// Total CEM iterations. Default 20.
    pub iterations: usize,
    /// Episodes per iteration M. Default 10 (docs/model.md §5).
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
    /// Train on the calibrated reduced-order environment of this calibration file (written by
    /// `peristalsis calibrate`) instead of the physics; the scenario then gives only the speed
    /// range. Default none.
    pub calibration: Option<PathBuf>,
    /// Every this many iterations, evaluate the policy greedily at each of the three
    /// viscosities of the paper (fixed seeds) on the training environment; the kept policy
    /// (`policy.json`) is the one with the best mean of those evaluations. 0 = never (then
    /// `policy.json` is the last iteration's). Default 0.
    pub evaluate_every: usize,
    /// Episodes of each greedy evaluation (reset seeds 0, 1, …: with random initial speeds,
    /// the same starts every time). Default 3; range ≥ 1.
    pub evaluation_episodes: usize,
    /// Write the checkpoint, the learning curve and the input ranges every this many
    /// iterations (and at the end). Default 1; range ≥ 1.
    pub checkpoint_every: usize,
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
            calibration: None,
            evaluate_every: 0,
            evaluation_episodes: 3,
            checkpoint_every: 1,
        }
    }
}

impl TrainConfig {
    /// Reads a training configuration file (TOML; missing fields take their defaults).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        toml::from_str(&text).with_context(|| format!("parsing training config {}", path.display()))
    }

    /// Checks every numeric field against its range, in which a run ends in bounded time; the
    /// error names the field and the range. The counts' upper ends are far above any real run
    /// and keep a typo from asking for a run that never ends (the default is 20 iterations
    /// of 10 episodes).
    pub fn validate(&self) -> Result<()> {
        let real = |field: &str, value: f64, range: String, ok: bool| -> Result<()> {
            if value.is_finite() && ok {
                Ok(())
            } else {
                bail!("training config: invalid {field} = {value}: valid range {range}")
            }
        };
        real("episode_duration", self.episode_duration, "(0, 1e6] s".into(), self.episode_duration > 0.0 && self.episode_duration <= 1e6)?;
        real(
            "decision_interval",
            self.decision_interval,
            format!("(0, episode_duration = {}] s", self.episode_duration),
            self.decision_interval > 0.0 && self.decision_interval <= self.episode_duration,
        )?;
        real("delta_v", self.delta_v, "(0, 1] m/s".into(), self.delta_v > 0.0 && self.delta_v <= 1.0)?;
        real("percentile", self.percentile, "[0, 100]".into(), (0.0..=100.0).contains(&self.percentile))?;
        for (field, value, min, max) in [
            ("iterations", self.iterations, 1, MAX_ITERATIONS),
            ("episodes", self.episodes, 2, MAX_EPISODES),
            ("epochs", self.epochs, 1, MAX_EPOCHS),
            ("patience", self.patience, 0, MAX_ITERATIONS),
            ("evaluate_every", self.evaluate_every, 0, MAX_ITERATIONS),
            ("evaluation_episodes", self.evaluation_episodes, 1, MAX_EPISODES),
            ("checkpoint_every", self.checkpoint_every, 1, MAX_ITERATIONS),
        ] {
            if !(min..=max).contains(&value) {
                bail!("training config: invalid {field} = {value}: valid range [{min}, {max}]");
            }
        }
        Ok(())
    }
}

/// Most CEM iterations of a training run (and the most of `patience`, `evaluate_every`,
/// `checkpoint_every`).
pub const MAX_ITERATIONS: usize = 1_000_000;
/// Most episodes of one iteration or one greedy evaluation.
pub const MAX_EPISODES: usize = 100_000;
/// Most fit epochs of one iteration.
pub const MAX_EPOCHS: usize = 100_000;

/// The episode set-up of a training config.
pub struct TrainingSetup {
    /// The episode scenario ([`training_scenario`]).
    pub scenario: Scenario,
    /// The environment factory: world builder and episode settings ([`training_factory`]).
    pub factory: PeristalsisFactory,
}

/// The episode scenario, the world builder and the episode settings of a training config.
pub fn training_setup(cfg: &TrainConfig) -> Result<TrainingSetup> {
    let scenario = training_scenario(cfg)?;
    let factory = training_factory(&scenario, cfg)?;
    Ok(TrainingSetup { scenario, factory })
}

/// The episode scenario of a training config: loaded, with the config's scene and episode
/// settings (duration, decision interval, Δv), checked.
pub fn training_scenario(cfg: &TrainConfig) -> Result<Scenario> {
    cfg.validate()?;
    let mut scenario = load_scenario(&cfg.scenario)?;
    if let Some(scene) = cfg.scene {
        scenario.scene.kind = scene;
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

/// Why a build without the `mpi` feature refuses distributed training, and how to get it.
pub const NO_MPI: &str = "this peristalsis binary was built without MPI, so `train --mpi` is not available; \
rebuild it with `cargo build --release --features mpi` (needs an MPI library and libclang, on Debian: \
`apt-get install libopenmpi-dev openmpi-bin libclang-dev`) and start it with `mpirun -np N peristalsis train --mpi ...` \
(docs/distributed.md)";

/// The number of processes of the MPI job this process belongs to, when it is more than one
/// (read from what Open MPI, MPICH and Slurm's PMI put in the environment).
pub fn mpi_processes() -> Option<usize> {
    ["OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"].iter().filter_map(|v| std::env::var(v).ok()?.parse::<usize>().ok()).find(|&n| n > 1)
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
    /// The best greedy evaluation (the kept policy's), when there were any.
    pub best_greedy: Option<GreedyRecord>,
    /// The policy file.
    pub policy: PathBuf,
}

/// The file (in the training directory) holding the range of every pooled input the
/// training episodes saw, for the policy map; rewritten after every iteration.
const INPUT_RANGES_FILE: &str = "input_ranges.json";

/// Trains (or resumes) a policy into `out`: checkpoint after every iteration, learning
/// curve CSV and plot, `policy.json`, and the policy map over the inputs the episodes saw.
/// With `calibration` set in the config, on the calibrated environment ([`calibrated_factory`]).
pub fn train(cfg: &TrainConfig, out: &Path, resume: bool, progress: bool) -> Result<TrainOutcome> {
    cfg.validate()?;
    if cfg.calibration.is_some() {
        let (factory, scenario) = calibrated_factory(cfg)?;
        let sensors = factory.settings.sensors;
        return train_loop(cfg, &factory, || new_trainer_for(cfg, &scenario, sensors), out, resume, progress, &mut LocalExecutor);
    }
    train_with(cfg, &training_setup(cfg)?, out, resume, progress, &mut LocalExecutor)
}

/// The calibrated environment of a training config with `calibration` set: the model of the
/// calibration file, the config's episode settings (its decision interval must be the
/// calibration's), the scenario's speed range, the paper's viscosity range. Also returns the
/// episode scenario.
pub fn calibrated_factory(cfg: &TrainConfig) -> Result<(CalibratedFactory, Scenario)> {
    let path = cfg.calibration.as_deref().context("training config: calibration is not set")?;
    let calibration = Calibration::load(path, None)?;
    if (cfg.decision_interval - calibration.model.decision_interval).abs() > 1e-12 {
        bail!(
            "training config: decision_interval = {} s, but calibration {} was fitted at {} s",
            cfg.decision_interval,
            path.display(),
            calibration.model.decision_interval
        );
    }
    if cfg.perception != Perception::Stretch {
        bail!("training config: perception = {:?}: the calibrated environment models the stretch sensors only", cfg.perception);
    }
    let scenario = training_scenario(cfg)?;
    let Some(rule) = scenario.wave.rule() else {
        bail!("scenario `{}` is not a policy scenario (wave.control must be \"policy\")", scenario.name)
    };
    cfg.initial_speed.validate("initial_speed", rule.speed_min, rule.speed_max).map_err(|e| anyhow::anyhow!("training config: {e}"))?;
    let settings =
        CalibratedSettings { duration: cfg.episode_duration, initial_speed: cfg.initial_speed, rule, sensors: calibration.sensors };
    let factory = CalibratedFactory {
        model: Arc::new(calibration.model),
        settings,
        viscosity_range: peristalsis_core::paper::TRAINING_VISCOSITY_RANGE,
    };
    // Fails here, not in the first episode, if the duration does not fit the model.
    factory.create(&Viscosity(peristalsis_core::paper::VISCOSITIES[0])).map_err(|e| anyhow::anyhow!("training config: {e}"))?;
    Ok((factory, scenario))
}

/// [`train`] from a set-up made by [`training_setup`], with the rollouts of every iteration
/// run by `executor` (this process's threads, or MPI ranks).
pub fn train_with<X>(
    cfg: &TrainConfig,
    setup: &TrainingSetup,
    out: &Path,
    resume: bool,
    progress: bool,
    executor: &mut X,
) -> Result<TrainOutcome>
where
    X: RolloutExecutor<EntericPolicy, PeristalsisFactory>,
{
    train_loop(cfg, &setup.factory, || new_trainer(cfg, &setup.scenario), out, resume, progress, executor)
}

/// The files of the greedy evaluations (in the training directory).
const GREEDY_FILE: &str = "greedy_curve.json";

/// One greedy evaluation during training: the mean return (v_COM, m/s) at each of
/// [`peristalsis_core::paper::VISCOSITIES`] and their mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GreedyRecord {
    /// Iterations completed when it was taken.
    pub iteration: usize,
    /// Mean greedy return at each viscosity, m/s.
    pub returns: Vec<f64>,
    /// Their mean, m/s.
    pub mean: f64,
}

/// The greedy evaluation of `policy` at the paper's three viscosities (fixed seeds).
pub fn greedy_evaluation<F>(policy: &EntericPolicy, factory: &F, cfg: &TrainConfig, iteration: usize) -> Result<GreedyRecord>
where
    F: EnvironmentFactory<Context = Viscosity>,
{
    let config = EvaluationConfig {
        episodes: cfg.evaluation_episodes,
        seed: 0,
        selection: ActionSelection::Greedy,
        max_steps: ((cfg.episode_duration / cfg.decision_interval).round() as usize).max(1) + 1,
    };
    let returns = peristalsis_core::paper::VISCOSITIES
        .iter()
        .map(|&mu| Ok(peristalsis_rl::evaluate(policy, factory, &Viscosity(mu), &config)?.mean()))
        .collect::<Result<Vec<f64>>>()?;
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    Ok(GreedyRecord { iteration, returns, mean })
}

/// The greedy records as CSV (m/s).
fn greedy_csv(records: &[GreedyRecord]) -> String {
    let mut table = peristalsis_core::table::Table::new(["iteration", "greedy_low", "greedy_mid", "greedy_high", "greedy_mean"]);
    for r in records {
        let mut row = vec![r.iteration.to_string()];
        row.extend(r.returns.iter().map(f64::to_string));
        row.push(r.mean.to_string());
        table.push(row);
    }
    table.to_csv()
}

/// The training loop of any environment whose context is the viscosity: iterations through
/// `executor`, checkpoints, the learning curve, the greedy evaluations and the kept policy.
#[allow(clippy::too_many_lines)]
fn train_loop<F, X>(
    cfg: &TrainConfig,
    factory: &F,
    fresh: impl FnOnce() -> Result<CemTrainer<EntericPolicy>>,
    out: &Path,
    resume: bool,
    progress: bool,
    executor: &mut X,
) -> Result<TrainOutcome>
where
    F: EnvironmentFactory<Context = Viscosity>,
    X: RolloutExecutor<EntericPolicy, F>,
{
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let checkpoint = out.join("checkpoint.json");
    let ranges_path = out.join(INPUT_RANGES_FILE);
    let greedy_path = out.join(GREEDY_FILE);
    let mut ranges = InputRanges::default();
    let mut greedy: Vec<GreedyRecord> = Vec::new();
    let mut trainer = if resume {
        let mut t: CemTrainer<EntericPolicy> =
            CemTrainer::resume(&checkpoint).with_context(|| format!("resuming from {}", checkpoint.display()))?;
        t.set_max_iterations(cfg.iterations)?;
        if let Ok(text) = std::fs::read_to_string(&ranges_path) {
            ranges = serde_json::from_str(&text).with_context(|| format!("parsing {}", ranges_path.display()))?;
        }
        if let Ok(text) = std::fs::read_to_string(&greedy_path) {
            greedy = serde_json::from_str(&text).with_context(|| format!("parsing {}", greedy_path.display()))?;
            greedy.retain(|r| r.iteration <= t.completed_iterations());
        }
        t
    } else {
        fresh()?
    };
    let perception = Perception::of_network(&trainer.policy().network);
    let bar = crate::progress::bar(
        progress,
        cfg.iterations as u64,
        "train [{bar:40}] iteration {pos}/{len}  {msg}  elapsed {elapsed}  ETA {eta}",
    );
    bar.set_position(trainer.completed_iterations() as u64);
    bar.set_message(format!("{} episodes an iteration, each building and settling its world", cfg.episodes));
    let save = |trainer: &CemTrainer<EntericPolicy>, ranges: &InputRanges, greedy: &[GreedyRecord]| -> Result<()> {
        trainer.save_checkpoint(&checkpoint)?;
        write_atomic(&ranges_path, serde_json::to_string_pretty(ranges)?.as_bytes())?;
        write_atomic(&greedy_path, serde_json::to_string(greedy)?.as_bytes())?;
        write_atomic(out.join("greedy_curve.csv"), greedy_csv(greedy).as_bytes())?;
        trainer.write_curve_csv(out.join("learning_curve.csv"))?;
        Ok(())
    };
    let best_mean = |greedy: &[GreedyRecord]| greedy.iter().map(|r| r.mean).fold(f64::NEG_INFINITY, f64::max);
    if cfg.evaluate_every > 0 && greedy.is_empty() {
        // The untrained start is a candidate too.
        let record = greedy_evaluation(trainer.policy(), factory, cfg, trainer.completed_iterations())?;
        trainer.policy().network.save(out.join("policy.json"))?;
        greedy.push(record);
    }
    while trainer.completed_iterations() < cfg.iterations && trainer.stop_reason().is_none() {
        let mut recording = Recording { inner: &mut *executor, ranges: &mut ranges, perception };
        let rec = trainer.run_iteration_with(factory, &mut recording)?.clone();
        let done = trainer.completed_iterations();
        if cfg.evaluate_every > 0 && done % cfg.evaluate_every == 0 {
            let record = greedy_evaluation(trainer.policy(), factory, cfg, done)?;
            if record.mean > best_mean(&greedy) {
                trainer.policy().network.save(out.join("policy.json"))?;
            }
            greedy.push(record);
        }
        if done % cfg.checkpoint_every == 0 || done >= cfg.iterations {
            save(&trainer, &ranges, &greedy)?;
        }
        bar.set_position(done as u64);
        bar.set_message(format!(
            "reward {:.3} cm/s (max {:.3}), {} trips, μ = {}{}",
            100.0 * rec.reward_mean,
            100.0 * rec.reward_max,
            rec.guard_trips,
            rec.context,
            greedy.last().map_or(String::new(), |g| format!(", greedy {:.3} cm/s", 100.0 * g.mean))
        ));
    }
    bar.finish_and_clear();
    save(&trainer, &ranges, &greedy)?;
    trainer.policy().network.save(out.join("policy_last.json"))?;
    if cfg.evaluate_every == 0 {
        trainer.policy().network.save(out.join("policy.json"))?;
    }
    let kept = Network::load(out.join("policy.json")).with_context(|| format!("reading {}/policy.json", out.display()))?;
    if !ranges.ranges.is_empty() {
        write_policy_map(&kept, perception, &ranges, out)?;
    }
    let curve = trainer.curve();
    let pts =
        |f: fn(&peristalsis_rl::IterationRecord) -> f64| curve.iter().map(|r| (r.iteration as f64 + 1.0, 100.0 * f(r))).collect::<Vec<_>>();
    let mut series = vec![
        Series { name: "mean".into(), points: pts(|r| r.reward_mean), style: SeriesStyle::Line },
        Series { name: "max".into(), points: pts(|r| r.reward_max), style: SeriesStyle::Line },
        Series { name: "elite bound".into(), points: pts(|r| r.elite_bound), style: SeriesStyle::Line },
    ];
    for (i, tag) in ["greedy, low μ", "greedy, mid μ", "greedy, high μ"].into_iter().enumerate() {
        if !greedy.is_empty() {
            let points = greedy.iter().map(|r| (r.iteration as f64, 100.0 * r.returns[i])).collect();
            series.push(Series { name: tag.into(), points, style: SeriesStyle::Line });
        }
    }
    line_chart(
        out.join("learning_curve"),
        &Chart {
            title: "cross-entropy training".into(),
            x_label: "iteration".into(),
            y_label: "episode v_COM [cm/s]".into(),
            series,
            ..Chart::default()
        },
    )?;
    let draws: Vec<(f64, f64)> = curve
        .iter()
        .filter_map(|r| r.context.split_whitespace().next()?.parse::<f64>().ok().map(|mu| (r.iteration as f64 + 1.0, mu.log10())))
        .collect();
    if !draws.is_empty() {
        line_chart(
            out.join("viscosity_draws"),
            &Chart {
                title: "each iteration's viscosity (log-uniform in [7.8e-3, 7.8e-1] Pa·s)".into(),
                x_label: "iteration".into(),
                y_label: "log10 μ [Pa·s]".into(),
                series: vec![Series { name: "drawn".into(), points: draws, style: SeriesStyle::Points }],
                ..Chart::default()
            },
        )?;
    }
    Ok(TrainOutcome {
        iterations: trainer.completed_iterations(),
        stop: trainer.stop_reason().map_or("iteration limit".to_string(), |r| r.to_string()),
        last_mean_reward: curve.last().map_or(f64::NAN, |r| r.reward_mean),
        best_mean_reward: curve.iter().map(|r| r.reward_mean).fold(f64::NEG_INFINITY, f64::max),
        best_greedy: greedy.iter().max_by(|a, b| a.mean.total_cmp(&b.mean)).cloned(),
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
    new_trainer_for(cfg, scenario, probe.len())
}

/// [`new_trainer`] for a scene whose receiving segment has `sensors` stretch sensors.
pub fn new_trainer_for(cfg: &TrainConfig, _scenario: &Scenario, sensors: usize) -> Result<CemTrainer<EntericPolicy>> {
    let inputs = cfg.perception.inputs(sensors);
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

/// An executor that passes the rollouts through and records the range of every input the
/// episodes saw (for the policy map).
struct Recording<'a, X> {
    inner: &'a mut X,
    ranges: &'a mut InputRanges,
    perception: Perception,
}

impl<F: EnvironmentFactory, X: RolloutExecutor<EntericPolicy, F>> RolloutExecutor<EntericPolicy, F> for Recording<'_, X> {
    fn run(
        &mut self,
        policy: &EntericPolicy,
        factory: &F,
        context: &F::Context,
        batch: &RolloutBatch,
    ) -> std::result::Result<Vec<Episode>, RlError> {
        let episodes = self.inner.run(policy, factory, context, batch)?;
        for obs in episodes.iter().flat_map(|e| &e.observations) {
            self.ranges.add(self.perception, obs);
        }
        Ok(episodes)
    }
}
