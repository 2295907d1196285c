//! The CLI contract: `validate` JSON lines, exit codes, `bench` JSON, clear errors.

use serde_json::Value;
use std::process::{Command, Output};

fn peristalsis(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_peristalsis")).args(args).output().expect("the binary runs")
}

fn json_lines(out: &Output) -> Vec<Value> {
    String::from_utf8_lossy(&out.stdout).lines().map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("not JSON: {l}: {e}"))).collect()
}

/// Every field the issue requires of a validation line.
fn assert_contract(v: &Value) {
    for key in ["case", "error", "tolerance", "passed", "particles", "steps", "wall_seconds"] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert!(v["particles"].as_u64().unwrap() > 0);
    assert!(v["steps"].as_u64().unwrap() > 0);
}

/// The cases `validate all` runs (`validate --list` marks the others "not in `all`").
const IN_ALL: [&str; 6] = ["poiseuille", "couette", "hydrostatic", "shear-wave", "ring-laplace", "ring-breathing"];

/// `validate all` selects the documented cases, and the cheap ones (under a CPU-second each)
/// pass one by one and follow the contract. The expensive cases pass at these sizes in
/// their crates' tests, which run the same functions: `poiseuille`, `couette`, `hydrostatic`
/// and the channel pumping in crates/sph/tests/validation.rs and pumping.rs (the pumping
/// at 6 spacings per a, the full size ignored), `sealed-tube` and `ring-reopens` quick in
/// crates/coupling/tests/sealed.rs; `validate all` itself is the ignored test below.
#[test]
fn validate_selects_every_case_and_the_cheap_ones_pass() {
    let out = peristalsis(&["validate", "--list"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let list = String::from_utf8_lossy(&out.stdout);
    for expected in IN_ALL {
        let line =
            list.lines().find(|l| l.split_whitespace().next() == Some(expected)).unwrap_or_else(|| panic!("{expected} not listed: {list}"));
        assert!(!line.contains("not in `all`"), "`all` must include {expected}: {line}");
    }
    for case in ["shear-wave", "ring-laplace", "ring-breathing", "channel-stretch"] {
        let out = peristalsis(&["validate", case, "--json"]);
        assert!(out.status.success(), "{case}: stderr: {}", String::from_utf8_lossy(&out.stderr));
        let lines = json_lines(&out);
        assert_eq!(lines.len(), 1, "{case}");
        assert_eq!(lines[0]["case"], case);
        assert_contract(&lines[0]);
        assert_eq!(lines[0]["passed"], Value::Bool(true), "{}", lines[0]);
    }
}

/// `validate all --json`: every case it runs passes and follows the contract, and the
/// Poiseuille line reports the effective viscosity (~100 CPU-s in release: the
/// CI-sized plate flows, hydrostatic column and channel pumping at 12 spacings per a; run with
/// `--ignored`).
#[test]
#[ignore = "every case at its default size: ~100 CPU-s"]
fn validate_all_json_passes_and_follows_the_contract() {
    let out = peristalsis(&["validate", "all", "--json"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let lines = json_lines(&out);
    let cases: Vec<&str> = lines.iter().map(|v| v["case"].as_str().unwrap()).collect();
    for expected in IN_ALL {
        assert!(cases.contains(&expected), "`all` must include {expected}: {cases:?}");
    }
    for v in &lines {
        assert_contract(v);
        assert_eq!(v["passed"], Value::Bool(true), "{v}");
    }
    let poiseuille = lines.iter().find(|v| v["case"] == "poiseuille").unwrap();
    let nu = poiseuille["monaghan_effective_viscosity"].as_f64().expect("effective viscosity reported");
    assert!(nu.is_finite() && nu > 0.0);
}

#[test]
fn a_failing_case_gives_a_nonzero_exit() {
    // At 4 particles across the Poiseuille profile cannot meet 2%: the exit code must say so.
    let out = peristalsis(&["validate", "poiseuille", "--json", "--resolution", "4"]);
    assert_eq!(out.status.code(), Some(1), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0]["passed"], Value::Bool(false));
    // The line carries the case's details, the effective viscosity among them (measured
    // 4.1e-7 m²/s at this resolution: finite and positive like the label's 1e-6).
    let nu = lines[0]["monaghan_effective_viscosity"].as_f64().expect("effective viscosity reported");
    assert!(nu.is_finite() && nu > 0.0, "ν_eff = {nu}");
}

#[test]
fn unknown_case_and_bad_arguments_are_clear_errors() {
    let out = peristalsis(&["validate", "no-such-case"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown validation case") && err.contains("poiseuille"), "{err}");

    let out = peristalsis(&["validate", "couette", "--resolution", "zero"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resolution"));

    let out = peristalsis(&["validate", "couette", "--resolution", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("resolution"));

    let out = peristalsis(&["bench", "sph", "--threads", "0"]);
    assert!(!out.status.success());
}

#[test]
fn bench_sph_prints_the_documented_json() {
    let out = peristalsis(&["bench", "sph", "--particles", "1000", "--steps", "2", "--threads", "1", "--json"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let v = &json_lines(&out)[0];
    for key in ["particle_steps_per_second", "threads", "particles", "steps"] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert_eq!(v["threads"], 1);
    assert_eq!(v["steps"], 2);
    assert!(v["particle_steps_per_second"].as_f64().unwrap() > 0.0);
}

/// `bench paper` times the scene users run at each sound speed it is asked for, and every
/// case reports its rate, threads and peak memory.
#[test]
fn bench_paper_and_network_print_the_documented_json() {
    let out = peristalsis(&["bench", "paper", "--sound-speed", "0.5", "--steps", "2", "--threads", "1", "--json"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 1, "one case per requested sound speed");
    let v = &lines[0];
    for key in ["particle_steps_per_second", "threads", "peak_rss_bytes", "sound_speed", "neighbour_builds", "steps"] {
        assert!(v.get(key).is_some(), "missing `{key}` in {v}");
    }
    assert_eq!(v["sound_speed"], 0.5);
    assert_eq!(v["particles"], 14_600, "the paper's scene: 2500 membrane + 12,100 liquid particles");
    assert!(v["peak_rss_bytes"].as_u64().unwrap() > 0);

    let out = peristalsis(&["bench", "network", "--steps", "3", "--threads", "1", "--json"]);
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let v = &json_lines(&out)[0];
    assert!(v["per_second"].as_f64().unwrap() > 0.0, "{v}");

    let out = peristalsis(&["bench", "paper", "--sound-speed", "0.3"]);
    assert!(!out.status.success(), "a sound speed the paper does not use is refused");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--sound-speed"));
}

/// `bench paper --lammps` needs LAMMPS: without one it says how to install it before
/// timing anything; the flag belongs to the `paper` case only. With LAMMPS installed
/// (`scripts/install-lammps.sh`, as CI does before this binary's LAMMPS cross-check) it adds
/// LAMMPS's rate and the ratio to the paper case's JSON.
#[test]
fn bench_paper_lammps_names_what_it_needs() {
    let out = Command::new(env!("CARGO_BIN_EXE_peristalsis"))
        .args(["bench", "paper", "--lammps", "--steps", "2"])
        .env("PERISTALSIS_LAMMPS", "/nonexistent/lmp")
        .output()
        .expect("the binary runs");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("LAMMPS not found") && err.contains("install-lammps.sh"), "{err}");
    let out = peristalsis(&["bench", "sph", "--lammps"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("`paper` case only"));
    let lmp = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/lmp");
    if lmp.is_file() {
        let out = Command::new(env!("CARGO_BIN_EXE_peristalsis"))
            .args(["bench", "paper", "--lammps", "--sound-speed", "0.5", "--steps", "3", "--threads", "1", "--json"])
            .env("PERISTALSIS_LAMMPS", &lmp)
            .output()
            .expect("the binary runs");
        assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
        let v = &json_lines(&out)[0];
        assert!(v["lammps_particle_steps_per_second"].as_f64().unwrap() > 0.0, "{v}");
        assert!(v["ratio_to_lammps"].as_f64().unwrap() > 0.0, "{v}");
    }
}
