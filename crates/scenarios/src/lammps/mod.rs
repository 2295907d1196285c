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
//! Morris viscosity (`physical` mode), a kernel other than Lucy, membrane–membrane repulsion, the axial anchor,
//! bending springs, a ramp or policy-controlled wave, summation density, body forces,
//! boundary particles, 2D scenes.
//!
//! [`cross_check`] exports a settled world, runs LAMMPS on it and our solver on the same
//! state, and compares per-particle state at chosen steps and the observables every step.

mod cross;
mod deck;

pub use cross::{
    compare_state, cross_check, find_lammps, paper_scene, paper_scene_validation, read_dump, read_observables, run_lammps, CrossCheck,
    Frame, ObservableDifference, ObservableRow, StateDifference, OBSERVABLES, OBSERVABLE_TOLERANCE, PAPER_VISCOSITIES, STEP_ONE_TOLERANCE,
};
pub use deck::{export_scenario, export_world, settled_world};

use crate::output::OutputError;
use crate::scenario::{LiquidModel, Scenario, ScenarioError, SceneKind, WaveSpec};
use peristalsis_coupling::{StepError, World};
use peristalsis_lsm::RadialAxis;
use peristalsis_sph::kernel::{AnyKernel, KernelKind};
use peristalsis_sph::viscosity::AnyViscosity;
use peristalsis_sph::{DensityMethod, ParticleKind};
use std::path::{Path, PathBuf};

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
    if scenario.liquid.kernel != KernelKind::Lucy {
        return Err(unsupported(
            "a kernel other than Lucy (liquid.kernel)",
            format!("LAMMPS sph/taitwater uses the Lucy kernel; use liquid.kernel = {}", KernelKind::Lucy),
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
