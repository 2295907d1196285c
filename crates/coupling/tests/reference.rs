//! A reference implementation of the coupled step in plain loops (all pairs, no cell
//! lists, no Verlet lists, no pair buffers, no parallelism), and the test that the
//! optimised `World::step` follows it.
//!
//! The reference shares only the *formulas* with the library (the kernel's W'(r)/r, the
//! Tait pressure, the viscosity's pair term, the contact force law, the springs and the
//! actuator, each tested on its own elsewhere); everything the optimisations touch is
//! written out here again: which pairs interact, the minimum image, the per-particle sums,
//! the fluid–membrane contact and membrane repulsion searches, and the velocity-Verlet
//! sequence of `World::step` (LAMMPS `fix sph` for the liquid, `fix nve` for the wall).

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
use peristalsis_coupling::World;
use peristalsis_sph::kernel::{AnyKernel, Kernel};
use peristalsis_sph::viscosity::{AnyViscosity, PairContext, Viscosity};
use peristalsis_sph::{ParticleKind, Particles};

type TubeWorld = World<3, AnyKernel, AnyViscosity>;

/// The state the reference integrates: a copy of the world's liquid and wall.
struct Reference {
    fluid: Particles<3>,
    membrane: peristalsis_lsm::Membrane<3>,
    actuator: peristalsis_coupling::PeristalticActuator,
    fluid_acc: Vec<Vector<3>>,
    density_rates: Vec<f64>,
    velocity_estimates: Vec<Vector<3>>,
    membrane_acc: Vec<Vector<3>>,
    bonded: Vec<Vec<usize>>,
}

impl Reference {
    fn new(world: &TubeWorld) -> Self {
        let mut bonded = vec![Vec::new(); world.membrane.len()];
        for b in &world.membrane.bonds {
            bonded[b.i].push(b.j);
            bonded[b.j].push(b.i);
        }
        let mut r = Self {
            fluid: world.fluid.clone(),
            membrane: world.membrane.clone(),
            actuator: world.actuator,
            fluid_acc: vec![Vector::<3>::zeros(); world.fluid.len()],
            density_rates: vec![0.0; world.fluid.len()],
            velocity_estimates: world.fluid.velocities.clone(),
            membrane_acc: vec![Vector::<3>::zeros(); world.membrane.len()],
            bonded,
        };
        r.forces(world);
        r
    }

    /// SPH pair forces over all pairs closer than the support, then the wall's forces and
    /// the contact, at the current positions (velocities: the extrapolated ṽ).
    fn forces(&mut self, world: &TubeWorld) {
        let sph = &world.sph;
        let (kernel, eos, viscosity, domain) = (&sph.kernel, sph.eos, &sph.viscosity, sph.domain);
        let h = kernel.support_radius();
        let f = &mut self.fluid;
        let n = f.len();
        for i in 0..n {
            f.pressures[i] = eos.pressure(f.densities[i]);
        }
        let mut acc = vec![Vector::<3>::zeros(); n];
        let mut drho = vec![0.0; n];
        let v = &self.velocity_estimates;
        for i in 0..n {
            for j in i + 1..n {
                let rij = domain.minimum_image(f.positions[i] - f.positions[j]);
                let r2 = rij.norm_squared();
                if r2 >= h * h {
                    continue;
                }
                let fr = kernel.derivative_over_r(r2.sqrt());
                let vij = v[i] - v[j];
                let visc = viscosity.pair(&PairContext {
                    separation: rij,
                    relative_velocity: vij,
                    distance_squared: r2,
                    velocity_dot_separation: vij.dot(&rij),
                    kernel_factor: fr,
                    densities: (f.densities[i], f.densities[j]),
                    sound_speeds: (eos.sound_speed, eos.sound_speed),
                    support_radius: h,
                });
                let pi = f.pressures[i] / (f.densities[i] * f.densities[i]);
                let pj = f.pressures[j] / (f.densities[j] * f.densities[j]);
                let g = rij * (-(pi + pj + visc.radial) * fr) + vij * visc.along_velocity;
                let s = vij.dot(&rij) * fr;
                acc[i] += g * f.masses[j];
                acc[j] -= g * f.masses[i];
                drho[i] += s * f.masses[j];
                drho[j] += s * f.masses[i];
            }
        }
        // Wall: springs, actuator, membrane repulsion between non-bonded particles.
        let m = &self.membrane;
        let mut macc = vec![Vector::<3>::zeros(); m.len()];
        world.springs.add_accelerations(m, &mut macc);
        self.actuator.add_accelerations(m, &mut macc);
        assert_eq!(world.params.anchor_stiffness, 0.0, "the reference has no anchor");
        if let Some(rep) = world.params.membrane_repulsion {
            for p in 0..m.len() {
                for q in 0..m.len() {
                    let d = domain.minimum_image(m.positions[p] - m.positions[q]);
                    let r = d.norm();
                    if q != p && r > 0.0 && r < rep.cutoff && !self.bonded[p].contains(&q) {
                        macc[p] += d * (rep.force(r) / (r * m.masses[p]));
                    }
                }
            }
        }
        // Fluid–membrane contact: equal and opposite forces.
        let contact = world.params.contact;
        for p in 0..m.len() {
            for i in 0..n {
                let d = domain.minimum_image(m.positions[p] - f.positions[i]);
                let r = d.norm();
                if r > 0.0 && r < contact.cutoff && f.kinds[i] == ParticleKind::Fluid {
                    let force = d * (contact.force(r) / r);
                    macc[p] += force / m.masses[p];
                    acc[i] -= force / f.masses[i];
                }
            }
        }
        self.fluid_acc = acc;
        self.density_rates = drho;
        self.membrane_acc = macc;
    }

    /// One step of `World::step`'s sequence.
    fn step(&mut self, world: &TubeWorld) {
        let dt = world.params.time_step;
        let half = 0.5 * dt;
        let domain = world.sph.domain;
        let f = &mut self.fluid;
        for i in 0..f.len() {
            f.densities[i] += half * self.density_rates[i];
            self.velocity_estimates[i] = f.velocities[i] + self.fluid_acc[i] * dt;
            f.velocities[i] += self.fluid_acc[i] * half;
            let v = f.velocities[i];
            f.positions[i] += v * dt;
            domain.wrap(&mut f.positions[i], &mut f.images[i]);
        }
        let m = &mut self.membrane;
        for p in 0..m.len() {
            m.velocities[p] += self.membrane_acc[p] * half;
            let v = m.velocities[p];
            m.positions[p] += v * dt;
            let (x, img) = (&mut m.positions[p], &mut m.images[p]);
            m.domain.wrap(x, img);
        }
        self.forces(world);
        let f = &mut self.fluid;
        for i in 0..f.len() {
            f.velocities[i] += self.fluid_acc[i] * half;
            f.densities[i] += half * self.density_rates[i];
        }
        let m = &mut self.membrane;
        for p in 0..m.len() {
            m.velocities[p] += self.membrane_acc[p] * half;
        }
        self.actuator.advance(&self.membrane, dt);
    }
}

/// max |aᵢ − bᵢ| / max |bᵢ| over vectors.
fn relative(a: &[Vector<3>], b: &[Vector<3>]) -> f64 {
    let diff = a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max);
    diff / b.iter().map(|y| y.norm()).fold(0.0, f64::max).max(f64::MIN_POSITIVE)
}

/// The optimised coupled step (Verlet lists kept while exact, half-stencil cell search,
/// two-pass pair gather, shifted-cell contact search, fused observables) follows the plain
/// all-pairs reference for 100 steps of a small tube in a bath at the paper's low
/// viscosity (c₀ = 0.005 m/s, the compressible case whose fast liquid forces frequent
/// neighbour-list builds and list checks), with a 5 cm/s wave closing a section.
///
/// The two integrate independently from the same state. The only admissible difference is
/// the order of floating-point additions in the per-particle sums (≈ 1e-16 relative per
/// step); explicit time stepping carries it forward, and over 100 steps it stays many
/// orders below the 1e-10 bound (measured: see the assertion message on failure). A
/// missing pair, a wrong image, a contact counted twice or a force evaluated at the wrong
/// configuration gives a relative difference of 1e-3 or more from the step it happens.
/// Positions are compared against the support radius H (the length every interaction is
/// measured in), velocities, accelerations and densities against their largest value.
#[test]
fn optimised_coupled_step_follows_the_all_pairs_reference() {
    let mut params = SceneParameters { particles_per_ring: 12, rings: Some(24), sound_speed: 0.005, ..SceneParameters::default() };
    params.actuator.wave_speed = 0.05;
    let mut world = tube(&params, Liquid::Bath).unwrap();
    world.initialize().unwrap();
    let mut reference = Reference::new(&world);
    let h = world.sph.kernel_support();
    let (builds_before, mut worst) = (world.sph.neighbour_rebuilds(), 0.0f64);
    for step in 1..=100 {
        world.step().unwrap();
        reference.step(&world);
        let (f, r) = (&world.fluid, &reference.fluid);
        let dx = f
            .positions
            .iter()
            .zip(&r.positions)
            .chain(world.membrane.positions.iter().zip(&reference.membrane.positions))
            .map(|(a, b)| world.sph.domain.minimum_image(a - b).norm())
            .fold(0.0, f64::max)
            / h;
        let dv = relative(&f.velocities, &r.velocities).max(relative(&world.membrane.velocities, &reference.membrane.velocities));
        let da = relative(world.sph.accelerations(), &reference.fluid_acc);
        let rho_max = r.densities.iter().cloned().fold(0.0, f64::max);
        let drho = f.densities.iter().zip(&r.densities).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / rho_max;
        let d = dx.max(dv).max(da).max(drho);
        worst = worst.max(d);
        assert!(
            d <= 1e-10,
            "step {step}: relative difference {d:.3e} (positions {dx:.1e}, velocities {dv:.1e}, accelerations {da:.1e}, densities {drho:.1e})"
        );
    }
    // The case exercises what it is meant to: list builds, and a moving, closing wall.
    let builds = world.sph.neighbour_rebuilds() - builds_before;
    assert!(builds >= 3, "only {builds} neighbour-list builds in 100 steps: the list logic is not exercised");
    let speed = world.membrane.velocities.iter().map(|v| v.norm()).fold(0.0, f64::max);
    assert!(speed > 1e-3, "the wall barely moves ({speed} m/s)");
    eprintln!("worst per-step relative difference over 100 steps: {worst:.2e}; {builds} list builds");
}
