"""Efficiency of jumping against release time: resolved curves, pessimal tau, tau -> 0.

Implements SI "Efficiency of jumping" (E = 100 K_trans/E0 with K_trans = V(T_jump)^2/2,
E0 of SI eq:stored_energy) as a function of the release time tau of SI eq:latch, the
pessimal release times of SI eq:pessimal (the paper's printed estimate and a re-derived
one) and, beyond the paper, an adaptively resolved efficiency curve, a pessimal-minimum
finder with a stated tolerance and the instantaneous-release limit tau -> 0+.

Why the curve needs care: T_jump(tau) is the first zero of R(T; tau).  Where an earlier
dip of R (a local minimum) just touches zero, the first lift-off moves from that dip to a
later one and T_jump, the take-off velocity and the efficiency jump.  The paper's
pessimal release times sit at (or next to) such discontinuities.  A fixed tau grid can
step over a narrow dip, so :func:`efficiency_curve` bisects every interval across which
T_jump jumps, the jump/no-jump outcome changes, or the efficiency changes fast, down to a
relative width ``tau_rtol``.  See docs/efficiency.md for the measured behaviour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .. import limits
from .._validate import check_int, check_nonnegative, check_positive, check_sign
from .jump import DEFAULT_RTOL, jump
from .statics import latch_force

__all__ = [
    "EfficiencyPoint",
    "Discontinuity",
    "EfficiencyCurve",
    "PessimalMinimum",
    "Tau0Limit",
    "efficiency_point",
    "efficiency_curve",
    "find_pessimal",
    "quasistatic_factor",
    "quasistatic_factor_paper",
    "reaction_first_mode",
    "pessimal_tau",
    "pessimal_tau_paper",
    "pessimal_times",
    "predicted_pessimal_taus",
    "efficiency_limit_tau0",
    "HOOPS_EFFICIENCY_PERCENT",
]

#: Jumping elastic hoops, Yang et al. 2012 as quoted in the main text ("around 57%", tau ~ 0)
HOOPS_EFFICIENCY_PERCENT = 57.0

#: T_jump may change by this fraction between the last two taus of a settled tau -> 0 limit
#: (the staircase steps of a clean limit are <~ 5 %, a move to an earlier dip is ~ 25-50 %)
_SETTLED_RTOL = 0.1

#: an interval [0, b] of a curve is not split below b = TAU0_REFINE_MIN: the approach to the
#: instantaneous release is efficiency_limit_tau0's (a solve costs ~ tau^-1/2, 40 s at 1e-5)
TAU0_REFINE_MIN = 1e-3

#: default relative width (in tau) to which discontinuities and pessimal minima are located
DEFAULT_TAU_RTOL = 1e-4


# ----------------------------------------------------------------------------- one point
@dataclass(frozen=True)
class EfficiencyPoint:
    """One solve along a tau axis (a slim copy of :class:`~lamsa.core.shell.jump.JumpResult`)."""

    tau: float
    jumped: bool
    t_jump: float
    takeoff_velocity: float
    efficiency_percent: float
    certified: bool
    status: int
    #: certified bound on the error of t_jump [-] (nan where no jump or not known)
    t_jump_error: float = math.nan


def efficiency_point(beta: float, tau: float, H: float, sign: int = -1, modes="converged",
                     rtol: float = DEFAULT_RTOL) -> EfficiencyPoint:
    """Efficiency 100 V(T_jump)^2 / (2 E0) [%] at one release time (SI "Efficiency of jumping").

    A thin wrapper of :func:`lamsa.core.shell.jump.jump` (certified lift-off).
    """
    r = jump(beta, tau, H, sign, modes, rtol=rtol)
    return EfficiencyPoint(float(tau), bool(r.jumped), float(r.t_jump), float(r.takeoff_velocity),
                           float(r.efficiency_percent), bool(r.certified), int(r.status),
                           float(r.t_jump_error))


# ----------------------------------------------------------------------------- the curve
@dataclass(frozen=True)
class Discontinuity:
    """A jump of T_jump(tau) (or of jumped/not jumped) bracketed to [tau_low, tau_high].

    ``kind`` is 'dip' (the first lift-off moves to another dip of R) or 'boundary'
    (the shell stops/starts jumping: the phase boundary).
    """

    tau_low: float
    tau_high: float
    efficiency_low: float
    efficiency_high: float
    t_jump_low: float
    t_jump_high: float
    kind: str


@dataclass(frozen=True)
class EfficiencyCurve:
    """Efficiency, T_jump and take-off velocity along tau (beyond the paper: adaptive).

    Attributes
    ----------
    beta, H : float
        Elastogravity number and damping [-].
    tau : ndarray
        Sorted release times, the initial grid plus refinement points [-].
    efficiency_percent, t_jump, takeoff_velocity : ndarray
        100 K_trans/E0 [%] (0 where no jump), T_jump [-] (nan), V(T_jump) [-] (nan).
    jumped, certified : ndarray of bool
    discontinuities : tuple of Discontinuity
        Every jump of T_jump or of the outcome, bracketed to relative width ``tau_rtol``.
    tau_rtol : float
        Relative width of the discontinuity brackets.
    n_evaluations : int
        jump() calls made.
    status : int
        0: every refinement finished; 1: the evaluation budget ran out first.
    message : str
    """

    beta: float
    H: float
    sign: int
    tau: np.ndarray
    efficiency_percent: np.ndarray
    t_jump: np.ndarray
    takeoff_velocity: np.ndarray
    jumped: np.ndarray
    certified: np.ndarray
    discontinuities: tuple
    tau_rtol: float
    n_evaluations: int
    status: int
    message: str
    _evaluate: Callable = field(repr=False, compare=False, default=None)
    #: certified bounds on the errors of t_jump [-] (nan where no jump or not known)
    t_jump_error: np.ndarray | None = None

    @property
    def success(self) -> bool:
        return self.status == 0

    def evaluate(self, tau: float) -> EfficiencyPoint:
        """One more point with the settings the curve was made with."""
        return self._evaluate(float(tau))


def _period(H: float) -> float:
    w2 = math.pi**4 - 0.25 * H * H
    return 2 * math.pi / math.sqrt(w2) if w2 > 0 else 2.0 / math.pi


def efficiency_curve(
    beta: float,
    H: float,
    tau,
    *,
    sign: int = -1,
    modes="converged",
    rtol: float = DEFAULT_RTOL,
    tau_rtol: float = DEFAULT_TAU_RTOL,
    efficiency_atol: float = 1.0,
    log_efficiency_tol: float = 0.3,
    t_jump_tol: float | None = None,
    min_rel_width: float = 1e-2,
    max_evaluations: int = 4000,
    evaluate: Callable[[float], EfficiencyPoint] | None = None,
) -> EfficiencyCurve:
    """Efficiency against tau, refined where it changes fast (beyond the paper).

    Implements SI "Efficiency of jumping" along the tau axis of SI Fig. fig:pessimal
    (main text Fig. 4).  Starting from the grid ``tau``, an interval between neighbours
    is bisected (in log tau when tau > 0) while

    * the outcome (jump / no jump) differs at its ends, or T_jump differs by more than
      ``t_jump_tol`` (default 1/8 of the fundamental period 2 pi/omega_1): a
      discontinuity, bracketed down to relative width ``tau_rtol``;
    * the efficiency differs by more than ``efficiency_atol`` [%] or its logarithm by
      more than ``log_efficiency_tol``, down to relative width ``min_rel_width``.

    Parameters
    ----------
    beta, H : float
        beta > 0, H >= 0 [-].
    tau : array_like
        Initial grid of release times (>= 0) [-].
    sign : {-1, 1}
        Curvature sign.
    modes, rtol
        Passed to :func:`lamsa.core.shell.jump.jump`.
    tau_rtol : float
        Relative bracket width of discontinuities [-].
    efficiency_atol, log_efficiency_tol, min_rel_width : float
        Smoothness criteria (see above).
    max_evaluations : int
        Budget of jump() calls (status 1 if it runs out).
    evaluate : callable, optional
        tau -> EfficiencyPoint replacing the default jump() call (e.g. a faster solver).

    Returns
    -------
    EfficiencyCurve
    """
    beta, H, sign, taus, tau_rtol, max_evaluations, t_jump_tol = _check_curve_args(
        beta, H, tau, sign, tau_rtol, max_evaluations, t_jump_tol)
    if evaluate is None:
        def evaluate(t):
            return efficiency_point(beta, t, H, sign, modes, rtol)

    crit = _Criteria(tau_rtol, efficiency_atol, log_efficiency_tol, t_jump_tol, min_rel_width)
    pts: dict[float, EfficiencyPoint] = {}
    n_eval = 0

    def get(t: float) -> EfficiencyPoint:
        nonlocal n_eval
        if t not in pts:
            pts[t] = evaluate(t)
            n_eval += 1
        return pts[t]

    for t in taus:
        get(float(t))

    status, message = 0, "refined"
    unresolved_at_zero = False
    work = sorted(pts)
    stack = list(zip(work[:-1], work[1:]))
    while stack:
        a, b = stack.pop()
        w = crit.needs(pts[a], pts[b])
        if w == 0.0 or _rel_width(a, b) <= w:
            continue
        if n_eval >= max_evaluations:
            status, message = 1, _budget_message(max_evaluations)
            break
        m = _split(a, b)
        if not (a < m < b):
            if a == 0 and b <= TAU0_REFINE_MIN:
                unresolved_at_zero = True
            continue
        get(m)
        stack += [(a, m), (m, b)]
    return _assemble(beta, H, sign, pts, crit, n_eval, status, message, unresolved_at_zero,
                     evaluate)


def _check_curve_args(beta, H, tau, sign, tau_rtol, max_evaluations, t_jump_tol):
    """Validated (beta, H, sign, sorted unique taus, tau_rtol, max_evaluations, t_jump_tol)."""
    beta, _, H = limits.check_shell_groups(beta, 0.0, H)
    sign = check_sign("curvature_sign", sign)
    tau_rtol = limits.check_range("tau_rtol", tau_rtol, limits.TAU_RTOL_MIN, limits.TAU_RTOL_MAX)
    max_evaluations = check_int("max_evaluations", max_evaluations, minimum=1)
    if isinstance(tau, (str, bytes)):
        limits.check_real_scalar("tau", tau)  # raises, naming the parameter
    taus = np.unique(np.asarray(tau, dtype=float).ravel())
    if taus.size == 0:
        raise ValueError("tau must hold at least one value")
    for t in taus:
        limits.check_shell_groups(beta, float(t), H)
    if t_jump_tol is None:
        t_jump_tol = _period(H) / 8.0
    return beta, H, sign, taus, tau_rtol, max_evaluations, t_jump_tol


def _split(a: float, b: float) -> float:
    """The point that splits [a, b]: its log-midpoint (nan where [0, b] is not split)."""
    if a > 0:
        return math.sqrt(a * b)
    # [0, b]: halve towards tau = 0, but not below TAU0_REFINE_MIN (efficiency_limit_tau0
    # covers the approach to 0; the cost of a solve grows as tau^-1/2 below it)
    return max(0.5 * b, TAU0_REFINE_MIN) if b > TAU0_REFINE_MIN else math.nan


def _rel_width(a: float, b: float) -> float:
    return (b - a) / b if b > 0 else 0.0


def _budget_message(max_evaluations: int) -> str:
    return f"evaluation budget ({max_evaluations}) ran out; curve not fully refined"


@dataclass(frozen=True)
class _Criteria:
    """The refinement criteria of :func:`efficiency_curve` (one place for every path)."""

    tau_rtol: float
    efficiency_atol: float
    log_efficiency_tol: float
    t_jump_tol: float
    min_rel_width: float

    def kind_of(self, pa: EfficiencyPoint, pb: EfficiencyPoint) -> str | None:
        if pa.jumped != pb.jumped:
            return "boundary"
        if pa.jumped and abs(pa.t_jump - pb.t_jump) > self.t_jump_tol:
            return "dip"
        return None

    def needs(self, pa: EfficiencyPoint, pb: EfficiencyPoint) -> float:
        """Relative width down to which [a, b] must be split (0: none)."""
        if self.kind_of(pa, pb) is not None:
            return self.tau_rtol
        ea, eb = pa.efficiency_percent, pb.efficiency_percent
        if abs(ea - eb) > self.efficiency_atol:
            return self.min_rel_width
        if ea > 0 and eb > 0 and abs(math.log(ea / eb)) > self.log_efficiency_tol:
            return self.min_rel_width
        return 0.0


def _assemble(beta, H, sign, pts, crit: _Criteria, n_eval, status, message,
              unresolved_at_zero, evaluate) -> EfficiencyCurve:
    """The :class:`EfficiencyCurve` of the evaluated points ``pts`` (tau -> point)."""
    if unresolved_at_zero and status == 0:
        message = (f"refined; the interval [0, {TAU0_REFINE_MIN:g}] next to the instantaneous "
                   "release is not refined (see efficiency_limit_tau0 for tau -> 0)")
    ts = np.array(sorted(pts))
    P = [pts[t] for t in ts]
    disc = []
    for pa, pb in zip(P[:-1], P[1:]):
        k = crit.kind_of(pa, pb)
        if k is not None and _rel_width(pa.tau, pb.tau) <= crit.tau_rtol * 1.0000001:
            disc.append(Discontinuity(pa.tau, pb.tau, pa.efficiency_percent, pb.efficiency_percent,
                                      pa.t_jump, pb.t_jump, k))
    return EfficiencyCurve(
        beta=beta, H=H, sign=sign, tau=ts,
        efficiency_percent=np.array([p.efficiency_percent for p in P]),
        t_jump=np.array([p.t_jump for p in P]),
        takeoff_velocity=np.array([p.takeoff_velocity for p in P]),
        jumped=np.array([p.jumped for p in P]),
        certified=np.array([p.certified for p in P]),
        discontinuities=tuple(disc), tau_rtol=crit.tau_rtol, n_evaluations=n_eval,
        status=status, message=message, _evaluate=evaluate,
        t_jump_error=np.array([p.t_jump_error for p in P]),
    )


# ----------------------------------------------------------------------------- pessimal
@dataclass(frozen=True)
class PessimalMinimum:
    """A local minimum of the efficiency in tau (beyond the paper: located to a tolerance).

    Attributes
    ----------
    tau : float
        Location [-]: for ``kind='discontinuity'`` the end of the bracket on the low side.
    efficiency_percent : float
        Efficiency at ``tau`` [%].
    t_jump : float
    kind : str
        'smooth' (bounded scalar minimisation) or 'discontinuity' (E jumps up across the
        bracket: the minimum is a one-sided limit).
    side : str
        'left' or 'right' of the discontinuity (the side whose limit is the minimum);
        '' for smooth minima.
    tolerance : float
        The location is known to within +-tolerance [-].
    bracket : tuple of float
        (tau_a, tau_b) that encloses the minimum.
    """

    tau: float
    efficiency_percent: float
    t_jump: float
    kind: str
    side: str
    tolerance: float
    bracket: tuple


def find_pessimal(curve: EfficiencyCurve, *, tau_rtol: float | None = None) -> list[PessimalMinimum]:
    """Local minima of the efficiency along a resolved curve (SI "Efficiency of jumping").

    Beyond the paper, which reads the pessimal tau off a plot.  Every interior sample that
    is a local minimum among jumping samples is classified:

    * next to a bracketed discontinuity of T_jump: a minimum at the discontinuity, the
      one-sided limit of the lower side; ``tau`` is the bracket end on that side and the
      tolerance the bracket width (already <= ``curve.tau_rtol`` tau);
    * otherwise: a smooth minimum, polished by bounded scalar minimisation of jump()
      evaluations on the neighbouring interval with xatol = ``tau_rtol`` tau.

    A discontinuity where the efficiency drops onto no jump at all (the phase boundary)
    is not a pessimal minimum.
    """
    rt = curve.tau_rtol if tau_rtol is None else limits.check_range(
        "tau_rtol", tau_rtol, limits.TAU_RTOL_MIN, limits.TAU_RTOL_MAX)
    tau, E, J = curve.tau, curve.efficiency_percent, curve.jumped
    brackets = {(d.tau_low, d.tau_high): d for d in curve.discontinuities if d.kind == "dip"}
    out: list[PessimalMinimum] = []
    for i in range(1, tau.size - 1):
        if not (J[i - 1] and J[i] and J[i + 1]):
            continue
        if not (E[i] <= E[i - 1] and E[i] <= E[i + 1]):
            continue
        right = (tau[i], tau[i + 1]) in brackets
        left = (tau[i - 1], tau[i]) in brackets
        if right or left:
            side = "left" if right else "right"
            a, b = (tau[i], tau[i + 1]) if right else (tau[i - 1], tau[i])
            out.append(PessimalMinimum(float(tau[i]), float(E[i]), float(curve.t_jump[i]),
                                       "discontinuity", side, float(b - a), (float(a), float(b))))
            continue
        a, b = float(tau[i - 1]), float(tau[i + 1])
        xatol = rt * float(tau[i])
        cache: dict[float, EfficiencyPoint] = {}

        def f(t, cache=cache):
            p = curve.evaluate(t)
            cache[float(t)] = p
            return p.efficiency_percent if p.jumped else math.inf

        res = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": xatol})
        t_best, e_best = float(tau[i]), float(E[i])
        if res.fun < e_best:
            t_best, e_best = float(res.x), float(res.fun)
        tj = cache[t_best].t_jump if t_best in cache else float(curve.t_jump[i])
        out.append(PessimalMinimum(t_best, e_best, float(tj), "smooth", "", xatol, (a, b)))
    return out


# ------------------------------------------------------------------ predictions (eq:pessimal)
def _sin_half(n):
    return np.where((np.asarray(n, dtype=np.int64) // 2) % 2 == 0, 1.0, -1.0)


def quasistatic_factor(tau: float, H: float, n_max: int = 200001) -> float:
    """K'(tau, H) = 1/2 - sum_n c_n a_n, the weight of the release f = exp(-T/tau) in S(T).

    Beyond the paper (re-derived): with c_n = 2 sin(n pi/2)/(n pi) and
    a_n = (1 - H tau)/(1 - H tau + (n pi)^4 tau^2), S(T) = K' f(T) + (oscillations)
    (docs/efficiency.md).  Summed directly over odd n <= n_max with the tail estimated by
    its integral (terms decay as n^-5).
    """
    n = np.arange(1, n_max + 1, 2, dtype=float)
    c = 2.0 * _sin_half(n) / (n * math.pi)
    q = 1.0 - H * tau
    a = q / (q + (n * math.pi) ** 4 * tau * tau)
    return 0.5 - float(np.sum(c * a))


def quasistatic_factor_paper(tau: float, H: float) -> float:
    """The paper's closed form of K' (H tau < 1), the second term of SI eq:R / eq:pessimal:

        (1/2) cosh(k) cos(k) / (cosh^2 k cos^2 k + sinh^2 k sin^2 k),
        k = (1 - H tau)^(1/4) / (2 sqrt(2 tau)).
    """
    k = (1.0 - H * tau) ** 0.25 / (2.0 * math.sqrt(2.0 * tau))
    ch, c, sh, s = math.cosh(k), math.cos(k), math.sinh(k), math.sin(k)
    return 0.5 * ch * c / (ch * ch * c * c + sh * sh * s * s)


def _mode1(tau: float, H: float):
    lam = math.pi**4
    w = math.sqrt(lam - 0.25 * H * H)
    D = 1.0 - H * tau + lam * tau * tau
    a = (1.0 - H * tau) / D
    b = lam * tau / D + 0.5 * H * a
    return a, b, w


def reaction_first_mode(T, beta: float, tau: float, H: float, sign: int = -1) -> np.ndarray:
    """R(T) with only the n = 1 oscillation kept (re-derived basis of SI eq:pessimal).

        R1(T) = 1/(2 beta) - F0 [K' e^{-T/tau} + (2/pi) e^{-H T/2}(a1 cos w1 T + b1 sin(w1 T)/w1)],

    a1 = (1 - H tau)/D1, b1 = pi^4 tau/D1 + H a1/2, D1 = 1 - H tau + pi^4 tau^2,
    w1 = (pi^4 - H^2/4)^(1/2) and the exact quasi-static factor K' of every mode
    (:func:`quasistatic_factor`).  Needs tau > 0 and an under-damped fundamental.
    """
    T = np.asarray(T, dtype=float)
    F0 = latch_force(beta, sign)
    a, b, w = _mode1(tau, H)
    # the closed form equals the series to ~1e-16 (tests/test_efficiency.py); use it when valid
    Kp = quasistatic_factor_paper(tau, H) if H * tau < 1 else quasistatic_factor(tau, H)
    osc = (2.0 / math.pi) * np.exp(-0.5 * H * T) * (a * np.cos(w * T) + b * np.sin(w * T) / w)
    return 0.5 / beta - F0 * (Kp * np.exp(-T / tau) + osc)


def pessimal_times(H: float, k: int) -> float:
    """T_k = (3/2 + 2k) pi/omega_1, k = 0, 1, ...: the minima of the n = 1 oscillation
    (SI "Efficiency of jumping", T = 3/2, 7/2, 11/2, ... pi/omega_1)."""
    w2 = math.pi**4 - 0.25 * H * H
    if w2 <= 0:
        raise ValueError("pessimal times need an under-damped fundamental mode (H < 2 pi^2)")
    return (1.5 + 2 * check_int("k", k, minimum=0)) * math.pi / math.sqrt(w2)


def _paper_R(tau: float, beta: float, H: float, T: float, sign: int) -> float:
    """The printed left-hand side of SI eq:pessimal at time T (as printed)."""
    F0 = latch_force(beta, sign)
    w1 = math.sqrt(math.pi**4 - 0.25 * H * H)
    osc = -2 * math.pi**4 * tau / (math.pi * (1 + math.pi**4 * tau * tau) * w1) * math.exp(
        -0.75 * math.pi * H / w1)
    return 0.5 / beta - F0 * (osc + math.exp(-T / tau) * quasistatic_factor_paper(tau, H))


def _roots_in_tau(fun, tau_min: float, tau_max: float, n: int = 400,
                  scan=None) -> list[float]:
    """Roots where fun goes from < 0 to > 0 as tau grows: the dip stops reaching zero.

    ``scan`` (optional) evaluates fun on the whole scan grid at once (a vectorised
    pre-filter): only the brackets it shows are checked with ``fun`` itself, which also
    polishes the roots, so the roots are those of ``fun`` on the same brackets."""
    grid = np.geomspace(tau_min, tau_max, n)
    if scan is None:
        vals = np.array([fun(t) for t in grid])
    else:
        pre = np.asarray(scan(grid), dtype=float)
        vals = np.full(n, np.nan)
        for i in np.flatnonzero((pre[:-1] < 0) & (pre[1:] > 0)):
            vals[i], vals[i + 1] = fun(grid[i]), fun(grid[i + 1])
    roots = []
    for i in range(n - 1):
        if np.isfinite(vals[i]) and np.isfinite(vals[i + 1]) and vals[i] < 0 < vals[i + 1]:
            roots.append(brentq(fun, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-12))
    return roots


def _tau_range(H: float, tau_max: float | None) -> tuple[float, float]:
    hi = tau_max if tau_max is not None else 50.0
    if H > 0:
        hi = min(hi, (1.0 - 1e-9) / H)  # eq:pessimal (the H tau < 1 branch of eq:R)
    return 1e-3, hi


def pessimal_tau_paper(beta: float, H: float, k: int = 0, *, sign: int = -1,
                       tau_max: float | None = None) -> list[float]:
    """Roots tau of SI eq:pessimal exactly as printed, evaluated at T = T_k (k = 0, 1, ...).

    The printed equation keeps, from the n = 1 oscillation, only its sine part with the
    exponential evaluated at T = 3 pi/(2 omega_1) -- e^{-3 pi H/(4 omega_1)} also for
    k > 0 -- and the tau >> 1 form 2 pi^4 tau/(pi (1 + pi^4 tau^2)) of c_1 b_1; only the
    release factor e^{-T/tau} carries T = T_k.  Returns every root in the H tau < 1 range
    searched (tau in [1e-3, min(50, 1/H)]) where the left-hand side turns from negative to
    positive as tau grows -- the k-th dip stops reaching zero; roots of the other
    direction (an artefact of fixing T at small tau) are left out.  Empty if none.
    """
    beta = check_positive("beta", beta)
    H = check_nonnegative("damping H", H)
    T = pessimal_times(H, k)
    lo, hi = _tau_range(H, tau_max)
    return _roots_in_tau(lambda t: _paper_R(t, beta, H, T, sign), lo, hi)


def _R1_min_near_many(T0: float, beta: float, taus, H: float, sign: int) -> np.ndarray:
    """min of R1(T) over the window of :func:`_R1_min_near`, for many tau at once.

    The vectorised scan of :func:`_pessimal_rederived` (the roots are then polished with
    :func:`_R1_min_near` itself): 129 samples over the window, then Newton steps on
    R1'(T) = 0 from the smallest sample, kept inside its neighbouring samples, with
    R1^(k)(T) = delta_k0/(2 beta) - F0 [K' (-1/tau)^k e^{-T/tau} + (2/pi) Re(C s^k e^{sT})],
    s = -H/2 + i w1, C = a1 - i b1/w1 (:func:`reaction_first_mode`)."""
    taus = np.asarray(taus, dtype=float)
    w1 = math.sqrt(math.pi**4 - 0.25 * H * H)
    half = 0.5 * math.pi / w1
    lo, hi = max(T0 - half, 1e-9), T0 + half
    F0 = latch_force(beta, sign)
    lam = math.pi**4
    D = 1.0 - H * taus + lam * taus * taus
    a = (1.0 - H * taus) / D
    b = lam * taus / D + 0.5 * H * a
    Kp = np.array([quasistatic_factor_paper(t, H) if H * t < 1 else quasistatic_factor(t, H)
                   for t in taus])
    C = (a - 1j * b / w1)[:, None]
    s = -0.5 * H + 1j * w1
    tc = taus[:, None]
    Kc = Kp[:, None]

    def deriv(T, k):
        rel = Kc * (-1.0 / tc) ** k * np.exp(-T / tc)
        osc = (2.0 / math.pi) * np.real(C * s**k * np.exp(s * T))
        return (0.5 / beta if k == 0 else 0.0) - F0 * (rel + osc)

    T = np.broadcast_to(np.linspace(lo, hi, 129), (taus.size, 129))
    v = deriv(T, 0)
    i = np.argmin(v, axis=1)
    rows = np.arange(taus.size)
    best = v[rows, i]
    t = T[rows, i][:, None]
    tl = T[rows, np.maximum(i - 1, 0)][:, None]
    th = T[rows, np.minimum(i + 1, 128)][:, None]
    for _ in range(8):
        d1, d2 = deriv(t, 1), deriv(t, 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(d2 > 0, d1 / d2, 0.0)
        t = np.clip(t - step, tl, th)
    return np.minimum(best, deriv(t, 0)[:, 0])


def _R1_min_near(T0: float, beta: float, tau: float, H: float, sign: int) -> float:
    w1 = math.sqrt(math.pi**4 - 0.25 * H * H)
    half = 0.5 * math.pi / w1
    res = minimize_scalar(lambda t: float(reaction_first_mode(t, beta, tau, H, sign)),
                          bounds=(max(T0 - half, 1e-9), T0 + half), method="bounded",
                          options={"xatol": 1e-12})
    return float(res.fun)


def predicted_pessimal_taus(beta: float, H: float, tau_max: float, *, sign: int = -1,
                            method: str = "rederived", k_max: int = 200) -> list[float]:
    """The predicted pessimal tau <= tau_max for k = 0, 1, ... (an increasing sequence).

    ``method`` 'rederived' uses :func:`pessimal_tau` (at='minimum'), 'paper' uses
    :func:`pessimal_tau_paper` (SI eq:pessimal as printed).  The k-th value is the
    smallest root above the (k-1)-th; the list stops at the first k without one below
    ``tau_max`` (pass the largest tau at which the shell still jumps).
    """
    tau_max = check_positive("tau_max", tau_max)
    out: list[float] = []
    lo = 1e-3
    for k in range(check_int("k_max", k_max, minimum=0) + 1):
        if lo >= tau_max:
            break
        if method == "rederived":
            r = _pessimal_rederived(beta, H, k, sign, "minimum", lo, tau_max, 60)
        elif method == "paper":
            T = pessimal_times(H, k)
            r = _roots_in_tau(lambda t, T=T: _paper_R(t, beta, H, T, sign), lo,
                              _tau_range(H, tau_max)[1], 200)
        else:
            raise ValueError(f"method must be 'rederived' or 'paper', got {method!r}")
        r = [x for x in r if x > lo * (1 + 1e-6)]  # roots of the printed form pile up
        if not r:
            break
        out.append(min(r))
        lo = out[-1]
    return out


def _pessimal_rederived(beta, H, k, sign, at, lo, hi, n):
    T = pessimal_times(H, k)
    hi = _tau_range(H, hi)[1]
    if at == "fixed":
        def fun(t):
            return float(reaction_first_mode(T, beta, t, H, sign))
    elif at == "minimum":
        def fun(t):
            return _R1_min_near(T, beta, t, H, sign)

        def scan(ts):
            return _R1_min_near_many(T, beta, ts, H, sign)

        return _roots_in_tau(fun, lo, hi, n=n, scan=scan) if lo < hi else []
    else:
        raise ValueError(f"at must be 'minimum' or 'fixed', got {at!r}")
    return _roots_in_tau(fun, lo, hi, n=n) if lo < hi else []


def pessimal_tau(beta: float, H: float, k: int = 0, *, sign: int = -1, at: str = "minimum",
                 tau_max: float | None = None) -> list[float]:
    """Re-derived SI eq:pessimal: the tau at which the k-th dip of the n = 1 reaction
    (:func:`reaction_first_mode`) just touches zero (beyond the paper's approximations).

    Parameters
    ----------
    at : {'minimum', 'fixed'}
        'minimum': the condition min_T R1(T) = 0 over the dip around T_k (exact local
        minimum of R1); 'fixed': R1(T_k) = 0 at T_k = (3/2 + 2k) pi/omega_1, as the paper.

    Returns
    -------
    list of float
        Every root in the searched range (usually one).
    """
    beta = check_positive("beta", beta)
    H = check_nonnegative("damping H", H)
    lo, hi = _tau_range(H, tau_max)
    return _pessimal_rederived(beta, H, k, sign, at, lo, hi, 200)


# ----------------------------------------------------------------------------- tau -> 0+
@dataclass(frozen=True)
class Tau0Limit:
    """The instantaneous-release limit tau -> 0+ of the efficiency (beyond the paper).

    Attributes
    ----------
    value : float
        Estimate of lim_{tau -> 0+} efficiency [%].
    error : float
        Error estimate [%] (inf where the sequence has not settled).
    method : str
    taus, efficiencies, t_jumps : tuple of float
        The sequence the estimate rests on.
    settled : bool
        The first lift-off stayed in the same dip of R over the last ``taus``.
    message : str
    """

    value: float
    error: float
    method: str
    taus: tuple
    efficiencies: tuple
    t_jumps: tuple
    settled: bool
    message: str


def efficiency_limit_tau0(beta: float, H: float, *, sign: int = -1, method: str = "sequence",
                          taus=(1e-2, 3e-3, 1e-3, 3e-4, 1e-4), rtol: float = DEFAULT_RTOL,
                          n_grids=(64, 96, 128)) -> Tau0Limit:
    """lim_{tau -> 0+} of the efficiency (SI "Efficiency of jumping", beyond the paper).

    Methods
    -------
    'sequence' (default)
        Converged, certified jump() at the decreasing release times ``taus``; the value is
        the last one, the error the spread of the last three values about it.
        ``settled`` is False (and the error inf) if T_jump changes between the last two
        taus by more than 10 %: the first lift-off moved to an earlier dip of R and the
        limit is not reached yet (docs/efficiency.md: the limit is *not* smooth).
    'mol'
        The independent method-of-lines solver :func:`lamsa.core.shell.numerical.liftoff_mol`
        with tau = 0 exactly at the basis degrees ``n_grids``; value = the finest, error
        = the spread (settled if the T_jump agree to 10 %).  The step response holds
        every frequency the basis carries, so this converges only where the lift-off is a clean crossing.

    Returns
    -------
    Tau0Limit
    """
    beta = check_positive("beta", beta)
    H = check_nonnegative("damping H", H)
    sign = check_sign("curvature_sign", sign)
    if method == "sequence":
        taus = tuple(limits.check_range("tau", t, limits.TAU_MIN, limits.TAU_MAX) for t in taus)
        if len(taus) < 2:
            raise ValueError("taus must hold at least two release times")
        pts = [efficiency_point(beta, t, H, sign, "converged", rtol) for t in taus]
        E = tuple(p.efficiency_percent for p in pts)
        Tj = tuple(p.t_jump for p in pts)
        settled = bool(pts[-1].jumped == pts[-2].jumped and (
            not pts[-1].jumped or abs(Tj[-1] - Tj[-2]) <= _SETTLED_RTOL * Tj[-1]))
        # the approach is a staircase, not monotone: the error is the spread of the last
        # three values about the last one (a decade of tau with the default taus)
        err = max(abs(e - E[-1]) for e in E[-3:]) if settled else math.inf
        msg = ("converged jump() at decreasing tau; error = spread over the last three taus"
               if settled else "T_jump jumped between the last two taus: limit not reached")
        return Tau0Limit(E[-1], err, "sequence", taus, E, Tj, settled, msg)
    if method == "mol":
        from .numerical import liftoff_mol

        res = [liftoff_mol(beta, 0.0, H, sign=sign, n_grid=int(n), t_max=20.0,
                           error_estimate=False) for n in n_grids]
        E = tuple(r.efficiency_percent if r.jumped else 0.0 for r in res)
        Tj = tuple(r.t_jump for r in res)
        spread = max(E) - min(E)
        Tn = np.nan_to_num(np.array(Tj, float), nan=-1.0)
        settled = bool(np.ptp(Tn) <= _SETTLED_RTOL * abs(Tn[-1]))
        return Tau0Limit(E[-1], spread if settled else math.inf, "mol", (0.0,) * len(res), E, Tj,
                         settled, f"method of lines, tau = 0, n_grid = {tuple(n_grids)}")
    raise ValueError(f"method must be 'sequence' or 'mol', got {method!r}")
