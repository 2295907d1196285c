//! Steps the paper's 12k-particle liquid box and prints what the instruction counts of the
//! pair pass and the neighbour build are divided by (callgrind: docs/performance.md).
//!
//! `cargo run --release -p peristalsis-sph --example pair_pass -- [steps]`
fn main() {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(20);
    let (mut p, mut s) = peristalsis_sph::scenes::paper_fluid_box(12_000, 1).expect("the paper's box builds");
    let dt = s.time_step_limits(&p).max_time_step();
    let t = std::time::Instant::now();
    let mut slots = 0usize;
    let mut pairs = 0usize;
    for _ in 0..steps {
        s.step(&mut p, dt).expect("the box steps");
        slots += s.neighbour_list().pair_slots();
        pairs += s.neighbour_list().pair_count();
    }
    println!(
        "{} particles, {steps} steps, {} builds, {:.0} listed pairs and {:.0} padded slots per step: {:.2} ms per step",
        p.len(),
        s.neighbour_rebuilds(),
        pairs as f64 / steps as f64,
        slots as f64 / steps as f64,
        t.elapsed().as_secs_f64() * 1e3 / steps as f64
    );
}
