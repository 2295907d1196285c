//! The sealed coarse tube and the paper tube's static shoulder: the scenes the sealed-wall
//! tests build, shared with the `sealed_diagnostics` example (which includes this file by
//! path).

use peristalsis_coupling::scenes::{tube, Liquid, SceneParameters};
use peristalsis_coupling::sealed::{seal, SealOptions};
use peristalsis_coupling::World;
use peristalsis_sph::kernel::AnyKernel;
use peristalsis_sph::viscosity::AnyViscosity;

/// The coupled tube (3D, the scenes' kernel and viscosity).
pub(crate) type Tube = World<3, AnyKernel, AnyViscosity>;

/// The coarse tube: 12 particles per ring, `rings` rings, the paper's scene otherwise.
pub(crate) fn coarse(rings: usize) -> SceneParameters {
    SceneParameters { particles_per_ring: 12, rings: Some(rings), ..SceneParameters::default() }
}

/// `p`'s tube with `liquid`, sealed with the default options, and the particles sealing removed.
pub(crate) fn sealed(p: &SceneParameters, liquid: Liquid) -> (Tube, usize) {
    seal(tube(p, liquid).unwrap(), &SealOptions::default()).unwrap()
}

/// Sealed with the occlusion at `occlusion_fraction` (0: the statics rule's default) rather
/// than searched: for the tests of the rule itself, which need no search to build.
pub(crate) fn sealed_at(p: &SceneParameters, liquid: Liquid, occlusion_fraction: f64) -> (Tube, usize) {
    let o = SealOptions { occlusion_fraction: (occlusion_fraction > 0.0).then_some(occlusion_fraction), ..SealOptions::default() };
    seal(tube(p, liquid).unwrap(), &o).unwrap()
}

/// [`peristalsis_coupling::sealed::static_shoulder`] of the sealed paper tube at
/// `occlusion_fraction` (`None`: the lattice rule, 0.3757), and the axial pitch (m).
pub(crate) fn static_shoulder(occlusion_fraction: Option<f64>) -> (Vec<f64>, f64) {
    let (world, _) = sealed_at(&SceneParameters::default(), Liquid::LumenOnly, 0.0);
    let m = &world.membrane;
    let lattice = peristalsis_coupling::sealed::occlusion_fraction(0.25, 0.5 * m.layout.axial_pitch, m.reference_radius);
    let fraction = occlusion_fraction.unwrap_or(lattice);
    (peristalsis_coupling::sealed::static_shoulder(&world, fraction).unwrap(), world.membrane.layout.axial_pitch)
}
