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
//! candidates computed over per-axis coordinate arrays (vectorised); measured on the paper's
//! 12k-particle box on one thread, 8.4 → 6.3 ms per build. The forward cells are scanned as
//! runs contiguous along the last axis (5 ranges per particle in 3D instead of 13 cells):
//! 8.6% fewer instructions per build (callgrind, issue 12). Where a periodic axis
//! has fewer than 3 cells, or a position lies outside the box along a periodic axis, it
//! falls back to the full stencil with the minimum image.
//!
//! Reference: M. P. Allen & D. J. Tildesley, *Computer Simulation of Liquids* (1987), §5.3.2.

use crate::SphError;
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

mod close;
pub use close::CloseSearch;

/// Particles binned into cells of a regular grid.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    origin: [f64; D],
    /// The box's upper bound (periodic axes), exactly as the domain has it.
    upper: [f64; D],
    inv_width: [f64; D],
    counts: [usize; D],
    periodic: [bool; D],
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell `c`.
    cell_start: Vec<usize>,
    /// Particle indices sorted by cell (stable: ascending index within a cell).
    sorted: Vec<u32>,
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
    fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            let v = (x[a] - self.origin[a]) * self.inv_width[a];
            // floor(v) = trunc(v) for v ≥ 0 (every position inside the box): the cast alone,
            // where the portable x86-64 build would otherwise call libm's floor for each
            // coordinate (measured: ~2% of a coupled step's instructions, issue 12).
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

impl<const D: usize> CellList<D> {
    /// The candidate ranges of cell `coords`'s forward half stencil: for each run of
    /// [`forward_runs`] the pieces (split where the run crosses a periodic boundary) as
    /// `(start, end, shift)` in [`CellList::sorted_indices`] order, `xⱼ + shift` being the
    /// image of a member j nearest to the cell. Needs at least 3 cells along each periodic
    /// axis (then no two stencil cells coincide and the shift gives the minimum image).
    fn forward_pieces(&self, coords: &[usize; D], runs: &[([i64; D], i64, i64)], pieces: &mut Vec<(usize, usize, Vector<D>)>) {
        pieces.clear();
        let last = D - 1;
        let n_last = self.counts[last] as i64;
        'runs: for &(o, k_lo, k_hi) in runs {
            // The row of cells: every axis but the last, with its periodic shift.
            let mut row = 0usize;
            let mut shift = Vector::<D>::zeros();
            for a in 0..last {
                let n = self.counts[a] as i64;
                let mut k = coords[a] as i64 + o[a];
                if self.periodic[a] {
                    if k < 0 {
                        k += n;
                        shift[a] = -(self.upper[a] - self.origin[a]);
                    } else if k >= n {
                        k -= n;
                        shift[a] = self.upper[a] - self.origin[a];
                    }
                } else if k < 0 || k >= n {
                    continue 'runs;
                }
                row = row * self.counts[a] + k as usize;
            }
            // Along the last axis: the pieces of the run with one periodic image each
            // (segment −1, 0 or +1 of the box), or the part inside an open axis.
            let (mut k, k_end) = (coords[last] as i64 + k_lo, coords[last] as i64 + k_hi);
            if !self.periodic[last] {
                k = k.max(0);
            }
            while k <= k_end {
                let segment = k.div_euclid(n_last);
                if !self.periodic[last] && segment != 0 {
                    break;
                }
                let piece_end = k_end.min((segment + 1) * n_last - 1);
                shift[last] = segment as f64 * (self.upper[last] - self.origin[last]);
                let first = row * self.counts[last] + (k - segment * n_last) as usize;
                let end = row * self.counts[last] + (piece_end - segment * n_last) as usize;
                let (lo, hi) = (self.cell_start[first], self.cell_start[end + 1]);
                k = piece_end + 1;
                if lo < hi {
                    pieces.push((lo, hi, shift));
                }
            }
        }
    }

    /// The half-stencil rows in cell order: for each particle, by its rank r in
    /// [`CellList::sorted_indices`], the ranks of the partners closer than √`cutoff2` among
    /// the later members of its cell and the members of the (3^D − 1)/2 forward cells (offset
    /// o with its first non-zero component +1), so each candidate pair is looked at once. Rows
    /// come out grouped by rank, in chunks of cells, so no sort is needed to number the pairs.
    /// `axes[a * n + r]` is coordinate a of rank r. The rows are a function of the positions
    /// only (the same on any number of threads).
    fn half_stencil_rows(&self, axes: &[f64], cutoff2: f64, chunks: &mut Vec<RowChunk>) {
        let n = self.sorted.len();
        let axis = |a: usize| &axes[a * n..(a + 1) * n];
        let total: usize = self.counts.iter().product();
        let runs = forward_runs::<D>();
        chunks.resize_with(total.div_ceil(CELLS_PER_CHUNK), RowChunk::default);
        chunks.par_iter_mut().enumerate().for_each(|(chunk, out)| {
            out.lens.clear();
            out.rows.clear();
            let mut pieces = Vec::new();
            let mut coords = [0usize; D];
            for c in chunk * CELLS_PER_CHUNK..((chunk + 1) * CELLS_PER_CHUNK).min(total) {
                let (lo, hi) = (self.cell_start[c], self.cell_start[c + 1]);
                if lo == hi {
                    continue;
                }
                let mut rest = c;
                for a in (0..D).rev() {
                    coords[a] = rest % self.counts[a];
                    rest /= self.counts[a];
                }
                self.forward_pieces(&coords, &runs, &mut pieces);
                for r in lo..hi {
                    let before = out.rows.len();
                    let xi = Vector::<D>::from_fn(|a, _| axis(a)[r]);
                    scan(&mut out.rows, r + 1, &xi, std::array::from_fn(|a| &axis(a)[r + 1..hi]), cutoff2);
                    for &(lo2, hi2, shift) in &pieces {
                        // The image of a member of the piece nearest to xᵢ is xⱼ + shift.
                        scan(&mut out.rows, lo2, &(xi - shift), std::array::from_fn(|a| &axis(a)[lo2..hi2]), cutoff2);
                    }
                    out.lens.push((out.rows.len() - before) as u32);
                }
            }
        });
    }
}

/// Cells per parallel task of the half-stencil search.
const CELLS_PER_CHUNK: usize = 64;

/// One parallel task's rows: the row length of each of its particles (in rank order) and
/// the partners' ranks, row after row. Kept between builds (no allocation once grown).
#[derive(Debug, Clone, Default)]
struct RowChunk {
    lens: Vec<u32>,
    rows: Vec<u32>,
}

/// The forward half of the cell stencil as runs along the last axis: for each offset of the
/// other axes whose first non-zero component is +1, the three cells −1..=+1 along the last
/// axis (`(offset, −1, +1)`), and for the all-zero prefix the cell +1 alone (`(0, 1, 1)`). The
/// cells of a run are adjacent in the cell order, so their members are one contiguous range of
/// the sorted particles (split only where the run crosses a periodic boundary): 5 scans per
/// particle in 3D instead of 13, each over ~3x as many candidates (longer vectorised loops).
fn forward_runs<const D: usize>() -> Vec<([i64; D], i64, i64)> {
    let last = D - 1;
    let mut runs = Vec::new();
    for code in 0..3usize.pow(last as u32) {
        let mut o = [0i64; D];
        let mut c = code;
        for a in (0..last).rev() {
            o[a] = (c % 3) as i64 - 1;
            c /= 3;
        }
        match o[..last].iter().find(|&&v| v != 0) {
            None => runs.push((o, 1, 1)),
            Some(&1) => runs.push((o, -1, 1)),
            Some(_) => {}
        }
    }
    runs
}

/// Appends the rank `base + k` of every candidate k (coordinates `xs[axis][k]`) closer to
/// `xi` than √`cutoff2`: the squared distances of a block of candidates first, all axes in
/// one loop (which the compiler vectorises), then the partners among them compacted without
/// a branch (the hits, ~15% of candidates, are where the skin puts them: a branch on them
/// mispredicts), appended as one slice. The distances are summed axis by axis from 0 as
/// before, so the pairs found are the same.
#[inline(always)]
fn scan<const D: usize>(rows: &mut Vec<u32>, base: usize, xi: &Vector<D>, xs: [&[f64]; D], cutoff2: f64) {
    const BLOCK: usize = 32;
    let mut d2 = [0.0f64; BLOCK];
    let mut hits = [0u32; BLOCK];
    let count = xs[0].len();
    let mut start = 0;
    while start < count {
        let len = BLOCK.min(count - start);
        let block: [&[f64]; D] = std::array::from_fn(|a| &xs[a][start..start + len]);
        for (k, d) in d2[..len].iter_mut().enumerate() {
            let mut sum = 0.0;
            for a in 0..D {
                let t = xi[a] - block[a][k];
                sum += t * t;
            }
            *d = sum;
        }
        let mut found = 0;
        for (k, &d) in d2[..len].iter().enumerate() {
            hits[found] = (base + start + k) as u32;
            found += usize::from(d < cutoff2);
        }
        rows.extend_from_slice(&hits[..found]);
        start += len;
    }
}

/// A half neighbour list in cell order: every pair with |rᵢⱼ| < cutoff (minimum image) once.
///
/// **Ranks.** At each build the particles are numbered in the cell order of the build's cell
/// list (`order()[r]` is the particle of rank r, `ranks()[i]` the rank of particle i); the
/// rows, pair members and [`NeighbourList::symmetric_sum`] work on ranks, so a caller that
/// lays its per-particle data out in rank order reads it almost in sequence (a particle's
/// partners are in its own and the adjacent cells). The particles themselves keep their
/// order: the mapping is the caller's (see `Solver`, docs/decisions.md "Particle order").
///
/// Pair `p` has members `first[p]` (the rank whose row holds it: the particle whose cell
/// scanned the other's) and `second[p]`. Pairs are numbered by their first member
/// (`offsets[r]..offsets[r + 1]` is r's row), and a transposed index lists, for each rank,
/// the pairs in which it is the second member (ascending pair number). The forces are
/// evaluated once per pair and gathered per particle through these two indices in a fixed
/// order, so the result does not depend on the number of threads. The list's arrays are
/// reused by [`NeighbourList::rebuild`] (no allocation once grown).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    order: Vec<u32>,
    rank: Vec<u32>,
    offsets: Vec<usize>,
    first: Vec<u32>,
    second: Vec<u32>,
    in_offsets: Vec<usize>,
    in_pairs: Vec<u32>,
    cutoff: f64,
    /// Build scratch: coordinates by rank, axis by axis (`axes[a * n + r]`).
    axes: Vec<f64>,
    /// Build scratch: each parallel task's rows.
    chunks: Vec<RowChunk>,
}

impl NeighbourList {
    /// Builds the list with a cell list (in parallel over cells; deterministic order).
    pub fn build<const D: usize>(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<Self, SphError> {
        let mut list = Self::default();
        list.rebuild(domain, positions, cutoff)?;
        Ok(list)
    }

    /// Rebuilds the list in place for `positions`, reusing its arrays.
    pub fn rebuild<const D: usize>(&mut self, domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<(), SphError> {
        self.rebuild_with(&mut CellList::empty(domain), domain, positions, cutoff)
    }

    /// [`NeighbourList::rebuild`] with `cells` as the cell list's storage (rebuilt here), so
    /// that a caller rebuilding often allocates nothing.
    pub fn rebuild_with<const D: usize>(
        &mut self,
        cells: &mut CellList<D>,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        cutoff: f64,
    ) -> Result<(), SphError> {
        let n = positions.len();
        if n >= u32::MAX as usize {
            return Err(SphError::InvalidParameter {
                field: "particles", value: n as f64, reason: "fewer than 2^32 − 1 particles".into()
            });
        }
        cells.rebuild(domain, positions, cutoff)?;
        let cells = &*cells;
        self.cutoff = cutoff;
        self.order.clear();
        self.order.extend_from_slice(cells.sorted_indices());
        self.rank.clear();
        self.rank.resize(n, 0);
        for (r, &i) in self.order.iter().enumerate() {
            self.rank[i as usize] = r as u32;
        }
        // Coordinates in rank order, axis by axis: each candidate cell is one contiguous run
        // of memory, and the distance loop of `scan` vectorises.
        self.axes.clear();
        for a in 0..D {
            self.axes.extend(self.order.iter().map(|&i| positions[i as usize][a]));
        }
        // The shifted search needs every position inside the box along periodic axes (the
        // integrators keep them wrapped; a user's raw input may not be).
        let inside = positions.iter().all(|x| (0..D).all(|a| !domain.periodic[a] || (x[a] >= domain.lower[a] && x[a] < domain.upper[a])));
        let mut chunks = std::mem::take(&mut self.chunks);
        if inside && (0..D).all(|a| !domain.periodic[a] || cells.counts[a] >= 3) {
            cells.half_stencil_rows(&self.axes, cutoff * cutoff, &mut chunks);
        } else {
            self.full_stencil_rows(cells, domain, positions, inside, &mut chunks);
        }
        self.assemble(&chunks);
        self.chunks = chunks;
        Ok(())
    }

    /// The rows by the full stencil with a rank filter (later ranks only) and, where
    /// neighbour cells may coincide or positions lie outside the box, the minimum image.
    fn full_stencil_rows<const D: usize>(
        &self,
        cells: &CellList<D>,
        domain: &Domain<D>,
        positions: &[Vector<D>],
        inside: bool,
        chunks: &mut Vec<RowChunk>,
    ) {
        const CHUNK: usize = 512;
        let n = positions.len();
        let cutoff2 = self.cutoff * self.cutoff;
        let order = &self.order;
        let sorted_position = |l: usize| positions[order[l] as usize];
        chunks.resize_with(n.div_ceil(CHUNK), RowChunk::default);
        chunks.par_iter_mut().enumerate().for_each(|(chunk, out)| {
            out.lens.clear();
            out.rows.clear();
            for r in chunk * CHUNK..((chunk + 1) * CHUNK).min(n) {
                let before = out.rows.len();
                let xi = sorted_position(r);
                if inside {
                    // Wrapped positions: the cell's periodic shift replaces the per-pair
                    // minimum image (the costliest part of this loop, measured).
                    cells.for_each_adjacent_shifted(&xi, |range, shift, exact| {
                        let xs = xi - shift;
                        for l in range.filter(|&l| l > r) {
                            let xj = sorted_position(l);
                            let d = if exact { xs - xj } else { domain.minimum_image(xi - xj) };
                            if d.norm_squared() < cutoff2 {
                                out.rows.push(l as u32);
                            }
                        }
                    });
                } else {
                    cells.for_each_adjacent_range(&xi, |range| {
                        for l in range.filter(|&l| l > r) {
                            if domain.minimum_image(xi - sorted_position(l)).norm_squared() < cutoff2 {
                                out.rows.push(l as u32);
                            }
                        }
                    });
                }
                out.lens.push((out.rows.len() - before) as u32);
            }
        });
    }

    /// Numbers the pairs row after row (the chunks are in rank order) and builds the
    /// transposed index by a counting sort over the second members (stable: ascending pair).
    fn assemble(&mut self, chunks: &[RowChunk]) {
        let n = self.order.len();
        self.offsets.clear();
        self.offsets.push(0);
        self.first.clear();
        self.second.clear();
        let mut r = 0u32;
        for chunk in chunks {
            for &len in &chunk.lens {
                self.offsets.push(self.offsets[r as usize] + len as usize);
                self.first.extend(std::iter::repeat_n(r, len as usize));
                r += 1;
            }
            self.second.extend_from_slice(&chunk.rows);
        }
        debug_assert_eq!(r as usize, n);
        self.in_offsets.clear();
        self.in_offsets.resize(n + 1, 0);
        for &j in &self.second {
            self.in_offsets[j as usize + 1] += 1;
        }
        for j in 0..n {
            self.in_offsets[j + 1] += self.in_offsets[j];
        }
        self.in_pairs.clear();
        self.in_pairs.resize(self.second.len(), 0);
        // The fill pointers: `in_offsets` shifted by one slot, restored by the fill itself.
        for (p, &j) in self.second.iter().enumerate() {
            let at = &mut self.in_offsets[j as usize];
            self.in_pairs[*at] = p as u32;
            *at += 1;
        }
        for j in (0..n).rev() {
            self.in_offsets[j + 1] = self.in_offsets[j];
        }
        if n > 0 {
            self.in_offsets[0] = 0;
        }
    }

    /// Particles in rank order: `order()[r]` is the particle of rank r (the build's cell order).
    #[inline]
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Rank of each particle: `ranks()[i]` is particle i's position in [`NeighbourList::order`].
    #[inline]
    pub fn ranks(&self) -> &[u32] {
        &self.rank
    }

    /// Pair numbers and partner ranks of the row of rank `r`.
    #[inline]
    pub fn upper(&self, r: usize) -> (std::ops::Range<usize>, &[u32]) {
        let range = self.offsets[r]..self.offsets[r + 1];
        let s = &self.second[range.clone()];
        (range, s)
    }

    /// Pair numbers in which rank `r` is the second member.
    #[inline]
    pub fn lower_pairs(&self, r: usize) -> &[u32] {
        &self.in_pairs[self.in_offsets[r]..self.in_offsets[r + 1]]
    }

    /// Rank of the first member (the row holding it) of pair `p`.
    #[inline]
    pub fn first(&self, p: usize) -> usize {
        self.first[p] as usize
    }

    /// Calls `f(j)` for every neighbour j of particle `i` (particle indices, not ranks; its
    /// row first, then the pairs in which it is the second member).
    #[inline]
    pub fn for_each_neighbour(&self, i: usize, mut f: impl FnMut(usize)) {
        let r = self.rank[i] as usize;
        for &l in self.upper(r).1 {
            f(self.order[l as usize] as usize);
        }
        for &p in self.lower_pairs(r) {
            f(self.order[self.first[p as usize] as usize] as usize);
        }
    }

    /// Number of particles (rows).
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether the list has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of pairs.
    pub fn pair_count(&self) -> usize {
        self.second.len()
    }

    /// The cutoff the list was built for, m.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// The unique pairs `(i, j)`, `i < j`, sorted.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let mut p: Vec<(usize, usize)> = self
            .first
            .iter()
            .zip(&self.second)
            .map(|(&k, &l)| {
                let (i, j) = (self.order[k as usize] as usize, self.order[l as usize] as usize);
                (i.min(j), i.max(j))
            })
            .collect();
        p.sort_unstable();
        p
    }

    /// Evaluates `eval(k, l)` once per pair (ranks: k the row, l the partner; in parallel)
    /// and sums the contributions per rank deterministically: `out[k] += to_first(value, l)`
    /// over k's row in order, then `out[l] += to_second(value, k)` over the pairs in which l
    /// is the second member, in ascending pair order. `out` is indexed by rank; `buffer` is
    /// scratch reused between calls. Nothing is allocated once `buffer` has grown.
    pub fn symmetric_sum<T, A>(
        &self,
        out: &mut [A],
        buffer: &mut Vec<T>,
        eval: impl Fn(usize, usize) -> T + Sync,
        to_first: impl Fn(&T, usize) -> A + Sync,
        to_second: impl Fn(&T, usize) -> A + Sync,
    ) where
        T: Copy + Default + Send + Sync,
        A: Copy + Default + std::ops::AddAssign + Send,
    {
        let n = self.len();
        // Every slot is overwritten below (each pair belongs to exactly one particle's upper
        // range), so only a size change needs filling: a serial memset of the whole buffer
        // every step measurably limited the two-thread speed-up.
        if buffer.len() != self.pair_count() {
            buffer.clear();
            buffer.resize(self.pair_count(), T::default());
        }
        let evaluate_block = |b: usize, outs: &mut [A], pairs: &mut [T]| {
            let base_pair = self.offsets[b * SUM_BLOCK];
            for (k, acc) in outs.iter_mut().enumerate() {
                let r = b * SUM_BLOCK + k;
                let mut sum = A::default();
                let (range, partners) = self.upper(r);
                for (p, &l) in range.zip(partners) {
                    let v = eval(r, l as usize);
                    pairs[p - base_pair] = v;
                    sum += to_first(&v, l as usize);
                }
                *acc = sum;
            }
        };
        self.for_blocks(0, n.div_ceil(SUM_BLOCK), &mut out[..n], buffer.as_mut_slice(), &evaluate_block);
        let buffer = &*buffer;
        out[..n].par_iter_mut().enumerate().for_each(|(l, acc)| {
            let mut sum = *acc;
            for &p in self.lower_pairs(l) {
                sum += to_second(&buffer[p as usize], self.first[p as usize] as usize);
            }
            *acc = sum;
        });
    }

    /// Runs `f(block, outs, pairs)` for blocks `b0..b1` of [`SUM_BLOCK`] ranks, `outs` and
    /// `pairs` the slices of `out` and the pair buffer those ranks own (their rows), split in
    /// halves by `rayon::join`: disjoint writes without a vector of slices per call.
    fn for_blocks<T: Send, A: Send>(
        &self,
        b0: usize,
        b1: usize,
        outs: &mut [A],
        pairs: &mut [T],
        f: &(impl Fn(usize, &mut [A], &mut [T]) + Sync),
    ) {
        match b1 - b0 {
            0 => {}
            1 => f(b0, outs, pairs),
            _ => {
                let mid = b0 + (b1 - b0) / 2;
                let (oa, ob) = outs.split_at_mut((mid - b0) * SUM_BLOCK);
                let (pa, pb) = pairs.split_at_mut(self.offsets[mid * SUM_BLOCK] - self.offsets[b0 * SUM_BLOCK]);
                rayon::join(|| self.for_blocks(b0, mid, oa, pa, f), || self.for_blocks(mid, b1, ob, pb, f));
            }
        }
    }
}

/// Ranks per task of [`NeighbourList::symmetric_sum`]'s evaluation.
const SUM_BLOCK: usize = 256;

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
