//! A channel wall that means stretch: a transverse spring from each wall particle to its
//! rest line.
//!
//! The 2D channel's walls ([`crate::ChannelParameters`]) are chains of axial springs only: a
//! uniform transverse load moves a whole wall without stretching any spring, so the strain
//! ε = (|y − y_c| − a)/a is a drift, not a deformation. [`TransverseAnchor`] ties each
//! particle to its rest line `y = y_rest,i` (its initial y) with
//! `F_i = −k_t (y_i − y_rest,i) ŷ`, `E = ½ k_t Σ (y_i − y_rest,i)²` (a Winkler foundation:
//! the wall on an elastic bed, the 2D stand-in for the tube's hoop stiffness). It is an
//! external load (the surrounding tissue), so it does not conserve the wall's momentum,
//! which is the point: a wall can no longer drift.
//!
//! Equilibrium under a uniform pressure p: each particle stands for the wall area
//! `pitch × depth` (2D: the axial pitch times the out-of-plane depth), so
//! `δ = p · pitch · depth / k_t`; the axial springs stay unstretched (the wall translates).
//!
//! Default stiffness rule: the tube ring's breathing stiffness per particle,
//! `k_t = 4 k sin²(π/n)` with `n = 2π a/pitch` the particles a ring of radius a would have
//! at this pitch (`k_t = 4k sin²(pitch/(2a))`; 0.0314 N/m for the paper's k = 0.5 N/m,
//! a = 0.025 m, pitch 2πa/25). A channel wall under a pressure then shows the strain of
//! the tube wall of the same radius under the same pressure (to the ring's polygon factor).

use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{positive, LsmError};
use crate::membrane::{LatticeShape, Membrane};

/// Parameters of [`TransverseAnchor`].
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransverseAnchorParameters {
    /// Transverse stiffness k_t per particle, N/m; `None` (default) = the rule
    /// `4 k sin²(pitch/(2a))` of the module docs. Valid: positive and finite.
    pub stiffness: Option<f64>,
}

impl TransverseAnchorParameters {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), LsmError> {
        match self.stiffness {
            Some(k) => positive("stiffness", k),
            None => Ok(()),
        }
    }
}

/// The transverse restoring law of a 2D channel wall: a [`ForceTerm`] on [`Membrane`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransverseAnchor {
    /// Stiffness k_t, N/m.
    pub stiffness: f64,
    /// Rest y of each particle, m.
    pub rest: Vec<f64>,
}

impl TransverseAnchor {
    /// Anchors every particle of a channel `membrane` to its current y with springs of the
    /// parameters' stiffness, or by the rule from the wall springs' stiffness `spring_stiffness`
    /// (N/m).
    pub fn new<const D: usize>(
        params: &TransverseAnchorParameters,
        membrane: &Membrane<D>,
        spring_stiffness: f64,
    ) -> Result<Self, LsmError> {
        params.validate()?;
        if membrane.layout.shape != LatticeShape::Channel || D < 2 {
            return Err(LsmError::Shape { term: "transverse-anchor", shape: membrane.layout.shape, expected: "channel walls" });
        }
        let stiffness = match params.stiffness {
            Some(k) => k,
            None => {
                positive("spring_stiffness", spring_stiffness)?;
                Self::rule_stiffness(spring_stiffness, membrane.layout.axial_pitch, membrane.reference_radius)
            }
        };
        Ok(Self { stiffness, rest: membrane.positions.iter().map(|x| x[1]).collect() })
    }

    /// The default rule `k_t = 4 k sin²(pitch/(2a))`, N/m.
    pub fn rule_stiffness(spring_stiffness: f64, pitch: f64, half_width: f64) -> f64 {
        4.0 * spring_stiffness * (pitch / (2.0 * half_width)).sin().powi(2)
    }

    /// Transverse displacement of particle `p` from its rest line, m (signed, +y).
    pub fn displacement<const D: usize>(&self, membrane: &Membrane<D>, p: usize) -> f64 {
        membrane.positions[p][1] - self.rest[p]
    }

    /// The equilibrium displacement under a uniform pressure, `p · pitch · depth / k_t`, m.
    pub fn pressure_displacement<const D: usize>(&self, membrane: &Membrane<D>, pressure: f64) -> f64 {
        pressure * membrane.layout.axial_pitch * membrane.layout.depth / self.stiffness
    }

    /// Stored energy ½ k_t Σ (y − y_rest)², J.
    pub fn energy<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        (0..membrane.len()).map(|p| 0.5 * self.stiffness * self.displacement(membrane, p).powi(2)).sum()
    }
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for TransverseAnchor {
    fn name(&self) -> &str {
        "transverse-anchor"
    }

    /// k_t: each particle's spring to its rest line.
    fn max_stiffness(&self, _membrane: &Membrane<D>) -> f64 {
        self.stiffness
    }

    fn add_accelerations(&self, membrane: &Membrane<D>, accelerations: &mut [Vector<D>]) {
        for (p, a) in accelerations.iter_mut().enumerate() {
            a[1] -= self.stiffness * (membrane.positions[p][1] - self.rest[p]) / membrane.masses[p];
        }
    }
}
