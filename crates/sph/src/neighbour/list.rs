//! The half neighbour list in cell (rank) order.

use super::scan::RowChunk;
use super::transpose::Transpose;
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
/// **Rows.** Rank r's row holds the partners its cell's scan found (the later members of its
/// cell and the members of the forward cells). Each row is stored padded to a multiple of
/// [`LANES`] with the sentinel rank `len()` ([`NeighbourList::padded_row`]), which names no
/// particle (a pair kernel gives it a record that contributes nothing), so that a kernel
/// working on [`LANES`] partners at a time needs no remainder loop; pair numbers are slots
/// of that padded storage (`upper(r)` gives the real pairs only).
///
/// **Blocks.** The rows are grouped in blocks of [`PAIR_BLOCK`] consecutive ranks, a
/// function of the data alone (never of the thread count). Each block has a *halo*, the
/// sorted distinct partner ranks its rows name ([`NeighbourList::halo`]), and each pair slot
/// the index of its partner in its block's halo ([`NeighbourList::padded_slots`]; the
/// padding gets the index one past the halo). A block can so sum its partner contributions
/// into a private window of its halo's length and the windows be merged in block order
/// ([`NeighbourList::merge_windows`]), with the same result on any number of threads.
///
/// **Transpose.** For each rank the pairs in which it is the second member (ascending pair
/// number), built on first use after each build (`lower_pairs`, `for_each_neighbour`,
/// `symmetric_sum`): the force pass of `Solver` does not need it.
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    order: Vec<u32>,
    rank: Vec<u32>,
    /// `offsets[r]..offsets[r + 1]`: rank r's padded row in `second`.
    pub(super) offsets: Vec<usize>,
    /// Real partners in each row (the rest of the padded row is the sentinel rank `len()`).
    pub(super) lens: Vec<u32>,
    pub(super) second: Vec<u32>,
    pub(super) pairs: usize,
    /// Candidate pairs the last build's distance scan looked at.
    candidates: usize,
    blocks: Vec<PairBlock>,
    /// Each block's halo: its sorted distinct partner ranks.
    halos: Vec<Vec<u32>>,
    /// Per pair slot (the layout of `second`): the partner's index in its block's halo.
    slots: Vec<u32>,
    pub(super) transpose: std::sync::OnceLock<Transpose>,
    cutoff: f64,
    /// Which [`Lanes`](crate::lanes::Lanes) the distance scan of a build uses (every path
    /// finds the same rows in the same order).
    lane_path: crate::lanes::LanePath,
    /// Build scratch: coordinates by rank, axis by axis, each axis followed by the scan's
    /// `WIDTH` padding values (`axes[a * (n + WIDTH) + r]`).
    axes: Vec<f64>,
    /// Build scratch: each parallel task's rows.
    chunks: Vec<RowChunk>,
}

/// Partners a pair kernel evaluates at once; rows are padded to a multiple of it.
pub const LANES: usize = 4;

/// Ranks per block of the pair kernel's accumulation (see [`NeighbourList`], "Blocks").
pub const PAIR_BLOCK: usize = 256;

/// One block of [`PAIR_BLOCK`] consecutive rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PairBlock {
    /// First rank of the block.
    pub start: u32,
    /// One past the last rank of the block.
    pub end: u32,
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
            self.axes.extend([0.0; crate::lanes::WIDTH]);
        }
        // The shifted search needs every position inside the box along periodic axes (the
        // integrators keep them wrapped; a user's raw input may not be).
        let inside = positions.iter().all(|x| (0..D).all(|a| !domain.periodic[a] || (x[a] >= domain.lower[a] && x[a] < domain.upper[a])));
        let mut chunks = std::mem::take(&mut self.chunks);
        if inside && (0..D).all(|a| !domain.periodic[a] || cells.counts[a] >= 3) {
            cells.half_stencil_rows(&self.axes, cutoff * cutoff, &mut chunks, self.lane_path);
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
            out.candidates = 0;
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

    /// Lays the rows out padded (the chunks are in rank order), in parallel over chunks, and
    /// finds the blocks' halos and the pairs' halo indices, in parallel over blocks.
    fn assemble(&mut self, chunks: &[RowChunk]) {
        let n = self.order.len();
        self.candidates = chunks.iter().map(|c| c.candidates).sum();
        self.transpose = std::sync::OnceLock::new();
        self.lens.clear();
        for chunk in chunks {
            self.lens.extend_from_slice(&chunk.lens);
        }
        debug_assert_eq!(self.lens.len(), n);
        self.offsets.clear();
        self.offsets.reserve(n + 1);
        self.offsets.push(0);
        let mut at = 0usize;
        let mut pairs = 0usize;
        for &len in &self.lens {
            at += (len as usize).div_ceil(LANES) * LANES;
            pairs += len as usize;
            self.offsets.push(at);
        }
        self.pairs = pairs;
        self.second.resize(at, 0);
        // Each chunk's padded rows as one slice of `second`, split off in rank order.
        let mut jobs = Vec::with_capacity(chunks.len());
        let mut rest = self.second.as_mut_slice();
        let mut r0 = 0usize;
        for chunk in chunks {
            let r1 = r0 + chunk.lens.len();
            let (mine, tail) = rest.split_at_mut(self.offsets[r1] - self.offsets[r0]);
            jobs.push((r0, chunk, mine));
            rest = tail;
            r0 = r1;
        }
        let sentinel = n as u32;
        jobs.into_par_iter().for_each(|(_, chunk, out)| {
            let (mut read, mut write) = (0usize, 0usize);
            for &len in &chunk.lens {
                let len = len as usize;
                let padded = len.div_ceil(LANES) * LANES;
                out[write..write + len].copy_from_slice(&chunk.rows[read..read + len]);
                out[write + len..write + padded].fill(sentinel);
                read += len;
                write += padded;
            }
        });
        self.blocks.clear();
        self.blocks.extend(
            (0..n.div_ceil(PAIR_BLOCK)).map(|b| PairBlock { start: (b * PAIR_BLOCK) as u32, end: ((b + 1) * PAIR_BLOCK).min(n) as u32 }),
        );
        self.halos.resize_with(self.blocks.len(), Vec::new);
        self.slots.resize(at, 0);
        let offsets = &self.offsets;
        let second = &self.second;
        let mut jobs = Vec::with_capacity(self.blocks.len());
        let mut rest = self.slots.as_mut_slice();
        for block in &self.blocks {
            let (mine, tail) = rest.split_at_mut(offsets[block.end as usize] - offsets[block.start as usize]);
            jobs.push((*block, mine));
            rest = tail;
        }
        // Each task marks the partners it has seen (stamped with the block's number, so the
        // marks of earlier blocks never match) and collects each once, sorts them, writes
        // each partner's index in the sorted halo into its mark and reads the slots from the
        // marks.
        jobs.into_par_iter().zip(self.halos.par_iter_mut()).enumerate().with_min_len(4).for_each_init(
            || vec![(u32::MAX, 0u32); n],
            |seen, (b, ((block, slots), halo))| {
                let rows = &second[offsets[block.start as usize]..offsets[block.end as usize]];
                let stamp = b as u32;
                halo.clear();
                for &l in rows {
                    if l == sentinel {
                        continue;
                    }
                    let mark = &mut seen[l as usize];
                    if mark.0 != stamp {
                        mark.0 = stamp;
                        halo.push(l);
                    }
                }
                halo.sort_unstable();
                for (k, &l) in halo.iter().enumerate() {
                    seen[l as usize].1 = k as u32;
                }
                let padding = halo.len() as u32;
                for (slot, &l) in slots.iter_mut().zip(rows) {
                    *slot = if l == sentinel { padding } else { seen[l as usize].1 };
                }
            },
        );
    }

    /// The halo of block `b` (see [`NeighbourList`], "Blocks").
    #[inline]
    pub fn halo(&self, b: usize) -> &[u32] {
        &self.halos[b]
    }

    /// The halo indices of the partners of rank `r`'s padded row ([`NeighbourList::padded_row`]).
    #[inline]
    pub fn padded_slots(&self, r: usize) -> &[u32] {
        &self.slots[self.offsets[r]..self.offsets[r + 1]]
    }

    /// Adds the blocks' windows (`windows[b][j]`: the contribution to rank `halo(b)[j]`) into
    /// `out`, which holds ranks `first..first + out.len()`: for each rank the windows of the
    /// blocks whose halo holds it, in ascending block order, so the sums do not depend on how
    /// the caller splits `out` between threads.
    pub fn merge_windows<const W: usize>(&self, windows: &[Vec<[f64; W]>], first: usize, out: &mut [[f64; W]]) {
        let (lo, hi) = (first as u32, (first + out.len()) as u32);
        for (halo, window) in self.halos.iter().zip(windows) {
            let (j0, j1) = (halo.partition_point(|&l| l < lo), halo.partition_point(|&l| l < hi));
            for (&l, w) in halo[j0..j1].iter().zip(&window[j0..j1]) {
                let o = &mut out[(l - lo) as usize];
                for c in 0..W {
                    o[c] += w[c];
                }
            }
        }
    }

    /// Sets the instruction set of the builds' distance scan (default: detected at run time;
    /// the rows are the same on every path).
    pub fn set_lane_path(&mut self, path: crate::lanes::LanePath) {
        self.lane_path = path;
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

    /// Pair numbers and partner ranks of the row of rank `r` (its real pairs).
    #[inline]
    pub fn upper(&self, r: usize) -> (std::ops::Range<usize>, &[u32]) {
        let range = self.offsets[r]..self.offsets[r] + self.lens[r] as usize;
        let s = &self.second[range.clone()];
        (range, s)
    }

    /// The row of rank `r` padded with the sentinel rank `len()` to a multiple of [`LANES`]
    /// partners.
    #[inline]
    pub fn padded_row(&self, r: usize) -> &[u32] {
        &self.second[self.offsets[r]..self.offsets[r + 1]]
    }

    /// The blocks of the pair kernel's accumulation (see [`NeighbourList`], "Blocks").
    #[inline]
    pub fn blocks(&self) -> &[PairBlock] {
        &self.blocks
    }

    /// Pair numbers in which rank `r` is the second member.
    #[inline]
    pub fn lower_pairs(&self, r: usize) -> &[u32] {
        let t = self.transpose();
        &t.in_pairs[t.in_offsets[r]..t.in_offsets[r + 1]]
    }

    /// Rank of the first member (the row holding it) of pair `p`.
    #[inline]
    pub fn first(&self, p: usize) -> usize {
        self.transpose().first[p] as usize
    }

    /// Whether particles `i` and `j` are a pair of the list (particle indices). The pair is
    /// in the row of whichever of the two ranks the build's scan found it from, so both rows
    /// are looked at; no transposed index is needed.
    #[inline]
    pub fn has_pair(&self, i: usize, j: usize) -> bool {
        let (ri, rj) = (self.rank[i], self.rank[j]);
        self.upper(ri as usize).1.contains(&rj) || self.upper(rj as usize).1.contains(&ri)
    }

    /// Calls `f(j)` for every neighbour j of particle `i` (particle indices, not ranks; its
    /// row first, then the pairs in which it is the second member).
    #[inline]
    pub fn for_each_neighbour(&self, i: usize, mut f: impl FnMut(usize)) {
        let r = self.rank[i] as usize;
        for &l in self.upper(r).1 {
            f(self.order[l as usize] as usize);
        }
        let t = self.transpose();
        for &p in &t.in_pairs[t.in_offsets[r]..t.in_offsets[r + 1]] {
            f(self.order[t.first[p as usize] as usize] as usize);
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
        self.pairs
    }

    /// Candidate pairs the last build's half-stencil distance scan looked at (0 when the build
    /// took the full-stencil path): what a build's cost is divided by in docs/performance.md.
    pub fn candidates(&self) -> usize {
        self.candidates
    }

    /// Number of pair slots (pairs and row padding): the size of a per-pair buffer.
    pub fn pair_slots(&self) -> usize {
        self.second.len()
    }

    /// The cutoff the list was built for, m.
    pub fn cutoff(&self) -> f64 {
        self.cutoff
    }

    /// The unique pairs `(i, j)`, `i < j`, sorted.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let mut p: Vec<(usize, usize)> = (0..self.len())
            .flat_map(|k| {
                self.upper(k).1.iter().map(move |&l| {
                    let (i, j) = (self.order[k] as usize, self.order[l as usize] as usize);
                    (i.min(j), i.max(j))
                })
            })
            .collect();
        p.sort_unstable();
        p
    }
}
