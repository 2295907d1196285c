//! Validation against analytic solutions (docs/model.md §8).
//!
//! * **Poiseuille start-up** between plates at y = 0 and y = L driven by a body force F
//!   (Morris, Fox & Zhu 1997, eq. 21):
//!   u(y,t) = F/(2ν) y(L − y) − Σₙ 4FL²/(νπ³(2n+1)³) sin((2n+1)πy/L) e^{−(2n+1)²π²νt/L²}.
//! * **Couette start-up**, upper plate moving at V₀ from t = 0 (Morris et al. 1997, eq. 22):
//!   u(y,t) = V₀y/L + Σₙ₌₁ 2V₀(−1)ⁿ/(nπ) sin(nπy/L) e^{−n²π²νt/L²}.
//! * **Hydrostatic column** of height H under gravity g: for the Tait EOS the exact pressure
//!   is p(y) = B[(1 + 6ρ₀g(H − y)/(7B))^{7/6} − 1], which is ρ₀g(H − y) to first order in
//!   g H/c₀²; the test compares with the exact form.
//!
//! The plate flows use the defaults of the issue: gap 1e-3 m, ν = 1e-6 m²/s, F = 2e-4 m/s²
//! (steady u_max = FL²/(8ν) = 2.5e-5 m/s), Couette V₀ = 2.5e-5 m/s. The error is the
//! relative L2 norm of the row-averaged velocity profile against the series solution.
//!
//! One file per case: [`plate`] (Poiseuille and Couette start-up), [`hydrostatic`](mod@hydrostatic),
//! [`shear_wave`](mod@shear_wave), and the prescribed-wall peristaltic [`pumping`] of the channel and tube;
//! this module holds the constants and helpers they share.
//!
//! Walls are layers of [`crate::ParticleKind::Boundary`] particles (as many as the support needs)
//! moving with the wall velocity.

pub mod hydrostatic;
pub mod plate;
pub mod pumping;
pub mod shear_wave;

pub use hydrostatic::{hydrostatic, hydrostatic_pressure, run_hydrostatic, HydrostaticRun};
pub use plate::{
    couette, couette_velocity, poiseuille, poiseuille_velocity, run_plate_flow, PlateFlow, PlateFlowRun, Profile, STARTUP_TIMES,
};
pub use shear_wave::{run_shear_wave, shear_wave, ShearWaveRun};

/// Gap between the plates, m.
pub const PLATE_GAP: f64 = 1e-3;
/// Kinematic viscosity of the plate flows, m²/s.
pub const PLATE_KINEMATIC_VISCOSITY: f64 = 1e-6;
/// Body force driving Poiseuille flow, m/s².
pub const POISEUILLE_BODY_FORCE: f64 = 2e-4;
/// Upper-plate speed of Couette flow, m/s.
pub const COUETTE_WALL_SPEED: f64 = 2.5e-5;
/// Rest density, kg/m³ (the paper's, [`peristalsis_core::paper::REST_DENSITY`]).
pub const REST_DENSITY: f64 = peristalsis_core::paper::REST_DENSITY;

/// Which viscosity a plate flow uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlateViscosity {
    /// Morris 1997 with μ = ρ₀ν (Wendland C2 kernel, support 3 spacings).
    Physical,
    /// LAMMPS Monaghan viscosity (Lucy kernel, support 2 spacings as in the paper) with
    /// α = 1 and the sound speed chosen so that the label ν = αHc₀/8 equals the target ν.
    LammpsCompatible,
}

/// Relative L2 norm ‖measured − analytic‖/‖analytic‖ of two profiles.
pub(crate) fn relative_l2(measured: &[f64], analytic: &[f64]) -> f64 {
    let num: f64 = measured.iter().zip(analytic).map(|(m, a)| (m - a) * (m - a)).sum();
    let den: f64 = analytic.iter().map(|a| a * a).sum();
    (num / den).sqrt()
}
