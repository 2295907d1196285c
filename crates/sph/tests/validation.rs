//! Validation cases (CI-sized) and the analytic solutions they compare with.

use peristalsis_sph::validation::{
    couette, couette_velocity, hydrostatic, hydrostatic_pressure, poiseuille, poiseuille_velocity, run_hydrostatic, run_plate_flow,
    PlateFlow, PlateViscosity, COUETTE_WALL_SPEED, PLATE_GAP, PLATE_KINEMATIC_VISCOSITY, POISEUILLE_BODY_FORCE,
};
use peristalsis_sph::{SphError, Tait};

fn detail(report: &peristalsis_core::ValidationReport, name: &str) -> f64 {
    report.details.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no detail {name}")).1
}

/// Poiseuille start-up at 30 particles across: the case's own tolerances (3% at t = 0.1 s and
/// 0.5 s, 2% at steady state; Morris et al. 1997 reach ~1% at this resolution), and the
/// measured Monaghan effective viscosity is a finite positive number (its value relative to
/// the label is what the case measures, not a pass/fail criterion).
#[test]
fn poiseuille_passes() {
    let r = poiseuille(Some(30)).unwrap();
    eprintln!("poiseuille: error {:.3e}, checks {:?}, details {:?}, {:.1} s", r.error, r.checks, r.details, r.wall_seconds);
    assert!(r.passed(), "{r:?}");
    let nu = detail(&r, "monaghan_effective_viscosity");
    assert!(nu.is_finite() && nu > 0.0, "ν_eff = {nu}");
    let physical = detail(&r, "fitted_viscosity_physical");
    // The Morris run fits its own ν to within the 2% profile tolerance.
    assert!((physical / PLATE_KINEMATIC_VISCOSITY - 1.0).abs() < 0.03, "fitted ν = {physical}");
}

/// Couette start-up at 30 particles across.
#[test]
fn couette_passes() {
    let r = couette(Some(30)).unwrap();
    eprintln!("couette: error {:.3e}, checks {:?}, {:.1} s", r.error, r.checks, r.wall_seconds);
    assert!(r.passed(), "{r:?}");
}

/// Hydrostatic column of 40 rows: interior pressure within 2% of ρ₀gH of the exact Tait
/// profile.
#[test]
fn hydrostatic_passes() {
    let r = hydrostatic(Some(40)).unwrap();
    eprintln!("hydrostatic: error {:.3e}, {} steps, {:.1} s", r.error, r.steps, r.wall_seconds);
    assert!(r.passed(), "{r:?}");
}

const L: f64 = PLATE_GAP;
const NU: f64 = PLATE_KINEMATIC_VISCOSITY;
const F: f64 = POISEUILLE_BODY_FORCE;
const V0: f64 = COUETTE_WALL_SPEED;

/// Poiseuille series: t → ∞ is the parabola F y(L − y)/(2ν) (exactly: every transient term
/// is multiplied by e^{−∞} = 0); t = 0 is ≈ 0 in the gap: the 200-term truncation leaves
/// ≤ 4FL²/(νπ³)·Σ_{k>400} k⁻³ ≈ 3e-6 of u_max (measured ≤ 2.4e-7), tolerance 1e-5 u_max; u(0) = u(L) = 0 at every
/// t (to rounding: sin(kπ) ≈ kπε).
#[test]
fn poiseuille_series_limits() {
    let u_max = F * L * L / (8.0 * NU);
    for k in 0..=20 {
        let y = L * k as f64 / 20.0;
        let steady = F / (2.0 * NU) * y * (L - y);
        assert!((poiseuille_velocity(y, f64::INFINITY, L, NU, F) - steady).abs() <= 1e-15 * u_max);
        assert!(poiseuille_velocity(y, 0.0, L, NU, F).abs() <= 1e-5 * u_max, "u({y}, 0) = {:e}", poiseuille_velocity(y, 0.0, L, NU, F));
    }
    for t in [0.0, 0.01, 0.1, 1.0, f64::INFINITY] {
        assert!(poiseuille_velocity(0.0, t, L, NU, F).abs() <= 1e-12 * u_max);
        assert!(poiseuille_velocity(L, t, L, NU, F).abs() <= 1e-12 * u_max);
    }
    assert!((poiseuille_velocity(0.5 * L, f64::INFINITY, L, NU, F) / u_max - 1.0).abs() < 1e-14);
    // Monotone start-up at the centre line.
    let mut last = 0.0;
    for t in [0.01, 0.05, 0.1, 0.5, 1.0, 2.0] {
        let u = poiseuille_velocity(0.5 * L, t, L, NU, F);
        assert!(u > last && u < u_max);
        last = u;
    }
}

/// Couette series: t → ∞ is the line V₀y/L (exactly); t = 0 is ≈ 0 inside the gap, to the
/// truncation error of the 200-term sine series of −V₀y/L, which converges as 1/n and worst
/// next to the moving wall (the Gibbs jump at y = L): measured 1.6e-3 V₀ at L/2, 4.9e-3 at
/// 0.8L, 1.0e-2 at 0.9L. Tolerance 3.5e-3 V₀ on [0.05L, 0.5L] and 1.5e-2 V₀ on (0.5L, 0.9L];
/// u(0) = 0 and u(L) = V₀ at every t.
#[test]
fn couette_series_limits() {
    for k in 0..=20 {
        let y = L * k as f64 / 20.0;
        assert!((couette_velocity(y, f64::INFINITY, L, NU, V0) - V0 * y / L).abs() <= 1e-15 * V0);
        if (1..=18).contains(&k) {
            let u = couette_velocity(y, 0.0, L, NU, V0);
            let tolerance = if k <= 10 { 3.5e-3 } else { 1.5e-2 };
            assert!(u.abs() <= tolerance * V0, "u({y}, 0) = {u:e}");
        }
    }
    for t in [0.0, 0.01, 0.1, 1.0, f64::INFINITY] {
        assert!(couette_velocity(0.0, t, L, NU, V0).abs() <= 1e-12 * V0);
        assert!((couette_velocity(L, t, L, NU, V0) - V0).abs() <= 1e-12 * V0);
    }
}

/// The exact Tait hydrostatic pressure: for small depth p = ρ₀gd(1 + gd/(2c₀²) + O((gd/c₀²)²))
/// (d = 1 mm, c₀ = 10 m/s: correction 4.9e-5, remainder ~1e-9; tolerance 1e-8 on the
/// bracket, which checks the second-order term too), and it satisfies dp/dd = ρ(p)g with ρ(p)
/// the EOS inverse (central difference, step 1e-6 m; tolerance 1e-8).
#[test]
fn hydrostatic_pressure_is_exact() {
    let eos = Tait::new(1000.0, 10.0).unwrap();
    let g = 9.81;
    let d = 1e-3;
    let bracket = hydrostatic_pressure(&eos, g, d) / (1000.0 * g * d);
    assert!((bracket - 1.0 - g * d / (2.0 * 100.0)).abs() < 1e-8, "p/(ρ₀gd) = {bracket}");
    assert_eq!(hydrostatic_pressure(&eos, g, 0.0), 0.0);
    for depth in [0.01, 0.1, 1.0] {
        let h = 1e-6;
        let dpdd = (hydrostatic_pressure(&eos, g, depth + h) - hydrostatic_pressure(&eos, g, depth - h)) / (2.0 * h);
        let rho = eos.density(hydrostatic_pressure(&eos, g, depth));
        assert!((dpdd / (rho * g) - 1.0).abs() < 1e-8, "depth {depth}: dp/dd = {dpdd}, ρg = {}", rho * g);
    }
}

/// Too coarse resolutions are errors naming the field, not panics.
#[test]
fn validation_rejects_too_coarse_resolutions() {
    for n in [0, 3] {
        match run_plate_flow(PlateFlow::Poiseuille, PlateViscosity::Physical, n, &[0.1], false) {
            Err(SphError::InvalidParameter { field: "resolution", .. }) => {}
            other => panic!("{n}: {other:?}"),
        }
    }
    assert!(matches!(run_hydrostatic(7, 0.1), Err(SphError::InvalidParameter { field: "resolution", .. })));
    assert!(matches!(poiseuille(Some(2)), Err(SphError::InvalidParameter { field: "resolution", .. })));
}
