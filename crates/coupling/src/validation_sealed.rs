//! Validation cases of the sealed wall (docs/sealed-wall.md §4 "Validation"):
//! [`sealed_tube`], [`ring_reopens`] and [`channel_stretch`], each a
//! [`ValidationReport`], registered in `peristalsis validate` (crates/studies/src/validate.rs).

use crate::scenes::{channel_builder, tube, tube_builder, Liquid, SceneParameters};
use crate::sealed::SealOptions;
pub use crate::sealed::{PASSED_PITCHES, REOPEN_TOLERANCE};
use crate::{CouplingError, StepError, World};
use peristalsis_core::{Check, ValidationReport};
use peristalsis_lsm::{
    MembraneIntegrator, SpringNetwork, TransverseAnchor, TransverseAnchorParameters, UniformPressure, VelocityVerlet, VerletParameters,
};
use peristalsis_sph::kernel::AnyKernel;
use peristalsis_sph::viscosity::AnyViscosity;
use std::time::Instant;

/// The paper's three sound speeds (m/s), each a viscosity of the LAMMPS-compatible liquid
/// (label μ = ρ₀αHc₀/8, docs/model.md §2).
pub const PAPER_SOUND_SPEEDS: [f64; 3] = [0.005, 0.05, 0.5];

/// The time a ring has to reopen after the section leaves it, s.
pub const REOPEN_TIME: f64 = 1.0;

type Tube = World<3, AnyKernel, AnyViscosity>;

/// Why a sealed-wall case could not produce a report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SealedValidationError {
    /// The scene could not be built.
    #[error(transparent)]
    Coupling(#[from] CouplingError),
    /// A run the case needs to finish stopped.
    #[error("the run stopped: {0}")]
    Step(#[from] StepError),
    /// The wall-alone run failed.
    #[error("membrane: {0}")]
    Lsm(#[from] peristalsis_lsm::LsmError),
    /// The wall-alone run stopped.
    #[error("membrane run: {0}")]
    MembraneStep(#[from] peristalsis_lsm::StepError),
}

/// The scene of a case: the paper's (25 per ring, 100 rings) or the CI-sized coarse tube
/// (12 per ring, 24 rings).
fn scene(quick: bool, sound_speed: f64) -> SceneParameters {
    let mut p = SceneParameters { sound_speed, ..SceneParameters::default() };
    if quick {
        p.particles_per_ring = 12;
        p.rings = Some(24);
    }
    p
}

/// Luminal liquid farther from the axis than the farthest particle of the two rings around
/// it (no margin: stricter than the leak count of [`crate::StepStats::leaks`]).
pub fn luminal_outside_wall(world: &Tube) -> usize {
    let m = &world.membrane;
    let (ppr, rings) = (m.layout.particles_per_ring, m.layout.rings);
    let envelope: Vec<f64> = (0..rings).map(|r| (r * ppr..(r + 1) * ppr).map(|p| m.radial_distance(p)).fold(0.0, f64::max)).collect();
    (0..world.fluid.len())
        .filter(|&i| {
            let x = world.fluid.positions[i];
            let r = m.ring_at_axial_position(x[0] - 0.5 * m.layout.axial_pitch);
            world.is_luminal(i) && m.axis.distance(&x) > envelope[r].max(envelope[(r + 1) % rings])
        })
        .count()
}

/// Luminal liquid outside the wall's surface: the parity of a ray's hits on the surface's
/// triangles (odd = inside, [`crate::surface::geometry::ray_hits_triangle`]). The ray runs
/// in the particle's cross-section plane (x constant) in one fixed direction at no special
/// angle to the lattice, so it crosses the closed periodic tube's cross-section curve an odd
/// number of times from inside and an even number from outside — folds, an axially sheared
/// wall and a particle on the axis included (the nearest-point pseudo-normal test this
/// replaces flagged particles on the axis and beside folds: docs/sealed-wall.md §4). Each
/// triangle is taken at the axial image nearest the particle (the wall's box is periodic
/// along the axis only: the bath box is periodic across the tube too, and an image across it
/// would be a second tube). Cost ∝ luminal × elements, pruned by each triangle's axial
/// extent (paper bath, 3,700 luminal × 5,000 triangles: 0.03 s on 2 cores): for
/// checkpoints, not every step. Unlike [`luminal_outside_wall`] it does not assign rings by
/// axial position, so a wall that shears axially makes no false leaks. A wall that passed
/// through itself would break the parity (the lumen support keeps rings from it).
pub fn luminal_outside_surface(world: &Tube) -> usize {
    use crate::surface::geometry::ray_hits_triangle;
    use peristalsis_core::Vector;
    use rayon::prelude::*;
    let Some(surface) = world.wall_surface() else { return 0 };
    let (domain, wall) = (&world.membrane.domain, &world.membrane.positions);
    // 0.3 rad and 1.1 rad: directions no lattice edge or axis lines up with.
    let direction = Vector::<3>::new(0.0, 0.3f64.cos() * 1.1f64.cos(), 0.3f64.cos() * 1.1f64.sin());
    // Each triangle with its axial extent, computed once for all particles.
    let triangles: Vec<([Vector<3>; 3], f64, f64)> = (0..surface.len())
        .map(|e| {
            let c = surface.corners(e, wall, domain);
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| (lo.min(q[0]), hi.max(q[0])));
            (c, lo, hi)
        })
        .collect();
    (0..world.fluid.len())
        .into_par_iter()
        .filter(|&i| world.is_luminal(i))
        .filter(|&i| {
            let x = world.fluid.positions[i];
            let hits = triangles
                .iter()
                .filter(|(c, lo, hi)| {
                    let p = c[0] + domain.minimum_image(x - c[0]);
                    p[0] >= *lo && p[0] <= *hi && ray_hits_triangle(&p, &direction, c)
                })
                .count();
            hits % 2 == 0
        })
        .count()
}

/// Steps between the surface-based outside checks of [`sealed_run`].
const OUTSIDE_CHECK_EVERY: usize = 500;

/// What one sealed run under a wave measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SealedRun {
    /// Steps taken.
    pub steps: usize,
    /// Crossings the swept check found (a sealed run stops at the first).
    pub crossings: usize,
    /// Largest number of luminal particles outside the wall's surface
    /// ([`luminal_outside_surface`]) at the checkpoints (every 500 steps and the end).
    pub outside: usize,
    /// Largest number outside the ring envelope ([`luminal_outside_wall`]) at any step: a
    /// proxy that misassigns rings when the wall shears axially (docs/sealed-wall.md §4).
    pub outside_envelope: usize,
    /// What stopped the run, if a guard other than the crossing guard did.
    pub stopped: Option<StepError>,
    /// Liquid particles and membrane particles.
    pub particles: usize,
    /// Liquid removed from the wall force's range by the sealed builder.
    pub removed: usize,
    /// Wall-clock seconds per step.
    pub seconds_per_step: f64,
}

/// The sealed bath tube of `scene` under a wave of `speed` (m/s) for `duration` s.
pub fn sealed_run(scene: &SceneParameters, speed: f64, duration: f64) -> Result<SealedRun, CouplingError> {
    let mut p = scene.clone();
    p.actuator.wave_speed = speed;
    let (mut world, removed) = tube_builder(&p, Liquid::Bath)?.sealed(SealOptions::default()).build_counted()?;
    let steps = (duration / world.params.time_step).round() as usize;
    let mut run = SealedRun { particles: world.particle_count(), removed, ..SealedRun::default() };
    let clock = Instant::now();
    for _ in 0..steps {
        match world.step() {
            Ok(s) => run.crossings += s.crossings,
            Err(StepError::Crossing { .. }) => {
                run.crossings += 1;
                break;
            }
            Err(e) => {
                run.stopped = Some(e);
                break;
            }
        }
        run.steps += 1;
        run.outside_envelope = run.outside_envelope.max(luminal_outside_wall(&world));
        if run.steps % OUTSIDE_CHECK_EVERY == 0 {
            run.outside = run.outside.max(luminal_outside_surface(&world));
        }
    }
    run.outside = run.outside.max(luminal_outside_surface(&world));
    run.seconds_per_step = clock.elapsed().as_secs_f64() / run.steps.max(1) as f64;
    Ok(run)
}

/// The `sealed-tube` case: the sealed paper scene (bath, `quick`: the coarse 12 × 24 tube)
/// under a 10 cm/s wave for 10 s (`quick`: 0.5 s) at each of the paper's sound speeds;
/// `error` = the crossings the swept check found plus the luminal liquid outside the
/// surface at the worst checkpoint ([`luminal_outside_surface`], every 500 steps and at the
/// end), summed over the viscosities, tolerance 0 ("zero crossings, no particle
/// outside the tube"); a run a guard stopped counts as ∞. The liquid outside the ring
/// envelope is a detail (meaningless on a wall that shears axially: docs/sealed-wall.md §4).
pub fn sealed_tube(quick: bool) -> Result<ValidationReport, SealedValidationError> {
    let clock = Instant::now();
    let duration = if quick { 0.5 } else { 10.0 };
    let (mut error, mut steps, mut particles, mut details, mut checks) = (0.0, 0, 0, Vec::new(), Vec::new());
    for c0 in PAPER_SOUND_SPEEDS {
        let run = sealed_run(&scene(quick, c0), 0.1, duration)?;
        let e = if run.stopped.is_some() { f64::INFINITY } else { (run.crossings + run.outside) as f64 };
        details.push((format!("steps_c{c0}"), run.steps as f64));
        error += e;
        steps += run.steps;
        particles = run.particles;
        details.push((format!("crossings_c{c0}"), run.crossings as f64));
        details.push((format!("outside_c{c0}"), run.outside as f64));
        details.push((format!("outside_envelope_c{c0}"), run.outside_envelope as f64));
        details.push((format!("removed_c{c0}"), run.removed as f64));
        details.push((format!("seconds_per_step_c{c0}"), run.seconds_per_step));
        checks.push(Check { name: format!("sealed_c{c0}"), error: e, tolerance: 0.0 });
    }
    Ok(ValidationReport {
        case: "sealed-tube".into(),
        error,
        tolerance: 0.0,
        particles,
        steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
        details,
        checks,
    })
}

/// Recovery times of the worst ring behind a moving contraction, s, each counted from the
/// ring's start (see [`Recovery`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RecoveryTimes {
    /// Until the ring's mean radius is first within 5% of R.
    pub reopened: f64,
    /// Until it is within 5% of R for good while the wave still runs (rings that started at
    /// least 1 s before the release; the release transient excluded).
    pub settled_running: f64,
    /// Until it is within 5% of R for good to the end of the run, release transient
    /// included (the membrane-alone measure of docs/sealed-wall.md §2).
    pub settled: f64,
}

/// Recovery behind a moving contraction ([`recovery_behind_wave`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Recovery {
    /// Counted from the ring leaving the section.
    pub left: RecoveryTimes,
    /// Counted from the section having passed the ring: its rear [`PASSED_PITCHES`] pitch
    /// past it, i.e. the ring's axially bonded neighbour has left the section too (the
    /// criterion of `ring-reopens`; docs/decisions.md "Rings that reopen:
    /// bounded occlusion").
    pub passed: RecoveryTimes,
    /// Steps the run took.
    pub steps: usize,
    /// The worst ring's (by [`RecoveryTimes::settled_running`] of [`Recovery::passed`]) last
    /// excursion beyond 5% of R while the wave ran, with the liquid's pressure across its
    /// wall then; `None` when no tracked ring left the 5% band.
    pub worst_excursion: Option<RingExcursion>,
}

/// A ring's excursion beyond 5% of R behind the wave, and what the liquid's pressure across
/// the wall explains of it (docs/sealed-wall.md §2, "What holds the rings out of 5%").
///
/// The transmural pressure Δp = p̄_in − p̄_out: the mean SPH pressure of the luminal liquid
/// in the ring's axial slab (one pitch wide, centred on the ring's mean axial position)
/// minus that of the bath in the same slab within two pitches outside the ring (0 without a
/// bath). The Laplace strain is the equilibrium of a ring of Hookean hoop springs under Δp
/// ([`peristalsis_lsm::validation::ring_laplace_radius`]: `r = 2k l₀ s / (4k s² − 2πΔp·d/n)`,
/// s = sin(π/n), d = the axial pitch), i.e. the static strain that pressure alone gives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RingExcursion {
    /// The ring.
    pub ring: usize,
    /// Time of the excursion after the section had passed the ring, s.
    pub after_passed: f64,
    /// The ring's mean strain r̄/R − 1.
    pub strain: f64,
    /// Δp, Pa; `None` when no luminal liquid was in the ring's slab (Δp is not measured).
    pub transmural_pressure: Option<f64>,
    /// The static strain Δp gives a ring of the hoop springs alone (`None` with Δp).
    pub laplace_strain: Option<f64>,
}

/// The per-ring bookkeeping of one of [`Recovery`]'s references.
struct Tracker {
    held: Vec<bool>,
    start: Vec<Option<f64>>,
    first_within: Vec<Option<f64>>,
    last_bad: Vec<f64>,
    last_bad_running: Vec<f64>,
}

impl Tracker {
    fn new(rings: usize) -> Self {
        Self {
            held: vec![false; rings],
            start: vec![None; rings],
            first_within: vec![None; rings],
            last_bad: vec![0.0; rings],
            last_bad_running: vec![0.0; rings],
        }
    }

    /// Ring `r` at time `t`: `held` by the section now, `running` the wave, `within` 5%.
    fn update(&mut self, r: usize, t: f64, held: bool, running: bool, within: bool) {
        if held {
            (self.start[r], self.first_within[r]) = (None, None);
        } else if self.held[r] && running {
            // Released by the section (rings still held at the release are not counted).
            self.start[r] = Some(t);
        }
        self.held[r] = held;
        if self.start[r].is_some() {
            if within {
                self.first_within[r].get_or_insert(t);
            } else {
                self.last_bad[r] = t;
                if running {
                    self.last_bad_running[r] = t;
                }
            }
        }
    }

    /// `(ring, f(ring, start))` for every ring that started by `latest`.
    fn per_ring<'a>(&'a self, f: impl Fn(usize, f64) -> f64 + 'a, latest: f64) -> impl Iterator<Item = (usize, f64)> + 'a {
        (0..self.held.len()).filter_map(move |r| self.start[r].filter(|&t0| t0 <= latest).map(|t0| (r, f(r, t0))))
    }

    /// Time from its start until ring `r` is within 5% for good while the wave runs.
    fn settled_running(&self, r: usize, t0: f64) -> f64 {
        self.last_bad_running[r].max(t0) - t0
    }

    /// The ring whose `settled_running` time is the worst (rings that started at least 1 s
    /// before `travel`), if any was ever out of 5%.
    fn worst_running(&self, travel: f64) -> Option<usize> {
        self.per_ring(|r, t0| self.settled_running(r, t0), travel - REOPEN_TIME)
            .filter(|&(_, d)| d > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(r, _)| r)
    }

    fn times(&self, travel: f64, end: f64) -> RecoveryTimes {
        let worst = |f: &dyn Fn(usize, f64) -> f64, latest: f64| self.per_ring(f, latest).fold(0.0, |m, (_, d)| f64::max(m, d));
        RecoveryTimes {
            reopened: worst(&|r, t0| self.first_within[r].unwrap_or(end) - t0, end - REOPEN_TIME),
            settled_running: worst(&|r, t0| self.settled_running(r, t0), travel - REOPEN_TIME),
            settled: worst(&|r, t0| self.last_bad[r].max(t0) - t0, end - REOPEN_TIME),
        }
    }
}

/// The recovery behind a moving contraction, coupled: the tube of `scene` (liquid
/// `liquid`) sealed with `options`, its section moving at `speed` (m/s, positive) for
/// `travel_rings` ring pitches and then released, run `window` s more (≥ 1 s). See
/// [`Recovery`] for the two references and [`RecoveryTimes`] for the three times.
pub fn recovery_behind_wave(
    scene: &SceneParameters,
    liquid: Liquid,
    speed: f64,
    travel_rings: usize,
    window: f64,
    options: &SealOptions,
) -> Result<Recovery, SealedValidationError> {
    let mut p = scene.clone();
    p.actuator.wave_speed = speed;
    let mut world = tube_builder(&p, liquid)?.sealed(options.clone()).build()?;
    let rings = world.membrane.layout.rings;
    let (pitch, radius, dt) = (world.membrane.layout.axial_pitch, world.membrane.reference_radius, world.params.time_step);
    let section = world.actuator.section_rings;
    let travel = travel_rings as f64 * pitch / speed;
    let steps = ((travel + window) / dt).round() as usize;
    let (mut left, mut passed) = (Tracker::new(rings), Tracker::new(rings));
    let mut excursions: Vec<Option<RingExcursion>> = vec![None; rings];
    for step in 0..steps {
        let t = step as f64 * dt;
        world.actuator.enabled = t < travel;
        world.step()?;
        let first = world.actuator.propulsive_ring(&world.membrane);
        let running = world.actuator.enabled;
        for r in 0..rings {
            let in_section = running && (r + rings - first) % rings < section;
            // Pitches the section's rear is past ring r (1 = the ring just behind it).
            let behind = (first + rings - r) % rings;
            let near = running && (1..=PASSED_PITCHES).contains(&behind);
            let within = (world.membrane.ring_radius(r) / radius - 1.0).abs() <= REOPEN_TOLERANCE;
            left.update(r, t, in_section, running, within);
            passed.update(r, t, in_section || near, running, within);
            if let (Some(t0), false, true) = (passed.start[r], within, running) {
                let transmural_pressure = transmural_pressure(&world, r);
                let laplace_strain = transmural_pressure.map(|dp| laplace_strain(&world, dp));
                let strain = world.membrane.ring_radius(r) / radius - 1.0;
                excursions[r] = Some(RingExcursion { ring: r, after_passed: t - t0, strain, transmural_pressure, laplace_strain });
            }
        }
    }
    let end = steps as f64 * dt;
    let passed_times = passed.times(travel, end);
    let worst_excursion = passed.worst_running(travel).and_then(|r| excursions[r]);
    Ok(Recovery { left: left.times(travel, end), passed: passed_times, steps, worst_excursion })
}

/// Δp of [`RingExcursion`] for ring `ring`, Pa; `None` when no luminal liquid is in the
/// ring's slab (the bath's mean is 0 without a bath).
pub fn transmural_pressure(world: &Tube, ring: usize) -> Option<f64> {
    let m = &world.membrane;
    let ppr = m.layout.particles_per_ring;
    let pitch = m.layout.axial_pitch;
    let first = &m.positions[ring * ppr];
    let offset = (ring * ppr..(ring + 1) * ppr).map(|p| m.domain.minimum_image(m.positions[p] - first)[0]).sum::<f64>() / ppr as f64;
    let centre = first[0] + offset;
    let radius = m.ring_radius(ring);
    let (mut inside, mut outside) = ((0.0, 0usize), (0.0, 0usize));
    let f = &world.fluid;
    for i in 0..f.len() {
        if f.kinds[i] != peristalsis_sph::ParticleKind::Fluid {
            continue;
        }
        let mut d = f.positions[i] - first;
        d[0] += first[0] - centre;
        if m.domain.minimum_image(d)[0].abs() > 0.5 * pitch {
            continue;
        }
        let r = m.axis.distance(&f.positions[i]);
        if world.is_luminal(i) && r < radius {
            inside = (inside.0 + f.pressures[i], inside.1 + 1);
        } else if !world.is_luminal(i) && r > radius && r < radius + 2.0 * pitch {
            outside = (outside.0 + f.pressures[i], outside.1 + 1);
        }
    }
    let mean = |(sum, n): (f64, usize)| if n > 0 { sum / n as f64 } else { 0.0 };
    (inside.1 > 0).then(|| mean(inside) - mean(outside))
}

/// The static strain of a ring of the world's hoop springs under `pressure` (Pa),
/// [`RingExcursion::laplace_strain`]; ±∞ past the burst pressure.
fn laplace_strain(world: &Tube, pressure: f64) -> f64 {
    let m = &world.membrane;
    let n = m.layout.particles_per_ring;
    let radius = m.reference_radius;
    let rest = 2.0 * radius * (std::f64::consts::PI / n as f64).sin();
    peristalsis_lsm::validation::ring_laplace_radius(world.springs.law.stiffness, rest, n, pressure, m.layout.axial_pitch)
        .map_or(f64::INFINITY, |r| r / radius - 1.0)
}

/// The `ring-reopens` case: behind a wave at 1, 5 and 10 cm/s on the sealed tube (paper bath
/// at the three sound speeds, the section travelling 30 pitches; `quick`: the coarse
/// lumen-only tube of 48 rings at c₀ = 0.5 m/s, 5 and 10 cm/s, 20 pitches), with the sealed
/// defaults (bounded occlusion on), every ring's mean radius is back within 5% of R for good
/// (while the wave runs) within 1 s of the section having passed it (its rear
/// [`PASSED_PITCHES`] pitch past the ring, [`Recovery::passed`]); `error` = the worst such
/// time over the runs, tolerance 1 s. The details add the first-reopening time, the time
/// with the release transient, and the times from the ring leaving the section
/// ([`Recovery::left`]). `steps` = the steps of all runs.
pub fn ring_reopens(quick: bool) -> Result<ValidationReport, SealedValidationError> {
    let clock = Instant::now();
    let (speeds, sounds, liquid, travel, window): (&[f64], &[f64], Liquid, usize, f64) = if quick {
        (&[0.05, 0.1], &[0.5], Liquid::LumenOnly, 20, 2.0)
    } else {
        (&[0.01, 0.05, 0.1], &PAPER_SOUND_SPEEDS, Liquid::Bath, 30, 3.0)
    };
    let (mut worst, mut details, mut checks) = (0.0f64, Vec::new(), Vec::new());
    let (mut particles, mut steps) = (0, 0);
    for &c0 in sounds {
        let mut p = scene(quick, c0);
        if quick {
            // Room for the section to travel 20 pitches with rings ahead of it.
            p.rings = Some(48);
        }
        for &v in speeds {
            let t = recovery_behind_wave(&p, liquid, v, travel, window, &SealOptions::default())?;
            steps += t.steps;
            worst = worst.max(t.passed.settled_running);
            details.push((format!("reopened_v{v}_c{c0}"), t.passed.reopened));
            details.push((format!("settled_running_v{v}_c{c0}"), t.passed.settled_running));
            details.push((format!("settled_with_release_v{v}_c{c0}"), t.passed.settled));
            details.push((format!("left_reopened_v{v}_c{c0}"), t.left.reopened));
            details.push((format!("left_settled_running_v{v}_c{c0}"), t.left.settled_running));
            if let Some(x) = t.worst_excursion {
                details.push((format!("worst_ring_v{v}_c{c0}"), x.ring as f64));
                details.push((format!("worst_strain_v{v}_c{c0}"), x.strain));
                if let (Some(dp), Some(laplace)) = (x.transmural_pressure, x.laplace_strain) {
                    details.push((format!("worst_transmural_pressure_v{v}_c{c0}"), dp));
                    details.push((format!("worst_laplace_strain_v{v}_c{c0}"), laplace));
                }
            }
            checks.push(Check { name: format!("settled_running_v{v}_c{c0}"), error: t.passed.settled_running, tolerance: REOPEN_TIME });
        }
        particles = tube(&p, liquid)?.particle_count();
    }
    Ok(ValidationReport {
        case: "ring-reopens".into(),
        error: worst,
        tolerance: REOPEN_TIME,
        particles,
        steps,
        wall_seconds: clock.elapsed().as_secs_f64(),
        details,
        checks,
    })
}

/// The `channel-stretch` case: the sealed channel scene's wall (the paper-sized 2D channel,
/// its springs and the [`TransverseAnchor`] of the rule `k_t = 4k sin²(pitch/(2a))`,
/// docs/sealed-wall.md §3) under a uniform pressure p = 0.5 Pa (ε ≈ 2.5%), settled by the
/// velocity Verlet with a 5/s drag for 5000 steps; `error` = the worst particle's relative
/// error against the analytic δ = p·pitch·depth/k_t, tolerance 2%. The wall alone: the
/// liquid of a closed channel would carry part of the load (its Tait pressure).
pub fn channel_stretch() -> Result<ValidationReport, SealedValidationError> {
    let clock = Instant::now();
    let world = channel_builder(&SceneParameters::default())?.sealed(SealOptions::default()).build()?;
    let mut wall = world.membrane.clone();
    let springs: SpringNetwork = world.springs.clone();
    let anchor = TransverseAnchor::new(&TransverseAnchorParameters::default(), &wall, springs.law.stiffness)?;
    let pressure = 0.5;
    let load = UniformPressure::new(pressure)?;
    let expected = anchor.pressure_displacement(&wall, pressure);
    let steps = 5000;
    let mut verlet = VelocityVerlet::new(VerletParameters { damping_rate: 5.0, ..VerletParameters::default() }, &wall, &springs)?;
    verlet.run(&mut wall, &springs, &[&anchor, &load], steps)?;
    let worst = (0..wall.len())
        .map(|p| {
            let sign = if p % 2 == 0 { -1.0 } else { 1.0 };
            (sign * anchor.displacement(&wall, p) - expected).abs() / expected
        })
        .fold(0.0, f64::max);
    Ok(ValidationReport {
        case: "channel-stretch".into(),
        error: worst,
        tolerance: 0.02,
        particles: wall.len(),
        steps: steps as usize,
        wall_seconds: clock.elapsed().as_secs_f64(),
        details: vec![
            ("expected_displacement".into(), expected),
            ("strain".into(), expected / wall.reference_radius),
            ("anchor_stiffness".into(), anchor.stiffness),
            ("pressure".into(), pressure),
        ],
        checks: Vec::new(),
    })
}
