//! The one-line summaries and terminal tables the command line prints, as library functions
//! (so the binary only parses arguments and prints what these return).

use crate::train::{EvaluationOutcome, TrainOutcome};
use anyhow::{Context, Result};
use peristalsis_scenarios::execute::SweepResult;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::run::RunSummary;
use peristalsis_scenarios::scenario::Scenario;
use std::fmt::Write as _;
use std::path::Path;

/// `peristalsis run`'s summary line of scenario `name` run into `out`.
pub fn run_line(name: &str, summary: &RunSummary, out: &Path) -> String {
    format!(
        "{name}: {:.2} s simulated in {:.1} s wall ({:.2e} particle-steps/s); plateau v_COM {:.3} cm/s, ε {:.2}% (vs settled {:.2}%), mean v_WAVE {:.2} cm/s -> {}",
        summary.simulated_seconds,
        summary.wall_seconds,
        summary.particle_steps_per_second,
        100.0 * summary.plateau.v_com,
        100.0 * summary.plateau.strain,
        100.0 * summary.plateau.strain_settled,
        100.0 * summary.mean_wave_speed,
        out.display()
    )
}

/// `peristalsis sweep`'s table: one row per point (a point the guard stopped is marked), then
/// v* per viscosity, then the output directory.
pub fn sweep_table(result: &SweepResult, out: &Path) -> String {
    let mut s = format!(
        "{:<12} {:>10} {:>12} {:>12} {:>10} {:>10} {:>10}\n",
        "μ [Pa·s]", "v [cm/s]", "v_COM [cm/s]", "rel. [cm/s]", "ε [%]", "leak max", "crossings"
    );
    for p in &result.points {
        // Crossings: counted on a sealed wall (or with outputs.count_crossings), else "–".
        let crossings = if p.crossings.is_finite() { format!("{}", p.crossings) } else { "–".into() };
        let _ = writeln!(
            s,
            "{:<12.3e} {:>10.1} {:>12.4} {:>12.4} {:>10.2} {:>9.1}% {:>10}{}",
            p.viscosity,
            100.0 * p.wave_speed,
            100.0 * p.v_com,
            100.0 * p.v_com_relative,
            100.0 * p.strain,
            100.0 * p.leaked_fraction_max,
            crossings,
            if p.completed { "" } else { "  (stopped early)" }
        );
    }
    for (mu, v, c) in &result.optimum {
        let _ = writeln!(s, "v* at μ = {mu:.3e} Pa·s: {:.1} cm/s (v_COM {:.3} cm/s)", 100.0 * v, 100.0 * c);
    }
    let _ = write!(s, "-> {}", out.display());
    s
}

/// `peristalsis presets`: one line per shipped preset, its name and description.
pub fn presets_list() -> Result<String> {
    let mut s = String::new();
    let width = presets::names().map(str::len).max().unwrap_or(0);
    for name in presets::names() {
        let scenario = presets::get(name).with_context(|| format!("preset {name} does not parse"))?;
        let _ = writeln!(s, "{name:<width$} {}", scenario.description);
    }
    Ok(s)
}

/// `peristalsis presets show NAME`: the preset resolved (its `extends` chain merged, every
/// default filled in) as TOML, headed by its chain and followed, as comments, by the values
/// the options left unset resolve to.
pub fn preset_resolved(name: &str) -> Result<String> {
    let scenario = Scenario::from_preset(name).with_context(|| format!("no preset `{name}`; `peristalsis presets` lists them"))??;
    let mut s = String::new();
    let _ = writeln!(s, "# preset `{name}`, resolved; extends chain: {}", presets::chain(name).join(" → "));
    let _ = writeln!(s, "# (`peristalsis presets show --raw {name}` prints the file as written)");
    s.push_str(&scenario.to_toml_string()?);
    let _ = writeln!(s, "\n# Unset options, as the run resolves them:");
    let scene = &scenario.scene;
    if scene.particles_per_ring.is_none() {
        let _ = writeln!(s, "# scene.particles_per_ring = {} (the scene's)", scenario.particles_per_ring());
    }
    if scene.rings.is_none() {
        let _ = writeln!(s, "# scene.rings = {} (4 · particles_per_ring)", scenario.ring_count());
    }
    if scene.bolus_length.is_none() {
        let _ = writeln!(s, "# scene.bolus_length: none (the lumen is full)");
    }
    if scenario.liquid.sound_speed.is_none() {
        let _ = writeln!(s, "# liquid.sound_speed = {:.6e} m/s (liquid.model's rule)", scenario.sound_speed());
    }
    if scenario.inflammation.is_none() {
        let _ = writeln!(s, "# inflammation: none (healthy)");
    }
    if scenario.outputs.plateau.is_none() {
        let _ = writeln!(s, "# outputs.plateau: none (the second half of the run)");
    }
    if !scenario.outputs.count_crossings {
        let _ = writeln!(s, "# outputs.count_crossings = false");
    }
    match scenario.sealed {
        None => {
            let _ = writeln!(s, "# sealed: none (the paper's wall)");
        }
        Some(_) => {
            let _ = writeln!(s, "# sealed: the options left out take their rules at build (docs/scenarios.md, [sealed])");
        }
    }
    let _ = writeln!(s, "# lattice pitch dL = {:.6e} m, tube length L = {:.6} m", scenario.pitch(), scenario.tube_length());
    Ok(s)
}

/// `peristalsis train`'s closing line.
pub fn trained_line(outcome: &TrainOutcome) -> String {
    format!(
        "trained {} iterations ({}): last mean reward {:.3} cm/s -> {}",
        outcome.iterations,
        outcome.stop,
        100.0 * outcome.last_mean_reward,
        outcome.policy.display()
    )
}

/// `peristalsis evaluate`'s closing line.
pub fn evaluated_line(run: &EvaluationOutcome, out: &Path) -> String {
    format!(
        "{}: plateau v_COM {:.3} cm/s, ε {:.2}%, mean v_WAVE {:.2} cm/s -> {}",
        run.scenario.name,
        100.0 * run.summary.plateau.v_com,
        100.0 * run.summary.plateau.strain,
        100.0 * run.summary.mean_wave_speed,
        out.display()
    )
}

/// What a study run from the command line prints, and whether it succeeded.
#[derive(Debug, Clone)]
pub struct StudyOutcome {
    /// The text to print (a summary table and the output directory).
    pub text: String,
    /// Whether every point completed with finite outputs (stability) or every fidelity ran
    /// (speed–accuracy); a warning to print on stderr otherwise.
    pub warning: Option<String>,
}

/// Runs the stability map (`quick`: the CI handful of points), writes its outputs into `out`
/// and returns what `peristalsis study stability` prints.
pub fn stability_study(quick: bool, out: &Path) -> Result<StudyOutcome> {
    use crate::stability::{boundaries_text, run_study, write_outputs, StabilityConfig};
    let config = if quick { StabilityConfig::quick() } else { StabilityConfig::full() };
    let start = std::time::Instant::now();
    let results = run_study(&config, true).context("running the stability map")?;
    let wall = start.elapsed().as_secs_f64();
    write_outputs(&config, &results, wall, out).context("writing the stability map")?;
    let mut text = boundaries_text(&results);
    let _ = writeln!(text, "{} points in {wall:.1} s wall -> {}", results.len(), out.display());
    let non_finite = results.iter().filter(|r| !r.outputs_finite).count();
    let warning = (non_finite > 0).then(|| format!("{non_finite} point(s) returned non-finite StepStats before the guard tripped"));
    Ok(StudyOutcome { text, warning })
}

/// Runs the speed–accuracy study (`quick`: the CI version), writes its outputs into `out` and
/// returns what `peristalsis study speed-accuracy` prints.
pub fn speed_accuracy_study(quick: bool, out: &Path) -> Result<StudyOutcome> {
    use crate::speed_accuracy::{run_study, summary_markdown, write_outputs, SpeedAccuracyConfig};
    let config = if quick { SpeedAccuracyConfig::quick() } else { SpeedAccuracyConfig::full() };
    let start = std::time::Instant::now();
    let results = run_study(&config, out, true).context("running the speed-accuracy study")?;
    let wall = start.elapsed().as_secs_f64();
    write_outputs(&config, &results, wall, out).context("writing the speed-accuracy study")?;
    let text = format!("{}\n{wall:.1} s wall -> {}\n", summary_markdown(&config, &results, wall), out.display());
    let failed: Vec<&str> = results.fidelities.iter().filter(|r| r.error.is_some()).map(|r| r.fidelity.label.as_str()).collect();
    let warning = (!failed.is_empty()).then(|| format!("fidelities that did not run: {}", failed.join(", ")));
    Ok(StudyOutcome { text, warning })
}
