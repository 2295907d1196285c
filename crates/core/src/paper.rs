//! The paper's numbers, each named once with its source.
//!
//! Source: the paper's Table 1 and text (docs/model.md §1–§5 restate them in our words); where
//! the paper leaves a number open, the decision is in docs/decisions.md and cited here. Every
//! crate that needs one of these values uses the constant, never a typed literal, so that a
//! reader can follow a number from the paper to the code with one search.

use std::f64::consts::PI;

/// Tube radius R, m (Table 1: 0.025 m; docs/model.md §1).
pub const RADIUS: f64 = 0.025;
/// Membrane particles per ring (docs/model.md §1: 2500 particles = 100 rings × 25).
pub const PARTICLES_PER_RING: usize = 25;
/// Rings along the periodic tube (docs/model.md §1).
pub const RINGS: usize = 100;
/// Lattice pitch dL = 2πR/25 = 6.2832e-3 m, the membrane spacing and the liquid lattice
/// pitch (docs/model.md §1; Table 1 rounds the spring rest length to 6e-3 m).
pub const LATTICE_PITCH: f64 = 2.0 * PI * RADIUS / PARTICLES_PER_RING as f64;
/// Rest density ρ₀ of the chyme, kg/m³ (Table 1).
pub const REST_DENSITY: f64 = 1000.0;
/// Mass of every particle, kg (Table 1: 2.5e-4 kg ≈ ρ₀·dL³; our scenes derive the mass from the
/// pitch, docs/model.md §1.1).
pub const PARTICLE_MASS: f64 = 2.5e-4;
/// SPH support radius h = 2·dL, m (Table 1: 1.2e-2 m; LAMMPS's cutoff, docs/model.md §2.1).
pub const SUPPORT_RADIUS: f64 = 2.0 * LATTICE_PITCH;
/// α of the LAMMPS `sph/taitwater` artificial viscosity (docs/model.md §2.1).
pub const LAMMPS_ALPHA: f64 = 1.0;
/// The paper's three sound speeds c₀, m/s: its viscosity knob (docs/model.md §2.2).
pub const SOUND_SPEEDS: [f64; 3] = [0.005, 0.05, 0.5];
/// The paper's three viscosities μ = ρ₀αhc₀/8, Pa·s: low, intermediate, high (docs/model.md §2.2).
pub const VISCOSITIES: [f64; 3] = [7.85e-3, 7.85e-2, 7.85e-1];
/// Training draws the viscosity log-uniformly from this range, Pa·s (docs/model.md §5: the paper
/// says only "random"; the range brackets [`VISCOSITIES`], docs/decisions.md).
pub const TRAINING_VISCOSITY_RANGE: (f64, f64) = (7.8e-3, 7.8e-1);
/// Hookean spring constant k, N/m, F = k(r − r₀) (Table 1; docs/model.md §1.2).
pub const SPRING_CONSTANT: f64 = 0.5;
/// Energy scale A of the soft cosine contact U = A[1 + cos(πr/r_c)], J (Table 1; docs/model.md §1).
pub const CONTACT_ENERGY: f64 = 2e-6;
/// Cut-off r_c of the soft cosine contact, m (Table 1; docs/model.md §1).
pub const CONTACT_CUTOFF: f64 = 6e-3;
/// Time step, s (Table 1).
pub const TIME_STEP: f64 = 2e-3;
/// Contraction force f on each particle of the propulsive section, N, radially inward
/// (Table 1; docs/model.md §3).
pub const CONTRACTION_FORCE: f64 = 1e-3;
/// Rings in the propulsive section ΔL (10 rings = 0.063 m; docs/model.md §3).
pub const SECTION_RINGS: usize = 10;
/// Change of the wave speed per network decision Δv, m/s (0.1 cm/s; docs/model.md §4).
pub const WAVE_SPEED_STEP: f64 = 1e-3;
/// The wave speed is clamped to [0, this], m/s (docs/model.md §4).
pub const MAX_WAVE_SPEED: f64 = 0.1;
/// Seconds between two network decisions (0.1 s = 50 steps; docs/model.md §4).
pub const DECISION_INTERVAL: f64 = 0.1;
/// Episode length in training, s (docs/model.md §5).
pub const EPISODE_DURATION: f64 = 5.0;
/// Episodes per cross-entropy iteration M (docs/model.md §5).
pub const EPISODES_PER_ITERATION: usize = 10;
/// Elite percentile of the cross-entropy method (keep rewards ≥ the 70th; docs/model.md §5).
pub const ELITE_PERCENTILE: f64 = 70.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derived_numbers_match_the_paper_table() {
        // Table 1 prints these rounded to two significant figures.
        assert!((LATTICE_PITCH - 6.2832e-3).abs() < 1e-7);
        assert!((SUPPORT_RADIUS - 1.2566e-2).abs() < 1e-6);
        // μ = ρ₀ α h c₀ / 8 reproduces the labels to the paper's three digits.
        for (c0, mu) in SOUND_SPEEDS.iter().zip(VISCOSITIES) {
            let label = REST_DENSITY * LAMMPS_ALPHA * SUPPORT_RADIUS * c0 / 8.0;
            assert!((label - mu).abs() / mu < 1e-3, "{label} vs {mu}");
        }
    }
}
