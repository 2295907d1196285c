//! A kernel added through the registry's extension point (docs/adding-a-kernel.md).
//!
//! The Wendland C4 kernel (Wendland 1995; Dehnen & Aly, MNRAS 425 (2012) 1068, table 1), with
//! q = r/H: W(r) = σ (1 − q)⁶ (1 + 6q + 35q²/3), σ = 9/(πH²) in 2D and 495/(32πH³) in 3D;
//! W'(r) = −(56/3)σ q (1 + 5q)(1 − q)⁵/H, F = W'/r = −(56/3)σ (1 + 5q)(1 − q)⁵/H².
//!
//! The registry below is the shipped one (`peristalsis_sph::kernel::{KernelKind, AnyKernel}`)
//! plus one line; the kernel is chosen by its name, passes the crate's kernel checks and runs
//! in the solver, whose pair loop is compiled for it through `Kernel::visit`.
//!
//! Run with `cargo run --release -p peristalsis-sph --example custom_kernel`.

use peristalsis_core::{Domain, Vector};
use peristalsis_sph::kernel::{self, CubicSpline, Kernel, LammpsQuartic, Lucy, WendlandC2};
use peristalsis_sph::testing::check_kernel;
use peristalsis_sph::viscosity::Morris1997;
use peristalsis_sph::{ParticleKind, Particles, Solver, SphError, Tait};
use serde::de::value::{Error as ValueError, StrDeserializer};
use serde::de::IntoDeserializer;
use serde::Deserialize;
use std::f64::consts::PI;

/// The Wendland C4 kernel with support radius `H`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WendlandC4 {
    support: f64,
    inv_support: f64,
    sigma: f64,
    dimension: usize,
}

impl WendlandC4 {
    /// A Wendland C4 kernel of support radius `support_radius` (m) in `dimension` = 2 or 3.
    pub fn new(support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        kernel::check(support_radius, dimension)?;
        let h = support_radius;
        let sigma = if dimension == 3 { 495.0 / (32.0 * PI * h * h * h) } else { 9.0 / (PI * h * h) };
        Ok(Self { support: h, inv_support: 1.0 / h, sigma, dimension })
    }
}

impl Kernel for WendlandC4 {
    fn support_radius(&self) -> f64 {
        self.support
    }
    fn dimension(&self) -> usize {
        self.dimension
    }
    fn value(&self, r: f64) -> f64 {
        if r >= self.support {
            return 0.0;
        }
        let q = r * self.inv_support;
        let s2 = (1.0 - q) * (1.0 - q);
        self.sigma * s2 * s2 * s2 * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q)
    }
    fn derivative(&self, r: f64) -> f64 {
        if r >= self.support {
            return 0.0;
        }
        r * self.derivative_over_r(r)
    }
    fn derivative_over_r(&self, r: f64) -> f64 {
        // (H − r)/H: exactly zero at r = H.
        let s = ((self.support - r) * self.inv_support).max(0.0);
        let q = 1.0 - s;
        let s2 = s * s;
        -56.0 / 3.0 * self.sigma * (1.0 + 5.0 * q) * s2 * s2 * s * self.inv_support * self.inv_support
    }
}

peristalsis_sph::kernel_registry! {
    /// The shipped kernels plus Wendland C4, by name.
    pub enum MyKernelKind;
    /// A kernel of any kind of [`MyKernelKind`].
    pub enum MyKernel;
    /// [`Lucy`].
    "lucy" => Lucy(Lucy),
    /// [`CubicSpline`].
    "cubic-spline" => CubicSpline(CubicSpline),
    /// [`WendlandC2`].
    "wendland-c2" => WendlandC2(WendlandC2),
    /// [`LammpsQuartic`].
    "lammps-quartic" => LammpsQuartic(LammpsQuartic),
    /// [`WendlandC4`], the added kernel: one line.
    "wendland-c4" => WendlandC4(WendlandC4),
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Chosen by name, as a parameter file would.
    let kind = MyKernelKind::deserialize::<StrDeserializer<'_, ValueError>>("wendland-c4".into_deserializer())?;
    assert_eq!(kind, MyKernelKind::WendlandC4);
    println!("kernels: {}", MyKernelKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "));

    // The invariants every shipped kernel is held to (∫W = 1, ∫∇W = 0, W' and F against
    // finite differences, compact support), in 2D and 3D.
    for dimension in [2, 3] {
        check_kernel(&MyKernel::new(kind, 0.1, dimension)?)?;
    }

    // A periodic 2D box of water at rest stays at rest with the new kernel.
    let spacing = 1e-3;
    let domain = Domain::<2>::new(Vector::<2>::zeros(), Vector::<2>::new(0.02, 0.02), [true, true])?;
    let mut particles = Particles::<2>::new();
    for x in peristalsis_sph::lattice(domain.lower, domain.upper, spacing) {
        particles.push(ParticleKind::Fluid, x, Vector::<2>::zeros(), 1000.0 * spacing * spacing, 1000.0);
    }
    let kernel = MyKernel::new(kind, 3.0 * spacing, 2)?;
    let mut solver = Solver::new(kernel, Tait::new(1000.0, 1.0)?, Morris1997::new(1e-3)?, domain)?;
    let dt = solver.time_step_limits(&particles).max_time_step();
    let mut density_error: f64 = 0.0;
    for _ in 0..10 {
        density_error = density_error.max(solver.step(&mut particles, dt)?.density_error_max);
    }
    println!("{kind}: 10 steps of {dt:.3e} s, max |ρ/ρ₀ − 1| = {density_error:.3e}");
    // A uniform lattice is an equilibrium of the continuity equation (∑ⱼ F rᵢⱼ = 0 by symmetry):
    // only rounding moves it.
    assert!(density_error < 1e-9, "the lattice drifted: {density_error:e}");
    Ok(())
}
