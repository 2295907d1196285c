//! The cross-entropy method, deterministic, parallel and resumable.

use crate::env::EnvironmentFactory;
use crate::episode::Episode;
use crate::error::RlError;
use crate::executor::{iteration_context, LocalExecutor, Phase, RolloutBatch, RolloutExecutor};
use crate::percentile::percentile;
use crate::policy::{pairs, ActionSelection, Policy, TrainablePolicy};
use crate::rollout::{one_episode, Batch};
use crate::seed::{stream_seed, Stream};
use peristalsis_core::table::Table;
use peristalsis_enteric_nn::file::{read_versioned_json, write_atomic, write_versioned_json};
use peristalsis_enteric_nn::FitOptions;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Format tag of a CEM checkpoint file.
pub const CHECKPOINT_FORMAT: &str = "peristalsis-rl/cem-checkpoint";
/// Version of the checkpoint format this crate reads and writes.
pub const CHECKPOINT_FORMAT_VERSION: u32 = 1;

/// Stop when the iteration's mean reward has not improved for a while.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlateauStop {
    /// Iterations without improvement before stopping. Range ≥ 1.
    pub patience: usize,
    /// Smallest rise of the mean reward over the best so far that counts as an
    /// improvement, in reward units. Range ≥ 0.
    pub min_delta: f64,
}

/// Parameters of a CEM run (docs/model.md §5). Stored in every checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CemConfig {
    /// Run seed; every random stream derives from it ([`crate::seed`]). Default 0.
    pub seed: u64,
    /// Episodes M per iteration. Default 10 (the paper). Range ≥ 1.
    pub episodes_per_iteration: usize,
    /// Percentile of the rewards that bounds the elite from below (numpy's linear
    /// interpolation); episodes with reward ≥ the bound are elite. Default 70 (the elite
    /// 30 %). Range [0, 100].
    pub elite_percentile: f64,
    /// Iteration limit. Default 2000 (the paper's 20,000 episodes at M = 10). Range ≥ 1.
    pub max_iterations: usize,
    /// Decisions per episode at most (an episode still running is truncated). Default 1000.
    /// Range ≥ 1. (Peristalsis: 5 s at one decision per 0.1 s = 50.)
    pub max_steps: usize,
    /// How the elite is fitted: epochs, minibatch (default 10, the paper), shuffling.
    pub fit: FitOptions,
    /// Elite episodes carried into the next iteration's candidate pool (0 = off, the paper).
    /// When on, the bound is taken over this iteration's episodes plus the carried ones, and
    /// the best `elite_carry_over` elite episodes (by reward; earlier first on ties) carry on.
    /// Default 0.
    pub elite_carry_over: usize,
    /// Stop early on a plateau of the mean reward. Default none.
    pub plateau: Option<PlateauStop>,
    /// Stop once an iteration's mean reward reaches this value. Default none.
    pub target_reward: Option<f64>,
}

impl Default for CemConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            episodes_per_iteration: 10,
            elite_percentile: 70.0,
            max_iterations: 2000,
            max_steps: 1000,
            fit: FitOptions::default(),
            elite_carry_over: 0,
            plateau: None,
            target_reward: None,
        }
    }
}

impl CemConfig {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), RlError> {
        let bad = |field: &str, reason: String| Err(RlError::InvalidConfig { field: field.into(), reason });
        for (field, v) in [
            ("episodes_per_iteration", self.episodes_per_iteration),
            ("max_iterations", self.max_iterations),
            ("max_steps", self.max_steps),
        ] {
            if v == 0 {
                return bad(field, "must be at least 1".into());
            }
        }
        if !(0.0..=100.0).contains(&self.elite_percentile) {
            return bad("elite_percentile", format!("must be in [0, 100], found {}", self.elite_percentile));
        }
        self.fit.validate().map_err(|e| RlError::InvalidConfig { field: "fit".into(), reason: e.to_string() })?;
        if let Some(p) = self.plateau {
            if p.patience == 0 {
                return bad("plateau.patience", "must be at least 1".into());
            }
            if !(p.min_delta.is_finite() && p.min_delta >= 0.0) {
                return bad("plateau.min_delta", format!("must be finite and ≥ 0, found {}", p.min_delta));
            }
        }
        if let Some(t) = self.target_reward {
            if !t.is_finite() {
                return bad("target_reward", format!("must be finite, found {t}"));
            }
        }
        Ok(())
    }
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// `max_iterations` iterations ran.
    MaxIterations,
    /// The mean reward plateaued ([`PlateauStop`]).
    Plateau,
    /// The mean reward reached `target_reward`.
    TargetReached,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::MaxIterations => "iteration limit reached",
            StopReason::Plateau => "reward plateaued",
            StopReason::TargetReached => "target reward reached",
        })
    }
}

/// One row of the learning curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationRecord {
    /// Iteration (from 0).
    pub iteration: usize,
    /// The iteration's context as displayed (e.g. its viscosity).
    pub context: String,
    /// Mean return of this iteration's episodes.
    pub reward_mean: f64,
    /// Lowest return.
    pub reward_min: f64,
    /// Highest return.
    pub reward_max: f64,
    /// The elite bound (the percentile cut over the candidate pool).
    pub elite_bound: f64,
    /// Elite episodes fitted.
    pub elite_episodes: usize,
    /// `(observation, action)` pairs fitted.
    pub elite_samples: usize,
    /// Training loss of the elite fit (last epoch).
    pub loss: f64,
    /// Decisions taken by this iteration's episodes.
    pub steps: usize,
    /// Episodes of this iteration that the environment's guard ended early (they keep the
    /// reward earned before the trip). Absent in checkpoints written before it existed: 0.
    #[serde(default)]
    pub guard_trips: usize,
    /// Wall time of the iteration, s (the only field that differs between identical runs).
    pub wall_time_s: f64,
}

/// An elite episode kept for fitting and carry-over.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EliteEpisode {
    /// Iteration that produced it.
    pub iteration: usize,
    /// Its index within that iteration.
    pub episode: usize,
    /// Its return.
    pub reward: f64,
    /// Observations it acted on.
    pub observations: Vec<Vec<f64>>,
    /// Actions it took.
    pub actions: Vec<usize>,
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct PlateauState {
    best: Option<f64>,
    since_best: usize,
}

/// Where [`CemTrainer::train`] writes after every iteration (both atomically).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TrainOutputs {
    /// Checkpoint file (JSON), rewritten after every iteration.
    pub checkpoint: Option<PathBuf>,
    /// Learning-curve CSV, rewritten after every iteration.
    pub curve_csv: Option<PathBuf>,
}

#[derive(Serialize, Deserialize)]
#[serde(bound = "P: Serialize + serde::de::DeserializeOwned")]
struct CheckpointData<P> {
    config: CemConfig,
    completed_iterations: usize,
    policy: P,
    elite: Vec<EliteEpisode>,
    plateau: PlateauState,
    stop: Option<StopReason>,
    curve: Vec<IterationRecord>,
}

/// The cross-entropy method (docs/model.md §5).
///
/// Iteration `k`: draw the context from `Stream::Context(seed, k)`; run M episodes in
/// parallel, episode `i` reset with `Stream::EnvironmentReset(seed, k, i)` and sampling
/// actions from `Stream::Actions(seed, k, i)`; bound = the `elite_percentile`-th percentile
/// of the returns (with the carried elite, if any); elite = episodes with return ≥ bound;
/// fit the policy to the elite's `(observation, action)` pairs (shuffle seed
/// `Stream::Fit(seed, k)`). The rollouts go through a [`RolloutExecutor`] (this process's
/// rayon pool by default, [`CemTrainer::run_iteration_with`] for others). Nothing depends on
/// the thread count, the process count or on shared generator state, so the checkpointed
/// counters determine the rest of the run.
#[derive(Debug, Clone)]
pub struct CemTrainer<P> {
    config: CemConfig,
    policy: P,
    completed: usize,
    elite: Vec<EliteEpisode>,
    plateau: PlateauState,
    stop: Option<StopReason>,
    curve: Vec<IterationRecord>,
}

impl<P: TrainablePolicy> CemTrainer<P> {
    /// A new run from an initial policy.
    pub fn new(config: CemConfig, policy: P) -> Result<Self, RlError> {
        config.validate()?;
        Ok(Self { config, policy, completed: 0, elite: Vec::new(), plateau: PlateauState::default(), stop: None, curve: Vec::new() })
    }

    /// Resumes a run from a checkpoint written by [`CemTrainer::save_checkpoint`]; the run
    /// continues exactly as if it had not been interrupted.
    pub fn resume(path: impl AsRef<Path>) -> Result<Self, RlError> {
        let path = path.as_ref();
        let data: CheckpointData<P> = read_versioned_json(path, CHECKPOINT_FORMAT, CHECKPOINT_FORMAT_VERSION)?;
        let inconsistent = |reason: String| RlError::InconsistentCheckpoint { path: path.to_path_buf(), reason };
        data.config.validate().map_err(|e| inconsistent(e.to_string()))?;
        data.policy.validate_loaded(path).map_err(|e| inconsistent(e.to_string()))?;
        if data.curve.len() != data.completed_iterations {
            return Err(inconsistent(format!(
                "{} learning-curve rows for {} completed iterations",
                data.curve.len(),
                data.completed_iterations
            )));
        }
        Ok(Self {
            config: data.config,
            policy: data.policy,
            completed: data.completed_iterations,
            elite: data.elite,
            plateau: data.plateau,
            stop: data.stop,
            curve: data.curve,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CemConfig {
        &self.config
    }

    /// The current policy.
    pub fn policy(&self) -> &P {
        &self.policy
    }

    /// The current policy, consuming the trainer.
    pub fn into_policy(self) -> P {
        self.policy
    }

    /// Iterations completed.
    pub fn completed_iterations(&self) -> usize {
        self.completed
    }

    /// The learning curve so far, one row per iteration.
    pub fn curve(&self) -> &[IterationRecord] {
        &self.curve
    }

    /// The elite of the last iteration (the carried buffer when carry-over is on).
    pub fn elite(&self) -> &[EliteEpisode] {
        &self.elite
    }

    /// Why the run stopped, once it has.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.stop
    }

    /// Raises (or lowers) the iteration limit, e.g. to continue a finished run; a run that
    /// had stopped at its limit runs on if the new limit is higher.
    pub fn set_max_iterations(&mut self, max_iterations: usize) -> Result<(), RlError> {
        let config = CemConfig { max_iterations, ..self.config.clone() };
        config.validate()?;
        self.config = config;
        if self.stop == Some(StopReason::MaxIterations) && self.completed < max_iterations {
            self.stop = None;
        }
        Ok(())
    }

    /// Runs one iteration: rollouts, elite selection, fit. Errors if the run has stopped.
    ///
    /// The same as [`CemTrainer::iteration_context`], then [`run_iteration_episode`] for
    /// every episode index (in parallel here; a distributed runner may run them anywhere),
    /// then [`CemTrainer::complete_iteration`].
    pub fn run_iteration<F>(&mut self, factory: &F) -> Result<&IterationRecord, RlError>
    where
        F: EnvironmentFactory,
    {
        self.run_iteration_with(factory, &mut LocalExecutor)
    }

    /// [`run_iteration`](Self::run_iteration) with the rollouts run by `executor` (e.g.
    /// spread over processes): the executor runs the iteration's [`RolloutBatch`], the
    /// trainer updates from the episodes it returns ([`CemTrainer::complete_iteration`]).
    /// Any executor that honours the [`RolloutExecutor`] contract gives the same run, bit
    /// for bit.
    pub fn run_iteration_with<F, X>(&mut self, factory: &F, executor: &mut X) -> Result<&IterationRecord, RlError>
    where
        F: EnvironmentFactory,
        X: RolloutExecutor<P, F> + ?Sized,
    {
        let start = Instant::now();
        let context = self.iteration_context(factory)?;
        let (seed, k, m) = (self.config.seed, self.completed, self.config.episodes_per_iteration);
        let batch = RolloutBatch {
            phase: Phase::Training { seed, iteration: k },
            episodes: m,
            max_steps: self.config.max_steps,
            selection: ActionSelection::Sample,
        };
        let episodes = executor.run(&self.policy, factory, &context, &batch)?;
        if episodes.len() != m {
            return Err(RlError::Executor {
                phase: batch.phase.to_string(),
                reason: format!("the executor returned {} episodes for a batch of {m}", episodes.len()),
            });
        }
        self.complete_iteration(&context, episodes, start)
    }

    /// The context of the next iteration (`completed_iterations()`), drawn from
    /// `Stream::Context(seed, k)` ([`iteration_context`]). Errors if the run has stopped.
    pub fn iteration_context<F: EnvironmentFactory>(&self, factory: &F) -> Result<F::Context, RlError> {
        if let Some(reason) = self.stop {
            return Err(RlError::Finished { reason: reason.to_string() });
        }
        Ok(iteration_context(factory, self.config.seed, self.completed))
    }
    /// Finishes the next iteration from its episodes (index order, one per
    /// `episodes_per_iteration`, as [`run_iteration_episode`] returns them): elite
    /// selection, fit, learning-curve row, stop checks. `started` times the iteration.
    /// Errors, leaving the trainer unchanged, if the run has stopped, if the episode count
    /// is wrong, or if every episode ended by a guard trip ([`RlError::AllEpisodesTripped`]).
    pub fn complete_iteration(
        &mut self,
        context: &dyn std::fmt::Display,
        episodes: Vec<Episode>,
        started: Instant,
    ) -> Result<&IterationRecord, RlError> {
        if let Some(reason) = self.stop {
            return Err(RlError::Finished { reason: reason.to_string() });
        }
        let k = self.completed;
        let (seed, m) = (self.config.seed, self.config.episodes_per_iteration);
        if episodes.len() != m {
            return Err(RlError::InvalidConfig {
                field: "episodes_per_iteration".into(),
                reason: format!("iteration {k} got {} episodes for episodes_per_iteration = {m}", episodes.len()),
            });
        }
        let guard_trips = episodes.iter().filter(|e| e.tripped()).count();
        if guard_trips == m {
            let first = episodes[0].guard_trip.clone().unwrap_or_default();
            return Err(RlError::AllEpisodesTripped { iteration: k, episodes: m, first });
        }

        // Candidate pool: the carried elite (in its stored order), then this iteration's episodes.
        let carried = if self.config.elite_carry_over > 0 { self.elite.clone() } else { Vec::new() };
        let fresh = episodes.iter().enumerate().map(|(i, e)| EliteEpisode {
            iteration: k,
            episode: i,
            reward: e.total_reward,
            observations: e.observations.clone(),
            actions: e.actions.clone(),
        });
        let pool: Vec<EliteEpisode> = carried.into_iter().chain(fresh).collect();
        let rewards: Vec<f64> = pool.iter().map(|e| e.reward).collect();
        let bound = percentile(&rewards, self.config.elite_percentile)?;
        let mut elite: Vec<EliteEpisode> = pool.into_iter().filter(|e| e.reward >= bound).collect();

        let (obs, actions) = pairs(elite.iter().map(|e| (e.observations.as_slice(), e.actions.as_slice())));
        // Never empty: the bound is at most the best return and every episode has ≥ 1 step
        // (a reset failure is an error, a guard trip ends an episode after its first step).
        let fit_seed = stream_seed(Stream::Fit, seed, &[k as u64]);
        let loss =
            self.policy.fit(&obs, &actions, &self.config.fit, fit_seed).map_err(|e| RlError::Fit { iteration: k, source: Box::new(e) })?;
        if !loss.is_finite() {
            return Err(RlError::Fit { iteration: k, source: format!("non-finite loss {loss}").into() });
        }
        let elite_samples = obs.len();
        let elite_episodes = elite.len();
        if self.config.elite_carry_over > 0 {
            // Stable sort: ties keep pool order (older first), so the buffer is deterministic.
            elite.sort_by(|a, b| b.reward.total_cmp(&a.reward));
            elite.truncate(self.config.elite_carry_over);
        }
        self.elite = elite;

        let returns: Vec<f64> = episodes.iter().map(|e| e.total_reward).collect();
        let reward_mean = returns.iter().sum::<f64>() / m as f64;
        let record = IterationRecord {
            iteration: k,
            context: context.to_string(),
            reward_mean,
            reward_min: returns.iter().copied().fold(f64::INFINITY, f64::min),
            reward_max: returns.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            elite_bound: bound,
            elite_episodes,
            elite_samples,
            loss,
            steps: episodes.iter().map(Episode::len).sum(),
            guard_trips,
            wall_time_s: started.elapsed().as_secs_f64(),
        };
        self.completed += 1;
        self.update_stop(reward_mean);
        self.curve.push(record);
        Ok(self.curve.last().expect("just pushed"))
    }

    fn update_stop(&mut self, reward_mean: f64) {
        if let Some(p) = self.config.plateau {
            match self.plateau.best {
                Some(best) if reward_mean <= best + p.min_delta => self.plateau.since_best += 1,
                _ => self.plateau = PlateauState { best: Some(reward_mean), since_best: 0 },
            }
            if self.plateau.since_best >= p.patience {
                self.stop = Some(StopReason::Plateau);
            }
        }
        if self.config.target_reward.is_some_and(|t| reward_mean >= t) {
            self.stop = Some(StopReason::TargetReached);
        }
        if self.stop.is_none() && self.completed >= self.config.max_iterations {
            self.stop = Some(StopReason::MaxIterations);
        }
    }

    /// Runs iterations until the run stops, writing the checkpoint and then the learning
    /// curve after every iteration.
    pub fn train<F: EnvironmentFactory>(&mut self, factory: &F, outputs: &TrainOutputs) -> Result<StopReason, RlError> {
        if self.completed >= self.config.max_iterations && self.stop.is_none() {
            self.stop = Some(StopReason::MaxIterations);
        }
        while self.stop.is_none() {
            self.run_iteration(factory)?;
            self.write_outputs(outputs)?;
        }
        Ok(self.stop.expect("loop ends when stopped"))
    }

    /// Writes the checkpoint and the learning curve named in `outputs`.
    pub fn write_outputs(&self, outputs: &TrainOutputs) -> Result<(), RlError> {
        if let Some(path) = &outputs.checkpoint {
            self.save_checkpoint(path)?;
        }
        if let Some(path) = &outputs.curve_csv {
            self.write_curve_csv(path)?;
        }
        Ok(())
    }

    /// Writes a checkpoint atomically: configuration, policy (weights and optimiser state),
    /// counters, elite buffer, early-stop state, learning curve. The random streams are
    /// re-derived from the seed and the counters, so no generator state needs saving.
    pub fn save_checkpoint(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        let data = CheckpointData {
            config: self.config.clone(),
            completed_iterations: self.completed,
            policy: self.policy.clone(),
            elite: self.elite.clone(),
            plateau: self.plateau.clone(),
            stop: self.stop,
            curve: self.curve.clone(),
        };
        Ok(write_versioned_json(path.as_ref(), CHECKPOINT_FORMAT, CHECKPOINT_FORMAT_VERSION, &data)?)
    }

    /// Writes the learning curve as CSV, atomically.
    pub fn write_curve_csv(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        Ok(write_atomic(path.as_ref(), curve_csv(&self.curve).as_bytes())?)
    }
}

/// The learning curve as CSV text, one header line and one row per iteration.
pub fn curve_csv(curve: &[IterationRecord]) -> String {
    let mut table = Table::new([
        "iteration",
        "context",
        "reward_mean",
        "reward_min",
        "reward_max",
        "elite_bound",
        "elite_episodes",
        "elite_samples",
        "loss",
        "steps",
        "guard_trips",
        "wall_time_s",
    ]);
    for r in curve {
        table.push([
            r.iteration.to_string(),
            r.context.clone(),
            r.reward_mean.to_string(),
            r.reward_min.to_string(),
            r.reward_max.to_string(),
            r.elite_bound.to_string(),
            r.elite_episodes.to_string(),
            r.elite_samples.to_string(),
            r.loss.to_string(),
            r.steps.to_string(),
            r.guard_trips.to_string(),
            r.wall_time_s.to_string(),
        ]);
    }
    table.to_csv()
}

/// The `(reset, actions)` seeds of episode `episode` of training iteration `iteration`:
/// `Stream::EnvironmentReset(seed, k, i)` and `Stream::Actions(seed, k, i)`.
pub fn episode_seeds(seed: u64, iteration: usize, episode: usize) -> (u64, u64) {
    Phase::Training { seed, iteration }.episode_seeds(episode)
}

/// One training episode: episode `episode` of iteration `iteration` of a run configured by
/// `config`, under that iteration's `context` ([`CemTrainer::iteration_context`]), acting
/// with `policy` (sampled actions, at most `config.max_steps` decisions, seeds from
/// [`episode_seeds`]). It depends on nothing else, so any worker (a thread, another
/// process) that holds the same policy gives the same episode.
pub fn run_iteration_episode<P, F>(
    policy: &P,
    factory: &F,
    context: &F::Context,
    config: &CemConfig,
    iteration: usize,
    episode: usize,
) -> Result<Episode, RlError>
where
    P: Policy + ?Sized,
    F: EnvironmentFactory,
{
    let seeds = episode_seeds(config.seed, iteration, episode);
    let phase = format!("iteration {iteration}");
    let batch = Batch { phase: &phase, max_steps: config.max_steps, selection: ActionSelection::Sample };
    one_episode(policy, factory, context, &batch, episode, seeds)
}
