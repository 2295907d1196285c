//! The time estimate printed before the first stage: the simulated seconds of every stage and each scene's measured cost.

use super::*;

/// Simulated seconds (settling included) of every stage: (`model/stage`, scene preset, seconds).
pub(super) fn planned_work(plan: &Plan) -> Result<Vec<(String, String, f64)>> {
    let mut work = Vec::new();
    for &model in &plan.models {
        let settle = |preset: &str| presets::get(preset).map(|s| s.settle).context("preset");
        let sweep = plan.sweep_preset(model);
        let points = (plan.sweep_speeds.len() * VISCOSITIES.len()) as f64;
        work.push((format!("{model}/sweep"), sweep.clone(), points * (settle(&sweep)? + plan.sweep_duration)));
        let stages = plan.episode_preset(model, Scene::Stages);
        let runs = (plan.train_seeds.len() + 1) as f64;
        let episodes = runs * (plan.train_iterations * plan.train_episodes) as f64;
        work.push((format!("{model}/train"), stages.clone(), episodes * (settle(&stages)? + plan.episode_duration)));
        let eval = plan.episode_preset(model, Scene::Evaluation);
        let eval_settle = match plan.evaluation_settle {
            Some(s) => s,
            None => settle(&eval)?,
        };
        work.push((format!("{model}/healthy"), eval, 9.0 * (eval_settle + plan.run_duration)));
        work.push((format!("{model}/inflamed"), stages.clone(), 8.0 * (settle(&stages)? + plan.inflamed_duration)));
    }
    Ok(work)
}

/// The time estimate printed before the first stage, per stage: each scene preset the plan
/// uses runs 0.05 simulated seconds on one thread (`<out>/calibration/`); a stage's estimate is
/// that preset's wall seconds per simulated second times the stage's simulated seconds, over
/// the worker threads (the stages run their independent runs side by side).
pub(super) fn estimate(plan: &Plan, out: &Path) -> Result<(Vec<SceneCost>, Vec<StageTime>)> {
    let work = planned_work(plan)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().context("calibration thread pool")?;
    let mut costs: Vec<SceneCost> = Vec::new();
    let mut stages = Vec::new();
    for (stage, preset, seconds) in &work {
        if !costs.iter().any(|c| c.preset == *preset) {
            let mut s = presets::get(preset).context("calibration preset")?;
            // 50 steps at dt = 1e-3 s (25 at the channel's 2e-3 s).
            let settle = 0.02;
            s.settle = settle;
            s.duration = 0.03;
            s.wave = WaveSpec::Fixed { speed: 0.05 };
            s.outputs.plots = false;
            let dir = out.join("calibration").join(preset);
            let summary =
                pool.install(|| execute(&s, &dir, &ExecuteOptions::default())).with_context(|| format!("calibrating {preset}"))?;
            costs.push(SceneCost { preset: preset.clone(), seconds_per_second: summary.wall_seconds / (settle + s.duration) });
        }
        let per_second = costs.iter().find(|c| c.preset == *preset).map_or(f64::NAN, |c| c.seconds_per_second);
        stages.push(StageTime { stage: stage.clone(), seconds: per_second * seconds / rayon::current_num_threads() as f64 });
    }
    Ok((costs, stages))
}

/// A duration for people: seconds, minutes, hours or days.
pub(super) fn human(seconds: f64) -> String {
    match seconds {
        s if s < 90.0 => format!("{s:.0} s"),
        s if s < 5400.0 => format!("{:.1} min", s / 60.0),
        s if s < 172_800.0 => format!("{:.1} h", s / 3600.0),
        s => format!("{:.1} days", s / 86400.0),
    }
}
