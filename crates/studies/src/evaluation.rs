//! A trained policy run on a scenario: the run's outputs, its decisions and the policy map
//! over the inputs they saw.

use crate::load_scenario;
use anyhow::{bail, Context, Result};
use peristalsis_enteric_nn::Network;
use peristalsis_scenarios::control::Perception;
use peristalsis_scenarios::execute::{execute, ExecuteOptions};
use peristalsis_scenarios::output::read_csv;
use peristalsis_scenarios::policy_map::{write_policy_map, InputRanges};
use peristalsis_scenarios::run::RunSummary;
use peristalsis_scenarios::scenario::{Scenario, SceneKind, WaveSpec};
use std::path::Path;

/// What to evaluate a policy on: a scenario (file or preset, policy control), or a scene
/// with the `training-fast` episode set-up (then greedy).
#[derive(Debug, Clone, PartialEq)]
pub enum EvaluationTarget {
    /// A scenario file or preset.
    Scenario(String),
    /// A scene.
    Scene(SceneKind),
}

/// What an evaluation run produced.
#[derive(Debug, Clone)]
pub struct EvaluationOutcome {
    /// The scenario run.
    pub scenario: Scenario,
    /// Its summary.
    pub summary: RunSummary,
}

/// Runs a scenario steered by the policy at `policy` into `out`: the run outputs plus
/// `decisions.csv` and the policy map over the inputs the decisions saw.
pub fn evaluate(target: &EvaluationTarget, policy: &Path, out: &Path, duration: Option<f64>) -> Result<EvaluationOutcome> {
    let mut scenario = match target {
        EvaluationTarget::Scenario(s) => load_scenario(s)?,
        EvaluationTarget::Scene(scene) => {
            let mut s = load_scenario("training-fast")?;
            s.scene.kind = *scene;
            s.scene.particles_per_ring = None;
            s
        }
    };
    if let WaveSpec::Policy { greedy, .. } = &mut scenario.wave {
        // Evaluation is greedy unless the scenario file says otherwise explicitly.
        if matches!(target, EvaluationTarget::Scene(_)) {
            *greedy = true;
        }
    } else {
        bail!("scenario `{}` does not use wave.control = \"policy\"", scenario.name);
    }
    let network = Network::load(policy).with_context(|| format!("loading policy {}", policy.display()))?;
    let opts = ExecuteOptions { duration, policy: Some(policy.to_path_buf()), snapshots: None, progress: true };
    let summary = execute(&scenario, out, &opts)?;
    // The policy map over the inputs this run's decisions saw (decisions.csv columns 3..).
    let (_, rows) = read_csv(out.join("decisions.csv")).with_context(|| format!("reading {}/decisions.csv", out.display()))?;
    let mut ranges = InputRanges::default();
    for row in &rows {
        ranges.add_features(&row[3..]);
    }
    if !ranges.ranges.is_empty() {
        write_policy_map(&network, Perception::of_network(&network), &ranges, out)?;
    }
    Ok(EvaluationOutcome { scenario, summary })
}
