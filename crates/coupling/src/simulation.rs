//! An object-safe view of a [`World`] of any dimension, for scenario runners, controllers
//! and output writers that should not care whether the scene is the 2D channel or a 3D tube.

use crate::{PeristalticActuator, StabilityLimits, StepError, StepStats, World};
use peristalsis_sph::kernel::Kernel;
use peristalsis_sph::viscosity::Viscosity;
use peristalsis_sph::ParticleKind;
use serde::{Deserialize, Serialize};

/// What a [`Snapshot`] particle is. Output formats write it as its [`code`](SnapshotKind::code)
/// (VTK `kinds`, LAMMPS atom type = code + 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[repr(u8)]
pub enum SnapshotKind {
    /// SPH liquid (code 0).
    #[default]
    Liquid = 0,
    /// SPH boundary particle (code 1).
    Boundary = 1,
    /// Membrane (wall) particle (code 2).
    Membrane = 2,
}

impl SnapshotKind {
    /// The integer the output formats write: 0 liquid, 1 boundary, 2 membrane.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The kind of an SPH particle.
    pub fn of(kind: ParticleKind) -> Self {
        match kind {
            ParticleKind::Fluid => Self::Liquid,
            ParticleKind::Boundary => Self::Boundary,
        }
    }
}

impl From<SnapshotKind> for u16 {
    fn from(kind: SnapshotKind) -> Self {
        kind.code().into()
    }
}

/// Particle data for output (VTK, LAMMPS dump): liquid first, then membrane.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Simulated time, s.
    pub time: f64,
    /// Positions, m (z = 0 in 2D).
    pub positions: Vec<[f64; 3]>,
    /// Velocities, m/s (z = 0 in 2D).
    pub velocities: Vec<[f64; 3]>,
    /// What each particle is.
    pub kinds: Vec<SnapshotKind>,
    /// Density, kg/m³ (0 for membrane particles).
    pub densities: Vec<f64>,
    /// Radial strain ε = (r − R)/R (0 for liquid particles).
    pub strains: Vec<f64>,
}

/// What every coupled world offers, object-safe.
pub trait Simulation: Send {
    /// Advances one time step.
    fn step(&mut self) -> Result<StepStats, StepError>;
    /// Runs with the actuator off for `duration` s, then restarts the clock.
    fn settle(&mut self, duration: f64) -> Result<(), StepError>;
    /// The observables now.
    fn observe(&mut self) -> StepStats;
    /// The actuator.
    fn actuator(&self) -> &PeristalticActuator;
    /// The actuator, to change the wave speed between steps.
    fn actuator_mut(&mut self) -> &mut PeristalticActuator;
    /// The receiving segment's radial strains (against R), ring order.
    fn receiving_strains(&self, out: &mut Vec<f64>);
    /// Axial position (m, wrapped into the tube) of each particle of the receiving segment,
    /// in the order of [`Simulation::receiving_strains`].
    fn receiving_positions(&self, out: &mut Vec<f64>);
    /// Time step, s.
    fn time_step(&self) -> f64;
    /// Time since the clock started, s.
    fn time(&self) -> f64;
    /// Liquid + membrane particles.
    fn particle_count(&self) -> usize;
    /// 2 or 3.
    fn dimension(&self) -> usize;
    /// Unwrapped axial centre of mass of the luminal liquid, m.
    fn luminal_com(&self) -> f64;
    /// Tube (channel) length along the axis, m.
    fn tube_length(&self) -> f64;
    /// Axial distance between membrane rings, m.
    fn axial_pitch(&self) -> f64;
    /// Explicit stability limits.
    fn stability_limits(&self) -> StabilityLimits;
    /// Particle data for output.
    fn snapshot(&self) -> Snapshot;
}

fn pad<const D: usize>(v: &peristalsis_core::Vector<D>) -> [f64; 3] {
    let mut out = [0.0; 3];
    for a in 0..D.min(3) {
        out[a] = v[a];
    }
    out
}

impl<const D: usize, K: Kernel, V: Viscosity> Simulation for World<D, K, V> {
    fn step(&mut self) -> Result<StepStats, StepError> {
        World::step(self)
    }
    fn settle(&mut self, duration: f64) -> Result<(), StepError> {
        World::settle(self, duration)
    }
    fn observe(&mut self) -> StepStats {
        World::observe(self)
    }
    fn actuator(&self) -> &PeristalticActuator {
        &self.actuator
    }
    fn actuator_mut(&mut self) -> &mut PeristalticActuator {
        &mut self.actuator
    }
    fn receiving_strains(&self, out: &mut Vec<f64>) {
        World::receiving_strains(self, out)
    }
    fn receiving_positions(&self, out: &mut Vec<f64>) {
        out.clear();
        let m = &self.membrane;
        let first = self.actuator.receiving_ring(m);
        if let Ok(span) = m.span_particles(first, self.actuator.section_rings) {
            out.extend(span.map(|p| m.positions[p][0]));
        }
    }
    fn time_step(&self) -> f64 {
        self.params.time_step
    }
    fn time(&self) -> f64 {
        World::time(self)
    }
    fn particle_count(&self) -> usize {
        World::particle_count(self)
    }
    fn dimension(&self) -> usize {
        D
    }
    fn luminal_com(&self) -> f64 {
        World::luminal_com(self)
    }
    fn tube_length(&self) -> f64 {
        self.membrane.layout.rings as f64 * self.membrane.layout.axial_pitch
    }
    fn axial_pitch(&self) -> f64 {
        self.membrane.layout.axial_pitch
    }
    fn stability_limits(&self) -> StabilityLimits {
        World::stability_limits(self)
    }
    fn snapshot(&self) -> Snapshot {
        let f = &self.fluid;
        let m = &self.membrane;
        let mut s = Snapshot { time: World::time(self), ..Snapshot::default() };
        for i in 0..f.len() {
            s.positions.push(pad(&f.positions[i]));
            s.velocities.push(pad(&f.velocities[i]));
            s.kinds.push(SnapshotKind::of(f.kinds[i]));
            s.densities.push(f.densities[i]);
            s.strains.push(0.0);
        }
        for p in 0..m.len() {
            s.positions.push(pad(&m.positions[p]));
            s.velocities.push(pad(&m.velocities[p]));
            s.kinds.push(SnapshotKind::Membrane);
            s.densities.push(0.0);
            s.strains.push(m.radial_strain(p));
        }
        s
    }
}
