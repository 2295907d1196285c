//! Observables on the tube: strains over wrapping ring spans, tensions, energy, ring lookup.

use peristalsis_lsm::lattice::PAPER_PITCH;
use peristalsis_lsm::{BondKind, LsmError, RingParameters, SpringNetwork, TubeParameters};

/// Ring r scaled radially by (1 + r·1e-3): the span from ring 95 over 10 rings returns rings
/// 95..99 then 0..4, 25 strains each, in ring order, each equal to its ring's scale − 1.
#[test]
fn strains_over_a_wrapping_span() {
    let mut tube = TubeParameters::default().build().unwrap();
    for p in 0..tube.len() {
        let scale = 1.0 + tube.ring_of(p) as f64 * 1e-3;
        let radial = tube.axis.radial_vector(&tube.positions[p]);
        tube.positions[p] += radial * (scale - 1.0);
    }
    let strains = tube.radial_strains(95, 10).unwrap();
    assert_eq!(strains.len(), 250);
    let rings: Vec<usize> = tube.ring_span(95, 10).unwrap().collect();
    assert_eq!(rings, [95, 96, 97, 98, 99, 0, 1, 2, 3, 4]);
    for (idx, e) in strains.iter().enumerate() {
        let ring = rings[idx / 25];
        assert!((e - ring as f64 * 1e-3).abs() < 1e-12, "entry {idx}: {e}");
    }
    let stats = tube.strain_statistics(95, 10).unwrap();
    assert!((stats.max - 0.099).abs() < 1e-12 && stats.min.abs() < 1e-12 && stats.count == 250);
    assert!((stats.mean - (95.0 + 96.0 + 97.0 + 98.0 + 99.0 + 10.0) / 10.0 * 1e-3).abs() < 1e-12);
    let mut buffer = vec![1.0; 3];
    tube.radial_strains_into(95, 10, &mut buffer).unwrap();
    assert_eq!(buffer, strains);
    assert!(matches!(tube.radial_strains(0, 101), Err(LsmError::RingSpan { count: 101, rings: 100 })));
}

/// The strain is measured from the axis given as a parameter: move the axis, the strain moves.
#[test]
fn strain_follows_the_axis_parameter() {
    let tube = TubeParameters { rings: 3, axis: [0.1, -0.2], ..TubeParameters::default() }.build().unwrap();
    assert!(tube.radial_strains(0, 3).unwrap().iter().all(|e| e.abs() < 1e-12));
}

/// A ring scaled by 1 + s: every spring's tension is k·chord·s and the energy Σ ½ k (chord·s)².
#[test]
fn tension_and_energy_of_a_stretched_ring() {
    let params = RingParameters::default();
    let mut ring = params.build().unwrap();
    let s = 0.02;
    for x in &mut ring.positions {
        *x *= 1.0 + s;
    }
    let net = SpringNetwork::default();
    let expected = 0.5 * params.chord() * s;
    for t in net.tensions(&ring) {
        assert!((t - expected).abs() < 1e-12 * expected);
    }
    let stats = net.tension_statistics(&ring, 0, 1).unwrap();
    assert!((stats.mean - expected).abs() < 1e-12 * expected && stats.count == 25);
    let energy = 25.0 * 0.5 * 0.5 * (params.chord() * s).powi(2);
    assert!((net.elastic_energy(&ring) - energy).abs() < 1e-12 * energy);
}

/// Tension statistics attribute each bond to the ring of its first particle.
#[test]
fn tension_statistics_per_ring_span() {
    let mut tube = TubeParameters { rings: 6, ..TubeParameters::default() }.build().unwrap();
    // Stretch only the axial bond 2 -> 3 of ring 2 by moving ring 3 and above axially.
    for p in 0..tube.len() {
        if tube.ring_of(p) >= 3 {
            tube.positions[p][0] += 1e-4;
        }
    }
    let net = SpringNetwork::default();
    let ring2 = net.tension_statistics(&tube, 2, 1).unwrap();
    assert!((ring2.max - 0.5 * 1e-4).abs() < 1e-12, "{ring2:?}");
    let others = net.tension_statistics(&tube, 3, 2).unwrap();
    assert!(others.max.abs() < 1e-12, "{others:?}");
    // The last ring's axial bond wraps to ring 0, which did not move: compressed by 1e-4.
    let ring5 = net.tension_statistics(&tube, 5, 1).unwrap();
    assert!((ring5.min + 0.5 * 1e-4).abs() < 1e-12, "{ring5:?}");
    assert_eq!(tube.bonds.iter().filter(|b| b.kind == BondKind::Axial).count(), 6 * 25);
}

/// Axial positions map to rings, wrapping on the periodic tube.
#[test]
fn ring_at_axial_position_wraps() {
    let tube = TubeParameters::default().build().unwrap();
    assert_eq!(tube.ring_at_axial_position(0.0), 0);
    assert_eq!(tube.ring_at_axial_position(10.2 * PAPER_PITCH), 10);
    assert_eq!(tube.ring_at_axial_position(-PAPER_PITCH), 99);
    assert_eq!(tube.ring_at_axial_position(100.4 * PAPER_PITCH), 0);
    assert_eq!(tube.ring_at_axial_position(-250.0 * PAPER_PITCH), 50);
}

/// The pressure load sums to zero over each ring (momentum is conserved, an off-centre ring
/// is not pushed further off-centre) and is −∇U of its potential (central differences,
/// h = 1e-7 m: truncation ~h²U''' and rounding ~1e-16 U/h, both far below 1e-6 of the force).
#[test]
fn pressure_load_is_balanced_and_conservative() {
    let mut tube = TubeParameters { rings: 4, ..TubeParameters::default() }.build().unwrap();
    crate::common::jiggle(&mut tube, 2e-3, 5);
    for p in 0..tube.len() {
        tube.positions[p].y += 3e-3; // whole tube off the axis
    }
    let load = peristalsis_lsm::UniformPressure::new(2.0).unwrap();
    for ring in 0..4 {
        let sum = (ring * 25..(ring + 1) * 25).map(|p| load.force(&tube, p)).fold(nalgebra::Vector3::zeros(), |a, f| a + f);
        assert!(sum.norm() < 1e-15, "ring {ring}: net load {sum}");
    }
    let h = 1e-7;
    for p in [0, 13, 60] {
        let f = load.force(&tube, p);
        for a in 0..3 {
            let (mut plus, mut minus) = (tube.clone(), tube.clone());
            plus.positions[p][a] += h;
            minus.positions[p][a] -= h;
            let gradient = (load.potential_energy(&plus) - load.potential_energy(&minus)) / (2.0 * h);
            assert!((f[a] + gradient).abs() < 1e-6 * f.norm(), "particle {p} axis {a}: {} vs {}", f[a], -gradient);
        }
    }
}
