//! Scenario files: presets, validation errors, TOML round trips, the sound-speed rule and
//! the builder.

use peristalsis_coupling::scenes;
use peristalsis_scenarios::execute::{execute, read_timeseries, ExecuteOptions};
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{
    lammps_sound_speed, physical_sound_speed, LiquidModel, Scenario, ScenarioError, SceneKind, TimeStep, WaveSpec, AUTO_TIME_STEP_MAX,
    REST_DENSITY,
};
use peristalsis_sph::kernel::{AnyKernel, KernelKind};

/// A small valid file; the invalid cases below edit one line of it.
const BASE: &str = r#"
name = "base"
duration = 1.0

[scene]
kind = "channel-2d"

[liquid]
viscosity = 7.85e-3

[wave]
control = "fixed"
speed = 0.05
"#;

fn expect_field(text: &str, field: &str) -> ScenarioError {
    let err = Scenario::from_toml_str(text).expect_err("must be rejected");
    assert_eq!(err.field(), Some(field), "{err}");
    assert!(err.to_string().contains(field), "{err}");
    err
}

#[test]
fn minimal_file_gets_the_documented_defaults() {
    let s = Scenario::from_toml_str(BASE).unwrap();
    assert_eq!(s.settle, 0.5);
    assert_eq!(s.seed, 0);
    assert_eq!(s.time_step, TimeStep::Auto);
    assert_eq!(s.liquid.model, LiquidModel::LammpsCompatible);
    assert_eq!((s.membrane.stiffness, s.membrane.repulsion, s.membrane.anchor_stiffness), (0.5, false, 0.0));
    assert_eq!((s.actuator.section_rings, s.actuator.force), (10, 1e-3));
    assert_eq!((s.outputs.every, s.outputs.snapshots, s.outputs.plots, s.outputs.plateau), (10, 0, true, None));
    assert!(s.inflammation.is_none());
    assert_eq!(s.particles_per_ring(), 25);
    assert_eq!(s.ring_count(), 100);
}

/// `[liquid] kernel`: `lucy` when absent (every existing file means what it meant) and written
/// back; any registry name with `model = "physical"`, built into the scene's solver; `lucy` only
/// with `lammps-compatible` (an error naming the field and the valid names); an unknown name is
/// refused by the parser, naming it.
#[test]
fn the_kernel_is_chosen_in_the_liquid_section() {
    let s = Scenario::from_toml_str(BASE).unwrap();
    assert_eq!((s.liquid.kernel, s.scene_parameters().kernel), (KernelKind::Lucy, KernelKind::Lucy));
    assert!(s.to_toml_string().unwrap().contains("kernel = \"lucy\""));
    let with = |lines: &str| BASE.replace("viscosity = 7.85e-3", &format!("viscosity = 7.85e-3\n{lines}"));
    for &kind in KernelKind::ALL {
        let s = Scenario::from_toml_str(&with(&format!("model = \"physical\"\nkernel = \"{kind}\""))).unwrap();
        assert_eq!(s.liquid.kernel, kind);
        assert_eq!(Scenario::from_toml_str(&s.to_toml_string().unwrap()).unwrap(), s);
        let mut params = s.scene_parameters();
        params.world.allow_unstable_time_step = true;
        let world = scenes::channel(&params).unwrap();
        assert_eq!(world.sph.kernel, AnyKernel::new(kind, s.support_radius(), 2).unwrap());
    }
    let err = expect_field(&with("kernel = \"cubic-spline\""), "liquid.kernel");
    assert!(err.to_string().contains("lucy (with liquid.model = lammps-compatible)"), "{err}");
    let err = Scenario::from_toml_str(&with("model = \"physical\"\nkernel = \"gaussian\"")).unwrap_err();
    assert!(err.to_string().contains("gaussian"), "{err}");
    // The field table of docs/scenarios.md lists every kernel of the registry.
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/scenarios.md")).unwrap();
    let row = docs.lines().find(|l| l.starts_with("| `kernel` |")).expect("docs/scenarios.md has a `kernel` row");
    for &kind in KernelKind::ALL {
        assert!(row.contains(&format!("`{kind}`")), "docs/scenarios.md's kernel row lacks {kind}");
    }
}

#[test]
fn policy_defaults_follow_the_paper() {
    let text = BASE.replace("control = \"fixed\"\nspeed = 0.05", "control = \"policy\"");
    let s = Scenario::from_toml_str(&text).unwrap();
    assert_eq!(s.wave, WaveSpec::policy(None));
    let WaveSpec::Policy { decision_interval, delta_v, speed_min, speed_max, greedy, .. } = s.wave else { unreachable!() };
    assert_eq!((decision_interval, delta_v, speed_min, speed_max, greedy), (0.1, 1e-3, 0.0, 0.1, true));
    assert_eq!(s.wave.initial_speed(), 0.0);
}

#[test]
fn every_preset_parses_validates_and_is_named_after_itself() {
    assert!(presets::all().len() >= 11);
    for (name, text) in presets::all() {
        let s = Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("preset {name}: {e}"));
        assert_eq!(&s.name, name);
        assert_eq!(presets::get(name).as_ref(), Some(&s));
    }
    for name in ["healthy-low", "healthy-mid", "healthy-high", "fixed-wave-sweep", "inflamed-25", "inflamed-50", "inflamed-75", "training"]
    {
        assert!(presets::get(name).is_some(), "missing preset {name}");
    }
    assert!(presets::get("no-such-preset").is_none());
    let viscosities: Vec<f64> =
        ["healthy-low", "healthy-mid", "healthy-high"].iter().map(|n| presets::get(n).unwrap().liquid.viscosity).collect();
    assert_eq!(viscosities, [7.85e-3, 7.85e-2, 7.85e-1]);
    let inflamed = presets::get("inflamed-75").unwrap();
    let inf = inflamed.inflammation.as_ref().unwrap();
    assert_eq!((inf.degree, inf.onset), (75.0, 10.0));
    assert!(!inf.applies(9.99, 0.1, inflamed.tube_length()) && inf.applies(10.0, 0.1, inflamed.tube_length()));
    assert!((inf.perception().gain() - 4.0).abs() < 1e-12);
}

/// Every preset builds: a fixed time step of a preset holds against the built world's
/// limits, and the initial wave speed is the control's. (The paper scenes take ~1 s each.)
#[test]
fn every_preset_builds() {
    for (name, _) in presets::all() {
        let s = presets::get(name).unwrap();
        let sim = s.build().unwrap_or_else(|e| panic!("preset {name}: {e}"));
        assert_eq!(sim.dimension(), s.scene.kind.dimension(), "{name}");
        assert_eq!(sim.actuator().wave_speed, s.wave.initial_speed(), "{name}");
        assert_eq!(sim.actuator().section_rings, s.actuator.section_rings, "{name}");
        let (_, limit) = s.binding_limit(&sim.stability_limits());
        assert!(limit <= sim.stability_limits().binding().1);
        match s.time_step {
            // A sealed wall's auto step is at most its own (`sealed.time_step`).
            TimeStep::Auto => {
                let largest = s.sealed.as_ref().map_or(AUTO_TIME_STEP_MAX, |o| o.time_step.min(AUTO_TIME_STEP_MAX));
                assert_eq!(sim.time_step(), (0.9 * limit).min(largest), "{name}");
            }
            TimeStep::Fixed(dt) => assert!(sim.time_step() == dt && dt <= limit, "{name}"),
        }
        assert!((sim.tube_length() - s.tube_length()).abs() < 1e-12, "{name}");
    }
}

#[test]
fn negative_viscosity_names_the_field_unit_and_range() {
    let err = expect_field(&BASE.replace("viscosity = 7.85e-3", "viscosity = -1e-3"), "liquid.viscosity");
    let ScenarioError::Invalid { value, unit, range, .. } = &err else { panic!("{err:?}") };
    assert_eq!((value.as_str(), *unit), ("-0.001", "Pa·s"));
    assert!(range.contains("(0, 100]"), "{range}");
}

#[test]
fn unknown_fields_are_rejected_with_the_key_name() {
    for (text, key) in [
        (BASE.replace("viscosity = 7.85e-3", "viscosity = 7.85e-3\nviscosty = 1.0"), "viscosty"),
        (BASE.replace("duration = 1.0", "duration = 1.0\ndurration = 2.0"), "durration"),
        (BASE.replace("speed = 0.05", "speed = 0.05\nramp_to = 0.1"), "ramp_to"),
        (format!("{BASE}\n[outputs]\nevry = 3\n"), "evry"),
    ] {
        let err = Scenario::from_toml_str(&text).expect_err(key);
        assert!(matches!(err, ScenarioError::Parse(_)), "{err:?}");
        assert!(err.to_string().contains(key), "{key}: {err}");
    }
    let err = Scenario::from_toml_str(&BASE.replace("channel-2d", "channel-3d")).unwrap_err();
    assert!(err.to_string().contains("channel-3d"), "{err}");
    let err = Scenario::from_toml_str(&format!("time_step = \"fast\"\n{BASE}")).unwrap_err();
    assert!(err.to_string().contains("auto"), "{err}");
}

#[test]
fn inflammation_of_100_percent_or_more_is_rejected() {
    for degree in ["100.0", "150", "-1.0"] {
        let text = format!("{BASE}\n[inflammation]\ndegree = {degree}\nonset = 10.0\n");
        let err = expect_field(&text, "inflammation.degree");
        assert!(err.to_string().contains("[0, 100) %"), "{err}");
    }
    let text = format!("{BASE}\n[inflammation]\ndegree = 50\nregion = [0.5, 0.2]\n");
    expect_field(&text, "inflammation.region");
}

#[test]
fn out_of_range_fields_name_their_dotted_path() {
    let cases = [
        (BASE.replace("duration = 1.0", "duration = 0.0"), "duration"),
        (BASE.replace("duration = 1.0", "duration = 1.0\nsettle = -1.0"), "settle"),
        (BASE.replace("duration = 1.0", "duration = 1.0\ntime_step = -1e-3"), "time_step"),
        (BASE.replace("name = \"base\"", "name = \"a/b\""), "name"),
        (BASE.replace("kind = \"channel-2d\"", "kind = \"channel-2d\"\nparticles_per_ring = 4"), "scene.particles_per_ring"),
        (BASE.replace("kind = \"channel-2d\"", "kind = \"channel-2d\"\nrings = 12"), "scene.rings"),
        (BASE.replace("viscosity = 7.85e-3", "viscosity = 7.85e-3\nsound_speed = 0.0"), "liquid.sound_speed"),
        (BASE.replace("speed = 0.05", "speed = 2.0"), "wave.speed"),
        (format!("{BASE}\n[membrane]\nstiffness = -0.5\n"), "membrane.stiffness"),
        (format!("{BASE}\n[membrane]\nanchor_stiffness = -1.0\n"), "membrane.anchor_stiffness"),
        (format!("{BASE}\n[actuator]\nforce = 2.0\n"), "actuator.force"),
        (format!("{BASE}\n[actuator]\nsection_rings = 0\n"), "actuator.section_rings"),
        (format!("{BASE}\n[outputs]\nevery = 0\n"), "outputs.every"),
        (
            BASE.replace("control = \"fixed\"\nspeed = 0.05", "control = \"ramp\"\nramp_from = 0.0\nramp_to = 0.1\nramp_duration = 0.0"),
            "wave.ramp_duration",
        ),
        (BASE.replace("control = \"fixed\"\nspeed = 0.05", "control = \"policy\"\nspeed_min = 0.2"), "wave.speed_min"),
        (BASE.replace("control = \"fixed\"\nspeed = 0.05", "control = \"policy\"\ndelta_v = 0.0"), "wave.delta_v"),
        (BASE.replace("control = \"fixed\"\nspeed = 0.05", "control = \"policy\"\ndecision_interval = 2.0"), "wave.decision_interval"),
    ];
    for (text, field) in cases {
        expect_field(&text, field);
    }
}

#[test]
fn time_step_past_the_stability_limit_is_rejected_by_build() {
    let s = Scenario::from_toml_str(&BASE.replace("duration = 1.0", "duration = 1.0\ntime_step = 0.5")).unwrap();
    let err = s.build().err().expect("dt = 0.5 s is past every limit");
    assert_eq!(err.field(), Some("time_step"));
    let ScenarioError::UnstableTimeStep { time_step, binding, limit } = err else { panic!("{err:?}") };
    assert_eq!((binding, limit), s.binding_limit(&Scenario { time_step: TimeStep::Auto, ..s.clone() }.build().unwrap().stability_limits()));
    assert_eq!(time_step, 0.5);
    assert!(limit < 0.5 && !binding.is_empty());
    let message = ScenarioError::UnstableTimeStep { time_step, binding, limit }.to_string();
    assert!(message.contains("time_step") && message.contains(binding), "{message}");
    // The limit itself is accepted.
    let ok = Scenario { time_step: TimeStep::Fixed(limit), ..s.clone() };
    assert_eq!(Scenario { time_step: TimeStep::Auto, ..s.clone() }.build().unwrap().time_step(), (0.9 * limit).min(AUTO_TIME_STEP_MAX));
    assert_eq!(ok.build().unwrap().time_step(), limit);
    // The paper's dt = 2e-3 s at its stiffest liquid (c₀ = 0.5 m/s) is past the CFL limit
    // once the wave can run at 0.5 m/s: 0.25·ℓ/(c₀ + v) = 1.57e-3 s.
    let fast = Scenario { wave: WaveSpec::Fixed { speed: 0.5 }, ..presets::get("healthy-high").unwrap() };
    let err = fast.build().err().expect("past the anticipated CFL limit");
    assert!(matches!(err, ScenarioError::UnstableTimeStep { binding: "CFL at the wave's top speed", .. }), "{err}");
}

#[test]
fn toml_round_trip_is_identical() {
    let mut scenarios: Vec<Scenario> = presets::names().map(|n| presets::get(n).unwrap()).collect();
    scenarios.push(
        Scenario::builder()
            .name("everything")
            .description("every optional field set")
            .seed(42)
            .scene(SceneKind::Coarse3d)
            .particles_per_ring(16)
            .rings(40)
            .viscosity(0.3)
            .liquid_model(LiquidModel::Physical)
            .sound_speed(2.0)
            .time_step(TimeStep::Fixed(1e-4))
            .wave(WaveSpec::Policy {
                policy: Some("runs/policy.json".into()),
                decision_interval: 0.05,
                delta_v: 2e-3,
                speed_min: 0.01,
                speed_max: 0.08,
                greedy: false,
                initial_speed: Some(0.02),
            })
            .inflammation(33.3, Some([0.1, 0.2]), 1.5)
            .build()
            .unwrap(),
    );
    scenarios.push(Scenario::builder().name("ramp").ramp_wave(0.0, 0.1, 2.5).build().unwrap());
    for s in scenarios {
        let text = s.to_toml_string().unwrap();
        let back = Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{}: {e}\n{text}", s.name));
        assert_eq!(back, s, "{text}");
        assert_eq!(back.to_toml_string().unwrap(), text);
    }
}

#[test]
fn load_and_save_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.toml");
    let s = presets::get("healthy-low-fast").unwrap();
    s.save(&good).unwrap();
    assert_eq!(Scenario::load(&good).unwrap(), s);

    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, BASE.replace("viscosity = 7.85e-3", "viscosity = -1.0")).unwrap();
    let err = Scenario::load(&bad).unwrap_err();
    assert_eq!(err.field(), Some("liquid.viscosity"));
    assert!(err.to_string().contains("bad.toml") && err.to_string().contains("liquid.viscosity"), "{err}");

    let missing = dir.path().join("missing.toml");
    assert!(Scenario::load(&missing).unwrap_err().to_string().contains("missing.toml"));
}

/// docs/model.md §2.2: μ = 7.85e-3 Pa·s at the paper's resolution (H = 2·dL = 0.012566 m) is
/// c₀ = 0.005 m/s. The paper's labels are rounded: 8μ/(ρ₀H) = 0.0049975, 5e-4 relative
/// below 0.005, so the tolerance is 1e-3 relative.
#[test]
fn lammps_sound_speed_rule_gives_the_papers_values() {
    let s = Scenario::builder().scene(SceneKind::Paper3d).viscosity(7.85e-3).build().unwrap();
    assert!((s.support_radius() - 0.012566).abs() < 1e-6);
    for (mu, c0) in [(7.85e-3, 0.005), (7.85e-2, 0.05), (7.85e-1, 0.5)] {
        let s = Scenario { liquid: peristalsis_scenarios::scenario::LiquidSpec { viscosity: mu, ..s.liquid.clone() }, ..s.clone() };
        assert!((s.sound_speed() / c0 - 1.0).abs() < 1e-3, "μ = {mu}: c0 = {}", s.sound_speed());
        assert_eq!(s.scene_parameters().sound_speed, s.sound_speed());
    }
    assert_eq!(lammps_sound_speed(7.85e-3, REST_DENSITY, 1.0, 0.012566), 8.0 * 7.85e-3 / (1000.0 * 0.012566));
    // Coarser lattice, larger support: lower c₀ for the same label.
    let coarse = Scenario::builder().scene(SceneKind::Coarse3d).viscosity(7.85e-3).build().unwrap();
    assert!((coarse.sound_speed() - 0.005 * 12.0 / 25.0).abs() < 1e-5);
    // The override wins.
    let fixed = Scenario::builder().viscosity(7.85e-3).sound_speed(0.2).build().unwrap();
    assert_eq!(fixed.sound_speed(), 0.2);
}

/// docs/model.md §2.3: c₀ = max(10·v_max, √(p_max/(0.01ρ₀))), p_max = 1e-3 N/dL² = 25.33 Pa, so
/// c₀ = 1.5915 m/s unless the wave can run faster than 0.159 m/s.
#[test]
fn physical_sound_speed_rule() {
    let s = Scenario::builder().liquid_model(LiquidModel::Physical).viscosity(7.85e-3).policy_wave(None).build().unwrap();
    assert!((s.actuator_pressure() - 25.330).abs() < 1e-2, "{}", s.actuator_pressure());
    assert!((s.sound_speed() - 1.5915).abs() < 1e-3, "{}", s.sound_speed());
    let fast = Scenario::builder().liquid_model(LiquidModel::Physical).fixed_wave(0.5).build().unwrap();
    assert!((fast.sound_speed() - 5.0).abs() < 1e-12);
    assert_eq!(physical_sound_speed(0.0, 10.0, 1000.0), 1.0);
}

/// The example of the builder's documentation, built and stepped.
#[test]
fn builder_example_builds() {
    let scenario = Scenario::builder().scene(SceneKind::Channel2d).viscosity(7.85e-3).fixed_wave(0.05).duration(5.0).build().unwrap();
    let mut sim = scenario.build().unwrap();
    assert_eq!(sim.dimension(), 2);
    assert_eq!(sim.actuator().wave_speed, 0.05);
    sim.step().unwrap();
    assert!(Scenario::builder().viscosity(-1.0).build().unwrap_err().field() == Some("liquid.viscosity"));
}

#[test]
fn build_settled_starts_the_clock_with_the_wave_at_the_origin() {
    let s = Scenario::builder().scene(SceneKind::Channel2d).fixed_wave(0.05).settle(0.05).build().unwrap();
    let sim = s.build_settled().unwrap();
    assert_eq!(sim.time(), 0.0);
    assert_eq!((sim.actuator().position, sim.actuator().wave_speed), (0.0, 0.05));
}

/// Guards the one episode start (`control::start_episode`): a run's wave used to move during
/// settling at its fixed speed, so the clock started with x_c = v·settle; it now starts at
/// x_c = 0 as `build_settled`, the training environment and the LAMMPS export do.
#[test]
fn a_run_starts_the_wave_at_the_origin_after_settling() {
    let s = Scenario::builder().scene(SceneKind::Channel2d).fixed_wave(0.05).settle(0.05).duration(0.01).build().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let summary = execute(&s, dir.path(), &ExecuteOptions::default()).unwrap();
    assert!(summary.error.is_none(), "{:?}", summary.error);
    let (header, rows) = read_timeseries(dir.path()).unwrap();
    let x = header.iter().position(|c| c == "x_wave").unwrap();
    assert_eq!((rows[0][0], rows[0][x]), (0.0, 0.0));
}

/// A bolus scene holds liquid only over `scene.bolus_length` from the receiving segment:
/// every liquid particle of `training-bolus-fast` (2ΔL) lies in [ΔL, 3ΔL), its count is the
/// full channel's times bolus/L (0.2; the lattice is uniform along the axis, so exactly 20
/// of the 100 ring columns), and its luminal COM sits at the bolus centre. A bolus
/// longer than the tube is refused, naming the field.
#[test]
fn bolus_scene_fills_only_the_bolus() {
    let full = presets::get("training-fast").unwrap();
    let bolus = presets::get("training-bolus-fast").unwrap();
    let b = bolus.scene.bolus_length.unwrap();
    let section = bolus.actuator.section_rings as f64 * bolus.pitch();
    let (sim_full, sim_bolus) = (full.build().unwrap(), bolus.build().unwrap());
    let membrane = sim_full.snapshot().kinds.iter().filter(|&&k| k == peristalsis_coupling::SnapshotKind::Membrane).count();
    let liquid_full = sim_full.particle_count() - membrane;
    let liquid_bolus = sim_bolus.particle_count() - membrane;
    assert_eq!(liquid_bolus * 100, liquid_full * 20, "{liquid_bolus} of {liquid_full}");
    let snap = sim_bolus.snapshot();
    for (p, &k) in snap.positions.iter().zip(&snap.kinds) {
        if k == peristalsis_coupling::SnapshotKind::Liquid {
            assert!((section..section + b).contains(&p[0]), "liquid at x = {}", p[0]);
        }
    }
    // The bolus edges are resolved to the lattice pitch: the COM lies within dL/2 of the
    // bolus centre.
    assert!((sim_bolus.luminal_com() - (section + 0.5 * b)).abs() < 0.5 * bolus.pitch(), "{}", sim_bolus.luminal_com());
    let text = presets::text("training-bolus-fast").unwrap().replace("bolus_length = 0.12566", "bolus_length = 1.0");
    expect_field(&text, "scene.bolus_length");
}

/// The paper's model (lammps-compatible) leaks by design: its guard measures the leak and
/// never stops for it (docs/model.md §1.4); the physical mode's wall is meant to seal. The 3D
/// presets of the paper's model have no membrane–membrane repulsion (the paper has none).
#[test]
fn the_paper_model_measures_its_leak_and_has_no_wall_repulsion() {
    let s = Scenario::default();
    assert!(!s.scene_parameters().world.guard.stop_on_leak);
    assert!(s.scene_parameters().world.membrane_repulsion.is_none());
    let mut physical = Scenario::default();
    physical.liquid.model = LiquidModel::Physical;
    assert!(physical.scene_parameters().world.guard.stop_on_leak);
    for name in presets::names() {
        let p = presets::get(name).unwrap();
        if p.scene.kind != SceneKind::Channel2d && p.liquid.model == LiquidModel::LammpsCompatible {
            assert!(!p.membrane.repulsion, "preset {name} has membrane repulsion");
        }
    }
}

#[test]
fn plateau_window_is_checked_against_the_duration() {
    let mut s = Scenario::default();
    s.outputs.plateau = Some(3.0);
    assert!(s.validate().is_ok());
    s.outputs.plateau = Some(s.duration + 1.0);
    assert_eq!(s.validate().unwrap_err().field(), Some("outputs.plateau"));
}
