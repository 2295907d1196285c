//! Inflammation perception and the omniscient input.

use peristalsis_enteric_nn::{omniscient_input, Inflammation, NnError};

/// ε' = ε/(1 − φ/100): φ = 50 doubles the stretch, φ = 0 leaves it, and the definition
/// φ = 100 ε_φ/(ε + ε_φ) holds for the implied offset ε_φ = ε' − ε.
#[test]
fn inflammation_scales_perceived_stretch() {
    assert_eq!(Inflammation::HEALTHY.perceive(0.04), 0.04);
    let i = Inflammation::new(50.0).unwrap();
    assert!((i.perceive(0.03) - 0.06).abs() < 1e-15);
    let (eps, phi) = (0.05, 20.0);
    let perceived = Inflammation::new(phi).unwrap().perceive(eps);
    let offset = perceived - eps;
    // Both sides are O(10) computed from O(1e-2) values: 1e-12 covers the rounding.
    assert!((100.0 * offset / (eps + offset) - phi).abs() < 1e-12);
    let mut strains = [0.01, -0.02];
    Inflammation::new(75.0).unwrap().perceive_all(&mut strains);
    assert!((strains[0] - 0.04).abs() < 1e-15 && (strains[1] + 0.08).abs() < 1e-15);
}

/// φ outside [0, 100) is an error naming the degree.
#[test]
fn inflammation_degree_out_of_range_is_an_error() {
    for bad in [-1.0, 100.0, 150.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(Inflammation::new(bad), Err(NnError::InvalidInflammation { .. })), "{bad}");
    }
    assert!(serde_json::from_str::<Inflammation>(r#"{"degree_percent": 100.0}"#).is_err());
    let ok: Inflammation = serde_json::from_str(r#"{"degree_percent": 30.0}"#).unwrap();
    assert_eq!(ok.degree_percent(), 30.0);
}

/// The omniscient input wraps by the minimum image on the periodic tube.
#[test]
fn omniscient_input_is_minimum_image() {
    let l = 0.6283;
    let dl = 0.063;
    let v = omniscient_input(0.10, 0.05, l, dl).unwrap();
    assert!((v[0] - 0.05 / dl).abs() < 1e-12);
    // Content just past the seam, wave just before it: 0.02 m ahead, not −0.6 m.
    let v = omniscient_input(0.01, l - 0.01, l, dl).unwrap();
    assert!((v[0] - 0.02 / dl).abs() < 1e-9);
    let v = omniscient_input(l - 0.01, 0.01, l, dl).unwrap();
    assert!((v[0] + 0.02 / dl).abs() < 1e-9);
    assert!(omniscient_input(0.0, 0.0, 0.0, dl).is_err());
    assert!(omniscient_input(f64::NAN, 0.0, l, dl).is_err());
}

/// A mean-pooled network moved to another sensor count computes the same probabilities for
/// inputs of the same mean (20 channel sensors → 250 paper-scene sensors), to round-off: the
/// mean of 250 values differs from that of 20 by the summation's rounding only (tolerance
/// 1e-12, some 10⁴ ulps of a probability near 1). An unpooled network cannot be moved.
#[test]
fn mean_pooled_network_changes_sensor_count() {
    use peristalsis_enteric_nn::{InputNormalisation, Network, NetworkConfig};
    let net = Network::new(NetworkConfig::ens(20), 7).unwrap().with_normalisation(InputNormalisation::scaled(vec![0.05])).unwrap();
    let moved = net.with_sensor_count(250).unwrap();
    assert_eq!(moved.config().inputs, 250);
    for mean in [-0.3, -0.02, 0.0, 0.04, 0.2] {
        // The 20 values spread around the mean, the 250 all equal to it.
        let few: Vec<f64> = (0..20).map(|k| mean + 0.01 * (k as f64 - 9.5)).collect();
        let a = net.probabilities(&few).unwrap();
        let b = moved.probabilities(&vec![mean; 250]).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-12, "mean {mean}: {a:?} vs {b:?}");
        }
        assert!(moved.probabilities(&few).is_err(), "the moved network wants 250 inputs");
    }
    let unpooled = Network::new(NetworkConfig::omniscient(2), 7).unwrap();
    let err = unpooled.with_sensor_count(250).unwrap_err().to_string();
    assert!(err.contains("only a mean-pooled network"), "{err}");
    assert!(net.with_sensor_count(0).is_err(), "zero sensors are rejected");
}
