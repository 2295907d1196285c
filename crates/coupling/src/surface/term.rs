//! The surface contact force term.

use crate::surface::law::WallForceLaw;
use crate::surface::mesh::WallSurface;
use crate::surface::pass::{PassInput, SurfacePass};
use peristalsis_core::{Domain, ForceTerm, Vector};

/// What the surface contact reads: borrowed liquid and membrane arrays, the surface and the
/// box. Its accelerations array is the liquid's, then the membrane's
/// (`liquid_positions.len() + membrane_positions.len()` entries).
#[derive(Debug, Clone, Copy)]
pub struct SurfaceState<'a, const D: usize> {
    /// Liquid positions, m (wrapped into the domain).
    pub liquid_positions: &'a [Vector<D>],
    /// Liquid masses, kg (in 2D the 3D mass m·depth, as the world uses).
    pub liquid_masses: &'a [f64],
    /// Membrane positions, m (wrapped).
    pub membrane_positions: &'a [Vector<D>],
    /// Membrane masses, kg.
    pub membrane_masses: &'a [f64],
    /// The wall's elements.
    pub surface: &'a WallSurface<D>,
    /// The periodic box.
    pub domain: &'a Domain<D>,
}

/// One liquid particle in contact: its nearest surface point and the force on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceHit<const D: usize> {
    /// Liquid particle.
    pub particle: usize,
    /// The element holding the nearest surface point.
    pub element: usize,
    /// Barycentric weights of that point over the element's corners.
    pub weights: [f64; D],
    /// Distance from the surface, m.
    pub distance: f64,
    /// Force on the liquid particle, N (the corners get `−weights[k] · force`).
    pub force: Vector<D>,
}

/// The surface contact: a [`WallForceLaw`] between the liquid and the wall's surface.
///
/// Each liquid particle within the range r0 of the surface is pushed by `F(d) n̂`, d its
/// distance to the **nearest** point c of the surface (over all elements; ties go to the
/// lowest element index) and `n̂ = (x − c)/d`. On a face n̂ is the face normal; near an edge
/// or a vertex shared by several elements c lies on that edge or vertex for all of them, so
/// the force is the same whichever element is picked: continuous across shared edges and
/// counted once (a sum over elements would double it next to every edge of a flat sheet).
/// It pushes a particle away from the side it is on, inside or outside the tube. The cost:
/// a particle between two sheets closer than 2 r0 (a folded wall) feels only the nearer one,
/// and the direction flips on the mid-surface (where the magnitudes are equal).
///
/// The reaction `−w_k F(d) n̂` goes to corner k (w the barycentric weights of c), so the
/// forces sum to zero to round-off (Σ w_k = 1); angular momentum is not exactly conserved
/// (c is not the corners' centre), as for any point-on-element contact.
///
/// Deterministic: the hits are computed per liquid particle (in parallel, each from the
/// ascending candidate list of its grid cell) and the reactions summed serially in particle
/// order, so results are bit-identical for any thread count. A d of exactly zero (a particle
/// on the surface) takes the element's normal; a crossed wall is found by [`crate::surface::sweep`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// The force law.
    pub law: WallForceLaw,
}

impl SurfaceContact {
    /// The term for a law.
    pub fn new(law: WallForceLaw) -> Self {
        Self { law }
    }

    /// Every liquid particle within range of the surface, in particle order.
    pub fn hits<const D: usize>(&self, state: &SurfaceState<'_, D>) -> Vec<SurfaceHit<D>> {
        let mut pass = SurfacePass::default();
        let input =
            PassInput { surface: state.surface, domain: state.domain, liquid: state.liquid_positions, membrane: state.membrane_positions };
        pass.run(&input, Some(self), None, |_| true);
        pass.hits
    }

    /// Adds the contact forces (N) into `liquid` and `membrane` (one entry per particle).
    pub fn add_forces<const D: usize>(&self, state: &SurfaceState<'_, D>, liquid: &mut [Vector<D>], membrane: &mut [Vector<D>]) {
        for h in self.hits(state) {
            liquid[h.particle] += h.force;
            for (k, &corner) in state.surface.elements[h.element].iter().enumerate() {
                membrane[corner] -= h.force * h.weights[k];
            }
        }
    }

    /// Potential energy of the contact, J (Σ U(d) over the hits).
    pub fn energy<const D: usize>(&self, state: &SurfaceState<'_, D>) -> f64 {
        self.hits(state).iter().map(|h| self.law.energy(h.distance)).sum()
    }
}

impl<'a, const D: usize> ForceTerm<D, SurfaceState<'a, D>> for SurfaceContact {
    fn name(&self) -> &str {
        "surface-contact"
    }

    fn add_accelerations(&self, state: &SurfaceState<'a, D>, accelerations: &mut [Vector<D>]) {
        let nl = state.liquid_positions.len();
        for h in self.hits(state) {
            accelerations[h.particle] += h.force / state.liquid_masses[h.particle];
            for (k, &corner) in state.surface.elements[h.element].iter().enumerate() {
                accelerations[nl + corner] -= h.force * (h.weights[k] / state.membrane_masses[corner]);
            }
        }
    }
}
