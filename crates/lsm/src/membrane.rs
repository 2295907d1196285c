//! The membrane state (struct of arrays) and its geometric observables.

use peristalsis_core::{Domain, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{at_least, positive, LsmError};
pub use crate::shape::LatticeShape;

/// What a bond connects, so a network can give shear springs their own law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BondKind {
    /// Between neighbours along the tube axis (or along a planar wall chain).
    Axial,
    /// Between neighbours around a ring.
    Circumferential,
    /// Diagonal (shear) spring between a particle and a circumferential neighbour of its axial
    /// neighbour: gives the square lattice in-plane shear stiffness.
    Shear,
}

/// A spring between particles `i` and `j`.
///
/// The lattice builders put the particle of the "owning" ring in `i` (axial and shear bonds go
/// from ring r to ring r+1), which is how tension statistics attribute a bond to a ring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bond {
    /// First particle.
    pub i: usize,
    /// Second particle.
    pub j: usize,
    /// Length at which the tension is zero, m.
    pub rest_length: f64,
    /// What the bond connects.
    pub kind: BondKind,
}

/// A bending (angle) spring on the triple `i – j – k` with vertex `j`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Angle {
    /// First end.
    pub i: usize,
    /// Vertex.
    pub j: usize,
    /// Second end.
    pub k: usize,
    /// Angle at which the bending moment is zero, rad, in [0, π].
    pub rest_angle: f64,
}

/// How particles are grouped: particle `ring · particles_per_ring + k` is the k-th of ring `ring`.
///
/// A "ring" of a planar channel is a column (the lower and upper wall particle at one x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingLayout {
    /// What the lattice is.
    pub shape: LatticeShape,
    /// Number of rings (columns), ≥ 1.
    pub rings: usize,
    /// Particles in each ring, ≥ 1.
    pub particles_per_ring: usize,
    /// Axial distance between rings, m (the ring itself: its out-of-plane depth).
    pub axial_pitch: f64,
    /// Axial (x) coordinate of ring 0 in the initial state, m.
    pub axial_origin: f64,
    /// Out-of-plane thickness a 2D particle stands for (the tube's axial pitch for a ring), m;
    /// a pressure acts on the area `arc length × depth`.
    pub depth: f64,
    /// Whether the ring index wraps (periodic tube or channel).
    pub periodic: bool,
}

/// The reference line (or point) radial distances are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum RadialAxis<const D: usize> {
    /// A line parallel to the x axis through `point` (tube axis, or a channel's centre line in
    /// 2D): the radial vector drops the x component.
    AlongX {
        /// Any point on the axis, m (its x component is ignored).
        point: Vector<D>,
    },
    /// A point (the centre of a 2D ring, i.e. the tube axis seen end-on).
    Point {
        /// The centre, m.
        centre: Vector<D>,
    },
}

impl<const D: usize> RadialAxis<D> {
    /// The vector from the axis to `x`, perpendicular to the axis, m.
    #[inline]
    pub fn radial_vector(&self, x: &Vector<D>) -> Vector<D> {
        match self {
            Self::AlongX { point } => {
                let mut d = x - point;
                d[0] = 0.0;
                d
            }
            Self::Point { centre } => x - centre,
        }
    }

    /// Distance of `x` from the axis, m.
    #[inline]
    pub fn distance(&self, x: &Vector<D>) -> f64 {
        self.radial_vector(x).norm()
    }
}

/// Mean, maximum and minimum of a set of values (NaN for an empty set).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    /// Arithmetic mean.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Number of values.
    pub count: usize,
}

impl Statistics {
    /// Statistics of the values an iterator yields.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let (mut sum, mut max, mut min, mut count) = (0.0, f64::NEG_INFINITY, f64::INFINITY, 0usize);
        for v in values {
            sum += v;
            max = max.max(v);
            min = min.min(v);
            count += 1;
        }
        if count == 0 {
            return Self { mean: f64::NAN, max: f64::NAN, min: f64::NAN, count };
        }
        Self { mean: sum / count as f64, max, min, count }
    }
}

/// A lattice-spring membrane: particle arrays plus the bond and angle lists.
///
/// Struct of arrays: entry `p` of every per-particle vector belongs to particle `p`. Positions
/// are kept wrapped into the [`Domain`] along periodic axes, `images` counts the crossings.
/// Integrator scratch (accelerations, matrices) lives in the integrators, not here.
#[derive(Debug, Clone, PartialEq)]
pub struct Membrane<const D: usize> {
    /// Positions, m.
    pub positions: Vec<Vector<D>>,
    /// Velocities, m/s.
    pub velocities: Vec<Vector<D>>,
    /// Masses, kg (positive).
    pub masses: Vec<f64>,
    /// Periodic image counters (see [`Domain::wrap`]).
    pub images: Vec<[i32; D]>,
    /// Springs.
    pub bonds: Vec<Bond>,
    /// Bending springs (empty unless the lattice was built with bending).
    pub angles: Vec<Angle>,
    /// The box; the tube's axial bond across the periodic boundary uses its minimum image.
    pub domain: Domain<D>,
    /// How particles are grouped into rings.
    pub layout: RingLayout,
    /// Where radial distances (and so strains) are measured from.
    pub axis: RadialAxis<D>,
    /// Undeformed radius R of the strain ε = (r − R)/R, m.
    pub reference_radius: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
}

/// Where a membrane lives and how its particles are laid out: the part of
/// [`Membrane::from_parts`] that is not per particle or per bond.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MembraneFrame<const D: usize> {
    /// The simulation box.
    pub domain: Domain<D>,
    /// Ring layout of the particles.
    pub layout: RingLayout,
    /// The axis radial distances are measured from.
    pub axis: RadialAxis<D>,
    /// Undeformed radius R (half-width of a channel), m.
    pub reference_radius: f64,
}

impl<const D: usize> Membrane<D> {
    /// A membrane from its parts, at rest, validated (one entry per particle, bond indices in
    /// range and distinct, positive masses and rest lengths, layout consistent).
    pub fn from_parts(
        positions: Vec<Vector<D>>,
        masses: Vec<f64>,
        bonds: Vec<Bond>,
        angles: Vec<Angle>,
        frame: MembraneFrame<D>,
    ) -> Result<Self, LsmError> {
        let MembraneFrame { domain, layout, axis, reference_radius } = frame;
        let n = positions.len();
        let mut membrane = Self {
            velocities: vec![Vector::<D>::zeros(); n],
            images: vec![[0; D]; n],
            positions,
            masses,
            bonds,
            angles,
            domain,
            layout,
            axis,
            reference_radius,
            time: 0.0,
            steps: 0,
        };
        for p in 0..n {
            let (x, img) = (&mut membrane.positions[p], &mut membrane.images[p]);
            membrane.domain.wrap(x, img);
        }
        membrane.validate()?;
        Ok(membrane)
    }

    /// Checks the invariants [`Membrane::from_parts`] establishes (use after editing fields).
    pub fn validate(&self) -> Result<(), LsmError> {
        let n = self.positions.len();
        at_least("positions", n, 1)?;
        for (field, len) in [("velocities", self.velocities.len()), ("masses", self.masses.len()), ("images", self.images.len())] {
            if len != n {
                return Err(LsmError::Length { field, len, expected: n });
            }
        }
        for &m in &self.masses {
            positive("masses", m)?;
        }
        for p in &self.positions {
            for a in 0..D {
                crate::error::finite("positions", p[a])?;
            }
        }
        for (entry, b) in self.bonds.iter().enumerate() {
            for index in [b.i, b.j] {
                if index >= n || b.i == b.j {
                    return Err(LsmError::BadIndex { field: "bonds", entry, index, particles: n });
                }
            }
            positive("rest_length", b.rest_length)?;
        }
        for (entry, a) in self.angles.iter().enumerate() {
            for index in [a.i, a.j, a.k] {
                if index >= n || a.i == a.j || a.k == a.j || a.i == a.k {
                    return Err(LsmError::BadIndex { field: "angles", entry, index, particles: n });
                }
            }
            if !(a.rest_angle.is_finite() && (0.0..=std::f64::consts::PI).contains(&a.rest_angle)) {
                return Err(LsmError::Invalid { field: "rest_angle", value: a.rest_angle, limit: "in [0, pi] rad" });
            }
        }
        let l = &self.layout;
        at_least("rings", l.rings, 1)?;
        at_least("particles_per_ring", l.particles_per_ring, 1)?;
        if l.rings * l.particles_per_ring != n {
            return Err(LsmError::Length { field: "positions", len: n, expected: l.rings * l.particles_per_ring });
        }
        positive("axial_pitch", l.axial_pitch)?;
        positive("depth", l.depth)?;
        positive("reference_radius", self.reference_radius)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the membrane has no particles (never true for a validated membrane).
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The ring a particle belongs to.
    #[inline]
    pub fn ring_of(&self, particle: usize) -> usize {
        particle / self.layout.particles_per_ring
    }

    /// The ring whose initial axial position is nearest to `x` (m), wrapping periodically
    /// (clamped to the end rings of an open tube). Lets a coupled model turn a wave position
    /// `x_c` into a ring index.
    pub fn ring_at_axial_position(&self, x: f64) -> usize {
        let l = &self.layout;
        let r = ((x - l.axial_origin) / l.axial_pitch).round();
        if l.periodic {
            let rings = l.rings as f64;
            (r.rem_euclid(rings) as usize) % l.rings
        } else {
            r.clamp(0.0, (l.rings - 1) as f64) as usize
        }
    }

    /// Ring indices of a span of `ring_count` rings starting at `first_ring`, wrapping modulo
    /// the number of rings (so a span may cross the periodic end). Errors if the span is
    /// longer than the membrane.
    pub fn ring_span(&self, first_ring: usize, ring_count: usize) -> Result<impl Iterator<Item = usize>, LsmError> {
        let rings = self.layout.rings;
        if ring_count > rings {
            return Err(LsmError::RingSpan { count: ring_count, rings });
        }
        Ok((0..ring_count).map(move |o| (first_ring + o) % rings))
    }

    /// Particle indices of a span of rings (see [`Membrane::ring_span`]), in ring order.
    pub fn span_particles(&self, first_ring: usize, ring_count: usize) -> Result<impl Iterator<Item = usize>, LsmError> {
        let ppr = self.layout.particles_per_ring;
        Ok(self.ring_span(first_ring, ring_count)?.flat_map(move |r| r * ppr..(r + 1) * ppr))
    }

    /// Distance of a particle from the axis, m.
    #[inline]
    pub fn radial_distance(&self, particle: usize) -> f64 {
        self.axis.distance(&self.positions[particle])
    }

    /// Radial Cauchy strain of one particle, ε = (r − R)/R (docs/model.md §3).
    #[inline]
    pub fn radial_strain(&self, particle: usize) -> f64 {
        (self.radial_distance(particle) - self.reference_radius) / self.reference_radius
    }

    /// Radial strains of the particles of a ring span, in ring order (for the paper's
    /// receiving segment: 10 rings → 250 values, the ENS input layer).
    pub fn radial_strains(&self, first_ring: usize, ring_count: usize) -> Result<Vec<f64>, LsmError> {
        let mut out = Vec::with_capacity(ring_count * self.layout.particles_per_ring);
        self.radial_strains_into(first_ring, ring_count, &mut out)?;
        Ok(out)
    }

    /// As [`Membrane::radial_strains`], into a reused buffer (cleared first): no allocation in
    /// the coupled model's step loop.
    pub fn radial_strains_into(&self, first_ring: usize, ring_count: usize, out: &mut Vec<f64>) -> Result<(), LsmError> {
        out.clear();
        out.extend(self.span_particles(first_ring, ring_count)?.map(|p| self.radial_strain(p)));
        Ok(())
    }

    /// Mean, max and min radial strain over a ring span.
    pub fn strain_statistics(&self, first_ring: usize, ring_count: usize) -> Result<Statistics, LsmError> {
        Ok(Statistics::of(self.span_particles(first_ring, ring_count)?.map(|p| self.radial_strain(p))))
    }

    /// Mean distance of a ring's particles from the axis, m.
    pub fn ring_radius(&self, ring: usize) -> f64 {
        let ppr = self.layout.particles_per_ring;
        let r = ring % self.layout.rings;
        (r * ppr..(r + 1) * ppr).map(|p| self.radial_distance(p)).sum::<f64>() / ppr as f64
    }

    /// Mean distance of all particles from the axis, m.
    pub fn mean_radius(&self) -> f64 {
        (0..self.len()).map(|p| self.radial_distance(p)).sum::<f64>() / self.len() as f64
    }

    /// Kinetic energy Σ ½ m v², J.
    pub fn kinetic_energy(&self) -> f64 {
        self.masses.iter().zip(&self.velocities).map(|(m, v)| 0.5 * m * v.norm_squared()).sum()
    }

    /// Total momentum Σ m v, kg·m/s.
    pub fn momentum(&self) -> Vector<D> {
        self.masses.iter().zip(&self.velocities).fold(Vector::<D>::zeros(), |acc, (m, v)| acc + v * *m)
    }

    /// Minimum-image separation `x_j − x_i`, m.
    #[inline]
    pub fn separation(&self, i: usize, j: usize) -> Vector<D> {
        self.domain.minimum_image(self.positions[j] - self.positions[i])
    }

    /// Number of bonds each particle takes part in (its coordination number z).
    pub fn coordination(&self) -> Vec<usize> {
        let mut z = vec![0; self.len()];
        for b in &self.bonds {
            z[b.i] += 1;
            z[b.j] += 1;
        }
        z
    }

    /// Wraps every position into the domain along periodic axes, updating the image counters.
    pub fn wrap_positions(&mut self) {
        for (x, img) in self.positions.iter_mut().zip(self.images.iter_mut()) {
            self.domain.wrap(x, img);
        }
    }

    /// Rest lengths of every bond set to its current length (makes the state stress-free).
    pub fn reset_rest_lengths(&mut self) {
        for b in 0..self.bonds.len() {
            let (i, j) = (self.bonds[b].i, self.bonds[b].j);
            self.bonds[b].rest_length = self.separation(i, j).norm();
        }
    }
}
