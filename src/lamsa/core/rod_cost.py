"""A cost model of the non-linear rod, for the limits of ``lamsa nonlinear`` and
``lamsa phase --model nonlinear`` (beyond the paper; docs/limits.md, docs/nonlinear.md).

Pure Python (math only, no allocation), so the command line can bound a run's cost before it
imports anything heavy.  The model is a worst case, not a prediction: every contact phase is
costed to its end ``t_max = 5 + 20 tau`` (as if the rod never lifted off) and every flight to
its cap of ``ROD_FLIGHT_STEPS_MAX`` steps.  A run that lifts off stops earlier, typically
after 1/20 - 1/80 of the contact steps (docs/nonlinear.md), so its measured cost is far
below the estimate; a run that does not lift off costs about the estimate.

A profiled rod (``thickness`` coefficients b_k, docs/profiled.md section 7) steps
``profile_step_factor`` times finer (bounded above from the coefficients alone), so its
steps are costed that many times over.
"""

from __future__ import annotations

import math

from .limits import ROD_FLIGHT_STEPS_MAX

#: thinnest allowed point of a thickness profile (lamsa.core.shell.profiled.MIN_THICKNESS,
#: not imported: numpy; tests/test_rod_cost.py checks they agree)
_MIN_THICKNESS = 0.02

__all__ = ["time_step", "contact_steps", "step_cost", "latched_cost", "run_cost",
           "map_cost", "profile_step_factor", "resolved_cost", "RESOLVED_SEGMENTS"]

#: the rod's time-step rule (lamsa.core.rod.default_time_step, not imported: numpy): dt =
#: DT_FRACTION * 0.5 / N^2, capped at tau / STEPS_PER_TAU (tests/test_rod_cost.py checks
#: both against the rod's own constants)
DT_FRACTION = 0.4
STEPS_PER_TAU = 40
#: the segment counts lamsa.core.rod.resolved_jump may try, coarsest first
#: (lamsa.core.rod.RESOLVED_SEGMENTS, not imported: numpy; tests/test_rod_cost.py checks)
RESOLVED_SEGMENTS = (32, 64, 128, 256)
#: levels of the error estimate (N, N/2, N/4, N/8; lamsa.core.rod.ERROR_LEVELS)
ERROR_LEVELS = 4

# CPU seconds per RATTLE step, a + b N, rounded up from measurements on one core of the
# 2-core reference machine at load average 11-12 (~7 other jobs), runs that do not lift off
# (K = 2, beta = 10, tau = 10, 320-20 000 steps): 1.9 us at N = 8, 2.8 at 16, 4.4 at 32,
# 8-11 at 64 (docs/nonlinear.md: 11-17 at load 7-10), 8-18 at 128, 13-27 at 256.
# Re-measured after the faster kernel (same runs, steps 2000 -> 8000 differenced, load ~4):
# 1.27 us at N = 8, 1.64 at 16, 2.6-2.7 at 32, 4.7 at 64, 6.6 at 96, 15-17 at 128, 23-25
# at 256: the model is 3.1-3.9x over up to N = 96 but only 2.0-2.3x at N = 128 (a step in
# the kernel's cost between 96 and 128), and CPU per step grows 1.5-2.3x from load 4 to the
# fuzz campaign's load 8-15 (the figures above); kept, so the estimate stays an upper bound
# at N = 128 under load (a tighter a + b N would not be, docs/limits.md).
#: fixed part of a step [s]
STEP_S = 2e-6
#: per segment and step [s]
STEP_PER_SEGMENT_S = 2.5e-7
# The latched state (Newton with continuation in K, dense (N+2)-square solves): measured
# 2-4 ms at N <= 64, 0.05-0.49 s at 128, 0.74-0.77 s at 256: c + d N^3, rounded up.
#: fixed part of a latched-state solve [s]
LATCHED_S = 1e-2
#: per segment cubed [s]
LATCHED_PER_SEGMENT3_S = 2.5e-7
#: extra per latched-state solve of a profiled rod [s]: its continuation measured 0.05-0.16 s
#: at N = 16 (uniform: 0.01), 0.02-0.52 s at N = 128, load average 8, rounded up
PROFILED_LATCHED_S = 0.3
#: one certified column solve of the linear reference of a map, per tau [s] (milliseconds)
LINEAR_PER_TAU_S = 2e-2


def profile_step_factor(thickness=()) -> float:
    """An upper bound of the factor by which a thickness profile t(X) = 1 + sum b_k
    cos(2 pi k X) shrinks the rod's time step (beyond the paper; docs/limits.md).

    The rod divides its step by max_j sqrt(B_j L_j/m_j) (``lamsa.core.rod.nonlinear_jump``):
    at an interior joint between edges of thickness a and b, B = (a^3 + b^3)/2 and
    m/L = (a + b)/2, so B L/m = a^2 - a b + b^2 <= max(a, b)^2 (the end nodes carry B = 1
    and half an edge: B L/m = 1/t_e).  Hence the factor is at most
    max(1, max t, 1/sqrt(min t)) <= max(1, 1 + sum |b_k|, 1/sqrt(t_min)); t_min is not
    known without numpy, but t >= 1 - sum |b_k| where that is positive, and a profile is
    refused below ``MIN_THICKNESS`` anyway, so 1/sqrt(t_min) <= 1/sqrt(MIN_THICKNESS)."""
    s = sum(abs(float(b)) for b in thickness)
    if not s:
        return 1.0
    lower = 1.0 - s
    thinnest = lower if lower > _MIN_THICKNESS else _MIN_THICKNESS
    return max(1.0, 1.0 + s, 1.0 / math.sqrt(thinnest))


def time_step(n_segments: int, tau: float, thickness=()) -> float:
    """The rod's default time step: 0.2/N^2, capped at tau/40 (as
    ``lamsa.core.rod.default_time_step``), divided by :func:`profile_step_factor` (a lower
    bound of a profiled rod's step). Beyond the paper."""
    dt = DT_FRACTION * 0.5 / n_segments**2
    if tau > 0:
        dt = min(dt, tau / STEPS_PER_TAU)
    return dt / profile_step_factor(thickness) if thickness else dt


def contact_steps(n_segments: int, tau: float, t_max: float | None = None,
                  thickness=()) -> int:
    """Steps of a contact phase run to its end (``t_max``, default 5 + 20 tau)."""
    t_max = 5.0 + 20.0 * tau if t_max is None else t_max
    return math.ceil(t_max / time_step(n_segments, tau, thickness))


def step_cost(n_segments: int) -> float:
    """Modelled CPU seconds of one time step at ``n_segments`` (an over-estimate)."""
    return STEP_S + STEP_PER_SEGMENT_S * n_segments


def latched_cost(n_segments: int) -> float:
    """Modelled CPU seconds of one latched-state solve (an over-estimate)."""
    return LATCHED_S + LATCHED_PER_SEGMENT3_S * n_segments**3


def _levels(n_segments: int, error_estimate: bool) -> list[int]:
    """The factors f of the runs at N/f: (1,) or (1, 2, 4, 8) with the error estimate (only
    where N allows it, as lamsa.core.rod._with_error_estimate)."""
    top = 2 ** (ERROR_LEVELS - 1)
    if error_estimate and not (n_segments % (2 * top) or n_segments // top < 4):
        return [2**k for k in range(ERROR_LEVELS)]
    return [1]


def run_cost(n_segments: int, tau: float, *, flight: bool = True, error_estimate: bool = False,
             t_max: float | None = None, latched: bool = True, thickness=(),
             curvature=()) -> float:
    """Modelled CPU seconds of one ``nonlinear_jump`` run, an upper bound: the contact phase
    to ``t_max`` (default 5 + 20 tau), the flight to its cap, the runs at N/2, N/4, N/8 of
    the error estimate (time step f^2 dt at N/f), and (``latched``) their latched states;
    a profiled rod (``thickness``) at its finer step, the flight's step cap unchanged, and
    (``thickness`` or ``curvature``) its dearer latched states.
    Beyond the paper (docs/limits.md)."""
    n = int(n_segments)
    dt = time_step(n, tau, thickness)
    t_max = 5.0 + 20.0 * tau if t_max is None else float(t_max)
    total = 0.0
    for f in _levels(n, error_estimate):
        steps = math.ceil(t_max / (dt * f * f))
        if flight:
            steps += ROD_FLIGHT_STEPS_MAX
        if latched:
            total += latched_cost(n // f) + (PROFILED_LATCHED_S if thickness or curvature else 0.0)
        total += steps * step_cost(n // f)
    return total


def map_cost(n_k: int, taus, n_segments: int, error_estimate: bool = True) -> float:
    """Modelled CPU seconds of a non-linear map (``lamsa phase --model nonlinear``) of
    ``n_k`` curvature rows over ``taus``: every point to lift-off or t_max (no flight), the
    latched states once per row, the linear reference once per tau.  An upper bound
    (docs/limits.md)."""
    taus = [float(t) for t in taus]
    per_row = sum(run_cost(n_segments, t, flight=False, error_estimate=error_estimate,
                           latched=False) for t in taus)
    rows = per_row + sum(latched_cost(n_segments // f)
                         for f in _levels(int(n_segments), error_estimate))
    return n_k * rows + LINEAR_PER_TAU_S * len(taus)


def resolved_cost(tau: float, segments=RESOLVED_SEGMENTS) -> float:
    """Modelled CPU seconds of ``lamsa.core.rod.resolved_jump`` (``lamsa predict``'s rod), an
    upper bound: every N of its resolution ladder ``segments`` tried (it stops at the first
    whose error estimate is below 1 %, at worst after the last), each a :func:`run_cost`
    with the flight and the N/2, N/4, N/8 runs of the error estimate.  Beyond the paper
    (docs/limits.md)."""
    return sum(run_cost(int(n), tau, error_estimate=True) for n in segments)
