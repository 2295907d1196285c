//! CEM learns the toy task.

use crate::common::{cem_config, ens_policy, factory};
use peristalsis_rl::nn::{AdamParams, FitOptions, InputNormalisation, Network, NetworkConfig};
use peristalsis_rl::threshold::{StrainThresholdConfig, StrainThresholdFactory};
use peristalsis_rl::toy::{Target, TargetSpeed, TargetSpeedConfig};
use peristalsis_rl::{
    evaluate, ActionSelection, CemConfig, CemTrainer, EntericPolicy, EvaluationConfig, Policy, TrainOutputs, UniformPolicy,
};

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

/// Where P(increase) − P(decrease) of `policy` changes sign along ε ∈ [0, ε_max] (every
/// sensor set to ε, 241 points), by linear interpolation.
fn threshold_crossings(policy: &EntericPolicy, config: &StrainThresholdConfig) -> Vec<f64> {
    let n = 240;
    let pts: Vec<(f64, f64)> = (0..=n)
        .map(|j| {
            let e = config.max_strain * j as f64 / n as f64;
            let p = policy.action_probabilities(&vec![e; config.sensors]).unwrap();
            (e, p[0] - p[2])
        })
        .collect();
    pts.windows(2).filter(|w| (w[0].1 > 0.0) != (w[1].1 > 0.0)).map(|w| w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1)).collect()
}

/// The threshold test: on an environment whose optimum is "speed up below
/// ε* = 6 %, slow down above it", CEM with the paper's M = 10 episodes and elite 30 %, the
/// ENS network with its strain normalisation (÷ 0.05) and a random initial speed learns
/// the threshold within 30 iterations: its map P(increase) − P(decrease) against ε changes
/// sign exactly once, within 10 % of ε* (the criterion; one speed step is 0.006 =
/// 10 % of ε*: the optimal policy keeps the speed at ε = ε* and may cross anywhere in
/// (ε* − 0.006, ε* + 0.006), so only a policy that learned the threshold to the nearest step
/// passes), mostly increasing at ε = 0 and mostly decreasing at ε_max. Three seeds. The
/// crossings come out low (docs/learning.md, "The policy map" has them): a sampled policy
/// that overshoots pays −v/n, one that undershoots loses only Δv/n, so the elite hovers a
/// step below ε*.
#[test]
fn cem_learns_a_strain_threshold() {
    let config = StrainThresholdConfig::default();
    let factory = StrainThresholdFactory { config };
    for seed in [1, 2, 3] {
        let network = Network::new(NetworkConfig::ens(config.sensors), seed)
            .unwrap()
            .with_normalisation(InputNormalisation::scaled(vec![0.05]))
            .unwrap();
        // Keras's Adam (α = 1e-3) and 5 epochs per fit: what `peristalsis train` uses.
        let policy = EntericPolicy::from_network(network, AdamParams::default()).unwrap();
        let cem = CemConfig {
            seed,
            episodes_per_iteration: 10,
            max_iterations: 30,
            max_steps: config.horizon,
            fit: FitOptions { epochs: 5, batch_size: 10, shuffle: true },
            ..CemConfig::default()
        };
        let mut trainer = CemTrainer::new(cem, policy).unwrap();
        trainer.train(&factory, &TrainOutputs::default()).unwrap();
        let crossings = threshold_crossings(trainer.policy(), &config);
        let p0 = trainer.policy().action_probabilities(&vec![0.0; config.sensors]).unwrap();
        let p1 = trainer.policy().action_probabilities(&vec![config.max_strain; config.sensors]).unwrap();
        eprintln!("seed {seed}: crossings {crossings:?}, P at ε=0 {p0:.3?}, at ε_max {p1:.3?}");
        assert_eq!(crossings.len(), 1, "seed {seed}: the map crosses at {crossings:?}");
        let error = (crossings[0] - config.threshold).abs() / config.threshold;
        assert!(error <= 0.1, "seed {seed}: crosses at ε = {:.4}, {:.1}% from ε* = {}", crossings[0], 100.0 * error, config.threshold);
        assert!(p0[0] > p0[2] && p1[2] > p1[0], "seed {seed}: not increase-then-decrease: {p0:?} {p1:?}");
    }
}
