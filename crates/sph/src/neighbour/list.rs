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
    offsets: Vec<usize>,
    /// Real partners in each row (the rest of the padded row is r itself).
    lens: Vec<u32>,
    second: Vec<u32>,
    pairs: usize,
    /// Candidate pairs the last build's distance scan looked at.
    candidates: usize,
    blocks: Vec<PairBlock>,
    /// Each block's halo: its sorted distinct partner ranks.
    halos: Vec<Vec<u32>>,
    /// Per pair slot (the layout of `second`): the partner's index in its block's halo.
    slots: Vec<u32>,
    transpose: std::sync::OnceLock<Transpose>,
    cutoff: f64,
    /// Which [`Lanes`](crate::lanes::Lanes) the distance scan of a build uses (every path
    /// finds the same rows in the same order).
    lane_path: crate::lanes::LanePath,
    /// Build scratch: coordinates by rank, axis by axis (`axes[a * n + r]`).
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

/// The transposed index of a [`NeighbourList`] (see there).
#[derive(Debug, Clone, Default)]
struct Transpose {
    /// Row (first member) of each pair slot.
    first: Vec<u32>,
    in_offsets: Vec<usize>,
    in_pairs: Vec<u32>,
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
        // marks of earlier blocks never match), numbers them in order of appearance, then
        // sorts the halo and renumbers the slots.
        jobs.into_par_iter().zip(self.halos.par_iter_mut()).enumerate().with_min_len(4).for_each_init(
            || (vec![(u32::MAX, 0u32); n], Vec::new(), Vec::new()),
            |(seen, order, renumber), (b, ((block, slots), halo))| {
                let rows = &second[offsets[block.start as usize]..offsets[block.end as usize]];
                let stamp = b as u32;
                halo.clear();
                for (slot, &l) in slots.iter_mut().zip(rows) {
                    if l == sentinel {
                        *slot = u32::MAX;
                        continue;
                    }
                    let mark = &mut seen[l as usize];
                    if mark.0 != stamp {
                        *mark = (stamp, halo.len() as u32);
                        halo.push(l);
                    }
                    *slot = mark.1;
                }
                order.clear();
                order.extend(0..halo.len() as u32);
                order.sort_unstable_by_key(|&k| halo[k as usize]);
                renumber.clear();
                renumber.resize(halo.len(), 0u32);
                for (new, &old) in order.iter().enumerate() {
                    renumber[old as usize] = new as u32;
                }
                halo.sort_unstable();
                let padding = halo.len() as u32;
                for slot in slots.iter_mut() {
                    *slot = if *slot == u32::MAX { padding } else { renumber[*slot as usize] };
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

    /// The transposed index, built on first use after a build.
    fn transpose(&self) -> &Transpose {
        self.transpose.get_or_init(|| {
            let n = self.len();
            let mut t = Transpose { first: vec![0; self.second.len()], in_offsets: vec![0; n + 1], in_pairs: vec![0; self.pairs] };
            for r in 0..n {
                t.first[self.offsets[r]..self.offsets[r + 1]].fill(r as u32);
            }
            for r in 0..n {
                for &j in self.upper(r).1 {
                    t.in_offsets[j as usize + 1] += 1;
                }
            }
            for j in 0..n {
                t.in_offsets[j + 1] += t.in_offsets[j];
            }
            // Stable by pair slot: rows in rank order, each row in list order.
            let mut fill = t.in_offsets.clone();
            for r in 0..n {
                let (range, partners) = self.upper(r);
                for (p, &j) in range.zip(partners) {
                    t.in_pairs[fill[j as usize]] = p as u32;
                    fill[j as usize] += 1;
                }
            }
            t
        })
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
        // Every pair slot read below is written first (each pair belongs to exactly one row; the
        // padding slots are never read), so only a size change needs filling: a serial memset
        // of the whole buffer every step measurably limited the two-thread speed-up.
        if buffer.len() != self.pair_slots() {
            buffer.clear();
            buffer.resize(self.pair_slots(), T::default());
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
        let t = self.transpose();
        out[..n].par_iter_mut().enumerate().for_each(|(l, acc)| {
            let mut sum = *acc;
            for &p in &t.in_pairs[t.in_offsets[l]..t.in_offsets[l + 1]] {
                sum += to_second(&buffer[p as usize], t.first[p as usize] as usize);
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
