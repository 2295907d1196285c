//! Deterministic seed derivation.
//!
//! Every random stream of a run is seeded from the run seed and the counters that locate
//! it, never from a shared generator, so a stream does not depend on which thread ran what
//! first, nor on how many streams were drawn before it, and a resumed run re-derives the
//! same streams from its checkpointed counters:
//!
//! ```text
//! splitmix64(x) = mix(x + 0x9E3779B97F4A7C15)
//! mix(z)        = z₃ ^ (z₃ >> 31),  z₃ = (z₂ ^ (z₂ >> 27))·0x94D049BB133111EB,
//!                                   z₂ = (z ^ (z >> 30))·0xBF58476D1CE4E5B9   (wrapping)
//! derive_seed([p₀, p₁, …]) = hₙ,  h₀ = 0x6A09E667F3BCC909,  hₖ₊₁ = splitmix64(hₖ ^ pₖ)
//! ```
//!
//! SplitMix64 (Steele, Lea & Flood 2014) is a bijection with full avalanche, so distinct
//! `(stream, run seed, iteration, episode)` tuples give unrelated seeds. The seeds feed
//! `rand`'s `StdRng` (ChaCha12 in rand 0.9), reproducible on every platform.

/// One step of SplitMix64: a bijective 64-bit mixer.
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Folds a sequence of values into one seed by chained SplitMix64 (see the module docs).
pub fn derive_seed(parts: &[u64]) -> u64 {
    parts.iter().fold(0x6A09_E667_F3BC_C909, |h, &p| splitmix64(h ^ p))
}

/// The random streams of a run; the discriminant is the first value hashed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// The iteration's context (e.g. its viscosity): `(run seed, iteration)`.
    Context = 1,
    /// The seed passed to `Environment::reset`: `(run seed, iteration, episode)`.
    EnvironmentReset = 2,
    /// Action sampling within an episode: `(run seed, iteration, episode)`.
    Actions = 3,
    /// Minibatch shuffling of the elite fit: `(run seed, iteration)`.
    Fit = 4,
    /// Evaluation episodes' reset seeds: `(evaluation seed, episode)`.
    EvaluationReset = 5,
    /// Evaluation episodes' action sampling: `(evaluation seed, episode)`.
    EvaluationActions = 6,
}

/// The seed of `stream` at the given counters: `derive_seed([stream, seed, counters…])`.
pub fn stream_seed(stream: Stream, seed: u64, counters: &[u64]) -> u64 {
    let mut parts = Vec::with_capacity(2 + counters.len());
    parts.push(stream as u64);
    parts.push(seed);
    parts.extend_from_slice(counters);
    derive_seed(&parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values of SplitMix64 from seed 0 (Vigna's `splitmix64.c`: the generator
    /// state advances by the golden gamma, `next() = mix(state += gamma)`).
    #[test]
    fn splitmix64_matches_reference_sequence() {
        let gamma = 0x9E37_79B9_7F4A_7C15u64;
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(gamma), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(splitmix64(gamma.wrapping_mul(2)), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn streams_differ() {
        let a = stream_seed(Stream::EnvironmentReset, 1, &[0, 0]);
        let b = stream_seed(Stream::Actions, 1, &[0, 0]);
        let c = stream_seed(Stream::EnvironmentReset, 1, &[0, 1]);
        let d = stream_seed(Stream::EnvironmentReset, 1, &[1, 0]);
        assert!(a != b && a != c && a != d && c != d);
    }
}
