//! The membrane lattice as a surface: triangles (3D tube) or segments (2D ring, channel).

use crate::surface::geometry::scaled_normal;
use crate::CouplingError;
use peristalsis_core::{Domain, Vector};
use peristalsis_lsm::{LatticeShape, Membrane};

/// The wall's surface elements, each the `D` membrane particle indices of its corners.
///
/// * Tube (3D): lattice cell (ring r, slot k) with corners `a = (r, k)`, `b = (r, k+1)`,
///   `c = (r+1, k)`, `d = (r+1, k+1)` (slots wrap around the ring, rings wrap along a periodic
///   axis) gives the triangles `[a, b, c]` and `[b, d, c]`, in that order, cell by cell in
///   particle order: `(b − a) × (c − a)` points away from the axis (the lattice's slots run
///   counter-clockwise in (y, z), rings along +x).
/// * Ring (2D): segments `[k, k+1]`, outward for the counter-clockwise ring.
/// * Channel (2D): the lower wall `[2r, 2(r+1)]` (outward −y), the upper wall
///   `[2(r+1)+1, 2r+1]` (outward +y), lower wall first.
///
/// Corners are particle indices, so the surface follows the membrane: build it once.
#[derive(Debug, Clone, PartialEq)]
pub struct WallSurface<const D: usize> {
    /// The elements, corners as membrane particle indices.
    pub elements: Vec<[usize; D]>,
}

impl<const D: usize> WallSurface<D> {
    /// The surface of a membrane lattice: a tube in 3D, a ring or a channel in 2D.
    pub fn from_membrane(membrane: &Membrane<D>) -> Result<Self, CouplingError> {
        let l = &membrane.layout;
        let (nr, nc) = (l.rings, l.particles_per_ring);
        let next_ring = |r: usize| {
            if r + 1 < nr {
                Some(r + 1)
            } else if l.periodic {
                Some(0)
            } else {
                None
            }
        };
        let mut elements = Vec::new();
        let element = |c: &[usize]| -> [usize; D] { std::array::from_fn(|i| c[i]) };
        match (D, l.shape) {
            (3, LatticeShape::Tube) => {
                for r in 0..nr {
                    let Some(rn) = next_ring(r) else { continue };
                    for k in 0..nc {
                        let kn = (k + 1) % nc;
                        let (a, b, c, d) = (r * nc + k, r * nc + kn, rn * nc + k, rn * nc + kn);
                        elements.push(element(&[a, b, c]));
                        elements.push(element(&[b, d, c]));
                    }
                }
            }
            (2, LatticeShape::Ring) => {
                for k in 0..nc {
                    elements.push(element(&[k, (k + 1) % nc]));
                }
            }
            (2, LatticeShape::Channel) => {
                for wall in 0..2 {
                    for r in 0..nr {
                        let Some(rn) = next_ring(r) else { continue };
                        let (i, j) = (2 * r + wall, 2 * rn + wall);
                        elements.push(if wall == 0 { element(&[i, j]) } else { element(&[j, i]) });
                    }
                }
            }
            _ => {
                return Err(CouplingError::Invalid {
                    field: "membrane.layout.shape",
                    value: D as f64,
                    limit: "a surface needs a tube in 3D, or a ring or a channel in 2D",
                })
            }
        }
        Ok(Self { elements })
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// The corners of element `e`, unwrapped next to its first corner (minimum image).
    #[inline]
    pub fn corners(&self, e: usize, positions: &[Vector<D>], domain: &Domain<D>) -> [Vector<D>; D] {
        let idx = &self.elements[e];
        let a = positions[idx[0]];
        std::array::from_fn(|i| if i == 0 { a } else { a + domain.minimum_image(positions[idx[i]] - a) })
    }

    /// The outward normal of element `e` scaled by its size (twice the area in 3D, the
    /// length in 2D), see [`scaled_normal`].
    pub fn scaled_normal(&self, e: usize, positions: &[Vector<D>], domain: &Domain<D>) -> Vector<D> {
        scaled_normal(&self.corners(e, positions, domain))
    }

    /// Size of element `e`: its area (3D, m²) or length (2D, m).
    pub fn measure(&self, e: usize, positions: &[Vector<D>], domain: &Domain<D>) -> f64 {
        let n = self.scaled_normal(e, positions, domain).norm();
        if D == 3 {
            0.5 * n
        } else {
            n
        }
    }

    /// Total size of the surface: area (3D, m²) or length (2D, m).
    pub fn total_measure(&self, positions: &[Vector<D>], domain: &Domain<D>) -> f64 {
        (0..self.len()).map(|e| self.measure(e, positions, domain)).sum()
    }
}
