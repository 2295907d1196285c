//! Running a scenario: the stepping loop, the wave controller, progress, and every output.
//!
//! Outputs in the run directory (each written atomically: temp file, then rename):
//! * `timeseries.csv`: one row every `every` steps with the columns of [`COLUMNS`];
//! * `summary.json`: the scenario as run, plateau values, wall time, particle-steps/s, and
//!   the error that stopped the run if the guard tripped;
//! * `v_com.{png,svg}`, `strain.{png,svg}`, `v_wave.{png,svg}` (when plots are on);
//! * `decisions.csv` when a policy steers the wave (time, action, new speed, and the pooled
//!   input the policy acted on: the mean perceived strain, or the omniscient inputs);
//! * `snapshots/step_NNNNNNNN.vtp` and `snapshots/particles.pvd` when snapshots are on.

use crate::control::{start_episode, WaveControl};
use crate::output::plot::{line_chart, Chart, Series, SeriesStyle};
use crate::output::{vtk, write_atomic, OutputError, TimeSeriesWriter};
use crate::policy_map::input_names;
use peristalsis_coupling::{Simulation, StepStats};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The columns of `timeseries.csv`.
/// `crossings` is the running total of liquid particles the swept check found crossing the
/// wall since the clock started (docs/sealed-wall.md §1), `nan` where the check does not run.
pub const COLUMNS: [&str; 18] = [
    "t",
    "v_wave",
    "x_wave",
    "v_com",
    "v_com_wall",
    "v_com_rel",
    "com",
    "strain",
    "strain_settled",
    "tension_mean",
    "tension_max",
    "density_error_max",
    "density_error_mean",
    "leaks",
    "leaked_fraction",
    "closed_rings",
    "kinetic_energy",
    "crossings",
];

/// What to run.
pub struct RunSpec {
    /// The world (built, not yet settled).
    pub simulation: Box<dyn Simulation>,
    /// How the wave speed is set.
    pub control: WaveControl,
    /// Simulated seconds after settling.
    pub duration: f64,
    /// Settling before the clock starts, s.
    pub settle: f64,
    /// Steps between time-series rows (≥ 1).
    pub every: u64,
    /// Steps between particle snapshots (0 = none).
    pub snapshots: u64,
    /// Write plots.
    pub plots: bool,
    /// The scenario as run, for `summary.json` (any serialisable value).
    pub scenario: serde_json::Value,
    /// Whether the world runs the swept crossing check (a sealed wall, or
    /// `outputs.count_crossings`): else the `crossings` column reads `nan`.
    pub count_crossings: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Plateau window: the last this many seconds of the run; `None` = its second half.
    pub plateau_window: Option<f64>,
}

/// Plateau values: means over the plateau window (the second half of the run unless the
/// scenario's `outputs.plateau` names the last seconds).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Plateau {
    /// Luminal COM displacement over the second half divided by its duration, m/s.
    pub v_com: f64,
    /// The same relative to the wall's COM, m/s.
    pub v_com_relative: f64,
    /// Mean receiving-segment strain against R.
    pub strain: f64,
    /// Mean receiving-segment strain against the settled radius.
    pub strain_settled: f64,
    /// Mean wave speed, m/s.
    pub v_wave: f64,
    /// Mean spring tension, N.
    pub tension_mean: f64,
    /// Largest density error seen in the second half.
    pub density_error_max: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// The scenario as run.
    pub scenario: serde_json::Value,
    /// Simulated seconds completed after settling.
    pub simulated_seconds: f64,
    /// Steps completed after settling.
    pub steps: u64,
    /// Liquid + membrane particles.
    pub particles: usize,
    /// Time step, s.
    pub time_step: f64,
    /// Plateau values.
    pub plateau: Plateau,
    /// Mean wave speed over the whole run, m/s.
    pub mean_wave_speed: f64,
    /// Whole-run v_COM (COM displacement / duration), m/s.
    pub v_com_run: f64,
    /// Most luminal particles outside the wall at any row.
    pub leaks_max: usize,
    /// Largest leaked fraction of the luminal liquid at any row (docs/model.md §1.4: the
    /// paper's wall leaks by design; measured, and in `lammps-compatible` mode never a stop).
    pub leaked_fraction_max: f64,
    /// Liquid particles that crossed the wall during the run (`None`: not measured, see
    /// [`RunSpec::count_crossings`]). A sealed wall's guard stops the run on the first.
    pub crossings_total: Option<u64>,
    /// The occlusion depth r_occ/R the actuator stopped its push at, as the scene was built
    /// (the sealed wall's statics rule resolves `[sealed] occlusion_fraction = None` to a
    /// number at build time: 0.52906 on the paper tube, docs/sealed-wall.md §2). Left out for
    /// the paper's actuator, which closes to the axis.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub occlusion_fraction: Option<f64>,
    /// Whether the receiving segment reached rings the wave closed on an earlier pass.
    pub receiving_reached_closed: bool,
    /// Wall seconds (settling included).
    pub wall_seconds: f64,
    /// Particle-steps per wall second.
    pub particle_steps_per_second: f64,
    /// The guard's or controller's error if the run stopped early.
    pub error: Option<String>,
}

/// Why a run could not write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// An output failed.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The run directory could not be created.
    #[error("creating {path}: {source}")]
    Directory {
        /// The directory.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// summary.json could not be serialised.
    #[error("serialising the summary: {0}")]
    Json(#[from] serde_json::Error),
}

/// One `timeseries.csv` row ([`COLUMNS`]) of a step's observables and the running crossing
/// total (`nan` when not measured).
pub fn row(s: &StepStats, crossings: f64) -> [f64; 18] {
    [
        s.time,
        s.wave_speed,
        s.wave_position,
        s.luminal_velocity,
        s.wall_velocity,
        s.relative_velocity,
        s.luminal_com,
        s.strain,
        s.strain_settled,
        s.tension_mean,
        s.tension_max,
        s.density_error_max,
        s.density_error_mean,
        s.leaks as f64,
        s.leaked_fraction,
        s.closed_rings as f64,
        s.kinetic_energy,
        crossings,
    ]
}

/// The files a run writes as it steps: the time series, the decisions, the snapshots.
struct Recorder {
    series: TimeSeriesWriter,
    decisions: Option<TimeSeriesWriter>,
    rows: Vec<StepStats>,
    snapshot_dir: PathBuf,
    snapshots: Vec<(f64, String)>,
}

impl Recorder {
    fn create(out: &Path, control: &WaveControl) -> Result<Self, RunError> {
        let series = TimeSeriesWriter::create(out.join("timeseries.csv"), &COLUMNS)?;
        let decisions = match control {
            WaveControl::Policy { controller, .. } => {
                let mut columns = vec!["t", "action", "v_wave"];
                columns.extend(input_names(controller.sensors.perception).iter().map(|(name, _)| *name));
                Some(TimeSeriesWriter::create(out.join("decisions.csv"), &columns)?)
            }
            _ => None,
        };
        Ok(Self { series, decisions, rows: Vec::new(), snapshot_dir: out.join("snapshots"), snapshots: Vec::new() })
    }

    fn push(&mut self, stats: StepStats, crossings: f64) -> Result<(), RunError> {
        self.series.push_row(&row(&stats, crossings))?;
        self.rows.push(stats);
        Ok(())
    }

    /// A decision row: time, action, new speed and the pooled input acted on.
    fn decision(&mut self, sim: &dyn Simulation, control: &WaveControl, action: usize) -> Result<(), RunError> {
        if let (Some(d), WaveControl::Policy { controller, .. }) = (self.decisions.as_mut(), control) {
            let mut row = vec![sim.time(), action as f64, sim.actuator().wave_speed];
            row.extend_from_slice(controller.last_features());
            d.push_row(&row)?;
        }
        Ok(())
    }

    fn snapshot(&mut self, sim: &dyn Simulation, step: u64) -> Result<(), RunError> {
        let dir = &self.snapshot_dir;
        std::fs::create_dir_all(dir).map_err(|source| RunError::Directory { path: dir.clone(), source })?;
        let name = format!("step_{step:08}.vtp");
        vtk::write_vtp(dir.join(&name), &sim.snapshot())?;
        self.snapshots.push((sim.time(), name));
        Ok(())
    }

    /// Closes every file; returns the rows.
    fn finish(self) -> Result<Vec<StepStats>, RunError> {
        self.series.finish()?;
        if let Some(d) = self.decisions {
            d.finish()?;
        }
        if !self.snapshots.is_empty() {
            vtk::write_pvd(self.snapshot_dir.join("particles.pvd"), &self.snapshots)?;
        }
        Ok(self.rows)
    }
}

fn progress_bar(show: bool, total: u64) -> indicatif::ProgressBar {
    let bar = if show { indicatif::ProgressBar::new(total) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} [{bar:40}] {percent:>3}%  t = {msg}  elapsed {elapsed}  ETA {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// The `crossings` column's value: the running total where the check runs, else `nan`.
fn crossings_column(counted: bool, total: u64) -> f64 {
    if counted {
        total as f64
    } else {
        f64::NAN
    }
}

/// What the stepping loop leaves for the summary.
struct Stepped {
    steps: u64,
    wave_sum: f64,
    crossings: u64,
    error: Option<String>,
}

/// The stepping loop: the wave control before each step, a row every `every` steps and at
/// the end, snapshots. A guard trip or a controller error stops it (in `error`).
fn step_loop(spec: &mut RunSpec, recorder: &mut Recorder, bar: &indicatif::ProgressBar, total: u64) -> Result<Stepped, RunError> {
    let sim = spec.simulation.as_mut();
    let every = spec.every.max(1);
    let (mut steps, mut wave_sum, mut crossings) = (0u64, 0.0, 0u64);
    while steps < total {
        match spec.control.before_step(sim, steps) {
            Ok(Some(action)) => recorder.decision(sim, &spec.control, action)?,
            Ok(None) => {}
            Err(e) => return Ok(Stepped { steps, wave_sum, crossings, error: Some(format!("wave controller: {e}")) }),
        }
        wave_sum += sim.actuator().wave_speed;
        let last = match sim.step() {
            Ok(s) => s,
            Err(e) => {
                // A sealed wall's guard stops on the first crossing: it counts.
                crossings += u64::from(matches!(e, peristalsis_coupling::StepError::Crossing { .. }));
                return Ok(Stepped { steps, wave_sum, crossings, error: Some(e.to_string()) });
            }
        };
        steps += 1;
        crossings += last.crossings as u64;
        if steps % every == 0 || steps == total {
            recorder.push(last, crossings_column(spec.count_crossings, crossings))?;
        }
        if spec.snapshots > 0 && steps % spec.snapshots == 0 {
            recorder.snapshot(sim, steps)?;
        }
        if steps % 50 == 0 {
            bar.set_position(steps);
            bar.set_message(format!("{:.2} / {:.2} s  v_wave {:.2} cm/s", sim.time(), spec.duration, 100.0 * sim.actuator().wave_speed));
        }
    }
    Ok(Stepped { steps, wave_sum, crossings, error: None })
}

/// Runs `spec`, writing every output into `out`. The episode starts as a training episode
/// does ([`start_episode`]: the wall settles for `settle` s with the wave at rest, then the
/// wave starts at x_c = 0 with the control's initial speed). A guard trip ends the run early
/// and is reported in the summary (`error`), with all outputs up to it complete; only I/O
/// errors are returned as `Err`.
pub fn run(mut spec: RunSpec, out: &Path) -> Result<RunSummary, RunError> {
    std::fs::create_dir_all(out).map_err(|source| RunError::Directory { path: out.to_path_buf(), source })?;
    let started = Instant::now();
    let dt = spec.simulation.time_step();
    let total = (spec.duration / dt).round() as u64;
    let bar = progress_bar(spec.progress, total);
    bar.set_message(format!("settling ({:.2} s)", spec.settle));
    let initial_speed = spec.control.initial_speed();
    let settled = start_episode(spec.simulation.as_mut(), spec.settle, initial_speed);
    let mut recorder = Recorder::create(out, &spec.control)?;
    let com0 = spec.simulation.luminal_com();
    let stepped = match settled {
        Err(e) => Stepped { steps: 0, wave_sum: 0.0, crossings: 0, error: Some(format!("during settling: {e}")) },
        Ok(()) => {
            recorder.push(spec.simulation.observe(), crossings_column(spec.count_crossings, 0))?;
            step_loop(&mut spec, &mut recorder, &bar, total)?
        }
    };
    bar.finish_and_clear();
    let rows = recorder.finish()?;
    let summary = summarize(&spec, &rows, &stepped, com0, started.elapsed().as_secs_f64());
    write_atomic(out.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    if spec.plots {
        write_plots(&rows, out)?;
    }
    Ok(summary)
}

fn summarize(spec: &RunSpec, rows: &[StepStats], stepped: &Stepped, com0: f64, wall: f64) -> RunSummary {
    let sim = spec.simulation.as_ref();
    let dt = sim.time_step();
    let plateau = match spec.plateau_window {
        Some(window) => plateau_over(rows, window),
        None => plateau(rows),
    };
    let steps = stepped.steps;
    let simulated = steps as f64 * dt;
    let settle_steps = (spec.settle / dt).round() as u64;
    RunSummary {
        scenario: spec.scenario.clone(),
        simulated_seconds: simulated,
        steps,
        particles: sim.particle_count(),
        time_step: dt,
        plateau,
        mean_wave_speed: if steps > 0 { stepped.wave_sum / steps as f64 } else { 0.0 },
        v_com_run: if simulated > 0.0 { (sim.luminal_com() - com0) / simulated } else { 0.0 },
        leaks_max: rows.iter().map(|r| r.leaks).max().unwrap_or(0),
        leaked_fraction_max: rows.iter().map(|r| r.leaked_fraction).fold(0.0, f64::max),
        crossings_total: spec.count_crossings.then_some(stepped.crossings),
        occlusion_fraction: sim.actuator().occlusion_fraction,
        receiving_reached_closed: rows.iter().any(|r| r.receiving_reached_closed),
        wall_seconds: wall,
        particle_steps_per_second: sim.particle_count() as f64 * (steps + settle_steps) as f64 / wall.max(1e-9),
        error: stepped.error.clone(),
    }
}

/// Plateau values over the second half of the rows.
pub fn plateau(rows: &[StepStats]) -> Plateau {
    if rows.len() < 2 {
        return Plateau::default();
    }
    window_plateau(&rows[rows.len() / 2..])
}

/// Plateau values over the rows of the last `window` seconds (all rows if the run is
/// shorter).
pub fn plateau_over(rows: &[StepStats], window: f64) -> Plateau {
    let Some(end) = rows.last().map(|r| r.time) else { return Plateau::default() };
    let first = rows.iter().position(|r| r.time >= end - window - 1e-9).unwrap_or(0);
    if rows.len() - first < 2 {
        return Plateau::default();
    }
    window_plateau(&rows[first..])
}

fn window_plateau(half: &[StepStats]) -> Plateau {
    let (first, last) = (half[0], half[half.len() - 1]);
    let span = last.time - first.time;
    let n = half.len() as f64;
    let mean = |f: fn(&StepStats) -> f64| half.iter().map(f).sum::<f64>() / n;
    // The wall COM moves with the mean wall velocity; integrate it over the rows.
    let wall_shift: f64 = half.windows(2).map(|w| 0.5 * (w[0].wall_velocity + w[1].wall_velocity) * (w[1].time - w[0].time)).sum();
    let v_com = if span > 0.0 { (last.luminal_com - first.luminal_com) / span } else { 0.0 };
    Plateau {
        v_com,
        v_com_relative: if span > 0.0 { v_com - wall_shift / span } else { 0.0 },
        strain: mean(|s| s.strain),
        strain_settled: mean(|s| s.strain_settled),
        v_wave: mean(|s| s.wave_speed),
        tension_mean: mean(|s| s.tension_mean),
        density_error_max: half.iter().map(|s| s.density_error_max).fold(0.0, f64::max),
    }
}

fn write_plots(rows: &[StepStats], out: &Path) -> Result<(), RunError> {
    let pts = |f: fn(&StepStats) -> f64| rows.iter().map(|s| (s.time, f(s))).collect::<Vec<_>>();
    let chart = |title: &str, y: &str, series: Vec<Series>| Chart {
        title: title.into(),
        x_label: "t [s]".into(),
        y_label: y.into(),
        series,
        ..Chart::default()
    };
    let line = |name: &str, points| Series { name: name.into(), points, style: SeriesStyle::Line };
    line_chart(
        out.join("v_com"),
        &chart(
            "luminal centre-of-mass velocity",
            "v_COM [cm/s]",
            vec![line("liquid", pts(|s| 100.0 * s.luminal_velocity)), line("relative to wall", pts(|s| 100.0 * s.relative_velocity))],
        ),
    )?;
    line_chart(
        out.join("strain"),
        &chart(
            "receiving-segment strain",
            "ε [%]",
            vec![line("vs R", pts(|s| 100.0 * s.strain)), line("vs settled radius", pts(|s| 100.0 * s.strain_settled))],
        ),
    )?;
    line_chart(out.join("v_wave"), &chart("wave speed", "v_WAVE [cm/s]", vec![line("v_WAVE", pts(|s| 100.0 * s.wave_speed))]))?;
    Ok(())
}
