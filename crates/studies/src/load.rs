//! Scenarios named on a command line or in a config: a file path or a preset name.

use anyhow::{bail, Result};
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::Scenario;
use std::path::Path;

/// Loads a scenario from a file path or a preset name. A file's errors name the file
/// already ([`Scenario::load`]), so no context is added to them.
pub fn load_scenario(spec: &str) -> Result<Scenario> {
    let path = Path::new(spec);
    if path.exists() {
        return Ok(Scenario::load(path)?);
    }
    if let Some(s) = presets::get(spec) {
        return Ok(s);
    }
    let names: Vec<&str> = presets::names().collect();
    bail!("`{spec}` is neither a scenario file nor a preset; presets: {}", names.join(", "))
}
