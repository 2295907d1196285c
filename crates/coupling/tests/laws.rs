//! The coupling's force laws as properties over their whole parameter ranges: finite for any
//! finite input in range, zero past the range, repulsive where they should be, and the force
//! the derivative of the energy (so a pair's forces, ±F along the separation, are equal and
//! opposite and conserve energy with the potential they come from).

use peristalsis_coupling::surface::{SurfaceContactParameters, WallForceLaw};
use peristalsis_coupling::CosineContact;
use peristalsis_lsm::{Hookean, SpringLaw};
use proptest::prelude::*;

/// Central difference of `f` at `x` with step `h`.
fn derivative(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The cosine contact over its documented ranges (strength (0, 1] J, cutoff (0, 1] m).
    #[test]
    fn cosine_contact_is_finite_repulsive_and_conservative(
        strength in 1e-9f64..1.0, cutoff in 1e-4f64..1.0, fraction in 0.0f64..3.0,
    ) {
        let law = CosineContact { strength, cutoff };
        prop_assert!(law.validate("contact").is_ok());
        let r = fraction * cutoff;
        let (f, e) = (law.force(r), law.energy(r));
        prop_assert!(f.is_finite() && e.is_finite());
        if r >= cutoff {
            prop_assert_eq!((f, e), (0.0, 0.0));
        } else {
            // sin ≥ 0 on [0, π]: a repulsion, never an attraction (round-off of a zero aside).
            prop_assert!(f >= -1e-15 * strength / cutoff, "attractive force {f} at r = {r}");
            prop_assert!(f <= law.strength * std::f64::consts::PI / cutoff * (1.0 + 1e-12));
        }
        // F = −dE/dr away from the kink at the cutoff. The central difference's error is
        // h²/6 |E'''| ≤ h²/6 · Aπ³/r_c³ with h = 1e-5 r_c: ~1e-10 of the force scale Aπ/r_c,
        // so a relative 1e-6 holds with the rounding of E (≈ 1e-16 A / h) to spare.
        let h = 1e-5 * cutoff;
        if (r - cutoff).abs() > 2.0 * h && r > 2.0 * h {
            let numeric = -derivative(|x| law.energy(x), r, h);
            let scale = strength * std::f64::consts::PI / cutoff;
            prop_assert!((numeric - f).abs() <= 1e-6 * scale, "F = {f}, −dE/dr = {numeric} at r = {r}");
        }
    }

    /// The sealed wall's force law, from its rule over the parameters' ranges.
    #[test]
    fn wall_force_law_is_finite_zero_past_the_range_and_conservative(
        range in 1e-4f64..1e-2, mass in 1e-7f64..1e-3, speed in 1e-3f64..1.0, safety in 10.0f64..1e3, fraction in 0.2f64..2.0,
        repulsive in 2u32..=16, share in 0.0f64..1.0,
    ) {
        // The second exponent anywhere in 1..p1.
        let attractive = 1 + (share * f64::from(repulsive - 1)).floor() as u32;
        let params = SurfaceContactParameters {
            range,
            reference_speed: speed,
            safety_factor: safety,
            repulsive_exponent: repulsive,
            attractive_exponent: attractive,
            ..SurfaceContactParameters::default()
        };
        let law = WallForceLaw::from_rule(&params, mass).expect("parameters inside their ranges");
        let d = fraction * range;
        let (f, e) = (law.force(d), law.energy(d));
        prop_assert!(f.is_finite() && e.is_finite(), "F = {f}, U = {e} at d = {d}");
        if d >= range {
            prop_assert_eq!((f, e), (0.0, 0.0));
        }
        // F = −dU/dd inside the range, away from its end. Relative step 1e-6 of d: the
        // truncation error is ~(h/d)² · p³ ≈ 1e-9 of the local force scale (p ≤ 16), the
        // rounding ~1e-16 U / h; 1e-5 of the larger of |F| and U/d covers both.
        let h = 1e-6 * d;
        if d + 2.0 * h < range {
            let numeric = -derivative(|x| law.energy(x), d, h);
            let scale = f.abs().max(e / d);
            prop_assert!((numeric - f).abs() <= 1e-5 * scale, "F = {f}, −dU/dd = {numeric} at d = {d}");
        }
        // The barrier the rule sets: U at the stop distance is safety · ½ m v_ref² (to the
        // rounding of the rule's arithmetic).
        let stop = params.stop_fraction * range;
        let barrier = safety * 0.5 * mass * speed * speed;
        prop_assert!((law.energy(stop) - barrier).abs() <= 1e-9 * barrier);
    }

    /// The Hookean spring: zero tension at rest, tension = dE/dr, and a stiffness bound that
    /// bounds the tangent stiffness.
    #[test]
    fn hookean_spring_is_conservative(stiffness in 1e-6f64..1e3, rest in 1e-4f64..1.0, stretch in 0.0f64..3.0) {
        let law = Hookean::new(stiffness).expect("stiffness in range");
        prop_assert_eq!(law.tension(rest, rest), 0.0);
        prop_assert_eq!(law.energy(rest, rest), 0.0);
        let r = stretch * rest;
        let h = 1e-6 * rest;
        if r > 2.0 * h {
            // E is quadratic: the central difference is exact up to rounding (~1e-16 E / h).
            let numeric = derivative(|x| law.energy(x, rest), r, h);
            let t = law.tension(r, rest);
            let scale = stiffness * rest.max((r - rest).abs());
            prop_assert!((numeric - t).abs() <= 1e-6 * scale, "T = {t}, dE/dr = {numeric}");
        }
        prop_assert!(law.tangent_stiffness(r, rest) <= law.stiffness_bound(rest));
    }
}

/// The actuator on the coarse tube, for any wave position, force and section length, with and
/// without the sub-pitch section: the pushes are finite, radial (no axial component), at most
/// the force per particle, on the section's rings only, and sum to `section_rings` rings'
/// worth (the paper's whole rings, or the sub-pitch fractions that add up to as many).
#[test]
fn the_actuator_pushes_a_section_of_the_set_size() {
    use peristalsis_core::{ForceTerm, Vector};
    use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
    use peristalsis_coupling::PeristalticActuator;
    use proptest::test_runner::{Config, TestRunner};
    let world = tube(&SceneParameters { particles_per_ring: 12, ..SceneParameters::default() }, Liquid::LumenOnly).unwrap();
    let m = &world.membrane;
    let (ppr, rings, pitch) = (m.layout.particles_per_ring, m.layout.rings, m.layout.axial_pitch);
    let strategy = (0.0f64..1.0, 1e-6f64..1e-3, 1usize..20, any::<bool>());
    let mut runner = TestRunner::new(Config { cases: 128, ..Config::default() });
    runner
        .run(&strategy, |(at, force, section_rings, sub_pitch)| {
            let actuator = PeristalticActuator {
                section_rings,
                force,
                position: m.layout.axial_origin + at * rings as f64 * pitch,
                sub_pitch,
                ..PeristalticActuator::default()
            };
            let mut acc = vec![Vector::<3>::zeros(); m.len()];
            actuator.add_accelerations(m, &mut acc);
            let pushes: Vec<f64> = (0..m.len()).map(|p| acc[p].norm() * m.masses[p]).collect();
            prop_assert!(pushes.iter().all(|f| f.is_finite() && *f <= force * (1.0 + 1e-12)));
            // Radial: the tube's axis is x, so no push has an axial component.
            prop_assert!(acc.iter().all(|a| a[0] == 0.0), "an axial push");
            let pushed_rings = (0..rings).filter(|r| (r * ppr..(r + 1) * ppr).any(|p| pushes[p] > 0.0)).count();
            prop_assert!(pushed_rings <= section_rings + 1, "{pushed_rings} rings pushed by a section of {section_rings}");
            // The total: section_rings whole rings of ppr particles (1e-12: the sum of up to
            // ~240 terms of the force's size).
            let total: f64 = pushes.iter().sum();
            let expected = (section_rings * ppr) as f64 * force;
            prop_assert!((total - expected).abs() <= 1e-12 * expected, "total push {total}, expected {expected}");
            Ok(())
        })
        .unwrap();
}
