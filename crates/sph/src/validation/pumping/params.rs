//! The pumping case's parameters: the conduit, the wall's density model and the run's sizes.

use super::*;

/// Which conduit the wave pumps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Geometry {
    /// A planar 2D channel between walls at y = ±h(x, t); Θ = Q̄/(2ac) per unit width.
    Channel,
    /// An axisymmetric 3D tube of radius h(x, t); Θ = Q̄/(πa²c).
    Tube,
}

impl Geometry {
    /// Spatial dimension of the simulation (2 or 3).
    pub fn dimension(self) -> usize {
        match self {
            Geometry::Channel => 2,
            Geometry::Tube => 3,
        }
    }

    /// Tolerance of the validation case: 10% for the channel, 15% for the coarser tube.
    pub fn tolerance(self) -> f64 {
        match self {
            Geometry::Channel => 0.10,
            Geometry::Tube => 0.15,
        }
    }
}

/// How the wall particles get their density (hence pressure).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WallDensity {
    /// Pressure extrapolated from the fluid (Adami et al. 2012, eq. 27, with the wall
    /// acceleration), density from the equation of state, mass = density × current volume.
    #[default]
    Extrapolated,
    /// Integrated by the continuity equation like a fluid particle (the solver's default,
    /// LAMMPS `fix sph/stationary`); only meaningful for the channel, whose wall columns move
    /// rigidly (a divergence-free wall motion).
    Continuity,
}

/// Parameters of a pumping run. Build with [`PumpingParameters::new`] (geometry defaults)
/// and change fields as needed; [`PumpingParameters::validate`] names any field out of range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PumpingParameters {
    /// Channel (2D) or tube (3D). Default channel.
    pub geometry: Geometry,
    /// Amplitude ratio φ = (wall excursion)/a, dimensionless. Default 0.4; range [0, 0.9].
    pub amplitude: f64,
    /// Wavelength over the mean half-width or radius, λ/a. Default 10; range [10, 100]
    /// (long-wave theory needs λ ≫ a; the error is O((2πa/λ)²)).
    pub wavelength_over_radius: f64,
    /// Reynolds number Re = ca/ν. Default 0.5; range (0, 0.5] (the theory is Re → 0).
    pub reynolds: f64,
    /// Particle spacings per mean half-width or radius, a/Δx. Default 12 (channel) or 8
    /// (tube); range [4, 64]. λ/Δx is rounded to an integer (the axial spacing is adjusted
    /// to fit one wavelength exactly).
    pub particles_across: usize,
    /// Sound speed over wave speed, c₀/c (the inverse Mach number at the wave speed, which
    /// is about the largest flow speed). Default 40; range [10, 1000]. The viscous pressure
    /// differences over a wavelength are ~10μc/a, so the density varies by ~20/(Re(c₀/c)²):
    /// about 1% at the defaults.
    pub sound_speed_ratio: f64,
    /// Time allowed for the start-up transient before averaging, in wave periods λ/c.
    /// Default 0.2; range [0, 10].
    pub settling_periods: f64,
    /// Averaging window of the instantaneous flux, in wave periods. Default 0.3; range
    /// (0, 10]. The instantaneous spatial-mean flux is steady once the transient has gone,
    /// so a fraction of a period suffices; a whole period also averages out the passage of
    /// the wave over the discrete wall.
    pub averaging_periods: f64,
    /// How the wall particles get their density. Default [`WallDensity::Extrapolated`].
    pub wall_density: WallDensity,
    /// How the fluid particles get their density. Default
    /// [`DensityMethod::FluidSummation`] (ρᵢ = Σⱼ mⱼWᵢⱼ over fluid and wall, as Adami et al.
    /// 2012); [`DensityMethod::Continuity`] is kept for comparison: in the tube its densities
    /// drift away from the volume the fluid occupies and the fluid leaks (module docs).
    /// [`DensityMethod::Summation`] would overwrite the wall densities and is rejected.
    pub fluid_density: DensityMethod,
    /// Uniform initial (background) pressure over ρ₀c₀², dimensionless. Default 0.05; range
    /// [0, 0.5]. The fluid starts compressed to this pressure (density from the equation of
    /// state, mass = density × lattice volume) so that the viscous pressure swings, which
    /// reach a few percent of ρ₀c₀² at c₀ = 40c, stay positive: negative pressure makes the
    /// pair forces attractive (the tensile instability) and pulls fluid into the wall where
    /// it expands. A uniform pressure does no work in the periodic domain.
    pub background_pressure: f64,
}

impl Default for PumpingParameters {
    fn default() -> Self {
        Self::new(Geometry::Channel, 0.4)
    }
}

/// The default resolution (spacings per a) of a geometry.
pub(super) fn default_resolution(geometry: Geometry) -> usize {
    match geometry {
        Geometry::Channel => 12,
        Geometry::Tube => 8,
    }
}

impl PumpingParameters {
    /// The defaults for `geometry` at amplitude ratio `amplitude`.
    pub fn new(geometry: Geometry, amplitude: f64) -> Self {
        Self {
            geometry,
            amplitude,
            wavelength_over_radius: 10.0,
            reynolds: 0.5,
            particles_across: default_resolution(geometry),
            sound_speed_ratio: 40.0,
            settling_periods: 0.2,
            averaging_periods: 0.3,
            wall_density: WallDensity::Extrapolated,
            fluid_density: DensityMethod::FluidSummation,
            background_pressure: 0.05,
        }
    }

    /// Checks every field against its documented range; the error names the first bad one.
    pub fn validate(&self) -> Result<(), PumpingError> {
        fn check(field: &'static str, value: f64, ok: bool, reason: &str) -> Result<(), PumpingError> {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(PumpingError::InvalidParameter { field, value, reason: reason.into() })
            }
        }
        let p = self;
        check("amplitude", p.amplitude, (0.0..=0.9).contains(&p.amplitude), "must lie in [0, 0.9]")?;
        check(
            "wavelength_over_radius",
            p.wavelength_over_radius,
            (10.0..=100.0).contains(&p.wavelength_over_radius),
            "must lie in [10, 100] (long-wave theory)",
        )?;
        check("reynolds", p.reynolds, p.reynolds > 0.0 && p.reynolds <= 0.5, "must lie in (0, 0.5] (Stokes-flow theory)")?;
        let n = p.particles_across as f64;
        check("particles_across", n, (4..=64).contains(&p.particles_across), "must lie in [4, 64]")?;
        check("sound_speed_ratio", p.sound_speed_ratio, (10.0..=1000.0).contains(&p.sound_speed_ratio), "must lie in [10, 1000]")?;
        check("settling_periods", p.settling_periods, (0.0..=10.0).contains(&p.settling_periods), "must lie in [0, 10] periods")?;
        check(
            "averaging_periods",
            p.averaging_periods,
            p.averaging_periods > 0.0 && p.averaging_periods <= 10.0,
            "must lie in (0, 10] periods",
        )?;
        check(
            "background_pressure",
            p.background_pressure,
            (0.0..=0.5).contains(&p.background_pressure),
            "must lie in [0, 0.5] (fraction of ρ₀c₀²)",
        )?;
        if p.fluid_density == DensityMethod::Summation {
            return Err(PumpingError::InvalidParameter {
                field: "fluid_density",
                value: f64::NAN,
                reason: "summation over all particles would overwrite the wall densities; use fluid-summation or continuity".into(),
            });
        }
        if p.geometry == Geometry::Tube && p.wall_density == WallDensity::Continuity {
            return Err(PumpingError::InvalidParameter {
                field: "wall_density",
                value: f64::NAN,
                reason: "the tube's wall rings are laid out afresh (their particles jump and park), so continuity wall densities are meaningless; use Extrapolated".into(),
            });
        }
        Ok(())
    }

    /// Wave speed c = Re·ν/a, m/s.
    pub fn wave_speed(&self) -> f64 {
        self.reynolds * KINEMATIC_VISCOSITY / MEAN_RADIUS
    }

    /// Wavelength λ, m.
    pub fn wavelength(&self) -> f64 {
        self.wavelength_over_radius * MEAN_RADIUS
    }

    /// Wave period λ/c, s.
    pub fn period(&self) -> f64 {
        self.wavelength() / self.wave_speed()
    }
}
