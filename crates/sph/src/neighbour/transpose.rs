//! The transposed index of a [`NeighbourList`] (for each rank the pairs in which it is the
//! second member) and the symmetric pair sum that reads it.

use super::NeighbourList;
use rayon::prelude::*;

/// The transposed index of a [`NeighbourList`] (see there).
#[derive(Debug, Clone, Default)]
pub(super) struct Transpose {
    /// Row (first member) of each pair slot.
    pub(super) first: Vec<u32>,
    pub(super) in_offsets: Vec<usize>,
    pub(super) in_pairs: Vec<u32>,
}

impl NeighbourList {
    /// The transposed index, built on first use after a build.
    pub(super) fn transpose(&self) -> &Transpose {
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
