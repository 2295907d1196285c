//! Fluid summation (`DensityMethod::FluidSummation`): the fluid's density is summed over
//! fluid and boundary neighbours, the boundary's is integrated by continuity.

use peristalsis_core::{Domain, Vector};
use peristalsis_sph::kernel::{Kernel, WendlandC2};
use peristalsis_sph::viscosity::Morris1997;
use peristalsis_sph::{lattice, DensityMethod, ParticleKind, Particles, Solver, Tait};

const DX: f64 = 0.01;
const SITES: usize = 12;

/// A periodic 2D lattice whose bottom three rows are boundary particles (density 1005, moving
/// up at 1 mm/s) under a fluid at 1000 kg/m³ with a sinusoidal transverse velocity, so that
/// every density rate is non-zero.
fn scene(method: DensityMethod) -> (Particles<2>, Solver<2, WendlandC2, Morris1997>) {
    let l = SITES as f64 * DX;
    let domain = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::repeat(l), [true; 2]).unwrap();
    let mut p = Particles::<2>::new();
    for x in lattice(domain.lower, domain.upper, DX) {
        let (kind, rho, v) = if x[1] < 3.0 * DX {
            (ParticleKind::Boundary, 1005.0, Vector::<2>::new(0.0, 1e-3))
        } else {
            (ParticleKind::Fluid, 1000.0, Vector::<2>::new(0.0, 1e-3 * (2.0 * std::f64::consts::PI * x[0] / l).sin()))
        };
        p.push(kind, x, v, 1000.0 * DX * DX, rho);
    }
    let solver = Solver::new(WendlandC2::new(2.6 * DX, 2).unwrap(), Tait::new(1000.0, 1.0).unwrap(), Morris1997::default(), domain)
        .unwrap()
        .with_density_method(method);
    (p, solver)
}

#[test]
fn fluid_summation_sums_the_fluid_and_integrates_the_boundary() {
    let (mut a, mut fluid_sum) = scene(DensityMethod::FluidSummation);
    let (mut b, mut all_sum) = scene(DensityMethod::Summation);
    fluid_sum.compute_forces(&mut a).unwrap();
    all_sum.compute_forces(&mut b).unwrap();
    let boundary = |p: &Particles<2>, i: usize| p.kinds[i] == ParticleKind::Boundary;
    for i in 0..a.len() {
        if boundary(&a, i) {
            // Untouched by the evaluation (plain summation overwrites it).
            assert_eq!(a.densities[i], 1005.0);
            assert_ne!(b.densities[i], 1005.0);
        } else {
            // The same sum of mⱼWᵢⱼ over all neighbours, in the same order: bit-identical.
            assert_eq!(a.densities[i], b.densities[i], "fluid particle {i}");
            assert_eq!(fluid_sum.density_rates()[i], 0.0);
        }
    }
    // The boundary integrates ρ̇ = Σ mⱼ vᵢⱼ·∇Wᵢⱼ with the two half steps of the Verlet step.
    let before: Vec<f64> = fluid_sum.density_rates().to_vec();
    assert!((0..a.len()).any(|i| boundary(&a, i) && before[i].abs() > 0.0), "the scene must give the boundary non-zero rates");
    let dt = 1e-4;
    fluid_sum.step(&mut a, dt).unwrap();
    let after = fluid_sum.density_rates();
    for i in (0..a.len()).filter(|&i| boundary(&a, i)) {
        let expected = 1005.0 + 0.5 * dt * before[i] + 0.5 * dt * after[i];
        // Two additions of terms ~1e-6 of ρ: rounding at the ulp of ρ.
        assert!((a.densities[i] - expected).abs() <= 4.0 * f64::EPSILON * 1005.0, "boundary particle {i}");
    }
}

/// Boundary particles count in the fluid's sum like fluid ones: on a uniform lattice every
/// fluid particle, next to the boundary layer or far from it, reads the full lattice sum.
#[test]
fn fluid_summation_interior_density_is_the_lattice_sum() {
    let (mut a, mut s) = scene(DensityMethod::FluidSummation);
    s.compute_forces(&mut a).unwrap();
    let kernel = WendlandC2::new(2.6 * DX, 2).unwrap();
    let mut expected = 0.0;
    let reach = 3;
    for dx in -reach..=reach {
        for dy in -reach..=reach {
            expected += 1000.0 * DX * DX * kernel.value(((dx * dx + dy * dy) as f64).sqrt() * DX);
        }
    }
    for i in 0..a.len() {
        // Summed in different orders: agreement to a few ulp.
        assert!(
            (a.densities[i] / expected - 1.0).abs() < 1e-13 || a.kinds[i] == ParticleKind::Boundary,
            "particle {i}: {} vs {expected}",
            a.densities[i]
        );
    }
}
