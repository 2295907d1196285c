//! Membrane–membrane repulsion between non-bonded wall particles (docs/model.md §1.3–1.4, an
//! option the paper does not have):
//! the cosine soft contact ([`CosineContact`]) keeps a folding wall from passing through
//! itself.
//!
//! a_p += Σ_q F(r_pq) r̂_pq / m_p over membrane particles q ≠ p, not bonded to p, with
//! r_pq < r_c, summed in cell order (so the result does not depend on the thread count).

use super::{BodyStiffness, CoupledState};
use crate::CosineContact;
use peristalsis_core::{ForceTerm, Vector};
use peristalsis_sph::neighbour::CloseSearch;
use rayon::prelude::*;

/// Soft repulsion between non-bonded membrane particles. Reads the membrane cell list of
/// the [`CoupledState`] (built at `law.cutoff`); does nothing without it.
#[derive(Debug, Clone, Copy)]
pub struct MembraneRepulsion {
    /// The pair force.
    pub law: CosineContact,
}

impl MembraneRepulsion {
    /// Its stiffness on each body: the membrane's only (it does not touch the liquid).
    pub fn body_stiffness(&self) -> BodyStiffness {
        BodyStiffness { liquid: 0.0, membrane: self.law.max_stiffness() }
    }
}

impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for MembraneRepulsion {
    fn name(&self) -> &str {
        "membrane-repulsion"
    }

    /// The law's largest slope Aπ²/r_c² (membrane particles only, [`MembraneRepulsion::body_stiffness`]).
    fn max_stiffness(&self, _state: &CoupledState<'_, D>) -> f64 {
        self.law.max_stiffness()
    }

    fn add_accelerations(&self, state: &CoupledState<'_, D>, accelerations: &mut [Vector<D>]) {
        let Some(cells) = &state.scratch.membrane_cells else { return };
        let m = state.membrane;
        let near = CloseSearch::new(cells, state.domain, &m.positions);
        let bonded = state.bonded;
        let rep = self.law;
        let cutoff2 = rep.cutoff * rep.cutoff;
        let wall = &mut accelerations[state.membrane_offset()..];
        wall.par_iter_mut().enumerate().for_each(|(p, a)| {
            near.for_each(&m.positions[p], cutoff2, |q, d, r2| {
                let q = q as usize;
                if q != p && r2 > 0.0 && !bonded[p].contains(&(q as u32)) {
                    let r = r2.sqrt();
                    *a += d * (rep.force(r) / (r * m.masses[p]));
                }
            });
        });
    }
}
