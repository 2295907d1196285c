//! A uniform internal pressure as a radial force per particle.

use std::f64::consts::PI;

use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{finite, LsmError};
use crate::membrane::{LatticeShape, Membrane};

/// Uniform pressure `p` (Pa) pushing the membrane outward.
///
/// Each particle gets `F_i = p·A_i·r̂_i`, `r̂_i` the unit vector from the centroid of its ring
/// (the mean of the ring's radial vectors, i.e. the ring's own centre in the plane
/// perpendicular to the axis) and `A_i` the area it stands for: `A_i = (2π r_i/n)·depth` on a
/// ring or tube of `n` particles per ring, `r_i` its distance from that centroid (its share
/// of the circumference times the axial pitch), and `A_i = axial_pitch·depth` on a planar
/// channel wall (direction: away from the column's midpoint). For a ring that stays round this
/// is the exact pressure load; under strong non-uniform deformation it is the radial-load
/// approximation (the load follows the radius, not the deformed wall's normal).
///
/// Measuring from the ring's centroid rather than the fixed axis makes the load sum to zero
/// over each ring (momentum is conserved) and makes it conservative with the potential of
/// [`UniformPressure::potential_energy`]. A load about a fixed axis would push an off-centre
/// ring further off-centre (`U = −(c/2) Σ r_i²` falls under a rigid shift), an instability of
/// rate `√(2πp·depth/(n m))` that round-off alone triggers within seconds.
///
/// Equilibrium of a ring (docs/model.md §8, Laplace's law): the radial load per particle
/// `F_p = p (2πR/n)·depth` is balanced by the two circumferential springs, `F_p = 2T sin(π/n)`,
/// with `T = k(2R sin(π/n) − c0)`; see [`crate::validation::ring_laplace_radius`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UniformPressure {
    /// Internal minus external pressure, Pa. Default 0. Valid: finite (negative pulls inward).
    pub pressure: f64,
}

impl Default for UniformPressure {
    fn default() -> Self {
        Self { pressure: 0.0 }
    }
}

/// Mean radial vector of each ring (its centroid relative to the axis), m.
fn ring_centroids<const D: usize>(membrane: &Membrane<D>) -> Vec<Vector<D>> {
    let ppr = membrane.layout.particles_per_ring;
    (0..membrane.layout.rings)
        .map(|r| (r * ppr..(r + 1) * ppr).map(|p| membrane.axis.radial_vector(&membrane.positions[p])).sum::<Vector<D>>() / ppr as f64)
        .collect()
}

impl UniformPressure {
    /// A validated pressure load, Pa.
    pub fn new(pressure: f64) -> Result<Self, LsmError> {
        finite("pressure", pressure)?;
        Ok(Self { pressure })
    }

    /// Coefficient `c` of the load: `F = c·d` on rings and tubes (`c = 2πp·depth/n`), `F = c·d̂`
    /// on channels (`c = p·pitch·depth`), `d` the vector from the ring centroid.
    fn coefficient<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let l = &membrane.layout;
        match l.shape {
            LatticeShape::Ring | LatticeShape::Tube => self.pressure * 2.0 * PI / l.particles_per_ring as f64 * l.depth,
            LatticeShape::Channel => self.pressure * l.axial_pitch * l.depth,
        }
    }

    #[inline]
    fn force_from_centroid<const D: usize>(&self, membrane: &Membrane<D>, particle: usize, centroid: &Vector<D>, c: f64) -> Vector<D> {
        let d = membrane.axis.radial_vector(&membrane.positions[particle]) - centroid;
        match membrane.layout.shape {
            LatticeShape::Ring | LatticeShape::Tube => d * c,
            LatticeShape::Channel => {
                let r = d.norm();
                if r > 0.0 {
                    d * (c / r)
                } else {
                    Vector::<D>::zeros()
                }
            }
        }
    }

    /// The force on one particle, N.
    pub fn force<const D: usize>(&self, membrane: &Membrane<D>, particle: usize) -> Vector<D> {
        let ppr = membrane.layout.particles_per_ring;
        let ring = membrane.ring_of(particle);
        let centroid =
            (ring * ppr..(ring + 1) * ppr).map(|p| membrane.axis.radial_vector(&membrane.positions[p])).sum::<Vector<D>>() / ppr as f64;
        self.force_from_centroid(membrane, particle, &centroid, self.coefficient(membrane))
    }

    /// Potential energy of the load, J, so that `F_i = −∂U/∂x_i`: on a ring or tube
    /// `U = −(c/2) Σ |d_i|²`, on a channel `U = −c Σ |d_i|` (`d_i` from the ring centroid; the
    /// centroid's own dependence on `x_i` drops out because the `d_i` of a ring sum to zero).
    pub fn potential_energy<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let centroids = ring_centroids(membrane);
        let c = self.coefficient(membrane);
        (0..membrane.len())
            .map(|p| {
                let r = (membrane.axis.radial_vector(&membrane.positions[p]) - centroids[membrane.ring_of(p)]).norm();
                match membrane.layout.shape {
                    LatticeShape::Ring | LatticeShape::Tube => -0.5 * c * r * r,
                    LatticeShape::Channel => -c * r,
                }
            })
            .sum()
    }
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for UniformPressure {
    fn name(&self) -> &str {
        "uniform-pressure"
    }

    fn add_accelerations(&self, membrane: &Membrane<D>, accelerations: &mut [Vector<D>]) {
        let centroids = ring_centroids(membrane);
        let c = self.coefficient(membrane);
        for (p, a) in accelerations.iter_mut().enumerate() {
            *a += self.force_from_centroid(membrane, p, &centroids[membrane.ring_of(p)], c) / membrane.masses[p];
        }
    }
}
