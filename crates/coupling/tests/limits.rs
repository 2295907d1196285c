//! The time-step limits over every registered force term: a stiff term a user adds is
//! refused by name, a soft one passes, and the transverse anchor joins the wall's bound.

use peristalsis_core::{ForceTerm, Vector};
use peristalsis_coupling::scenes::{channel, tube, Liquid, SceneParameters};
use peristalsis_coupling::terms::CoupledState;
use peristalsis_coupling::CouplingError;
use peristalsis_lsm::{Membrane, TransverseAnchorParameters};

/// A coarse tube (12 per ring), quick to build.
fn coarse() -> SceneParameters {
    SceneParameters { particles_per_ring: 12, ..SceneParameters::default() }
}

/// A spring of stiffness k from every wall particle to the axis plane y = 0: a_y = −k y/m.
struct WallPin {
    stiffness: f64,
}

impl<const D: usize> ForceTerm<D, Membrane<D>> for WallPin {
    fn name(&self) -> &str {
        "wall-pin"
    }
    fn add_accelerations(&self, m: &Membrane<D>, acc: &mut [Vector<D>]) {
        for (p, a) in acc.iter_mut().enumerate() {
            a[1] -= self.stiffness * m.positions[p][1] / m.masses[p];
        }
    }
    fn max_stiffness(&self, _m: &Membrane<D>) -> f64 {
        self.stiffness
    }
}

/// A spring of stiffness k from every liquid particle to the plane y = 0.
struct LiquidPin {
    stiffness: f64,
}

impl<const D: usize> ForceTerm<D, CoupledState<'_, D>> for LiquidPin {
    fn name(&self) -> &str {
        "liquid-pin"
    }
    fn add_accelerations(&self, s: &CoupledState<'_, D>, acc: &mut [Vector<D>]) {
        for (i, a) in acc[..s.membrane_offset()].iter_mut().enumerate() {
            a[1] -= self.stiffness * s.fluid.positions[i][1] / s.fluid.masses[i];
        }
    }
    fn max_stiffness(&self, _s: &CoupledState<'_, D>) -> f64 {
        self.stiffness
    }
}

/// dt = 2e-3 s: k = 1e4 N/m puts 2/√(k/m) below dt for any particle lighter than 10 g (the
/// coarse tube's are below 1 g), refused; k = 1e-3 N/m is 10⁻³ of the contact's and
/// repulsion's 1.1 N/m, so it moves the wall's limit by less than 1%, and passes.
#[test]
fn a_stiff_wall_term_is_refused_by_name_and_a_soft_one_passes() {
    let mut world = tube(&coarse(), Liquid::LumenOnly).unwrap();
    let before = world.stability_limits().springs;
    world.add_wall_term(Box::new(WallPin { stiffness: 1e-3 }));
    world.check_time_step().unwrap();
    let soft = world.stability_limits().springs;
    assert!(soft < before && soft > 0.99 * before, "{soft} vs {before}");
    world.add_wall_term(Box::new(WallPin { stiffness: 1e4 }));
    match world.check_time_step() {
        Err(e @ CouplingError::UnstableTimeStep { binding: "spring", term: Some(_), .. }) => {
            let CouplingError::UnstableTimeStep { term, limit, .. } = &e else { unreachable!() };
            assert_eq!(term.as_deref(), Some("wall-pin"));
            assert!(*limit < world.params.time_step);
            assert!(e.to_string().contains("wall-pin"), "{e}");
        }
        other => panic!("a stiff wall term passed: {other:?}"),
    }
}

/// A two-body term counts on the liquid too: k = 1e4 N/m (refused for any particle lighter
/// than 10 g, as above) is refused by name; 1e-4 N/m passes.
#[test]
fn a_stiff_coupled_term_is_refused_by_name_and_a_soft_one_passes() {
    let mut world = channel(&coarse()).unwrap();
    world.add_coupled_term(Box::new(LiquidPin { stiffness: 1e-4 }));
    world.check_time_step().unwrap();
    world.add_coupled_term(Box::new(LiquidPin { stiffness: 1e4 }));
    match world.check_time_step() {
        Err(CouplingError::UnstableTimeStep { term, .. }) => assert_eq!(term.as_deref(), Some("liquid-pin")),
        other => panic!("a stiff coupled term passed: {other:?}"),
    }
}

/// The channel's transverse anchor joins the wall's bound: 2/√(ω_s² + Σk/m_min) with
/// Σk = contact + repulsion + k_t, the same operations as the world's, so equal to the bit.
#[test]
fn the_transverse_anchor_joins_the_walls_limit() {
    let mut p = coarse();
    p.world.transverse_anchor = Some(TransverseAnchorParameters { stiffness: Some(0.5) });
    let world = channel(&p).unwrap();
    let w = world.springs.max_angular_frequency(&world.membrane);
    let m_min = world.membrane.masses.iter().cloned().fold(f64::INFINITY, f64::min);
    let k = world.params.contact.max_stiffness() + world.params.membrane_repulsion.unwrap().max_stiffness() + 0.5;
    assert_eq!(world.stability_limits().springs, 2.0 / (w * w + k / m_min).sqrt());
    let names: Vec<String> = world.term_stiffnesses().into_iter().map(|t| t.name).collect();
    assert!(names.iter().any(|n| n == "transverse-anchor"), "{names:?}");
}
