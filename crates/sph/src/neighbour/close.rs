//! A general "particles of a cell list within a cutoff of a point" query.
//!
//! Used where one particle set looks up another (the fluid–membrane contact) or a set looks
//! up itself with its own cutoff (membrane–membrane repulsion), without building a
//! [`NeighbourList`](super::NeighbourList) of pairs: each query point walks the 3^D cells
//! around it, in cell order, so every sum built on it is a pure function of the positions.

use super::CellList;
use peristalsis_core::{Domain, Vector};

/// The particles of a cell list closer than a cutoff to a point, with their minimum-image
/// separations.
///
/// With every position inside the box along periodic axes (as the integrators keep them)
/// the separation comes from each candidate cell's periodic shift and a copy of the
/// positions in cell order (contiguous loads, no per-candidate minimum image); otherwise
/// from the minimum image of each candidate.
pub struct CloseSearch<'a, const D: usize> {
    cells: &'a CellList<D>,
    domain: &'a Domain<D>,
    positions: &'a [Vector<D>],
    sorted_positions: Option<&'a [Vector<D>]>,
}

impl<'a, const D: usize> CloseSearch<'a, D> {
    /// A query over `positions`, binned in `cells` (built from the same positions).
    pub fn new(cells: &'a CellList<D>, domain: &'a Domain<D>, positions: &'a [Vector<D>]) -> Self {
        let inside = positions.iter().all(|x| inside_periodic(domain, x));
        // The cell list's own copy in cell order (made at its build): nothing allocated here.
        let sorted_positions = inside.then(|| cells.sorted_positions());
        Self { cells, domain, positions, sorted_positions }
    }

    /// Calls `f(j, x − xⱼ, |x − xⱼ|²)` for every particle j with |x − xⱼ|² < `cutoff2`, in
    /// cell order; `x` must lie inside the box along periodic axes.
    #[inline]
    pub fn for_each(&self, x: &Vector<D>, cutoff2: f64, mut f: impl FnMut(u32, Vector<D>, f64)) {
        let sorted = self.cells.sorted_indices();
        match &self.sorted_positions {
            Some(xs) if inside_periodic(self.domain, x) => self.cells.for_each_adjacent_shifted(x, |range, shift, exact| {
                let xs_shifted = x - shift;
                for (&j, xj) in sorted[range.clone()].iter().zip(&xs[range]) {
                    let d = if exact { xs_shifted - xj } else { self.domain.minimum_image(x - xj) };
                    let r2 = d.norm_squared();
                    if r2 < cutoff2 {
                        f(j, d, r2);
                    }
                }
            }),
            _ => self.cells.for_each_adjacent_cell(x, |cell| {
                for &j in cell {
                    let d = self.domain.minimum_image(x - self.positions[j as usize]);
                    let r2 = d.norm_squared();
                    if r2 < cutoff2 {
                        f(j, d, r2);
                    }
                }
            }),
        }
    }
}

/// Whether `x` lies inside the box `[lower, upper)` along every periodic axis.
#[inline]
fn inside_periodic<const D: usize>(domain: &Domain<D>, x: &Vector<D>) -> bool {
    (0..D).all(|a| !domain.periodic[a] || (x[a] >= domain.lower[a] && x[a] < domain.upper[a]))
}
