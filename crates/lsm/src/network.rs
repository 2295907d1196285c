//! The spring network: bond and bending forces of a [`Membrane`], their energy, tensions and
//! linearisation.
//!
//! Bond `(i, j)` with separation `d = x_j − x_i` (minimum image), length `r = |d|`, unit
//! `u = d/r` and tension `T(r)` from a [`SpringLaw`] gives `F_i = T u`, `F_j = −T u`.
//! A bending triple `i – j – k` (vertex `j`) with angle `θ` between `a = x_i − x_j` and
//! `b = x_k − x_j` stores `E = ½ k_b (θ − θ0)²` (LAMMPS `angle_style harmonic` writes
//! `K(θ − θ0)²`, so `K = k_b/2`); its forces are `F = −k_b (θ − θ0) ∂θ/∂x` with
//! `∂θ/∂x_i = −p̂_a/|a|`, `∂θ/∂x_k = −p̂_b/|b|`, `∂θ/∂x_j = −(∂θ/∂x_i + ∂θ/∂x_k)`, where `p̂_a` is
//! the unit component of `b̂` perpendicular to `a` (and vice versa). This form needs no cross
//! product, so it holds in 2D and 3D.

use nalgebra::SMatrix;
use peristalsis_core::{ForceTerm, Vector};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, LsmError};
use crate::membrane::{Angle, BondKind, Membrane, Statistics};
use crate::spring::{Hookean, SpringLaw};

/// Springs and bending of a membrane: a [`ForceTerm`] on [`Membrane`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringNetwork<L: SpringLaw = Hookean> {
    /// Law of axial and circumferential bonds.
    pub law: L,
    /// Law of shear (diagonal) bonds.
    pub shear_law: L,
    /// Bending stiffness k_b of angle triples, J/rad² (E = ½ k_b (θ − θ0)²). Default 0 (off,
    /// docs/model.md §1.2). Valid: non-negative.
    pub bending_stiffness: f64,
}

impl SpringNetwork<Hookean> {
    /// Hookean springs of one stiffness (N/m) for every bond, no bending.
    pub fn hookean(stiffness: f64) -> Result<Self, LsmError> {
        let law = Hookean::new(stiffness)?;
        Ok(Self { law, shear_law: law, bending_stiffness: 0.0 })
    }

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), LsmError> {
        self.law.validate()?;
        self.shear_law.validate()?;
        non_negative("bending_stiffness", self.bending_stiffness)
    }
}

impl Default for SpringNetwork<Hookean> {
    fn default() -> Self {
        Self { law: Hookean::default(), shear_law: Hookean::default(), bending_stiffness: 0.0 }
    }
}

/// Forces of one bending triple on (i, j, k), N; zero when the triple is straight or folded
/// flat (`sin θ ≈ 0`), where the bending direction is undefined.
#[inline]
fn angle_forces<const D: usize>(a: Vector<D>, b: Vector<D>, rest_angle: f64, stiffness: f64) -> Option<(Vector<D>, Vector<D>)> {
    let (la, lb) = (a.norm(), b.norm());
    if la == 0.0 || lb == 0.0 {
        return None;
    }
    let (ua, ub) = (a / la, b / lb);
    let cos = ua.dot(&ub).clamp(-1.0, 1.0);
    let pa = ub - ua * cos;
    let pb = ua - ub * cos;
    let sin = pa.norm();
    if sin < 1e-12 {
        return None;
    }
    let theta = cos.acos();
    let torque = stiffness * (theta - rest_angle);
    // F_i = −k_b(θ−θ0)∂θ/∂x_i = k_b(θ−θ0) p̂_a/|a|.
    let fi = pa * (torque / (sin * la));
    let fk = pb * (torque / (sin * lb));
    Some((fi, fk))
}

impl<L: SpringLaw> SpringNetwork<L> {
    /// The law of a bond kind.
    #[inline]
    pub fn law_of(&self, kind: BondKind) -> &L {
        match kind {
            BondKind::Shear => &self.shear_law,
            _ => &self.law,
        }
    }

    /// Calls `add(particle, force)` for every bond and angle force (N) at `positions`.
    #[inline]
    fn visit_forces<const D: usize>(&self, membrane: &Membrane<D>, positions: &[Vector<D>], mut add: impl FnMut(usize, Vector<D>)) {
        let domain = &membrane.domain;
        for b in &membrane.bonds {
            let d = domain.minimum_image(positions[b.j] - positions[b.i]);
            let r = d.norm();
            if r > 0.0 {
                let f = d * (self.law_of(b.kind).tension(r, b.rest_length) / r);
                add(b.i, f);
                add(b.j, -f);
            }
        }
        if self.bending_stiffness > 0.0 {
            for &Angle { i, j, k, rest_angle } in &membrane.angles {
                let a = domain.minimum_image(positions[i] - positions[j]);
                let b = domain.minimum_image(positions[k] - positions[j]);
                if let Some((fi, fk)) = angle_forces(a, b, rest_angle, self.bending_stiffness) {
                    add(i, fi);
                    add(k, fk);
                    add(j, -(fi + fk));
                }
            }
        }
    }

    /// Adds the network's forces (N) into `forces`, one entry per particle.
    pub fn add_forces<const D: usize>(&self, membrane: &Membrane<D>, forces: &mut [Vector<D>]) {
        self.add_forces_at(membrane, &membrane.positions, forces);
    }

    /// Adds the forces (N) the network would exert with the particles at `positions`.
    pub fn add_forces_at<const D: usize>(&self, membrane: &Membrane<D>, positions: &[Vector<D>], forces: &mut [Vector<D>]) {
        self.visit_forces(membrane, positions, |p, f| forces[p] += f);
    }

    /// Tension of every bond, N, in bond order (positive = stretched).
    pub fn tensions<const D: usize>(&self, membrane: &Membrane<D>) -> Vec<f64> {
        let mut out = Vec::with_capacity(membrane.bonds.len());
        self.for_each_tension(membrane, |t| out.push(t));
        out
    }

    /// Calls `f` with the tension of every bond, N, in bond order (no allocation: the
    /// coupled world's per-step observables use it).
    #[inline]
    pub fn for_each_tension<const D: usize>(&self, membrane: &Membrane<D>, mut f: impl FnMut(f64)) {
        for b in &membrane.bonds {
            f(self.law_of(b.kind).tension(membrane.separation(b.i, b.j).norm(), b.rest_length));
        }
    }

    /// Mean, max and min tension (N) of the bonds owned by a span of rings (a bond belongs to
    /// the ring of its first particle `i`), wrapping periodically.
    pub fn tension_statistics<const D: usize>(
        &self,
        membrane: &Membrane<D>,
        first_ring: usize,
        ring_count: usize,
    ) -> Result<Statistics, LsmError> {
        let mut in_span = vec![false; membrane.layout.rings];
        for r in membrane.ring_span(first_ring, ring_count)? {
            in_span[r] = true;
        }
        Ok(Statistics::of(
            membrane
                .bonds
                .iter()
                .filter(|b| in_span[membrane.ring_of(b.i)])
                .map(|b| self.law_of(b.kind).tension(membrane.separation(b.i, b.j).norm(), b.rest_length)),
        ))
    }

    /// Elastic energy of the bonds and angles, J.
    pub fn elastic_energy<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let springs: f64 =
            membrane.bonds.iter().map(|b| self.law_of(b.kind).energy(membrane.separation(b.i, b.j).norm(), b.rest_length)).sum();
        let mut bending = 0.0;
        if self.bending_stiffness > 0.0 {
            for &Angle { i, j, k, rest_angle } in &membrane.angles {
                let theta = membrane.separation(j, i).angle(&membrane.separation(j, k));
                bending += 0.5 * self.bending_stiffness * (theta - rest_angle).powi(2);
            }
        }
        springs + bending
    }

    /// Conservative bound of the highest angular frequency of the network about its current
    /// state, rad/s: Gershgorin's theorem on `M⁻¹K` gives
    /// `ω_max² ≤ max_i (2/m_i) (Σ_bonds k_b + Σ_angles 8 k_bend/ℓ²)` (ℓ the shortest rest length).
    /// For a ring this is exact (`4k/m`, the zigzag mode); for the tube (z = 4) it is √2 above
    /// the docs/model.md estimate `√(zk/m)` (see [`explicit_time_step_limit`]).
    pub fn max_angular_frequency<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let row = self.gershgorin_rows(membrane);
        row.iter().zip(&membrane.masses).map(|(s, m)| (2.0 * s / m).sqrt()).fold(0.0, f64::max)
    }

    /// Σ of the stiffness bounds of the bonds (and bending angles) at each particle, N/m.
    fn gershgorin_rows<const D: usize>(&self, membrane: &Membrane<D>) -> Vec<f64> {
        let mut row = vec![0.0; membrane.len()];
        let mut shortest = f64::INFINITY;
        for b in &membrane.bonds {
            let k = self.law_of(b.kind).stiffness_bound(b.rest_length);
            row[b.i] += k;
            row[b.j] += k;
            shortest = shortest.min(b.rest_length);
        }
        if self.bending_stiffness > 0.0 && shortest.is_finite() {
            let kb = 8.0 * self.bending_stiffness / (shortest * shortest);
            for a in &membrane.angles {
                for p in [a.i, a.j, a.k] {
                    row[p] += kb;
                }
            }
        }
        row
    }

    /// The explicit stability limit `2/ω_max`, s, with the conservative ω_max of
    /// [`SpringNetwork::max_angular_frequency`] (infinite for a network without bonds).
    pub fn explicit_time_step_limit<const D: usize>(&self, membrane: &Membrane<D>) -> f64 {
        let w = self.max_angular_frequency(membrane);
        if w > 0.0 {
            2.0 / w
        } else {
            f64::INFINITY
        }
    }

    /// Calls `block(i, j, J)` for every bond, in bond order, with its stiffness block at `positions`:
    /// `J = T'(r) u uᵀ + max(T/r, 0)(I − u uᵀ)`, so that `∂F_i/∂x_j = J`, `∂F_i/∂x_i = −J`.
    /// The compressive part of the geometric stiffness is dropped (Choi & Ko 2002): it keeps
    /// `M − dt²K` positive definite, at the price of a slower Newton convergence under
    /// compression. Bending is not linearised (the implicit step treats it explicitly).
    pub(crate) fn visit_stiffness<const D: usize>(
        &self,
        membrane: &Membrane<D>,
        positions: &[Vector<D>],
        clamp_compression: bool,
        mut block: impl FnMut(usize, usize, SMatrix<f64, D, D>),
    ) {
        for b in &membrane.bonds {
            let d = membrane.domain.minimum_image(positions[b.j] - positions[b.i]);
            let r = d.norm();
            if r == 0.0 {
                // Coincident ends: no direction to linearise along. A zero block keeps the
                // matrix pattern (and so the cached factorisation) unchanged.
                block(b.i, b.j, SMatrix::<f64, D, D>::zeros());
                continue;
            }
            let law = self.law_of(b.kind);
            let u = d / r;
            let uu = u * u.transpose();
            let mut geometric = law.tension(r, b.rest_length) / r;
            if clamp_compression {
                geometric = geometric.max(0.0);
            }
            let j = uu * law.tangent_stiffness(r, b.rest_length) + (SMatrix::<f64, D, D>::identity() - uu) * geometric;
            block(b.i, b.j, j);
        }
    }
}

impl<const D: usize, L: SpringLaw> ForceTerm<D, Membrane<D>> for SpringNetwork<L> {
    fn name(&self) -> &str {
        "lattice-springs"
    }

    /// The Gershgorin row bound of [`SpringNetwork::max_angular_frequency`] as a stiffness:
    /// `max_p ω_p² m_p` with `ω_p² = 2 Σ_bonds k / m_p` (the world's check uses the
    /// network's per-particle ω_max itself, which is sharper where masses differ).
    fn max_stiffness(&self, membrane: &Membrane<D>) -> f64 {
        self.gershgorin_rows(membrane).iter().map(|s| 2.0 * s).fold(0.0, f64::max)
    }

    fn add_accelerations(&self, membrane: &Membrane<D>, accelerations: &mut [Vector<D>]) {
        let masses = &membrane.masses;
        self.visit_forces(membrane, &membrane.positions, |p, f| accelerations[p] += f / masses[p]);
    }
}

/// The docs/model.md §6 estimate of the explicit stability limit, s: `dt < 2/ω_max` with
/// `ω_max ≈ √(z·k/m)` for `z` neighbours of stiffness `k` (N/m) and mass `m` (kg).
///
/// For the paper tube (z = 4, k = 0.5 N/m, m = 2.5e-4 kg) this is 2.24e-2 s, 11x the paper's
/// 2e-3 s. The estimate is exact for a square lattice's longitudinal modes but optimistic for a
/// chain or ring (z = 2: the zigzag mode has ω² = 4k/m = 2zk/m); use
/// [`SpringNetwork::explicit_time_step_limit`] for a conservative bound of a given membrane.
pub fn explicit_time_step_limit(stiffness: f64, mass: f64, coordination: usize) -> f64 {
    2.0 / (coordination as f64 * stiffness / mass).sqrt()
}
