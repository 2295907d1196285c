//! Test helpers (feature `testing`): proptest strategies and invariant checks.
//!
//! Other projects can property-test their own kernels and pair forces against the same
//! invariants this crate's kernels are held to (the port of SPlisHSPlasH
//! `Tests/Kernel/KernelTests.cpp`):
//!
//! * ∫W dV = 1 ([`kernel_integral`], radial Simpson quadrature);
//! * ∫∇W dV = 0 ([`kernel_gradient_integral`], Cartesian midpoint quadrature);
//! * W ≥ 0, W = W' = F = 0 at and beyond the support, ∇W odd, W' and F = W'/r against
//!   central finite differences ([`check_kernel`] runs them all);
//! * viscosity pair scalars symmetric in (i, j) and dissipative ([`check_viscosity`]);
//! * total fluid momentum conserved by a solver ([`momentum_drift`]).
//!
//! ```
//! use peristalsis_sph::kernel::WendlandC2;
//! use peristalsis_sph::testing::check_kernel;
//! check_kernel(&WendlandC2::new(0.1, 3).unwrap()).unwrap();
//! ```
//!
//! Every tolerance below is relative to a natural scale of the quantity (σ = W(0) for values,
//! max|W'| for derivatives, 1/H for gradient integrals), so the checks do not depend on the
//! support radius or the units.

use crate::kernel::{AnyKernel, Kernel, KernelKind};
use crate::viscosity::{PairContext, Viscosity};
use crate::{ParticleKind, Particles, Solver, SphError};
use peristalsis_core::{Domain, Vector};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Intervals of the radial Simpson rule of [`kernel_integral`] (a multiple of 8, so that the
/// breakpoints H/2, H/4 and H/8 of piecewise kernels fall on panel boundaries).
pub const RADIAL_INTERVALS: usize = 4096;

/// Cells per axis of the Cartesian midpoint rule of [`kernel_gradient_integral`] over
/// [−H, H]^D (2D: 256² cells; 3D: 64³ cells).
pub fn gradient_cells(dimension: usize) -> usize {
    if dimension == 3 {
        64
    } else {
        256
    }
}

/// Tolerance of [`check_kernel`] on |∫W − 1|: 1e-9.
///
/// Composite Simpson with [`RADIAL_INTERVALS`] intervals integrates the shipped kernels
/// (polynomials of degree ≤ 8 in r, times r^(D−1), piecewise with breakpoints on panel
/// boundaries) with an error ~ (1/4096)⁴·|f''''| ≈ 1e-14; 1e-9 leaves room for kernels with
/// a breakpoint inside a panel (error O(h³) ≈ 1e-11 for a C² kernel), yet catches a
/// normalisation constant wrong in its fifth digit.
pub const NORMALISATION_TOLERANCE: f64 = 1e-9;

/// Tolerance of [`check_kernel`] on H·|∫∇W|: 1e-4.
///
/// The exact integral vanishes (∫∇W = ∮W dS = 0 for compact support). The midpoint rule on
/// a shifted grid is not symmetric, so what remains is the quadrature error of an integrand
/// that is only C¹ at the origin for kernels with an odd power of r (Lucy's q³, the cubic
/// spline's s³: ∇W ∋ |r|·r). Measured at [`gradient_cells`] over 40 offsets: worst
/// 5.4e-6 (Lucy, 3D), 3.4e-6 (cubic spline, 3D), ≤ 3.3e-7 (Wendland C2, quartic), ≤ 1.9e-7 in
/// 2D; 1e-4 leaves a margin of 20, while a gradient that is not odd (a bias b) gives
/// H·|∫∇W| ≈ |b|·V·H, e.g. 0.3 for a bias of 1e-3 of H·|F(0)|.
pub const GRADIENT_INTEGRAL_TOLERANCE: f64 = 1e-4;

/// Relative step of the central finite differences of [`check_kernel`]: δ = 1e-5·H.
///
/// The truncation error is δ²|W'''|/6 ≈ 2e-11 of the derivative scale and the rounding error
/// ε·W/δ ≈ 2e-11: δ = 1e-5·H balances the two for kernels that are C² (all shipped ones).
pub const FINITE_DIFFERENCE_STEP: f64 = 1e-5;

/// Tolerance of [`check_kernel`] on |W'(r) − [W(r+δ) − W(r−δ)]/2δ|: 1e-7 of max|W'|.
///
/// The finite-difference error is ≈ 1e-10 of the scale where W is C² (see
/// [`FINITE_DIFFERENCE_STEP`]); at a breakpoint where only W' is continuous (a C¹ kernel)
/// it is O(δ/H) = 1e-5 — such a kernel fails, which is intended: the pair forces of SPH need
/// a continuous W''. A wrong derivative is off by O(1).
pub const DERIVATIVE_TOLERANCE: f64 = 1e-7;

/// Tolerance on |F(r)·r − W'(r)|: 1e-12 of max|W'|.
///
/// Kernels compute W' and F = W'/r from the same closed form, so the two agree to a few
/// rounding errors (≈ 1e-15); 1e-12 still catches any algebraic slip.
pub const DERIVATIVE_OVER_R_TOLERANCE: f64 = 1e-12;

/// `x ≤ tolerance`, false for NaN (so a NaN never passes a check).
fn within(x: f64, tolerance: f64) -> bool {
    x <= tolerance
}

/// Surface area of the unit sphere in `dimension` = 2 (2π) or 3 (4π).
fn sphere_area(dimension: usize) -> f64 {
    match dimension {
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        d => panic!("dimension {d} is not supported (only 2 and 3)"),
    }
}

/// Support radii, m: log-uniform in [1e-4, 10] (the tests must hold at any length scale).
pub fn support_radius() -> impl Strategy<Value = f64> {
    (-4.0f64..1.0).prop_map(|e| 10f64.powf(e))
}

/// The shipped kernel kinds ([`KernelKind::ALL`]).
pub fn kernel_kind() -> impl Strategy<Value = KernelKind> {
    proptest::sample::select(KernelKind::ALL)
}

/// A shipped kernel of any kind in `dimension` (2 or 3) with a [`support_radius`].
pub fn any_kernel(dimension: usize) -> impl Strategy<Value = AnyKernel> {
    (kernel_kind(), support_radius()).prop_map(move |(kind, h)| AnyKernel::new(kind, h, dimension).expect("valid kernel"))
}

/// A random set of periodic axes (each axis independently).
pub fn periodic_axes<const D: usize>() -> impl Strategy<Value = [bool; D]> {
    proptest::array::uniform::<_, D>(any::<bool>())
}

/// `n` positions uniform in the box `[domain.lower, domain.upper)`.
pub fn cloud<const D: usize>(n: usize, domain: Domain<D>) -> impl Strategy<Value = Vec<Vector<D>>> {
    let point = proptest::array::uniform::<_, D>(0.0f64..1.0).prop_map(move |u| {
        let mut x = Vector::<D>::zeros();
        for a in 0..D {
            x[a] = inside(domain.lower[a] + u[a] * (domain.upper[a] - domain.lower[a]), domain.lower[a], domain.upper[a]);
        }
        x
    });
    proptest::collection::vec(point, n)
}

/// Clamps `x` into `[lo, hi)` (rounding in `lo + u·(hi − lo)` can give `hi`).
fn inside(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= hi {
        // The largest float below hi.
        let below = f64::from_bits(hi.to_bits() - u64::from(hi > 0.0) + u64::from(hi < 0.0));
        below.max(lo)
    } else {
        x.max(lo)
    }
}

/// `n` positions in the box of which each coordinate lies, with probability ½, within
/// `band` (m) of a face (either side chosen at random), or exactly on the lower face or on
/// the largest float below the upper one: the places where cell binning and minimum images
/// are most easily wrong.
pub fn cloud_near_faces<const D: usize>(n: usize, domain: Domain<D>, band: f64) -> impl Strategy<Value = Vec<Vector<D>>> {
    let coordinate = (0u8..6, 0.0f64..1.0);
    let point = proptest::array::uniform::<_, D>(coordinate).prop_map(move |c| {
        let mut x = Vector::<D>::zeros();
        for a in 0..D {
            let (lo, hi) = (domain.lower[a], domain.upper[a]);
            let b = band.min(hi - lo);
            let (kind, u) = c[a];
            x[a] = inside(
                match kind {
                    0 => lo + u * b,
                    1 => hi - u * b,
                    2 => lo,
                    3 => hi,
                    _ => lo + u * (hi - lo),
                },
                lo,
                hi,
            );
        }
        x
    });
    proptest::collection::vec(point, n)
}

/// `n` velocities with every component uniform in `[−max_component, max_component]` (m/s).
pub fn velocities<const D: usize>(n: usize, max_component: f64) -> impl Strategy<Value = Vec<Vector<D>>> {
    let v = proptest::array::uniform::<_, D>(-max_component..=max_component).prop_map(Vector::<D>::from);
    proptest::collection::vec(v, n)
}

/// `n` fluid particles at random positions in `domain` ([`cloud`]) with random velocities
/// ([`velocities`], components up to `max_speed` m/s), mass `mass` (kg) and density
/// `density` (kg/m³).
pub fn fluid_particles<const D: usize>(
    n: usize,
    domain: Domain<D>,
    mass: f64,
    density: f64,
    max_speed: f64,
) -> impl Strategy<Value = Particles<D>> {
    (cloud::<D>(n, domain), velocities::<D>(n, max_speed)).prop_map(move |(xs, vs)| {
        let mut p = Particles::<D>::new();
        for (x, v) in xs.into_iter().zip(vs) {
            p.push(ParticleKind::Fluid, x, v, mass, density);
        }
        p
    })
}

/// ∫W dV over all space, by composite Simpson quadrature of the radial integral
/// S_D ∫₀ᴴ W(r) r^(D−1) dr (S₂ = 2π, S₃ = 4π) with [`RADIAL_INTERVALS`] intervals.
///
/// Exact to ≈ 1e-14 for piecewise polynomial kernels whose breakpoints are at multiples of
/// H/8 (all shipped kernels; see [`NORMALISATION_TOLERANCE`]). The result should be 1.
///
/// # Panics
/// If `dimension` is not 2 or 3.
pub fn kernel_integral(kernel: &impl Kernel, dimension: usize) -> f64 {
    let area = sphere_area(dimension);
    let h = kernel.support_radius();
    let n = RADIAL_INTERVALS;
    let dr = h / n as f64;
    let f = |k: usize| {
        let r = k as f64 * dr;
        kernel.value(r) * r.powi(dimension as i32 - 1)
    };
    let mut sum = f(0) + f(n);
    for k in 1..n {
        sum += if k % 2 == 1 { 4.0 * f(k) } else { 2.0 * f(k) };
    }
    area * sum * dr / 3.0
}

/// ∫∇W dV by the Cartesian midpoint rule over the cube [−H, H]^D (H the support radius)
/// with [`gradient_cells`] cells per axis, the cell centres shifted by `offset`·(cell width)
/// (`offset` components in [0, 1) break the symmetry of the grid about the origin, so the
/// test does not pass merely because the samples come in ± pairs). The result should be 0;
/// see [`GRADIENT_INTEGRAL_TOLERANCE`] for how close the quadrature gets (compare
/// H·|result|).
pub fn kernel_gradient_integral<const D: usize, K: Kernel>(kernel: &K, offset: &Vector<D>) -> Vector<D> {
    let h = kernel.support_radius();
    let n = gradient_cells(D);
    let width = 2.0 * h / n as f64;
    let total = n.pow(D as u32);
    let mut sum = Vector::<D>::zeros();
    // Sum per outermost-axis slab, then the slabs: keeps the rounding error of the long
    // sum ~ √n·ε rather than n·ε.
    let per_slab = total / n;
    for slab in 0..n {
        let mut part = Vector::<D>::zeros();
        for k in 0..per_slab {
            let mut rem = slab * per_slab + k;
            let mut x = Vector::<D>::zeros();
            for a in (0..D).rev() {
                let c = rem % n;
                rem /= n;
                x[a] = -h + (c as f64 + 0.5 + offset[a]) * width;
            }
            let r = x.norm();
            part += kernel.gradient(&x, r);
        }
        sum += part;
    }
    sum * width.powi(D as i32)
}

/// Runs every kernel invariant on `kernel` (dimension taken from
/// [`Kernel::dimension`]) and returns the first violation, with the numbers:
///
/// * normalisation |∫W − 1| ≤ [`NORMALISATION_TOLERANCE`];
/// * H·|∫∇W| ≤ [`GRADIENT_INTEGRAL_TOLERANCE`] at three grid offsets;
/// * W(r) ≥ 0 and finite at 1001 radii in [0, H];
/// * W, W' and F exactly 0 beyond the support (r = 1.0000001H, 1.5H, 2H, 10H, 1e6H): compact
///   support must be exact, because the solver sums F over the Verlet skin without a test;
///   at r = H itself within 1e-12 of W(0) resp. F(0) (a kernel computing q = r·(1/H) can
///   round q to 1 − ε there and return a tail ~ε³·W(0), harmless but not zero);
/// * ∇W odd: |∇W(−r) + ∇W(r)| ≤ 1e-14·|∇W(r)| along several directions (the shipped kernels
///   compute it from |r| and a product, which is exactly odd; 1e-14 allows a kernel that
///   rounds differently on the two sides);
/// * W' against central finite differences ([`DERIVATIVE_TOLERANCE`],
///   [`FINITE_DIFFERENCE_STEP`]) at 500 radii in [2δ, 1.2H];
/// * F(r)·r = W'(r) ([`DERIVATIVE_OVER_R_TOLERANCE`]) at the same radii, and F(0) finite.
pub fn check_kernel<K: Kernel>(kernel: &K) -> Result<(), String> {
    let d = kernel.dimension();
    if d != 2 && d != 3 {
        return Err(format!("dimension {d} is not 2 or 3"));
    }
    let h = kernel.support_radius();
    if !(h.is_finite() && h > 0.0) {
        return Err(format!("support radius {h} is not positive and finite"));
    }
    for k in 0..=1000 {
        let r = h * k as f64 / 1000.0;
        let w = kernel.value(r);
        if !(w.is_finite() && w >= 0.0) {
            return Err(format!("W({r}) = {w} is negative or not finite"));
        }
    }
    let (w0, f0) = (kernel.value(0.0), kernel.derivative_over_r(0.0));
    let (wh, dwh, fh) = (kernel.value(h), kernel.derivative(h), kernel.derivative_over_r(h));
    if !(within(wh.abs(), 1e-12 * w0.abs()) && within(fh.abs(), 1e-12 * f0.abs()) && within(dwh.abs(), 1e-12 * f0.abs() * h)) {
        return Err(format!("not compactly supported: at r = H, W = {wh:e}, W' = {dwh:e}, F = {fh:e} (must be ≤ 1e-12 of W(0), F(0))"));
    }
    for factor in [1.000_000_1, 1.5, 2.0, 10.0, 1e6] {
        let r = h * factor;
        let (w, dw, f) = (kernel.value(r), kernel.derivative(r), kernel.derivative_over_r(r));
        if w != 0.0 || dw != 0.0 || f != 0.0 {
            return Err(format!("not compactly supported: at r = {factor}·H, W = {w:e}, W' = {dw:e}, F = {f:e} (must all be 0)"));
        }
    }
    if !f0.is_finite() {
        return Err(format!("F(0) = {f0} is not finite"));
    }
    if d == 2 {
        check_odd::<2, K>(kernel)?;
    } else {
        check_odd::<3, K>(kernel)?;
    }
    let delta = FINITE_DIFFERENCE_STEP * h;
    let radii: Vec<f64> = (0..500).map(|k| 2.0 * delta + (1.2 * h - 2.0 * delta) * k as f64 / 499.0).collect();
    let scale = radii.iter().map(|&r| kernel.derivative(r).abs()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(format!("max|W'| = {scale} on [0, 1.2H]: the kernel is flat or not finite"));
    }
    for &r in &radii {
        let dw = kernel.derivative(r);
        let fd = (kernel.value(r + delta) - kernel.value(r - delta)) / (2.0 * delta);
        if !within((dw - fd).abs(), DERIVATIVE_TOLERANCE * scale) {
            return Err(format!(
                "W'({r}) = {dw:e} but the central difference gives {fd:e}: |Δ|/max|W'| = {:.3e} > {DERIVATIVE_TOLERANCE:e}",
                (dw - fd).abs() / scale
            ));
        }
        let fr = kernel.derivative_over_r(r) * r;
        if !within((fr - dw).abs(), DERIVATIVE_OVER_R_TOLERANCE * scale) {
            return Err(format!(
                "F({r})·r = {fr:e} but W' = {dw:e}: |Δ|/max|W'| = {:.3e} > {DERIVATIVE_OVER_R_TOLERANCE:e}",
                (fr - dw).abs() / scale
            ));
        }
    }
    let integral = kernel_integral(kernel, d);
    if !within((integral - 1.0).abs(), NORMALISATION_TOLERANCE) {
        return Err(format!("∫W = {integral:.15}, |∫W − 1| = {:.3e} > {NORMALISATION_TOLERANCE:e}", (integral - 1.0).abs()));
    }
    for offset in [0.0, 0.31, 0.73] {
        let g = if d == 2 {
            kernel_gradient_integral::<2, K>(kernel, &Vector::<2>::new(offset, 0.5 * offset)).norm()
        } else {
            kernel_gradient_integral::<3, K>(kernel, &Vector::<3>::new(offset, 0.5 * offset, 0.25 * offset)).norm()
        };
        if !within(g * h, GRADIENT_INTEGRAL_TOLERANCE) {
            return Err(format!("offset {offset}: H·|∫∇W| = {:.3e} > {GRADIENT_INTEGRAL_TOLERANCE:e}", g * h));
        }
    }
    Ok(())
}

/// ∇W(−r) = −∇W(r) along a fixed set of directions and radii.
fn check_odd<const D: usize, K: Kernel>(kernel: &K) -> Result<(), String> {
    let h = kernel.support_radius();
    for k in 0..64 {
        let mut dir = Vector::<D>::zeros();
        for a in 0..D {
            // A deterministic spread of directions (golden-ratio sequence per axis).
            dir[a] = ((k as f64 + 1.0) * (0.618_033_988_75 + 0.1 * a as f64)).fract() - 0.5;
        }
        if dir.norm() == 0.0 {
            continue;
        }
        let rij = dir.normalize() * (h * (k as f64 + 0.5) / 64.0);
        let r = rij.norm();
        let g = kernel.gradient(&rij, r);
        let gm = kernel.gradient(&(-rij), (-rij).norm());
        if !within((g + gm).norm(), 1e-14 * g.norm()) {
            return Err(format!("∇W not odd at r = {rij:?}: ∇W(r) = {g:?}, ∇W(−r) = {gm:?}"));
        }
    }
    Ok(())
}

/// A [`PairContext`] for a pair at a random separation (up to 1.2·`support_radius`, so some
/// pairs lie outside the support) with random relative velocity (components up to
/// `max_speed` m/s), densities in [900, 1100] kg/m³ and sound speeds in [0.1, 10] m/s; the
/// kernel factor comes from `kernel`.
pub fn pair_context<const D: usize, K: Kernel + Clone + std::fmt::Debug + 'static>(
    kernel: K,
    max_speed: f64,
) -> impl Strategy<Value = PairContext<D>> {
    let h = kernel.support_radius();
    (
        proptest::array::uniform::<_, D>(-1.0f64..=1.0),
        0.0f64..1.2,
        proptest::array::uniform::<_, D>(-max_speed..=max_speed),
        (900.0f64..1100.0, 900.0f64..1100.0),
        (0.1f64..10.0, 0.1f64..10.0),
    )
        .prop_map(move |(dir, q, v, densities, sound_speeds)| {
            let dir = Vector::<D>::from(dir);
            let separation = if dir.norm() > 0.0 { dir.normalize() * (q * h) } else { Vector::<D>::zeros() };
            let relative_velocity = Vector::<D>::from(v);
            let r2 = separation.norm_squared();
            PairContext {
                separation,
                relative_velocity,
                distance_squared: r2,
                velocity_dot_separation: relative_velocity.dot(&separation),
                kernel_factor: kernel.derivative_over_r(r2.sqrt()),
                densities,
                sound_speeds,
                support_radius: h,
            }
        })
}

/// The same pair seen from the other particle: rᵢⱼ → −rᵢⱼ, vᵢⱼ → −vᵢⱼ, (i, j) swapped.
pub fn swapped<const D: usize>(p: &PairContext<D>) -> PairContext<D> {
    let separation = -p.separation;
    let relative_velocity = -p.relative_velocity;
    PairContext {
        separation,
        relative_velocity,
        distance_squared: separation.norm_squared(),
        velocity_dot_separation: relative_velocity.dot(&separation),
        kernel_factor: p.kernel_factor,
        densities: (p.densities.1, p.densities.0),
        sound_speeds: (p.sound_speeds.1, p.sound_speeds.0),
        support_radius: p.support_radius,
    }
}

/// Checks the two properties every viscosity model must have for the pair `pair`:
///
/// * **symmetry** (which makes it conserve linear momentum): the scalars Π and K of the
///   swapped pair ([`swapped`]) equal those of the pair to 1e-14 relative (the shipped models
///   are bitwise symmetric: sums and products of swapped operands commute exactly; 1e-14
///   admits a model that rounds differently by a few ulp);
/// * **dissipation**: the pair's viscous power −Π F (vᵢⱼ·rᵢⱼ) + K |vᵢⱼ|² is ≤ 0 (to 1e-12 of
///   the magnitude of its terms): viscosity never feeds kinetic energy into relative motion.
pub fn check_viscosity<const D: usize, V: Viscosity>(viscosity: &V, pair: &PairContext<D>) -> Result<(), String> {
    let a = viscosity.pair(pair);
    let b = viscosity.pair(&swapped(pair));
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * x.abs().max(y.abs());
    if !(close(a.radial, b.radial) && close(a.along_velocity, b.along_velocity)) {
        return Err(format!("{}: not symmetric: {a:?} for (i, j) but {b:?} for (j, i)", viscosity.name()));
    }
    if !(a.radial.is_finite() && a.along_velocity.is_finite()) {
        return Err(format!("{}: not finite: {a:?}", viscosity.name()));
    }
    let radial = -a.radial * pair.kernel_factor * pair.velocity_dot_separation;
    let along = a.along_velocity * pair.relative_velocity.norm_squared();
    let power = radial + along;
    if power > 1e-12 * (radial.abs() + along.abs()) {
        return Err(format!(
            "{}: pair power {power:e} > 0 (radial {radial:e}, along-velocity {along:e}): the viscosity accelerates relative motion",
            viscosity.name()
        ));
    }
    Ok(())
}

/// Σ mᵢ|vᵢ| over the fluid particles, kg·m/s.
pub fn fluid_momentum_scale<const D: usize>(particles: &Particles<D>) -> f64 {
    (0..particles.len())
        .filter(|&i| particles.kinds[i] == ParticleKind::Fluid)
        .map(|i| particles.masses[i] * particles.velocities[i].norm())
        .sum()
}

/// Steps `solver` `steps` times by `dt` (s) and returns the relative change of the total
/// fluid momentum, |P_end − P_start| / max_t Σ mᵢ|vᵢ| (the scale is the largest Σ m|v| seen
/// during the run; 0 if nothing moved).
///
/// The expected result is a few rounding errors per step for a closed system (all fluid,
/// periodic, no body force or external terms): the solver evaluates each pair term once and
/// adds it to i and its negative to j, so momentum is conserved up to the rounding of the
/// per-particle sums and of the velocity updates, ~ε·√N per step relative to Σ m|v|. A bound
/// of 1e-12 over 100 steps is ~100 times the measured drift for clouds of a few hundred
/// particles and still catches any asymmetric term (those give O(1e-3) or more).
pub fn momentum_drift<const D: usize, K: Kernel, V: Viscosity>(
    solver: &mut Solver<D, K, V>,
    particles: &mut Particles<D>,
    dt: f64,
    steps: usize,
) -> Result<f64, SphError> {
    let start = particles.fluid_momentum();
    let mut scale = fluid_momentum_scale(particles);
    for _ in 0..steps {
        solver.step(particles, dt)?;
        scale = scale.max(fluid_momentum_scale(particles));
    }
    let change = (particles.fluid_momentum() - start).norm();
    Ok(if scale > 0.0 { change / scale } else { change })
}
