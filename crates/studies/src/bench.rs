//! Benchmarks (`peristalsis bench`): throughput of the solvers, the network and the training loop.
//!
//! Every case prints one line (or one JSON object with `--json`) with its rate
//! (`particle_steps_per_second`, or `per_second` for cases without particles), the worker
//! `threads` and the peak resident memory of the case (`peak_rss_bytes`: the kernel's peak
//! is reset to the current resident set before each case where `/proc/self/clear_refs`
//! allows it, `peak_rss_scope` says whether it was; memory the allocator kept from an
//! earlier case of `bench all` still counts, so run a case alone for its own peak).

use crate::train::{new_trainer, training_setup, TrainConfig, TrainingSetup};
use anyhow::{bail, Context, Result};
use peristalsis_coupling::scenes::{tube, Liquid};
use peristalsis_coupling::World;
use peristalsis_enteric_nn::{Network, NetworkConfig};
use peristalsis_scenarios::scenario::Scenario;
use peristalsis_sph::kernel::AnyKernel;
use peristalsis_sph::viscosity::AnyViscosity;
use serde_json::{json, Value};
use std::time::Instant;

/// The cases of `bench all`, in order.
pub const CASES: [&str; 8] = ["sph", "springs", "contact", "paper", "paper-sealed", "network", "cem-fast", "cem-paper"];

/// The three sound speeds of the paper (docs/model.md §2.2), m/s, and the presets that run them.
const PAPER_PRESETS: [(f64, &str); 3] = [(0.005, "healthy-low"), (0.05, "healthy-mid"), (0.5, "healthy-high")];

/// The same three with the sealed wall.
const SEALED_PRESETS: [(f64, &str); 3] = [(0.005, "healthy-low-sealed"), (0.05, "healthy-mid-sealed"), (0.5, "healthy-high-sealed")];

/// What to measure and how (the options of `peristalsis bench`, whose help details each).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// A case of [`CASES`], or `all`.
    pub target: String,
    /// `sph`: particles of the liquid box (rounded to a whole cube).
    pub particles: u64,
    /// Timed steps or repetitions (`None`: the case's default).
    pub steps: Option<u64>,
    /// `paper`: one of the three sound speeds, m/s (`None`: all three).
    pub sound_speed: Option<f64>,
    /// `cem-paper`: simulated seconds per episode after settling.
    pub episode_duration: f64,
    /// `cem-fast`: simulated seconds per episode (`None`: the scenario's).
    pub fast_episode_duration: Option<f64>,
    /// `paper`, `contact`: the Verlet skin as a fraction of the SPH support (`None`: the scene's).
    pub neighbour_skin: Option<f64>,
    /// Worker threads (`None`: all cores).
    pub threads: Option<u64>,
    /// `paper`: the same world in LAMMPS after each of our runs, and the ratio of the rates.
    pub lammps: bool,
}

impl BenchOptions {
    /// Checks every numeric option before any case runs (`all` would otherwise find a bad
    /// `cem-paper` duration after minutes of the others); the error names the option and
    /// its range.
    pub fn validate(&self) -> Result<()> {
        if let Some(c) = self.sound_speed {
            if !PAPER_PRESETS.iter().any(|&(c0, _)| c0 == c) {
                bail!("invalid --sound-speed {c}: the paper's scene is benchmarked at 0.005, 0.05 or 0.5 m/s");
            }
        }
        // An episode holds at least the training config's decision interval (0.1 s) and at
        // most its 1e6 s.
        let interval = TrainConfig::default().decision_interval;
        for (flag, value) in [("--episode-duration", Some(self.episode_duration)), ("--fast-episode-duration", self.fast_episode_duration)]
        {
            if let Some(d) = value {
                if !(d.is_finite() && (interval..=1e6).contains(&d)) {
                    bail!("invalid {flag} {d}: valid range [{interval}, 1e6] s");
                }
            }
        }
        if let Some(skin) = self.neighbour_skin {
            if !(0.0..=1.0).contains(&skin) {
                bail!("invalid --neighbour-skin {skin}: valid range [0, 1] (a fraction of the SPH support)");
            }
        }
        if !(125..=20_000_000).contains(&self.particles) {
            bail!("invalid --particles {}: valid range [125, 20000000]", self.particles);
        }
        for (flag, value, max) in [("--steps", self.steps, 1_000_000), ("--threads", self.threads, 1024)] {
            if let Some(n) = value.filter(|n| !(1..=max).contains(n)) {
                bail!("invalid {flag} {n}: valid range [1, {max}]");
            }
        }
        Ok(())
    }
}

/// Runs the benchmark: every result (one JSON object per case and sound speed, with its
/// `threads`) goes to `emit` as soon as it is measured ([`describe`] puts it in words).
pub fn run(args: &BenchOptions, mut emit: impl FnMut(&Value)) -> Result<()> {
    let threads = args.threads.map(|t| t as usize).unwrap_or_else(rayon::current_num_threads);
    args.validate()?;
    let lmp = if args.lammps {
        if !matches!(args.target.as_str(), "paper" | "all") {
            bail!("--lammps compares the `paper` case only (bench paper --lammps)");
        }
        Some(peristalsis_scenarios::lammps::find_lammps()?)
    } else {
        None
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("building the thread pool")?;
    let cases: Vec<&str> = if args.target == "all" { CASES.to_vec() } else { vec![args.target.as_str()] };
    for case in cases {
        let results = pool.install(|| run_case(case, args, lmp.as_deref()))?;
        for mut r in results {
            r["threads"] = json!(threads);
            emit(&r);
        }
    }
    Ok(())
}

fn run_case(case: &str, args: &BenchOptions, lmp: Option<&std::path::Path>) -> Result<Vec<Value>> {
    Ok(match case {
        "sph" => vec![measured(|| sph(args))?],
        "springs" => vec![measured(|| springs(args))?],
        "contact" => vec![measured(|| contact(args))?],
        "paper" => {
            let mut out = Vec::new();
            for &(c0, preset) in &PAPER_PRESETS {
                if args.sound_speed.is_none_or(|c| c == c0) {
                    let mut ours = measured(|| paper(args, c0, preset))?;
                    if let Some(lmp) = lmp {
                        lammps_paper(args, preset, lmp, &mut ours)?;
                    }
                    out.push(ours);
                }
            }
            out
        }
        "paper-sealed" => {
            let mut out = Vec::new();
            for &(c0, preset) in &SEALED_PRESETS {
                if args.sound_speed.is_none_or(|c| c == c0) {
                    out.push(measured(|| paper_sealed(args, c0, preset))?);
                }
            }
            out
        }
        "network" => vec![measured(|| network(args))?],
        "cem-fast" => vec![measured(|| cem("training-fast", args.fast_episode_duration))?],
        "cem-paper" => vec![measured(|| cem("training", Some(args.episode_duration)))?],
        other => bail!("unknown bench target `{other}`"),
    })
}

/// Runs a case with the peak resident memory reset before and read after it.
fn measured(case: impl FnOnce() -> Result<Value>) -> Result<Value> {
    // `echo 5 > /proc/self/clear_refs` resets the kernel's peak RSS (Linux ≥ 4.0).
    let scope = if std::fs::write("/proc/self/clear_refs", "5").is_ok() { "case" } else { "process" };
    let mut v = case()?;
    v["peak_rss_bytes"] = json!(peak_rss_bytes());
    v["peak_rss_scope"] = json!(scope);
    Ok(v)
}

/// The process's peak resident set (`VmHWM` of /proc/self/status), bytes; null elsewhere.
fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// One result of [`run`] as a line of text.
pub fn describe(v: &Value) -> String {
    let target = v["target"].as_str().unwrap_or("?");
    let rate = v["particle_steps_per_second"]
        .as_f64()
        .map(|r| format!("{r:.3e} particle-steps/s"))
        .or_else(|| v["per_second"].as_f64().map(|r| format!("{r:.3e} {}/s", v["unit"].as_str().unwrap_or("op"))))
        .unwrap_or_default();
    let rss = v["peak_rss_bytes"].as_f64().map(|b| format!(", peak RSS {:.1} MiB", b / 1048576.0)).unwrap_or_default();
    let detail = match target {
        "paper" => {
            format!(
                " (c0 = {} m/s, {} steps of {} particles, {:.2} ms per step, {} neighbour builds)",
                v["sound_speed"],
                v["steps"],
                v["particles"],
                v["step_seconds"].as_f64().unwrap_or(0.0) * 1e3,
                v["neighbour_builds"]
            ) + &v["lammps_particle_steps_per_second"]
                .as_f64()
                .map(|l| format!("; LAMMPS {l:.3e} particle-steps/s, ours {:.2}x", v["ratio_to_lammps"].as_f64().unwrap_or(f64::NAN)))
                .unwrap_or_default()
        }
        "paper-sealed" => format!(
            " (c0 = {} m/s, {} steps of {} particles at dt = {} s, {:.2} ms per step)",
            v["sound_speed"],
            v["steps"],
            v["particles"],
            v["time_step"],
            v["step_seconds"].as_f64().unwrap_or(0.0) * 1e3
        ),
        "cem-fast" | "cem-paper" => format!(
            " ({} episodes of {} s + {} s settling, {:.2} s per iteration)",
            v["episodes"],
            v["episode_duration"],
            v["settle"],
            v["iteration_seconds"].as_f64().unwrap_or(0.0)
        ),
        _ => String::new(),
    };
    format!("{target}: {rate} on {} thread(s){detail}{rss}", v["threads"])
}

fn sph(args: &BenchOptions) -> Result<Value> {
    let steps = args.steps.unwrap_or(50);
    let (mut particles, mut solver) = peristalsis_sph::scenes::paper_fluid_box(args.particles as usize, 1)?;
    let dt = 1e-3;
    solver.step(&mut particles, dt)?;
    let start = Instant::now();
    for _ in 0..steps {
        solver.step(&mut particles, dt)?;
    }
    let secs = start.elapsed().as_secs_f64();
    let list = solver.neighbour_list();
    let h2 = solver.kernel_support().powi(2);
    let mut within = 0usize;
    for (i, j) in list.pairs() {
        if solver.domain.minimum_image(particles.positions[i] - particles.positions[j]).norm_squared() < h2 {
            // Each pair is a neighbour of both its particles.
            within += 2;
        }
    }
    let n = particles.len();
    Ok(json!({"target": "sph", "particle_steps_per_second": n as f64 * steps as f64 / secs, "particles": n, "steps": steps,
              "wall_seconds": secs, "neighbours_per_particle": within as f64 / n as f64}))
}

/// The paper's scene as a scenario preset builds it (`healthy-low` etc.: the scene, the
/// sound speed, the 5 cm/s wave, dt = 2e-3 s), as a concrete world.
fn paper_world(preset: &str, skin: Option<f64>) -> Result<World<3, AnyKernel, AnyViscosity>> {
    let scenario: Scenario = peristalsis_scenarios::presets::get(preset).with_context(|| format!("preset {preset}"))?;
    let mut params = scenario.scene_parameters();
    if let Some(s) = skin {
        params.neighbour_skin = s;
    }
    let mut world = tube(&params, Liquid::Bath)?;
    world.actuator.wave_speed = 0.05;
    Ok(world)
}

/// The coupled step from the lattice (no settling, no warm-up: the first steps, with their
/// start-up burst, are part of what a run costs), observables and guard included as
/// `World::step` returns them to `peristalsis run`.
fn paper(args: &BenchOptions, sound_speed: f64, preset: &str) -> Result<Value> {
    let steps = args.steps.unwrap_or(500);
    let mut world = paper_world(preset, args.neighbour_skin)?;
    let builds_before = world.sph.neighbour_rebuilds();
    let start = Instant::now();
    let mut leaks = 0;
    // What the instruction counts of docs/performance.md are divided by: the listed pairs
    // the pair pass evaluates each step, and the candidates each build's scan looks at.
    let (mut pairs, mut candidates, mut builds) = (0usize, 0usize, world.sph.neighbour_rebuilds());
    for _ in 0..steps {
        leaks = world.step()?.leaks;
        pairs += world.sph.neighbour_list().pair_count();
        if world.sph.neighbour_rebuilds() != builds {
            builds = world.sph.neighbour_rebuilds();
            candidates += world.sph.neighbour_list().candidates();
        }
    }
    let secs = start.elapsed().as_secs_f64();
    let n = world.particle_count();
    Ok(json!({"target": "paper", "sound_speed": sound_speed, "preset": preset, "wave_speed": 0.05,
              "particle_steps_per_second": n as f64 * steps as f64 / secs, "particles": n,
              "membrane_particles": world.membrane.len(), "liquid_particles": world.fluid.len(), "steps": steps,
              "wall_seconds": secs, "step_seconds": secs / steps as f64,
              "neighbour_builds": world.sph.neighbour_rebuilds() - builds_before,
              "listed_pairs_per_step": pairs as f64 / steps as f64,
              "pair_slots": world.sph.neighbour_list().pair_slots(),
              "halo_slots": (0..world.sph.neighbour_list().blocks().len()).map(|b| world.sph.neighbour_list().halo(b).len()).sum::<usize>(),
              "pair_blocks": world.sph.neighbour_list().blocks().len(),
              "candidates_per_build": candidates as f64 / (world.sph.neighbour_rebuilds() - builds_before).max(1) as f64,
              "neighbour_skin": world.sph.cutoff() / world.sph.kernel_support() - 1.0, "leaks_at_end": leaks}))
}

/// The coupled step of the paper's scene with the sealed wall, as `peristalsis run` builds it
/// from the preset (sealed: surface contact, crossing check, bounded occlusion; its time step,
/// 1e-3 s), from the lattice, wave at 5 cm/s, observables and guard included.
fn paper_sealed(args: &BenchOptions, sound_speed: f64, preset: &str) -> Result<Value> {
    let steps = args.steps.unwrap_or(500);
    let scenario: Scenario = peristalsis_scenarios::presets::get(preset).with_context(|| format!("preset {preset}"))?;
    let mut sim = scenario.build()?;
    sim.actuator_mut().wave_speed = 0.05;
    let start = Instant::now();
    for _ in 0..steps {
        sim.step()?;
    }
    let secs = start.elapsed().as_secs_f64();
    let n = sim.particle_count();
    Ok(json!({"target": "paper-sealed", "sound_speed": sound_speed, "preset": preset, "wave_speed": 0.05,
              "particle_steps_per_second": n as f64 * steps as f64 / secs, "particles": n, "steps": steps,
              "time_step": sim.time_step(), "wall_seconds": secs, "step_seconds": secs / steps as f64,
              "simulated_seconds_per_wall_second": steps as f64 * sim.time_step() / secs}))
}

/// The same world as [`paper`] builds, from the same lattice, run in LAMMPS for the same
/// steps (no dump but the initial frame, observables once at the end); LAMMPS's own "Loop
/// time" of the run (without start-up and reading the data file) against our stepping
/// time. Adds `lammps_loop_seconds`, `lammps_particle_steps_per_second` and
/// `ratio_to_lammps` (our rate over LAMMPS's) to `ours`.
fn lammps_paper(args: &BenchOptions, preset: &str, lmp: &std::path::Path, ours: &mut Value) -> Result<()> {
    use peristalsis_scenarios::lammps::{export_world, run_lammps, DeckSpec, DumpSchedule};
    let steps = args.steps.unwrap_or(500);
    let world = paper_world(preset, args.neighbour_skin)?;
    let dir = std::env::temp_dir().join(format!("peristalsis-bench-lammps-{}-{preset}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let spec = DeckSpec { name: format!("bench-{preset}"), steps, dump: DumpSchedule::At(Vec::new()), observables_every: steps };
    let deck = export_world(&world, &spec, &dir)?;
    run_lammps(lmp, &deck)?;
    let log = std::fs::read_to_string(&deck.log).with_context(|| format!("reading {}", deck.log.display()))?;
    // The last run's "Loop time of T on P procs for N steps with A atoms".
    let loop_seconds = log
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("Loop time of ")?.split_whitespace().next()?.parse::<f64>().ok())
        .with_context(|| format!("no `Loop time` line in {}", deck.log.display()))?;
    let _ = std::fs::remove_dir_all(&dir);
    let n = world.particle_count() as f64;
    let lammps_rate = n * steps as f64 / loop_seconds;
    let our_rate = ours["particle_steps_per_second"].as_f64().unwrap_or(f64::NAN);
    ours["lammps_loop_seconds"] = json!(loop_seconds);
    ours["lammps_particle_steps_per_second"] = json!(lammps_rate);
    ours["ratio_to_lammps"] = json!(our_rate / lammps_rate);
    ours["lammps"] = json!(lmp.display().to_string());
    Ok(())
}

fn springs(args: &BenchOptions) -> Result<Value> {
    use peristalsis_core::ForceTerm;
    let reps = args.steps.unwrap_or(2000);
    let world = paper_world("healthy-low", None)?;
    let mut acc = vec![peristalsis_core::Vector::<3>::zeros(); world.membrane.len()];
    let start = Instant::now();
    for _ in 0..reps {
        world.springs.add_accelerations(&world.membrane, &mut acc);
    }
    let secs = start.elapsed().as_secs_f64();
    let n = world.membrane.len();
    Ok(json!({"target": "springs", "particle_steps_per_second": n as f64 * reps as f64 / secs, "particles": n,
              "bonds": world.membrane.bonds.len(), "steps": reps, "wall_seconds": secs,
              "checksum": acc.iter().map(|a| a.norm()).sum::<f64>()}))
}

fn contact(args: &BenchOptions) -> Result<Value> {
    let reps = args.steps.unwrap_or(200);
    let mut world = paper_world("healthy-low", args.neighbour_skin)?;
    // A state with the wall in motion and the section closing: 100 steps from the lattice.
    for _ in 0..100 {
        world.step()?;
    }
    let start = Instant::now();
    for _ in 0..reps {
        world.evaluate_wall_forces();
    }
    let secs = start.elapsed().as_secs_f64();
    let n = world.membrane.len();
    Ok(json!({"target": "contact", "particle_steps_per_second": n as f64 * reps as f64 / secs, "particles": n,
              "liquid_particles": world.fluid.len(), "steps": reps, "wall_seconds": secs, "step_seconds": secs / reps as f64}))
}

fn network(args: &BenchOptions) -> Result<Value> {
    let reps = args.steps.unwrap_or(1000);
    let net = Network::new(NetworkConfig::ens(250), 1)?;
    // A minibatch of 10 (docs/model.md §5) of strains around a few per cent.
    let samples: Vec<Vec<f64>> = (0..10).map(|s| (0..250).map(|k| 0.01 * ((s * 250 + k) as f64 * 0.37).sin()).collect()).collect();
    let targets: Vec<usize> = (0..10).map(|s| s % 3).collect();
    let inputs = net.batch_matrix(&samples)?;
    let start = Instant::now();
    let mut checksum = 0.0;
    for _ in 0..reps {
        checksum += net.predict_batch(&inputs)?[(0, 0)];
    }
    let forward = start.elapsed().as_secs_f64();
    let start = Instant::now();
    for _ in 0..reps {
        checksum += net.loss_and_gradient(&inputs, &targets)?.0;
    }
    let backward = start.elapsed().as_secs_f64();
    let batches = reps as f64;
    Ok(json!({"target": "network", "per_second": 10.0 * batches / (forward + backward), "unit": "sample (forward + backward)",
              "forward_samples_per_second": 10.0 * batches / forward,
              "forward_and_backward_samples_per_second": 10.0 * batches / backward,
              "batch": 10, "steps": reps, "parameters": net.num_parameters(), "checksum": checksum}))
}

/// One CEM iteration of 10 episodes as `peristalsis train` runs it (the same setup).
fn cem(scenario: &str, episode_duration: Option<f64>) -> Result<Value> {
    let mut cfg = TrainConfig { scenario: scenario.into(), iterations: 1, ..TrainConfig::default() };
    if let Some(d) = episode_duration {
        cfg.episode_duration = d;
    }
    let TrainingSetup { scenario, factory } = training_setup(&cfg)?;
    let mut trainer = new_trainer(&cfg, &scenario)?;
    let start = Instant::now();
    trainer.run_iteration(&factory)?;
    let secs = start.elapsed().as_secs_f64();
    let target = if scenario.scene.kind.dimension() == 2 { "cem-fast" } else { "cem-paper" };
    // Linear in the simulated steps (settling included): what a 5 s-episode iteration costs.
    let full = secs * (5.0 + scenario.settle) / (scenario.duration + scenario.settle);
    Ok(json!({"target": target, "per_second": 1.0 / secs, "unit": "iteration", "iteration_seconds": secs,
              "episodes": cfg.episodes, "episode_duration": scenario.duration, "settle": scenario.settle,
              "scene": scenario.scene.kind.name(), "estimated_iteration_seconds_at_5s_episodes": full}))
}
