//! The environment contract and the factory that builds one environment per episode.

use std::fmt;

use rand::rngs::StdRng;

/// An observation: what the policy sees (e.g. 250 strains, or the omniscient input).
pub type Observation = Vec<f64>;

/// The outcome of one [`Environment::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The observation after the action.
    pub obs: Observation,
    /// Reward earned by the action. The return of an episode is the sum of its rewards
    /// (an adapter whose reward is `v_COM` over the episode gives each decision its COM
    /// displacement divided by the episode duration).
    pub reward: f64,
    /// The episode ended by the environment's own dynamics.
    pub terminated: bool,
    /// The episode was cut short (time limit, guard tripped) rather than ended.
    pub truncated: bool,
}

/// A sequential decision problem with a finite set of actions `0..num_actions()`.
///
/// For the peristalsis adapter: observation = the 250 strains of the receiving segment (or
/// the omniscient input), action 0 = increase, 1 = keep, 2 = decrease the wave speed, one
/// step = one decision (0.1 s of physics). An environment need not be `Send`: it is
/// created, run and dropped on one worker thread.
pub trait Environment {
    /// What can go wrong in `reset` or `step` (e.g. the physics world's step error).
    type Error: std::error::Error + Send + Sync + 'static;

    /// Number of discrete actions.
    fn num_actions(&self) -> usize;

    /// Starts a new episode; all randomness of the episode derives from `seed`.
    fn reset(&mut self, seed: u64) -> Result<Observation, Self::Error>;

    /// Applies an action (`< num_actions()`) and advances to the next decision.
    fn step(&mut self, action: usize) -> Result<Step, Self::Error>;

    /// Why the last [`step`](Self::step) ended the episode by a guard trip, if it did.
    ///
    /// An environment whose dynamics can leave their valid range (the physics world's guard:
    /// a leak, a runaway, a density error) returns a `truncated` [`Step`] carrying the reward
    /// earned up to the trip and reports the reason here: the trainer then ends only that
    /// episode, keeps its reward and counts it in the learning curve's `guard_trips`, where a
    /// `step` error would stop the whole run. Default: never.
    fn guard_trip(&self) -> Option<String> {
        None
    }
}

/// Builds the environments of a run: one context per iteration (e.g. the viscosity drawn
/// for it), one fresh environment per episode.
///
/// `Sync` because episodes run on rayon's workers; each worker calls [`create`](Self::create).
pub trait EnvironmentFactory: Sync {
    /// The environment built.
    type Env: Environment;
    /// What is shared by the episodes of one iteration; printed into the learning curve.
    type Context: Clone + Send + Sync + fmt::Display;

    /// Draws the context of `iteration` from `rng` (seeded from the run seed and the
    /// iteration alone, so a resumed run draws the same contexts).
    fn context(&self, iteration: usize, rng: &mut StdRng) -> Self::Context;

    /// A fresh environment for one episode under `context`.
    fn create(&self, context: &Self::Context) -> Result<Self::Env, <Self::Env as Environment>::Error>;
}

/// The context of a factory that has none. Displays as the empty string.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoContext;

impl fmt::Display for NoContext {
    fn fmt(&self, _: &mut fmt::Formatter<'_>) -> fmt::Result {
        Ok(())
    }
}

/// A factory from a closure, without per-iteration context.
pub struct FnFactory<F>(pub F);

impl<E, F> EnvironmentFactory for FnFactory<F>
where
    E: Environment,
    F: Fn() -> Result<E, E::Error> + Sync,
{
    type Env = E;
    type Context = NoContext;

    fn context(&self, _: usize, _: &mut StdRng) -> NoContext {
        NoContext
    }

    fn create(&self, _: &NoContext) -> Result<E, E::Error> {
        (self.0)()
    }
}
