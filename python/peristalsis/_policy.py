"""A policy trained in Rust, acting on the Gymnasium environment's observations."""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import numpy as np

from . import _core


class Policy:
    """A ``policy.json`` of ``peristalsis train``: the ENS-shaped network (or the omniscient
    one) on the observations of :class:`peristalsis.PeristalsisEnv`.

    It undoes the environment's scaling and evaluates the network as the Rust controller
    does, so its probabilities are those of a Rust run on the same state. A stretch
    (mean-pooled) policy takes observations of any sensor count: one trained on the channel
    acts on the paper scene.
    """

    def __init__(self, core: _core.Policy) -> None:
        self._core = core

    @property
    def perception(self) -> str:
        """``"stretch"``, ``"omniscient"`` or ``"omniscient-motion"``."""
        return self._core.perception

    @property
    def inputs(self) -> int:
        """The observation length it was trained on."""
        return self._core.inputs

    def probabilities(self, observation: Any) -> np.ndarray:
        """P(increase), P(keep), P(decrease): shape ``(3,)`` for one observation, ``(batch, 3)``
        for a batch."""
        obs = np.ascontiguousarray(observation, dtype=np.float64)
        if obs.ndim == 1:
            return self._core.probabilities(obs[np.newaxis, :])[0]
        if obs.ndim == 2:
            return self._core.probabilities(obs)
        raise ValueError(f"observation of shape {obs.shape}: need (n,) or (batch, n)")

    def act(
        self, observation: Any, deterministic: bool = True, rng: Optional[np.random.Generator] = None
    ) -> Union[int, np.ndarray]:
        """The action: the most probable (lowest index on ties, as Rust's greedy control), or
        sampled from the probabilities with ``rng`` when ``deterministic`` is false."""
        p = self.probabilities(observation)
        if deterministic:
            a = np.argmax(p, axis=-1)
        else:
            rng = rng if rng is not None else np.random.default_rng()
            u = rng.random(p.shape[:-1] + (1,))
            a = np.minimum((np.cumsum(p, axis=-1) <= u).sum(axis=-1), p.shape[-1] - 1)
        return int(a) if np.ndim(a) == 0 else a

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[Union[int, np.ndarray], Any]:
        """Stable-Baselines3's ``predict`` signature (``evaluate_policy`` takes this object)."""
        return self.act(observation, deterministic=deterministic), state

    def save(self, path: Union[str, os.PathLike]) -> None:
        """Writes the policy file (atomically)."""
        self._core.save(os.fspath(path))

    def __repr__(self) -> str:
        return repr(self._core)


def load_policy(path: Union[str, os.PathLike]) -> Policy:
    """Reads a policy file (``policy.json`` of ``peristalsis train``). A missing file raises
    ``FileNotFoundError``, a corrupt one ``ValueError``; both name the file."""
    return Policy(_core.Policy.load(os.fspath(path)))


def initial_policy(scenario: str = "training-fast", perception: str = "stretch", seed: int = 1) -> Policy:
    """The untrained network ``peristalsis train --seed SEED`` starts from on ``scenario`` (a
    training preset or file): Glorot-initialised from ``seed``, with the perception's input
    scaling. A baseline, and a policy file for tests."""
    return Policy(_core.Policy.initial(scenario, perception, int(seed)))
