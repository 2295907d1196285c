//! Property tests of the spring network: zero force at rest, Newton's third law, frame
//! invariance; and a finite-difference check that forces are −∇E.

use nalgebra::{Rotation3, Vector3};
use peristalsis_core::Vector;
use peristalsis_lsm::{Membrane, SpringNetwork, TubeParameters};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

use crate::common::{forces, free_membrane, jiggle};

/// A random cloud of 3 to 8 particles in a 2 m cube, chained by bonds (plus a few chords) and
/// bending triples, with random rest lengths and rest angles.
fn random_membrane() -> impl Strategy<Value = (Membrane<3>, Vec<f64>)> {
    (3usize..9)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), n),
                prop::collection::vec(0.2f64..2.0, 2 * n),
                prop::collection::vec(0.1f64..3.0, n),
            )
        })
        .prop_filter_map("particles too close", |(points, rest, rest_angles)| {
            let positions: Vec<Vector<3>> = points.iter().map(|p| Vector::<3>::new(p[0], p[1], p[2])).collect();
            let n = positions.len();
            let min_gap = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .map(|(i, j)| (positions[i] - positions[j]).norm())
                .fold(f64::INFINITY, f64::min);
            if min_gap < 0.05 {
                return None;
            }
            let mut bonds: Vec<(usize, usize, f64)> = (0..n - 1).map(|i| (i, i + 1, rest[i])).collect();
            bonds.push((0, n - 1, rest[n]));
            bonds.push((0, n / 2, rest[n + 1]));
            let angles = (1..n - 1).map(|j| (j - 1, j, j + 1, rest_angles[j])).collect();
            Some((free_membrane(positions, bonds, angles), rest))
        })
}

fn network() -> SpringNetwork {
    SpringNetwork { bending_stiffness: 3e-3, ..SpringNetwork::hookean(0.7).unwrap() }
}

fn scale(f: &[Vector<3>]) -> f64 {
    f.iter().map(|v| v.norm()).sum::<f64>().max(1e-300)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Bonds at their rest length and angles at their rest angle exert no force. Tolerance:
    /// rounding of |d| and acos, ~1e-16 relative on O(1) lengths, times k ~ 1: 1e-12 N.
    #[test]
    fn zero_force_at_rest_length((mut membrane, _) in random_membrane()) {
        membrane.reset_rest_lengths();
        for a in 0..membrane.angles.len() {
            let (i, j, k) = (membrane.angles[a].i, membrane.angles[a].j, membrane.angles[a].k);
            membrane.angles[a].rest_angle = membrane.separation(j, i).angle(&membrane.separation(j, k));
        }
        for f in forces(&network(), &membrane) {
            prop_assert!(f.norm() < 1e-12, "force {f} at rest");
        }
    }

    /// Σ F = 0: every bond and angle force comes in balanced sets. Tolerance: 1e-13 of the sum
    /// of force magnitudes (a few ulps per term).
    #[test]
    fn forces_sum_to_zero((membrane, _) in random_membrane()) {
        let f = forces(&network(), &membrane);
        let total = f.iter().fold(Vector::<3>::zeros(), |a, b| a + b);
        prop_assert!(total.norm() <= 1e-13 * scale(&f), "net force {total}");
        // Central bond forces and angle forces also exert no net torque.
        let torque = membrane.positions.iter().zip(&f).fold(Vector::<3>::zeros(), |a, (x, f)| a + x.cross(f));
        prop_assert!(torque.norm() <= 1e-12 * scale(&f), "net torque {torque}");
    }

    /// Rotating and translating the lattice rotates the forces and ignores the translation.
    /// Tolerance: 1e-11 relative (rounding of the rotated coordinates, amplified by ~1/|d|).
    #[test]
    fn forces_rotate_with_the_lattice_and_ignore_translation(
        (membrane, _) in random_membrane(),
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in -3.1f64..3.1,
        shift in prop::array::uniform3(-5.0f64..5.0),
    ) {
        let axis = Vector3::new(axis[0], axis[1], axis[2]);
        prop_assume!(axis.norm() > 1e-3);
        let rotation = Rotation3::new(axis.normalize() * angle);
        let shift = Vector3::new(shift[0], shift[1], shift[2]);
        let mut moved = membrane.clone();
        for x in &mut moved.positions {
            *x = rotation * *x + shift;
        }
        let (f0, f1) = (forces(&network(), &membrane), forces(&network(), &moved));
        let tolerance = 1e-11 * scale(&f0);
        for (a, b) in f0.iter().zip(&f1) {
            prop_assert!((rotation * a - b).norm() <= tolerance, "{a} rotated != {b}");
        }
    }

    /// On the periodic tube a translation along the axis (wrapping through the periodic end)
    /// leaves the forces unchanged: the minimum image carries the bond across the boundary.
    #[test]
    fn periodic_tube_forces_ignore_axial_translation(shift in -1.0f64..1.0, seed in 0u64..1000) {
        let params = TubeParameters { rings: 6, particles_per_ring: 8, shear_springs: true, bending: true, ..TubeParameters::default() };
        let mut tube = params.build().unwrap();
        jiggle(&mut tube, 1e-3, seed);
        let net = SpringNetwork { bending_stiffness: 1e-5, ..SpringNetwork::default() };
        let f0 = forces(&net, &tube);
        let mut moved = tube.clone();
        for x in &mut moved.positions {
            x[0] += shift;
        }
        moved.wrap_positions();
        let f1 = forces(&net, &moved);
        let tolerance = 1e-9 * scale(&f0);
        for (a, b) in f0.iter().zip(&f1) {
            prop_assert!((a - b).norm() <= tolerance, "{a} != {b}");
        }
    }
}

/// Forces are minus the gradient of the elastic energy (bonds and bending), checked by central
/// differences with h = 1e-6 m: truncation O(h²·E''') ~ 1e-12 and rounding ~ 1e-16·E/h ~ 1e-10,
/// so 1e-6 relative to the largest force separates a wrong sign or factor from noise.
#[test]
fn forces_are_minus_the_energy_gradient() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let net = network();
    for _ in 0..50 {
        let (membrane, _) = random_membrane().new_tree(&mut runner).unwrap().current();
        let f = forces(&net, &membrane);
        let largest = f.iter().map(|v| v.norm()).fold(0.0, f64::max).max(1e-6);
        let h = 1e-6;
        for p in 0..membrane.len() {
            for a in 0..3 {
                let mut plus = membrane.clone();
                plus.positions[p][a] += h;
                let mut minus = membrane.clone();
                minus.positions[p][a] -= h;
                let gradient = (net.elastic_energy(&plus) - net.elastic_energy(&minus)) / (2.0 * h);
                assert!((f[p][a] + gradient).abs() <= 1e-6 * largest, "particle {p} axis {a}: force {} vs -dE/dx {}", f[p][a], -gradient);
            }
        }
    }
}
