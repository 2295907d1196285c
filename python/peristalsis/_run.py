"""Scenario runs as arrays."""

from __future__ import annotations

import json
import os
from typing import Any, NamedTuple, Optional, Union

import numpy as np

from . import _core
from ._json import dumps
from ._policy import Policy

ScenarioLike = Union[str, "os.PathLike[str]", dict]


class RunResult(NamedTuple):
    """What :func:`run` returns."""

    #: One array per column of ``timeseries.csv`` (``t``, ``v_wave``, ``v_com``, ``strain``,
    #: ...), or a ``pandas.DataFrame`` with those columns.
    timeseries: Any
    #: ``summary.json``: plateau values, whole-run v_COM, wall time, the guard's error.
    summary: dict[str, Any]
    #: ``decisions.csv`` (time, action, new speed, pooled input) when a policy steers the
    #: wave, else ``None``; a DataFrame like ``timeseries``.
    decisions: Any


def load_scenario(scenario: Union[str, "os.PathLike[str]"]) -> dict[str, Any]:
    """A scenario file or preset, parsed and validated, as a dict (the TOML's structure; pass
    it, edited, to :func:`run`)."""
    return json.loads(_core.load_scenario_json(os.fspath(scenario)))


def _set(tree: dict[str, Any], path: str, value: Any) -> None:
    keys = path.replace("__", ".").split(".")
    node = tree
    for k in keys[:-1]:
        child = node.get(k)
        if not isinstance(child, dict):
            child = {}
            node[k] = child
        node = child
    node[keys[-1]] = value


def _frame(columns: Optional[dict[str, np.ndarray]]) -> Any:
    if columns is None:
        return None
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("frame=True needs pandas (pip install pandas)") from e
    return pd.DataFrame(columns)


def run(
    scenario: ScenarioLike,
    duration: Optional[float] = None,
    *,
    policy: Union[str, "os.PathLike[str]", Policy, None] = None,
    out: Union[str, "os.PathLike[str]", None] = None,
    frame: bool = False,
    progress: bool = False,
    **overrides: Any,
) -> RunResult:
    """Runs a scenario as ``peristalsis run`` does and returns its time series and summary.

    * ``scenario``: a preset name, a scenario file, or a dict (:func:`load_scenario`);
    * ``duration``: simulated seconds after settling (default the scenario's);
    * ``policy``: the policy file (or :class:`Policy`) of a ``wave.control = "policy"`` scenario;
    * ``out``: a directory to keep every output in (CSV, summary, plots); default a
      temporary one, removed after (no plots then);
    * ``frame=True``: pandas DataFrames instead of dicts of arrays;
    * ``**overrides``: scenario fields by dotted path, ``.`` written ``__``:
      ``liquid__viscosity=7.85e-2``, ``wave__speed=0.03``, ``seed=3``. ``viscosity=`` is
      short for ``liquid__viscosity``.

    A field out of its range raises ``ValueError`` naming it and its valid range. The GIL is
    released while the run computes.
    """
    if isinstance(scenario, dict):
        tree = json.loads(dumps(scenario))
    else:
        tree = load_scenario(scenario)
    for key, value in overrides.items():
        _set(tree, "liquid.viscosity" if key == "viscosity" else key, json.loads(dumps(value)))
    policy_path: Optional[str] = None
    holder = None
    if isinstance(policy, Policy):
        import tempfile

        holder = tempfile.TemporaryDirectory()
        policy_path = os.path.join(holder.name, "policy.json")
        policy.save(policy_path)
    elif policy is not None:
        policy_path = os.fspath(policy)
    try:
        series, summary, decisions = _core.run(
            dumps(tree),
            duration=None if duration is None else float(duration),
            policy=policy_path,
            out=None if out is None else os.fspath(out),
            progress=progress,
        )
    finally:
        if holder is not None:
            holder.cleanup()
    summary = json.loads(summary)
    if frame:
        return RunResult(_frame(series), summary, _frame(decisions))
    return RunResult(series, summary, decisions)
