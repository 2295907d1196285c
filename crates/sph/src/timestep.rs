//! Explicit time-step limits (docs/model.md §6).
//!
//! With the smoothing length ℓ = H/2 (half the support radius):
//! * CFL (acoustic): dt ≤ 0.25 ℓ/(c₀ + |v|max) (Monaghan 1992);
//! * viscous diffusion: dt ≤ 0.125 ℓ²/ν (Morris, Fox & Zhu 1997, eq. 12);
//! * body force: dt ≤ 0.25 √(ℓ/|a|max) (Monaghan 1992).
//!
//! At the paper's scene (H = 0.012566 m, c₀ = 0.5 m/s, |v| ≤ 0.1 m/s) the CFL limit is 2.6e-3 s,
//! 1.3 times the paper's 2e-3 s, as docs/model.md §6 says.

use crate::SphError;
use serde::{Deserialize, Serialize};

/// Which limit binds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    /// Acoustic CFL limit.
    Cfl,
    /// Viscous diffusion limit.
    Viscous,
    /// Body-force (acceleration) limit.
    BodyForce,
}

impl LimitKind {
    /// Human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            LimitKind::Cfl => "CFL",
            LimitKind::Viscous => "viscous",
            LimitKind::BodyForce => "body force",
        }
    }
}

/// The three explicit limits, s (∞ where a limit does not apply).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeStepLimits {
    /// Acoustic CFL limit, s.
    pub cfl: f64,
    /// Viscous diffusion limit, s.
    pub viscous: f64,
    /// Body-force limit, s.
    pub body_force: f64,
}

impl TimeStepLimits {
    /// Limits for support radius `support_radius` (m), sound speed (m/s), max speed (m/s),
    /// kinematic viscosity (m²/s) and max acceleration (m/s²).
    pub fn new(support_radius: f64, sound_speed: f64, max_speed: f64, kinematic_viscosity: f64, max_acceleration: f64) -> Self {
        let l = 0.5 * support_radius;
        let cfl = 0.25 * l / (sound_speed + max_speed);
        let viscous = if kinematic_viscosity > 0.0 { 0.125 * l * l / kinematic_viscosity } else { f64::INFINITY };
        let body_force = if max_acceleration > 0.0 { 0.25 * (l / max_acceleration).sqrt() } else { f64::INFINITY };
        Self { cfl, viscous, body_force }
    }

    /// The binding (smallest) limit and its value, s.
    pub fn binding(&self) -> (LimitKind, f64) {
        let mut best = (LimitKind::Cfl, self.cfl);
        if self.viscous < best.1 {
            best = (LimitKind::Viscous, self.viscous);
        }
        if self.body_force < best.1 {
            best = (LimitKind::BodyForce, self.body_force);
        }
        best
    }

    /// The largest stable time step, s.
    pub fn max_time_step(&self) -> f64 {
        self.binding().1
    }

    /// `Ok` if `dt` is within every limit, else an error naming the binding one.
    pub fn check(&self, dt: f64) -> Result<(), SphError> {
        let (kind, limit) = self.binding();
        if dt.is_finite() && dt > 0.0 && dt <= limit {
            Ok(())
        } else {
            Err(SphError::UnstableTimeStep { time_step: dt, limit, binding: kind.name() })
        }
    }
}
