//! The training environment: initial speeds, guard trips.

use peristalsis_coupling::scenes;
use peristalsis_coupling::Simulation;
use peristalsis_rl::Environment;
use peristalsis_scenarios::control::{Perception, Sensors, SpeedRule};
use peristalsis_scenarios::environment::{EpisodeSettings, InitialSpeed, PeristalsisEnvironment, WorldBuilder};
use peristalsis_scenarios::presets;
use std::sync::Arc;

fn settings(initial_speed: InitialSpeed) -> EpisodeSettings {
    EpisodeSettings {
        duration: 0.2,
        settle: 0.0,
        decision_interval: 0.02,
        initial_speed,
        rule: SpeedRule::default(),
        sensors: Sensors::new(Perception::Stretch, None),
    }
}

/// A uniform initial speed is drawn from the reset seed alone (the trainer derives it from
/// the run seed, the iteration and the episode index), lies in its range, on the Δv grid;
/// a fixed one is what it says.
#[test]
fn initial_speed_is_seeded_in_range_and_on_the_grid() {
    let rule = SpeedRule::default();
    let uniform = InitialSpeed::Uniform { min: 0.0, max: 0.1 };
    let draws: Vec<f64> = (0..200).map(|s| uniform.draw(s, &rule)).collect();
    assert_eq!(draws, (0..200).map(|s| uniform.draw(s, &rule)).collect::<Vec<_>>(), "not a function of the seed");
    for &v in &draws {
        assert!((0.0..=0.1).contains(&v), "{v}");
        // On the grid k·Δv to rounding: |v/Δv − round(v/Δv)| below 1e-9 steps.
        assert!((v / rule.delta_v - (v / rule.delta_v).round()).abs() < 1e-9, "{v}");
    }
    // 200 draws over 101 grid speeds: spread over the range, not stuck at one value.
    let (lo, hi) = draws.iter().fold((1.0f64, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo < 0.01 && hi > 0.09, "{lo} {hi}");
    assert_eq!(InitialSpeed::Fixed(0.03).draw(7, &rule), 0.03);
    assert!(uniform.validate("initial_speed", 0.0, 0.1).is_ok());
    let err = InitialSpeed::Uniform { min: 0.05, max: 0.2 }.validate("initial_speed", 0.0, 0.1).unwrap_err();
    assert!(err.contains("initial_speed") && err.contains("0.1"), "{err}");
}

/// An episode starts at the drawn speed.
#[test]
fn episode_starts_at_the_drawn_speed() {
    let scenario = presets::get("training-fast").unwrap();
    let builder: WorldBuilder = Arc::new(move |_| Ok(scenario.build()?));
    let initial = InitialSpeed::Uniform { min: 0.02, max: 0.08 };
    let mut env = PeristalsisEnvironment::new(builder, 7.85e-2, settings(initial));
    env.reset(11).unwrap();
    let v = env.simulation().unwrap().actuator().wave_speed;
    assert_eq!(v, initial.draw(11, &SpeedRule::default()));
    assert!((0.02..=0.08).contains(&v));
}

/// A guard trip ends the episode, not the run: `step` returns a truncated step with the
/// reward earned up to the last good physics step, and `guard_trip` says why. The world
/// is the fast channel with its runaway guard set below the wave's own wall speeds
/// (1e-4 m/s), so it trips within the first decision.
#[test]
fn guard_trip_truncates_the_episode() {
    let scenario = presets::get("training-fast").unwrap();
    let builder: WorldBuilder = Arc::new(move |_| {
        let mut params = scenario.scene_parameters();
        params.world.guard.max_speed = 1e-4;
        let world = scenes::channel(&params)?;
        Ok(Box::new(world) as Box<dyn Simulation>)
    });
    let mut env = PeristalsisEnvironment::new(builder, 7.85e-2, settings(InitialSpeed::Fixed(0.05)));
    let obs = env.reset(0).unwrap();
    let step = env.step(0).unwrap();
    assert!(step.truncated && !step.terminated);
    assert!(step.reward.is_finite());
    assert_eq!(step.obs.len(), obs.len());
    let why = env.guard_trip().expect("the guard tripped");
    assert!(why.contains("guard limit"), "{why}");
}
