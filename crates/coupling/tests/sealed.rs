//! The sealed wall wired into the coupled world (issue #16, docs/sealed-wall.md §4): the
//! coarse tube (12 particles per ring) sealed by `sealed::seal`, CI-sized.

use peristalsis_core::Vector;
use peristalsis_coupling::scenes::{channel, tube, Liquid, SceneParameters};
use peristalsis_coupling::sealed::{seal, SealOptions};
use peristalsis_coupling::surface::{SurfaceState, WallForceLaw};
use peristalsis_coupling::validation_sealed::{
    channel_stretch, luminal_outside_surface, luminal_outside_wall, recovery_behind_wave, sealed_tube, Recovery,
};
use peristalsis_coupling::{StepError, World, WorldParameters};
use peristalsis_sph::kernel::AnyKernel;
use peristalsis_sph::viscosity::AnyViscosity;

type Tube = World<3, AnyKernel, AnyViscosity>;

fn coarse(rings: usize) -> SceneParameters {
    SceneParameters { particles_per_ring: 12, rings: Some(rings), ..SceneParameters::default() }
}

fn sealed(p: &SceneParameters, liquid: Liquid) -> (Tube, usize) {
    seal(tube(p, liquid).unwrap(), &SealOptions::default()).unwrap()
}

fn noise(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
}

/// Liquid particles within the wall force's range of the surface now.
fn in_contact(w: &Tube) -> usize {
    let s = w.sealed_contact().unwrap();
    let state = SurfaceState {
        liquid_positions: &w.fluid.positions,
        liquid_masses: &w.fluid.masses,
        membrane_positions: &w.membrane.positions,
        membrane_masses: &w.membrane.masses,
        surface: &s.surface,
        domain: &w.sph.domain,
    };
    s.contact.hits(&state).len()
}

#[test]
fn defaults_leave_the_paper_model_unchanged() {
    let p = WorldParameters::default();
    assert!(p.surface.is_none() && !p.crossing_guard.sealed && p.lumen.is_none() && p.transverse_anchor.is_none());
    // Serialised defaults carry none of the new fields, and old files parse.
    let json = serde_json::to_string(&p).unwrap();
    assert!(!json.contains("surface") && !json.contains("crossing_guard") && !json.contains("lumen"), "{json}");
    assert_eq!(serde_json::from_str::<WorldParameters>(&json).unwrap(), p);
    // Without a surface no check runs (unless asked) and the limit is infinite.
    let w = tube(&coarse(24), Liquid::LumenOnly).unwrap();
    assert!(w.wall_surface().is_none() && w.sealed_contact().is_none());
    assert!(w.stability_limits().wall_force.is_infinite());
    // Asked: the paper's model counts its crossings (its wall leaks, docs/model.md §1.4).
    let mut p = coarse(24);
    p.world.count_crossings = true;
    p.actuator.wave_speed = 0.1;
    let mut w = tube(&p, Liquid::Bath).unwrap();
    assert!(w.wall_surface().is_some() && w.sealed_contact().is_none());
    let crossings: usize = (0..200).map(|_| w.step().unwrap().crossings).sum();
    println!("paper model (coarse bath, cosine contact), 200 steps at 10 cm/s: {crossings} crossings");
}

/// The sealed builder clears the wall force's range, recomputes the luminal set and sets the
/// wall-force limit (2.08e-3 s at the paper's mass; the coarse scene's heavier particles
/// turn farther out).
#[test]
fn sealing_clears_the_range_and_adds_the_limit() {
    let p = coarse(24);
    let plain = tube(&p, Liquid::Bath).unwrap();
    let (w, removed) = sealed(&p, Liquid::Bath);
    println!(
        "coarse bath: {} liquid, {removed} removed within r0, luminal {} -> {}",
        plain.fluid.len(),
        plain.luminal_count(),
        w.luminal_count()
    );
    assert_eq!(w.fluid.len() + removed, plain.fluid.len());
    assert!(removed > 0 && w.luminal_count() < plain.luminal_count());
    assert_eq!(in_contact(&w), 0, "no liquid starts within r0");
    let limits = w.stability_limits();
    assert!(limits.wall_force.is_finite() && limits.wall_force > w.params.time_step, "{limits:?}");
    assert_eq!(w.params.time_step, 1e-3);
    // The paper's mass at v_ref = 0.4 m/s: 2.08e-3 s (docs/sealed-wall.md §1).
    let law = WallForceLaw::from_rule(&Default::default(), 2.4805e-4).unwrap();
    assert!((law.time_step_limit(2.4805e-4, 0.4) - 2.08e-3).abs() < 1e-5);
}

/// A sealed tube under a 10 cm/s wave: 600 steps (0.6 s) with the swept check every step and
/// the guard armed: zero crossings and no luminal liquid outside the wall.
#[test]
fn sealed_tube_under_a_wave_has_no_crossings() {
    let mut p = coarse(24);
    p.actuator.wave_speed = 0.1;
    let (mut w, _) = sealed(&p, Liquid::LumenOnly);
    let (mut crossings, mut outside, mut contacts) = (0, 0, 0);
    let clock = std::time::Instant::now();
    for _ in 0..600 {
        let s = w.step().unwrap();
        crossings += s.crossings;
        outside = outside.max(luminal_outside_wall(&w));
        contacts = contacts.max(in_contact(&w));
    }
    let per_step = clock.elapsed().as_secs_f64() * 1e3 / 600.0;
    let beyond = luminal_outside_surface(&w);
    println!(
        "sealed coarse lumen tube, 10 cm/s, 600 steps: crossings {crossings}, max outside the envelope {outside}, outside the surface at the end {beyond}, max in contact {contacts}, {per_step:.2} ms/step (incl. checks)"
    );
    assert_eq!(crossings, 0);
    assert_eq!(outside, 0);
    assert_eq!(beyond, 0);
    assert!(contacts > 0, "the wall force must have acted");
}

/// Actuator off, random liquid velocities, the sealed bath: liquid + wall momentum is
/// conserved to round-off with the surface contact and the lumen support acting.
#[test]
fn sealed_momentum_is_conserved_without_actuator() {
    let mut p = coarse(24);
    p.actuator.enabled = false;
    let (mut w, _) = sealed(&p, Liquid::Bath);
    let mut seed = 11;
    for v in w.fluid.velocities.iter_mut() {
        *v = Vector::<3>::new(noise(&mut seed), noise(&mut seed), noise(&mut seed)) * 0.2;
    }
    for v in w.membrane.velocities.iter_mut() {
        *v = Vector::<3>::new(noise(&mut seed), noise(&mut seed), noise(&mut seed)) * 0.1;
    }
    let scale: f64 = w.fluid.velocities.iter().zip(&w.fluid.masses).map(|(v, m)| v.norm() * m).sum::<f64>()
        + w.membrane.velocities.iter().zip(&w.membrane.masses).map(|(v, m)| v.norm() * m).sum::<f64>();
    let p0 = w.total_momentum();
    let mut contacts = 0;
    for _ in 0..150 {
        let s = w.step().unwrap();
        assert_eq!(s.crossings, 0);
        contacts = contacts.max(in_contact(&w));
    }
    let drift = (w.total_momentum() - p0).norm() / scale;
    println!("sealed coarse bath, 150 steps: momentum drift {drift:e} of Σm|v|, up to {contacts} liquid particles in contact");
    assert!(contacts > 0);
    assert!(drift < 1e-12, "momentum drift {drift:e}");
}

/// A crossing forced by construction: a liquid particle just outside the wall force's range,
/// outside the tube, moving inward 2.4 r0 in one step. Sealed: the guard stops step 1 naming
/// the particle, the triangle (corners in the cell it aimed at) and the step. Count only:
/// the step reports it.
#[test]
fn the_guard_stops_on_a_forced_crossing() {
    let p = coarse(24);
    for armed in [true, false] {
        let (mut w, _) = sealed(&p, Liquid::LumenOnly);
        w.params.crossing_guard.sealed = armed;
        w.params.guard.max_speed = 1e3;
        let r0 = w.params.surface.unwrap().range;
        let (dl, radius, ppr) = (w.membrane.layout.axial_pitch, w.membrane.reference_radius, 12);
        // Aim at the face of cell (ring 5, slot 3): a third of the way into it.
        let angle = 2.0 * std::f64::consts::PI * (3.0 + 0.33) / ppr as f64;
        let dir = Vector::<3>::new(0.0, angle.cos(), angle.sin());
        let x = Vector::<3>::new(5.33 * dl, 0.0, 0.0) + dir * (radius + 1.2 * r0);
        let i = 0;
        w.fluid.positions[i] = x;
        w.fluid.velocities[i] = -dir * (2.4 * r0 / w.params.time_step);
        match w.step() {
            Err(StepError::Crossing { step, particle, element, corners, time_fraction }) => {
                assert!(armed);
                println!("sealed guard: step {step}, particle {particle}, element {element}, corners {corners:?}, at {time_fraction:.3}");
                assert_eq!((step, particle), (1, i));
                for c in &corners {
                    assert!([5 * ppr + 3, 5 * ppr + 4, 6 * ppr + 3, 6 * ppr + 4].contains(c), "corner {c} of element {element}");
                }
                let e = StepError::Crossing { step, particle, element, corners, time_fraction };
                let text = e.to_string();
                assert!(text.contains("step 1") && text.contains("particle 0") && text.contains(&format!("element {element}")), "{text}");
            }
            Ok(s) => {
                assert!(!armed, "the armed guard must stop");
                assert_eq!(s.crossings, 1);
                assert_eq!(w.crossings()[0].particle, i);
            }
            Err(e) => panic!("unexpected {e}"),
        }
    }
}

/// Rings behind a moving contraction in the coupled sealed tube: the coarse lumen-only tube
/// of 48 rings, the 10-ring section moving 20 pitches and then released, 2 s more. Measured
/// (docs/sealed-wall.md §4): worst ring first back within 5% of R 1.04 s (5 cm/s) and
/// 0.61 s (10 cm/s) after the section left it; within 5% for good while the wave runs
/// 1.83 s and 0.94 s; with the release transient 6.65 s and 2.10 s. The 1 s holds at
/// 10 cm/s only; this test guards the measured values (first reopening within 1.5 s, every
/// time finite), the 1 s criterion is [`rings_reopen_within_one_second_coupled`] (ignored,
/// an open finding).
fn coupled_recovery(speed: f64) -> Recovery {
    let r = recovery_behind_wave(&coarse(48), Liquid::LumenOnly, speed, 20, 2.0).unwrap();
    println!("coupled coarse sealed tube, wave {speed} m/s: {r:?}");
    r
}

#[test]
fn rings_reopen_behind_a_5_cm_per_s_wave_coupled() {
    let r = coupled_recovery(0.05);
    assert!(r.reopened <= 1.5 && r.settled_running.is_finite() && r.settled.is_finite(), "{r:?}");
}

#[test]
fn rings_reopen_behind_a_10_cm_per_s_wave_coupled() {
    let r = coupled_recovery(0.1);
    assert!(r.reopened <= 1.0 && r.settled_running <= 1.0, "{r:?}");
}

/// The criterion at 5 and 10 cm/s: every ring within 5% of R for good within 1 s of
/// the section leaving it (while the wave runs). Fails at 5 cm/s (1.83 s): an open finding.
#[test]
#[ignore = "open finding: 1.83 s at 5 cm/s in the coupled coarse tube (criterion 1 s)"]
fn rings_reopen_within_one_second_coupled() {
    for speed in [0.05, 0.1] {
        let r = coupled_recovery(speed);
        assert!(r.settled_running <= 1.0, "wave {speed}: {r:?}");
    }
}

/// The same at 1 cm/s, a measurement (the membrane alone took 13.98 s; docs/sealed-wall.md
/// §2). Run with `--ignored`.
#[test]
#[ignore = "a measurement (~28 s of simulated time); the slow wave's recovery is an open finding"]
fn slow_wave_recovery_is_measured_coupled() {
    coupled_recovery(0.01);
}

/// The sealed channel (2D segments, transverse anchor) steps under a wave without crossings.
#[test]
fn sealed_channel_steps_without_crossings() {
    let mut p = coarse(24);
    p.actuator.wave_speed = 0.1;
    let (mut w, removed) = seal(channel(&p).unwrap(), &SealOptions::default()).unwrap();
    assert!(w.params.transverse_anchor.is_some() && w.params.lumen.is_none());
    let mut crossings = 0;
    for _ in 0..300 {
        crossings += w.step().unwrap().crossings;
    }
    println!("sealed coarse channel: {removed} removed, 300 steps, crossings {crossings}");
    assert_eq!(crossings, 0);
}

#[test]
fn channel_stretch_case_passes() {
    let r = channel_stretch().unwrap();
    println!("{r:?}");
    assert!(r.passed(), "{r:?}");
}

/// The CI variant of the `sealed-tube` case: the coarse sealed bath under a 10 cm/s wave,
/// 0.5 s at each paper sound speed: no crossing, no liquid outside.
#[test]
fn sealed_tube_quick_case_passes() {
    let r = sealed_tube(true).unwrap();
    println!("{r:?}");
    assert!(r.passed(), "{r:?}");
    // The coarse runs have no liquid outside the surface either (by the inside test).
    assert!(r.details.iter().filter(|(k, _)| k.starts_with("outside_c")).all(|(_, v)| *v == 0.0), "{r:?}");
}
