//! Times the neighbour-list build of the paper's 12k-particle liquid box.
//!
//! `cargo run --release -p peristalsis-sph --example neighbour_timing`
use peristalsis_sph::neighbour::NeighbourList;
fn main() {
    let (p, s) = peristalsis_sph::scenes::paper_fluid_box(12_000, 1).unwrap();
    let t = std::time::Instant::now();
    let n = 20;
    let mut pairs = 0;
    for _ in 0..n {
        pairs = NeighbourList::build(&s.domain, &p.positions, s.cutoff()).unwrap().pair_count();
    }
    println!("{} particles, {pairs} pairs: {:.2} ms per build", p.len(), t.elapsed().as_secs_f64() * 1e3 / n as f64);
}
