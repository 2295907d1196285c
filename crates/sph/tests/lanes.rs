//! The AVX2 and portable lanes give the same bits: each operation on edge cases, and whole
//! solver runs of the pair pass for every kernel and viscosity model.

use peristalsis_core::Vector;
use peristalsis_sph::kernel::{AnyKernel, KernelKind};
use peristalsis_sph::lanes::{self, LanePath, Lanes, Leading, Portable, Records, WithLanes};
use peristalsis_sph::scenes::paper_fluid_box;
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Morris1997};
use peristalsis_sph::{Particles, Solver};

/// Values that exercise the edge cases of every operation: zeros of both signs, infinities,
/// NaN, subnormals, and ordinary magnitudes.
const EDGES: [f64; 12] = [0.0, -0.0, 1.0, -1.5, 3.25e-7, -2.0e5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 5e-324, 1e308, 0.1];

/// Every operation of [`Lanes`] on all pairs of edge values, as one job, returning the bits.
struct AllOps;

impl WithLanes for AllOps {
    type Output = Vec<u64>;
    fn run<L: Lanes>(self) -> Vec<u64> {
        let mut out = Vec::new();
        let table: Vec<f64> = (0..40).map(|i| i as f64 * 0.5 - 3.0).collect();
        let records = Records::new(&table, 5, [0, 3, 4]);
        for (i, &a) in EDGES.iter().enumerate() {
            for (j, &b) in EDGES.iter().enumerate() {
                let x = L::from_array([a, b, EDGES[(i + j) % 12], EDGES[(i * 7 + j) % 12]]);
                let y = L::from_array([b, a, EDGES[(i + 2 * j) % 12], EDGES[(5 * i + j) % 12]]);
                let results = [
                    x + y,
                    x - y,
                    x * y,
                    x / y,
                    -x,
                    x.sqrt(),
                    x.max(y),
                    x.min(y),
                    x.select_gt(y, x * y, x - y),
                    x.select_lt(y, x + y, y),
                    L::splat(a),
                ];
                for r in results {
                    out.extend(r.to_array().map(f64::to_bits));
                }
            }
        }
        // Gathers, clamped past the last record (7 whole records of 5), and the scatter.
        for group in [[0u32, 1, 2, 3], [6, 5, 9, u32::MAX], [3, 3, 0, 6]] {
            for g in L::gather(&records, &group) {
                out.extend(g.to_array().map(f64::to_bits));
            }
        }
        // Whole-record loads against the gathers of the same fields (the 3D pair pass's
        // records: 12 values, three groups), clamped past the last record likewise.
        let wide: Vec<f64> = (0..12 * 5 + 7).map(|i| EDGES[i % 12] * (i as f64 + 1.0)).collect();
        let leading = Leading::<12>::new(&wide, 12);
        let every = Records::new(&wide, 12, std::array::from_fn::<usize, 12, _>(|f| f));
        for group in [[0u32, 1, 2, 3], [4, 2, 9, u32::MAX], [3, 3, 0, 4]] {
            let loaded = L::load_records(&leading, &group);
            let gathered = L::gather(&every, &group);
            for (a, b) in loaded.iter().zip(&gathered) {
                assert_eq!(a.to_array().map(f64::to_bits), b.to_array().map(f64::to_bits), "record loads differ from gathers");
                out.extend(a.to_array().map(f64::to_bits));
            }
        }
        let mut window = vec![[0.25f64; 4]; 6];
        let t = [
            L::from_array([1.0, 2.0, 3.0, 4.0]),
            L::from_array([-1.0, 0.5, 1e-300, 7.0]),
            L::splat(3.0),
            L::from_array([EDGES[8], 0.0, -0.0, 2.0]),
        ];
        L::scatter_add(&mut window, [5, 0, 5, 2], t, [-2.0, -2.0, -2.0, 2.0]);
        out.extend(window.iter().flatten().map(|x| x.to_bits()));
        out
    }
}

#[test]
fn every_operation_gives_the_same_bits_on_both_paths() {
    let portable = lanes::run(LanePath::Portable, AllOps);
    let detected = lanes::run(LanePath::Detect, AllOps);
    assert_eq!(portable.len(), detected.len());
    let differing: Vec<usize> = (0..portable.len()).filter(|&k| portable[k] != detected[k]).collect();
    assert!(
        differing.is_empty(),
        "{} of {} values differ (first at {}); AVX2 detected: {}",
        differing.len(),
        portable.len(),
        differing[0],
        lanes::wide_available()
    );
    // The portable reference itself: maxpd semantics (second operand unless greater).
    let p = Portable([0.0, f64::NAN, 1.0, -0.0]).max(Portable([-0.0, 1.0, f64::NAN, 0.0]));
    assert_eq!(p.0.map(f64::to_bits), [(-0.0f64).to_bits(), 1.0f64.to_bits(), f64::NAN.to_bits(), 0.0f64.to_bits()]);
}

fn bits(p: &Particles<3>) -> Vec<u64> {
    let v = |xs: &[Vector<3>]| xs.iter().flat_map(|x| x.iter().map(|c| c.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>();
    [v(&p.positions), v(&p.velocities), p.densities.iter().map(|d| d.to_bits()).collect()].concat()
}

/// Steps the paper's box (1728 particles) 10 times with the given kernel and viscosity on
/// both paths, and returns the two final states' bits.
fn both_paths(kind: KernelKind, viscosity: AnyViscosity) -> (Vec<u64>, Vec<u64>) {
    let run = |path: LanePath| {
        let (mut p, base) = paper_fluid_box(1728, 11).unwrap();
        let kernel = AnyKernel::new(kind, base.kernel_support(), 3).unwrap();
        let mut solver = Solver::new(kernel, base.eos, viscosity, base.domain).unwrap().with_lane_path(path);
        // Stir the box so every term is exercised (the lattice starts at rest).
        for (k, v) in p.velocities.iter_mut().enumerate() {
            *v = Vector::<3>::new(((k * 37) % 11) as f64 - 5.0, ((k * 13) % 7) as f64 - 3.0, ((k * 29) % 5) as f64 - 2.0) * 1e-3;
        }
        let dt = 0.5 * solver.time_step_limits(&p).max_time_step();
        for _ in 0..10 {
            solver.step(&mut p, dt).unwrap();
        }
        bits(&p)
    };
    (run(LanePath::Portable), run(LanePath::Detect))
}

#[test]
fn solver_runs_give_the_same_bits_on_both_paths() {
    for &kind in KernelKind::ALL {
        for viscosity in [AnyViscosity::Monaghan(Monaghan::new(1.0).unwrap()), AnyViscosity::Morris1997(Morris1997::new(1e-3).unwrap())] {
            let (portable, detected) = both_paths(kind, viscosity);
            assert!(portable == detected, "{kind:?} with {viscosity:?}: the AVX2 path differs from the portable one");
        }
    }
}
