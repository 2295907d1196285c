"""peristalsis: intestinal peristalsis (SPH chyme, lattice-spring wall, an ENS-shaped network
steering the wave) from Python.

* :func:`make_env` -- the training environment of ``peristalsis train`` as a
  :class:`gymnasium.Env` (``Discrete(3)`` actions, the stretch inputs as a ``Box``).
* :func:`run` -- a scenario or preset run, its time series as NumPy arrays (or a pandas
  DataFrame) and its summary as a dict.
* :func:`presets`, :func:`load_scenario` -- the shipped scenarios, scenarios as dicts.
* :func:`load_policy` -- a policy trained in Rust, acting on the environment's observations.

The computation is Rust (the ``peristalsis._core`` extension); every call that computes
releases the GIL. See docs/python.md.
"""

import gymnasium

from ._core import __version__, presets
from ._env import ENV_OPTIONS, PeristalsisEnv, make_env
from ._policy import Policy, initial_policy, load_policy
from ._run import RunResult, load_scenario, run

gymnasium.register(id="peristalsis/Peristalsis-v0", entry_point="peristalsis._env:PeristalsisEnv")

__all__ = [
    "ENV_OPTIONS",
    "PeristalsisEnv",
    "Policy",
    "RunResult",
    "__version__",
    "initial_policy",
    "load_policy",
    "load_scenario",
    "make_env",
    "presets",
    "run",
]
