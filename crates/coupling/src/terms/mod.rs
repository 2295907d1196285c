//! The coupled world's interactions, each a [`ForceTerm`](peristalsis_core::ForceTerm).
//!
//! Two kinds of state are read:
//!
//! * the wall alone, [`Membrane<D>`]: the springs (`peristalsis_lsm::SpringNetwork`), the
//!   [`PeristalticActuator`](crate::PeristalticActuator) and the [`AxialAnchor`] add into the
//!   membrane's accelerations;
//! * both bodies, [`CoupledState`]: the [`FluidMembraneContact`] (with its equal and opposite
//!   reaction on the liquid) and the [`MembraneRepulsion`] add into one array laid out
//!   **liquid first, then membrane** (`accelerations[i]` for liquid particle i,
//!   `accelerations[fluid.len() + p]` for membrane particle p).
//!
//! Terms hold parameters only; the per-step scratch they need (cell lists of both bodies at
//! the contact cutoffs, the contact-pair buffers) is owned by the [`World`](crate::World)
//! and lent to them through the [`CoupledState`] view.
//!
//! A new interaction is a new `impl`, registered with [`World::add_wall_term`](crate::World::add_wall_term) or
//! [`World::add_coupled_term`](crate::World::add_coupled_term) (never an edit of
//! [`World::step`](crate::World::step)); the same example is in docs/adding-a-force-model.md:
//!
//! ```no_run
//! use peristalsis_core::{ForceTerm, Vector};
//! use peristalsis_coupling::scenes::{channel, SceneParameters};
//! use peristalsis_coupling::terms::CoupledState;
//! use peristalsis_lsm::Membrane;
//! use peristalsis_sph::ParticleKind;
//!
//! /// Drag of the surrounding tissue on the wall: a_p −= γ v_p (γ in 1/s).
//! struct TissueDrag {
//!     rate: f64,
//! }
//!
//! impl<const D: usize> ForceTerm<D, Membrane<D>> for TissueDrag {
//!     fn name(&self) -> &str {
//!         "tissue-drag"
//!     }
//!     fn add_accelerations(&self, m: &Membrane<D>, acc: &mut [Vector<D>]) {
//!         for (a, v) in acc.iter_mut().zip(&m.velocities) {
//!             *a -= v * self.rate;
//!         }
//!     }
//! }
//!
//! /// A uniform axial acceleration g of the liquid (a pressure gradient −ρg along the axis).
//! struct AxialPush {
//!     acceleration: f64,
//! }
//!
//! impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for AxialPush {
//!     fn name(&self) -> &str {
//!         "axial-push"
//!     }
//!     fn add_accelerations(&self, s: &CoupledState<'_, D>, acc: &mut [Vector<D>]) {
//!         // Liquid first, then membrane: the liquid's entries end at `membrane_offset`.
//!         let (liquid, _wall) = acc.split_at_mut(s.membrane_offset());
//!         for (i, a) in liquid.iter_mut().enumerate() {
//!             if s.fluid.kinds[i] == ParticleKind::Fluid {
//!                 a[0] += self.acceleration;
//!             }
//!         }
//!     }
//! }
//!
//! let mut world = channel(&SceneParameters::default())?;
//! world.add_wall_term(Box::new(TissueDrag { rate: 0.5 }));
//! world.add_coupled_term(Box::new(AxialPush { acceleration: 1e-3 }));
//! world.step()?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod anchor;
mod contact;
mod repulsion;
mod sealed;

pub use anchor::AxialAnchor;
pub use contact::{ChunkPairs, FluidMembraneContact};
pub use repulsion::MembraneRepulsion;
pub use sealed::SealedWallContact;

use peristalsis_core::Domain;
use peristalsis_lsm::Membrane;
use peristalsis_sph::neighbour::CellList;
use peristalsis_sph::Particles;
use std::sync::Mutex;

/// The stiffness a two-body term gives the particles of each body, N/m (the
/// [`ForceTerm::max_stiffness`](peristalsis_core::ForceTerm::max_stiffness) of each side):
/// the world's time-step check sums the liquid's shares over the lightest liquid particle
/// and the membrane's over the lightest membrane particle
/// ([`World::stability_limits`](crate::World::stability_limits)). A term registered with
/// [`World::add_coupled_term`](crate::World::add_coupled_term) counts its `max_stiffness` on
/// both bodies.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyStiffness {
    /// On each liquid particle, N/m.
    pub liquid: f64,
    /// On each membrane particle, N/m.
    pub membrane: f64,
}

impl BodyStiffness {
    /// The same stiffness on both bodies.
    pub fn both(stiffness: f64) -> Self {
        Self { liquid: stiffness, membrane: stiffness }
    }
}

/// Per-step scratch of the two-body terms, owned by the world so that a step does not
/// allocate and the terms stay `&self`.
#[derive(Debug, Default)]
pub struct ContactScratch<const D: usize> {
    /// Liquid binned at the contact cutoff; `None` when no cell list could be built (a
    /// periodic axis shorter than two cutoffs), and then no two-body term acts.
    pub fluid_cells: Option<CellList<D>>,
    /// Membrane binned at the repulsion cutoff (`None` without repulsion).
    pub membrane_cells: Option<CellList<D>>,
    /// Contact pairs (liquid particle, force on the membrane particle) of each chunk of
    /// membrane particles, bucketed by liquid block, reused between steps.
    pub contact_pairs: Mutex<Vec<ChunkPairs<D>>>,
}

/// Both bodies of the coupled world, borrowed for one force evaluation, with the scratch the
/// two-body terms need. Their acceleration array is liquid first, then membrane.
pub struct CoupledState<'a, const D: usize> {
    /// The liquid (SPH particles; only [`ParticleKind::Fluid`](peristalsis_sph::ParticleKind)
    /// particles feel the contact).
    pub fluid: &'a Particles<D>,
    /// The wall.
    pub membrane: &'a Membrane<D>,
    /// The box (the SPH solver's domain), for minimum-image separations.
    pub domain: &'a Domain<D>,
    /// Membrane particles bonded to each membrane particle (excluded from the repulsion).
    pub bonded: &'a [Vec<u32>],
    /// Cell lists and pair buffers of this evaluation.
    pub scratch: &'a ContactScratch<D>,
}

impl<const D: usize> CoupledState<'_, D> {
    /// Number of liquid particles: the membrane's entries of the acceleration array start here.
    pub fn membrane_offset(&self) -> usize {
        self.fluid.len()
    }
}
