//! Checkpoint, policy and curve files.

use crate::common::{cem_config, factory, small_policy};
use peristalsis_rl::nn::{FileError, Network, NnError};
use peristalsis_rl::{CemTrainer, EntericPolicy, RlError, TrainOutputs};

fn trained(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let checkpoint = dir.join("cem.json");
    let curve = dir.join("curve.csv");
    let mut t = CemTrainer::new(cem_config(3, 2, 0), small_policy(3)).unwrap();
    t.train(&factory(), &TrainOutputs { checkpoint: Some(checkpoint.clone()), curve_csv: Some(curve.clone()) }).unwrap();
    (checkpoint, curve)
}

/// A truncated checkpoint is reported as corrupt and the message names the file.
#[test]
fn truncated_checkpoint_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (checkpoint, _) = trained(dir.path());
    let bytes = std::fs::read(&checkpoint).unwrap();
    std::fs::write(&checkpoint, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let err = CemTrainer::<EntericPolicy>::resume(&checkpoint).unwrap_err();
    assert!(matches!(&err, RlError::File(FileError::Corrupt { path, .. }) if path == &checkpoint), "{err:?}");
    assert!(err.to_string().contains("cem.json"), "{err}");
}

/// Flipped bytes inside a checkpoint are reported, naming the file, not a panic.
#[test]
fn corrupted_checkpoint_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (checkpoint, _) = trained(dir.path());
    let mut bytes = std::fs::read(&checkpoint).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid..mid + 8].copy_from_slice(b"}\x00{]\"xx\"");
    std::fs::write(&checkpoint, &bytes).unwrap();
    let err = CemTrainer::<EntericPolicy>::resume(&checkpoint).unwrap_err();
    assert!(err.to_string().contains("cem.json"), "{err}");
}

/// A network file given where a checkpoint is expected (and the reverse) is refused by format.
#[test]
fn wrong_kind_of_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (checkpoint, _) = trained(dir.path());
    let policy_file = dir.path().join("policy.json");
    small_policy(1).network.save(&policy_file).unwrap();
    assert!(matches!(CemTrainer::<EntericPolicy>::resume(&policy_file), Err(RlError::File(FileError::WrongFormat { .. }))));
    assert!(matches!(Network::load(&checkpoint), Err(NnError::File(FileError::WrongFormat { .. }))));
}

/// A corrupted policy (network) file names the file.
#[test]
fn corrupted_policy_file_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let policy_file = dir.path().join("policy.json");
    small_policy(1).network.save(&policy_file).unwrap();
    let text = std::fs::read_to_string(&policy_file).unwrap();
    std::fs::write(&policy_file, text.replacen("\"version\":1", "\"version\":\"one\"", 1)).unwrap();
    let err = Network::load(&policy_file).unwrap_err();
    assert!(matches!(&err, NnError::File(FileError::Corrupt { .. })), "{err:?}");
    assert!(err.to_string().contains("policy.json"), "{err}");
}

/// A checkpoint whose policy does not fit its own optimiser (edited) is inconsistent.
#[test]
fn inconsistent_checkpoint_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (checkpoint, _) = trained(dir.path());
    let mut value: serde_json::Value = serde_json::from_slice(&std::fs::read(&checkpoint).unwrap()).unwrap();
    value["data"]["completed_iterations"] = serde_json::json!(5);
    std::fs::write(&checkpoint, serde_json::to_vec(&value).unwrap()).unwrap();
    let err = CemTrainer::<EntericPolicy>::resume(&checkpoint).unwrap_err();
    assert!(matches!(err, RlError::InconsistentCheckpoint { .. }), "{err:?}");
}

/// The learning curve CSV has a header and one row per iteration with every column.
#[test]
fn learning_curve_csv_has_one_row_per_iteration() {
    let dir = tempfile::tempdir().unwrap();
    let (_, curve) = trained(dir.path());
    let text = std::fs::read_to_string(&curve).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].starts_with("iteration,context,reward_mean,reward_min,reward_max,elite_bound"));
    for (i, line) in lines[1..].iter().enumerate() {
        let cols: Vec<&str> = line.split(',').collect();
        assert_eq!(cols.len(), 12, "{line}");
        assert_eq!(cols[0], i.to_string());
        assert!(cols[1].starts_with("target="));
        for c in &cols[2..] {
            assert!(c.parse::<f64>().is_ok_and(f64::is_finite), "{line}");
        }
    }
    // Only the two outputs are left: the temporary files were renamed.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}
