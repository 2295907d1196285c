//! The sealed wall wired into the coupled world (docs/sealed-wall.md §4): the
//! coarse tube (12 particles per ring) sealed by `sealed::seal`, CI-sized.

use peristalsis_core::{ValidationReport, Vector};
use peristalsis_coupling::scenes::{channel, tube, Liquid, SceneParameters};
use peristalsis_coupling::sealed::{seal, SealOptions};
use peristalsis_coupling::surface::{SurfaceState, WallForceLaw};
use peristalsis_coupling::validation_sealed::{
    channel_stretch, luminal_outside_surface, luminal_outside_wall, recovery_behind_wave, ring_reopens, sealed_tube, Recovery,
};
use peristalsis_coupling::{StepError, WorldParameters};
use std::sync::OnceLock;

use crate::sealed_scene::{coarse, sealed, sealed_at, static_shoulder, Tube};

pub(super) fn noise(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
}

/// Liquid particles within the wall force's range of the surface now.
pub(super) fn in_contact(w: &Tube) -> usize {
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

/// The step's swept check runs inside the sealed contact's pass over the liquid: its
/// crossings equal, bit for bit, those of `swept_crossings` on the step's start and end
/// positions (liquid particles only). Twelve particles of the bath are shot through the wall
/// (count-only guard) so that there are crossings to compare, both ways through it.
#[test]
fn the_fused_swept_check_finds_the_standalone_crossings() {
    use peristalsis_coupling::surface::swept_crossings;
    use peristalsis_sph::ParticleKind;
    let (mut w, _) = sealed_at(&coarse(24), Liquid::Bath, 0.6);
    w.params.crossing_guard.sealed = false;
    w.params.guard.max_speed = 1e3;
    let r0 = w.params.surface.unwrap().range;
    let (dl, radius) = (w.membrane.layout.axial_pitch, w.membrane.reference_radius);
    let fluid: Vec<usize> = (0..w.fluid.len()).filter(|&i| w.fluid.kinds[i] == ParticleKind::Fluid).collect();
    for k in 0..12 {
        let angle = 2.0 * std::f64::consts::PI * (k as f64 + 0.37) / 12.0;
        let dir = Vector::<3>::new(0.0, angle.cos(), angle.sin());
        let (side, i) = if k % 2 == 0 { (1.2, fluid[k]) } else { (-1.2, fluid[fluid.len() - k]) };
        w.fluid.positions[i] = Vector::<3>::new((3.3 + k as f64) * dl, 0.0, 0.0) + dir * (radius + side * r0);
        w.fluid.velocities[i] = -dir * (side * 2.0 * r0 / w.params.time_step);
    }
    w.step().unwrap();
    let mut total = w.crossings().len();
    for _ in 0..3 {
        let (liquid, membrane) = (w.fluid.positions.clone(), w.membrane.positions.clone());
        let stats = w.step().unwrap();
        let surface = w.wall_surface().unwrap();
        let mut expected = swept_crossings(surface, &w.sph.domain, &liquid, &w.fluid.positions, &membrane, &w.membrane.positions);
        expected.retain(|c| w.fluid.kinds[c.particle] == ParticleKind::Fluid);
        assert_eq!(w.crossings(), &expected[..]);
        assert_eq!(stats.crossings, expected.len());
        total += expected.len();
    }
    println!("{total} crossings compared");
    assert!(total > 0, "the shots must cross");
    let first = {
        let (liquid, membrane) = (w.fluid.positions.clone(), w.membrane.positions.clone());
        w.step().unwrap();
        swept_crossings(w.wall_surface().unwrap(), &w.sph.domain, &liquid, &w.fluid.positions, &membrane, &w.membrane.positions)
    };
    assert_eq!(w.crossings(), &first[..]);
}

/// The sealed world on 1, 2 and 3 threads: bit-identical state and crossings (the surface
/// pass works in fixed chunks of liquid particles, the reactions are added in particle order).
#[test]
fn sealed_results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut p = coarse(24);
            p.actuator.wave_speed = 0.1;
            let (mut w, _) = sealed_at(&p, Liquid::Bath, 0.6);
            let mut crossings = 0;
            for _ in 0..20 {
                crossings += w.step().unwrap().crossings;
            }
            (w.fluid.positions.clone(), w.fluid.velocities.clone(), w.fluid.densities.clone(), w.membrane.positions.clone(), crossings)
        })
    };
    let one = run(1);
    assert!(one == run(2), "1 and 2 threads differ");
    assert!(one == run(3), "1 and 3 threads differ");
}

/// The bounded occlusion (docs/decisions.md "Rings that reopen: bounded occlusion"):
/// off in the paper's actuator (and not serialised), set by `seal` to the statics rule
/// searched from the lattice rule `(r_min + r0)/R` (0.5118 on the coarse tube of 12 per
/// ring), the sub-pitch section on, and the push on a particle stops at r_occ while a
/// particle outside it still feels the whole force.
#[test]
fn the_bounded_occlusion_stops_the_push_at_the_occlusion_radius() {
    use peristalsis_core::ForceTerm;
    use peristalsis_coupling::sealed::{occlusion_fraction, statics_occlusion_fraction, STATICS_BEHIND, STATICS_TOLERANCE};
    let plain = tube(&coarse(24), Liquid::LumenOnly).unwrap();
    assert_eq!(plain.actuator.occlusion_fraction, None);
    assert!(!plain.actuator.sub_pitch);
    assert!(!serde_json::to_string(&plain.actuator).unwrap().contains("occlusion"));
    let (mut w, _) = sealed(&coarse(24), Liquid::LumenOnly);
    assert!(w.actuator.sub_pitch);
    let m = &w.membrane;
    let lattice = occlusion_fraction(0.25, 0.5 * m.layout.axial_pitch, m.reference_radius);
    assert!((lattice - (0.25 + std::f64::consts::PI / 12.0)).abs() < 1e-12, "{lattice}");
    let expected = statics_occlusion_fraction(&w, STATICS_BEHIND, STATICS_TOLERANCE, lattice).unwrap();
    println!("coarse tube: statics rule {expected:.4}, lattice rule {lattice:.4}");
    assert!(expected >= lattice);
    assert_eq!(w.actuator.occlusion_fraction, Some(expected));
    // The paper tube's rule: R/4 + dL/(2R).
    let paper = occlusion_fraction(0.25, 0.5 * 6.2832e-3, 0.025);
    assert!((paper - 0.3757).abs() < 1e-4, "{paper}");
    // Particle 0 (ring 0, in the section at position 0) moved just inside r_occ, particle 1
    // just outside it.
    let r_occ = expected * w.membrane.reference_radius;
    for (p, scale) in [(0, 0.99), (1, 1.01)] {
        let x = w.membrane.positions[p];
        let radial = w.membrane.axis.radial_vector(&x);
        w.membrane.positions[p] = x - radial + radial * (scale * r_occ / radial.norm());
    }
    w.actuator.enabled = true;
    let mut acc = vec![Vector::<3>::zeros(); w.membrane.len()];
    w.actuator.add_accelerations(&w.membrane, &mut acc);
    assert_eq!(acc[0].norm(), 0.0);
    let f1 = acc[1].norm() * w.membrane.masses[1];
    assert!((f1 - w.actuator.force).abs() < 1e-12 * w.actuator.force, "{f1}");
    // Out of range is an error naming the field.
    let bad = SealOptions { occlusion_fraction: Some(1.0), ..SealOptions::default() };
    assert!(seal(tube(&coarse(24), Liquid::LumenOnly).unwrap(), &bad).is_err());
}

/// The statics search is computed once per distinct tube: a second call with the same
/// inputs returns the held depth bit for bit without searching again, a fresh cache's search
/// gives the same bits (the search is deterministic), the wave speed (not read by the held
/// section) still hits, and a changed input misses: the search's lower end, a spring
/// stiffness, one membrane coordinate. `seal` goes through the process's cache.
#[test]
fn the_statics_search_is_cached_per_tube() {
    use peristalsis_coupling::sealed::{occlusion_fraction, OcclusionCache, STATICS_BEHIND as B, STATICS_TOLERANCE as T};
    let (mut w, _) = sealed_at(&coarse(24), Liquid::LumenOnly, 0.6);
    let m = &w.membrane;
    let lower = occlusion_fraction(0.25, 0.5 * m.layout.axial_pitch, m.reference_radius);
    let cache = OcclusionCache::new();
    let first = cache.statics_occlusion_fraction(&w, B, T, lower).unwrap();
    assert_eq!((cache.searches(), cache.len()), (1, 1));
    assert_eq!(cache.statics_occlusion_fraction(&w, B, T, lower).unwrap().to_bits(), first.to_bits());
    assert_eq!(cache.searches(), 1, "a hit does not search");
    assert_eq!(OcclusionCache::new().statics_occlusion_fraction(&w, B, T, lower).unwrap().to_bits(), first.to_bits());
    w.actuator.wave_speed = 0.1;
    assert_eq!(cache.statics_occlusion_fraction(&w, B, T, lower).unwrap().to_bits(), first.to_bits());
    assert_eq!(cache.searches(), 1, "the wave speed is not an input");
    let key = OcclusionCache::key(&w, B, T, lower).unwrap();
    assert!(cache.contains(key));
    // Changed inputs: each a new digest and a new search.
    cache.statics_occlusion_fraction(&w, B, T, lower + 0.01).unwrap();
    assert_eq!(cache.searches(), 2);
    w.springs.law.stiffness *= 1.0 + 1e-12;
    assert_ne!(OcclusionCache::key(&w, B, T, lower).unwrap(), key);
    cache.statics_occlusion_fraction(&w, B, T, lower).unwrap();
    assert_eq!(cache.searches(), 3);
    w.springs.law.stiffness /= 1.0 + 1e-12;
    let y = w.membrane.positions[7][1];
    w.membrane.positions[7][1] = f64::from_bits(y.to_bits() + 1);
    assert_ne!(OcclusionCache::key(&w, B, T, lower).unwrap(), key);
    w.membrane.positions[7][1] = y;
    if OcclusionCache::key(&w, B, T, lower).unwrap() == key {
        // The stiffness round trip restored the bits: the original entry hits again.
        cache.statics_occlusion_fraction(&w, B, T, lower).unwrap();
        assert_eq!(cache.searches(), 3);
    }
    // A world sealed by the statics rule leaves its depth in the process's cache.
    let (sealed_world, _) = sealed(&coarse(24), Liquid::LumenOnly);
    let key = OcclusionCache::key(&sealed_world, B, T, lower).unwrap();
    assert!(OcclusionCache::shared().contains(key));
    assert_eq!(sealed_world.actuator.occlusion_fraction.map(f64::to_bits), Some(first.to_bits()));
}

/// Rings behind a moving contraction in the coupled sealed tube (bounded occlusion on): the
/// coarse lumen-only tube of 48 rings, the 10-ring section moving 20 pitches and then
/// released, 2 s more, with the sealed defaults (the statics rule's depth, the sub-pitch
/// section). The times it measures, against whole rings and the unbounded occlusion, are in
/// docs/sealed-wall.md §2 and §4.
pub(super) fn coupled_recovery(speed: f64) -> Recovery {
    let r = recovery_behind_wave(&coarse(48), Liquid::LumenOnly, speed, 20, 2.0, &SealOptions::default()).unwrap();
    println!("coupled coarse sealed tube, wave {speed} m/s: {r:?}");
    r
}

/// The `ring-reopens` quick case, run once for the tests that read it: it is
/// [`recovery_behind_wave`] on `coarse(48)` (c₀ = 0.5 m/s, lumen liquid, 20 pitches, a 2 s
/// window, the sealed defaults) at 5 and 10 cm/s, exactly what `coupled_recovery` runs, and
/// it reports each speed's recovery times in its details.
fn quick_ring_reopens() -> &'static ValidationReport {
    static REPORT: OnceLock<ValidationReport> = OnceLock::new();
    REPORT.get_or_init(|| {
        let r = ring_reopens(true).unwrap();
        println!("{r:?}");
        r
    })
}

/// `name` of the quick `ring-reopens` report at wave speed `speed` (c₀ = 0.5 m/s).
fn quick_detail(name: &str, speed: f64) -> f64 {
    let key = format!("{name}_v{speed}_c0.5");
    quick_ring_reopens().details.iter().find(|(k, _)| *k == key).unwrap_or_else(|| panic!("no {key}")).1
}

/// Every ring back within 5% of R within 1 s of the section passing it and of leaving it
/// (the recovery criterion, docs/sealed-wall.md), at 5 cm/s.
#[test]
fn rings_reopen_behind_a_5_cm_per_s_wave_coupled() {
    let (passed, left) = (quick_detail("settled_running", 0.05), quick_detail("left_settled_running", 0.05));
    assert!(passed <= 1.0 && left <= 1.0, "{passed} {left}");
    assert!(quick_ring_reopens().steps > 0 && quick_detail("settled_with_release", 0.05).is_finite());
}

/// The same at 10 cm/s.
#[test]
fn rings_reopen_behind_a_10_cm_per_s_wave_coupled() {
    let (passed, left) = (quick_detail("settled_running", 0.1), quick_detail("left_settled_running", 0.1));
    assert!(passed <= 1.0 && left <= 1.0, "{passed} {left}");
}

/// The `ring-reopens` case, quick variant (the CI's): passes, and reports its steps.
#[test]
fn ring_reopens_quick_case_passes() {
    let r = quick_ring_reopens();
    assert!(r.passed(), "{r:?}");
    assert!(r.steps > 0);
}

/// The same at 1 cm/s, a measurement (28 s of simulated time): 0.34 s after the section
/// passed, 1.65 s after the ring left the section (a 1 cm/s section is still one pitch,
/// 1.31 s, from it). Run with `--ignored`.
#[test]
#[ignore = "a measurement (~28 s of simulated time, ~1 min)"]
fn slow_wave_recovery_is_measured_coupled() {
    let r = coupled_recovery(0.01);
    assert!(r.passed.settled_running <= 1.0, "{r:?}");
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

/// The static shoulder leaves room for the 1 s criterion at 1 cm/s (docs/sealed-wall.md §2,
/// "What holds the rings out of 5%"), so it is not what fails `ring-reopens --full` there.
/// A ring's clock starts when the section's rear is `PASSED_PITCHES + 1` = 2 rings past it;
/// if even a section that never moves holds the rings in out of 5% for the first `j* − 1`
/// rings behind its rear, a wave at v cannot recover a ring before `(j* − 2)·dL/v`.
/// Measured with the sealed defaults on the paper's lattice (r_occ = 0.3757 R): |r̄/R − 1|
/// = 0.345, 0.124, 0.031, 0.007 behind the rear ring, j* = 3, so 0.63 s at 1 cm/s. The
/// check: that bound is ≤ 1 s (it fails if the wall or the occlusion change so that the
/// static shoulder alone breaks the criterion); the profile must decay monotonically.
#[test]
fn static_shoulder_leaves_room_for_the_slow_wave() {
    let (profile, pitch) = static_shoulder(None);
    println!("static |r/R - 1| behind the rear ring: {:.3?}", &profile[..6]);
    assert!(profile.windows(2).take(5).all(|w| w[1] < w[0]), "{profile:?}");
    let j_star = profile.iter().position(|&e| e <= 0.05).unwrap() + 1;
    let earliest = (j_star as f64 - 2.0) * pitch / 0.01;
    println!("first ring within 5%: j* = {j_star}; earliest recovery at 1 cm/s {earliest:.2} s");
    assert!(earliest <= 1.0, "the static shoulder alone rules out 1 s at 1 cm/s: {earliest} s");
}

/// The statics rule for the occlusion, the sealed default (docs/decisions.md "Rings that
/// reopen: the full case"): on the paper tube, the deepest r_occ/R
/// with the ring 2 behind the rear statically within 5% is 0.529 (measured: 0.52899 with
/// a bracket of 1e-4). Tolerance 1e-3: the bounded occlusion's on/off push keeps the section
/// dithering at r_occ, so the "static" profile never settles: relaxed 3 to 24 s, the ring 2
/// behind reads 0.04994–0.05012 at 0.5287 R (kinetic energy ≈ 1e-6 J throughout), ±1.5e-4
/// in strain, i.e. ±4e-4 in depth at the profile's slope of 0.36 per unit r_occ/R. The
/// bracket: at the returned depth the ring is within 5%, 1e-3 deeper (≈ +3.6e-4 in strain,
/// past the dither) it is not. `seal` wires in exactly what the function returns.
#[test]
fn statics_occlusion_rule_on_the_paper_tube() {
    use peristalsis_coupling::sealed::{occlusion_fraction, static_shoulder, statics_occlusion_fraction};
    let (world, _) = sealed(&SceneParameters::default(), Liquid::LumenOnly);
    let m = &world.membrane;
    let rule = occlusion_fraction(0.25, 0.5 * m.layout.axial_pitch, m.reference_radius);
    let clock = std::time::Instant::now();
    let f = statics_occlusion_fraction(&world, 2, 0.05, rule).unwrap();
    println!("statics rule: r_occ = {f:.5} R (lattice rule {rule:.4}), {:.1} s", clock.elapsed().as_secs_f64());
    assert_eq!(world.actuator.occlusion_fraction, Some(f));
    assert!((f - 0.529).abs() < 1e-3, "{f}");
    assert!(static_shoulder(&world, f).unwrap()[1] <= 0.05);
    assert!(static_shoulder(&world, f - 1e-3).unwrap()[1] > 0.05);
    // At the lattice rule the ring 3 behind already meets 5%: the rule is returned as is.
    assert_eq!(statics_occlusion_fraction(&world, 3, 0.05, rule).unwrap(), rule);
    assert!(statics_occlusion_fraction(&world, 2, 0.0, rule).is_err());
    assert!(statics_occlusion_fraction(&world, 50, 0.05, rule).is_err(), "half the tube's rings");
}
