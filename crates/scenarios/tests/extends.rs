//! `extends`: presets that state only what differs from their base, and user files that
//! extend a preset or another file.

use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{Scenario, ScenarioError, SealOptions, TimeStep, WaveSpec};
use std::path::Path;
use toml::{Table, Value};

/// Every `*-sealed` preset is its base with `[sealed]` at its defaults, the `auto` time step
/// and no membrane repulsion: nothing else (name and description aside) differs.
#[test]
fn each_sealed_preset_is_its_base_plus_the_sealed_wall() {
    for name in presets::names().filter(|n| n.ends_with("-sealed")) {
        let base_name = name.trim_end_matches("-sealed");
        assert_eq!(presets::chain(name)[1], base_name, "{name} extends its base");
        let sealed = presets::get(name).unwrap();
        let mut expected = presets::get(base_name).unwrap();
        expected.name = name.to_string();
        expected.description = sealed.description.clone();
        expected.time_step = TimeStep::Auto;
        expected.membrane.repulsion = false;
        expected.sealed = Some(SealOptions::default());
        assert_eq!(sealed, expected, "{name}");
    }
}

/// The leaf keys of a TOML table, as (dotted path, value).
fn leaves(table: &Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (key, value) in table {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match value {
            Value::Table(t) => leaves(t, &path, out),
            v => out.push((path, v.clone())),
        }
    }
}

fn lookup<'a>(table: &'a Table, path: &str) -> Option<&'a Value> {
    let mut parts = path.split('.');
    let mut value = table.get(parts.next()?)?;
    for part in parts {
        value = value.as_table()?.get(part)?;
    }
    Some(value)
}

/// No preset restates a value: each key a preset writes (but its name and description)
/// differs from what its base resolves to, or from the default where it extends none.
/// (Checked on the Scenario written back as TOML, so a default is what the struct holds.)
#[test]
fn presets_state_only_what_differs_from_their_base() {
    let mut extending = 0;
    for (name, text) in presets::all() {
        let raw: Table = toml::from_str(text).unwrap();
        // A file that extends none must state the required keys even where they equal the
        // default.
        let (base, required): (_, &[&str]) = match raw.get("extends").and_then(Value::as_str) {
            Some(base) => {
                extending += 1;
                (presets::get(base).unwrap_or_else(|| panic!("{name} extends {base}, not a preset")), &[])
            }
            None => (Scenario::default(), &["duration", "scene.kind", "liquid.viscosity", "wave.control", "wave.speed"]),
        };
        let Value::Table(base) = Value::try_from(&base).unwrap() else { unreachable!() };
        let mut keys = Vec::new();
        leaves(&raw, "", &mut keys);
        for (path, value) in keys {
            if ["extends", "name", "description"].contains(&path.as_str()) || required.contains(&path.as_str()) {
                continue;
            }
            assert_ne!(lookup(&base, &path), Some(&value), "preset {name} restates {path} = {value}");
        }
    }
    // Every preset but the root of the family (healthy-low) extends another.
    assert_eq!(extending, presets::all().len() - 1);
}

/// A user file extends a preset: keys replace, tables merge key by key, a `[wave]` of
/// another control replaces the base's, and a chain through a partial file (no name, no
/// required key) given as a path relative to the file resolves.
#[test]
fn a_file_extends_a_preset_or_a_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("runs")).unwrap();
    let write = |file: &str, text: &str| std::fs::write(dir.path().join(file), text).unwrap();
    write("short.toml", "extends = \"healthy-low-fast\"\nduration = 2.0\n[liquid]\nsound_speed = 0.01\n");
    write(
        "runs/mine.toml",
        "extends = \"../short.toml\"\nname = \"mine\"\n[wave]\ncontrol = \"ramp\"\nramp_from = 0.0\nramp_to = 0.1\nramp_duration = 1.0\n",
    );
    let mine = Scenario::load(dir.path().join("runs/mine.toml")).unwrap();
    let mut expected = presets::get("healthy-low-fast").unwrap();
    expected.name = "mine".to_string();
    expected.duration = 2.0;
    expected.liquid.sound_speed = Some(0.01);
    expected.wave = WaveSpec::Ramp { ramp_from: 0.0, ramp_to: 0.1, ramp_duration: 1.0 };
    assert_eq!(mine, expected);
    // The same wave table without `control` merges into the base's: a fixed wave has no ramp
    // fields, so the merged table is refused naming the key.
    write("runs/bad.toml", "extends = \"healthy-low\"\n[wave]\nramp_to = 0.1\n");
    let err = Scenario::load(dir.path().join("runs/bad.toml")).unwrap_err().to_string();
    assert!(err.contains("ramp_to") && err.contains("bad.toml"), "{err}");
    // The resolved scenario is validated.
    write("runs/slow.toml", "extends = \"healthy-low\"\n[liquid]\nviscosity = -1.0\n");
    assert_eq!(Scenario::load(dir.path().join("runs/slow.toml")).unwrap_err().field(), Some("liquid.viscosity"));
}

fn extends_error(file: &Path) -> (String, Vec<String>, String) {
    match Scenario::load(file).unwrap_err() {
        ScenarioError::Extends { origin, chain, problem, .. } => (origin, chain, problem),
        other => panic!("{other}"),
    }
}

/// A cycle, an unknown preset, a missing file and a value that is not a string are refused,
/// naming the file with the `extends`, the field and the chain.
#[test]
fn a_bad_extends_names_the_file_the_field_and_the_chain() {
    let dir = tempfile::tempdir().unwrap();
    let path = |file: &str| dir.path().join(file);
    let write = |file: &str, text: &str| std::fs::write(path(file), text).unwrap();
    write("a.toml", "extends = \"b.toml\"\nname = \"a\"\n");
    write("b.toml", "extends = \"c.toml\"\n");
    write("c.toml", "extends = \"a.toml\"\n");
    let err = Scenario::load(path("a.toml")).unwrap_err();
    assert_eq!(err.field(), Some("extends"));
    let message = err.to_string();
    assert!(message.contains("c.toml: extends = \"a.toml\"") && message.contains("cycle"), "{message}");
    let (origin, chain, _) = extends_error(&path("a.toml"));
    assert!(origin.ends_with("c.toml"), "{origin}");
    let files: Vec<&str> = chain.iter().map(|f| &f[f.len() - 6..]).collect();
    assert_eq!(files, ["a.toml", "b.toml", "c.toml", "a.toml"]);

    write("unknown.toml", "extends = \"healthy-lo\"\n");
    let (origin, chain, problem) = extends_error(&path("unknown.toml"));
    assert!(origin.ends_with("unknown.toml") && chain.len() == 1 && problem.contains("no preset"), "{origin} {chain:?} {problem}");
    write("missing.toml", "extends = \"b.toml\"\n");
    write("b.toml", "extends = \"gone.toml\"\n");
    let (origin, chain, problem) = extends_error(&path("missing.toml"));
    assert!(origin.ends_with("b.toml") && chain.len() == 2 && problem.contains("gone.toml"), "{origin} {chain:?} {problem}");
    write("number.toml", "extends = 3\n");
    let (_, _, problem) = extends_error(&path("number.toml"));
    assert!(problem.contains("must be a string"), "{problem}");
    // Text that is not a file extends a preset too; unknown keys stay errors after the merge.
    let err = Scenario::from_toml_str("extends = \"healthy-low\"\n[liquid]\nviscosityy = 1.0\n").unwrap_err();
    assert!(err.to_string().contains("viscosityy"), "{err}");
}
