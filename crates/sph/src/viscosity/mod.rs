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

mod monaghan;
mod morris1997;

pub use monaghan::Monaghan;
pub use morris1997::Morris1997;

use crate::lanes::Lanes;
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

/// A viscosity chosen at run time (from a scenario file): dispatches by `match`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnyViscosity {
    /// [`Monaghan`] as LAMMPS computes it ("lammps-compatible").
    Monaghan(Monaghan),
    /// [`Morris1997`] laminar viscosity ("physical").
    Morris1997(Morris1997),
}

impl Viscosity for AnyViscosity {
    #[inline]
    fn visit<T: ViscosityVisitor>(&self, visitor: T) -> T::Output {
        match self {
            AnyViscosity::Monaghan(v) => visitor.visit(v),
            AnyViscosity::Morris1997(v) => visitor.visit(v),
        }
    }
    #[inline]
    fn pair<const D: usize>(&self, pair: &PairContext<D>) -> ViscousPair {
        match self {
            AnyViscosity::Monaghan(v) => v.pair(pair),
            AnyViscosity::Morris1997(v) => v.pair(pair),
        }
    }
    #[inline]
    fn kinematic_viscosity(&self, rest_density: f64, sound_speed: f64, support_radius: f64) -> f64 {
        match self {
            AnyViscosity::Monaghan(v) => v.kinematic_viscosity(rest_density, sound_speed, support_radius),
            AnyViscosity::Morris1997(v) => v.kinematic_viscosity(rest_density, sound_speed, support_radius),
        }
    }
    #[inline]
    fn name(&self) -> &'static str {
        match self {
            AnyViscosity::Monaghan(v) => v.name(),
            AnyViscosity::Morris1997(v) => v.name(),
        }
    }
}
