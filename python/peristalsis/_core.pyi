"""Type stubs of the native module ``peristalsis._core`` (Rust, PyO3)."""

from typing import Any, Optional

import numpy as np
import numpy.typing as npt

__version__: str
ENV_OPTIONS: list[str]

class Environment:
    """The training environment of ``peristalsis train`` for one scene (see
    :class:`peristalsis.PeristalsisEnv`, which wraps it)."""

    def __init__(self, scene: str, options: str) -> None:
        """``options``: a JSON object of the :func:`peristalsis.make_env` options."""
    def reset(self, seed: int) -> tuple[npt.NDArray[np.float64], dict[str, Any]]:
        """Starts an episode; returns the scaled observation and the info dict."""
    def step(self, action: int) -> tuple[npt.NDArray[np.float64], float, bool, bool, dict[str, Any]]:
        """One decision; Gymnasium's ``(obs, reward, terminated, truncated, info)``."""
    def reference_episode(self, seed: int, actions: list[int]) -> dict[str, Any]:
        """The episode of ``seed`` under ``actions`` through the Rust environment alone."""
    @property
    def observation_size(self) -> int: ...
    @property
    def normalisation(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    @property
    def scene(self) -> str: ...
    @property
    def episode_duration(self) -> float: ...
    @property
    def decision_interval(self) -> float: ...

class Policy:
    """A trained policy network (``policy.json``)."""

    @staticmethod
    def load(path: str) -> Policy: ...
    @staticmethod
    def initial(scenario: str, perception: str, seed: int) -> Policy:
        """The network ``peristalsis train`` starts from."""
    def probabilities(self, observations: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """``(batch, 3)`` action probabilities of ``(batch, n)`` environment observations."""
    def save(self, path: str) -> None: ...
    @property
    def inputs(self) -> int: ...
    @property
    def perception(self) -> str: ...
    @property
    def num_actions(self) -> int: ...
    @property
    def pooled(self) -> bool: ...

def presets() -> list[str]:
    """Every preset name, in documentation order."""

def load_scenario_json(spec: str) -> str:
    """A scenario file or preset, validated, as JSON text."""

def run(
    scenario: str,
    duration: Optional[float] = None,
    policy: Optional[str] = None,
    out: Optional[str] = None,
    progress: bool = False,
) -> tuple[dict[str, npt.NDArray[np.float64]], str, Optional[dict[str, npt.NDArray[np.float64]]]]:
    """Runs a scenario (JSON text): ``(timeseries, summary JSON, decisions or None)``."""
