//! The explicit stability limits of a coupled world (docs/model.md §6) and the time-step
//! check against them.

use crate::terms::{BodyStiffness, CoupledState};
use crate::{CouplingError, World};
use peristalsis_core::ForceTerm;
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use serde::{Deserialize, Serialize};

/// The explicit stability limits of a coupled world (docs/model.md §6), s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityLimits {
    /// Acoustic CFL limit of the liquid.
    pub cfl: f64,
    /// Viscous diffusion limit.
    pub viscous: f64,
    /// Body-force limit.
    pub body_force: f64,
    /// The wall: 2/ω with ω² = ω_springs² + Σ k/m_min, ω_springs the spring network's
    /// Gershgorin bound and Σ k the membrane's share of every other term acting on it (the
    /// [`ForceTerm::max_stiffness`] of the wall's terms, the
    /// [`BodyStiffness::membrane`](crate::terms::BodyStiffness) of the two-body terms), m_min
    /// the lightest membrane particle.
    pub springs: f64,
    /// The liquid's two-body terms: 2/√(Σ k/m) with Σ k the liquid's share of every two-body
    /// term (the cosine contact's Aπ²/r_c², the sealed wall's turning stiffness, the
    /// registered terms') and m the lightest liquid particle's 3D mass.
    pub contact: f64,
    /// Sealed wall ([`WorldParameters::surface`](crate::WorldParameters::surface)): the wall
    /// force's own limit (also a share of `contact`) `WallForceLaw::time_step_limit(m, v_ref)` (docs/sealed-wall.md §1, "Time
    /// step": the stiffness where a particle of the lightest liquid mass arriving at the
    /// reference speed turns; 2.08e-3 s for the paper scene). ∞ without a surface.
    #[serde(default = "unlimited")]
    pub wall_force: f64,
}

fn unlimited() -> f64 {
    f64::INFINITY
}

impl StabilityLimits {
    /// The binding limit and its value.
    pub fn binding(&self) -> (&'static str, f64) {
        // The wall force before the contact it is a share of: a tie names the wall force.
        let all = [
            ("CFL", self.cfl),
            ("viscous", self.viscous),
            ("body force", self.body_force),
            ("spring", self.springs),
            ("wall force", self.wall_force),
            ("contact", self.contact),
        ];
        all.into_iter().fold(("CFL", f64::INFINITY), |best, x| if x.1 < best.1 { x } else { best })
    }
}

/// One force term's share of the world's stability limits: its name and its stiffness on
/// each body, N/m ([`World::term_stiffnesses`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TermStiffness {
    /// The term's [`ForceTerm::name`].
    pub name: String,
    /// Its stiffness on each body.
    pub stiffness: BodyStiffness,
}

/// 2/ω, ∞ for ω = 0, s.
fn harmonic_limit(angular_frequency: f64) -> f64 {
    if angular_frequency > 0.0 {
        2.0 / angular_frequency
    } else {
        f64::INFINITY
    }
}

impl<const D: usize, K: Kernel, V: Viscosity> World<D, K, V> {
    /// The stiffness of every force term of the world except the spring network (whose own
    /// per-particle bound [`SpringNetwork::max_angular_frequency`](peristalsis_lsm::SpringNetwork::max_angular_frequency)
    /// the wall's limit takes), in a fixed order: the fluid–membrane contact (cosine or
    /// sealed), the membrane repulsion, the axial anchor, the actuator, the registered wall
    /// terms (the lumen support and the transverse anchor first), the registered two-body
    /// terms (their `max_stiffness` on both bodies).
    pub fn term_stiffnesses(&self) -> Vec<TermStiffness> {
        let state = self.coupled_state();
        let m = &self.membrane;
        let wall = |term: &dyn ForceTerm<D, peristalsis_lsm::Membrane<D>>| TermStiffness {
            name: term.name().to_string(),
            stiffness: BodyStiffness { liquid: 0.0, membrane: term.max_stiffness(m) },
        };
        let (supports, registered) = (&self.forces.supports, &self.forces.registered);
        let mut shares = Vec::with_capacity(4 + supports.len() + registered.wall.len() + registered.coupled.len());
        shares.push(match self.sealed_contact() {
            Some(sealed) => TermStiffness { name: sealed.name().to_string(), stiffness: sealed.body_stiffness(&state) },
            None => {
                let contact = self.cosine_contact();
                TermStiffness { name: ForceTerm::<D, CoupledState<'_, D>>::name(&contact).to_string(), stiffness: contact.body_stiffness() }
            }
        });
        if let Some(law) = self.params.membrane_repulsion {
            let repulsion = crate::terms::MembraneRepulsion { law };
            shares.push(TermStiffness {
                name: ForceTerm::<D, CoupledState<'_, D>>::name(&repulsion).to_string(),
                stiffness: repulsion.body_stiffness(),
            });
        }
        if self.params.anchor_stiffness > 0.0 {
            shares.push(wall(&self.axial_anchor()));
        }
        shares.push(wall(&self.actuator));
        shares.extend(supports.iter().chain(&registered.wall).map(|t| wall(t.as_ref())));
        shares.extend(
            registered
                .coupled
                .iter()
                .map(|t| TermStiffness { name: t.name().to_string(), stiffness: BodyStiffness::both(t.max_stiffness(&state)) }),
        );
        shares
    }

    /// The lightest membrane particle and the lightest liquid particle's 3D mass, kg.
    fn lightest_masses(&self) -> (f64, f64) {
        let membrane = self.membrane.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        let liquid = self.fluid_mass_factor() * self.fluid.masses.iter().cloned().fold(f64::INFINITY, f64::min);
        (membrane, liquid)
    }

    /// The explicit stability limits at the current state: the liquid's (SPH), the wall's
    /// and the two-body terms' harmonic bounds over every term of [`World::term_stiffnesses`]
    /// (docs/model.md §6).
    pub fn stability_limits(&self) -> StabilityLimits {
        let sph = self.sph.time_step_limits(&self.fluid);
        let shares = self.term_stiffnesses();
        let (membrane_mass, liquid_mass) = self.lightest_masses();
        let wall_k = shares.iter().fold(0.0, |k, s| k + s.stiffness.membrane);
        let liquid_k = shares.iter().fold(0.0, |k, s| k + s.stiffness.liquid);
        let w_springs = self.springs.max_angular_frequency(&self.membrane);
        StabilityLimits {
            cfl: sph.cfl,
            viscous: sph.viscous,
            body_force: sph.body_force,
            springs: harmonic_limit((w_springs * w_springs + wall_k / membrane_mass).sqrt()),
            contact: harmonic_limit((liquid_k / liquid_mass).sqrt()),
            wall_force: self.sealed_contact().map_or(f64::INFINITY, |s| {
                s.contact.law.time_step_limit(liquid_mass, self.params.surface.map_or(0.0, |p| p.reference_speed))
            }),
        }
    }

    /// The term with the largest share of the binding limit `binding` (a name of
    /// [`StabilityLimits::binding`]): of ω² on the wall (the spring network's ω_springs² or a
    /// term's k/m_min) for `"spring"`, of Σ k on the liquid for `"contact"`, the sealed
    /// contact for `"wall force"`; `None` for the liquid's own SPH limits.
    fn stiffest_term(&self, binding: &str) -> Option<String> {
        let shares = self.term_stiffnesses();
        let largest = |of: fn(&BodyStiffness) -> f64| {
            shares.iter().filter(|s| of(&s.stiffness) > 0.0).max_by(|a, b| of(&a.stiffness).total_cmp(&of(&b.stiffness)))
        };
        match binding {
            "spring" => {
                let (membrane_mass, _) = self.lightest_masses();
                let w = self.springs.max_angular_frequency(&self.membrane);
                let springs = (ForceTerm::<D, peristalsis_lsm::Membrane<D>>::name(&self.springs).to_string(), w * w);
                let term = largest(|s| s.membrane).map(|s| (s.name.clone(), s.stiffness.membrane / membrane_mass));
                Some(term.filter(|t| t.1 > springs.1).unwrap_or(springs).0)
            }
            "contact" => largest(|s| s.liquid).map(|s| s.name.clone()),
            "wall force" => self.sealed_contact().map(|s| s.name().to_string()),
            _ => None,
        }
    }

    /// Errors if the time step is past the binding limit, unless overridden; the error
    /// names the limit and the term with the largest share of it.
    pub fn check_time_step(&self) -> Result<(), CouplingError> {
        let (binding, limit) = self.stability_limits().binding();
        if self.params.time_step > limit && !self.params.allow_unstable_time_step {
            let term = self.stiffest_term(binding);
            return Err(CouplingError::UnstableTimeStep { time_step: self.params.time_step, binding, limit, term });
        }
        Ok(())
    }
}
