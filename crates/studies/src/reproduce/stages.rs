//! The stages of one wall model: the sweep, the training, the healthy evaluation and the inflamed runs.

use super::*;

/// Stage 1: the fixed-wave sweep.
pub(super) fn sweep_stage(plan: &Plan, model: WallModel, dir: &Path) -> Result<SweepOut> {
    let preset = plan.sweep_preset(model);
    let mut base = presets::get(&preset).context("sweep preset")?;
    base.duration = plan.sweep_duration;
    let r: SweepResult = sweep(&base, &plan.sweep_speeds, &VISCOSITIES, dir, true)?;
    Ok(SweepOut {
        points: r
            .points
            .iter()
            .map(|p| SweepPointOut {
                viscosity: p.viscosity,
                wave_speed: p.wave_speed,
                v_com: p.v_com,
                strain: p.strain,
                completed: p.completed,
            })
            .collect(),
        leaked_fraction_max: r.points.iter().map(|p| p.leaked_fraction_max).collect(),
        crossings: r.points.iter().map(|p| p.crossings).collect(),
        optimum: r.optimum.iter().map(|&(viscosity, wave_speed, v_com)| Optimum { viscosity, wave_speed, v_com }).collect(),
        preset,
        stopped: r
            .points
            .iter()
            .filter_map(|p| {
                p.error.as_ref().map(|e| StoppedPoint {
                    viscosity: p.viscosity,
                    wave_speed: p.wave_speed,
                    at: p.simulated_seconds,
                    cause: e.clone(),
                })
            })
            .collect(),
    })
}

/// Stage 2: the stretch-sensing runs and the omniscient baseline, and the rule's choice.
pub(super) fn train_stage(plan: &Plan, model: WallModel, dir: &Path, resume: bool, step: &str) -> Result<TrainingOut> {
    let jobs: Vec<(String, u64, Perception)> = plan
        .train_seeds
        .iter()
        .map(|&s| (format!("ens-seed{s}"), s, Perception::Stretch))
        // Both scenes are lumens full of liquid: the omniscient input carries the
        // content's motion (docs/learning.md, "The omniscient baseline").
        .chain(std::iter::once(("omniscient-seed1".to_string(), 1, Perception::OmniscientMotion)))
        .collect();
    let preset = plan.episode_preset(model, Scene::Stages);
    let mut runs = Vec::new();
    for (k, (name, seed, perception)) in jobs.iter().enumerate() {
        eprintln!(
            "{step}: training {name} ({}/{}) on {preset}: {} iterations x {} episodes of {} s",
            k + 1,
            jobs.len(),
            plan.train_iterations,
            plan.train_episodes,
            plan.episode_duration
        );
        let cfg = TrainConfig {
            scenario: preset.clone(),
            iterations: plan.train_iterations,
            episodes: plan.train_episodes,
            seed: *seed,
            perception: *perception,
            episode_duration: plan.episode_duration,
            initial_speed: plan.train_initial_speed,
            ..TrainConfig::default()
        };
        let o = train(&cfg, &dir.join(name), resume, true)?;
        runs.push(TrainingRun {
            name: name.clone(),
            seed: *seed,
            last_mean_reward: o.last_mean_reward,
            best_mean_reward: o.best_mean_reward,
            iterations: o.iterations,
        });
    }
    // The rule: among the stretch-sensing runs, keep the one whose best iteration had
    // the highest mean episode reward (the paper trained four times and picked one).
    let chosen = runs
        .iter()
        .filter(|r| r.name.starts_with("ens"))
        .max_by(|a, b| a.best_mean_reward.total_cmp(&b.best_mean_reward))
        .map(|r| r.name.clone())
        .unwrap_or_default();
    Ok(TrainingOut {
        runs,
        chosen,
        omniscient: "omniscient-seed1".into(),
        rule: "the stretch-sensing run whose best iteration had the highest mean episode v_COM".into(),
        preset,
    })
}

/// The policies the runs use.
pub(super) struct Policies {
    pub(super) ens: PathBuf,
    pub(super) omniscient: PathBuf,
}

/// Runs `specs` side by side (results in `specs` order) under one progress bar.
pub(super) fn run_all(specs: &[RunSpec<'_>], what: &str) -> Result<Vec<RunOut>> {
    let bar = stage_bar(specs.len(), what);
    let runs: Vec<Result<RunOut>> = specs
        .par_iter()
        .map(|spec| {
            let r = run_one(spec);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    runs.into_iter().collect()
}

/// Stage 3, the final evaluation on the paper's scene: adaptive vs v* vs omniscient at the
/// three viscosities. The ENS policy moves to the paper scene's sensor count
/// ([`transfer_policy`]); v* is the sweep's.
pub(super) fn healthy_stage(plan: &Plan, model: WallModel, dir: &Path, policies: &Policies, optimum: &[Optimum]) -> Result<Vec<RunOut>> {
    let probe = episode_scenario(plan, model, Scene::Evaluation, VISCOSITIES[0], plan.run_duration)?;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let ens = transfer_policy(&policies.ens, &probe, &dir.join("policy-ens.json"))?;
    let mut specs = Vec::new();
    for (i, &mu) in VISCOSITIES.iter().enumerate() {
        let v_star = optimum.get(i).map_or(0.05, |o| if o.wave_speed.is_finite() { o.wave_speed } else { 0.05 });
        for (controller, policy) in
            [("adaptive", Some(ens.as_path())), ("fixed-vstar", None), ("omniscient", Some(policies.omniscient.as_path()))]
        {
            let label = format!("{controller}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, model, Scene::Evaluation, mu, plan.run_duration)?;
            if policy.is_none() {
                scenario.wave = WaveSpec::Fixed { speed: v_star };
            }
            specs.push(RunSpec {
                dir: dir.join(&label),
                scenario,
                policy,
                label,
                controller,
                viscosity: mu,
                degree: 0.0,
                onset: f64::INFINITY,
            });
        }
    }
    let runs = run_all(&specs, "healthy")?;
    figure4(&runs, dir, model)?;
    Ok(runs)
}

/// Stage 4: healthy, then inflamed from the onset, at the low and the high viscosity.
pub(super) fn inflamed_stage(plan: &Plan, model: WallModel, dir: &Path, ens_policy: &Path) -> Result<Vec<RunOut>> {
    let mut specs = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        for degree in [0.0, 25.0, 50.0, 75.0] {
            let label = format!("phi{degree:.0}-mu{mu:.2e}");
            let mut scenario = episode_scenario(plan, model, Scene::Stages, mu, plan.inflamed_duration)?;
            if degree > 0.0 {
                scenario.inflammation = Some(InflammationSpec { degree, region: None, onset: plan.inflamed_onset });
            }
            specs.push(RunSpec {
                dir: dir.join(&label),
                scenario,
                policy: Some(ens_policy),
                label,
                controller: "adaptive",
                viscosity: mu,
                degree,
                onset: plan.inflamed_onset,
            });
        }
    }
    let runs = run_all(&specs, "inflamed")?;
    figure5(&runs, dir, plan.inflamed_onset, model)?;
    Ok(runs)
}
