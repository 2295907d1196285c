//! `peristalsis reproduce --quick`: every output exists and parses (issue 8's smoke run).

use std::process::Command;

#[test]
fn quick_reproduction_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let run =
        Command::new(env!("CARGO_BIN_EXE_peristalsis")).args(["reproduce", "--quick", "--out", out.to_str().unwrap()]).output().unwrap();
    assert!(run.status.success(), "stderr: {}", String::from_utf8_lossy(&run.stderr));
    for f in [
        "report.md",
        "results.json",
        "plan.json",
        "sweep/sweep.csv",
        "sweep/sweep.json",
        "sweep/sweep.png",
        "train/ens-seed1/policy.json",
        "train/ens-seed1/learning_curve.csv",
        "train/omniscient-seed1/policy.json",
        "healthy/figure4.png",
        "inflamed/figure5.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let results: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(results["healthy"].as_array().unwrap().len(), 9, "3 controllers x 3 viscosities");
    assert_eq!(results["inflamed"].as_array().unwrap().len(), 8, "4 degrees x 2 viscosities");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| target | paper | ours | verdict |"));
    // The table is filled from the run: no placeholder cells.
    assert!(!report.contains("TODO") && !report.contains("| ? |"));
    // Resuming a finished run redoes nothing and still writes the report.
    let again = Command::new(env!("CARGO_BIN_EXE_peristalsis"))
        .args(["reproduce", "--quick", "--resume", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(again.status.success(), "stderr: {}", String::from_utf8_lossy(&again.stderr));
    assert!(!String::from_utf8_lossy(&again.stderr).contains("[1/5]"), "the sweep stage ran again on --resume");
}
