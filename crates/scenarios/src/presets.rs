//! Shipped scenarios: TOML files in `crates/scenarios/presets/`, compiled in.
//!
//! | preset | scene | what |
//! |---|---|---|
//! | `healthy-low`, `healthy-mid`, `healthy-high` | paper-3d | μ = 7.85e-3, 7.85e-2, 7.85e-1 Pa·s, fixed wave 5 cm/s, 10 s |
//! | `adaptive-low`, `adaptive-mid`, `adaptive-high` | paper-3d | the same with the trained ENS policy (Fig. 4), 10 s |
//! | `fixed-wave-sweep` | paper-3d | base of the Fig. 2 sweep: fixed wave, 5 s |
//! | `inflamed-25`, `inflamed-50`, `inflamed-75` | paper-3d | policy, low viscosity, φ = 25/50/75 % from t = 10 s, 30 s (Fig. 5) |
//! | `training` | paper-3d | a CEM episode: 5 s from rest, sampled actions |
//! | `healthy-*-fast`, `fixed-wave-sweep-fast`, `training-fast` | channel-2d | fast variants |
//! | `training-bolus-fast` | channel-2d | a CEM episode with a bolus of 2ΔL in the lumen (the omniscient baseline's scene) |
//! | `fixed-wave-sweep-lumen` | lumen-3d | sweep base with liquid in the lumen only (docs/model.md §1.1) |
//! | `fixed-wave-sweep-coarse` | coarse-3d | sweep base on the coarse lumen-only tube (12 per ring) |
//! | `*-sealed` (of `healthy-*`, `fixed-wave-sweep`, `-lumen`, `-coarse`, `-fast`, `training`, `training-fast`) | as the base | the same with the sealed wall (`[sealed]`, docs/sealed-wall.md): no leak, rings that reopen, dt ≤ 1e-3 s |
//!
//! Every preset but `healthy-low` extends another (`extends = "…"`, [`crate::scenario`]'s
//! `extends` rules) and writes only what differs from it; [`get`] resolves the chain,
//! [`text`] is the file as written and [`chain`] the names of the chain.
//!
//! Policy presets carry no policy file: the caller supplies one (the trainer during
//! training). The fast fidelity is `channel-2d`: the speed-accuracy study
//! (docs/speed-accuracy.md) found it within tolerance of the paper scene at the low viscosity
//! only, and no cheaper fidelity within tolerance at all three.
//!
//! ```
//! let scenario = peristalsis_scenarios::presets::get("healthy-low").expect("a shipped preset");
//! assert_eq!(scenario.liquid.viscosity, peristalsis_core::paper::VISCOSITIES[0]);
//! ```

use crate::scenario::Scenario;

const PRESETS: &[(&str, &str)] = &[
    ("healthy-low", include_str!("../presets/healthy-low.toml")),
    ("healthy-mid", include_str!("../presets/healthy-mid.toml")),
    ("healthy-high", include_str!("../presets/healthy-high.toml")),
    ("adaptive-low", include_str!("../presets/adaptive-low.toml")),
    ("adaptive-mid", include_str!("../presets/adaptive-mid.toml")),
    ("adaptive-high", include_str!("../presets/adaptive-high.toml")),
    ("fixed-wave-sweep", include_str!("../presets/fixed-wave-sweep.toml")),
    ("inflamed-25", include_str!("../presets/inflamed-25.toml")),
    ("inflamed-50", include_str!("../presets/inflamed-50.toml")),
    ("inflamed-75", include_str!("../presets/inflamed-75.toml")),
    ("training", include_str!("../presets/training.toml")),
    ("healthy-low-fast", include_str!("../presets/healthy-low-fast.toml")),
    ("healthy-mid-fast", include_str!("../presets/healthy-mid-fast.toml")),
    ("healthy-high-fast", include_str!("../presets/healthy-high-fast.toml")),
    ("fixed-wave-sweep-fast", include_str!("../presets/fixed-wave-sweep-fast.toml")),
    ("training-fast", include_str!("../presets/training-fast.toml")),
    ("training-bolus-fast", include_str!("../presets/training-bolus-fast.toml")),
    ("fixed-wave-sweep-lumen", include_str!("../presets/fixed-wave-sweep-lumen.toml")),
    ("fixed-wave-sweep-coarse", include_str!("../presets/fixed-wave-sweep-coarse.toml")),
    ("healthy-low-sealed", include_str!("../presets/healthy-low-sealed.toml")),
    ("healthy-mid-sealed", include_str!("../presets/healthy-mid-sealed.toml")),
    ("healthy-high-sealed", include_str!("../presets/healthy-high-sealed.toml")),
    ("fixed-wave-sweep-sealed", include_str!("../presets/fixed-wave-sweep-sealed.toml")),
    ("fixed-wave-sweep-lumen-sealed", include_str!("../presets/fixed-wave-sweep-lumen-sealed.toml")),
    ("fixed-wave-sweep-coarse-sealed", include_str!("../presets/fixed-wave-sweep-coarse-sealed.toml")),
    ("fixed-wave-sweep-fast-sealed", include_str!("../presets/fixed-wave-sweep-fast-sealed.toml")),
    ("training-sealed", include_str!("../presets/training-sealed.toml")),
    ("training-fast-sealed", include_str!("../presets/training-fast-sealed.toml")),
];

/// Every preset as (name, TOML text), in documentation order.
pub fn all() -> &'static [(&'static str, &'static str)] {
    PRESETS
}

/// The preset names, in documentation order.
pub fn names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|(name, _)| *name)
}

/// The TOML text of a preset.
pub fn text(name: &str) -> Option<&'static str> {
    PRESETS.iter().find(|(n, _)| *n == name).map(|(_, text)| *text)
}

/// A preset, its `extends` chain resolved, parsed and validated (`None` for an unknown name;
/// every shipped preset is tested to resolve and validate; [`Scenario::from_preset`] gives
/// the error).
pub fn get(name: &str) -> Option<Scenario> {
    Scenario::from_preset(name).and_then(Result::ok)
}

/// The preset, its base, the base's base, … (one name for a preset that extends none).
pub fn chain(name: &str) -> Vec<String> {
    crate::scenario::preset_chain(name)
}
