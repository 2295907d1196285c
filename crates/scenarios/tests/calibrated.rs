//! The calibrated environment: the fit recovers a model from its own data, the environment is
//! deterministic, and bad calibration files are refused with the file and the field named.

use peristalsis_rl::Environment;
use peristalsis_scenarios::calibrated::environment::CalibratedSettings;
use peristalsis_scenarios::calibrated::file::{Qualification, CALIBRATION_VERSION};
use peristalsis_scenarios::calibrated::{fit, ActionPlan, CalibratedEnvironment, Calibration, ModelForm, ReducedModel, RunPlan, Trace};
use peristalsis_scenarios::control::SpeedRule;
use peristalsis_scenarios::environment::InitialSpeed;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// A small form with every kind of regressor: lags, speed, windowed mean speed, distance and
/// time hats, ripple, onset, coefficients linear in log viscosity.
fn form() -> ModelForm {
    ModelForm {
        output_lags: 2,
        input_lags: 2,
        speed_knots: vec![0.0, 0.04, 0.1],
        viscosity_reference: 7.85e-2,
        viscosity_degree: 1,
        distance_knots: vec![0.0, 0.2, 0.5],
        ripple_harmonics: 1,
        onset_terms: 2,
        speed_windows: vec![3, 10],
        window_knots: vec![0.0, 0.05, 0.1],
        time_knots: vec![0.0, 1.0, 8.0],
    }
}

/// A known model: random coefficients, with small autoregressive ones so it is stable, and
/// ranges wide enough that no prediction is clamped.
fn known_model(seed: u64) -> ReducedModel {
    let form = form();
    let mut rng = StdRng::seed_from_u64(seed);
    let n = form.regressors_per_term();
    let mut coefficients = |lag_scale: f64| -> Vec<f64> {
        (0..form.coefficients())
            .map(|i| {
                let within = i % n;
                let scale = if within < 2 * form.output_lags { lag_scale } else { 0.05 };
                scale * (2.0 * rng.random::<f64>() - 1.0)
            })
            .collect()
    };
    let strain_coefficients = coefficients(0.3);
    let velocity_coefficients = coefficients(0.3);
    ReducedModel {
        form,
        decision_interval: 0.1,
        axial_pitch: 6.283e-3,
        strain_coefficients,
        velocity_coefficients,
        settled_strain: vec![-0.05, 0.01],
        strain_range: (-1e3, 1e3),
        velocity_range: (-1e3, 1e3),
    }
}

/// A trace of `model` under a random speed history (so the hats and lags are all excited).
fn own_trace(model: &ReducedModel, viscosity: f64, seed: u64) -> Trace {
    let mut rng = StdRng::seed_from_u64(seed);
    let speeds: Vec<f64> = (0..80).map(|_| 0.1 * rng.random::<f64>()).collect();
    let (strain, velocity) = model.simulate(viscosity, &speeds);
    let mut com = vec![0.0];
    let mut position = vec![0.0];
    for (w, u) in velocity.iter().zip(&speeds) {
        com.push(com.last().unwrap() + w * model.decision_interval);
        position.push(position.last().unwrap() + u * model.decision_interval);
    }
    Trace {
        plan: RunPlan {
            name: format!("own-{seed}"),
            viscosity,
            duration: 8.0,
            initial_speed: speeds[0],
            actions: ActionPlan::Random { seed },
            held_out: false,
        },
        decision_interval: model.decision_interval,
        axial_pitch: model.axial_pitch,
        sensors: 4,
        actions: vec![1; speeds.len()],
        wave_speed: speeds,
        wave_position: position,
        strain,
        com,
        wall_seconds: 0.0,
    }
}

#[test]
fn fit_recovers_a_known_model_from_its_own_runs() {
    let truth = known_model(7);
    let traces: Vec<Trace> = [(7.85e-3, 1), (7.85e-2, 2), (7.85e-1, 3), (7.85e-3, 4), (7.85e-1, 5)]
        .iter()
        .map(|&(mu, seed)| own_trace(&truth, mu, seed))
        .collect();
    let refs: Vec<&Trace> = traces.iter().collect();
    let fitted = fit(&truth.form, &refs, 0.0).expect("a well-posed fit");
    // Noise-free data of the model's own form: least squares is exact up to round-off (the
    // scaled design matrix is well conditioned, so 1e-9 absolute is a wide margin over 1e-16
    // relative error times condition number).
    for (name, got, want) in [
        ("strain", &fitted.strain_coefficients, &truth.strain_coefficients),
        ("velocity", &fitted.velocity_coefficients, &truth.velocity_coefficients),
    ] {
        let worst = got.iter().zip(want.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{name} coefficients off by {worst:e}");
    }
    // The settled strain (linear in s through ε_0 of each run) too.
    for (a, b) in fitted.settled_strain.iter().zip(&truth.settled_strain) {
        assert!((a - b).abs() < 1e-12, "settled strain {a} against {b}");
    }
}

fn settings(initial_speed: InitialSpeed) -> CalibratedSettings {
    CalibratedSettings { duration: 5.0, initial_speed, rule: SpeedRule::default(), sensors: 250 }
}

fn episode(env: &mut CalibratedEnvironment, seed: u64) -> (Vec<f64>, f64) {
    let mut obs = env.reset(seed).unwrap();
    assert_eq!(obs.len(), 250);
    let mut strains = vec![obs[0]];
    let mut total = 0.0;
    let mut k = 0;
    loop {
        let step = env.step([0, 0, 1, 2, 0][k % 5]).unwrap();
        total += step.reward;
        obs = step.obs;
        strains.push(obs[0]);
        k += 1;
        if step.terminated {
            break;
        }
    }
    assert_eq!(k, 50, "5 s of 0.1 s decisions");
    (strains, total)
}

#[test]
fn calibrated_environment_is_deterministic_for_a_seed() {
    let model = Arc::new(known_model(3));
    let uniform = InitialSpeed::Uniform { min: 0.0, max: 0.1 };
    let mut a = CalibratedEnvironment::new(model.clone(), 0.05, settings(uniform)).unwrap();
    let mut b = CalibratedEnvironment::new(model.clone(), 0.05, settings(uniform)).unwrap();
    assert_eq!(episode(&mut a, 11), episode(&mut b, 11), "same seed, same episode, bit for bit");
    assert_eq!(episode(&mut a, 11), episode(&mut a, 11), "a reset forgets the last episode");
    assert_ne!(episode(&mut a, 11).1, episode(&mut a, 12).1, "the seed draws the initial speed");
    // The return is v_COM over the episode: the model's v_COM over each interval, times Δt,
    // summed, over the duration.
    let mut env = CalibratedEnvironment::new(model.clone(), 0.05, settings(InitialSpeed::Fixed(0.03))).unwrap();
    let (_, total) = episode(&mut env, 0);
    let mut rule_speed = 0.03;
    let speeds: Vec<f64> = (0..50)
        .map(|k| {
            rule_speed = SpeedRule::default().apply([0, 0, 1, 2, 0][k % 5], rule_speed);
            rule_speed
        })
        .collect();
    let (_, w) = model.simulate(0.05, &speeds);
    let expected = w.iter().sum::<f64>() * 0.1 / 5.0;
    assert!((total - expected).abs() < 1e-15, "return {total} against {expected}");
}

fn calibration(wall: &str) -> Calibration {
    Calibration {
        wall: wall.into(),
        scenario: "training".into(),
        sensors: 250,
        ridge: 0.0,
        fitted_on: vec!["own-1".into()],
        held_out: vec![],
        model: known_model(1),
        qualification: Qualification::default(),
    }
}

#[test]
fn bad_calibration_files_are_refused_naming_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("paper.json");
    calibration("paper").save(&good).unwrap();
    assert_eq!(Calibration::load(&good, Some("paper")).unwrap(), calibration("paper"));
    let text = std::fs::read_to_string(&good).unwrap();
    let expect = |path: &std::path::Path, wall: Option<&str>, needles: &[&str]| {
        let e = Calibration::load(path, wall).expect_err("refused").to_string();
        assert!(e.contains(&path.display().to_string()), "{e}: names the file");
        for n in needles {
            assert!(e.contains(n), "{e}: should name {n}");
        }
    };
    expect(&dir.path().join("missing.json"), None, &[]);
    let truncated = dir.path().join("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    expect(&truncated, None, &["truncated"]);
    let version = dir.path().join("version.json");
    let this_version = format!("\"version\": {CALIBRATION_VERSION}");
    std::fs::write(&version, text.replacen(&this_version, "\"version\": 7", 1)).unwrap();
    expect(&version, None, &["`version`", "7"]);
    // A file of the older model form says so and points to the refit.
    let old = dir.path().join("old.json");
    std::fs::write(&old, text.replacen(&this_version, "\"version\": 1", 1)).unwrap();
    expect(&old, None, &["`version`", "speed_windows", "peristalsis calibrate"]);
    expect(&good, Some("sealed"), &["`data.wall`", "paper", "sealed"]);
    let missing_field = dir.path().join("field.json");
    std::fs::write(&missing_field, text.replacen("\"sensors\"", "\"sensor_count\"", 1)).unwrap();
    expect(&missing_field, None, &["sensors"]);
    let short = dir.path().join("short.json");
    let mut c = calibration("paper");
    c.model.strain_coefficients.pop();
    c.save(&short).unwrap();
    expect(&short, None, &["`data.model`", "strain_coefficients"]);
}

/// The form of the committed calibration: no output lags, so a run is a function of the wave
/// history alone.
fn history_form() -> ModelForm {
    ModelForm { output_lags: 0, input_lags: 1, onset_terms: 0, ..form() }
}

#[test]
fn a_model_without_output_lags_runs_as_its_one_step_prediction_and_is_recovered() {
    let mut truth = known_model(5);
    truth.form = history_form();
    let mut rng = StdRng::seed_from_u64(9);
    for c in [&mut truth.strain_coefficients, &mut truth.velocity_coefficients] {
        *c = (0..truth.form.coefficients()).map(|_| 0.05 * (2.0 * rng.random::<f64>() - 1.0)).collect();
    }
    let traces: Vec<Trace> =
        [(7.85e-3, 1), (7.85e-2, 2), (7.85e-1, 3), (7.85e-2, 4)].iter().map(|&(mu, seed)| own_trace(&truth, mu, seed)).collect();
    // The free run is the dot product of the fit's rows (built from the recorded history)
    // with the coefficients: the model run and the fit read the same regressors. Both sums
    // are of ≈ 40 terms of size ≤ 0.05: 1e-14 is a hundred times their round-off.
    for t in &traces {
        for (k, (r, strain, w)) in peristalsis_scenarios::calibrated::fit::rows(&truth.form, t).into_iter().enumerate() {
            let dot = |c: &[f64]| c.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>();
            assert!((dot(&truth.strain_coefficients) - strain).abs() < 1e-14, "{}: ε at {k}", t.plan.name);
            assert!((dot(&truth.velocity_coefficients) - w).abs() < 1e-14, "{}: w at {k}", t.plan.name);
        }
    }
    let refs: Vec<&Trace> = traces.iter().collect();
    let fitted = fit(&truth.form, &refs, 0.0).expect("a well-posed fit");
    // As for the autoregressive form: noise-free data of the form, exact to round-off.
    for (got, want) in
        [(&fitted.strain_coefficients, &truth.strain_coefficients), (&fitted.velocity_coefficients, &truth.velocity_coefficients)]
    {
        let worst = got.iter().zip(want.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "coefficients off by {worst:e}");
    }
}

#[test]
fn the_windowed_mean_speed_reads_the_last_n_speeds_with_rest_before_the_clock() {
    let form = ModelForm {
        output_lags: 0,
        input_lags: 1,
        speed_knots: vec![0.0, 0.1],
        viscosity_reference: 1.0,
        viscosity_degree: 0,
        distance_knots: vec![],
        ripple_harmonics: 0,
        onset_terms: 0,
        speed_windows: vec![4],
        window_knots: vec![0.0, 0.1],
        time_knots: vec![],
    };
    assert_eq!(form.speed_history(), 4);
    assert_eq!(form.regressors_per_term(), 3, "one speed hat, one window hat, the constant");
    let mut r = Vec::new();
    // Two intervals after the clock at 0.04 and 0.08 m/s, two before it at rest: mean 0.03 m/s,
    // which is 0.3 of the way from the first knot to the second (exact in binary to 1 ulp).
    form.regressors(0.0, 1, &[], &[], &[0.08, 0.04, 0.0, 0.0], 0.0, 0.0, 1.0, 0.2, &mut r);
    assert!((r[0] - 0.8).abs() < 1e-15, "speed hat {}", r[0]);
    assert!((r[1] - 0.3).abs() < 1e-15, "window hat {}", r[1]);
    assert_eq!(r[2], 1.0);
    let bad = ModelForm { speed_windows: vec![0], ..form.clone() };
    assert!(bad.validate().unwrap_err().contains("speed_windows"));
    let bad = ModelForm { window_knots: vec![0.1], ..form };
    assert!(bad.validate().unwrap_err().contains("window_knots"));
}
