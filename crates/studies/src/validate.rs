//! The validation cases (`peristalsis validate`): every analytic case behind one JSON contract
//! (docs/model.md §8).

use anyhow::{bail, Result};
use peristalsis_core::ValidationReport;
use serde_json::{json, Map, Value};

/// What a case may be asked for besides its name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseOptions {
    /// Resolution (particles across the gap / column height / ring size; case-specific).
    pub resolution: Option<usize>,
    /// `peristaltic-pumping` only: `channel` (default) or `tube`.
    pub geometry: Option<String>,
    /// `peristaltic-pumping` only: the wall amplitude ratio φ in [0, 0.9].
    pub amplitude: Option<f64>,
    /// `lammps-paper-scene` only: steps compared (default 500).
    pub steps: Option<u64>,
    /// `lammps-paper-scene` only: where to keep the decks (default: a temporary directory).
    pub out: Option<std::path::PathBuf>,
    /// `sealed-tube`, `ring-reopens`: the full-size case (the paper scene, every viscosity)
    /// instead of the quick CI-sized one.
    pub full: bool,
}

/// Largest `resolution` of a case: ~30× each case's default (30 particles across a plate or
/// along the shear wave, 25 a ring), so a 2D case holds at most ~1e6 particles.
pub const MAX_RESOLUTION: usize = 1000;
/// Most `steps` of the LAMMPS comparison (2000 s of the paper scene).
pub const MAX_STEPS: u64 = 1_000_000;

impl CaseOptions {
    /// Checks the numbers before any case runs; the error names the option and its range.
    pub fn validate(&self) -> Result<()> {
        if let Some(r) = self.resolution.filter(|r| !(1..=MAX_RESOLUTION).contains(r)) {
            bail!("invalid --resolution {r}: valid range [1, {MAX_RESOLUTION}]");
        }
        if let Some(phi) = self.amplitude.filter(|phi| !(0.0..=0.9).contains(phi)) {
            bail!("invalid --amplitude {phi}: valid range [0, 0.9]");
        }
        if let Some(n) = self.steps.filter(|n| !(1..=MAX_STEPS).contains(n)) {
            bail!("invalid --steps {n}: valid range [1, {MAX_STEPS}]");
        }
        Ok(())
    }
}

type CaseFn = fn(&CaseOptions) -> Result<ValidationReport>;

/// A validation case: name, what it checks, runner, whether `all` includes it.
pub struct Case {
    /// Its name on the command line.
    pub name: &'static str,
    /// What it checks, with its tolerance.
    pub about: &'static str,
    run: CaseFn,
    /// Whether `all` runs it.
    pub in_all: bool,
}

impl Case {
    /// Runs the case; the error names it.
    pub fn run(&self, options: &CaseOptions) -> Result<ValidationReport> {
        (self.run)(options).map_err(|e| e.context(format!("validation case `{}`", self.name)))
    }
}

/// Every case, in `--list` order.
pub fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "poiseuille",
            about: "2D Poiseuille start-up vs Morris 1997 series (L2 ≤ 3% at 0.1/0.5 s, ≤ 2% steady); Monaghan effective viscosity",
            run: |o| Ok(peristalsis_sph::validation::poiseuille(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "couette",
            about: "2D Couette start-up vs Morris 1997 series (same tolerances)",
            run: |o| Ok(peristalsis_sph::validation::couette(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "shear-wave",
            about: "3D decaying shear wave: Morris viscosity decay rate within 2%; 3D Monaghan effective viscosity",
            run: |o| Ok(peristalsis_sph::validation::shear_wave(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "hydrostatic",
            about: "2D hydrostatic column: interior pressure within 2% of ρgH",
            run: |o| Ok(peristalsis_sph::validation::hydrostatic(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "peristaltic-pumping",
            about: "prescribed-wall pumping vs Shapiro et al. 1969: channel Θ within 10% at φ = 0.4 and 0.6 (tube: --geometry tube, 15%)",
            run: pumping,
            in_all: true,
        },
        Case {
            name: "ring-laplace",
            about: "spring ring under internal pressure settles at the Laplace-law strain within 1%",
            run: |o| Ok(peristalsis_lsm::validation::ring_laplace(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "ring-breathing",
            about: "free breathing mode of a spring ring: frequency within 1% of ω² = 4(k/m)sin²(π/n)",
            run: |o| Ok(peristalsis_lsm::validation::ring_breathing(o.resolution)?),
            in_all: true,
        },
        Case {
            name: "channel-stretch",
            about: "sealed 2D channel wall under a uniform pressure: transverse displacement within 2% of p·pitch·depth/k_t",
            run: |_| Ok(peristalsis_coupling::validation_sealed::channel_stretch()?),
            in_all: true,
        },
        Case {
            name: "sealed-tube",
            about: "sealed tube under a 10 cm/s wave: zero crossings and no liquid outside the wall (quick: a small tube for 0.5 s; --full: the paper scene, 10 s per viscosity)",
            run: |o| Ok(peristalsis_coupling::validation_sealed::sealed_tube(!o.full)?),
            in_all: true,
        },
        Case {
            name: "ring-reopens",
            about: "sealed tube (sealed defaults: the statics-rule occlusion depth, the sub-pitch section): every ring back within 5% of R for good within 1 s after the section passed it (quick: coarse tube, c0 = 0.5 m/s, 5 and 10 cm/s; --full: the paper scene, 3 viscosities x 1/5/10 cm/s)",
            run: |o| Ok(peristalsis_coupling::validation_sealed::ring_reopens(!o.full)?),
            in_all: true,
        },
        Case {
            name: "lammps-paper-scene",
            about: "paper scene vs LAMMPS at c0 = 0.005/0.05/0.5 m/s: step 1 to round-off (1e-12), observables over --steps (500) within 1% of their range; needs lmp",
            run: lammps_paper_scene,
            in_all: false,
        },
    ]
}

/// The LAMMPS cross-check of the paper scene (finds `lmp` from PERISTALSIS_LAMMPS or PATH).
fn lammps_paper_scene(o: &CaseOptions) -> Result<ValidationReport> {
    use peristalsis_scenarios::lammps::{find_lammps, paper_scene_validation};
    let lmp = find_lammps()?;
    let (dir, temporary) = match &o.out {
        Some(d) => (d.clone(), false),
        None => (std::env::temp_dir().join(format!("peristalsis-lammps-{}", std::process::id())), true),
    };
    let result = paper_scene_validation(o.steps.unwrap_or(500), &lmp, &dir);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    Ok(result?.0)
}

/// The pumping case: one geometry and amplitude, or by default both channel amplitudes
/// (headline = the worse of the two, the other as a check).
fn pumping(o: &CaseOptions) -> Result<ValidationReport> {
    use peristalsis_coupling::pumping::{validate, Geometry};
    let geometry = match o.geometry.as_deref() {
        Some("tube") => Geometry::Tube,
        _ => Geometry::Channel,
    };
    if let Some(phi) = o.amplitude {
        return Ok(validate(geometry, phi, o.resolution)?);
    }
    if geometry == Geometry::Tube {
        return Ok(validate(geometry, 0.4, o.resolution)?);
    }
    let a = validate(geometry, 0.4, o.resolution)?;
    let b = validate(geometry, 0.6, o.resolution)?;
    let (mut head, other) = if a.error >= b.error { (a, b) } else { (b, a) };
    let tag = |r: &ValidationReport| r.details.iter().find(|(k, _)| k == "amplitude").map_or(f64::NAN, |d| d.1);
    let other_phi = tag(&other);
    head.checks.push(peristalsis_core::Check { name: format!("channel_phi{other_phi}"), error: other.error, tolerance: other.tolerance });
    for (k, v) in &other.details {
        head.details.push((format!("{k}_phi{other_phi}"), *v));
    }
    head.particles = head.particles.max(other.particles);
    head.steps += other.steps;
    head.wall_seconds += other.wall_seconds;
    Ok(head)
}

/// One case's report as the JSON object of `validate --json`.
pub fn to_json(r: &ValidationReport) -> Value {
    let mut m = Map::new();
    m.insert("case".into(), json!(r.case));
    m.insert("error".into(), json_number(r.error));
    m.insert("tolerance".into(), json!(r.tolerance));
    m.insert("passed".into(), json!(r.passed()));
    m.insert("particles".into(), json!(r.particles));
    m.insert("steps".into(), json!(r.steps));
    m.insert("wall_seconds".into(), json!(r.wall_seconds));
    for (k, v) in &r.details {
        m.insert(k.clone(), json_number(*v));
    }
    let checks: Vec<Value> = r
        .checks
        .iter()
        .map(|c| json!({"name": c.name, "error": json_number(c.error), "tolerance": c.tolerance, "passed": c.passed()}))
        .collect();
    m.insert("checks".into(), Value::Array(checks));
    Value::Object(m)
}

/// JSON has no NaN or infinity: write those as null rather than produce invalid JSON.
fn json_number(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

/// The header of [`describe`]'s table.
pub fn table_header() -> String {
    format!("{:<20} {:>11} {:>10} {:>7} {:>10} {:>8} {:>9}", "case", "error", "tolerance", "passed", "particles", "steps", "wall [s]")
}

/// One case's report as lines of text under [`table_header`]: the headline, its checks and
/// its details.
pub fn describe(report: &ValidationReport) -> String {
    use std::fmt::Write as _;
    let yes = |passed: bool| if passed { "yes" } else { "NO" };
    let mut s = format!(
        "{:<20} {:>11.3e} {:>10.3e} {:>7} {:>10} {:>8} {:>9.2}\n",
        report.case,
        report.error,
        report.tolerance,
        yes(report.passed()),
        report.particles,
        report.steps,
        report.wall_seconds
    );
    for c in &report.checks {
        let _ = writeln!(s, "  {:<18} {:>11.3e} {:>10.3e} {:>7}", c.name, c.error, c.tolerance, yes(c.passed()));
    }
    for (k, v) in &report.details {
        let _ = writeln!(s, "  {k:<32} {v:.4e}");
    }
    s
}

/// The cases `name` asks for: `all` (every case marked for it) or one case by name.
pub fn select(name: &str) -> Result<Vec<Case>> {
    let all = cases();
    if name == "all" {
        return Ok(all.into_iter().filter(|c| c.in_all).collect());
    }
    let names: Vec<&str> = all.iter().map(|c| c.name).collect();
    let joined = names.join(", ");
    match all.into_iter().find(|c| c.name == name) {
        Some(c) => Ok(vec![c]),
        None => bail!("unknown validation case `{name}`; valid cases: all, {joined}"),
    }
}

/// `peristalsis validate --list`: one line per case, its name, what it checks, and whether
/// `all` runs it.
pub fn list_text() -> String {
    cases().iter().map(|c| format!("{:<22} {}{}\n", c.name, c.about, if c.in_all { "" } else { " (not in `all`)" })).collect()
}

/// Runs the cases `case` selects (a name or `all`), handing each printed block to `print`
/// (a table header first unless `json`; then one table row or one JSON object per case).
/// Returns whether every case passed.
pub fn run_selected(case: &str, options: &CaseOptions, json: bool, mut print: impl FnMut(String)) -> Result<bool> {
    let selected = select(case)?;
    options.validate()?;
    if !json {
        print(format!("{}\n", table_header()));
    }
    let mut ok = true;
    for c in selected {
        let report = c.run(options)?;
        ok &= report.passed();
        print(if json { format!("{}\n", to_json(&report)) } else { describe(&report) });
    }
    Ok(ok)
}
