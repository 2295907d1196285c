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
