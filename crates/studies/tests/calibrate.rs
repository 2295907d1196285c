//! Qualification of the calibrated environment can fail: a model fitted to the 2D channel's
//! runs is refused against held-out runs of the paper scene.

use peristalsis_studies::calibrate::{default_form, held_out_row, load_trace, DEFAULT_RIDGE, STRAIN_TOLERANCE_PP};
use std::path::Path;

fn trace(name: &str) -> peristalsis_scenarios::calibrated::Trace {
    load_trace(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/calibration").join(name)).expect("a fixture")
}

#[test]
fn qualification_fails_for_a_model_fitted_to_the_channel() {
    // The channel's runs (training-fast, 2D) under the same action sequences and fixed wave as
    // three of the paper-scene fitting runs at the low viscosity.
    let channel = ["channel-fit-low-1000.json", "channel-fit-low-1001.json", "channel-fixed-low-3cm.json"].map(trace);
    let refs: Vec<_> = channel.iter().collect();
    let model = peristalsis_scenarios::calibrated::fit(&default_form(), &refs, DEFAULT_RIDGE).expect("a fit");
    for held in ["paper-held-low-2000.json", "paper-held-low-2002.json"] {
        let row = held_out_row(&model, &trace(held));
        // The channel's "ε" is a chain displacement, not the tube's hoop strain: its 0.5-s means
        // differ from the paper scene's by far more than the 2-point tolerance (measured:
        // docs/learning.md), so the row must fail on ε alone.
        assert!(!row.passed, "{held}: {row:?}");
        assert!(row.strain_rms_pp > 2.0 * STRAIN_TOLERANCE_PP, "{held}: ε RMS {} pp", row.strain_rms_pp);
    }
}

#[test]
fn cross_validation_leaves_each_fitting_run_out_in_turn_and_never_reads_the_held_out_runs() {
    use peristalsis_studies::calibrate::cross_validate;
    let mut runs = ["channel-fit-low-1000.json", "channel-fit-low-1001.json", "channel-fixed-low-3cm.json", "paper-held-low-2000.json"]
        .map(trace)
        .to_vec();
    runs[3].plan.held_out = true;
    let rows = cross_validate(&runs, &default_form(), DEFAULT_RIDGE).expect("three fits");
    let names: Vec<&str> = rows.iter().map(|r| r.run.as_str()).collect();
    assert_eq!(names, [runs[0].plan.name.as_str(), runs[1].plan.name.as_str(), runs[2].plan.name.as_str()]);
    // The row of a left-out run is its held-out row against the fit on the others, bit for bit
    // (the same fit, the same free run).
    let others = [&runs[0], &runs[2]];
    let model = peristalsis_scenarios::calibrated::fit(&default_form(), &others, DEFAULT_RIDGE).expect("a fit");
    assert_eq!(rows[1], held_out_row(&model, &runs[1]));
}

#[test]
fn coverage_runs_reach_their_speeds_and_reuse_no_held_out_seed() {
    use peristalsis_core::paper::WAVE_SPEED_STEP;
    use peristalsis_scenarios::calibrated::{ActionPlan, RunPlan};
    use peristalsis_scenarios::control::{DECREASE, INCREASE};
    use peristalsis_studies::calibrate::{coverage_runs, plan};
    let runs = plan();
    let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), runs.len(), "run names are cache file stems and must be unique");
    let seed = |r: &RunPlan| match r.actions {
        ActionPlan::Random { seed } => Some(seed),
        _ => None,
    };
    let held: Vec<u64> = runs.iter().filter(|r| r.held_out).filter_map(seed).collect();
    assert_eq!(held.len(), 9);
    let coverage = coverage_runs();
    assert_eq!(coverage.len(), 14);
    for run in &coverage {
        assert!(!run.held_out && runs.contains(run), "{}", run.name);
        assert!(seed(run).is_none_or(|s| !held.contains(&s)), "{} reuses a held-out seed", run.name);
    }
    // The wave speed after each decision (the schedules stay inside [0, 10] cm/s, so no clamp).
    let speeds = |name: &str| -> Vec<f64> {
        let run = coverage.iter().find(|r| r.name == name).expect("a coverage run");
        let mut v = run.initial_speed;
        run.action_sequence(100)
            .iter()
            .map(|&a| {
                v += WAVE_SPEED_STEP * f64::from(u8::from(a == INCREASE)) - WAVE_SPEED_STEP * f64::from(u8::from(a == DECREASE));
                v
            })
            .collect()
    };
    // Tolerance: 100 sums of 1e-3 m/s carry rounding of order 1e-15 m/s.
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    let stop = speeds("stop-mid-5cm");
    assert!(close(stop[19], 0.05) && close(stop[69], 0.0) && close(stop[99], 0.0), "{stop:?}");
    let slow = speeds("slow-high-4to1cm");
    assert!(close(slow[29], 0.01) && close(slow[99], 0.01), "{slow:?}");
    // Two random sequences from rest at the low and at the middle viscosity, each its own seed.
    let [low, mid, _] = peristalsis_core::paper::VISCOSITIES;
    for (name, viscosity, s) in
        [("fit-low-1004", low, 1004), ("fit-low-1005", low, 1005), ("fit-mid-1014", mid, 1014), ("fit-mid-1015", mid, 1015)]
    {
        let run = coverage.iter().find(|r| r.name == name).expect("a coverage run from rest");
        assert!(run.initial_speed == 0.0 && run.viscosity == viscosity && seed(run) == Some(s), "{run:?}");
    }
}
