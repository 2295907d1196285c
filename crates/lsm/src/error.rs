//! Error types: [`LsmError`] for bad input, [`StepError`] for a time step that failed.

use peristalsis_core::DomainError;

/// Why a lattice, a parameter set or an observable request was rejected.
///
/// Every variant names the offending field and the limit it broke, so a scenario file with a
/// bad value gets a message a person can act on instead of a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LsmError {
    /// A real-valued parameter is outside its valid range.
    #[error("{field} = {value}: must be {limit}")]
    Invalid {
        /// Parameter name as it appears in the struct (and the scenario file).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The valid range in words (e.g. "positive and finite").
        limit: &'static str,
    },
    /// A count is below its minimum.
    #[error("{field} = {value}: must be at least {minimum}")]
    TooFew {
        /// Parameter name.
        field: &'static str,
        /// The value given.
        value: usize,
        /// The smallest valid value.
        minimum: usize,
    },
    /// An array does not have one entry per particle.
    #[error("{field} has {len} entries, expected {expected}")]
    Length {
        /// Array name.
        field: &'static str,
        /// Its length.
        len: usize,
        /// The number of particles.
        expected: usize,
    },
    /// A bond or angle refers to a particle that does not exist (or to itself).
    #[error("{field}[{entry}] refers to particle {index}, but there are {particles} particles (and self-bonds are not allowed)")]
    BadIndex {
        /// `"bonds"` or `"angles"`.
        field: &'static str,
        /// Position of the entry in its list.
        entry: usize,
        /// The particle index given.
        index: usize,
        /// Number of particles.
        particles: usize,
    },
    /// A span of rings longer than the membrane.
    #[error("a span of {count} rings was asked for, but the membrane has {rings} rings")]
    RingSpan {
        /// Rings asked for.
        count: usize,
        /// Rings the membrane has.
        rings: usize,
    },
    /// An explicit time step past the stability limit dt < 2/ω_max (docs/model.md §6).
    #[error(
        "{field} = {dt} s exceeds the explicit stability limit {limit} s (2/omega_max); use a smaller step or the implicit integrator"
    )]
    TimeStepAboveLimit {
        /// Parameter name (`"time_step"`).
        field: &'static str,
        /// The time step given, s.
        dt: f64,
        /// The limit, s.
        limit: f64,
    },
    /// A pressure above which a ring of Hookean springs has no equilibrium (it bursts).
    #[error("pressure = {pressure} Pa: a ring of these springs bursts above {limit} Pa (no equilibrium radius)")]
    NoEquilibrium {
        /// The pressure asked for, Pa.
        pressure: f64,
        /// The burst pressure, Pa.
        limit: f64,
    },
    /// A force term was given a lattice of a shape it does not apply to.
    #[error("{term} applies to {expected}, not to a {shape:?} lattice")]
    Shape {
        /// The force term (its `name()`).
        term: &'static str,
        /// The lattice's shape.
        shape: crate::shape::LatticeShape,
        /// The shapes it applies to, in words.
        expected: &'static str,
    },
    /// The simulation box could not be built.
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// A validation run failed while stepping.
    #[error("validation run failed: {0}")]
    Step(#[from] StepError),
}

/// Why a time step failed. The membrane is left as it was at the failed checkpoint.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A position or velocity became NaN or infinite.
    #[error("step {step}: particle {particle} has a non-finite position or velocity")]
    NonFinite {
        /// The step that produced it (1 = the first step taken).
        step: u64,
        /// The first offending particle.
        particle: usize,
    },
    /// A bond stretched past the runaway limit: the explicit scheme is diverging.
    #[error("step {step}: a bond of particle {particle} is stretched to {stretch:.3e} x its rest length (limit {limit}); the time step is likely past the stability limit")]
    Runaway {
        /// The step that produced it.
        step: u64,
        /// The first particle of the most stretched bond.
        particle: usize,
        /// Bond length over rest length.
        stretch: f64,
        /// The configured `max_stretch`.
        limit: f64,
    },
    /// The sparse linear solve of the implicit step failed.
    #[error("step {step}: sparse linear solve failed: {reason}")]
    LinearSolve {
        /// The step.
        step: u64,
        /// What faer reported.
        reason: String,
    },
    /// The integrator's scratch does not match the membrane (built for another one).
    #[error("step {step}: integrator was built for {expected} particles, the membrane has {particles}")]
    SizeMismatch {
        /// The step.
        step: u64,
        /// Particles the integrator was built for.
        expected: usize,
        /// Particles the membrane has.
        particles: usize,
    },
}

/// Checks that `value` is positive and finite.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), LsmError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LsmError::Invalid { field, value, limit: "positive and finite" })
    }
}

/// Checks that `value` is non-negative and finite.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<(), LsmError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(LsmError::Invalid { field, value, limit: "non-negative and finite" })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<(), LsmError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LsmError::Invalid { field, value, limit: "finite" })
    }
}

/// Checks a count against its minimum.
pub(crate) fn at_least(field: &'static str, value: usize, minimum: usize) -> Result<(), LsmError> {
    if value >= minimum {
        Ok(())
    } else {
        Err(LsmError::TooFew { field, value, minimum })
    }
}

/// Checks a runaway stretch limit: finite and above 1 (bond length over rest length).
pub(crate) fn stretch_limit(value: f64) -> Result<(), LsmError> {
    if value.is_finite() && value > 1.0 {
        Ok(())
    } else {
        Err(LsmError::Invalid { field: "max_stretch", value, limit: "finite and above 1" })
    }
}
