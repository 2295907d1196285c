//! A bucket grid over surface elements: each element is listed in every cell its bounding
//! box (grown by a margin) overlaps, in element order, so a query returns the candidates of
//! one cell, ascending, each once.

use peristalsis_core::{Domain, Vector};

/// Most cells along one axis (the cell grows instead), so a runaway membrane cannot make
/// the grid unbounded.
const MAX_CELLS: usize = 1024;

pub(crate) struct ElementGrid<const D: usize> {
    origin: Vector<D>,
    cell: Vector<D>,
    dims: [usize; D],
    periodic: [bool; D],
    offsets: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<(Vector<D>, Vector<D>)>,
}

impl<const D: usize> ElementGrid<D> {
    /// A grid over `count` elements whose bounding boxes `bounds(e) = (lo, hi)` (unwrapped
    /// coordinates, any periodic image) are grown by `margin` (m).
    pub(crate) fn build(count: usize, domain: &Domain<D>, margin: f64, bounds: impl Fn(usize) -> (Vector<D>, Vector<D>)) -> Self {
        let boxes: Vec<(Vector<D>, Vector<D>)> = (0..count)
            .map(|e| {
                let (lo, hi) = bounds(e);
                (lo.add_scalar(-margin), hi.add_scalar(margin))
            })
            .collect();
        // Cells a third of the largest grown box (but not below the margin): an element is
        // listed in up to 4^D cells, a query scans ~1/3^D of what one cell per box would give
        // (the paper scene: 38 ms per evaluation with box-sized cells, see docs/sealed-wall.md).
        let extent = boxes.iter().map(|(lo, hi)| (hi - lo).max()).fold(0.0, f64::max);
        let h = (extent / 3.0).max(margin).max(1e-9);
        let (mut origin, mut cell, mut dims) = (Vector::<D>::zeros(), Vector::<D>::zeros(), [1usize; D]);
        for a in 0..D {
            if domain.periodic[a] {
                let l = domain.upper[a] - domain.lower[a];
                dims[a] = ((l / h).floor() as usize).clamp(1, MAX_CELLS);
                origin[a] = domain.lower[a];
                cell[a] = l / dims[a] as f64;
            } else {
                let lo = boxes.iter().map(|b| b.0[a]).fold(f64::INFINITY, f64::min);
                let hi = boxes.iter().map(|b| b.1[a]).fold(f64::NEG_INFINITY, f64::max);
                let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo { (lo, hi) } else { (0.0, 1.0) };
                dims[a] = (((hi - lo) / h).ceil() as usize).clamp(1, MAX_CELLS);
                origin[a] = lo;
                cell[a] = (hi - lo) / dims[a] as f64;
            }
        }
        let mut grid = Self { origin, cell, dims, periodic: domain.periodic, offsets: Vec::new(), items: Vec::new(), boxes: Vec::new() };
        let cells = dims.iter().product::<usize>();
        let mut counts = vec![0u32; cells + 1];
        for b in &boxes {
            grid.for_each_cell(b, |c| counts[c + 1] += 1);
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[cells] as usize];
        for (e, b) in boxes.iter().enumerate() {
            grid.for_each_cell(b, |c| {
                items[fill[c] as usize] = e as u32;
                fill[c] += 1;
            });
        }
        grid.offsets = counts;
        grid.items = items;
        grid.boxes = boxes;
        grid
    }

    /// Index range of a box along axis `a`: the list of cell indices it overlaps.
    fn axis_cells(&self, a: usize, lo: f64, hi: f64) -> Vec<usize> {
        let n = self.dims[a];
        let i0 = ((lo - self.origin[a]) / self.cell[a]).floor();
        let i1 = ((hi - self.origin[a]) / self.cell[a]).floor();
        if !(i0.is_finite() && i1.is_finite()) {
            return (0..n).collect();
        }
        if self.periodic[a] {
            if i1 - i0 + 1.0 >= n as f64 {
                return (0..n).collect();
            }
            let mut v: Vec<usize> = (i0 as i64..=i1 as i64).map(|i| i.rem_euclid(n as i64) as usize).collect();
            v.sort_unstable();
            v
        } else {
            let (i0, i1) = (i0.max(0.0) as usize, i1.max(0.0) as usize);
            (i0.min(n - 1)..=i1.min(n - 1)).collect()
        }
    }

    fn for_each_cell(&self, b: &(Vector<D>, Vector<D>), mut f: impl FnMut(usize)) {
        let ranges: Vec<Vec<usize>> = (0..D).map(|a| self.axis_cells(a, b.0[a], b.1[a])).collect();
        let mut idx = [0usize; D];
        loop {
            let mut c = 0;
            for a in (0..D).rev() {
                c = c * self.dims[a] + ranges[a][idx[a]];
            }
            f(c);
            let mut a = 0;
            loop {
                idx[a] += 1;
                if idx[a] < ranges[a].len() {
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

    /// Whether `p` (in the unwrapped frame `bounds` used for element `e`) lies in e's grown box.
    #[inline]
    pub(crate) fn in_box(&self, e: usize, p: &Vector<D>) -> bool {
        let (lo, hi) = &self.boxes[e];
        (0..D).all(|a| p[a] >= lo[a] && p[a] <= hi[a])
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
