//! Pair-force invariants of the viscosity models (symmetry, dissipation), through the
//! exported `testing::check_viscosity`.

use crate::common::cases;
use peristalsis_sph::kernel::AnyKernel;
use peristalsis_sph::testing::{any_kernel, check_viscosity, pair_context};
use peristalsis_sph::viscosity::{Monaghan, Morris1997, PairContext, Viscosity, ViscousPair};
use proptest::prelude::*;

fn kernel_and_pair<const D: usize>() -> impl Strategy<Value = (AnyKernel, PairContext<D>)> {
    any_kernel(D).prop_flat_map(|k| (Just(k), pair_context::<D, _>(k, 1.0)))
}

proptest! {
    #![proptest_config(cases(128))]

    /// Monaghan Π (LAMMPS) is symmetric in (i, j) and dissipative, for any α in [0, 10].
    #[test]
    fn monaghan_is_symmetric_and_dissipative_2d((_k, p) in kernel_and_pair::<2>(), alpha in 0.0f64..=10.0) {
        let v = Monaghan::new(alpha).unwrap();
        prop_assert!(check_viscosity(&v, &p).is_ok(), "{:?}", check_viscosity(&v, &p));
        // Receding pairs get no viscosity (LAMMPS: only vᵢⱼ·rᵢⱼ < 0).
        if p.velocity_dot_separation >= 0.0 {
            prop_assert_eq!(v.pair(&p).radial, 0.0);
        }
    }

    /// As above, in 3D.
    #[test]
    fn monaghan_is_symmetric_and_dissipative_3d((_k, p) in kernel_and_pair::<3>(), alpha in 0.0f64..=10.0) {
        let v = Monaghan::new(alpha).unwrap();
        prop_assert!(check_viscosity(&v, &p).is_ok(), "{:?}", check_viscosity(&v, &p));
    }

    /// Morris 1997 K is symmetric and dissipative for any μ and regularisation.
    #[test]
    fn morris_is_symmetric_and_dissipative_2d((_k, p) in kernel_and_pair::<2>(), mu in 0.0f64..=1e3, eta in 0.0f64..=1.0) {
        let v = Morris1997 { dynamic_viscosity: mu, regularisation: eta };
        prop_assert!(check_viscosity(&v, &p).is_ok(), "{:?}", check_viscosity(&v, &p));
    }

    /// As above, in 3D.
    #[test]
    fn morris_is_symmetric_and_dissipative_3d((_k, p) in kernel_and_pair::<3>(), mu in 0.0f64..=1e3, eta in 0.0f64..=1.0) {
        let v = Morris1997 { dynamic_viscosity: mu, regularisation: eta };
        prop_assert!(check_viscosity(&v, &p).is_ok(), "{:?}", check_viscosity(&v, &p));
    }
}

/// A viscosity using only ρᵢ (not symmetric) and one that pushes approaching pairs together
/// (anti-dissipative): `check_viscosity` rejects both.
#[test]
fn check_viscosity_rejects_asymmetric_and_anti_dissipative_models() {
    struct OneSided;
    impl Viscosity for OneSided {
        fn pair<const D: usize>(&self, p: &PairContext<D>) -> ViscousPair {
            ViscousPair { radial: 0.0, along_velocity: p.kernel_factor / (p.densities.0 * p.densities.0) }
        }
        fn kinematic_viscosity(&self, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn name(&self) -> &'static str {
            "one-sided"
        }
        fn validate(&self) -> Result<(), peristalsis_sph::SphError> {
            Ok(()) // no parameters
        }
    }
    struct Negative;
    impl Viscosity for Negative {
        fn pair<const D: usize>(&self, p: &PairContext<D>) -> ViscousPair {
            ViscousPair { radial: 0.0, along_velocity: -p.kernel_factor }
        }
        fn kinematic_viscosity(&self, _: f64, _: f64, _: f64) -> f64 {
            0.0
        }
        fn name(&self) -> &'static str {
            "negative"
        }
        fn validate(&self) -> Result<(), peristalsis_sph::SphError> {
            Ok(()) // no parameters
        }
    }
    let k = peristalsis_sph::kernel::Lucy::new(1.0, 2).unwrap();
    let pair = PairContext::<2> {
        separation: peristalsis_core::Vector::<2>::new(0.3, 0.1),
        relative_velocity: peristalsis_core::Vector::<2>::new(-1.0, 0.2),
        distance_squared: 0.1,
        velocity_dot_separation: -0.28,
        kernel_factor: peristalsis_sph::kernel::Kernel::derivative_over_r(&k, 0.1f64.sqrt()),
        densities: (1000.0, 1010.0),
        sound_speeds: (1.0, 1.0),
        support_radius: 1.0,
    };
    assert!(check_viscosity(&OneSided, &pair).unwrap_err().contains("not symmetric"));
    assert!(check_viscosity(&Negative, &pair).unwrap_err().contains("pair power"));
    assert!(check_viscosity(&Morris1997::default(), &pair).is_ok());
    assert!(check_viscosity(&Monaghan::default(), &pair).is_ok());
}
