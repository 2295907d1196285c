//! Linear momentum of random periodic clouds under the pair forces.

use crate::common::cases;
use peristalsis_core::{Domain, ForceTerm, Vector};
use peristalsis_sph::kernel::{AnyKernel, Kernel};
use peristalsis_sph::testing::{fluid_particles, kernel_kind, momentum_drift};
use peristalsis_sph::viscosity::{Monaghan, Morris1997, Viscosity};
use peristalsis_sph::{Particles, Solver, Tait};
use proptest::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Support radius of the clouds, m, and the box side in support radii (≥ 2(1 + skin) = 2.2
/// so the periodic minimum image is unique).
const H: f64 = 0.01;
const SIDE: f64 = 3.0;
/// Steps per case.
const STEPS: usize = 100;
/// Relative momentum drift bound (the issue): rounding of ~1e-16 per operation, √N-style
/// accumulation over a few hundred particles and 100 steps gives ≲ 1e-14 (measured ≤ 3e-16,
/// printed by `momentum_conserved_every_combination` with `--nocapture`); 1e-12 leaves a 100× margin while any
/// asymmetric pair term would give O(1e-3) (see `momentum_drift_detects_an_external_push`).
const TOLERANCE: f64 = 1e-12;

static WORST_BITS: AtomicU64 = AtomicU64::new(0);

fn record(drift: f64) {
    WORST_BITS.fetch_max(drift.to_bits(), Ordering::Relaxed);
}

/// `n` particles at a mean spacing of H/2 in a periodic box of side 3H, random velocities of
/// up to 0.05 c₀ per component (so the Monaghan branch sees approaching and receding pairs),
/// c₀ = 1 m/s, dt = a quarter of the CFL limit: over 100 steps particles move ~0.1H, enough
/// to change the neighbour sets, while the random clustering of a uniform cloud does not
/// drive densities negative (at 0.2 c₀ and half the limit it did, with Morris viscosity).
fn run<const D: usize, V: Viscosity>(kind: peristalsis_sph::kernel::KernelKind, viscosity: V, mut particles: Particles<D>) -> f64 {
    let domain = Domain::<D>::new(Vector::<D>::zeros(), Vector::<D>::repeat(SIDE * H), [true; D]).unwrap();
    let kernel = AnyKernel::new(kind, H, D).unwrap();
    let mut solver = Solver::new(kernel, Tait::new(1000.0, 1.0).unwrap(), viscosity, domain).unwrap();
    let dt = 0.25 * solver.time_step_limits(&particles).max_time_step();
    let drift = momentum_drift(&mut solver, &mut particles, dt, STEPS).unwrap();
    record(drift);
    drift
}

fn cloud<const D: usize>(n: usize) -> impl Strategy<Value = Particles<D>> {
    let domain = Domain::<D>::new(Vector::<D>::zeros(), Vector::<D>::repeat(SIDE * H), [true; D]).unwrap();
    let spacing = 0.5 * H;
    let mass = 1000.0 * spacing.powi(D as i32);
    fluid_particles::<D>(n, domain, mass, 1000.0, 0.05)
}

proptest! {
    #![proptest_config(cases(4))]

    /// 3D, Monaghan (LAMMPS) viscosity: 216 particles (mean spacing H/2), 100 steps.
    #[test]
    fn momentum_conserved_3d_monaghan(kind in kernel_kind(), p in cloud::<3>(216)) {
        let drift = run(kind, Monaghan::default(), p);
        prop_assert!(drift <= TOLERANCE, "{:?}: relative drift {:e}", kind, drift);
    }

    /// 3D, Morris viscosity (μ large enough to matter at these speeds: ν = 1e-4 m²/s).
    #[test]
    fn momentum_conserved_3d_morris(kind in kernel_kind(), p in cloud::<3>(216)) {
        let drift = run(kind, Morris1997::new(0.1).unwrap(), p);
        prop_assert!(drift <= TOLERANCE, "{:?}: relative drift {:e}", kind, drift);
    }

    /// 2D, Monaghan: 36 particles in 3H × 3H (mean spacing H/2).
    #[test]
    fn momentum_conserved_2d_monaghan(kind in kernel_kind(), p in cloud::<2>(36)) {
        let drift = run(kind, Monaghan::default(), p);
        prop_assert!(drift <= TOLERANCE, "{:?}: relative drift {:e}", kind, drift);
    }

    /// 2D, Morris.
    #[test]
    fn momentum_conserved_2d_morris(kind in kernel_kind(), p in cloud::<2>(36)) {
        let drift = run(kind, Morris1997::new(0.1).unwrap(), p);
        prop_assert!(drift <= TOLERANCE, "{:?}: relative drift {:e}", kind, drift);
    }
}

/// Every kernel × viscosity × dimension on one deterministic cloud each (proptest's
/// deterministic runner), asserting the bound and printing the worst drift for the record.
#[test]
fn momentum_conserved_every_combination() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut worst = 0.0f64;
    for &kind in crate::common::KINDS {
        let p3 = cloud::<3>(216).new_tree(&mut runner).unwrap().current();
        let p2 = cloud::<2>(36).new_tree(&mut runner).unwrap().current();
        let drifts = [
            run(kind, Monaghan::default(), p3.clone()),
            run(kind, Morris1997::new(0.1).unwrap(), p3),
            run(kind, Monaghan::default(), p2.clone()),
            run(kind, Morris1997::new(0.1).unwrap(), p2),
        ];
        for d in drifts {
            assert!(d <= TOLERANCE, "{kind:?}: {d:e}");
            worst = worst.max(d);
        }
    }
    eprintln!(
        "worst relative momentum drift over 100 steps (16 deterministic runs): {worst:.3e}; over all runs so far: {:.3e}",
        f64::from_bits(WORST_BITS.load(Ordering::Relaxed))
    );
}

/// The drift measure can fail: an external force on particle 0 alone changes the momentum
/// by m·a·t, and `momentum_drift` reports it (≫ 1e-12).
#[test]
fn momentum_drift_detects_an_external_push() {
    struct PushFirst;
    impl ForceTerm<2, Particles<2>> for PushFirst {
        fn name(&self) -> &str {
            "push-first"
        }
        fn add_accelerations(&self, _: &Particles<2>, a: &mut [Vector<2>]) {
            a[0].x += 1e-3;
        }
    }
    let domain = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(SIDE * H), [true; 2]).unwrap();
    let dx = 0.5 * H;
    let mut p = Particles::<2>::new();
    for (k, x) in peristalsis_sph::lattice(domain.lower, domain.upper, dx).into_iter().enumerate() {
        p.push(peristalsis_sph::ParticleKind::Fluid, x, Vector::<2>::new(0.01 * (k % 3) as f64, 0.0), 1000.0 * dx * dx, 1000.0);
    }
    let kernel = AnyKernel::new(peristalsis_sph::kernel::KernelKind::WendlandC2, H, 2).unwrap();
    let mut solver = Solver::new(kernel, Tait::new(1000.0, 1.0).unwrap(), Monaghan::default(), domain).unwrap();
    solver.add_force_term(Box::new(PushFirst));
    let dt = 0.5 * solver.time_step_limits(&p).max_time_step();
    let drift = momentum_drift(&mut solver, &mut p, dt, 10).unwrap();
    assert!(drift > 1e-6, "{drift:e}");
    assert!(kernel.support_radius() == H);
}
