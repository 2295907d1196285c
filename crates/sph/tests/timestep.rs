//! Time-step limits (docs/model.md §6) and what happens past them.

use peristalsis_sph::scenes::{paper_fluid_box, PAPER_SPACING};
use peristalsis_sph::viscosity::{Monaghan, Viscosity};
use peristalsis_sph::{LimitKind, SphError, TimeStepLimits};

/// The paper's scene: support H = 2dL = 0.012566 m, c₀ = 0.5 m/s, |v|max = 0.1 m/s,
/// Monaghan α = 1 (label ν = αHc₀/8 = 7.854e-4 m²/s), g = 9.81 m/s². By hand, with ℓ = H/2 =
/// 6.2832e-3 m:
/// * CFL = 0.25·ℓ/(c₀ + |v|) = 0.25·6.2832e-3/0.6 = 2.6180e-3 s — binds;
/// * viscous = 0.125ℓ²/ν = 0.125·3.9478e-5/7.854e-4 = 6.2832e-3 s (= ℓ/(2c₀) for this ν);
/// * body force = 0.25√(ℓ/g) = 0.25·√(6.4049e-4) = 6.3270e-3 s.
///
/// The paper's dt = 2e-3 s is inside with margin 1.31 (docs/model.md §6: "margin ~1.3x").
/// Tolerance 1e-4 relative: the hand numbers carry five digits.
#[test]
fn paper_scene_limits_match_hand_computation() {
    let h = 0.012566;
    let nu = Monaghan::default().kinematic_viscosity(1000.0, 0.5, h);
    assert!((nu / 7.854e-4 - 1.0).abs() < 1e-4, "ν = {nu}");
    let limits = TimeStepLimits::new(h, 0.5, 0.1, nu, 9.81);
    let close = |x: f64, y: f64| (x / y - 1.0).abs() < 1e-4;
    assert!(close(limits.cfl, 2.6180e-3), "CFL {}", limits.cfl);
    assert!(close(limits.viscous, 6.2832e-3), "viscous {}", limits.viscous);
    assert!(close(limits.body_force, 6.3270e-3), "body force {}", limits.body_force);
    assert_eq!(limits.binding().0, LimitKind::Cfl);
    assert_eq!(limits.max_time_step(), limits.cfl);
    assert!(limits.check(2e-3).is_ok());
    assert!((limits.cfl / 2e-3 - 1.309).abs() < 1e-3);
    // The scene's support is 2·dL.
    assert!((2.0 * PAPER_SPACING - h).abs() < 1e-6);
}

/// `check` past the limit names the binding limit and its value, for each of the three.
#[test]
fn check_names_the_binding_limit() {
    let cases = [
        // (limits, binding name): CFL; viscous (ν = 1 m²/s); body force (a = 1e6 m/s²).
        (TimeStepLimits::new(0.012566, 0.5, 0.1, 7.854e-4, 0.0), "CFL", LimitKind::Cfl),
        (TimeStepLimits::new(0.012566, 0.5, 0.1, 1.0, 0.0), "viscous", LimitKind::Viscous),
        (TimeStepLimits::new(0.012566, 0.5, 0.1, 7.854e-4, 1e6), "body force", LimitKind::BodyForce),
    ];
    for (limits, name, kind) in cases {
        let (k, limit) = limits.binding();
        assert_eq!(k, kind);
        assert_eq!(k.name(), name);
        assert!(limits.check(limit).is_ok());
        let dt = 1.01 * limit;
        assert_eq!(limits.check(dt), Err(SphError::UnstableTimeStep { time_step: dt, limit, binding: name }));
        let msg = limits.check(dt).unwrap_err().to_string();
        assert!(msg.contains(name), "{msg}");
    }
    // No viscosity and no acceleration: those limits do not apply.
    let l = TimeStepLimits::new(1.0, 1.0, 0.0, 0.0, 0.0);
    assert!(l.viscous.is_infinite() && l.body_force.is_infinite());
    assert_eq!(l.cfl, 0.125);
    // Non-positive or non-finite steps are never "within the limit".
    for dt in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert!(matches!(l.check(dt), Err(SphError::UnstableTimeStep { binding: "CFL", .. })), "dt = {dt}");
    }
}

/// `Solver::time_step_limits` of the paper box: CFL with the box's largest speed, the
/// label viscosity, and no body-force limit (no gravity, forces not yet evaluated).
#[test]
fn solver_limits_of_the_paper_box() {
    let (p, s) = paper_fluid_box(1000, 1).unwrap();
    let vmax = p.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let limits = s.time_step_limits(&p);
    let expected = TimeStepLimits::new(2.0 * PAPER_SPACING, 0.5, vmax, 1.0 * 2.0 * PAPER_SPACING * 0.5 / 8.0, 0.0);
    assert_eq!(limits, expected);
    assert_eq!(limits.binding().0, LimitKind::Cfl);
    assert!(vmax > 0.0 && vmax < 0.02 * 3f64.sqrt() / 2.0 + 1e-12);
}

/// Steps the paper box at `factor` × its CFL limit for at most 300 steps; returns the step
/// results (the last one the error, if any) and asserts that every `Ok` carries a finite
/// state.
fn run_past_cfl(factor: f64) -> (Vec<Result<peristalsis_sph::StepStats, SphError>>, Vec<f64>) {
    let (mut p, mut s) = paper_fluid_box(1000, 11).unwrap();
    let dt = factor * s.time_step_limits(&p).cfl;
    let mut results = Vec::new();
    let mut min_density = Vec::new();
    for step in 0..300 {
        let r = s.step(&mut p, dt);
        let failed = r.is_err();
        if r.is_ok() {
            assert!(
                p.positions.iter().chain(&p.velocities).all(|x| x.iter().all(|c| c.is_finite())),
                "step {step}: non-finite state returned Ok"
            );
            assert!(p.densities.iter().all(|d| d.is_finite()), "step {step}: non-finite density returned Ok");
            min_density.push(p.densities.iter().copied().fold(f64::INFINITY, f64::min));
        }
        results.push(r);
        if failed {
            break;
        }
    }
    (results, min_density)
}

/// 20× past the CFL limit the run blows up, and the solver says so: every `Ok` it returns
/// carries a finite state with positive densities (never NaN without an error), and the run
/// ends in an instability error (`NonPositiveDensity` or `NonFinite`) within 300 steps.
/// (Measured: the first step already drives densities negative and is refused.)
#[test]
fn twenty_times_cfl_is_caught() {
    let (results, min_density) = run_past_cfl(20.0);
    let last = results.last().unwrap();
    eprintln!("20x CFL: {} steps, last {last:?}", results.len());
    assert!(min_density.iter().all(|&d| d > 0.0), "Ok returned with non-positive densities: {min_density:?}");
    match last {
        Err(SphError::NonFinite { .. }) | Err(SphError::NonPositiveDensity { .. }) => {}
        other => panic!("expected the run to end in an instability error, got {other:?}"),
    }
}

/// At the paper's own dt (0.76 of the CFL limit) the same box runs 300 steps cleanly with a
/// small density error: the blow-up above is the time step's doing. The ±1 cm/s random
/// velocities (Ma ≈ 0.03) make acoustic noise of measured 1.5%; bound 5% (the blow-up
/// gives ~200%).
#[test]
fn paper_time_step_is_stable() {
    let (results, min_density) = run_past_cfl(2e-3 / 2.618e-3);
    assert_eq!(results.len(), 300);
    let worst = results.iter().map(|r| r.as_ref().unwrap().density_error_max).fold(0.0, f64::max);
    assert!(worst < 0.05, "density error {worst:e}");
    assert!(min_density.iter().all(|&d| d > 0.0));
}

/// A blown-up state should be reported as such (style: "detect non-finite or runaway state
/// at fixed checkpoints and stop with a clear error"): `step` should not return `Ok` with
/// negative densities, and the run should end in `NonFinite` (or a dedicated instability
/// error), not in `InvalidParameter { field: "densities" }`, which blames the input.
#[test]
fn blow_up_is_reported_as_an_instability() {
    let (results, min_density) = run_past_cfl(20.0);
    assert!(min_density.iter().all(|&d| d > 0.0), "Ok returned with negative densities: {min_density:?}");
    assert!(
        matches!(results.last().unwrap(), Err(SphError::NonFinite { .. }) | Err(SphError::NonPositiveDensity { .. })),
        "{:?}",
        results.last()
    );
}
