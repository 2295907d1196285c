//! Error types of the crate.

use peristalsis_enteric_nn::FileError;
use std::path::PathBuf;

/// A boxed error from an environment or a policy.
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why an episode stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// The environment failed (in `reset` or `step`).
    #[error("environment failed at step {step}: {source}")]
    Environment {
        /// Decision step (0 = during `reset`).
        step: usize,
        /// The environment's error.
        #[source]
        source: BoxError,
    },
    /// The policy failed to evaluate an observation.
    #[error("policy failed at step {step}: {source}")]
    Policy {
        /// Decision step.
        step: usize,
        /// The policy's error.
        #[source]
        source: BoxError,
    },
    /// The policy returned something that is not a probability distribution over the
    /// environment's actions.
    #[error("policy output at step {step} is not a distribution over {actions} actions: {reason}")]
    BadProbabilities {
        /// Decision step.
        step: usize,
        /// Actions of the environment.
        actions: usize,
        /// What is wrong.
        reason: String,
    },
    /// The environment returned a NaN or infinite reward.
    #[error("non-finite reward {reward} at step {step}")]
    NonFiniteReward {
        /// Decision step.
        step: usize,
        /// The reward.
        reward: f64,
    },
}

/// Why training or evaluation failed.
#[derive(Debug, thiserror::Error)]
pub enum RlError {
    /// A configuration field is out of its valid range.
    #[error("invalid configuration: {field}: {reason}")]
    InvalidConfig {
        /// The field, e.g. `"elite_percentile"`.
        field: String,
        /// What is wrong and what range is valid.
        reason: String,
    },
    /// An episode failed.
    #[error("episode {episode} of {phase}: {source}")]
    Episode {
        /// `"iteration <n>"` or `"evaluation"`.
        phase: String,
        /// Episode index within the iteration or evaluation.
        episode: usize,
        /// What went wrong.
        #[source]
        source: EpisodeError,
    },
    /// The factory could not build an environment.
    #[error("creating the environment of episode {episode} of {phase}: {source}")]
    EnvironmentCreation {
        /// `"iteration <n>"` or `"evaluation"`.
        phase: String,
        /// Episode index.
        episode: usize,
        /// The factory's error.
        #[source]
        source: BoxError,
    },
    /// The rollout executor failed for a reason of its own (e.g. a remote process's error,
    /// or a batch returned short); an episode's own failure is [`RlError::Episode`].
    #[error("running the episodes of {phase}: {reason}")]
    Executor {
        /// `"iteration <n>"` or `"evaluation"`.
        phase: String,
        /// What went wrong, and where (e.g. `"rank 2 of 4: episode 7 of iteration 3: …"`).
        reason: String,
    },
    /// Fitting the policy to the elite failed.
    #[error("fitting the elite of iteration {iteration}: {source}")]
    Fit {
        /// Iteration.
        iteration: usize,
        /// The policy's error.
        #[source]
        source: BoxError,
    },
    /// Every episode of an iteration ended by a guard trip: nothing to select an elite from
    /// that would not teach the policy to trip (the policy, or the episode settings, drive
    /// the environment out of its valid range everywhere).
    #[error(
        "all {episodes} episodes of iteration {iteration} ended by a guard trip (first: episode 0: {first}); \
         training stops: the episode settings (initial speed, Δv, duration) or the scene drive every episode out of its valid range"
    )]
    AllEpisodesTripped {
        /// Iteration.
        iteration: usize,
        /// Episodes of the iteration.
        episodes: usize,
        /// The guard's message for episode 0.
        first: String,
    },
    /// `run_iteration` was called on a finished run.
    #[error("the run has already stopped ({reason})")]
    Finished {
        /// Why it stopped.
        reason: String,
    },
    /// A checkpoint parsed but is inconsistent (edited, or a policy of another shape).
    #[error("{path}: inconsistent checkpoint: {reason}")]
    InconsistentCheckpoint {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        reason: String,
    },
    /// Reading or writing a file failed (names the file).
    #[error(transparent)]
    File(#[from] FileError),
}
