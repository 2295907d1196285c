//! The Tait equation of state.

use crate::common::cases;
use peristalsis_sph::{SphError, Tait};
use proptest::prelude::*;

/// Valid Tait parameters: ρ₀ in [1, 1e4] kg/m³, c₀ in [1e-3, 1e3] m/s, γ in [1, 10].
fn tait() -> impl Strategy<Value = Tait> {
    (1.0f64..1e4, -3.0f64..3.0, 1.0f64..=10.0, prop_oneof![Just(7.0), Just(-1.0)]).prop_map(|(rho0, log_c, gamma, pick)| {
        // Half the cases use γ = 7 exactly (the fast path of `pressure`).
        let gamma = if pick > 0.0 { pick } else { gamma };
        let eos = Tait { rest_density: rho0, sound_speed: 10f64.powf(log_c), gamma, clamp_negative: false };
        eos.validate().unwrap();
        eos
    })
}

proptest! {
    #![proptest_config(cases(256))]

    /// p(ρ₀) = 0 exactly ((ρ₀/ρ₀)^γ = 1 exactly).
    #[test]
    fn pressure_vanishes_at_rest_density(eos in tait()) {
        prop_assert_eq!(eos.pressure(eos.rest_density), 0.0);
    }

    /// p is strictly increasing on [0.5ρ₀, 2ρ₀]: for ρ₂ = ρ₁(1 + δ), δ ≥ 1e-9, p(ρ₂) > p(ρ₁)
    /// (δ ≥ 1e-9 keeps the difference Bγδ far above the rounding of p, ~εB).
    #[test]
    fn pressure_strictly_increasing(eos in tait(), x in 0.5f64..2.0, log_delta in -9.0f64..0.0) {
        let rho1 = x * eos.rest_density;
        let rho2 = rho1 * (1.0 + 10f64.powf(log_delta));
        prop_assert!(eos.pressure(rho2) > eos.pressure(rho1), "p({}) = {} ≤ p({}) = {}", rho2, eos.pressure(rho2), rho1, eos.pressure(rho1));
    }

    /// `density` inverts `pressure`: relative error ≤ 1e-12 on [0.5ρ₀, 2ρ₀] (powf and the
    /// subtraction p/B + 1 cost a few ulp; cancellation near ρ₀ is harmless because
    /// dρ/dp is bounded there).
    #[test]
    fn density_inverts_pressure(eos in tait(), x in 0.5f64..2.0) {
        let rho = x * eos.rest_density;
        let back = eos.density(eos.pressure(rho));
        prop_assert!((back / rho - 1.0).abs() <= 1e-12, "ρ = {}, density(pressure(ρ)) = {}", rho, back);
    }

    /// dp/dρ at ρ₀ is c₀² (B = c₀²ρ₀/γ, not the paper's c₀ρ₀/7): central difference with
    /// step 1e-6ρ₀, truncation ~(γ−1)(γ−2)·1e-12/6 relative, rounding ~1e-10; tolerance 1e-8.
    #[test]
    fn sound_speed_at_rest_is_c0(eos in tait()) {
        let d = 1e-6 * eos.rest_density;
        let dpdrho = (eos.pressure(eos.rest_density + d) - eos.pressure(eos.rest_density - d)) / (2.0 * d);
        let c2 = eos.sound_speed * eos.sound_speed;
        prop_assert!((dpdrho / c2 - 1.0).abs() <= 1e-8, "dp/dρ = {}, c₀² = {}", dpdrho, c2);
        prop_assert!((eos.local_sound_speed(eos.rest_density) / eos.sound_speed - 1.0).abs() <= 1e-14);
    }

    /// `clamp_negative` zeroes pressures below ρ₀ and leaves those above untouched.
    #[test]
    fn clamp_negative_zeroes_tension(eos in tait(), x in 0.1f64..3.0) {
        let clamped = Tait { clamp_negative: true, ..eos };
        let rho = x * eos.rest_density;
        if rho < eos.rest_density {
            prop_assert!(eos.pressure(rho) < 0.0);
            prop_assert_eq!(clamped.pressure(rho), 0.0);
        } else {
            prop_assert_eq!(clamped.pressure(rho), eos.pressure(rho));
        }
    }
}

/// The paper's numbers: c₀ = 0.5 m/s, ρ₀ = 1000 kg/m³ → B = 0.25·1000/7 = 35.714... Pa; at
/// 1% compression p = B(1.01⁷ − 1) = 2.5763... Pa (1.01⁷ = 1.0721353521...).
#[test]
fn paper_stiffness_and_pressure() {
    let eos = Tait::new(1000.0, 0.5).unwrap();
    assert!((eos.stiffness() - 250.0 / 7.0).abs() < 1e-12);
    let expected = 250.0 / 7.0 * (1.072_135_352_107_01 - 1.0);
    assert!((eos.pressure(1010.0) / expected - 1.0).abs() < 1e-13, "{}", eos.pressure(1010.0));
    assert_eq!(Tait::default(), Tait { rest_density: 1000.0, sound_speed: 0.5, gamma: 7.0, clamp_negative: false });
}

/// Invalid parameters are errors naming the field.
#[test]
fn invalid_parameters_name_the_field() {
    fn field(r: Result<Tait, SphError>) -> &'static str {
        match r {
            Err(SphError::InvalidParameter { field, .. }) => field,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }
    for bad in [0.0, -1000.0, f64::NAN, f64::INFINITY] {
        assert_eq!(field(Tait::new(bad, 0.5)), "rest_density");
        assert_eq!(field(Tait::new(1000.0, bad)), "sound_speed");
    }
    for gamma in [0.0, 0.99, 10.01, -7.0, f64::NAN, f64::INFINITY] {
        let eos = Tait { gamma, ..Tait::default() };
        match eos.validate() {
            Err(SphError::InvalidParameter { field: "gamma", .. }) => {}
            other => panic!("γ = {gamma}: {other:?}"),
        }
    }
    // The message names the field and the unit.
    let msg = Tait::new(1000.0, -1.0).unwrap_err().to_string();
    assert!(msg.contains("sound_speed") && msg.contains("m/s"), "{msg}");
}
