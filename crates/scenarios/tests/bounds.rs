//! Every numeric field has a range in which the world builds and a run ends in bounded time
//! and output; a value outside it is refused naming the field.

use peristalsis_coupling::scenes::BATH_PITCHES;
use peristalsis_scenarios::presets;
use peristalsis_scenarios::scenario::{Scenario, MAX_PARTICLES, MAX_TUBE_PARTICLES_PER_RING};

/// A small valid file (the 2D channel builds in milliseconds); each case edits one line.
const BASE: &str = r#"
name = "bounds"
duration = 1.0
settle = 0.5
time_step = "auto"

[scene]
kind = "channel-2d"

[liquid]
viscosity = 7.85e-3

[membrane]
stiffness = 0.5
anchor_stiffness = 0.0

[actuator]
section_rings = 10
force = 1e-3

[wave]
control = "fixed"
speed = 0.05

[outputs]
every = 10
snapshots = 0
"#;

const SCENE: &str = "kind = \"channel-2d\"";
const FIXED: &str = "control = \"fixed\"\nspeed = 0.05";
const POLICY: &str = "control = \"policy\"";

/// (lines of BASE, their replacements, the field the error must name); several lines are
/// separated by `;`.
const CASES: &[(&str, &str, &str)] = &[
    ("duration = 1.0", "duration = 0.0", "duration"),
    ("duration = 1.0", "duration = -1.0", "duration"),
    ("duration = 1.0", "duration = nan", "duration"),
    ("duration = 1.0", "duration = inf", "duration"),
    ("duration = 1.0", "duration = 2e6", "duration"),
    // 1e5 s at the channel's auto step (2e-3 s) is 5e7 steps: refused at build.
    ("duration = 1.0", "duration = 1e5", "duration"),
    ("settle = 0.5", "settle = -1.0", "settle"),
    ("settle = 0.5", "settle = nan", "settle"),
    ("time_step = \"auto\"", "time_step = 0.0", "time_step"),
    ("time_step = \"auto\"", "time_step = -1e-3", "time_step"),
    ("time_step = \"auto\"", "time_step = nan", "time_step"),
    ("time_step = \"auto\"", "time_step = inf", "time_step"),
    // 1.5 s in steps of 1e-9 s: 1.5e9 steps.
    ("time_step = \"auto\"", "time_step = 1e-9", "time_step"),
    ("time_step = \"auto\"", "time_step = 1.0", "time_step"),
    (SCENE, "kind = \"channel-2d\"\nparticles_per_ring = 4", "scene.particles_per_ring"),
    (SCENE, "kind = \"channel-2d\"\nparticles_per_ring = 500", "scene.particles_per_ring"),
    // The paper tube's box is 11 pitches a side: 35 per ring make it narrower than the tube.
    (SCENE, "kind = \"paper-3d\"\nparticles_per_ring = 35", "scene.particles_per_ring"),
    (SCENE, "kind = \"lumen-3d\"\nparticles_per_ring = 200", "scene.particles_per_ring"),
    (SCENE, "kind = \"channel-2d\"\nrings = 2", "scene.rings"),
    (SCENE, "kind = \"channel-2d\"\nrings = 200000", "scene.rings"),
    // 10,000 rings of the paper tube hold up to 1.46e6 particles.
    (SCENE, "kind = \"paper-3d\"\nrings = 10000", "scene.rings"),
    (SCENE, "kind = \"channel-2d\"\nbolus_length = -0.1", "scene.bolus_length"),
    (SCENE, "kind = \"channel-2d\"\nbolus_length = 10.0", "scene.bolus_length"),
    ("viscosity = 7.85e-3", "viscosity = 0.0", "liquid.viscosity"),
    ("viscosity = 7.85e-3", "viscosity = -1.0", "liquid.viscosity"),
    ("viscosity = 7.85e-3", "viscosity = nan", "liquid.viscosity"),
    ("viscosity = 7.85e-3", "viscosity = inf", "liquid.viscosity"),
    ("viscosity = 7.85e-3", "viscosity = 7.85e-3\nsound_speed = 0.0", "liquid.sound_speed"),
    ("viscosity = 7.85e-3", "viscosity = 7.85e-3\nsound_speed = nan", "liquid.sound_speed"),
    ("viscosity = 7.85e-3", "viscosity = 7.85e-3\nsound_speed = 1e9", "liquid.sound_speed"),
    ("stiffness = 0.5", "stiffness = 0.0", "membrane.stiffness"),
    ("stiffness = 0.5", "stiffness = nan", "membrane.stiffness"),
    ("anchor_stiffness = 0.0", "anchor_stiffness = -1.0", "membrane.anchor_stiffness"),
    ("section_rings = 10", "section_rings = 0", "actuator.section_rings"),
    // Larger than half the tube (100 rings): the scene's ring range is what it breaks.
    ("section_rings = 10", "section_rings = 60", "scene.rings"),
    ("force = 1e-3", "force = -1e-3", "actuator.force"),
    ("force = 1e-3", "force = nan", "actuator.force"),
    (FIXED, "control = \"fixed\"\nspeed = nan", "wave.speed"),
    (FIXED, "control = \"fixed\"\nspeed = -2.0", "wave.speed"),
    (FIXED, "control = \"ramp\"\nramp_from = 0.0\nramp_to = 0.1\nramp_duration = 0.0", "wave.ramp_duration"),
    (FIXED, "control = \"ramp\"\nramp_from = nan\nramp_to = 0.1\nramp_duration = 1.0", "wave.ramp_from"),
    (FIXED, "control = \"policy\"\ndecision_interval = 0.0", "wave.decision_interval"),
    (FIXED, "control = \"policy\"\ndecision_interval = 2.0", "wave.decision_interval"),
    (FIXED, "control = \"policy\"\ndelta_v = -1e-3", "wave.delta_v"),
    (FIXED, "control = \"policy\"\nspeed_max = 0.0", "wave.speed_max"),
    (FIXED, "control = \"policy\"\nspeed_min = -0.1", "wave.speed_min"),
    (FIXED, "control = \"policy\"\ninitial_speed = 0.5", "wave.initial_speed"),
    ("snapshots = 0", "snapshots = 0\n[inflammation]\ndegree = 100.0", "inflammation.degree"),
    ("snapshots = 0", "snapshots = 0\n[inflammation]\ndegree = 50.0\nonset = -1.0", "inflammation.onset"),
    ("snapshots = 0", "snapshots = 0\n[sealed]\nclearance_margin = 2.0", "sealed.clearance_margin"),
    ("snapshots = 0", "snapshots = 0\n[sealed]\nclearance_margin = nan", "sealed.clearance_margin"),
    ("snapshots = 0", "snapshots = 0\n[sealed]\ntime_step = -1e-3", "sealed.time_step"),
    ("snapshots = 0", "snapshots = 0\n[sealed]\nmax_density_error = 0.0", "sealed.max_density_error"),
    ("snapshots = 0", "snapshots = 0\n[sealed]\nocclusion_fraction = 1.0", "sealed.occlusion_fraction"),
    ("every = 10", "every = 0", "outputs.every"),
    ("snapshots = 0", "snapshots = 2000000000", "outputs.snapshots"),
    ("snapshots = 0", "snapshots = 0\nplateau = 0.0", "outputs.plateau"),
    // 20 s in steps of 1e-5 s: 2e6 rows at every step.
    ("duration = 1.0;time_step = \"auto\";every = 10", "duration = 20.0;time_step = 1e-5;every = 1", "outputs.every"),
    // 20 s in steps of 1e-3 s: 2e4 snapshots at every step.
    ("duration = 1.0;time_step = \"auto\";snapshots = 0", "duration = 20.0;time_step = 1e-3;snapshots = 1", "outputs.snapshots"),
];

/// Each bad value is refused, at validation or (where the bound needs the auto time step)
/// at build, with an error naming its field.
#[test]
fn each_out_of_range_value_is_refused_naming_its_field() {
    for &(line, replacement, field) in CASES {
        let mut text = BASE.to_string();
        for (line, replacement) in line.split(';').zip(replacement.split(';')) {
            assert!(text.contains(line), "{line}");
            text = text.replacen(line, replacement, 1);
        }
        let err = match Scenario::from_toml_str(&text) {
            Err(e) => e,
            Ok(s) => match s.build() {
                Err(e) => e,
                Ok(_) => panic!("{replacement:?} was accepted"),
            },
        };
        assert_eq!(err.field(), Some(field), "{replacement:?}: {err}");
        assert!(err.to_string().contains(field), "{replacement:?}: {err}");
    }
    // The policy control itself, and BASE, are valid: the cases fail by their one edit.
    Scenario::from_toml_str(&BASE.replacen(FIXED, POLICY, 1)).unwrap().build().unwrap();
    Scenario::from_toml_str(BASE).unwrap().build().unwrap();
}

/// The particle bound is an upper bound of the built scenes (the lattice sites the liquid
/// fills), and no preset comes near it.
#[test]
fn the_particle_bound_holds_and_every_preset_is_within_the_bounds() {
    let channel = Scenario::from_toml_str(BASE).unwrap();
    let built = channel.build().unwrap().particle_count();
    // 100 columns of 2 wall particles and ⌊25/π⌋ = 7 liquid rows: exact in the channel.
    assert_eq!((channel.particle_bound(), built), (900, 900));
    let paper = presets::get("healthy-low").unwrap();
    // The paper scene: 2,500 membrane and 12,100 liquid particles of 100·(25 + 121) sites.
    assert_eq!(paper.particle_bound(), 14_600);
    for (name, _) in presets::all() {
        let s = presets::get(name).unwrap();
        assert!(s.particle_bound() * 10 < MAX_PARTICLES, "{name}");
        // At 1e-4 s, a tenth of the sealed wall's step, each still runs within the step, row
        // and snapshot bounds (`every_preset_builds` checks each at its own step).
        s.check_run_length(1e-4).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// The tube's particles-per-ring bound is the largest N whose box of `BATH_PITCHES` pitches
/// 2πR/N is wider than the tube's diameter 2R (N < 11π), and the largest such tube builds.
#[test]
fn the_tube_bound_is_the_largest_ring_that_fits_its_box() {
    let n = MAX_TUBE_PARTICLES_PER_RING;
    let fits = |n: usize| BATH_PITCHES as f64 * 2.0 * std::f64::consts::PI / n as f64 > 2.0;
    assert!(fits(n) && !fits(n + 1), "{n}");
    let text = BASE.replacen(SCENE, &format!("kind = \"lumen-3d\"\nparticles_per_ring = {n}\nrings = 20"), 1);
    let built = Scenario::from_toml_str(&text).unwrap().build().unwrap();
    // 34 membrane particles a ring and liquid in the lumen: every ring holds some.
    assert!(built.particle_count() > 20 * n, "{}", built.particle_count());
}
