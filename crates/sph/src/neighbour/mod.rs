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
        let mut list = Self {
            origin,
            upper,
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
    /// Every pair closer than √`cutoff2` once, as (smaller, larger) index, by the half
    /// stencil: each cell against itself (later members only) and its (3^D − 1)/2 forward
    /// neighbours (offset o with its first non-zero component +1), so each candidate pair is
    /// looked at once instead of twice. `sorted_positions` are the positions in
    /// [`CellList::sorted_indices`] order. Needs every position inside the box along periodic
    /// axes and at least 3 cells along each periodic axis (then no two stencil cells
    /// coincide and the periodic shift gives the minimum image exactly). Chunks of cells in
    /// cell order: the pairs' order is a function of the positions only.
    fn half_stencil_pairs(&self, sorted_positions: &[Vector<D>], cutoff2: f64) -> Vec<Vec<(u32, u32)>> {
        // The coordinates axis by axis (structure of arrays), so the distance loop of `scan`
        // vectorises.
        let axes: [Vec<f64>; D] = std::array::from_fn(|a| sorted_positions.iter().map(|x| x[a]).collect());
        let total: usize = self.counts.iter().product();
        let last = D - 1;
        let runs = forward_runs::<D>();
        let lengths: [f64; D] = std::array::from_fn(|a| self.upper[a] - self.origin[a]);
        let n_last = self.counts[last] as i64;
        const CELLS: usize = 64;
        (0..total.div_ceil(CELLS))
            .into_par_iter()
            .map(|chunk| {
                let mut pairs: Vec<(u32, u32)> = Vec::new();
                let mut coords = [0usize; D];
                for c in chunk * CELLS..((chunk + 1) * CELLS).min(total) {
                    let (lo, hi) = (self.cell_start[c], self.cell_start[c + 1]);
                    if lo == hi {
                        continue;
                    }
                    let mut rest = c;
                    for a in (0..D).rev() {
                        coords[a] = rest % self.counts[a];
                        rest /= self.counts[a];
                    }
                    let members = &self.sorted[lo..hi];
                    let xs = &sorted_positions[lo..hi];
                    for (k, (&i, xi)) in members.iter().zip(xs).enumerate() {
                        let from = lo + k + 1;
                        scan(&mut pairs, i, xi, &members[k + 1..], std::array::from_fn(|a| &axes[a][from..hi]), cutoff2);
                    }
                    'runs: for &(o, k_lo, k_hi) in &runs {
                        // The row of cells: every axis but the last, with its periodic shift.
                        let mut row = 0usize;
                        let mut shift = Vector::<D>::zeros();
                        for a in 0..last {
                            let n = self.counts[a] as i64;
                            let mut k = coords[a] as i64 + o[a];
                            if self.periodic[a] {
                                if k < 0 {
                                    k += n;
                                    shift[a] = -lengths[a];
                                } else if k >= n {
                                    k -= n;
                                    shift[a] = lengths[a];
                                }
                            } else if k < 0 || k >= n {
                                continue 'runs;
                            }
                            row = row * self.counts[a] + k as usize;
                        }
                        // Along the last axis: the pieces of the run with one periodic image
                        // each (segment −1, 0 or +1 of the box), or the part inside an open axis.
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
                            shift[last] = segment as f64 * lengths[last];
                            let first = row * self.counts[last] + (k - segment * n_last) as usize;
                            let end = row * self.counts[last] + (piece_end - segment * n_last) as usize;
                            let (lo2, hi2) = (self.cell_start[first], self.cell_start[end + 1]);
                            k = piece_end + 1;
                            if lo2 == hi2 {
                                continue;
                            }
                            let others = &self.sorted[lo2..hi2];
                            let xs2: [&[f64]; D] = std::array::from_fn(|a| &axes[a][lo2..hi2]);
                            for (&i, xi) in members.iter().zip(xs) {
                                // The image of a member of the run nearest to xᵢ is xⱼ + shift.
                                scan(&mut pairs, i, &(xi - shift), others, xs2, cutoff2);
                            }
                        }
                    }
                }
                pairs
            })
            .collect()
    }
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

/// Appends (min, max) of (i, j) for every candidate j (coordinates `xs[axis][k]`) closer to
/// `xi` than √`cutoff2`: the squared distances of a block of candidates first (a loop the
/// compiler vectorises), then the few partners among them (hits are ~15% of candidates, so
/// the branch is well predicted).
#[inline(always)]
fn scan<const D: usize>(pairs: &mut Vec<(u32, u32)>, i: u32, xi: &Vector<D>, js: &[u32], xs: [&[f64]; D], cutoff2: f64) {
    const BLOCK: usize = 32;
    let mut d2 = [0.0f64; BLOCK];
    let mut start = 0;
    while start < js.len() {
        let len = BLOCK.min(js.len() - start);
        d2[..len].fill(0.0);
        for (a, coords) in xs.iter().enumerate() {
            let c = xi[a];
            for (d, &x) in d2[..len].iter_mut().zip(&coords[start..start + len]) {
                let t = c - x;
                *d += t * t;
            }
        }
        for (k, &d) in d2[..len].iter().enumerate() {
            if d < cutoff2 {
                let j = js[start + k];
                pairs.push((i.min(j), i.max(j)));
            }
        }
        start += len;
    }
}

/// A half neighbour list: every pair i < j with |rᵢⱼ| < cutoff (minimum image) once.
///
/// Pair `p` has `first[p] = i < second[p] = j`. Pairs are numbered by their first particle
/// (`offsets[i]..offsets[i + 1]` are the pairs of i with larger partners, in cell-list
/// order), and a transposed index lists, for each j, the pairs in which it is the second
/// member (ascending pair number). The forces are evaluated once per pair and gathered per
/// particle through these two indices in a fixed order, so the result does not depend on
/// the number of threads.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    first: Vec<u32>,
    second: Vec<u32>,
    in_offsets: Vec<usize>,
    in_pairs: Vec<u32>,
    cutoff: f64,
}

impl NeighbourList {
    /// Builds the list with a cell list (in parallel over particles; deterministic order).
    pub fn build<const D: usize>(domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) -> Result<Self, SphError> {
        let n = positions.len();
        if n > u32::MAX as usize {
            return Err(SphError::InvalidParameter { field: "particles", value: n as f64, reason: "at most 2^32 − 1 particles".into() });
        }
        let cells = CellList::build(domain, positions, cutoff)?;
        let cutoff2 = cutoff * cutoff;
        // Positions copied in cell order: each candidate cell is then one contiguous run of
        // memory instead of scattered loads.
        let sorted = cells.sorted_indices();
        // The shifted search needs every position inside the box along periodic axes (the
        // integrators keep them wrapped; a user's raw input may not be).
        let inside = positions.iter().all(|x| (0..D).all(|a| !domain.periodic[a] || (x[a] >= domain.lower[a] && x[a] < domain.upper[a])));
        let sorted_positions: Vec<Vector<D>> = sorted.iter().map(|&j| positions[j as usize]).collect();
        if inside && (0..D).all(|a| !domain.periodic[a] || cells.counts[a] >= 3) {
            return Ok(Self::from_pairs(n, cells.half_stencil_pairs(&sorted_positions, cutoff2), cutoff));
        }
        const CHUNK: usize = 512;
        let chunks: Vec<(Vec<usize>, Vec<u32>)> = positions
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(chunk, xs)| {
                let mut lens = Vec::with_capacity(xs.len());
                let mut rows = Vec::with_capacity(xs.len() * 16);
                for (k, xi) in xs.iter().enumerate() {
                    let i = (chunk * CHUNK + k) as u32;
                    let before = rows.len();
                    if inside {
                        // Wrapped positions: the cell's periodic shift replaces the per-pair
                        // minimum image (the costliest part of this loop, measured).
                        cells.for_each_adjacent_shifted(xi, |range, shift, exact| {
                            let xs = xi - shift;
                            for (&j, xj) in sorted[range.clone()].iter().zip(&sorted_positions[range]) {
                                if j > i {
                                    let d = if exact { xs - xj } else { domain.minimum_image(xi - xj) };
                                    if d.norm_squared() < cutoff2 {
                                        rows.push(j);
                                    }
                                }
                            }
                        });
                    } else {
                        cells.for_each_adjacent_range(xi, |range| {
                            for (&j, xj) in sorted[range.clone()].iter().zip(&sorted_positions[range]) {
                                if j > i && domain.minimum_image(xi - xj).norm_squared() < cutoff2 {
                                    rows.push(j);
                                }
                            }
                        });
                    }
                    lens.push(rows.len() - before);
                }
                (lens, rows)
            })
            .collect();
        let total: usize = chunks.iter().map(|c| c.1.len()).sum();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        let mut second = Vec::with_capacity(total);
        let mut first = Vec::with_capacity(total);
        for (lens, rows) in chunks {
            for l in lens {
                let i = offsets.len() - 1;
                offsets.push(offsets[i] + l);
                first.extend(std::iter::repeat_n(i as u32, l));
            }
            second.extend_from_slice(&rows);
        }
        Ok(Self::with_transpose(n, offsets, first, second, cutoff))
    }

    /// The list from pairs (i < j) found in a fixed order: rows by first member, each in the
    /// order found (a stable counting sort).
    fn from_pairs(n: usize, chunks: Vec<Vec<(u32, u32)>>, cutoff: f64) -> Self {
        let total: usize = chunks.iter().map(Vec::len).sum();
        let mut offsets = vec![0usize; n + 1];
        for &(i, _) in chunks.iter().flatten() {
            offsets[i as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut first = vec![0u32; total];
        let mut second = vec![0u32; total];
        for &(i, j) in chunks.iter().flatten() {
            let at = &mut fill[i as usize];
            first[*at] = i;
            second[*at] = j;
            *at += 1;
        }
        Self::with_transpose(n, offsets, first, second, cutoff)
    }

    /// Adds the transposed index to rows `offsets`, `first`, `second`.
    fn with_transpose(n: usize, offsets: Vec<usize>, first: Vec<u32>, second: Vec<u32>, cutoff: f64) -> Self {
        let total = second.len();
        // Transpose by a counting sort over the second members (stable: ascending pair).
        let mut in_offsets = vec![0usize; n + 1];
        for &j in &second {
            in_offsets[j as usize + 1] += 1;
        }
        for j in 0..n {
            in_offsets[j + 1] += in_offsets[j];
        }
        let mut fill = in_offsets.clone();
        let mut in_pairs = vec![0u32; total];
        for (p, &j) in second.iter().enumerate() {
            in_pairs[fill[j as usize]] = p as u32;
            fill[j as usize] += 1;
        }
        Self { offsets, first, second, in_offsets, in_pairs, cutoff }
    }

    /// Pair numbers and partners of particle `i`'s pairs with larger partners.
    #[inline]
    pub fn upper(&self, i: usize) -> (std::ops::Range<usize>, &[u32]) {
        let r = self.offsets[i]..self.offsets[i + 1];
        let s = &self.second[r.clone()];
        (r, s)
    }

    /// Pair numbers in which particle `j` is the second (larger) member.
    #[inline]
    pub fn lower_pairs(&self, j: usize) -> &[u32] {
        &self.in_pairs[self.in_offsets[j]..self.in_offsets[j + 1]]
    }

    /// First (smaller) member of pair `p`.
    #[inline]
    pub fn first(&self, p: usize) -> usize {
        self.first[p] as usize
    }

    /// Calls `f(j)` for every neighbour of `i` (larger partners first, then smaller).
    #[inline]
    pub fn for_each_neighbour(&self, i: usize, mut f: impl FnMut(usize)) {
        for &j in self.upper(i).1 {
            f(j as usize);
        }
        for &p in self.lower_pairs(i) {
            f(self.first[p as usize] as usize);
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
        let mut p: Vec<(usize, usize)> = self.first.iter().zip(&self.second).map(|(&i, &j)| (i as usize, j as usize)).collect();
        p.sort_unstable();
        p
    }

    /// Evaluates `eval(i, j)` once per pair (in parallel) and sums the per-particle
    /// contributions deterministically: `out[i] += to_first(value, j)` over i's upper pairs
    /// in order, then `out[j] += to_second(value, i)` over j's lower pairs in order.
    /// `buffer` is scratch reused between calls.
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
        const BLOCK: usize = 256;
        let n = self.len();
        // Every slot is overwritten below (each pair belongs to exactly one particle's upper
        // range), so only a size change needs filling: a serial memset of the whole buffer
        // every step measurably limited the two-thread speed-up.
        if buffer.len() != self.pair_count() {
            buffer.clear();
            buffer.resize(self.pair_count(), T::default());
        }
        // Split the pair buffer at particle-block boundaries: block b owns the pairs of its
        // particles, so blocks write disjoint slices.
        let mut slices = Vec::with_capacity(n.div_ceil(BLOCK));
        let mut rest: &mut [T] = buffer.as_mut_slice();
        for b in 0..n.div_ceil(BLOCK) {
            let lo = self.offsets[b * BLOCK];
            let hi = self.offsets[((b + 1) * BLOCK).min(n)];
            let (head, tail) = rest.split_at_mut(hi - lo);
            slices.push(head);
            rest = tail;
        }
        out.par_chunks_mut(BLOCK).zip(slices.into_par_iter()).enumerate().for_each(|(b, (outs, pairs))| {
            let base_pair = self.offsets[b * BLOCK];
            for (k, acc) in outs.iter_mut().enumerate() {
                let i = b * BLOCK + k;
                let mut sum = A::default();
                let (range, partners) = self.upper(i);
                for (p, &j) in range.zip(partners) {
                    let v = eval(i, j as usize);
                    pairs[p - base_pair] = v;
                    sum += to_first(&v, j as usize);
                }
                *acc = sum;
            }
        });
        let buffer = &*buffer;
        out.par_iter_mut().enumerate().for_each(|(j, acc)| {
            let mut sum = *acc;
            for &p in self.lower_pairs(j) {
                sum += to_second(&buffer[p as usize], self.first[p as usize] as usize);
            }
            *acc = sum;
        });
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
