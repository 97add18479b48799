"""Compiled right-hand side of the shell's latch contact phase (beyond the paper).

The contact ODE of :mod:`lamsa.core.latch` (docs/latch.md) is integrated by scipy's
DOP853 with ~1e4 right-hand-side calls per run; on the 7 modes of a shell each call is a
dozen tiny numpy operations, so the interpreter's overhead dominated (issue 20: the
``latch_zone`` figure).  :func:`shell_rhs` evaluates the same formulas as
``lamsa.core.latch._Contact.rhs`` in one compiled call (tests/test_reprospeed.py compares
them); only the order of the two modal sums differs (rounding).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["shell_rhs", "GEOMETRY_CODES", "MOTOR_CODES"]

GEOMETRY_CODES = {"parabolic": 0, "circular": 1}
#: 0: no motor force (a given latch speed); 1: constant force; 2: linear force-velocity
MOTOR_CODES = {"speed": 0, "constant": 1, "linear": 2}


@njit(cache=True)
def shell_rhs(y, nd, w, k, c, hold, wsum, y0, C, gain, mu, gkind, D, R, xe, xcap,
              mkind, mforce, mspeed):
    """dy/dT of the state [g(nd), v(nd), X, V, W_m, W_f, D] (docs/latch.md)."""
    X = y[2 * nd]
    V = y[2 * nd + 1]
    xi = max(min(X, xe) - D, 0.0)
    if gkind == 0:
        h = 0.5 * xi * xi / R
        p = xi / R
    else:
        h = xi * xi / (R + math.sqrt(max(R * R - xi * xi, 0.0)))
        xs = min(xi, xcap)
        p = xs / math.sqrt(R * R - xs * xs)
    wg = 0.0
    for i in range(nd):
        wg += w[i] * y[i]
    u_low = hold * (wsum - wg)
    f = 1.0 - ((h - y0) - u_low) / C
    if mkind == 0:
        m = 0.0
    elif mkind == 1:
        m = mforce
    else:
        m = mforce * max(0.0, 1.0 - V / mspeed)
    out = np.empty(2 * nd + 5)
    pd = 0.0
    for i in range(nd):
        vi = y[nd + i]
        out[i] = vi
        out[nd + i] = k[i] * (f - y[i]) - c * vi
        pd += w[i] * (vi * vi / k[i])
    out[2 * nd] = V
    out[2 * nd + 1] = gain * (f * ((p - mu) / (1.0 + mu * p)) + m)
    out[2 * nd + 2] = hold * m * V
    out[2 * nd + 3] = hold * mu * f * V * (1.0 + p * p) / (1.0 + mu * p)
    out[2 * nd + 4] = hold * hold * c * pd
    return out
