//! Fitting a [`ReducedModel`] to recorded runs: linear least squares on the one-step
//! predictions (the model is linear in its coefficients, [`super::model`]).
//!
//! Every interval k of every fitted run gives one row: the regressors r_k built from the
//! *recorded* ε, v_COM, wave speed and wave position, and the targets ε_{k+1} and w_k. Before
//! the clock the histories are those of the settled wall (ε = ε_0, w = 0, u = 0), as in a
//! model run. The columns are scaled to unit root-mean-square; with `ridge` = λ > 0 the rows
//! √(λ·n)·I (n the number of rows) are appended (Tikhonov regularisation of the scaled
//! coefficients), and the system is solved by faer's column-pivoted QR. With λ = 0 it is the
//! plain least-squares solution, exact to round-off for data the model form can represent.

use super::model::{ModelForm, ReducedModel};
use super::trace::Trace;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;

/// Why a fit failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FitError {
    /// The form is invalid.
    #[error("model form: {0}")]
    Form(String),
    /// No run to fit.
    #[error("no runs to fit")]
    NoData,
    /// The runs do not share a decision interval or axial pitch.
    #[error("run `{run}`: {what} {found} differs from the first run's {expected}")]
    Mismatch {
        /// The run.
        run: String,
        /// What differs.
        what: &'static str,
        /// Its value.
        found: f64,
        /// The first run's.
        expected: f64,
    },
    /// Fewer rows than coefficients.
    #[error("{rows} samples for {coefficients} coefficients: record more runs or use a smaller form")]
    Underdetermined {
        /// Rows.
        rows: usize,
        /// Coefficients.
        coefficients: usize,
    },
    /// The solution is not finite.
    #[error("the least-squares solution is not finite (the regressors are degenerate)")]
    Singular,
}

/// The one-step rows of a trace: (regressors, ε_{k+1}, w_k) for every interval.
pub fn rows(form: &ModelForm, trace: &Trace) -> Vec<(Vec<f64>, f64, f64)> {
    let s = form.log_viscosity(trace.plan.viscosity);
    let (p, q) = (form.output_lags, form.speed_history());
    let w = trace.com_velocity();
    let strain_at = |i: isize| if i < 0 { trace.strain[0] } else { trace.strain[i as usize] };
    let velocity_at = |i: isize| if i < 0 { 0.0 } else { w[i as usize] };
    let speed_at = |i: isize| if i < 0 { 0.0 } else { trace.wave_speed[i as usize] };
    let mut out = Vec::with_capacity(trace.intervals());
    let (mut strains, mut velocities, mut speeds) = (vec![0.0; p], vec![0.0; p], vec![0.0; q]);
    let mut distance = 0.0;
    for k in 0..trace.intervals() {
        let k = k as isize;
        for j in 0..p {
            strains[j] = strain_at(k - j as isize);
            velocities[j] = velocity_at(k - 1 - j as isize);
        }
        for j in 0..q {
            speeds[j] = speed_at(k - j as isize);
        }
        distance += trace.wave_speed[k as usize] * trace.decision_interval;
        let mut r = Vec::new();
        form.regressors(
            s,
            k as usize,
            &strains,
            &velocities,
            &speeds,
            distance,
            trace.wave_position[k as usize + 1],
            trace.axial_pitch,
            (k + 1) as f64 * trace.decision_interval,
            &mut r,
        );
        out.push((r, trace.strain[k as usize + 1], w[k as usize]));
    }
    out
}

/// Least-squares coefficients of `x · c ≈ y` for the columns of `y`, with the columns of `x`
/// scaled to unit RMS and Tikhonov regularisation `ridge` (module docs).
pub fn least_squares(x: &[Vec<f64>], y: &[Vec<f64>], ridge: f64) -> Result<Vec<Vec<f64>>, FitError> {
    let (n, m) = (x.len(), x.first().map_or(0, Vec::len));
    if n < m || n == 0 {
        return Err(FitError::Underdetermined { rows: n, coefficients: m });
    }
    let scale: Vec<f64> = (0..m)
        .map(|j| {
            let rms = (x.iter().map(|r| r[j] * r[j]).sum::<f64>() / n as f64).sqrt();
            if rms > 0.0 {
                rms
            } else {
                1.0
            }
        })
        .collect();
    let extra = if ridge > 0.0 { m } else { 0 };
    let lambda = (ridge * n as f64).sqrt();
    let a = Mat::from_fn(n + extra, m, |i, j| {
        if i < n {
            x[i][j] / scale[j]
        } else if i - n == j {
            lambda
        } else {
            0.0
        }
    });
    let b = Mat::from_fn(n + extra, y.len(), |i, c| if i < n { y[c][i] } else { 0.0 });
    let solution = a.col_piv_qr().solve_lstsq(&b);
    let out: Vec<Vec<f64>> = (0..y.len()).map(|c| (0..m).map(|j| solution[(j, c)] / scale[j]).collect()).collect();
    if out.iter().flatten().any(|v| !v.is_finite()) {
        return Err(FitError::Singular);
    }
    Ok(out)
}

/// Fits `form` to `traces` (module docs); `ridge` = λ ≥ 0.
pub fn fit(form: &ModelForm, traces: &[&Trace], ridge: f64) -> Result<ReducedModel, FitError> {
    form.validate().map_err(FitError::Form)?;
    let first = traces.first().ok_or(FitError::NoData)?;
    for t in traces {
        for (what, found, expected) in
            [("decision interval", t.decision_interval, first.decision_interval), ("axial pitch", t.axial_pitch, first.axial_pitch)]
        {
            if found != expected {
                return Err(FitError::Mismatch { run: t.plan.name.clone(), what, found, expected });
            }
        }
    }
    let (mut x, mut strain, mut velocity) = (Vec::new(), Vec::new(), Vec::new());
    for t in traces {
        for (r, e, w) in rows(form, t) {
            x.push(r);
            strain.push(e);
            velocity.push(w);
        }
    }
    let coefficients = least_squares(&x, &[strain.clone(), velocity.clone()], ridge)?;
    // The settled strain: a polynomial in s through the runs' first samples, of the form's
    // degree or less where fewer viscosities were recorded.
    let mut viscosities: Vec<f64> = traces.iter().map(|t| t.plan.viscosity).collect();
    viscosities.sort_by(f64::total_cmp);
    viscosities.dedup();
    let degree = form.viscosity_degree.min(viscosities.len() - 1);
    let settled_x: Vec<Vec<f64>> =
        traces.iter().map(|t| (0..=degree).map(|d| form.log_viscosity(t.plan.viscosity).powi(d as i32)).collect()).collect();
    let settled_y: Vec<f64> = traces.iter().map(|t| t.strain[0]).collect();
    let settled = least_squares(&settled_x, &[settled_y], 0.0)?.remove(0);
    let widen = |v: &[f64]| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let pad = 0.25 * (hi - lo);
        (lo - pad, hi + pad)
    };
    let all_strains: Vec<f64> = traces.iter().flat_map(|t| t.strain.iter().copied()).collect();
    let mut coefficients = coefficients.into_iter();
    Ok(ReducedModel {
        form: form.clone(),
        decision_interval: first.decision_interval,
        axial_pitch: first.axial_pitch,
        strain_coefficients: coefficients.next().expect("two outputs"),
        velocity_coefficients: coefficients.next().expect("two outputs"),
        settled_strain: settled,
        strain_range: widen(&all_strains),
        velocity_range: widen(&velocity),
    })
}
