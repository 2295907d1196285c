//! Errors of the SPH crate.

use peristalsis_core::DomainError;

/// Everything that can go wrong in the SPH crate, naming the field, particle or limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SphError {
    /// A parameter is outside its documented range.
    #[error("invalid {field} = {value}: {reason}")]
    InvalidParameter {
        /// Field name as in the parameter struct.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: String,
    },
    /// The simulation box is invalid.
    #[error("invalid domain: {0}")]
    Domain(#[from] DomainError),
    /// A periodic axis is too short for the interaction range.
    #[error("periodic axis {axis} has length {length} m, shorter than twice the neighbour cutoff {cutoff} m")]
    PeriodicAxisTooShort {
        /// Axis index.
        axis: usize,
        /// Box length along it, m.
        length: f64,
        /// Neighbour cutoff (support radius plus skin), m.
        cutoff: f64,
    },
    /// Particle arrays of different lengths.
    #[error("particle array `{field}` has {found} entries, expected {expected}")]
    LengthMismatch {
        /// Array name.
        field: &'static str,
        /// Its length.
        found: usize,
        /// The number of particles.
        expected: usize,
    },
    /// A particle's state became non-finite: the run is unstable.
    #[error("step {step}: particle {particle} has a non-finite {quantity} (unstable run: reduce the time step)")]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Particle index.
        particle: usize,
        /// Which quantity (`"position"`, `"velocity"`, `"density"`).
        quantity: &'static str,
    },
    /// A density became zero or negative: the run blew up (typically a time step past the
    /// stability limit).
    #[error("step {step}: particle {particle} has density {density} kg/m³ (unstable run: reduce the time step)")]
    NonPositiveDensity {
        /// Step at which it was detected.
        step: u64,
        /// Particle index.
        particle: usize,
        /// The density, kg/m³.
        density: f64,
    },
    /// The time step exceeds a stability limit.
    #[error("time step {time_step} s exceeds the {binding} limit {limit} s")]
    UnstableTimeStep {
        /// The requested time step, s.
        time_step: f64,
        /// The binding limit, s.
        limit: f64,
        /// Which limit binds (`"CFL"`, `"viscous"`, `"body force"`).
        binding: &'static str,
    },
}
