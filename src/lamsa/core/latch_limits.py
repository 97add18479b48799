"""Allowed ranges of the latch mechanism's groups (pure Python: the CLI checks them before
importing numpy; docs/limits.md "Latch mechanism").

Each entry: (low, high, low_open, allow_inf).  The reasons are in docs/limits.md.
"""

from __future__ import annotations

import math

from .limits import check_range

__all__ = ["RANGES", "MAX_SAMPLES", "check"]

#: largest number of output samples t_max/dt (each costs ~0.1-0.3 ms)
MAX_SAMPLES = 200_000

RANGES = {
    "latch mass": (5e-2, 1e4, False, True),
    "friction": (0.0, 10.0, False, False),
    "motor force": (0.0, 1e3, False, False),
    "motor speed": (1e-3, 1e3, False, True),
    "latch speed": (0.0, 1e3, False, False),
    "latch radius": (1e-3, 1e2, False, False),
    "runway": (0.0, 10.0, False, False),
    "latch width": (1e-3, 1e2, False, False),
    "damping": (0.0, 100.0, False, False),
    "mass ratio": (0.0, 1e6, False, False),
    "massspring beta": (1.0, 1e6, True, False),
    "shell beta": (5.0 / 48.0, 1e6, True, False),
    "modes": (1, 9, False, False),
    "free modes": (1, 1001, False, False),
    "time step dt": (1e-5, 1.0, False, False),
    "t_max": (0.0, 100.0, True, False),
    "curvature": (1e-3, 6.0, False, False),
    "segments": (8, 128, False, False),
}


def check(name: str, value) -> float:
    """``value`` inside RANGES[name] (inf where allowed), else ValueError naming both."""
    lo, hi, lo_open, allow_inf = RANGES[name]
    if allow_inf and isinstance(value, (int, float)) and value == math.inf:
        return math.inf
    return check_range(name, value, lo, hi, lo_open=lo_open)
