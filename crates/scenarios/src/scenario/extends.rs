//! `extends`: a scenario file that names a base and states only what differs from it.
//!
//! `extends = "healthy-low"` names a preset; a value ending in `.toml` names a file, relative
//! to the directory of the file that names it (relative to the working directory for text
//! that is not a file; a preset extends presets only). The base is resolved first (chains are
//! allowed), then the file's keys are merged over it: a key present in the file replaces the
//! base's, tables merge key by key, except a table that names another `control` than the
//! base's (the `[wave]` table, whose fields are the control's), which replaces the base's
//! whole. Only the resolved scenario is parsed and validated, so a base file may be partial.

use super::{Scenario, ScenarioError};
use crate::presets;
use std::fmt;
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// The key that names the base.
const EXTENDS: &str = "extends";
/// The key whose value decides whether a table merges with the base's or replaces it.
const TAG: &str = "control";

/// Where a scenario's text comes from: names it in errors and anchors a base given as a path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Origin {
    /// A shipped preset, by name.
    Preset(String),
    /// A file (bases given as paths are relative to its directory).
    File(PathBuf),
    /// Text that is not a file (bases given as paths are relative to the working directory).
    Text,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Preset(name) => write!(f, "preset `{name}`"),
            Origin::File(path) => write!(f, "{}", path.display()),
            Origin::Text => f.write_str("scenario text"),
        }
    }
}

/// Parses `text` from `origin`, resolves its `extends` chain and validates the result.
pub(super) fn resolve(text: &str, origin: &Origin) -> Result<Scenario, ScenarioError> {
    let table: Table = toml::from_str(text)?;
    let scenario: Scenario = if table.contains_key(EXTENDS) {
        let first = match origin {
            Origin::File(path) => Origin::File(canonical(path)),
            other => other.clone(),
        };
        let mut chain = vec![first];
        Value::Table(resolve_table(table, origin, &mut chain)?).try_into()?
    } else {
        // Straight from the text: the toml crate's errors then carry line and column.
        toml::from_str(text)?
    };
    scenario.validate()?;
    Ok(scenario)
}

/// The table of `origin` with its base merged under it; `chain` holds the origins from the
/// first file to `origin`.
fn resolve_table(mut table: Table, origin: &Origin, chain: &mut Vec<Origin>) -> Result<Table, ScenarioError> {
    let Some(extends) = table.remove(EXTENDS) else {
        return Ok(table);
    };
    let fail = |base: String, chain: &[Origin], problem: String| ScenarioError::Extends {
        origin: origin.to_string(),
        base,
        chain: chain.iter().map(Origin::to_string).collect(),
        problem,
    };
    let Value::String(base) = extends else {
        return Err(fail(extends.to_string(), chain, "must be a string: a preset name or a path ending in .toml".to_string()));
    };
    let (base_origin, base_text) = match base_source(&base, origin) {
        Ok(found) => found,
        Err(problem) => return Err(fail(base, chain, problem)),
    };
    if chain.contains(&base_origin) {
        chain.push(base_origin);
        return Err(fail(base, chain, "a cycle: the base extends, directly or not, the file itself".to_string()));
    }
    let base_table: Table = toml::from_str(&base_text).map_err(|e| in_origin(&base_origin, e.into()))?;
    chain.push(base_origin.clone());
    let mut merged = resolve_table(base_table, &base_origin, chain)?;
    merge(&mut merged, table);
    Ok(merged)
}

/// The base's origin and text, or why there is none.
fn base_source(base: &str, origin: &Origin) -> Result<(Origin, String), String> {
    if !base.ends_with(".toml") {
        return match presets::text(base) {
            Some(text) => Ok((Origin::Preset(base.to_string()), text.to_string())),
            None => Err("no preset of that name (`peristalsis presets` lists them; a file path ends in .toml)".to_string()),
        };
    }
    let directory = match origin {
        Origin::Preset(_) => return Err("a preset extends presets only".to_string()),
        Origin::File(path) => path.parent().unwrap_or(Path::new("")).to_path_buf(),
        Origin::Text => PathBuf::new(),
    };
    let path = directory.join(base);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    Ok((Origin::File(canonical(&path)), text))
}

/// The canonical path, so that two spellings of one file are one link of the chain.
fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// An error of a base, naming the base.
fn in_origin(origin: &Origin, error: ScenarioError) -> ScenarioError {
    match origin {
        Origin::File(file) => ScenarioError::File { file: file.clone(), source: Box::new(error) },
        Origin::Preset(name) => ScenarioError::File { file: PathBuf::from(format!("preset {name}")), source: Box::new(error) },
        Origin::Text => error,
    }
}

/// Merges `child` over `base`: a key of `child` replaces `base`'s, tables merge key by key
/// unless `child`'s names another `control` than `base`'s.
fn merge(base: &mut Table, child: Table) {
    for (key, value) in child {
        match (base.get_mut(&key), value) {
            (Some(Value::Table(base_table)), Value::Table(child_table)) if same_tag(base_table, &child_table) => {
                merge(base_table, child_table);
            }
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// Whether `child` keeps `base`'s `control` (or names none).
fn same_tag(base: &Table, child: &Table) -> bool {
    child.get(TAG).is_none_or(|tag| base.get(TAG) == Some(tag))
}

/// The names of a preset's chain: the preset, its base, the base's base, …; stops at an
/// unknown name or a cycle (which [`Scenario::from_preset`] refuses).
pub(crate) fn preset_chain(name: &str) -> Vec<String> {
    let mut chain = vec![name.to_string()];
    while let Some(text) = presets::text(chain.last().map(String::as_str).unwrap_or_default()) {
        let base = toml::from_str::<Table>(text).ok().and_then(|t| t.get(EXTENDS).and_then(Value::as_str).map(str::to_string));
        match base {
            Some(base) if !chain.contains(&base) => chain.push(base),
            _ => break,
        }
    }
    chain
}
