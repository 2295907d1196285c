//! Reinforcement learning for the peristalsis model: an environment contract, a policy
//! contract, and the cross-entropy method (CEM) that trains the ENS network.
//!
//! # The cross-entropy method
//!
//! Each iteration `k` (docs/model.md §5):
//! 1. draw a context `c_k` (e.g. a viscosity) from a stream seeded by `(seed, k)`;
//! 2. run M episodes in parallel, actions sampled `aₜ ~ π(· | oₜ)`, return `Gᵢ = Σₜ rₜ`;
//! 3. bound `b = P_q(G₁, …, G_M)`, the q-th percentile by numpy's linear interpolation
//!    ([`percentile`]); elite `E = {i : Gᵢ ≥ b}` (q = 70: the best 30 %);
//! 4. fit π to the elite's `(oₜ, aₜ)` pairs by minimising `−Σ log π(aₜ | oₜ)`
//!    (categorical cross-entropy, Adam, minibatch 10).
//!
//! Runs stop at an iteration limit, on a plateau of the mean return, or at a target return.
//! Every random stream is seeded by a SplitMix64 hash of `(stream, seed, iteration,
//! episode)` ([`seed`]), so a run is bit-identical for any thread count, and a checkpoint
//! (policy with optimiser state, counters, elite buffer, curve) resumes it exactly.
//!
//! # The contracts
//!
//! * [`Environment`]: `reset(seed) -> Observation`, `step(action) -> Step { obs, reward,
//!   terminated, truncated }`, both fallible with the environment's own error type.
//! * [`EnvironmentFactory`]: a context per iteration, a fresh environment per episode.
//! * [`Policy`] (action probabilities) and [`TrainablePolicy`] (fit to pairs, serialisable),
//!   implemented by [`EntericPolicy`] (the `peristalsis-enteric-nn` network with Adam).
//! * [`RolloutExecutor`]: where step 2 runs. [`LocalExecutor`] (rayon, the default) or any
//!   other that returns the same episodes, e.g. one spreading [`block`]s of the
//!   [`RolloutBatch`] over processes ([`CemTrainer::run_iteration_with`]); the batch is plain
//!   data and the context re-derivable ([`iteration_context`]), so a remote process needs
//!   nothing else.
//!
//! ```
//! use peristalsis_enteric_nn::{AdamParams, FitOptions, NetworkConfig};
//! use peristalsis_rl::toy::{TargetSpeedConfig, TargetSpeedFactory};
//! use peristalsis_rl::{CemConfig, CemTrainer, EntericPolicy, TrainOutputs};
//!
//! let factory = TargetSpeedFactory { config: TargetSpeedConfig::default(), min_target: 6, max_target: 12 };
//! let policy = EntericPolicy::new(NetworkConfig::ens(8), AdamParams::default(), 1).unwrap();
//! let config = CemConfig { max_iterations: 3, episodes_per_iteration: 8, ..CemConfig::default() };
//! let mut trainer = CemTrainer::new(config, policy).unwrap();
//! trainer.train(&factory, &TrainOutputs::default()).unwrap();
//! assert_eq!(trainer.curve().len(), 3);
//! ```
#![warn(missing_docs)]

mod cem;
mod env;
mod episode;
mod error;
mod evaluate;
mod executor;
mod percentile;
mod policy;
mod rollout;
pub mod seed;
pub mod threshold;
pub mod toy;

pub use cem::{
    curve_csv, episode_seeds, run_iteration_episode, CemConfig, CemTrainer, EliteEpisode, IterationRecord, PlateauStop, StopReason,
    TrainOutputs, CHECKPOINT_FORMAT, CHECKPOINT_FORMAT_VERSION,
};
pub use env::{Environment, EnvironmentFactory, FnFactory, NoContext, Observation, Step};
pub use episode::{run_episode, Episode};
pub use error::{BoxError, EpisodeError, RlError};
pub use evaluate::{evaluate, Evaluation, EvaluationConfig};
pub use executor::{block, iteration_context, LocalExecutor, Phase, RolloutBatch, RolloutExecutor};
pub use percentile::percentile;
pub use policy::{argmax, select_action, ActionSelection, EntericPolicy, Policy, TrainablePolicy, UniformPolicy};

/// Re-exported: the network crate this crate trains.
pub use peristalsis_enteric_nn as nn;
