//! Small ready-made scenes, shared by the benchmarks, the CLI and the tests.

use crate::kernel::Lucy;
use crate::viscosity::Monaghan;
use crate::{lattice, ParticleKind, Particles, Solver, SphError, Tait};
use peristalsis_core::{Domain, Vector};

/// The paper's lattice pitch dL = 2πR/25 m ([`peristalsis_core::paper::LATTICE_PITCH`]).
pub const PAPER_SPACING: f64 = peristalsis_core::paper::LATTICE_PITCH;

/// A fully periodic cube of liquid on a simple-cubic lattice of the paper's pitch, about
/// `particles` sites (rounded to a whole cube), with the paper's fluid model: Lucy kernel of
/// support 2·dL, Tait with c₀ = 0.5 m/s, LAMMPS Monaghan viscosity α = 1, continuity density,
/// m = ρ₀dL³. Velocities get a deterministic pseudo-random perturbation of ±1 cm/s (a
/// SplitMix64 sequence from `seed`) so that the viscous branch is exercised.
pub fn paper_fluid_box(particles: usize, seed: u64) -> Result<(Particles<3>, Solver<3, Lucy, Monaghan>), SphError> {
    let per_side = (particles as f64).cbrt().round().max(5.0) as usize;
    let dx = PAPER_SPACING;
    let l = per_side as f64 * dx;
    let domain = Domain::<3>::new(Vector::<3>::zeros(), Vector::<3>::repeat(l), [true; 3])?;
    let rho0 = peristalsis_core::paper::REST_DENSITY;
    let mut state = seed;
    let mut next = move || {
        // SplitMix64 (Steele, Lea & Flood 2014): a tiny, dependency-free deterministic stream.
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut p = Particles::<3>::new();
    for x in lattice(domain.lower, domain.upper, dx) {
        let v = Vector::<3>::new(next(), next(), next()) * 0.02;
        p.push(ParticleKind::Fluid, x, v, rho0 * dx * dx * dx, rho0);
    }
    let solver = Solver::new(Lucy::new(2.0 * dx, 3)?, Tait::new(rho0, 0.5)?, Monaghan::default(), domain)?;
    Ok((p, solver))
}
