//! Lattice construction: counts, rest lengths, the periodic bond, channel walls, bad input.

use peristalsis_core::Vector;
use peristalsis_lsm::lattice::PAPER_PITCH;
use peristalsis_lsm::{BondKind, ChannelParameters, LsmError, RingParameters, SpringNetwork, TubeParameters, UniformPressure};

use crate::common::forces;

/// The paper tube: 2500 particles, 2 bonds per particle (one axial, one circumferential owned
/// by each), shear adds 2 more, bending 2 triples per particle.
#[test]
fn paper_tube_counts() {
    let tube = TubeParameters::default().build().unwrap();
    assert_eq!(tube.len(), 2500);
    assert_eq!(tube.bonds.len(), 5000);
    assert!(tube.coordination().iter().all(|&z| z == 4));
    let full = TubeParameters { shear_springs: true, bending: true, ..TubeParameters::default() }.build().unwrap();
    assert_eq!(full.bonds.len(), 10_000);
    assert_eq!(full.bonds.iter().filter(|b| b.kind == BondKind::Shear).count(), 5000);
    assert_eq!(full.angles.len(), 5000);
    let open = TubeParameters { periodic: false, ..TubeParameters::default() }.build().unwrap();
    assert_eq!(open.bonds.len(), 5000 - 25);
}

/// Rest lengths are the lattice distances: the pitch axially, the chord 2R sin(π/25) around,
/// and the bond from the last ring to the first is one pitch (minimum image), not 99.
#[test]
fn rest_lengths_and_the_periodic_bond() {
    let tube = TubeParameters::default().build().unwrap();
    let chord = 2.0 * 0.025 * (std::f64::consts::PI / 25.0).sin();
    for b in &tube.bonds {
        let expected = if b.kind == BondKind::Axial { PAPER_PITCH } else { chord };
        assert!((b.rest_length - expected).abs() < 1e-12, "{b:?}");
    }
    let wrap = tube.bonds.iter().find(|b| b.kind == BondKind::Axial && tube.ring_of(b.i) == 99).unwrap();
    assert_eq!(tube.ring_of(wrap.j), 0);
    assert!((tube.separation(wrap.i, wrap.j)[0] - PAPER_PITCH).abs() < 1e-12);
    // Given rest lengths pre-stress the lattice: a shorter circumferential rest length pulls
    // every particle toward the axis.
    let tight = TubeParameters { rings: 4, circumferential_rest_length: Some(0.9 * chord), ..TubeParameters::default() }.build().unwrap();
    for (p, f) in forces(&SpringNetwork::default(), &tight).iter().enumerate() {
        let radial = tight.axis.radial_vector(&tight.positions[p]);
        assert!(f.dot(&radial) < 0.0 && f[0].abs() < 1e-12);
    }
}

/// Planar channel: two walls of `columns` particles, strain measured from the centre line,
/// a pressure pushes the walls apart.
#[test]
fn channel_walls() {
    let params = ChannelParameters { columns: 20, ..ChannelParameters::default() };
    let mut walls = params.build().unwrap();
    assert_eq!(walls.len(), 40);
    assert_eq!(walls.bonds.len(), 40);
    walls.positions[1].y += 0.1 * params.half_width; // upper wall of column 0 moves out
    walls.positions[2].y += 0.1 * params.half_width; // lower wall of column 1 moves in
    let strains = walls.radial_strains(0, 2).unwrap();
    assert!((strains[0]).abs() < 1e-12 && (strains[1] - 0.1).abs() < 1e-12 && (strains[2] + 0.1).abs() < 1e-12);
    let walls = params.build().unwrap();
    let p = UniformPressure::new(2.0).unwrap();
    let lower = p.force(&walls, 0);
    let upper = p.force(&walls, 1);
    let expected = 2.0 * params.axial_pitch * params.depth;
    assert!((lower - Vector::<2>::new(0.0, -expected)).norm() < 1e-15 && (upper - Vector::<2>::new(0.0, expected)).norm() < 1e-15);
}

/// A bent wall with bending springs pushes back toward straight; without them it does not.
#[test]
fn bending_straightens_a_wall() {
    let params = ChannelParameters { columns: 10, bending: true, ..ChannelParameters::default() };
    let mut walls = params.build().unwrap();
    walls.positions[10].y += 1e-3; // lower wall, column 5
    let stiff = SpringNetwork { bending_stiffness: 1e-4, ..SpringNetwork::default() };
    let floppy = SpringNetwork::default();
    // Springs alone: transverse force is second order in the displacement.
    let f_spring = forces(&floppy, &walls)[10].y;
    let f_bend = forces(&stiff, &walls)[10].y - f_spring;
    assert!(f_bend < 0.0, "bending pushes back: {f_bend}");
    assert!(f_spring.abs() < f_bend.abs(), "springs {f_spring} vs bending {f_bend}");
}

/// Bad input is an error naming the field and the limit, never a panic.
#[test]
fn bad_parameters_name_the_field() {
    let r = TubeParameters { radius: -1.0, ..TubeParameters::default() }.build();
    assert!(matches!(r, Err(LsmError::Invalid { field: "radius", .. })), "{r:?}");
    let r = TubeParameters { rings: 2, ..TubeParameters::default() }.build();
    assert!(matches!(r, Err(LsmError::TooFew { field: "rings", minimum: 3, .. })), "{r:?}");
    let r = RingParameters { particles: 2, ..RingParameters::default() }.build();
    assert!(matches!(r, Err(LsmError::TooFew { field: "particles", .. })), "{r:?}");
    let r = ChannelParameters { particle_mass: f64::NAN, ..ChannelParameters::default() }.build();
    assert!(matches!(r, Err(LsmError::Invalid { field: "particle_mass", .. })), "{r:?}");
    let r = SpringNetwork::hookean(0.0);
    assert!(matches!(r, Err(LsmError::Invalid { field: "stiffness", .. })), "{r:?}");
    let message = TubeParameters { axial_pitch: 0.0, ..TubeParameters::default() }.build().unwrap_err().to_string();
    assert!(message.contains("axial_pitch") && message.contains("positive"), "{message}");
}

/// Parameters are their serialisation: defaults round-trip, missing fields take defaults,
/// unknown fields are rejected (a typo in a scenario file is an error).
#[test]
fn parameters_round_trip_through_json() {
    let params = TubeParameters { shear_springs: true, axial_rest_length: Some(6e-3), ..TubeParameters::default() };
    let json = serde_json::to_string(&params).unwrap();
    assert_eq!(serde_json::from_str::<TubeParameters>(&json).unwrap(), params);
    let partial: TubeParameters = serde_json::from_str(r#"{"rings": 10}"#).unwrap();
    assert_eq!(partial, TubeParameters { rings: 10, ..TubeParameters::default() });
    assert!(serde_json::from_str::<TubeParameters>(r#"{"ringz": 10}"#).is_err());
    let net: SpringNetwork = serde_json::from_str(&serde_json::to_string(&SpringNetwork::default()).unwrap()).unwrap();
    assert_eq!(net, SpringNetwork::default());
}
