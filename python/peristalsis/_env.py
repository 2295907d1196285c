"""The training environment as a Gymnasium environment."""

from __future__ import annotations

from typing import Any, Optional, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from ._json import dumps

#: The options :func:`make_env` accepts.
ENV_OPTIONS: tuple[str, ...] = tuple(_core.ENV_OPTIONS)


class PeristalsisEnv(gym.Env):
    """The environment ``peristalsis train`` trains on, one decision per step.

    * **action** ``Discrete(3)``: 0 = increase, 1 = keep, 2 = decrease the wave speed v_WAVE
      by Δv (clamped to the scenario's [speed_min, speed_max]);
    * **observation** ``Box(-inf, inf, (n,), float64)``: the receiving segment's radial
      strains, each over 0.05 (the scale the policy network's first layer sees), or the
      omniscient inputs (position over ΔL, v_COM over 0.01 m/s);
    * **reward** the luminal centre of mass's axial displacement during the decision over the
      episode duration, m/s, so an episode's return is its v_COM (the Rust environment's);
    * **terminated** when the physics guard trips (a leak, a runaway, a density error: the
      state cannot go on), **truncated** when the episode's time runs out;
    * **info** ``time`` (s), ``strain`` (ε, the mean receiving-segment strain), ``v_wave``
      and ``v_com`` (the decision's COM displacement over the decision interval), m/s,
      ``viscosity`` (Pa·s) and ``guard_trip`` (the guard's message, or ``None``).

    ``reset(seed=s)`` gives the same episode for the same ``s``: the physics is deterministic
    and the episode's random draws (a viscosity range, an initial speed range) derive from
    ``s``. Without a seed, the episode seed is drawn from ``self.np_random``.
    """

    metadata = {"render_modes": []}

    def __init__(self, scene: str = "channel-2d", **options: Any) -> None:
        super().__init__()
        self._core = _core.Environment(scene, dumps(options))
        self.scene = scene
        self.options = dict(options)
        n = self._core.observation_size
        self.observation_space = spaces.Box(low=-np.inf, high=np.inf, shape=(n,), dtype=np.float64)
        self.action_space = spaces.Discrete(3)
        #: Episode duration after settling, s, and time between decisions, s.
        self.episode_duration: float = self._core.episode_duration
        self.decision_interval: float = self._core.decision_interval

    @property
    def normalisation(self) -> tuple[np.ndarray, np.ndarray]:
        """``(offset, scale)`` per observation value: obs = (x - offset) / scale."""
        return self._core.normalisation

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if options:
            raise ValueError(
                f"reset options {sorted(options)}: not supported (pass episode options to make_env)"
            )
        if seed is not None:
            episode_seed = int(seed) % 2**64
        else:
            episode_seed = int(self.np_random.integers(0, 2**63))
        return self._core.reset(episode_seed)

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        return self._core.step(int(action))

    def reference_episode(self, seed: int, actions: list[int]) -> dict[str, Any]:
        """The episode of ``seed`` under ``actions`` run by the Rust environment alone (as the
        Rust trainer runs it), with the Rust flags and unscaled observations: for tests."""
        return self._core.reference_episode(int(seed) % 2**64, [int(a) for a in actions])

    def __repr__(self) -> str:
        return f"PeristalsisEnv(scene={self.scene!r}, options={self.options!r})"


def make_env(scene: str = "channel-2d", **options: Any) -> PeristalsisEnv:
    """The training environment of ``scene`` as a :class:`gymnasium.Env`.

    ``scene``: ``"channel-2d"`` (the 2D channel, preset ``training-fast``), ``"paper-3d"``
    (the paper's scene, preset ``training``), ``"lumen-3d"``, ``"coarse-3d"`` (the channel's
    set-up on those tubes, as ``peristalsis train --scene``), ``"calibrated"`` (the
    reduced-order model of the paper's scene fitted by ``peristalsis calibrate``, as
    ``peristalsis train --scene calibrated``; needs ``calibration``), or any policy scenario
    (preset name or file).

    Options (defaults: the paper's training protocol):

    * ``viscosity``: Pa·s, a number, or ``(lo, hi)`` drawn log-uniformly per episode
      (default ``(7.8e-3, 7.8e-1)``, the training range); each in (0, 100];
    * ``initial_speed``: m/s, a number or ``(min, max)`` drawn uniformly per episode on the
      Δv grid (default 0, from rest); in [speed_min, speed_max] = [0, 0.1];
    * ``inflammation``: the degree φ in % (perceived strain ε/(1 - φ/100)), or a dict
      ``{"degree": φ, "region": [x0, x1], "onset": t}``; φ in [0, 100); default none;
    * ``episode_duration`` s (default 5, in (0, 1e6]), ``decision_interval`` s (default 0.1,
      in (0, episode_duration]), ``delta_v`` m/s (default 1e-3, in (0, 1]);
    * ``perception``: ``"stretch"`` (default), ``"omniscient"`` or ``"omniscient-motion"``;
    * ``settle``: s of settling before each episode's clock starts (default the scenario's, 0.5).
    * ``calibration``: path of a calibration file (``peristalsis calibrate --out FILE``); the
      ``calibrated`` scene only, which also needs ``decision_interval`` equal to the file's
      (0.1 s) and has no ``inflammation``, ``settle`` or perception but stretch.

    A bad option raises ``ValueError`` naming it and its valid range.
    """
    return PeristalsisEnv(scene, **options)
