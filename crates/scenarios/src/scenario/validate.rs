//! [`Scenario::validate`]: every field against its range, one section at a time.

use super::error::{check, invalid};
use super::{Scenario, ScenarioError, TimeStep, WaveSpec};
use peristalsis_coupling::CouplingError;

const NAME_RANGE: &str = "1–100 characters from A–Z a–z 0–9 - _ .";
const SPEED_RANGE: &str = "[−1, 1] m/s";
const MAX_TIME: f64 = 1e6;
const MAX_COUNT: u64 = 1_000_000_000;

/// Most physics steps of a run, settling included: a run ends in bounded time (the bound
/// against the measured cost of a paper-scene step and the longest preset: docs/decisions.md,
/// "Bounded runs: steps, particles, rows and snapshots").
pub const MAX_STEPS: f64 = 1e7;
/// Most particles a scene may hold ([`Scenario::particle_bound`]): bounded memory and step
/// time (scaled from the paper scene's measured memory and speed in docs/decisions.md,
/// "Bounded runs: steps, particles, rows and snapshots").
pub const MAX_PARTICLES: usize = 1_000_000;
/// Most time-series rows a run writes: the run keeps every row in memory for its summary and
/// plots (1e6 rows of 18 values are ~150 MB).
pub const MAX_ROWS: f64 = 1e6;
/// Most particle snapshots a run writes: one file each.
pub const MAX_SNAPSHOTS: f64 = 1e4;
/// Most particles per ring of a 3D tube scene: the tube must fit its box. The box across the
/// tube is `BATH_PITCHES` = 11 lattice pitches a side (docs/model.md §1.1) and the pitch is
/// the ring's circumference over its particles, dL = 2πR/N, so the box side is 11·2πR/N and
/// it holds the tube's diameter 2R only while 11·2πR/N > 2R, i.e. N < 11π = 34.56: N ≤ 34.
/// (The 2D channel has no such box: its bound is the general 200.)
pub const MAX_TUBE_PARTICLES_PER_RING: usize = 34;
/// Most particles per ring of any scene (the 2D channel's columns).
pub const MAX_PARTICLES_PER_RING: usize = 200;

impl Scenario {
    /// Checks every field; the error names the field (dotted path), its unit and the valid
    /// range. The time step against the stability limits is checked by [`Scenario::build`].
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let name_ok = !self.name.is_empty()
            && self.name.chars().count() <= 100
            && self.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
        if !name_ok {
            return Err(invalid("name", format!("{:?}", self.name), "", NAME_RANGE));
        }
        if self.seed > i64::MAX as u64 {
            return Err(invalid("seed", self.seed, "", "[0, 9223372036854775807] (a TOML integer)"));
        }
        check("duration", self.duration, "s", "(0, 1e6] s", |v| v > 0.0 && v <= MAX_TIME)?;
        check("settle", self.settle, "s", "[0, 1e6] s", |v| (0.0..=MAX_TIME).contains(&v))?;
        if let TimeStep::Fixed(dt) = self.time_step {
            check("time_step", dt, "s", "\"auto\" or (0, the binding stability limit] s", |v| v > 0.0)?;
        }

        if let Some(n) = self.scene.particles_per_ring {
            let (max, range) = if self.scene.kind.dimension() == 3 {
                (MAX_TUBE_PARTICLES_PER_RING, "[8, 34] in 3D (the tube's diameter 2R within its box of 11 pitches 2πR/N: N < 11π)")
            } else {
                (MAX_PARTICLES_PER_RING, "[8, 200]")
            };
            if !(8..=max).contains(&n) {
                return Err(invalid("scene.particles_per_ring", n, "", range));
            }
        }
        let rings = self.ring_count();
        let min_rings = 4.max(2 * self.actuator.section_rings);
        if !(min_rings..=100_000).contains(&rings) {
            let range = format!("[{min_rings}, 100000] (≥ 4 and ≥ 2·actuator.section_rings)");
            return Err(invalid("scene.rings", rings, "", &range));
        }
        self.check_particles(min_rings)?;

        if let Some(b) = self.scene.bolus_length {
            let range = format!("(0, L = {:.6}] m", self.tube_length());
            check("scene.bolus_length", b, "m", &range, |v| v > 0.0 && v <= self.tube_length() * (1.0 + 1e-9))?;
        }

        check("liquid.viscosity", self.liquid.viscosity, "Pa·s", "(0, 100] Pa·s", |v| v > 0.0 && v <= 100.0)?;
        if let Some(c0) = self.liquid.sound_speed {
            check("liquid.sound_speed", c0, "m/s", "(0, 1000] m/s", |v| v > 0.0 && v <= 1000.0)?;
        }
        let kernels = self.liquid.model.kernels();
        if !kernels.contains(&self.liquid.kernel) {
            let names: Vec<&str> = kernels.iter().map(|k| k.name()).collect();
            let range = format!("{} (with liquid.model = {})", names.join(", "), self.liquid.model.name());
            return Err(invalid("liquid.kernel", self.liquid.kernel, "", &range));
        }

        check("membrane.stiffness", self.membrane.stiffness, "N/m", "(0, 1000] N/m", |v| v > 0.0 && v <= 1000.0)?;
        check("membrane.anchor_stiffness", self.membrane.anchor_stiffness, "N/m", "[0, 1000] N/m", |v| (0.0..=1000.0).contains(&v))?;

        let sr = self.actuator.section_rings;
        if sr == 0 || 2 * sr > rings {
            return Err(invalid("actuator.section_rings", sr, "", &format!("[1, {}] (rings/2)", rings / 2)));
        }
        check("actuator.force", self.actuator.force, "N", "[0, 1] N", |v| (0.0..=1.0).contains(&v))?;
        if let Some(sealed) = &self.sealed {
            sealed.validate().map_err(sealed_error)?;
        }

        self.validate_wave()?;
        self.validate_inflammation()?;

        if !(1..=MAX_COUNT).contains(&self.outputs.every) {
            return Err(invalid("outputs.every", self.outputs.every, "steps", "[1, 1e9] steps"));
        }
        if self.outputs.snapshots > MAX_COUNT {
            return Err(invalid("outputs.snapshots", self.outputs.snapshots, "steps", "[0, 1e9] steps (0 = none)"));
        }
        if let Some(window) = self.outputs.plateau {
            let duration = self.duration;
            check("outputs.plateau", window, "s", &format!("(0, duration = {duration}] s"), |v| v > 0.0 && v <= duration)?;
        }
        if let TimeStep::Fixed(dt) = self.time_step {
            self.check_run_length(dt)?;
        }
        Ok(())
    }

    /// The `[wave]` table's fields (part of [`Scenario::validate`]).
    fn validate_wave(&self) -> Result<(), ScenarioError> {
        match &self.wave {
            WaveSpec::Fixed { speed } => check("wave.speed", *speed, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?,
            WaveSpec::Ramp { ramp_from, ramp_to, ramp_duration } => {
                check("wave.ramp_from", *ramp_from, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?;
                check("wave.ramp_to", *ramp_to, "m/s", SPEED_RANGE, |v| v.abs() <= 1.0)?;
                check("wave.ramp_duration", *ramp_duration, "s", "(0, 1e6] s", |v| v > 0.0 && v <= MAX_TIME)?;
            }
            WaveSpec::Policy { policy, decision_interval, delta_v, speed_min, speed_max, greedy: _, initial_speed } => {
                if let Some(p) = policy {
                    if p.as_os_str().is_empty() {
                        return Err(invalid("wave.policy", "\"\"", "", "a non-empty path (or omit the key: supplied by the caller)"));
                    }
                }
                let range = format!("(0, duration = {}] s", self.duration);
                check("wave.decision_interval", *decision_interval, "s", &range, |v| v > 0.0 && v <= self.duration)?;
                check("wave.delta_v", *delta_v, "m/s", "(0, 1] m/s", |v| v > 0.0 && v <= 1.0)?;
                check("wave.speed_max", *speed_max, "m/s", "(0, 1] m/s", |v| v > 0.0 && v <= 1.0)?;
                let range = format!("[0, speed_max = {speed_max}) m/s");
                check("wave.speed_min", *speed_min, "m/s", &range, |v| v >= 0.0 && v < *speed_max)?;
                if let Some(v0) = initial_speed {
                    let range = format!("[speed_min = {speed_min}, speed_max = {speed_max}] m/s");
                    check("wave.initial_speed", *v0, "m/s", &range, |v| v >= *speed_min && v <= *speed_max)?;
                }
            }
        }
        Ok(())
    }

    /// The `[inflammation]` table's fields (part of [`Scenario::validate`]).
    fn validate_inflammation(&self) -> Result<(), ScenarioError> {
        if let Some(inf) = &self.inflammation {
            check("inflammation.degree", inf.degree, "%", "[0, 100) %", |v| (0.0..100.0).contains(&v))?;
            if let Some([a, b]) = inf.region {
                let length = self.tube_length();
                let range = format!("0 ≤ x_start < x_end ≤ L = {length:.6} m");
                let ok = a.is_finite() && b.is_finite() && 0.0 <= a && a < b && b <= length * (1.0 + 1e-9);
                if !ok {
                    return Err(invalid("inflammation.region", format!("[{a}, {b}]"), "m", &range));
                }
            }
            check("inflammation.onset", inf.onset, "s", "[0, 1e6] s", |v| (0.0..=MAX_TIME).contains(&v))?;
        }
        Ok(())
    }

    /// At most [`MAX_PARTICLES`]: an error naming `scene.rings` (with the default rings,
    /// 4·particles_per_ring ≤ 800, no scene reaches the bound, so only an explicit `rings` can).
    fn check_particles(&self, min_rings: usize) -> Result<(), ScenarioError> {
        let (rings, particles) = (self.ring_count(), self.particle_bound());
        if particles <= MAX_PARTICLES {
            return Ok(());
        }
        let per_ring = particles / rings;
        let range = format!(
            "[{min_rings}, {}] at {} particles per ring (at most {MAX_PARTICLES} particles, {per_ring} a ring)",
            MAX_PARTICLES / per_ring,
            self.particles_per_ring()
        );
        Err(invalid("scene.rings", rings, "", &range))
    }

    /// Particles the built world holds at most: the membrane's plus one liquid particle per
    /// site of the scene's dL lattice (3D: `bath_pitches`² sites a ring, the bath's box, which
    /// bounds the lumen's too; 2D: two wall particles and ⌊2R/dL⌋ = ⌊particles_per_ring/π⌋
    /// liquid rows a column).
    pub fn particle_bound(&self) -> usize {
        let (rings, per_ring) = (self.ring_count(), self.particles_per_ring());
        if self.scene.kind.dimension() == 2 {
            rings * (2 + (per_ring as f64 / std::f64::consts::PI).floor() as usize)
        } else {
            let across = self.scene_parameters().bath_pitches;
            rings * (per_ring + across * across)
        }
    }

    /// Checks that a run at time step `time_step` (s) ends in bounded time and output: at most
    /// [`MAX_STEPS`] steps (settling included), [`MAX_ROWS`] time-series rows and
    /// [`MAX_SNAPSHOTS`] snapshots. A fixed step too small is an error naming `time_step`; at
    /// the `auto` step, naming `duration`. [`Scenario::validate`] checks a fixed step,
    /// [`Scenario::build`] the step it sets.
    pub fn check_run_length(&self, time_step: f64) -> Result<(), ScenarioError> {
        let total = self.settle + self.duration;
        if total / time_step > MAX_STEPS {
            return Err(match self.time_step {
                TimeStep::Fixed(dt) => {
                    let range =
                        format!("[(settle + duration)/{MAX_STEPS:e} steps = {:.4e}, the binding stability limit] s", total / MAX_STEPS);
                    invalid("time_step", dt, "s", &range)
                }
                TimeStep::Auto => {
                    let range = format!(
                        "(0, {:.4e}] s ({MAX_STEPS:e} steps of the auto time step {time_step:.4e} s, less settle)",
                        MAX_STEPS * time_step - self.settle
                    );
                    invalid("duration", self.duration, "s", &range)
                }
            });
        }
        let steps = (self.duration / time_step).ceil();
        let every = self.outputs.every as f64;
        if steps / every > MAX_ROWS {
            let range = format!("[{}, 1e9] steps (at most {MAX_ROWS:e} rows over {steps} steps)", (steps / MAX_ROWS).ceil());
            return Err(invalid("outputs.every", self.outputs.every, "steps", &range));
        }
        let snapshots = self.outputs.snapshots as f64;
        if snapshots > 0.0 && steps / snapshots > MAX_SNAPSHOTS {
            let range = format!(
                "0 (none) or [{}, 1e9] steps (at most {MAX_SNAPSHOTS:e} snapshots over {steps} steps)",
                (steps / MAX_SNAPSHOTS).ceil()
            );
            return Err(invalid("outputs.snapshots", self.outputs.snapshots, "steps", &range));
        }
        Ok(())
    }
}

/// A `[sealed]` table's error as the scenario's: the coupling names its fields `seal.*`, the
/// scenario file `sealed.*`.
fn sealed_error(e: CouplingError) -> ScenarioError {
    match e {
        CouplingError::Invalid { field, value, limit } => {
            let name = field.strip_prefix("seal.").unwrap_or(field);
            let range = match limit.strip_prefix("must lie in ") {
                Some(interval) => interval.to_string(),
                None => limit.replacen("must be positive", "(0, ∞)", 1),
            };
            invalid(&format!("sealed.{name}"), value, "", &range)
        }
        other => ScenarioError::Build(other),
    }
}
