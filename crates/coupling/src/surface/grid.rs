//! A bucket grid over surface elements: each element is listed in every cell its bounding
//! box (grown by a margin) overlaps, in element order, so a query returns the candidates of
//! one cell, ascending, each once.

use peristalsis_core::{Domain, Vector};
use rayon::prelude::*;

/// Most cells along one axis (the cell grows instead), so a runaway membrane cannot make
/// the grid unbounded.
const MAX_CELLS: usize = 1024;

#[derive(Debug, Clone)]
pub(crate) struct ElementGrid<const D: usize> {
    origin: [f64; D],
    cell: [f64; D],
    dims: [usize; D],
    periodic: [bool; D],
    offsets: Vec<u32>,
    fill: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<(Vector<D>, Vector<D>)>,
}

impl<const D: usize> Default for ElementGrid<D> {
    fn default() -> Self {
        Self {
            origin: [0.0; D],
            cell: [1.0; D],
            dims: [1; D],
            periodic: [false; D],
            offsets: Vec::new(),
            fill: Vec::new(),
            items: Vec::new(),
            boxes: Vec::new(),
        }
    }
}

impl<const D: usize> ElementGrid<D> {
    /// The grid over `count` elements with the boxes `bounds(e) = (lo, hi)` (unwrapped
    /// coordinates, any periodic image; already grown by the search's margin), cells at least
    /// `min_cell` wide (m). The arrays are reused, so a rebuild allocates nothing once they
    /// have grown.
    pub(crate) fn rebuild(&mut self, count: usize, domain: &Domain<D>, min_cell: f64, bounds: impl Fn(usize) -> (Vector<D>, Vector<D>)) {
        self.boxes.clear();
        self.boxes.extend((0..count).map(bounds));
        let boxes = &self.boxes;
        // Cells a third of the largest box (but not below the margin): an element is
        // listed in up to 4^D cells, a query scans ~1/3^D of what one cell per box would give
        // (box-sized cells measured against these in docs/sealed-wall.md §1).
        let extent = boxes.iter().map(|(lo, hi)| (hi - lo).max()).fold(0.0, f64::max);
        let h = (extent / 3.0).max(min_cell).max(1e-9);
        for a in 0..D {
            if domain.periodic[a] {
                let l = domain.upper[a] - domain.lower[a];
                self.dims[a] = ((l / h).floor() as usize).clamp(1, MAX_CELLS);
                self.origin[a] = domain.lower[a];
                self.cell[a] = l / self.dims[a] as f64;
            } else {
                let lo = boxes.iter().map(|b| b.0[a]).fold(f64::INFINITY, f64::min);
                let hi = boxes.iter().map(|b| b.1[a]).fold(f64::NEG_INFINITY, f64::max);
                let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo { (lo, hi) } else { (0.0, 1.0) };
                self.dims[a] = (((hi - lo) / h).ceil() as usize).clamp(1, MAX_CELLS);
                self.origin[a] = lo;
                self.cell[a] = (hi - lo) / self.dims[a] as f64;
            }
        }
        self.periodic = domain.periodic;
        let cells = self.dims.iter().product::<usize>();
        let mut counts = std::mem::take(&mut self.offsets);
        counts.clear();
        counts.resize(cells + 1, 0);
        for b in &self.boxes {
            self.for_each_cell(b, |c| counts[c + 1] += 1);
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = std::mem::take(&mut self.fill);
        fill.clone_from(&counts);
        let mut items = std::mem::take(&mut self.items);
        items.clear();
        items.resize(counts[cells] as usize, 0);
        for (e, b) in self.boxes.iter().enumerate() {
            self.for_each_cell(b, |c| {
                items[fill[c] as usize] = e as u32;
                fill[c] += 1;
            });
        }
        self.offsets = counts;
        self.fill = fill;
        self.items = items;
    }

    /// Whether the grid lists each of `count` elements wherever its box `bounds(e)` reaches:
    /// each box lies inside the one the grid was built with (so in the cells listing it).
    pub(crate) fn covers(&self, count: usize, bounds: impl Fn(usize) -> (Vector<D>, Vector<D>) + Sync) -> bool {
        count == self.boxes.len()
            && count > 0
            && self.boxes.par_iter().enumerate().all(|(e, (lo, hi))| {
                let (l, h) = bounds(e);
                (0..D).all(|a| l[a] >= lo[a] && h[a] <= hi[a])
            })
    }

    /// The cells a box overlaps along axis `a`: `(first, count)`, the cells `first, first + 1,
    /// …` (wrapped along a periodic axis), in no particular order (each cell once).
    fn axis_cells(&self, a: usize, lo: f64, hi: f64) -> (usize, usize) {
        let n = self.dims[a];
        let i0 = ((lo - self.origin[a]) / self.cell[a]).floor();
        let i1 = ((hi - self.origin[a]) / self.cell[a]).floor();
        if !(i0.is_finite() && i1.is_finite()) {
            return (0, n);
        }
        if self.periodic[a] {
            if i1 - i0 + 1.0 >= n as f64 {
                return (0, n);
            }
            ((i0 as i64).rem_euclid(n as i64) as usize, (i1 - i0) as usize + 1)
        } else {
            let (i0, i1) = (i0.max(0.0) as usize, i1.max(0.0) as usize);
            let (i0, i1) = (i0.min(n - 1), i1.min(n - 1));
            (i0, i1 - i0 + 1)
        }
    }

    /// Calls `f(cell)` for every cell the box overlaps, each once (the order does not matter
    /// to the grid: an element is listed once per cell, and cells list elements ascending).
    fn for_each_cell(&self, b: &(Vector<D>, Vector<D>), mut f: impl FnMut(usize)) {
        let ranges: [(usize, usize); D] = std::array::from_fn(|a| self.axis_cells(a, b.0[a], b.1[a]));
        let mut idx = [0usize; D];
        loop {
            let mut c = 0;
            for a in (0..D).rev() {
                let (first, _) = ranges[a];
                let mut k = first + idx[a];
                if k >= self.dims[a] {
                    k -= self.dims[a];
                }
                c = c * self.dims[a] + k;
            }
            f(c);
            let mut a = 0;
            loop {
                idx[a] += 1;
                if idx[a] < ranges[a].1 {
                    break;
                }
                idx[a] = 0;
                a += 1;
                if a == D {
                    return;
                }
            }
        }
    }

    /// The candidate elements of the cell holding `p` (ascending), empty outside the grid.
    pub(crate) fn candidates(&self, p: &Vector<D>) -> &[u32] {
        let mut c = 0;
        for a in (0..D).rev() {
            let n = self.dims[a];
            let i = ((p[a] - self.origin[a]) / self.cell[a]).floor();
            let i = if self.periodic[a] {
                if !i.is_finite() {
                    return &[];
                }
                (i as i64).rem_euclid(n as i64) as usize
            } else if i >= 0.0 && i < n as f64 {
                i as usize
            } else {
                return &[];
            };
            c = c * n + i;
        }
        &self.items[self.offsets[c] as usize..self.offsets[c + 1] as usize]
    }
}
