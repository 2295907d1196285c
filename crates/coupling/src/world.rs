//! The coupled world: fluid, membrane, contact, actuator, one integrator.
//!
//! One step (the velocity Verlet of LAMMPS `fix sph` for the liquid, `fix nve` for the wall,
//! interleaved so that every force is evaluated once at the same configuration):
//!
//! 1. liquid: ρ += ½dt ρ̇, ṽ = v + dt a, v += ½dt a, x += dt v (sph `initial_integrate`);
//!    membrane: v += ½dt a, x += dt v;
//! 2. SPH pair forces at the new positions;
//! 3. membrane accelerations: springs + actuator + optional membrane–membrane repulsion +
//!    optional axial anchor;
//! 4. fluid–membrane contact, added to both (equal and opposite forces);
//! 5. liquid: v += ½dt a, ρ += ½dt ρ̇; membrane: v += ½dt a; the wave moves x_c += v_WAVE dt;
//! 6. observables and the stability guard.
//!
//! Contact sums are gathered per particle from cell lists in a fixed order, so, like the
//! SPH solver, the world gives bit-identical results for any number of threads.

use crate::actuator::PeristalticActuator;
use crate::contact::CosineContact;
use crate::{CouplingError, StepError};
use peristalsis_core::{Domain, ForceTerm, Vector};
use peristalsis_lsm::{LatticeShape, Membrane, SpringNetwork};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::neighbour::CellList;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::{ParticleKind, Particles, Solver};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The stability guard's thresholds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuardParameters {
    /// Largest tolerated |ρ/ρ₀ − 1| of any fluid particle. Default 5 — a runaway detector,
    /// not an accuracy bound: the paper's low-viscosity liquid (c₀ = 0.005 m/s, Mach 20) is a
    /// compressible gas, and its scene measured max |ρ/ρ₀ − 1| ≈ 3 (mean 0.5) in its first
    /// second (model-spec 2.2); range (0, ∞).
    pub max_density_error: f64,
    /// Largest tolerated fraction of the luminal liquid outside the membrane. Default 0.15:
    /// the paper's scene leaks through the mesh where the section closes (model-spec 1.4;
    /// measured 5–7% in the first second at each paper sound speed), so the guard stops a
    /// wall that no longer holds its contents, not the first leak; range [0, 1].
    pub max_leak_fraction: f64,
    /// Largest tolerated speed of any liquid or membrane particle, m/s. Default 10: a
    /// runaway detector (the paper's scene moves the wall at up to ~0.4 m/s and the wave at
    /// ≤ 0.1 m/s, model-spec 1.4), which catches an exploding explicit spring network before
    /// its speeds overflow to infinity; range (0, ∞).
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    /// Whether a leaked fraction above `max_leak_fraction` stops the run. Default true (a
    /// wall meant to seal); false for the paper's model, whose wall leaks by design
    /// (model-spec 1.4, LAMMPS leaks the same way): the leak is then measured
    /// ([`StepStats::leaked_fraction`]) and reported, never a stop. Non-finite and runaway
    /// states stop a run either way.
    #[serde(default = "default_stop_on_leak")]
    pub stop_on_leak: bool,
}

fn default_stop_on_leak() -> bool {
    true
}

fn default_max_speed() -> f64 {
    10.0
}

impl Default for GuardParameters {
    fn default() -> Self {
        Self { max_density_error: 5.0, max_leak_fraction: 0.15, max_speed: default_max_speed(), stop_on_leak: default_stop_on_leak() }
    }
}

/// Parameters of the coupled world.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldParameters {
    /// Time step, s. Default 2e-3 (the paper); range (0, ∞), checked against the limits.
    pub time_step: f64,
    /// Fluid–membrane contact. Default A = 2e-6 J, r_c = 6e-3 m.
    pub contact: CosineContact,
    /// Membrane–membrane repulsion between non-bonded particles (model-spec 1.3), or none.
    /// Default: the same form as the contact.
    pub membrane_repulsion: Option<CosineContact>,
    /// Axial anchor: a spring of this stiffness (N/m) ties each membrane particle's axial
    /// position to its initial one (the mesentery). Default 0 (off, as the paper).
    pub anchor_stiffness: f64,
    /// Stability guard.
    pub guard: GuardParameters,
    /// Run even if the time step is past a stability limit. Default false.
    pub allow_unstable_time_step: bool,
    /// 2D only: the out-of-plane depth a particle stands for, m (a fluid particle's 3D mass
    /// is m·depth, so the contact, given in N, makes the same accelerations as in 3D).
    /// Ignored in 3D. Default 6.2832e-3 (the paper's pitch).
    pub depth: f64,
}

impl Default for WorldParameters {
    fn default() -> Self {
        Self {
            time_step: 2e-3,
            contact: CosineContact::default(),
            membrane_repulsion: Some(CosineContact::default()),
            anchor_stiffness: 0.0,
            guard: GuardParameters::default(),
            allow_unstable_time_step: false,
            depth: 2.0 * std::f64::consts::PI * 0.025 / 25.0,
        }
    }
}

impl WorldParameters {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.time_step.is_finite() && self.time_step > 0.0) {
            return Err(CouplingError::Invalid { field: "time_step", value: self.time_step, limit: "must be positive (s)" });
        }
        self.contact.validate("contact")?;
        if let Some(c) = &self.membrane_repulsion {
            c.validate("membrane_repulsion")?;
        }
        if !(self.anchor_stiffness.is_finite() && self.anchor_stiffness >= 0.0) {
            return Err(CouplingError::Invalid { field: "anchor_stiffness", value: self.anchor_stiffness, limit: "must be ≥ 0 (N/m)" });
        }
        if self.guard.max_density_error.is_nan() || self.guard.max_density_error <= 0.0 {
            return Err(CouplingError::Invalid {
                field: "guard.max_density_error",
                value: self.guard.max_density_error,
                limit: "must be positive",
            });
        }
        if self.guard.max_speed.is_nan() || self.guard.max_speed <= 0.0 {
            return Err(CouplingError::Invalid { field: "guard.max_speed", value: self.guard.max_speed, limit: "must be positive (m/s)" });
        }
        if !(0.0..=1.0).contains(&self.guard.max_leak_fraction) {
            return Err(CouplingError::Invalid {
                field: "guard.max_leak_fraction",
                value: self.guard.max_leak_fraction,
                limit: "must lie in [0, 1]",
            });
        }
        if !(self.depth.is_finite() && self.depth > 0.0) {
            return Err(CouplingError::Invalid { field: "depth", value: self.depth, limit: "must be positive (m)" });
        }
        Ok(())
    }
}

/// The explicit stability limits of a coupled world (model-spec 6), s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityLimits {
    /// Acoustic CFL limit of the liquid.
    pub cfl: f64,
    /// Viscous diffusion limit.
    pub viscous: f64,
    /// Body-force limit.
    pub body_force: f64,
    /// Spring network: 2/ω_max (Gershgorin bound of the network, with the contact and
    /// anchor stiffness added to each particle).
    pub springs: f64,
    /// Contact: 2/√(k_c/m) with k_c = Aπ²/r_c² and the lightest fluid particle.
    pub contact: f64,
}

impl StabilityLimits {
    /// The binding limit and its value.
    pub fn binding(&self) -> (&'static str, f64) {
        let all = [
            ("CFL", self.cfl),
            ("viscous", self.viscous),
            ("body force", self.body_force),
            ("spring", self.springs),
            ("contact", self.contact),
        ];
        all.into_iter().fold(("CFL", f64::INFINITY), |best, x| if x.1 < best.1 { x } else { best })
    }
}

/// What one step measured (cheap observables, model-spec 3 and 1.4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepStats {
    /// Steps since the clock started (settling excluded).
    pub step: u64,
    /// Time since the clock started, s.
    pub time: f64,
    /// Wave speed, m/s.
    pub wave_speed: f64,
    /// Start of the propulsive segment, m.
    pub wave_position: f64,
    /// Axial centre-of-mass velocity of the luminal liquid, m/s.
    pub luminal_velocity: f64,
    /// Axial centre-of-mass velocity of the membrane, m/s.
    pub wall_velocity: f64,
    /// Luminal liquid relative to the wall, m/s.
    pub relative_velocity: f64,
    /// Unwrapped axial centre of mass of the luminal liquid, m.
    pub luminal_com: f64,
    /// Mean radial strain of the receiving segment against R.
    pub strain: f64,
    /// Mean radial strain of the receiving segment against the radius after settling.
    pub strain_settled: f64,
    /// Mean spring tension over the membrane, N.
    pub tension_mean: f64,
    /// Largest spring tension, N.
    pub tension_max: f64,
    /// max |ρ/ρ₀ − 1| over the liquid.
    pub density_error_max: f64,
    /// mean |ρ/ρ₀ − 1| over the liquid.
    pub density_error_mean: f64,
    /// Luminal particles outside the local deformed wall.
    pub leaks: usize,
    /// `leaks` over the luminal particle count (0 without luminal liquid).
    pub leaked_fraction: f64,
    /// Rings whose lumen is closed (cross-section below 10% of πR²; channel gap below 10%).
    pub closed_rings: usize,
    /// Whether the receiving segment holds a ring that is closed and was propulsive on an
    /// earlier pass of the wave (the wave has wrapped around onto its own wake).
    pub receiving_reached_closed: bool,
    /// Kinetic energy of liquid and membrane, J.
    pub kinetic_energy: f64,
}

/// The coupled intestine model.
pub struct World<const D: usize, K: Kernel, V: Viscosity> {
    /// The liquid.
    pub fluid: Particles<D>,
    /// The SPH solver of the liquid (its domain is the world's box).
    pub sph: Solver<D, K, V>,
    /// The wall.
    pub membrane: Membrane<D>,
    /// The wall's springs.
    pub springs: SpringNetwork,
    /// The moving contraction; a controller may change `wave_speed` between steps.
    pub actuator: PeristalticActuator,
    /// Parameters.
    pub params: WorldParameters,
    luminal: Vec<bool>,
    luminal_count: usize,
    membrane_acc: Vec<Vector<D>>,
    anchor_origin: Vec<f64>,
    bonded: Vec<Vec<u32>>,
    settled_radius: f64,
    visited: Vec<bool>,
    initialized: bool,
    step: u64,
    time: f64,
    wall_origin: f64,
    strains: Vec<f64>,
    /// Scratch of the per-step observables and forces (kept so a step does not allocate).
    scratch: StepScratch<D>,
}

/// Buffers a step reuses: the wall envelope of the leak count and the contact pairs of
/// each chunk of membrane particles.
struct StepScratch<const D: usize> {
    envelope: Vec<f64>,
    contact_pairs: Vec<Vec<(u32, Vector<D>)>>,
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// Assembles a world and checks its parameters and time step. Luminal liquid = fluid
    /// particles closer to the membrane's axis than its reference radius.
    pub fn new(
        fluid: Particles<D>,
        sph: Solver<D, K, V>,
        membrane: Membrane<D>,
        springs: SpringNetwork,
        actuator: PeristalticActuator,
        params: WorldParameters,
    ) -> Result<Self, CouplingError> {
        params.validate()?;
        fluid.validate()?;
        membrane.validate()?;
        springs.validate()?;
        actuator.validate(membrane.layout.rings)?;
        let luminal: Vec<bool> = (0..fluid.len())
            .map(|i| fluid.kinds[i] == ParticleKind::Fluid && membrane.axis.distance(&fluid.positions[i]) < membrane.reference_radius)
            .collect();
        let luminal_count = luminal.iter().filter(|&&l| l).count();
        let mut bonded = vec![Vec::new(); membrane.len()];
        for b in &membrane.bonds {
            bonded[b.i].push(b.j as u32);
            bonded[b.j].push(b.i as u32);
        }
        let anchor_origin = (0..membrane.len()).map(|p| membrane.domain.unwrap(&membrane.positions[p], &membrane.images[p])[0]).collect();
        let settled_radius = membrane.reference_radius;
        let rings = membrane.layout.rings;
        let mut world = Self {
            membrane_acc: vec![Vector::<D>::zeros(); membrane.len()],
            fluid,
            sph,
            membrane,
            springs,
            actuator,
            params,
            luminal,
            luminal_count,
            anchor_origin,
            bonded,
            settled_radius,
            visited: vec![false; rings],
            initialized: false,
            step: 0,
            time: 0.0,
            wall_origin: 0.0,
            strains: Vec::new(),
            scratch: StepScratch { envelope: Vec::new(), contact_pairs: Vec::new() },
        };
        world.wall_origin = world.wall_com();
        world.check_time_step()?;
        Ok(world)
    }

    /// Number of luminal liquid particles.
    pub fn luminal_count(&self) -> usize {
        self.luminal_count
    }

    /// Whether fluid particle `i` counts as luminal liquid.
    pub fn is_luminal(&self, i: usize) -> bool {
        self.luminal[i]
    }

    /// The radius the membrane settled at (R before [`World::settle`]), m.
    pub fn settled_radius(&self) -> f64 {
        self.settled_radius
    }

    /// Time since the clock started, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps since the clock started.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Total particles (liquid + membrane).
    pub fn particle_count(&self) -> usize {
        self.fluid.len() + self.membrane.len()
    }

    /// The explicit stability limits at the current state.
    pub fn stability_limits(&self) -> StabilityLimits {
        let sph = self.sph.time_step_limits(&self.fluid);
        // Per-particle stiffness of the springs (Gershgorin) plus contact and anchor.
        let contact_k = self.params.contact.max_stiffness();
        let repulsion_k = self.params.membrane_repulsion.map_or(0.0, |c| c.max_stiffness());
        let w_springs = self.springs.max_angular_frequency(&self.membrane);
        let m_min = self.membrane.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        let extra = (contact_k + repulsion_k + self.params.anchor_stiffness) / m_min;
        let w = (w_springs * w_springs + extra).sqrt();
        let fluid_mass = self.fluid_mass_factor() * self.fluid.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        StabilityLimits {
            cfl: sph.cfl,
            viscous: sph.viscous,
            body_force: sph.body_force,
            springs: if w > 0.0 { 2.0 / w } else { f64::INFINITY },
            contact: 2.0 / (contact_k / fluid_mass).sqrt(),
        }
    }

    /// Errors if the time step is past the binding limit, unless overridden.
    pub fn check_time_step(&self) -> Result<(), CouplingError> {
        let (binding, limit) = self.stability_limits().binding();
        if self.params.time_step > limit && !self.params.allow_unstable_time_step {
            return Err(CouplingError::UnstableTimeStep { time_step: self.params.time_step, binding, limit });
        }
        Ok(())
    }

    /// In 2D a fluid particle stands for a column of `depth`: its 3D mass is m·depth.
    fn fluid_mass_factor(&self) -> f64 {
        if D == 2 {
            self.params.depth
        } else {
            1.0
        }
    }

    fn wall_com(&self) -> f64 {
        let m = &self.membrane;
        let total: f64 = m.masses.iter().sum();
        (0..m.len()).map(|p| m.masses[p] * m.domain.unwrap(&m.positions[p], &m.images[p])[0]).sum::<f64>() / total
    }

    /// Unwrapped axial centre of mass of the luminal liquid, m.
    pub fn luminal_com(&self) -> f64 {
        let domain = &self.sph.domain;
        let (mut mx, mut m) = (0.0, 0.0);
        for i in 0..self.fluid.len() {
            if self.luminal[i] {
                mx += self.fluid.masses[i] * self.fluid.unwrapped_position(domain, i)[0];
                m += self.fluid.masses[i];
            }
        }
        if m > 0.0 {
            mx / m
        } else {
            0.0
        }
    }

    /// Fills `out` with the receiving segment's radial strains against R (ring order).
    pub fn receiving_strains(&self, out: &mut Vec<f64>) {
        let first = self.actuator.receiving_ring(&self.membrane);
        // The span is always valid: the actuator was validated against the ring count.
        let _ = self.membrane.radial_strains_into(first, self.actuator.section_rings, out);
    }

    /// Evaluates all forces at the current state (done automatically before the first step).
    pub fn initialize(&mut self) -> Result<(), StepError> {
        let step = self.step;
        self.sph.compute_forces(&mut self.fluid).map_err(|source| StepError::Sph { step, source })?;
        self.membrane_forces_and_contact();
        self.initialized = true;
        Ok(())
    }

    /// Re-evaluates the wall's accelerations (springs, actuator, anchor, membrane
    /// repulsion) and the fluid–membrane contact at the current positions, as step 3–4 of
    /// [`World::step`] does; the contact is added to the liquid's stored accelerations again,
    /// so this is for timing the wall's share of a step (`peristalsis bench contact`), not
    /// for use between steps.
    pub fn evaluate_wall_forces(&mut self) {
        self.membrane_forces_and_contact();
    }

    fn membrane_forces_and_contact(&mut self) {
        let m = &self.membrane;
        let acc = &mut self.membrane_acc;
        acc.iter_mut().for_each(|a| *a = Vector::<D>::zeros());
        self.springs.add_accelerations(m, acc);
        self.actuator.add_accelerations(m, acc);
        if self.params.anchor_stiffness > 0.0 {
            let k = self.params.anchor_stiffness;
            for p in 0..m.len() {
                let x = m.domain.unwrap(&m.positions[p], &m.images[p])[0];
                acc[p][0] -= k * (x - self.anchor_origin[p]) / m.masses[p];
            }
        }
        let domain = self.sph.domain;
        let contact = self.params.contact;
        let fluid_cells = CellList::build(&domain, &self.fluid.positions, contact.cutoff);
        let Ok(fluid_cells) = fluid_cells else {
            // Only a periodic axis shorter than 2·r_c fails, which the scene builders exclude;
            // without cells there is no contact to add.
            return;
        };
        if let Some(rep) = self.params.membrane_repulsion {
            let Ok(membrane_cells) = CellList::build(&domain, &m.positions, rep.cutoff) else { return };
            let near = CloseSearch::new(&membrane_cells, &domain, &m.positions);
            let bonded = &self.bonded;
            let cutoff2 = rep.cutoff * rep.cutoff;
            acc.par_iter_mut().enumerate().for_each(|(p, a)| {
                near.for_each(&m.positions[p], cutoff2, |q, d, r2| {
                    let q = q as usize;
                    if q != p && r2 > 0.0 && !bonded[p].contains(&(q as u32)) {
                        let r = r2.sqrt();
                        *a += d * (rep.force(r) / (r * m.masses[p]));
                    }
                });
            });
        }
        // Contact pairs are found from the membrane side only (the wall is the smaller set, and
        // only liquid within r_c of it interacts): each membrane particle sums its pairs in
        // cell order, and the equal and opposite forces are then added to the liquid in
        // membrane order, serially — a fixed order, so the result is thread-count independent.
        let fluid = &self.fluid;
        let factor = if D == 2 { self.params.depth } else { 1.0 };
        let near = CloseSearch::new(&fluid_cells, &domain, &fluid.positions);
        let cutoff2 = contact.cutoff * contact.cutoff;
        // Chunks of membrane particles, each filling its own reused pair buffer.
        const CHUNK: usize = 64;
        let pairs = &mut self.scratch.contact_pairs;
        pairs.resize_with(acc.len().div_ceil(CHUNK), Vec::new);
        acc.par_chunks_mut(CHUNK).zip(pairs.par_iter_mut()).enumerate().for_each(|(c, (chunk, mine))| {
            mine.clear();
            for (k, a) in chunk.iter_mut().enumerate() {
                let p = c * CHUNK + k;
                near.for_each(&m.positions[p], cutoff2, |i, d, r2| {
                    if r2 > 0.0 && fluid.kinds[i as usize] == ParticleKind::Fluid {
                        let r = r2.sqrt();
                        let force = d * (contact.force(r) / r);
                        *a += force / m.masses[p];
                        mine.push((i, force));
                    }
                });
            }
        });
        let masses = &self.fluid.masses;
        let fluid_acc = self.sph.accelerations_mut();
        for (i, force) in pairs.iter().flatten() {
            fluid_acc[*i as usize] -= force / (masses[*i as usize] * factor);
        }
    }

    /// Advances the world by one time step.
    pub fn step(&mut self) -> Result<StepStats, StepError> {
        if !self.initialized {
            self.initialize()?;
        }
        let dt = self.params.time_step;
        let step = self.step + 1;
        self.sph.initial_integrate(&mut self.fluid, dt).map_err(|source| StepError::Sph { step, source })?;
        {
            let m = &mut self.membrane;
            let half = 0.5 * dt;
            for p in 0..m.len() {
                m.velocities[p] += self.membrane_acc[p] * half;
                let v = m.velocities[p];
                m.positions[p] += v * dt;
                let (x, img) = (&mut m.positions[p], &mut m.images[p]);
                m.domain.wrap(x, img);
            }
        }
        self.sph.compute_forces_extrapolated(&mut self.fluid).map_err(|source| StepError::Sph { step, source })?;
        self.membrane_forces_and_contact();
        self.sph.final_integrate(&mut self.fluid, dt);
        {
            let m = &mut self.membrane;
            for p in 0..m.len() {
                m.velocities[p] += self.membrane_acc[p] * (0.5 * dt);
            }
            m.time += dt;
            m.steps += 1;
        }
        if self.actuator.enabled {
            let first = self.actuator.propulsive_ring(&self.membrane);
            for k in 0..self.actuator.section_rings {
                let r = (first + k) % self.membrane.layout.rings;
                self.visited[r] = true;
            }
        }
        if self.actuator.enabled {
            // The wave does not travel while the actuator is off (settling).
            self.actuator.advance(&self.membrane, dt);
        }
        self.step = step;
        self.time += dt;
        self.guard()
    }

    fn guard(&mut self) -> Result<StepStats, StepError> {
        let step = self.step;
        for (p, (x, v)) in self.membrane.positions.iter().zip(&self.membrane.velocities).enumerate() {
            if !(x.iter().all(|c| c.is_finite()) && v.iter().all(|c| c.is_finite())) {
                let quantity = if x.iter().all(|c| c.is_finite()) { "velocity" } else { "position" };
                return Err(StepError::NonFinite { step, body: "membrane", particle: p, quantity });
            }
        }
        let limit = self.params.guard.max_speed;
        if let Some((particle, v)) = self.membrane.velocities.iter().enumerate().find(|(_, v)| v.norm() > limit) {
            return Err(StepError::Runaway { step, body: "membrane", particle, speed: v.norm(), limit });
        }
        // One pass over the liquid for both checks; a runaway anywhere is reported before a
        // non-finite state, as when they were two passes.
        let f = &self.fluid;
        let (mut runaway, mut non_finite) = (None, None);
        for i in 0..f.len() {
            if runaway.is_none() && f.velocities[i].norm() > limit {
                runaway = Some(i);
            }
            if non_finite.is_none()
                && !(f.positions[i].iter().all(|c| c.is_finite())
                    && f.velocities[i].iter().all(|c| c.is_finite())
                    && f.densities[i].is_finite())
            {
                non_finite = Some(i);
            }
        }
        if let Some(particle) = runaway {
            return Err(StepError::Runaway { step, body: "fluid", particle, speed: f.velocities[particle].norm(), limit });
        }
        if let Some(particle) = non_finite {
            return Err(StepError::NonFinite { step, body: "fluid", particle, quantity: "state" });
        }
        let stats = self.observe();
        if stats.density_error_max > self.params.guard.max_density_error {
            let rho0 = self.sph.eos.rest_density;
            let particle = (0..self.fluid.len())
                .filter(|&i| self.fluid.kinds[i] == ParticleKind::Fluid)
                .max_by(|&a, &b| (self.fluid.densities[a] / rho0 - 1.0).abs().total_cmp(&(self.fluid.densities[b] / rho0 - 1.0).abs()))
                .unwrap_or(0);
            return Err(StepError::DensityError {
                step,
                particle,
                error: stats.density_error_max,
                limit: self.params.guard.max_density_error,
            });
        }
        if self.params.guard.stop_on_leak {
            let fraction = stats.leaked_fraction;
            if fraction > self.params.guard.max_leak_fraction {
                let particle = self.leaked_particles().first().copied().unwrap_or(0);
                return Err(StepError::Leak { step, leaked: stats.leaks, fraction, limit: self.params.guard.max_leak_fraction, particle });
            }
        }
        Ok(stats)
    }

    /// Axial drift of the wall since the start (it recoils when not anchored), m.
    fn wall_drift(&self) -> f64 {
        self.wall_com() - self.wall_origin
    }

    /// Luminal particles outside the local deformed wall: farther from the axis than the
    /// outermost particle of the rings at their axial position (corrected for the wall's
    /// drift) plus the contact cutoff (model-spec 1.4: liquid outside follows a collapsing wall inward,
    /// so r > R would count it wrongly).
    pub fn leaked_particles(&self) -> Vec<usize> {
        let mut envelope = Vec::new();
        self.wall_envelope(&mut envelope);
        let drift = self.wall_drift();
        (0..self.fluid.len()).into_par_iter().filter(|&i| self.luminal[i] && self.outside_wall(&envelope, drift, i)).collect()
    }

    /// The wall's envelope per ring: its farthest particle from the axis (a folded ring's
    /// mean radius would flag liquid that is still inside the fold), m.
    fn wall_envelope(&self, out: &mut Vec<f64>) {
        let m = &self.membrane;
        let ppr = m.layout.particles_per_ring;
        out.clear();
        out.extend((0..m.layout.rings).map(|r| (r * ppr..(r + 1) * ppr).map(|p| m.radial_distance(p)).fold(0.0, f64::max)));
    }

    /// Whether fluid particle `i` lies outside the wall's `envelope` (of
    /// [`World::wall_envelope`]) plus the contact cutoff, with the wall drifted by `drift`.
    #[inline]
    fn outside_wall(&self, envelope: &[f64], drift: f64, i: usize) -> bool {
        let m = &self.membrane;
        let x = self.fluid.positions[i];
        // The two rings around the particle's (drift-corrected) axial position.
        let ring = m.ring_at_axial_position(x[0] - drift - 0.5 * m.layout.axial_pitch);
        let next = (ring + 1) % envelope.len();
        m.axis.distance(&x) > envelope[ring].max(envelope[next]) + self.params.contact.cutoff
    }

    fn closed(&self, ring: usize, radius: f64) -> bool {
        let m = &self.membrane;
        let ppr = m.layout.particles_per_ring;
        match m.layout.shape {
            LatticeShape::Channel => {
                let gap: f64 = (ring * ppr..(ring + 1) * ppr).map(|p| m.axis.distance(&m.positions[p])).sum();
                gap < 0.1 * 2.0 * radius
            }
            _ => {
                // Shoelace area of the ring's cross-section (the two coordinates across the axis).
                let point = |k: usize| {
                    let r = m.axis.radial_vector(&m.positions[ring * ppr + k % ppr]);
                    if D == 3 {
                        (r[1], r[D - 1])
                    } else {
                        (r[0], r[D - 1])
                    }
                };
                let mut area = 0.0;
                let mut a = point(0);
                for k in 0..ppr {
                    let b = point(k + 1);
                    area += a.0 * b.1 - b.0 * a.1;
                    a = b;
                }
                0.5 * area.abs() < 0.1 * std::f64::consts::PI * radius * radius
            }
        }
    }

    /// Runs `duration` seconds with the actuator off, then records the settled radius and
    /// restarts the clock (model-spec 1.4: the start is not at rest).
    pub fn settle(&mut self, duration: f64) -> Result<(), StepError> {
        let enabled = self.actuator.enabled;
        self.actuator.enabled = false;
        let steps = (duration / self.params.time_step).round() as u64;
        for _ in 0..steps {
            self.step()?;
        }
        self.actuator.enabled = enabled;
        // The actuator force is part of the stored accelerations: re-evaluate them.
        self.initialize()?;
        self.settled_radius = self.membrane.mean_radius();
        self.visited.iter_mut().for_each(|v| *v = false);
        self.step = 0;
        self.time = 0.0;
        Ok(())
    }

    /// The observables of the current state.
    ///
    /// One pass over the liquid gathers every liquid observable (each sum in particle
    /// order, as separate passes would), and nothing is allocated.
    pub fn observe(&mut self) -> StepStats {
        let mut envelope = std::mem::take(&mut self.scratch.envelope);
        self.wall_envelope(&mut envelope);
        let drift = self.wall_drift();
        let rho0 = self.sph.eos.rest_density;
        let domain = self.sph.domain;
        let fluid = &self.fluid;
        let (mut mv, mut mx, mut m) = (0.0, 0.0, 0.0);
        let (mut emax, mut esum, mut count, mut fluid_ke, mut leaks) = (0.0f64, 0.0, 0usize, 0.0, 0usize);
        for i in 0..fluid.len() {
            if fluid.kinds[i] == ParticleKind::Fluid {
                let e = (fluid.densities[i] / rho0 - 1.0).abs();
                emax = emax.max(e);
                esum += e;
                count += 1;
                fluid_ke += 0.5 * fluid.masses[i] * fluid.velocities[i].norm_squared();
            }
            if self.luminal[i] {
                mv += fluid.masses[i] * fluid.velocities[i][0];
                mx += fluid.masses[i] * fluid.unwrapped_position(&domain, i)[0];
                m += fluid.masses[i];
                if self.outside_wall(&envelope, drift, i) {
                    leaks += 1;
                }
            }
        }
        self.scratch.envelope = envelope;
        let luminal_velocity = if m > 0.0 { mv / m } else { 0.0 };
        let luminal_com = if m > 0.0 { mx / m } else { 0.0 };
        let density_error_mean = if count > 0 { esum / count as f64 } else { 0.0 };
        let wm: f64 = self.membrane.masses.iter().sum();
        let wall_velocity = (0..self.membrane.len()).map(|p| self.membrane.masses[p] * self.membrane.velocities[p][0]).sum::<f64>() / wm;
        let mut strains = std::mem::take(&mut self.strains);
        self.receiving_strains(&mut strains);
        let strain = strains.iter().sum::<f64>() / strains.len().max(1) as f64;
        let r0 = self.membrane.reference_radius;
        // ε against the settled radius: (r − R_s)/R_s = (1 + ε)R/R_s − 1.
        let strain_settled = (1.0 + strain) * r0 / self.settled_radius - 1.0;
        self.strains = strains;
        let (mut tension_sum, mut tension_max) = (0.0, f64::NEG_INFINITY);
        self.springs.for_each_tension(&self.membrane, |t| {
            tension_sum += t;
            tension_max = tension_max.max(t);
        });
        let tension_mean = tension_sum / self.membrane.bonds.len().max(1) as f64;
        let closed_rings = (0..self.membrane.layout.rings).filter(|&r| self.closed(r, r0)).count();
        let first = self.actuator.receiving_ring(&self.membrane);
        let receiving_reached_closed = (0..self.actuator.section_rings).any(|k| {
            let r = (first + k) % self.membrane.layout.rings;
            self.visited[r] && self.closed(r, r0)
        });
        let fluid_ke = self.fluid_mass_factor() * fluid_ke;
        let leaked_fraction = if self.luminal_count > 0 { leaks as f64 / self.luminal_count as f64 } else { 0.0 };
        StepStats {
            step: self.step,
            time: self.time,
            wave_speed: self.actuator.wave_speed,
            wave_position: self.actuator.position,
            luminal_velocity,
            wall_velocity,
            relative_velocity: luminal_velocity - wall_velocity,
            luminal_com,
            strain,
            strain_settled,
            tension_mean,
            tension_max,
            density_error_max: emax,
            density_error_mean,
            leaks,
            leaked_fraction,
            closed_rings,
            receiving_reached_closed,
            kinetic_energy: fluid_ke + self.membrane.kinetic_energy(),
        }
    }

    /// Total axial-and-transverse momentum of liquid and membrane, kg·m/s (liquid in 3D
    /// units: m·depth in 2D).
    pub fn total_momentum(&self) -> Vector<D> {
        self.fluid.fluid_momentum() * self.fluid_mass_factor() + self.membrane.momentum()
    }
}

/// The particles of a cell list closer than a cutoff to a point, with their minimum-image
/// separations. With every position inside the box along periodic axes (as the integrators
/// keep them) the separation comes from each candidate cell's periodic shift and a copy of
/// the positions in cell order (contiguous loads, no per-candidate minimum image); otherwise
/// from the minimum image of each candidate.
struct CloseSearch<'a, const D: usize> {
    cells: &'a CellList<D>,
    domain: &'a Domain<D>,
    positions: &'a [Vector<D>],
    sorted_positions: Option<Vec<Vector<D>>>,
}

impl<'a, const D: usize> CloseSearch<'a, D> {
    fn new(cells: &'a CellList<D>, domain: &'a Domain<D>, positions: &'a [Vector<D>]) -> Self {
        let inside = positions.iter().all(|x| (0..D).all(|a| !domain.periodic[a] || (x[a] >= domain.lower[a] && x[a] < domain.upper[a])));
        let sorted_positions = inside.then(|| cells.sorted_indices().iter().map(|&j| positions[j as usize]).collect());
        Self { cells, domain, positions, sorted_positions }
    }

    /// Calls `f(j, x − xⱼ, |x − xⱼ|²)` for every particle j with |x − xⱼ|² < `cutoff2`, in
    /// cell order; `x` must lie inside the box along periodic axes.
    #[inline]
    fn for_each(&self, x: &Vector<D>, cutoff2: f64, mut f: impl FnMut(u32, Vector<D>, f64)) {
        let sorted = self.cells.sorted_indices();
        let x_inside = (0..D).all(|a| !self.domain.periodic[a] || (x[a] >= self.domain.lower[a] && x[a] < self.domain.upper[a]));
        match &self.sorted_positions {
            Some(xs) if x_inside => self.cells.for_each_adjacent_shifted(x, |range, shift, exact| {
                let xs_shifted = x - shift;
                for (&j, xj) in sorted[range.clone()].iter().zip(&xs[range]) {
                    let d = if exact { xs_shifted - xj } else { self.domain.minimum_image(x - xj) };
                    let r2 = d.norm_squared();
                    if r2 < cutoff2 {
                        f(j, d, r2);
                    }
                }
            }),
            _ => self.cells.for_each_adjacent_cell(x, |cell| {
                for &j in cell {
                    let d = self.domain.minimum_image(x - self.positions[j as usize]);
                    let r2 = d.norm_squared();
                    if r2 < cutoff2 {
                        f(j, d, r2);
                    }
                }
            }),
        }
    }
}
