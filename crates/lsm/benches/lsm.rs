//! Spring-force accumulation on the paper's 2500-particle tube (100 rings x 25).
// criterion_group! generates an undocumented `pub fn benches`.
#![allow(missing_docs)]

use criterion::{criterion_group, criterion_main, Criterion};
use peristalsis_core::{ForceTerm, Vector};
use peristalsis_lsm::{SpringNetwork, TubeParameters};

fn spring_forces(c: &mut Criterion) {
    let mut tube = TubeParameters::default().build().unwrap();
    // Off rest, so every bond does the full work (a stress-free lattice is not special-cased).
    for (p, x) in tube.positions.iter_mut().enumerate() {
        x.y += 1e-4 * ((p * 7919) % 13) as f64;
    }
    let net = SpringNetwork::default();
    let mut acc = vec![Vector::<3>::zeros(); tube.len()];
    c.bench_function("tube_2500_spring_accelerations", |b| {
        b.iter(|| {
            acc.iter_mut().for_each(|a| *a = Vector::<3>::zeros());
            net.add_accelerations(std::hint::black_box(&tube), &mut acc);
            std::hint::black_box(&acc);
        })
    });
}

criterion_group!(benches, spring_forces);
criterion_main!(benches);
