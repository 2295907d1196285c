//! Explicit velocity-Verlet integration of the membrane alone.
//!
//! ```text
//! v(n+½) = v(n)(1 − γdt/2) + (dt/2) a(n)
//! x(n+1) = x(n) + dt v(n+½)
//! v(n+1) = [v(n+½) + (dt/2) a(n+1)] / (1 + γdt/2)
//! ```
//! With γ = 0 this is the symplectic velocity Verlet (Swope et al. 1982): energy errors stay
//! bounded, O((ω dt)²), instead of drifting. The damping term (mass-proportional, rate γ) is
//! split half explicit, half implicit so that it stays stable for any γdt < 2; it is there to
//! settle a membrane to equilibrium (Laplace tests), not as a physical model.
//! The scheme is stable only for `dt < 2/ω_max` (docs/model.md §6): past that a bond's stretch
//! grows geometrically, which the state check reports as [`StepError::Runaway`].

use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{at_least, non_negative, positive, stretch_limit, LsmError, StepError};
use crate::membrane::Membrane;
use crate::network::SpringNetwork;
use crate::spring::SpringLaw;
use crate::MembraneIntegrator;

/// Parameters of [`VelocityVerlet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VerletParameters {
    /// Time step dt, s. Default 2e-3 (paper). Valid: positive, and below the explicit
    /// stability limit unless `enforce_stability_limit` is off.
    pub time_step: f64,
    /// Mass-proportional damping rate γ, 1/s (force −γ m v). Default 0. Valid: ≥ 0 and
    /// γ·dt < 2.
    pub damping_rate: f64,
    /// A bond longer than `max_stretch` × its rest length stops the run with
    /// [`StepError::Runaway`]. Default 10. Valid: > 1.
    pub max_stretch: f64,
    /// Steps between state checks (non-finite values, runaway stretch). Default 1. Valid: ≥ 1.
    pub check_interval: u64,
    /// Refuse a time step above [`SpringNetwork::explicit_time_step_limit`]. Default true.
    pub enforce_stability_limit: bool,
}

impl Default for VerletParameters {
    fn default() -> Self {
        Self {
            time_step: peristalsis_core::paper::TIME_STEP,
            damping_rate: 0.0,
            max_stretch: 10.0,
            check_interval: 1,
            enforce_stability_limit: true,
        }
    }
}

impl VerletParameters {
    /// Checks the ranges that do not depend on the membrane.
    pub fn validate(&self) -> Result<(), LsmError> {
        positive("time_step", self.time_step)?;
        non_negative("damping_rate", self.damping_rate)?;
        if self.damping_rate * self.time_step >= 2.0 {
            return Err(LsmError::Invalid { field: "damping_rate", value: self.damping_rate, limit: "below 2/time_step" });
        }
        stretch_limit(self.max_stretch)?;
        at_least("check_interval", self.check_interval as usize, 1)
    }
}

/// Stops on a non-finite position/velocity or a bond stretched past `max_stretch`.
pub(crate) fn check_state<const D: usize>(membrane: &Membrane<D>, step: u64, max_stretch: f64) -> Result<(), StepError> {
    for p in 0..membrane.len() {
        let finite = membrane.positions[p].iter().chain(membrane.velocities[p].iter()).all(|c| c.is_finite());
        if !finite {
            return Err(StepError::NonFinite { step, particle: p });
        }
    }
    let mut worst = (1.0, usize::MAX);
    for b in &membrane.bonds {
        let s = membrane.separation(b.i, b.j).norm() / b.rest_length;
        if s > worst.0 {
            worst = (s, b.i);
        }
    }
    if worst.0 > max_stretch {
        return Err(StepError::Runaway { step, particle: worst.1, stretch: worst.0, limit: max_stretch });
    }
    Ok(())
}

/// Clears `accelerations` and adds those of the network (if given) and the external terms.
pub(crate) fn sum_accelerations<const D: usize, L: SpringLaw>(
    membrane: &Membrane<D>,
    network: Option<&SpringNetwork<L>>,
    external: &[&dyn ForceTerm<D, Membrane<D>>],
    accelerations: &mut [Vector<D>],
) {
    accelerations.iter_mut().for_each(|a| *a = Vector::<D>::zeros());
    if let Some(network) = network {
        network.add_accelerations(membrane, accelerations);
    }
    for term in external {
        term.add_accelerations(membrane, accelerations);
    }
}

/// The explicit integrator. Holds the accelerations of the last step (scratch, not state).
#[derive(Debug, Clone)]
pub struct VelocityVerlet<const D: usize> {
    params: VerletParameters,
    accelerations: Vec<Vector<D>>,
    primed: bool,
}

impl<const D: usize> VelocityVerlet<D> {
    /// An integrator for `membrane`, validating the parameters and (unless disabled) the time
    /// step against the network's stability limit.
    pub fn new<L: SpringLaw>(params: VerletParameters, membrane: &Membrane<D>, network: &SpringNetwork<L>) -> Result<Self, LsmError> {
        params.validate()?;
        if params.enforce_stability_limit {
            let limit = network.explicit_time_step_limit(membrane);
            if params.time_step >= limit {
                return Err(LsmError::TimeStepAboveLimit { field: "time_step", dt: params.time_step, limit });
            }
        }
        Ok(Self { params, accelerations: vec![Vector::<D>::zeros(); membrane.len()], primed: false })
    }

    /// The parameters.
    pub fn parameters(&self) -> &VerletParameters {
        &self.params
    }

    /// Forgets the cached accelerations: call after changing the membrane between steps
    /// (positions edited, forces changed), so the next step recomputes them.
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// Advances the membrane by one step under the network and the `external` force terms
    /// (e.g. [`crate::UniformPressure`]).
    pub fn step<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) -> Result<(), StepError> {
        let step = membrane.steps + 1;
        if self.accelerations.len() != membrane.len() {
            return Err(StepError::SizeMismatch { step, expected: self.accelerations.len(), particles: membrane.len() });
        }
        if !self.primed {
            sum_accelerations(membrane, Some(network), external, &mut self.accelerations);
            self.primed = true;
        }
        let dt = self.params.time_step;
        let half = 0.5 * dt;
        let damp = 1.0 - self.params.damping_rate * half;
        for ((x, v), a) in membrane.positions.iter_mut().zip(membrane.velocities.iter_mut()).zip(&self.accelerations) {
            *v = *v * damp + a * half;
            *x += *v * dt;
        }
        membrane.wrap_positions();
        sum_accelerations(membrane, Some(network), external, &mut self.accelerations);
        let undamp = 1.0 / (1.0 + self.params.damping_rate * half);
        for (v, a) in membrane.velocities.iter_mut().zip(&self.accelerations) {
            *v = (*v + a * half) * undamp;
        }
        membrane.time += dt;
        membrane.steps = step;
        if step % self.params.check_interval == 0 {
            check_state(membrane, step, self.params.max_stretch)?;
        }
        Ok(())
    }
}

impl<const D: usize> MembraneIntegrator<D> for VelocityVerlet<D> {
    fn advance<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) -> Result<(), StepError> {
        self.step(membrane, network, external)
    }
}
