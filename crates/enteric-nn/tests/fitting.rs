//! The network learns a known mapping.

use peristalsis_enteric_nn::{Adam, AdamParams, FitOptions, Network, NetworkConfig, NnError};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Class of a sample: the sign of its mean, with a band around zero as a third class
/// (0: mean < −0.1, 1: |mean| ≤ 0.1, 2: mean > 0.1) — the shape of "speed up, keep,
/// slow down" as a function of the mean stretch.
fn label(x: &[f64]) -> usize {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    if mean < -0.1 {
        0
    } else if mean <= 0.1 {
        1
    } else {
        2
    }
}

fn data(n: usize, dim: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<usize>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let xs: Vec<Vec<f64>> = (0..n).map(|_| (0..dim).map(|_| rng.random_range(-1.0..1.0)).collect()).collect();
    let ys = xs.iter().map(|x| label(x)).collect();
    (xs, ys)
}

fn accuracy(net: &Network, xs: &[Vec<f64>], ys: &[usize]) -> f64 {
    let hits = xs
        .iter()
        .zip(ys)
        .filter(|(x, &y)| {
            let p = net.probabilities(x).unwrap();
            let argmax = (0..p.len()).fold(0, |b, k| if p[k] > p[b] { k } else { b });
            argmax == y
        })
        .count();
    hits as f64 / xs.len() as f64
}

fn fit_and_score(config: NetworkConfig, epochs: usize, lr: f64) -> (f64, f64, f64) {
    let dim = config.inputs;
    let (xs, ys) = data(2000, dim, 11);
    let (tx, ty) = data(1000, dim, 12);
    let mut net = Network::new(config, 3).unwrap();
    let mut adam = Adam::new(AdamParams { learning_rate: lr, ..AdamParams::default() }, &net).unwrap();
    let options = FitOptions { epochs, batch_size: 10, shuffle: true };
    let report = net.fit(&mut adam, &xs, &ys, &options, &mut StdRng::seed_from_u64(5)).unwrap();
    let acc = accuracy(&net, &tx, &ty);
    eprintln!("loss {:.4} -> {:.4}, held-out accuracy {acc:.4}", report.epoch_losses[0], report.final_loss());
    (report.epoch_losses[0], report.final_loss(), acc)
}

/// The ENS variant (mean pooling) learns the 3-class sign-of-mean mapping: ≥ 95 % held-out
/// accuracy. The classes are a function of the pooled value alone, so the only errors left
/// are samples within the resolution of the learnt boundaries (a few % at most).
#[test]
fn ens_network_learns_sign_of_mean() {
    let (first, last, acc) = fit_and_score(NetworkConfig::ens(10), 20, 1e-2);
    assert!(last < first, "loss did not fall: {first} -> {last}");
    assert!(acc >= 0.95, "held-out accuracy {acc}");
}

/// The omniscient variant (no pooling) must learn the mean itself from 4 raw inputs:
/// a linear feature the first layer can represent, so ≥ 95 % is reachable too.
#[test]
fn unpooled_network_learns_sign_of_mean() {
    let (first, last, acc) = fit_and_score(NetworkConfig::omniscient(4), 30, 1e-2);
    assert!(last < first, "loss did not fall: {first} -> {last}");
    assert!(acc >= 0.95, "held-out accuracy {acc}");
}

/// Same seeds, same data, same result: training is deterministic to the bit.
#[test]
fn fitting_is_deterministic() {
    let run = || {
        let (xs, ys) = data(50, 5, 1);
        let mut net = Network::new(NetworkConfig::ens(5), 9).unwrap();
        let mut adam = Adam::new(AdamParams::default(), &net).unwrap();
        net.fit(&mut adam, &xs, &ys, &FitOptions { epochs: 3, ..FitOptions::default() }, &mut StdRng::seed_from_u64(2)).unwrap();
        (net.parameters(), adam)
    };
    let (a, adam_a) = run();
    let (b, adam_b) = run();
    assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    assert_eq!(adam_a, adam_b);
    assert_eq!(adam_a.steps(), 15);
}

/// Adam's first step, in Keras's form: m = (1−β₁)g, v = (1−β₂)g², α₁ = α√(1−β₂)/(1−β₁),
/// so the step is `α s|g|/(s|g| + ε̂)` against the sign of g, with s = √(1−β₂). (The
/// textbook placement of ε would give `α|g|/(|g| + ε)`: the test tells the two apart for
/// small gradients.) Tolerance 1e-12 relative: a few roundings of O(1e-3) values.
#[test]
fn adam_first_step_matches_keras_formula() {
    let (xs, ys) = data(10, 3, 4);
    let mut net = Network::new(NetworkConfig::omniscient(3), 4).unwrap();
    let before = net.parameters();
    let x = net.batch_matrix(&xs).unwrap();
    let (_, g) = net.loss_and_gradient(&x, &ys).unwrap();
    let g = g.to_flat();
    let mut adam = Adam::new(AdamParams::default(), &net).unwrap();
    net.fit(&mut adam, &xs, &ys, &FitOptions { epochs: 1, batch_size: 10, shuffle: false }, &mut StdRng::seed_from_u64(0)).unwrap();
    let s = (1.0f64 - 0.999).sqrt();
    for ((b, a), g) in before.iter().zip(net.parameters()).zip(g) {
        let expected = 1e-3 * s * g.abs() / (s * g.abs() + 1e-7) * g.signum();
        assert!(((b - a) - expected).abs() <= 1e-12 * 1e-3, "step {} for gradient {g}, expected {expected}", b - a);
    }
}

/// Bad user input is an error, never a panic.
#[test]
fn bad_input_is_an_error() {
    let mut net = Network::new(NetworkConfig::ens(3), 0).unwrap();
    assert!(matches!(net.probabilities(&[0.0; 2]), Err(NnError::InputLength { expected: 3, found: 2 })));
    assert!(matches!(net.probabilities(&[0.0, f64::NAN, 0.0]), Err(NnError::NonFiniteInput { index: 1, .. })));
    let mut adam = Adam::new(AdamParams::default(), &net).unwrap();
    let mut rng = StdRng::seed_from_u64(0);
    let xs = vec![vec![0.0; 3]];
    assert!(matches!(net.fit(&mut adam, &xs, &[3], &FitOptions::default(), &mut rng), Err(NnError::TargetOutOfRange { class: 3, .. })));
    assert!(matches!(net.fit(&mut adam, &xs, &[0, 1], &FitOptions::default(), &mut rng), Err(NnError::LengthMismatch { .. })));
    let empty: Vec<Vec<f64>> = vec![];
    assert!(matches!(net.fit(&mut adam, &empty, &[], &FitOptions::default(), &mut rng), Err(NnError::EmptyDataset)));
    let bad = NetworkConfig { hidden: vec![100, 0], ..NetworkConfig::ens(3) };
    assert!(matches!(Network::new(bad, 0), Err(NnError::InvalidConfig { field, .. }) if field == "hidden[1]"));
    let bad_adam = AdamParams { beta2: 1.0, ..AdamParams::default() };
    assert!(matches!(Adam::new(bad_adam, &net), Err(NnError::InvalidConfig { field, .. }) if field == "adam.beta2"));
}
