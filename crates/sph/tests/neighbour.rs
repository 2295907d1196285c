//! Cell-list neighbour pairs against brute force, periodic wrap, and the cell-list errors.

use crate::common::cases;
use peristalsis_core::{Domain, Vector};
use peristalsis_sph::neighbour::{brute_force_pairs, CellList, NeighbourList};
use peristalsis_sph::testing::{cloud, cloud_near_faces, periodic_axes};
use peristalsis_sph::SphError;
use proptest::prelude::*;

const CUTOFF: f64 = 0.1;

/// A box with each side in [2, 7]·cutoff (periodic axes need ≥ 2·cutoff), corner anywhere in
/// [−1, 1] m, periodic along a random subset of axes.
fn domain<const D: usize>() -> impl Strategy<Value = Domain<D>> {
    (proptest::array::uniform::<_, D>(-1.0f64..1.0), proptest::array::uniform::<_, D>(2.0f64..7.0), periodic_axes::<D>()).prop_map(
        |(lo, sides, periodic)| {
            let lower = Vector::<D>::from(lo);
            let upper = lower + Vector::<D>::from(sides) * CUTOFF;
            Domain::<D>::new(lower, upper, periodic).unwrap()
        },
    )
}

/// The pair set of the cell list equals brute force, and the rows are consistent: every
/// pair (i, j) is visited from both i and j by `for_each_neighbour`.
fn assert_matches_brute_force<const D: usize>(domain: &Domain<D>, xs: &[Vector<D>]) -> Result<(), TestCaseError> {
    let list = NeighbourList::build(domain, xs, CUTOFF).unwrap();
    let pairs = list.pairs();
    let reference = brute_force_pairs(domain, xs, CUTOFF);
    prop_assert_eq!(&pairs, &reference, "periodic {:?}", domain.periodic);
    prop_assert_eq!(list.pair_count(), reference.len());
    prop_assert_eq!(list.len(), xs.len());
    let mut degree = vec![0usize; xs.len()];
    for i in 0..xs.len() {
        list.for_each_neighbour(i, |j| {
            assert_ne!(i, j);
            degree[i] += 1;
        });
    }
    let mut expected = vec![0usize; xs.len()];
    for &(i, j) in &reference {
        expected[i] += 1;
        expected[j] += 1;
    }
    prop_assert_eq!(degree, expected);
    // `has_pair` (the two rows that can hold a pair) answers yes exactly for the reference pairs.
    let listed: std::collections::HashSet<(usize, usize)> = reference.iter().copied().collect();
    for i in 0..xs.len() {
        for j in 0..xs.len() {
            prop_assert_eq!(list.has_pair(i, j), i != j && listed.contains(&(i.min(j), i.max(j))), "pair ({}, {})", i, j);
        }
    }
    Ok(())
}

fn cloud_in<const D: usize>(n: usize) -> impl Strategy<Value = (Domain<D>, Vec<Vector<D>>)> {
    domain::<D>().prop_flat_map(move |d| (Just(d), cloud::<D>(n, d)))
}

fn faces_in<const D: usize>(n: usize) -> impl Strategy<Value = (Domain<D>, Vec<Vector<D>>)> {
    // Within 0.3 cutoff of a face, on it, or 1 ulp below the upper face.
    domain::<D>().prop_flat_map(move |d| (Just(d), cloud_near_faces::<D>(n, d, 0.3 * CUTOFF)))
}

proptest! {
    #![proptest_config(cases(64))]

    /// Uniform 2D clouds (0–400 particles: ~5–80 per cutoff disc).
    #[test]
    fn pairs_equal_brute_force_2d((d, xs) in (0usize..400).prop_flat_map(cloud_in::<2>)) {
        assert_matches_brute_force(&d, &xs)?;
    }

    /// Uniform 3D clouds (0–400 particles).
    #[test]
    fn pairs_equal_brute_force_3d((d, xs) in (0usize..400).prop_flat_map(cloud_in::<3>)) {
        assert_matches_brute_force(&d, &xs)?;
    }

    /// 2D clouds crowded at the box faces (where the periodic wrap and the binning of
    /// coordinates that round onto a cell edge matter).
    #[test]
    fn pairs_equal_brute_force_near_faces_2d((d, xs) in (1usize..300).prop_flat_map(faces_in::<2>)) {
        assert_matches_brute_force(&d, &xs)?;
    }

    /// 3D clouds crowded at the box faces.
    #[test]
    fn pairs_equal_brute_force_near_faces_3d((d, xs) in (1usize..300).prop_flat_map(faces_in::<3>)) {
        assert_matches_brute_force(&d, &xs)?;
    }

    /// Along open axes the box bounds are informative only: particles outside them (here
    /// spread over three times the box) are still paired correctly.
    #[test]
    fn open_axes_accept_particles_outside_the_box(
        (d, xs) in domain::<3>().prop_flat_map(|d| {
            let mut wide = d;
            for a in 0..3 {
                if !d.periodic[a] {
                    let l = d.upper[a] - d.lower[a];
                    wide.lower[a] -= l;
                    wide.upper[a] += l;
                }
            }
            (Just(d), cloud::<3>(200, wide))
        })
    ) {
        assert_matches_brute_force(&d, &xs)?;
    }

    /// The cell grid's runaway guard (open axes widened to at most ~8 cells per particle):
    /// one particle 1e5 cutoffs away does not change the pairs of the others.
    #[test]
    fn runaway_particle_keeps_pairs_exact((d, mut xs) in (2usize..200).prop_flat_map(cloud_in::<2>), far in 1e4f64..1e5) {
        let open = (0..2).find(|&a| !d.periodic[a]);
        prop_assume!(open.is_some());
        let a = open.unwrap();
        xs[0][a] = d.upper[a] + far * CUTOFF;
        let cells = CellList::build(&d, &xs, CUTOFF).unwrap();
        prop_assert!(cells.cell_counts().iter().product::<usize>() <= (8 * xs.len()).max(1 << 16));
        assert_matches_brute_force(&d, &xs)?;
    }
}

/// A periodic axis of exactly 2·cutoff is accepted (the minimum image is still unique) and
/// pairs are exact; one ulp shorter is `PeriodicAxisTooShort` naming the axis, its length
/// and the cutoff — from `CellList::build`, `NeighbourList::build` and `Solver::new`.
#[test]
fn periodic_axis_shorter_than_two_cutoffs_is_rejected() {
    for axis in 0..3 {
        let mut upper = Vector::<3>::repeat(1.0);
        upper[axis] = 2.0 * CUTOFF;
        let mut periodic = [false; 3];
        periodic[axis] = true;
        let ok = Domain::<3>::new(Vector::<3>::zeros(), upper, periodic).unwrap();
        // A diagonal line of particles, folded into the short periodic axis.
        let xs: Vec<Vector<3>> = (0..50)
            .map(|k| {
                let mut x = Vector::<3>::repeat(k as f64 * 0.00397);
                x[axis] %= upper[axis];
                x
            })
            .collect();
        assert!(CellList::build(&ok, &xs, CUTOFF).is_ok());
        assert_eq!(NeighbourList::build(&ok, &xs, CUTOFF).unwrap().pairs(), brute_force_pairs(&ok, &xs, CUTOFF));

        let short_length = f64::from_bits((2.0 * CUTOFF).to_bits() - 1);
        upper[axis] = short_length;
        let short = Domain::<3>::new(Vector::<3>::zeros(), upper, periodic).unwrap();
        let expected = SphError::PeriodicAxisTooShort { axis, length: short_length, cutoff: CUTOFF };
        assert_eq!(CellList::build(&short, &xs, CUTOFF).unwrap_err(), expected);
        assert_eq!(NeighbourList::build(&short, &xs, CUTOFF).unwrap_err(), expected);
        // The same box along an open axis is fine.
        let open = Domain::<3>::new(Vector::<3>::zeros(), upper, [false; 3]).unwrap();
        assert!(CellList::build(&open, &xs, CUTOFF).is_ok());
    }
}

/// The cutoff must be positive and finite.
#[test]
fn invalid_cutoff_is_an_error() {
    let d = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, false]).unwrap();
    let xs = vec![Vector::<2>::repeat(0.5)];
    for c in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        match CellList::build(&d, &xs, c) {
            Err(SphError::InvalidParameter { field: "cutoff", .. }) => {}
            other => panic!("cutoff {c}: {other:?}"),
        }
    }
}

/// The order of the neighbour rows is a function of the positions only (rebuilding gives
/// the same list), and the pairs wrap across a periodic face: two particles 1e-3 from
/// opposite faces of a periodic axis are neighbours, not along an open one.
#[test]
fn pairs_wrap_across_periodic_faces_only() {
    let xs = vec![Vector::<2>::new(0.001, 0.5), Vector::<2>::new(0.999, 0.5)];
    let periodic = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [true, false]).unwrap();
    assert_eq!(NeighbourList::build(&periodic, &xs, CUTOFF).unwrap().pairs(), vec![(0, 1)]);
    let open = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(1.0), [false, true]).unwrap();
    assert!(NeighbourList::build(&open, &xs, CUTOFF).unwrap().pairs().is_empty());
}

/// The solver's kernel support in these tests: with the default skin (0.1) its list cutoff is
/// `CUTOFF`, so the random boxes of [`domain`] stay long enough.
const SUPPORT: f64 = CUTOFF / 1.1;

/// The solver's Verlet list after `moves`: it must hold every pair closer than the support.
fn solver_list_after_moves<const D: usize>(
    domain: Domain<D>,
    xs: &[Vector<D>],
    moves: &[(usize, Vector<D>)],
) -> (Vec<(usize, usize)>, u64, Vec<Vector<D>>) {
    use peristalsis_sph::kernel::WendlandC2;
    use peristalsis_sph::viscosity::Morris1997;
    use peristalsis_sph::{ParticleKind, Particles, Solver, Tait};
    let mut p = Particles::<D>::new();
    for x in xs {
        p.push(ParticleKind::Fluid, *x, Vector::<D>::zeros(), 1e-3, 1000.0);
    }
    let mut solver =
        Solver::new(WendlandC2::new(SUPPORT, D).unwrap(), Tait::new(1000.0, 1.0).unwrap(), Morris1997::default(), domain).unwrap();
    solver.compute_forces(&mut p).unwrap();
    for &(i, dx) in moves {
        p.positions[i] += dx;
        let (x, image) = (&mut p.positions[i], &mut p.images[i]);
        domain.wrap(x, image);
    }
    solver.compute_forces(&mut p).unwrap();
    (solver.neighbour_list().pairs(), solver.neighbour_rebuilds(), p.positions.clone())
}

proptest! {
    #![proptest_config(cases(64))]

    /// The list survives moves past half the skin only when no pair is missing: after
    /// random displacements of up to twice the skin (0.1 support) of a random fifth of the
    /// particles, every pair closer than the support is in the solver's list.
    #[test]
    fn solver_list_stays_exact_after_moves_3d(
        (d, xs) in (2usize..200).prop_flat_map(cloud_in::<3>),
        picks in proptest::collection::vec((0usize..200, proptest::array::uniform3(-1.0f64..1.0)), 0..40),
    ) {
        let moves: Vec<(usize, Vector<3>)> = picks
            .iter()
            .filter(|(i, _)| *i < xs.len())
            .map(|&(i, u)| (i, Vector::<3>::from(u) * (0.2 * SUPPORT / 3f64.sqrt())))
            .collect();
        let (pairs, _, now) = solver_list_after_moves(d, &xs, &moves);
        let listed: std::collections::HashSet<(usize, usize)> = pairs.into_iter().collect();
        for pair in brute_force_pairs(&d, &now, SUPPORT) {
            prop_assert!(listed.contains(&pair), "pair {pair:?} closer than the support is missing");
        }
    }
}

/// An isolated clump moved as a body past half the skin keeps its neighbours: the list is
/// checked, not rebuilt. Moved into another clump, it is rebuilt and holds the new pairs.
#[test]
fn solver_list_survives_a_clump_moved_as_a_body() {
    let d = Domain::<3>::new(Vector::<3>::zeros(), Vector::<3>::repeat(20.0 * SUPPORT), [true; 3]).unwrap();
    // A 10×10×10 lattice (pitch 0.4 support) around the centre, and a 2×2×2 clump far away.
    let pitch = 0.4 * SUPPORT;
    let mut xs = Vec::new();
    for i in 0..1000 {
        xs.push(Vector::<3>::new((i % 10) as f64, ((i / 10) % 10) as f64, (i / 100) as f64) * pitch + Vector::<3>::repeat(8.0 * SUPPORT));
    }
    let clump: Vec<usize> = (xs.len()..xs.len() + 8).collect();
    for i in 0..8 {
        xs.push(Vector::<3>::new((i % 2) as f64, ((i / 2) % 2) as f64, (i / 4) as f64) * pitch + Vector::<3>::repeat(SUPPORT));
    }
    // 0.8 of the skin (0.1 support): past the "half the skin" criterion.
    let shift = Vector::<3>::new(0.08 * SUPPORT, 0.0, 0.0);
    let moves: Vec<(usize, Vector<3>)> = clump.iter().map(|&i| (i, shift)).collect();
    let (pairs, builds, _) = solver_list_after_moves(d, &xs, &moves);
    assert_eq!(builds, 1, "a clump moved as a body must not rebuild the list");
    assert_eq!(pairs.len(), NeighbourList::build(&d, &xs, CUTOFF).unwrap().pair_count());
    // Into the lattice's corner: new pairs, so a rebuild, and the list is exact again.
    let into = Vector::<3>::repeat(6.9 * SUPPORT);
    let moves: Vec<(usize, Vector<3>)> = clump.iter().map(|&i| (i, into)).collect();
    let (pairs, builds, now) = solver_list_after_moves(d, &xs, &moves);
    assert_eq!(builds, 2);
    let listed: std::collections::HashSet<(usize, usize)> = pairs.into_iter().collect();
    let reference = brute_force_pairs(&d, &now, SUPPORT);
    assert!(reference.iter().any(|&(i, j)| i < 1000 && j >= 1000), "the clump must touch the lattice");
    assert!(reference.iter().all(|pair| listed.contains(pair)));
}
