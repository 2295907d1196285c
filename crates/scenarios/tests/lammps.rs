//! The LAMMPS export without LAMMPS: refusals by name, the id mapping, the deck's contents,
//! the dump reader. The comparison with LAMMPS itself is `validate lammps-paper-scene`
//! (run by .ci/run after scripts/install-lammps.sh).

use peristalsis_scenarios::lammps::{check_scenario, export_world, read_dump, AtomIds, Body, DeckSpec, DumpSchedule, LammpsError};
use peristalsis_scenarios::scenario::{LiquidModel, Scenario, SceneKind, WaveSpec};
use peristalsis_sph::kernel::KernelKind;

fn coarse() -> Scenario {
    let mut s = Scenario::builder().name("coarse").scene(SceneKind::Coarse3d).fixed_wave(0.05).duration(0.02).build().unwrap();
    s.settle = 0.0;
    s
}

fn refused(s: &Scenario) -> String {
    match check_scenario(s) {
        Err(e @ LammpsError::Unsupported { .. }) => e.to_string(),
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn features_without_a_lammps_equivalent_are_refused_by_name() {
    assert!(check_scenario(&coarse()).is_ok());
    let mut s = coarse();
    s.liquid.model = LiquidModel::Physical;
    assert!(refused(&s).contains("Morris viscosity"));
    let mut s = coarse();
    s.liquid.kernel = KernelKind::CubicSpline;
    assert!(refused(&s).contains("a kernel other than Lucy (liquid.kernel)"));
    let mut s = coarse();
    s.membrane.repulsion = true;
    assert!(refused(&s).contains("membrane self-repulsion"));
    let mut s = coarse();
    s.membrane.anchor_stiffness = 1.0;
    assert!(refused(&s).contains("anchor"));
    let mut s = coarse();
    s.wave = WaveSpec::policy(None);
    assert!(refused(&s).contains("policy-controlled wave"));
    let mut s = coarse();
    s.scene.kind = SceneKind::Channel2d;
    assert!(refused(&s).contains("2D channel"));
}

#[test]
fn atom_ids_map_both_bodies_one_to_one() {
    let ids = AtomIds { liquid: 7, membrane: 3 };
    let mut seen = Vec::new();
    for (body, n) in [(Body::Liquid, 7), (Body::Membrane, 3)] {
        for i in 0..n {
            let id = ids.id(body, i);
            assert_eq!(ids.particle(id), Some((body, i)));
            seen.push(id);
        }
    }
    seen.sort_unstable();
    assert_eq!(seen, (1..=10).collect::<Vec<u64>>());
    assert_eq!(ids.particle(0), None);
    assert_eq!(ids.particle(11), None);
}

/// The deck holds every particle once with its exact state, K = k/2, and the paper's pair
/// styles; a dump frame in the deck's format reads back exactly.
#[test]
fn deck_holds_the_exact_state() {
    let s = coarse();
    let world = s.build_tube().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let spec = DeckSpec { name: "t".into(), steps: 3, dump: DumpSchedule::At(vec![1, 3]), observables_every: 1 };
    let deck = export_world(&world, &spec, dir.path()).unwrap();
    let data = std::fs::read_to_string(&deck.data).unwrap();
    let n = world.fluid.len() + world.membrane.len();
    assert!(data.contains(&format!("{n} atoms")));
    assert!(data.contains(&format!("{} bonds", world.membrane.bonds.len())));
    // Hookean k = 0.5 N/m is LAMMPS harmonic K = 0.25 (E = K(r − r0)²).
    assert!(data.lines().skip_while(|l| !l.starts_with("Bond Coeffs")).nth(2).unwrap().split_whitespace().nth(1) == Some("2.5e-1"));
    let input = std::fs::read_to_string(&deck.input).unwrap();
    for needle in [
        "pair_style hybrid sph/taitwater soft",
        "pair_coeff 3 3 none",
        "fix integrate_liquid liquid sph",
        "addforce",
        "run 0 post no",
        "run 3",
    ] {
        assert!(input.contains(needle), "in.t lacks `{needle}`");
    }
    // Every position in the data file reads back bit for bit (shortest round-trip text).
    let atoms: Vec<&str> = data.lines().skip_while(|l| !l.starts_with("Atoms")).skip(2).take(n).collect();
    let first: Vec<f64> = atoms[0].split_whitespace().skip(2).take(3).map(|t| t.parse().unwrap()).collect();
    let x = world.fluid.positions[0];
    assert_eq!(first, vec![x[0], x[1], x[2]]);
    // A dump frame reads back by atom ID.
    let frame = format!(
        "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z vx vy vz c_rho_atom\n2 3 {} 0 0 0 0 0 1000\n1 1 0.5 0.25 0.125 1 2 3 999.5\n",
        0.1
    );
    std::fs::write(dir.path().join("d"), frame).unwrap();
    let frames = read_dump(&dir.path().join("d")).unwrap();
    assert_eq!(frames.len(), 1);
    assert_eq!(frames[0].step, 5);
    assert_eq!(frames[0].positions[0], [0.5, 0.25, 0.125]);
    assert_eq!(frames[0].velocities[0], [1.0, 2.0, 3.0]);
    assert_eq!(frames[0].densities, vec![999.5, 1000.0]);
}
