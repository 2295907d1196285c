//! Running one episode.

use crate::env::{Environment, Observation};
use crate::error::EpisodeError;
use crate::policy::{select_action, ActionSelection, Policy};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// One episode: the observations the policy acted on, its actions, and the return.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Observation before each decision.
    pub observations: Vec<Observation>,
    /// Action taken on each observation.
    pub actions: Vec<usize>,
    /// Sum of the rewards.
    pub total_reward: f64,
    /// Whether the environment terminated the episode.
    pub terminated: bool,
    /// Whether it was truncated (by the environment or by the step limit).
    pub truncated: bool,
    /// Why the environment's guard ended the episode, if it did
    /// ([`Environment::guard_trip`]); the episode keeps the reward earned before the trip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guard_trip: Option<String>,
}

impl Episode {
    /// Number of decisions taken.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether no decision was taken.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// Whether the environment's guard ended the episode.
    pub fn tripped(&self) -> bool {
        self.guard_trip.is_some()
    }
}

/// Runs one episode of at most `max_steps` decisions: `reset(reset_seed)`, then act on each
/// observation until the environment terminates or truncates. Sampled actions draw from a
/// `StdRng` seeded with `action_seed`. A truncation by the environment's guard
/// ([`Environment::guard_trip`]) is recorded in [`Episode::guard_trip`].
pub fn run_episode<E: Environment, P: Policy + ?Sized>(
    env: &mut E,
    policy: &P,
    reset_seed: u64,
    action_seed: u64,
    selection: ActionSelection,
    max_steps: usize,
) -> Result<Episode, EpisodeError> {
    let actions_n = env.num_actions();
    if policy.num_actions() != actions_n {
        return Err(EpisodeError::BadProbabilities {
            step: 0,
            actions: actions_n,
            reason: format!("the policy has {} actions", policy.num_actions()),
        });
    }
    let mut rng = StdRng::seed_from_u64(action_seed);
    let mut obs = env.reset(reset_seed).map_err(|e| EpisodeError::Environment { step: 0, source: Box::new(e) })?;
    let mut episode =
        Episode { observations: Vec::new(), actions: Vec::new(), total_reward: 0.0, terminated: false, truncated: false, guard_trip: None };
    for step in 0..max_steps {
        let p = policy.action_probabilities(&obs).map_err(|e| EpisodeError::Policy { step, source: Box::new(e) })?;
        check_distribution(&p, actions_n, step)?;
        let action = select_action(&p, selection, &mut rng);
        let out = env.step(action).map_err(|e| EpisodeError::Environment { step, source: Box::new(e) })?;
        if !out.reward.is_finite() {
            return Err(EpisodeError::NonFiniteReward { step, reward: out.reward });
        }
        episode.observations.push(std::mem::replace(&mut obs, out.obs));
        episode.actions.push(action);
        episode.total_reward += out.reward;
        if out.terminated || out.truncated {
            episode.terminated = out.terminated;
            episode.truncated = out.truncated;
            if out.truncated {
                episode.guard_trip = env.guard_trip();
            }
            return Ok(episode);
        }
    }
    episode.truncated = true;
    Ok(episode)
}

fn check_distribution(p: &[f64], actions: usize, step: usize) -> Result<(), EpisodeError> {
    let bad = |reason: String| Err(EpisodeError::BadProbabilities { step, actions, reason });
    if p.len() != actions {
        return bad(format!("{} probabilities", p.len()));
    }
    if let Some(v) = p.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
        return bad(format!("probability {v}"));
    }
    let sum: f64 = p.iter().sum();
    // A softmax sums to 1 within a few ulps; 1e-6 only catches outputs that are not one.
    if (sum - 1.0).abs() > 1e-6 {
        return bad(format!("probabilities sum to {sum}"));
    }
    Ok(())
}
