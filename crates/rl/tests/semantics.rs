//! What an iteration does: elite selection, stopping, errors.

use crate::common::{cem_config, factory, small_policy};
use peristalsis_rl::nn::FitOptions;
use peristalsis_rl::seed::{stream_seed, Stream};
use peristalsis_rl::toy::{TargetSpeed, TargetSpeedConfig, ToyError};
use peristalsis_rl::EnvironmentFactory;
use peristalsis_rl::{
    percentile, run_episode, ActionSelection, CemConfig, CemTrainer, EntericPolicy, Environment, EpisodeError, FnFactory, Observation,
    PlateauStop, Policy, RlError, Step, StopReason, TrainOutputs, TrainablePolicy, UniformPolicy,
};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::sync::Mutex;

/// A policy that records what it is fitted to (and otherwise acts uniformly).
#[derive(Clone, Serialize, Deserialize, Default)]
struct Recorder {
    fitted: Vec<(Vec<Vec<f64>>, Vec<usize>)>,
}

impl Policy for Recorder {
    type Error = std::convert::Infallible;
    fn num_actions(&self) -> usize {
        3
    }
    fn action_probabilities(&self, _: &[f64]) -> Result<Vec<f64>, Self::Error> {
        Ok(vec![1.0 / 3.0; 3])
    }
}

impl TrainablePolicy for Recorder {
    fn fit(&mut self, obs: &[&[f64]], actions: &[usize], _: &FitOptions, _: u64) -> Result<f64, Self::Error> {
        self.fitted.push((obs.iter().map(|o| o.to_vec()).collect(), actions.to_vec()));
        Ok(0.5)
    }
}

/// The elite is exactly the episodes with return ≥ the numpy-linear 70th percentile, and
/// the fit sees exactly their (observation, action) pairs. The episodes are re-run here
/// from the documented seeds (`seed::stream_seed`), which also pins the seeding scheme.
#[test]
fn elite_is_episodes_at_or_above_the_percentile() {
    let config = cem_config(11, 1, 0);
    let mut trainer = CemTrainer::new(config.clone(), Recorder::default()).unwrap();
    let record = trainer.run_iteration(&factory()).unwrap().clone();

    let f = factory();
    let mut rng = rand::rngs::StdRng::seed_from_u64(stream_seed(Stream::Context, 11, &[0]));
    let context = f.context(0, &mut rng);
    assert_eq!(record.context, context.to_string());
    let episodes: Vec<_> = (0..20u64)
        .map(|i| {
            let mut env = f.create(&context).unwrap();
            let reset = stream_seed(Stream::EnvironmentReset, 11, &[0, i]);
            let actions = stream_seed(Stream::Actions, 11, &[0, i]);
            run_episode(&mut env, &Recorder::default(), reset, actions, ActionSelection::Sample, config.max_steps).unwrap()
        })
        .collect();
    let rewards: Vec<f64> = episodes.iter().map(|e| e.total_reward).collect();
    let bound = percentile(&rewards, 70.0).unwrap();
    assert_eq!(record.elite_bound.to_bits(), bound.to_bits());
    let expected: Vec<_> = episodes.iter().filter(|e| e.total_reward >= bound).collect();
    assert_eq!(record.elite_episodes, expected.len());
    // 20 episodes, p70: the virtual index is 13.3, so at least the best 6 are elite.
    assert!(expected.len() >= 6);
    let fitted = &trainer.policy().fitted[0];
    let expected_actions: Vec<usize> = expected.iter().flat_map(|e| e.actions.clone()).collect();
    assert_eq!(fitted.1, expected_actions);
    assert_eq!(fitted.0.len(), record.elite_samples);
    assert_eq!(trainer.elite().iter().map(|e| e.reward).collect::<Vec<_>>(), expected.iter().map(|e| e.total_reward).collect::<Vec<_>>());
}

/// With carry-over the buffer holds at most the configured number of the best episodes.
#[test]
fn carry_over_keeps_the_best_episodes() {
    let mut trainer = CemTrainer::new(cem_config(4, 3, 5), small_policy(4)).unwrap();
    for _ in 0..3 {
        trainer.run_iteration(&factory()).unwrap();
        let elite = trainer.elite();
        assert!(elite.len() <= 5);
        assert!(elite.windows(2).all(|w| w[0].reward >= w[1].reward));
    }
}

/// A plateau stops the run after `patience` iterations without improvement; a target
/// stops it once reached; otherwise the limit does.
#[test]
fn stopping_rules() {
    // The uniform recorder never improves systematically: a plateau of patience 2 with a
    // huge min_delta stops after exactly 3 iterations (best set at 0, then 2 misses).
    let config = CemConfig { plateau: Some(PlateauStop { patience: 2, min_delta: 1e9 }), ..cem_config(1, 50, 0) };
    let mut t = CemTrainer::new(config, Recorder::default()).unwrap();
    assert_eq!(t.train(&factory(), &TrainOutputs::default()).unwrap(), StopReason::Plateau);
    assert_eq!(t.completed_iterations(), 3);

    let config = CemConfig { target_reward: Some(-1.0), ..cem_config(1, 50, 0) };
    let mut t = CemTrainer::new(config, Recorder::default()).unwrap();
    assert_eq!(t.train(&factory(), &TrainOutputs::default()).unwrap(), StopReason::TargetReached);
    assert_eq!(t.completed_iterations(), 1);

    let mut t = CemTrainer::new(cem_config(1, 2, 0), Recorder::default()).unwrap();
    assert_eq!(t.train(&factory(), &TrainOutputs::default()).unwrap(), StopReason::MaxIterations);
    assert!(matches!(t.run_iteration(&factory()), Err(RlError::Finished { .. })));
}

/// Invalid configurations are errors naming the field.
#[test]
fn invalid_config_names_the_field() {
    for (config, field) in [
        (CemConfig { episodes_per_iteration: 0, ..CemConfig::default() }, "episodes_per_iteration"),
        (CemConfig { elite_percentile: 101.0, ..CemConfig::default() }, "elite_percentile"),
        (CemConfig { plateau: Some(PlateauStop { patience: 0, min_delta: 0.0 }), ..CemConfig::default() }, "plateau.patience"),
        (CemConfig { fit: FitOptions { batch_size: 0, ..FitOptions::default() }, ..CemConfig::default() }, "fit"),
    ] {
        match CemTrainer::new(config, small_policy(0)) {
            Err(RlError::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected an error for {field}, got {:?}", other.map(|_| ())),
        }
    }
}

/// An environment that fails at its third step.
struct Failing(usize);

impl Environment for Failing {
    type Error = ToyError;
    fn num_actions(&self) -> usize {
        3
    }
    fn reset(&mut self, _: u64) -> Result<Observation, ToyError> {
        self.0 = 0;
        Ok(vec![0.0; 8])
    }
    fn step(&mut self, _: usize) -> Result<Step, ToyError> {
        self.0 += 1;
        if self.0 == 3 {
            Err(ToyError::InvalidAction(99))
        } else {
            Ok(Step { obs: vec![0.0; 8], reward: 1.0, terminated: false, truncated: false })
        }
    }
}

/// An environment error stops the iteration with an error that says which episode and step.
#[test]
fn environment_errors_name_episode_and_step() {
    let mut t = CemTrainer::<EntericPolicy>::new(cem_config(1, 2, 0), small_policy(1)).unwrap();
    let err = t.run_iteration(&FnFactory(|| Ok(Failing(0)))).unwrap_err();
    match &err {
        RlError::Episode { episode: 0, source: EpisodeError::Environment { step: 2, .. }, .. } => {}
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("iteration 0"), "{err}");
}

/// Episodes end at the environment's truncation, or at `max_steps`.
#[test]
fn episode_length_limits() {
    let mut env = TargetSpeed::new(TargetSpeedConfig::default(), 8).unwrap();
    let p = UniformPolicy { actions: 3 };
    let e = run_episode(&mut env, &p, 1, 2, ActionSelection::Sample, 1000).unwrap();
    assert_eq!(e.len(), 30);
    assert!(e.truncated && !e.terminated);
    let e = run_episode(&mut env, &p, 1, 2, ActionSelection::Sample, 5).unwrap();
    assert_eq!(e.len(), 5);
    assert!(e.truncated);
    // A policy with the wrong number of actions is refused.
    let e = run_episode(&mut env, &UniformPolicy { actions: 2 }, 1, 2, ActionSelection::Sample, 5);
    assert!(matches!(e, Err(EpisodeError::BadProbabilities { .. })));
}

/// The per-iteration context hook is called once per iteration, with the iteration index.
#[test]
fn context_hook_sees_every_iteration() {
    struct Counting(Mutex<Vec<usize>>);
    impl EnvironmentFactory for Counting {
        type Env = TargetSpeed;
        type Context = peristalsis_rl::toy::Target;
        fn context(&self, iteration: usize, _: &mut rand::rngs::StdRng) -> Self::Context {
            self.0.lock().unwrap().push(iteration);
            peristalsis_rl::toy::Target(7)
        }
        fn create(&self, c: &Self::Context) -> Result<TargetSpeed, ToyError> {
            TargetSpeed::new(TargetSpeedConfig::default(), c.0)
        }
    }
    let f = Counting(Mutex::new(Vec::new()));
    let mut t = CemTrainer::new(cem_config(1, 3, 0), Recorder::default()).unwrap();
    t.train(&f, &TrainOutputs::default()).unwrap();
    assert_eq!(*f.0.lock().unwrap(), vec![0, 1, 2]);
    assert!(t.curve().iter().all(|r| r.context == "target=7"));
}

/// An environment whose guard trips at step `trip_at` of the episodes whose reset seed is
/// odd (`all`: of every episode), paying 1 per step before it.
struct Tripping {
    trip_at: usize,
    all: bool,
    t: usize,
    trips: bool,
}

impl Environment for Tripping {
    type Error = ToyError;
    fn num_actions(&self) -> usize {
        3
    }
    fn reset(&mut self, seed: u64) -> Result<Observation, ToyError> {
        self.t = 0;
        self.trips = self.all || seed % 2 == 1;
        Ok(vec![0.0; 8])
    }
    fn step(&mut self, _: usize) -> Result<Step, ToyError> {
        self.t += 1;
        let tripped = self.trips && self.t == self.trip_at;
        Ok(Step { obs: vec![0.0; 8], reward: 1.0, terminated: false, truncated: tripped || self.t == 10 })
    }
    fn guard_trip(&self) -> Option<String> {
        (self.trips && self.t == self.trip_at).then(|| "leak guard".to_string())
    }
}

/// A guard trip ends only its episode: the episode keeps the reward it earned (1 per step
/// up to and including the tripping step), the iteration completes, the learning curve
/// counts the trips (`guard_trips`, also a CSV column), and training goes on.
#[test]
fn guard_trip_ends_only_its_episode() {
    let mut t = CemTrainer::new(cem_config(3, 2, 0), Recorder::default()).unwrap();
    let factory = FnFactory(|| Ok(Tripping { trip_at: 4, all: false, t: 0, trips: false }));
    t.train(&factory, &TrainOutputs::default()).unwrap();
    assert_eq!(t.curve().len(), 2);
    for (k, rec) in t.curve().iter().enumerate() {
        let expected = (0..20).filter(|&i| peristalsis_rl::episode_seeds(3, k, i).0 % 2 == 1).count();
        assert!(expected > 0 && expected < 20, "the test needs both kinds of episode");
        assert_eq!(rec.guard_trips, expected, "iteration {k}");
        // Tripped episodes ran 4 steps (return 4), the others 10 (return 10).
        assert_eq!(rec.steps, 4 * expected + 10 * (20 - expected));
        assert_eq!(rec.reward_min, 4.0);
        assert_eq!(rec.reward_max, 10.0);
    }
    let csv = peristalsis_rl::curve_csv(t.curve());
    assert!(csv.lines().next().unwrap().contains(",guard_trips,"), "{csv}");
    // The episode record says why it ended.
    let mut env = Tripping { trip_at: 2, all: true, t: 0, trips: false };
    let e = run_episode(&mut env, &UniformPolicy { actions: 3 }, 0, 0, ActionSelection::Sample, 100).unwrap();
    assert_eq!((e.len(), e.total_reward, e.truncated), (2, 2.0, true));
    assert_eq!(e.guard_trip.as_deref(), Some("leak guard"));
}

/// An iteration where every episode trips stops training with an error that says so, and
/// leaves the trainer as it was (the last checkpoint stays valid).
#[test]
fn every_episode_tripping_stops_with_a_clear_message() {
    let mut t = CemTrainer::new(cem_config(3, 5, 0), Recorder::default()).unwrap();
    let factory = FnFactory(|| Ok(Tripping { trip_at: 1, all: true, t: 0, trips: false }));
    let err = t.train(&factory, &TrainOutputs::default()).unwrap_err();
    assert!(matches!(err, RlError::AllEpisodesTripped { iteration: 0, episodes: 20, .. }), "{err:?}");
    let message = err.to_string();
    assert!(message.contains("all 20 episodes of iteration 0") && message.contains("leak guard"), "{message}");
    assert_eq!(t.completed_iterations(), 0);
    assert!(t.curve().is_empty());
}

/// Learning-curve rows of checkpoints written before `guard_trips` existed read as 0 trips.
#[test]
fn old_curve_rows_read_zero_trips() {
    let row = r#"{"iteration":0,"context":"","reward_mean":1.0,"reward_min":0.0,"reward_max":2.0,"elite_bound":1.5,
        "elite_episodes":3,"elite_samples":30,"loss":0.9,"steps":100,"wall_time_s":0.1}"#;
    let rec: peristalsis_rl::IterationRecord = serde_json::from_str(row).unwrap();
    assert_eq!(rec.guard_trips, 0);
}
