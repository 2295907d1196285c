//! Running LAMMPS on a deck, reading its outputs back, and comparing them with our solver.

use super::deck::{export_world, settled_world};
use super::{check_scenario, io, unsupported, AtomIds, Body, Deck, DeckSpec, DumpSchedule, LammpsError, TubeWorld, LAMMPS_ENV};
use crate::output::write_atomic;
use crate::scenario::{Scenario, WaveSpec};
use peristalsis_core::paper;
use peristalsis_sph::kernel::Kernel;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The LAMMPS executable: `PERISTALSIS_LAMMPS`, else `lmp` on PATH.
pub fn find_lammps() -> Result<PathBuf, LammpsError> {
    if let Some(p) = std::env::var_os(LAMMPS_ENV).filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(LammpsError::NotFound) };
    }
    std::env::var_os("PATH")
        .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join("lmp")).find(|p| p.is_file()))
        .ok_or(LammpsError::NotFound)
}

/// Runs LAMMPS on a deck (serially, in the deck's directory).
pub fn run_lammps(lmp: &Path, deck: &Deck) -> Result<(), LammpsError> {
    let input = deck.input.file_name().map(PathBuf::from).unwrap_or_default();
    let log = deck.log.file_name().map(PathBuf::from).unwrap_or_default();
    let out = Command::new(lmp)
        .arg("-in")
        .arg(&input)
        .arg("-log")
        .arg(&log)
        .arg("-screen")
        .arg("none")
        .env("OMP_NUM_THREADS", "1")
        .current_dir(&deck.dir)
        .output()
        .map_err(io("running", lmp))?;
    if !out.status.success() {
        let log_text = std::fs::read_to_string(&deck.log).unwrap_or_default();
        let text = format!("{log_text}{}", String::from_utf8_lossy(&out.stderr));
        let lines: Vec<&str> = text.lines().collect();
        let tail = lines[lines.len().saturating_sub(15)..].join("\n");
        return Err(LammpsError::Failed { lmp: lmp.to_path_buf(), dir: deck.dir.clone(), status: out.status.to_string(), tail });
    }
    Ok(())
}

/// One dumped frame: per atom ID (1-based index − 1) position, velocity and density.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Step.
    pub step: u64,
    /// Position per atom (index = ID − 1), m.
    pub positions: Vec<[f64; 3]>,
    /// Velocity per atom, m/s.
    pub velocities: Vec<[f64; 3]>,
    /// Density per atom, kg/m³.
    pub densities: Vec<f64>,
}

/// Reads every frame of a `dump custom` file with columns id x y z vx vy vz c_rho_atom.
pub fn read_dump(path: &Path) -> Result<Vec<Frame>, LammpsError> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    let bad = |reason: String| LammpsError::Parse { path: path.to_path_buf(), reason };
    let mut frames = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if !line.starts_with("ITEM: TIMESTEP") {
            continue;
        }
        let step: u64 = lines.next().and_then(|l| l.trim().parse().ok()).ok_or_else(|| bad("a TIMESTEP without a step".into()))?;
        lines.next();
        let n: usize = lines.next().and_then(|l| l.trim().parse().ok()).ok_or_else(|| bad(format!("step {step}: no atom count")))?;
        let header = lines.by_ref().find(|l| l.starts_with("ITEM: ATOMS")).ok_or_else(|| bad(format!("step {step}: no ATOMS")))?;
        let columns: Vec<&str> = header.split_whitespace().skip(2).collect();
        let col = |name: &str| columns.iter().position(|c| *c == name).ok_or_else(|| bad(format!("no column {name}")));
        let idx = [col("id")?, col("x")?, col("y")?, col("z")?, col("vx")?, col("vy")?, col("vz")?, col("c_rho_atom")?];
        let mut frame = Frame { step, positions: vec![[f64::NAN; 3]; n], velocities: vec![[f64::NAN; 3]; n], densities: vec![f64::NAN; n] };
        for _ in 0..n {
            let row = lines.next().ok_or_else(|| bad(format!("step {step}: fewer than {n} atoms")))?;
            let f: Vec<&str> = row.split_whitespace().collect();
            let get = |c: usize| f.get(c).and_then(|t| t.parse::<f64>().ok()).ok_or_else(|| bad(format!("step {step}: bad row `{row}`")));
            let id = get(idx[0])? as usize;
            if id == 0 || id > n {
                return Err(bad(format!("step {step}: atom id {id} outside 1..={n}")));
            }
            frame.positions[id - 1] = [get(idx[1])?, get(idx[2])?, get(idx[3])?];
            frame.velocities[id - 1] = [get(idx[4])?, get(idx[5])?, get(idx[6])?];
            frame.densities[id - 1] = get(idx[7])?;
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// One row of the observables: step, ε, v_COM, mean ρ, max ρ.
pub type ObservableRow = [f64; 5];

/// Names of the compared observables (after the step column).
pub const OBSERVABLES: [&str; 4] = ["strain", "v_com", "density_mean", "density_max"];

/// Reads the `fix ave/time` observables file.
pub fn read_observables(path: &Path) -> Result<Vec<ObservableRow>, LammpsError> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty()) {
        let v: Vec<f64> = line.split_whitespace().filter_map(|t| t.parse().ok()).collect();
        if v.len() != 5 {
            return Err(LammpsError::Parse { path: path.to_path_buf(), reason: format!("expected 5 columns: `{line}`") });
        }
        rows.push([v[0], v[1], v[2], v[3], v[4]]);
    }
    Ok(rows)
}

/// Our observables in the deck's columns, from a step's statistics and the state.
fn our_observables(stats: &peristalsis_coupling::StepStats, world: &TubeWorld) -> ObservableRow {
    let rho = &world.fluid.densities;
    let mean = rho.iter().sum::<f64>() / rho.len() as f64;
    let max = rho.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    [stats.step as f64, stats.strain, stats.luminal_velocity, mean, max]
}

/// Per-particle differences between our state and a LAMMPS frame at one step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StateDifference {
    /// Step.
    pub step: u64,
    /// Largest |Δx| (minimum image) over all particles, relative to the SPH support h.
    pub position_max: f64,
    /// RMS |Δx| / h.
    pub position_rms: f64,
    /// Largest |Δv| relative to the largest LAMMPS speed of the frame.
    pub velocity_max: f64,
    /// RMS |Δv| relative to the same speed.
    pub velocity_rms: f64,
    /// Largest |Δρ| of the liquid relative to ρ₀.
    pub density_max: f64,
    /// RMS |Δρ| / ρ₀.
    pub density_rms: f64,
}

impl StateDifference {
    /// The largest of the three maxima.
    pub fn worst(&self) -> f64 {
        self.position_max.max(self.velocity_max).max(self.density_max)
    }
}

/// Compares our world's state with a frame, particle by particle through [`AtomIds`].
pub fn compare_state(world: &TubeWorld, ids: AtomIds, frame: &Frame) -> StateDifference {
    let domain = world.sph.domain;
    let h = world.sph.kernel.support_radius();
    let rho0 = world.sph.eos.rest_density;
    let vscale =
        frame.velocities.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let (mut px, mut p2, mut vx, mut v2, mut dx, mut d2) = (0.0f64, 0.0, 0.0f64, 0.0, 0.0f64, 0.0);
    let mut count = 0usize;
    let mut liquid_count = 0usize;
    let bodies = [
        (Body::Liquid, &world.fluid.positions, &world.fluid.velocities),
        (Body::Membrane, &world.membrane.positions, &world.membrane.velocities),
    ];
    for (body, positions, velocities) in bodies {
        for i in 0..positions.len() {
            let k = (ids.id(body, i) - 1) as usize;
            let (xl, vl) = (frame.positions[k], frame.velocities[k]);
            let dpos = domain.minimum_image(positions[i] - peristalsis_core::Vector::<3>::new(xl[0], xl[1], xl[2])).norm() / h;
            let dvel = (velocities[i] - peristalsis_core::Vector::<3>::new(vl[0], vl[1], vl[2])).norm() / vscale;
            // NaN-propagating maxima: a missing atom shows as NaN, never as agreement.
            px = if dpos.is_nan() { f64::NAN } else { px.max(dpos) };
            vx = if dvel.is_nan() { f64::NAN } else { vx.max(dvel) };
            p2 += dpos * dpos;
            v2 += dvel * dvel;
            count += 1;
            if body == Body::Liquid {
                let d = (world.fluid.densities[i] - frame.densities[k]).abs() / rho0;
                dx = if d.is_nan() { f64::NAN } else { dx.max(d) };
                d2 += d * d;
                liquid_count += 1;
            }
        }
    }
    StateDifference {
        step: frame.step,
        position_max: px,
        position_rms: (p2 / count.max(1) as f64).sqrt(),
        velocity_max: vx,
        velocity_rms: (v2 / count.max(1) as f64).sqrt(),
        density_max: dx,
        density_rms: (d2 / liquid_count.max(1) as f64).sqrt(),
    }
}

/// How far one observable's two time series are apart over the run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ObservableDifference {
    /// The observable ([`OBSERVABLES`]).
    pub name: &'static str,
    /// Largest |ours − LAMMPS| over the rows.
    pub max_difference: f64,
    /// max − min of the LAMMPS series.
    pub range: f64,
    /// `max_difference / range` (0 when both are 0).
    pub relative: f64,
    /// First step where the difference exceeds 1e-12 of the range (None: never).
    pub first_divergent_step: Option<u64>,
}

/// The result of one cross-check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CrossCheck {
    /// Sound speed c₀ of the liquid, m/s.
    pub sound_speed: f64,
    /// Steps compared.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
    /// State differences at the dumped steps (step 0 checks the export itself).
    pub states: Vec<StateDifference>,
    /// Observables over the run.
    pub observables: Vec<ObservableDifference>,
    /// Wall seconds of LAMMPS and of our solver.
    pub lammps_seconds: f64,
    /// Wall seconds of our run.
    pub ours_seconds: f64,
}

/// Exports `scenario`'s settled world to `dir`, runs LAMMPS on it for `steps` steps, runs our
/// world from the same state, and compares (state at steps 0, 1, 10, every 100 and `steps`;
/// observables every step).
pub fn cross_check(scenario: &Scenario, steps: u64, lmp: &Path, dir: &Path) -> Result<CrossCheck, LammpsError> {
    check_scenario(scenario)?;
    let mut world = settled_world(scenario)?;
    // 1, 10, 100 and N as the issue asks, and every 100 steps between to show how round-off grows.
    let dump_steps: Vec<u64> =
        [1, 10].into_iter().chain((1..).map(|k| 100 * k).take_while(|&k| k < steps)).chain([steps]).filter(|&k| k <= steps).collect();
    let spec = DeckSpec { name: scenario.name.clone(), steps, dump: DumpSchedule::At(dump_steps), observables_every: 1 };
    let deck = export_world(&world, &spec, dir)?;
    let started = Instant::now();
    run_lammps(lmp, &deck)?;
    let lammps_seconds = started.elapsed().as_secs_f64();
    let frames = read_dump(&deck.dump)?;
    let theirs = read_observables(&deck.observables)?;
    let started = Instant::now();
    let initial = world.observe();
    let mut ours = vec![our_observables(&initial, &world)];
    let mut states = Vec::new();
    // Our frames in the dump's format beside LAMMPS's (to look at both in OVITO).
    let mut our_dump = String::new();
    let mut frame_at = |world: &TubeWorld, step: u64, states: &mut Vec<StateDifference>| {
        if let Some(f) = frames.iter().find(|f| f.step == step) {
            states.push(compare_state(world, deck.ids, f));
            write_frame(&mut our_dump, world, deck.ids, step);
        }
    };
    frame_at(&world, 0, &mut states);
    for k in 1..=steps {
        let stats = world.step()?;
        ours.push(our_observables(&stats, &world));
        frame_at(&world, k, &mut states);
    }
    let ours_seconds = started.elapsed().as_secs_f64();
    write_atomic(deck.dir.join(format!("dump.{}.ours.lammpstrj", spec.name)), our_dump.as_bytes())?;
    let mut text = String::from("# our observables: step strain v_com density_mean density_max\n");
    for r in &ours {
        let _ = writeln!(text, "{} {:e} {:e} {:e} {:e}", r[0], r[1], r[2], r[3], r[4]);
    }
    write_atomic(deck.dir.join(format!("observables.{}.ours.txt", spec.name)), text.as_bytes())?;
    let observables = compare_observables(&ours, &theirs);
    Ok(CrossCheck {
        sound_speed: world.sph.eos.sound_speed,
        steps,
        particles: world.particle_count(),
        states,
        observables,
        lammps_seconds,
        ours_seconds,
    })
}

/// Appends our state as a `dump custom` frame (id type x y z vx vy vz c_rho_atom).
fn write_frame(out: &mut String, world: &TubeWorld, ids: AtomIds, step: u64) {
    let d = world.sph.domain;
    let _ = writeln!(out, "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp pp pp", ids.liquid + ids.membrane);
    for a in 0..3 {
        let _ = writeln!(out, "{:e} {:e}", d.lower[a], d.upper[a]);
    }
    let _ = writeln!(out, "ITEM: ATOMS id type x y z vx vy vz c_rho_atom");
    for i in 0..world.fluid.len() {
        let (x, v) = (world.fluid.positions[i], world.fluid.velocities[i]);
        let t = if world.is_luminal(i) { 1 } else { 2 };
        let rho = world.fluid.densities[i];
        let _ = writeln!(out, "{} {t} {:e} {:e} {:e} {:e} {:e} {:e} {rho:e}", ids.id(Body::Liquid, i), x[0], x[1], x[2], v[0], v[1], v[2]);
    }
    let rho0 = world.sph.eos.rest_density;
    for p in 0..world.membrane.len() {
        let (x, v) = (world.membrane.positions[p], world.membrane.velocities[p]);
        let _ = writeln!(out, "{} 3 {:e} {:e} {:e} {:e} {:e} {:e} {rho0:e}", ids.id(Body::Membrane, p), x[0], x[1], x[2], v[0], v[1], v[2]);
    }
}

fn compare_observables(ours: &[ObservableRow], theirs: &[ObservableRow]) -> Vec<ObservableDifference> {
    let by_step: HashMap<u64, &ObservableRow> = theirs.iter().map(|r| (r[0] as u64, r)).collect();
    OBSERVABLES
        .iter()
        .enumerate()
        .map(|(c, &name)| {
            let c = c + 1;
            let (lo, hi) = theirs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[c]), hi.max(r[c])));
            let range = hi - lo;
            let mut max_difference = if theirs.is_empty() { f64::NAN } else { 0.0f64 };
            let mut first_divergent_step = None;
            for row in ours {
                let step = row[0] as u64;
                let d = match by_step.get(&step) {
                    Some(t) => (row[c] - t[c]).abs(),
                    None => f64::NAN,
                };
                max_difference = if d.is_nan() { f64::NAN } else { max_difference.max(d) };
                // A NaN difference (a missing row) counts as divergent.
                let agrees = d <= 1e-12 * range.max(f64::MIN_POSITIVE);
                if first_divergent_step.is_none() && !agrees {
                    first_divergent_step = Some(step);
                }
            }
            let relative = if max_difference == 0.0 { 0.0 } else { max_difference / range };
            ObservableDifference { name, max_difference, range, relative, first_divergent_step }
        })
        .collect()
}

/// The viscosity labels of the cross-check ([`paper::VISCOSITIES`]; docs/model.md §2.2:
/// c₀ = 0.005, 0.05, 0.5 m/s).
pub const PAPER_VISCOSITIES: [f64; 3] = paper::VISCOSITIES;

/// Tolerance after one step: the state agrees to round-off. Relative to h (positions), the
/// largest speed (velocities) and ρ₀ (densities): an f64 ulp at these magnitudes is ~1e-16,
/// and different summation orders of ~60 neighbour terms cost a few ulps each; 1e-12 leaves
/// room for that and catches any difference of formula, which shows at 1e-8 or above.
pub const STEP_ONE_TOLERANCE: f64 = 1e-12;

/// Tolerance on the observables over the run, as a fraction of each LAMMPS series' range
/// (the criterion: round-off grows in this chaotic many-body system, so the
/// trajectories separate, but the observables must not).
pub const OBSERVABLE_TOLERANCE: f64 = 0.01;

/// The paper scene (`fixed-wave-sweep`: paper-3d, 5 cm/s fixed wave) at one viscosity label,
/// as the cross-check runs it.
pub fn paper_scene(viscosity: f64) -> Result<Scenario, LammpsError> {
    let mut s =
        crate::presets::get("fixed-wave-sweep").ok_or_else(|| unsupported("a missing preset", "fixed-wave-sweep is not shipped"))?;
    s.name = format!("paper-mu{viscosity:.2e}");
    s.liquid.viscosity = viscosity;
    s.wave = WaveSpec::Fixed { speed: 0.05 };
    s.validate()?;
    Ok(s)
}

/// `validate lammps-paper-scene`: [`cross_check`] of the paper scene at the three sound
/// speeds. Headline: the worst relative state difference after one step (tolerance
/// [`STEP_ONE_TOLERANCE`]); checks: the observables over the run ([`OBSERVABLE_TOLERANCE`]
/// of their range) per sound speed. Decks and LAMMPS outputs are left in `dir`.
pub fn paper_scene_validation(
    steps: u64,
    lmp: &Path,
    dir: &Path,
) -> Result<(peristalsis_core::ValidationReport, Vec<CrossCheck>), LammpsError> {
    let clock = Instant::now();
    let mut checks = Vec::new();
    let mut details = Vec::new();
    let mut results = Vec::new();
    let mut headline = 0.0f64;
    let mut particles = 0;
    for mu in PAPER_VISCOSITIES {
        let scenario = paper_scene(mu)?;
        let result = cross_check(&scenario, steps, lmp, &dir.join(&scenario.name))?;
        let tag = format!("c0_{:.3}", result.sound_speed);
        particles = result.particles;
        let step_one = result.states.iter().find(|d| d.step == 1).map_or(f64::NAN, StateDifference::worst);
        headline = if step_one.is_nan() { f64::NAN } else { headline.max(step_one) };
        checks.push(peristalsis_core::Check { name: format!("{tag}_step1"), error: step_one, tolerance: STEP_ONE_TOLERANCE });
        let worst = result.observables.iter().map(|o| o.relative).fold(0.0f64, |a, b| if b.is_nan() { f64::NAN } else { a.max(b) });
        checks.push(peristalsis_core::Check { name: format!("{tag}_observables"), error: worst, tolerance: OBSERVABLE_TOLERANCE });
        for d in &result.states {
            for (k, v) in [
                ("position_max", d.position_max),
                ("position_rms", d.position_rms),
                ("velocity_max", d.velocity_max),
                ("velocity_rms", d.velocity_rms),
                ("density_max", d.density_max),
                ("density_rms", d.density_rms),
            ] {
                details.push((format!("{tag}_step{}_{k}", d.step), v));
            }
        }
        for o in &result.observables {
            details.push((format!("{tag}_{}_relative", o.name), o.relative));
            details.push((format!("{tag}_{}_first_divergent_step", o.name), o.first_divergent_step.map_or(f64::NAN, |s| s as f64)));
        }
        details.push((format!("{tag}_lammps_seconds"), result.lammps_seconds));
        details.push((format!("{tag}_ours_seconds"), result.ours_seconds));
        results.push(result);
    }
    let report = peristalsis_core::ValidationReport {
        case: "lammps-paper-scene".into(),
        error: headline,
        tolerance: STEP_ONE_TOLERANCE,
        particles,
        steps: (steps as usize) * PAPER_VISCOSITIES.len(),
        wall_seconds: clock.elapsed().as_secs_f64(),
        details,
        checks,
    };
    Ok((report, results))
}
