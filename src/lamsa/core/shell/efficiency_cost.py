"""A cost model of the efficiency curves, for the limits of ``lamsa efficiency`` (beyond the paper).

Pure Python (math only), so the command line can estimate a run's cost before it imports
anything heavy (docs/limits.md).  The model is meant to over-estimate, not to predict.
"""

from __future__ import annotations

import math

from ..limits import SERIES_MODES_MAX

__all__ = ["column_cost", "grid_cost", "boundary_cost", "bisect_jump_cost", "series_modes",
           "COST_PER_CURVE_S"]

# A cost model of one column solve, for the limits of `lamsa efficiency` (docs/limits.md):
# CPU seconds measured on one core of the 2-core reference machine (docs/efficiency.md),
# rounded up.  The 'converged' policy needs N ~ (pi^3 tau rtol)^(-1/2) modes and the march
# costs a few microseconds per mode and step near the root; a long release (tau >> 1)
# marches for ~tau log(1/q); over-damped columns (H >= 2 pi^2) are solved by jump(), beta by
# beta (measured 0.05-0.1 s at tau 1e-3..10, 1.5 s at 1e-5 and 0.9 s at tau = 100, H = 1e4).
#: fixed cost of a column [s]
COST_COLUMN_S = 3e-3
#: per mode of the series [s]
COST_PER_MODE_S = 4e-6
#: per unit of tau (the length of the march) [s]
COST_PER_TAU_S = 5e-5
#: jump() per beta in an over-damped column: fixed, per mode, per unit of tau [s]
COST_JUMP_S, COST_JUMP_PER_MODE_S, COST_JUMP_PER_TAU_S = 0.05, 2.5e-5, 5e-3
#: one jump() solve of the reference path (--method jump), under-damped: its certified
#: lift-off costs ~ N^2 (measured 15 s at N = 6e4, tau = 1e-5; 2.1 s at 1.9e4; 0.2 s at 6e3):
#: fixed, per mode squared, per unit of tau [s]
COST_POINT_S, COST_POINT_PER_MODE2_S, COST_POINT_PER_TAU_S = 0.1, 5e-9, 5e-3
#: the instantaneous release (tau = 0): the filtered series, ~20-35 s a beta (docs/limits.md)
COST_TAU0_S = 35.0


#: per curve: the pessimal search (smooth minima) and the re-derived predictions [s]
COST_PER_CURVE_S = 0.2
#: rtol of the cost model when none is given (jump.DEFAULT_RTOL, not imported: pure Python)
_RTOL = 1e-6


def series_modes(tau: float, rtol: float = _RTOL, modes="converged") -> float:
    """Modes of the series at tau > 0: an explicit count as given (``--modes N``), the
    paper's ceil(sqrt(2/(pi tau))) (SI "Phase diagram"), or the 'converged' policy's
    ~ (pi^3 tau rtol)^(-1/2); at most ``SERIES_MODES_MAX``.  Beyond the paper."""
    if isinstance(modes, str) and modes.strip().isdigit():
        modes = int(modes)
    if isinstance(modes, int) and not isinstance(modes, bool):
        n = float(modes)
    elif tau <= 0:  # the instantaneous release: no finite count (costed apart, COST_TAU0_S)
        n = float(SERIES_MODES_MAX)
    elif modes == "paper":
        n = math.ceil(math.sqrt(2.0 / (math.pi * tau)))
    else:
        n = math.sqrt(1.0 / (math.pi**3 * tau * rtol))
    return min(max(n, 1.0), float(SERIES_MODES_MAX))


def column_cost(tau: float, H: float, n_beta: int, rtol: float = _RTOL,
                method: str = "columns", modes="converged") -> float:
    """Modelled CPU seconds of one column solve of ``n_beta`` betas at (tau, H) with the
    series of ``modes`` (:func:`series_modes`).

    ``method='jump'``: the reference path, one jump() solve per beta and point (costed as
    an over-damped column).  Beyond the paper (constants above)."""
    if tau <= 0:
        return COST_TAU0_S * n_beta
    n = series_modes(tau, rtol, modes)
    over = n_beta * (COST_JUMP_S + COST_JUMP_PER_MODE_S * n + COST_JUMP_PER_TAU_S * tau)
    if method == "jump":
        point = COST_POINT_S + COST_POINT_PER_MODE2_S * n * n + COST_POINT_PER_TAU_S * tau
        return max(over, n_beta * point)
    if H * H / 4.0 >= math.pi**4:
        return over
    return COST_COLUMN_S + COST_PER_MODE_S * n + COST_PER_TAU_S * tau


def grid_cost(taus, Hs, n_beta: int, rtol: float = _RTOL, method: str = "columns",
              modes="converged") -> float:
    """Modelled CPU seconds of the initial grid (every tau x every H, all betas) plus the
    per-curve work: the estimate a run is refused on (docs/limits.md)."""
    taus = [float(t) for t in taus]
    total = 0.0
    cache: dict[bool, float] = {}
    for H in Hs:
        over = method == "jump" or float(H) ** 2 / 4.0 >= math.pi**4
        if over not in cache:
            cache[over] = sum(column_cost(t, float(H), n_beta, rtol, method, modes)
                              for t in taus)
        total += cache[over]
    return total + COST_PER_CURVE_S * n_beta * len(list(Hs))


#: edges (changes of jump / no jump along tau) costed per beta by :func:`boundary_cost`:
#: the boundary and one more (a jumping window below it); more are paid as they come
BOUNDARY_EDGES_PER_BETA = 2
#: probes of one bisection step where the march applies: the midpoint, then the two quarter
#: points where it is open (lamsa.sweep.boundary)
BISECT_PROBES = 3
#: jump() calls per edge where the march leaves all three probes open (an undamped graze at
#: large beta: 2-9 s each near tau ~ 2000, measured); lamsa.sweep.BISECT_JUMP_MAX is this
BISECT_JUMP_MAX = 4
#: modelled seconds of the jump() calls of one such edge: a call that would exceed them is
#: not made, the edge's bracket stays as it is (lamsa.sweep.boundary) [s]
BISECT_JUMP_BUDGET_S = 40.0
#: jump() at a point of an over-damped edge (the bisection converges onto the graze of the
#: edge, where jump() samples ~1000 full evaluations at ~0.33 us per mode: measured 1.3 s
#: at 4000-5700 modes, H = 24, beta = 1e-6, tau ~ 3e-3, load ~3): fixed, per mode [s]
COST_EDGE_JUMP_S, COST_EDGE_JUMP_PER_MODE_S = 0.05, 4e-4


def bisect_jump_cost(tau: float, H: float, rtol: float = _RTOL, modes="converged") -> float:
    """Modelled CPU seconds of one jump() call of the bisection (beyond the paper): the
    reference path's point cost where the march applies (:func:`column_cost` with
    ``method='jump'``), the over-damped edge cost otherwise."""
    if H * H / 4.0 >= math.pi**4:
        return COST_EDGE_JUMP_S + COST_EDGE_JUMP_PER_MODE_S * series_modes(tau, rtol, modes)
    return column_cost(tau, H, 1, rtol, method="jump", modes=modes)


def boundary_cost(taus, H: float, n_beta: int, tol: float, rtol: float = _RTOL,
                  modes="converged") -> float:
    """Modelled CPU seconds of ``lamsa.sweep.boundary``: the scan (one column of all betas
    per tau of ``taus``; where the march applies, a jump() per beta at both ends, the only
    scan points whose open betas go to jump()) and the bisection of ``BOUNDARY_EDGES_PER_BETA`` edges per beta
    (from the scan ratio down to relative width ``tol``), each point at the scan's dearest
    tau: where the march applies, ``BISECT_PROBES`` single-beta columns per step and
    ``BISECT_JUMP_MAX`` jump() calls per edge (at most ``BISECT_JUMP_BUDGET_S`` in all);
    over-damped, one jump() per step (:func:`bisect_jump_cost`).  The re-scans of a shell
    that still jumps at the top of the scan are not included.  Beyond the paper
    (docs/limits.md)."""
    taus = sorted(float(t) for t in taus)
    scan = sum(column_cost(t, H, n_beta, rtol, modes=modes) for t in taus)
    if H * H / 4.0 < math.pi**4:  # the two ends of the scan: open points go to jump()
        scan += n_beta * sum(bisect_jump_cost(t, H, rtol, modes) for t in (taus[0], taus[-1]))
    ratio = taus[-1] / taus[0] if len(taus) < 2 else taus[1] / taus[0]
    ratio = max(ratio, 1.0 + tol)
    steps = max(1, math.ceil(math.log2(math.log(ratio) / math.log1p(tol)))) \
        if ratio > 1.0 + tol else 0
    ends = (taus[0], taus[-1])
    if H * H / 4.0 >= math.pi**4:
        edge = steps * max(bisect_jump_cost(t, H, rtol, modes) for t in ends)
    else:
        dearest = max(column_cost(t, H, 1, rtol, modes=modes) for t in ends)
        jumps = min(BISECT_JUMP_MAX * max(bisect_jump_cost(t, H, rtol, modes) for t in ends),
                    BISECT_JUMP_BUDGET_S)
        edge = steps * BISECT_PROBES * dearest + (jumps if steps else 0.0)
    return scan + n_beta * BOUNDARY_EDGES_PER_BETA * edge
