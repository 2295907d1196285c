//! Shared helpers of the integration tests.

use peristalsis_core::{Domain, ForceTerm, Vector};
use peristalsis_lsm::{Angle, Bond, BondKind, LatticeShape, Membrane, MembraneFrame, RadialAxis, RingLayout, SpringLaw, SpringNetwork};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A free (non-periodic) membrane of arbitrary particles, one "ring", bonds and angles as given.
pub fn free_membrane<const D: usize>(
    positions: Vec<Vector<D>>,
    bonds: Vec<(usize, usize, f64)>,
    angles: Vec<(usize, usize, usize, f64)>,
) -> Membrane<D> {
    let n = positions.len();
    let domain = Domain::new(Vector::<D>::repeat(-100.0), Vector::<D>::repeat(100.0), [false; D]).unwrap();
    let layout = RingLayout {
        shape: LatticeShape::Ring,
        rings: 1,
        particles_per_ring: n,
        axial_pitch: 1.0,
        axial_origin: 0.0,
        depth: 1.0,
        periodic: false,
    };
    let masses = (0..n).map(|p| 1.0 + 0.1 * p as f64).collect();
    let bonds = bonds.into_iter().map(|(i, j, rest_length)| Bond { i, j, rest_length, kind: BondKind::Axial }).collect();
    let angles = angles.into_iter().map(|(i, j, k, rest_angle)| Angle { i, j, k, rest_angle }).collect();
    Membrane::from_parts(
        positions,
        masses,
        bonds,
        angles,
        MembraneFrame { domain, layout, axis: RadialAxis::Point { centre: Vector::<D>::zeros() }, reference_radius: 1.0 },
    )
    .unwrap()
}

/// Forces (N) of the network on the membrane: accelerations × masses, through the ForceTerm.
pub fn forces<const D: usize, L: SpringLaw>(network: &SpringNetwork<L>, membrane: &Membrane<D>) -> Vec<Vector<D>> {
    let mut acc = vec![Vector::<D>::zeros(); membrane.len()];
    network.add_accelerations(membrane, &mut acc);
    acc.iter().zip(&membrane.masses).map(|(a, m)| a * *m).collect()
}

/// Displaces every particle by a uniform random vector of at most `amplitude` per component.
pub fn jiggle<const D: usize>(membrane: &mut Membrane<D>, amplitude: f64, seed: u64) {
    let mut rng = StdRng::seed_from_u64(seed);
    for x in &mut membrane.positions {
        for a in 0..D {
            x[a] += rng.random_range(-amplitude..amplitude);
        }
    }
    membrane.wrap_positions();
}

/// Total energy: kinetic + elastic, J.
pub fn total_energy<const D: usize, L: SpringLaw>(network: &SpringNetwork<L>, membrane: &Membrane<D>) -> f64 {
    membrane.kinetic_energy() + network.elastic_energy(membrane)
}
