//! The CLI's validation cases: they pass, they are fast, they report what they measured.

use peristalsis_lsm::validation::{ring_breathing, ring_laplace};
use peristalsis_lsm::LsmError;

/// Both cases pass at the default resolution in well under the 2 s budget (release).
#[test]
fn ring_cases_pass_and_are_fast() {
    for report in [ring_breathing(None).unwrap(), ring_laplace(None).unwrap()] {
        eprintln!(
            "{}: error {:.2e} (tol {}), {} particles, {} steps, {:.3} s",
            report.case, report.error, report.tolerance, report.particles, report.steps, report.wall_seconds
        );
        assert!(report.passed(), "{report:?}");
        assert_eq!(report.tolerance, 0.01);
        assert_eq!(report.particles, 25);
        assert!(report.wall_seconds < 2.0);
        assert!(report.details.iter().any(|(k, _)| k.starts_with("measured")));
        assert!(report.details.iter().any(|(k, _)| k.starts_with("analytic")));
    }
    assert_eq!(ring_breathing(None).unwrap().case, "ring-breathing");
    assert_eq!(ring_laplace(None).unwrap().case, "ring-laplace");
}

/// A bad resolution is an error, not a panic.
#[test]
fn bad_resolution_is_an_error() {
    assert!(matches!(ring_laplace(Some(2)), Err(LsmError::TooFew { field: "particles", .. })));
    assert!(matches!(ring_breathing(Some(0)), Err(LsmError::TooFew { .. })));
}
