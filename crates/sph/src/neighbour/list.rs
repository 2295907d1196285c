//! The half neighbour list in cell (rank) order.

use super::scan::RowChunk;
use super::CellList;
use crate::SphError;
use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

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

