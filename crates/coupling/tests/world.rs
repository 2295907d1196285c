//! The coupled world: conservation, guard, time-step check, actuator, scenes, determinism.

use peristalsis_core::Vector;
use peristalsis_coupling::scenes::{channel, tube, Liquid, SceneParameters};
use peristalsis_coupling::{CosineContact, CouplingError, PeristalticActuator, StepError};

/// A coarse tube (12 per ring, 48 rings) that runs in well under a second per 100 steps.
fn coarse() -> SceneParameters {
    SceneParameters { particles_per_ring: 12, ..SceneParameters::default() }
}

/// Deterministic pseudo-random numbers in [−0.5, 0.5) (SplitMix64).
fn noise(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64 - 0.5
}

#[test]
fn paper_scene_has_the_paper_counts() {
    let world = tube(&SceneParameters::default(), Liquid::Bath).unwrap();
    assert_eq!(world.membrane.len(), 2500);
    // 100 slices × 11 × 11 sites (docs/model.md §1.1): no site falls within half a pitch of the wall.
    assert_eq!(world.fluid.len(), 12_100);
    let lumen = tube(&SceneParameters::default(), Liquid::LumenOnly).unwrap();
    assert_eq!(lumen.fluid.len(), world.luminal_count());
    // The mass follows the pitch: m = ρ₀dL³ = 2.48e-4 kg (docs/model.md §1.1).
    assert!((world.fluid.masses[0] - 2.4805e-4).abs() < 1e-7);
}

/// Actuator off, no external force, random velocities: liquid + wall momentum is conserved.
/// Every interaction is pairwise and antisymmetric, so only rounding of the per-particle
/// sums remains: bound 1e-12 of Σm|v| (measured ~1e-16).
#[test]
fn momentum_is_conserved_without_actuator() {
    for bath in [Liquid::Bath, Liquid::LumenOnly] {
        let mut p = coarse();
        p.actuator.enabled = false;
        let mut world = tube(&p, bath).unwrap();
        let mut seed = 7;
        for v in world.fluid.velocities.iter_mut() {
            *v = Vector::<3>::new(noise(&mut seed), noise(&mut seed), noise(&mut seed)) * 0.02;
        }
        let scale: f64 = world.fluid.velocities.iter().zip(&world.fluid.masses).map(|(v, m)| v.norm() * m).sum();
        let p0 = world.total_momentum();
        for _ in 0..100 {
            world.step().unwrap();
        }
        let drift = (world.total_momentum() - p0).norm() / scale;
        assert!(drift < 1e-12, "{bath:?}: momentum drift {drift:e}");
    }
}

#[test]
fn channel_momentum_is_conserved_without_actuator() {
    let mut p = coarse();
    p.actuator.enabled = false;
    let mut world = channel(&p).unwrap();
    let mut seed = 3;
    for v in world.fluid.velocities.iter_mut() {
        *v = Vector::<2>::new(noise(&mut seed), noise(&mut seed)) * 0.02;
    }
    let scale: f64 = world.fluid.velocities.iter().zip(&world.fluid.masses).map(|(v, m)| v.norm() * m * world.params.depth).sum();
    let p0 = world.total_momentum();
    for _ in 0..100 {
        world.step().unwrap();
    }
    let drift = (world.total_momentum() - p0).norm() / scale;
    assert!(drift < 1e-12, "momentum drift {drift:e}");
}

#[test]
fn a_time_step_past_the_limit_is_refused_naming_the_limit() {
    let mut p = coarse();
    p.world.time_step = 0.05;
    match tube(&p, Liquid::LumenOnly) {
        Err(CouplingError::UnstableTimeStep { binding, limit, .. }) => {
            assert_eq!(binding, "CFL");
            assert!(limit < 0.05);
        }
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted an unstable time step"),
    }
}

/// Overridden, a time step 20× past the CFL limit ends in a `StepError`, and no `Ok` result
/// ever carries a non-finite number.
#[test]
fn an_overridden_unstable_step_ends_in_a_step_error_not_nan() {
    let mut p = coarse();
    p.world.allow_unstable_time_step = true;
    let world = tube(&p, Liquid::LumenOnly).unwrap();
    let cfl = world.stability_limits().cfl;
    let mut p = coarse();
    p.world.allow_unstable_time_step = true;
    p.world.time_step = 20.0 * cfl;
    let mut world = tube(&p, Liquid::LumenOnly).unwrap();
    let mut failed = None;
    for _ in 0..500 {
        match world.step() {
            Ok(s) => {
                for x in [s.luminal_velocity, s.strain, s.tension_max, s.density_error_max, s.kinetic_energy] {
                    assert!(x.is_finite(), "non-finite observable in an Ok result: {s:?}");
                }
            }
            Err(e) => {
                failed = Some(e);
                break;
            }
        }
    }
    let e = failed.expect("20x the CFL limit must fail");
    assert!(
        matches!(
            e,
            StepError::Sph { .. }
                | StepError::DensityError { .. }
                | StepError::NonFinite { .. }
                | StepError::Leak { .. }
                | StepError::Runaway { .. }
        ),
        "{e}"
    );
}

#[test]
fn actuator_segments_wrap_around_the_tube() {
    let world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    let m = &world.membrane;
    let rings = m.layout.rings;
    let pitch = m.layout.axial_pitch;
    let mut a = PeristalticActuator {
        section_rings: 10,
        position: (rings as f64 - 3.5) * pitch,
        wave_speed: 0.05,
        ..PeristalticActuator::default()
    };
    assert_eq!(a.propulsive_ring(m), rings - 4);
    assert_eq!(a.receiving_ring(m), 6);
    // One full tube length later the wave is back where it started.
    let length = rings as f64 * pitch;
    let x0 = a.position;
    for _ in 0..1000 {
        a.advance(m, length / (1000.0 * a.wave_speed));
    }
    assert!((a.position - x0).abs() < 1e-9, "{} vs {x0}", a.position);
    // A backward wave receives behind itself.
    a.wave_speed = -0.05;
    assert_eq!(a.receiving_ring(m), (a.propulsive_ring(m) + rings - 10) % rings);
    // Validation names the field.
    let bad = PeristalticActuator { force: -1.0, ..PeristalticActuator::default() };
    assert!(matches!(bad.validate(rings), Err(CouplingError::Invalid { field: "actuator.force", .. })));
}

/// The sub-pitch section: at 3.25 pitches the rear ring gets 3/4 of f per particle, the
/// 10 rings after it f, the ring after them 1/4 f; the total is 10 rings' worth at any
/// position, and at a whole pitch it is the paper's actuator exactly.
#[test]
fn sub_pitch_section_moves_continuously() {
    use peristalsis_core::ForceTerm;
    let world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    let m = &world.membrane;
    let (ppr, rings, pitch, f) = (m.layout.particles_per_ring, m.layout.rings, m.layout.axial_pitch, 1e-3);
    let push = |a: &PeristalticActuator| -> Vec<f64> {
        let mut acc = vec![peristalsis_core::Vector::<3>::zeros(); m.len()];
        a.add_accelerations(m, &mut acc);
        (0..rings).map(|r| (r * ppr..(r + 1) * ppr).map(|p| acc[p].norm() * m.masses[p]).sum::<f64>() / (ppr as f64 * f)).collect()
    };
    let mut a = PeristalticActuator {
        section_rings: 10,
        position: 3.25 * pitch + m.layout.axial_origin,
        sub_pitch: true,
        ..PeristalticActuator::default()
    };
    let w = push(&a);
    assert!((w[3] - 0.75).abs() < 1e-12 && (w[13] - 0.25).abs() < 1e-12, "{w:?}");
    assert!(w[4..13].iter().all(|x| (x - 1.0).abs() < 1e-12) && w[14] == 0.0 && w[2] == 0.0, "{w:?}");
    assert!((w.iter().sum::<f64>() - 10.0).abs() < 1e-12);
    a.position = 3.0 * pitch + m.layout.axial_origin;
    let whole = push(&a);
    a.sub_pitch = false;
    assert_eq!(whole, push(&a));
}

#[test]
fn actuator_pushes_the_section_inward() {
    let mut world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    let r0: f64 = (0..12).map(|k| world.membrane.radial_distance(k)).sum::<f64>() / 12.0;
    for _ in 0..100 {
        world.step().unwrap();
    }
    let ring0: f64 = (0..12).map(|k| world.membrane.radial_distance(k)).sum::<f64>() / 12.0;
    let far = world.membrane.ring_radius(world.membrane.layout.rings / 2);
    assert!(ring0 < 0.9 * r0, "propulsive ring radius {ring0} from {r0}");
    assert!(far > ring0, "a ring far from the wave ({far}) must stay more open than the propulsive one ({ring0})");
}

#[test]
fn contact_force_is_minus_the_energy_gradient() {
    let c = CosineContact::default();
    for k in 1..60 {
        let r = k as f64 * c.cutoff / 60.0;
        let h = 1e-8;
        let fd = -(c.energy(r + h) - c.energy(r - h)) / (2.0 * h);
        // Central difference error O(h²·U''') ≈ 1e-12 of the force scale Aπ/r_c ≈ 1e-3 N.
        assert!((fd - c.force(r)).abs() < 1e-9, "r = {r}: {fd} vs {}", c.force(r));
    }
    assert_eq!(c.force(c.cutoff), 0.0);
    assert_eq!(c.energy(c.cutoff), 0.0);
    assert!(CosineContact { strength: -1.0, cutoff: 1e-3 }.validate("contact").is_err());
}

/// The same world on 1 and 2 threads: bit-identical state (all sums have a fixed order).
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut world = tube(&coarse(), Liquid::Bath).unwrap();
            world.actuator.wave_speed = 0.05;
            for _ in 0..30 {
                world.step().unwrap();
            }
            (world.fluid.positions.clone(), world.fluid.velocities.clone(), world.membrane.positions.clone(), world.fluid.densities.clone())
        })
    };
    assert!(run(1) == run(2), "1 and 2 threads differ");
}

/// The contact reaction is added in parallel over fixed blocks of 1024 liquid particles:
/// on a bath of several blocks, 1, 2 and 3 threads give the same state bit for bit.
#[test]
fn contact_reaction_blocks_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut world = tube(&coarse(), Liquid::Bath).unwrap();
            assert!(world.fluid.len() > 3 * 1024, "several blocks: {}", world.fluid.len());
            world.actuator.wave_speed = 0.05;
            for _ in 0..15 {
                world.step().unwrap();
            }
            (world.fluid.velocities.clone(), world.membrane.velocities.clone(), world.fluid.positions.clone())
        })
    };
    let one = run(1);
    assert!(one == run(2), "1 and 2 threads differ");
    assert!(one == run(3), "1 and 3 threads differ");
}

#[test]
fn settling_records_the_radius_and_restarts_the_clock() {
    let mut world = tube(&coarse(), Liquid::Bath).unwrap();
    world.settle(0.1).unwrap();
    assert_eq!(world.steps(), 0);
    assert_eq!(world.time(), 0.0);
    assert!(world.settled_radius() < world.membrane.reference_radius, "the initial contact pushes the wall in (docs/model.md §1.4)");
    let s = world.step().unwrap();
    // ε against the settled radius is ε against R corrected by R/R_s.
    let expected = (1.0 + s.strain) * world.membrane.reference_radius / world.settled_radius() - 1.0;
    assert!((s.strain_settled - expected).abs() < 1e-12);
}

fn paper_second(sound_speed: f64) {
    let p = SceneParameters { sound_speed, ..SceneParameters::default() };
    let mut world = tube(&p, Liquid::Bath).unwrap();
    world.settle(0.5).unwrap();
    world.actuator.wave_speed = 0.05;
    let mut worst_leak = 0;
    for _ in 0..500 {
        let s = world.step().unwrap_or_else(|e| panic!("c0 = {sound_speed}: {e}"));
        worst_leak = worst_leak.max(s.leaks);
    }
    eprintln!("c0 = {sound_speed}: leaked at most {worst_leak} of {} luminal particles", world.luminal_count());
}

/// The paper's scene runs 1 s (after 0.5 s settling) at each of the paper's sound speeds
/// without a guard trip (minutes on two cores: run with `--ignored`; also
/// `cargo run --release -p peristalsis-coupling --example paper_scene`).
#[test]
#[ignore = "paper resolution: ~1 min"]
fn paper_scene_runs_one_second_at_each_sound_speed() {
    for c0 in [0.005, 0.05, 0.5] {
        paper_second(c0);
    }
}

/// CI-sized: the coarse tube at each paper sound speed, 0.5 s with the wave on.
#[test]
fn coarse_scene_runs_at_each_sound_speed() {
    for c0 in [0.005, 0.05, 0.5] {
        let p = SceneParameters { sound_speed: c0, ..coarse() };
        let mut world = tube(&p, Liquid::Bath).unwrap();
        world.settle(0.1).unwrap();
        world.actuator.wave_speed = 0.05;
        for _ in 0..250 {
            world.step().unwrap_or_else(|e| panic!("c0 = {c0}: {e}"));
        }
    }
}

/// A luminal particle moved far outside the wall is a leak: with `stop_on_leak` (a wall meant
/// to seal) the guard stops the step; without it (the paper's model, docs/model.md §1.4) the step
/// succeeds and reports the leaked fraction (1 of the luminal count, exactly).
#[test]
fn leak_stops_a_run_only_when_asked() {
    for stop_on_leak in [true, false] {
        let mut p = coarse();
        p.actuator.enabled = false;
        p.world.guard.max_leak_fraction = 0.0;
        p.world.guard.stop_on_leak = stop_on_leak;
        let mut world = tube(&p, Liquid::LumenOnly).unwrap();
        let i = (0..world.fluid.len()).find(|&i| world.is_luminal(i)).unwrap();
        world.fluid.positions[i][1] = 2.0 * world.membrane.reference_radius;
        let step = world.step();
        if stop_on_leak {
            assert!(matches!(step, Err(StepError::Leak { .. })), "{step:?}");
        } else {
            let s = step.unwrap();
            assert!(s.leaks >= 1);
            assert_eq!(s.leaked_fraction, s.leaks as f64 / world.luminal_count() as f64);
        }
    }
}
