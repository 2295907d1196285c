//! Ready-made worlds, each parameterised by resolution.
//!
//! * [`tube`] with [`Liquid::Bath`]: the paper's scene (docs/model.md §1.1): a periodic tube of
//!   `rings × particles_per_ring` membrane particles in a periodic box of liquid filled at
//!   the lattice pitch dL = 2πR/particles_per_ring, inside and outside the tube, minus the
//!   sites the membrane occupies. At paper resolution: 2500 membrane and ~12,100 liquid.
//! * [`tube`] with [`Liquid::LumenOnly`]: the same tube with liquid inside only.
//! * [`channel`]: a 2D channel between two membrane walls.
//! * Any of them with a **bolus** ([`SceneParameters::bolus_length`]): the lumen holds liquid
//!   only over a set axial length, starting at the receiving segment (just ahead of the
//!   propulsive segment at x_c = 0), the rest of the lumen empty (the bath, if any, stays).
//!   Where the content is a bolus, its position relative to the wave is information (the
//!   omniscient baseline's input, docs/model.md §4); in a lumen full of liquid it is only the
//!   wave's phase.
//!
//! **Resolution scaling.** Parameters are given at the paper's resolution (25 particles per
//! ring); at another resolution, with s = dL/dL_paper, the builders keep the physics per unit
//! wall area and per unit volume: masses ρ₀dL³, SPH support 2dL, contact cutoff ∝ s,
//! contact energy ∝ s³ (so its force ∝ s², like the actuator force f ∝ s², both per particle
//! whose wall area ∝ s²). Spring stiffness is kept (a square spring lattice has a 2D modulus
//! ≈ k independent of its pitch). The tube length L = rings·dL is kept by default
//! (rings = 4·particles_per_ring). [`Geometry`] is the one place these lengths and scale
//! factors are computed; the scenario files and the LAMMPS export read them from it.

use crate::{CosineContact, CouplingError, PeristalticActuator, World, WorldBuilder, WorldParameters};
use peristalsis_core::{paper, Domain, Vector};
use peristalsis_lsm::{ChannelParameters, SpringNetwork, TubeParameters};
use peristalsis_sph::kernel::{AnyKernel, KernelKind};
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Viscosity};
use peristalsis_sph::{ParticleKind, Particles, Solver, Tait};
use serde::{Deserialize, Serialize};

/// The paper's tube radius, m ([`paper::RADIUS`]).
pub const PAPER_RADIUS: f64 = paper::RADIUS;
/// The paper's particles per ring ([`paper::PARTICLES_PER_RING`]).
pub const PAPER_PARTICLES_PER_RING: usize = paper::PARTICLES_PER_RING;
/// Side of the periodic liquid box across the tube (bath only), in lattice pitches
/// (docs/model.md §1.1).
pub const BATH_PITCHES: usize = 11;

/// The geometry of a scene at one resolution: lattice pitch, SPH support, tube length, and
/// the factors that carry per-particle quantities given at the paper's resolution to this one
/// (module docs, "Resolution scaling").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Membrane particles per ring.
    pub particles_per_ring: usize,
    /// Rings along the axis.
    pub rings: usize,
    /// Tube radius R (channel half-width), m.
    pub radius: f64,
}

impl Geometry {
    /// The geometry at the paper's radius; `rings` defaults to [`Geometry::default_rings`].
    pub fn new(particles_per_ring: usize, rings: Option<usize>) -> Self {
        Self { particles_per_ring, rings: rings.unwrap_or(Self::default_rings(particles_per_ring)), radius: PAPER_RADIUS }
    }

    /// Rings unless given: 4·particles_per_ring, which keeps the paper's tube length
    /// L = 100·dL_paper = 0.628 m at every resolution.
    pub fn default_rings(particles_per_ring: usize) -> usize {
        4 * particles_per_ring
    }

    /// Lattice pitch dL = 2πR/particles_per_ring, m.
    pub fn pitch(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius / self.particles_per_ring as f64
    }

    /// SPH support H = 2·dL, m.
    pub fn support_radius(&self) -> f64 {
        2.0 * self.pitch()
    }

    /// Tube (channel) length L = rings·dL, m.
    pub fn length(&self) -> f64 {
        self.rings as f64 * self.pitch()
    }

    /// Mass ρ₀dL³ of a particle at rest density `rest_density` (kg/m³), kg.
    pub fn particle_mass(&self, rest_density: f64) -> f64 {
        let dl = self.pitch();
        rest_density * dl * dl * dl
    }

    /// s = dL/dL_paper = 25/particles_per_ring: lengths given at the paper's resolution
    /// (the contact cutoff) scale by s.
    pub fn length_scale(&self) -> f64 {
        1.0 / (self.particles_per_ring as f64 / PAPER_PARTICLES_PER_RING as f64)
    }

    /// s²: per-particle forces given at the paper's resolution (the actuator's f) scale by the
    /// particle's wall area.
    pub fn force_scale(&self) -> f64 {
        let s = self.length_scale();
        s * s
    }
}

/// Where the liquid is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Liquid {
    /// Inside and outside the tube, in a periodic box (the paper, docs/model.md §1.1).
    Bath,
    /// Inside the tube only.
    LumenOnly,
}

/// Parameters of the ready-made scenes (values at the paper's resolution; see the module
/// docs for how they scale).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SceneParameters {
    /// Membrane particles per ring. Default 25; range [8, 200].
    pub particles_per_ring: usize,
    /// Rings. Default `None` = 4·particles_per_ring (the paper's tube length).
    pub rings: Option<usize>,
    /// Tube radius R (channel half-width), m. Default 0.025.
    pub radius: f64,
    /// Side of the periodic liquid box across the tube (bath only), in lattice pitches.
    /// Default 11 (docs/model.md §1.1).
    pub bath_pitches: usize,
    /// Rest density ρ₀, kg/m³. Default 1000.
    pub rest_density: f64,
    /// Sound speed c₀, m/s. Default 0.5 (the paper's: 0.005, 0.05, 0.5).
    pub sound_speed: f64,
    /// SPH kernel (the sph crate's registry), built with support H = 2·dL. Default Lucy (LAMMPS
    /// `sph/taitwater`, docs/model.md §2.1).
    pub kernel: KernelKind,
    /// Viscosity model (the sph crate's registry, docs/model.md §2). Default Monaghan with α = 1
    /// (LAMMPS-compatible).
    pub viscosity: AnyViscosity,
    /// Spring stiffness k (F = k(r − r₀)), N/m. Default 0.5 (docs/model.md §1.2).
    pub spring_stiffness: f64,
    /// Axial length of the luminal bolus, m: luminal liquid is placed only at
    /// x ∈ [x₀, x₀ + bolus_length) with x₀ = actuator.section_rings·dL (the receiving
    /// segment's start). Default `None` = the whole lumen is full; range (0, L] with
    /// L = rings·dL.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bolus_length: Option<f64>,
    /// Verlet skin of the liquid's neighbour list, as a fraction of the SPH support.
    /// Default 0.1; range [0, 1] (a performance knob only: results are the same).
    pub neighbour_skin: f64,
    /// World parameters (time step, contact, guard...), contact at paper resolution.
    pub world: WorldParameters,
    /// The actuator, force at paper resolution.
    pub actuator: PeristalticActuator,
}

impl Default for SceneParameters {
    fn default() -> Self {
        Self {
            particles_per_ring: PAPER_PARTICLES_PER_RING,
            rings: None,
            radius: PAPER_RADIUS,
            bath_pitches: BATH_PITCHES,
            rest_density: paper::REST_DENSITY,
            sound_speed: 0.5,
            kernel: KernelKind::Lucy,
            viscosity: AnyViscosity::Monaghan(Monaghan { alpha: paper::LAMMPS_ALPHA }),
            spring_stiffness: paper::SPRING_CONSTANT,
            bolus_length: None,
            neighbour_skin: 0.1,
            world: WorldParameters::default(),
            actuator: PeristalticActuator::default(),
        }
    }
}

impl SceneParameters {
    /// Checks the scene fields (the world and actuator are checked when the world is built).
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(8..=200).contains(&self.particles_per_ring) {
            return Err(CouplingError::Invalid {
                field: "particles_per_ring",
                value: self.particles_per_ring as f64,
                limit: "must lie in [8, 200]",
            });
        }
        if let Some(r) = self.rings {
            if r < 4 {
                return Err(CouplingError::Invalid { field: "rings", value: r as f64, limit: "must be ≥ 4" });
            }
        }
        for (field, v) in [
            ("radius", self.radius),
            ("rest_density", self.rest_density),
            ("sound_speed", self.sound_speed),
            ("spring_stiffness", self.spring_stiffness),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CouplingError::Invalid { field, value: v, limit: "must be positive and finite" });
            }
        }
        if let Some(b) = self.bolus_length {
            let length = self.ring_count() as f64 * self.pitch();
            if !(b.is_finite() && b > 0.0 && b <= length * (1.0 + 1e-12)) {
                return Err(CouplingError::Invalid { field: "bolus_length", value: b, limit: "must lie in (0, L = rings·dL] m" });
            }
        }
        if self.bath_pitches < 5 {
            return Err(CouplingError::Invalid { field: "bath_pitches", value: self.bath_pitches as f64, limit: "must be ≥ 5" });
        }
        Ok(())
    }

    /// The liquid's solver: the kernel of support `support_radius` (m), Tait with ρ₀ and c₀, the
    /// viscosity (checked against its ranges), the neighbour skin.
    fn liquid_solver<const D: usize>(
        &self,
        support_radius: f64,
        domain: Domain<D>,
    ) -> Result<Solver<D, AnyKernel, AnyViscosity>, CouplingError> {
        self.viscosity.validate()?;
        let kernel = AnyKernel::new(self.kernel, support_radius, D)?;
        Ok(Solver::new(kernel, Tait::new(self.rest_density, self.sound_speed)?, self.viscosity, domain)?.with_skin(self.neighbour_skin)?)
    }

    /// The scene's [`Geometry`].
    pub fn geometry(&self) -> Geometry {
        Geometry { radius: self.radius, ..Geometry::new(self.particles_per_ring, self.rings) }
    }

    /// Lattice pitch dL = 2πR/particles_per_ring, m.
    pub fn pitch(&self) -> f64 {
        self.geometry().pitch()
    }

    /// Number of rings.
    pub fn ring_count(&self) -> usize {
        self.geometry().rings
    }

    /// Whether a luminal liquid site at axial position `x` (m) is part of the content: always
    /// for a full lumen, inside [x₀, x₀ + bolus_length) for a bolus.
    fn holds_content(&self, x: f64) -> bool {
        match self.bolus_length {
            None => true,
            Some(b) => {
                let start = self.actuator.section_rings as f64 * self.pitch();
                (start..start + b).contains(&x)
            }
        }
    }

    /// The world and actuator parameters scaled to this resolution.
    fn scaled(&self) -> (WorldParameters, PeristalticActuator) {
        let g = self.geometry();
        let s = g.length_scale();
        let mut world = self.world.clone();
        // Contact energy ∝ s³, so its force ∝ s² like the actuator's; cutoff ∝ s.
        fn scale_contact(c: CosineContact, s: f64) -> CosineContact {
            CosineContact { strength: c.strength * s * s * s, cutoff: c.cutoff * s }
        }
        world.contact = scale_contact(world.contact, s);
        world.membrane_repulsion = world.membrane_repulsion.map(|c| scale_contact(c, s));
        world.depth = g.pitch();
        let mut actuator = self.actuator;
        actuator.force *= g.force_scale();
        (world, actuator)
    }
}

/// The tube scene, in a bath or with liquid in the lumen only.
pub fn tube(params: &SceneParameters, liquid: Liquid) -> Result<World<3, AnyKernel, AnyViscosity>, CouplingError> {
    tube_builder(params, liquid)?.build()
}

/// The builder of the [`tube`] scene (its world not yet assembled, e.g. to be built
/// [`WorldBuilder::sealed`]).
pub fn tube_builder(params: &SceneParameters, liquid: Liquid) -> Result<WorldBuilder<3, AnyKernel, AnyViscosity>, CouplingError> {
    params.validate()?;
    let geometry = params.geometry();
    let (dl, rings, rho0) = (geometry.pitch(), geometry.rings, params.rest_density);
    let mass = geometry.particle_mass(rho0);
    let membrane = TubeParameters {
        rings,
        particles_per_ring: params.particles_per_ring,
        radius: params.radius,
        axial_pitch: dl,
        particle_mass: mass,
        ..TubeParameters::default()
    }
    .build()?;
    let half_box = 0.5 * params.bath_pitches as f64 * dl;
    let length = rings as f64 * dl;
    // Same x range as the membrane's own box, so both wrap alike.
    let lower = Vector::<3>::new(-0.5 * dl, -half_box, -half_box);
    let upper = Vector::<3>::new(length - 0.5 * dl, half_box, half_box);
    let bath = liquid == Liquid::Bath;
    let domain = Domain::<3>::new(lower, upper, [true, bath, bath])?;
    let mut fluid = Particles::<3>::new();
    let across = params.bath_pitches;
    for i in 0..rings {
        for j in 0..across {
            for k in 0..across {
                // Staggered half a pitch from the ring planes: no site falls on the wall.
                let x = Vector::<3>::new((i as f64 + 0.5) * dl, -half_box + (j as f64 + 0.5) * dl, -half_box + (k as f64 + 0.5) * dl);
                let r = (x[1] * x[1] + x[2] * x[2]).sqrt();
                if !bath && r >= params.radius {
                    continue;
                }
                if r < params.radius && !params.holds_content(x[0]) {
                    continue;
                }
                // "Minus the sites the membrane occupies": none within half a pitch of the wall.
                let occupied = [i, (i + 1) % rings].iter().any(|&ring| {
                    (0..params.particles_per_ring)
                        .any(|p| domain.minimum_image(membrane.positions[ring * params.particles_per_ring + p] - x).norm() < 0.5 * dl)
                });
                if !occupied {
                    fluid.push(ParticleKind::Fluid, x, Vector::<3>::zeros(), mass, rho0);
                }
            }
        }
    }
    let sph = params.liquid_solver(geometry.support_radius(), domain)?;
    let (world, actuator) = params.scaled();
    Ok(World::builder(fluid, sph, membrane, SpringNetwork::hookean(params.spring_stiffness)?, actuator, world))
}

/// A 2D channel between two membrane walls at y = ±R, liquid between them.
pub fn channel(params: &SceneParameters) -> Result<World<2, AnyKernel, AnyViscosity>, CouplingError> {
    channel_builder(params)?.build()
}

/// The builder of the [`channel`] scene (its world not yet assembled, e.g. to be built
/// [`WorldBuilder::sealed`]).
pub fn channel_builder(params: &SceneParameters) -> Result<WorldBuilder<2, AnyKernel, AnyViscosity>, CouplingError> {
    params.validate()?;
    let geometry = params.geometry();
    let (dl, rings, rho0) = (geometry.pitch(), geometry.rings, params.rest_density);
    let mass = geometry.particle_mass(rho0);
    let membrane = ChannelParameters {
        columns: rings,
        axial_pitch: dl,
        half_width: params.radius,
        particle_mass: mass,
        depth: dl,
        ..ChannelParameters::default()
    }
    .build()?;
    let length = rings as f64 * dl;
    let half = 2.0 * params.radius;
    let domain = Domain::<2>::new(Vector::<2>::new(-0.5 * dl, -half), Vector::<2>::new(length - 0.5 * dl, half), [true, false])?;
    let mut fluid = Particles::<2>::new();
    let rows = (2.0 * params.radius / dl).floor() as usize;
    let offset = -(rows as f64) * 0.5 * dl;
    for i in 0..rings {
        for j in 0..rows {
            let x = Vector::<2>::new((i as f64 + 0.5) * dl, offset + (j as f64 + 0.5) * dl);
            if !params.holds_content(x[0]) {
                continue;
            }
            // 2D particles are per unit depth: m = ρ₀dL² (the world multiplies by the depth
            // where a 3D mass is needed).
            fluid.push(ParticleKind::Fluid, x, Vector::<2>::zeros(), rho0 * dl * dl, rho0);
        }
    }
    let sph = params.liquid_solver(geometry.support_radius(), domain)?;
    let (world, actuator) = params.scaled();
    Ok(World::builder(fluid, sph, membrane, SpringNetwork::hookean(params.spring_stiffness)?, actuator, world))
}
