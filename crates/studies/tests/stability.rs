//! The stability guard against the predicted time-step limits (docs/model.md §6), on the
//! coarse lumen tube of `peristalsis study stability`.

use peristalsis_coupling::scenes::{tube, Liquid};
use peristalsis_coupling::StepError;
use peristalsis_studies::stability::{predicted_limits, stats_are_finite, step_error_cause, ModelSpec, StabilityConfig};
use proptest::prelude::*;

/// Runs the coarse tube (the study's scene: 12 particles per ring, lumen only, wave 5 cm/s) at
/// `factor` × its predicted binding limit: `settle` steps with the actuator off, then the wave,
/// `steps` in all. Returns the binding limit's name, the number of `Ok` steps, whether every
/// `Ok(StepStats)` had only finite fields, and the error that stopped it.
fn run_to_failure(
    model: &ModelSpec,
    c0: f64,
    k: f64,
    factor: f64,
    settle: u64,
    steps: u64,
) -> (&'static str, u64, bool, Option<StepError>) {
    let cfg = StabilityConfig::full();
    let (binding, limit) = predicted_limits(&cfg.scene(model, c0, k, 1e-4)).unwrap().binding();
    let mut world = tube(&cfg.scene(model, c0, k, factor * limit), Liquid::LumenOnly).unwrap();
    world.actuator.enabled = false;
    let (mut ok, mut finite) = (0, true);
    for n in 0..steps {
        if n == settle {
            world.actuator.enabled = true;
            if let Err(e) = world.initialize() {
                return (binding, ok, finite, Some(e));
            }
        }
        match world.step() {
            Ok(s) => {
                ok += 1;
                finite &= stats_are_finite(&s);
            }
            Err(e) => return (binding, ok, finite, Some(e)),
        }
    }
    (binding, ok, finite, None)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, failure_persistence: None, ..ProptestConfig::default() })]

    /// Inside the limits (dt ≤ 0.5 × the binding limit) 200 steps never trip the guard, for
    /// either viscosity model. c₀ ≥ 0.5 m/s: below it the coarse tube's compressible liquid leaks
    /// through the mesh at any dt (the study's map shows c₀ = 0.005 and 0.05 failing at 0.25x),
    /// which is a resolution failure, not a time-step one.
    #[test]
    fn inside_the_limits_the_guard_never_trips(
        factor in 0.2f64..0.5,
        log_c0 in (0.5f64).log10()..(2.0f64).log10(),
        log_k in (0.1f64).log10()..(50.0f64).log10(),
        physical in any::<bool>(),
        log_mu in (7.85e-3f64).log10()..(7.85e-1f64).log10(),
    ) {
        let model = if physical { ModelSpec::morris(10f64.powf(log_mu)) } else { ModelSpec::lammps() };
        let (c0, k) = (10f64.powf(log_c0), 10f64.powf(log_k));
        let (binding, ok, finite, error) = run_to_failure(&model, c0, k, factor, 50, 200);
        prop_assert!(error.is_none(), "guard tripped at {factor:.2} × the {binding} limit (c0 {c0}, k {k}, {}): {:?}", model.label, error);
        prop_assert_eq!(ok, 200);
        prop_assert!(finite);
    }
}

/// Past the acoustic (CFL) limit the liquid fails, and the guard stops it on a fluid-side cause
/// before any non-finite value reaches a `StepStats`. Factor 4, not 2: the map measured the
/// LAMMPS liquid at c₀ = 2 m/s running 350 steps up to 2x the CFL limit (0.25·ℓ/c₀ carries a
/// safety factor: velocity Verlet on the acoustic modes fails near 2/ω ≈ 3x of it) and failing
/// from 2.83x.
#[test]
fn past_the_cfl_limit_the_guard_trips_on_the_fluid() {
    let (binding, ok, finite, error) = run_to_failure(&ModelSpec::lammps(), 2.0, 0.5, 4.0, 50, 350);
    assert_eq!(binding, "CFL");
    let error = error.expect("4x the CFL limit must trip the guard within 350 steps");
    assert!(
        matches!(step_error_cause(&error), "density" | "leak" | "non-finite-fluid" | "runaway-fluid"),
        "wrong cause after {ok} steps: {error}"
    );
    assert!(finite, "a non-finite StepStats came out before the guard tripped ({error})");
}

/// Past the spring limit (k = 50 N/m binds at c₀ = 0.5 m/s) the wall blows up and the guard
/// names the membrane. Factor 2: the map measured these runs failing from 1.41x (at 1x they
/// run 350 steps), so 2x is past the measured boundary, not only the predicted one.
#[test]
fn past_the_spring_limit_the_guard_names_the_membrane() {
    let (binding, ok, _, error) = run_to_failure(&ModelSpec::lammps(), 0.5, 50.0, 2.0, 50, 350);
    assert_eq!(binding, "spring");
    let error = error.expect("2x the spring limit must trip the guard within 350 steps");
    assert!(matches!(step_error_cause(&error), "runaway-membrane" | "non-finite-membrane"), "after {ok} steps: {error}");
}

/// The guard's promise for the spring blow-up: no non-finite `StepStats` before it trips.
/// Ignored because it fails today: the guard checks the membrane only for non-finite values,
/// so an exploding wall (speeds 1e27 m/s within 20 steps at 4x) runs on until v² overflows and
/// `kinetic_energy = inf` is returned in an `Ok(StepStats)` one step before
/// `StepError::NonFinite { body: "membrane" }` (the stability map lists 23 such points, all
/// spring-bound or c₀ = 0.005 runs). Regression test for the runaway check `GuardParameters::max_speed` added to `World::guard`.
#[test]
fn past_the_spring_limit_no_non_finite_stats_reach_an_output() {
    let (_, ok, finite, error) = run_to_failure(&ModelSpec::lammps(), 0.5, 50.0, 2.0, 50, 350);
    assert!(error.is_some());
    assert!(finite, "a non-finite StepStats came out in the {ok} steps before the guard tripped");
}
