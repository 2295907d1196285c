//! Criterion benchmarks of the SPH crate: kernel evaluation, neighbour-list build, and one 3D
//! step of the paper's liquid (~12,000 particles, Lucy kernel, Monaghan viscosity, continuity
//! density). Numbers go in `docs/performance.md`, never in asserts.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use peristalsis_sph::kernel::{CubicSpline, Kernel, LammpsQuartic, Lucy, WendlandC2};
use peristalsis_sph::neighbour::NeighbourList;
use peristalsis_sph::scenes::paper_fluid_box;
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    let radii: Vec<f64> = (0..1024).map(|k| k as f64 / 1024.0 * 1.1).collect();
    let mut group = c.benchmark_group("kernel_derivative_over_r");
    group.throughput(Throughput::Elements(radii.len() as u64));
    fn run<K: Kernel>(k: &K, radii: &[f64]) -> f64 {
        radii.iter().map(|&r| k.derivative_over_r(r)).sum()
    }
    let lucy = Lucy::new(1.0, 3).unwrap();
    let cubic = CubicSpline::new(1.0, 3).unwrap();
    let wendland = WendlandC2::new(1.0, 3).unwrap();
    let quartic = LammpsQuartic::new(1.0, 3).unwrap();
    group.bench_function("lucy", |b| b.iter(|| run(&lucy, black_box(&radii))));
    group.bench_function("cubic_spline", |b| b.iter(|| run(&cubic, black_box(&radii))));
    group.bench_function("wendland_c2", |b| b.iter(|| run(&wendland, black_box(&radii))));
    group.bench_function("lammps_quartic", |b| b.iter(|| run(&quartic, black_box(&radii))));
    group.finish();
}

fn neighbour_build(c: &mut Criterion) {
    let (particles, solver) = paper_fluid_box(12_000, 1).unwrap();
    let mut group = c.benchmark_group("neighbour_list");
    group.throughput(Throughput::Elements(particles.len() as u64));
    group.bench_function("build_3d_12k", |b| {
        b.iter(|| NeighbourList::build(&solver.domain, black_box(&particles.positions), solver.cutoff()).unwrap())
    });
    group.finish();
}

fn sph_step(c: &mut Criterion) {
    let (mut particles, mut solver) = paper_fluid_box(12_000, 1).unwrap();
    let mut group = c.benchmark_group("sph_step");
    group.throughput(Throughput::Elements(particles.len() as u64));
    group.sample_size(20);
    group.bench_function("3d_12k_continuity_monaghan", |b| b.iter(|| solver.step(&mut particles, 1e-3).unwrap()));
    group.finish();
}

criterion_group!(benches, kernels, neighbour_build, sph_step);
criterion_main!(benches);
