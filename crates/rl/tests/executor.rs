//! The rollout-executor boundary: a batch split into blocks run "elsewhere" (policy and
//! episodes passed through JSON, the context re-derived from the seed and the iteration, as
//! a remote process does) trains the same policy, bit for bit, for any number of parts.

use crate::common::{bits, cem_config, factory, small_policy};
use peristalsis_rl::{
    block, iteration_context, CemTrainer, EntericPolicy, EnvironmentFactory, Episode, Phase, RlError, RolloutBatch, RolloutExecutor,
    TrainOutputs,
};

/// Splits every batch into `parts` blocks and runs each as a separate process would: from
/// serialised data only.
struct Blocks {
    parts: usize,
    sizes: Vec<usize>,
}

impl<F: EnvironmentFactory> RolloutExecutor<EntericPolicy, F> for Blocks {
    fn run(&mut self, policy: &EntericPolicy, factory: &F, _context: &F::Context, batch: &RolloutBatch) -> Result<Vec<Episode>, RlError> {
        let sent_policy = serde_json::to_string(policy).unwrap();
        let sent_batch = serde_json::to_string(batch).unwrap();
        let mut all = Vec::new();
        for part in 0..self.parts {
            let policy: EntericPolicy = serde_json::from_str(&sent_policy).unwrap();
            let batch: RolloutBatch = serde_json::from_str(&sent_batch).unwrap();
            let Phase::Training { seed, iteration } = batch.phase else { panic!("training batches only") };
            let context = iteration_context(factory, seed, iteration);
            let range = block(part, self.parts, batch.episodes);
            self.sizes.push(range.len());
            let episodes = batch.run(&policy, factory, &context, range)?;
            let received: Vec<Episode> = serde_json::from_str(&serde_json::to_string(&episodes).unwrap()).unwrap();
            all.extend(received);
        }
        Ok(all)
    }
}

fn train_in_parts(parts: usize, iterations: usize) -> (CemTrainer<EntericPolicy>, Vec<usize>) {
    let mut t = CemTrainer::new(cem_config(11, iterations, 3), small_policy(11)).unwrap();
    let mut executor = Blocks { parts, sizes: Vec::new() };
    while t.stop_reason().is_none() {
        t.run_iteration_with(&factory(), &mut executor).unwrap();
    }
    (t, executor.sizes)
}

/// 1, 2, 3 and 7 parts (20 episodes: 7 and 3 do not divide it) equal the local run.
#[test]
fn any_split_of_the_batch_gives_the_local_run() {
    let mut local = CemTrainer::new(cem_config(11, 4, 3), small_policy(11)).unwrap();
    local.train(&factory(), &TrainOutputs::default()).unwrap();
    for parts in [1, 2, 3, 7] {
        let (t, sizes) = train_in_parts(parts, 4);
        assert_eq!(sizes.len(), 4 * parts);
        assert_eq!(sizes.iter().sum::<usize>(), 4 * 20);
        assert_eq!(bits(t.policy()), bits(local.policy()), "{parts} parts");
        assert_eq!(t.elite(), local.elite(), "{parts} parts");
        let rewards =
            |t: &CemTrainer<EntericPolicy>| t.curve().iter().map(|r| (r.reward_mean.to_bits(), r.loss.to_bits())).collect::<Vec<_>>();
        assert_eq!(rewards(&t), rewards(&local), "{parts} parts");
    }
}

/// An executor that loses an episode is refused, naming the iteration, and the trainer does
/// not count the iteration.
#[test]
fn a_short_batch_is_an_error() {
    struct Short;
    impl<F: EnvironmentFactory> RolloutExecutor<EntericPolicy, F> for Short {
        fn run(
            &mut self,
            policy: &EntericPolicy,
            factory: &F,
            context: &F::Context,
            batch: &RolloutBatch,
        ) -> Result<Vec<Episode>, RlError> {
            batch.run(policy, factory, context, 0..batch.episodes - 1)
        }
    }
    let mut t = CemTrainer::new(cem_config(3, 2, 0), small_policy(3)).unwrap();
    let err = t.run_iteration_with(&factory(), &mut Short).unwrap_err();
    assert!(matches!(err, RlError::Executor { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("iteration 0") && text.contains("19 episodes") && text.contains("20"), "{text}");
    assert_eq!(t.completed_iterations(), 0);
}
