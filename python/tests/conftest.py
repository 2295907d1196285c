"""Small, short scenes: every environment here settles for 0 s and decides every few steps,
so the suite runs in seconds."""

import warnings

import pytest

#: 3D tubes: one decision = 2 physics steps (dt = 2e-3 s), five decisions an episode.
TUBE = dict(viscosity=7.85e-2, episode_duration=0.02, decision_interval=0.004, settle=0.0)
#: The channel: one decision = 5 steps, eight decisions, a short settle.
CHANNEL = dict(viscosity=7.85e-2, episode_duration=0.08, decision_interval=0.01, settle=0.02)


def small(scene: str) -> dict:
    return dict(CHANNEL if scene == "channel-2d" else TUBE)


@pytest.fixture(autouse=True)
def _quiet_unbounded_box():
    # check_env warns that the observation Box is unbounded: the strains are (no bound holds
    # for every scene), so the warning is expected.
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value.*")
        warnings.filterwarnings("ignore", message=".*not having a spec.*")
        yield
