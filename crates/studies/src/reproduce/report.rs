//! `report.md`: every claim of the paper (docs/model.md §7) with each wall model's measured
//! value, whether it agrees, and for a disagreement the measured facts that explain it; the
//! figures; which scene each stage ran on and why; the runs (a run the guard stopped shown as
//! stopped, with its cause and time, never used in a verdict); the training; the cost —
//! every number from the run.

use super::figures::Figure;
use super::{Fidelity, ModelResults, Optimum, Plan, Results, RunOut, Scene, SweepOut, SweepPointOut, WallModel, VISCOSITIES};
use peristalsis_core::table::Table;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::WaveSpec;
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

fn cm(x: f64) -> String {
    format!("{:.2} cm/s", 100.0 * x)
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "none".into()
    }
}

/// A claim's verdict.
#[derive(Debug, Clone, PartialEq)]
enum Verdict {
    Agrees,
    /// With the measured facts that explain it.
    Disagrees(String),
    /// Why it could not be decided.
    Undecided(String),
}

/// One claim of the paper for one model.
#[derive(Debug, Clone)]
struct Claim {
    claim: String,
    paper: String,
    ours: String,
    verdict: Verdict,
}

impl Claim {
    fn cell(&self) -> String {
        match &self.verdict {
            Verdict::Agrees => format!("{}: agrees", self.ours),
            Verdict::Disagrees(cause) => format!("{}: **disagrees**; measured: {cause}", self.ours),
            Verdict::Undecided(why) => format!("{}: not decided: {why}", self.ours),
        }
    }
}

/// A claim decided by `agrees` with its cause, or undecided.
fn judged(claim: impl Into<String>, paper: &str, ours: String, agrees: bool, cause: impl FnOnce() -> String) -> Claim {
    let verdict = if agrees { Verdict::Agrees } else { Verdict::Disagrees(cause()) };
    Claim { claim: claim.into(), paper: paper.into(), ours, verdict }
}

/// A claim that needs `runs`: decided by `decide` only if every one finished; otherwise the
/// runs the guard stopped are named with their cause and time, and nothing is decided.
fn decided(claim: String, paper: &str, runs: &[&RunOut], decide: impl FnOnce() -> Claim) -> Claim {
    let stopped: Vec<String> = runs
        .iter()
        .filter_map(|x| x.error.as_ref().map(|e| format!("`{}` stopped at {:.2} s ({e})", x.label, x.simulated_seconds)))
        .collect();
    if stopped.is_empty() {
        let mut c = decide();
        c.claim = claim;
        c
    } else {
        Claim { claim, paper: paper.into(), ours: stopped.join("; "), verdict: Verdict::Undecided("a run stopped".into()) }
    }
}

/// The healthy run of `controller` at viscosity `mu`.
fn find<'a>(m: &'a ModelResults, controller: &str, mu: f64) -> Option<&'a RunOut> {
    m.healthy.iter().find(|x| x.controller == controller && x.viscosity == mu)
}

/// The adaptive policy's mean wave speed at each viscosity (NaN where it did not run or the
/// guard stopped it: a stopped run is never averaged in).
fn adaptive_means(m: &ModelResults) -> Vec<f64> {
    VISCOSITIES.iter().map(|&mu| find(m, "adaptive", mu).filter(|a| a.error.is_none()).map_or(f64::NAN, |a| a.mean_wave_speed)).collect()
}

const NAMES: [&str; 3] = ["low", "intermediate", "high"];

/// The claim table: one row per claim, one column per model.
fn claim_table(r: &Results, plan: &Plan) -> Table {
    let per_model: Vec<(WallModel, Vec<Claim>)> = r.models.iter().map(|m| (m.model, claims(m, plan))).collect();
    let mut header = vec!["claim".to_string(), "paper".to_string()];
    header.extend(per_model.iter().map(|(m, _)| m.title().to_string()));
    let mut t = Table::new(header);
    // Rows in the order of the first model's claims, then any claim only a later one has.
    let mut order: Vec<(String, String)> = Vec::new();
    for (_, claims) in &per_model {
        for c in claims {
            if !order.iter().any(|(k, _)| *k == c.claim) {
                order.push((c.claim.clone(), c.paper.clone()));
            }
        }
    }
    for (claim, paper) in order {
        let mut row = vec![claim.clone(), paper];
        for (_, claims) in &per_model {
            row.push(claims.iter().find(|c| c.claim == claim).map_or("–".to_string(), Claim::cell));
        }
        t.push(row);
    }
    t
}

/// Every claim for one model.
fn claims(m: &ModelResults, plan: &Plan) -> Vec<Claim> {
    let mut c = Vec::new();
    if let Some(sw) = &m.sweep {
        sweep_claims(&mut c, sw, plan);
    }
    healthy_claims(&mut c, m, plan);
    inflamed_claims(&mut c, m);
    c
}

/// ", stopped, not used: 7, 9 cm/s" for the points of `at` the guard stopped (empty if none).
fn stopped_speeds(at: &[&SweepPointOut]) -> String {
    let stopped: Vec<String> = at.iter().filter(|p| !p.completed).map(|p| format!("{:.0}", 100.0 * p.wave_speed)).collect();
    if stopped.is_empty() {
        String::new()
    } else {
        format!(" (stopped, not used: {} cm/s)", stopped.join(", "))
    }
}

/// Measured facts of a sweep at one viscosity that bear on its shape: where v* sits in the
/// range, the tube's collapse, the leak, the scene.
fn sweep_facts(sw: &SweepOut, mu: f64, plan: &Plan) -> String {
    let at: Vec<(usize, &SweepPointOut)> = sw.points.iter().enumerate().filter(|(_, p)| p.viscosity == mu).collect();
    let mut facts = Vec::new();
    let top = plan.sweep_speeds.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if let Some(o) = sw.optimum.iter().find(|o| o.viscosity == mu) {
        if o.wave_speed >= top {
            facts.push(format!("v_COM still rises at the fastest wave, so v* is the top of the swept range ({})", cm(top)));
        }
    }
    let min_strain = at.iter().filter(|(_, p)| p.completed).map(|(_, p)| p.strain).fold(f64::INFINITY, f64::min);
    if min_strain < -0.2 {
        facts.push(format!("the receiving segment collapses (plateau ε down to {})", pct(min_strain)));
    }
    let leak = at.iter().filter_map(|(i, _)| sw.leaked_fraction_max.get(*i).copied()).fold(0.0_f64, f64::max);
    if leak > 0.02 {
        facts.push(format!("up to {} of the luminal liquid leaked through the wall", pct(leak)));
    }
    if !sw.preset.is_empty() && plan.fidelity == Fidelity::Fast {
        facts.push(format!("the sweep ran on `{}` (2D channel), not the paper scene", sw.preset));
    }
    if facts.is_empty() {
        "nothing in the sweep's own data explains it".into()
    } else {
        facts.join("; ")
    }
}

/// The claims of the fixed-wave sweep (Fig. 2).
fn sweep_claims(c: &mut Vec<Claim>, sw: &SweepOut, plan: &Plan) {
    let none = |viscosity| Optimum { viscosity, wave_speed: f64::NAN, v_com: f64::NAN };
    let low = sw.optimum.first().copied().unwrap_or(none(VISCOSITIES[0]));
    c.push(judged("v*, low viscosity", "5 cm/s", cm(low.wave_speed), (low.wave_speed - 0.05).abs() <= 0.0101, || {
        sweep_facts(sw, VISCOSITIES[0], plan)
    }));
    c.push(judged("v_COM at v*, low viscosity", "≈ 1.2 cm/s", cm(low.v_com), (low.v_com - 0.012).abs() <= 0.3 * 0.012, || {
        sweep_facts(sw, VISCOSITIES[0], plan)
    }));
    for (i, name) in NAMES.iter().enumerate() {
        let mu = VISCOSITIES[i];
        let opt = sw.optimum.get(i).copied().unwrap_or(none(mu));
        // Only points that ran to their end (v* is over those already): a point the guard
        // stopped is named, never used.
        let at: Vec<&SweepPointOut> = sw.points.iter().filter(|p| p.viscosity == mu).collect();
        let fastest = at.iter().filter(|p| p.completed).max_by(|a, b| a.wave_speed.total_cmp(&b.wave_speed));
        let ours = format!(
            "v* = {}, v_COM(v*) = {}, at the fastest finished wave ({}) {}{}",
            cm(opt.wave_speed),
            cm(opt.v_com),
            cm(fastest.map_or(f64::NAN, |p| p.wave_speed)),
            cm(fastest.map_or(f64::NAN, |p| p.v_com)),
            stopped_speeds(&at)
        );
        let claim = format!("backflow past v*, {name} viscosity");
        let paper = "an optimum inside 1–10 cm/s; v_COM falls past it";
        let stopped_past = at.iter().any(|p| !p.completed && p.wave_speed > opt.wave_speed);
        if fastest.is_some_and(|f| f.wave_speed > opt.wave_speed) {
            c.push(judged(claim, paper, ours, fastest.is_some_and(|f| f.v_com < opt.v_com), || sweep_facts(sw, mu, plan)));
        } else if fastest.is_some() && !stopped_past {
            // Every faster point finished and none is past v*: v* is the top of the range.
            c.push(judged(claim, paper, ours, false, || sweep_facts(sw, mu, plan)));
        } else {
            c.push(Claim { claim, paper: paper.into(), ours, verdict: Verdict::Undecided("no finished point past v*".into()) });
        }
    }
    let high: Vec<&SweepPointOut> = sw.points.iter().filter(|p| p.viscosity == VISCOSITIES[2]).collect();
    let high_min = high.iter().filter(|p| p.completed).map(|p| p.v_com).fold(f64::INFINITY, f64::min);
    let claim = "v_COM < 0 at high viscosity, fast wave";
    let ours = format!("min v_COM {}{}", cm(high_min), stopped_speeds(&high));
    if high_min.is_finite() {
        c.push(judged(claim, "can go negative", ours, high_min < 0.0, || sweep_facts(sw, VISCOSITIES[2], plan)));
    } else {
        c.push(Claim {
            claim: claim.into(),
            paper: "can go negative".into(),
            ours,
            verdict: Verdict::Undecided("no finished point".into()),
        });
    }
}

/// Measured facts of the adaptive policy's run that bear on its claims.
fn policy_facts(m: &ModelResults, a: &RunOut, v_star: f64, plan: &Plan) -> String {
    let mut facts = vec![format!("its mean v_WAVE is {} against v* = {}", cm(a.mean_wave_speed), cm(v_star))];
    match plan.run_initial_speed {
        Some(v) => facts.push(format!("it started at {} and ran {:.1} s", cm(v), a.simulated_seconds)),
        None => facts.push(format!("it started from rest and ran {:.1} s", a.simulated_seconds)),
    }
    if a.threshold.is_nan() {
        facts.push("it never chose to slow down (no switch point)".into());
    }
    if let Some(t) = &m.training {
        let episodes = t.runs.iter().find(|r| r.name == t.chosen).map_or(0, |r| r.iterations * plan.train_episodes);
        facts.push(format!("the policy was trained for {episodes} episodes on `{}` (the paper: ~20,000 on its scene)", t.preset));
    }
    facts.join("; ")
}

/// The v* the evaluation used at viscosity index `i`.
fn v_star_of(m: &ModelResults, i: usize) -> f64 {
    m.sweep.as_ref().and_then(|sw| sw.optimum.get(i)).map_or(f64::NAN, |o| o.wave_speed)
}

/// "; Δv = … per … bounds the drift to … per s", from the evaluation preset's wave control
/// (empty if it is not policy-controlled or does not load).
fn drift_bound(plan: &Plan, model: WallModel) -> String {
    match presets::get(&plan.episode_preset(model, Scene::Evaluation)).map(|s| s.wave) {
        Some(WaveSpec::Policy { decision_interval, delta_v, .. }) => {
            format!("; Δv = {} per {decision_interval} s bounds the drift to ±{} per s", cm(delta_v), cm(delta_v / decision_interval))
        }
        _ => String::new(),
    }
}

/// The claims of the healthy runs (Fig. 3 and 4), each decided from finished runs only.
fn healthy_claims(c: &mut Vec<Claim>, m: &ModelResults, plan: &Plan) {
    if let (Some(a), Some(f)) = (find(m, "adaptive", VISCOSITIES[0]), find(m, "fixed-vstar", VISCOSITIES[0])) {
        c.push(decided("adaptive beats v*, low viscosity".into(), "adaptive transports more", &[a, f], || {
            judged("", "adaptive transports more", format!("adaptive {} vs fixed {}", cm(a.v_com), cm(f.v_com)), a.v_com > f.v_com, || {
                policy_facts(m, a, v_star_of(m, 0), plan)
            })
        }));
        c.push(decided("speed cut at stretch, low viscosity".into(), "≈ 6%", &[a], || {
            judged("", "≈ 6%", format!("switch point {}", pct(a.threshold)), (a.threshold - 0.06).abs() <= 0.02, || {
                format!("plateau ε {}; {}", pct(a.strain), policy_facts(m, a, v_star_of(m, 0), plan))
            })
        }));
    }
    if let (Some(a), Some(f)) = (find(m, "adaptive", VISCOSITIES[2]), find(m, "fixed-vstar", VISCOSITIES[2])) {
        c.push(decided("adaptive vs v*, high viscosity".into(), "adaptive transports less", &[a, f], || {
            judged("", "adaptive transports less", format!("adaptive {} vs fixed {}", cm(a.v_com), cm(f.v_com)), a.v_com < f.v_com, || {
                policy_facts(m, a, v_star_of(m, 2), plan)
            })
        }));
        c.push(decided("ε < 6% most of the time, high viscosity".into(), "yes", &[a], || {
            judged(
                "",
                "yes",
                format!("{:.0}% of the time", 100.0 * a.fraction_strain_below_6pct),
                a.fraction_strain_below_6pct > 0.5,
                || format!("plateau ε {}; {}", pct(a.strain), policy_facts(m, a, v_star_of(m, 2), plan)),
            )
        }));
    }
    let adaptive = |from: usize| -> Vec<&RunOut> { VISCOSITIES[from..].iter().filter_map(|&mu| find(m, "adaptive", mu)).collect() };
    let means = adaptive_means(m);
    if adaptive(0).len() == 3 {
        c.push(decided("mean v_WAVE, intermediate and high viscosity".into(), "≈ 2 cm/s", &adaptive(1), || {
            judged(
                "",
                "≈ 2 cm/s",
                format!("{} and {}", cm(means[1]), cm(means[2])),
                (means[1] - 0.02).abs() <= 0.01 && (means[2] - 0.02).abs() <= 0.01,
                || {
                    let start = match plan.run_initial_speed {
                        Some(v) => format!("the runs started at {}", cm(v)),
                        None => "the runs started from rest".to_string(),
                    };
                    format!("{start} and lasted {:.1} s{}", plan.run_duration, drift_bound(plan, m.model))
                },
            )
        }));
        c.push(decided("mean v_WAVE falls as viscosity rises".into(), "yes", &adaptive(0), || {
            judged(
                "",
                "yes",
                format!("{} → {} → {}", cm(means[0]), cm(means[1]), cm(means[2])),
                means[0] >= means[1] && means[1] >= means[2],
                || {
                    let strain: Vec<String> = adaptive(0).iter().map(|a| pct(a.strain)).collect();
                    format!("the policy sees only the mean stretch; the plateau ε of its runs: {}", strain.join(" → "))
                },
            )
        }));
    }
    for (i, name) in NAMES.iter().enumerate() {
        if let (Some(o), Some(a)) = (find(m, "omniscient", VISCOSITIES[i]), find(m, "adaptive", VISCOSITIES[i])) {
            let v_star = v_star_of(m, i);
            c.push(decided(format!("omniscient converges to v*, ε not kept low, {name} viscosity"), "yes", &[o, a], || {
                let near = (o.mean_wave_speed - v_star).abs() <= 0.01;
                let higher = o.fraction_strain_below_6pct < a.fraction_strain_below_6pct;
                judged(
                    "",
                    "yes",
                    format!(
                        "mean v_WAVE {} (v* {}), ε < 6% {:.0}% of the time (ENS {:.0}%)",
                        cm(o.mean_wave_speed),
                        cm(v_star),
                        100.0 * o.fraction_strain_below_6pct,
                        100.0 * a.fraction_strain_below_6pct
                    ),
                    near && higher,
                    || {
                        let mut f = Vec::new();
                        if !near {
                            f.push(format!("its mean v_WAVE is {} from v*", cm((o.mean_wave_speed - v_star).abs())));
                        }
                        if !higher {
                            f.push("it keeps ε below 6% at least as often as the ENS policy".to_string());
                        }
                        f.push(format!("it ran {:.1} s", o.simulated_seconds));
                        f.join("; ")
                    },
                )
            }));
        }
    }
}

/// The claims of the inflamed runs (Fig. 5).
fn inflamed_claims(c: &mut Vec<Claim>, m: &ModelResults) {
    let mut slowdown = Vec::new();
    for (i, &mu) in [VISCOSITIES[0], VISCOSITIES[2]].iter().enumerate() {
        let Some(reference) = m.inflamed.iter().find(|x| x.viscosity == mu && x.degree == 0.0) else { continue };
        let name = ["low", "high"][i];
        for x in m.inflamed.iter().filter(|x| x.viscosity == mu && x.degree > 0.0) {
            let claim = format!("inflammation φ = {:.0}% slows the wave, {name} viscosity", x.degree);
            c.push(decided(claim, "slower", &[reference, x], || {
                let (h, v) = (reference.mean_wave_after_onset, x.mean_wave_after_onset);
                judged("", "slower", format!("mean v_WAVE after onset {} vs healthy {}", cm(v), cm(h)), v < h, || {
                    if v == h {
                        "the inflamed and healthy runs chose the same speeds: the perceived stretch ε/(1 − φ) stayed on the same side of the policy's switch".to_string()
                    } else {
                        format!("the inflamed run went {} faster", cm(v - h))
                    }
                })
            }));
            if x.error.is_none() && reference.error.is_none() {
                slowdown.push((i, x.degree, reference.mean_wave_after_onset - x.mean_wave_after_onset));
            }
        }
    }
    let pairs: Vec<(f64, f64, f64)> = slowdown
        .iter()
        .filter(|s| s.0 == 0)
        .filter_map(|lo| slowdown.iter().find(|hi| hi.0 == 1 && hi.1 == lo.1).map(|hi| (lo.1, lo.2, hi.2)))
        .collect();
    if !pairs.is_empty() {
        let ours =
            pairs.iter().map(|(phi, lo, hi)| format!("φ = {phi:.0}%: {} low, {} high", cm(*lo), cm(*hi))).collect::<Vec<_>>().join("; ");
        let more = pairs.iter().all(|(_, lo, hi)| hi > lo);
        c.push(judged("inflammation slows the wave more at high viscosity", "yes", format!("slow-down {ours}"), more, || {
            "the slow-down is not larger at the high viscosity for every φ".to_string()
        }));
    }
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
