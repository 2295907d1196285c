//! Where the episodes of an iteration run: the boundary between the cross-entropy method
//! and the machinery that executes its rollouts.
//!
//! A CEM iteration is two halves: *run these episodes* (a [`RolloutBatch`]: M episodes of one
//! policy under one context, episode `i` seeded from the [`Phase`] and `i` alone) and
//! *update from the gathered episodes* (elite, fit, curve: [`crate::CemTrainer`]). The first
//! half goes through a [`RolloutExecutor`]; [`LocalExecutor`] runs the batch on this
//! process's rayon pool, and a distributed executor (the binary's MPI one) can hand
//! [`block`]s of it to other processes, which rebuild the context with
//! [`iteration_context`] and run their block with [`RolloutBatch::run`]. Because every
//! episode's streams derive from `(seed, iteration, episode)`, any split gives the same
//! episodes, bit for bit.

use crate::env::EnvironmentFactory;
use crate::episode::Episode;
use crate::error::RlError;
use crate::policy::{ActionSelection, Policy};
use crate::rollout::{rollouts, Batch};
use crate::seed::{stream_seed, Stream};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::Range;

/// What a batch of episodes belongs to, which fixes every episode's random streams.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Training iteration `iteration` of the run seeded `seed`: episode `i` resets with
    /// `Stream::EnvironmentReset(seed, iteration, i)` and samples with
    /// `Stream::Actions(seed, iteration, i)`.
    Training {
        /// Run seed.
        seed: u64,
        /// Iteration (from 0).
        iteration: usize,
    },
    /// An evaluation seeded `seed`: `Stream::EvaluationReset(seed, i)`,
    /// `Stream::EvaluationActions(seed, i)`.
    Evaluation {
        /// Evaluation seed.
        seed: u64,
    },
}

impl Phase {
    /// `(reset seed, action seed)` of episode `episode`.
    pub fn episode_seeds(&self, episode: usize) -> (u64, u64) {
        let i = episode as u64;
        match *self {
            Phase::Training { seed, iteration } => {
                let k = iteration as u64;
                (stream_seed(Stream::EnvironmentReset, seed, &[k, i]), stream_seed(Stream::Actions, seed, &[k, i]))
            }
            Phase::Evaluation { seed } => {
                (stream_seed(Stream::EvaluationReset, seed, &[i]), stream_seed(Stream::EvaluationActions, seed, &[i]))
            }
        }
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Phase::Training { iteration, .. } => write!(f, "iteration {iteration}"),
            Phase::Evaluation { .. } => f.write_str("evaluation"),
        }
    }
}

/// The context of training iteration `iteration` of the run seeded `seed`: drawn by the
/// factory from `Stream::Context(seed, iteration)`, so any process re-derives it.
pub fn iteration_context<F: EnvironmentFactory>(factory: &F, seed: u64, iteration: usize) -> F::Context {
    let mut rng = StdRng::seed_from_u64(stream_seed(Stream::Context, seed, &[iteration as u64]));
    factory.context(iteration, &mut rng)
}

/// A batch of episodes to run: episodes `0..episodes` of one policy under one context, at
/// most `max_steps` decisions each, seeded by `phase`. Plain data, so it can be sent to
/// another process with the policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct RolloutBatch {
    /// What the episodes belong to (fixes their seeds).
    pub phase: Phase,
    /// Episodes in the batch.
    pub episodes: usize,
    /// Decisions per episode at most.
    pub max_steps: usize,
    /// Sampled (training) or greedy actions.
    pub selection: ActionSelection,
}

impl RolloutBatch {
    /// Runs the episodes `range` of the batch on this process, in parallel on rayon's pool;
    /// they come back in episode order whatever the thread count. On failure, the error of
    /// the first failing episode in the range (in episode order).
    pub fn run<P, F>(&self, policy: &P, factory: &F, context: &F::Context, range: Range<usize>) -> Result<Vec<Episode>, RlError>
    where
        P: Policy + ?Sized,
        F: EnvironmentFactory,
    {
        let phase = self.phase;
        let name = phase.to_string();
        let batch = Batch { phase: &name, max_steps: self.max_steps, selection: self.selection };
        rollouts(policy, factory, context, range, &batch, |i| phase.episode_seeds(i))
    }
}

/// The contiguous block of `episodes` episodes that part `part` of `parts` runs: the first
/// `episodes % parts` parts run one episode more than the others (`⌈M/N⌉` or `⌊M/N⌋`), and
/// the blocks in part order are the episodes in order.
pub fn block(part: usize, parts: usize, episodes: usize) -> Range<usize> {
    assert!(part < parts, "part {part} of {parts}");
    let (base, extra) = (episodes / parts, episodes % parts);
    let start = part * base + part.min(extra);
    start..start + base + usize::from(part < extra)
}

/// Runs the episodes of a batch somewhere and returns all of them, in episode order.
///
/// An implementation may split the batch across threads, processes or machines, but must
/// return exactly what [`LocalExecutor`] would: episode `i` run by
/// [`RolloutBatch::run`] with the given policy and context. Errors should name the episode
/// (the first failing one in episode order) and, for remote work, where it ran.
pub trait RolloutExecutor<P: ?Sized, F: EnvironmentFactory> {
    /// Runs `batch.episodes` episodes of `policy` under `context`.
    fn run(&mut self, policy: &P, factory: &F, context: &F::Context, batch: &RolloutBatch) -> Result<Vec<Episode>, RlError>;
}

/// Runs every episode on this process, in parallel on rayon's pool (the default).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LocalExecutor;

impl<P: Policy + ?Sized, F: EnvironmentFactory> RolloutExecutor<P, F> for LocalExecutor {
    fn run(&mut self, policy: &P, factory: &F, context: &F::Context, batch: &RolloutBatch) -> Result<Vec<Episode>, RlError> {
        batch.run(policy, factory, context, 0..batch.episodes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cover_the_episodes_in_order_and_differ_by_at_most_one() {
        for episodes in 0..20 {
            for parts in 1..7 {
                let blocks: Vec<Range<usize>> = (0..parts).map(|p| block(p, parts, episodes)).collect();
                let all: Vec<usize> = blocks.iter().cloned().flatten().collect();
                assert_eq!(all, (0..episodes).collect::<Vec<_>>(), "M = {episodes}, N = {parts}");
                let (lo, hi) = (blocks.iter().map(|b| b.len()).min().unwrap(), blocks.iter().map(|b| b.len()).max().unwrap());
                assert!(hi - lo <= 1, "M = {episodes}, N = {parts}: {blocks:?}");
            }
        }
        assert_eq!(block(0, 2, 5), 0..3);
        assert_eq!(block(1, 2, 5), 3..5);
        assert_eq!(block(2, 3, 5), 4..5);
    }

    /// The phase's seeds are the ones the trainer documented before the executor existed.
    #[test]
    fn training_seeds_are_the_documented_streams() {
        let p = Phase::Training { seed: 9, iteration: 4 };
        assert_eq!(p.episode_seeds(3), (stream_seed(Stream::EnvironmentReset, 9, &[4, 3]), stream_seed(Stream::Actions, 9, &[4, 3])));
        assert_eq!(p.to_string(), "iteration 4");
        let e = Phase::Evaluation { seed: 2 };
        assert_eq!(e.episode_seeds(1), (stream_seed(Stream::EvaluationReset, 2, &[1]), stream_seed(Stream::EvaluationActions, 2, &[1])));
    }
}
