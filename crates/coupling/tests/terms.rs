//! The coupling's assembled force terms as properties, each applied through its public
//! [`ForceTerm::add_accelerations`] to random small scenes: a jiggled lattice (a 3D tube of
//! 3–5 rings of 3–6 particles, or a 2D channel of 3–6 columns; periodic along the axis or
//! open) with random particle masses, and 1–30 liquid particles placed around random wall
//! particles (some exactly on one, some within 1.5e-9 cutoffs of one, a fifth of them
//! boundary particles, which no contact acts on), with random masses and velocities.
//!
//! * **Momentum**: Σ mᵢaᵢ over both bodies is zero to round-off for the fluid–membrane
//!   contact, the membrane–membrane repulsion, the sealed wall's surface contact and the
//!   lattice springs (in 2D a liquid particle's mass is m·depth, the column it stands for).
//! * **Angular momentum** for the central terms (the cosine contact, the repulsion, the
//!   springs with bending): Σ (r_a m a_b − r_b m a_a) = 0 for every pair of axes (a, b)
//!   neither of which is periodic (across a periodic axis the minimum image separates a pair
//!   by a period, not by the difference of the stored positions). The sealed contact pushes
//!   from the nearest surface point, not from the corners' centre, so it conserves no
//!   angular momentum, as its documentation says.
//! * **Zero past the range**: with the cutoff (the sealed range) at or below the smallest
//!   pair (particle–surface) distance, a term leaves the accelerations it adds into bit for
//!   bit as they were.
//! * **Finite** for any finite input in range, coincident and nearly coincident particles
//!   included (the cosine force vanishes at r = 0; the sealed force is finite for d > 0 and
//!   documented infinite at d = 0, where the swept check keeps the liquid from arriving, so
//!   its scenes place no particle exactly on the surface).
//!
//! The actuator is an external drive: its property, the total push it documents, is in
//! `laws.rs`. The spring network's forces on free clouds (Σ F = 0, no torque, −∇E) are the
//! lattice crate's properties; here it is the assembled term, with masses, on the lattice.
//!
//! Round-off bounds (ε = `f64::EPSILON`). A pair force f is added as f/m to one particle and
//! −f/m' to the other; the test multiplies back by the mass (2ε of |f|) and sums the
//! n = N + M entries of each body, each itself a sum of at most n pair terms: the net is at
//! most (2n + 8)·ε·S, S the sum over particles of the magnitudes of the pair forces acting
//! on them (computed here by brute force from the law, not from the term's output, so that
//! cancellation at a particle cannot shrink the scale). Where the two members of a pair
//! compute the force separately (the repulsion), they see separations that differ by the
//! rounding of the coordinates, ≤ 3ε·X per component (X the largest coordinate plus the
//! box length): forces that differ by at most 3√3·ε·X·k_max, k_max = Aπ²/r_c² the law's
//! largest stiffness and also the bound of F(r)/r. Torques carry one factor 2X more.

use peristalsis_core::{Domain, ForceTerm, Vector};
use peristalsis_coupling::surface::geometry::closest_point;
use peristalsis_coupling::surface::{SurfaceContact, SurfaceContactParameters, WallForceLaw, WallSurface};
use peristalsis_coupling::terms::{ContactScratch, CoupledState, FluidMembraneContact, MembraneRepulsion, SealedWallContact};
use peristalsis_coupling::CosineContact;
use peristalsis_lsm::{ChannelParameters, Membrane, SpringNetwork, TubeParameters};
use peristalsis_sph::neighbour::CellList;
use peristalsis_sph::{ParticleKind, Particles};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::TestCaseError;

const EPS: f64 = f64::EPSILON;

/// A small wall with liquid around it.
#[derive(Debug, Clone)]
struct Scene<const D: usize> {
    membrane: Membrane<D>,
    fluid: Particles<D>,
    /// The lattice pitch, m (the cutoffs are drawn relative to it).
    pitch: f64,
    /// Cutoff of the pair terms (the sealed range), m.
    cutoff: f64,
    /// 2D: the out-of-plane depth a liquid particle stands for, m.
    depth: f64,
    /// Energy scale of the cosine laws, J.
    strength: f64,
}

/// A 3D tube lattice (shear springs and bending on) and its pitch.
fn tube() -> impl Strategy<Value = (Membrane<3>, f64)> {
    (3usize..=5, 3usize..=6, any::<bool>(), 2e-3f64..8e-3, 0.8f64..1.2).prop_map(|(rings, ppr, periodic, pitch, rest)| {
        let params = TubeParameters {
            rings,
            particles_per_ring: ppr,
            radius: ppr as f64 * pitch / std::f64::consts::TAU,
            axial_pitch: pitch,
            periodic,
            shear_springs: true,
            bending: true,
            axial_rest_length: Some(rest * pitch),
            ..TubeParameters::default()
        };
        (params.build().expect("a valid tube"), pitch)
    })
}

/// A 2D channel lattice (bending on) and its pitch.
fn channel() -> impl Strategy<Value = (Membrane<2>, f64)> {
    (3usize..=6, any::<bool>(), 2e-3f64..8e-3, 0.5f64..2.0, 1e-4f64..1e-2).prop_map(|(columns, periodic, pitch, width, depth)| {
        let params = ChannelParameters {
            columns,
            axial_pitch: pitch,
            half_width: width * pitch,
            periodic,
            bending: true,
            depth,
            ..ChannelParameters::default()
        };
        (params.build().expect("a valid channel"), pitch)
    })
}

/// A liquid particle: the wall particle it is placed around, its offset (in cutoffs), how
/// far (0: on it, 1: 1e-9 of the offset, else the offset), mass, velocity, whether boundary.
type LiquidDraw<const D: usize> = (Index, [f64; D], u8, f64, [f64; D], u8);

fn liquid_draw<const D: usize>() -> impl Strategy<Value = LiquidDraw<D>> {
    (
        any::<Index>(),
        proptest::array::uniform::<_, D>(-1.5f64..1.5),
        0u8..8,
        1e-6f64..1e-3,
        proptest::array::uniform::<_, D>(-0.5f64..0.5),
        0u8..5,
    )
}

/// A scene on a lattice from `wall`; `coincident` allows liquid exactly on a wall particle
/// (otherwise such a draw is moved to 1e-9 of its offset), `spread` = false places every
/// liquid particle at its full offset (for the zero-past-the-range scenes, whose cutoff is
/// the smallest distance).
fn scene<const D: usize>(
    wall: impl Strategy<Value = (Membrane<D>, f64)>,
    coincident: bool,
    spread: bool,
) -> impl Strategy<Value = Scene<D>> {
    wall.prop_flat_map(|(m, pitch)| {
        let n = m.len();
        (
            Just(m),
            Just(pitch),
            0.3f64..1.4,
            1e-4f64..1e-2,
            -8.0f64..-2.0,
            proptest::collection::vec(proptest::array::uniform::<_, D>(-0.3f64..0.3), n),
            proptest::collection::vec(1e-5f64..1e-3, n),
            proptest::collection::vec(liquid_draw::<D>(), 1..=30),
        )
    })
    .prop_map(move |(mut membrane, pitch, fraction, depth, log_strength, jiggle, masses, liquid)| {
        let n = membrane.len();
        for p in 0..n {
            for a in 0..D {
                membrane.positions[p][a] += jiggle[p][a] * pitch;
            }
            membrane.masses[p] = masses[p];
        }
        membrane.wrap_positions();
        let cutoff = fraction * pitch;
        let mut fluid = Particles::<D>::new();
        for (anchor, offset, how, mass, velocity, kind) in liquid {
            let reach = match (how, spread) {
                (_, false) => cutoff,
                (0, _) if coincident => 0.0,
                (0 | 1, _) => 1e-9 * cutoff,
                _ => cutoff,
            };
            let mut x = membrane.positions[anchor.index(n)];
            for a in 0..D {
                x[a] += offset[a] * reach;
            }
            membrane.domain.wrap(&mut x, &mut [0; D]);
            let kind = if kind == 0 { ParticleKind::Boundary } else { ParticleKind::Fluid };
            fluid.push(kind, x, Vector::<D>::from(velocity), mass, 1000.0);
        }
        Scene { membrane, fluid, pitch, cutoff, depth, strength: 10f64.powf(log_strength) }
    })
}

impl<const D: usize> Scene<D> {
    fn domain(&self) -> &Domain<D> {
        &self.membrane.domain
    }

    /// Both bodies binned at `cutoff`, as the world bins them for its two-body terms.
    fn scratch(&self, cutoff: f64) -> ContactScratch<D> {
        let domain = self.domain();
        ContactScratch {
            fluid_cells: Some(CellList::build(domain, &self.fluid.positions, cutoff).expect("periodic axes ≥ 2 cutoffs")),
            membrane_cells: Some(CellList::build(domain, &self.membrane.positions, cutoff).expect("periodic axes ≥ 2 cutoffs")),
            ..ContactScratch::default()
        }
    }

    /// The membrane particles bonded to each, as the world lists them.
    fn bonded(&self) -> Vec<Vec<u32>> {
        let mut bonded = vec![Vec::new(); self.membrane.len()];
        for b in &self.membrane.bonds {
            bonded[b.i].push(b.j as u32);
            bonded[b.j].push(b.i as u32);
        }
        bonded
    }

    /// The mass of each entry of the liquid-then-membrane array: m·depth for a 2D liquid
    /// particle (the column it stands for), m otherwise.
    fn masses(&self) -> Vec<f64> {
        let factor = if D == 2 { self.depth } else { 1.0 };
        self.fluid.masses.iter().map(|m| m * factor).chain(self.membrane.masses.iter().copied()).collect()
    }

    /// Positions of the liquid-then-membrane array.
    fn positions(&self) -> Vec<Vector<D>> {
        self.fluid.positions.iter().chain(&self.membrane.positions).copied().collect()
    }

    /// X of the round-off bounds: the largest coordinate plus the largest box length, m.
    fn coordinate_scale(&self) -> f64 {
        let largest = self.positions().iter().map(|x| x.amax()).fold(0.0, f64::max);
        largest + self.domain().lengths().amax()
    }

    fn entries(&self) -> usize {
        self.fluid.len() + self.membrane.len()
    }

    fn cosine(&self, cutoff: f64) -> CosineContact {
        CosineContact { strength: self.strength, cutoff }
    }

    /// `term` applied to this scene's coupled state, onto `base` (liquid then membrane).
    fn apply(&self, term: &dyn for<'a> ForceTerm<D, CoupledState<'a, D>>, cutoff: f64, base: &[Vector<D>]) -> Vec<Vector<D>> {
        let (bonded, scratch) = (self.bonded(), self.scratch(cutoff));
        let state =
            CoupledState { fluid: &self.fluid, membrane: &self.membrane, domain: self.domain(), bonded: &bonded, scratch: &scratch };
        let mut acc = base.to_vec();
        term.add_accelerations(&state, &mut acc);
        acc
    }

    /// Brute force over (liquid Fluid particle, wall particle) pairs: Σ F(r) and the pair count.
    fn contact_pair_sum(&self, law: &CosineContact) -> (f64, usize) {
        let mut sum = (0.0, 0);
        for (i, x) in self.fluid.positions.iter().enumerate() {
            if self.fluid.kinds[i] != ParticleKind::Fluid {
                continue;
            }
            for y in &self.membrane.positions {
                let f = law.force(self.domain().minimum_image(y - x).norm());
                if f > 0.0 {
                    sum = (sum.0 + f, sum.1 + 1);
                }
            }
        }
        sum
    }

    /// Brute force over unordered non-bonded wall pairs: Σ F(r) and the pair count.
    fn repulsion_pair_sum(&self, law: &CosineContact) -> (f64, usize) {
        let (m, bonded) = (&self.membrane, self.bonded());
        let mut sum = (0.0, 0);
        for p in 0..m.len() {
            for q in p + 1..m.len() {
                if !bonded[p].contains(&(q as u32)) {
                    let f = law.force(self.domain().minimum_image(m.positions[q] - m.positions[p]).norm());
                    if f > 0.0 {
                        sum = (sum.0 + f, sum.1 + 1);
                    }
                }
            }
        }
        sum
    }

    /// The smallest distance of a liquid particle from the wall's surface (brute force over
    /// the elements, each particle's image next to the element's first corner).
    fn surface_distance(&self, surface: &WallSurface<D>) -> f64 {
        let domain = self.domain();
        let mut least = f64::INFINITY;
        for x in &self.fluid.positions {
            for e in 0..surface.len() {
                let corners = surface.corners(e, &self.membrane.positions, domain);
                let p = corners[0] + domain.minimum_image(x - corners[0]);
                least = least.min((p - closest_point(&p, &corners).point).norm());
            }
        }
        least
    }

    fn sealed(&self, surface: WallSurface<D>, params: &SurfaceContactParameters) -> SealedWallContact<D> {
        let heaviest = self.fluid.masses.iter().copied().fold(0.0, f64::max);
        let law = WallForceLaw::from_rule(params, heaviest).expect("parameters inside their ranges");
        SealedWallContact { contact: SurfaceContact::new(law), surface, depth: self.depth, reference_speed: params.reference_speed }
    }
}

/// Σ mᵢaᵢ, and Σ_(a,b) |Σ r_a m a_b − r_b m a_a| over pairs of non-periodic axes.
fn momenta<const D: usize>(masses: &[f64], positions: &[Vector<D>], acc: &[Vector<D>], periodic: [bool; D]) -> (Vector<D>, f64) {
    let mut total = Vector::<D>::zeros();
    let mut torque = 0.0;
    for (m, a) in masses.iter().zip(acc) {
        total += a * *m;
    }
    for a in 0..D {
        for b in a + 1..D {
            if periodic[a] || periodic[b] {
                continue;
            }
            let t: f64 = positions.iter().zip(masses.iter().zip(acc)).map(|(r, (m, f))| m * (r[a] * f[b] - r[b] * f[a])).sum();
            torque += t.abs();
        }
    }
    (total, torque)
}

/// Every entry finite and boundary liquid particles untouched.
fn finite_and_boundary_untouched<const D: usize>(scene: &Scene<D>, acc: &[Vector<D>]) -> Result<(), TestCaseError> {
    prop_assert!(acc.iter().all(|a| a.iter().all(|c| c.is_finite())), "a non-finite acceleration");
    for (i, kind) in scene.fluid.kinds.iter().enumerate() {
        if *kind == ParticleKind::Boundary {
            prop_assert!(acc[i] == Vector::<D>::zeros(), "boundary particle {i} pushed");
        }
    }
    Ok(())
}

/// Checks momentum (to `p_tol`) and, where `t_tol` is given, angular momentum.
fn check_conserved<const D: usize>(scene: &Scene<D>, acc: &[Vector<D>], p_tol: f64, t_tol: Option<f64>) -> Result<(), TestCaseError> {
    finite_and_boundary_untouched(scene, acc)?;
    let (p, t) = momenta(&scene.masses(), &scene.positions(), acc, scene.domain().periodic);
    prop_assert!(p.norm() <= p_tol, "Σ m a = {p:?} ({:e} N) > {p_tol:e} N", p.norm());
    if let Some(t_tol) = t_tol {
        prop_assert!(t <= t_tol, "Σ r × m a = {t:e} N·m > {t_tol:e} N·m");
    }
    Ok(())
}

/// The fluid–membrane contact: both momenta conserved, bounded by the brute-force pair sum.
fn contact_conserves<const D: usize>(scene: &Scene<D>) -> Result<(), TestCaseError> {
    let law = scene.cosine(scene.cutoff);
    let zeros = vec![Vector::<D>::zeros(); scene.entries()];
    let acc = scene.apply(&FluidMembraneContact { law, depth: scene.depth }, scene.cutoff, &zeros);
    // Each pair's force is computed once and added ± (see the module doc): S = 2 Σ F.
    let (sum, _) = scene.contact_pair_sum(&law);
    let s = 2.0 * sum;
    let n = scene.entries() as f64;
    let x = scene.coordinate_scale();
    // The torque of a pair is (r_p − r_i) × f with f along the rounded separation: 3√3·ε·X·|f|
    // per pair, plus the summation bound times the lever arm 2X.
    check_conserved(scene, &acc, (2.0 * n + 8.0) * EPS * s, Some((2.0 * n + 16.0) * EPS * 2.0 * x * s))
}

/// The membrane repulsion on the scene's wall folded: every coordinate across the axis
/// scaled by `squeeze` (towards the tube's axis, the channel's centre line), so that
/// non-bonded particles of opposite sides come within range. Both momenta conserved.
fn repulsion_conserves<const D: usize>(scene: &Scene<D>, squeeze: f64) -> Result<(), TestCaseError> {
    let mut scene = scene.clone();
    for x in &mut scene.membrane.positions {
        for a in 1..D {
            x[a] *= squeeze;
        }
    }
    let scene = &scene;
    let law = scene.cosine(scene.cutoff);
    let zeros = vec![Vector::<D>::zeros(); scene.entries()];
    let acc = scene.apply(&MembraneRepulsion { law }, scene.cutoff, &zeros);
    let (sum, pairs) = scene.repulsion_pair_sum(&law);
    let (s, n, x, k) = (2.0 * sum, scene.entries() as f64, scene.coordinate_scale(), law.max_stiffness());
    // Each member computes the pair's force itself: 3√3·ε·X·k_max (≤ 6ε·X·k_max) per pair.
    let mismatch = pairs as f64 * 6.0 * EPS * x * k;
    check_conserved(scene, &acc, (2.0 * n + 8.0) * EPS * s + mismatch, Some((2.0 * n + 16.0) * EPS * 2.0 * x * s + 2.0 * x * mismatch))
}

/// The sealed contact: momentum conserved (its reaction is shared by weights summing to 1).
fn sealed_conserves<const D: usize>(scene: &Scene<D>, params: &SurfaceContactParameters) -> Result<(), TestCaseError> {
    let surface = WallSurface::from_membrane(&scene.membrane).expect("a tube or a channel");
    let term = scene.sealed(surface, params);
    let zeros = vec![Vector::<D>::zeros(); scene.entries()];
    let acc = scene.apply(&term, scene.cutoff, &zeros);
    let (bonded, scratch) = (scene.bonded(), ContactScratch::default());
    let state = CoupledState { fluid: &scene.fluid, membrane: &scene.membrane, domain: scene.domain(), bonded: &bonded, scratch: &scratch };
    let hits = term.contact.hits(&term.surface_state(&state));
    prop_assert!(hits.iter().all(|h| h.distance > 0.0 && h.distance < params.range && h.force.iter().all(|c| c.is_finite())));
    // S = 2 Σ|F| over the hits; the weights sum to 1 to a few ε (2ε·|F| more per hit, within
    // the 8 of the bound). No torque check: the push is from the nearest surface point.
    let s: f64 = 2.0 * hits.iter().filter(|h| scene.fluid.kinds[h.particle] == ParticleKind::Fluid).map(|h| h.force.norm()).sum::<f64>();
    check_conserved(scene, &acc, (2.0 * scene.entries() as f64 + 8.0) * EPS * s, None)
}

/// The lattice springs with bending: both momenta conserved.
fn springs_conserve<const D: usize>(scene: &Scene<D>, stiffness: f64, bending: f64) -> Result<(), TestCaseError> {
    let m = &scene.membrane;
    let net = SpringNetwork { bending_stiffness: bending, ..SpringNetwork::hookean(stiffness).expect("stiffness in range") };
    let mut acc = vec![Vector::<D>::zeros(); m.len()];
    net.add_accelerations(m, &mut acc);
    // S: 2 Σ|T| over bonds, and per angle the |F_i| + |F_k| = k_b|θ − θ0|(1/|a| + 1/|b|) on the
    // ends, as much on the vertex. The angle forces' directions come from b̂ − â cos θ, whose
    // rounding (≈ ε) is relative to sin θ: their torque is exact to ε·k_b|θ − θ0|/sin θ.
    let mut s = 2.0 * net.tensions(m).iter().map(|t| t.abs()).sum::<f64>();
    let mut bend_torque = 0.0;
    for a in &m.angles {
        let (u, v) = (m.separation(a.j, a.i), m.separation(a.j, a.k));
        let theta = u.angle(&v);
        let moment = bending * (theta - a.rest_angle).abs();
        s += 2.0 * moment * (1.0 / u.norm() + 1.0 / v.norm());
        bend_torque += 8.0 * EPS * moment / theta.sin().max(1e-12);
    }
    prop_assert!(acc.iter().all(|a| a.iter().all(|c| c.is_finite())), "a non-finite acceleration");
    let x = m.positions.iter().map(|x| x.amax()).fold(0.0, f64::max) + m.domain.lengths().amax();
    let n = m.len() as f64;
    let (p, t) = momenta(&m.masses, &m.positions, &acc, m.domain.periodic);
    let p_tol = (2.0 * n + 8.0) * EPS * s;
    prop_assert!(p.norm() <= p_tol, "Σ m a = {p:?} ({:e} N) > {p_tol:e} N", p.norm());
    let t_tol = (2.0 * n + 16.0) * EPS * 2.0 * x * s + bend_torque;
    prop_assert!(t <= t_tol, "Σ r × m a = {t:e} N·m > {t_tol:e} N·m");
    Ok(())
}

/// Sealed-contact parameters with the scene's cutoff as the range, anywhere in their ranges.
fn surface_parameters() -> impl Strategy<Value = (f64, f64, u32, f64)> {
    (1e-3f64..10.0, 10.0f64..1e3, 2u32..=16, 0.0f64..1.0)
}

fn surface_params(range: f64, (speed, safety, repulsive, share): (f64, f64, u32, f64)) -> SurfaceContactParameters {
    SurfaceContactParameters {
        range,
        reference_speed: speed,
        safety_factor: safety,
        repulsive_exponent: repulsive,
        attractive_exponent: 1 + (share * f64::from(repulsive - 1)).floor() as u32,
        ..SurfaceContactParameters::default()
    }
}

/// Random accelerations to add onto, m/s².
fn base<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
    (0..n).map(|i| Vector::<D>::from_fn(|a, _| ((seed as f64 + 1.0) * (i * D + a + 1) as f64 * 0.618_033_988_75).fract() - 0.5)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn fluid_membrane_contact_conserves_momentum_3d(scene in scene(tube(), true, true)) {
        contact_conserves(&scene)?;
    }

    #[test]
    fn fluid_membrane_contact_conserves_momentum_2d(scene in scene(channel(), true, true)) {
        contact_conserves(&scene)?;
    }

    #[test]
    fn membrane_repulsion_conserves_momentum_3d(scene in scene(tube(), true, true), squeeze in 0.02f64..1.0) {
        repulsion_conserves(&scene, squeeze)?;
    }

    #[test]
    fn membrane_repulsion_conserves_momentum_2d(scene in scene(channel(), true, true), squeeze in 0.02f64..1.0) {
        repulsion_conserves(&scene, squeeze)?;
    }

    #[test]
    fn sealed_contact_conserves_momentum_3d(scene in scene(tube(), false, true), p in surface_parameters()) {
        sealed_conserves(&scene, &surface_params(scene.cutoff, p))?;
    }

    #[test]
    fn sealed_contact_conserves_momentum_2d(scene in scene(channel(), false, true), p in surface_parameters()) {
        sealed_conserves(&scene, &surface_params(scene.cutoff, p))?;
    }

    #[test]
    fn springs_conserve_momentum_3d(scene in scene(tube(), true, true), k in 1e-3f64..1e3, kb in 0.0f64..1e-3) {
        springs_conserve(&scene, k, kb)?;
    }

    #[test]
    fn springs_conserve_momentum_2d(scene in scene(channel(), true, true), k in 1e-3f64..1e3, kb in 0.0f64..1e-3) {
        springs_conserve(&scene, k, kb)?;
    }

    /// With the cutoff a fraction of the smallest pair distance, no pair is in range: the
    /// contact, the repulsion and the sealed contact leave the array bit for bit unchanged.
    #[test]
    fn nothing_acts_past_the_range(scene in scene(tube(), false, false), u in 0.05f64..1.0, p in surface_parameters(), seed in 0u64..1000) {
        let base = base::<3>(scene.entries(), seed);
        let domain = scene.domain();
        let liquid_wall = scene.fluid.positions.iter()
            .flat_map(|x| scene.membrane.positions.iter().map(move |y| domain.minimum_image(y - x).norm()))
            .fold(f64::INFINITY, f64::min);
        let bonded = scene.bonded();
        let m = &scene.membrane;
        let wall_wall = (0..m.len())
            .flat_map(|p| (0..m.len()).map(move |q| (p, q)))
            .filter(|&(p, q)| p != q && !bonded[p].contains(&(q as u32)))
            .map(|(p, q)| domain.minimum_image(m.positions[q] - m.positions[p]).norm())
            .fold(f64::INFINITY, f64::min);
        prop_assume!(liquid_wall > 0.0 && wall_wall > 0.0);
        let cutoff = u * liquid_wall;
        let acc = scene.apply(&FluidMembraneContact { law: scene.cosine(cutoff), depth: scene.depth }, cutoff, &base);
        prop_assert!(acc == base, "the contact acted past its cutoff");
        // Every wall pair may be bonded (a 3-by-3 tube with shear springs): any cutoff then.
        let cutoff = u * wall_wall.min(scene.pitch);
        let acc = scene.apply(&MembraneRepulsion { law: scene.cosine(cutoff) }, cutoff, &base);
        prop_assert!(acc == base, "the repulsion acted past its cutoff");
        let surface = WallSurface::from_membrane(m).expect("a tube");
        let range = u * scene.surface_distance(&surface).min(scene.pitch);
        prop_assume!(range > 0.0);
        let term = scene.sealed(surface, &surface_params(range, p));
        let acc = scene.apply(&term, scene.pitch, &base);
        prop_assert!(acc == base, "the sealed contact acted past its range");
    }
}

/// The momentum check catches what it is for: the contact with its reaction on the liquid
/// dropped (the liquid's entries zeroed) fails it on every scene with pairs in range.
#[test]
fn a_dropped_reaction_fails_the_momentum_check() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut caught = 0;
    for _ in 0..20 {
        let scene = scene(tube(), true, true).new_tree(&mut runner).unwrap().current();
        let law = scene.cosine(scene.cutoff);
        if scene.contact_pair_sum(&law).0 == 0.0 {
            continue;
        }
        let zeros = vec![Vector::<3>::zeros(); scene.entries()];
        let mut acc = scene.apply(&FluidMembraneContact { law, depth: scene.depth }, scene.cutoff, &zeros);
        assert!(contact_check(&scene, &acc).is_ok());
        for a in &mut acc[..scene.fluid.len()] {
            *a = Vector::<3>::zeros();
        }
        assert!(contact_check(&scene, &acc).is_err(), "a dropped reaction passed");
        caught += 1;
    }
    assert!(caught >= 5, "only {caught} of 20 scenes had pairs in range");
}

/// The momentum check of [`contact_conserves`] on given accelerations.
fn contact_check(scene: &Scene<3>, acc: &[Vector<3>]) -> Result<(), TestCaseError> {
    let (sum, _) = scene.contact_pair_sum(&scene.cosine(scene.cutoff));
    check_conserved(scene, acc, (2.0 * scene.entries() as f64 + 8.0) * EPS * 2.0 * sum, None)
}
