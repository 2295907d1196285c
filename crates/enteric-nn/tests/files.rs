//! Network files: round trip, and clear errors naming the file.

use peristalsis_enteric_nn::file::{read_versioned_json, write_versioned_json};
use peristalsis_enteric_nn::{FileError, InputNormalisation, Network, NetworkConfig, NnError, NETWORK_FORMAT};

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Save then load gives the same network to the bit (JSON floats round-trip exactly).
#[test]
fn save_load_round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("net.json");
    let net = Network::new(NetworkConfig::ens(250), 123).unwrap();
    net.save(&path).unwrap();
    let back = Network::load(&path).unwrap();
    assert_eq!(back.config(), net.config());
    assert_eq!(bits(&back.parameters()), bits(&net.parameters()));
    // Nothing but the file itself is left in the directory (the temporary was renamed).
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// A truncated file is reported as corrupt, naming the file.
#[test]
fn truncated_file_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("policy.json");
    Network::new(NetworkConfig::omniscient(1), 1).unwrap().save(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = Network::load(&path).unwrap_err();
    assert!(matches!(&err, NnError::File(FileError::Corrupt { path: p, .. }) if p == &path), "{err:?}");
    assert!(err.to_string().contains("policy.json"), "{err}");
}

/// Garbage bytes, a wrong version, a wrong format and a missing file each get their error.
#[test]
fn wrong_files_give_named_errors() {
    let dir = tempfile::tempdir().unwrap();
    let garbage = dir.path().join("garbage.json");
    std::fs::write(&garbage, b"\x00\xffnot json").unwrap();
    assert!(matches!(Network::load(&garbage), Err(NnError::File(FileError::Corrupt { .. }))));

    let future = dir.path().join("future.json");
    let net = Network::new(NetworkConfig::omniscient(2), 1).unwrap();
    write_versioned_json(&future, NETWORK_FORMAT, 99, &net).unwrap();
    let err = Network::load(&future).unwrap_err();
    assert!(matches!(err, NnError::File(FileError::UnsupportedVersion { expected: 1, found: 99, .. })), "{err:?}");
    assert!(err.to_string().contains("future.json"));

    let other = dir.path().join("other.json");
    write_versioned_json(&other, "something-else", 1, &net).unwrap();
    assert!(matches!(Network::load(&other), Err(NnError::File(FileError::WrongFormat { .. }))));

    let missing = dir.path().join("missing.json");
    let err = Network::load(&missing).unwrap_err();
    assert!(matches!(err, NnError::File(FileError::Io { .. })) && err.to_string().contains("missing.json"));
}

/// A file whose layers were edited to disagree with its configuration is rejected.
#[test]
fn inconsistent_layers_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("edited.json");
    let net = Network::new(NetworkConfig::omniscient(2), 1).unwrap();
    let mut value: serde_json::Value = serde_json::to_value(&net).unwrap();
    value["config"]["inputs"] = serde_json::json!(3);
    write_versioned_json(&path, NETWORK_FORMAT, 1, &value).unwrap();
    let err = Network::load(&path).unwrap_err();
    assert!(matches!(err, NnError::InconsistentFile { layer: 0, .. }), "{err:?}");
}

/// A network with NaN weights is not written (JSON would turn NaN into null).
#[test]
fn non_finite_network_is_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.json");
    let mut net = Network::new(NetworkConfig::omniscient(1), 1).unwrap();
    let mut p = net.parameters();
    p[0] = f64::NAN;
    net.set_parameters(&p).unwrap();
    assert!(matches!(net.save(&path), Err(NnError::File(FileError::NonFinite { .. }))));
    assert!(!path.exists());
    let _: Result<Network, _> = read_versioned_json(&path, NETWORK_FORMAT, 1);
}

/// A network file written before the input normalisation existed (no `normalisation`
/// key) still loads, as the identity, and gives the same probabilities as before; a
/// normalised network round-trips with its scale and applies it: dividing the pooled
/// input by s is the same as feeding x/s to the unnormalised network.
#[test]
fn normalisation_is_stored_and_old_files_load() {
    let dir = tempfile::tempdir().unwrap();
    let net = Network::new(NetworkConfig::ens(10), 3).unwrap();
    let old = dir.path().join("old.json");
    net.save(&old).unwrap();
    let text = std::fs::read_to_string(&old).unwrap();
    assert!(!text.contains("normalisation"), "an identity normalisation is not written: {text:.200}");
    let loaded = Network::load(&old).unwrap();
    assert!(loaded.normalisation().is_identity());
    assert_eq!(loaded, net);

    let scaled = net.clone().with_normalisation(InputNormalisation::scaled(vec![0.05])).unwrap();
    let path = dir.path().join("scaled.json");
    scaled.save(&path).unwrap();
    let back = Network::load(&path).unwrap();
    assert_eq!(back.normalisation().scale, vec![0.05]);
    let x = vec![0.02; 10];
    let x_over_s: Vec<f64> = x.iter().map(|v| v / 0.05).collect();
    let (a, b) = (back.probabilities(&x).unwrap(), net.probabilities(&x_over_s).unwrap());
    for (p, q) in a.iter().zip(&b) {
        // The same operations up to the order of one division: equal to a few ulps.
        assert!((p - q).abs() < 1e-12, "{a:?} vs {b:?}");
    }
    // A scale of the wrong length or sign is refused, naming the field.
    let err = net.clone().with_normalisation(InputNormalisation::scaled(vec![0.05, 1.0])).unwrap_err();
    assert!(err.to_string().contains("one value per feature (1), found 2"), "{err}");
    let err = net.with_normalisation(InputNormalisation::scaled(vec![-1.0])).unwrap_err();
    assert!(err.to_string().contains("scale[0]"), "{err}");
}
