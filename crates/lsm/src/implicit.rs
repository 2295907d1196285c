//! Implicit (backward-Euler) integration of the spring network, for stiff membranes or time
//! steps past the explicit limit.
//!
//! Backward Euler for the new positions `y = x(n+1)`, with `v(n+1) = (y − x(n))/dt`:
//!
//! ```text
//! g(y) = (1 + γdt) M (y − x(n)) − dt M v(n) − dt² F(y) = 0
//! ```
//!
//! Newton's method from `y₀ = x(n)` solves `[(1 + γdt) M − dt² K(y_k)] δ = −g(y_k)`,
//! `y_{k+1} = y_k + δ`, with `K = ∂F/∂x` the spring stiffness (sparse, `D×D` blocks per
//! bond). One iteration (the default) is the linearised step of Baraff & Witkin (1998,
//! "Large steps in cloth simulation"): the forces are linearised at the current state. The
//! system is solved by faer's sparse Cholesky (`LLᵀ`) with the symbolic factorisation cached
//! while the bond list is unchanged, or by sparse LU. For Cholesky the compressive part of the
//! geometric stiffness is dropped so that the matrix stays positive definite (Choi & Ko 2002).
//! Bending and external force terms enter the residual but not the matrix (treated explicitly).
//! Backward Euler is unconditionally stable for the linearised springs and dissipates energy
//! (numerical damping ∝ ω dt), so use it where stability matters more than oscillation accuracy.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu, SymbolicLlt, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Mat, Side};
use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{at_least, non_negative, positive, stretch_limit, LsmError, StepError};
use crate::membrane::Membrane;
use crate::network::SpringNetwork;
use crate::spring::SpringLaw;
use crate::verlet::{check_state, sum_accelerations};
use crate::MembraneIntegrator;

/// Which sparse factorisation solves the Newton system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinearSolver {
    /// Sparse Cholesky `LLᵀ` (SPD matrix: the compressive geometric stiffness is dropped).
    Cholesky,
    /// Sparse LU with partial pivoting (full Jacobian, compressive geometric stiffness kept).
    Lu,
}

/// Parameters of [`BackwardEuler`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImplicitParameters {
    /// Time step dt, s. Default 2e-3. Valid: positive (no stability limit).
    pub time_step: f64,
    /// Mass-proportional damping rate γ, 1/s. Default 0. Valid: ≥ 0.
    pub damping_rate: f64,
    /// Most Newton iterations per step; 1 = linearised backward Euler. Default 1. Valid: ≥ 1.
    pub newton_iterations: usize,
    /// Newton stops when the largest position increment is below this fraction of the
    /// shortest rest length. Default 1e-10. Valid: positive.
    pub newton_tolerance: f64,
    /// A bond longer than this × its rest length stops the run. Default 10. Valid: > 1.
    pub max_stretch: f64,
    /// Factorisation. Default Cholesky.
    pub solver: LinearSolver,
}

impl Default for ImplicitParameters {
    fn default() -> Self {
        Self {
            time_step: peristalsis_core::paper::TIME_STEP,
            damping_rate: 0.0,
            newton_iterations: 1,
            newton_tolerance: 1e-10,
            max_stretch: 10.0,
            solver: LinearSolver::Cholesky,
        }
    }
}

impl ImplicitParameters {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LsmError> {
        positive("time_step", self.time_step)?;
        non_negative("damping_rate", self.damping_rate)?;
        at_least("newton_iterations", self.newton_iterations, 1)?;
        positive("newton_tolerance", self.newton_tolerance)?;
        stretch_limit(self.max_stretch)?;
        Ok(())
    }
}

/// What one implicit step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImplicitStepStats {
    /// Newton iterations taken.
    pub newton_iterations: usize,
    /// Largest position increment of the last iteration, m.
    pub last_increment: f64,
}

#[derive(Debug, Clone)]
enum Symbolic {
    Cholesky(SymbolicLlt<usize>),
    Lu(SymbolicLu<usize>),
}

/// The matrix pattern of one bond list: its symbolic structure, the order of the entries in
/// it, and the symbolic factorisation.
#[derive(Debug, Clone)]
struct Pattern {
    key: u64,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    factor: Symbolic,
}

/// The implicit integrator; holds the cached symbolic factorisation and scratch arrays.
#[derive(Debug, Clone)]
pub struct BackwardEuler<const D: usize> {
    params: ImplicitParameters,
    pattern: Option<Pattern>,
    values: Vec<f64>,
    start: Vec<Vector<D>>,
    start_velocities: Vec<Vector<D>>,
    displacement: Vec<Vector<D>>,
    forces: Vec<Vector<D>>,
    accelerations: Vec<Vector<D>>,
}

fn pattern_key<const D: usize>(membrane: &Membrane<D>) -> u64 {
    let mut h = DefaultHasher::new();
    (membrane.len(), D).hash(&mut h);
    for b in &membrane.bonds {
        (b.i, b.j).hash(&mut h);
    }
    h.finish()
}

impl<const D: usize> BackwardEuler<D> {
    /// An implicit integrator with validated parameters.
    pub fn new(params: ImplicitParameters) -> Result<Self, LsmError> {
        params.validate()?;
        Ok(Self {
            params,
            pattern: None,
            values: Vec::new(),
            start: Vec::new(),
            start_velocities: Vec::new(),
            displacement: Vec::new(),
            forces: Vec::new(),
            accelerations: Vec::new(),
        })
    }

    /// The parameters.
    pub fn parameters(&self) -> &ImplicitParameters {
        &self.params
    }

    /// Total force (N) at the membrane's current positions and velocities, into `self.forces`.
    fn evaluate_forces<L: SpringLaw>(
        &mut self,
        membrane: &Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) {
        self.forces.iter_mut().for_each(|f| *f = Vector::<D>::zeros());
        network.add_forces(membrane, &mut self.forces);
        if !external.is_empty() {
            sum_accelerations(membrane, None::<&SpringNetwork<L>>, external, &mut self.accelerations);
            for ((f, a), m) in self.forces.iter_mut().zip(&self.accelerations).zip(&membrane.masses) {
                *f += a * *m;
            }
        }
    }

    /// Solves `[(1+γdt)M − dt²K] δ = rhs` at the membrane's current positions.
    fn solve<L: SpringLaw>(
        &mut self,
        membrane: &Membrane<D>,
        network: &SpringNetwork<L>,
        rhs: &mut Mat<f64>,
        step: u64,
    ) -> Result<(), StepError> {
        let dt = self.params.time_step;
        let dt2 = dt * dt;
        let mass_factor = 1.0 + self.params.damping_rate * dt;
        let nd = membrane.len() * D;
        let fail = |reason: String| StepError::LinearSolve { step, reason };
        // The entries are always produced in the same order (diagonal masses, then four D×D
        // blocks per bond in bond order), so the sparsity pattern, the sort of the entries into
        // it and the symbolic factorisation are computed once per bond list and reused.
        let key = pattern_key(membrane);
        let wanted_lu = self.params.solver == LinearSolver::Lu;
        let cached = matches!(&self.pattern, Some(p) if p.key == key && matches!(p.factor, Symbolic::Lu(_)) == wanted_lu);
        if !cached {
            let mut indices = Vec::new();
            for p in 0..membrane.len() * D {
                indices.push(Pair::new(p, p));
            }
            for b in &membrane.bonds {
                for a in 0..D {
                    for c in 0..D {
                        let (ia, ic, ja, jc) = (b.i * D + a, b.i * D + c, b.j * D + a, b.j * D + c);
                        indices.extend([Pair::new(ia, ic), Pair::new(ja, jc), Pair::new(ia, jc), Pair::new(ja, ic)]);
                    }
                }
            }
            let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(nd, nd, &indices).map_err(|e| fail(format!("{e:?}")))?;
            let factor = if wanted_lu {
                Symbolic::Lu(SymbolicLu::try_new(symbolic.as_ref()).map_err(|e| fail(format!("{e:?}")))?)
            } else {
                Symbolic::Cholesky(SymbolicLlt::try_new(symbolic.as_ref(), Side::Lower).map_err(|e| fail(format!("{e:?}")))?)
            };
            self.pattern = Some(Pattern { key, symbolic, argsort, factor });
        }
        let values = &mut self.values;
        values.clear();
        for m in &membrane.masses {
            for _ in 0..D {
                values.push(mass_factor * m);
            }
        }
        let clamp = !wanted_lu;
        network.visit_stiffness(membrane, &membrane.positions, clamp, |_, _, block| {
            for a in 0..D {
                for c in 0..D {
                    let v = dt2 * block[(a, c)];
                    values.extend([v, v, -v, -v]);
                }
            }
        });
        let Some(pattern) = &self.pattern else {
            return Err(fail("no sparsity pattern".into()));
        };
        let matrix =
            SparseColMat::new_from_argsort(pattern.symbolic.clone(), &pattern.argsort, values).map_err(|e| fail(format!("{e:?}")))?;
        match &pattern.factor {
            Symbolic::Cholesky(s) => {
                let llt = Llt::try_new_with_symbolic(s.clone(), matrix.as_ref(), Side::Lower).map_err(|e| fail(format!("{e:?}")))?;
                llt.solve_in_place(rhs.as_mut());
            }
            Symbolic::Lu(s) => {
                let lu = Lu::try_new_with_symbolic(s.clone(), matrix.as_ref()).map_err(|e| fail(format!("{e:?}")))?;
                lu.solve_in_place(rhs.as_mut());
            }
        }
        if rhs.col(0).iter().any(|v| !v.is_finite()) {
            return Err(fail("non-finite solution".into()));
        }
        Ok(())
    }

    /// Advances the membrane by one implicit step under the network and `external` terms.
    pub fn step<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) -> Result<ImplicitStepStats, StepError> {
        let step = membrane.steps + 1;
        let n = membrane.len();
        let dt = self.params.time_step;
        let mass_factor = 1.0 + self.params.damping_rate * dt;
        for buf in [&mut self.displacement, &mut self.forces, &mut self.accelerations] {
            buf.clear();
            buf.resize(n, Vector::<D>::zeros());
        }
        self.start.clone_from(&membrane.positions);
        self.start_velocities.clone_from(&membrane.velocities);
        let shortest = membrane.bonds.iter().map(|b| b.rest_length).fold(f64::INFINITY, f64::min);
        let tolerance = self.params.newton_tolerance * if shortest.is_finite() { shortest } else { 1.0 };
        let mut rhs = Mat::<f64>::zeros(n * D, 1);
        let mut stats = ImplicitStepStats { newton_iterations: 0, last_increment: f64::INFINITY };
        for _ in 0..self.params.newton_iterations {
            // Trial state y_k = x(n) + u_k, v_k = u_k/dt (external terms may read velocities).
            for p in 0..n {
                membrane.positions[p] = self.start[p] + self.displacement[p];
                membrane.velocities[p] = self.displacement[p] / dt;
            }
            self.evaluate_forces(membrane, network, external);
            for p in 0..n {
                let m = membrane.masses[p];
                let r = self.forces[p] * (dt * dt) - self.displacement[p] * (mass_factor * m) + self.start_velocities[p] * (dt * m);
                for a in 0..D {
                    rhs[(p * D + a, 0)] = r[a];
                }
            }
            self.solve(membrane, network, &mut rhs, step)?;
            let mut largest = 0.0f64;
            for p in 0..n {
                for a in 0..D {
                    let d = rhs[(p * D + a, 0)];
                    self.displacement[p][a] += d;
                    largest = largest.max(d.abs());
                }
            }
            stats.newton_iterations += 1;
            stats.last_increment = largest;
            if largest <= tolerance {
                break;
            }
        }
        for p in 0..n {
            membrane.positions[p] = self.start[p] + self.displacement[p];
            membrane.velocities[p] = self.displacement[p] / dt;
        }
        membrane.wrap_positions();
        membrane.time += dt;
        membrane.steps = step;
        check_state(membrane, step, self.params.max_stretch)?;
        Ok(stats)
    }
}

impl<const D: usize> MembraneIntegrator<D> for BackwardEuler<D> {
    fn advance<L: SpringLaw>(
        &mut self,
        membrane: &mut Membrane<D>,
        network: &SpringNetwork<L>,
        external: &[&dyn ForceTerm<D, Membrane<D>>],
    ) -> Result<(), StepError> {
        self.step(membrane, network, external).map(|_| ())
    }
}
