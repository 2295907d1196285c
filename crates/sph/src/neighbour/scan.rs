//! The half-stencil distance scan of a neighbour-list build.

use super::CellList;
use crate::lanes::{self, LanePath, Lanes, WithLanes, WIDTH};
use peristalsis_core::Vector;
use rayon::prelude::*;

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
    /// `axes[a * (n + WIDTH) + r]` is coordinate a of rank r (each axis padded with [`WIDTH`]
    /// values, which the scan reads and masks out). The rows are a function of the positions
    /// only (the same on any number of threads).
    pub(super) fn half_stencil_rows(&self, axes: &[f64], cutoff2: f64, chunks: &mut Vec<RowChunk>, path: LanePath) {
        let total: usize = self.counts.iter().product();
        let runs = forward_runs::<D>();
        chunks.resize_with(total.div_ceil(CELLS_PER_CHUNK), RowChunk::default);
        chunks.par_iter_mut().enumerate().for_each(|(chunk, out)| {
            lanes::run(path, ChunkScan { cells: self, axes, cutoff2, runs: &runs, chunk, out });
        });
    }
}

/// The scan of one chunk of cells as a [`WithLanes`] job.
struct ChunkScan<'a, const D: usize> {
    cells: &'a CellList<D>,
    axes: &'a [f64],
    cutoff2: f64,
    runs: &'a [([i64; D], i64, i64)],
    chunk: usize,
    out: &'a mut RowChunk,
}

impl<const D: usize> WithLanes for ChunkScan<'_, D> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let ChunkScan { cells, axes, cutoff2, runs, chunk, out } = self;
        let n = cells.sorted.len();
        let axis = |a: usize| &axes[a * (n + WIDTH)..(a + 1) * (n + WIDTH)];
        let total: usize = cells.counts.iter().product();
        {
            out.lens.clear();
            out.rows.clear();
            out.candidates = 0;
            let mut pieces = Vec::new();
            let mut coords = [0usize; D];
            for c in chunk * CELLS_PER_CHUNK..((chunk + 1) * CELLS_PER_CHUNK).min(total) {
                let (lo, hi) = (cells.cell_start[c], cells.cell_start[c + 1]);
                if lo == hi {
                    continue;
                }
                let mut rest = c;
                for a in (0..D).rev() {
                    coords[a] = rest % cells.counts[a];
                    rest /= cells.counts[a];
                }
                cells.forward_pieces(&coords, runs, &mut pieces);
                for r in lo..hi {
                    let before = out.rows.len();
                    let xi = Vector::<D>::from_fn(|a, _| axis(a)[r]);
                    scan::<L, D>(&mut out.rows, r + 1, hi - r - 1, &xi, std::array::from_fn(|a| &axis(a)[r + 1..]), cutoff2);
                    out.candidates += hi - r - 1;
                    for &(lo2, hi2, shift) in &pieces {
                        out.candidates += hi2 - lo2;
                        // The image of a member of the piece nearest to xᵢ is xⱼ + shift.
                        scan::<L, D>(&mut out.rows, lo2, hi2 - lo2, &(xi - shift), std::array::from_fn(|a| &axis(a)[lo2..]), cutoff2);
                    }
                    out.lens.push((out.rows.len() - before) as u32);
                }
            }
        }
    }
}

/// Cells per parallel task of the half-stencil search.
const CELLS_PER_CHUNK: usize = 64;

/// One parallel task's rows: the row length of each of its particles (in rank order) and
/// the partners' ranks, row after row. Kept between builds (no allocation once grown).
#[derive(Debug, Clone, Default)]
pub(super) struct RowChunk {
    pub(super) lens: Vec<u32>,
    pub(super) rows: Vec<u32>,
    /// Candidates the task's scans looked at.
    pub(super) candidates: usize,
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

/// Appends the rank `base + k` of every candidate k < `count` (coordinates `xs[axis][k]`)
/// closer to `xi` than √`cutoff2`, four candidates at a time in the [`Lanes`] arithmetic:
/// the squared distances (summed axis by axis), then the partners among them compacted
/// without a branch (the hits, ~15% of candidates, are where the skin puts them: a branch
/// on them mispredicts). The last 1–3 candidates are one more group whose lanes past
/// `count` are masked out, so `xs` must hold `count + WIDTH − 1` values or more.
#[inline(always)]
fn scan<L: Lanes, const D: usize>(rows: &mut Vec<u32>, base: usize, count: usize, xi: &Vector<D>, xs: [&[f64]; D], cutoff2: f64) {
    let at = rows.len();
    rows.resize(at + count + WIDTH, 0);
    let out = &mut rows[at..];
    let bound = L::splat(cutoff2);
    let mut found = 0;
    let mut k = 0;
    while k + WIDTH <= count {
        found += distances::<L, D>(xi, &xs, k).compact_less(bound, (base + k) as u32, &mut out[found..]);
        k += WIDTH;
    }
    if k < count {
        // Lanes at or past `count` read the next ranks (or the padding): never partners.
        let d2 = distances::<L, D>(xi, &xs, k);
        let d2 = L::from_array([0.0, 1.0, 2.0, 3.0]).select_lt(L::splat((count - k) as f64), d2, L::splat(f64::INFINITY));
        found += d2.compact_less(bound, (base + k) as u32, &mut out[found..]);
    }
    rows.truncate(at + found);
}

/// The squared distances from `xi` of candidates `k..k + WIDTH` (coordinates `xs[axis]`),
/// summed axis by axis.
// A function, not a closure: a closure is not compiled with the instruction set of the
// `Lanes` job that calls it, so its lane operations would not be inlined.
#[inline(always)]
fn distances<L: Lanes, const D: usize>(xi: &Vector<D>, xs: &[&[f64]; D], k: usize) -> L {
    let t = L::splat(xi[0]) - L::from_array(xs[0][k..k + WIDTH].try_into().expect("four candidates"));
    let mut d2 = t * t;
    for a in 1..D {
        let t = L::splat(xi[a]) - L::from_array(xs[a][k..k + WIDTH].try_into().expect("four candidates"));
        d2 = d2 + t * t;
    }
    d2
}
