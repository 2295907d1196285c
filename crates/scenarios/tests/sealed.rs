//! The `[sealed]` scenario table and the `*-sealed` presets (docs/sealed-wall.md): the world
//! a sealed scenario builds, the `crossings` column and total, and the table's errors.

use peristalsis_scenarios::execute::{execute, read_timeseries, ExecuteOptions};
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{Scenario, SealOptions};

/// A shipped preset with its settling shortened to `settle` s (for short test runs).
fn preset_settling(name: &str, settle: f64) -> Scenario {
    Scenario { settle, ..presets::get(name).expect("a shipped preset") }
}

/// The paper scene sealed: `seal` removes the 2,400 bath sites within r0 = dL/2 of the
/// surface (docs/sealed-wall.md §4: 12,100 → 9,700 liquid, plus 2,500 membrane particles),
/// and the `auto` step is the wall's own 1e-3 s (below 0.9 × the wall-force limit 2.08e-3 s).
#[test]
fn the_sealed_paper_preset_builds_the_sealed_world() {
    let scenario = presets::get("healthy-low-sealed").expect("a shipped preset");
    assert_eq!(scenario.sealed, Some(SealOptions::default()));
    let sim = scenario.build().unwrap();
    assert_eq!(sim.particle_count(), 9_700 + 2_500);
    assert_eq!(sim.time_step(), 1e-3);
    let paper = presets::get("healthy-low").unwrap().build().unwrap();
    assert_eq!(paper.particle_count(), 12_100 + 2_500);
}

/// A sealed channel run counts crossings (its guard would stop on the first: the total of a
/// finished run is 0 and every row reads 0); the paper's wall without
/// `outputs.count_crossings` does not measure them (`nan`, and no total).
#[test]
fn crossings_are_a_column_and_a_total() {
    let dir = tempfile::tempdir().unwrap();
    let options = ExecuteOptions { duration: Some(0.2), ..ExecuteOptions::default() };
    let mut sealed = preset_settling("fixed-wave-sweep-fast-sealed", 0.05);
    sealed.wave = peristalsis_scenarios::scenario::WaveSpec::Fixed { speed: 0.1 };
    let summary = execute(&sealed, &dir.path().join("sealed"), &options).unwrap();
    assert!(summary.error.is_none(), "{:?}", summary.error);
    assert_eq!(summary.crossings_total, Some(0));
    let (header, rows) = read_timeseries(&dir.path().join("sealed")).unwrap();
    let c = header.iter().position(|h| h == "crossings").expect("a crossings column");
    assert!(rows.iter().all(|r| r[c] == 0.0));

    let mut paper = preset_settling("fixed-wave-sweep-fast", 0.05);
    let summary = execute(&paper, &dir.path().join("paper"), &options).unwrap();
    assert_eq!(summary.crossings_total, None);
    let (_, rows) = read_timeseries(&dir.path().join("paper")).unwrap();
    assert!(rows.iter().all(|r| r[c].is_nan()));

    paper.outputs.count_crossings = true;
    let summary = execute(&paper, &dir.path().join("counted"), &options).unwrap();
    let total = summary.crossings_total.expect("counted");
    let (_, rows) = read_timeseries(&dir.path().join("counted")).unwrap();
    assert_eq!(rows.last().unwrap()[c], total as f64);
}

/// `summary.json` records the occlusion depth the sealed tube was built with (the statics
/// rule resolves `[sealed] occlusion_fraction = None` at build time). On the coarse tube the
/// rule keeps the lattice rule r_min/R + r0/R = 1/4 + π/12 (dL/2 over R = π/12 at 12 per
/// ring; exact to round-off); the channel (no bounded occlusion) and the paper's actuator
/// leave it out.
#[test]
fn the_summary_records_the_occlusion_depth() {
    let dir = tempfile::tempdir().unwrap();
    let options = ExecuteOptions { duration: Some(0.05), ..ExecuteOptions::default() };
    let coarse = preset_settling("fixed-wave-sweep-coarse-sealed", 0.0);
    let summary = execute(&coarse, &dir.path().join("coarse"), &options).unwrap();
    let f = summary.occlusion_fraction.expect("a sealed tube's depth");
    assert!((f - (0.25 + std::f64::consts::PI / 12.0)).abs() < 1e-12, "{f}");
    // The file's top-level key (the scenario's own `[sealed]` table holds `null` for it).
    let top_level = |run: &str| -> Option<f64> {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(run).join("summary.json")).unwrap()).unwrap();
        json.get("occlusion_fraction").map(|v| v.as_f64().expect("a number"))
    };
    assert_eq!(top_level("coarse"), Some(f));
    let channel = preset_settling("fixed-wave-sweep-fast-sealed", 0.0);
    assert_eq!(execute(&channel, &dir.path().join("channel"), &options).unwrap().occlusion_fraction, None);
    assert_eq!(top_level("channel"), None);
    let paper = preset_settling("fixed-wave-sweep-fast", 0.0);
    assert_eq!(execute(&paper, &dir.path().join("paper"), &options).unwrap().occlusion_fraction, None);
    assert_eq!(top_level("paper"), None);
}

/// A bad `[sealed]` field is refused naming it; an unknown one too (deny_unknown_fields).
#[test]
fn sealed_table_errors_name_the_field() {
    let text = presets::text("fixed-wave-sweep-fast-sealed").unwrap();
    let bad = format!("{text}time_step = -1.0\n");
    let err = Scenario::from_toml_str(&bad).unwrap_err().to_string();
    assert!(err.contains("sealed.time_step"), "{err}");
    let unknown = format!("{text}stiffness = 1.0\n");
    let err = Scenario::from_toml_str(&unknown).unwrap_err().to_string();
    assert!(err.contains("stiffness"), "{err}");
}

/// A sealed scenario written back to TOML parses to the same scenario.
#[test]
fn sealed_scenarios_round_trip() {
    let s = presets::get("healthy-mid-sealed").unwrap();
    let back = Scenario::from_toml_str(&s.to_toml_string().unwrap()).unwrap();
    assert_eq!(back, s);
}
