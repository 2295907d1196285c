//! Lattice builders: a cylindrical tube (3D), a ring (2D) and a planar channel (2D).
//!
//! Bonds come from the geometry: each particle is bonded to its two axial and two
//! circumferential neighbours (docs/model.md §1.2), optionally to its four diagonal neighbours
//! (shear springs) and optionally with bending (angle) triples along both lattice directions.
//! Rest lengths are the initial lattice distances unless given, so the default lattice starts
//! stress-free. The bond across the periodic end of a tube uses the domain's minimum image.

use std::f64::consts::PI;

use peristalsis_core::{Domain, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{at_least, finite, positive, LsmError};
use crate::membrane::{Angle, Bond, BondKind, LatticeShape, Membrane, MembraneFrame, RadialAxis, RingLayout};

/// Paper particles per ring ([`peristalsis_core::paper::PARTICLES_PER_RING`]).
pub use peristalsis_core::paper::PARTICLES_PER_RING as PAPER_PARTICLES_PER_RING;
/// Paper tube radius R, m ([`peristalsis_core::paper::RADIUS`]).
pub use peristalsis_core::paper::RADIUS as PAPER_RADIUS;
/// Paper number of rings ([`peristalsis_core::paper::RINGS`]).
pub use peristalsis_core::paper::RINGS as PAPER_RINGS;
/// Paper particle mass, kg.
pub const PAPER_PARTICLE_MASS: f64 = 2.5e-4;
/// Paper lattice pitch dL = 2πR/25, m.
pub const PAPER_PITCH: f64 = 2.0 * PI * PAPER_RADIUS / PAPER_PARTICLES_PER_RING as f64;

/// The ring after (`forward`) or before `ring` among `rings`, wrapping if periodic.
fn neighbour_ring(ring: usize, rings: usize, periodic: bool, forward: bool) -> Option<usize> {
    match (forward, periodic) {
        (true, _) if ring + 1 < rings => Some(ring + 1),
        (true, true) => Some(0),
        (false, _) if ring > 0 => Some(ring - 1),
        (false, true) => Some(rings - 1),
        _ => None,
    }
}

fn optional_rest_length(field: &'static str, value: Option<f64>) -> Result<(), LsmError> {
    value.map_or(Ok(()), |v| positive(field, v))
}

/// A cylindrical tube along the x axis: `rings × particles_per_ring` particles, ring `r` at
/// `x = axial_origin + r·axial_pitch`, particle `k` of a ring at angle `2πk/particles_per_ring`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TubeParameters {
    /// Number of rings. Default 100. Valid: ≥ 3 if periodic (the axial minimum image must be
    /// unambiguous), ≥ 1 otherwise.
    pub rings: usize,
    /// Particles per ring. Default 25. Valid: ≥ 3.
    pub particles_per_ring: usize,
    /// Tube radius R, m. Default 0.025. Valid: positive.
    pub radius: f64,
    /// Axial distance between rings, m. Default 2πR/25 = 6.2832e-3. Valid: positive.
    pub axial_pitch: f64,
    /// Mass of each particle, kg. Default 2.5e-4. Valid: positive.
    pub particle_mass: f64,
    /// (y, z) of the tube axis, m. Default (0, 0).
    pub axis: [f64; 2],
    /// x of ring 0, m. Default 0.
    pub axial_origin: f64,
    /// Periodic along the axis (the last ring bonds to the first). Default true.
    pub periodic: bool,
    /// Add both diagonal (shear) springs of every lattice square. Default false (docs/model.md §1.2).
    pub shear_springs: bool,
    /// Add bending (angle) triples around the rings and along the axis. Default false.
    pub bending: bool,
    /// Rest length of axial springs, m; `None` (default) = the initial distance (stress-free).
    pub axial_rest_length: Option<f64>,
    /// Rest length of circumferential springs, m; `None` (default) = the initial chord.
    pub circumferential_rest_length: Option<f64>,
}

impl Default for TubeParameters {
    fn default() -> Self {
        Self {
            rings: PAPER_RINGS,
            particles_per_ring: PAPER_PARTICLES_PER_RING,
            radius: PAPER_RADIUS,
            axial_pitch: PAPER_PITCH,
            particle_mass: PAPER_PARTICLE_MASS,
            axis: [0.0, 0.0],
            axial_origin: 0.0,
            periodic: true,
            shear_springs: false,
            bending: false,
            axial_rest_length: None,
            circumferential_rest_length: None,
        }
    }
}

impl TubeParameters {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), LsmError> {
        at_least("rings", self.rings, if self.periodic { 3 } else { 1 })?;
        at_least("particles_per_ring", self.particles_per_ring, 3)?;
        positive("radius", self.radius)?;
        positive("axial_pitch", self.axial_pitch)?;
        positive("particle_mass", self.particle_mass)?;
        finite("axis", self.axis[0])?;
        finite("axis", self.axis[1])?;
        finite("axial_origin", self.axial_origin)?;
        optional_rest_length("axial_rest_length", self.axial_rest_length)?;
        optional_rest_length("circumferential_rest_length", self.circumferential_rest_length)
    }

    /// Builds the tube.
    pub fn build(&self) -> Result<Membrane<3>, LsmError> {
        self.validate()?;
        let (nr, nc) = (self.rings, self.particles_per_ring);
        let id = |r: usize, k: usize| r * nc + k;
        let mut positions = Vec::with_capacity(nr * nc);
        for r in 0..nr {
            for k in 0..nc {
                let theta = 2.0 * PI * k as f64 / nc as f64;
                positions.push(Vector::<3>::new(
                    self.axial_origin + r as f64 * self.axial_pitch,
                    self.axis[0] + self.radius * theta.cos(),
                    self.axis[1] + self.radius * theta.sin(),
                ));
            }
        }
        // The box is periodic along x with length rings·pitch; y and z bounds only inform.
        let half = self.axial_pitch * 0.5;
        let margin = 4.0 * self.radius;
        let domain = Domain::new(
            Vector::<3>::new(self.axial_origin - half, self.axis[0] - margin, self.axis[1] - margin),
            Vector::<3>::new(self.axial_origin - half + nr as f64 * self.axial_pitch, self.axis[0] + margin, self.axis[1] + margin),
            [self.periodic, false, false],
        )?;
        let next_ring = |r: usize| neighbour_ring(r, nr, self.periodic, true);
        let prev_ring = |r: usize| neighbour_ring(r, nr, self.periodic, false);
        let sep = |i: usize, j: usize| domain.minimum_image(positions[j] - positions[i]).norm();
        let mut bonds = Vec::new();
        for r in 0..nr {
            for k in 0..nc {
                let (i, jc) = (id(r, k), id(r, (k + 1) % nc));
                let rest = self.circumferential_rest_length.unwrap_or_else(|| sep(i, jc));
                bonds.push(Bond { i, j: jc, rest_length: rest, kind: BondKind::Circumferential });
                if let Some(rn) = next_ring(r) {
                    let ja = id(rn, k);
                    let rest = self.axial_rest_length.unwrap_or_else(|| sep(i, ja));
                    bonds.push(Bond { i, j: ja, rest_length: rest, kind: BondKind::Axial });
                    if self.shear_springs {
                        for kk in [(k + 1) % nc, (k + nc - 1) % nc] {
                            let j = id(rn, kk);
                            bonds.push(Bond { i, j, rest_length: sep(i, j), kind: BondKind::Shear });
                        }
                    }
                }
            }
        }
        let mut angles = Vec::new();
        if self.bending {
            for r in 0..nr {
                for k in 0..nc {
                    let j = id(r, k);
                    angles.push(Angle { i: id(r, (k + nc - 1) % nc), j, k: id(r, (k + 1) % nc), rest_angle: 0.0 });
                    if let (Some(rp), Some(rn)) = (prev_ring(r), next_ring(r)) {
                        if rp != rn {
                            angles.push(Angle { i: id(rp, k), j, k: id(rn, k), rest_angle: 0.0 });
                        }
                    }
                }
            }
        }
        let layout = RingLayout {
            shape: LatticeShape::Tube,
            rings: nr,
            particles_per_ring: nc,
            axial_pitch: self.axial_pitch,
            axial_origin: self.axial_origin,
            depth: self.axial_pitch,
            periodic: self.periodic,
        };
        let axis = RadialAxis::AlongX { point: Vector::<3>::new(0.0, self.axis[0], self.axis[1]) };
        let mut membrane = Membrane::from_parts(
            positions,
            vec![self.particle_mass; nr * nc],
            bonds,
            angles,
            MembraneFrame { domain, layout, axis, reference_radius: self.radius },
        )?;
        set_rest_angles(&mut membrane);
        Ok(membrane)
    }
}

/// Sets every angle's rest angle to its current value (lattices start bending-free).
fn set_rest_angles<const D: usize>(membrane: &mut Membrane<D>) {
    for a in 0..membrane.angles.len() {
        let Angle { i, j, k, .. } = membrane.angles[a];
        let (u, v) = (membrane.separation(j, i), membrane.separation(j, k));
        membrane.angles[a].rest_angle = u.angle(&v);
    }
}

/// One closed ring of `particles` in the (x, y) plane: the cross-section of a tube in 2D.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RingParameters {
    /// Number of particles. Default 25. Valid: ≥ 3.
    pub particles: usize,
    /// Radius R, m. Default 0.025. Valid: positive.
    pub radius: f64,
    /// Mass of each particle, kg. Default 2.5e-4. Valid: positive.
    pub particle_mass: f64,
    /// Centre (x, y), m. Default (0, 0).
    pub centre: [f64; 2],
    /// Out-of-plane depth a particle stands for (pressure area = arc × depth), m.
    /// Default 2π·0.025/25 (the paper tube's axial pitch, so the ring is one slice of it).
    /// Valid: positive.
    pub depth: f64,
    /// Rest length of the springs, m; `None` (default) = the initial chord 2R sin(π/n).
    pub rest_length: Option<f64>,
    /// Add bending (angle) triples. Default false.
    pub bending: bool,
}

impl Default for RingParameters {
    fn default() -> Self {
        Self {
            particles: PAPER_PARTICLES_PER_RING,
            radius: PAPER_RADIUS,
            particle_mass: PAPER_PARTICLE_MASS,
            centre: [0.0, 0.0],
            depth: PAPER_PITCH,
            rest_length: None,
            bending: false,
        }
    }
}

impl RingParameters {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), LsmError> {
        at_least("particles", self.particles, 3)?;
        positive("radius", self.radius)?;
        positive("particle_mass", self.particle_mass)?;
        finite("centre", self.centre[0])?;
        finite("centre", self.centre[1])?;
        positive("depth", self.depth)?;
        optional_rest_length("rest_length", self.rest_length)
    }

    /// The chord 2R sin(π/n) between neighbours, m.
    pub fn chord(&self) -> f64 {
        2.0 * self.radius * (PI / self.particles as f64).sin()
    }

    /// Builds the ring.
    pub fn build(&self) -> Result<Membrane<2>, LsmError> {
        self.validate()?;
        let n = self.particles;
        let c = Vector::<2>::new(self.centre[0], self.centre[1]);
        let positions: Vec<_> = (0..n)
            .map(|k| {
                let theta = 2.0 * PI * k as f64 / n as f64;
                c + Vector::<2>::new(theta.cos(), theta.sin()) * self.radius
            })
            .collect();
        let margin = Vector::<2>::repeat(4.0 * self.radius);
        let domain = Domain::new(c - margin, c + margin, [false, false])?;
        let bonds = (0..n)
            .map(|k| {
                let j = (k + 1) % n;
                let rest = self.rest_length.unwrap_or_else(|| (positions[j] - positions[k]).norm());
                Bond { i: k, j, rest_length: rest, kind: BondKind::Circumferential }
            })
            .collect();
        let angles = if self.bending {
            (0..n).map(|k| Angle { i: (k + n - 1) % n, j: k, k: (k + 1) % n, rest_angle: 0.0 }).collect()
        } else {
            Vec::new()
        };
        let layout = RingLayout {
            shape: LatticeShape::Ring,
            rings: 1,
            particles_per_ring: n,
            axial_pitch: self.depth,
            axial_origin: 0.0,
            depth: self.depth,
            periodic: false,
        };
        let mut membrane = Membrane::from_parts(
            positions,
            vec![self.particle_mass; n],
            bonds,
            angles,
            MembraneFrame { domain, layout, axis: RadialAxis::Point { centre: c }, reference_radius: self.radius },
        )?;
        set_rest_angles(&mut membrane);
        Ok(membrane)
    }
}

/// Two planar wall chains `y = centre_y ± half_width` along x, for 2D channel scenes.
///
/// Column `r` (a "ring" of the layout) holds the lower wall particle (k = 0) and the upper one
/// (k = 1) at `x = axial_origin + r·axial_pitch`. Each wall is a chain of axial springs; the
/// walls are not bonded to each other. Strain is `(|y − centre_y| − half_width)/half_width`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelParameters {
    /// Particles per wall. Default 100. Valid: ≥ 3 if periodic, ≥ 2 otherwise.
    pub columns: usize,
    /// Distance between neighbours along a wall, m. Default 6.2832e-3. Valid: positive.
    pub axial_pitch: f64,
    /// Half the channel width a, m. Default 0.025. Valid: positive.
    pub half_width: f64,
    /// y of the centre line, m. Default 0.
    pub centre_y: f64,
    /// x of column 0, m. Default 0.
    pub axial_origin: f64,
    /// Mass of each particle, kg. Default 2.5e-4. Valid: positive.
    pub particle_mass: f64,
    /// Out-of-plane depth a particle stands for (pressure area = pitch × depth), m.
    /// Default 6.2832e-3. Valid: positive.
    pub depth: f64,
    /// Periodic along x (the last column bonds to the first). Default true.
    pub periodic: bool,
    /// Add bending (angle) triples along each wall. Default false.
    pub bending: bool,
    /// Rest length of the wall springs, m; `None` (default) = the pitch.
    pub rest_length: Option<f64>,
}

impl Default for ChannelParameters {
    fn default() -> Self {
        Self {
            columns: PAPER_RINGS,
            axial_pitch: PAPER_PITCH,
            half_width: PAPER_RADIUS,
            centre_y: 0.0,
            axial_origin: 0.0,
            particle_mass: PAPER_PARTICLE_MASS,
            depth: PAPER_PITCH,
            periodic: true,
            bending: false,
            rest_length: None,
        }
    }
}

impl ChannelParameters {
    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<(), LsmError> {
        at_least("columns", self.columns, if self.periodic { 3 } else { 2 })?;
        positive("axial_pitch", self.axial_pitch)?;
        positive("half_width", self.half_width)?;
        finite("centre_y", self.centre_y)?;
        finite("axial_origin", self.axial_origin)?;
        positive("particle_mass", self.particle_mass)?;
        positive("depth", self.depth)?;
        optional_rest_length("rest_length", self.rest_length)
    }

    /// Builds the two walls.
    pub fn build(&self) -> Result<Membrane<2>, LsmError> {
        self.validate()?;
        let nr = self.columns;
        let mut positions = Vec::with_capacity(2 * nr);
        for r in 0..nr {
            let x = self.axial_origin + r as f64 * self.axial_pitch;
            positions.push(Vector::<2>::new(x, self.centre_y - self.half_width));
            positions.push(Vector::<2>::new(x, self.centre_y + self.half_width));
        }
        let half = 0.5 * self.axial_pitch;
        let margin = 4.0 * self.half_width;
        let domain = Domain::new(
            Vector::<2>::new(self.axial_origin - half, self.centre_y - margin),
            Vector::<2>::new(self.axial_origin - half + nr as f64 * self.axial_pitch, self.centre_y + margin),
            [self.periodic, false],
        )?;
        let next = |r: usize| neighbour_ring(r, nr, self.periodic, true);
        let prev = |r: usize| neighbour_ring(r, nr, self.periodic, false);
        let mut bonds = Vec::new();
        let mut angles = Vec::new();
        for r in 0..nr {
            for wall in 0..2 {
                let i = 2 * r + wall;
                if let Some(rn) = next(r) {
                    let j = 2 * rn + wall;
                    let rest = self.rest_length.unwrap_or_else(|| domain.minimum_image(positions[j] - positions[i]).norm());
                    bonds.push(Bond { i, j, rest_length: rest, kind: BondKind::Axial });
                }
                if self.bending {
                    if let (Some(rp), Some(rn)) = (prev(r), next(r)) {
                        angles.push(Angle { i: 2 * rp + wall, j: i, k: 2 * rn + wall, rest_angle: 0.0 });
                    }
                }
            }
        }
        let layout = RingLayout {
            shape: LatticeShape::Channel,
            rings: nr,
            particles_per_ring: 2,
            axial_pitch: self.axial_pitch,
            axial_origin: self.axial_origin,
            depth: self.depth,
            periodic: self.periodic,
        };
        let axis = RadialAxis::AlongX { point: Vector::<2>::new(0.0, self.centre_y) };
        let mut membrane = Membrane::from_parts(
            positions,
            vec![self.particle_mass; 2 * nr],
            bonds,
            angles,
            MembraneFrame { domain, layout, axis, reference_radius: self.half_width },
        )?;
        set_rest_angles(&mut membrane);
        Ok(membrane)
    }
}
