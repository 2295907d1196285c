//! The coupled world's parameters ([`WorldParameters`]): the time step, the laws and switches
//! of the interactions, the guard, the sealed wall's options.

use crate::contact::CosineContact;
use crate::guard::GuardParameters;
use crate::surface::{CrossingGuard, SurfaceContactParameters};
use crate::CouplingError;
use peristalsis_core::paper;
use peristalsis_lsm::{LumenParameters, TransverseAnchorParameters};
use serde::{Deserialize, Serialize};

/// Parameters of the coupled world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldParameters {
    /// Time step, s. Default 2e-3 (the paper); range (0, ∞), checked against the limits.
    pub time_step: f64,
    /// Fluid–membrane contact. Default A = 2e-6 J, r_c = 6e-3 m.
    pub contact: CosineContact,
    /// Membrane–membrane repulsion between non-bonded particles (docs/model.md §1.3), or none.
    /// Default: the same form as the contact.
    pub membrane_repulsion: Option<CosineContact>,
    /// Axial anchor: a spring of this stiffness (N/m) ties each membrane particle's axial
    /// position to its initial one (the mesentery). Default 0 (off, as the paper).
    pub anchor_stiffness: f64,
    /// Stability guard.
    pub guard: GuardParameters,
    /// Run even if the time step is past a stability limit. Default false.
    pub allow_unstable_time_step: bool,
    /// 2D only: the out-of-plane depth a particle stands for, m (a fluid particle's 3D mass
    /// is m·depth, so the contact, given in N, makes the same accelerations as in 3D).
    /// Ignored in 3D. Default 6.2832e-3 (the paper's pitch).
    pub depth: f64,
    /// The sealed wall's surface contact (docs/sealed-wall.md §1): when set, the
    /// wall is its surface ([`WallSurface::from_membrane`]) and the liquid feels the
    /// [`WallForceLaw`] of these parameters (law from the heaviest liquid particle's 3D mass)
    /// **in place of** the cosine `contact`. Default `None` (the paper's model, unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceContactParameters>,
    /// What a step does with the liquid particles its swept check finds crossing the wall
    /// (docs/sealed-wall.md §1, "The swept crossing check"): counted in
    /// [`StepStats::crossings`]; with `sealed = true` the first one stops the run with
    /// [`StepError::Crossing`]. Default: count only.
    #[serde(default, skip_serializing_if = "is_count_only")]
    pub crossing_guard: CrossingGuard,
    /// Run the swept crossing check even without a `surface` (the paper's model: its
    /// crossings become an observable). The check runs whenever `surface` is set or the guard
    /// is sealed; otherwise only with this flag, for its cost on the paper scene (measured in
    /// docs/sealed-wall.md §4, "The step"). Default false ([`StepStats::crossings`] then stays 0).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub count_crossings: bool,
    /// Rings that reopen (docs/sealed-wall.md §2): [`LumenSupport`] from these parameters and
    /// the wall's axial spring stiffness, added to the wall's terms after the anchor. Tubes
    /// and 2D rings only. Default `None` (off, as the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lumen: Option<LumenParameters>,
    /// A channel wall that means stretch (docs/sealed-wall.md §3): [`TransverseAnchor`] from
    /// these parameters (stiffness rule from the wall's spring stiffness), added to the wall's
    /// terms after the anchor (and the lumen support). Channels only. Default `None` (off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transverse_anchor: Option<TransverseAnchorParameters>,
}

fn is_count_only(guard: &CrossingGuard) -> bool {
    !guard.sealed
}

impl Default for WorldParameters {
    fn default() -> Self {
        Self {
            time_step: paper::TIME_STEP,
            contact: CosineContact::default(),
            membrane_repulsion: Some(CosineContact::default()),
            anchor_stiffness: 0.0,
            guard: GuardParameters::default(),
            allow_unstable_time_step: false,
            depth: paper::LATTICE_PITCH,
            surface: None,
            crossing_guard: CrossingGuard::default(),
            count_crossings: false,
            lumen: None,
            transverse_anchor: None,
        }
    }
}

impl WorldParameters {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.time_step.is_finite() && self.time_step > 0.0) {
            return Err(CouplingError::Invalid { field: "time_step", value: self.time_step, limit: "must be positive (s)" });
        }
        self.contact.validate("contact")?;
        if let Some(c) = &self.membrane_repulsion {
            c.validate("membrane_repulsion")?;
        }
        if !(self.anchor_stiffness.is_finite() && self.anchor_stiffness >= 0.0) {
            return Err(CouplingError::Invalid { field: "anchor_stiffness", value: self.anchor_stiffness, limit: "must be ≥ 0 (N/m)" });
        }
        if self.guard.max_density_error.is_nan() || self.guard.max_density_error <= 0.0 {
            return Err(CouplingError::Invalid {
                field: "guard.max_density_error",
                value: self.guard.max_density_error,
                limit: "must be positive",
            });
        }
        if self.guard.max_speed.is_nan() || self.guard.max_speed <= 0.0 {
            return Err(CouplingError::Invalid { field: "guard.max_speed", value: self.guard.max_speed, limit: "must be positive (m/s)" });
        }
        if !(0.0..=1.0).contains(&self.guard.max_leak_fraction) {
            return Err(CouplingError::Invalid {
                field: "guard.max_leak_fraction",
                value: self.guard.max_leak_fraction,
                limit: "must lie in [0, 1]",
            });
        }
        if !(self.depth.is_finite() && self.depth > 0.0) {
            return Err(CouplingError::Invalid { field: "depth", value: self.depth, limit: "must be positive (m)" });
        }
        if let Some(s) = &self.surface {
            s.validate()?;
        }
        if let Some(l) = &self.lumen {
            l.validate()?;
        }
        if let Some(t) = &self.transverse_anchor {
            t.validate()?;
        }
        Ok(())
    }
}
