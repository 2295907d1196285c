//! Where explicit stepping fails: the stability limit, explicit divergence reported as an
//! error, and the implicit step staying bounded at the same time step.

use peristalsis_core::ForceTerm;
use peristalsis_lsm::validation::{breathing_angular_frequency, ring_laplace_radius};
use peristalsis_lsm::{
    explicit_time_step_limit, BackwardEuler, ImplicitParameters, LinearSolver, LsmError, Membrane, MembraneIntegrator, RingParameters,
    SpringNetwork, StepError, TubeParameters, UniformPressure, VelocityVerlet, VerletParameters,
};

use crate::common::{jiggle, total_energy};

/// Model-spec 6 for the paper tube: z = 4, k = 0.5 N/m, m = 2.5e-4 kg → 2/√8000 s.
#[test]
fn spec_limit_for_the_paper_tube() {
    let dt = explicit_time_step_limit(0.5, 2.5e-4, 4);
    assert!((dt - 2.0 / 8000f64.sqrt()).abs() < 1e-15);
    assert!(dt > 10.0 * 2e-3, "the paper's dt has a 11x margin: {dt}");
}

/// The network's conservative limit: exact for a ring (ω_max² = 4k/m, the zigzag mode) and
/// √2 below the spec estimate for the tube (Gershgorin counts 2·z·k/m).
#[test]
fn network_limit_matches_gershgorin() {
    let net = SpringNetwork::default();
    let ring = RingParameters::default().build().unwrap();
    let expected = 2.0 / (4.0f64 * 0.5 / 2.5e-4).sqrt();
    assert!((net.explicit_time_step_limit(&ring) - expected).abs() < 1e-12 * expected);
    let tube = TubeParameters { rings: 5, ..TubeParameters::default() }.build().unwrap();
    let spec = explicit_time_step_limit(0.5, 2.5e-4, 4);
    assert!((net.explicit_time_step_limit(&tube) - spec / 2f64.sqrt()).abs() < 1e-12 * spec);
}

/// The explicit integrator refuses a time step past the limit, naming the field.
#[test]
fn explicit_refuses_time_step_past_limit() {
    let ring = RingParameters::default().build().unwrap();
    let net = SpringNetwork::default();
    let r = VelocityVerlet::new(VerletParameters { time_step: 0.05, ..VerletParameters::default() }, &ring, &net);
    assert!(matches!(r, Err(LsmError::TimeStepAboveLimit { field: "time_step", .. })), "{r:?}");
}

/// Just below the limit (0.95x) an even ring (whose zigzag mode sits exactly at the bound)
/// stays bounded for 10⁴ steps; 1.2x past it diverges. This pins the limit from both sides.
#[test]
fn explicit_limit_is_sharp_for_a_ring() {
    let params = RingParameters { particles: 24, ..RingParameters::default() };
    let net = SpringNetwork::default();
    let limit = net.explicit_time_step_limit(&params.build().unwrap());
    for (factor, stable) in [(0.95, true), (1.2, false)] {
        let mut ring = params.build().unwrap();
        jiggle(&mut ring, 1e-4, 3);
        let verlet_params = VerletParameters { time_step: factor * limit, enforce_stability_limit: false, ..VerletParameters::default() };
        let mut verlet = VelocityVerlet::new(verlet_params, &ring, &net).unwrap();
        let r = verlet.run(&mut ring, &net, &[], 10_000);
        assert_eq!(r.is_ok(), stable, "dt = {factor} x limit: {r:?}");
    }
}

/// At 3x the limit explicit Verlet diverges and says so (a `StepError::Runaway` naming the
/// step and particle, never NaN); backward Euler at the same dt stays bounded and dissipates.
#[test]
fn explicit_diverges_where_implicit_stays_bounded() {
    let params = TubeParameters { rings: 10, ..TubeParameters::default() };
    let net = SpringNetwork::default();
    let mut start = params.build().unwrap();
    jiggle(&mut start, 0.01 * params.radius, 11);
    let dt = 3.0 * net.explicit_time_step_limit(&start);

    let mut explicit = start.clone();
    let mut verlet = VelocityVerlet::new(
        VerletParameters { time_step: dt, enforce_stability_limit: false, ..VerletParameters::default() },
        &explicit,
        &net,
    )
    .unwrap();
    let err = verlet.run(&mut explicit, &net, &[], 2000).unwrap_err();
    eprintln!("explicit at dt = {dt:.4e} s: {err}");
    match err {
        StepError::Runaway { step, particle, stretch, .. } => {
            assert!(step > 0 && step < 2000 && particle < start.len() && stretch.is_finite() && stretch > 10.0);
        }
        other => panic!("expected a runaway error, got {other:?}"),
    }
    assert!(explicit.positions.iter().all(|x| x.iter().all(|c| c.is_finite())), "the failure is reported before NaN appears");

    for solver in [LinearSolver::Cholesky, LinearSolver::Lu] {
        let mut implicit = start.clone();
        let e0 = total_energy(&net, &implicit);
        let mut euler =
            BackwardEuler::new(ImplicitParameters { time_step: dt, solver, newton_iterations: 2, ..ImplicitParameters::default() })
                .unwrap();
        euler.run(&mut implicit, &net, &[], 500).unwrap();
        let e1 = total_energy(&net, &implicit);
        let worst = implicit.bonds.iter().map(|b| implicit.separation(b.i, b.j).norm() / b.rest_length).fold(0.0, f64::max);
        eprintln!("implicit ({solver:?}) at dt = {dt:.4e} s: energy {e0:.3e} -> {e1:.3e} J, max stretch {worst:.4}");
        assert!(e1 <= e0, "backward Euler must not gain energy: {e0} -> {e1}");
        assert!(worst < 1.1, "bonds stay near rest: {worst}");
    }
}

/// With Newton iterations backward Euler converges to the true static equilibrium at a time
/// step 5x past the explicit limit: the ring reaches the Laplace radius (strain within 1e-4,
/// as the explicit test) in few steps.
#[test]
fn implicit_newton_settles_at_laplace_radius_with_large_steps() {
    let params = RingParameters::default();
    let mut ring = params.build().unwrap();
    let net = SpringNetwork::default();
    let pressure = 1.0;
    let analytic = ring_laplace_radius(0.5, params.chord(), params.particles, pressure, params.depth).unwrap();
    let dt = 5.0 * net.explicit_time_step_limit(&ring);
    let omega = breathing_angular_frequency(0.5, params.particle_mass, params.particles);
    let load = UniformPressure::new(pressure).unwrap();
    let external: [&dyn ForceTerm<2, Membrane<2>>; 1] = [&load];
    let mut euler = BackwardEuler::new(ImplicitParameters {
        time_step: dt,
        damping_rate: omega,
        newton_iterations: 20,
        ..ImplicitParameters::default()
    })
    .unwrap();
    let mut last = None;
    for _ in 0..200 {
        last = Some(euler.step(&mut ring, &net, &external).unwrap());
    }
    let strain = |r: f64| (r - params.radius) / params.radius;
    let error = ((strain(ring.mean_radius()) - strain(analytic)) / strain(analytic)).abs();
    eprintln!(
        "implicit Laplace at dt = {dt:.3e} s: radius {:.8} vs {analytic:.8}, strain error {error:.2e}, last step {last:?}",
        ring.mean_radius()
    );
    assert!(error < 1e-4, "strain error {error}");
}
