//! The prescribed wall of the pumping case: its kinematics h(x, t), the scene of fluid and
//! wall particles, the tube's ring layout and the wall-pressure extrapolation (Adami, Hu &
//! Adams 2012, eq. 27).

use super::{PumpingParameters, MEAN_RADIUS, SUPPORT_IN_SPACINGS};
use crate::kernel::{Kernel, WendlandC2};
use crate::neighbour::CellList;
use crate::viscosity::Morris1997;
use crate::{ParticleKind, Particles, Solver, SphError};
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;
use std::f64::consts::PI;

/// The prescribed wall: h = a[1 + φ sin(k(x − ct))], k = 2π/λ.
#[derive(Debug, Clone, Copy)]
pub(super) struct Wave {
    pub(super) a: f64,
    pub(super) phi: f64,
    pub(super) k: f64,
    pub(super) c: f64,
}

impl Wave {
    pub(super) fn phase(&self, x: f64, t: f64) -> f64 {
        self.k * (x - self.c * t)
    }
    pub(super) fn h(&self, x: f64, t: f64) -> f64 {
        self.a * (1.0 + self.phi * self.phase(x, t).sin())
    }
    pub(super) fn dh_dt(&self, x: f64, t: f64) -> f64 {
        -self.a * self.phi * self.k * self.c * self.phase(x, t).cos()
    }
    pub(super) fn d2h_dt2(&self, x: f64, t: f64) -> f64 {
        -self.a * self.phi * (self.k * self.c).powi(2) * self.phase(x, t).sin()
    }
}

/// One wall particle. Channel: a material point at axial position `x`, `offset` outside the
/// wall surface along the transverse unit vector `direction`. Tube: a slot of a wall ring
/// ([`Ring`]); [`layout_rings`] sets its `direction` and whether it is on the ring (`active`)
/// or parked at radius `park`, out of reach of everything.
#[derive(Debug, Clone, Copy)]
pub(super) struct WallPoint<const D: usize> {
    pub(super) index: usize,
    pub(super) x: f64,
    pub(super) offset: f64,
    pub(super) direction: Vector<D>,
    /// Tube: particles now on this point's ring (its volume is 2πr/count · Δx²); 0 for the channel.
    pub(super) ring_count: usize,
    /// Whether the point is on the wall (always for the channel).
    pub(super) active: bool,
    /// Tube: radius of the parking place of an inactive slot, m.
    pub(super) park: f64,
}

/// A tube wall ring: the slots `first..first + slots` of the wall list, of which the first
/// `active` sit on the circle r = h(x, t) + offset, evenly spaced (arc ≈ Δx), the rest parked.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ring {
    pub(super) x: f64,
    pub(super) offset: f64,
    /// Angular offset of the ring's particles in arcs (0 or ½, alternating between
    /// neighbouring columns and layers).
    pub(super) stagger: f64,
    pub(super) first: usize,
    pub(super) slots: usize,
    pub(super) active: usize,
}

pub(super) struct Scene<const D: usize> {
    pub(super) particles: Particles<D>,
    pub(super) wall: Vec<WallPoint<D>>,
    /// Tube only (empty for the channel).
    pub(super) rings: Vec<Ring>,
    pub(super) domain: Domain<D>,
    /// Transverse spacing Δx (= a/n), m.
    pub(super) spacing: f64,
    /// Axial spacing λ/round(λ/Δx), m.
    pub(super) axial_spacing: f64,
}

pub(super) fn transverse<const D: usize>(v: &Vector<D>) -> f64 {
    (1..D).map(|a| v[a] * v[a]).sum::<f64>().sqrt()
}

pub(super) fn unit_circle<const D: usize>(theta: f64) -> Vector<D> {
    let mut e = Vector::<D>::zeros();
    e[1] = theta.cos();
    e[2] = theta.sin();
    e
}

pub(super) fn build_scene<const D: usize>(p: &PumpingParameters, wave: &Wave, density: f64) -> Result<Scene<D>, SphError> {
    let a = MEAN_RADIUS;
    let dx = a / p.particles_across as f64;
    let lambda = p.wavelength();
    let columns = (lambda / dx).round() as usize;
    let dxa = lambda / columns as f64;
    let layers = SUPPORT_IN_SPACINGS.ceil() as usize;
    let widest = a * (1.0 + p.amplitude);
    // Tube: inactive wall slots park on circles beyond the outer wall layer by more than the
    // support (layer k at `park0 + k·Δx`).
    let park0 = widest + (layers as f64 + SUPPORT_IN_SPACINGS + 1.0) * dx;
    let reach = if D == 2 { widest + (layers as f64 + 1.0) * dx } else { park0 + (layers as f64 + 1.0) * dx };
    let mut lower = Vector::<D>::zeros();
    let mut upper = Vector::<D>::zeros();
    let mut periodic = [false; D];
    upper[0] = lambda;
    periodic[0] = true;
    for ax in 1..D {
        lower[ax] = -reach;
        upper[ax] = reach;
    }
    let domain = Domain::<D>::new(lower, upper, periodic)?;
    let mut particles = Particles::<D>::new();
    let mut wall = Vec::new();
    let mut rings = Vec::new();
    let across = (2.0 * reach / dx).ceil() as usize;
    for c in 0..columns {
        let x = (c as f64 + 0.5) * dxa;
        let h0 = wave.h(x, 0.0);
        if D == 2 {
            // Fluid: the transverse lattice (j + ½)Δx − reach inside the wall surface.
            let fluid_mass = density * dxa * dx;
            for s in 0..across {
                let mut pos = Vector::<D>::zeros();
                pos[0] = x;
                pos[1] = -reach + (s as f64 + 0.5) * dx;
                if pos[1].abs() < h0 {
                    particles.push(ParticleKind::Fluid, pos, Vector::<D>::zeros(), fluid_mass, density);
                }
            }
            // Wall: layers of material points outside the surface.
            for k in 0..layers {
                let offset = (k as f64 + 0.5) * dx;
                for sign in [1.0, -1.0] {
                    let mut e = Vector::<D>::zeros();
                    e[1] = sign;
                    let point = WallPoint { index: particles.len(), x, offset, direction: e, ring_count: 0, active: true, park: 0.0 };
                    let (pos, vel) = wall_state(&point, wave, 0.0);
                    let mass = density * wall_volume(&point, wave, 0.0, dx, dxa);
                    particles.push(ParticleKind::Boundary, pos, vel, mass, density);
                    wall.push(point);
                }
            }
        } else {
            // Fluid: a polar lattice that fills the column's disc exactly: m = round(h/Δx)
            // rings of radial width δ = h/m at r = (j + ½)δ, each of round(2πr/δ) particles
            // of volume (2πr/count)·δ·Δx_axial, so the outermost ring is half a spacing
            // inside the surface, as the first wall layer is half a spacing outside.
            let m = ((h0 / dx).round() as usize).max(1);
            let dr = h0 / m as f64;
            for j in 0..m {
                let r = (j as f64 + 0.5) * dr;
                let count = ((2.0 * PI * r / dr).round() as usize).max(1);
                let mass = density * 2.0 * PI * r / count as f64 * dr * dxa;
                let stagger = unit_hash(2 * (c * 64 + j) as u64);
                for i in 0..count {
                    let mut pos = unit_circle::<D>(2.0 * PI * (i as f64 + stagger) / count as f64) * r;
                    pos[0] = x;
                    particles.push(ParticleKind::Fluid, pos, Vector::<D>::zeros(), mass, density);
                }
            }
            // Wall: rings of slots, as many as the widest ring needs (arc ≤ Δx); the layout
            // puts round(2πr/Δx) of them on the ring and parks the rest.
            for k in 0..layers {
                let offset = (k as f64 + 0.5) * dx;
                let slots = (2.0 * PI * (widest + offset) / dx).ceil() as usize;
                let park = park0 + k as f64 * dx;
                let first = wall.len();
                for _ in 0..slots {
                    let point = WallPoint {
                        index: particles.len(),
                        x,
                        offset,
                        direction: unit_circle::<D>(0.0),
                        ring_count: 0,
                        active: false,
                        park,
                    };
                    particles.push(ParticleKind::Boundary, Vector::<D>::zeros(), Vector::<D>::zeros(), density * dx * dx * dxa, density);
                    wall.push(point);
                }
                rings.push(Ring { x, offset, stagger: unit_hash(2 * (c * 64 + k) as u64 + 1), first, slots, active: usize::MAX });
            }
        }
    }
    if D == 3 {
        layout_rings(&mut rings, &mut wall, wave, 0.0, dx);
        for w in &wall {
            let (pos, vel) = wall_state(w, wave, 0.0);
            particles.positions[w.index] = pos;
            particles.velocities[w.index] = vel;
            particles.masses[w.index] = density * wall_volume(w, wave, 0.0, dx, dxa);
        }
    }
    Ok(Scene { particles, wall, rings, domain, spacing: dx, axial_spacing: dxa })
}

/// A deterministic pseudo-random number in [0, 1) (SplitMix64 of `seed`): the angular offsets
/// of the tube's fluid and wall rings, so that no two neighbouring rings line up.
pub(super) fn unit_hash(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    (z ^ (z >> 31)) as f64 / (u64::MAX as f64 + 1.0)
}

/// Lays the tube's wall rings out for time `t`: round(2πr/Δx) evenly spaced particles on each
/// ring r = h(x, t) + offset, the other slots parked. Only rings whose count changed are
/// touched; returns whether any did (their particles then jump by up to an arc).
pub(super) fn layout_rings<const D: usize>(rings: &mut [Ring], wall: &mut [WallPoint<D>], wave: &Wave, t: f64, dx: f64) -> bool {
    let mut changed = false;
    for ring in rings.iter_mut() {
        let r = wave.h(ring.x, t) + ring.offset;
        let n = ((2.0 * PI * r / dx).round() as usize).clamp(3, ring.slots);
        if n == ring.active {
            continue;
        }
        changed = true;
        ring.active = n;
        for (j, w) in wall[ring.first..ring.first + ring.slots].iter_mut().enumerate() {
            w.active = j < n;
            w.ring_count = n;
            w.direction = if w.active {
                unit_circle::<D>(2.0 * PI * (j as f64 + ring.stagger) / n as f64)
            } else {
                unit_circle::<D>(2.0 * PI * j as f64 / ring.slots as f64)
            };
        }
    }
    changed
}

pub(super) fn wall_state<const D: usize>(w: &WallPoint<D>, wave: &Wave, t: f64) -> (Vector<D>, Vector<D>) {
    if !w.active {
        let mut pos = w.direction * w.park;
        pos[0] = w.x;
        return (pos, Vector::<D>::zeros());
    }
    let mut pos = w.direction * (wave.h(w.x, t) + w.offset);
    pos[0] = w.x;
    (pos, w.direction * wave.dh_dt(w.x, t))
}

pub(super) fn wall_volume<const D: usize>(w: &WallPoint<D>, wave: &Wave, t: f64, dx: f64, dxa: f64) -> f64 {
    if w.ring_count == 0 {
        dx * dxa
    } else {
        2.0 * PI * (wave.h(w.x, t) + w.offset) / w.ring_count as f64 * dx * dxa
    }
}

/// Where [`extrapolate_wall`] finds the fluid around a wall particle: the solver's neighbour
/// list (valid while no wall particle has jumped since it was built), or a cell list of the
/// fluid particles (`fluid[i]` the particle index of the cell list's entry i).
pub(super) enum FluidSearch<'a, const D: usize> {
    Solver,
    Cells(&'a CellList<D>, &'a [usize]),
}

/// Sets the wall particles' densities from the fluid pressure around them (Adami et al.
/// 2012, eq. 27) and their masses to density × current volume.
pub(super) fn extrapolate_wall<const D: usize>(
    solver: &Solver<D, WendlandC2, Morris1997>,
    particles: &mut Particles<D>,
    wall: &[WallPoint<D>],
    wave: &Wave,
    t: f64,
    (dx, dxa): (f64, f64),
    search: FluidSearch<D>,
) {
    let list = solver.neighbour_list();
    let support = solver.kernel.support_radius();
    let eos = solver.eos;
    let domain = solver.domain;
    let (positions, densities, kinds) = (&particles.positions, &particles.densities, &particles.kinds);
    let values: Vec<Option<(f64, f64)>> = wall
        .par_iter()
        .map(|w| {
            if !w.active {
                return None;
            }
            let b = w.index;
            let xb = positions[b];
            let acc = w.direction * wave.d2h_dt2(w.x, t);
            let (mut num, mut den) = (0.0, 0.0);
            let mut add = |f: usize| {
                let r = domain.minimum_image(xb - positions[f]);
                let d = r.norm();
                if d < support {
                    let wk = solver.kernel.value(d);
                    num += (eos.pressure(densities[f]) - densities[f] * acc.dot(&r)) * wk;
                    den += wk;
                }
            };
            match search {
                FluidSearch::Solver => {
                    if list.len() == positions.len() {
                        list.for_each_neighbour(b, |f| {
                            if kinds[f] == ParticleKind::Fluid {
                                add(f);
                            }
                        });
                    }
                }
                FluidSearch::Cells(cells, fluid) => cells.for_each_adjacent_cell(&xb, |cell| {
                    for &i in cell {
                        add(fluid[i as usize]);
                    }
                }),
            }
            let pressure = if den > 0.0 { num / den } else { 0.0 };
            // The Tait inverse needs p > −B; clamp far from it (a cavitating wall is a bug).
            let density = eos.density(pressure.max(-0.5 * eos.stiffness()));
            Some((density, density * wall_volume(w, wave, t, dx, dxa)))
        })
        .collect();
    for (w, value) in wall.iter().zip(values) {
        if let Some((rho, m)) = value {
            particles.densities[w.index] = rho;
            particles.masses[w.index] = m;
        }
    }
}

/// Instantaneous Θ: (1/λ) Σ Vᵢ uₓ,ᵢ over the fluid, over 2ac (channel) or πa²c (tube).
pub(super) fn instantaneous_theta<const D: usize>(particles: &Particles<D>, p: &PumpingParameters) -> f64 {
    let flux: f64 = (0..particles.len())
        .filter(|&i| particles.kinds[i] == ParticleKind::Fluid)
        .map(|i| particles.masses[i] / particles.densities[i] * particles.velocities[i][0])
        .sum::<f64>()
        / p.wavelength();
    let a = MEAN_RADIUS;
    let scale = if D == 2 { 2.0 * a * p.wave_speed() } else { PI * a * a * p.wave_speed() };
    flux / scale
}

/// Fluid particles more than half a spacing outside the wall surface at time `t`.
pub(super) fn escaped_count<const D: usize>(particles: &Particles<D>, wave: &Wave, t: f64, spacing: f64) -> usize {
    (0..particles.len())
        .filter(|&i| {
            particles.kinds[i] == ParticleKind::Fluid
                && transverse(&particles.positions[i]) > wave.h(particles.positions[i][0], t) + 0.5 * spacing
        })
        .count()
}
