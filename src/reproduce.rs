//! `peristalsis reproduce`: the paper end to end, with an honest report.
//!
//! Stages (each in its own folder under `--out`, resumable with `--resume`):
//! 1. `sweep/`: the fixed-wave sweep (Fig. 2) and v* per viscosity;
//! 2. `train/`: the ENS-shaped policy (stretch input) for several seeds, and the omniscient
//!    baseline; the policy kept is chosen by an explicit rule (highest best-iteration mean
//!    reward);
//! 3. `healthy/`: adaptive against the optimal fixed wave v* at the three viscosities, and
//!    the omniscient policy beside them (Fig. 4);
//! 4. `inflamed/`: healthy, then an inflamed section from the onset, φ = 25, 50, 75 % at the
//!    low and the high viscosity (Fig. 5);
//! 5. `report.md` and its figures: every reproduction target of model-spec 7 with the
//!    paper's statement, our value and whether they agree — every number from the run.

use crate::train_cmd::{train, TrainConfig};
use anyhow::{Context, Result};
use peristalsis_scenarios::control::{Perception, DECREASE, INCREASE};
use peristalsis_scenarios::environment::InitialSpeed;
use peristalsis_scenarios::execute::{execute, read_timeseries, sweep, ExecuteOptions, SweepResult};
use peristalsis_scenarios::output::plot::{multi_panel, Chart, Series, SeriesStyle};
use peristalsis_scenarios::output::{read_csv, write_atomic};
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{InflammationSpec, Scenario, WaveSpec};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The three viscosities of the paper, Pa·s.
const VISCOSITIES: [f64; 3] = [7.85e-3, 7.85e-2, 7.85e-1];

/// Arguments of `peristalsis reproduce`.
#[derive(clap::Args)]
pub struct Args {
    /// `fast` (the 2D channel; the speed-accuracy study finds it within tolerance of the paper
    /// scene at the low viscosity only) or `paper` (the paper's 3D scene; hours).
    #[arg(long, default_value = "fast", value_parser = ["fast", "paper"])]
    fidelity: String,
    /// A ≤ 2-minute smoke run of every stage (short runs, tiny training).
    #[arg(long)]
    quick: bool,
    /// Output directory.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// Keep completed stages in --out and run only the rest.
    #[arg(long)]
    resume: bool,
}

/// Sizes of every stage.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Plan {
    fidelity: String,
    quick: bool,
    sweep_speeds: Vec<f64>,
    sweep_duration: f64,
    train_seeds: Vec<u64>,
    train_iterations: usize,
    train_episodes: usize,
    episode_duration: f64,
    run_duration: f64,
    inflamed_onset: f64,
    inflamed_duration: f64,
}

impl Plan {
    fn new(fidelity: &str, quick: bool) -> Self {
        if quick {
            Plan {
                fidelity: fidelity.into(),
                quick,
                sweep_speeds: vec![0.02, 0.05, 0.08],
                sweep_duration: 1.0,
                train_seeds: vec![1],
                train_iterations: 2,
                train_episodes: 4,
                episode_duration: 1.0,
                run_duration: 1.0,
                inflamed_onset: 0.5,
                inflamed_duration: 1.5,
            }
        } else {
            Plan {
                fidelity: fidelity.into(),
                quick,
                sweep_speeds: (1..=10).map(|k| k as f64 * 0.01).collect(),
                sweep_duration: 5.0,
                train_seeds: vec![1, 2],
                train_iterations: if fidelity == "paper" { 200 } else { 15 },
                train_episodes: 10,
                episode_duration: 5.0,
                run_duration: 10.0,
                inflamed_onset: 10.0,
                inflamed_duration: 30.0,
            }
        }
    }

    fn suffix(&self) -> &'static str {
        if self.fidelity == "paper" {
            ""
        } else {
            "-fast"
        }
    }
}

/// Everything the report needs, saved as `results.json` after each stage.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Results {
    sweep: Option<SweepOut>,
    training: Option<TrainingOut>,
    healthy: Vec<RunOut>,
    inflamed: Vec<RunOut>,
    stage_seconds: Vec<(String, f64)>,
    effective_viscosity_ratio_3d: Option<f64>,
    effective_viscosity_ratio_2d: Option<f64>,
    sound_speeds: Vec<(f64, f64)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct SweepOut {
    points: Vec<(f64, f64, f64, f64, bool)>,
    optimum: Vec<(f64, f64, f64)>,
    /// Largest leaked fraction of the luminal liquid per point, in `points` order.
    #[serde(default)]
    leaked_fraction_max: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct TrainingOut {
    runs: Vec<(String, u64, f64, f64, usize)>,
    chosen: String,
    omniscient: String,
    rule: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct RunOut {
    label: String,
    controller: String,
    viscosity: f64,
    degree: f64,
    dir: String,
    v_com: f64,
    v_com_relative: f64,
    strain: f64,
    mean_wave_speed: f64,
    mean_wave_after_onset: f64,
    fraction_strain_below_6pct: f64,
    threshold: f64,
    error: Option<String>,
}

fn stage_done(dir: &Path) -> bool {
    dir.join("stage.json").exists()
}

fn mark_done(dir: &Path, seconds: f64) -> Result<()> {
    write_atomic(dir.join("stage.json"), format!("{{\"done\": true, \"wall_seconds\": {seconds}}}\n").as_bytes())?;
    Ok(())
}

/// `results.json` for people and tools (NaN written as null), `results.toml` for `--resume`
/// (TOML keeps NaN, which JSON cannot represent).
fn save(results: &Results, out: &Path) -> Result<()> {
    write_atomic(out.join("results.json"), serde_json::to_string_pretty(results)?.as_bytes())?;
    write_atomic(out.join("results.toml"), toml::to_string(results).context("serialising results.toml")?.as_bytes())?;
    Ok(())
}

/// Runs every stage and writes the report.
pub fn run(args: &Args) -> Result<bool> {
    let started = Instant::now();
    let plan = Plan::new(&args.fidelity, args.quick);
    let out = &args.out;
    if !args.resume && out.exists() {
        for stage in ["sweep", "train", "healthy", "inflamed"] {
            let d = out.join(stage);
            if d.exists() {
                std::fs::remove_dir_all(&d).with_context(|| format!("clearing {}", d.display()))?;
            }
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut results: Results = if args.resume {
        match std::fs::read_to_string(out.join("results.toml")) {
            Ok(t) => toml::from_str(&t).with_context(|| format!("reading {} for --resume", out.join("results.toml").display()))?,
            Err(_) => Results::default(),
        }
    } else {
        Results::default()
    };
    write_atomic(out.join("plan.json"), serde_json::to_string_pretty(&plan)?.as_bytes())?;
    eprintln!("reproduce: fidelity {}{} -> {}", plan.fidelity, if plan.quick { " (quick)" } else { "" }, out.display());

    // 1. Sweep.
    let dir = out.join("sweep");
    if !(args.resume && stage_done(&dir) && results.sweep.is_some()) {
        eprintln!("[1/5] fixed-wave sweep: {} speeds x 3 viscosities", plan.sweep_speeds.len());
        let t = Instant::now();
        let base = presets::get(&format!("fixed-wave-sweep{}", plan.suffix())).context("sweep preset")?;
        let mut base = base;
        base.duration = plan.sweep_duration;
        let r: SweepResult = sweep(&base, &plan.sweep_speeds, &VISCOSITIES, &dir, true)?;
        results.sweep = Some(SweepOut {
            points: r.points.iter().map(|p| (p.viscosity, p.wave_speed, p.v_com, p.strain, p.completed)).collect(),
            leaked_fraction_max: r.points.iter().map(|p| p.leaked_fraction_max).collect(),
            optimum: r.optimum.clone(),
        });
        record(&mut results, "sweep", t.elapsed().as_secs_f64());
        mark_done(&dir, t.elapsed().as_secs_f64())?;
        save(&results, out)?;
    }
    let optimum = results.sweep.as_ref().map(|s| s.optimum.clone()).unwrap_or_default();

    // 2. Training.
    let dir = out.join("train");
    if !(args.resume && stage_done(&dir) && results.training.is_some()) {
        let t = Instant::now();
        let mut runs = Vec::new();
        let jobs: Vec<(String, u64, Perception)> = plan
            .train_seeds
            .iter()
            .map(|&s| (format!("ens-seed{s}"), s, Perception::Stretch))
            // Both scenes are lumens full of liquid: the omniscient input carries the
            // content's motion (docs/learning.md, "The omniscient baseline").
            .chain(std::iter::once(("omniscient-seed1".to_string(), 1, Perception::OmniscientMotion)))
            .collect();
        for (k, (name, seed, perception)) in jobs.iter().enumerate() {
            eprintln!(
                "[2/5] training {} ({}/{}): {} iterations x {} episodes",
                name,
                k + 1,
                jobs.len(),
                plan.train_iterations,
                plan.train_episodes
            );
            let cfg = TrainConfig {
                scenario: format!("training{}", plan.suffix()),
                iterations: plan.train_iterations,
                episodes: plan.train_episodes,
                seed: *seed,
                perception: *perception,
                episode_duration: plan.episode_duration,
                // The paper's protocol (from rest) where it can reach v* (the paper scene);
                // a uniform initial speed on the fast fidelity, whose v* (7 cm/s) is beyond
                // the 5 cm/s an episode from rest can reach (docs/learning.md).
                initial_speed: if plan.fidelity == "paper" {
                    InitialSpeed::Fixed(0.0)
                } else {
                    InitialSpeed::Uniform { min: 0.0, max: 0.1 }
                },
                ..TrainConfig::default()
            };
            let o = train(&cfg, &dir.join(name), args.resume, true)?;
            runs.push((name.clone(), *seed, o.last_mean_reward, o.best_mean_reward, o.iterations));
        }
        // The rule: among the stretch-sensing runs, keep the one whose best iteration had
        // the highest mean episode reward (the paper trained four times and picked one).
        let chosen =
            runs.iter().filter(|r| r.0.starts_with("ens")).max_by(|a, b| a.3.total_cmp(&b.3)).map(|r| r.0.clone()).unwrap_or_default();
        results.training = Some(TrainingOut {
            runs,
            chosen,
            omniscient: "omniscient-seed1".into(),
            rule: "the stretch-sensing run whose best iteration had the highest mean episode v_COM".into(),
        });
        record(&mut results, "train", t.elapsed().as_secs_f64());
        mark_done(&dir, t.elapsed().as_secs_f64())?;
        save(&results, out)?;
    }
    let training = results.training.clone().context("training results")?;
    let ens_policy = dir.join(&training.chosen).join("policy.json");
    let omni_policy = dir.join(&training.omniscient).join("policy.json");

    // 3. Healthy: adaptive vs v* vs omniscient.
    let dir = out.join("healthy");
    if !(args.resume && stage_done(&dir) && !results.healthy.is_empty()) {
        eprintln!("[3/5] healthy runs: adaptive, fixed v*, omniscient at 3 viscosities");
        let t = Instant::now();
        results.healthy.clear();
        for (i, &mu) in VISCOSITIES.iter().enumerate() {
            let v_star = optimum.get(i).map_or(0.05, |o| if o.1.is_finite() { o.1 } else { 0.05 });
            for (controller, policy) in [("adaptive", Some(&ens_policy)), ("fixed-vstar", None), ("omniscient", Some(&omni_policy))] {
                let label = format!("{controller}-mu{mu:.2e}");
                let mut s = episode_scenario(&plan, mu, plan.run_duration)?;
                if policy.is_none() {
                    s.wave = WaveSpec::Fixed { speed: v_star };
                }
                let r = run_one(&s, &dir.join(&label), policy.map(|p| p.as_path()), &label, controller, mu, 0.0, f64::INFINITY)?;
                results.healthy.push(r);
            }
        }
        figure4(&results.healthy, &dir)?;
        record(&mut results, "healthy", t.elapsed().as_secs_f64());
        mark_done(&dir, t.elapsed().as_secs_f64())?;
        save(&results, out)?;
    }

    // 4. Inflamed.
    let dir = out.join("inflamed");
    if !(args.resume && stage_done(&dir) && !results.inflamed.is_empty()) {
        eprintln!("[4/5] inflamed runs: φ = 0, 25, 50, 75 % at low and high viscosity");
        let t = Instant::now();
        results.inflamed.clear();
        for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
            for degree in [0.0, 25.0, 50.0, 75.0] {
                let label = format!("phi{degree:.0}-mu{mu:.2e}");
                let mut s = episode_scenario(&plan, mu, plan.inflamed_duration)?;
                if degree > 0.0 {
                    s.inflammation = Some(InflammationSpec { degree, region: None, onset: plan.inflamed_onset });
                }
                let r = run_one(&s, &dir.join(&label), Some(&ens_policy), &label, "adaptive", mu, degree, plan.inflamed_onset)?;
                results.inflamed.push(r);
            }
        }
        figure5(&results.inflamed, &dir, plan.inflamed_onset)?;
        record(&mut results, "inflamed", t.elapsed().as_secs_f64());
        mark_done(&dir, t.elapsed().as_secs_f64())?;
        save(&results, out)?;
    }

    // 5. Report.
    eprintln!("[5/5] report");
    let t = Instant::now();
    let sw = peristalsis_sph::validation::shear_wave(Some(20))?;
    results.effective_viscosity_ratio_3d = sw.details.iter().find(|d| d.0 == "monaghan_label_over_effective_3d").map(|d| d.1);
    results.sound_speeds =
        VISCOSITIES.iter().map(|&mu| (mu, episode_scenario(&plan, mu, 1.0).map_or(f64::NAN, |s| s.sound_speed()))).collect();
    record(&mut results, "report", t.elapsed().as_secs_f64());
    save(&results, out)?;
    let report = report(&results, &plan, started.elapsed().as_secs_f64());
    write_atomic(out.join("report.md"), report.as_bytes())?;
    println!("report: {} ({:.0} s)", out.join("report.md").display(), started.elapsed().as_secs_f64());
    Ok(true)
}

fn record(results: &mut Results, stage: &str, seconds: f64) {
    results.stage_seconds.retain(|s| s.0 != stage);
    results.stage_seconds.push((stage.into(), seconds));
}

/// The episode scenario of this fidelity at a viscosity: policy control, greedy.
fn episode_scenario(plan: &Plan, viscosity: f64, duration: f64) -> Result<Scenario> {
    let mut s = presets::get(&format!("training{}", plan.suffix())).context("training preset")?;
    s.liquid.viscosity = viscosity;
    s.duration = duration;
    s.outputs.plots = true;
    if let WaveSpec::Policy { greedy, .. } = &mut s.wave {
        *greedy = true;
    }
    Ok(s)
}

#[allow(clippy::too_many_arguments)]
fn run_one(
    s: &Scenario,
    dir: &Path,
    policy: Option<&Path>,
    label: &str,
    controller: &str,
    mu: f64,
    degree: f64,
    onset: f64,
) -> Result<RunOut> {
    let mut s = s.clone();
    s.name = label.into();
    let opts = ExecuteOptions { policy: policy.map(Path::to_path_buf), progress: true, ..ExecuteOptions::default() };
    let summary = execute(&s, dir, &opts).with_context(|| format!("run {label}"))?;
    let (cols, rows) = read_timeseries(dir)?;
    let col = |name: &str| cols.iter().position(|c| c == name);
    let (it, iv, ie) = (col("t").unwrap_or(0), col("v_wave").unwrap_or(1), col("strain").unwrap_or(7));
    let after: Vec<&Vec<f64>> = rows.iter().filter(|r| r[it] >= onset).collect();
    let mean_after = if after.is_empty() { f64::NAN } else { after.iter().map(|r| r[iv]).sum::<f64>() / after.len() as f64 };
    let below = rows.iter().filter(|r| r[ie] < 0.06).count() as f64 / rows.len().max(1) as f64;
    let threshold = decision_threshold(dir, &rows, it, ie);
    Ok(RunOut {
        label: label.into(),
        controller: controller.into(),
        viscosity: mu,
        degree,
        dir: dir.display().to_string(),
        v_com: summary.plateau.v_com,
        v_com_relative: summary.plateau.v_com_relative,
        strain: summary.plateau.strain,
        mean_wave_speed: summary.mean_wave_speed,
        mean_wave_after_onset: mean_after,
        fraction_strain_below_6pct: below,
        threshold,
        error: summary.error,
    })
}

/// The stretch at which the policy switches from speeding up to slowing down: the midpoint
/// of the mean ε at "increase" decisions and at "decrease" decisions (NaN if one is absent).
fn decision_threshold(dir: &Path, rows: &[Vec<f64>], it: usize, ie: usize) -> f64 {
    let Ok((_, decisions)) = read_csv(dir.join("decisions.csv")) else { return f64::NAN };
    let strain_at = |t: f64| rows.iter().min_by(|a, b| (a[it] - t).abs().total_cmp(&(b[it] - t).abs())).map_or(f64::NAN, |r| r[ie]);
    let mean = |action: usize| {
        let v: Vec<f64> = decisions.iter().filter(|d| d[1] as usize == action).map(|d| strain_at(d[0])).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    0.5 * (mean(INCREASE) + mean(DECREASE))
}

fn series_of(dir: &str, column: &str, scale: f64) -> Vec<(f64, f64)> {
    let Ok((cols, rows)) = read_timeseries(Path::new(dir)) else { return Vec::new() };
    let (Some(it), Some(ic)) = (cols.iter().position(|c| c == "t"), cols.iter().position(|c| c == column)) else { return Vec::new() };
    rows.iter().map(|r| (r[it], scale * r[ic])).collect()
}

fn figure4(runs: &[RunOut], dir: &Path) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &VISCOSITIES {
        for (column, label, scale) in [("v_com", "v_COM [cm/s]", 100.0), ("strain", "ε [%]", 100.0), ("v_wave", "v_WAVE [cm/s]", 100.0)] {
            let series = runs
                .iter()
                .filter(|r| r.viscosity == mu)
                .map(|r| Series { name: r.controller.clone(), points: series_of(&r.dir, column, scale), style: SeriesStyle::Line })
                .collect();
            charts.push(Chart {
                title: format!("μ = {mu:.2e} Pa·s"),
                x_label: "t [s]".into(),
                y_label: label.into(),
                series,
                ..Chart::default()
            });
        }
    }
    multi_panel(dir.join("figure4"), &charts, 3)?;
    Ok(())
}

fn figure5(runs: &[RunOut], dir: &Path, onset: f64) -> Result<()> {
    let mut charts = Vec::new();
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        let series = runs
            .iter()
            .filter(|r| r.viscosity == mu)
            .map(|r| Series {
                name: format!("φ = {:.0}%", r.degree), points: series_of(&r.dir, "v_wave", 100.0), style: SeriesStyle::Line
            })
            .collect();
        charts.push(Chart {
            title: format!("μ = {mu:.2e} Pa·s, inflamed from t = {onset} s"),
            x_label: "t [s]".into(),
            y_label: "v_WAVE [cm/s]".into(),
            series,
            ..Chart::default()
        });
    }
    multi_panel(dir.join("figure5"), &charts, 2)?;
    Ok(())
}

fn yes(b: bool) -> &'static str {
    if b {
        "agrees"
    } else {
        "**disagrees**"
    }
}

fn report(r: &Results, plan: &Plan, wall: f64) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let cm = |x: f64| format!("{:.2} cm/s", 100.0 * x);
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(
        s,
        "Fidelity **{}**{}. Every number below was computed by this run (`results.json` holds them); nothing is typed in by hand. Wall time {:.0} s.\n",
        plan.fidelity,
        if plan.quick { " (quick smoke run: numbers are not meaningful)" } else { "" },
        wall
    );
    if plan.fidelity == "fast" {
        let _ = writeln!(
            s,
            "The fast fidelity is the 2D channel between two membrane walls. The speed-accuracy study (`peristalsis study speed-accuracy`, docs/speed-accuracy.md) found no fidelity cheaper than the paper's scene within its tolerance (plateau v_COM within 25%, v* within one speed step) at all three viscosities; the channel is within it at the low viscosity only, so its intermediate- and high-viscosity numbers are biased. It stays the default because the paper scene does not fit the 15-minute budget; `--fidelity paper` runs the real thing. The channel also leaks more (liquid slips between the wall particles of a 2D chain).\n"
        );
    }
    let _ = writeln!(s, "## Reproduction targets (model-spec 7)\n\n| target | paper | ours | verdict |\n|---|---|---|---|");
    if let Some(sw) = &r.sweep {
        let low = sw.optimum.first().copied().unwrap_or((0.0, f64::NAN, f64::NAN));
        let _ = writeln!(
            s,
            "| optimal fixed wave, low viscosity | v* = 5 cm/s | v* = {} | {} |",
            cm(low.1),
            yes((low.1 - 0.05).abs() <= 0.0101)
        );
        let _ = writeln!(s, "| v_COM at v*, low viscosity | ≈ 1.2 cm/s | {} | {} |", cm(low.2), yes((low.2 - 0.012).abs() <= 0.3 * 0.012));
        for (i, name) in ["low", "intermediate", "high"].iter().enumerate() {
            let mu = VISCOSITIES[i];
            let pts: Vec<_> = sw.points.iter().filter(|p| p.0 == mu).collect();
            let opt = sw.optimum.get(i).copied().unwrap_or((mu, f64::NAN, f64::NAN));
            let fastest = pts.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map_or(f64::NAN, |p| p.2);
            let backflow = fastest < opt.2;
            let _ = writeln!(
                s,
                "| backflow past v* ({name} viscosity) | v_COM falls past v* | v* = {}, v_COM(v*) = {}, v_COM at the fastest wave = {} | {} |",
                cm(opt.1),
                cm(opt.2),
                cm(fastest),
                yes(backflow)
            );
        }
        let high_min = sw.points.iter().filter(|p| p.0 == VISCOSITIES[2]).map(|p| p.2).fold(f64::INFINITY, f64::min);
        let _ =
            writeln!(s, "| high viscosity, fast wave | v_COM can go negative | min v_COM = {} | {} |", cm(high_min), yes(high_min < 0.0));
    }
    let find = |c: &str, mu: f64| r.healthy.iter().find(|x| x.controller == c && x.viscosity == mu);
    if let (Some(a), Some(f)) = (find("adaptive", VISCOSITIES[0]), find("fixed-vstar", VISCOSITIES[0])) {
        let _ = writeln!(
            s,
            "| adaptive vs v*, low viscosity | adaptive transports more | adaptive {} vs fixed {} | {} |",
            cm(a.v_com),
            cm(f.v_com),
            yes(a.v_com > f.v_com)
        );
        let _ = writeln!(
            s,
            "| speed cut at stretch (low viscosity) | ≈ 6% | {:.1}% (switch point) | {} |",
            100.0 * a.threshold,
            yes((a.threshold - 0.06).abs() <= 0.02)
        );
    }
    if let (Some(a), Some(f)) = (find("adaptive", VISCOSITIES[2]), find("fixed-vstar", VISCOSITIES[2])) {
        let _ = writeln!(
            s,
            "| adaptive vs v*, high viscosity | adaptive transports less | adaptive {} vs fixed {} | {} |",
            cm(a.v_com),
            cm(f.v_com),
            yes(a.v_com < f.v_com)
        );
        let _ = writeln!(
            s,
            "| ε < 6% most of the time, high viscosity | yes | {:.0}% of the time | {} |",
            100.0 * a.fraction_strain_below_6pct,
            yes(a.fraction_strain_below_6pct > 0.5)
        );
    }
    let means: Vec<f64> = VISCOSITIES.iter().map(|&mu| find("adaptive", mu).map_or(f64::NAN, |a| a.mean_wave_speed)).collect();
    let _ = writeln!(
        s,
        "| mean v_WAVE, intermediate and high viscosity | ≈ 2 cm/s | {} and {} | {} |",
        cm(means[1]),
        cm(means[2]),
        yes((means[1] - 0.02).abs() <= 0.01 && (means[2] - 0.02).abs() <= 0.01)
    );
    let _ = writeln!(
        s,
        "| wave speed falls as viscosity rises | yes | {} → {} → {} | {} |",
        cm(means[0]),
        cm(means[1]),
        cm(means[2]),
        yes(means[0] >= means[1] && means[1] >= means[2])
    );
    for (i, name) in ["low", "intermediate", "high"].iter().enumerate() {
        if let (Some(o), Some(a)) = (find("omniscient", VISCOSITIES[i]), find("adaptive", VISCOSITIES[i])) {
            let v_star = r.sweep.as_ref().and_then(|sw| sw.optimum.get(i)).map_or(f64::NAN, |o| o.1);
            let _ = writeln!(
                s,
                "| omniscient policy, {name} viscosity | converges to v*, ε not kept low | mean v_WAVE {} (v* {}), ε < 6% {:.0}% of the time (ENS {:.0}%) | {} |",
                cm(o.mean_wave_speed),
                cm(v_star),
                100.0 * o.fraction_strain_below_6pct,
                100.0 * a.fraction_strain_below_6pct,
                yes((o.mean_wave_speed - v_star).abs() <= 0.01 && o.fraction_strain_below_6pct < a.fraction_strain_below_6pct)
            );
        }
    }
    for &mu in &[VISCOSITIES[0], VISCOSITIES[2]] {
        let healthy = r.inflamed.iter().find(|x| x.viscosity == mu && x.degree == 0.0).map_or(f64::NAN, |x| x.mean_wave_after_onset);
        for x in r.inflamed.iter().filter(|x| x.viscosity == mu && x.degree > 0.0) {
            let _ = writeln!(
                s,
                "| inflammation φ = {:.0}% slows the wave (μ = {:.1e}) | slower | mean v_WAVE after onset {} vs healthy {} | {} |",
                x.degree,
                mu,
                cm(x.mean_wave_after_onset),
                cm(healthy),
                yes(x.mean_wave_after_onset < healthy)
            );
        }
    }
    // Likely reasons for the disagreements, each triggered by what the run measured.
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
    let same = VISCOSITIES.iter().all(|&mu| match (find("adaptive", mu), find("omniscient", mu)) {
        (Some(a), Some(o)) => a.mean_wave_speed == o.mean_wave_speed && a.v_com == o.v_com,
        _ => false,
    });
    if same {
        reasons.push("the stretch-sensing and the omniscient policies behave identically: neither uses its input differently (see their policy maps, train/*/policy_map.png). Where episodes start from rest the speed cannot pass Δv·duration/interval (5 cm/s at the paper's settings), so on a scene whose v* is 5 cm/s or more \"always faster\" is optimal inside every episode and nothing about slowing down can be learned (docs/learning.md).".to_string());
    }
    if r.healthy.iter().any(|x| x.controller == "adaptive" && x.threshold.is_nan()) {
        reasons.push("the learned stretch threshold is undefined (NaN) where the policy never chose to slow down.".to_string());
    }
    if plan.fidelity == "fast" {
        reasons.push("the fast fidelity is a 2D channel, not the paper's 3D tube: a 2D wall is a chain with gaps, so liquid leaks at fast waves, and the optimum v* shifts.".to_string());
    }
    if !reasons.is_empty() {
        let _ = writeln!(s, "\n### Likely reasons for the disagreements (from this run's data)\n");
        for x in reasons {
            let _ = writeln!(s, "- {x}");
        }
    }
    let _ = writeln!(s, "\n## In-vivo comparisons\n");
    for (i, mu) in VISCOSITIES.iter().enumerate() {
        if let Some(a) = find("adaptive", *mu) {
            let _ = writeln!(
                s,
                "- μ = {mu:.2e} Pa·s: mean v_WAVE of the policy {} (in vivo 0.2–12 cm/s, typically ~2 cm/s): {}.",
                cm(means[i]),
                yes((0.002..=0.12).contains(&means[i]))
            );
            let _ = writeln!(s, "  learned stretch threshold {:.1}% (in vivo ~7%).", 100.0 * a.threshold);
        }
    }
    let _ = writeln!(s, "\n## What the liquid really is (model-spec 2.2)\n");
    for (mu, c0) in &r.sound_speeds {
        let _ = writeln!(s, "- label μ = {mu:.2e} Pa·s → sound speed c₀ = {c0:.4} m/s; Mach number at a 10 cm/s wave: {:.1}.", 0.1 / c0);
    }
    if let Some(q) = r.effective_viscosity_ratio_3d {
        let _ = writeln!(s, "- measured in this run (3D shear wave, `validate shear-wave`): the LAMMPS-compatible viscosity's effective value is the label / {q:.2}.");
    }
    if let Some(sw) = &r.sweep {
        // The paper's wall leaks by design (model-spec 1.4): measured, never a stop in its model.
        let worst = sw.points.iter().zip(&sw.leaked_fraction_max).max_by(|a, b| a.1.total_cmp(b.1));
        if let Some((p, leak)) = worst {
            let _ = writeln!(
                s,
                "\nLeak: the sweep's largest leaked fraction of the luminal liquid is {:.1}% (μ = {:.2e} Pa·s, v_WAVE = {}); per point in `sweep/sweep.csv` (`leaked_fraction_max`).",
                100.0 * leak,
                p.0,
                cm(p.1)
            );
        }
    }
    let _ = writeln!(s, "\n## Training\n");
    if let Some(t) = &r.training {
        let _ = writeln!(s, "Rule for the policy kept: {}. Kept: `{}`.\n\n| run | seed | last mean reward | best mean reward | iterations |\n|---|---|---|---|---|", t.rule, t.chosen);
        for (name, seed, last, best, it) in &t.runs {
            let _ = writeln!(s, "| {name} | {seed} | {} | {} | {it} |", cm(*last), cm(*best));
        }
    }
    let _ = writeln!(s, "\n## Runs\n\n| run | v_COM | v_COM rel. wall | ε | mean v_WAVE | stopped early |\n|---|---|---|---|---|---|");
    for x in r.healthy.iter().chain(&r.inflamed) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2}% | {} | {} |",
            x.label,
            cm(x.v_com),
            cm(x.v_com_relative),
            100.0 * x.strain,
            cm(x.mean_wave_speed),
            x.error.as_deref().unwrap_or("no")
        );
    }
    let _ = writeln!(s, "\n## Figures\n\n- Fig. 2: `sweep/sweep.png`\n- Fig. 4: `healthy/figure4.png`\n- Fig. 5: `inflamed/figure5.png`\n\n## Cost\n\n| stage | wall seconds |\n|---|---|");
    for (stage, secs) in &r.stage_seconds {
        let _ = writeln!(s, "| {stage} | {secs:.1} |");
    }
    s
}
