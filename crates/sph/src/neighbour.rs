//! Cell-list neighbour search.
//!
//! Space is cut into cells at least one cutoff wide (the cutoff is the kernel support, plus
//! an optional Verlet skin); a particle's neighbours lie in its own cell and the 3^D cells
//! around it. Along periodic axes the cells tile the box exactly and wrap; along open axes
//! they cover the particles' bounding box. Particles are binned by a stable counting sort,
//! so the order of every neighbour row is a pure function of the positions: the same on any
//! number of threads, and the pair set equals brute force (tested).
//!
//! Reference: M. P. Allen & D. J. Tildesley, *Computer Simulation of Liquids* (1987), §5.3.2.

use crate::SphError;
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

/// Particles binned into cells of a regular grid.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    origin: [f64; D],
    inv_width: [f64; D],
    counts: [usize; D],
    periodic: [bool; D],
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    cell_start: Vec<usize>,
    /// Particle indices sorted by cell (stable: ascending index within a cell).
    sorted: Vec<u32>,
    /// Cell of each particle.
    cell_of: Vec<usize>,
}

impl<const D: usize> CellList<D> {
    /// Bins `positions` into cells at least `cutoff` wide.
    ///
    /// Errors if the cutoff is not positive, or a periodic axis is shorter than 2·cutoff
    /// (the minimum image would then miss interactions).
    pub fn build(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<Self, SphError> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(SphError::InvalidParameter { field: "cutoff", value: cutoff, reason: "must be positive and finite (m)".into() });
        }
        let mut origin = [0.0; D];
        let mut inv_width = [0.0; D];
        let mut counts = [1usize; D];
        for a in 0..D {
            if domain.periodic[a] {
                let l = domain.upper[a] - domain.lower[a];
                if l < 2.0 * cutoff {
                    return Err(SphError::PeriodicAxisTooShort { axis: a, length: l, cutoff });
                }
                let n = (l / cutoff).floor().max(1.0) as usize;
                origin[a] = domain.lower[a];
                counts[a] = n;
                inv_width[a] = n as f64 / l;
            } else {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for x in positions {
                    lo = lo.min(x[a]);
                    hi = hi.max(x[a]);
                }
                if !(lo.is_finite() && hi.is_finite()) {
                    lo = 0.0;
                    hi = 0.0;
                }
                origin[a] = lo;
                let n = ((hi - lo) / cutoff).floor().min(1e9) as usize + 1;
                counts[a] = n;
                inv_width[a] = 1.0 / cutoff;
            }
        }
        // A runaway particle must not make the grid absurdly large: widen the open axes
        // (cells may always be wider than the cutoff) until there are at most ~8 cells per
        // particle.
        let limit = (8 * positions.len()).max(1 << 16);
        let mut total: usize = counts.iter().product();
        while total > limit {
            let Some(a) = (0..D).filter(|&a| !domain.periodic[a] && counts[a] > 1).max_by_key(|&a| counts[a]) else { break };
            counts[a] = counts[a].div_ceil(2);
            inv_width[a] *= 0.5;
            total = counts.iter().product();
        }
        let mut list = Self {
            origin,
            inv_width,
            counts,
            periodic: domain.periodic,
            cell_start: vec![0; total + 1],
            sorted: vec![0; positions.len()],
            cell_of: vec![0; positions.len()],
        };
        for (i, x) in positions.iter().enumerate() {
            let c = list.flat(&list.coords(x));
            list.cell_of[i] = c;
            list.cell_start[c + 1] += 1;
        }
        for c in 0..total {
            list.cell_start[c + 1] += list.cell_start[c];
        }
        let mut fill = list.cell_start.clone();
        for (i, &c) in list.cell_of.iter().enumerate() {
            list.sorted[fill[c]] = i as u32;
            fill[c] += 1;
        }
        Ok(list)
    }

    #[inline]
    fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            let k = ((x[a] - self.origin[a]) * self.inv_width[a]).floor();
            let n = self.counts[a] as i64;
            let k = k as i64;
            c[a] = if self.periodic[a] { k.rem_euclid(n) as usize } else { k.clamp(0, n - 1) as usize };
        }
        c
    }

    #[inline]
    fn flat(&self, c: &[usize; D]) -> usize {
        let mut f = 0;
        for a in 0..D {
            f = f * self.counts[a] + c[a];
        }
        f
    }

    /// Number of cells along each axis.
    pub fn cell_counts(&self) -> [usize; D] {
        self.counts
    }

    /// Particle indices sorted by cell: a cache-friendly traversal order.
    pub fn sorted_indices(&self) -> &[u32] {
        &self.sorted
    }

    /// Calls `f(cell)` for the particle slice of every distinct cell adjacent to (and
    /// including) the cell containing `x`.
    #[inline]
    pub fn for_each_adjacent_cell(&self, x: &Vector<D>, mut f: impl FnMut(&[u32])) {
        let c = self.coords(x);
        // Distinct neighbour coordinates per axis (fewer than 3 when an axis has < 3 cells).
        let mut lists = [[0usize; 3]; D];
        let mut lens = [0usize; D];
        for a in 0..D {
            let n = self.counts[a];
            let mut push = |v: usize| {
                if !lists[a][..lens[a]].contains(&v) {
                    lists[a][lens[a]] = v;
                    lens[a] += 1;
                }
            };
            for off in [-1i64, 0, 1] {
                let k = c[a] as i64 + off;
                if self.periodic[a] {
                    push(k.rem_euclid(n as i64) as usize);
                } else if k >= 0 && k < n as i64 {
                    push(k as usize);
                }
            }
        }
        let total: usize = lens.iter().product();
        for flat_off in 0..total {
            let mut rem = flat_off;
            let mut cell = 0;
            for a in 0..D {
                let k = rem % lens[a];
                rem /= lens[a];
                cell = cell * self.counts[a] + lists[a][k];
            }
            let s = &self.sorted[self.cell_start[cell]..self.cell_start[cell + 1]];
            if !s.is_empty() {
                f(s);
            }
        }
    }
}

/// A full (both directions) neighbour list in compressed-row form: row `i` holds every `j ≠ i`
/// with |rᵢⱼ| < cutoff (minimum image), in cell-list order.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    neighbours: Vec<u32>,
    cutoff: f64,
}

impl NeighbourList {
    /// Builds the list with a cell list (in parallel over particles; deterministic order).
    pub fn build<const D: usize>(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<Self, SphError> {
        let cells = CellList::build(domain, positions, cutoff)?;
        let cutoff2 = cutoff * cutoff;
        const CHUNK: usize = 512;
        let chunks: Vec<(Vec<usize>, Vec<u32>)> = positions
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(chunk, xs)| {
                let mut lens = Vec::with_capacity(xs.len());
                let mut rows = Vec::with_capacity(xs.len() * 32);
                for (k, xi) in xs.iter().enumerate() {
                    let i = (chunk * CHUNK + k) as u32;
                    let before = rows.len();
                    cells.for_each_adjacent_cell(xi, |slice| {
                        for &j in slice {
                            if j != i {
                                let d = domain.minimum_image(xi - positions[j as usize]);
                                if d.norm_squared() < cutoff2 {
                                    rows.push(j);
                                }
                            }
                        }
                    });
                    lens.push(rows.len() - before);
                }
                (lens, rows)
            })
            .collect();
        let mut offsets = Vec::with_capacity(positions.len() + 1);
        offsets.push(0);
        let mut neighbours = Vec::with_capacity(chunks.iter().map(|c| c.1.len()).sum());
        for (lens, rows) in chunks {
            for l in lens {
                offsets.push(offsets.last().copied().unwrap_or(0) + l);
            }
            neighbours.extend_from_slice(&rows);
        }
        Ok(Self { offsets, neighbours, cutoff })
    }

    /// The neighbours of particle `i`.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.neighbours[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of particles (rows).
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether the list has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of entries (each pair appears twice).
    pub fn entries(&self) -> usize {
        self.neighbours.len()
    }

    /// The cutoff the list was built for, m.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// Unique pairs `(i, j)` with `i < j`, sorted.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let mut p: Vec<(usize, usize)> = (0..self.len())
            .flat_map(|i| self.neighbours(i).iter().filter(move |&&j| (j as usize) > i).map(move |&j| (i, j as usize)))
            .collect();
        p.sort_unstable();
        p
    }
}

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
