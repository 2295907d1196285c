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
//! reported for both (the inside test's tolerance). Pairs come out sorted by (particle,
//! element).

use crate::surface::geometry::{projected_weights, scaled_normal};
use crate::surface::grid::ElementGrid;
use crate::surface::mesh::WallSurface;
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

/// Tolerance of the inside test on barycentric weights (a crossing exactly through a shared
/// edge counts for both elements rather than for neither).
const INSIDE_TOLERANCE: f64 = 1e-12;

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
    let moves = |e: usize| -> ([Vector<D>; D], [Vector<D>; D]) {
        let c0 = surface.corners(e, membrane_start, domain);
        let idx = &surface.elements[e];
        let c1 = std::array::from_fn(|k| c0[k] + domain.minimum_image(membrane_end[idx[k]] - membrane_start[idx[k]]));
        (c0, c1)
    };
    let reach = liquid_start.iter().zip(liquid_end).map(|(a, b)| domain.minimum_image(b - a).norm()).fold(0.0, f64::max);
    let grid = ElementGrid::build(surface.len(), domain, reach + 1e-12, |e| {
        let (c0, c1) = moves(e);
        let lo = c0.iter().chain(c1.iter()).fold(c0[0], |m, x| m.inf(x));
        let hi = c0.iter().chain(c1.iter()).fold(c0[0], |m, x| m.sup(x));
        (lo, hi)
    });
    liquid_start
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, x0)| {
            let dx = domain.minimum_image(liquid_end[i] - x0);
            let grid = &grid;
            grid.candidates(x0).iter().filter_map(move |&e| {
                let e = e as usize;
                let (c0, c1) = moves(e);
                // The particle's image next to the element's first corner.
                let p0 = c0[0] + domain.minimum_image(x0 - c0[0]);
                let p1 = p0 + dx;
                let (n0, n1) = (scaled_normal(&c0), scaled_normal(&c1));
                let (l0, l1) = (n0.norm(), n1.norm());
                if l0 == 0.0 || l1 == 0.0 {
                    return None;
                }
                let s0 = n0.dot(&(p0 - c0[0])) / l0;
                let s1 = n1.dot(&(p1 - c1[0])) / l1;
                let product = s0 * s1;
                if product.is_nan() || product >= 0.0 {
                    return None;
                }
                let t = s0 / (s0 - s1);
                let p = p0 + dx * t;
                let c: [Vector<D>; D] = std::array::from_fn(|k| c0[k] + (c1[k] - c0[k]) * t);
                let w = projected_weights(&p, &c)?;
                w.iter().all(|&w| w >= -INSIDE_TOLERANCE).then_some(Crossing { particle: i, element: e, time_fraction: t })
            })
        })
        .collect()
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
