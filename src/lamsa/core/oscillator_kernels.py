"""Compiled piece-by-piece propagation of oscillators under a piecewise-linear force
(beyond the paper; the loop of :func:`lamsa.core.oscillator._piecewise_linear`).

The latch's hand-over (lamsa.core.latch, docs/latch.md) propagates ~100 quasi-static
shell modes through force tables of thousands of pieces; in numpy that was ~0.25 s a
run, most of the ``latch_zone`` figure's remaining cost (issue 20).  :func:`piece_states`
evaluates the same responses for every piece and mode in one compiled call: for an
under-damped mode in their real form e^{-c h/2} (cos, sin)(w h) (one exp, sin and cos
instead of complex exponentials), otherwise the formulas of ``free_response`` (the stable
divided difference of ``_dd1``, complex expm1 as numpy computes it);
tests/test_reprospeed.py compares it with the numpy loop (equal to rounding).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["piece_states"]


@njit(cache=True)
def _expm1_over(z):
    """(exp(z) - 1)/z, 1 at 0; complex expm1 by numpy's formula (npy_cexpm1)."""
    if z == 0:
        return 1.0 + 0.0j
    x, y = z.real, z.imag
    a = math.sin(0.5 * y)
    e = complex(math.expm1(x) * math.cos(y) - 2.0 * a * a, math.exp(x) * math.sin(y))
    return e / z


@njit(cache=True)
def piece_states(ts, fs, slopes, k, c, r1, r2):
    """States (y, v) at the start of every piece, shape (len(ts), len(k)): y(0) = 1,
    v(0) = 0, forcing k (fs[i] + slopes[i] s) on piece i (``_propagate_linear``)."""
    npiece = ts.size
    nk = k.size
    ys = np.empty((npiece, nk))
    vs = np.empty((npiece, nk))
    for m in range(nk):
        ys[0, m] = 1.0
        vs[0, m] = 0.0
    for m in range(nk):
        km, cm = k[m], c[m]
        a1, a2 = r1[m], r2[m]
        # _dd1's ordering: base on the node of larger real part
        if a1.real > a2.real:
            lo, hi = a2, a1
        else:
            lo, hi = a1, a2
        shift = cm / km
        w2 = km - 0.25 * cm * cm
        under = w2 > 0
        w = math.sqrt(w2) if under else 0.0
        for i in range(npiece - 1):
            h = ts[i + 1] - ts[i]
            if under:
                # under-damped: the real form of the same responses (r = -c/2 +- i w):
                # phi1 = e^{-c h/2} sin(w h)/w, phi0 = e^{-c h/2}(cos + (c/2) sin/w)
                e = math.exp(-0.5 * cm * h)
                sn, cs = math.sin(w * h), math.cos(w * h)
                phi1 = e * sn / w
                dphi1 = e * (cs - 0.5 * cm * sn / w)
                phi0 = e * (cs + 0.5 * cm * sn / w)
            else:
                phi1c = h * np.exp(hi * h) * _expm1_over((lo - hi) * h)
                e2 = np.exp(a2 * h)
                phi1 = phi1c.real
                dphi1 = (a1 * phi1c + e2).real
                phi0 = (e2 - a2 * phi1c).real
            dphi0 = -km * phi1
            a, b = fs[i], slopes[i]
            dy = ys[i, m] - (a - b * shift)
            dv = vs[i, m] - b
            ys[i + 1, m] = a + b * (h - shift) + dy * phi0 + dv * phi1
            vs[i + 1, m] = b + dy * dphi0 + dv * dphi1
    return ys, vs
