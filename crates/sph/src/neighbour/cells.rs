//! Particles binned into a regular grid of cells (a stable counting sort).

use crate::SphError;
use peristalsis_core::{Domain, Vector};

/// Particles binned into cells of a regular grid.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    pub(super) origin: [f64; D],
    /// The box's upper bound (periodic axes), exactly as the domain has it.
    pub(super) upper: [f64; D],
    pub(super) inv_width: [f64; D],
    pub(super) counts: [usize; D],
    pub(super) periodic: [bool; D],
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    pub(super) cell_start: Vec<usize>,
    /// Particle indices sorted by cell (stable: ascending index within a cell).
    pub(super) sorted: Vec<u32>,
    /// Cell of each particle.
    cell_of: Vec<usize>,
    /// Scratch of the counting sort (kept to reuse its allocation).
    fill: Vec<usize>,
    /// The positions in `sorted` order, copied at each (re)build.
    sorted_positions: Vec<Vector<D>>,
}

impl<const D: usize> CellList<D> {
    /// Bins `positions` into cells at least `cutoff` wide.
    ///
    /// Errors if the cutoff is not positive, or a periodic axis is shorter than 2·cutoff
    /// (the minimum image would then miss interactions).
    pub fn build(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<Self, SphError> {
        let mut list = Self::empty(domain);
        list.rebuild(domain, positions, cutoff)?;
        Ok(list)
    }

    /// A list with no cells, to be filled by [`CellList::rebuild`].
    pub fn empty(domain: &Domain<D>) -> Self {
        Self {
            origin: [0.0; D],
            upper: [0.0; D],
            inv_width: [0.0; D],
            counts: [1; D],
            periodic: domain.periodic,
            cell_start: Vec::new(),
            sorted: Vec::new(),
            cell_of: Vec::new(),
            fill: Vec::new(),
            sorted_positions: Vec::new(),
        }
    }

    /// Bins `positions` again, reusing the list's arrays (no allocation once grown); the
    /// same errors as [`CellList::build`], after which the list is unusable until rebuilt.
    pub fn rebuild(&mut self, domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<(), SphError> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(SphError::InvalidParameter { field: "cutoff", value: cutoff, reason: "must be positive and finite (m)".into() });
        }
        let mut origin = [0.0; D];
        let mut upper = [0.0; D];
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
                upper[a] = domain.upper[a];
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
        let list = self;
        list.origin = origin;
        list.upper = upper;
        list.inv_width = inv_width;
        list.counts = counts;
        list.periodic = domain.periodic;
        list.cell_start.clear();
        list.cell_start.resize(total + 1, 0);
        list.sorted.clear();
        list.sorted.resize(positions.len(), 0);
        list.cell_of.clear();
        list.cell_of.resize(positions.len(), 0);
        for (i, x) in positions.iter().enumerate() {
            let c = list.flat(&list.coords(x));
            list.cell_of[i] = c;
            list.cell_start[c + 1] += 1;
        }
        for c in 0..total {
            list.cell_start[c + 1] += list.cell_start[c];
        }
        list.fill.clone_from(&list.cell_start);
        for (i, &c) in list.cell_of.iter().enumerate() {
            list.sorted[list.fill[c]] = i as u32;
            list.fill[c] += 1;
        }
        list.sorted_positions.clear();
        list.sorted_positions.extend(list.sorted.iter().map(|&i| positions[i as usize]));
        Ok(())
    }

    #[inline]
    pub(super) fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            let v = (x[a] - self.origin[a]) * self.inv_width[a];
            // floor(v) = trunc(v) for v ≥ 0 (every position inside the box): the cast alone,
            // where the portable x86-64 build would otherwise call libm's floor for each
            // coordinate (measured: ~2% of a coupled step's instructions).
            let k = if v >= 0.0 { v as i64 } else { v.floor() as i64 };
            let n = self.counts[a] as i64;
            c[a] = if (0..n).contains(&k) {
                k as usize
            } else if self.periodic[a] {
                if x[a] >= self.origin[a] && x[a] < self.upper[a] {
                    // Inside the box but rounded onto the far edge: the last (first) cell,
                    // so the periodic shifts of `for_each_adjacent_shifted` stay exact.
                    k.clamp(0, n - 1) as usize
                } else {
                    k.rem_euclid(n) as usize
                }
            } else {
                k.clamp(0, n - 1) as usize
            };
        }
        c
    }

    #[inline]
    pub(super) fn flat(&self, c: &[usize; D]) -> usize {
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

    /// The positions the list was built from, in [`CellList::sorted_indices`] order.
    pub fn sorted_positions(&self) -> &[Vector<D>] {
        &self.sorted_positions
    }

    /// Calls `f(cell)` for the particle slice of every distinct cell adjacent to (and
    /// including) the cell containing `x`.
    #[inline]
    pub fn for_each_adjacent_cell(&self, x: &Vector<D>, mut f: impl FnMut(&[u32])) {
        self.for_each_adjacent_range(x, |r| f(&self.sorted[r]));
    }

    /// Like [`CellList::for_each_adjacent_cell`], but passes each cell as a range of
    /// positions in [`CellList::sorted_indices`], so callers can read data they have laid
    /// out in cell order (contiguous memory).
    #[inline]
    pub fn for_each_adjacent_range(&self, x: &Vector<D>, mut f: impl FnMut(std::ops::Range<usize>)) {
        self.for_each_adjacent_shifted(x, |range, _, _| f(range));
    }
}

impl<const D: usize> CellList<D> {
    /// Like [`CellList::for_each_adjacent_range`], but also passes the periodic shift of each
    /// cell: for a position `x` inside the box, `xⱼ + shift` is the image of a particle j of
    /// that cell nearest to `x`, so `x − xⱼ − shift` is the minimum-image separation without
    /// a per-pair minimum-image computation. `exact` is false when some periodic axis has
    /// fewer than 3 cells (neighbour cells then coincide and the caller must apply the
    /// minimum image itself).
    #[inline]
    pub fn for_each_adjacent_shifted(&self, x: &Vector<D>, mut f: impl FnMut(std::ops::Range<usize>, Vector<D>, bool)) {
        let c = self.coords(x);
        let mut cells = [[0usize; 3]; D];
        let mut shifts = [[0.0f64; 3]; D];
        let mut lens = [0usize; D];
        let mut exact = true;
        for a in 0..D {
            let n = self.counts[a] as i64;
            // The same length the minimum image uses, so shifted separations equal it.
            let length = self.upper[a] - self.origin[a];
            if self.periodic[a] && n < 3 {
                exact = false;
            }
            for off in [-1i64, 0, 1] {
                let k = c[a] as i64 + off;
                let (cell, w) = if self.periodic[a] {
                    if k < 0 {
                        (k + n, -1.0)
                    } else if k >= n {
                        (k - n, 1.0)
                    } else {
                        (k, 0.0)
                    }
                } else if k >= 0 && k < n {
                    (k, 0.0)
                } else {
                    continue;
                };
                let cell = cell as usize;
                if cells[a][..lens[a]].contains(&cell) {
                    continue;
                }
                cells[a][lens[a]] = cell;
                shifts[a][lens[a]] = w * length;
                lens[a] += 1;
            }
        }
        let mut digit = [0usize; D];
        loop {
            let mut cell = 0;
            let mut shift = Vector::<D>::zeros();
            for a in 0..D {
                cell = cell * self.counts[a] + cells[a][digit[a]];
                shift[a] = shifts[a][digit[a]];
            }
            let (lo, hi) = (self.cell_start[cell], self.cell_start[cell + 1]);
            if hi > lo {
                f(lo..hi, shift, exact);
            }
            let mut a = D;
            loop {
                if a == 0 {
                    return;
                }
                a -= 1;
                digit[a] += 1;
                if digit[a] < lens[a] {
                    break;
                }
                digit[a] = 0;
            }
        }
    }
}
