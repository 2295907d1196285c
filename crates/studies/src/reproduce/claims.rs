//! The claims of the paper (docs/model.md §7) and each wall model's verdict on them: what the
//! run measured, whether it agrees, and the facts that explain a disagreement.

use super::{Fidelity, ModelResults, Optimum, Plan, Results, RunOut, Scene, SweepOut, SweepPointOut, WallModel, VISCOSITIES};
use peristalsis_core::table::Table;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::WaveSpec;

pub(super) fn cm(x: f64) -> String {
    format!("{:.2} cm/s", 100.0 * x)
}

pub(super) fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1}%", 100.0 * x)
    } else {
        "none".into()
    }
}

/// A claim's verdict.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Verdict {
    Agrees,
    /// With the measured facts that explain it.
    Disagrees(String),
    /// Why it could not be decided.
    Undecided(String),
}

/// One claim of the paper for one model.
#[derive(Debug, Clone)]
pub(super) struct Claim {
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
pub(super) fn judged(claim: impl Into<String>, paper: &str, ours: String, agrees: bool, cause: impl FnOnce() -> String) -> Claim {
    let verdict = if agrees { Verdict::Agrees } else { Verdict::Disagrees(cause()) };
    Claim { claim: claim.into(), paper: paper.into(), ours, verdict }
}

/// A claim that needs `runs`: decided by `decide` only if every one finished; otherwise the
/// runs the guard stopped are named with their cause and time, and nothing is decided.
pub(super) fn decided(claim: String, paper: &str, runs: &[&RunOut], decide: impl FnOnce() -> Claim) -> Claim {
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
pub(super) fn find<'a>(m: &'a ModelResults, controller: &str, mu: f64) -> Option<&'a RunOut> {
    m.healthy.iter().find(|x| x.controller == controller && x.viscosity == mu)
}

/// The adaptive policy's mean wave speed at each viscosity (NaN where it did not run or the
/// guard stopped it: a stopped run is never averaged in).
pub(super) fn adaptive_means(m: &ModelResults) -> Vec<f64> {
    VISCOSITIES.iter().map(|&mu| find(m, "adaptive", mu).filter(|a| a.error.is_none()).map_or(f64::NAN, |a| a.mean_wave_speed)).collect()
}

pub(super) const NAMES: [&str; 3] = ["low", "intermediate", "high"];

/// The claim table: one row per claim, one column per model.
pub(super) fn claim_table(r: &Results, plan: &Plan) -> Table {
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
pub(super) fn claims(m: &ModelResults, plan: &Plan) -> Vec<Claim> {
    let mut c = Vec::new();
    if let Some(sw) = &m.sweep {
        sweep_claims(&mut c, sw, plan);
    }
    healthy_claims(&mut c, m, plan);
    inflamed_claims(&mut c, m);
    c
}

/// ", stopped, not used: 7, 9 cm/s" for the points of `at` the guard stopped (empty if none).
pub(super) fn stopped_speeds(at: &[&SweepPointOut]) -> String {
    let stopped: Vec<String> = at.iter().filter(|p| !p.completed).map(|p| format!("{:.0}", 100.0 * p.wave_speed)).collect();
    if stopped.is_empty() {
        String::new()
    } else {
        format!(" (stopped, not used: {} cm/s)", stopped.join(", "))
    }
}

/// Measured facts of a sweep at one viscosity that bear on its shape: where v* sits in the
/// range, the tube's collapse, the leak, the scene.
pub(super) fn sweep_facts(sw: &SweepOut, mu: f64, plan: &Plan) -> String {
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
pub(super) fn sweep_claims(c: &mut Vec<Claim>, sw: &SweepOut, plan: &Plan) {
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
pub(super) fn policy_facts(m: &ModelResults, a: &RunOut, v_star: f64, plan: &Plan) -> String {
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
pub(super) fn v_star_of(m: &ModelResults, i: usize) -> f64 {
    m.sweep.as_ref().and_then(|sw| sw.optimum.get(i)).map_or(f64::NAN, |o| o.wave_speed)
}

/// "; Δv = … per … bounds the drift to … per s", from the evaluation preset's wave control
/// (empty if it is not policy-controlled or does not load).
pub(super) fn drift_bound(plan: &Plan, model: WallModel) -> String {
    match presets::get(&plan.episode_preset(model, Scene::Evaluation)).map(|s| s.wave) {
        Some(WaveSpec::Policy { decision_interval, delta_v, .. }) => {
            format!("; Δv = {} per {decision_interval} s bounds the drift to ±{} per s", cm(delta_v), cm(delta_v / decision_interval))
        }
        _ => String::new(),
    }
}

/// The claims of the healthy runs (Fig. 3 and 4), each decided from finished runs only.
pub(super) fn healthy_claims(c: &mut Vec<Claim>, m: &ModelResults, plan: &Plan) {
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
pub(super) fn inflamed_claims(c: &mut Vec<Claim>, m: &ModelResults) {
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
