//! The fluid–membrane contact and its reaction on the liquid (docs/model.md §1, the contact
//! row of the table: LAMMPS `pair_style soft`).
//!
//! Each membrane particle p and liquid particle i closer than r_c repel with the cosine soft
//! force F(r) of [`CosineContact`]: f_pi = F(r) r̂_pi on p and −f_pi on i, so momentum is
//! conserved. a_p += f_pi/m_p and a_i −= f_pi/(m_i·depth) (a 2D liquid particle stands for a
//! column of the world's `depth`; in 3D the factor is 1).
//!
//! Pairs are found from the membrane side (the wall is the smaller set, and only liquid
//! within r_c of it interacts): each membrane particle sums its pairs in cell order, and the
//! reactions are then added to the liquid in membrane order, serially — a fixed order, so the
//! result is the same on any number of threads.

use super::CoupledState;
use crate::CosineContact;
use peristalsis_core::{ForceTerm, Vector};
use peristalsis_sph::neighbour::CloseSearch;
use peristalsis_sph::ParticleKind;
use rayon::prelude::*;
use std::sync::PoisonError;

/// Membrane particles per contact work unit (each fills its own pair buffer).
const CHUNK: usize = 64;

/// The fluid–membrane contact. Reads the liquid cell list of the [`CoupledState`] (built at
/// `law.cutoff`); does nothing without it.
#[derive(Debug, Clone, Copy)]
pub struct FluidMembraneContact {
    /// The pair force.
    pub law: CosineContact,
    /// 2D only: the out-of-plane depth a liquid particle stands for, m (its 3D mass is
    /// m·depth); ignored in 3D.
    pub depth: f64,
}

impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for FluidMembraneContact {
    fn name(&self) -> &str {
        "fluid-membrane-contact"
    }

    fn add_accelerations(&self, state: &CoupledState<'_, D>, accelerations: &mut [Vector<D>]) {
        let Some(cells) = &state.scratch.fluid_cells else { return };
        let (fluid, m) = (state.fluid, state.membrane);
        let factor = if D == 2 { self.depth } else { 1.0 };
        let near = CloseSearch::new(cells, state.domain, &fluid.positions);
        let contact = self.law;
        let cutoff2 = contact.cutoff * contact.cutoff;
        let (fluid_acc, wall) = accelerations.split_at_mut(state.membrane_offset());
        let mut pairs = state.scratch.contact_pairs.lock().unwrap_or_else(PoisonError::into_inner);
        pairs.resize_with(wall.len().div_ceil(CHUNK), Vec::new);
        wall.par_chunks_mut(CHUNK).zip(pairs.par_iter_mut()).enumerate().for_each(|(c, (chunk, mine))| {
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
        let masses = &fluid.masses;
        for (i, force) in pairs.iter().flatten() {
            fluid_acc[*i as usize] -= force / (masses[*i as usize] * factor);
        }
    }
}
