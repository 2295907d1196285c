//! `presets`, `run`, `sweep`, `train`, `evaluate` from the command line.

use std::path::Path;
use std::process::{Command, Output};

fn peristalsis(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_peristalsis")).args(args).output().expect("the binary runs")
}

/// Asserts the command succeeded, showing its exit code and output otherwise (shared by the
/// other CLI test modules).
pub(crate) fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn header(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap().lines().next().unwrap().to_string()
}

#[test]
fn presets_list_and_show() {
    let out = peristalsis(&["presets"]);
    ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    for name in ["healthy-low", "fixed-wave-sweep", "inflamed-50", "training"] {
        assert!(text.contains(name), "{name} missing from\n{text}");
    }
    // `show` prints the resolved preset: every field, and it parses to the preset itself.
    let out = peristalsis(&["presets", "show", "training-fast-sealed"]);
    ok(&out);
    let shown = String::from_utf8_lossy(&out.stdout);
    assert!(shown.contains("training-fast-sealed → training-fast → training") && !shown.contains("extends ="), "{shown}");
    assert!(shown.contains("stiffness = 0.5") && shown.contains("[sealed.lumen]"), "{shown}");
    let resolved = peristalsis_scenarios::scenario::Scenario::from_toml_str(&shown).unwrap();
    assert_eq!(Some(resolved), peristalsis_scenarios::presets::get("training-fast-sealed"));
    let out = peristalsis(&["presets", "show", "--raw", "healthy-low-fast"]);
    ok(&out);
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("# Fast variant of `healthy-low`"));
    assert!(!peristalsis(&["presets", "show", "no-such"]).status.success());
}

/// A short run writes every documented output, and the CSV has the documented columns.
#[test]
fn a_short_run_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    ok(&peristalsis(&["run", "healthy-mid-fast", "--duration", "0.2", "--snapshots", "50", "--out", out.to_str().unwrap()]));
    for f in
        ["timeseries.csv", "summary.json", "scenario.toml", "v_com.png", "v_com.svg", "strain.png", "v_wave.svg", "snapshots/particles.pvd"]
    {
        assert!(out.join(f).exists(), "{f} missing");
    }
    assert_eq!(
        header(&out.join("timeseries.csv")),
        "t,v_wave,x_wave,v_com,v_com_wall,v_com_rel,com,strain,strain_settled,tension_mean,tension_max,density_error_max,density_error_mean,leaks,leaked_fraction,closed_rings,kinetic_energy,crossings"
    );
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["plateau"]["v_com"].is_number());
    assert!(summary["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    // No partial or temporary file is left under the final names.
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(!name.ends_with(".partial") && !name.contains(".tmp"), "left over: {name}");
    }
}

#[test]
fn invalid_scenarios_exit_nonzero_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let base = String::from_utf8(peristalsis(&["presets", "show", "healthy-low-fast"]).stdout).unwrap();
    let cases = [
        (base.replace("viscosity = 0.00785", "viscosity = -1.0"), "liquid.viscosity"),
        (base.replace("[liquid]", "[liquid]\ncolour = \"red\""), "colour"),
        (base.replace("time_step = \"auto\"", "time_step = 0.5"), "time_step"),
        (format!("{base}\n[inflammation]\ndegree = 100.0\n"), "inflammation.degree"),
    ];
    for (k, (text, field)) in cases.iter().enumerate() {
        assert_ne!(text, &base, "case {k}: the edit did not apply to `presets show`'s output");
        let path = dir.path().join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = peristalsis(&["run", path.to_str().unwrap(), "--out", dir.path().join(format!("o{k}")).to_str().unwrap()]);
        assert!(!out.status.success(), "case {k} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(field), "case {k}: error does not name `{field}`: {err}");
    }
}

/// Regression: a scenario file with `viscosity = nan` printed its cause twice
/// (`... valid range (0, 100] Pa·s: invalid liquid.viscosity = NaN Pa·s: valid range ...`),
/// because the file error interpolates its source and the chain printed the source again.
#[test]
fn an_invalid_field_is_named_once() {
    let dir = tempfile::tempdir().unwrap();
    let base = String::from_utf8(peristalsis(&["presets", "show", "healthy-low-fast"]).stdout).unwrap();
    let path = dir.path().join("nan.toml");
    let text = base.replace("viscosity = 0.00785", "viscosity = nan");
    assert_ne!(text, base, "the edit did not apply to `presets show`'s output");
    std::fs::write(&path, text).unwrap();
    let out = peristalsis(&["run", path.to_str().unwrap(), "--out", dir.path().join("o").to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("invalid liquid.viscosity = NaN Pa·s: valid range (0, 100] Pa·s").count(), 1, "{err}");
    assert_eq!(err.matches(path.to_str().unwrap()).count(), 1, "the file is named once: {err}");
}

/// Training is reproducible and resumable: 1 iteration + resume to 2 equals 2 at once (with
/// a random initial speed per episode), both write the policy map, and the trained policy
/// steers an evaluation run, which writes its own map over the inputs its decisions saw.
#[test]
fn train_resume_and_evaluate() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    let common = ["--episodes", "3", "--episode-duration", "0.3", "--seed", "5", "--initial-speed", "0:0.05"];
    let mut args = vec!["train", "--iterations", "2", "--out", a.to_str().unwrap()];
    args.extend_from_slice(&common);
    ok(&peristalsis(&args));
    let mut args = vec!["train", "--iterations", "1", "--out", b.to_str().unwrap()];
    args.extend_from_slice(&common);
    ok(&peristalsis(&args));
    let mut args = vec!["train", "--iterations", "2", "--resume", "--out", b.to_str().unwrap()];
    args.extend_from_slice(&common);
    ok(&peristalsis(&args));
    for f in ["policy.json", "learning_curve.csv", "learning_curve.png", "checkpoint.json", "policy_map.csv", "policy_map.png"] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    assert_eq!(std::fs::read(a.join("policy.json")).unwrap(), std::fs::read(b.join("policy.json")).unwrap(), "resumed run differs");
    assert_eq!(std::fs::read(a.join("policy_map.csv")).unwrap(), std::fs::read(b.join("policy_map.csv")).unwrap(), "resumed map differs");
    assert!(header(&a.join("learning_curve.csv")).contains(",guard_trips,"));
    assert_eq!(header(&a.join("policy_map.csv")), "input,value,p_increase,p_keep,p_decrease");
    let map = std::fs::read_to_string(a.join("policy_map.csv")).unwrap();
    assert_eq!(map.lines().count(), 1 + 101, "one swept input, 101 points");
    // The policy file keeps the strain normalisation.
    let policy = std::fs::read_to_string(a.join("policy.json")).unwrap();
    assert!(policy.contains("\"normalisation\"") && policy.contains("0.05"), "{policy:.300}");
    // An initial speed outside the wave's speed range is refused, naming the field.
    let out = peristalsis(&["train", "--iterations", "1", "--initial-speed", "0:0.5", "--out", dir.path().join("c").to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("initial_speed") && err.contains("speed_max = 0.1"), "{err}");

    let eval = dir.path().join("eval");
    ok(&peristalsis(&[
        "evaluate",
        "--policy",
        a.join("policy.json").to_str().unwrap(),
        "--scene",
        "channel-2d",
        "--duration",
        "0.3",
        "--out",
        eval.to_str().unwrap(),
    ]));
    assert!(eval.join("decisions.csv").exists());
    assert_eq!(header(&eval.join("decisions.csv")), "t,action,v_wave,strain");
    assert!(eval.join("policy_map.csv").exists() && eval.join("policy_map.png").exists());

    // A corrupted policy file is a clear error naming the file.
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{\"format\": \"peristalsis").unwrap();
    let out = peristalsis(&["evaluate", "--policy", bad.to_str().unwrap(), "--scene", "channel-2d", "--out", eval.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.json"));
}

/// The sweep writes its table and keeps completed points on a rerun.
#[test]
fn quick_sweep_writes_and_reuses_points() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    ok(&peristalsis(&["sweep", "--quick", "--duration", "0.2", "--out", out.to_str().unwrap()]));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9, "{csv}");
    assert!(out.join("sweep.png").exists() && out.join("sweep.svg").exists() && out.join("sweep.json").exists());
    let summary = out.join("points").read_dir().unwrap().next().unwrap().unwrap().path().join("summary.json");
    let before = std::fs::metadata(&summary).unwrap().modified().unwrap();
    ok(&peristalsis(&["sweep", "--quick", "--duration", "0.2", "--out", out.to_str().unwrap()]));
    assert_eq!(std::fs::metadata(&summary).unwrap().modified().unwrap(), before, "a completed point was recomputed");
}

/// Without the `mpi` feature, `train --mpi` says so and how to build with it.
#[cfg(not(feature = "mpi"))]
#[test]
fn train_mpi_without_the_feature_says_how_to_build_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = peristalsis(&["train", "--mpi", "--out", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("built without MPI") && err.contains("--features mpi") && err.contains("mpirun"), "{err}");
    assert!(!dir.path().join("checkpoint.json").exists());
}
