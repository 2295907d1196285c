//! The solver's neighbour list kept exact: built with the cutoff H(1 + skin) and rebuilt only
//! when a pair closer than H may be missing from it.

use super::Solver;
use crate::kernel::Kernel;
use crate::neighbour::NeighbourList;
use crate::particles::Particles;
use crate::viscosity::Viscosity;
use crate::SphError;
use rayon::prelude::*;

impl<const D: usize, K: Kernel, V: Viscosity> Solver<D, K, V> {
    /// Builds the list when the particle count changed or a pair may be missing.
    pub(super) fn ensure_neighbours(&mut self, particles: &Particles<D>) -> Result<(), SphError> {
        let n = particles.len();
        let mut rebuild = self.neighbours.len() != n || self.reference_positions.len() != n;
        if !rebuild {
            rebuild = !self.list_still_exact(particles)?;
        }
        if rebuild {
            let cutoff = self.cutoff();
            if let Err(e) = self.neighbours.rebuild_with(&mut self.cells, &self.domain, &particles.positions, cutoff) {
                self.neighbours = NeighbourList::default();
                self.neighbours.set_lane_path(self.pair_path);
                return Err(e);
            }
            self.reference_positions.clone_from(&particles.positions);
            self.suspects_checked = 0;
            self.rebuilds += 1;
            self.rebuilt = true;
        }
        Ok(())
    }

    /// Whether every pair closer than the support is still in the neighbour list.
    ///
    /// A pair missing from the list was at least H(1 + skin) apart at the build and has
    /// closed by at most dᵢ + dⱼ since (d the displacements), so with d_max the largest
    /// displacement the list is exact when 2·d_max < skin·H (the usual Verlet criterion).
    /// Otherwise a missed pair needs dᵢ + dⱼ ≥ skin·H, so one of its members has
    /// d ≥ skin·H − d_max: those *suspects*' current neighbourhoods (within H, from a fresh
    /// cell list) are compared with their rows. Where the liquid is pushed as a body its
    /// particles move far but keep their neighbours, and the list survives; a rebuild
    /// follows when a pair really is missing, or when the suspects checked since the last
    /// build exceed a quarter of the particles (the checks would then have cost about a
    /// build; docs/decisions.md, "Verlet skin 0.1 H, the list kept while provably exact").
    /// The decision is a function of the positions alone (and of
    /// those at earlier steps), the same on any number of threads.
    fn list_still_exact(&mut self, particles: &Particles<D>) -> Result<bool, SphError> {
        let skin = self.skin * self.kernel.support_radius();
        let domain = self.domain;
        let positions = &particles.positions;
        let displacement = |i: usize| domain.minimum_image(positions[i] - self.reference_positions[i]).norm();
        let d_max = (0..positions.len()).into_par_iter().map(displacement).reduce(|| 0.0, f64::max);
        if 2.0 * d_max < skin {
            return Ok(true);
        }
        let threshold = skin - d_max;
        // Serial into a kept buffer: ~N norms, negligible next to a step, and no allocation.
        let mut suspects = std::mem::take(&mut self.suspects);
        suspects.clear();
        suspects.extend((0..positions.len()).filter(|&i| displacement(i) >= threshold));
        // Checking a suspect costs a few times what binning a particle does in a build, so the
        // checks since the last build may cover at most a quarter of the particles in all.
        self.suspects_checked += suspects.len();
        if self.suspects_checked > positions.len() / 4 {
            self.suspects = suspects;
            return Ok(false);
        }
        let support = self.kernel.support_radius();
        if let Err(e) = self.cells.rebuild(&domain, positions, support) {
            self.suspects = suspects;
            return Err(e);
        }
        let cells = &self.cells;
        let list = &self.neighbours;
        // Each current neighbour is looked up in the two rows that could hold the pair.
        let missing = suspects.par_iter().map(|&i| {
            let xi = positions[i];
            let mut found = false;
            cells.for_each_adjacent_cell(&xi, |cell| {
                for &j in cell {
                    if !found && j as usize != i && domain.minimum_image(xi - positions[j as usize]).norm() < support {
                        found = !list.has_pair(i, j as usize);
                    }
                }
            });
            found
        });
        let missing = missing.any(|found| found);
        self.suspects = suspects;
        Ok(!missing)
    }
}
