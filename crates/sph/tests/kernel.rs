//! Kernel invariants for every shipped kernel in 2D and 3D (port of SPlisHSPlasH
//! `Tests/Kernel/KernelTests.cpp`), the exported checks, and the LAMMPS constants.

use crate::common::{cases, KINDS};
use peristalsis_core::Vector;
use peristalsis_sph::kernel::{AnyKernel, Kernel, KernelKind, LammpsQuartic, Lucy, WendlandC2};
use peristalsis_sph::testing::{
    any_kernel, check_kernel, kernel_gradient_integral, kernel_integral, kernel_kind, support_radius, DERIVATIVE_OVER_R_TOLERANCE,
    DERIVATIVE_TOLERANCE, FINITE_DIFFERENCE_STEP, GRADIENT_INTEGRAL_TOLERANCE, NORMALISATION_TOLERANCE,
};
use proptest::prelude::*;

/// Largest |W'| over [0, H] sampled finely: the scale the derivative tolerances refer to.
fn derivative_scale(k: &impl Kernel) -> f64 {
    let h = k.support_radius();
    (0..=2000).map(|i| k.derivative(h * i as f64 / 2000.0).abs()).fold(0.0, f64::max)
}

/// The worst normalisation error over all kinds in one dimension at one support radius
/// (the error is scale-free: ∫W is dimensionless).
#[test]
fn normalisation_of_every_kernel_is_one() {
    let mut worst = 0.0f64;
    for d in [2, 3] {
        for &kind in KINDS {
            let k = AnyKernel::new(kind, 0.0125, d).unwrap();
            let e = (kernel_integral(&k, d) - 1.0).abs();
            // NORMALISATION_TOLERANCE = 1e-9 (see its docs); measured ≤ 1e-13.
            assert!(e <= NORMALISATION_TOLERANCE, "{kind:?} {d}D: |∫W − 1| = {e:e}");
            worst = worst.max(e);
        }
    }
    eprintln!("worst |∫W − 1| over kernels and dimensions: {worst:.3e}");
}

/// A kernel whose normalisation is off by 1e-6 (a constant wrong in the 7th digit) must fail
/// the normalisation tolerance: the quadrature is sharp enough to see it.
#[test]
fn normalisation_detects_a_wrong_constant() {
    for d in [2, 3] {
        let k = Broken { inner: WendlandC2::new(1.0, d).unwrap(), fault: Fault::Scale { value: 1.0 + 1e-6, derivative: 1.0 + 1e-6 } };
        assert!((kernel_integral(&k, d) - 1.0).abs() > NORMALISATION_TOLERANCE);
        assert!(check_kernel(&k).unwrap_err().contains("∫W"));
    }
}

proptest! {
    #![proptest_config(cases(48))]

    /// ∫W = 1 at any scale (radial Simpson; tolerance: `NORMALISATION_TOLERANCE`).
    #[test]
    fn normalisation_any_support(kind in kernel_kind(), h in support_radius(), d in 2usize..=3) {
        let k = AnyKernel::new(kind, h, d).unwrap();
        let e = (kernel_integral(&k, d) - 1.0).abs();
        prop_assert!(e <= NORMALISATION_TOLERANCE, "{:?} {}D H = {}: |∫W − 1| = {:e}", kind, d, h, e);
    }

    /// ∫∇W = 0 in 2D on a grid shifted by a random sub-cell offset (tolerance on H·|∫∇W|:
    /// `GRADIENT_INTEGRAL_TOLERANCE` = 1e-4, 20 times the worst measured quadrature error).
    #[test]
    fn gradient_integral_vanishes_2d(k in any_kernel(2), ox in 0.0f64..1.0, oy in 0.0f64..1.0) {
        let g = kernel_gradient_integral::<2, _>(&k, &Vector::<2>::new(ox, oy));
        prop_assert!(g.norm() * k.support_radius() <= GRADIENT_INTEGRAL_TOLERANCE, "{:?}: H|∫∇W| = {:e}", k, g.norm() * k.support_radius());
    }

    /// W ≥ 0 inside the support; W = W' = F = 0 exactly beyond it (the solver sums F over
    /// the Verlet skin without testing r < H, so "almost zero" would be a bug); at r = H
    /// itself see `value_is_exactly_zero_at_the_support`.
    #[test]
    fn non_negative_and_compactly_supported(k in (2usize..=3).prop_flat_map(any_kernel), q in 0.0f64..=1.0, beyond in 1.000_000_000_001f64..1e3) {
        let h = k.support_radius();
        let w = k.value(q * h);
        prop_assert!(w >= 0.0 && w.is_finite(), "W({}H) = {}", q, w);
        let r = h * beyond;
        prop_assert_eq!(k.value(r), 0.0);
        prop_assert_eq!(k.derivative(r), 0.0);
        prop_assert_eq!(k.derivative_over_r(r), 0.0);
        // At r = H: at most a rounding-level tail (q = H·(1/H) may be 1 − ε).
        prop_assert!(k.value(h) <= 1e-12 * k.value(0.0));
        prop_assert!(k.derivative_over_r(h).abs() <= 1e-12 * k.derivative_over_r(0.0).abs());
    }

    /// ∇W(−r) = −∇W(r) bitwise: ∇W = F(|r|)·r, and |−r| = |r| exactly, so the shipped kernels
    /// are exactly odd; tolerance 0.
    #[test]
    fn gradient_is_odd_2d(k in any_kernel(2), v in proptest::array::uniform2(-1.2f64..1.2)) {
        let rij = Vector::<2>::from(v) * k.support_radius();
        let g = k.gradient(&rij, rij.norm());
        let gm = k.gradient(&(-rij), (-rij).norm());
        prop_assert_eq!(g, -gm);
    }

    /// As `gradient_is_odd_2d`, in 3D.
    #[test]
    fn gradient_is_odd_3d(k in any_kernel(3), v in proptest::array::uniform3(-1.2f64..1.2)) {
        let rij = Vector::<3>::from(v) * k.support_radius();
        let g = k.gradient(&rij, rij.norm());
        let gm = k.gradient(&(-rij), (-rij).norm());
        prop_assert_eq!(g, -gm);
    }

    /// W' against the central difference with δ = 1e-5 H: truncation δ²W'''/6 and rounding
    /// εW/δ are both ≈ 1e-11 of max|W'| for C² kernels; tolerance `DERIVATIVE_TOLERANCE` =
    /// 1e-7 of max|W'| (a wrong derivative is off by O(1)).
    #[test]
    fn derivative_matches_finite_differences(k in (2usize..=3).prop_flat_map(any_kernel), q in 2e-5f64..1.2) {
        let h = k.support_radius();
        let delta = FINITE_DIFFERENCE_STEP * h;
        let r = q * h;
        let fd = (k.value(r + delta) - k.value(r - delta)) / (2.0 * delta);
        let scale = derivative_scale(&k);
        prop_assert!((k.derivative(r) - fd).abs() <= DERIVATIVE_TOLERANCE * scale,
            "{:?} at q = {}: W' = {:e}, FD = {:e}", k, q, k.derivative(r), fd);
    }

    /// F(r)·r = W'(r) to a few rounding errors (`DERIVATIVE_OVER_R_TOLERANCE` = 1e-12 of
    /// max|W'|), and F is finite at r = 0 (the pair loop evaluates it for coincident
    /// particles).
    #[test]
    fn derivative_over_r_times_r_is_derivative(k in (2usize..=3).prop_flat_map(any_kernel), q in 0.0f64..1.2) {
        let r = q * k.support_radius();
        let scale = derivative_scale(&k);
        prop_assert!((k.derivative_over_r(r) * r - k.derivative(r)).abs() <= DERIVATIVE_OVER_R_TOLERANCE * scale);
        prop_assert!(k.derivative_over_r(0.0).is_finite());
        prop_assert!(k.derivative_over_r(0.0) < 0.0, "F(0) must be negative (a repulsive pressure force)");
    }
}

proptest! {
    // The 3D midpoint quadrature is 64³ kernel evaluations per case.
    #![proptest_config(cases(16))]

    /// As `gradient_integral_vanishes_2d`, in 3D.
    #[test]
    fn gradient_integral_vanishes_3d(k in any_kernel(3), o in proptest::array::uniform3(0.0f64..1.0)) {
        let g = kernel_gradient_integral::<3, _>(&k, &Vector::<3>::from(o));
        prop_assert!(g.norm() * k.support_radius() <= GRADIENT_INTEGRAL_TOLERANCE, "{:?}: H|∫∇W| = {:e}", k, g.norm() * k.support_radius());
    }
}

/// `check_kernel` accepts every shipped kernel in both dimensions, and reports the worst
/// gradient-integral error (for the docs of `GRADIENT_INTEGRAL_TOLERANCE`).
#[test]
fn check_kernel_accepts_every_shipped_kernel() {
    let mut worst_gradient = 0.0f64;
    for d in [2, 3] {
        for &kind in KINDS {
            for h in [1e-3, 0.012566, 2.0] {
                let k = AnyKernel::new(kind, h, d).unwrap();
                if let Err(e) = check_kernel(&k) {
                    panic!("{kind:?} {d}D H = {h}: {e}");
                }
            }
            let k = AnyKernel::new(kind, 1.0, d).unwrap();
            let g = if d == 2 {
                kernel_gradient_integral::<2, _>(&k, &Vector::<2>::new(0.3, 0.7)).norm()
            } else {
                kernel_gradient_integral::<3, _>(&k, &Vector::<3>::new(0.3, 0.7, 0.1)).norm()
            };
            worst_gradient = worst_gradient.max(g);
        }
    }
    eprintln!("worst H·|∫∇W| (offset (0.3, 0.7, 0.1)): {worst_gradient:.3e}");
}

/// How [`Broken`] breaks the kernel it wraps, to show that each invariant check can fail.
#[derive(Debug, Clone, Copy)]
enum Fault {
    /// W scaled by `value`, W' and F by `derivative` (a wrong constant, or F ≠ W'/r).
    Scale { value: f64, derivative: f64 },
    /// W with a (tiny) tail beyond the support (a cutoff bug): W = 1e-300 for H ≤ r < 1.5H.
    Tail,
    /// F inconsistent with W' (F = W'/r off by 0.1% on the inner half): ∇W is then not a
    /// gradient, and its integral does not vanish.
    InconsistentF,
    /// W that dips below zero near the support edge (W = −1e-12 for 0.99H < r < H).
    NegativeEdge,
    /// A gradient that is not odd: ∇W = F·r + b with a constant bias b = 1e-3·|F(0)|·H
    /// inside the support (e.g. a gradient evaluated at a shifted point).
    BiasedGradient,
}

/// A shipped kernel with one [`Fault`]; everything else delegates to it.
#[derive(Debug, Clone, Copy)]
struct Broken<K> {
    inner: K,
    fault: Fault,
}

impl<K: Kernel> Kernel for Broken<K> {
    fn support_radius(&self) -> f64 {
        self.inner.support_radius()
    }
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }
    fn value(&self, r: f64) -> f64 {
        let h = self.inner.support_radius();
        match self.fault {
            Fault::Scale { value, .. } => value * self.inner.value(r),
            Fault::Tail if r >= h && r < 1.5 * h => 1e-300,
            Fault::NegativeEdge if r > 0.99 * h && r < h => -1e-12,
            _ => self.inner.value(r),
        }
    }
    fn derivative(&self, r: f64) -> f64 {
        match self.fault {
            Fault::Scale { derivative, .. } => derivative * self.inner.derivative(r),
            _ => self.inner.derivative(r),
        }
    }
    fn derivative_over_r(&self, r: f64) -> f64 {
        let f = self.inner.derivative_over_r(r);
        match self.fault {
            Fault::Scale { derivative, .. } => derivative * f,
            Fault::InconsistentF if r < 0.5 * self.inner.support_radius() => 1.001 * f,
            _ => f,
        }
    }
    fn gradient<const D: usize>(&self, rij: &Vector<D>, r: f64) -> Vector<D> {
        let h = self.inner.support_radius();
        let bias = match self.fault {
            Fault::BiasedGradient if r < h => 1e-3 * self.inner.derivative_over_r(0.0).abs() * h,
            _ => 0.0,
        };
        rij * self.derivative_over_r(r) + Vector::<D>::repeat(bias)
    }
}

/// Every check of `check_kernel` can fail: each broken kernel is rejected with a message
/// naming the violated invariant.
#[test]
fn check_kernel_rejects_broken_kernels() {
    for d in [2, 3] {
        let wrong_derivative = Broken { inner: Lucy::new(0.1, d).unwrap(), fault: Fault::Scale { value: 1.0, derivative: 1.01 } };
        let e = check_kernel(&wrong_derivative).unwrap_err();
        assert!(e.contains("central difference"), "{e}");
        let e = check_kernel(&Broken { inner: Lucy::new(0.1, d).unwrap(), fault: Fault::Tail }).unwrap_err();
        assert!(e.contains("compactly supported"), "{e}");
        let e = check_kernel(&Broken { inner: WendlandC2::new(0.1, d).unwrap(), fault: Fault::InconsistentF }).unwrap_err();
        assert!(e.contains("∇W") || e.contains("F("), "{e}");
        let e = check_kernel(&Broken { inner: LammpsQuartic::new(0.1, d).unwrap(), fault: Fault::NegativeEdge }).unwrap_err();
        assert!(e.contains("negative"), "{e}");
    }
}

/// The gradient-integral quadrature sees a gradient that is not odd (H|∫∇W| ≈ 0.1 here,
/// a thousand times the tolerance), and `check_kernel` reports it.
#[test]
fn gradient_integral_detects_a_non_odd_gradient() {
    for d in [2, 3] {
        let k = Broken { inner: WendlandC2::new(1.0, d).unwrap(), fault: Fault::BiasedGradient };
        let g = if d == 2 {
            kernel_gradient_integral::<2, _>(&k, &Vector::<2>::new(0.3, 0.6)).norm()
        } else {
            kernel_gradient_integral::<3, _>(&k, &Vector::<3>::new(0.3, 0.6, 0.2)).norm()
        };
        assert!(g > 100.0 * GRADIENT_INTEGRAL_TOLERANCE, "{g:e}");
        let e = check_kernel(&k).unwrap_err();
        assert!(e.contains("not odd") || e.contains("∫∇W"), "{e}");
    }
}

/// The Lucy kernel's F equals LAMMPS `sph/taitwater`'s `wfd`: −25.066903536973515·(1 − q)²/h⁵ in
/// 3D and −19.098593171027440·(1 − q)²/h⁴ in 2D (constants copied from
/// `pair_sph_taitwater.cpp`); relative tolerance 1e-14 (a few rounding errors).
#[test]
fn lucy_matches_lammps_wfd() {
    let h = 0.012566;
    for q in [0.0, 0.1, 0.5, 0.9] {
        let r = q * h;
        let k3 = Lucy::new(h, 3).unwrap();
        let lammps3 = -25.066_903_536_973_515 * (1.0 - q) * (1.0 - q) / h.powi(5);
        assert!((k3.derivative_over_r(r) / lammps3 - 1.0).abs() < 1e-14);
        let k2 = Lucy::new(h, 2).unwrap();
        let lammps2 = -19.098_593_171_027_44 * (1.0 - q) * (1.0 - q) / h.powi(4);
        assert!((k2.derivative_over_r(r) / lammps2 - 1.0).abs() < 1e-14);
    }
}

/// The kernel enum dispatches to the kernel it names.
#[test]
fn any_kernel_dispatches() {
    let h = 0.3;
    let a = AnyKernel::new(KernelKind::WendlandC2, h, 3).unwrap();
    let w = WendlandC2::new(h, 3).unwrap();
    for q in [0.0, 0.2, 0.7, 1.0] {
        assert_eq!(a.value(q * h), w.value(q * h));
        assert_eq!(a.derivative(q * h), w.derivative(q * h));
    }
    assert_eq!(a.dimension(), 3);
    assert_eq!(a.support_radius(), h);
}

/// The `Kernel` docs promise W' = 0 for every r ≥ H; at r = ∞ the kernels that compute
/// W' as r·F(r) return ∞·0 = NaN.
#[test]
fn derivative_is_zero_at_infinite_distance() {
    for d in [2, 3] {
        for &kind in KINDS {
            let k = AnyKernel::new(kind, 0.1, d).unwrap();
            assert_eq!(k.derivative(f64::INFINITY), 0.0, "{kind:?} {d}D");
        }
    }
}

/// The `Kernel` docs promise W = W' = F = 0 for r ≥ H, so also at r = H exactly. The kernels
/// compute q = r·(1/H); for some H, H·(1/H) rounds to 1 − ε, q ≥ 1 is false, and W(H) is a
/// tail ~ε³·σ (e.g. Lucy 2D, H = 0.0008465200178513652 m: W(H) = 1.2e-41 m⁻²). Harmless
/// numerically (≤ 1e-45 of W(0)), but not the documented exact zero.
#[test]
fn value_is_exactly_zero_at_the_support() {
    let mut failures = Vec::new();
    for d in [2, 3] {
        for &kind in KINDS {
            for i in 0..1000 {
                let h = 1e-4 * 1.0137f64.powi(i);
                let k = AnyKernel::new(kind, h, d).unwrap();
                if k.value(h) != 0.0 || k.derivative(h) != 0.0 || k.derivative_over_r(h) != 0.0 {
                    failures.push((kind, d, h));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of 8000 (kind, D, H) have a non-zero W, W' or F at r = H, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(4)]
    );
}
