//! `train --mpi` (feature `mpi`): the same seed gives the same training run, bit for bit, on
//! 1 process, 2 ranks and 3 ranks; a failing or dying rank stops the run with a message
//! naming it, and `--resume` continues to the uninterrupted result.
//!
//! Needs `mpirun` (Open MPI or MPICH) on the PATH. Each rank runs one rayon thread, so that
//! the ranks of this 2-core CI machine do not oversubscribe it further.

use crate::scenarios::ok;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// 5 episodes per iteration: neither 2 nor 3 ranks divide it (blocks of 3+2 and 2+2+1).
const RUN: [&str; 8] = ["--episodes", "5", "--episode-duration", "0.5", "--seed", "5", "--iterations", "3"];

/// A training config whose short episodes already differ in reward, so that the elite is a
/// real subset and a wrong episode on any rank changes the policy: the fast training
/// scenario with 0.1 s of settling, and Δv = 2 cm/s per decision in the training config
/// (which sets the episode's Δv; the paper's 0.1 cm/s barely moves the content in 0.5 s).
/// Rank 0 alone reads these files.
fn config(dir: &Path) -> PathBuf {
    let scenario = "extends = \"training-fast\"\nsettle = 0.1\n";
    let (scenario_path, config_path) = (dir.join("scenario.toml"), dir.join("train.toml"));
    std::fs::write(&scenario_path, scenario).unwrap();
    std::fs::write(&config_path, format!("scenario = {:?}\ndelta_v = 2e-2\n", scenario_path.to_str().unwrap())).unwrap();
    config_path
}

fn single(config: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_peristalsis"))
        .args(["train", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(RUN)
        .output()
        .expect("the binary runs")
}

fn mpirun(ranks: usize, config: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new("mpirun")
        // Open MPI refuses root and more ranks than cores unless told; MPICH ignores these.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .env("RAYON_NUM_THREADS", "1")
        .args(["-np", &ranks.to_string(), env!("CARGO_BIN_EXE_peristalsis"), "train", "--mpi"])
        .args(["--config", config.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(RUN)
        .args(extra)
        .output()
        .expect("`mpirun` runs (install Open MPI: apt-get install openmpi-bin libopenmpi-dev)")
}

/// The checkpoint without the wall times (the only field that differs between identical
/// runs): config, counters, policy with Adam's state, elite, curve.
fn checkpoint(dir: &Path) -> String {
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    for row in v["data"]["curve"].as_array_mut().unwrap() {
        row.as_object_mut().unwrap().remove("wall_time_s");
    }
    v.to_string()
}

fn completed(dir: &Path) -> u64 {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    v["data"]["completed_iterations"].as_u64().unwrap()
}

fn same_run(a: &Path, b: &Path, what: &str) {
    assert_eq!(std::fs::read(a.join("policy.json")).unwrap(), std::fs::read(b.join("policy.json")).unwrap(), "{what}: policy differs");
    assert!(checkpoint(a) == checkpoint(b), "{what}: checkpoint differs");
}

#[test]
fn one_process_two_and_three_ranks_train_the_same_policy() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let one = dir.path().join("one");
    ok(&single(&config, &one));
    assert_eq!(completed(&one), 3);
    // The test can fail: the rewards differ within every iteration and the elite is a subset.
    let v: Value = serde_json::from_str(&std::fs::read_to_string(one.join("checkpoint.json")).unwrap()).unwrap();
    let curve = v["data"]["curve"].as_array().unwrap();
    assert!(curve.iter().all(|r| r["reward_min"].as_f64() < r["reward_max"].as_f64()), "identical rewards: {curve:?}");
    assert!(curve.iter().any(|r| r["elite_episodes"].as_u64() < Some(5)), "the whole batch was elite: {curve:?}");
    for ranks in [1, 2, 3] {
        let out = dir.path().join(format!("ranks{ranks}"));
        ok(&mpirun(ranks, &config, &out, &[]));
        same_run(&one, &out, &format!("{ranks} ranks"));
    }
}

#[test]
fn a_failing_or_dying_rank_stops_the_run_and_resume_continues() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(dir.path());
    let one = dir.path().join("one");
    ok(&single(&config, &one));

    // Rank 1 reports an error for its episodes of iteration 1: rank 0 stops, naming it.
    let failed = dir.path().join("failed");
    let out = mpirun(2, &config, &failed, &["--mpi-fault", "1:1:error"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("error: running the episodes of iteration 1: rank 1 of 2: injected fault"), "{err}");
    assert_eq!(completed(&failed), 1, "the checkpoint is the last completed iteration");
    ok(&mpirun(2, &config, &failed, &["--resume"]));
    same_run(&one, &failed, "resumed after an error");

    // Rank 2 of 3 exits abruptly in iteration 2: the MPI runtime ends the job.
    let died = dir.path().join("died");
    let out = mpirun(3, &config, &died, &["--mpi-fault", "2:2:exit"]);
    assert!(!out.status.success(), "stdout: {}", String::from_utf8_lossy(&out.stdout));
    assert_eq!(completed(&died), 2);
    ok(&mpirun(3, &config, &died, &["--resume"]));
    same_run(&one, &died, "resumed after a rank died");
}
