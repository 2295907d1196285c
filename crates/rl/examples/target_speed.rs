//! Trains the ENS network with the cross-entropy method on the toy "reach the target
//! speed" environment, then compares greedy, sampled and random policies.
//!
//! `cargo run --release -p peristalsis-rl --example target_speed [OUT_DIR]` writes
//! `checkpoint.json`, `curve.csv` and `policy.json` into `OUT_DIR` (default: a temp dir).

use peristalsis_rl::nn::{AdamParams, FitOptions, NetworkConfig};
use peristalsis_rl::toy::{Target, TargetSpeed, TargetSpeedConfig, TargetSpeedFactory};
use peristalsis_rl::{evaluate, ActionSelection, CemConfig, CemTrainer, EntericPolicy, EvaluationConfig, TrainOutputs, UniformPolicy};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("peristalsis-rl-example"));
    std::fs::create_dir_all(&out)?;
    let env_config = TargetSpeedConfig::default();
    let factory = TargetSpeedFactory { config: env_config, min_target: 6, max_target: 12 };
    let policy =
        EntericPolicy::new(NetworkConfig::ens(env_config.sensors), AdamParams { learning_rate: 1e-2, ..AdamParams::default() }, 7)?;
    let config = CemConfig {
        seed: 2024,
        episodes_per_iteration: 20,
        max_iterations: 40,
        max_steps: env_config.horizon,
        fit: FitOptions { epochs: 5, batch_size: 10, shuffle: true },
        elite_carry_over: 6,
        ..CemConfig::default()
    };
    let mut trainer = CemTrainer::new(config, policy)?;
    let outputs = TrainOutputs { checkpoint: Some(out.join("checkpoint.json")), curve_csv: Some(out.join("curve.csv")) };
    let start = std::time::Instant::now();
    while trainer.stop_reason().is_none() {
        let r = trainer.run_iteration(&factory)?.clone();
        trainer.write_outputs(&outputs)?;
        println!(
            "iter {:3} {:10} mean {:6.2} [{:6.2}, {:6.2}] bound {:6.2} elite {:2} loss {:.4}",
            r.iteration, r.context, r.reward_mean, r.reward_min, r.reward_max, r.elite_bound, r.elite_episodes, r.loss
        );
    }
    println!("stopped: {} after {:.2} s", trainer.stop_reason().unwrap(), start.elapsed().as_secs_f64());
    trainer.policy().network.save(out.join("policy.json"))?;

    for target in [6, 9, 12] {
        let optimal = TargetSpeed::new(env_config, target)?.optimal_return();
        let eval = |selection| EvaluationConfig { episodes: 20, seed: 1, selection, max_steps: env_config.horizon };
        let greedy = evaluate(trainer.policy(), &factory, &Target(target), &eval(ActionSelection::Greedy))?.mean();
        let sampled = evaluate(trainer.policy(), &factory, &Target(target), &eval(ActionSelection::Sample))?.mean();
        let random = evaluate(&UniformPolicy { actions: 3 }, &factory, &Target(target), &eval(ActionSelection::Sample))?.mean();
        println!("target {target:2}: optimal {optimal:.2}  greedy {greedy:.2}  sampled {sampled:.2}  random {random:.2}");
    }
    println!("files in {}", out.display());
    Ok(())
}
