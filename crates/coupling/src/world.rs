//! The coupled world: fluid, membrane, their interactions, one integrator.
//!
//! One step (the velocity Verlet of LAMMPS `fix sph` for the liquid, `fix nve` for the wall,
//! interleaved so that every force is evaluated once at the same configuration) is the
//! pipeline of [`World::step`]:
//!
//! 1. [`Solver::initial_integrate`] of the liquid: ρ += ½dt ρ̇, ṽ = v + dt a, v += ½dt a,
//!    x += dt v; the membrane's first half kick and drift: v += ½dt a, x += dt v;
//! 2. SPH pair forces at the new positions ([`Solver::compute_forces_extrapolated`]);
//! 3. the wall's terms ([`ForceTerm`]s of the [`Membrane`]): springs, actuator, optional
//!    axial anchor ([`AxialAnchor`]);
//! 4. the two-body terms ([`ForceTerm`]s of the [`CoupledState`], liquid-then-membrane
//!    accelerations): optional membrane–membrane repulsion ([`MembraneRepulsion`]), the
//!    fluid–membrane contact ([`FluidMembraneContact`]) with its reaction on the liquid;
//! 5. [`Solver::final_integrate`]: v += ½dt a, ρ += ½dt ρ̇; the membrane: v += ½dt a; the
//!    wave moves x_c += v_WAVE dt;
//! 6. the stability guard (module `guard`) and the observables ([`StepStats`]).
//!
//! Contact sums are gathered per particle from cell lists in a fixed order, so, like the
//! SPH solver, the world gives bit-identical results for any number of threads.

use crate::actuator::PeristalticActuator;
use crate::sealed::SealOptions;
use crate::surface::pass::{PassInput, SurfacePass};
use crate::surface::{Crossing, SurfaceContact, WallForceLaw, WallSurface};
use crate::terms::{AxialAnchor, ContactScratch, CoupledState, FluidMembraneContact, MembraneRepulsion, SealedWallContact};
use crate::{CouplingError, StepError};
use peristalsis_core::{Domain, ForceTerm, Vector};
use peristalsis_lsm::{LumenSupport, Membrane, SpringNetwork, TransverseAnchor};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::neighbour::CellList;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::{ParticleKind, Particles, Solver};

pub use crate::guard::GuardParameters;
pub use crate::limits::{StabilityLimits, TermStiffness};
pub use crate::observables::StepStats;
pub use crate::parameters::WorldParameters;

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
    /// The one clock: steps and time since it started (settling excluded). The membrane's
    /// and the SPH solver's own clocks are set from it after every step and every restart
    /// ([`World::clock`]).
    pub(crate) clock: Clock,
    /// The interactions' state: the accelerations, the terms and what they read.
    pub(crate) forces: Forces<D>,
    /// What the observables and the guard read: the luminal set, the settled radius, the
    /// visited rings, the wall's origin, the swept check's surface.
    pub(crate) observers: Observers<D>,
    /// Scratch of the per-step observables and forces (kept so a step does not allocate).
    pub(crate) scratch: StepScratch<D>,
}

/// The world's clock.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Clock {
    /// Steps since the clock started.
    pub steps: u64,
    /// Time since the clock started, s.
    pub time: f64,
}

impl Clock {
    /// One step of `dt` seconds.
    fn tick(&mut self, dt: f64) {
        self.steps += 1;
        self.time += dt;
    }
}

/// The interactions of a world beyond its springs and actuator (which are public fields).
pub(crate) struct Forces<const D: usize> {
    /// Accelerations of the last force evaluation, liquid first, then membrane (the layout
    /// of the [`CoupledState`] terms), m/s². The liquid's part is the SPH solver's, copied in
    /// before and back after the two-body terms; the membrane's part is the wall's own.
    accelerations: Vec<Vector<D>>,
    /// Unwrapped initial axial position of each membrane particle (the axial anchor's), m.
    anchor_origin: Vec<f64>,
    /// Membrane particles bonded to each membrane particle (excluded from the repulsion).
    bonded: Vec<Vec<u32>>,
    /// Whether the stored accelerations are those of the current state.
    initialized: bool,
    /// The wall's support terms the parameters ask for ([`LumenSupport`], [`TransverseAnchor`]),
    /// after the anchor.
    pub(crate) supports: Vec<Box<dyn ForceTerm<D, Membrane<D>>>>,
    /// The terms registered through [`World::add_wall_term`] and [`World::add_coupled_term`].
    pub(crate) registered: RegisteredTerms<D>,
    /// The sealed wall's contact ([`WorldParameters::surface`]), in place of the cosine one.
    sealed_contact: Option<SealedWallContact<D>>,
}

impl<const D: usize> Forces<D> {
    /// The registered terms; the rest (accelerations, anchor origin, bonds, supports, sealed
    /// contact) is what a world rebuilds from its bodies and parameters.
    pub(crate) fn into_registered(self) -> RegisteredTerms<D> {
        let Self { accelerations: _, anchor_origin: _, bonded: _, initialized: _, supports: _, registered, sealed_contact: _ } = self;
        registered
    }
}

/// The force terms registered on a world, in registration order (what [`World::into_builder`]
/// carries over to the world it builds).
#[derive(Default)]
pub(crate) struct RegisteredTerms<const D: usize> {
    /// Further terms of the wall, added after the supports ([`World::add_wall_term`]).
    pub(crate) wall: Vec<Box<dyn ForceTerm<D, Membrane<D>>>>,
    /// Further two-body terms, added after the contact ([`World::add_coupled_term`]).
    pub(crate) coupled: Vec<Box<CoupledTerm<D>>>,
}

/// A world before it exists: its bodies, parameters, registered terms and build options
/// ([`World::builder`], [`World::into_builder`]). [`WorldBuilder::build`] applies the options
/// to the parts, then assembles and checks the world once.
pub struct WorldBuilder<const D: usize, K: Kernel, V: Viscosity> {
    pub(crate) fluid: Particles<D>,
    pub(crate) sph: Solver<D, K, V>,
    pub(crate) membrane: Membrane<D>,
    pub(crate) springs: SpringNetwork,
    pub(crate) actuator: PeristalticActuator,
    pub(crate) params: WorldParameters,
    /// The sealed wall, when asked for ([`WorldBuilder::sealed`]).
    sealed: Option<SealOptions>,
    /// Terms carried over from a world ([`World::into_builder`]), registered after the rest.
    registered: RegisteredTerms<D>,
}

impl<const D: usize, K: Kernel, V: Viscosity> WorldBuilder<D, K, V> {
    /// Builds the world sealed (docs/sealed-wall.md §4 "Wiring", [`crate::sealed`]): the
    /// liquid within the wall force's range removed and the surface contact, crossing guard,
    /// lumen support or transverse anchor, bounded occlusion, sub-pitch section, guard limit
    /// and time step of `options` set before the world is assembled.
    pub fn sealed(mut self, options: SealOptions) -> Self {
        self.sealed = Some(options);
        self
    }

    /// The world: the options applied, then assembled with its parameters and time step
    /// checked (the time step with every term, the registered ones included).
    pub fn build(self) -> Result<World<D, K, V>, CouplingError> {
        self.build_counted().map(|(world, _)| world)
    }

    /// [`WorldBuilder::build`] and the number of liquid particles the sealing removed from
    /// the wall force's range (0 unsealed).
    pub fn build_counted(mut self) -> Result<(World<D, K, V>, usize), CouplingError> {
        let removed = match self.sealed.take() {
            Some(options) => self.apply_seal(&options)?,
            None => 0,
        };
        Ok((World::assemble(self)?, removed))
    }
}

/// What the observables and the guard read, fixed at the build or at the end of settling.
pub(crate) struct Observers<const D: usize> {
    /// Whether each fluid particle counts as luminal liquid.
    pub(crate) luminal: Vec<bool>,
    pub(crate) luminal_count: usize,
    /// The radius the membrane settled at (R before settling), m.
    pub(crate) settled_radius: f64,
    /// Rings the propulsive segment has covered since the clock started.
    pub(crate) visited: Vec<bool>,
    /// Unwrapped axial centre of mass of the wall at the build, m.
    pub(crate) wall_origin: f64,
    /// The wall as a surface, for the swept crossing check (`None` where it does not run:
    /// no surface contact, guard not sealed, `count_crossings` off, or a lattice without a
    /// surface; the count then stays 0).
    wall_surface: Option<WallSurface<D>>,
}

/// A two-body force term as the world stores it: one that reads a [`CoupledState`] of any
/// lifetime.
pub type CoupledTerm<const D: usize> = dyn for<'a> ForceTerm<D, CoupledState<'a, D>>;

/// Buffers a step reuses: the wall envelope of the leak count and the two-body terms'
/// cell lists and contact pairs.
pub(crate) struct StepScratch<const D: usize> {
    pub(crate) envelope: Vec<f64>,
    /// Radial strains of the receiving segment (the observables').
    pub(crate) strains: Vec<f64>,
    contact: ContactScratch<D>,
    /// Liquid and membrane positions before the step's drift (the swept check's start).
    liquid_start: Vec<Vector<D>>,
    membrane_start: Vec<Vector<D>>,
    /// The crossings the swept check found in the last step.
    pub(crate) crossings: Vec<Crossing>,
    /// The surface work of a step (the sealed contact, the swept check), one pass.
    surface: SurfacePass<D>,
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// Assembles a world and checks its parameters and time step. Luminal liquid = fluid
    /// particles closer to the membrane's axis than its reference radius. The same as
    /// [`World::builder`] with no option, built.
    pub fn new(
        fluid: Particles<D>,
        sph: Solver<D, K, V>,
        membrane: Membrane<D>,
        springs: SpringNetwork,
        actuator: PeristalticActuator,
        params: WorldParameters,
    ) -> Result<Self, CouplingError> {
        Self::builder(fluid, sph, membrane, springs, actuator, params).build()
    }

    /// A builder of the world of these bodies and parameters: its options
    /// ([`WorldBuilder::sealed`]) are applied to the parts before the world exists, and
    /// [`WorldBuilder::build`] assembles it once.
    pub fn builder(
        fluid: Particles<D>,
        sph: Solver<D, K, V>,
        membrane: Membrane<D>,
        springs: SpringNetwork,
        actuator: PeristalticActuator,
        params: WorldParameters,
    ) -> WorldBuilder<D, K, V> {
        WorldBuilder { fluid, sph, membrane, springs, actuator, params, sealed: None, registered: RegisteredTerms::default() }
    }

    /// A builder of a world of this world's bodies, parameters and registered terms
    /// ([`World::add_wall_term`], [`World::add_coupled_term`]); its clock, observables and the
    /// rest of its interactions are rebuilt by [`WorldBuilder::build`]. For a fresh world
    /// (before settling).
    pub fn into_builder(self) -> WorldBuilder<D, K, V> {
        let World { fluid, sph, membrane, springs, actuator, params, clock: _, forces, observers: _, scratch: _ } = self;
        WorldBuilder { fluid, sph, membrane, springs, actuator, params, sealed: None, registered: forces.into_registered() }
    }

    /// Assembles the world of a builder's parts as they are (its options already applied).
    fn assemble(parts: WorldBuilder<D, K, V>) -> Result<Self, CouplingError> {
        let WorldBuilder { fluid, sph, membrane, springs, actuator, params, sealed: _, registered } = parts;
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
        let forces = Forces {
            accelerations: vec![Vector::<D>::zeros(); fluid.len() + membrane.len()],
            anchor_origin,
            bonded,
            initialized: false,
            supports: Vec::new(),
            registered,
            sealed_contact: None,
        };
        let observers =
            Observers { luminal, luminal_count, settled_radius, visited: vec![false; rings], wall_origin: 0.0, wall_surface: None };
        let scratch = StepScratch {
            envelope: Vec::new(),
            strains: Vec::new(),
            contact: ContactScratch::default(),
            liquid_start: Vec::new(),
            membrane_start: Vec::new(),
            crossings: Vec::new(),
            surface: SurfacePass::default(),
        };
        let mut world = Self { fluid, sph, membrane, springs, actuator, params, clock: Clock::default(), forces, observers, scratch };
        world.sync_clocks();
        world.build_sealed_wall()?;
        world.observers.wall_origin = world.wall_com();
        world.check_time_step()?;
        Ok(world)
    }

    /// The wall's surface, the swept check's and the sealed contact's, from
    /// [`WallSurface::from_membrane`], then the optional support terms of the wall
    /// (docs/sealed-wall.md §4, "Wiring"): the sealed contact when `params.surface` is set (its
    /// law from the heaviest liquid particle's 3D mass), [`LumenSupport`] when `params.lumen`
    /// is set, [`TransverseAnchor`] when `params.transverse_anchor` is set.
    fn build_sealed_wall(&mut self) -> Result<(), CouplingError> {
        let surface = WallSurface::from_membrane(&self.membrane);
        if let Some(p) = &self.params.surface {
            let surface = surface.clone()?;
            let heaviest = self.fluid.masses.iter().cloned().fold(0.0, f64::max) * self.fluid_mass_factor();
            let law = WallForceLaw::from_rule(p, heaviest)?;
            self.forces.sealed_contact = Some(SealedWallContact {
                contact: SurfaceContact::new(law),
                surface,
                depth: self.params.depth,
                reference_speed: p.reference_speed,
            });
        }
        // The swept check's surface: only where it runs (see `count_crossings`).
        let check = self.params.surface.is_some() || self.params.crossing_guard.sealed || self.params.count_crossings;
        self.observers.wall_surface = surface.ok().filter(|_| check);
        let hoop = self.springs.law.stiffness;
        if let Some(p) = &self.params.lumen {
            self.forces.supports.push(Box::new(LumenSupport::from_rule(p, &self.membrane, hoop)?));
        }
        if let Some(p) = &self.params.transverse_anchor {
            self.forces.supports.push(Box::new(TransverseAnchor::new(p, &self.membrane, hoop)?));
        }
        Ok(())
    }

    /// Both bodies as the two-body terms read them (the scratch as the last evaluation left it).
    pub(crate) fn coupled_state(&self) -> CoupledState<'_, D> {
        CoupledState {
            fluid: &self.fluid,
            membrane: &self.membrane,
            domain: &self.sph.domain,
            bonded: &self.forces.bonded,
            scratch: &self.scratch.contact,
        }
    }

    /// The cosine fluid–membrane contact of `params.contact` (the contact unless sealed).
    pub(crate) fn cosine_contact(&self) -> FluidMembraneContact {
        FluidMembraneContact { law: self.params.contact, depth: self.params.depth }
    }

    /// The axial anchor of `params.anchor_stiffness`.
    pub(crate) fn axial_anchor(&self) -> AxialAnchor<'_> {
        AxialAnchor { stiffness: self.params.anchor_stiffness, origin: &self.forces.anchor_origin }
    }

    /// The wall's surface of the swept check (`None` where the check does not run, see
    /// [`WorldParameters::count_crossings`]).
    pub fn wall_surface(&self) -> Option<&WallSurface<D>> {
        self.observers.wall_surface.as_ref()
    }

    /// The sealed wall's contact, when [`WorldParameters::surface`] is set.
    pub fn sealed_contact(&self) -> Option<&SealedWallContact<D>> {
        self.forces.sealed_contact.as_ref()
    }

    /// The liquid particles the last step's swept check found crossing the wall, sorted by
    /// (particle, element).
    pub fn crossings(&self) -> &[Crossing] {
        &self.scratch.crossings
    }

    /// Number of luminal liquid particles.
    pub fn luminal_count(&self) -> usize {
        self.observers.luminal_count
    }

    /// Whether fluid particle `i` counts as luminal liquid.
    pub fn is_luminal(&self, i: usize) -> bool {
        self.observers.luminal[i]
    }

    /// The radius the membrane settled at (R before [`World::settle`]), m.
    pub fn settled_radius(&self) -> f64 {
        self.observers.settled_radius
    }

    /// The world's clock: the one reader of steps and time. The membrane's
    /// (`Membrane::time`, `Membrane::steps`) and the SPH solver's (`Solver::time`,
    /// `Solver::steps`) read the same after every step and restart.
    pub fn clock(&self) -> Clock {
        self.clock
    }

    /// Time since the clock started, s.
    pub fn time(&self) -> f64 {
        self.clock.time
    }

    /// Steps since the clock started.
    pub fn steps(&self) -> u64 {
        self.clock.steps
    }

    /// Sets the membrane's and the SPH solver's clocks from the world's.
    fn sync_clocks(&mut self) {
        let Clock { steps, time } = self.clock;
        self.membrane.steps = steps;
        self.membrane.time = time;
        self.sph.set_clock(steps, time);
    }

    /// Total particles (liquid + membrane).
    pub fn particle_count(&self) -> usize {
        self.fluid.len() + self.membrane.len()
    }

    /// In 2D a fluid particle stands for a column of `depth`: its 3D mass is m·depth.
    pub(crate) fn fluid_mass_factor(&self) -> f64 {
        if D == 2 {
            self.params.depth
        } else {
            1.0
        }
    }

    /// Registers a further force term of the wall; it adds into the membrane's accelerations
    /// after the springs, the actuator and the anchor, from the next force evaluation on.
    pub fn add_wall_term(&mut self, term: Box<dyn ForceTerm<D, Membrane<D>>>) {
        self.forces.registered.wall.push(term);
    }

    /// Registers a further two-body force term; it adds into the liquid-then-membrane
    /// accelerations of the [`CoupledState`] after the repulsion and the contact, from the
    /// next force evaluation on.
    pub fn add_coupled_term(&mut self, term: Box<CoupledTerm<D>>) {
        self.forces.registered.coupled.push(term);
    }

    /// Evaluates all forces at the current state (done automatically before the first step).
    pub fn initialize(&mut self) -> Result<(), StepError> {
        let step = self.clock.steps;
        self.sph.compute_forces(&mut self.fluid).map_err(|source| StepError::Sph { step, source })?;
        self.evaluate_interactions(false);
        self.forces.initialized = true;
        Ok(())
    }

    /// Re-evaluates the wall's accelerations (springs, actuator, anchor, membrane
    /// repulsion) and the fluid–membrane contact at the current positions, as steps 3–4 of
    /// [`World::step`] do; the contact is added to the liquid's stored accelerations again,
    /// so this is for timing the wall's share of a step (`peristalsis bench contact`), not
    /// for use between steps.
    pub fn evaluate_wall_forces(&mut self) {
        self.evaluate_interactions(false);
    }

    /// The terms that read the membrane alone, in the order they add: springs, actuator,
    /// anchor (when its stiffness is positive), then the registered wall terms.
    fn add_wall_terms(&mut self) {
        let n = self.fluid.len();
        let wall = &mut self.forces.accelerations[n..];
        wall.iter_mut().for_each(|a| *a = Vector::<D>::zeros());
        let m = &self.membrane;
        self.springs.add_accelerations(m, wall);
        self.actuator.add_accelerations(m, wall);
        if self.params.anchor_stiffness > 0.0 {
            AxialAnchor { stiffness: self.params.anchor_stiffness, origin: &self.forces.anchor_origin }.add_accelerations(m, wall);
        }
        for term in self.forces.supports.iter().chain(&self.forces.registered.wall) {
            term.add_accelerations(m, wall);
        }
    }

    /// Bins both bodies for the two-body terms. Only a periodic axis shorter than two cutoffs
    /// fails (the scene builders exclude it): then no two-body term acts at all, neither the
    /// repulsion nor the contact. The liquid is not binned where nothing reads its cell list
    /// (the sealed contact in place of the cosine one, no further two-body term).
    fn bin_for_contact(&mut self) {
        let domain = &self.sph.domain;
        let cells = &mut self.scratch.contact;
        let cutoff = self.params.contact.cutoff;
        let liquid_read = self.forces.sealed_contact.is_none() || !self.forces.registered.coupled.is_empty();
        let fits = if liquid_read {
            rebin(&mut cells.fluid_cells, domain, &self.fluid.positions, cutoff);
            cells.fluid_cells.is_some()
        } else {
            cells.fluid_cells = None;
            // What binning the liquid would have found (the cell list's only failure).
            (0..D).all(|a| !domain.periodic[a] || domain.upper[a] - domain.lower[a] >= 2.0 * cutoff)
        };
        match self.params.membrane_repulsion {
            Some(rep) if fits => {
                rebin(&mut cells.membrane_cells, domain, &self.membrane.positions, rep.cutoff);
                if cells.membrane_cells.is_none() {
                    cells.fluid_cells = None;
                }
            }
            _ => cells.membrane_cells = None,
        }
    }

    /// Steps 3–4 of [`World::step`]: the wall's terms, then the two-body terms on the
    /// liquid-then-membrane array, whose liquid part is the SPH solver's accelerations
    /// (copied in and back exactly, so every term adds onto the sums it always added onto).
    /// With `sweep` (a step's evaluation) and the sealed contact, the swept check of the
    /// step's drift runs in the contact's pass over the liquid ([`SurfacePass`]).
    fn evaluate_interactions(&mut self, sweep: bool) {
        let n = self.fluid.len();
        self.forces.accelerations.resize(n + self.membrane.len(), Vector::<D>::zeros());
        self.add_wall_terms();
        self.bin_for_contact();
        let forces = &mut self.forces;
        forces.accelerations[..n].copy_from_slice(self.sph.accelerations());
        let state = CoupledState {
            fluid: &self.fluid,
            membrane: &self.membrane,
            domain: &self.sph.domain,
            bonded: &forces.bonded,
            scratch: &self.scratch.contact,
        };
        if let Some(law) = self.params.membrane_repulsion {
            MembraneRepulsion { law }.add_accelerations(&state, &mut forces.accelerations);
        }
        match &forces.sealed_contact {
            Some(sealed) => {
                let input = PassInput {
                    surface: &sealed.surface,
                    domain: state.domain,
                    liquid: &self.fluid.positions,
                    membrane: &self.membrane.positions,
                };
                let (pass, crossings) = (&mut self.scratch.surface, &mut self.scratch.crossings);
                let (liquid_start, membrane_start) = (&self.scratch.liquid_start, &self.scratch.membrane_start);
                let swept = (sweep && self.observers.wall_surface.is_some()).then_some((&liquid_start[..], &membrane_start[..]));
                let kinds = &self.fluid.kinds;
                pass.run(&input, Some(&sealed.contact), swept, |i| kinds[i] == ParticleKind::Fluid);
                if swept.is_some() {
                    std::mem::swap(crossings, &mut pass.crossings);
                }
                sealed.apply(&pass.hits, &state, &mut forces.accelerations);
            }
            None => FluidMembraneContact { law: self.params.contact, depth: self.params.depth }
                .add_accelerations(&state, &mut forces.accelerations),
        }
        for term in &forces.registered.coupled {
            term.add_accelerations(&state, &mut forces.accelerations);
        }
        self.sph.accelerations_mut().copy_from_slice(&forces.accelerations[..n]);
    }

    /// The membrane's half kick (v += ½dt a) and, when `drift`, its drift x += dt v (wrapped
    /// into the box).
    fn kick_membrane(&mut self, dt: f64, drift: bool) {
        let n = self.fluid.len();
        let m = &mut self.membrane;
        for (p, a) in self.forces.accelerations[n..].iter().enumerate() {
            m.velocities[p] += *a * (0.5 * dt);
            if drift {
                let v = m.velocities[p];
                m.positions[p] += v * dt;
                let (x, img) = (&mut m.positions[p], &mut m.images[p]);
                m.domain.wrap(x, img);
            }
        }
    }

    /// Marks the propulsive rings as visited and moves the wave (it does not travel while
    /// the actuator is off, as during settling).
    fn advance_wave(&mut self, dt: f64) {
        if self.actuator.enabled {
            let first = self.actuator.propulsive_ring(&self.membrane);
            for k in 0..self.actuator.section_rings {
                let r = (first + k) % self.membrane.layout.rings;
                self.observers.visited[r] = true;
            }
            self.actuator.advance(&self.membrane, dt);
        }
    }

    /// Advances the world by one time step: the pipeline of the module docs.
    pub fn step(&mut self) -> Result<StepStats, StepError> {
        if !self.forces.initialized {
            self.initialize()?;
        }
        let dt = self.params.time_step;
        let step = self.clock.steps + 1;
        if self.observers.wall_surface.is_some() {
            self.scratch.liquid_start.clone_from(&self.fluid.positions);
            self.scratch.membrane_start.clone_from(&self.membrane.positions);
        }
        self.sph.initial_integrate(&mut self.fluid, dt).map_err(|source| StepError::Sph { step, source })?;
        self.kick_membrane(dt, true);
        // With the sealed contact the swept check runs in its pass (same crossings).
        if self.forces.sealed_contact.is_none() {
            self.sweep();
        }
        self.sph.compute_forces_extrapolated(&mut self.fluid).map_err(|source| StepError::Sph { step, source })?;
        self.evaluate_interactions(true);
        self.sph.final_integrate(&mut self.fluid, dt);
        self.kick_membrane(dt, false);
        self.advance_wave(dt);
        self.clock.tick(dt);
        self.sync_clocks();
        self.guard()
    }

    /// The swept crossing check of the drift just made (docs/sealed-wall.md §1): the liquid
    /// and the membrane moved on straight lines from the saved start positions.
    fn sweep(&mut self) {
        let Some(surface) = &self.observers.wall_surface else { return };
        let s = &mut self.scratch;
        let input = PassInput { surface, domain: &self.sph.domain, liquid: &self.fluid.positions, membrane: &self.membrane.positions };
        let kinds = &self.fluid.kinds;
        s.surface.run(&input, None, Some((&s.liquid_start, &s.membrane_start)), |i| kinds[i] == ParticleKind::Fluid);
        std::mem::swap(&mut s.crossings, &mut s.surface.crossings);
    }

    /// Runs `duration` seconds with the actuator off, then records the settled radius and
    /// restarts the clock (docs/model.md §1.4: the start is not at rest).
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
        self.observers.settled_radius = self.membrane.mean_radius();
        self.observers.visited.iter_mut().for_each(|v| *v = false);
        self.clock = Clock::default();
        self.sync_clocks();
        Ok(())
    }

    /// Total axial-and-transverse momentum of liquid and membrane, kg·m/s (liquid in 3D
    /// units: m·depth in 2D).
    pub fn total_momentum(&self) -> Vector<D> {
        self.fluid.fluid_momentum() * self.fluid_mass_factor() + self.membrane.momentum()
    }
}

/// Bins `positions` into the cell list in `slot`, rebuilt in place (its arrays reused, so a
/// step allocates nothing); `None` where binning fails (a periodic axis shorter than two
/// cutoffs).
fn rebin<const D: usize>(slot: &mut Option<CellList<D>>, domain: &Domain<D>, positions: &[Vector<D>], cutoff: f64) {
    let mut cells = slot.take().unwrap_or_else(|| CellList::empty(domain));
    *slot = cells.rebuild(domain, positions, cutoff).is_ok().then_some(cells);
}
