//! Errors of the coupled model.

use peristalsis_lsm::LsmError;
use peristalsis_sph::SphError;

/// Bad input: a parameter out of range, or a scene that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CouplingError {
    /// A parameter is out of its documented range.
    #[error("invalid {field} = {value}: {limit}")]
    Invalid {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// The valid range.
        limit: &'static str,
    },
    /// The time step is past a stability limit (docs/model.md §6) and no override was given.
    #[error(
        "time step {time_step} s exceeds the {binding} stability limit {limit:.4e} s{} (set allow_unstable_time_step to override)",
        stiffest(.term)
    )]
    UnstableTimeStep {
        /// Requested time step, s.
        time_step: f64,
        /// Which limit binds.
        binding: &'static str,
        /// Its value, s.
        limit: f64,
        /// The force term with the largest share of that limit (`None` for the liquid's own
        /// SPH limits).
        term: Option<String>,
    },
    /// The fluid part.
    #[error("fluid: {0}")]
    Sph(#[from] SphError),
    /// The membrane part.
    #[error("membrane: {0}")]
    Lsm(#[from] LsmError),
    /// The simulation box.
    #[error("domain: {0}")]
    Domain(#[from] peristalsis_core::DomainError),
    /// A membrane-alone relaxation a scene rule needs (e.g. [`crate::sealed::static_shoulder`])
    /// did not finish.
    #[error("membrane relaxation: {0}")]
    Relaxation(#[from] peristalsis_lsm::StepError),
}

/// Why a step of the coupled world stopped. The run must not continue: the state is not
/// trustworthy (or the configured guard says the physics has left its valid range).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A fluid or membrane value became NaN or infinite.
    #[error("step {step}: {body} particle {particle} has a non-finite {quantity}")]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// `"fluid"` or `"membrane"`.
        body: &'static str,
        /// Particle index within its body.
        particle: usize,
        /// Which quantity.
        quantity: &'static str,
    },
    /// A particle moves faster than the guard allows: the explicit scheme is running away.
    #[error("step {step}: {body} particle {particle} moves at {speed:.3e} m/s, above the guard limit {limit} m/s (runaway: reduce the time step)")]
    Runaway {
        /// Step.
        step: u64,
        /// `"fluid"` or `"membrane"`.
        body: &'static str,
        /// Particle index within its body.
        particle: usize,
        /// Its speed, m/s.
        speed: f64,
        /// The configured limit, m/s.
        limit: f64,
    },
    /// The density error exceeded the guard threshold.
    #[error("step {step}: fluid particle {particle} has a density error {error:.3} above the guard limit {limit}")]
    DensityError {
        /// Step.
        step: u64,
        /// Fluid particle with the largest error.
        particle: usize,
        /// |ρ/ρ₀ − 1|.
        error: f64,
        /// The configured limit.
        limit: f64,
    },
    /// Too much luminal liquid crossed the membrane.
    #[error("step {step}: {leaked} luminal particles ({fraction:.3} of the lumen) crossed the membrane, above the guard limit {limit} (first: fluid particle {particle})")]
    Leak {
        /// Step.
        step: u64,
        /// Number of leaked luminal particles.
        leaked: usize,
        /// Leaked fraction.
        fraction: f64,
        /// The configured limit.
        limit: f64,
        /// One leaked particle.
        particle: usize,
    },
    /// Sealed mode ([`crate::surface::CrossingGuard::sealed`]): a liquid particle crossed the
    /// wall's surface during the step (the swept check of docs/sealed-wall.md §1). A sealed
    /// wall must never be crossed, so this is a bug or a time step past the wall-force limit.
    #[error("step {step}: liquid particle {particle} crossed surface element {element} (membrane particles {corners:?}) at {time_fraction:.3} of the step; a sealed wall must not be crossed")]
    Crossing {
        /// Step.
        step: u64,
        /// Liquid particle.
        particle: usize,
        /// Surface element (a triangle in 3D, a segment in 2D).
        element: usize,
        /// The element's corners (membrane particles).
        corners: Vec<usize>,
        /// When in the step it crossed (linearised), in [0, 1].
        time_fraction: f64,
    },
    /// The SPH solver failed.
    #[error("step {step}: fluid: {source}")]
    Sph {
        /// Step.
        step: u64,
        /// The solver's error.
        source: SphError,
    },
}

impl From<crate::surface::CrossingError> for StepError {
    fn from(e: crate::surface::CrossingError) -> Self {
        StepError::Crossing { step: e.step, particle: e.particle, element: e.element, corners: e.corners, time_fraction: e.time_fraction }
    }
}

/// The message part naming the stiffest term of a limit.
fn stiffest(term: &Option<String>) -> String {
    term.as_ref().map_or(String::new(), |t| format!(" (stiffest term: {t})"))
}
