//! Analytic gradients against central finite differences.
//!
//! Tolerance: the central difference `(L(θ+h) − L(θ−h))/2h` with `h = 1e-6` has a
//! truncation error `h²|L'''|/6 ≈ 1e-13` (the loss is smooth away from relu kinks, with
//! third derivatives of order 1 at these scales) and a rounding error
//! `≈ ε_mach |L| / h ≈ 2e-16 · 1 / 1e-6 = 2e-10` absolute. Gradient components are of
//! order 1e-3..1, so a relative error of 1e-5 leaves two orders of margin; a component
//! near zero gets the absolute floor 1e-8 (fifty times the rounding error). The norm-wise
//! relative error `‖g − ĝ‖/(‖g‖ + ‖ĝ‖)` must also be ≤ 1e-5.
//!
//! A relu kink inside `[θ − h, θ + h]` breaks the finite difference, not the gradient: cases
//! where a hidden pre-activation lies within 1e-3 of zero are discarded (a perturbation of
//! 1e-6 moves a pre-activation by at most ~1e-5 at these weight and input sizes).

use peristalsis_enteric_nn::nalgebra::DMatrix;
use peristalsis_enteric_nn::{Activation, Network, NetworkConfig, Pooling};
use proptest::prelude::*;

const H: f64 = 1e-6;

fn check_gradient(net: &Network, x: &DMatrix<f64>, y: &[usize]) -> Result<(), TestCaseError> {
    let trace = net.forward_trace(x).unwrap();
    let hidden = &trace.pre_activations[..trace.pre_activations.len() - 1];
    let margin = hidden.iter().flat_map(|z| z.iter()).fold(f64::INFINITY, |m, z| m.min(z.abs()));
    prop_assume!(net.config().activation != Activation::Relu || margin > 1e-3);

    let (_, grads) = net.loss_and_gradient(x, y).unwrap();
    let analytic = grads.to_flat();
    let theta = net.parameters();
    let mut probe = net.clone();
    let mut numeric = vec![0.0; theta.len()];
    for k in 0..theta.len() {
        let mut t = theta.clone();
        t[k] = theta[k] + H;
        probe.set_parameters(&t).unwrap();
        let plus = probe.loss(x, y).unwrap();
        t[k] = theta[k] - H;
        probe.set_parameters(&t).unwrap();
        let minus = probe.loss(x, y).unwrap();
        numeric[k] = (plus - minus) / (2.0 * H);
    }
    let mut diff2 = 0.0;
    let (mut na, mut nn) = (0.0, 0.0);
    for (k, (a, n)) in analytic.iter().zip(&numeric).enumerate() {
        let err = (a - n).abs();
        prop_assert!(err <= 1e-5 * a.abs().max(n.abs()) + 1e-8, "parameter {k}: analytic {a}, numeric {n}");
        diff2 += err * err;
        na += a * a;
        nn += n * n;
    }
    let rel = diff2.sqrt() / (na.sqrt() + nn.sqrt()).max(1e-300);
    prop_assert!(rel <= 1e-5, "norm-wise relative error {rel}");
    Ok(())
}

fn case() -> impl Strategy<Value = (u64, bool, bool, Vec<f64>, Vec<usize>)> {
    (any::<u64>(), any::<bool>(), any::<bool>(), 1usize..6).prop_flat_map(|(seed, pool, relu, batch)| {
        (
            Just(seed),
            Just(pool),
            Just(relu),
            proptest::collection::vec(-2.0f64..2.0, 4 * batch),
            proptest::collection::vec(0usize..3, batch),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Every parameter's analytic gradient matches central differences, for both poolings
    /// and both hidden activations.
    #[test]
    fn analytic_gradient_matches_finite_differences((seed, pool, relu, xs, ys) in case()) {
        let config = NetworkConfig {
            inputs: 4,
            pooling: if pool { Pooling::Mean } else { Pooling::None },
            hidden: vec![6, 5],
            activation: if relu { Activation::Relu } else { Activation::Tanh },
            outputs: 3,
        };
        let mut net = Network::new(config, seed).unwrap();
        // Non-zero biases, so the bias gradients are exercised away from the initial point.
        let mut theta = net.parameters();
        for (k, t) in theta.iter_mut().enumerate() {
            *t += 0.05 * ((k as f64) * 0.7).sin();
        }
        net.set_parameters(&theta).unwrap();
        let x = DMatrix::from_column_slice(4, ys.len(), &xs);
        check_gradient(&net, &x, &ys)?;
    }
}

/// The full-size ENS network (250 → mean → 100 → 100 → 3): the gradient of a sample of
/// its parameters in every layer matches central differences.
#[test]
fn ens_sized_network_gradient_matches_finite_differences() {
    let net = Network::new(NetworkConfig::ens(250), 7).unwrap();
    let x = DMatrix::from_fn(250, 4, |i, j| 0.5 * ((i * 7 + j * 13) as f64).sin() + 0.3 * j as f64);
    let y = [0, 2, 1, 2];
    let (_, grads) = net.loss_and_gradient(&x, &y).unwrap();
    let analytic = grads.to_flat();
    let theta = net.parameters();
    let mut probe = net.clone();
    for k in (0..theta.len()).step_by(97) {
        let mut t = theta.clone();
        t[k] += H;
        probe.set_parameters(&t).unwrap();
        let plus = probe.loss(&x, &y).unwrap();
        t[k] -= 2.0 * H;
        probe.set_parameters(&t).unwrap();
        let minus = probe.loss(&x, &y).unwrap();
        let numeric = (plus - minus) / (2.0 * H);
        let a = analytic[k];
        assert!((a - numeric).abs() <= 1e-5 * a.abs().max(numeric.abs()) + 1e-8, "parameter {k}: {a} vs {numeric}");
    }
}

/// The loss of a fresh network is close to ln 3 (Glorot weights, zero biases, 3 classes),
/// and probabilities sum to one.
#[test]
fn fresh_network_is_nearly_uniform() {
    let net = Network::new(NetworkConfig::ens(250), 1).unwrap();
    let p = net.probabilities(&[0.01; 250]).unwrap();
    assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    let x = DMatrix::from_element(250, 1, 0.01);
    // Input 0.01 through Glorot weights: logits of order 1e-2, so L = ln 3 ± 0.05.
    assert!((net.loss(&x, &[1]).unwrap() - 3f64.ln()).abs() < 0.05);
}
