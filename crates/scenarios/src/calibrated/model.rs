//! The reduced-order model of the paper scene: the receiving segment's mean strain ε and the
//! luminal content's v_COM as a nonlinear response to the wave-speed history (optionally
//! autoregressive), with the viscosity as an input.
//!
//! # The model
//!
//! Time is counted in decision intervals Δt (0.1 s). Sample `k` is the state at decision `k`;
//! u_k is the wave speed during interval k (after decision k's action), w_k the content's
//! v_COM over that interval, x_k the wave front's position. With s = log10(μ/μ_ref) and the
//! regressor vector
//!
//! ```text
//! r_k = [ε_k … ε_{k−p+1},  w_{k−1} … w_{k−p},  φ_1(u_{k−j}) … φ_{K−1}(u_{k−j}) (j = 0 … q−1),
//!        χ_1(ū_{n,k}) … χ_{L−1}(ū_{n,k}) (n ∈ windows),  ψ_1(d_k) … ψ_{J−1}(d_k),
//!        τ_1(θ_{k+1}) … τ_{I−1}(θ_{k+1}),
//!        cos 2πm·x_{k+1}/h, sin 2πm·x_{k+1}/h (m = 1 … M),  δ_{k,0} … δ_{k,N−1},  1]
//! ```
//!
//! (p output lags, 0 for a model of the wave history alone, whose free run is its one-step
//! prediction and so cannot accumulate its own errors; q input lags; ū_{n,k} the wave's mean
//! speed over the last n intervals, u = 0 before the clock, in the hat basis χ of the window
//! knots: how long the wave has dwelt near the receiving segment, the memory of a wall whose
//! rings, once pulled in, stay in; θ_{k+1} = (k+1)Δt the time since the actuator's force
//! switched on, in the hat basis τ of the time knots: the wall's answer to that step;
//! φ_i the piecewise-linear "hat" functions on the speed knots
//! t_0 < … < t_{K−1}, of which φ_0 is left out because Σφ_i = 1 duplicates the constant; ψ_i
//! the hat functions on the distance knots of d_k = Σ_{i≤k} u_i·Δt, the distance the wave has
//! travelled since the clock started: the paper's wall does not reopen a ring it closed
//! (docs/model.md §1.4), so how far the wave has gone stands for how much of the tube it has
//! left collapsed, the slow loss of transport of a fast wave that no short lag carries; h the
//! axial pitch, so the cos/sin terms are the actuator's ring-step ripple: its section advances
//! by whole rings; δ_{k,i} = 1 at interval i of the run and 0 elsewhere, the onset terms: the
//! wall's answer to the actuator's force switching on after settling, a transient no speed
//! history explains), the model is linear in its coefficients:
//!
//! ```text
//! ε_{k+1} = Σ_d s^d · a_dᵀ r_k,        w_k = Σ_d s^d · b_dᵀ r_k,        d = 0 … D.
//! ```
//!
//! With p ≥ 1 this is a Hammerstein-type NARX model (Billings, *Nonlinear System
//! Identification*, Wiley 2013, ch. 2–3): a static nonlinearity of the input (the hat bases)
//! feeding linear dynamics; with p = 0 its nonlinear finite-impulse-response special case. Every
//! coefficient is a polynomial of degree D in log viscosity. Its coefficients are the
//! least-squares solution over the fitted runs' one-step predictions ([`super::fit`]).
//!
//! A run of the model starts from the settled strain ε_0(s) (a polynomial in s fitted to the
//! runs' first samples), w = 0 and u = 0 before the clock starts (the wave was at rest while
//! the wall settled), and feeds its own predictions back (where p ≥ 1); each prediction is
//! clamped to the range the fitted runs spanned (widened by a quarter of its width on either side), so that a
//! wave-speed history unlike any fitted one cannot drive the model to unphysical strains.

use serde::{Deserialize, Serialize};

/// The structure of a model: which regressors, how many lags.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelForm {
    /// Lags p of each output (ε and v_COM) in the regressors; 0 = none (a model of the wave
    /// history alone).
    pub output_lags: usize,
    /// Lags q of the wave speed's hat basis; ≥ 1.
    pub input_lags: usize,
    /// Knots of the wave speed's hat basis, m/s, increasing, at least two.
    pub speed_knots: Vec<f64>,
    /// Reference viscosity μ_ref of s = log10(μ/μ_ref), Pa·s.
    pub viscosity_reference: f64,
    /// Degree D of the coefficients' polynomial in s.
    pub viscosity_degree: usize,
    /// Knots of the travelled distance's hat basis, m, increasing (empty: no distance terms).
    pub distance_knots: Vec<f64>,
    /// Harmonics M of the ring-step ripple (0 = none).
    pub ripple_harmonics: usize,
    /// Onset terms N: one indicator for each of the first N intervals of a run (0 = none).
    pub onset_terms: usize,
    /// Windows n of the wave's mean speed, decisions, each ≥ 1 (empty: none).
    pub speed_windows: Vec<usize>,
    /// Knots of the windowed mean speeds' hat basis, m/s, increasing, at least two where there
    /// are windows.
    pub window_knots: Vec<f64>,
    /// Knots of the elapsed time's hat basis, s, increasing (empty: no time terms).
    pub time_knots: Vec<f64>,
}

impl ModelForm {
    /// Regressors per viscosity term.
    pub fn regressors_per_term(&self) -> usize {
        2 * self.output_lags
            + self.input_lags * (self.speed_knots.len() - 1)
            + self.window_terms()
            + self.distance_terms()
            + self.time_terms()
            + 2 * self.ripple_harmonics
            + self.onset_terms
            + 1
    }

    /// Distance terms J − 1 (0 without distance knots).
    pub fn distance_terms(&self) -> usize {
        self.distance_knots.len().saturating_sub(1)
    }

    /// Windowed mean-speed terms: (L − 1) per window (0 without windows).
    pub fn window_terms(&self) -> usize {
        self.speed_windows.len() * self.window_knots.len().saturating_sub(1)
    }

    /// Elapsed-time terms I − 1 (0 without time knots).
    pub fn time_terms(&self) -> usize {
        self.time_knots.len().saturating_sub(1)
    }

    /// The wave speeds a step's regressors read: u_k, u_{k−1}, … as far back as the input lags
    /// and the longest window reach.
    pub fn speed_history(&self) -> usize {
        self.speed_windows.iter().copied().fold(self.input_lags, usize::max)
    }

    /// Coefficients of one output: regressors per term × (D + 1).
    pub fn coefficients(&self) -> usize {
        self.regressors_per_term() * (self.viscosity_degree + 1)
    }

    /// Checks the form; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.input_lags == 0 {
            return Err("input_lags = 0: must be at least 1".into());
        }
        if self.speed_knots.len() < 2
            || self.speed_knots.windows(2).any(|w| w[1] <= w[0])
            || self.speed_knots.iter().any(|v| !v.is_finite())
        {
            return Err(format!("speed_knots = {:?}: need at least two finite, increasing speeds (m/s)", self.speed_knots));
        }
        let increasing = |v: &[f64]| v.windows(2).all(|w| w[1] > w[0]) && v.iter().all(|x| x.is_finite());
        if self.distance_knots.len() == 1 || !increasing(&self.distance_knots) {
            return Err(format!("distance_knots = {:?}: need none, or at least two finite, increasing distances (m)", self.distance_knots));
        }
        if self.time_knots.len() == 1 || !increasing(&self.time_knots) {
            return Err(format!("time_knots = {:?}: need none, or at least two finite, increasing times (s)", self.time_knots));
        }
        if self.speed_windows.contains(&0) {
            return Err(format!("speed_windows = {:?}: every window must be at least 1 decision", self.speed_windows));
        }
        if !self.speed_windows.is_empty() && (self.window_knots.len() < 2 || !increasing(&self.window_knots)) {
            return Err(format!(
                "window_knots = {:?}: with speed windows, need at least two finite, increasing speeds (m/s)",
                self.window_knots
            ));
        }
        if !(self.viscosity_reference.is_finite() && self.viscosity_reference > 0.0) {
            return Err(format!("viscosity_reference = {}: must be a positive viscosity (Pa·s)", self.viscosity_reference));
        }
        Ok(())
    }

    /// s = log10(μ/μ_ref).
    pub fn log_viscosity(&self, viscosity: f64) -> f64 {
        (viscosity / self.viscosity_reference).log10()
    }

    /// Writes the hat basis φ_1 … φ_{K−1} on knots `t` of `u` (clamped to the knots' range) to `out`.
    fn hats(t: &[f64], u: f64, out: &mut [f64]) {
        out.fill(0.0);
        let u = u.clamp(t[0], t[t.len() - 1]);
        let i = t.windows(2).position(|w| u <= w[1]).unwrap_or(t.len() - 2);
        let f = (u - t[i]) / (t[i + 1] - t[i]);
        if i >= 1 {
            out[i - 1] = 1.0 - f;
        }
        out[i] = f;
    }

    /// The regressors of one step (module docs): `strains[0]` = ε_k, `strains[1]` = ε_{k−1}, …;
    /// `velocities[0]` = w_{k−1}, …; `speeds[0]` = u_k, … ([`Self::speed_history`] of them, 0
    /// before the clock); `distance` = d_k; `position` = x_{k+1}; `pitch` = h; `step` = k;
    /// `elapsed` = t_{k+1}, s. The whole vector, with every viscosity term, is written to `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn regressors(
        &self,
        s: f64,
        step: usize,
        strains: &[f64],
        velocities: &[f64],
        speeds: &[f64],
        distance: f64,
        position: f64,
        pitch: f64,
        elapsed: f64,
        out: &mut Vec<f64>,
    ) {
        let n = self.regressors_per_term();
        out.clear();
        out.resize(n * (self.viscosity_degree + 1), 0.0);
        let (p, q, k) = (self.output_lags, self.input_lags, self.speed_knots.len() - 1);
        out[..p].copy_from_slice(&strains[..p]);
        out[p..2 * p].copy_from_slice(&velocities[..p]);
        for j in 0..q {
            let at = 2 * p + j * k;
            Self::hats(&self.speed_knots, speeds[j], &mut out[at..at + k]);
        }
        let mut at = 2 * p + q * k;
        let kw = self.window_knots.len().saturating_sub(1);
        for &n in &self.speed_windows {
            let mean = speeds[..n].iter().sum::<f64>() / n as f64;
            Self::hats(&self.window_knots, mean, &mut out[at..at + kw]);
            at += kw;
        }
        let jd = self.distance_terms();
        if jd > 0 {
            Self::hats(&self.distance_knots, distance, &mut out[at..at + jd]);
            at += jd;
        }
        let jt = self.time_terms();
        if jt > 0 {
            Self::hats(&self.time_knots, elapsed, &mut out[at..at + jt]);
            at += jt;
        }
        for m in 0..self.ripple_harmonics {
            let phase = std::f64::consts::TAU * (m + 1) as f64 * position / pitch;
            out[at + 2 * m] = phase.cos();
            out[at + 2 * m + 1] = phase.sin();
        }
        if step < self.onset_terms {
            out[at + 2 * self.ripple_harmonics + step] = 1.0;
        }
        out[n - 1] = 1.0;
        let mut power = 1.0;
        for d in 1..=self.viscosity_degree {
            power *= s;
            for i in 0..n {
                out[d * n + i] = out[i] * power;
            }
        }
    }
}

/// A fitted model: its form, coefficients and the ranges it was fitted over.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReducedModel {
    /// The structure.
    pub form: ModelForm,
    /// Decision interval Δt of the samples, s.
    pub decision_interval: f64,
    /// Axial pitch h of the rings, m.
    pub axial_pitch: f64,
    /// Coefficients of ε_{k+1} (module docs), [`ModelForm::coefficients`] of them.
    pub strain_coefficients: Vec<f64>,
    /// Coefficients of w_k, m/s per regressor unit.
    pub velocity_coefficients: Vec<f64>,
    /// The settled strain ε_0 as a polynomial in s, lowest degree first.
    pub settled_strain: Vec<f64>,
    /// Range of ε a prediction is clamped to.
    pub strain_range: (f64, f64),
    /// Range of v_COM a prediction is clamped to, m/s.
    pub velocity_range: (f64, f64),
}

/// The state of a model run: the histories the regressors read.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelState {
    s: f64,
    strains: Vec<f64>,
    velocities: Vec<f64>,
    speeds: Vec<f64>,
    position: f64,
    distance: f64,
    step: usize,
    regressors: Vec<f64>,
}

impl ModelState {
    /// ε now (the last sample).
    pub fn strain(&self) -> f64 {
        self.strains[0]
    }

    /// v_COM over the last interval, m/s (0 before the first).
    pub fn velocity(&self) -> f64 {
        self.velocities[0]
    }

    /// The wave front's position, m.
    pub fn position(&self) -> f64 {
        self.position
    }
}

fn polynomial(coefficients: &[f64], s: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, c| acc * s + c)
}

fn push_front(history: &mut [f64], value: f64) {
    history.rotate_right(1);
    history[0] = value;
}

impl ReducedModel {
    /// The state at the start of the clock for `viscosity` (Pa·s): settled strain, content at
    /// rest, wave at rest before the clock and at x_c = 0.
    pub fn start(&self, viscosity: f64) -> ModelState {
        let s = self.form.log_viscosity(viscosity);
        let p = self.form.output_lags;
        let epsilon = polynomial(&self.settled_strain, s).clamp(self.strain_range.0, self.strain_range.1);
        ModelState {
            s,
            // One sample at least: the state reports ε and w now even without output lags.
            strains: vec![epsilon; p.max(1)],
            velocities: vec![0.0; p.max(1)],
            speeds: vec![0.0; self.form.speed_history()],
            position: 0.0,
            distance: 0.0,
            step: 0,
            regressors: Vec::with_capacity(self.form.coefficients()),
        }
    }

    /// Advances one decision interval at wave speed `speed` (m/s); returns the content's
    /// v_COM over the interval, m/s.
    pub fn advance(&self, state: &mut ModelState, speed: f64) -> f64 {
        push_front(&mut state.speeds, speed);
        let next_position = state.position + speed * self.decision_interval;
        state.distance += speed * self.decision_interval;
        let mut r = std::mem::take(&mut state.regressors);
        self.form.regressors(
            state.s,
            state.step,
            &state.strains,
            &state.velocities,
            &state.speeds,
            state.distance,
            next_position,
            self.axial_pitch,
            (state.step + 1) as f64 * self.decision_interval,
            &mut r,
        );
        let dot = |c: &[f64]| c.iter().zip(&r).map(|(a, b)| a * b).sum::<f64>();
        let epsilon = dot(&self.strain_coefficients).clamp(self.strain_range.0, self.strain_range.1);
        let w = dot(&self.velocity_coefficients).clamp(self.velocity_range.0, self.velocity_range.1);
        state.regressors = r;
        push_front(&mut state.strains, epsilon);
        push_front(&mut state.velocities, w);
        state.position = next_position;
        state.step += 1;
        w
    }

    /// A whole run: ε at every sample (one more than `speeds`) and v_COM over every interval.
    pub fn simulate(&self, viscosity: f64, speeds: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut state = self.start(viscosity);
        let mut strain = vec![state.strain()];
        let mut velocity = Vec::with_capacity(speeds.len());
        for &u in speeds {
            velocity.push(self.advance(&mut state, u));
            strain.push(state.strain());
        }
        (strain, velocity)
    }

    /// Checks the coefficient counts and ranges against the form; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        self.form.validate().map_err(|e| format!("form: {e}"))?;
        let n = self.form.coefficients();
        for (field, c) in [("strain_coefficients", &self.strain_coefficients), ("velocity_coefficients", &self.velocity_coefficients)] {
            if c.len() != n {
                return Err(format!("{field}: {} values, the form needs {n}", c.len()));
            }
            if c.iter().any(|v| !v.is_finite()) {
                return Err(format!("{field}: not all finite"));
            }
        }
        if self.settled_strain.is_empty() {
            return Err("settled_strain: empty".into());
        }
        if !(self.decision_interval.is_finite() && self.decision_interval > 0.0) {
            return Err(format!("decision_interval = {}: must be positive (s)", self.decision_interval));
        }
        if !(self.axial_pitch.is_finite() && self.axial_pitch > 0.0) {
            return Err(format!("axial_pitch = {}: must be positive (m)", self.axial_pitch));
        }
        for (field, (lo, hi)) in [("strain_range", self.strain_range), ("velocity_range", self.velocity_range)] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("{field} = ({lo}, {hi}): need finite lo ≤ hi"));
            }
        }
        Ok(())
    }
}
