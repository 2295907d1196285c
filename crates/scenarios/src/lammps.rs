//! The paper's model as a LAMMPS deck, and the cross-check of our solver against LAMMPS.
//!
//! LAMMPS is the reference implementation of `lammps-compatible` mode (the paper ran its
//! model in it). [`export_world`] writes a 3D tube world as `data.<name>` (`atom_style hybrid
//! bond sph`) and `in.<name>`, term by term the model our world integrates:
//!
//! | our term | LAMMPS |
//! |---|---|
//! | Lucy kernel, Tait EOS B = c₀²ρ₀/7, Monaghan Π on approaching pairs, continuity density | `pair_style sph/taitwater` (`src/SPH/pair_sph_taitwater.cpp`) |
//! | `fix sph` velocity Verlet of the liquid (extrapolated velocity, half-step density) | `fix sph` (`src/SPH/fix_sph.cpp`) |
//! | velocity Verlet of the wall | `fix nve` |
//! | cosine contact U = A[1 + cos(πr/r_c)] between liquid and wall | `pair_style soft` (`src/pair_soft.cpp`) |
//! | Hookean springs F = k(r − r₀) | `bond_style harmonic` with K = k/2 (E = K(r − r₀)², `src/MOLECULE/bond_harmonic.cpp`) |
//! | the ring actuator, f toward the axis on the propulsive rings | `fix addforce` with atom-style variables (`src/fix_addforce.cpp`) |
//!
//! Atom types: 1 = luminal liquid (the Lagrangian set whose centre of mass is v_COM), 2 =
//! the other liquid (the bath), 3 = membrane; a membrane atom's molecule ID is its ring + 1,
//! which is how the actuator variables find the propulsive rings (our rings are Lagrangian:
//! ring r is particles r·ppr … (r + 1)·ppr − 1). Atom IDs come from construction indices
//! through [`AtomIds`], the one mapping between our particles and LAMMPS atoms.
//!
//! What has no LAMMPS equivalent in this deck is refused by name ([`LammpsError::Unsupported`]):
//! Morris viscosity (`physical` mode), membrane–membrane repulsion, the axial anchor,
//! bending springs, a ramp or policy-controlled wave, summation density, body forces,
//! boundary particles, 2D scenes.
//!
//! [`cross_check`] exports a settled world, runs LAMMPS on it and our solver on the same
//! state, and compares per-particle state at chosen steps and the observables every step.

use crate::output::{write_atomic, OutputError};
use crate::scenario::{LiquidModel, Scenario, ScenarioError, SceneKind, WaveSpec};
use peristalsis_coupling::{StepError, World};
use peristalsis_lsm::{BondKind, RadialAxis};
use peristalsis_sph::kernel::{AnyKernel, Kernel};
use peristalsis_sph::viscosity::AnyViscosity;
use peristalsis_sph::{DensityMethod, ParticleKind};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The 3D tube world the export reads.
pub type TubeWorld = World<3, AnyKernel, AnyViscosity>;

/// Environment variable naming the LAMMPS executable.
pub const LAMMPS_ENV: &str = "PERISTALSIS_LAMMPS";

/// Why an export or a cross-check failed.
#[derive(Debug, thiserror::Error)]
pub enum LammpsError {
    /// The scenario or world uses something the deck cannot express.
    #[error("{feature} has no LAMMPS equivalent in this export: {reason}")]
    Unsupported {
        /// What is refused (e.g. "Morris viscosity (liquid.model = physical)").
        feature: &'static str,
        /// Why, and what to change.
        reason: String,
    },
    /// The scenario is invalid or could not be built.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Settling or stepping our world failed.
    #[error(transparent)]
    Step(#[from] StepError),
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A directory could not be created or a file read.
    #[error("{op} {}: {source}", path.display())]
    Io {
        /// What was being done.
        op: &'static str,
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// No LAMMPS executable was found.
    #[error(
        "LAMMPS not found: set {LAMMPS_ENV} to an `lmp` executable or put `lmp` on PATH; `scripts/install-lammps.sh` installs one from PyPI (lammps 2025.7.22.4.0 + mpich) into target/lammps-venv with the wrapper target/lmp"
    )]
    NotFound,
    /// LAMMPS ran but failed.
    #[error("LAMMPS ({}) failed with {status} in {}; end of its log:\n{tail}", lmp.display(), dir.display())]
    Failed {
        /// The executable.
        lmp: PathBuf,
        /// The deck's directory.
        dir: PathBuf,
        /// Exit status.
        status: String,
        /// The last lines of its log.
        tail: String,
    },
    /// A LAMMPS output file could not be parsed.
    #[error("reading {}: {reason}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
}

fn io<'a>(op: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> LammpsError + 'a {
    move |source| LammpsError::Io { op, path: path.to_path_buf(), source }
}

fn unsupported(feature: &'static str, reason: impl Into<String>) -> LammpsError {
    LammpsError::Unsupported { feature, reason: reason.into() }
}

/// Which body a particle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// The liquid (SPH particles).
    Liquid,
    /// The wall (membrane particles).
    Membrane,
}

/// The one mapping between our particles and LAMMPS atom IDs: liquid particle i (its
/// construction index) is atom i + 1, membrane particle p is atom N_liquid + p + 1.
/// Comparisons go through it, never through array positions, so a solver that reorders
/// particles in memory (keeping their construction indices) still compares like with like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AtomIds {
    /// Liquid particles.
    pub liquid: usize,
    /// Membrane particles.
    pub membrane: usize,
}

impl AtomIds {
    /// The atom ID of a particle given by its construction index.
    pub fn id(&self, body: Body, construction_index: usize) -> u64 {
        match body {
            Body::Liquid => construction_index as u64 + 1,
            Body::Membrane => (self.liquid + construction_index) as u64 + 1,
        }
    }

    /// The particle (body, construction index) of an atom ID, `None` when out of range.
    pub fn particle(&self, id: u64) -> Option<(Body, usize)> {
        let k = usize::try_from(id).ok()?.checked_sub(1)?;
        if k < self.liquid {
            Some((Body::Liquid, k))
        } else if k < self.liquid + self.membrane {
            Some((Body::Membrane, k - self.liquid))
        } else {
            None
        }
    }
}

/// When the deck writes the particle dump.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DumpSchedule {
    /// Every this many steps (and at step 0).
    Every(u64),
    /// At step 0 and these steps.
    At(Vec<u64>),
}

/// What the deck runs and writes.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckSpec {
    /// Deck name: files `data.<name>`, `in.<name>`, `dump.<name>.lammpstrj`,
    /// `observables.<name>.txt`, `log.<name>`.
    pub name: String,
    /// Steps to run.
    pub steps: u64,
    /// Dump schedule of id, type, mol, x, v, ρ (full precision).
    pub dump: DumpSchedule,
    /// Steps between rows of the observables (ε, v_COM, mean and max ρ); ≥ 1.
    pub observables_every: u64,
}

/// The files of an exported deck.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The directory holding the deck.
    pub dir: PathBuf,
    /// `data.<name>`.
    pub data: PathBuf,
    /// `in.<name>`.
    pub input: PathBuf,
    /// The dump file the input writes.
    pub dump: PathBuf,
    /// The observables file the input writes.
    pub observables: PathBuf,
    /// The log file LAMMPS is told to write.
    pub log: PathBuf,
    /// The ID mapping used.
    pub ids: AtomIds,
}

/// Refuses, by name, scenario settings LAMMPS has no equivalent for in this deck.
pub fn check_scenario(scenario: &Scenario) -> Result<(), LammpsError> {
    if scenario.scene.kind == SceneKind::Channel2d {
        return Err(unsupported(
            "the 2D channel (scene.kind = channel-2d)",
            "the deck is for the 3D tube scenes (paper-3d, lumen-3d, coarse-3d)",
        ));
    }
    if scenario.liquid.model == LiquidModel::Physical {
        return Err(unsupported(
            "Morris viscosity (liquid.model = physical)",
            "LAMMPS sph/taitwater has Monaghan's artificial viscosity only; use liquid.model = lammps-compatible",
        ));
    }
    if scenario.membrane.repulsion {
        return Err(unsupported(
            "membrane self-repulsion (membrane.repulsion = true)",
            "the paper's model has none; set membrane.repulsion = false",
        ));
    }
    if scenario.membrane.anchor_stiffness > 0.0 {
        return Err(unsupported("the axial anchor (membrane.anchor_stiffness > 0)", "the paper's wall is not anchored; set it to 0"));
    }
    match scenario.wave {
        WaveSpec::Fixed { .. } => Ok(()),
        WaveSpec::Ramp { .. } => {
            Err(unsupported("a ramp wave (wave.control = ramp)", "the deck drives a fixed wave speed; use wave.control = fixed"))
        }
        _ => Err(unsupported(
            "a policy-controlled wave (wave.control = policy)",
            "the network steers the wave from our solver only; use wave.control = fixed",
        )),
    }
}

/// Refuses, by name, world features LAMMPS has no equivalent for in this deck.
fn check_world(world: &TubeWorld) -> Result<(), LammpsError> {
    if !matches!(world.sph.kernel, AnyKernel::Lucy(_)) {
        return Err(unsupported("a kernel other than Lucy", "LAMMPS sph/taitwater uses the Lucy kernel"));
    }
    if !matches!(world.sph.viscosity, AnyViscosity::Monaghan(_)) {
        return Err(unsupported("Morris viscosity", "LAMMPS sph/taitwater has Monaghan's artificial viscosity only"));
    }
    if world.sph.density_method != DensityMethod::Continuity {
        return Err(unsupported("summation density", "sph/taitwater integrates the continuity equation"));
    }
    let eos = world.sph.eos;
    if eos.gamma != 7.0 || eos.clamp_negative {
        return Err(unsupported("a Tait EOS other than γ = 7 without clamping", "sph/taitwater's EOS is B[(ρ/ρ₀)⁷ − 1]"));
    }
    if world.sph.body_acceleration.norm() != 0.0 {
        return Err(unsupported("a body acceleration", "the deck has no gravity"));
    }
    if world.fluid.kinds.iter().any(|&k| k != ParticleKind::Fluid) {
        return Err(unsupported("SPH boundary particles", "the coupled model's wall is the membrane"));
    }
    if world.params.membrane_repulsion.is_some() {
        return Err(unsupported("membrane self-repulsion", "the paper's model has none"));
    }
    if world.params.anchor_stiffness > 0.0 {
        return Err(unsupported("the axial anchor", "the paper's wall is not anchored"));
    }
    if !world.membrane.angles.is_empty() && world.springs.bending_stiffness > 0.0 {
        return Err(unsupported("bending springs", "the paper's wall has none"));
    }
    if !matches!(world.membrane.axis, RadialAxis::AlongX { .. }) {
        return Err(unsupported("a membrane without an axis along x", "the actuator variables push toward the x axis"));
    }
    if !world.sph.domain.periodic[0] {
        return Err(unsupported("a tube that is not periodic along its axis", "the deck's box is periodic in x"));
    }
    let same = |v: &[f64]| v.iter().all(|&m| m.to_bits() == v[0].to_bits());
    if world.fluid.is_empty() || !same(&world.fluid.masses) || !same(&world.membrane.masses) {
        return Err(unsupported("particles of unequal mass within a body", "atom_style sph has one mass per atom type"));
    }
    Ok(())
}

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
    let name = &spec.name;
    let m = &world.membrane;
    let layout = m.layout;
    let act = world.actuator;
    let h = world.sph.kernel.support_radius();
    let eos = world.sph.eos;
    let alpha = match world.sph.viscosity {
        AnyViscosity::Monaghan(v) => v.alpha,
        AnyViscosity::Morris1997(_) => f64::NAN, // refused by check_world
    };
    let contact = world.params.contact;
    let dt = world.params.time_step;
    let RadialAxis::AlongX { point } = m.axis else { unreachable!("refused by check_world") };
    let (yc, zc) = (point[1], point[2]);
    let domain = world.sph.domain;
    let boundary = |a: usize| if domain.periodic[a] { "p" } else { "s" };
    let skin = world.sph.cutoff() - h;
    let rings = layout.rings;
    let section = act.section_rings;
    // Our wave moves x_c += v·dt after every step (while the actuator is on), and the
    // propulsive rings of step k use x_c after k − 1 moves; the observables after step k use
    // x_c after k moves. The receiving segment is ahead of the wave (behind for v < 0).
    let v = if act.enabled { act.wave_speed } else { 0.0 };
    let receiving_offset = if act.wave_speed >= 0.0 { section as i64 } else { -(section as i64) };
    let force = if act.enabled { act.force } else { 0.0 };
    let dump_every = match &spec.dump {
        DumpSchedule::Every(n) => (*n).max(1),
        DumpSchedule::At(_) => 1,
    };
    let mut s = String::new();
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
    let _ = writeln!(s, "\nthermo_style custom step time atoms ke pe\nthermo {}\nrun {}", (spec.steps / 10).max(1), spec.steps);
    s
}

/// The LAMMPS executable: `PERISTALSIS_LAMMPS`, else `lmp` on PATH.
pub fn find_lammps() -> Result<PathBuf, LammpsError> {
    if let Some(p) = std::env::var_os(LAMMPS_ENV).filter(|p| !p.is_empty()) {
        let p = PathBuf::from(p);
        return if p.is_file() { Ok(p) } else { Err(LammpsError::NotFound) };
    }
    std::env::var_os("PATH")
        .and_then(|paths| std::env::split_paths(&paths).map(|d| d.join("lmp")).find(|p| p.is_file()))
        .ok_or(LammpsError::NotFound)
}

/// Runs LAMMPS on a deck (serially, in the deck's directory).
pub fn run_lammps(lmp: &Path, deck: &Deck) -> Result<(), LammpsError> {
    let input = deck.input.file_name().map(PathBuf::from).unwrap_or_default();
    let log = deck.log.file_name().map(PathBuf::from).unwrap_or_default();
    let out = Command::new(lmp)
        .arg("-in")
        .arg(&input)
        .arg("-log")
        .arg(&log)
        .arg("-screen")
        .arg("none")
        .env("OMP_NUM_THREADS", "1")
        .current_dir(&deck.dir)
        .output()
        .map_err(io("running", lmp))?;
    if !out.status.success() {
        let log_text = std::fs::read_to_string(&deck.log).unwrap_or_default();
        let text = format!("{log_text}{}", String::from_utf8_lossy(&out.stderr));
        let lines: Vec<&str> = text.lines().collect();
        let tail = lines[lines.len().saturating_sub(15)..].join("\n");
        return Err(LammpsError::Failed { lmp: lmp.to_path_buf(), dir: deck.dir.clone(), status: out.status.to_string(), tail });
    }
    Ok(())
}

/// One dumped frame: per atom ID (1-based index − 1) position, velocity and density.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Step.
    pub step: u64,
    /// Position per atom (index = ID − 1), m.
    pub positions: Vec<[f64; 3]>,
    /// Velocity per atom, m/s.
    pub velocities: Vec<[f64; 3]>,
    /// Density per atom, kg/m³.
    pub densities: Vec<f64>,
}

/// Reads every frame of a `dump custom` file with columns id x y z vx vy vz c_rho_atom.
pub fn read_dump(path: &Path) -> Result<Vec<Frame>, LammpsError> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    let bad = |reason: String| LammpsError::Parse { path: path.to_path_buf(), reason };
    let mut frames = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if !line.starts_with("ITEM: TIMESTEP") {
            continue;
        }
        let step: u64 = lines.next().and_then(|l| l.trim().parse().ok()).ok_or_else(|| bad("a TIMESTEP without a step".into()))?;
        lines.next();
        let n: usize = lines.next().and_then(|l| l.trim().parse().ok()).ok_or_else(|| bad(format!("step {step}: no atom count")))?;
        let header = lines.by_ref().find(|l| l.starts_with("ITEM: ATOMS")).ok_or_else(|| bad(format!("step {step}: no ATOMS")))?;
        let columns: Vec<&str> = header.split_whitespace().skip(2).collect();
        let col = |name: &str| columns.iter().position(|c| *c == name).ok_or_else(|| bad(format!("no column {name}")));
        let idx = [col("id")?, col("x")?, col("y")?, col("z")?, col("vx")?, col("vy")?, col("vz")?, col("c_rho_atom")?];
        let mut frame = Frame { step, positions: vec![[f64::NAN; 3]; n], velocities: vec![[f64::NAN; 3]; n], densities: vec![f64::NAN; n] };
        for _ in 0..n {
            let row = lines.next().ok_or_else(|| bad(format!("step {step}: fewer than {n} atoms")))?;
            let f: Vec<&str> = row.split_whitespace().collect();
            let get = |c: usize| f.get(c).and_then(|t| t.parse::<f64>().ok()).ok_or_else(|| bad(format!("step {step}: bad row `{row}`")));
            let id = get(idx[0])? as usize;
            if id == 0 || id > n {
                return Err(bad(format!("step {step}: atom id {id} outside 1..={n}")));
            }
            frame.positions[id - 1] = [get(idx[1])?, get(idx[2])?, get(idx[3])?];
            frame.velocities[id - 1] = [get(idx[4])?, get(idx[5])?, get(idx[6])?];
            frame.densities[id - 1] = get(idx[7])?;
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// One row of the observables: step, ε, v_COM, mean ρ, max ρ.
pub type ObservableRow = [f64; 5];

/// Names of the compared observables (after the step column).
pub const OBSERVABLES: [&str; 4] = ["strain", "v_com", "density_mean", "density_max"];

/// Reads the `fix ave/time` observables file.
pub fn read_observables(path: &Path) -> Result<Vec<ObservableRow>, LammpsError> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty()) {
        let v: Vec<f64> = line.split_whitespace().filter_map(|t| t.parse().ok()).collect();
        if v.len() != 5 {
            return Err(LammpsError::Parse { path: path.to_path_buf(), reason: format!("expected 5 columns: `{line}`") });
        }
        rows.push([v[0], v[1], v[2], v[3], v[4]]);
    }
    Ok(rows)
}

/// Our observables in the deck's columns, from a step's statistics and the state.
fn our_observables(stats: &peristalsis_coupling::StepStats, world: &TubeWorld) -> ObservableRow {
    let rho = &world.fluid.densities;
    let mean = rho.iter().sum::<f64>() / rho.len() as f64;
    let max = rho.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    [stats.step as f64, stats.strain, stats.luminal_velocity, mean, max]
}

/// Per-particle differences between our state and a LAMMPS frame at one step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StateDifference {
    /// Step.
    pub step: u64,
    /// Largest |Δx| (minimum image) over all particles, relative to the SPH support h.
    pub position_max: f64,
    /// RMS |Δx| / h.
    pub position_rms: f64,
    /// Largest |Δv| relative to the largest LAMMPS speed of the frame.
    pub velocity_max: f64,
    /// RMS |Δv| relative to the same speed.
    pub velocity_rms: f64,
    /// Largest |Δρ| of the liquid relative to ρ₀.
    pub density_max: f64,
    /// RMS |Δρ| / ρ₀.
    pub density_rms: f64,
}

impl StateDifference {
    /// The largest of the three maxima.
    pub fn worst(&self) -> f64 {
        self.position_max.max(self.velocity_max).max(self.density_max)
    }
}

/// Compares our world's state with a frame, particle by particle through [`AtomIds`].
pub fn compare_state(world: &TubeWorld, ids: AtomIds, frame: &Frame) -> StateDifference {
    let domain = world.sph.domain;
    let h = world.sph.kernel.support_radius();
    let rho0 = world.sph.eos.rest_density;
    let vscale =
        frame.velocities.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let (mut px, mut p2, mut vx, mut v2, mut dx, mut d2) = (0.0f64, 0.0, 0.0f64, 0.0, 0.0f64, 0.0);
    let mut count = 0usize;
    let mut liquid_count = 0usize;
    let bodies = [
        (Body::Liquid, &world.fluid.positions, &world.fluid.velocities),
        (Body::Membrane, &world.membrane.positions, &world.membrane.velocities),
    ];
    for (body, positions, velocities) in bodies {
        for i in 0..positions.len() {
            let k = (ids.id(body, i) - 1) as usize;
            let (xl, vl) = (frame.positions[k], frame.velocities[k]);
            let dpos = domain.minimum_image(positions[i] - peristalsis_core::Vector::<3>::new(xl[0], xl[1], xl[2])).norm() / h;
            let dvel = (velocities[i] - peristalsis_core::Vector::<3>::new(vl[0], vl[1], vl[2])).norm() / vscale;
            // NaN-propagating maxima: a missing atom shows as NaN, never as agreement.
            px = if dpos.is_nan() { f64::NAN } else { px.max(dpos) };
            vx = if dvel.is_nan() { f64::NAN } else { vx.max(dvel) };
            p2 += dpos * dpos;
            v2 += dvel * dvel;
            count += 1;
            if body == Body::Liquid {
                let d = (world.fluid.densities[i] - frame.densities[k]).abs() / rho0;
                dx = if d.is_nan() { f64::NAN } else { dx.max(d) };
                d2 += d * d;
                liquid_count += 1;
            }
        }
    }
    StateDifference {
        step: frame.step,
        position_max: px,
        position_rms: (p2 / count.max(1) as f64).sqrt(),
        velocity_max: vx,
        velocity_rms: (v2 / count.max(1) as f64).sqrt(),
        density_max: dx,
        density_rms: (d2 / liquid_count.max(1) as f64).sqrt(),
    }
}

/// How far one observable's two time series are apart over the run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ObservableDifference {
    /// The observable ([`OBSERVABLES`]).
    pub name: &'static str,
    /// Largest |ours − LAMMPS| over the rows.
    pub max_difference: f64,
    /// max − min of the LAMMPS series.
    pub range: f64,
    /// `max_difference / range` (0 when both are 0).
    pub relative: f64,
    /// First step where the difference exceeds 1e-12 of the range (None: never).
    pub first_divergent_step: Option<u64>,
}

/// The result of one cross-check.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct CrossCheck {
    /// Sound speed c₀ of the liquid, m/s.
    pub sound_speed: f64,
    /// Steps compared.
    pub steps: u64,
    /// Particles.
    pub particles: usize,
    /// State differences at the dumped steps (step 0 checks the export itself).
    pub states: Vec<StateDifference>,
    /// Observables over the run.
    pub observables: Vec<ObservableDifference>,
    /// Wall seconds of LAMMPS and of our solver.
    pub lammps_seconds: f64,
    /// Wall seconds of our run.
    pub ours_seconds: f64,
}

/// Exports `scenario`'s settled world to `dir`, runs LAMMPS on it for `steps` steps, runs our
/// world from the same state, and compares (state at steps 0, 1, 10, every 100 and `steps`;
/// observables every step).
pub fn cross_check(scenario: &Scenario, steps: u64, lmp: &Path, dir: &Path) -> Result<CrossCheck, LammpsError> {
    check_scenario(scenario)?;
    let mut world = settled_world(scenario)?;
    // 1, 10, 100 and N as the issue asks, and every 100 steps between to show how round-off grows.
    let dump_steps: Vec<u64> =
        [1, 10].into_iter().chain((1..).map(|k| 100 * k).take_while(|&k| k < steps)).chain([steps]).filter(|&k| k <= steps).collect();
    let spec = DeckSpec { name: scenario.name.clone(), steps, dump: DumpSchedule::At(dump_steps), observables_every: 1 };
    let deck = export_world(&world, &spec, dir)?;
    let started = Instant::now();
    run_lammps(lmp, &deck)?;
    let lammps_seconds = started.elapsed().as_secs_f64();
    let frames = read_dump(&deck.dump)?;
    let theirs = read_observables(&deck.observables)?;
    let started = Instant::now();
    let initial = world.observe();
    let mut ours = vec![our_observables(&initial, &world)];
    let mut states = Vec::new();
    // Our frames in the dump's format beside LAMMPS's (to look at both in OVITO).
    let mut our_dump = String::new();
    let mut frame_at = |world: &TubeWorld, step: u64, states: &mut Vec<StateDifference>| {
        if let Some(f) = frames.iter().find(|f| f.step == step) {
            states.push(compare_state(world, deck.ids, f));
            write_frame(&mut our_dump, world, deck.ids, step);
        }
    };
    frame_at(&world, 0, &mut states);
    for k in 1..=steps {
        let stats = world.step()?;
        ours.push(our_observables(&stats, &world));
        frame_at(&world, k, &mut states);
    }
    let ours_seconds = started.elapsed().as_secs_f64();
    write_atomic(deck.dir.join(format!("dump.{}.ours.lammpstrj", spec.name)), our_dump.as_bytes())?;
    let mut text = String::from("# our observables: step strain v_com density_mean density_max\n");
    for r in &ours {
        let _ = writeln!(text, "{} {:e} {:e} {:e} {:e}", r[0], r[1], r[2], r[3], r[4]);
    }
    write_atomic(deck.dir.join(format!("observables.{}.ours.txt", spec.name)), text.as_bytes())?;
    let observables = compare_observables(&ours, &theirs);
    Ok(CrossCheck {
        sound_speed: world.sph.eos.sound_speed,
        steps,
        particles: world.particle_count(),
        states,
        observables,
        lammps_seconds,
        ours_seconds,
    })
}

/// Appends our state as a `dump custom` frame (id type x y z vx vy vz c_rho_atom).
fn write_frame(out: &mut String, world: &TubeWorld, ids: AtomIds, step: u64) {
    let d = world.sph.domain;
    let _ = writeln!(out, "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp pp pp", ids.liquid + ids.membrane);
    for a in 0..3 {
        let _ = writeln!(out, "{:e} {:e}", d.lower[a], d.upper[a]);
    }
    let _ = writeln!(out, "ITEM: ATOMS id type x y z vx vy vz c_rho_atom");
    for i in 0..world.fluid.len() {
        let (x, v) = (world.fluid.positions[i], world.fluid.velocities[i]);
        let t = if world.is_luminal(i) { 1 } else { 2 };
        let rho = world.fluid.densities[i];
        let _ = writeln!(out, "{} {t} {:e} {:e} {:e} {:e} {:e} {:e} {rho:e}", ids.id(Body::Liquid, i), x[0], x[1], x[2], v[0], v[1], v[2]);
    }
    let rho0 = world.sph.eos.rest_density;
    for p in 0..world.membrane.len() {
        let (x, v) = (world.membrane.positions[p], world.membrane.velocities[p]);
        let _ = writeln!(out, "{} 3 {:e} {:e} {:e} {:e} {:e} {:e} {rho0:e}", ids.id(Body::Membrane, p), x[0], x[1], x[2], v[0], v[1], v[2]);
    }
}

fn compare_observables(ours: &[ObservableRow], theirs: &[ObservableRow]) -> Vec<ObservableDifference> {
    let by_step: HashMap<u64, &ObservableRow> = theirs.iter().map(|r| (r[0] as u64, r)).collect();
    OBSERVABLES
        .iter()
        .enumerate()
        .map(|(c, &name)| {
            let c = c + 1;
            let (lo, hi) = theirs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r[c]), hi.max(r[c])));
            let range = hi - lo;
            let mut max_difference = if theirs.is_empty() { f64::NAN } else { 0.0f64 };
            let mut first_divergent_step = None;
            for row in ours {
                let step = row[0] as u64;
                let d = match by_step.get(&step) {
                    Some(t) => (row[c] - t[c]).abs(),
                    None => f64::NAN,
                };
                max_difference = if d.is_nan() { f64::NAN } else { max_difference.max(d) };
                // A NaN difference (a missing row) counts as divergent.
                let agrees = d <= 1e-12 * range.max(f64::MIN_POSITIVE);
                if first_divergent_step.is_none() && !agrees {
                    first_divergent_step = Some(step);
                }
            }
            let relative = if max_difference == 0.0 { 0.0 } else { max_difference / range };
            ObservableDifference { name, max_difference, range, relative, first_divergent_step }
        })
        .collect()
}

/// Builds `scenario`'s tube world and settles it as a run does ([`Scenario::build_settled`]:
/// settle with the wave at rest, then the wave back at x_c = 0 with its initial speed).
pub fn settled_world(scenario: &Scenario) -> Result<TubeWorld, LammpsError> {
    let mut world = scenario.build_tube()?;
    world.actuator.wave_speed = 0.0;
    world.settle(scenario.settle)?;
    world.actuator.position = 0.0;
    world.actuator.wave_speed = scenario.wave.initial_speed();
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

/// The viscosity labels of the cross-check (model-spec 2.2: c₀ = 0.005, 0.05, 0.5 m/s).
pub const PAPER_VISCOSITIES: [f64; 3] = [7.85e-3, 7.85e-2, 7.85e-1];

/// Tolerance after one step: the state agrees to round-off. Relative to h (positions), the
/// largest speed (velocities) and ρ₀ (densities): an f64 ulp at these magnitudes is ~1e-16,
/// and different summation orders of ~60 neighbour terms cost a few ulps each; 1e-12 leaves
/// room for that and catches any difference of formula, which shows at 1e-8 or above.
pub const STEP_ONE_TOLERANCE: f64 = 1e-12;

/// Tolerance on the observables over the run, as a fraction of each LAMMPS series' range
/// (the criterion: round-off grows in this chaotic many-body system, so the
/// trajectories separate, but the observables must not).
pub const OBSERVABLE_TOLERANCE: f64 = 0.01;

/// The paper scene (`fixed-wave-sweep`: paper-3d, 5 cm/s fixed wave) at one viscosity label,
/// as the cross-check runs it.
pub fn paper_scene(viscosity: f64) -> Result<Scenario, LammpsError> {
    let mut s =
        crate::presets::get("fixed-wave-sweep").ok_or_else(|| unsupported("a missing preset", "fixed-wave-sweep is not shipped"))?;
    s.name = format!("paper-mu{viscosity:.2e}");
    s.liquid.viscosity = viscosity;
    s.wave = WaveSpec::Fixed { speed: 0.05 };
    s.validate()?;
    Ok(s)
}

/// `validate lammps-paper-scene`: [`cross_check`] of the paper scene at the three sound
/// speeds. Headline: the worst relative state difference after one step (tolerance
/// [`STEP_ONE_TOLERANCE`]); checks: the observables over the run ([`OBSERVABLE_TOLERANCE`]
/// of their range) per sound speed. Decks and LAMMPS outputs are left in `dir`.
pub fn paper_scene_validation(
    steps: u64,
    lmp: &Path,
    dir: &Path,
) -> Result<(peristalsis_core::ValidationReport, Vec<CrossCheck>), LammpsError> {
    let clock = Instant::now();
    let mut checks = Vec::new();
    let mut details = Vec::new();
    let mut results = Vec::new();
    let mut headline = 0.0f64;
    let mut particles = 0;
    for mu in PAPER_VISCOSITIES {
        let scenario = paper_scene(mu)?;
        let result = cross_check(&scenario, steps, lmp, &dir.join(&scenario.name))?;
        let tag = format!("c0_{:.3}", result.sound_speed);
        particles = result.particles;
        let step_one = result.states.iter().find(|d| d.step == 1).map_or(f64::NAN, StateDifference::worst);
        headline = if step_one.is_nan() { f64::NAN } else { headline.max(step_one) };
        checks.push(peristalsis_core::Check { name: format!("{tag}_step1"), error: step_one, tolerance: STEP_ONE_TOLERANCE });
        let worst = result.observables.iter().map(|o| o.relative).fold(0.0f64, |a, b| if b.is_nan() { f64::NAN } else { a.max(b) });
        checks.push(peristalsis_core::Check { name: format!("{tag}_observables"), error: worst, tolerance: OBSERVABLE_TOLERANCE });
        for d in &result.states {
            for (k, v) in [
                ("position_max", d.position_max),
                ("position_rms", d.position_rms),
                ("velocity_max", d.velocity_max),
                ("velocity_rms", d.velocity_rms),
                ("density_max", d.density_max),
                ("density_rms", d.density_rms),
            ] {
                details.push((format!("{tag}_step{}_{k}", d.step), v));
            }
        }
        for o in &result.observables {
            details.push((format!("{tag}_{}_relative", o.name), o.relative));
            details.push((format!("{tag}_{}_first_divergent_step", o.name), o.first_divergent_step.map_or(f64::NAN, |s| s as f64)));
        }
        details.push((format!("{tag}_lammps_seconds"), result.lammps_seconds));
        details.push((format!("{tag}_ours_seconds"), result.ours_seconds));
        results.push(result);
    }
    let report = peristalsis_core::ValidationReport {
        case: "lammps-paper-scene".into(),
        error: headline,
        tolerance: STEP_ONE_TOLERANCE,
        particles,
        steps: (steps as usize) * PAPER_VISCOSITIES.len(),
        wall_seconds: clock.elapsed().as_secs_f64(),
        details,
        checks,
    };
    Ok((report, results))
}
