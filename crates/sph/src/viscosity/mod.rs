//! Viscosity models.
//!
//! A model contributes, for each interacting pair, two symmetric scalars (see [`ViscousPair`]):
//! `radial` (Π, added to the pressure term of the momentum equation, acting along rᵢⱼ) and
//! `along_velocity` (acting along vᵢⱼ), so that
//!
//! dvᵢ/dt += Σⱼ mⱼ [ −Πᵢⱼ F(rᵢⱼ) rᵢⱼ + Kᵢⱼ vᵢⱼ ].
//!
//! Both scalars must be symmetric in (i, j), which makes every model conserve linear momentum
//! exactly in exact arithmetic.
//!
//! * [`Monaghan`]: the artificial viscosity exactly as LAMMPS `sph/taitwater` computes it.
//! * [`Morris1997`]: laminar viscosity with an explicit dynamic viscosity.
//!
//! The registry ([`AnyViscosity`], declared by [`viscosity_registry!`]) lists each model once,
//! by its parameter-file name; adding a model is its file plus one registry line.

mod monaghan;
mod morris1997;

pub use monaghan::Monaghan;
pub use morris1997::Morris1997;

use crate::lanes::Lanes;
use crate::SphError;
use peristalsis_core::Vector;

/// What a viscosity model sees of one pair i–j.
#[derive(Debug, Clone, Copy)]
pub struct PairContext<const D: usize> {
    /// rᵢⱼ = xᵢ − xⱼ (minimum image), m.
    pub separation: Vector<D>,
    /// vᵢⱼ = vᵢ − vⱼ, m/s.
    pub relative_velocity: Vector<D>,
    /// |rᵢⱼ|², m².
    pub distance_squared: f64,
    /// vᵢⱼ·rᵢⱼ, m²/s.
    pub velocity_dot_separation: f64,
    /// F(rᵢⱼ) = W'(r)/r of the kernel, 1/m^(D+2).
    pub kernel_factor: f64,
    /// ρᵢ, ρⱼ, kg/m³.
    pub densities: (f64, f64),
    /// Sound speeds cᵢ, cⱼ, m/s.
    pub sound_speeds: (f64, f64),
    /// Kernel support radius, m.
    pub support_radius: f64,
}

/// What a viscosity model sees of four pairs at once (the fields of [`PairContext`] as
/// [`Lanes`]; one equation of state, so one sound speed).
#[derive(Debug, Clone, Copy)]
pub struct LanePairs<L, const D: usize> {
    /// rᵢⱼ per axis, m.
    pub separation: [L; D],
    /// vᵢⱼ per axis (the velocity the viscous terms see), m/s.
    pub relative_velocity: [L; D],
    /// |rᵢⱼ|², m².
    pub distance_squared: L,
    /// vᵢⱼ·rᵢⱼ, m²/s.
    pub velocity_dot_separation: L,
    /// F(rᵢⱼ), 1/m^(D+2).
    pub kernel_factor: L,
    /// ρᵢ (the row's, in every lane) and ρⱼ, kg/m³.
    pub densities: (L, L),
    /// Sound speed of both particles, m/s.
    pub sound_speed: f64,
    /// Kernel support radius, m.
    pub support_radius: f64,
}

/// The two symmetric scalars a viscosity model contributes for a pair.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ViscousPair {
    /// Π, added to Pᵢ/ρᵢ² + Pⱼ/ρⱼ², m⁵/(kg·s²).
    pub radial: f64,
    /// K, multiplying mⱼ vᵢⱼ, m³/(kg·s).
    pub along_velocity: f64,
}

/// A viscosity model (see the module docs for the contract).
pub trait Viscosity: Send + Sync {
    /// The model's symmetric pair scalars.
    fn pair<const D: usize>(&self, pair: &PairContext<D>) -> ViscousPair
    where
        Self: Sized;
    /// The kinematic viscosity the model is meant to represent, m²/s (for the viscous time
    /// step limit; for Monaghan the label ν = α H c₀/8 of docs/model.md §2.2).
    fn kinematic_viscosity(&self, rest_density: f64, sound_speed: f64, support_radius: f64) -> f64;
    /// A short name for reports.
    fn name(&self) -> &'static str;
    /// Checks the parameters against their documented ranges; the error names the field.
    fn validate(&self) -> Result<(), SphError>;
    /// [`ViscousPair::radial`] and [`ViscousPair::along_velocity`] of four pairs at once;
    /// the default applies [`Viscosity::pair`] lane by lane. An override must give, lane by
    /// lane, the same value for every [`Lanes`] implementation.
    #[inline(always)]
    fn pair_lanes<L: Lanes, const D: usize>(&self, p: &LanePairs<L, D>) -> (L, L)
    where
        Self: Sized,
    {
        let sep = p.separation.map(|x| x.to_array());
        let rel = p.relative_velocity.map(|x| x.to_array());
        let (r2, vdr, f) = (p.distance_squared.to_array(), p.velocity_dot_separation.to_array(), p.kernel_factor.to_array());
        let (da, db) = (p.densities.0.to_array(), p.densities.1.to_array());
        let mut radial = [0.0; 4];
        let mut along = [0.0; 4];
        for k in 0..4 {
            let v = self.pair(&PairContext {
                separation: Vector::<D>::from_fn(|x, _| sep[x][k]),
                relative_velocity: Vector::<D>::from_fn(|x, _| rel[x][k]),
                distance_squared: r2[k],
                velocity_dot_separation: vdr[k],
                kernel_factor: f[k],
                densities: (da[k], db[k]),
                sound_speeds: (p.sound_speed, p.sound_speed),
                support_radius: p.support_radius,
            });
            radial[k] = v.radial;
            along[k] = v.along_velocity;
        }
        (L::from_array(radial), L::from_array(along))
    }
    /// Whether [`ViscousPair::radial`] can be non-zero (a pair kernel skips the term if not).
    const RADIAL: bool = true;
    /// Whether [`ViscousPair::along_velocity`] can be non-zero (a pair kernel skips the term
    /// if not).
    const ALONG_VELOCITY: bool = true;
    /// Calls `visitor` with the concrete model: the model itself, or for [`AnyViscosity`]
    /// the variant it holds (see `Kernel::visit`).
    #[inline]
    fn visit<T: ViscosityVisitor>(&self, visitor: T) -> T::Output
    where
        Self: Sized,
    {
        visitor.visit(self)
    }
}

/// Work run with a concrete viscosity model type (see [`Viscosity::visit`]).
pub trait ViscosityVisitor {
    /// What the work returns.
    type Output;
    /// Runs the work with `viscosity`.
    fn visit<V: Viscosity>(self, viscosity: &V) -> Self::Output;
}

/// Declares a viscosity registry: an enum holding a model of any listed type (serde: one
/// name per model, externally tagged, e.g. `{ monaghan = { alpha = 1.0 } }`) and its
/// [`Viscosity`] implementation, from one line per model. The crate's own registry is
/// [`AnyViscosity`]; another crate adds a model by declaring its own registry with the shipped
/// lines plus its own (docs/adding-a-kernel.md shows the same for kernels).
///
/// Each line is `"name" => Variant(Type)`: `name` the serde name, `Type` a [`Viscosity`] that is
/// `Clone + Copy + Debug + PartialEq + Serialize + Deserialize`. The calling crate needs `serde`
/// (with `derive`).
///
/// The one `match` from the enum to the concrete type is here: [`Viscosity::visit`] of the
/// registry's enum calls the visitor with the variant's type, so a hot loop written against
/// [`ViscosityVisitor`] is compiled for each model type.
#[macro_export]
macro_rules! viscosity_registry {
    (
        $(#[$any_attr:meta])* $any_vis:vis enum $Any:ident;
        $( $(#[$doc:meta])* $name:literal => $Variant:ident($Type:ty) ),+ $(,)?
    ) => {
        $(#[$any_attr])*
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        $any_vis enum $Any {
            $( $(#[$doc])* #[serde(rename = $name)] $Variant($Type), )+
        }

        impl $Any {
            /// The model's name in parameter files.
            pub fn registry_name(&self) -> &'static str {
                match self {
                    $( Self::$Variant(_) => $name, )+
                }
            }
        }

        impl $crate::viscosity::Viscosity for $Any {
            #[inline]
            fn visit<T: $crate::viscosity::ViscosityVisitor>(&self, visitor: T) -> T::Output {
                match self {
                    $( Self::$Variant(v) => visitor.visit(v), )+
                }
            }
            #[inline]
            fn pair<const D: usize>(&self, pair: &$crate::viscosity::PairContext<D>) -> $crate::viscosity::ViscousPair {
                match self {
                    $( Self::$Variant(v) => $crate::viscosity::Viscosity::pair(v, pair), )+
                }
            }
            #[inline]
            fn kinematic_viscosity(&self, rest_density: f64, sound_speed: f64, support_radius: f64) -> f64 {
                match self {
                    $( Self::$Variant(v) => $crate::viscosity::Viscosity::kinematic_viscosity(v, rest_density, sound_speed, support_radius), )+
                }
            }
            #[inline]
            fn name(&self) -> &'static str {
                match self {
                    $( Self::$Variant(v) => $crate::viscosity::Viscosity::name(v), )+
                }
            }
            fn validate(&self) -> ::std::result::Result<(), $crate::SphError> {
                match self {
                    $( Self::$Variant(v) => $crate::viscosity::Viscosity::validate(v), )+
                }
            }
        }
    };
}

viscosity_registry! {
    /// A viscosity chosen at run time (from a parameter file): dispatches by `match`.
    pub enum AnyViscosity;
    /// [`Monaghan`] as LAMMPS computes it (scenarios' `lammps-compatible` model).
    "monaghan" => Monaghan(Monaghan),
    /// [`Morris1997`] laminar viscosity (scenarios' `physical` model).
    "morris1997" => Morris1997(Morris1997),
}
