//! The speed–accuracy study (`peristalsis study speed-accuracy`): its `--quick` run
//! writes every output with the documented columns, and its Pareto-front and
//! convergence-order helpers.

use peristalsis_studies::speed_accuracy::{
    convergence_order, pareto_front, run_study, write_outputs, SpeedAccuracyConfig, ANALYTIC_COLUMNS, FIDELITY_COLUMNS, POINT_COLUMNS,
};

fn header(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().next().unwrap_or("").split(',').map(str::to_string).collect()
}

#[test]
fn quick_study_writes_every_output_with_the_documented_columns() {
    let dir = tempfile::tempdir().unwrap();
    let config = SpeedAccuracyConfig::quick();
    let start = std::time::Instant::now();
    let results = run_study(&config, dir.path(), false).unwrap();
    let wall = start.elapsed().as_secs_f64();
    let paths = write_outputs(&config, &results, wall, dir.path()).unwrap();
    for name in [
        "speed_accuracy.csv",
        "points.csv",
        "analytic.csv",
        "speed_accuracy.md",
        "speed_accuracy.json",
        "speed_accuracy.png",
        "speed_accuracy.svg",
        "analytic.png",
        "analytic.svg",
    ] {
        let p = dir.path().join(name);
        assert!(paths.contains(&p), "{name} not among the returned paths");
        assert!(std::fs::metadata(&p).map(|m| m.len() > 0).unwrap_or(false), "{name} missing or empty");
    }
    assert_eq!(header(&dir.path().join("speed_accuracy.csv")), FIDELITY_COLUMNS);
    assert_eq!(header(&dir.path().join("points.csv")), POINT_COLUMNS);
    assert_eq!(header(&dir.path().join("analytic.csv")), ANALYTIC_COLUMNS);
    for (name, n) in
        [("speed_accuracy.csv", FIDELITY_COLUMNS.len()), ("points.csv", POINT_COLUMNS.len()), ("analytic.csv", ANALYTIC_COLUMNS.len())]
    {
        let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
        for line in text.lines() {
            assert_eq!(line.split(',').count(), n, "{name}: {line}");
        }
    }
    // Every fidelity ran every point, and the rows are there.
    let points = config.speeds.len() * config.viscosities.len();
    assert_eq!(results.fidelities.len(), config.fidelities.len());
    for r in &results.fidelities {
        assert!(r.error.is_none(), "{}: {:?}", r.fidelity.label, r.error);
        assert_eq!(r.points.len(), points, "{}", r.fidelity.label);
        assert!(r.points.iter().all(|p| p.particles > 0 && p.steps > 0), "{}: cost not read back", r.fidelity.label);
    }
    let fid_rows = std::fs::read_to_string(dir.path().join("speed_accuracy.csv")).unwrap().lines().count() - 1;
    assert_eq!(fid_rows, config.fidelities.len());
    let point_rows = std::fs::read_to_string(dir.path().join("points.csv")).unwrap().lines().count() - 1;
    assert_eq!(point_rows, config.fidelities.len() * points);
    assert_eq!(results.analytic.len(), config.poiseuille_resolutions.len() + config.pumping_resolutions.len());
    assert!(results.analytic.iter().all(|a| a.error.is_finite() && a.error > 0.0));
    let md = std::fs::read_to_string(dir.path().join("speed_accuracy.md")).unwrap();
    assert!(md.contains("**Fast fidelity.**") && md.contains("Tolerance"), "the choice and its tolerance are stated");
    // The sealed rungs are a section of their own, compared with the sealed paper stand-in:
    // `coarse-3d-sealed` against itself has error exactly 0 (against the paper's wall,
    // `coarse-3d`, it would not), and the sealed channel's reference is not the unsealed one.
    assert!(md.contains("## The paper's wall") && md.contains("## The sealed wall"), "{md}");
    let csv = std::fs::read_to_string(dir.path().join("speed_accuracy.csv")).unwrap();
    let column = FIDELITY_COLUMNS.iter().position(|c| *c == "err_v_com_vs_paper").unwrap();
    let err = |label: &str| -> f64 {
        let line = csv.lines().find(|l| l.starts_with(&format!("{label},"))).unwrap_or_else(|| panic!("{label} row"));
        line.split(',').nth(column).unwrap().parse().unwrap()
    };
    assert_eq!(err("coarse-3d-sealed"), 0.0);
    assert_eq!(err("coarse-3d"), 0.0);
    assert!(err("channel-2d-sealed").is_finite());
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.path().join("speed_accuracy.json")).unwrap()).unwrap();
    assert!(json.get("choice").is_some() && json.get("choice_sealed").is_some(), "a choice per wall model");
    // A rerun reuses the points (no new runs: fast, same values).
    let again = run_study(&config, dir.path(), false).unwrap();
    for (a, b) in results.fidelities.iter().zip(&again.fidelities) {
        let v = |r: &peristalsis_studies::speed_accuracy::FidelityResult| r.points.iter().map(|p| p.point.v_com).collect::<Vec<_>>();
        assert_eq!(v(a), v(b), "{}: rerun changed the points", a.fidelity.label);
    }
}

#[test]
fn pareto_front_on_a_hand_made_set() {
    // (cost, error)
    let points = [
        (1.0, 0.5),      // 0: cheapest: on the front
        (2.0, 0.6),      // 1: dominated by 0
        (3.0, 0.2),      // 2: front
        (3.0, 0.3),      // 3: dominated by 2 (same cost, worse)
        (10.0, 0.05),    // 4: front
        (20.0, 0.05),    // 5: dominated by 4 (same error, dearer)
        (5.0, f64::NAN), // 6: non-finite: never on the front
        (30.0, 0.01),    // 7: front
    ];
    assert_eq!(pareto_front(&points), vec![0, 2, 4, 7]);
    assert_eq!(pareto_front(&[]), Vec::<usize>::new());
    // Duplicates: neither strictly dominates the other, both stay.
    assert_eq!(pareto_front(&[(1.0, 1.0), (1.0, 1.0)]), vec![0, 1]);
}

#[test]
fn convergence_order_recovers_slope_two() {
    let h = [0.1, 0.05, 0.025, 0.0125];
    let e: Vec<f64> = h.iter().map(|h| 3.7 * h * h).collect();
    assert!((convergence_order(&h, &e) - 2.0).abs() < 1e-12);
    let e1: Vec<f64> = h.iter().map(|h| 0.2 * h).collect();
    assert!((convergence_order(&h, &e1) - 1.0).abs() < 1e-12);
    assert!(convergence_order(&[0.1], &[0.01]).is_nan());
}
