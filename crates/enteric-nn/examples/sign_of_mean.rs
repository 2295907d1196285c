//! Trains the ENS network (N sensors → mean → 100 → 100 → 3) to tell "stretched",
//! "normal" and "relaxed" walls apart from noisy strains, saves it, loads it back, and
//! shows how inflammation changes what it perceives.
//!
//! `cargo run --release -p peristalsis-enteric-nn --example sign_of_mean`

use peristalsis_enteric_nn::{Adam, AdamParams, FitOptions, Inflammation, Network, NetworkConfig};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// 0: mean strain < −2 % (relaxed), 1: within ±2 %, 2: > 2 % (stretched).
fn label(x: &[f64]) -> usize {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    if mean < -0.02 {
        0
    } else if mean <= 0.02 {
        1
    } else {
        2
    }
}

fn data(n: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let xs: Vec<Vec<f64>> = (0..n)
        .map(|_| {
            let centre: f64 = rng.random_range(-0.06..0.06);
            (0..250).map(|_| centre + rng.random_range(-0.01..0.01)).collect()
        })
        .collect();
    let ys = xs.iter().map(|x| label(x)).collect();
    (xs, ys)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (xs, ys) = data(2000, 1);
    let (tx, ty) = data(500, 2);
    let mut net = Network::new(NetworkConfig::ens(250), 3)?;
    // Strains are of order 1e-2: a larger step than Keras's 1e-3 shortens the example.
    let mut adam = Adam::new(AdamParams { learning_rate: 1e-2, ..AdamParams::default() }, &net)?;
    let report = net.fit(&mut adam, &xs, &ys, &FitOptions { epochs: 20, batch_size: 10, shuffle: true }, &mut StdRng::seed_from_u64(4))?;
    let correct = tx
        .iter()
        .zip(&ty)
        .filter(|(x, &y)| {
            let p = net.probabilities(x).unwrap();
            (0..3).fold(0, |b, k| if p[k] > p[b] { k } else { b }) == y
        })
        .count();
    println!(
        "loss {:.4} -> {:.4}, held-out accuracy {:.1} %",
        report.epoch_losses[0],
        report.final_loss(),
        100.0 * correct as f64 / tx.len() as f64
    );

    let path = std::env::temp_dir().join("peristalsis-enteric-nn-example.json");
    net.save(&path)?;
    let back = Network::load(&path)?;
    assert_eq!(back, net);
    println!("saved and reloaded {} parameters from {}", net.num_parameters(), path.display());

    let mut strains = vec![0.015; 250];
    println!("healthy, ε = 1.5 %: p = {:.3?}", net.probabilities(&strains)?);
    Inflammation::new(50.0)?.perceive_all(&mut strains);
    println!("inflamed φ = 50 %, perceived 3 %: p = {:.3?}", net.probabilities(&strains)?);
    Ok(())
}
