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
//!
//! The registry ([`KernelKind`], [`AnyKernel`], declared by [`kernel_registry!`]) lists each
//! kernel once, by its parameter-file name; adding a kernel is its file plus one registry line
//! (docs/adding-a-kernel.md).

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

/// Checks a kernel constructor's arguments: a positive finite support radius (m) and a dimension
/// of 2 or 3; the error names `support_radius` or `dimension`.
pub fn check(support_radius: f64, dimension: usize) -> Result<(), SphError> {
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

impl Default for KernelKind {
    /// [`Lucy`], the kernel of the paper's LAMMPS runs (docs/model.md §2.1).
    fn default() -> Self {
        Self::Lucy
    }
}

/// Work run with a concrete kernel type (see [`Kernel::visit`]).
pub trait KernelVisitor {
    /// What the work returns.
    type Output;
    /// Runs the work with `kernel`.
    fn visit<K: Kernel>(self, kernel: &K) -> Self::Output;
}

/// Declares a kernel registry: an enum of kernel names (serde, one name per kernel), an enum
/// holding a kernel of any listed type, its constructor and its [`Kernel`] implementation,
/// all from one line per kernel. The crate's own registry is [`KernelKind`] / [`AnyKernel`];
/// another crate adds a kernel by declaring its own registry with the shipped lines plus its
/// own (docs/adding-a-kernel.md, `crates/sph/examples/custom_kernel.rs`).
///
/// Each line is `"name" => Variant(Type)`: `name` the serde name, `Type` a [`Kernel`] with
/// `Type::new(support_radius: f64, dimension: usize) -> Result<Type, E>`, `E: Into<SphError>`,
/// and `Clone + Copy + Debug + PartialEq`. The calling crate needs `serde` (with `derive`).
///
/// The one `match` from the enum to the concrete type is here: [`Kernel::visit`] of the
/// registry's enum calls the visitor with the variant's type, so a hot loop written against
/// [`KernelVisitor`] is compiled for each kernel type.
///
/// [`SphError`]: crate::SphError
#[macro_export]
macro_rules! kernel_registry {
    (
        $(#[$kind_attr:meta])* $kind_vis:vis enum $Kind:ident;
        $(#[$any_attr:meta])* $any_vis:vis enum $Any:ident;
        $( $(#[$doc:meta])* $name:literal => $Variant:ident($Type:ty) ),+ $(,)?
    ) => {
        $(#[$kind_attr])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
        $kind_vis enum $Kind {
            $( $(#[$doc])* #[serde(rename = $name)] $Variant, )+
        }

        impl $Kind {
            /// Every kernel of the registry, in registry order.
            pub const ALL: &'static [$Kind] = &[$($Kind::$Variant),+];

            /// The name in parameter files.
            pub fn name(self) -> &'static str {
                match self {
                    $( $Kind::$Variant => $name, )+
                }
            }
        }

        impl ::std::fmt::Display for $Kind {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        $(#[$any_attr])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        $any_vis enum $Any {
            $( $(#[$doc])* $Variant($Type), )+
        }

        impl $Any {
            /// Builds the kernel `kind` with the given support radius (m) and dimension.
            pub fn new(kind: $Kind, support_radius: f64, dimension: usize) -> ::std::result::Result<Self, $crate::SphError> {
                ::std::result::Result::Ok(match kind {
                    $( $Kind::$Variant => Self::$Variant(<$Type>::new(support_radius, dimension)?), )+
                })
            }

            /// The name of the kernel this holds.
            pub fn kind(&self) -> $Kind {
                match self {
                    $( Self::$Variant(_) => $Kind::$Variant, )+
                }
            }
        }

        impl $crate::kernel::Kernel for $Any {
            #[inline]
            fn visit<T: $crate::kernel::KernelVisitor>(&self, visitor: T) -> T::Output {
                match self {
                    $( Self::$Variant(k) => visitor.visit(k), )+
                }
            }
            #[inline]
            fn support_radius(&self) -> f64 {
                match self {
                    $( Self::$Variant(k) => $crate::kernel::Kernel::support_radius(k), )+
                }
            }
            #[inline]
            fn dimension(&self) -> usize {
                match self {
                    $( Self::$Variant(k) => $crate::kernel::Kernel::dimension(k), )+
                }
            }
            #[inline]
            fn value(&self, r: f64) -> f64 {
                match self {
                    $( Self::$Variant(k) => $crate::kernel::Kernel::value(k, r), )+
                }
            }
            #[inline]
            fn derivative(&self, r: f64) -> f64 {
                match self {
                    $( Self::$Variant(k) => $crate::kernel::Kernel::derivative(k, r), )+
                }
            }
            #[inline]
            fn derivative_over_r(&self, r: f64) -> f64 {
                match self {
                    $( Self::$Variant(k) => $crate::kernel::Kernel::derivative_over_r(k, r), )+
                }
            }
        }
    };
}

kernel_registry! {
    /// The kernels shipped with the crate, by name (`[liquid] kernel` of a scenario file).
    pub enum KernelKind;
    /// A kernel of any shipped kind, dispatched by `match` (for run-time choice from a file).
    pub enum AnyKernel;
    /// [`Lucy`], the kernel of LAMMPS `sph/taitwater`.
    "lucy" => Lucy(Lucy),
    /// [`CubicSpline`] (Monaghan 1992).
    "cubic-spline" => CubicSpline(CubicSpline),
    /// [`WendlandC2`].
    "wendland-c2" => WendlandC2(WendlandC2),
    /// [`LammpsQuartic`], the density kernel of LAMMPS `sph/rhosum`.
    "lammps-quartic" => LammpsQuartic(LammpsQuartic),
}
