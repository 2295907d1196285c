//! CEM learns the toy task.

use crate::common::{cem_config, ens_policy, factory};
use peristalsis_rl::toy::{Target, TargetSpeed, TargetSpeedConfig};
use peristalsis_rl::{evaluate, ActionSelection, CemTrainer, EvaluationConfig, Policy, TrainOutputs, UniformPolicy};

fn fraction_of_optimal<P: Policy>(policy: &P, selection: ActionSelection) -> f64 {
    let f = factory();
    let (mut got, mut best) = (0.0, 0.0);
    for target in f.min_target..=f.max_target {
        let config = EvaluationConfig { episodes: 10, seed: 99, selection, max_steps: TargetSpeedConfig::default().horizon };
        got += evaluate(policy, &f, &Target(target), &config).unwrap().mean();
        best += TargetSpeed::new(f.config, target).unwrap().optimal_return();
    }
    got / best
}

/// Within 30 iterations of 20 episodes the ENS network trained by CEM earns ≥ 90 % of the
/// optimal return over every target 6..=12 (greedy and sampled), and beats the random
/// policy, which earns ≈ 13 % (its speed random-walks near 0, mostly outside the reward
/// window).
/// Three run seeds, so a lucky seed cannot pass it alone.
#[test]
fn cem_reaches_ninety_percent_of_optimal_return() {
    let random = fraction_of_optimal(&UniformPolicy { actions: 3 }, ActionSelection::Sample);
    assert!(random < 0.2, "random policy earns {random}");
    for seed in [1, 2, 3] {
        let mut trainer = CemTrainer::new(cem_config(seed, 30, 6), ens_policy(seed)).unwrap();
        trainer.train(&factory(), &TrainOutputs::default()).unwrap();
        let greedy = fraction_of_optimal(trainer.policy(), ActionSelection::Greedy);
        let sampled = fraction_of_optimal(trainer.policy(), ActionSelection::Sample);
        eprintln!("seed {seed}: greedy {greedy:.3}, sampled {sampled:.3}, random {random:.3}");
        assert!(greedy >= 0.9, "seed {seed}: greedy policy earns {greedy} of the optimum");
        assert!(sampled >= 0.9, "seed {seed}: sampled policy earns {sampled} of the optimum");
        assert!(greedy > random + 0.5);
    }
}

/// Without elite carry-over (the paper's setting) CEM also learns, if more slowly.
#[test]
fn cem_without_carry_over_learns() {
    let mut trainer = CemTrainer::new(cem_config(5, 30, 0), ens_policy(5)).unwrap();
    trainer.train(&factory(), &TrainOutputs::default()).unwrap();
    let greedy = fraction_of_optimal(trainer.policy(), ActionSelection::Greedy);
    eprintln!("no carry-over: greedy {greedy:.3}");
    assert!(greedy >= 0.9, "greedy policy earns {greedy} of the optimum");
}
