//! A uniform periodic lattice at rest stays at rest, for every kernel in 2D and 3D.
//!
//! Starting at a uniform density 1% above ρ₀ gives every particle the same non-zero pressure,
//! so the pressure forces are large term by term and cancel only by the symmetry of the
//! lattice: a missed neighbour across a periodic face, a wrong minimum image or an
//! asymmetric pair term would leave an acceleration of the order of the terms themselves.

use crate::common::KINDS;
use peristalsis_core::{Domain, Vector};
use peristalsis_sph::kernel::{AnyKernel, Kernel, KernelKind};
use peristalsis_sph::viscosity::{Monaghan, Morris1997, Viscosity};
use peristalsis_sph::{lattice, DensityMethod, ParticleKind, Particles, Solver, Tait};

const DX: f64 = 0.01;
/// Support in lattice spacings (not a multiple of ½, so no neighbour sits exactly on the
/// support edge, where rounding would decide whether it is in).
const SUPPORT: f64 = 2.6;

fn setup<const D: usize, V: Viscosity>(
    kind: KernelKind,
    sites: usize,
    viscosity: V,
    density: f64,
) -> (Particles<D>, Solver<D, AnyKernel, V>) {
    let domain = Domain::<D>::new(Vector::<D>::zeros(), Vector::<D>::repeat(sites as f64 * DX), [true; D]).unwrap();
    let mut p = Particles::<D>::new();
    for x in lattice(domain.lower, domain.upper, DX) {
        p.push(ParticleKind::Fluid, x, Vector::<D>::zeros(), 1000.0 * DX.powi(D as i32), density);
    }
    assert_eq!(p.len(), sites.pow(D as u32));
    let solver = Solver::new(AnyKernel::new(kind, SUPPORT * DX, D).unwrap(), Tait::new(1000.0, 1.0).unwrap(), viscosity, domain).unwrap();
    (p, solver)
}

/// Σⱼ mⱼ (max(|Pᵢ|, B)/ρᵢ² + max(|Pⱼ|, B)/ρⱼ²) |F| r over i's neighbours, the largest
/// over i: the size of the terms that must cancel. B (the EOS stiffness) rather than |P|
/// because the rounding of P is absolute, ~γεB (a density rounded by ε moves P by γεB):
/// near ρ₀, where P → 0, |P| would understate what rounding can leave.
fn pressure_scale<const D: usize, V: Viscosity>(p: &Particles<D>, s: &Solver<D, AnyKernel, V>) -> f64 {
    let mut worst = 0.0f64;
    for i in 0..p.len() {
        let mut sum = 0.0;
        s.neighbour_list().for_each_neighbour(i, |j| {
            let r = s.domain.minimum_image(p.positions[i] - p.positions[j]).norm();
            let b = s.eos.stiffness();
            let pi = p.pressures[i].abs().max(b) / (p.densities[i] * p.densities[i]);
            let pj = p.pressures[j].abs().max(b) / (p.densities[j] * p.densities[j]);
            sum += p.masses[j] * (pi + pj) * s.kernel.derivative_over_r(r).abs() * r;
        });
        worst = worst.max(sum);
    }
    worst
}

fn max_norm<const D: usize>(xs: &[Vector<D>]) -> f64 {
    xs.iter().map(|x| x.norm()).fold(0.0, f64::max)
}

/// Continuity density at ρ = 1.01ρ₀: |a| ≤ 1e-12 of the pressure-term scale after the
/// first evaluation (cancellation of ~30–90 terms costs a few ulp: measured ~1e-15), and after
/// 20 steps the speed is ≤ 1e-12·scale·t and the density still uniform to 1e-12.
fn continuity_at_rest<const D: usize>(sites: usize) {
    for &kind in KINDS {
        let (mut p, mut s) = setup::<D, _>(kind, sites, Monaghan::default(), 1010.0);
        s.compute_forces(&mut p).unwrap();
        let scale = pressure_scale(&p, &s);
        assert!(scale > 0.0);
        let a = max_norm(s.accelerations());
        assert!(a <= 1e-12 * scale, "{kind:?} {D}D: |a|max = {a:e}, pressure scale {scale:e}");
        let dt = s.time_step_limits(&p).max_time_step();
        for _ in 0..20 {
            s.step(&mut p, dt).unwrap();
        }
        let v = p.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(v <= 1e-12 * scale * 20.0 * dt, "{kind:?} {D}D: |v|max = {v:e}");
        for &rho in &p.densities {
            assert!((rho / 1010.0 - 1.0).abs() <= 1e-12, "{kind:?} {D}D: ρ = {rho}");
        }
    }
}

/// Summation density: every particle gets the same ρ = Σ mW (to 1e-13 relative: the same
/// terms summed in different orders) and the forces cancel as above.
fn summation_at_rest<const D: usize>(sites: usize) {
    for &kind in KINDS {
        let (mut p, s) = setup::<D, _>(kind, sites, Morris1997::default(), 1000.0);
        let mut s = s.with_density_method(DensityMethod::Summation);
        s.compute_forces(&mut p).unwrap();
        let (lo, hi) = p.densities.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
        assert!((hi - lo) / hi <= 1e-13, "{kind:?} {D}D: ρ in [{lo}, {hi}]");
        // A lattice of pitch DX with m = ρ₀DX^D sums to ≈ ρ₀ (within the kernel's
        // discretisation error: measured ≤ 3% at 2.6 spacings for these kernels).
        assert!((lo / 1000.0 - 1.0).abs() < 0.1, "{kind:?} {D}D: ρ = {lo}");
        let scale = pressure_scale(&p, &s);
        assert!(scale > 0.0);
        let a = max_norm(s.accelerations());
        assert!(a <= 1e-12 * scale, "{kind:?} {D}D: |a|max = {a:e}, pressure scale {scale:e}");
    }
}

#[test]
fn lattice_at_rest_stays_at_rest_2d() {
    continuity_at_rest::<2>(12);
}

#[test]
fn lattice_at_rest_stays_at_rest_3d() {
    continuity_at_rest::<3>(7);
}

#[test]
fn summation_lattice_is_uniform_and_force_free_2d() {
    summation_at_rest::<2>(12);
}

#[test]
fn summation_lattice_is_uniform_and_force_free_3d() {
    summation_at_rest::<3>(7);
}
