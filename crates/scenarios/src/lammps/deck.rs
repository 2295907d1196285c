//! The deck: `data.<name>` (the particles and bonds) and `in.<name>` (the model term by term).

use super::{check_scenario, check_world, io, AtomIds, Body, Deck, DeckSpec, DumpSchedule, LammpsError, TubeWorld};
use crate::output::write_atomic;
use crate::scenario::Scenario;
use peristalsis_lsm::{BondKind, RadialAxis};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::AnyViscosity;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// Shortest round-trip text of a float (exact when LAMMPS reads it back).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Writes `data.<name>` and `in.<name>` for the world's current state into `dir`.
pub fn export_world(world: &TubeWorld, spec: &DeckSpec, dir: &Path) -> Result<Deck, LammpsError> {
    check_world(world)?;
    std::fs::create_dir_all(dir).map_err(io("creating", dir))?;
    let ids = AtomIds { liquid: world.fluid.len(), membrane: world.membrane.len() };
    let name = &spec.name;
    let deck = Deck {
        dir: dir.to_path_buf(),
        data: dir.join(format!("data.{name}")),
        input: dir.join(format!("in.{name}")),
        dump: dir.join(format!("dump.{name}.lammpstrj")),
        observables: dir.join(format!("observables.{name}.txt")),
        log: dir.join(format!("log.{name}")),
        ids,
    };
    write_atomic(&deck.data, data_file(world, ids).as_bytes())?;
    write_atomic(&deck.input, input_file(world, spec).as_bytes())?;
    Ok(deck)
}

/// Bond types: one per distinct (stiffness, rest length), bitwise.
fn bond_types(world: &TubeWorld) -> (Vec<(f64, f64)>, Vec<usize>) {
    let mut types: Vec<(f64, f64)> = Vec::new();
    let mut index: HashMap<(u64, u64), usize> = HashMap::new();
    let of_bond = world
        .membrane
        .bonds
        .iter()
        .map(|b| {
            let k = if b.kind == BondKind::Shear { world.springs.shear_law.stiffness } else { world.springs.law.stiffness };
            *index.entry((k.to_bits(), b.rest_length.to_bits())).or_insert_with(|| {
                types.push((k, b.rest_length));
                types.len()
            })
        })
        .collect();
    (types, of_bond)
}

fn data_file(world: &TubeWorld, ids: AtomIds) -> String {
    let (fluid, m) = (&world.fluid, &world.membrane);
    let domain = world.sph.domain;
    let (types, of_bond) = bond_types(world);
    let rho0 = world.sph.eos.rest_density;
    let mut s = String::new();
    let _ = writeln!(s, "LAMMPS data file written by peristalsis export-lammps (atom_style hybrid bond sph; SI units)\n");
    let _ = writeln!(s, "{} atoms\n{} bonds\n3 atom types\n{} bond types\n", ids.liquid + ids.membrane, m.bonds.len(), types.len());
    for (a, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{} {} {axis}lo {axis}hi", num(domain.lower[a]), num(domain.upper[a]));
    }
    let _ = writeln!(s, "\nMasses\n\n1 {}\n2 {}\n3 {}", num(fluid.masses[0]), num(fluid.masses[0]), num(m.masses[0]));
    // LAMMPS harmonic: E = K(r − r₀)², so F = 2K(r − r₀) and K = k/2.
    let _ = writeln!(s, "\nBond Coeffs # harmonic\n");
    for (t, (k, r0)) in types.iter().enumerate() {
        let _ = writeln!(s, "{} {} {}", t + 1, num(0.5 * k), num(*r0));
    }
    // Columns: id type x y z molecule rho esph cv ix iy iz.
    let _ = writeln!(s, "\nAtoms # hybrid\n");
    // Construction index = array index today; a solver that reorders particles keeps the
    // construction index per particle, and this is where it would be read.
    for i in 0..fluid.len() {
        let x = fluid.positions[i];
        let img = fluid.images[i];
        let t = if world.is_luminal(i) { 1 } else { 2 };
        let _ = writeln!(
            s,
            "{} {t} {} {} {} 0 {} 0 1 {} {} {}",
            ids.id(Body::Liquid, i),
            num(x[0]),
            num(x[1]),
            num(x[2]),
            num(fluid.densities[i]),
            img[0],
            img[1],
            img[2]
        );
    }
    let ppr = m.layout.particles_per_ring;
    for p in 0..m.len() {
        let x = m.positions[p];
        let img = m.images[p];
        let _ = writeln!(
            s,
            "{} 3 {} {} {} {} {} 0 1 {} {} {}",
            ids.id(Body::Membrane, p),
            num(x[0]),
            num(x[1]),
            num(x[2]),
            p / ppr + 1,
            num(rho0),
            img[0],
            img[1],
            img[2]
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for i in 0..fluid.len() {
        let v = fluid.velocities[i];
        let _ = writeln!(s, "{} {} {} {}", ids.id(Body::Liquid, i), num(v[0]), num(v[1]), num(v[2]));
    }
    for p in 0..m.len() {
        let v = m.velocities[p];
        let _ = writeln!(s, "{} {} {} {}", ids.id(Body::Membrane, p), num(v[0]), num(v[1]), num(v[2]));
    }
    let _ = writeln!(s, "\nBonds\n");
    for (b, bond) in m.bonds.iter().enumerate() {
        let _ = writeln!(s, "{} {} {} {}", b + 1, of_bond[b], ids.id(Body::Membrane, bond.i), ids.id(Body::Membrane, bond.j));
    }
    s
}

fn input_file(world: &TubeWorld, spec: &DeckSpec) -> String {
    let mut s = String::new();
    write_interactions(&mut s, world, &spec.name);
    let wave = DeckWave::of(world);
    write_actuator(&mut s, world, &wave);
    write_observables(&mut s, world, spec, &wave);
    let _ = writeln!(s, "\nthermo_style custom step time atoms ke pe\nthermo {}\nrun {}", (spec.steps / 10).max(1), spec.steps);
    s
}

/// The wave as the deck's variables see it.
struct DeckWave {
    /// x_c moves by v·dt per step (0 with the actuator off).
    v: f64,
    /// The inward force per particle, N (0 with the actuator off).
    force: f64,
    /// The tube axis (y, z).
    axis: (f64, f64),
}

impl DeckWave {
    fn of(world: &TubeWorld) -> Self {
        let act = world.actuator;
        let RadialAxis::AlongX { point } = world.membrane.axis else { unreachable!("refused by check_world") };
        Self {
            v: if act.enabled { act.wave_speed } else { 0.0 },
            force: if act.enabled { act.force } else { 0.0 },
            axis: (point[1], point[2]),
        }
    }
}

/// Units, box, data file, groups, the SPH liquid, the contact, the integrators.
fn write_interactions(s: &mut String, world: &TubeWorld, name: &str) {
    let h = world.sph.kernel.support_radius();
    let eos = world.sph.eos;
    // Any other viscosity is refused by check_world.
    let alpha = if let AnyViscosity::Monaghan(v) = world.sph.viscosity { v.alpha } else { f64::NAN };
    let contact = world.params.contact;
    let dt = world.params.time_step;
    let domain = world.sph.domain;
    let boundary = |a: usize| if domain.periodic[a] { "p" } else { "s" };
    let skin = world.sph.cutoff() - h;
    let _ = writeln!(
        s,
        "# {name}: written by `peristalsis export-lammps` (see docs/lammps.md).\n\
         # The paper's model (Alexiadis et al. 2021) term by term as our lammps-compatible mode\n\
         # computes it; run with `lmp -in in.{name}` in this directory.\n"
    );
    let _ = writeln!(
        s,
        "units si\ndimension 3\nboundary {} {} {}\natom_style hybrid bond sph\natom_modify map array",
        boundary(0),
        boundary(1),
        boundary(2)
    );
    let _ = writeln!(
        s,
        "# Hookean springs F = k(r - r0): LAMMPS K = k/2 (Bond Coeffs in the data file)\nbond_style harmonic\nspecial_bonds lj 0 0 0"
    );
    let _ = writeln!(s, "read_data data.{name}\n");
    let _ = writeln!(s, "# types: 1 luminal liquid, 2 other liquid, 3 membrane (molecule ID = ring + 1)");
    let _ = writeln!(s, "group liquid type 1 2\ngroup luminal type 1\ngroup membrane type 3\n");
    let _ = writeln!(s, "# SPH liquid: Lucy kernel of support h, Tait EOS B = c0^2 rho0 / 7, Monaghan alpha");
    let _ = writeln!(s, "pair_style hybrid sph/taitwater soft {}", num(contact.cutoff));
    let _ = writeln!(s, "pair_coeff 1*2 1*2 sph/taitwater {} {} {} {}", num(eos.rest_density), num(eos.sound_speed), num(alpha), num(h));
    let _ = writeln!(s, "# liquid-wall contact U = A[1 + cos(pi r / rc)]");
    let _ = writeln!(s, "pair_coeff 1*2 3 soft {} {}", num(contact.strength), num(contact.cutoff));
    let _ = writeln!(s, "# no membrane-membrane pair force (the paper's model)\npair_coeff 3 3 none");
    let _ = writeln!(s, "neighbor {} bin\nneigh_modify every 1 delay 0 check yes\ntimestep {}\n", num(skin), num(dt));
    let _ = writeln!(s, "fix integrate_liquid liquid sph\nfix integrate_membrane membrane nve\n");
}

/// The ring actuator as `fix addforce` on the propulsive rings, and the set-up run.
fn write_actuator(s: &mut String, world: &TubeWorld, wave: &DeckWave) {
    let (layout, act, dt) = (world.membrane.layout, world.actuator, world.params.time_step);
    let (rings, section) = (layout.rings, act.section_rings);
    let (force, v, (yc, zc)) = (wave.force, wave.v, wave.axis);
    // Our wave moves x_c += v·dt after every step (while the actuator is on), and the
    // propulsive rings of step k use x_c after k − 1 moves; the observables after step k use
    // x_c after k moves (write_observables).
    let _ = writeln!(
        s,
        "# The ring actuator: f = {} N toward the axis (y, z) = ({}, {}) on {section} rings from the wave's ring.",
        num(force),
        num(yc),
        num(zc)
    );
    let _ = writeln!(s, "variable mring atom mol-1\nvariable rad atom sqrt((y-({}))^2+(z-({}))^2)", num(yc), num(zc));
    let _ = writeln!(s, "variable xc_force equal {}+{}*{}*((step-1)*(step>0))", num(act.position), num(v), num(dt));
    let _ = writeln!(s, "variable ring_force equal floor((v_xc_force-({}))/{})", num(layout.axial_origin), num(layout.axial_pitch));
    let _ = writeln!(s, "variable propulsive atom \"(((v_mring-v_ring_force)%{rings})+{rings})%{rings}<{section}\"");
    let _ = writeln!(s, "variable fy atom -v_propulsive*{}*(y-({}))/v_rad", num(force), num(yc));
    let _ = writeln!(s, "variable fz atom -v_propulsive*{}*(z-({}))/v_rad", num(force), num(zc));
    let _ = writeln!(s, "fix actuator membrane addforce 0.0 v_fy v_fz\n");
    let _ = writeln!(
        s,
        "# A first setup: read_data leaves vest = 0, and fix sph's setup copies v into vest for local\n\
         # atoms only, so the first force evaluation sees vest = 0 on periodic ghosts (a wrong\n\
         # density rate and viscous force within h of every periodic face). This setup fills\n\
         # vest; the run's own setup then communicates it to the ghosts. Nothing is integrated.\n\
         run 0 post no\n"
    );
}

/// The observables after each step (the receiving segment is ahead of the wave, behind for
/// v < 0) and the state dumps.
fn write_observables(s: &mut String, world: &TubeWorld, spec: &DeckSpec, wave: &DeckWave) {
    let name = &spec.name;
    let (m, act, dt) = (&world.membrane, world.actuator, world.params.time_step);
    let layout = m.layout;
    let (rings, section, v) = (layout.rings, act.section_rings, wave.v);
    let receiving_offset = if act.wave_speed >= 0.0 { section as i64 } else { -(section as i64) };
    let dump_every = match &spec.dump {
        DumpSchedule::Every(n) => (*n).max(1),
        DumpSchedule::At(_) => 1,
    };
    let _ = writeln!(s, "# Observables after each step: receiving-segment strain, luminal v_COM (equal masses), mean and max density");
    let _ = writeln!(s, "variable xc_obs equal {}+{}*{}*step", num(act.position), num(v), num(dt));
    let _ = writeln!(s, "variable ring_obs equal floor((v_xc_obs-({}))/{})", num(layout.axial_origin), num(layout.axial_pitch));
    let _ = writeln!(s, "variable receiving atom \"(((v_mring-v_ring_obs-({receiving_offset}))%{rings})+{rings})%{rings}<{section}\"");
    let r0 = m.reference_radius;
    let _ = writeln!(s, "variable strain_atom atom v_receiving*(v_rad-{})/{}", num(r0), num(r0));
    let _ = writeln!(s, "compute strain_sum membrane reduce sum v_strain_atom");
    let _ = writeln!(s, "variable strain equal c_strain_sum/{}", section * layout.particles_per_ring);
    let _ = writeln!(s, "compute v_com luminal reduce ave vx");
    let _ = writeln!(s, "compute rho_atom all property/atom rho");
    let _ = writeln!(s, "compute rho_mean liquid reduce ave c_rho_atom\ncompute rho_max liquid reduce max c_rho_atom");
    let every = spec.observables_every.max(1);
    let _ = writeln!(
        s,
        "fix observables all ave/time {every} 1 {every} v_strain c_v_com c_rho_mean c_rho_max file observables.{name}.txt format \" %.17g\"\n"
    );
    let _ = writeln!(s, "dump state all custom {dump_every} dump.{name}.lammpstrj id type mol x y z vx vy vz c_rho_atom");
    let _ = writeln!(s, "dump_modify state format float %.17g sort id first yes");
    if let DumpSchedule::At(steps) = &spec.dump {
        // The next dump step after the current one, from the list.
        let mut list: Vec<u64> = steps.iter().copied().filter(|&k| k > 0).collect();
        list.sort_unstable();
        list.dedup();
        let mut expr = String::new();
        let mut previous = 0;
        for &k in &list {
            let _ = write!(expr, "(step>={previous}&&step<{k})*{k}+");
            previous = k;
        }
        let _ = write!(expr, "(step>={previous})*{}", spec.steps + previous + 1);
        let _ = writeln!(s, "variable next_dump equal \"{expr}\"\ndump_modify state every v_next_dump");
    }
}

/// Builds `scenario`'s tube world and starts it as a run does
/// ([`crate::control::start_episode`]: settled with the wave at rest, then the wave at
/// x_c = 0 with its initial speed).
pub fn settled_world(scenario: &Scenario) -> Result<TubeWorld, LammpsError> {
    let mut world = scenario.build_tube()?;
    crate::control::start_episode(&mut world, scenario.settle, scenario.wave.initial_speed())?;
    Ok(world)
}

/// `export-lammps`: the settled world of a scenario as a deck that runs its `duration`,
/// dumping every `dump_every` steps. Returns the deck and the number of steps.
pub fn export_scenario(scenario: &Scenario, dir: &Path, dump_every: u64) -> Result<(Deck, u64), LammpsError> {
    check_scenario(scenario)?;
    let world = settled_world(scenario)?;
    let steps = (scenario.duration / world.params.time_step).round() as u64;
    let spec =
        DeckSpec { name: scenario.name.clone(), steps, dump: DumpSchedule::Every(dump_every), observables_every: scenario.outputs.every };
    Ok((export_world(&world, &spec, dir)?, steps))
}
