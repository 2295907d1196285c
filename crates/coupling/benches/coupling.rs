//! Criterion benchmark: one coupled step of the paper's scene (2500 membrane + 12,100 liquid
//! particles), beside the bare SPH step of the same liquid. Numbers go in
//! `docs/performance.md`.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};

fn paper_step(c: &mut Criterion) {
    let mut world = tube(&SceneParameters::default(), Liquid::Bath).unwrap();
    world.actuator.wave_speed = 0.05;
    let mut group = c.benchmark_group("paper_scene");
    group.sample_size(20);
    group.throughput(Throughput::Elements(world.particle_count() as u64));
    group.bench_function("coupled_step", |b| b.iter(|| world.step().unwrap()));
    let mut bare = tube(&SceneParameters::default(), Liquid::Bath).unwrap();
    let dt = bare.params.time_step;
    group.throughput(Throughput::Elements(bare.fluid.len() as u64));
    group.bench_function("bare_sph_step_same_liquid", |b| b.iter(|| bare.sph.step(&mut bare.fluid, dt).unwrap()));
    group.finish();
}

criterion_group!(benches, paper_step);
criterion_main!(benches);
