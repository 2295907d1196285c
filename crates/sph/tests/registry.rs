//! The registries: every kernel and viscosity model once, by the names parameter files use.

use peristalsis_sph::kernel::{AnyKernel, Kernel, KernelKind, LammpsQuartic, Lucy, WendlandC2};
use peristalsis_sph::viscosity::{AnyViscosity, Monaghan, Morris1997};

/// The parameter-file names, as they were before the registry (scenario files keep their
/// meaning): each name reads back as its kind, and writes as itself.
#[test]
fn kernel_names_are_the_parameter_file_names() {
    let names = ["lucy", "cubic-spline", "wendland-c2", "lammps-quartic"];
    assert_eq!(KernelKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(), names);
    for &kind in KernelKind::ALL {
        let json = serde_json::to_string(&kind).unwrap();
        assert_eq!(json, format!("\"{}\"", kind.name()));
        assert_eq!(serde_json::from_str::<KernelKind>(&json).unwrap(), kind);
        assert_eq!(kind.to_string(), kind.name());
    }
    assert!(serde_json::from_str::<KernelKind>("\"gaussian\"").unwrap_err().to_string().contains("gaussian"));
    assert_eq!(KernelKind::default(), KernelKind::Lucy);
}

/// `AnyKernel::new` builds the kernel its kind names, with the same values as the type's own
/// constructor (bit for bit: the same code runs).
#[test]
fn any_kernel_holds_the_kernel_of_its_kind() {
    for &kind in KernelKind::ALL {
        for d in [2, 3] {
            let k = AnyKernel::new(kind, 0.01, d).unwrap();
            assert_eq!(k.kind(), kind);
            assert_eq!((k.support_radius(), k.dimension()), (0.01, d));
        }
    }
    let (h, r) = (0.02, 0.013);
    assert_eq!(AnyKernel::new(KernelKind::Lucy, h, 3).unwrap().value(r).to_bits(), Lucy::new(h, 3).unwrap().value(r).to_bits());
    let quartic = AnyKernel::new(KernelKind::LammpsQuartic, h, 2).unwrap();
    assert_eq!(quartic.derivative_over_r(r).to_bits(), LammpsQuartic::new(h, 2).unwrap().derivative_over_r(r).to_bits());
    let wendland = AnyKernel::new(KernelKind::WendlandC2, h, 3).unwrap();
    assert_eq!(wendland.derivative(r).to_bits(), WendlandC2::new(h, 3).unwrap().derivative(r).to_bits());
}

/// The viscosity registry's serde form: externally tagged by the model's name, with the model's
/// own fields.
#[test]
fn viscosity_names_are_the_parameter_file_names() {
    let monaghan = AnyViscosity::Monaghan(Monaghan { alpha: 1.0 });
    let morris = AnyViscosity::Morris1997(Morris1997 { dynamic_viscosity: 0.5, regularisation: 0.1 });
    assert_eq!(serde_json::to_string(&monaghan).unwrap(), r#"{"monaghan":{"alpha":1.0}}"#);
    assert_eq!(serde_json::to_string(&morris).unwrap(), r#"{"morris1997":{"dynamic_viscosity":0.5,"regularisation":0.1}}"#);
    for v in [monaghan, morris] {
        assert_eq!(serde_json::from_str::<AnyViscosity>(&serde_json::to_string(&v).unwrap()).unwrap(), v);
    }
    assert_eq!((monaghan.registry_name(), morris.registry_name()), ("monaghan", "morris1997"));
}
