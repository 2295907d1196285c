//! [`Scenario::validate`]: every field against its range, one section at a time.

use super::error::{check, invalid};
use super::{Scenario, ScenarioError, TimeStep, WaveSpec};

const NAME_RANGE: &str = "1–100 characters from A–Z a–z 0–9 - _ .";
const SPEED_RANGE: &str = "[−1, 1] m/s";
const MAX_TIME: f64 = 1e6;
const MAX_COUNT: u64 = 1_000_000_000;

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
            if !(8..=200).contains(&n) {
                return Err(invalid("scene.particles_per_ring", n, "", "[8, 200]"));
            }
        }
        let rings = self.ring_count();
        let min_rings = 4.max(2 * self.actuator.section_rings);
        if !(min_rings..=100_000).contains(&rings) {
            let range = format!("[{min_rings}, 100000] (≥ 4 and ≥ 2·actuator.section_rings)");
            return Err(invalid("scene.rings", rings, "", &range));
        }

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
            sealed.validate()?;
        }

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
        Ok(())
    }
}
