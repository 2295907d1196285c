//! Results do not depend on the number of rayon threads (bit for bit).

use peristalsis_sph::scenes::paper_fluid_box;
use peristalsis_sph::{DensityMethod, Particles};

/// Steps the paper's fluid box (12³ = 1728 particles: 4 pair blocks of 512 and 7 of 256,
/// so the parallel chunks really split) 20 times at 0.9 of its CFL limit in a pool of
/// `threads` threads, and returns the final state.
fn run(threads: usize, method: DensityMethod) -> Particles<3> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let (mut p, solver) = paper_fluid_box(1728, 7).unwrap();
        let mut solver = solver.with_density_method(method);
        let dt = 0.9 * solver.time_step_limits(&p).max_time_step();
        for _ in 0..20 {
            solver.step(&mut p, dt).unwrap();
        }
        p
    })
}

fn bits(p: &Particles<3>) -> (Vec<u64>, Vec<u64>, Vec<u64>, Vec<u64>) {
    let v = |xs: &[peristalsis_core::Vector<3>]| xs.iter().flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>()).collect();
    (
        v(&p.positions),
        v(&p.velocities),
        p.densities.iter().map(|d| d.to_bits()).collect(),
        p.pressures.iter().map(|d| d.to_bits()).collect(),
    )
}

fn assert_identical(method: DensityMethod) {
    let one = run(1, method);
    let reference = bits(&one);
    for threads in [2, 3] {
        let other = run(threads, method);
        let b = bits(&other);
        assert!(reference.0 == b.0, "{method:?}: positions differ between 1 and {threads} threads");
        assert!(reference.1 == b.1, "{method:?}: velocities differ between 1 and {threads} threads");
        assert!(reference.2 == b.2, "{method:?}: densities differ between 1 and {threads} threads");
        assert!(reference.3 == b.3, "{method:?}: pressures differ between 1 and {threads} threads");
        assert_eq!(one.images, other.images);
    }
    // Something happened (the test would pass trivially on a frozen state).
    let (p0, _) = paper_fluid_box(1728, 7).unwrap();
    assert!(p0.positions != one.positions && p0.densities != one.densities);
}

/// Continuity density (the default, LAMMPS `sph/taitwater`).
#[test]
fn continuity_is_independent_of_thread_count() {
    assert_identical(DensityMethod::Continuity);
}

/// Summation density (LAMMPS `sph/rhosum`).
#[test]
fn summation_is_independent_of_thread_count() {
    assert_identical(DensityMethod::Summation);
}
