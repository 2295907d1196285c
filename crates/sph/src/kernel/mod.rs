//! Smoothing kernels.
//!
//! Every kernel carries its own support radius `H` (the distance beyond which `W = 0`; LAMMPS
//! calls it `h`, the pair cutoff) and its 2D or 3D normalisation, chosen at construction.
//! With `q = r/H`:
//!
//! | kernel | W(r) | 2D σ | 3D σ |
//! |---|---|---|---|
//! | [`Lucy`] (LAMMPS `sph/taitwater`) | σ(1 + 3q)(1 − q)³ | 5/(πH²) | 105/(16πH³) |
//! | [`CubicSpline`] (Monaghan 1992, ℓ = H/2, s = r/ℓ) | σ[1 − 1.5s² + 0.75s³] (s<1), σ·0.25(2 − s)³ (1≤s<2) | 10/(7πℓ²) | 1/(πℓ³) |
//! | [`WendlandC2`] (Wendland 1995; Dehnen & Aly 2012) | σ(1 − q)⁴(1 + 4q) | 7/(πH²) | 21/(2πH³) |
//! | [`LammpsQuartic`] (LAMMPS `sph/rhosum`) | σ(1 − q²)⁴ | 5/(πH²) | 2.1541870227/H³ |
//!
//! The pair forces use `F(r) = W'(r)/r` (LAMMPS' `wfd`), so `∇ᵢWᵢⱼ = F(rᵢⱼ)·rᵢⱼ`; every
//! kernel gives `F` in closed form so that `r = 0` is harmless.

mod cubic_spline;
mod lammps_quartic;
mod lucy;
mod wendland_c2;

pub use cubic_spline::CubicSpline;
pub use lammps_quartic::LammpsQuartic;
pub use lucy::Lucy;
pub use wendland_c2::WendlandC2;

use crate::lanes::Lanes;
use crate::SphError;
use peristalsis_core::Vector;
use serde::{Deserialize, Serialize};

/// A radially symmetric smoothing kernel with compact support.
pub trait Kernel: Send + Sync {
    /// Distance beyond which the kernel vanishes, m.
    fn support_radius(&self) -> f64;
    /// Spatial dimension the normalisation was chosen for (2 or 3).
    fn dimension(&self) -> usize;
    /// W(r), 1/m^D. Zero for `r ≥ support_radius`.
    fn value(&self, r: f64) -> f64;
    /// dW/dr, 1/m^(D+1). Zero for `r ≥ support_radius`.
    fn derivative(&self, r: f64) -> f64;
    /// F(r) = W'(r)/r, 1/m^(D+2): the factor with `∇ᵢWᵢⱼ = F·rᵢⱼ`. Finite at `r = 0`.
    fn derivative_over_r(&self, r: f64) -> f64;
    /// F(r) for four distances at once (see [`crate::lanes`]); the default applies
    /// [`Kernel::derivative_over_r`] lane by lane. An override must give, lane by lane, the
    /// same value for every [`Lanes`] implementation.
    #[inline(always)]
    fn derivative_over_r_lanes<L: Lanes>(&self, r: L) -> L
    where
        Self: Sized,
    {
        r.map(|x| self.derivative_over_r(x))
    }
    /// Calls `visitor` with the concrete kernel: the kernel itself, or for [`AnyKernel`] the
    /// variant it holds, so that a hot loop is compiled for each kernel type and the choice
    /// made once per call instead of once per pair.
    #[inline]
    fn visit<T: KernelVisitor>(&self, visitor: T) -> T::Output
    where
        Self: Sized,
    {
        visitor.visit(self)
    }
    /// ∇ᵢWᵢⱼ for the separation `rij = xᵢ − xⱼ` of length `r`.
    #[inline]
    fn gradient<const D: usize>(&self, rij: &Vector<D>, r: f64) -> Vector<D>
    where
        Self: Sized,
    {
        rij * self.derivative_over_r(r)
    }
}

/// The kernels shipped with the crate, by name (for parameter files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// [`Lucy`], the kernel of LAMMPS `sph/taitwater`.
    Lucy,
    /// [`CubicSpline`] (Monaghan 1992).
    CubicSpline,
    /// [`WendlandC2`].
    WendlandC2,
    /// [`LammpsQuartic`], the density kernel of LAMMPS `sph/rhosum`.
    LammpsQuartic,
}

pub(crate) fn check(support_radius: f64, dimension: usize) -> Result<(), SphError> {
    if !(support_radius.is_finite() && support_radius > 0.0) {
        return Err(SphError::InvalidParameter {
            field: "support_radius",
            value: support_radius,
            reason: "must be a positive finite length in m".into(),
        });
    }
    if dimension != 2 && dimension != 3 {
        return Err(SphError::InvalidParameter {
            field: "dimension",
            value: dimension as f64,
            reason: "only 2 and 3 are supported".into(),
        });
    }
    Ok(())
}

/// A kernel of any shipped kind, dispatched by `match` (for run-time choice from a file).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyKernel {
    /// See [`Lucy`].
    Lucy(Lucy),
    /// See [`CubicSpline`].
    CubicSpline(CubicSpline),
    /// See [`WendlandC2`].
    WendlandC2(WendlandC2),
    /// See [`LammpsQuartic`].
    LammpsQuartic(LammpsQuartic),
}

impl AnyKernel {
    /// Builds the kernel `kind` with the given support radius (m) and dimension.
    pub fn new(kind: KernelKind, support_radius: f64, dimension: usize) -> Result<Self, SphError> {
        Ok(match kind {
            KernelKind::Lucy => Self::Lucy(Lucy::new(support_radius, dimension)?),
            KernelKind::CubicSpline => Self::CubicSpline(CubicSpline::new(support_radius, dimension)?),
            KernelKind::WendlandC2 => Self::WendlandC2(WendlandC2::new(support_radius, dimension)?),
            KernelKind::LammpsQuartic => Self::LammpsQuartic(LammpsQuartic::new(support_radius, dimension)?),
        })
    }
}

macro_rules! dispatch {
    ($self:ident, $k:ident => $e:expr) => {
        match $self {
            AnyKernel::Lucy($k) => $e,
            AnyKernel::CubicSpline($k) => $e,
            AnyKernel::WendlandC2($k) => $e,
            AnyKernel::LammpsQuartic($k) => $e,
        }
    };
}

/// Work run with a concrete kernel type (see [`Kernel::visit`]).
pub trait KernelVisitor {
    /// What the work returns.
    type Output;
    /// Runs the work with `kernel`.
    fn visit<K: Kernel>(self, kernel: &K) -> Self::Output;
}

impl Kernel for AnyKernel {
    #[inline]
    fn visit<T: KernelVisitor>(&self, visitor: T) -> T::Output {
        dispatch!(self, k => visitor.visit(k))
    }
    #[inline]
    fn support_radius(&self) -> f64 {
        dispatch!(self, k => k.support_radius())
    }
    #[inline]
    fn dimension(&self) -> usize {
        dispatch!(self, k => k.dimension())
    }
    #[inline]
    fn value(&self, r: f64) -> f64 {
        dispatch!(self, k => k.value(r))
    }
    #[inline]
    fn derivative(&self, r: f64) -> f64 {
        dispatch!(self, k => k.derivative(r))
    }
    #[inline]
    fn derivative_over_r(&self, r: f64) -> f64 {
        dispatch!(self, k => k.derivative_over_r(r))
    }
}
