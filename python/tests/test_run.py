"""Runs as arrays, overrides, policies."""

import numpy as np
import pytest

import peristalsis


def test_presets_and_load():
    names = peristalsis.presets()
    assert "healthy-low" in names and "training-fast" in names
    s = peristalsis.load_scenario("healthy-low-fast")
    assert s["scene"]["kind"] == "channel-2d"
    assert s["liquid"]["viscosity"] == 7.85e-3
    with pytest.raises(ValueError, match="neither a scenario file nor a preset"):
        peristalsis.load_scenario("no-such-preset")


def test_run_returns_arrays_and_summary(tmp_path):
    result = peristalsis.run("healthy-low-fast", duration=0.1, viscosity=7.85e-2, wave__speed=0.03)
    ts = result.timeseries
    assert list(ts)[:4] == ["t", "v_wave", "x_wave", "v_com"]
    assert all(isinstance(v, np.ndarray) and v.dtype == np.float64 for v in ts.values())
    # A row every 10 steps of dt = 2e-3 s and one at t = 0: 0, 0.02, ..., 0.1.
    np.testing.assert_allclose(ts["t"], np.linspace(0, 0.1, 6), atol=1e-12)
    assert np.all(ts["v_wave"][1:] == 0.03)
    assert result.summary["scenario"]["liquid"]["viscosity"] == 7.85e-2
    assert result.summary["simulated_seconds"] == pytest.approx(0.1)
    assert result.summary["error"] is None
    assert result.decisions is None
    # The same run into a directory: the files the command line writes, the same numbers.
    kept = peristalsis.run("healthy-low-fast", duration=0.1, viscosity=7.85e-2, wave__speed=0.03, out=tmp_path)
    assert (tmp_path / "timeseries.csv").exists() and (tmp_path / "summary.json").exists()
    for k in ts:
        np.testing.assert_array_equal(ts[k], kept.timeseries[k])


def test_run_from_a_dict():
    s = peristalsis.load_scenario("healthy-low-fast")
    s["duration"] = 0.04
    s["wave"] = {"control": "ramp", "ramp_from": 0.0, "ramp_to": 0.02, "ramp_duration": 0.04}
    ts = peristalsis.run(s).timeseries
    assert ts["v_wave"][-1] == pytest.approx(0.02 * (0.04 - 2e-3) / 0.04, rel=1e-9)


@pytest.mark.parametrize(
    "overrides, field",
    [
        (dict(viscosity=-1.0), "liquid.viscosity"),
        (dict(wave__speed=5.0), "wave.speed"),
        (dict(liquid__viscosity="thick"), "liquid.viscosity"),
        (dict(wave__speeed=0.01), "speeed"),
        (dict(duration=-2.0), "duration"),
    ],
)
def test_bad_overrides_name_the_field(overrides, field):
    with pytest.raises(ValueError, match=field):
        peristalsis.run("healthy-low-fast", **overrides)


def test_missing_files_are_os_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.json"):
        peristalsis.load_policy(tmp_path / "nothing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(ValueError, match="bad.json"):
        peristalsis.load_policy(bad)


def test_frame():
    pd = pytest.importorskip("pandas")
    result = peristalsis.run("healthy-low-fast", duration=0.04, frame=True)
    assert isinstance(result.timeseries, pd.DataFrame)
    assert list(result.timeseries.columns)[:2] == ["t", "v_wave"]


def test_policy_in_python_acts_as_in_rust(tmp_path):
    """A policy file evaluated on the environment's observations from Python takes the
    decisions the Rust controller takes in a run of the same set-up."""
    policy = peristalsis.initial_policy("training-fast", "stretch", seed=4)
    path = tmp_path / "policy.json"
    policy.save(path)
    policy = peristalsis.load_policy(path)
    assert policy.perception == "stretch" and policy.inputs == 20
    # The run: the training scenario at one viscosity, greedy decisions every 0.1 s.
    run = peristalsis.run(
        "training-fast", duration=1.0, policy=path, viscosity=7.85e-2, settle=0.1, wave__greedy=True
    )
    rust_actions = run.decisions["action"].astype(int).tolist()
    # The same episode in the Gymnasium environment, the policy acting from Python.
    env = peristalsis.make_env("channel-2d", viscosity=7.85e-2, settle=0.1, episode_duration=1.0)
    obs, _ = env.reset(seed=0)
    actions = []
    while True:
        a = policy.act(obs)
        actions.append(a)
        obs, _, terminated, truncated, info = env.step(a)
        if terminated or truncated:
            break
    assert actions == rust_actions[: len(actions)]
    assert len(actions) == 10
    np.testing.assert_allclose(policy.probabilities(obs).sum(), 1.0, rtol=1e-12)
    # A pooled policy takes any sensor count; the SB3-style predict.
    assert policy.probabilities(np.zeros((4, 250))).shape == (4, 3)
    assert policy.predict(obs)[0] in (0, 1, 2)
