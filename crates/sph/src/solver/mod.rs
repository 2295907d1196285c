//! The SPH solver: force evaluation and the velocity-Verlet step of LAMMPS `fix sph`.
//!
//! **Force evaluation** (LAMMPS `pair sph/taitwater`, docs/model.md §2.1), with F = W'(r)/r:
//!
//! * continuity density: dρᵢ/dt = Σⱼ mⱼ (vᵢⱼ·rᵢⱼ) F(rᵢⱼ), or summation ρᵢ = Σⱼ mⱼ Wᵢⱼ (self
//!   included), chosen by [`DensityMethod`];
//! * pressure from the [`Tait`] equation of state;
//! * momentum: dvᵢ/dt = −Σⱼ mⱼ (Pᵢ/ρᵢ² + Pⱼ/ρⱼ² + Πᵢⱼ) F rᵢⱼ + Σⱼ mⱼ Kᵢⱼ vᵢⱼ + g + external
//!   terms, where Π and K come from the [`Viscosity`] model.
//!
//! Each pair is evaluated **once** (a half neighbour list in cell order: the particles are
//! ranked by cell at each build and the pair loop reads one record per particle in rank
//! order, see [`NeighbourList`]), in blocks of rows fixed by the data: a block sums its own
//! rows and adds its partners' contributions into a private window, and the windows are
//! merged in block order (see `pairs`). No two threads write the same memory and the
//! summation order is a function of the positions alone, so **results are bit-identical for
//! any thread count** (tested). The pair term
//! G is shared, aᵢ += mⱼG and aⱼ −= mᵢG, so the forces mᵢmⱼG are equal and opposite and total
//! momentum is conserved up to the rounding of the per-particle sums.
//!
//! **Time step** (LAMMPS `fix sph`): with aⁿ, ρ̇ⁿ from the previous evaluation,
//! ρ += ½dt ρ̇ⁿ; ṽ = v + dt aⁿ (the extrapolated velocity the pair forces see);
//! v += ½dt aⁿ; x += dt v; evaluate a, ρ̇ at (x, ṽ, ρ); v += ½dt a; ρ += ½dt ρ̇.
//! Boundary particles move with their prescribed velocity and integrate only their density
//! (LAMMPS `fix sph/stationary`).
//!
//! **Neighbour lists** are Verlet lists with a skin: built with cutoff H(1 + skin) and rebuilt
//! when a pair closer than H may be missing (any particle past half the skin, then an exact
//! check of the particles that moved far; see `Solver::list_still_exact`), which keeps the
//! interacting set exact.

use crate::eos::Tait;
use crate::kernel::Kernel;
use crate::lanes::LanePath;
use crate::neighbour::{CellList, NeighbourList};
use crate::particles::{ParticleKind, Particles};
use crate::timestep::TimeStepLimits;
use crate::viscosity::Viscosity;
use pairs::{Fields, PairPass, PairSums, PeriodicImages};

mod density;
mod integrate;
mod neighbours;
mod pairs;
use crate::SphError;
use peristalsis_core::{Domain, ForceTerm, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// How densities are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DensityMethod {
    /// Integrate dρ/dt = Σ mⱼ vᵢⱼ·∇ᵢWᵢⱼ (LAMMPS `sph/taitwater`; works at free surfaces).
    #[default]
    Continuity,
    /// ρᵢ = Σⱼ mⱼ Wᵢⱼ including the self term (LAMMPS `sph/rhosum`; underestimates near
    /// free surfaces).
    Summation,
    /// Summation for the fluid particles (over fluid and boundary neighbours, self included),
    /// continuity for the boundary particles, whose density a wall model may also overwrite
    /// (e.g. the pressure extrapolation of Adami, Hu & Adams, J. Comput. Phys. 231 (2012)
    /// 7057, who sum the fluid density the same way). In a conduit whose walls fill the
    /// kernel support the fluid density is then a function of where the particles are, so
    /// it cannot drift away from the volume they occupy as integrated densities can when the
    /// walls move.
    FluidSummation,
}

/// Which velocity boundary particles present to the viscous terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallVelocity {
    /// Their own prescribed velocity (as LAMMPS does with wall atoms). The no-slip plane then
    /// sits inside the wall layers, about one spacing behind the first layer, so plate
    /// flows come out too fast (docs/decisions.md, "No-slip walls mirror the fluid velocity").
    Prescribed,
    /// v_b = 2v_w − ṽ_b, with ṽ_b = Σ_f v_f W_bf / Σ_f W_bf the Shepard-interpolated fluid
    /// velocity at the boundary particle: the fluid velocity mirrored through the wall, which
    /// puts the no-slip plane on the wall surface (Adami, Hu & Adams, J. Comput. Phys. 231
    /// (2012) 7057, eq. 23). Used in the viscous terms only; continuity uses v_w.
    #[default]
    Adami2012,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepStats {
    /// Steps taken so far (this one included).
    pub step: u64,
    /// Simulated time after the step, s.
    pub time: f64,
    /// max |ρ/ρ₀ − 1| over fluid particles.
    pub density_error_max: f64,
    /// mean |ρ/ρ₀ − 1| over fluid particles.
    pub density_error_mean: f64,
    /// Largest fluid speed, m/s.
    pub max_speed: f64,
    /// Whether the neighbour list was rebuilt during this step.
    pub rebuilt_neighbours: bool,
}

/// Weakly compressible SPH solver for `D` = 2 or 3, generic over kernel and viscosity.
///
/// The solver owns its scratch (accelerations, density rates, the neighbour list) but not the
/// particles: the state is a [`Particles`] value passed to each call, so the same particles can
/// be inspected, written out or coupled to other physics between steps.
pub struct Solver<const D: usize, K: Kernel, V: Viscosity> {
    /// The smoothing kernel (its support radius is the interaction cutoff).
    pub kernel: K,
    /// Equation of state.
    pub eos: Tait,
    /// Viscosity model.
    pub viscosity: V,
    /// Density method.
    pub density_method: DensityMethod,
    /// The box (periodic axes wrap).
    pub domain: Domain<D>,
    /// Uniform body acceleration on fluid particles (gravity, a driving pressure gradient), m/s².
    pub body_acceleration: Vector<D>,
    /// Velocity boundary particles present to the viscous terms.
    pub wall_velocity: WallVelocity,
    external: Vec<Box<dyn ForceTerm<D, Particles<D>>>>,
    skin: f64,
    neighbours: NeighbourList,
    /// Storage of the cell lists of the builds and of `list_still_exact` (reused).
    cells: CellList<D>,
    /// Storage of `list_still_exact`'s suspects (reused).
    suspects: Vec<usize>,
    reference_positions: Vec<Vector<D>>,
    /// Suspects checked by `list_still_exact` since the last build.
    suspects_checked: usize,
    accelerations: Vec<Vector<D>>,
    density_rates: Vec<f64>,
    velocity_estimates: Vec<Vector<D>>,
    scratch: Vec<(f64, f64)>,
    viscous_velocities: Vec<Vector<D>>,
    pair_sums: Vec<PairSums>,
    pair_windows: Vec<Vec<PairSums>>,
    pair_weights: Vec<f64>,
    pair_inputs: Vec<f64>,
    pair_path: LanePath,
    forces_current: bool,
    rebuilt: bool,
    rebuilds: u64,
    step: u64,
    time: f64,
}

impl<const D: usize, K: Kernel, V: Viscosity> Solver<D, K, V> {
    /// A solver; checks that the kernel's dimension is `D` and the parameters are valid.
    pub fn new(kernel: K, eos: Tait, viscosity: V, domain: Domain<D>) -> Result<Self, SphError> {
        peristalsis_core::check_dimension::<D>()?;
        if kernel.dimension() != D {
            return Err(SphError::InvalidParameter {
                field: "kernel.dimension",
                value: kernel.dimension() as f64,
                reason: format!("the kernel was built for {}D but the solver is {D}D", kernel.dimension()),
            });
        }
        eos.validate()?;
        let solver = Self {
            kernel,
            eos,
            viscosity,
            density_method: DensityMethod::Continuity,
            domain,
            body_acceleration: Vector::<D>::zeros(),
            wall_velocity: WallVelocity::default(),
            external: Vec::new(),
            skin: 0.1,
            neighbours: NeighbourList::default(),
            cells: CellList::empty(&domain),
            suspects: Vec::new(),
            reference_positions: Vec::new(),
            suspects_checked: 0,
            accelerations: Vec::new(),
            density_rates: Vec::new(),
            velocity_estimates: Vec::new(),
            scratch: Vec::new(),
            viscous_velocities: Vec::new(),
            pair_sums: Vec::new(),
            pair_windows: Vec::new(),
            pair_weights: Vec::new(),
            pair_inputs: Vec::new(),
            pair_path: LanePath::default(),
            forces_current: false,
            rebuilt: false,
            rebuilds: 0,
            step: 0,
            time: 0.0,
        };
        // The cell list refuses periodic axes shorter than two cutoffs: fail now, not mid-run.
        for a in 0..D {
            let l = domain.upper[a] - domain.lower[a];
            if domain.periodic[a] && l < 2.0 * solver.cutoff() {
                return Err(SphError::PeriodicAxisTooShort { axis: a, length: l, cutoff: solver.cutoff() });
            }
        }
        Ok(solver)
    }

    /// Sets the Verlet skin as a fraction of the support radius (default 0.1, range [0, 1]).
    pub fn with_skin(mut self, skin: f64) -> Result<Self, SphError> {
        if !(0.0..=1.0).contains(&skin) {
            return Err(SphError::InvalidParameter {
                field: "skin",
                value: skin,
                reason: "must lie in [0, 1] (fraction of the support radius)".into(),
            });
        }
        self.skin = skin;
        self.forces_current = false;
        self.neighbours = NeighbourList::default();
        self.neighbours.set_lane_path(self.pair_path);
        Ok(self)
    }

    /// Sets the density method.
    pub fn with_density_method(mut self, method: DensityMethod) -> Self {
        self.density_method = method;
        self.forces_current = false;
        self
    }

    /// Sets how boundary particles enter the viscous terms.
    pub fn with_wall_velocity(mut self, wall_velocity: WallVelocity) -> Self {
        self.wall_velocity = wall_velocity;
        self.forces_current = false;
        self
    }

    /// Sets the instruction set of the pair pass (default: detected at run time). Every
    /// choice gives the same bits; [`LanePath::Portable`] is the reference the detected path
    /// is tested against.
    pub fn with_lane_path(mut self, path: LanePath) -> Self {
        self.pair_path = path;
        self.neighbours.set_lane_path(path);
        self
    }

    /// Sets the body acceleration on fluid particles, m/s².
    pub fn with_body_acceleration(mut self, g: Vector<D>) -> Self {
        self.body_acceleration = g;
        self.forces_current = false;
        self
    }

    /// Adds a force term evaluated after the SPH pair forces (it adds into the same array).
    pub fn add_force_term(&mut self, term: Box<dyn ForceTerm<D, Particles<D>>>) {
        self.external.push(term);
        self.forces_current = false;
    }

    /// The kernel's support radius, m.
    pub fn kernel_support(&self) -> f64 {
        self.kernel.support_radius()
    }

    /// Neighbour cutoff: support radius × (1 + skin), m.
    pub fn cutoff(&self) -> f64 {
        self.kernel.support_radius() * (1.0 + self.skin)
    }

    /// Accelerations of the last force evaluation, m/s² (zero for boundary particles).
    pub fn accelerations(&self) -> &[Vector<D>] {
        &self.accelerations
    }

    /// Mutable accelerations of the last force evaluation, m/s²: a coupled integrator adds
    /// its interaction terms (e.g. fluid–wall contact) here between
    /// [`Solver::compute_forces_extrapolated`] and [`Solver::final_integrate`], so that they
    /// also enter the next step's first half kick.
    pub fn accelerations_mut(&mut self) -> &mut [Vector<D>] {
        &mut self.accelerations
    }

    /// Density rates of the last force evaluation, kg/(m³·s).
    pub fn density_rates(&self) -> &[f64] {
        &self.density_rates
    }

    /// The current neighbour list.
    pub fn neighbour_list(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// Number of neighbour-list builds so far.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the clock (steps taken, simulated time, s) for a caller that advances the
    /// particles with [`Solver::initial_integrate`] and [`Solver::final_integrate`] and keeps
    /// the clock itself (the coupled world): [`Solver::step`] alone advances it.
    pub fn set_clock(&mut self, steps: u64, time: f64) {
        self.step = steps;
        self.time = time;
    }

    /// Marks the stored forces stale (call after editing particles by hand).
    pub fn invalidate(&mut self) {
        self.forces_current = false;
        self.neighbours = NeighbourList::default();
        self.neighbours.set_lane_path(self.pair_path);
    }

    /// Evaluates accelerations and density rates at the particles' current state (positions,
    /// velocities, densities).
    pub fn compute_forces(&mut self, particles: &mut Particles<D>) -> Result<(), SphError> {
        particles.validate()?;
        self.velocity_estimates.clone_from(&particles.velocities);
        self.compute_forces_extrapolated(particles)
    }

    /// Evaluates accelerations and density rates with the extrapolated velocities ṽ set by
    /// [`Solver::initial_integrate`] (the LAMMPS `vest`), as the middle of a step does.
    /// Coupled integrators call `initial_integrate`, this, then `final_integrate`.
    ///
    /// It does not re-validate the particles (the step already did, and checks the result):
    /// a NaN arising mid-step is reported by the post-step check with its own particle.
    pub fn compute_forces_extrapolated(&mut self, particles: &mut Particles<D>) -> Result<(), SphError> {
        let n = particles.len();
        if particles.densities.len() != n
            || particles.velocities.len() != n
            || particles.masses.len() != n
            || particles.kinds.len() != n
            || particles.pressures.len() != n
            || particles.images.len() != n
        {
            return particles.validate();
        }
        self.ensure_neighbours(particles)?;
        if self.velocity_estimates.len() != n {
            self.velocity_estimates.clone_from(&particles.velocities);
        }
        self.accelerations.resize(n, Vector::<D>::zeros());
        self.density_rates.resize(n, 0.0);
        self.scratch.resize(n, (0.0, 0.0));

        self.sum_densities(particles);
        self.update_pressures(particles);
        let mirror = self.mirror_wall_velocities(particles);
        self.add_pair_terms(particles, mirror);
        self.add_external_terms(particles);
        self.forces_current = true;
        Ok(())
    }

    /// The pair forces and density rates (one evaluation per pair, see `pairs`), plus the
    /// body force: overwrites the accelerations and density rates.
    ///
    /// What the pairs read is first gathered into one record per particle in the neighbour
    /// list's rank (cell) order, so the pair loop loads a partner from memory near its own,
    /// instead of from seven arrays in construction order; the sums come back by rank and
    /// are scattered to the particles once.
    fn add_pair_terms(&mut self, particles: &Particles<D>, mirror: bool) {
        let n = particles.len();
        let neighbours = &self.neighbours;
        let order = neighbours.order();
        let kinds = &particles.kinds;
        let body = self.body_acceleration;
        let boundary_continuity = self.density_method == DensityMethod::FluidSummation;
        let continuity = self.density_method == DensityMethod::Continuity;
        {
            let positions = &particles.positions;
            let velocities = &self.velocity_estimates;
            let viscous_velocities = if mirror { &self.viscous_velocities } else { &self.velocity_estimates };
            let densities = &particles.densities;
            let masses = &particles.masses;
            let scratch = &self.scratch;
            let stride = pairs::stride(D);
            let fields = Fields::new(D);
            self.pair_inputs.resize((n + 1) * stride, 0.0);
            // The sentinel partner of the row padding (rank n): far away, at rest, massless.
            let (records, sentinel) = self.pair_inputs.split_at_mut(n * stride);
            sentinel.fill(0.0);
            sentinel[fields.position..fields.position + D].fill(pairs::SENTINEL_POSITION);
            sentinel[fields.density] = 1.0;
            records.par_chunks_mut(stride).zip(order.par_iter()).for_each(|(record, &i)| {
                let i = i as usize;
                for a in 0..D {
                    record[fields.position + a] = positions[i][a];
                    record[fields.velocity + a] = velocities[i][a];
                    record[fields.viscous_velocity + a] = viscous_velocities[i][a];
                }
                record[fields.density] = densities[i];
                record[fields.pressure_term] = scratch[i].0;
                record[fields.mass] = masses[i];
            });
        }
        let pass = PairPass {
            inputs: &self.pair_inputs,
            list: neighbours,
            images: PeriodicImages::new(&self.domain),
            sound_speed: self.eos.sound_speed,
            mirror,
            path: self.pair_path,
        };
        let mut sums = std::mem::take(&mut self.pair_sums);
        pass.run(&self.kernel, &self.viscosity, &mut sums, &mut self.pair_windows);
        let ranks = neighbours.ranks();
        self.accelerations.par_iter_mut().zip(self.density_rates.par_iter_mut()).enumerate().for_each(|(i, (acc, drho))| {
            let s = &sums[ranks[i] as usize];
            *acc = if kinds[i] == ParticleKind::Fluid { Vector::<D>::from_fn(|a, _| s[a]) + body } else { Vector::<D>::zeros() };
            *drho = if continuity || (boundary_continuity && kinds[i] == ParticleKind::Boundary) { s[3] } else { 0.0 };
        });
        self.pair_sums = sums;
    }

    /// The external [`ForceTerm`]s, added in order; boundary particles stay unaccelerated.
    fn add_external_terms(&mut self, particles: &Particles<D>) {
        if !self.external.is_empty() {
            for term in &self.external {
                term.add_accelerations(particles, &mut self.accelerations);
            }
            for (a, k) in self.accelerations.iter_mut().zip(&particles.kinds) {
                if *k == ParticleKind::Boundary {
                    *a = Vector::<D>::zeros();
                }
            }
        }
    }

    /// The explicit time-step limits of docs/model.md §6 for the current state.
    pub fn time_step_limits(&self, particles: &Particles<D>) -> TimeStepLimits {
        let vmax = particles
            .velocities
            .iter()
            .zip(&particles.kinds)
            .map(|(v, k)| if *k == ParticleKind::Fluid { v.norm() } else { 0.0 })
            .fold(0.0, f64::max);
        let amax = if self.forces_current {
            self.accelerations.iter().map(|a| a.norm()).fold(0.0, f64::max)
        } else {
            self.body_acceleration.norm()
        };
        let nu = self.viscosity.kinematic_viscosity(self.eos.rest_density, self.eos.sound_speed, self.kernel.support_radius());
        TimeStepLimits::new(self.kernel.support_radius(), self.eos.sound_speed, vmax, nu, amax)
    }
}
