//! Calibrating the reduced-order training environment against the paper's scene: the runs it
//! is fitted on and qualified against ([`plan`], recorded by [`record`] and cached), the fit and
//! the qualification table ([`calibrate`]).
//!
//! A recorded run is an episode of the training scenario (`training` for the paper's wall,
//! `training-sealed` for the sealed wall) at one of the three viscosities of
//! [`paper::VISCOSITIES`], 10 s after settling, whose actions are all "keep" (a fixed wave)
//! or a random sequence ([`peristalsis_scenarios::calibrated::random_actions`]); one sample
//! per decision interval (0.1 s): the mean receiving-segment strain, the luminal centre of
//! mass, the wave's speed and position.

use crate::train::{training_setup, TrainConfig};
use anyhow::{bail, Context, Result};
use peristalsis_core::paper;
use peristalsis_core::table::Table;
use peristalsis_enteric_nn::{AdamParams, Network};
use peristalsis_rl::Environment;
use peristalsis_rl::{ActionSelection, EntericPolicy, EvaluationConfig};
use peristalsis_scenarios::calibrated::environment::CalibratedSettings;
use peristalsis_scenarios::calibrated::file::{HeldOutRow, OptimumRow, Qualification, TransferRow};
use peristalsis_scenarios::calibrated::CalibratedFactory;
use peristalsis_scenarios::calibrated::{fit, ActionPlan, ActionSegment, Calibration, ModelForm, ReducedModel, RunPlan, Trace};
use peristalsis_scenarios::control::{DECREASE, KEEP};
use peristalsis_scenarios::environment::Viscosity;
use peristalsis_scenarios::environment::{InitialSpeed, PeristalsisEnvironment};
use peristalsis_scenarios::execute::with_spinner;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// The wall model a calibration is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallModel {
    /// The paper's wall (`training`).
    Paper,
    /// The sealed wall (`training-sealed`).
    Sealed,
}

impl WallModel {
    /// The name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            WallModel::Paper => "paper",
            WallModel::Sealed => "sealed",
        }
    }

    /// The training scenario (preset) of this wall.
    pub fn training_scenario(self) -> &'static str {
        match self {
            WallModel::Paper => "training",
            WallModel::Sealed => "training-sealed",
        }
    }
}

impl std::str::FromStr for WallModel {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "paper" => Ok(WallModel::Paper),
            "sealed" => Ok(WallModel::Sealed),
            other => Err(format!("`{other}`: the wall model is `paper` or `sealed`")),
        }
    }
}

/// Duration of every recorded run, s (the qualification asks for ≥ 10 s held-out runs).
pub const RUN_DURATION: f64 = 10.0;

/// The runs of a calibration, the same for both walls. Per viscosity, fitted on: two random
/// action sequences (from rest and from 3 cm/s) and fixed waves at 3, 6 and 9 cm/s (below, at
/// and past the sweep's optima, so the fixed-wave curve is fitted over the range the policy
/// can reach rather than extrapolated); held out: three random sequences with other seeds
/// (from rest, 2 and 5 cm/s). 10 s each: 24 runs (docs/learning.md gives their cost), and the
/// fitting runs of [`coverage_runs`].
pub fn plan() -> Vec<RunPlan> {
    let mut runs = Vec::new();
    let tags = ["low", "mid", "high"];
    for (held_out, starts, seed0) in [(false, &[0.0, 0.03][..], 1000), (true, &[0.0, 0.02, 0.05][..], 2000)] {
        for (i, &viscosity) in paper::VISCOSITIES.iter().enumerate() {
            if !held_out {
                for v in [0.03, 0.06, 0.09] {
                    runs.push(RunPlan {
                        name: format!("fixed-{}-{:.0}cm", tags[i], 100.0 * v),
                        viscosity,
                        duration: RUN_DURATION,
                        initial_speed: v,
                        actions: ActionPlan::Fixed,
                        held_out,
                    });
                }
            }
            for (j, &v0) in starts.iter().enumerate() {
                let seed = seed0 + 10 * i as u64 + j as u64;
                runs.push(RunPlan {
                    name: format!("{}-{}-{seed}", if held_out { "held" } else { "fit" }, tags[i]),
                    viscosity,
                    duration: RUN_DURATION,
                    initial_speed: v0,
                    actions: ActionPlan::Random { seed },
                    held_out,
                });
            }
        }
    }
    runs.extend(coverage_runs());
    runs
}

/// Fitting runs for the regions of (speed, history) the runs above leave out: per viscosity,
/// random sequences from 5 and 8 cm/s (seeds 1002 + 10·i and 1003 + 10·i; no other run
/// starts faster than 3 cm/s); fixed waves at 1 cm/s (high viscosity) and 4 cm/s (middle
/// viscosity, between the fixed 3 and 6 cm/s); a slow-down from 4 to 1 cm/s held for 7 s at
/// the high viscosity; a wave at 5 cm/s brought to rest and held there at the middle one;
/// two random sequences from rest at the low and at the middle viscosity (seeds 1004, 1005,
/// 1014, 1015; the wall a wave leaves at rest from the start is not the wall a wave brought to
/// rest leaves).
pub fn coverage_runs() -> Vec<RunPlan> {
    let tags = ["low", "mid", "high"];
    let [_, mid, high] = paper::VISCOSITIES;
    let run = |name: String, viscosity: f64, initial_speed: f64, actions: ActionPlan| RunPlan {
        name,
        viscosity,
        duration: RUN_DURATION,
        initial_speed,
        actions,
        held_out: false,
    };
    let mut runs = Vec::new();
    for (i, &viscosity) in paper::VISCOSITIES.iter().enumerate() {
        for (j, v0) in [(2, 0.05), (3, 0.08)] {
            let seed = 1000 + 10 * i as u64 + j;
            runs.push(run(format!("fit-{}-{seed}", tags[i]), viscosity, v0, ActionPlan::Random { seed }));
        }
    }
    runs.push(run("fixed-high-1cm".into(), high, 0.01, ActionPlan::Fixed));
    runs.push(run("fixed-mid-4cm".into(), mid, 0.04, ActionPlan::Fixed));
    let segment = |action, decisions| ActionSegment { action, decisions };
    runs.push(run("slow-high-4to1cm".into(), high, 0.04, ActionPlan::Scripted { segments: vec![segment(DECREASE, 30)] }));
    runs.push(run("stop-mid-5cm".into(), mid, 0.05, ActionPlan::Scripted { segments: vec![segment(KEEP, 20), segment(DECREASE, 50)] }));
    for i in [0, 1] {
        for j in [4, 5] {
            let seed = 1000 + 10 * i as u64 + j;
            runs.push(run(format!("fit-{}-{seed}", tags[i]), paper::VISCOSITIES[i], 0.0, ActionPlan::Random { seed }));
        }
    }
    runs
}

/// The cache file of a run: `<data>/<wall>/<name>.json`.
pub fn trace_path(data: &Path, wall: WallModel, run: &RunPlan) -> PathBuf {
    data.join(wall.name()).join(format!("{}.json", run.name))
}

/// The format tag of a cached trace.
const TRACE_FORMAT: &str = "peristalsis-calibration-trace";

/// The version of the traces [`record`] writes and [`cached`] reads. Version 2: recorded with
/// a periodic wrap that counts every crossing. Version-1 traces (still read by [`load_trace`])
/// hold a luminal centre of mass that lost a box length for every particle whose wrap landed
/// on the upper bound by rounding (measured in docs/learning.md), so a cache of them is
/// recorded again, not reused.
const TRACE_VERSION: u32 = 2;

/// Reads the cached trace of `run`, if there is one recorded for this very plan.
pub fn cached(data: &Path, wall: WallModel, run: &RunPlan) -> Option<Trace> {
    let trace: Trace = peristalsis_enteric_nn::file::read_versioned_json(&trace_path(data, wall, run), TRACE_FORMAT, TRACE_VERSION).ok()?;
    (trace.plan == *run).then_some(trace)
}

/// Records `run` on the paper scene with `wall` (or returns its cached trace) and caches it.
pub fn record(data: &Path, wall: WallModel, run: &RunPlan, progress: bool) -> Result<Trace> {
    if let Some(trace) = cached(data, wall, run) {
        return Ok(trace);
    }
    let trace = record_on(wall.training_scenario(), run, progress)?;
    let path = trace_path(data, wall, run);
    std::fs::create_dir_all(path.parent().expect("a cache file has a directory"))
        .with_context(|| format!("creating {}", path.display()))?;
    peristalsis_enteric_nn::file::write_versioned_json(&path, TRACE_FORMAT, TRACE_VERSION, &trace)?;
    Ok(trace)
}

/// Writes a trace as a cache file would hold it.
pub fn save_trace(path: &Path, trace: &Trace) -> Result<()> {
    Ok(peristalsis_enteric_nn::file::write_versioned_json(path, TRACE_FORMAT, TRACE_VERSION, trace)?)
}

/// Reads a trace written by [`save_trace`] or [`record`], of this version or version 1.
pub fn load_trace(path: &Path) -> Result<Trace> {
    use peristalsis_enteric_nn::file::read_versioned_json;
    read_versioned_json(path, TRACE_FORMAT, TRACE_VERSION).or_else(|e| read_versioned_json(path, TRACE_FORMAT, 1).map_err(|_| e.into()))
}

/// Records `run` with the training scenario (file or preset) `scenario`, uncached.
pub fn record_on(scenario: &str, run: &RunPlan, progress: bool) -> Result<Trace> {
    let cfg = TrainConfig { scenario: scenario.into(), episode_duration: run.duration, ..TrainConfig::default() };
    let setup = training_setup(&cfg)?;
    let mut settings = setup.factory.settings.clone();
    settings.initial_speed = InitialSpeed::Fixed(run.initial_speed);
    let decisions = (run.duration / settings.decision_interval).round() as usize;
    let actions = run.action_sequence(decisions);
    let started = Instant::now();
    let mut env = PeristalsisEnvironment::new(setup.factory.builder.clone(), run.viscosity, settings.clone());
    let mean = |obs: &[f64]| obs.iter().sum::<f64>() / obs.len().max(1) as f64;
    let obs = with_spinner(progress, &format!("{} [{scenario}]: building and settling the world", run.name), || env.reset(0))?;
    let sensors = obs.len();
    let sim = env.simulation().context("the environment has a world after reset")?;
    let axial_pitch = sim.axial_pitch();
    let mut trace = Trace {
        plan: run.clone(),
        decision_interval: settings.decision_interval,
        axial_pitch,
        sensors,
        actions: Vec::with_capacity(decisions),
        wave_speed: Vec::with_capacity(decisions),
        wave_position: vec![sim.actuator().position],
        strain: vec![mean(&obs)],
        com: vec![sim.luminal_com()],
        wall_seconds: 0.0,
    };
    for (k, &action) in actions.iter().enumerate() {
        let step = env.step(action)?;
        if let Some(trip) = env.guard_trip() {
            bail!("run {} ({scenario}): the guard tripped at decision {k}: {trip}", run.name);
        }
        let sim = env.simulation().context("the environment has a world")?;
        trace.actions.push(action);
        trace.wave_speed.push(sim.actuator().wave_speed);
        trace.wave_position.push(sim.actuator().position);
        trace.strain.push(mean(&step.obs));
        trace.com.push(sim.luminal_com());
        if progress && (k + 1) % 10 == 0 {
            eprintln!(
                "{} [{}]: t = {:.1} s, v_WAVE = {:.1} cm/s, ε = {:.1}%, wall {:.0} s",
                run.name,
                scenario,
                (k + 1) as f64 * settings.decision_interval,
                100.0 * sim.actuator().wave_speed,
                100.0 * mean(&step.obs),
                started.elapsed().as_secs_f64()
            );
        }
        if step.terminated {
            break;
        }
    }
    trace.wall_seconds = started.elapsed().as_secs_f64();
    Ok(trace)
}

/// The model form `calibrate` fits (docs/decisions.md, "The calibrated training
/// environment"): no output lags (ε and v_COM from the wave history alone), the current
/// speed's hat basis on 0, 1, …, 10 cm/s, the mean speed over the last 1, 3 and 8 s on 0, 1,
/// 2, 4, 6, 10 cm/s, the travelled distance's hat basis on 0, 0.1, …, 0.4, 0.45, …, 0.6, 0.7
/// m (dense where the receiving segment reaches the rings the wave closed at the start), the
/// elapsed time's on 0, 0.2, 0.5, 1, 2, 4, 10 s, one ripple harmonic; every coefficient
/// quadratic in log viscosity (the three recorded viscosities).
pub fn default_form() -> ModelForm {
    let cm = |v: &[f64]| v.iter().map(|x| x * 0.01).collect::<Vec<f64>>();
    ModelForm {
        output_lags: 0,
        input_lags: 1,
        speed_knots: (0..=10).map(|i| f64::from(i) * 0.01).collect(),
        viscosity_reference: paper::VISCOSITIES[1],
        viscosity_degree: 2,
        distance_knots: vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.55, 0.6, 0.7],
        ripple_harmonics: 1,
        onset_terms: 0,
        speed_windows: vec![10, 30, 80],
        window_knots: cm(&[0.0, 1.0, 2.0, 4.0, 6.0, 10.0]),
        time_knots: vec![0.0, 0.2, 0.5, 1.0, 2.0, 4.0, 10.0],
    }
}

/// The ridge λ `calibrate` fits with (relative to the scaled columns, fit module docs),
/// chosen by leave-one-run-out cross-validation over the fitting runs ([`cross_validate`]).
pub const DEFAULT_RIDGE: f64 = 1e-3;

/// Largest ridge λ `calibrate` accepts: λ is relative to the unit-RMS columns, so past 1e6 the
/// fit is the regularisation alone (every coefficient ~0).
pub const MAX_RIDGE: f64 = 1e6;

/// Checks `calibrate`'s numbers before any run is recorded (a recording takes minutes a
/// run): the ridge λ in [0, 1e6] and the transfer episodes' initial speed in [0, 1] m/s
/// (the training scenario's own range is checked when its episodes are built). The error
/// names the option and the range.
pub fn check_options(ridge: f64, transfer_initial_speed: f64) -> Result<()> {
    if !(ridge.is_finite() && (0.0..=MAX_RIDGE).contains(&ridge)) {
        bail!("invalid --ridge {ridge}: valid range [0, {MAX_RIDGE:e}]");
    }
    if !(transfer_initial_speed.is_finite() && (0.0..=1.0).contains(&transfer_initial_speed)) {
        bail!("invalid --transfer-initial-speed {transfer_initial_speed}: valid range [0, 1] m/s");
    }
    Ok(())
}

/// Leave-one-run-out cross-validation over the runs of `traces` that are not held out: each
/// is left out in turn, the model fitted on the others and run on it as on a held-out run.
pub fn cross_validate(traces: &[Trace], form: &ModelForm, ridge: f64) -> Result<Vec<HeldOutRow>> {
    let fitted: Vec<&Trace> = traces.iter().filter(|t| !t.plan.held_out).collect();
    fitted
        .iter()
        .enumerate()
        .map(|(i, left_out)| {
            let others: Vec<&Trace> = fitted.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, t)| *t).collect();
            let model = fit(form, &others, ridge).with_context(|| format!("fit without {}", left_out.plan.name))?;
            Ok(held_out_row(&model, left_out))
        })
        .collect()
}

/// Decisions per 0.5-s window of the qualification.
const WINDOW: usize = 5;
/// ε tolerance of the held-out runs: RMS of the 0.5-s means, percentage points.
pub const STRAIN_TOLERANCE_PP: f64 = 2.0;
/// v_COM tolerance of the held-out runs and of the transfer: relative part.
pub const VELOCITY_TOLERANCE: f64 = 0.2;
/// v_COM tolerance: the absolute floor, m/s (0.1 cm/s).
pub const VELOCITY_FLOOR: f64 = 1e-3;

/// Means over consecutive windows of `n` values (a last partial window is dropped).
pub fn window_means(values: &[f64], n: usize) -> Vec<f64> {
    values.chunks_exact(n).map(|c| c.iter().sum::<f64>() / n as f64).collect()
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    (sum / n.max(1) as f64).sqrt()
}

/// The model's run under a recorded run's wave speeds against the recording: the 0.5-s
/// means of ε (samples after each interval) and of v_COM.
pub fn held_out_row(model: &ReducedModel, trace: &Trace) -> HeldOutRow {
    let (strain, velocity) = model.simulate(trace.plan.viscosity, &trace.wave_speed);
    let paper_w = trace.com_velocity();
    let (me, pe) = (window_means(&strain[1..], WINDOW), window_means(&trace.strain[1..], WINDOW));
    let (mw, pw) = (window_means(&velocity, WINDOW), window_means(&paper_w, WINDOW));
    let strain_rms_pp = 100.0 * rms(me.iter().zip(&pe).map(|(a, b)| a - b));
    let velocity_rms = rms(mw.iter().zip(&pw).map(|(a, b)| a - b));
    let tolerance = (VELOCITY_TOLERANCE * rms(pw.iter().copied())).max(VELOCITY_FLOOR);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    HeldOutRow {
        run: trace.plan.name.clone(),
        viscosity: trace.plan.viscosity,
        duration: trace.intervals() as f64 * trace.decision_interval,
        strain_rms_pp,
        velocity_rms: 100.0 * velocity_rms,
        velocity_tolerance: 100.0 * tolerance,
        paper_velocity: 100.0 * mean(&paper_w),
        model_velocity: 100.0 * mean(&velocity),
        passed: strain_rms_pp <= STRAIN_TOLERANCE_PP && velocity_rms <= tolerance,
    }
}

/// The fixed-wave sweep's v* on the paper scene, m/s, at [`paper::VISCOSITIES`]: 10-s runs
/// at 1, 2, …, 10 cm/s, plateau = the last 3 s (docs/replicability.md: 5, 3, 3 cm/s for the
/// paper's wall; docs/speed-accuracy.md: the top of the range, 10 cm/s, at every viscosity
/// for the sealed wall).
pub fn paper_scene_optima(wall: WallModel) -> [f64; 3] {
    match wall {
        WallModel::Paper => [0.05, 0.03, 0.03],
        WallModel::Sealed => [0.10, 0.10, 0.10],
    }
}

/// The model's fixed-wave sweep at each viscosity, as the paper scene's (10 s, plateau over
/// the last 3 s, 1–10 cm/s), against the paper scene's v*.
pub fn optimum_rows(model: &ReducedModel, wall: WallModel) -> Vec<OptimumRow> {
    let steps = (RUN_DURATION / model.decision_interval).round() as usize;
    let plateau = (3.0 / model.decision_interval).round() as usize;
    paper::VISCOSITIES
        .iter()
        .zip(paper_scene_optima(wall))
        .map(|(&viscosity, paper_optimum)| {
            let curve: Vec<f64> = (1..=10)
                .map(|i| {
                    let (_, w) = model.simulate(viscosity, &vec![f64::from(i) * 0.01; steps]);
                    w[steps - plateau..].iter().sum::<f64>() / plateau as f64
                })
                .collect();
            let best = (0..curve.len()).max_by(|&a, &b| curve[a].total_cmp(&curve[b])).expect("ten speeds");
            let model_optimum = (best + 1) as f64;
            OptimumRow {
                viscosity,
                paper_optimum: 100.0 * paper_optimum,
                model_optimum,
                model_curve: curve.iter().map(|w| 100.0 * w).collect(),
                passed: (model_optimum - 100.0 * paper_optimum).abs() < 0.5,
            }
        })
        .collect()
}

/// Fits the model to the recorded runs of `plan` that are not held out and qualifies it on
/// those that are.
pub fn fit_and_qualify(wall: WallModel, traces: &[Trace], form: &ModelForm, ridge: f64) -> Result<Calibration> {
    let fitted: Vec<&Trace> = traces.iter().filter(|t| !t.plan.held_out).collect();
    let held: Vec<&Trace> = traces.iter().filter(|t| t.plan.held_out).collect();
    let model = fit(form, &fitted, ridge)?;
    let qualification = Qualification {
        held_out: held.iter().map(|t| held_out_row(&model, t)).collect(),
        optima: optimum_rows(&model, wall),
        transfer: Vec::new(),
    };
    Ok(Calibration {
        wall: wall.name().into(),
        scenario: wall.training_scenario().into(),
        sensors: traces.first().map_or(0, |t| t.sensors),
        ridge,
        fitted_on: fitted.iter().map(|t| t.plan.name.clone()).collect(),
        held_out: held.iter().map(|t| t.plan.name.clone()).collect(),
        model,
        qualification,
    })
}

/// The qualification as tables (Markdown): held-out runs, fixed-wave optima, transfer.
pub fn qualification_tables(q: &Qualification) -> String {
    let mut out = format!("held-out runs\n\n{}", held_out_table(&q.held_out));
    let mut optima =
        Table::new(["μ [Pa·s]", "paper-scene v* [cm/s]", "model v* [cm/s]", "model plateau v_COM at 1..10 cm/s [cm/s]", "passed"]);
    for r in &q.optima {
        optima.push([
            format!("{:.3e}", r.viscosity),
            format!("{:.0}", r.paper_optimum),
            format!("{:.0}", r.model_optimum),
            r.model_curve.iter().map(|w| format!("{w:.2}")).collect::<Vec<_>>().join(" "),
            yes_no(r.passed),
        ]);
    }
    out.push_str(&format!("\nfixed-wave optima\n\n{}", optima.to_markdown()));
    if !q.transfer.is_empty() {
        let mut transfer =
            Table::new(["policy", "μ [Pa·s]", "duration [s]", "predicted v_COM [cm/s]", "paper-scene v_COM [cm/s]", "passed"]);
        for r in &q.transfer {
            transfer.push([
                r.policy.clone(),
                format!("{:.3e}", r.viscosity),
                format!("{:.1}", r.duration),
                format!("{:.3}", r.predicted),
                format!("{:.3}", r.measured),
                yes_no(r.passed),
            ]);
        }
        out.push_str(&format!("\ntransfer\n\n{}", transfer.to_markdown()));
    }
    out.push_str(&format!("\nqualified: {}\n", yes_no(q.passed())));
    out
}

/// Held-out rows (of the qualification or of [`cross_validate`]) as a Markdown table.
pub fn held_out_table(rows: &[HeldOutRow]) -> String {
    let mut held = Table::new([
        "run",
        "μ [Pa·s]",
        "duration [s]",
        "ε RMS [pp] (≤ 2)",
        "v_COM RMS [cm/s]",
        "tolerance [cm/s]",
        "paper-scene mean v_COM [cm/s]",
        "model mean v_COM [cm/s]",
        "passed",
    ]);
    for r in rows {
        held.push([
            r.run.clone(),
            format!("{:.3e}", r.viscosity),
            format!("{:.1}", r.duration),
            format!("{:.2}", r.strain_rms_pp),
            format!("{:.3}", r.velocity_rms),
            format!("{:.3}", r.velocity_tolerance),
            format!("{:.3}", r.paper_velocity),
            format!("{:.3}", r.model_velocity),
            yes_no(r.passed),
        ]);
    }
    held.to_markdown()
}

fn yes_no(b: bool) -> String {
    if b { "yes" } else { "NO" }.to_string()
}

/// The transfer check of a calibration: the greedy `policy` for `duration` s from
/// `initial_speed` at each of [`paper::VISCOSITIES`], on the model (the prediction) and on the
/// paper scene with the calibration's wall (the measurement). Paper-scene episodes run in
/// parallel (one per viscosity).
pub fn transfer_rows(calibration: &Calibration, policy_path: &Path, duration: f64, initial_speed: f64) -> Result<Vec<TransferRow>> {
    let network = Network::load(policy_path).with_context(|| format!("loading policy {}", policy_path.display()))?;
    let policy = EntericPolicy::from_network(network, AdamParams::default())?;
    let cfg = TrainConfig {
        scenario: calibration.scenario.clone(),
        episode_duration: duration,
        initial_speed: InitialSpeed::Fixed(initial_speed),
        ..TrainConfig::default()
    };
    let eval = EvaluationConfig {
        episodes: 1,
        seed: 0,
        selection: ActionSelection::Greedy,
        max_steps: (duration / cfg.decision_interval).round() as usize + 1,
    };
    let setup = training_setup(&cfg)?;
    let rule = setup.factory.settings.rule;
    let model = CalibratedFactory {
        model: Arc::new(calibration.model.clone()),
        settings: CalibratedSettings { duration, initial_speed: cfg.initial_speed, rule, sensors: calibration.sensors },
        viscosity_range: paper::TRAINING_VISCOSITY_RANGE,
    };
    let measured: Vec<Result<f64>> = paper::VISCOSITIES
        .par_iter()
        .map(|&mu| Ok(peristalsis_rl::evaluate(&policy, &setup.factory, &Viscosity(mu), &eval)?.mean()))
        .collect();
    let name = format!("{} (from {} cm/s)", policy_path.display(), 100.0 * initial_speed);
    paper::VISCOSITIES
        .iter()
        .zip(measured)
        .map(|(&mu, measured)| {
            let measured = measured?;
            let predicted = peristalsis_rl::evaluate(&policy, &model, &Viscosity(mu), &eval)?.mean();
            let tolerance = (VELOCITY_TOLERANCE * predicted.abs()).max(VELOCITY_FLOOR);
            Ok(TransferRow {
                policy: name.clone(),
                viscosity: mu,
                duration,
                predicted: 100.0 * predicted,
                measured: 100.0 * measured,
                passed: (measured - predicted).abs() <= tolerance,
            })
        })
        .collect()
}
