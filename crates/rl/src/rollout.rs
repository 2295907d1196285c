//! Episodes of one batch run side by side: each episode's environment created and run with
//! its own seeds, the results in episode order whatever the thread count.

use crate::env::EnvironmentFactory;
use crate::episode::{run_episode, Episode};
use crate::error::RlError;
use crate::policy::{ActionSelection, Policy};
use rayon::prelude::*;
use std::ops::Range;

/// How the episodes of one batch run: the phase named in errors, the step limit and the
/// action selection.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Batch<'a> {
    /// Named in errors ("iteration 3", "evaluation").
    pub phase: &'a str,
    /// Step limit of an episode.
    pub max_steps: usize,
    /// Sampled or greedy actions.
    pub selection: ActionSelection,
}

/// Creates episode `i`'s environment and runs it, naming the batch's phase and `i` in any
/// error.
pub(crate) fn one_episode<P, F>(
    policy: &P,
    factory: &F,
    context: &F::Context,
    batch: &Batch<'_>,
    i: usize,
    (reset_seed, action_seed): (u64, u64),
) -> Result<Episode, RlError>
where
    P: Policy + ?Sized,
    F: EnvironmentFactory,
{
    let phase = batch.phase;
    let mut env =
        factory.create(context).map_err(|e| RlError::EnvironmentCreation { phase: phase.to_owned(), episode: i, source: Box::new(e) })?;
    run_episode(&mut env, policy, reset_seed, action_seed, batch.selection, batch.max_steps).map_err(|source| RlError::Episode {
        phase: phase.to_owned(),
        episode: i,
        source,
    })
}

/// Runs the `episodes` in parallel, episode `i` seeded by `seeds(i) = (reset, actions)`;
/// the results come back in episode order whatever the thread count.
pub(crate) fn rollouts<P, F>(
    policy: &P,
    factory: &F,
    context: &F::Context,
    episodes: Range<usize>,
    batch: &Batch<'_>,
    seeds: impl Fn(usize) -> (u64, u64) + Sync,
) -> Result<Vec<Episode>, RlError>
where
    P: Policy + ?Sized,
    F: EnvironmentFactory,
{
    let results: Vec<Result<Episode, RlError>> =
        episodes.into_par_iter().map(|i| one_episode(policy, factory, context, batch, i, seeds(i))).collect();
    // The first failure in episode order, so the reported error does not depend on timing.
    results.into_iter().collect()
}
