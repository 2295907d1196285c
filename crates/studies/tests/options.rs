//! Every numeric field of the training config and of the bench, validate and calibrate
//! options has a range in which a run ends in bounded time; a value outside it is refused at
//! once, naming the field (or flag) and the range.

use peristalsis_studies::bench::BenchOptions;
use peristalsis_studies::calibrate::{check_options, DEFAULT_RIDGE};
use peristalsis_studies::train::{train, TrainConfig};
use peristalsis_studies::validate::CaseOptions;

/// (the config's TOML, the field the error must name).
const CASES: &[(&str, &str)] = &[
    ("iterations = 0", "iterations"),
    ("iterations = 1000000000", "iterations"),
    ("episodes = 1", "episodes"),
    ("episodes = 1000000000", "episodes"),
    ("epochs = 0", "epochs"),
    ("epochs = 1000000000", "epochs"),
    ("percentile = nan", "percentile"),
    ("percentile = -1.0", "percentile"),
    ("percentile = 101.0", "percentile"),
    ("patience = 1000000000", "patience"),
    ("evaluate_every = 1000000000", "evaluate_every"),
    ("evaluation_episodes = 0", "evaluation_episodes"),
    ("evaluation_episodes = 1000000000", "evaluation_episodes"),
    ("checkpoint_every = 0", "checkpoint_every"),
    ("episode_duration = 0.0", "episode_duration"),
    ("episode_duration = -5.0", "episode_duration"),
    ("episode_duration = nan", "episode_duration"),
    ("episode_duration = inf", "episode_duration"),
    ("episode_duration = 2e6", "episode_duration"),
    ("decision_interval = 0.0", "decision_interval"),
    ("decision_interval = nan", "decision_interval"),
    ("decision_interval = 10.0", "decision_interval"),
    ("delta_v = 0.0", "delta_v"),
    ("delta_v = nan", "delta_v"),
    ("delta_v = 2.0", "delta_v"),
];

/// Each bad value is refused by `validate` and by `train` itself before anything is read or
/// written, naming its field and a range; the defaults pass.
#[test]
fn each_out_of_range_training_value_is_refused_naming_its_field() {
    TrainConfig::default().validate().unwrap();
    let out = std::env::temp_dir().join(format!("peristalsis-train-config-{}", std::process::id()));
    for &(line, field) in CASES {
        let cfg: TrainConfig = toml::from_str(line).unwrap_or_else(|e| panic!("{line}: {e}"));
        let err = cfg.validate().expect_err(line).to_string();
        assert!(err.contains(&format!("invalid {field} = ")) && err.contains("valid range"), "{line}: {err}");
        let err = train(&cfg, &out, false, false).expect_err(line).to_string();
        assert!(err.contains(field), "{line}: {err}");
    }
    assert!(!out.exists(), "a refused run wrote {}", out.display());
}

/// A bench run of the `sph` case at its defaults.
fn bench() -> BenchOptions {
    BenchOptions {
        target: "sph".into(),
        particles: 12_000,
        steps: None,
        sound_speed: None,
        episode_duration: 0.1,
        fast_episode_duration: None,
        neighbour_skin: None,
        threads: None,
        lammps: false,
    }
}

/// Each bad bench, validate or calibrate number is refused before anything runs, naming its
/// flag; the defaults pass.
#[test]
fn each_out_of_range_option_is_refused_naming_its_flag() {
    bench().validate().unwrap();
    let benches: Vec<(BenchOptions, &str)> = vec![
        (BenchOptions { sound_speed: Some(0.1), ..bench() }, "--sound-speed"),
        (BenchOptions { episode_duration: f64::NAN, ..bench() }, "--episode-duration"),
        (BenchOptions { episode_duration: 0.01, ..bench() }, "--episode-duration"),
        (BenchOptions { episode_duration: 1e9, ..bench() }, "--episode-duration"),
        (BenchOptions { fast_episode_duration: Some(-1.0), ..bench() }, "--fast-episode-duration"),
        (BenchOptions { neighbour_skin: Some(f64::NAN), ..bench() }, "--neighbour-skin"),
        (BenchOptions { neighbour_skin: Some(2.0), ..bench() }, "--neighbour-skin"),
        (BenchOptions { particles: 10, ..bench() }, "--particles"),
        (BenchOptions { particles: 1 << 40, ..bench() }, "--particles"),
        (BenchOptions { steps: Some(0), ..bench() }, "--steps"),
        (BenchOptions { threads: Some(0), ..bench() }, "--threads"),
    ];
    for (options, flag) in benches {
        let err = options.validate().expect_err(flag).to_string();
        assert!(err.contains(&format!("invalid {flag} ")), "{flag}: {err}");
    }

    CaseOptions::default().validate().unwrap();
    for (options, flag) in [
        (CaseOptions { resolution: Some(0), ..CaseOptions::default() }, "--resolution"),
        (CaseOptions { resolution: Some(100_000), ..CaseOptions::default() }, "--resolution"),
        (CaseOptions { amplitude: Some(f64::NAN), ..CaseOptions::default() }, "--amplitude"),
        (CaseOptions { amplitude: Some(0.95), ..CaseOptions::default() }, "--amplitude"),
        (CaseOptions { steps: Some(0), ..CaseOptions::default() }, "--steps"),
    ] {
        let err = options.validate().expect_err(flag).to_string();
        assert!(err.contains(&format!("invalid {flag} ")) && err.contains("valid range"), "{flag}: {err}");
    }

    check_options(DEFAULT_RIDGE, 0.0).unwrap();
    for (ridge, speed, flag) in [
        (f64::NAN, 0.0, "--ridge"),
        (-1.0, 0.0, "--ridge"),
        (1e9, 0.0, "--ridge"),
        (DEFAULT_RIDGE, f64::NAN, "--transfer-initial-speed"),
        (DEFAULT_RIDGE, -0.1, "--transfer-initial-speed"),
    ] {
        let err = check_options(ridge, speed).expect_err(flag).to_string();
        assert!(err.contains(&format!("invalid {flag} ")) && err.contains("valid range"), "{flag}: {err}");
    }
}
