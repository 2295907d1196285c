//! `report.md`: every reproduction target of docs/model.md §7 with the paper's statement,
//! our value and whether they agree, the likely reasons for each disagreement, the in-vivo
//! comparisons, the training, the runs and the cost — every number from the run.

use super::{Fidelity, Optimum, Plan, Results, RunOut, SweepOut, SweepPointOut, VISCOSITIES};
use peristalsis_core::table::Table;
use std::fmt::Write as _;

/// The report of a run's results (`wall` = its wall seconds).
pub fn report(r: &Results, plan: &Plan, wall: f64) -> String {
    let mut s = String::new();
    intro(&mut s, plan, wall);
    let _ = writeln!(s, "## Reproduction targets (docs/model.md §7)\n");
    s.push_str(&targets(r).to_markdown());
    reasons(&mut s, r, plan);
    in_vivo(&mut s, r);
    liquid(&mut s, r);
    training(&mut s, r);
    runs(&mut s, r);
    let _ = writeln!(
        s,
        "\n## Figures\n\n- Fig. 2: `sweep/sweep.png`\n- Fig. 4: `healthy/figure4.png`\n- Fig. 5: `inflamed/figure5.png`\n\n## Cost\n"
    );
    let mut cost = Table::new(["stage", "wall seconds"]);
    for t in &r.stage_seconds {
        cost.push([t.stage.clone(), format!("{:.1}", t.seconds)]);
    }
    s.push_str(&cost.to_markdown());
    s
}

fn cm(x: f64) -> String {
    format!("{:.2} cm/s", 100.0 * x)
}

fn yes(b: bool) -> &'static str {
    if b {
        "agrees"
    } else {
        "**disagrees**"
    }
}

/// The healthy run of `controller` at viscosity `mu`.
fn find<'a>(r: &'a Results, controller: &str, mu: f64) -> Option<&'a RunOut> {
    r.healthy.iter().find(|x| x.controller == controller && x.viscosity == mu)
}

/// The adaptive policy's mean wave speed at each viscosity (NaN where it did not run or the
/// guard stopped it: a stopped run is never averaged in).
fn adaptive_means(r: &Results) -> Vec<f64> {
    VISCOSITIES.iter().map(|&mu| find(r, "adaptive", mu).filter(|a| a.error.is_none()).map_or(f64::NAN, |a| a.mean_wave_speed)).collect()
}

/// The verdict of a target that needs `runs`: decided only from finished runs. Where the
/// guard stopped one, the row shows which and why instead of a value, and no verdict.
fn push_decided(t: &mut Table, target: String, paper: &str, runs: &[&RunOut], decide: impl FnOnce() -> (String, &'static str)) {
    let stopped: Vec<String> = runs.iter().filter_map(|x| x.error.as_ref().map(|e| format!("`{}` stopped ({e})", x.label))).collect();
    if stopped.is_empty() {
        let (ours, verdict) = decide();
        t.push([target, paper.into(), ours, verdict.into()]);
    } else {
        t.push([target, paper.into(), stopped.join("; "), "not decided: a run stopped".into()]);
    }
}

fn intro(s: &mut String, plan: &Plan, wall: f64) {
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(
        s,
        "Fidelity **{}**{}. Every number below was computed by this run (`results.json` holds them); nothing is typed in by hand. Wall time {:.0} s.\n",
        plan.fidelity,
        if plan.quick { " (quick smoke run: numbers are not meaningful)" } else { "" },
        wall
    );
    if plan.fidelity == Fidelity::Fast {
        let _ = writeln!(
            s,
            "The fast fidelity is the 2D channel between two membrane walls. The speed-accuracy study (`peristalsis study speed-accuracy`, docs/speed-accuracy.md) found no fidelity cheaper than the paper's scene within its tolerance (plateau v_COM within 25%, v* within one speed step) at all three viscosities; the channel is within it at the low viscosity only, so its intermediate- and high-viscosity numbers are biased. It stays the default because the paper scene does not fit the 15-minute budget; `--fidelity paper` runs the real thing. The channel also leaks more (liquid slips between the wall particles of a 2D chain).\n"
        );
    }
}

/// The table of reproduction targets.
fn targets(r: &Results) -> Table {
    let mut t = Table::new(["target", "paper", "ours", "verdict"]);
    if let Some(sw) = &r.sweep {
        sweep_targets(&mut t, sw);
    }
    healthy_targets(&mut t, r);
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        let healthy = r.inflamed.iter().find(|x| x.viscosity == mu && x.degree == 0.0).map_or(f64::NAN, |x| x.mean_wave_after_onset);
        let reference = r.inflamed.iter().find(|x| x.viscosity == mu && x.degree == 0.0);
        for x in r.inflamed.iter().filter(|x| x.viscosity == mu && x.degree > 0.0) {
            let runs: Vec<&RunOut> = reference.into_iter().chain([x]).collect();
            push_decided(&mut t, format!("inflammation φ = {:.0}% slows the wave (μ = {:.1e})", x.degree, mu), "slower", &runs, || {
                (
                    format!("mean v_WAVE after onset {} vs healthy {}", cm(x.mean_wave_after_onset), cm(healthy)),
                    yes(x.mean_wave_after_onset < healthy),
                )
            });
        }
    }
    t
}

/// ", stopped at 7, 9 cm/s" for the points of `at` the guard stopped (empty if none).
fn stopped_speeds(at: &[&SweepPointOut]) -> String {
    let stopped: Vec<String> = at.iter().filter(|p| !p.completed).map(|p| format!("{:.0}", 100.0 * p.wave_speed)).collect();
    if stopped.is_empty() {
        String::new()
    } else {
        format!(" (stopped, not used: {} cm/s)", stopped.join(", "))
    }
}

/// The targets of the fixed-wave sweep (Fig. 2).
fn sweep_targets(t: &mut Table, sw: &SweepOut) {
    let none = |viscosity| Optimum { viscosity, wave_speed: f64::NAN, v_com: f64::NAN };
    let low = sw.optimum.first().copied().unwrap_or(none(0.0));
    t.push([
        "optimal fixed wave, low viscosity".into(),
        "v* = 5 cm/s".into(),
        format!("v* = {}", cm(low.wave_speed)),
        yes((low.wave_speed - 0.05).abs() <= 0.0101).to_string(),
    ]);
    t.push([
        "v_COM at v*, low viscosity".into(),
        "≈ 1.2 cm/s".into(),
        cm(low.v_com),
        yes((low.v_com - 0.012).abs() <= 0.3 * 0.012).to_string(),
    ]);
    for (i, name) in ["low", "intermediate", "high"].iter().enumerate() {
        let mu = VISCOSITIES[i];
        let opt = sw.optimum.get(i).copied().unwrap_or(none(mu));
        // Only points that ran to their end (v* is over those already): a point the guard
        // stopped is named, never used.
        let at: Vec<&SweepPointOut> = sw.points.iter().filter(|p| p.viscosity == mu).collect();
        let fastest = at.iter().filter(|p| p.completed).max_by(|a, b| a.wave_speed.total_cmp(&b.wave_speed));
        let stopped = stopped_speeds(&at);
        let decided = fastest.is_some_and(|f| f.wave_speed > opt.wave_speed);
        t.push([
            format!("backflow past v* ({name} viscosity)"),
            "v_COM falls past v*".into(),
            format!(
                "v* = {}, v_COM(v*) = {}, v_COM at the fastest finished wave ({}) = {}{stopped}",
                cm(opt.wave_speed),
                cm(opt.v_com),
                cm(fastest.map_or(f64::NAN, |p| p.wave_speed)),
                cm(fastest.map_or(f64::NAN, |p| p.v_com))
            ),
            if decided {
                yes(fastest.is_some_and(|f| f.v_com < opt.v_com)).into()
            } else {
                "not decided: no finished point past v*".into()
            },
        ]);
    }
    let high: Vec<&SweepPointOut> = sw.points.iter().filter(|p| p.viscosity == VISCOSITIES[2]).collect();
    let high_min = high.iter().filter(|p| p.completed).map(|p| p.v_com).fold(f64::INFINITY, f64::min);
    t.push([
        "high viscosity, fast wave".into(),
        "v_COM can go negative".into(),
        format!("min v_COM over the finished points = {}{}", cm(high_min), stopped_speeds(&high)),
        if high_min.is_finite() { yes(high_min < 0.0).into() } else { "not decided: no finished point".into() },
    ]);
}

/// The targets of the healthy runs (Fig. 3 and 4), each decided from finished runs only
/// ([`push_decided`]).
fn healthy_targets(t: &mut Table, r: &Results) {
    if let (Some(a), Some(f)) = (find(r, "adaptive", VISCOSITIES[0]), find(r, "fixed-vstar", VISCOSITIES[0])) {
        push_decided(t, "adaptive vs v*, low viscosity".into(), "adaptive transports more", &[a, f], || {
            (format!("adaptive {} vs fixed {}", cm(a.v_com), cm(f.v_com)), yes(a.v_com > f.v_com))
        });
        push_decided(t, "speed cut at stretch (low viscosity)".into(), "≈ 6%", &[a], || {
            (format!("{:.1}% (switch point)", 100.0 * a.threshold), yes((a.threshold - 0.06).abs() <= 0.02))
        });
    }
    if let (Some(a), Some(f)) = (find(r, "adaptive", VISCOSITIES[2]), find(r, "fixed-vstar", VISCOSITIES[2])) {
        push_decided(t, "adaptive vs v*, high viscosity".into(), "adaptive transports less", &[a, f], || {
            (format!("adaptive {} vs fixed {}", cm(a.v_com), cm(f.v_com)), yes(a.v_com < f.v_com))
        });
        push_decided(t, "ε < 6% most of the time, high viscosity".into(), "yes", &[a], || {
            (format!("{:.0}% of the time", 100.0 * a.fraction_strain_below_6pct), yes(a.fraction_strain_below_6pct > 0.5))
        });
    }
    let adaptive = |from: usize| -> Vec<&RunOut> { VISCOSITIES[from..].iter().filter_map(|&mu| find(r, "adaptive", mu)).collect() };
    let means = adaptive_means(r);
    push_decided(t, "mean v_WAVE, intermediate and high viscosity".into(), "≈ 2 cm/s", &adaptive(1), || {
        (format!("{} and {}", cm(means[1]), cm(means[2])), yes((means[1] - 0.02).abs() <= 0.01 && (means[2] - 0.02).abs() <= 0.01))
    });
    push_decided(t, "wave speed falls as viscosity rises".into(), "yes", &adaptive(0), || {
        (format!("{} → {} → {}", cm(means[0]), cm(means[1]), cm(means[2])), yes(means[0] >= means[1] && means[1] >= means[2]))
    });
    for (i, name) in ["low", "intermediate", "high"].iter().enumerate() {
        if let (Some(o), Some(a)) = (find(r, "omniscient", VISCOSITIES[i]), find(r, "adaptive", VISCOSITIES[i])) {
            let v_star = r.sweep.as_ref().and_then(|sw| sw.optimum.get(i)).map_or(f64::NAN, |o| o.wave_speed);
            push_decided(t, format!("omniscient policy, {name} viscosity"), "converges to v*, ε not kept low", &[o, a], || {
                (
                    format!(
                        "mean v_WAVE {} (v* {}), ε < 6% {:.0}% of the time (ENS {:.0}%)",
                        cm(o.mean_wave_speed),
                        cm(v_star),
                        100.0 * o.fraction_strain_below_6pct,
                        100.0 * a.fraction_strain_below_6pct
                    ),
                    yes((o.mean_wave_speed - v_star).abs() <= 0.01 && o.fraction_strain_below_6pct < a.fraction_strain_below_6pct),
                )
            });
        }
    }
}

/// Likely reasons for the disagreements, each triggered by what the run measured.
fn reasons(s: &mut String, r: &Results, plan: &Plan) {
    let mut reasons = Vec::new();
    let stopped: Vec<&RunOut> = r.healthy.iter().chain(&r.inflamed).filter(|x| x.error.is_some()).collect();
    if !stopped.is_empty() {
        reasons.push(format!(
            "{} of {} runs stopped early on the stability guard (first: `{}`: {}); their plateau values cover only the part that ran, and an inflamed run that stopped before the onset has no post-onset speed (NaN).",
            stopped.len(),
            r.healthy.len() + r.inflamed.len(),
            stopped[0].label,
            stopped[0].error.as_deref().unwrap_or("")
        ));
    }
    let same = VISCOSITIES.iter().all(|&mu| match (find(r, "adaptive", mu), find(r, "omniscient", mu)) {
        (Some(a), Some(o)) => a.mean_wave_speed == o.mean_wave_speed && a.v_com == o.v_com,
        _ => false,
    });
    if same {
        reasons.push("the stretch-sensing and the omniscient policies behave identically: neither uses its input differently (see their policy maps, train/*/policy_map.png). Where episodes start from rest the speed cannot pass Δv·duration/interval (5 cm/s at the paper's settings), so on a scene whose v* is 5 cm/s or more \"always faster\" is optimal inside every episode and nothing about slowing down can be learned (docs/learning.md).".to_string());
    }
    if r.healthy.iter().any(|x| x.controller == "adaptive" && x.threshold.is_nan()) {
        reasons.push("the learned stretch threshold is undefined (NaN) where the policy never chose to slow down.".to_string());
    }
    if plan.fidelity == Fidelity::Fast {
        reasons.push("the fast fidelity is a 2D channel, not the paper's 3D tube: a 2D wall is a chain with gaps, so liquid leaks at fast waves, and the optimum v* shifts.".to_string());
    }
    if !reasons.is_empty() {
        let _ = writeln!(s, "\n### Likely reasons for the disagreements (from this run's data)\n");
        for x in reasons {
            let _ = writeln!(s, "- {x}");
        }
    }
}

fn in_vivo(s: &mut String, r: &Results) {
    let _ = writeln!(s, "\n## In-vivo comparisons\n");
    let means = adaptive_means(r);
    for (i, mu) in VISCOSITIES.iter().enumerate() {
        if let Some(a) = find(r, "adaptive", *mu) {
            let _ = writeln!(
                s,
                "- μ = {mu:.2e} Pa·s: mean v_WAVE of the policy {} (in vivo 0.2–12 cm/s, typically ~2 cm/s): {}.",
                cm(means[i]),
                yes((0.002..=0.12).contains(&means[i]))
            );
            let _ = writeln!(s, "  learned stretch threshold {:.1}% (in vivo ~7%).", 100.0 * a.threshold);
        }
    }
}

/// What the liquid really is (docs/model.md §2.2), and the sweep's leak.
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
    if let Some(sw) = &r.sweep {
        // The paper's wall leaks by design (docs/model.md §1.4): measured, never a stop in its model.
        let worst = sw.points.iter().zip(&sw.leaked_fraction_max).max_by(|a, b| a.1.total_cmp(b.1));
        if let Some((p, leak)) = worst {
            let _ = writeln!(
                s,
                "\nLeak: the sweep's largest leaked fraction of the luminal liquid is {:.1}% (μ = {:.2e} Pa·s, v_WAVE = {}); per point in `sweep/sweep.csv` (`leaked_fraction_max`).",
                100.0 * leak,
                p.viscosity,
                cm(p.wave_speed)
            );
        }
    }
}

fn training(s: &mut String, r: &Results) {
    let _ = writeln!(s, "\n## Training\n");
    if let Some(t) = &r.training {
        let _ = writeln!(s, "Rule for the policy kept: {}. Kept: `{}`.\n", t.rule, t.chosen);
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
}

fn runs(s: &mut String, r: &Results) {
    let _ = writeln!(s, "\n## Runs\n");
    let mut table = Table::new(["run", "v_COM", "v_COM rel. wall", "ε", "mean v_WAVE", "stopped early"]);
    for x in r.healthy.iter().chain(&r.inflamed) {
        table.push([
            x.label.clone(),
            cm(x.v_com),
            cm(x.v_com_relative),
            format!("{:.2}%", 100.0 * x.strain),
            cm(x.mean_wave_speed),
            x.error.clone().unwrap_or_else(|| "no".into()),
        ]);
    }
    s.push_str(&table.to_markdown());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{SweepPointOut, TrainingOut, TrainingRun};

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
        }
    }

    /// A tiny result: every section is there, and the tables are well-formed Markdown.
    #[test]
    fn report_of_a_tiny_result() {
        let mut r = Results {
            sweep: Some(SweepOut {
                points: vec![SweepPointOut { viscosity: VISCOSITIES[0], wave_speed: 0.05, v_com: 0.012, strain: 0.05, completed: true }],
                optimum: vec![Optimum { viscosity: VISCOSITIES[0], wave_speed: 0.05, v_com: 0.012 }],
                leaked_fraction_max: vec![0.01],
            }),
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
            }),
            healthy: vec![run("adaptive", VISCOSITIES[0], 0.03), run("fixed-vstar", VISCOSITIES[0], 0.05)],
            ..Results::default()
        };
        r.record("sweep", 1.5);
        let text = report(&r, &Plan::new(Fidelity::Fast, true), 10.0);
        assert!(text.starts_with("# Reproduction report\n\nFidelity **fast** (quick smoke run"));
        assert!(text.contains("| target | paper | ours | verdict |\n|---|---|---|---|\n| optimal fixed wave, low viscosity | v* = 5 cm/s | v* = 5.00 cm/s | agrees |\n"));
        assert!(text.contains(
            "| adaptive vs v*, low viscosity | adaptive transports more | adaptive 1.00 cm/s vs fixed 1.00 cm/s | **disagrees** |\n"
        ));
        assert!(text.contains("Kept: `ens-seed1`.\n\n| run | seed | last mean reward | best mean reward | iterations |\n|---|---|---|---|---|\n| ens-seed1 | 1 | 1.00 cm/s | 2.00 cm/s | 2 |\n"));
        assert!(text.contains("| adaptive-mu7.85e-3 | 1.00 cm/s | 1.10 cm/s | 5.00% | 3.00 cm/s | no |\n"));
        assert!(text.ends_with("## Cost\n\n| stage | wall seconds |\n|---|---|\n| sweep | 1.5 |\n"));
        assert!(text.contains("the fast fidelity is a 2D channel"));
    }

    /// Verdicts come from finished runs only: a healthy run the guard stopped is named with
    /// its cause and leaves its targets undecided; a sweep point the guard stopped past v* is
    /// named and not used for the backflow verdict (here it is the only point past v*).
    #[test]
    fn stopped_runs_decide_nothing() {
        let mu = VISCOSITIES[0];
        let mut fixed = run("fixed-vstar", mu, 0.05);
        fixed.error = Some("step 153: fluid particle 462 has a density error 5.104 above the guard limit 5".into());
        let point = |v: f64, v_com: f64, completed: bool| SweepPointOut { viscosity: mu, wave_speed: v, v_com, strain: 0.05, completed };
        let r = Results {
            sweep: Some(SweepOut {
                points: vec![point(0.03, 0.004, true), point(0.05, 0.012, true), point(0.07, -0.5, false)],
                optimum: vec![Optimum { viscosity: mu, wave_speed: 0.05, v_com: 0.012 }],
                leaked_fraction_max: vec![0.01],
            }),
            healthy: vec![run("adaptive", mu, 0.03), fixed],
            ..Results::default()
        };
        let text = report(&r, &Plan::new(Fidelity::Fast, true), 10.0);
        let line =
            |target: &str| text.lines().find(|l| l.starts_with(&format!("| {target} |"))).unwrap_or_else(|| panic!("{target}\n{text}"));
        let adaptive = line("adaptive vs v*, low viscosity");
        assert!(adaptive.contains("`fixed-vstar-mu7.85e-3` stopped (step 153: fluid particle 462"), "{adaptive}");
        assert!(adaptive.ends_with("| not decided: a run stopped |"), "{adaptive}");
        assert!(line("speed cut at stretch (low viscosity)").ends_with("| agrees |"), "the adaptive run alone finished");
        let backflow = line("backflow past v* (low viscosity)");
        assert!(
            backflow.contains("(stopped, not used: 7 cm/s)") && backflow.ends_with("| not decided: no finished point past v* |"),
            "{backflow}"
        );
    }
}
