"""JSON text for the Rust side: NumPy scalars and arrays become plain numbers and lists."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np


def _plain(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, tuple):
        return list(value)
    raise TypeError(f"{value!r} ({type(value).__name__}) cannot be passed to peristalsis")


def dumps(value: Any) -> str:
    """``value`` as JSON text; NaN and infinities are refused (no Rust field takes them)."""
    return json.dumps(value, default=_plain, allow_nan=False)
