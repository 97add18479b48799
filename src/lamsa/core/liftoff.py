"""First zero of a reaction force, with a certificate that no earlier zero was skipped.

Beyond the paper (which finds roots with Chebfun, SI "Phase diagram"): a sign-change
scan of samples misses a root where R dips below zero between two samples.  Here
every interval [a, b] between evaluations is *cleared* only when the Lipschitz bound
L (sup |R'| on [a, inf)) proves R > 0 on it,

    min_[a,b] R >= (R(a) + R(b) - L (b - a)) / 2 > 0,

otherwise it is bisected.  The first interval that cannot be cleared and holds a
non-positive value brackets the first root, which is then polished with Brent's method
(:func:`lamsa.core._brent.brentq`, not scipy.optimize: its import alone costs more than a
jump, issue 20).
The caller supplies f (vectorised), the bound L(t) and a window; certificates of
"no root after the window" are model specific (see :mod:`lamsa.core.shell.jump`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._brent import brentq

__all__ = ["RootSearch", "first_zero"]


@dataclass(frozen=True)
class RootSearch:
    """Outcome of :func:`first_zero` on a window [t0, t1].

    Attributes
    ----------
    found : bool
        A point with f <= 0 was found (``t_root`` is the first zero).
    t_root : float
        First zero (nan if none in the window).
    t_cleared : float
        Every t in [t0, t_cleared] is proven to have f(t) >= ``lower_bound`` > 0.
    lower_bound : float
        Proven lower bound of f over the cleared intervals proven above ``floor``
        (intervals from ``t_low`` on are only proven positive).
    t_low : float
        First time whose interval could not be proven above ``floor`` (nan if none):
        f > floor is proven on [t0, t_low).
    min_local : float
        Smallest sampled local minimum of f before the root (nan if none).
    min_sample : float
        Smallest sampled value before the root.
    t_min_local : float
        Time of ``min_local`` (nan if none).
    n_evals : int
        Number of function evaluations.
    graze : bool
        Bisection reached ``t_graze`` without clearing or finding a negative value:
        f touches ~0 there (a grazing contact), reported as the root.
    """

    found: bool
    t_root: float
    t_cleared: float
    lower_bound: float
    t_low: float
    min_local: float
    min_sample: float
    n_evals: int
    graze: bool
    t_min_local: float = math.nan


def first_zero(
    f: Callable[[np.ndarray], np.ndarray],
    lipschitz: Callable[[float], float],
    t0: float,
    t1: float,
    *,
    h0: float,
    floor: float = 0.0,
    t_graze: float = 1e-13,
    xtol: float = 1e-14,
    block: int = 512,
    h_max: float | None = None,
    h_rel: float = 0.0,
    max_evals: int = 50_000_000,
) -> RootSearch:
    """Certified search for the first t in [t0, t1] with f(t) <= 0.

    Parameters
    ----------
    f : callable
        Vectorised function of time; f(t0) > 0 is expected.
    lipschitz : callable
        L(t_a) >= sup over t >= t_a of |f'(t)|; must be non-increasing in t_a.
    h0 : float
        Initial sampling step; steps grow where f is large compared with L h, up to
        max(h_max, h_rel t) (``h_rel`` > 0 lets late, smooth stretches be crossed in a
        number of steps that grows with log t only; the certificate does not depend on it).
    floor : float
        Intervals whose proven lower bound is <= floor are remembered: the last run of
        them before the root gives ``t_low`` (use the truncation bound of f here).
    """
    n_evals = 0
    t = float(t0)
    ft = float(f(np.array([t]))[0])
    n_evals += 1
    if ft <= 0:
        return RootSearch(True, t, t, -math.inf, t, math.nan, ft, n_evals, False)
    lb_min = math.inf
    t_low = math.nan
    min_local = math.inf
    min_sample = ft
    prev2, prev1 = math.nan, ft  # for local minima of samples
    tprev1 = t
    t_min_local = math.nan
    h_max = h_max if h_max is not None else (t1 - t0)
    h = h0

    def outcome(found, root, cleared, graze):
        return RootSearch(found, root, cleared, lb_min, t_low, _nan(min_local), min_sample,
                          n_evals, graze, t_min_local)

    def note_sample(tv, val):
        nonlocal prev2, prev1, tprev1, min_local, min_sample, t_min_local
        if prev1 < prev2 and prev1 <= val and prev1 < min_local:
            min_local, t_min_local = prev1, tprev1
        prev2, prev1, tprev1 = prev1, val, tv
        min_sample = min(min_sample, val)

    while t < t1 and n_evals < max_evals:
        L = max(lipschitz(t), 1e-300)
        # step: where f is large compared with L h the interval clears at once
        h = min(max(h0, 0.5 * ft / L), max(h_max, h_rel * t))
        ts = t + h * np.arange(1, block + 1)
        ts = ts[ts < t1]
        ts = np.append(ts, t1) if ts.size < block else ts
        fs = np.asarray(f(ts), dtype=float)
        n_evals += ts.size
        a, fa = t, ft
        for b, fb in zip(ts, fs):
            stack = [(b, fb)]
            while stack:
                b_, fb_ = stack[-1]
                if fb_ <= 0:
                    if b_ - a <= max(xtol, 4e-16 * abs(b_)) * 64:
                        root = _polish(f, a, b_, fa, fb_, xtol)
                        return outcome(True, root, a, False)
                    m = 0.5 * (a + b_)
                    fm = float(f(np.array([m]))[0])
                    n_evals += 1
                    if fm <= 0:
                        stack[-1] = (m, fm)  # the first root is in [a, m]
                    else:
                        stack.append((m, fm))
                    continue
                # L was evaluated at the block start <= a and is non-increasing in time
                lb = 0.5 * (fa + fb_ - L * (b_ - a))
                # clear when f > floor is proven; an interval touching the floor (f(a) or
                # f(b) <= floor, e.g. the final descent) is cleared with f > 0 proven only
                if lb > floor or (lb > 0 and min(fa, fb_) <= floor):
                    if lb > floor:
                        lb_min = min(lb_min, lb)
                    elif math.isnan(t_low):
                        t_low = a  # first interval not proven above the floor
                    stack.pop()
                    note_sample(b_, fb_)
                    a, fa = b_, fb_
                    continue
                if b_ - a < t_graze * max(1.0, abs(a)):
                    if stack[0][1] <= 0:  # a negative value lies ahead: a is at the root
                        root = _polish(f, a, stack[0][0], fa, stack[0][1], xtol)
                        return outcome(True, root, a, False)
                    # cannot clear and no negative value: f ~ 0 here (grazing touch)
                    return outcome(True, a, a, True)
                m = 0.5 * (a + b_)
                fm = float(f(np.array([m]))[0])
                n_evals += 1
                stack.append((m, fm))
        t, ft = a, fa
    return outcome(False, math.nan, t, False)


def _nan(x: float) -> float:
    return math.nan if math.isinf(x) else x


def _polish(f, a, b, fa, fb, xtol) -> float:
    if fb == 0:
        return b
    # (until issue 20 this called scipy's brentq with rtol=4e-16, below scipy's smallest
    # 4 eps: it raised ValueError every time and the unpolished end b was returned)
    try:
        return brentq(lambda t: float(f(np.array([t]))[0]), a, b, xtol=xtol,
                      rtol=4 * 2.220446049250313e-16)
    except ValueError:  # pragma: no cover - bracket is a sign change by construction
        return b
