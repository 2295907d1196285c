//! A channel wall that means stretch: the transverse anchor's static deflection
//! under a uniform pressure, and a wall that cannot drift.

use peristalsis_core::Vector;
use peristalsis_lsm::{
    ChannelParameters, LsmError, MembraneIntegrator, SpringNetwork, TransverseAnchor, TransverseAnchorParameters, TubeParameters,
    UniformPressure, VelocityVerlet, VerletParameters,
};

/// A uniform pressure p on the paper-sized channel (pitch 2πa/25, depth = pitch) gives the
/// analytic transverse displacement δ = p·pitch·depth/k_t on both walls, within 2% (the
/// issue's tolerance; the run is settled by the integrator's drag, so the residual is the
/// decayed transient, far below 2%). p = 0.5 Pa gives ε = δ/a ≈ 2.5%.
#[test]
fn uniform_pressure_gives_the_analytic_transverse_displacement() {
    let mut channel = ChannelParameters::default().build().unwrap();
    let springs = SpringNetwork::hookean(0.5).unwrap();
    let anchor = TransverseAnchor::new(&TransverseAnchorParameters::default(), &channel, 0.5).unwrap();
    assert!((anchor.stiffness - 4.0 * 0.5 * (std::f64::consts::PI / 25.0).sin().powi(2)).abs() < 1e-15);
    let pressure = UniformPressure::new(0.5).unwrap();
    let expected = anchor.pressure_displacement(&channel, 0.5);
    let params = VerletParameters { damping_rate: 5.0, ..Default::default() };
    let mut verlet = VelocityVerlet::new(params, &channel, &springs).unwrap();
    verlet.run(&mut channel, &springs, &[&anchor, &pressure], 5000).unwrap();
    let mut worst: f64 = 0.0;
    for p in 0..channel.len() {
        // Lower wall (k = 0) moves −y, upper (k = 1) +y.
        let sign = if p % 2 == 0 { -1.0 } else { 1.0 };
        worst = worst.max((sign * anchor.displacement(&channel, p) - expected).abs() / expected);
    }
    println!("channel-stretch: δ expected {expected:.6e} m (ε = {:.4}), worst relative error {worst:.3e}", expected / 0.025);
    assert!(worst < 0.02, "worst relative error {worst}");
    assert!(springs.tensions(&channel).iter().all(|t| t.abs() < 1e-9));
}

/// A wall given a uniform transverse velocity comes back to its rest line (without the anchor
/// it drifts away freely).
#[test]
fn a_wall_cannot_drift() {
    let mut channel = ChannelParameters::default().build().unwrap();
    let springs = SpringNetwork::hookean(0.5).unwrap();
    let anchor = TransverseAnchor::new(&TransverseAnchorParameters::default(), &channel, 0.5).unwrap();
    for v in &mut channel.velocities {
        *v = Vector::<2>::new(0.0, 0.01);
    }
    let mut free = channel.clone();
    let mut verlet = VelocityVerlet::new(VerletParameters::default(), &channel, &springs).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..2500 {
        verlet.advance(&mut channel, &springs, &[&anchor]).unwrap();
        worst = worst.max((0..channel.len()).map(|p| anchor.displacement(&channel, p).abs()).fold(0.0, f64::max));
    }
    // Amplitude v/ω with ω = √(k_t/m): energy is conserved, so the wall oscillates about rest.
    let amplitude = 0.01 / (anchor.stiffness / 2.5e-4).sqrt();
    assert!(worst < 1.01 * amplitude, "max displacement {worst} vs amplitude {amplitude}");
    let mut verlet = VelocityVerlet::new(VerletParameters::default(), &free, &springs).unwrap();
    verlet.run(&mut free, &springs, &[], 2500).unwrap();
    assert!((free.positions[1][1] - 0.025 - 0.05).abs() < 1e-9, "a free wall drifts 5 cm in 5 s");
}

#[test]
fn transverse_anchor_is_for_channels_and_checks_its_stiffness() {
    let tube = TubeParameters { rings: 3, ..Default::default() }.build().unwrap();
    let r = TransverseAnchor::new(&TransverseAnchorParameters::default(), &tube, 0.5);
    assert!(matches!(r, Err(LsmError::Shape { .. })), "{r:?}");
    let channel = ChannelParameters::default().build().unwrap();
    let r = TransverseAnchor::new(&TransverseAnchorParameters { stiffness: Some(-1.0) }, &channel, 0.5);
    assert!(matches!(r, Err(LsmError::Invalid { field: "stiffness", .. })), "{r:?}");
}
