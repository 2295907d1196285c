//! The world's one clock, its registered terms across sealing, and sealing as a build option.

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_coupling::scenes::{tube, tube_builder, Liquid, SceneParameters};
use peristalsis_coupling::sealed::{seal, SealOptions};
use peristalsis_coupling::{Simulation, World};
use peristalsis_lsm::Membrane;
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// A coarse tube (12 per ring), quick to build and step.
fn coarse() -> SceneParameters {
    SceneParameters { particles_per_ring: 12, ..SceneParameters::default() }
}

/// Every reader of time and steps reads the world's clock: the world, the membrane, the SPH
/// solver, the observables, the object-safe view and its snapshot, after settling (which
/// restarts the clock) and after N steps. The clock sums dt once per step, so all agree to
/// the bit.
#[test]
fn every_reader_of_time_agrees_after_n_steps() {
    let mut world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    world.settle(0.01).unwrap();
    check(&mut world, 0);
    assert_eq!(world.time(), 0.0);
    for _ in 0..7 {
        world.step().unwrap();
    }
    check(&mut world, 7);
    assert!(world.time() > 0.0);
}

/// Asserts that every reader of the clock reads `steps` steps and the world's time.
fn check<K: Kernel, V: Viscosity>(world: &mut World<3, K, V>, steps: u64) {
    let (t, n) = (world.time(), world.steps());
    assert_eq!(n, steps);
    assert_eq!((world.membrane.time, world.membrane.steps), (t, n), "membrane clock");
    assert_eq!((world.sph.time(), world.sph.steps()), (t, n), "SPH solver clock");
    assert_eq!((world.clock().time, world.clock().steps), (t, n));
    let stats = world.observe();
    assert_eq!((stats.time, stats.step), (t, n), "observables");
    let sim: &dyn Simulation = &*world;
    assert_eq!(sim.time(), t);
    assert_eq!(sim.snapshot().time, t);
}

/// A wall term that counts its evaluations.
struct Counted {
    calls: Arc<AtomicUsize>,
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for Counted {
    fn name(&self) -> &str {
        "counted"
    }
    fn add_accelerations(&self, _m: &Membrane<D>, _acc: &mut [Vector<D>]) {
        self.calls.fetch_add(1, Ordering::Relaxed);
    }
}

/// A term registered before sealing is still applied after: the sealed world evaluates it
/// once per force evaluation (the first step's initial evaluation and the step's own: 2),
/// and its stiffness is in the sealed world's limits.
#[test]
fn a_term_added_before_sealing_is_applied_after() {
    let mut world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    let calls = Arc::new(AtomicUsize::new(0));
    world.add_wall_term(Box::new(Counted { calls: calls.clone() }));
    let options = SealOptions { occlusion_fraction: Some(0.6), ..SealOptions::default() };
    let (mut sealed, _) = seal(world, &options).unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 0);
    sealed.step().unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 2);
    assert!(sealed.term_stiffnesses().iter().any(|t| t.name == "counted"));
}

/// A tube built sealed ([`peristalsis_coupling::WorldBuilder::sealed`]) is the tube built
/// plain and then sealed ([`seal`]): the same liquid removed, the same luminal set, time step
/// and occlusion, and 5 steps later the same state bit for bit (one path, the same
/// floating-point operations in the same order, so no tolerance).
#[test]
fn a_world_built_sealed_is_the_world_sealed_after_its_build() {
    let options = SealOptions { occlusion_fraction: Some(0.6), ..SealOptions::default() };
    let (mut built, removed) = tube_builder(&coarse(), Liquid::LumenOnly).unwrap().sealed(options.clone()).build_counted().unwrap();
    let (mut sealed, removed_after) = seal(tube(&coarse(), Liquid::LumenOnly).unwrap(), &options).unwrap();
    assert!(removed > 0, "the coarse tube has liquid within the wall force's range");
    assert_eq!(removed, removed_after);
    assert_eq!(built.fluid.positions, sealed.fluid.positions);
    assert_eq!(built.luminal_count(), sealed.luminal_count());
    assert_eq!(built.params.time_step, sealed.params.time_step);
    assert_eq!(built.actuator.occlusion_fraction, sealed.actuator.occlusion_fraction);
    assert!(built.sealed_contact().is_some() && sealed.sealed_contact().is_some());
    for _ in 0..5 {
        built.step().unwrap();
        sealed.step().unwrap();
    }
    assert_eq!(built.fluid.positions, sealed.fluid.positions);
    assert_eq!(built.membrane.positions, sealed.membrane.positions);
}
