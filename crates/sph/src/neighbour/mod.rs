//! Cell-list neighbour search.
//!
//! Space is cut into cells at least one cutoff wide (the cutoff is the kernel support, plus
//! an optional Verlet skin); a particle's neighbours lie in its own cell and the 3^D cells
//! around it. Along periodic axes the cells tile the box exactly and wrap; along open axes
//! they cover the particles' bounding box. Particles are binned by a stable counting sort,
//! so the order of every neighbour row is a pure function of the positions: the same on any
//! number of threads, and the pair set equals brute force (tested).
//!
//! [`NeighbourList::build`] searches with the half stencil: each cell against itself and the
//! (3^D − 1)/2 cells ahead of it, so every candidate pair is looked at once (a full 3^D
//! stencil with a j > i filter looks at each twice), the squared distances of each block of
//! candidates computed over per-axis coordinate arrays (vectorised). The forward cells are
//! scanned as runs contiguous along the last axis (5 ranges per particle in 3D instead of 13
//! cells). What each saves per build: docs/performance.md ("The paper's scene as `run` steps
//! it", "The coupled step"). Where a periodic axis
//! has fewer than 3 cells, or a position lies outside the box along a periodic axis, it
//! falls back to the full stencil with the minimum image.
//!
//! Reference: M. P. Allen & D. J. Tildesley, *Computer Simulation of Liquids* (1987), §5.3.2.

use peristalsis_core::{Domain, Vector};

mod cells;
mod close;
mod list;
mod scan;
mod transpose;
pub use cells::CellList;
pub use close::CloseSearch;
pub use list::{NeighbourList, PairBlock, LANES, PAIR_BLOCK};

/// All pairs `(i, j)`, `i < j`, closer than `cutoff` (minimum image), by the O(N²) search:
/// the reference the cell list is tested against.
pub fn brute_force_pairs<const D: usize>(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for i in 0..positions.len() {
        for j in i + 1..positions.len() {
            if domain.minimum_image(positions[i] - positions[j]).norm_squared() < cutoff * cutoff {
                out.push((i, j));
            }
        }
    }
    out
}
