//! Bit-identical results across thread counts and across an interruption.

use crate::common::{bits, cem_config, factory, small_policy};
use peristalsis_rl::{CemTrainer, EntericPolicy, IterationRecord, TrainOutputs};

fn train_in_pool(threads: usize, iterations: usize) -> CemTrainer<EntericPolicy> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut t = CemTrainer::new(cem_config(42, iterations, 4), small_policy(42)).unwrap();
        t.train(&factory(), &TrainOutputs::default()).unwrap();
        t
    })
}

/// Every field but the wall time, as bits.
fn deterministic_fields(curve: &[IterationRecord]) -> Vec<(usize, String, [u64; 5], usize, usize, usize)> {
    curve
        .iter()
        .map(|r| {
            (
                r.iteration,
                r.context.clone(),
                [r.reward_mean, r.reward_min, r.reward_max, r.elite_bound, r.loss].map(f64::to_bits),
                r.elite_episodes,
                r.elite_samples,
                r.steps,
            )
        })
        .collect()
}

/// One thread and two threads give the same policy, optimiser state, curve and elite, to
/// the bit: episodes are seeded by (seed, iteration, episode), never by a shared generator.
#[test]
fn one_and_two_threads_give_identical_runs() {
    let a = train_in_pool(1, 6);
    let b = train_in_pool(2, 6);
    assert_eq!(bits(a.policy()), bits(b.policy()));
    assert_eq!(deterministic_fields(a.curve()), deterministic_fields(b.curve()));
    assert_eq!(a.elite(), b.elite());
}

/// A run stopped after 3 of 7 iterations and resumed from its checkpoint (in a fresh
/// trainer) ends bit-identical to the run that never stopped.
#[test]
fn interrupted_and_resumed_run_equals_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let checkpoint = dir.path().join("run.ckpt.json");
    let outputs = TrainOutputs { checkpoint: Some(checkpoint.clone()), curve_csv: Some(dir.path().join("curve.csv")) };

    let mut whole = CemTrainer::new(cem_config(7, 7, 4), small_policy(7)).unwrap();
    whole.train(&factory(), &TrainOutputs::default()).unwrap();

    let mut first = CemTrainer::new(cem_config(7, 7, 4), small_policy(7)).unwrap();
    for _ in 0..3 {
        first.run_iteration(&factory()).unwrap();
        first.write_outputs(&outputs).unwrap();
    }
    drop(first); // the "crash"
    let mut resumed = CemTrainer::<EntericPolicy>::resume(&checkpoint).unwrap();
    assert_eq!(resumed.completed_iterations(), 3);
    resumed.train(&factory(), &outputs).unwrap();

    assert_eq!(resumed.completed_iterations(), 7);
    assert_eq!(bits(resumed.policy()), bits(whole.policy()));
    assert_eq!(deterministic_fields(resumed.curve()), deterministic_fields(whole.curve()));
    assert_eq!(resumed.elite(), whole.elite());
    assert_eq!(resumed.stop_reason(), whole.stop_reason());

    // The checkpoint of the finished run resumes as finished and, given a higher limit,
    // continues like a longer uninterrupted run.
    let mut again = CemTrainer::<EntericPolicy>::resume(&checkpoint).unwrap();
    assert!(again.run_iteration(&factory()).is_err());
    again.set_max_iterations(9).unwrap();
    again.train(&factory(), &TrainOutputs::default()).unwrap();
    let mut longer = CemTrainer::new(cem_config(7, 9, 4), small_policy(7)).unwrap();
    longer.train(&factory(), &TrainOutputs::default()).unwrap();
    assert_eq!(bits(again.policy()), bits(longer.policy()));
}
