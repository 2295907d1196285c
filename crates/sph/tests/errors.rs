//! Invalid inputs are errors, not panics.

use peristalsis_core::{Domain, DomainError, Vector};
use peristalsis_sph::kernel::{AnyKernel, CubicSpline, Kernel, LammpsQuartic, Lucy, WendlandC2};
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Morris1997, Viscosity};
use peristalsis_sph::{ParticleKind, Particles, Solver, SphError, Tait};

fn field<T: std::fmt::Debug>(r: Result<T, SphError>) -> &'static str {
    match r {
        Err(SphError::InvalidParameter { field, .. }) => field,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Zero, negative and non-finite support radii, and dimensions other than 2 and 3, for every
/// kernel constructor.
#[test]
fn kernel_parameters_are_checked() {
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY, -0.0] {
        assert_eq!(field(Lucy::new(h, 3)), "support_radius");
        assert_eq!(field(CubicSpline::new(h, 3)), "support_radius");
        assert_eq!(field(WendlandC2::new(h, 2)), "support_radius");
        assert_eq!(field(LammpsQuartic::new(h, 2)), "support_radius");
        for &kind in crate::common::KINDS {
            assert_eq!(field(AnyKernel::new(kind, h, 2)), "support_radius");
        }
    }
    for d in [0, 1, 4, 100] {
        assert_eq!(field(Lucy::new(0.1, d)), "dimension");
        assert_eq!(field(CubicSpline::new(0.1, d)), "dimension");
        assert_eq!(field(WendlandC2::new(0.1, d)), "dimension");
        assert_eq!(field(LammpsQuartic::new(0.1, d)), "dimension");
    }
    let msg = Lucy::new(0.1, 4).unwrap_err().to_string();
    assert!(msg.contains("dimension") && msg.contains('4'), "{msg}");
}

fn box2() -> Domain<2> {
    Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, true]).unwrap()
}

fn few_particles() -> Particles<2> {
    let mut p = Particles::<2>::new();
    for k in 0..10 {
        p.push(ParticleKind::Fluid, Vector::<2>::new(0.05 * k as f64 + 0.01, 0.5), Vector::<2>::new(0.01, 0.0), 0.01, 1000.0);
    }
    p
}

fn solver2() -> Solver<2, Lucy, Monaghan> {
    Solver::new(Lucy::new(0.1, 2).unwrap(), Tait::default(), Monaghan::default(), box2()).unwrap()
}

/// A kernel built for the other dimension is refused by the solver, naming
/// `kernel.dimension`; a 4D solver is refused by the dimension check.
#[test]
fn solver_checks_dimensions() {
    assert_eq!(
        field(Solver::new(Lucy::new(0.1, 3).unwrap(), Tait::default(), Monaghan::default(), box2()).map(|_| ())),
        "kernel.dimension"
    );
    let box3 = Domain::<3>::new(Vector::<3>::zeros(), Vector::<3>::repeat(1.0), [false; 3]).unwrap();
    assert_eq!(
        field(Solver::new(WendlandC2::new(0.1, 2).unwrap(), Tait::default(), Morris1997::default(), box3).map(|_| ())),
        "kernel.dimension"
    );
    // Domain::new refuses 4D; a hand-built 4D box is refused by Solver::new.
    assert_eq!(Domain::<4>::new(Vector::<4>::zeros(), Vector::<4>::repeat(1.0), [false; 4]), Err(DomainError::UnsupportedDimension(4)));
    let box4 = Domain::<4> { lower: Vector::<4>::zeros(), upper: Vector::<4>::repeat(1.0), periodic: [false; 4] };
    #[derive(Clone, Copy)]
    struct FourD;
    impl Kernel for FourD {
        fn support_radius(&self) -> f64 {
            0.1
        }
        fn dimension(&self) -> usize {
            4
        }
        fn value(&self, _: f64) -> f64 {
            0.0
        }
        fn derivative(&self, _: f64) -> f64 {
            0.0
        }
        fn derivative_over_r(&self, _: f64) -> f64 {
            0.0
        }
    }
    match Solver::new(FourD, Tait::default(), Monaghan::default(), box4) {
        Err(SphError::Domain(DomainError::UnsupportedDimension(4))) => {}
        other => panic!("{:?}", other.map(|_| ())),
    }
}

/// Zero, negative and non-finite time steps.
#[test]
fn time_step_must_be_positive_and_finite() {
    let mut s = solver2();
    let mut p = few_particles();
    for dt in [0.0, -1e-4, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(field(s.step(&mut p, dt)), "time_step", "dt = {dt}");
    }
    // Nothing moved.
    assert_eq!(p, few_particles());
    assert!(s.step(&mut p, 1e-4).is_ok());
}

/// Each particle array one entry short is a `LengthMismatch` naming it.
#[test]
fn particle_arrays_of_different_lengths() {
    type Cut = fn(&mut Particles<2>);
    let cases: [(&str, Cut); 6] = [
        ("velocities", |p| {
            p.velocities.pop();
        }),
        ("densities", |p| {
            p.densities.pop();
        }),
        ("masses", |p| {
            p.masses.pop();
        }),
        ("pressures", |p| {
            p.pressures.pop();
        }),
        ("kinds", |p| {
            p.kinds.pop();
        }),
        ("images", |p| {
            p.images.pop();
        }),
    ];
    for (name, cut) in cases {
        let mut p = few_particles();
        cut(&mut p);
        let expected = SphError::LengthMismatch { field: name, found: 9, expected: 10 };
        assert_eq!(p.validate(), Err(expected.clone()));
        let mut s = solver2();
        assert_eq!(s.step(&mut p, 1e-4).unwrap_err(), expected);
        assert_eq!(s.compute_forces(&mut p).unwrap_err(), expected);
    }
    // An extra position (the reference array) too.
    let mut p = few_particles();
    p.positions.push(Vector::<2>::zeros());
    assert_eq!(p.validate(), Err(SphError::LengthMismatch { field: "velocities", found: 10, expected: 11 }));
}

/// Non-positive masses and densities name the array and the particle.
#[test]
fn masses_and_densities_must_be_positive() {
    let mut p = few_particles();
    p.masses[3] = 0.0;
    assert_eq!(field(solver2().step(&mut p, 1e-4)), "masses");
    let mut p = few_particles();
    p.densities[7] = -1000.0;
    match solver2().step(&mut p, 1e-4) {
        Err(SphError::InvalidParameter { field: "densities", reason, .. }) => assert!(reason.contains("particle 7"), "{reason}"),
        other => panic!("{other:?}"),
    }
}

/// Viscosity and solver parameters out of range.
#[test]
fn model_parameters_are_checked() {
    for a in [-0.1, 10.1, f64::NAN, f64::INFINITY] {
        assert_eq!(field(Monaghan::new(a)), "alpha");
    }
    for mu in [-1e-3, 1e3 + 1.0, f64::NAN] {
        assert_eq!(field(Morris1997::new(mu)), "dynamic_viscosity");
        let any = AnyViscosity::Morris1997(Morris1997 { dynamic_viscosity: mu, regularisation: 0.0 });
        assert_eq!(field(any.validate()), "dynamic_viscosity");
    }
    for eta in [-0.1, 1.1, f64::NAN] {
        assert_eq!(field(Morris1997 { regularisation: eta, ..Morris1997::default() }.validate()), "regularisation");
    }
    assert_eq!(field(AnyViscosity::Monaghan(Monaghan { alpha: -1.0 }).validate()), "alpha");
    assert!(AnyViscosity::Monaghan(Monaghan::default()).validate().is_ok());
    for skin in [-0.1, 1.5, f64::NAN] {
        assert_eq!(field(solver2().with_skin(skin).map(|_| ())), "skin");
    }
    let bad = Tait { gamma: 0.0, ..Tait::default() };
    assert_eq!(field(Solver::new(Lucy::new(0.1, 2).unwrap(), bad, Monaghan::default(), box2()).map(|_| ())), "gamma");
    // A periodic box shorter than two cutoffs (0.2·1.1·2 = 0.44 > 0.4).
    let small = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::new(0.4, 1.0), [true, false]).unwrap();
    match Solver::new(Lucy::new(0.2, 2).unwrap(), Tait::default(), Monaghan::default(), small) {
        Err(SphError::PeriodicAxisTooShort { axis: 0, .. }) => {}
        other => panic!("{:?}", other.map(|_| ())),
    }
}

/// A skin set after construction that makes the cutoff exceed half a periodic axis is
/// caught at the first step (`PeriodicAxisTooShort`), not by a panic or a wrong answer.
#[test]
fn skin_too_large_for_the_box_is_an_error() {
    // Box 1.0, H = 0.4: 2·1.1H = 0.88 passes `new`; skin 0.5 gives 2·1.5H = 1.2 > 1.
    let s = Solver::new(Lucy::new(0.4, 2).unwrap(), Tait::default(), Monaghan::default(), box2()).unwrap();
    let mut s = s.with_skin(0.5).unwrap();
    let mut p = few_particles();
    assert!(matches!(s.step(&mut p, 1e-4), Err(SphError::PeriodicAxisTooShort { .. })));
}

/// No particles at all is a valid (empty) state.
#[test]
fn empty_particle_set_steps() {
    let mut s = solver2();
    let mut p = Particles::<2>::new();
    let stats = s.step(&mut p, 1e-4).unwrap();
    assert_eq!(stats.step, 1);
    assert_eq!(stats.max_speed, 0.0);
}

/// A NaN in the input is an error, not a panic or a silently corrupted state.
#[test]
fn nan_input_is_an_error() {
    let mut s = solver2();
    let mut p = few_particles();
    p.velocities[4].x = f64::NAN;
    assert!(s.step(&mut p, 1e-4).is_err());
}

/// The error for a NaN input velocity should name it: `NonFinite { particle: 4, quantity:
/// "velocity" }` (or an `InvalidParameter` on `velocities`). Today `Particles::validate`
/// does not look at velocities; the NaN spreads into the neighbours' density rates, and the
/// mid-step validate reports `InvalidParameter { field: "densities", value: NaN }` for
/// particle 2, a different particle and a different quantity.
#[test]
fn nan_input_velocity_is_reported_as_such() {
    let mut s = solver2();
    let mut p = few_particles();
    p.velocities[4].x = f64::NAN;
    match s.step(&mut p, 1e-4) {
        Err(SphError::NonFinite { particle: 4, quantity: "velocity", .. }) => {}
        Err(SphError::InvalidParameter { field: "velocities", .. }) => {}
        other => panic!("{other:?}"),
    }
}

/// An infinite input position along a periodic axis must be an error. It is not checked:
/// `Particles::validate` accepts it, the particle finds no neighbours (so its acceleration
/// stays finite), and the drift's `Domain::wrap` then loops forever
/// (`while x >= upper { x -= L }` with x = ∞). Run in a thread with a 10 s deadline.
/// (An infinite *velocity* happens to end in an error: the viscosity turns it into NaN.)
#[test]
fn infinite_input_is_an_error_not_a_hang() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut s = solver2();
        let mut p = few_particles();
        p.positions[2].x = f64::INFINITY;
        let _ = tx.send(s.step(&mut p, 1e-4).map(|_| ()));
    });
    match rx.recv_timeout(std::time::Duration::from_secs(10)) {
        Ok(r) => assert!(r.is_err(), "infinite position accepted"),
        Err(_) => panic!("Solver::step did not return within 10 s (infinite loop in Domain::wrap)"),
    }
}

/// An infinite input velocity ends in an error (not a hang, not a panic).
#[test]
fn infinite_velocity_is_an_error() {
    let mut s = solver2();
    let mut p = few_particles();
    p.velocities[2].x = f64::INFINITY;
    assert!(s.step(&mut p, 1e-4).is_err());
}
