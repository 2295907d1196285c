//! The fluid–membrane contact and its reaction on the liquid (docs/model.md §1, the contact
//! row of the table: LAMMPS `pair_style soft`).
//!
//! Each membrane particle p and liquid particle i closer than r_c repel with the cosine soft
//! force F(r) of [`CosineContact`]: f_pi = F(r) r̂_pi on p and −f_pi on i, so momentum is
//! conserved. a_p += f_pi/m_p and a_i −= f_pi/(m_i·depth) (a 2D liquid particle stands for a
//! column of the world's `depth`; in 3D the factor is 1).
//!
//! Pairs are found from the membrane side (the wall is the smaller set, and only liquid
//! within r_c of it interacts): each membrane particle sums its pairs in cell order, in
//! parallel over fixed chunks of membrane particles, each chunk bucketing its pairs by
//! fixed blocks of liquid particles (a stable counting sort). The reactions are then added in
//! parallel over the liquid blocks, each block taking its buckets in chunk order: every
//! liquid particle receives its reactions in membrane order, as a serial scatter would add
//! them, so the result is the same, bit for bit, on any number of threads (chunks and blocks
//! are fixed by the data, never by the thread count).

use super::{BodyStiffness, CoupledState};
use crate::CosineContact;
use peristalsis_core::{ForceTerm, Vector};
use peristalsis_sph::neighbour::CloseSearch;
use peristalsis_sph::ParticleKind;
use rayon::prelude::*;
use std::sync::PoisonError;

/// Membrane particles per contact work unit (each fills its own pair buffer).
const CHUNK: usize = 64;
/// Liquid particles per block of the reaction scatter.
const BLOCK: usize = 1024;

/// One chunk's contact pairs (liquid particle, force on the membrane particle), bucketed by
/// liquid block: `pairs[starts[b]..starts[b + 1]]` are those of block b, in the order found.
#[derive(Debug, Default)]
pub struct ChunkPairs<const D: usize> {
    found: Vec<(u32, Vector<D>)>,
    pairs: Vec<(u32, Vector<D>)>,
    starts: Vec<u32>,
    cursor: Vec<u32>,
}

impl<const D: usize> ChunkPairs<D> {
    /// Buckets `found` by liquid block (`blocks` of them), stable.
    fn bucket(&mut self, blocks: usize) {
        self.starts.clear();
        self.starts.resize(blocks + 1, 0);
        for &(i, _) in &self.found {
            self.starts[i as usize / BLOCK + 1] += 1;
        }
        for b in 0..blocks {
            self.starts[b + 1] += self.starts[b];
        }
        self.pairs.clear();
        self.pairs.resize(self.found.len(), (0, Vector::<D>::zeros()));
        self.cursor.clone_from(&self.starts);
        for &(i, f) in &self.found {
            let b = i as usize / BLOCK;
            self.pairs[self.cursor[b] as usize] = (i, f);
            self.cursor[b] += 1;
        }
    }

    fn block(&self, b: usize) -> &[(u32, Vector<D>)] {
        &self.pairs[self.starts[b] as usize..self.starts[b + 1] as usize]
    }
}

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

impl FluidMembraneContact {
    /// Its stiffness on each body: Aπ²/r_c² on both (a pair's two ends).
    pub fn body_stiffness(&self) -> BodyStiffness {
        BodyStiffness::both(self.law.max_stiffness())
    }
}

impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for FluidMembraneContact {
    fn name(&self) -> &str {
        "fluid-membrane-contact"
    }

    /// The law's largest slope Aπ²/r_c², on the liquid and on the wall alike.
    fn max_stiffness(&self, _state: &CoupledState<'_, D>) -> f64 {
        self.law.max_stiffness()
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
        pairs.resize_with(wall.len().div_ceil(CHUNK), ChunkPairs::default);
        let blocks = fluid_acc.len().div_ceil(BLOCK);
        wall.par_chunks_mut(CHUNK).zip(pairs.par_iter_mut()).enumerate().for_each(|(c, (chunk, mine))| {
            mine.found.clear();
            for (k, a) in chunk.iter_mut().enumerate() {
                let p = c * CHUNK + k;
                near.for_each(&m.positions[p], cutoff2, |i, d, r2| {
                    if r2 > 0.0 && fluid.kinds[i as usize] == ParticleKind::Fluid {
                        let r = r2.sqrt();
                        let force = d * (contact.force(r) / r);
                        *a += force / m.masses[p];
                        mine.found.push((i, force));
                    }
                });
            }
            mine.bucket(blocks);
        });
        let masses = &fluid.masses;
        let pairs = &*pairs;
        fluid_acc.par_chunks_mut(BLOCK).enumerate().for_each(|(b, block)| {
            for chunk in pairs {
                for (i, force) in chunk.block(b) {
                    let i = *i as usize;
                    block[i - b * BLOCK] -= force / (masses[i] * factor);
                }
            }
        });
    }
}
