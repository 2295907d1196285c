//! The statics rule's occlusion depth, computed once per distinct tube.
//!
//! [`statics_occlusion_fraction`](super::statics_occlusion_fraction) relaxes the membrane up
//! to 13 times (seconds of one core on the paper tube, docs/sealed-wall.md §2); a sweep, a training or `reproduce`
//! builds the same sealed tube many times, often on several threads at once. The result is a
//! pure function of its inputs, so [`OcclusionCache`] keeps it under a 128-bit FNV-1a digest
//! of every input the search reads, bit for bit:
//!
//! * the membrane: positions, velocities, masses, periodic images, bonds, angles, box, ring
//!   layout, axis, reference radius, clock;
//! * the springs (both laws, the bending stiffness), the lumen support's parameters;
//! * the actuator fields the held section reads (section rings, force, position; the search
//!   sets the rest itself);
//! * the search's arguments (ring behind the section, tolerance, lower end) and constants
//!   (drag, steps, bracket, upper end, the relaxation's Verlet parameters).
//!
//! Equal digests give the value computed the first time, bit for bit (a hit is the stored
//! f64); any changed input gives another digest (a miss, 2⁻¹²⁸ collision odds per pair).
//! The cache lives for the process ([`OcclusionCache::shared`], what [`seal`](super::seal)
//! uses) and is not written to disk: the digest cannot see the code that computes the value,
//! so an on-disk entry would outlive a change to the relaxation (docs/decisions.md "The
//! statics search cached per tube").
//!
//! Concurrency: a search runs under its entry's own lock, so a second thread asking for the
//! same tube waits for the first one's result instead of repeating it; other tubes proceed.
//! The search itself runs no parallel work (the membrane relaxation is serial), so a
//! waiting rayon worker cannot be asked to re-enter it.
//!
//! Reference: G. Fowler, L. C. Noll, K.-P. Vo, D. Eastlake, "The FNV Non-Cryptographic Hash
//! Algorithm", IETF draft-eastlake-fnv (FNV-1a, 128-bit offset basis and prime).

use super::{ShoulderParts, SHOULDER_DRAG, SHOULDER_STEPS, STATICS_BRACKET, STATICS_UPPER};
use crate::{CouplingError, World};
use peristalsis_core::Vector;
use peristalsis_lsm::{Angle, Bond, Hookean, LumenParameters, Membrane, RadialAxis, RingLayout, SpringNetwork, VerletParameters};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};

/// Occlusion depths r_occ/R of the statics rule by the digest of their inputs (see the
/// module docs).
#[derive(Debug, Default)]
pub struct OcclusionCache {
    entries: Mutex<HashMap<u128, Arc<Mutex<Option<f64>>>>>,
    searches: AtomicUsize,
}

impl OcclusionCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The process's cache, the one [`seal`](super::seal) and
    /// [`statics_occlusion_fraction`](super::statics_occlusion_fraction) use.
    pub fn shared() -> &'static Self {
        static SHARED: OnceLock<OcclusionCache> = OnceLock::new();
        SHARED.get_or_init(Self::new)
    }

    /// Number of depths held.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(PoisonError::into_inner).values().filter(|e| e.lock().is_ok_and(|v| v.is_some())).count()
    }

    /// Whether no depth is held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How many searches this cache has run (its misses).
    pub fn searches(&self) -> usize {
        self.searches.load(Ordering::Relaxed)
    }

    /// Whether the depth for the inputs of `key` is held.
    pub fn contains(&self, key: u128) -> bool {
        let entry = self.entries.lock().unwrap_or_else(PoisonError::into_inner).get(&key).cloned();
        entry.is_some_and(|e| e.lock().unwrap_or_else(PoisonError::into_inner).is_some())
    }

    /// [`statics_occlusion_fraction`](super::statics_occlusion_fraction) of `world` through
    /// this cache: the held depth for its inputs, or the search's (then held).
    pub fn statics_occlusion_fraction<const D: usize, K: Kernel, V: Viscosity>(
        &self,
        world: &World<D, K, V>,
        behind: usize,
        tolerance: f64,
        lower: f64,
    ) -> Result<f64, CouplingError> {
        self.statics(&ShoulderParts::of_world(world)?, behind, tolerance, lower)
    }

    /// The digest the search of `world` with these arguments is held under (an error where
    /// the world has no statics search: no lumen support).
    pub fn key<const D: usize, K: Kernel, V: Viscosity>(
        world: &World<D, K, V>,
        behind: usize,
        tolerance: f64,
        lower: f64,
    ) -> Result<u128, CouplingError> {
        Ok(digest(&ShoulderParts::of_world(world)?, behind, tolerance, lower))
    }

    /// The statics rule's depth for `parts`: the held one, or the search's (then held). An
    /// error is returned and not held (the next call searches again).
    pub(super) fn statics<const D: usize>(
        &self,
        parts: &ShoulderParts<'_, D>,
        behind: usize,
        tolerance: f64,
        lower: f64,
    ) -> Result<f64, CouplingError> {
        let key = digest(parts, behind, tolerance, lower);
        let entry = self.entries.lock().unwrap_or_else(PoisonError::into_inner).entry(key).or_default().clone();
        let mut value = entry.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(v) = *value {
            return Ok(v);
        }
        self.searches.fetch_add(1, Ordering::Relaxed);
        let v = parts.statics(behind, tolerance, lower)?;
        *value = Some(v);
        Ok(v)
    }
}

/// The digest of every input of the statics search of `parts` (see the module docs).
pub(super) fn digest<const D: usize>(parts: &ShoulderParts<'_, D>, behind: usize, tolerance: f64, lower: f64) -> u128 {
    let mut h = Fnv::new();
    h.bytes(b"statics-occlusion-fraction/1");
    membrane(&mut h, parts.membrane);
    let SpringNetwork { law: Hookean { stiffness }, shear_law: Hookean { stiffness: shear }, bending_stiffness } = parts.springs;
    h.floats(&[*stiffness, *shear, *bending_stiffness]);
    let a = parts.actuator;
    h.usize(a.section_rings);
    h.floats(&[a.force, a.position]);
    let LumenParameters { minimum_lumen_fraction, design_force, shape_stiffness, damping_ratio } = parts.lumen;
    h.floats(&[*minimum_lumen_fraction, *design_force, *damping_ratio]);
    h.option(*shape_stiffness);
    h.usize(behind);
    h.floats(&[tolerance, lower, SHOULDER_DRAG, STATICS_BRACKET, STATICS_UPPER]);
    h.u64(SHOULDER_STEPS);
    let VerletParameters { time_step, damping_rate: _, max_stretch, check_interval, enforce_stability_limit } = VerletParameters::default();
    h.floats(&[time_step, max_stretch]);
    h.u64(check_interval);
    h.bytes(&[u8::from(enforce_stability_limit)]);
    h.finish()
}

fn membrane<const D: usize>(h: &mut Fnv, m: &Membrane<D>) {
    // Every field by name: a field added to the membrane fails to compile here until it is
    // hashed (or said not to be an input).
    let Membrane { positions, velocities, masses, images, bonds, angles, domain, layout, axis, reference_radius, time, steps } = m;
    h.usize(positions.len());
    for x in positions.iter().chain(velocities) {
        h.vector(x);
    }
    h.floats(masses);
    for i in images {
        for &k in i {
            h.bytes(&k.to_le_bytes());
        }
    }
    h.usize(bonds.len());
    for Bond { i, j, rest_length, kind } in bonds {
        h.usize(*i);
        h.usize(*j);
        h.floats(&[*rest_length]);
        h.bytes(&[*kind as u8]);
    }
    h.usize(angles.len());
    for Angle { i, j, k, rest_angle } in angles {
        h.usize(*i);
        h.usize(*j);
        h.usize(*k);
        h.floats(&[*rest_angle]);
    }
    h.vector(&domain.lower);
    h.vector(&domain.upper);
    h.bytes(&domain.periodic.map(u8::from));
    let RingLayout { shape, rings, particles_per_ring, axial_pitch, axial_origin, depth, periodic } = layout;
    h.bytes(&[*shape as u8, u8::from(*periodic)]);
    h.usize(*rings);
    h.usize(*particles_per_ring);
    h.floats(&[*axial_pitch, *axial_origin, *depth]);
    match axis {
        RadialAxis::AlongX { point } => {
            h.bytes(&[0]);
            h.vector(point);
        }
        RadialAxis::Point { centre } => {
            h.bytes(&[1]);
            h.vector(centre);
        }
    }
    h.floats(&[*reference_radius, *time]);
    h.u64(*steps);
}

/// FNV-1a, 128 bits (see the module docs' reference).
struct Fnv(u128);

impl Fnv {
    const OFFSET: u128 = 0x6c62272e07bb014262b821756295c58d;
    const PRIME: u128 = 0x0000000001000000000000000000013b;

    fn new() -> Self {
        Self(Self::OFFSET)
    }

    fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u128::from(b)).wrapping_mul(Self::PRIME);
        }
    }

    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }

    fn usize(&mut self, v: usize) {
        self.u64(v as u64);
    }

    /// Each value's bit pattern (so −0 and 0, or two NaNs, are told apart).
    fn floats(&mut self, values: &[f64]) {
        for v in values {
            self.u64(v.to_bits());
        }
    }

    fn option(&mut self, v: Option<f64>) {
        match v {
            Some(v) => {
                self.bytes(&[1]);
                self.floats(&[v]);
            }
            None => self.bytes(&[0]),
        }
    }

    fn vector<const D: usize>(&mut self, x: &Vector<D>) {
        self.floats(x.as_slice());
    }

    fn finish(&self) -> u128 {
        self.0
    }
}
