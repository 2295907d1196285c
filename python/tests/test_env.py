"""The Gymnasium environment: the checker, reproducibility, the Rust environment's rewards,
and errors that name the option."""

from pathlib import Path

import gymnasium
import numpy as np
import pytest
from conftest import small
from gymnasium.utils.env_checker import check_env

import peristalsis

SCENES = ["channel-2d", "paper-3d", "lumen-3d", "coarse-3d"]

#: The paper wall's calibration (``peristalsis calibrate``), kept with the learning figures.
CALIBRATION = Path(__file__).parents[2] / "docs" / "figures" / "learning" / "calibration-paper.json"


@pytest.mark.parametrize("scene", SCENES)
def test_check_env(scene):
    env = peristalsis.make_env(scene, **small(scene))
    assert isinstance(env, gymnasium.Env)
    assert env.action_space == gymnasium.spaces.Discrete(3)
    sensors = {"channel-2d": 20, "paper-3d": 250, "lumen-3d": 250, "coarse-3d": 120}[scene]
    assert env.observation_space.shape == (sensors,)
    check_env(env, skip_render_check=True)


def test_check_env_calibrated():
    env = peristalsis.make_env("calibrated", calibration=str(CALIBRATION))
    assert env.observation_space.shape == (250,)
    # The paper's protocol: 5 s episodes, a decision every 0.1 s.
    assert (env.episode_duration, env.decision_interval) == (5.0, 0.1)
    check_env(env, skip_render_check=True)


def test_calibrated_rewards_are_the_rust_environments():
    env = peristalsis.make_env("calibrated", calibration=str(CALIBRATION), viscosity=7.85e-2, initial_speed=(0.0, 0.05))
    actions = [0] * 30 + [1] * 10 + [2] * 5 + [0] * 5
    python = trajectory(env, 5, actions)
    rust = env.reference_episode(5, actions)
    rewards = [step[1] for step in python[1:]]
    # Bit for bit, and the trainer's sum of them (the same additions in the same order).
    assert rewards == list(rust["rewards"])
    assert sum(rewards) == rust["episode_return"]
    # 5 s at 0.1 s a decision: the 50th decision ends the episode by its time (truncated).
    assert len(rewards) == rust["episode_len"] == 50
    assert python[-1][3] and not python[-1][2]
    offset, scale = env.normalisation
    for (obs, *_), raw in zip(python, rust["observations"]):
        np.testing.assert_array_equal(obs, (raw - offset) / scale)
    # Every sensor reports the model's mean strain, which the info dict gives unscaled.
    obs, info = python[-1][0], python[-1][4]
    np.testing.assert_allclose(obs * scale + offset, info["strain"], rtol=1e-12)
    assert info["time"] == pytest.approx(5.0, abs=1e-9)
    assert info["guard_trip"] is None


@pytest.mark.parametrize(
    "options, field",
    [
        (dict(), "calibration"),
        (dict(calibration="/no/such/calibration.json"), "calibration"),
        (dict(calibration=str(CALIBRATION), inflammation=50.0), "inflammation"),
        (dict(calibration=str(CALIBRATION), settle=0.1), "settle"),
        (dict(calibration=str(CALIBRATION), perception="omniscient"), "perception"),
        (dict(calibration=str(CALIBRATION), decision_interval=0.05), "decision_interval"),
        (dict(calibration=str(CALIBRATION), viscosity=5.0), "viscosity"),
    ],
)
def test_calibrated_bad_options_name_the_field(options, field):
    with pytest.raises((ValueError, OSError), match=field):
        peristalsis.make_env("calibrated", **options)


def test_calibration_only_for_the_calibrated_scene():
    with pytest.raises(ValueError, match="calibration"):
        peristalsis.make_env("channel-2d", calibration=str(CALIBRATION))


def test_gymnasium_make():
    env = gymnasium.make("peristalsis/Peristalsis-v0", scene="channel-2d", **small("channel-2d"))
    obs, info = env.reset(seed=0)
    assert obs.shape == (20,)
    assert set(info) == {"time", "strain", "v_wave", "v_com", "viscosity", "guard_trip"}


def trajectory(env, seed, actions):
    obs, info = env.reset(seed=seed)
    out = [(obs.copy(), None, None, None, info)]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs.copy(), reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for (oa, ra, ta, ua, ia), (ob, rb, tb, ub, ib) in zip(a, b):
        np.testing.assert_array_equal(oa, ob)
        assert (ra, ta, ua) == (rb, tb, ub)
        assert ia == ib


def test_same_seed_same_trajectory():
    # Random draws per episode (viscosity and initial speed ranges) so that the seed matters.
    options = dict(small("channel-2d"), viscosity=(7.8e-3, 7.8e-1), initial_speed=(0.0, 0.1))
    actions = [0, 0, 1, 2, 0, 1, 1, 2, 0, 0]
    env = peristalsis.make_env("channel-2d", **options)
    first = trajectory(env, 7, actions)
    other = trajectory(env, 8, actions)
    again = trajectory(peristalsis.make_env("channel-2d", **options), 7, actions)
    assert_same(first, again)
    assert_same(first, trajectory(env, 7, actions))
    # Another seed draws another viscosity (a continuous draw: equal only by accident).
    assert first[0][4]["viscosity"] != other[0][4]["viscosity"]
    # Unseeded resets follow the generator seeded by the last seeded one.
    env.reset(seed=11)
    a = env.reset()[1]["viscosity"]
    env.reset(seed=11)
    assert env.reset()[1]["viscosity"] == a


@pytest.mark.parametrize("scene", ["channel-2d", "coarse-3d"])
def test_rewards_are_the_rust_environments(scene):
    options = dict(small(scene), initial_speed=(0.0, 0.05))
    env = peristalsis.make_env(scene, **options)
    actions = [0, 0, 0, 2, 1, 0, 2, 2, 0, 1, 0, 0]
    seed = 3
    python = trajectory(env, seed, actions)
    rust = env.reference_episode(seed, actions)
    rewards = [step[1] for step in python[1:]]
    # Bit for bit: the same Rust environment stepped by the same actions.
    assert rewards == list(rust["rewards"])
    assert len(rewards) == rust["episode_len"]
    # The return as the Rust trainer's episode runner sums it (same order of additions).
    assert sum(rewards) == rust["episode_return"]
    # Gymnasium's flags are the Rust ones swapped: time out truncates, a guard trip terminates.
    assert [s[2] for s in python[1:]] == rust["truncated"]
    assert [s[3] for s in python[1:]] == rust["terminated"]
    assert python[-1][3] and not python[-1][2], "the episode ends by its time"
    # The observation is the Rust one over the policy's input scale.
    offset, scale = env.normalisation
    for (obs, *_), raw in zip(python, rust["observations"]):
        np.testing.assert_array_equal(obs, (raw - offset) / scale)
    # v_COM of a decision: the reward times the episode duration over the decision interval.
    info = python[1][4]
    assert info["v_com"] == pytest.approx(rewards[0] * env.episode_duration / env.decision_interval, rel=1e-12)


def test_episode_end_and_actions():
    env = peristalsis.make_env("channel-2d", **small("channel-2d"))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(1)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action = 3"):
        env.step(3)
    steps = 0
    while True:
        _, _, terminated, truncated, info = env.step(0)
        steps += 1
        if terminated or truncated:
            break
    # 0.08 s at one decision per 0.01 s; the speed rose by Δv per decision.
    assert steps == 8
    assert info["v_wave"] == pytest.approx(8e-3, rel=1e-12)
    assert info["time"] == pytest.approx(0.08, abs=1e-9)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


@pytest.mark.parametrize(
    "options, field",
    [
        (dict(viscosity=-1.0), "viscosity"),
        (dict(viscosity=(1e-2, 1e3)), "viscosity"),
        (dict(initial_speed=0.5), "initial_speed"),
        (dict(initial_speed=(0.05, 0.01)), "initial_speed"),
        (dict(episode_duration=-1.0), "episode_duration"),
        (dict(decision_interval=10.0), "decision_interval"),
        (dict(delta_v=0.0), "delta_v"),
        (dict(inflammation=150.0), "inflammation.degree"),
        (dict(inflammation={"degree": 50, "onset": -1}), "inflammation.onset"),
        (dict(inflammation={"degre": 50}), "degre"),
        (dict(perception="telepathy"), "perception"),
        (dict(settle=-1.0), "settle"),
        (dict(viscosty=1e-2), "viscosty"),
        (dict(viscosity="thick"), "viscosity"),
    ],
)
def test_bad_options_name_the_field(options, field):
    with pytest.raises(ValueError, match=field):
        peristalsis.make_env("channel-2d", **options)


def test_bad_scene():
    with pytest.raises(ValueError, match="no-such-scene"):
        peristalsis.make_env("no-such-scene")
    # A preset that is not a policy scenario.
    with pytest.raises(ValueError, match="policy"):
        peristalsis.make_env("healthy-low-fast")


def test_inflammation_scales_the_perception():
    options = dict(small("channel-2d"), viscosity=7.85e-2)
    healthy = peristalsis.make_env("channel-2d", **options)
    inflamed = peristalsis.make_env("channel-2d", **options, inflammation=50.0)
    h = trajectory(healthy, 0, [0, 0])
    i = trajectory(inflamed, 0, [0, 0])
    # Perception only: the same physics and rewards, strains seen doubled (1/(1 - 0.5)).
    assert [s[1] for s in h] == [s[1] for s in i]
    np.testing.assert_allclose(i[-1][0], 2 * h[-1][0], rtol=1e-12)
    assert i[-1][4]["strain"] == h[-1][4]["strain"]


def test_a_guard_trip_terminates(tmp_path):
    """The channel with a 1 N contraction (1000x the paper's): the wall runs away within the
    first decision and the guard trips. Gymnasium's reading: terminated, not truncated."""
    scenario = tmp_path / "runaway.toml"
    scenario.write_text('extends = "training-fast"\n\n[actuator]\nforce = 1.0\n')
    options = dict(viscosity=7.85e-2, settle=0.0, episode_duration=1.0, decision_interval=0.02, initial_speed=0.05)
    env = peristalsis.make_env(str(scenario), **options)
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(0)
    assert terminated and not truncated
    assert "guard limit" in info["guard_trip"]
    assert np.isfinite(reward)
    np.testing.assert_array_equal(obs, np.zeros(20))
    rust = env.reference_episode(0, [0, 0])
    assert rust["truncated"] == [True] and rust["terminated"] == [False]
    assert rust["guard_trip"] == info["guard_trip"]
    assert list(rust["rewards"]) == [reward]
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


@pytest.mark.parametrize("scene", ["lumen-3d", "coarse-3d"])
def test_no_centre_of_mass_jump_at_the_onset(scene):
    """The wave at rest, force on from the first step, no settle: the content barely moves.
    A periodic wrap that loses a crossing shows here as a jump of a box length over the
    particle count (millimetres) in the first decision; the physical motion at rest is
    ~1e-16 m a decision, so 1 µm is a bound a lost crossing cannot pass under."""
    env = peristalsis.make_env(scene, viscosity=7.85e-2, settle=0.0, episode_duration=0.04, decision_interval=0.02)
    env.reset(seed=0)
    for _ in range(2):
        _, _, terminated, truncated, info = env.step(1)
        assert abs(info["v_com"] * env.decision_interval) < 1e-6, info
    assert truncated and not terminated
