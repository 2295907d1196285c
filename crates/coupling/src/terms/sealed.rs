//! The sealed wall's contact in the coupled world (docs/sealed-wall.md §1, "The force term"):
//! the [`SurfaceContact`] of [`crate::surface`] acting on the liquid and the wall
//! of a [`CoupledState`], in place of the cosine [`FluidMembraneContact`](super::FluidMembraneContact)
//! when [`WorldParameters::surface`](crate::WorldParameters::surface) is set.
//!
//! Each liquid particle ([`ParticleKind::Fluid`] only) within r0 of the surface gets
//! a_i += F(d) n̂ / (m_i·depth) (depth = 1 in 3D, as for the cosine contact) and the corners
//! of the element holding its nearest surface point a_k −= w_k F(d) n̂ / m_k, so the coupled
//! momentum is conserved to round-off. Hits are computed per particle in parallel and summed
//! serially in particle order: bit-identical for any thread count.

use super::{BodyStiffness, CoupledState};
use crate::surface::{SurfaceContact, SurfaceHit, SurfaceState, WallSurface};
use peristalsis_core::{ForceTerm, Vector};
use peristalsis_sph::ParticleKind;

/// The surface contact between the liquid and the wall's [`WallSurface`].
#[derive(Debug, Clone, PartialEq)]
pub struct SealedWallContact<const D: usize> {
    /// The force term (its law from the rule of
    /// [`SurfaceContactParameters`](crate::surface::SurfaceContactParameters)).
    pub contact: SurfaceContact,
    /// The wall's elements (membrane particle indices: built once, they follow the wall).
    pub surface: WallSurface<D>,
    /// 2D only: the out-of-plane depth a liquid particle stands for, m (its 3D mass is
    /// m·depth); ignored in 3D.
    pub depth: f64,
    /// The largest wall speed the scene reaches, m/s (the rule's v_ref,
    /// [`SurfaceContactParameters::reference_speed`](crate::surface::SurfaceContactParameters::reference_speed)):
    /// the speed of the turning particle whose stiffness bounds the time step.
    pub reference_speed: f64,
}

impl<const D: usize> SealedWallContact<D> {
    /// Its stiffness on each body (docs/sealed-wall.md §1, "Time step"): on the liquid the
    /// law's `k(d_turn)` where a particle of the lightest 3D liquid mass arriving at the
    /// reference speed turns (the force diverges at the surface, so no bound holds for every
    /// speed); on the wall 0: its corners share the reaction by barycentric weights, and the
    /// sealed wall's time-step rule is the liquid's (docs/decisions.md, "Time-step limits
    /// from every force term").
    pub fn body_stiffness(&self, state: &CoupledState<'_, D>) -> BodyStiffness {
        let law = &self.contact.law;
        BodyStiffness { liquid: law.stiffness(law.turning_distance(self.lightest_liquid(state), self.reference_speed)), membrane: 0.0 }
    }

    /// The 3D mass of the lightest liquid particle of `state`, kg (m·depth in 2D).
    pub fn lightest_liquid(&self, state: &CoupledState<'_, D>) -> f64 {
        let factor = if D == 2 { self.depth } else { 1.0 };
        factor * state.fluid.masses.iter().cloned().fold(f64::INFINITY, f64::min)
    }

    /// The state the [`SurfaceContact`] reads, borrowed from a coupled state. The liquid
    /// masses are the per-depth ones (the hits do not read them).
    pub fn surface_state<'a>(&'a self, state: &CoupledState<'a, D>) -> SurfaceState<'a, D> {
        SurfaceState {
            liquid_positions: &state.fluid.positions,
            liquid_masses: &state.fluid.masses,
            membrane_positions: &state.membrane.positions,
            membrane_masses: &state.membrane.masses,
            surface: &self.surface,
            domain: state.domain,
        }
    }
}

impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for SealedWallContact<D> {
    fn name(&self) -> &str {
        "sealed-wall-contact"
    }

    /// The liquid's share of [`SealedWallContact::body_stiffness`].
    fn max_stiffness(&self, state: &CoupledState<'_, D>) -> f64 {
        self.body_stiffness(state).liquid
    }

    fn add_accelerations(&self, state: &CoupledState<'_, D>, accelerations: &mut [Vector<D>]) {
        self.apply(&self.contact.hits(&self.surface_state(state)), state, accelerations);
    }
}

impl<const D: usize> SealedWallContact<D> {
    /// Adds the accelerations of `hits` (of this contact, at `state`'s positions) into the
    /// liquid-then-membrane `accelerations`, serially in particle order (a fixed order: the
    /// result does not depend on the thread count).
    pub(crate) fn apply(&self, hits: &[SurfaceHit<D>], state: &CoupledState<'_, D>, accelerations: &mut [Vector<D>]) {
        let factor = if D == 2 { self.depth } else { 1.0 };
        let (fluid, m) = (state.fluid, state.membrane);
        let (liquid, wall) = accelerations.split_at_mut(state.membrane_offset());
        for h in hits {
            if fluid.kinds[h.particle] != ParticleKind::Fluid {
                continue;
            }
            liquid[h.particle] += h.force / (fluid.masses[h.particle] * factor);
            for (k, &corner) in self.surface.elements[h.element].iter().enumerate() {
                wall[corner] -= h.force * (h.weights[k] / m.masses[corner]);
            }
        }
    }
}
