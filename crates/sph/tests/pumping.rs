//! Prescribed-wall peristaltic pumping against Shapiro, Jaffrin & Weinberg (1969).

use peristalsis_sph::validation::pumping::{self, theta_theory, Geometry, PumpingError, PumpingParameters, WallDensity};

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

/// Θ₀ against values worked out by hand from the closed forms.
#[test]
fn theta_theory_matches_hand_values() {
    // Channel 3φ²/(2 + φ²): φ = 0.4 → 0.48/2.16, φ = 0.6 → 1.08/2.36.
    assert!(close(theta_theory(Geometry::Channel, 0.4), 0.48 / 2.16, 1e-12));
    assert!(close(theta_theory(Geometry::Channel, 0.6), 1.08 / 2.36, 1e-12));
    // Tube φ²(16 − φ²)/(4 + 6φ²): φ = 0.4 → 0.16·15.84/4.96.
    assert!(close(theta_theory(Geometry::Tube, 0.4), 0.16 * 15.84 / 4.96, 1e-12));
    assert_eq!(theta_theory(Geometry::Channel, 0.0), 0.0);
    assert_eq!(theta_theory(Geometry::Tube, 0.0), 0.0);
}

/// The closed forms against the lubrication integrals they come from, by quadrature:
/// tube Θ = ⟨h²⟩ − ⟨h⁻²⟩/⟨h⁻⁴⟩, channel Θ = ⟨h⟩ − ⟨h⁻²⟩/⟨h⁻³⟩ (h in units of a).
#[test]
fn theta_theory_matches_lubrication_integrals() {
    let n = 20_000;
    for phi in [0.1, 0.3, 0.4, 0.6, 0.9] {
        let mean = |k: i32| {
            (0..n).map(|i| (1.0 + phi * (2.0 * std::f64::consts::PI * (i as f64 + 0.5) / n as f64).sin()).powi(k)).sum::<f64>() / n as f64
        };
        let tube = mean(2) - mean(-2) / mean(-4);
        let channel = mean(1) - mean(-2) / mean(-3);
        assert!(close(theta_theory(Geometry::Tube, phi), tube, 1e-9), "tube φ = {phi}");
        assert!(close(theta_theory(Geometry::Channel, phi), channel, 1e-9), "channel φ = {phi}");
    }
}

fn invalid_field(p: &PumpingParameters) -> &'static str {
    match p.validate() {
        Err(PumpingError::InvalidParameter { field, .. }) => field,
        other => panic!("expected an invalid-parameter error, got {other:?}"),
    }
}

/// Every out-of-range parameter is an error naming its field, from `validate` and from `run`
/// (before any simulation).
#[test]
fn invalid_parameters_name_the_field() {
    let base = PumpingParameters::default();
    assert!(base.validate().is_ok());
    assert!(PumpingParameters::new(Geometry::Tube, 0.4).validate().is_ok());
    let cases: [(&str, PumpingParameters); 10] = [
        ("amplitude", PumpingParameters { amplitude: 0.95, ..base }),
        ("amplitude", PumpingParameters { amplitude: -0.1, ..base }),
        ("wavelength_over_radius", PumpingParameters { wavelength_over_radius: 5.0, ..base }),
        ("reynolds", PumpingParameters { reynolds: 0.6, ..base }),
        ("reynolds", PumpingParameters { reynolds: f64::NAN, ..base }),
        ("particles_across", PumpingParameters { particles_across: 2, ..base }),
        ("sound_speed_ratio", PumpingParameters { sound_speed_ratio: 5.0, ..base }),
        ("settling_periods", PumpingParameters { settling_periods: -1.0, ..base }),
        ("averaging_periods", PumpingParameters { averaging_periods: 0.0, ..base }),
        ("wall_density", PumpingParameters { geometry: Geometry::Tube, wall_density: WallDensity::Continuity, ..base }),
    ];
    for (field, p) in cases {
        assert_eq!(invalid_field(&p), field);
        let err = pumping::run(&p).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
    assert!(matches!(
        pumping::validate(Geometry::Channel, 0.4, Some(1)),
        Err(PumpingError::InvalidParameter { field: "particles_across", .. })
    ));
}

fn check_case(geometry: Geometry, amplitude: f64, resolution: Option<usize>) {
    let report = pumping::validate(geometry, amplitude, resolution).unwrap();
    let detail = |name: &str| report.details.iter().find(|(n, _)| n == name).map(|(_, v)| *v).unwrap();
    println!(
        "{:?} φ = {amplitude}: Θ = {:.4}, Θ₀ = {:.4}, error {:.4} (tolerance {}), {} particles, {} steps, {:.1} s",
        geometry,
        detail("theta"),
        detail("theta_theory"),
        report.error,
        report.tolerance,
        report.particles,
        report.steps,
        report.wall_seconds
    );
    assert_eq!(report.case, "peristaltic-pumping");
    assert_eq!(detail("geometry"), geometry.dimension() as f64);
    assert_eq!(detail("amplitude"), amplitude);
    assert!(detail("reynolds") <= 0.5 && detail("wavelength_over_radius") >= 10.0);
    // No fluid particle outside the wall, at the end or at any sample time (stricter than
    // the case's own 0.5% check; measured 0 for both geometries with summation densities).
    for name in ["escaped_particles", "escaped_peak"] {
        assert_eq!(detail(name), 0.0, "fluid leaked through the wall: {name} = {}", detail(name));
    }
    // The fluid's volume stays what it was (the conduit's volume is constant): it grew by
    // 0.5% in 0.16 periods and 2.4% in 0.3 when the tube leaked with integrated densities;
    // with summation it moved by at most 0.41% (tube, 6 per a), so 1% has 2.4x margin.
    assert!(detail("volume_deviation_max") < 0.01, "fluid volume strayed by {}", detail("volume_deviation_max"));
    assert!(report.passed(), "error {} above tolerance {} or a failed check", report.error, report.tolerance);
}

// Tolerances (10% channel, 15% tube) budget the O((2πa/λ)²) long-wave and O(Re) inertia
// corrections at λ = 10a, Re = 0.5 that the Stokes theory omits, the compressibility at
// c₀ = 40c and the resolution of the throat. Measured at the defaults (12 spacings per a,
// background pressure 0.05ρ₀c₀², summed fluid density): +6.7% (φ = 0.4) and +0.3% (φ = 0.6);
// with integrated densities +6.7% and +0.04%, and without the background pressure −2.8% and
// −1.7%, so the spread is the method's, not noise. Tube: −1.1% at 6 spacings per a, −0.5% at 8.
//
// The channel runs by default at 6 spacings per a (1.1k particles, 4.6k steps, ~4 CPU-s
// each on one thread; 12 per a has 3.3x the particles and twice the steps): the same 10% holds there because the error is the method's
// long-wave and inertia terms, not the resolution's. Measured (`peristalsis validate
// peristaltic-pumping --amplitude φ --resolution n`): φ = 0.4 +5.4% (6 per a), +7.3% (8),
// +6.7% (12); φ = 0.6 −0.9%, +0.003%, +0.3%, with no fluid outside the wall and the fluid
// volume within 0.45% (6 per a) of its start. At φ = 0.6 the throat is 2.4 spacings wide at
// 6 per a and the error still within 1%; the full-size runs are ignored below.

/// Planar channel at φ = 0.4, 6 spacings per a (1.1k particles, 4.6k steps).
#[test]
fn channel_pumping_at_amplitude_0_4_coarse() {
    check_case(Geometry::Channel, 0.4, Some(6));
}

/// Planar channel at φ = 0.6, where the throat is 0.4a wide, 6 spacings per a.
#[test]
fn channel_pumping_at_amplitude_0_6_coarse() {
    check_case(Geometry::Channel, 0.6, Some(6));
}

/// Planar channel at φ = 0.4 at the default 12 spacings per a (3.6k particles, 9.1k steps,
/// ~30 CPU-s in release: run with `--ignored`; `peristalsis validate peristaltic-pumping`
/// runs it too). Measured +6.7%.
#[test]
#[ignore = "full size: ~30 CPU-s"]
fn channel_pumping_at_amplitude_0_4() {
    check_case(Geometry::Channel, 0.4, None);
}

/// Planar channel at φ = 0.6 at the default 12 spacings per a (as above). Measured +0.3%.
#[test]
#[ignore = "full size: ~30 CPU-s"]
fn channel_pumping_at_amplitude_0_6() {
    check_case(Geometry::Channel, 0.6, None);
}

/// Axisymmetric tube at φ = 0.4, coarse: 4 spacings per a (3D, 7.6k particles, 3.0k steps,
/// ~70 CPU-s on one thread). Measured: Θ = 0.4932 against Θ₀ = 0.5110 (−3.5%, against −1.1%
/// at 6 per a and −0.5% at 8: the resolution error of the throat, 2.4 spacings wide here,
/// grows as the lattice coarsens, and the 15% budget keeps 4x margin), no fluid outside the wall, volume
/// within 0.42% of its start (the 1% check keeps 2.4x margin).
#[test]
fn tube_pumping_at_amplitude_0_4_coarse() {
    check_case(Geometry::Tube, 0.4, Some(4));
}

/// Axisymmetric tube at φ = 0.4, 6 spacings per a (3D, ~16k particles, ~4.6k steps, several
/// CPU-minutes in release: run with `--ignored`). Measured: Θ = 0.5055 against Θ₀ = 0.5110
/// (−1.1%), no fluid outside the wall, volume within 0.41% of its start.
#[test]
#[ignore = "6 spacings per a: several CPU-minutes"]
fn tube_pumping_at_amplitude_0_4_six_per_radius() {
    check_case(Geometry::Tube, 0.4, Some(6));
}

/// Axisymmetric tube at φ = 0.4 at the default 8 spacings per a (3D, ~37k particles, ~6k
/// steps, ~5 minutes in release on 2 cores: run with `--ignored`). Measured: Θ = 0.5086
/// against Θ₀ = 0.5110 (−0.5%), no fluid outside the wall, fluid volume within 0.47% of its start; 318–340 s.
#[test]
#[ignore = "full size: ~5 minutes on 2 cores"]
fn tube_pumping_at_amplitude_0_4() {
    check_case(Geometry::Tube, 0.4, None);
}
