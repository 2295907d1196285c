//! Shared set-up of the tests.

use peristalsis_rl::nn::{AdamParams, FitOptions, NetworkConfig};
use peristalsis_rl::toy::{TargetSpeedConfig, TargetSpeedFactory};
use peristalsis_rl::{CemConfig, EntericPolicy};

/// The toy factory of the tests: targets 6..=12 drawn per iteration.
pub fn factory() -> TargetSpeedFactory {
    TargetSpeedFactory { config: TargetSpeedConfig::default(), min_target: 6, max_target: 12 }
}

/// The ENS network (8 sensors → mean → 100 → 100 → 3) with Adam at α = 1e-2.
pub fn ens_policy(seed: u64) -> EntericPolicy {
    EntericPolicy::new(NetworkConfig::ens(8), AdamParams { learning_rate: 1e-2, ..AdamParams::default() }, seed).unwrap()
}

/// A smaller network for the bit-identity tests (they test bookkeeping, not learning).
pub fn small_policy(seed: u64) -> EntericPolicy {
    let config = NetworkConfig { hidden: vec![16, 16], ..NetworkConfig::ens(8) };
    EntericPolicy::new(config, AdamParams { learning_rate: 1e-2, ..AdamParams::default() }, seed).unwrap()
}

/// The CEM settings the toy tests train with.
pub fn cem_config(seed: u64, max_iterations: usize, carry: usize) -> CemConfig {
    CemConfig {
        seed,
        episodes_per_iteration: 20,
        max_iterations,
        max_steps: TargetSpeedConfig::default().horizon,
        fit: FitOptions { epochs: 5, batch_size: 10, shuffle: true },
        elite_carry_over: carry,
        ..CemConfig::default()
    }
}

/// Parameters as bit patterns, so equality means bit-identical.
pub fn bits(policy: &EntericPolicy) -> Vec<u64> {
    let mut v: Vec<u64> = policy.network.parameters().iter().map(|x| x.to_bits()).collect();
    let (m, s) = policy.optimizer.moments();
    v.extend(m.iter().chain(s).map(|x| x.to_bits()));
    v.push(policy.optimizer.steps());
    v
}
