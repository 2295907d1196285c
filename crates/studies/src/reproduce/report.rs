//! `report.md`: every claim of the paper (docs/model.md §7) with each wall model's measured
//! value, whether it agrees, and for a disagreement the measured facts that explain it; the
//! figures; which scene each stage ran on and why; the runs (a run the guard stopped shown as
//! stopped, with its cause and time, never used in a verdict); the training; the cost —
//! every number from the run.

use super::claims::*;
use super::figures::Figure;
use super::{Fidelity, ModelResults, Plan, Results, Scene, WallModel, VISCOSITIES};
use peristalsis_core::table::Table;
use std::fmt::Write as _;

/// The report of a run's results (`figures`: what [`super::figures::write_all`] listed;
/// `wall` = the run's wall seconds).
pub fn report(r: &Results, plan: &Plan, figures: &[Figure], wall: f64) -> String {
    let mut s = String::new();
    intro(&mut s, r, plan, wall);
    let _ = writeln!(s, "## The paper's claims, per model\n");
    let _ = writeln!(
        s,
        "Each cell: our value, then the verdict; a disagreement is followed by the measured facts that explain it. A claim that needs a run the guard stopped is not decided, and the run is named with its cause.\n"
    );
    s.push_str(&claim_table(r, plan).to_markdown());
    figures_section(&mut s, figures);
    for m in &r.models {
        model_section(&mut s, m);
    }
    liquid(&mut s, r);
    cost(&mut s, r);
    s
}

fn intro(s: &mut String, r: &Results, plan: &Plan, wall: f64) {
    let _ = writeln!(s, "# Reproduction report\n");
    let models: Vec<&str> = r.models.iter().map(|m| m.model.title()).collect();
    let _ = writeln!(
        s,
        "Fidelity **{}**{}, models: **{}**. Every number in the tables and figures was computed by this run (`results.json` holds them); nothing is typed in by hand. The numbers quoted from the speed-accuracy study (2026-12-18) say so. Wall time {:.0} s{}.\n",
        plan.fidelity,
        if plan.quick { " (quick smoke run: numbers are not meaningful)" } else { "" },
        models.join("** and **"),
        wall,
        r.estimate_seconds.map_or(String::new(), |e| format!(" (estimated before the start: {e:.0} s)"))
    );
    let _ = writeln!(
        s,
        "**The two models.** *The paper's model*: the liquid and wall as the paper has them (`lammps-compatible`, its soft contact and springs, checked against LAMMPS); its wall leaks and its fast waves collapse the tube, both measured and reported, never a stop. *The sealed wall*: the same liquid and wall with a contact the liquid cannot cross, rings that reopen and the crossing guard (`[sealed]`, docs/sealed-wall.md).\n"
    );
    let mut header = vec!["stage".to_string()];
    header.extend(r.models.iter().map(|m| format!("scene ({})", m.model.title())));
    let mut scenes = Table::new(header);
    let preset = |m: WallModel, stage: &str| match stage {
        "sweep" => plan.sweep_preset(m),
        "healthy" => plan.episode_preset(m, Scene::Evaluation),
        _ => plan.episode_preset(m, Scene::Stages),
    };
    for stage in ["sweep", "train", "healthy", "inflamed"] {
        let mut row = vec![stage.to_string()];
        row.extend(r.models.iter().map(|m| format!("`{}`", preset(m.model, stage))));
        scenes.push(row);
    }
    let _ = writeln!(s, "Scenes (presets) of the stages:\n");
    s.push_str(&scenes.to_markdown());
    if plan.fidelity == Fidelity::Fast {
        let _ = writeln!(
            s,
            "\n**Why these scenes.** The final evaluation (`healthy`, Fig. 4) is on the paper's scene. The other stages run on the 2D channel, because nothing else fits the budget: the speed-accuracy study (docs/speed-accuracy.md, 2026-12-18) qualifies no cheap scene of the paper's wall at all three viscosities, and for the sealed wall it qualifies `lumen-3d-sealed` (at each viscosity), which costs about 0.7x the paper scene per simulated second. The channel is not qualified for either model (paper's wall 265%, sealed 72% mean v_COM error against the paper scene; the sealed channel finds the same v* at every viscosity), so the sweep's v* and the training environment differ from the paper scene's. The stretch-sensing policy sees only the mean stretch (mean pooling), so it moves to the paper scene's 250 sensors unchanged (`healthy/policy-ens.json`). `--fidelity paper` runs every stage on the paper scene.\n"
        );
    }
    let _ = writeln!(
        s,
        "Plan: sweep {} speeds × 3 viscosities × {} s; training {} stretch run(s) + 1 omniscient, {} iterations × {} episodes × {} s (initial speed {}); evaluation {} s, policies starting at {}; inflamed from {} s to {} s.\n",
        plan.sweep_speeds.len(),
        plan.sweep_duration,
        plan.train_seeds.len(),
        plan.train_iterations,
        plan.train_episodes,
        plan.episode_duration,
        plan.train_initial_speed,
        plan.run_duration,
        plan.run_initial_speed.map_or("rest".to_string(), cm),
        plan.inflamed_onset,
        plan.inflamed_duration
    );
}

fn figures_section(s: &mut String, figures: &[Figure]) {
    let _ = writeln!(s, "\n## Figures\n");
    for f in figures {
        let svg = f.png.strip_suffix(".png").map_or(String::new(), |stem| format!(" ([SVG]({stem}.svg))"));
        let _ = writeln!(s, "**{}**{svg}\n\n![{}]({})\n", f.caption, f.caption, f.png);
    }
}

/// One model's details: the sweep's stopped points, leak and crossings; the training; every
/// run with its stop.
fn model_section(s: &mut String, m: &ModelResults) {
    let _ = writeln!(s, "\n## {} (`{}/`)\n", m.model.title(), m.model.name());
    if let Some(sw) = &m.sweep {
        let stopped = sw.points.iter().filter(|p| !p.completed).count();
        let worst = sw.points.iter().zip(&sw.leaked_fraction_max).max_by(|a, b| a.1.total_cmp(b.1));
        let crossings: f64 = sw.crossings.iter().filter(|c| c.is_finite()).sum();
        let counted = sw.crossings.iter().filter(|c| c.is_finite()).count();
        let _ = writeln!(
            s,
            "Sweep on `{}`: {} of {} points finished{}.",
            sw.preset,
            sw.points.len() - stopped,
            sw.points.len(),
            if stopped > 0 { "; the stopped ones are never used" } else { "" }
        );
        for p in &sw.stopped {
            let _ = writeln!(s, "- stopped: μ = {:.2e} Pa·s, {} at {:.2} s: {}", p.viscosity, cm(p.wave_speed), p.at, p.cause);
        }
        if let Some((p, leak)) = worst {
            let _ = writeln!(
                s,
                "Largest leaked fraction of the luminal liquid: {} (μ = {:.2e} Pa·s, v_WAVE = {}).",
                pct(*leak),
                p.viscosity,
                cm(p.wave_speed)
            );
        }
        if counted > 0 {
            let _ = writeln!(s, "Liquid particles that crossed the wall, over {counted} counted points: {crossings:.0}.");
        }
    }
    if let Some(t) = &m.training {
        let _ = writeln!(s, "\nTraining on `{}`. Rule for the policy kept: {}. Kept: `{}`.\n", t.preset, t.rule, t.chosen);
        let mut table = Table::new(["run", "seed", "last mean reward", "best mean reward", "iterations"]);
        for run in &t.runs {
            table.push([
                run.name.clone(),
                run.seed.to_string(),
                cm(run.last_mean_reward),
                cm(run.best_mean_reward),
                run.iterations.to_string(),
            ]);
        }
        s.push_str(&table.to_markdown());
    }
    let _ = writeln!(s, "\nRuns (plateau values; a stopped run is shown with its cause and time, and no verdict uses it):\n");
    let mut table = Table::new(["run", "scene", "v_COM", "v_COM rel. wall", "ε", "mean v_WAVE", "switch ε", "stopped"]);
    for x in m.healthy.iter().chain(&m.inflamed) {
        table.push([
            x.label.clone(),
            format!("`{}`", x.preset),
            cm(x.v_com),
            cm(x.v_com_relative),
            pct(x.strain),
            cm(x.mean_wave_speed),
            if x.threshold.is_finite() { pct(x.threshold) } else { "–".into() },
            x.error.as_ref().map_or("no".into(), |e| format!("at {:.2} s: {e}", x.simulated_seconds)),
        ]);
    }
    s.push_str(&table.to_markdown());
    let means = adaptive_means(m);
    for (i, mu) in VISCOSITIES.iter().enumerate() {
        if find(m, "adaptive", *mu).is_some() {
            let _ = writeln!(
                s,
                "- in vivo, μ = {mu:.2e} Pa·s: mean v_WAVE of the policy {} (in vivo 0.2–12 cm/s, typically ~2 cm/s): {}.",
                cm(means[i]),
                if (0.002..=0.12).contains(&means[i]) { "inside" } else { "**outside**" }
            );
        }
    }
}

/// What the liquid really is (docs/model.md §2.2).
fn liquid(s: &mut String, r: &Results) {
    let _ = writeln!(s, "\n## What the liquid really is (docs/model.md §2.2)\n");
    for c in &r.sound_speeds {
        let _ = writeln!(
            s,
            "- label μ = {:.2e} Pa·s → sound speed c₀ = {:.4} m/s; Mach number at a 10 cm/s wave: {:.1}.",
            c.viscosity,
            c.sound_speed,
            0.1 / c.sound_speed
        );
    }
    if let Some(q) = r.effective_viscosity_ratio_3d {
        let _ = writeln!(s, "- measured in this run (3D shear wave, `validate shear-wave`): the LAMMPS-compatible viscosity's effective value is the label / {q:.2}.");
    }
}

fn cost(s: &mut String, r: &Results) {
    let _ = writeln!(s, "\n## Cost\n");
    let mut cost = Table::new(["stage", "wall seconds", "estimated before the start"]);
    for t in &r.stage_seconds {
        let estimate = r.stage_estimates.iter().find(|e| e.stage == t.stage).map_or("–".into(), |e| format!("{:.1}", e.seconds));
        cost.push([t.stage.clone(), format!("{:.1}", t.seconds), estimate]);
    }
    s.push_str(&cost.to_markdown());
    if !r.calibration.is_empty() {
        let _ = writeln!(s, "\nCalibration (one thread, 0.05 simulated s each; the estimate's input):\n");
        let mut cal = Table::new(["scene", "wall s per simulated s"]);
        for c in &r.calibration {
            cal.push([format!("`{}`", c.preset), format!("{:.2}", c.seconds_per_second)]);
        }
        s.push_str(&cal.to_markdown());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Optimum, RunOut, SweepOut, SweepPointOut, TrainingOut, TrainingRun};

    fn run(controller: &str, viscosity: f64, mean_wave_speed: f64) -> RunOut {
        RunOut {
            label: format!("{controller}-mu{viscosity:.2e}"),
            controller: controller.into(),
            viscosity,
            degree: 0.0,
            dir: String::new(),
            v_com: 0.01,
            v_com_relative: 0.011,
            strain: 0.05,
            mean_wave_speed,
            mean_wave_after_onset: f64::NAN,
            fraction_strain_below_6pct: 0.6,
            threshold: 0.06,
            error: None,
            simulated_seconds: 2.0,
            preset: "training".into(),
        }
    }

    fn sweep(points: Vec<SweepPointOut>, optimum: Vec<Optimum>) -> SweepOut {
        let n = points.len();
        SweepOut {
            points,
            optimum,
            leaked_fraction_max: vec![0.01; n],
            crossings: vec![f64::NAN; n],
            preset: "fixed-wave-sweep-fast".into(),
            stopped: Vec::new(),
        }
    }

    /// A tiny result with both models: every section is there, one column per model, and the
    /// tables are well-formed Markdown.
    #[test]
    fn report_of_a_tiny_result() {
        let mu = VISCOSITIES[0];
        let point = SweepPointOut { viscosity: mu, wave_speed: 0.05, v_com: 0.012, strain: 0.05, completed: true };
        let paper = ModelResults {
            model: WallModel::Paper,
            sweep: Some(sweep(vec![point], vec![Optimum { viscosity: mu, wave_speed: 0.05, v_com: 0.012 }])),
            training: Some(TrainingOut {
                runs: vec![TrainingRun {
                    name: "ens-seed1".into(),
                    seed: 1,
                    last_mean_reward: 0.01,
                    best_mean_reward: 0.02,
                    iterations: 2,
                }],
                chosen: "ens-seed1".into(),
                omniscient: "omniscient-seed1".into(),
                rule: "the best".into(),
                preset: "training-fast".into(),
            }),
            healthy: vec![run("adaptive", mu, 0.03), run("fixed-vstar", mu, 0.05)],
            inflamed: Vec::new(),
        };
        let mut sealed = ModelResults::new(WallModel::Sealed);
        sealed.sweep =
            Some(sweep(vec![SweepPointOut { wave_speed: 0.1, ..point }], vec![Optimum { viscosity: mu, wave_speed: 0.1, v_com: 0.03 }]));
        let mut r = Results { models: vec![paper, sealed], ..Results::default() };
        r.record("paper/sweep", 1.5);
        let figures = vec![Figure { model: None, caption: "Fig. 2b–d".into(), png: "figure2.png".into() }];
        let text = report(&r, &Plan::new(Fidelity::Fast, true), &figures, 10.0);
        assert!(text.starts_with("# Reproduction report\n\nFidelity **fast** (quick smoke run"), "{text}");
        assert!(text.contains("models: **paper's model** and **sealed wall**"));
        assert!(
            text.contains("| claim | paper | paper's model | sealed wall |\n|---|---|---|---|---|\n")
                || text.contains("| claim | paper | paper's model | sealed wall |\n|---|---|---|---|\n"),
            "{text}"
        );
        assert!(text.contains("| v*, low viscosity | 5 cm/s | 5.00 cm/s: agrees | 10.00 cm/s: **disagrees**; measured: v_COM still rises at the fastest wave"), "{text}");
        // The sealed model has no healthy runs: its cell reads "–".
        assert!(text.contains("| adaptive beats v*, low viscosity | adaptive transports more | adaptive 1.00 cm/s vs fixed 1.00 cm/s: **disagrees**; measured: its mean v_WAVE is 3.00 cm/s against v* = 5.00 cm/s"), "{text}");
        assert!(text.contains("(the paper: ~20,000 on its scene) | – |"), "{text}");
        assert!(text.contains("**Fig. 2b–d** ([SVG](figure2.svg))\n\n![Fig. 2b–d](figure2.png)\n"));
        assert!(text.contains("| ens-seed1 | 1 | 1.00 cm/s | 2.00 cm/s | 2 |\n"));
        assert!(text.contains("| adaptive-mu7.85e-3 | `training` | 1.00 cm/s | 1.10 cm/s | 5.0% | 3.00 cm/s | 6.0% | no |\n"));
        assert!(
            text.contains("## Cost\n\n| stage | wall seconds | estimated before the start |\n|---|---|---|\n| paper/sweep | 1.5 | – |\n"),
            "{text}"
        );
    }

    /// Verdicts come from finished runs only: a healthy run the guard stopped is named with
    /// its cause and time and leaves its claims undecided; a sweep point the guard stopped past
    /// v* is named and not used for the backflow verdict.
    #[test]
    fn stopped_runs_decide_nothing() {
        let mu = VISCOSITIES[0];
        let mut fixed = run("fixed-vstar", mu, 0.05);
        fixed.error = Some("step 153: fluid particle 462 has a density error 5.104 above the guard limit 5".into());
        fixed.simulated_seconds = 0.15;
        let point = |v: f64, v_com: f64, completed: bool| SweepPointOut { viscosity: mu, wave_speed: v, v_com, strain: 0.05, completed };
        let m = ModelResults {
            model: WallModel::Paper,
            sweep: Some(sweep(
                vec![point(0.03, 0.004, true), point(0.05, 0.012, true), point(0.07, -0.5, false)],
                vec![Optimum { viscosity: mu, wave_speed: 0.05, v_com: 0.012 }],
            )),
            training: None,
            healthy: vec![run("adaptive", mu, 0.03), fixed],
            inflamed: Vec::new(),
        };
        let mut m = m;
        if let Some(sw) = m.sweep.as_mut() {
            sw.stopped.push(crate::reproduce::StoppedPoint {
                viscosity: mu,
                wave_speed: 0.07,
                at: 2.31,
                cause: "step 1155: a crossing".into(),
            });
        }
        let r = Results { models: vec![m], ..Results::default() };
        let text = report(&r, &Plan::new(Fidelity::Fast, true), &[], 10.0);
        assert!(text.contains("- stopped: μ = 7.85e-3 Pa·s, 7.00 cm/s at 2.31 s: step 1155: a crossing\n"), "{text}");
        let line = |claim: &str| text.lines().find(|l| l.starts_with(&format!("| {claim} |"))).unwrap_or_else(|| panic!("{claim}\n{text}"));
        let adaptive = line("adaptive beats v*, low viscosity");
        assert!(adaptive.contains("`fixed-vstar-mu7.85e-3` stopped at 0.15 s (step 153: fluid particle 462"), "{adaptive}");
        assert!(adaptive.ends_with(": not decided: a run stopped |"), "{adaptive}");
        assert!(line("speed cut at stretch, low viscosity").ends_with(": agrees |"), "the adaptive run alone finished");
        let backflow = line("backflow past v*, low viscosity");
        assert!(
            backflow.contains("(stopped, not used: 7 cm/s)") && backflow.ends_with(": not decided: no finished point past v* |"),
            "{backflow}"
        );
        assert!(
            text.contains("| fixed-vstar-mu7.85e-3 | `training` | 1.00 cm/s | 1.10 cm/s | 5.0% | 5.00 cm/s | 6.0% | at 0.15 s: step 153"),
            "{text}"
        );
    }
}
