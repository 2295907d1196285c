//! The pair pass: pressure, viscous and continuity terms of every listed pair, summed per
//! particle (docs/model.md §2.1).
//!
//! For a pair of ranks k (the row) and l (its partner), with rₖₗ the minimum-image
//! separation, F = W'(r)/r and Π, K the [`Viscosity`] model's scalars:
//!
//! G = −(Pₖ/ρₖ² + Pₗ/ρₗ² + Π) F rₖₗ + K vₖₗ,  s = (vₖₗ·rₖₗ) F,
//!
//! and aₖ += mₗG, aₗ −= mₖG, ρ̇ₖ += mₗs, ρ̇ₗ += mₖs (the forces mₖmₗG are equal and opposite).
//!
//! **Lanes.** A row is read [`LANES`] partners at a time (rows are padded with a sentinel
//! partner, a record of zero mass and velocity at 10³⁰ m, past every support radius, whose
//! kernel factor and so every term is exactly zero), in the [`Lanes`] arithmetic: the terms of the lanes are computed side by side and
//! the row's own sums kept per lane, combined at the end of the row as
//! (lane 0 + lane 1) + (lane 2 + lane 3). The order of every floating-point operation is
//! fixed by this source, not by the instruction set: the AVX2 and portable instances give
//! the same bits (tested), and neither uses fused multiply-adds.
//!
//! **Blocks.** The rows are summed in the neighbour list's [`PairBlock`]s, fixed by the data:
//! a block writes its rows' own sums and adds its partner contributions into a private
//! window over its halo (its distinct partners); the windows are then added into the sums in
//! block order ([`NeighbourList::merge_windows`]).
//! No pair buffer is stored, no two threads write the same memory, and the result is the
//! same for any number of threads.
//!
//! **Dispatch.** The kernel and viscosity model are resolved to their concrete types once
//! per pass ([`Kernel::visit`], [`Viscosity::visit`]), and the terms a model has zero
//! ([`Viscosity::RADIAL`], [`Viscosity::ALONG_VELOCITY`]) are not computed.

use crate::kernel::{Kernel, KernelVisitor};
use crate::lanes::{self, LanePath, Lanes, Leading, Records, WithLanes};
use crate::neighbour::{NeighbourList, PairBlock, LANES, PAIR_BLOCK};
use crate::viscosity::{LanePairs, Viscosity, ViscosityVisitor};
use peristalsis_core::Domain;
use rayon::prelude::*;

/// Per-rank sums of the pair pass: acceleration components `0..D`, density rate at slot 3.
pub(super) type PairSums = [f64; 4];

/// Slot of the density rate in [`PairSums`].
const RATE: usize = 3;

/// What the pair pass reads of each particle, by rank: records of [`stride`] values
/// (position, extrapolated velocity ṽ, the velocity the viscous terms see, density, P/ρ²,
/// mass).
pub(super) fn stride(dimension: usize) -> usize {
    3 * dimension + 3
}

/// Position of the sentinel partner of the row padding, m: beyond any support radius from
/// any particle position (and finite, so that every term is a finite value times a zero
/// kernel factor).
pub(super) const SENTINEL_POSITION: f64 = 1e30;

/// Values of a 3D record ([`stride`]`(3)`): read by [`Lanes::load_records`] where the records
/// are this long.
const WHOLE: usize = 12;

/// Offsets of the fields of a record (see [`stride`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Fields {
    pub position: usize,
    pub velocity: usize,
    pub viscous_velocity: usize,
    pub density: usize,
    pub pressure_term: usize,
    pub mass: usize,
}

impl Fields {
    pub(super) fn new(dimension: usize) -> Self {
        let d = dimension;
        Self { position: 0, velocity: d, viscous_velocity: 2 * d, density: 3 * d, pressure_term: 3 * d + 1, mass: 3 * d + 2 }
    }
}

/// The box lengths and half lengths of the periodic axes (the minimum image: x − L for
/// x > L/2, x + L for x < −L/2, as [`Domain::minimum_image`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct PeriodicImages<const D: usize> {
    periodic: [bool; D],
    length: [f64; D],
    half: [f64; D],
}

impl<const D: usize> PeriodicImages<D> {
    pub(super) fn new(domain: &Domain<D>) -> Self {
        let length: [f64; D] = std::array::from_fn(|a| domain.upper[a] - domain.lower[a]);
        Self { periodic: domain.periodic, length, half: length.map(|l| 0.5 * l) }
    }

    #[inline(always)]
    fn minimum_image<L: Lanes>(&self, a: usize, x: L) -> L {
        if !self.periodic[a] {
            return x;
        }
        let (l, h) = (L::splat(self.length[a]), L::splat(self.half[a]));
        x.select_gt(h, x - l, x.select_lt(-h, x + l, x))
    }
}

/// Everything the pair pass reads, for one evaluation.
pub(super) struct PairPass<'a, const D: usize> {
    /// Records by rank (see [`stride`]).
    pub inputs: &'a [f64],
    pub list: &'a NeighbourList,
    pub images: PeriodicImages<D>,
    /// Sound speed of every particle (one equation of state), m/s.
    pub sound_speed: f64,
    /// Whether the viscous terms see velocities of their own (mirrored wall velocities).
    pub mirror: bool,
    pub path: LanePath,
}

impl<const D: usize> PairPass<'_, D> {
    /// Evaluates the pass: `sums[r]` (by rank) gets rank r's pair sums; `windows` is scratch
    /// kept between calls.
    pub(super) fn run<K: Kernel, V: Viscosity>(
        &self,
        kernel: &K,
        viscosity: &V,
        sums: &mut Vec<PairSums>,
        windows: &mut Vec<Vec<PairSums>>,
    ) {
        kernel.visit(WithKernel { pass: self, viscosity, sums, windows });
    }
}

struct WithKernel<'p, 'a, const D: usize, V> {
    pass: &'p PairPass<'a, D>,
    viscosity: &'p V,
    sums: &'p mut Vec<PairSums>,
    windows: &'p mut Vec<Vec<PairSums>>,
}

impl<const D: usize, V: Viscosity> KernelVisitor for WithKernel<'_, '_, D, V> {
    type Output = ();
    fn visit<K: Kernel>(self, kernel: &K) {
        self.viscosity.visit(WithBoth { pass: self.pass, kernel, sums: self.sums, windows: self.windows });
    }
}

struct WithBoth<'p, 'a, const D: usize, K> {
    pass: &'p PairPass<'a, D>,
    kernel: &'p K,
    sums: &'p mut Vec<PairSums>,
    windows: &'p mut Vec<Vec<PairSums>>,
}

impl<const D: usize, K: Kernel> ViscosityVisitor for WithBoth<'_, '_, D, K> {
    type Output = ();
    fn visit<V: Viscosity>(self, viscosity: &V) {
        if self.pass.mirror {
            evaluate::<D, true, K, V>(self.pass, self.kernel, viscosity, self.sums, self.windows);
        } else {
            evaluate::<D, false, K, V>(self.pass, self.kernel, viscosity, self.sums, self.windows);
        }
    }
}

/// Ranks per task of the window merge.
const MERGE_CHUNK: usize = 1024;

fn evaluate<const D: usize, const MIRROR: bool, K: Kernel, V: Viscosity>(
    pass: &PairPass<'_, D>,
    kernel: &K,
    viscosity: &V,
    sums: &mut Vec<PairSums>,
    windows: &mut Vec<Vec<PairSums>>,
) {
    let n = pass.list.len();
    let blocks = pass.list.blocks();
    sums.resize(n, [0.0; 4]);
    windows.resize_with(blocks.len(), Vec::new);
    if n == 0 {
        return;
    }
    assert_eq!(pass.inputs.len(), (n + 1) * stride(D), "one pair-pass record per listed particle and the sentinel");
    let terms = Terms { images: pass.images, kernel, viscosity, support: kernel.support_radius(), sound_speed: pass.sound_speed };
    sums[..n].par_chunks_mut(PAIR_BLOCK).zip(windows.par_iter_mut()).zip(blocks.par_iter().enumerate()).for_each(
        |((out, window), (b, block))| {
            window.clear();
            // One slot per halo partner, and one for the padding's sentinel (never merged).
            window.resize(pass.list.halo(b).len() + 1, [0.0; 4]);
            let job = BlockJob::<D, MIRROR, K, V> { terms: &terms, inputs: pass.inputs, list: pass.list, block, out, window };
            lanes::run(pass.path, job);
        },
    );
    let windows = &*windows;
    sums[..n].par_chunks_mut(MERGE_CHUNK).enumerate().for_each(|(c, out)| pass.list.merge_windows(windows, c * MERGE_CHUNK, out));
}

/// The models and constants of one pass, resolved to concrete types.
struct Terms<'a, const D: usize, K, V> {
    images: PeriodicImages<D>,
    kernel: &'a K,
    viscosity: &'a V,
    support: f64,
    sound_speed: f64,
}

/// One block of rows as a [`WithLanes`] job.
struct BlockJob<'a, const D: usize, const MIRROR: bool, K, V> {
    terms: &'a Terms<'a, D, K, V>,
    inputs: &'a [f64],
    list: &'a NeighbourList,
    block: &'a PairBlock,
    /// The block's own-row sums (`out[r − start]`).
    out: &'a mut [PairSums],
    /// The partner contributions by halo index, zeroed (one more slot for the padding).
    window: &'a mut [PairSums],
}

impl<const D: usize, const MIRROR: bool, K: Kernel, V: Viscosity> WithLanes for BlockJob<'_, D, MIRROR, K, V> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let BlockJob { terms, inputs, list, block, out, window } = self;
        let stride = stride(D);
        let fields = Fields::new(D);
        let positions = Records::new(inputs, stride, std::array::from_fn::<usize, D, _>(|x| fields.position + x));
        let velocities = Records::new(inputs, stride, std::array::from_fn::<usize, D, _>(|x| fields.velocity + x));
        let viscous = Records::new(inputs, stride, std::array::from_fn::<usize, D, _>(|x| fields.viscous_velocity + x));
        let scalars = Records::new(inputs, stride, [fields.density, fields.pressure_term, fields.mass]);
        // In 3D a record is three whole groups of four values: loaded record by record.
        let whole = (stride == WHOLE).then(|| Leading::<WHOLE>::new(inputs, stride));
        let start = block.start as usize;
        let zero = L::splat(0.0);
        for r in start..block.end as usize {
            let a = &inputs[r * stride..(r + 1) * stride];
            let ma = a[fields.mass];
            let mut sums = [zero; 4];
            for (group, slots) in list.padded_row(r).chunks_exact(LANES).zip(list.padded_slots(r).chunks_exact(LANES)) {
                let group: &[u32; LANES] = group.try_into().expect("rows are padded to whole groups");
                let (xb, vb, wb, [rho_b, pressure_b, mass_b]): ([L; D], [L; D], [L; D], [L; 3]) = match &whole {
                    Some(whole) => {
                        let rec: [L; WHOLE] = L::load_records(whole, group);
                        (
                            std::array::from_fn(|x| rec[fields.position + x]),
                            std::array::from_fn(|x| rec[fields.velocity + x]),
                            std::array::from_fn(|x| rec[fields.viscous_velocity + x]),
                            [rec[fields.density], rec[fields.pressure_term], rec[fields.mass]],
                        )
                    }
                    None => (
                        L::gather(&positions, group),
                        L::gather(&velocities, group),
                        if MIRROR { L::gather(&viscous, group) } else { [zero; D] },
                        L::gather(&scalars, group),
                    ),
                };
                let mut rij = [zero; D];
                let mut vij = [zero; D];
                for x in 0..D {
                    rij[x] = terms.images.minimum_image(x, L::splat(a[fields.position + x]) - xb[x]);
                    vij[x] = L::splat(a[fields.velocity + x]) - vb[x];
                }
                let mut wij = vij;
                if MIRROR {
                    for x in 0..D {
                        wij[x] = L::splat(a[fields.viscous_velocity + x]) - wb[x];
                    }
                }
                let mut r2 = rij[0] * rij[0];
                let mut vdr = vij[0] * rij[0];
                let mut wdr = wij[0] * rij[0];
                for x in 1..D {
                    r2 = r2 + rij[x] * rij[x];
                    vdr = vdr + vij[x] * rij[x];
                    if MIRROR {
                        wdr = wdr + wij[x] * rij[x];
                    }
                }
                let wdr = if MIRROR { wdr } else { vdr };
                let f = terms.kernel.derivative_over_r_lanes(r2.sqrt());
                let (radial, along) = terms.viscosity.pair_lanes(&LanePairs {
                    separation: rij,
                    relative_velocity: wij,
                    distance_squared: r2,
                    velocity_dot_separation: wdr,
                    kernel_factor: f,
                    densities: (L::splat(a[fields.density]), rho_b),
                    sound_speed: terms.sound_speed,
                    support_radius: terms.support,
                });
                let pressure = L::splat(a[fields.pressure_term]) + pressure_b;
                let pressure = if V::RADIAL { pressure + radial } else { pressure };
                let coefficient = -pressure * f;
                let mut t = [zero; 4];
                for x in 0..D {
                    t[x] = if V::ALONG_VELOCITY { rij[x] * coefficient + wij[x] * along } else { rij[x] * coefficient };
                }
                t[RATE] = vdr * f;
                for x in 0..D {
                    sums[x] = sums[x] + t[x] * mass_b;
                }
                sums[RATE] = sums[RATE] + t[RATE] * mass_b;
                let slots = [slots[0] as usize, slots[1] as usize, slots[2] as usize, slots[3] as usize];
                L::scatter_add(window, slots, t, [-ma, -ma, -ma, ma]);
            }
            let o = &mut out[r - start];
            for c in 0..4 {
                if c < D || c == RATE {
                    let s = sums[c].to_array();
                    o[c] = (s[0] + s[1]) + (s[2] + s[3]);
                }
            }
        }
    }
}
