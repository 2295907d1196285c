//! The sealed wall's surface work of one step in one pass: the contact hits of
//! [`SurfaceContact::hits`] and the crossings of [`swept_crossings`](super::swept_crossings)
//! from one element grid and one sweep over the liquid.
//!
//! Both searches ask "which elements are near this liquid particle": the contact at its end
//! position (elements within the range r0), the swept check along its path from the start
//! position (elements whose swept box, grown by the particle's reach, holds the start). One
//! grid whose boxes hold both (the swept box grown by twice the largest displacement, so it
//! can be queried at the end position, and the contact box, shifted into the same periodic
//! image) lists, in each cell, a superset of either search's candidates, ascending; each
//! candidate then passes its own search's test exactly as the separate searches test it:
//! the contact's box test and nearest point in the end frame of the element, the crossing
//! test on the swept corners. Per element, the corners, normals and boxes are computed once
//! per step instead of once per (particle, candidate) pair. The grid's boxes are grown by a
//! skin and the grid is kept between steps while every element's box of the step still lies
//! inside the one it was listed with (checked each step, element by element), so it lists
//! a superset of each cell's candidates without being rebuilt every step.
//!
//! The results are those of the two separate searches, bit for bit: the hits in particle
//! order (ties to the lowest element, as the candidates ascend), the crossings sorted by
//! (particle, element). Work is split into fixed chunks of particles whose outputs are
//! concatenated in chunk order, so it does not depend on the thread count.

use crate::surface::geometry::{closest_point, projected_weights, scaled_normal};
use crate::surface::grid::ElementGrid;
use crate::surface::mesh::WallSurface;
use crate::surface::sweep::INSIDE_TOLERANCE;
use crate::surface::{Crossing, SurfaceContact, SurfaceHit};
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

/// Liquid particles per parallel work unit.
const CHUNK: usize = 512;

/// One element at one step: corners and boxes of both searches.
#[derive(Debug, Clone, Copy)]
struct Element<const D: usize> {
    /// Corners now, next to the first (the contact's frame).
    now: [Vector<D>; D],
    /// The contact's box: `now` grown by r0.
    contact_box: (Vector<D>, Vector<D>),
    /// Corners at the start and the end of the step in the start frame (the swept check's).
    start: [Vector<D>; D],
    end: [Vector<D>; D],
    /// The swept box: `start` and `end` grown by the largest displacement (+ [`SWEPT_MARGIN`]).
    swept_box: (Vector<D>, Vector<D>),
    /// Scaled normals at the start and the end, and their lengths.
    normals: [Vector<D>; 2],
    lengths: [f64; 2],
}

/// The positions a pass reads: the liquid and the membrane now (the end of the step), the
/// surface and the box.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PassInput<'a, const D: usize> {
    pub(crate) surface: &'a WallSurface<D>,
    pub(crate) domain: &'a Domain<D>,
    pub(crate) liquid: &'a [Vector<D>],
    pub(crate) membrane: &'a [Vector<D>],
}

/// Kept between steps: the elements, the grid and the per-chunk outputs.
#[derive(Debug, Default)]
pub(crate) struct SurfacePass<const D: usize> {
    elements: Vec<Element<D>>,
    grid: ElementGrid<D>,
    chunks: Vec<(Vec<SurfaceHit<D>>, Vec<Crossing>)>,
    /// Grid builds so far (the grid is kept between passes while it covers the boxes).
    pub(crate) grid_builds: u64,
    /// The contact hits of the last pass, particle order.
    pub(crate) hits: Vec<SurfaceHit<D>>,
    /// The crossings of the last pass, sorted by (particle, element).
    pub(crate) crossings: Vec<Crossing>,
}

impl<const D: usize> SurfacePass<D> {
    /// One pass over the liquid particles `keep` accepts: with `contact`, its hits at the
    /// positions of `input`; with `sweep = (liquid_start, membrane_start)`, the crossings of
    /// the straight moves from there to `input`'s positions. Results in `hits`, `crossings`.
    pub(crate) fn run(
        &mut self,
        input: &PassInput<'_, D>,
        contact: Option<&SurfaceContact>,
        sweep: Option<(&[Vector<D>], &[Vector<D>])>,
        keep: impl Fn(usize) -> bool + Sync,
    ) {
        let PassInput { surface, domain, liquid, membrane: mpos } = *input;
        let range = contact.map_or(0.0, |c| c.law.range);
        let reach =
            sweep.map_or(0.0, |(start, _)| start.iter().zip(liquid).map(|(a, b)| domain.minimum_image(b - a).norm()).fold(0.0, f64::max));
        self.elements.resize_with(surface.len(), Element::empty);
        self.elements.par_iter_mut().enumerate().for_each(|(e, el)| {
            let now = surface.corners(e, mpos, domain);
            let lo = now.iter().fold(now[0], |m, x| m.inf(x));
            let hi = now.iter().fold(now[0], |m, x| m.sup(x));
            el.now = now;
            el.contact_box = (lo.add_scalar(-range), hi.add_scalar(range));
            if let Some((_, membrane_start)) = sweep {
                let start = surface.corners(e, membrane_start, domain);
                let idx = &surface.elements[e];
                let end: [Vector<D>; D] = std::array::from_fn(|k| start[k] + domain.minimum_image(mpos[idx[k]] - membrane_start[idx[k]]));
                let lo = start.iter().chain(end.iter()).fold(start[0], |m, x| m.inf(x));
                let hi = start.iter().chain(end.iter()).fold(start[0], |m, x| m.sup(x));
                let margin = reach + SWEPT_MARGIN;
                el.swept_box = (lo.add_scalar(-margin), hi.add_scalar(margin));
                el.normals = [scaled_normal(&start), scaled_normal(&end)];
                el.lengths = [el.normals[0].norm(), el.normals[1].norm()];
                el.start = start;
                el.end = end;
            }
        });
        let elements = &self.elements;
        let grid_box = |e: usize| {
            let el = &elements[e];
            match (contact, sweep) {
                (_, None) => el.contact_box,
                (None, Some(_)) => el.swept_box,
                // The swept box grown by another reach (queried at the end position, at most
                // `reach` from the start) and the contact box moved into the start frame (the
                // frames differ by whole periods where the first corner wrapped during the
                // step; 1e-9 m more for the round-off of that shift).
                (Some(_), Some(_)) => {
                    let shift = el.end[0] - el.now[0];
                    let (lo, hi) = (el.swept_box.0.add_scalar(-reach), el.swept_box.1.add_scalar(reach));
                    let (clo, chi) = (el.contact_box.0 + shift, el.contact_box.1 + shift);
                    (lo.inf(&clo).add_scalar(-1e-9), hi.sup(&chi).add_scalar(1e-9))
                }
            }
        };
        // The grid is kept while it still lists every element in every cell its box now
        // touches (each box inside the one it was built with, grown by the skin).
        let min_cell = range.max(reach);
        if !self.grid.covers(surface.len(), grid_box) {
            let skin = GRID_SKIN * min_cell;
            self.grid.rebuild(surface.len(), domain, min_cell, |e| {
                let (lo, hi) = grid_box(e);
                (lo.add_scalar(-skin), hi.add_scalar(skin))
            });
            self.grid_builds += 1;
        }
        let grid = &self.grid;
        let law = contact.map(|c| c.law);
        self.chunks.resize_with(liquid.len().div_ceil(CHUNK), Default::default);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, (hits, found))| {
            hits.clear();
            found.clear();
            for i in c * CHUNK..((c + 1) * CHUNK).min(liquid.len()) {
                if !keep(i) {
                    continue;
                }
                let x = &liquid[i];
                // Queried at the start for the sweep alone, at the end otherwise.
                let (x0, dx) = match sweep {
                    Some((start, _)) => (&start[i], domain.minimum_image(x - start[i])),
                    None => (x, Vector::<D>::zeros()),
                };
                let query = if contact.is_some() { x } else { x0 };
                let mut best: Option<(f64, usize, [f64; D], Vector<D>)> = None;
                for &e in grid.candidates(query) {
                    let e = e as usize;
                    let el = &elements[e];
                    if contact.is_some() {
                        // The particle's image next to the element's first corner.
                        let a = el.now[0];
                        let p = a + domain.minimum_image(x - a);
                        if in_box(&el.contact_box, &p) {
                            let c = closest_point(&p, &el.now);
                            let d = (p - c.point).norm();
                            if d < range && best.as_ref().is_none_or(|b| d < b.0) {
                                let n = if d > 0.0 { (p - c.point) / d } else { scaled_normal(&el.now).normalize() };
                                best = Some((d, e, c.weights, n));
                            }
                        }
                    }
                    if sweep.is_some() {
                        if let Some(t) = crossing(el, domain, x0, &dx) {
                            found.push(Crossing { particle: i, element: e, time_fraction: t });
                        }
                    }
                }
                if let (Some((d, e, w, n)), Some(law)) = (best, law) {
                    hits.push(SurfaceHit { particle: i, element: e, weights: w, distance: d, force: n * law.force(d) });
                }
            }
        });
        self.hits.clear();
        self.crossings.clear();
        for (hits, found) in &self.chunks {
            self.hits.extend_from_slice(hits);
            self.crossings.extend_from_slice(found);
        }
    }
}

/// The grid's boxes are grown by this fraction of the larger of the contact range and the
/// step's reach, so the grid lasts while the wall moves less than that (a quarter: the paper
/// tube's range is 3.1 mm, its wall moves ≲ 0.4 mm per 1e-3 s step).
const GRID_SKIN: f64 = 0.25;

/// What the swept box adds to the largest displacement, m (a crossing within round-off of
/// the box's edge is still tested).
const SWEPT_MARGIN: f64 = 1e-12;

impl<const D: usize> Element<D> {
    fn empty() -> Self {
        let z = Vector::<D>::zeros();
        Self { now: [z; D], contact_box: (z, z), start: [z; D], end: [z; D], swept_box: (z, z), normals: [z; 2], lengths: [0.0; 2] }
    }
}

#[inline]
fn in_box<const D: usize>(b: &(Vector<D>, Vector<D>), p: &Vector<D>) -> bool {
    (0..D).all(|a| p[a] >= b.0[a] && p[a] <= b.1[a])
}

/// The swept check of one particle against one element (the test of
/// [`swept_crossings`](super::swept_crossings), on the element's precomputed corners): the
/// fraction of the step at which it crosses, if it does.
#[inline]
fn crossing<const D: usize>(el: &Element<D>, domain: &Domain<D>, x0: &Vector<D>, dx: &Vector<D>) -> Option<f64> {
    let (c0, c1) = (&el.start, &el.end);
    // The particle's image next to the element's first corner.
    let p0 = c0[0] + domain.minimum_image(x0 - c0[0]);
    if !in_box(&el.swept_box, &p0) {
        return None;
    }
    let p1 = p0 + dx;
    let ([n0, n1], [l0, l1]) = (&el.normals, el.lengths);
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
    w.iter().all(|&w| w >= -INSIDE_TOLERANCE).then_some(t)
}
