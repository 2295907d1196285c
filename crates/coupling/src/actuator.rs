//! The peristaltic actuator (docs/model.md §3).
//!
//! A propulsive segment of `section_rings` rings starts at the axial position x_c, which
//! moves at the wave speed and wraps around the periodic tube: x_c += v_WAVE·dt. Every
//! particle of those rings feels a force f toward the tube axis (the centre line of a 2D
//! channel). The receiving segment is the next `section_rings` rings ahead of the wave.
//! Rings are identified by their index (the lattice is Lagrangian), and ring r owns the
//! axial interval [x₀ + r·pitch, x₀ + (r + 1)·pitch) of the undeformed tube.
//!
//! **Bounded occlusion** (sealed mode only; off in the paper's model): with
//! `occlusion_fraction = Some(φ)` a particle at distance r from the axis is pushed only while
//! r > r_occ = φ·R, so the contraction closes the lumen to r_occ and no further: the
//! partially occlusive contraction of Shapiro, Jaffrin & Weinberg (1969, *J. Fluid Mech.*
//! 37:799), whose minimum gap lets liquid flow back through the contracted section. The
//! rule for φ is [`crate::sealed::statics_occlusion_fraction`]; why: docs/decisions.md
//! "Rings that reopen: the full case".

use crate::CouplingError;
use peristalsis_core::{paper, ForceTerm, Vector};
use peristalsis_lsm::Membrane;
use serde::{Deserialize, Serialize};

/// The moving contraction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeristalticActuator {
    /// Rings in the propulsive (and the receiving) segment. Default 10 (ΔL = 0.063 m); range ≥ 1.
    pub section_rings: usize,
    /// Force on each particle of the propulsive segment toward the axis, N. Default 1e-3;
    /// range [0, 1].
    pub force: f64,
    /// Wave speed v_WAVE, m/s. Default 0; range [−1, 1] (a controller changes it between steps).
    pub wave_speed: f64,
    /// Start x_c of the propulsive segment, m (wrapped into the tube). Default 0.
    pub position: f64,
    /// Whether the force is applied (off during settling). Default true.
    pub enabled: bool,
    /// Bounded occlusion: the push on a particle stops once its distance from the axis is at
    /// most this fraction of the reference radius R, r_occ = fraction·R. Default `None` (the
    /// paper's actuator pushes all the way to the axis; not serialised when `None`, so the
    /// paper model's files are unchanged). Valid: (0, 1). The sealed mode sets it by the
    /// statics rule ([`crate::sealed::statics_occlusion_fraction`]; docs/decisions.md "Rings
    /// that reopen: the full case").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occlusion_fraction: Option<f64>,
    /// Sub-pitch section: the rear ring is pushed with the fraction of it the section still
    /// covers and the ring ahead of the front with the fraction it already covers (so the
    /// total push is `section_rings·f` at any position and no ring is released or taken at
    /// once). Default false (the paper's actuator pushes whole rings; not serialised when
    /// false). The sealed mode turns it on ([`crate::sealed::SealOptions::sub_pitch`];
    /// docs/decisions.md "Rings that reopen: the full case").
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sub_pitch: bool,
}

impl Default for PeristalticActuator {
    fn default() -> Self {
        Self {
            section_rings: paper::SECTION_RINGS,
            force: paper::CONTRACTION_FORCE,
            wave_speed: 0.0,
            position: 0.0,
            enabled: true,
            occlusion_fraction: None,
            sub_pitch: false,
        }
    }
}

impl PeristalticActuator {
    /// Checks the fields against their ranges for a membrane of `rings` rings.
    pub fn validate(&self, rings: usize) -> Result<(), CouplingError> {
        if self.section_rings == 0 || 2 * self.section_rings > rings {
            return Err(CouplingError::Invalid {
                field: "actuator.section_rings",
                value: self.section_rings as f64,
                limit: "must be ≥ 1 and leave room for the receiving segment (2·section_rings ≤ rings)",
            });
        }
        if !(self.force.is_finite() && (0.0..=1.0).contains(&self.force)) {
            return Err(CouplingError::Invalid { field: "actuator.force", value: self.force, limit: "must lie in [0, 1] N" });
        }
        if !(self.wave_speed.is_finite() && self.wave_speed.abs() <= 1.0) {
            return Err(CouplingError::Invalid {
                field: "actuator.wave_speed", value: self.wave_speed, limit: "must lie in [−1, 1] m/s"
            });
        }
        if let Some(f) = self.occlusion_fraction {
            if !(f.is_finite() && f > 0.0 && f < 1.0) {
                return Err(CouplingError::Invalid { field: "actuator.occlusion_fraction", value: f, limit: "must lie in (0, 1)" });
            }
        }
        if !self.position.is_finite() {
            return Err(CouplingError::Invalid { field: "actuator.position", value: self.position, limit: "must be finite (m)" });
        }
        Ok(())
    }

    /// First ring of the propulsive segment.
    pub fn propulsive_ring<const D: usize>(&self, membrane: &Membrane<D>) -> usize {
        let l = &membrane.layout;
        let r = ((self.position - l.axial_origin) / l.axial_pitch).floor();
        (r.rem_euclid(l.rings as f64) as usize) % l.rings
    }

    /// First ring of the receiving segment (ahead of the wave; behind it for v_WAVE < 0).
    pub fn receiving_ring<const D: usize>(&self, membrane: &Membrane<D>) -> usize {
        let rings = membrane.layout.rings;
        let start = self.propulsive_ring(membrane);
        if self.wave_speed >= 0.0 {
            (start + self.section_rings) % rings
        } else {
            (start + rings - self.section_rings) % rings
        }
    }

    /// Moves the wave by `wave_speed·dt`, wrapping around a tube of `rings` rings.
    pub fn advance<const D: usize>(&mut self, membrane: &Membrane<D>, dt: f64) {
        let l = &membrane.layout;
        let length = l.rings as f64 * l.axial_pitch;
        self.position = l.axial_origin + (self.position + self.wave_speed * dt - l.axial_origin).rem_euclid(length);
    }
}

/// The contraction as a force term of the wall: a_p −= f r̂_p/m_p for every particle p of the
/// propulsive segment (r̂_p its unit radial vector), nothing while disabled.
impl<const D: usize> ForceTerm<D, Membrane<D>> for PeristalticActuator {
    fn name(&self) -> &str {
        "peristaltic-actuator"
    }

    /// 0: a push of fixed magnitude toward the axis (switched off past r_occ, not a spring).
    fn max_stiffness(&self, _membrane: &Membrane<D>) -> f64 {
        0.0
    }

    fn add_accelerations(&self, membrane: &Membrane<D>, acc: &mut [Vector<D>]) {
        if !self.enabled || self.force == 0.0 {
            return;
        }
        let ppr = membrane.layout.particles_per_ring;
        let rings = membrane.layout.rings;
        let start = self.propulsive_ring(membrane);
        let r_occ = self.occlusion_fraction.map_or(0.0, |f| f * membrane.reference_radius);
        let l = &membrane.layout;
        // The part of the rear ring the section has left (0 for whole rings).
        let left = if self.sub_pitch { ((self.position - l.axial_origin) / l.axial_pitch).rem_euclid(1.0) } else { 0.0 };
        let extra = usize::from(self.sub_pitch);
        for k in 0..self.section_rings + extra {
            let ring = (start + k) % rings;
            let weight = match k {
                0 => 1.0 - left,
                k if k == self.section_rings => left,
                _ => 1.0,
            };
            for p in ring * ppr..(ring + 1) * ppr {
                let radial = membrane.axis.radial_vector(&membrane.positions[p]);
                let r = radial.norm();
                // A particle on the axis has no inward direction: the ring is closed there.
                // With a bounded occlusion the push stops at r_occ.
                if r > r_occ {
                    acc[p] -= radial * (weight * self.force / (r * membrane.masses[p]));
                }
            }
        }
    }
}
