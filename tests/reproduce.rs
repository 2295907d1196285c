//! `peristalsis reproduce --quick`: every output of both wall models exists and parses, the
//! report has the claim table with one column per model and embeds the figures, and a resumed
//! run redoes nothing.

use std::process::Command;

#[test]
fn quick_reproduction_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let run =
        Command::new(env!("CARGO_BIN_EXE_peristalsis")).args(["reproduce", "--quick", "--out", out.to_str().unwrap()]).output().unwrap();
    assert!(run.status.success(), "stderr: {}", String::from_utf8_lossy(&run.stderr));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("reproduce: estimated "), "the estimate is printed before the first stage: {stderr}");
    let mut files: Vec<String> = ["report.md", "results.json", "plan.json", "figure2.png", "figure2.svg"].map(String::from).to_vec();
    for model in ["paper", "sealed"] {
        for f in [
            "sweep/sweep.csv",
            "sweep/sweep.json",
            "sweep/figure2a.png",
            "sweep/figure2a.svg",
            "train/ens-seed1/policy.json",
            "train/ens-seed1/learning_curve.csv",
            "train/omniscient-seed1/policy.json",
            "train/learning_curves.png",
            "healthy/policy-ens.json",
            "healthy/figure4.png",
            "healthy/figure4.svg",
            "inflamed/figure5.png",
        ] {
            files.push(format!("{model}/{f}"));
        }
    }
    for f in &files {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let models = results["models"].as_array().unwrap();
    assert_eq!(models.len(), 2, "both models");
    for m in models {
        assert_eq!(m["healthy"].as_array().unwrap().len(), 9, "3 controllers x 3 viscosities");
        assert_eq!(m["inflamed"].as_array().unwrap().len(), 8, "4 degrees x 2 viscosities");
        // The final evaluation ran on the paper scene, the rest on the channel.
        assert!(m["healthy"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r["preset"].as_str().unwrap().starts_with("training") && !r["preset"].as_str().unwrap().contains("fast")));
        assert!(m["sweep"]["preset"].as_str().unwrap().starts_with("fixed-wave-sweep-fast"));
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| claim | paper | paper's model | sealed wall |"), "one column per model");
    for figure in [
        "figure2.png",
        "paper/sweep/figure2a.png",
        "sealed/healthy/figure4.png",
        "paper/inflamed/figure5.png",
        "sealed/train/learning_curves.png",
    ] {
        assert!(report.contains(&format!("]({figure})")), "{figure} is not embedded");
    }
    // The table is filled from the run: no placeholder cells.
    assert!(!report.contains("TODO") && !report.contains("| ? |"));
    // Resuming a finished run redoes nothing and still writes the report.
    let again = Command::new(env!("CARGO_BIN_EXE_peristalsis"))
        .args(["reproduce", "--quick", "--resume", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(again.status.success(), "stderr: {}", String::from_utf8_lossy(&again.stderr));
    assert!(!String::from_utf8_lossy(&again.stderr).contains("fixed-wave sweep"), "a sweep stage ran again on --resume");
}

/// `--model sealed` runs the sealed wall alone: one column, one folder; an unknown model is a
/// clear error.
#[test]
fn one_model_alone() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let run = Command::new(env!("CARGO_BIN_EXE_peristalsis"))
        .args(["reproduce", "--quick", "--model", "sealed", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "stderr: {}", String::from_utf8_lossy(&run.stderr));
    assert!(out.join("sealed/healthy/figure4.png").exists() && !out.join("paper").exists());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| claim | paper | sealed wall |\n"), "one column");
    let bad = Command::new(env!("CARGO_BIN_EXE_peristalsis")).args(["reproduce", "--model", "leaky", "--out", "x"]).output().unwrap();
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("paper, sealed, both"));
}
