//! The swept crossing check of one step, and the guard of sealed mode.
//!
//! Over a step every liquid particle and every membrane corner is taken to move on a straight
//! line from its start to its end position (the drift of the velocity Verlet step is exactly
//! that). A particle crosses element e when the signed distance to e's plane changes sign
//! and, at the crossing, its position lies inside the element. The exact moment is a root of
//! a cubic (four moving points coplanar: Provot 1997, Bridson et al. 2002); here the signed
//! distance is **linearised** between its end values, `s(t) ≈ (1 − t) s0 + t s1`, each with
//! its end's unit normal, so `t* = s0/(s0 − s1)`, and the inside test uses the barycentric
//! coordinates of the particle's projection on the element interpolated to t*. The
//! approximation is second order in the element's rotation over the step (exact for a
//! translating element); a particle that crosses twice within one step (an even count) is
//! not seen, and one that crosses within round-off of an edge shared by two elements is
//! reported for both (the inside test's tolerance). The elements tested for a particle are
//! those whose swept box (the bounding box of their start and end corners, grown by the
//! largest displacement of any liquid particle in the step plus 1e-12 m) holds its start
//! position: every element it can cross, found through a bucket grid. Pairs come out sorted
//! by (particle, element).

use crate::surface::mesh::WallSurface;
use crate::surface::pass::{PassInput, SurfacePass};
use peristalsis_core::{Domain, Vector};

/// Tolerance of the inside test on barycentric weights (a crossing exactly through a shared
/// edge counts for both elements rather than for neither).
pub(crate) const INSIDE_TOLERANCE: f64 = 1e-12;

/// A liquid particle that crossed a surface element during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    /// Liquid particle.
    pub particle: usize,
    /// Surface element.
    pub element: usize,
    /// Fraction of the step at which it crossed (linearised), in [0, 1].
    pub time_fraction: f64,
}

/// The liquid particles whose straight path from `liquid_start` to `liquid_end` crosses an
/// element moving linearly from `membrane_start` to `membrane_end` (positions wrapped into
/// `domain`; displacements by minimum image, so each must be below half the box).
pub fn swept_crossings<const D: usize>(
    surface: &WallSurface<D>,
    domain: &Domain<D>,
    liquid_start: &[Vector<D>],
    liquid_end: &[Vector<D>],
    membrane_start: &[Vector<D>],
    membrane_end: &[Vector<D>],
) -> Vec<Crossing> {
    let mut pass = SurfacePass::default();
    let input = PassInput { surface, domain, liquid: liquid_end, membrane: membrane_end };
    pass.run(&input, None, Some((liquid_start, membrane_start)), |_| true);
    pass.crossings
}

/// A liquid particle crossed the wall in sealed mode: a bug, the run stops.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("step {step}: liquid particle {particle} crossed surface element {element} (membrane particles {corners:?}) at {time_fraction:.3} of the step; a sealed wall must not be crossed")]
pub struct CrossingError {
    /// The step.
    pub step: u64,
    /// Liquid particle.
    pub particle: usize,
    /// Surface element.
    pub element: usize,
    /// The element's corners (membrane particles).
    pub corners: Vec<usize>,
    /// When in the step.
    pub time_fraction: f64,
}

/// What a step does with the crossings it found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct CrossingGuard {
    /// Stop on the first crossing (sealed mode). Default false: the count is an observable.
    pub sealed: bool,
}

impl CrossingGuard {
    /// The number of crossings, or in sealed mode the first one as an error.
    pub fn check<const D: usize>(&self, crossings: &[Crossing], surface: &WallSurface<D>, step: u64) -> Result<usize, CrossingError> {
        match crossings.first() {
            Some(c) if self.sealed => Err(CrossingError {
                step,
                particle: c.particle,
                element: c.element,
                corners: surface.elements[c.element].to_vec(),
                time_fraction: c.time_fraction,
            }),
            _ => Ok(crossings.len()),
        }
    }
}
