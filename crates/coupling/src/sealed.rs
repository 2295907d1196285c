//! Sealed scenes (docs/sealed-wall.md §4 "Wiring"): a world of [`crate::scenes`]
//! turned into one whose wall liquid cannot cross.
//!
//! [`WorldBuilder::sealed`] (and [`seal`], its wrapper for a built world), before the world is
//! assembled,
//! * sets [`WorldParameters::surface`](crate::WorldParameters::surface) (the surface contact
//!   in place of the cosine one; range r0 = dL/2 of the scene's lattice unless given), the
//!   sealed [`CrossingGuard`] in place of the leak guard (`guard.stop_on_leak = false`), the lumen support (tubes) or the transverse anchor
//!   (channels), the membrane repulsion off and the time step (default 1e-3 s: the wall-force
//!   limit at v_ref = 0.4 m/s is 2.08e-3 s, docs/sealed-wall.md §1 "Time step");
//! * bounds the occlusion of a tube: the actuator's push stops at r_occ, by the statics rule
//!   ([`statics_occlusion_fraction`]: the deepest r_occ at which the ring 2 behind a held
//!   section is statically within 5% of R, searched from the lattice rule r_min + r0,
//!   [`occlusion_fraction`]; 0.52906 R on the paper tube, ≈ 8 s of the build; docs/sealed-wall.md
//!   §2 "Bounded occlusion");
//! * turns on the actuator's sub-pitch section ([`PeristalticActuator::sub_pitch`]), tubes
//!   and channels (docs/decisions.md "Rings that reopen: the full case");
//! * removes every liquid particle that starts within the wall force's range of the surface
//!   ([`liquid_within_range`]; the paper's bath has ~2,400 such sites, where U would be up to
//!   10⁵ times the barrier), so the world's luminal set is that of the remaining liquid.

use crate::surface::{CrossingGuard, SurfaceContact, SurfaceContactParameters, SurfaceState, WallForceLaw, WallSurface};
use crate::PeristalticActuator;
use crate::{CouplingError, World, WorldBuilder};
use peristalsis_core::{Domain, Vector};
use peristalsis_lsm::{LatticeShape, LumenParameters, Membrane, SpringNetwork, TransverseAnchorParameters};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::{ParticleKind, Particles};
use serde::{Deserialize, Serialize};

mod cache;
pub use cache::OcclusionCache;

/// How [`WorldBuilder::sealed`] makes a world sealed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SealOptions {
    /// The surface contact. Default `None` = [`SurfaceContactParameters::default`] with its
    /// range r0 set to half the scene's lattice pitch (3.1416e-3 m at the paper's resolution,
    /// docs/sealed-wall.md §1 "The wall force").
    pub surface: Option<SurfaceContactParameters>,
    /// Liquid particles closer to the surface than `(1 + clearance_margin)·r0` are removed.
    /// Default 0 (exactly the range); valid [0, 1].
    pub clearance_margin: f64,
    /// Lumen support of a tube (ignored for a channel). Default the rule's
    /// ([`LumenParameters::default`]), its `design_force` given at the paper's resolution
    /// and scaled by (dL_paper/dL)² like the actuator's force; `None` = off.
    pub lumen: Option<LumenParameters>,
    /// Transverse anchor of a channel (ignored for a tube). Default the rule's; `None` = off.
    pub transverse_anchor: Option<TransverseAnchorParameters>,
    /// Keep the membrane–membrane repulsion. Default false (the lumen support keeps the
    /// rings open, docs/sealed-wall.md §4 "Scenarios and presets").
    pub membrane_repulsion: bool,
    /// Time step, s. Default 1e-3; valid (0, ∞), checked against the world's limits (which
    /// include the wall force's).
    pub time_step: f64,
    /// The guard's largest tolerated |ρ/ρ₀ − 1| in the sealed world (replaces
    /// [`GuardParameters::max_density_error`](crate::GuardParameters::max_density_error), a
    /// runaway detector). Default `None` = the rule `(R/r_min)² − 1` with r_min/R the lumen
    /// support's `minimum_lumen_fraction` (its default 0.25, also for a channel or without a
    /// lumen support): 15. The densest a closing section's content can become is all of it
    /// squeezed into the minimum lumen, which the paper's wall never reached because that
    /// content leaked out (docs/decisions.md, "Sealed wall"). Valid (0, ∞).
    pub max_density_error: Option<f64>,
    /// Bound the occlusion of a tube (ignored for a channel): the actuator's push on a particle
    /// stops at the occlusion radius r_occ ([`PeristalticActuator::occlusion_fraction`](crate::PeristalticActuator)).
    /// Default true (docs/decisions.md "Rings that reopen: bounded occlusion").
    pub bounded_occlusion: bool,
    /// r_occ/R when `bounded_occlusion`; `None` (default) = the statics rule
    /// [`statics_occlusion_fraction`] (the deepest r_occ at which the ring 2 behind a held
    /// section is statically within 5% of R, the `ring-reopens` criterion), searched from the
    /// lattice rule [`occlusion_fraction`] `(r_min + r0)/R` (r_min of `lumen`, 0 without it;
    /// r0 the surface range), which it returns when that already holds; the lattice rule
    /// alone without a lumen support. Paper tube: 0.52906 (lattice rule 0.3757). Valid: (0, 1).
    pub occlusion_fraction: Option<f64>,
    /// The actuator's sub-pitch section ([`PeristalticActuator::sub_pitch`]): the rear and
    /// front rings are pushed by the fraction of them the section covers, so no ring is
    /// released at once. Default true (docs/decisions.md "Rings that reopen: the full case").
    pub sub_pitch: bool,
}

impl Default for SealOptions {
    fn default() -> Self {
        Self {
            surface: None,
            clearance_margin: 0.0,
            lumen: Some(LumenParameters::default()),
            transverse_anchor: Some(TransverseAnchorParameters::default()),
            membrane_repulsion: false,
            time_step: 1e-3,
            max_density_error: None,
            bounded_occlusion: true,
            occlusion_fraction: None,
            sub_pitch: true,
        }
    }
}

impl SealOptions {
    /// The sealed guard's density limit: `max_density_error`, or the rule `(R/r_min)² − 1`.
    pub fn density_limit(&self) -> f64 {
        let fraction = self.lumen.as_ref().map_or(LumenParameters::default().minimum_lumen_fraction, |l| l.minimum_lumen_fraction);
        self.max_density_error.unwrap_or(fraction.powi(-2) - 1.0)
    }

    /// Checks the fields (the rest is checked when the world is built).
    pub fn validate(&self) -> Result<(), CouplingError> {
        if !(self.clearance_margin.is_finite() && (0.0..=1.0).contains(&self.clearance_margin)) {
            return Err(CouplingError::Invalid {
                field: "seal.clearance_margin",
                value: self.clearance_margin,
                limit: "must lie in [0, 1]",
            });
        }
        let density = self.density_limit();
        if !(density.is_finite() && density > 0.0) {
            return Err(CouplingError::Invalid { field: "seal.max_density_error", value: density, limit: "must be positive" });
        }
        if !(self.time_step.is_finite() && self.time_step > 0.0) {
            return Err(CouplingError::Invalid { field: "seal.time_step", value: self.time_step, limit: "must be positive (s)" });
        }
        if let Some(f) = self.occlusion_fraction {
            if !(f.is_finite() && f > 0.0 && f < 1.0) {
                return Err(CouplingError::Invalid { field: "seal.occlusion_fraction", value: f, limit: "must lie in (0, 1)" });
            }
        }
        Ok(())
    }
}

/// The rule for the bounded occlusion, `r_occ/R = (r_min + r0)/R`: the liquid's lumen at
/// the occlusion is the lumen support's minimum lumen `r_min = minimum_lumen_fraction·R`
/// (R/4, docs/sealed-wall.md §2), and the liquid is held a wall force's range r0 off the
/// wall (the force rises without bound inside it), so the wall stops at r_min + r0 rather
/// than sealing the lumen by the numerics alone (docs/decisions.md "Rings that reopen:
/// bounded occlusion"). Paper tube (R = 0.025 m, r0 = dL/2 = 3.1416e-3 m): 0.3757;
/// the coarse tube of 12 per ring (r0 = 6.545e-3 m): 0.5118.
pub fn occlusion_fraction(minimum_lumen_fraction: f64, range: f64, radius: f64) -> f64 {
    minimum_lumen_fraction + range / radius
}

/// Drag rate of [`static_shoulder`]'s relaxation, 1/s: ≈ 0.2 of critical for the paper
/// ring's breathing mode (ω = 11.2 rad/s), whose start decays as e^(−γt/2) (e^(−15) in 6 s).
/// The profile does not settle further: the bounded occlusion pushes a particle only while
/// r > r_occ, so the section dithers at r_occ (kinetic energy ≈ 1e-6 J on the paper tube at
/// any length from 3 to 24 s) and the ring 2 behind its rear reads ±1.5e-4 about its mean.
const SHOULDER_DRAG: f64 = 5.0;
/// Steps of [`static_shoulder`]'s relaxation (at the membrane's default 2e-3 s: 6 s).
const SHOULDER_STEPS: u64 = 3000;
/// Largest |R_ring/R − 1| of a reopened ring: what the sealed wall's rings must come back
/// to (the criterion of the statics rule and of the `ring-reopens` validation).
pub const REOPEN_TOLERANCE: f64 = 0.05;
/// Ring pitches the section's rear must be past a ring for the section to have passed it:
/// 1, the ring's axial springs join it to the next ring only, so from then on no ring it is
/// bonded to is pushed.
pub const PASSED_PITCHES: usize = 1;
/// The ring, counted behind the section's rear, whose static strain [`seal`]'s statics rule
/// bounds: 2, the ring where `ring-reopens` starts a ring's clock (the section's rear one
/// pitch past it, [`PASSED_PITCHES`]).
pub const STATICS_BEHIND: usize = PASSED_PITCHES + 1;
/// The bound on that ring's static |r̄/R − 1|: [`REOPEN_TOLERANCE`].
pub const STATICS_TOLERANCE: f64 = REOPEN_TOLERANCE;
/// Width of the bracket [`statics_occlusion_fraction`] stops at, in r_occ/R: below the
/// ±4e-4 the section's dither gives the depth (see [`SHOULDER_DRAG`]), so a finer search
/// would only resolve the dither.
pub const STATICS_BRACKET: f64 = 2.5e-4;
/// Upper end of [`statics_occlusion_fraction`]'s search, r_occ/R.
const STATICS_UPPER: f64 = 0.95;

/// The static shoulder behind a contracted section (docs/sealed-wall.md §2, "What holds the
/// rings out of 5%"): the membrane of a sealed tube `world` alone (its springs, its lumen
/// support, its actuator's force held on whole rings where it is, with
/// `occlusion_fraction`), relaxed by the velocity Verlet with a 5 s⁻¹ drag for 6 s. Call it
/// on a fresh world (the membrane at rest). The whole tube is relaxed: its length matters,
/// because the periodic tube's axial springs share the contracted section's slant, and a
/// 30-ring segment of the paper tube gave a shoulder of 0.353, 0.159 where the 100 rings give
/// 0.345, 0.124. Returns |r̄/R − 1| of the rings behind the section's rear
/// ring, nearest first (half the tube). Measured on the paper tube at the lattice rule's
/// 0.3757: 0.345, 0.124, 0.031, 0.007 (≈ 0.6 s).
pub fn static_shoulder<const D: usize, K: Kernel, V: Viscosity>(
    world: &World<D, K, V>,
    occlusion_fraction: f64,
) -> Result<Vec<f64>, CouplingError> {
    ShoulderParts::of_world(world)?.shoulder(occlusion_fraction)
}

/// What [`static_shoulder`] relaxes: a sealed tube's membrane, springs, actuator and lumen
/// support, from a world or from a [`WorldBuilder`]'s parts as the sealing sets them.
struct ShoulderParts<'a, const D: usize> {
    membrane: &'a Membrane<D>,
    springs: &'a SpringNetwork,
    actuator: &'a PeristalticActuator,
    lumen: &'a LumenParameters,
}

impl<'a, const D: usize> ShoulderParts<'a, D> {
    fn of_world<K: Kernel, V: Viscosity>(world: &'a World<D, K, V>) -> Result<Self, CouplingError> {
        let lumen = world.params.lumen.as_ref().ok_or(CouplingError::Invalid {
            field: "lumen",
            value: f64::NAN,
            limit: "the static shoulder needs the lumen support (a sealed tube)",
        })?;
        Ok(Self { membrane: &world.membrane, springs: &world.springs, actuator: &world.actuator, lumen })
    }

    /// [`static_shoulder`].
    fn shoulder(&self, occlusion_fraction: f64) -> Result<Vec<f64>, CouplingError> {
        use peristalsis_lsm::{LumenSupport, MembraneIntegrator, VelocityVerlet, VerletParameters};
        let (membrane, springs, actuator, lumen) = (self.membrane, self.springs, self.actuator, self.lumen);
        if membrane.layout.shape != LatticeShape::Tube {
            return Err(CouplingError::Invalid {
                field: "membrane",
                value: membrane.layout.rings as f64,
                limit: "the static shoulder needs a tube (a sealed tube scene)",
            });
        }
        let mut membrane = membrane.clone();
        // Whole rings, the section held where it is (the wave speed is not read: zeroed, so
        // it is not an input of the cached search).
        let actuator = PeristalticActuator {
            occlusion_fraction: Some(occlusion_fraction),
            enabled: true,
            sub_pitch: false,
            wave_speed: 0.0,
            ..*actuator
        };
        actuator.validate(membrane.layout.rings)?;
        let support = LumenSupport::from_rule(lumen, &membrane, springs.law.stiffness)?;
        let mut verlet =
            VelocityVerlet::new(VerletParameters { damping_rate: SHOULDER_DRAG, ..VerletParameters::default() }, &membrane, springs)?;
        verlet.run(&mut membrane, springs, &[&support, &actuator], SHOULDER_STEPS)?;
        let (rings, radius) = (membrane.layout.rings, membrane.reference_radius);
        let first = actuator.propulsive_ring(&membrane);
        Ok((1..rings / 2).map(|j| (membrane.ring_radius((first + rings - j) % rings) / radius - 1.0).abs()).collect())
    }
}

/// The statics rule for the bounded occlusion, the sealed mode's default (docs/decisions.md
/// "Rings that reopen: the full case"): the deepest r_occ/R at which
/// the ring `behind` rings behind the section's rear is statically within `tolerance` of R
/// ([`static_shoulder`]), by bisection on [lower, 0.95] to [`STATICS_BRACKET`] (13
/// relaxations, ≈ 8 s on the paper tube). With the `ring-reopens` criterion (`behind` = 2, where a ring's clock
/// starts; `tolerance` = 0.05) the paper tube gives 0.529. `lower` is where the search
/// starts, and is returned if it already meets the tolerance ([`seal`] starts at the lattice
/// rule [`occlusion_fraction`]). Computed once per distinct tube and process: the process's
/// [`OcclusionCache`] returns the first search's value, bit for bit, for the same inputs.
pub fn statics_occlusion_fraction<const D: usize, K: Kernel, V: Viscosity>(
    world: &World<D, K, V>,
    behind: usize,
    tolerance: f64,
    lower: f64,
) -> Result<f64, CouplingError> {
    OcclusionCache::shared().statics_occlusion_fraction(world, behind, tolerance, lower)
}

impl<const D: usize> ShoulderParts<'_, D> {
    /// [`statics_occlusion_fraction`].
    fn statics(&self, behind: usize, tolerance: f64, lower: f64) -> Result<f64, CouplingError> {
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return Err(CouplingError::Invalid { field: "tolerance", value: tolerance, limit: "must be positive" });
        }
        if !(lower.is_finite() && lower > 0.0 && lower < STATICS_UPPER) {
            return Err(CouplingError::Invalid { field: "lower", value: lower, limit: "must lie in (0, 0.95)" });
        }
        let within = |fraction: f64| -> Result<bool, CouplingError> {
            let profile = self.shoulder(fraction)?;
            let e = *profile.get(behind.max(1) - 1).ok_or(CouplingError::Invalid {
                field: "behind",
                value: behind as f64,
                limit: "must lie in [1, rings/2)",
            })?;
            Ok(e <= tolerance)
        };
        if within(lower)? {
            return Ok(lower);
        }
        let (mut lo, mut hi) = (lower, STATICS_UPPER);
        while hi - lo > STATICS_BRACKET {
            let mid = 0.5 * (lo + hi);
            if within(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(hi)
    }
}

/// The liquid particles ([`ParticleKind::Fluid`]) within `range` (m) of the surface, in
/// ascending order (nearest-point distance, as the surface contact measures it).
pub fn liquid_within_range<const D: usize>(
    surface: &WallSurface<D>,
    domain: &Domain<D>,
    liquid: &Particles<D>,
    membrane_positions: &[Vector<D>],
    range: f64,
) -> Result<Vec<usize>, CouplingError> {
    let probe = SurfaceContactParameters { range, ..SurfaceContactParameters::default() };
    let contact = SurfaceContact::new(WallForceLaw::from_rule(&probe, 1.0)?);
    let ones = vec![1.0; membrane_positions.len().max(liquid.len())];
    let state = SurfaceState {
        liquid_positions: &liquid.positions,
        liquid_masses: &ones[..liquid.len()],
        membrane_positions,
        membrane_masses: &ones[..membrane_positions.len()],
        surface,
        domain,
    };
    Ok(contact.hits(&state).into_iter().map(|h| h.particle).filter(|&i| liquid.kinds[i] == ParticleKind::Fluid).collect())
}

/// The liquid without the particles listed in `remove` (ascending).
fn without<const D: usize>(liquid: &Particles<D>, remove: &[usize]) -> Particles<D> {
    let mut out = Particles::<D>::new();
    let mut skip = remove.iter().peekable();
    for i in 0..liquid.len() {
        if skip.peek() == Some(&&i) {
            skip.next();
            continue;
        }
        let k = out.push(liquid.kinds[i], liquid.positions[i], liquid.velocities[i], liquid.masses[i], liquid.densities[i]);
        out.pressures[k] = liquid.pressures[i];
        out.images[k] = liquid.images[i];
    }
    out
}

/// A sealed world from a built one and the number of liquid particles removed from the wall
/// force's range: `world.into_builder().sealed(options).build_counted()` ([`World::into_builder`],
/// [`WorldBuilder::sealed`]), the world's registered terms carried over. Call it on a fresh
/// world (before settling): its clock and observables start again. A world that is to be
/// sealed from the start is built sealed by [`WorldBuilder::sealed`] instead.
pub fn seal<const D: usize, K: Kernel, V: Viscosity>(
    world: World<D, K, V>,
    options: &SealOptions,
) -> Result<(World<D, K, V>, usize), CouplingError> {
    world.into_builder().sealed(options.clone()).build_counted()
}

impl<const D: usize, K: Kernel, V: Viscosity> WorldBuilder<D, K, V> {
    /// The sealing of [`WorldBuilder::sealed`] applied to the parts (see the module docs);
    /// returns the number of liquid particles removed.
    pub(crate) fn apply_seal(&mut self, options: &SealOptions) -> Result<usize, CouplingError> {
        options.validate()?;
        let Self { fluid, sph, membrane, springs, actuator, params, .. } = self;
        let surface = options
            .surface
            .unwrap_or(SurfaceContactParameters { range: 0.5 * membrane.layout.axial_pitch, ..SurfaceContactParameters::default() });
        surface.validate()?;
        let wall = WallSurface::from_membrane(membrane)?;
        let remove = liquid_within_range(&wall, &sph.domain, fluid, &membrane.positions, surface.range * (1.0 + options.clearance_margin))?;
        *fluid = without(fluid, &remove);
        params.surface = Some(surface);
        params.crossing_guard = CrossingGuard { sealed: true };
        // The crossing guard replaces the leak guard: the leak count assigns liquid to rings by
        // axial position, and a sealed wall shears axially (paper scene, c0 = 0.05 m/s, 10 cm/s,
        // 2,100 steps: rings up to 12 pitches from their slots, 558 "leaked", all inside the
        // surface), so it stops sealed runs that hold. It is still measured (StepStats::leaks).
        params.guard.stop_on_leak = false;
        params.guard.max_density_error = options.density_limit();
        let channel = membrane.layout.shape == LatticeShape::Channel;
        // The lumen's design load is the actuator's force per particle, scaled with the
        // resolution as the scenes scale the actuator: (dL_paper/dL)² (crate::scenes).
        let load_scale = (peristalsis_core::paper::LATTICE_PITCH / membrane.layout.axial_pitch).powi(2);
        params.lumen =
            if channel { None } else { options.lumen.clone().map(|l| LumenParameters { design_force: l.design_force * load_scale, ..l }) };
        if !channel && options.bounded_occlusion {
            let r_min = options.lumen.as_ref().map_or(0.0, |l| l.minimum_lumen_fraction);
            let rule = occlusion_fraction(r_min, surface.range, membrane.reference_radius);
            // An explicit fraction was checked by `validate`; the lattice rule is the statics
            // search's lower end, and is kept as is where no search fits above it.
            let fraction = match (options.occlusion_fraction, &params.lumen) {
                (Some(f), _) => f,
                (None, Some(lumen)) if rule < STATICS_UPPER => {
                    let parts = ShoulderParts { membrane, springs, actuator, lumen };
                    OcclusionCache::shared().statics(&parts, STATICS_BEHIND, STATICS_TOLERANCE, rule)?
                }
                (None, _) => rule,
            };
            if fraction >= 1.0 {
                return Err(CouplingError::Invalid {
                    field: "seal.occlusion_fraction",
                    value: fraction,
                    limit: "the occlusion radius must lie inside the tube (r_occ < R; the lattice is too coarse)",
                });
            }
            actuator.occlusion_fraction = Some(fraction);
        }
        actuator.sub_pitch = options.sub_pitch;
        params.transverse_anchor = if channel { options.transverse_anchor.clone() } else { None };
        if !options.membrane_repulsion {
            params.membrane_repulsion = None;
        }
        params.time_step = options.time_step;
        Ok(remove.len())
    }
}
