"""Efficiency curves of many beta at once on the column solver (beyond the paper).

Implements SI "Efficiency of jumping" (E = 100 K_trans/E0, SI eq:stored_energy) along
the tau axis of main text Fig. 4 / SI fig:pessimal, as
:func:`lamsa.core.shell.efficiency.efficiency_curve` does, with two changes of method
(docs/efficiency.md, "Fast path"):

* every point is solved by the certified first passage of the column solver
  (:func:`lamsa.core.shell.sweep_kernels.solve_column`): R = 1/(2 beta) - F0(beta) S(T)
  with S independent of beta, so one march along T per (tau, H) serves every beta
  that needs that tau;
* the refinement of all curves at one H runs in rounds: each round collects, for every
  beta, the split points its curve needs (the same criteria, the same log-midpoints as
  :func:`efficiency_curve`), and solves each distinct tau once for all the betas that
  asked for it.  The splits of the initial grid are shared by every curve.  The
  discontinuities of T_jump (the branch switches of the first root of R along tau, where
  the pessimal minima sit) are bisected by the same rounds down to ``tau_rtol``.

An interval is split or not by its two end points only, so when no budget runs out the
set of points of each curve is the one :func:`efficiency_curve` produces from the same
point values (the visiting order does not matter); the values themselves agree within
the certified bounds of the two solvers (tests/test_efficiency_columns.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import limits
from .._validate import check_sign
from .column_roots import column_roots
from .efficiency import (
    DEFAULT_TAU_RTOL,
    TAU0_REFINE_MIN,
    EfficiencyCurve,
    EfficiencyPoint,
    _assemble,
    _budget_message,
    _check_curve_args,
    _Criteria,
    _rel_width,
    _split,
)
from .efficiency_cost import column_cost
from .jump import DEFAULT_RTOL
from .sweep_kernels import solve_column

__all__ = ["column_points", "efficiency_curves", "column_cost", "CostBudget"]

@dataclass
class CostBudget:
    """Modelled seconds (:func:`column_cost`) a run may spend; ``spent`` grows as it goes.

    Beyond the paper.  :func:`efficiency_curves` stops refining (status 1) before a column
    would take ``spent`` past ``limit``; the initial grid is always solved (the caller
    refuses a grid whose estimate is over the limit before any work)."""

    limit: float
    spent: float = 0.0


def column_points(tau: float, H: float, beta, sign: int = -1, modes="converged",
                  rtol: float = DEFAULT_RTOL) -> list[EfficiencyPoint]:
    """One :class:`EfficiencyPoint` per beta at one (tau, H) from one column solve.

    Beyond the paper (the column solver, SI eq:R for every beta at once).  T_jump is
    certified to a relative bracket of 1e-6 (``t_rtol`` of the column) and the
    truncation of S to ``rtol`` relative on R, as :func:`jump` certifies its points;
    points the march cannot settle are re-solved by :func:`jump` inside the column.
    """
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    rtol = limits.check_range("rtol", rtol, limits.RTOL_MIN, limits.RTOL_MAX)
    sign = check_sign("curvature_sign", sign)
    if isinstance(modes, str) and modes == "converged" and _in_range(beta, tau, H):
        fast = column_roots(float(tau), float(H), beta, sign, rtol)
        if fast is not None:  # every beta lifts off, certified, in the first stretch
            tj, te, V, eff = fast
            return [EfficiencyPoint(float(tau), True, float(tj[i]), float(V[i]), float(eff[i]),
                                    True, 0, float(te[i])) for i in range(beta.size)]
    c = solve_column(float(tau), float(H), beta, sign, modes, rtol=rtol)
    V = c.takeoff_velocity
    return [EfficiencyPoint(float(tau), bool(c.jumped[i]), float(c.t_jump[i]), float(V[i]),
                            float(c.efficiency_percent[i]), bool(c.certified[i]),
                            0 if c.certified[i] else 1, float(c.t_jump_error[i]))
            for i in range(beta.size)]


def _in_range(beta, tau, H) -> bool:
    """The groups lie in the model's range (else solve_column raises, naming them)."""
    return bool(np.all((beta >= limits.BETA_MIN) & (beta <= limits.BETA_MAX))
                and limits.TAU_MIN <= tau <= limits.TAU_MAX and 0 <= H <= limits.H_MAX)


class _Curve:
    """The refinement state of one curve (the loop of :func:`efficiency_curve`, by rounds)."""

    def __init__(self, crit: _Criteria, max_evaluations: int):
        self.crit = crit
        self.max_evaluations = max_evaluations
        self.pts: dict[float, EfficiencyPoint] = {}
        self.queue: list[tuple[float, float]] = []
        self.status, self.message = 0, "refined"
        self.unresolved_at_zero = False

    def start(self) -> None:
        work = sorted(self.pts)
        self.queue = list(zip(work[:-1], work[1:]))

    def requests(self) -> tuple[list[float], list[tuple[float, float, float]]]:
        """The new taus this round needs and the intervals they split, (a, m, b)."""
        want: list[float] = []
        splits = []
        seen = set()
        for a, b in self.queue:
            w = self.crit.needs(self.pts[a], self.pts[b])
            if w == 0.0 or _rel_width(a, b) <= w:
                continue
            m = _split(a, b)
            if not (a < m < b):
                if a == 0 and b <= TAU0_REFINE_MIN:
                    self.unresolved_at_zero = True
                continue
            if m not in self.pts and m not in seen:
                if len(self.pts) + len(want) >= self.max_evaluations:
                    self.status, self.message = 1, _budget_message(self.max_evaluations)
                    break
                want.append(m)
                seen.add(m)
            splits.append((a, m, b))
        if self.status:
            splits = [s for s in splits if s[1] in self.pts or s[1] in seen]
        self.queue = []
        return want, splits

    def after(self, splits) -> None:
        if self.status:
            return  # budget spent: the points already asked for are kept, nothing more
        for a, m, b in splits:
            self.queue += [(a, m), (m, b)]


def efficiency_curves(
    beta,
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
    on_round: Callable[[int, int], None] | None = None,
    budget: CostBudget | None = None,
) -> list[EfficiencyCurve]:
    """Efficiency against tau for every beta at one damping H (beyond the paper).

    The curves of :func:`lamsa.core.shell.efficiency.efficiency_curve` (same criteria,
    keyword arguments and result type; module docstring), one per beta in the order
    given, solved on the column solver with the columns shared between the betas.

    Parameters
    ----------
    beta : array_like
        Elastogravity numbers > 0 [-].
    H : float
        Damping >= 0 [-].
    tau : array_like
        Initial grid of release times (>= 0) [-], the same for every curve.
    max_evaluations : int
        Budget of points per curve (status 1 on a curve whose budget runs out).
    on_round : callable, optional
        Called as ``on_round(round, n_columns)`` after every round of column solves
        (progress displays).
    budget : CostBudget, optional
        A bound on the modelled cost (:func:`column_cost`): the refinement stops, with
        status 1 on every curve still refining, before it would be exceeded.

    Returns
    -------
    list of EfficiencyCurve
        ``n_evaluations`` counts the points of each curve (as with jump()).
    """
    betas = np.atleast_1d(np.asarray(beta, dtype=float)).ravel()
    if betas.size == 0:
        raise ValueError("beta must hold at least one value")
    checked = [_check_curve_args(float(b), H, tau, sign, tau_rtol, max_evaluations, t_jump_tol)
               for b in betas]
    _, H, sign, taus, tau_rtol, max_evaluations, t_jump_tol = checked[0]
    crit = _Criteria(tau_rtol, efficiency_atol, log_efficiency_tol, t_jump_tol, min_rel_width)
    curves = [_Curve(crit, max_evaluations) for _ in betas]
    n_columns = 0

    def solve(requests: dict[float, list[int]], bounded: bool = True) -> bool:
        """Solve the requested columns; False if the cost budget stopped it first."""
        nonlocal n_columns
        for t in sorted(requests):
            who = requests[t]
            if budget is not None:
                cost = column_cost(t, H, len(who), rtol, modes=modes)
                if bounded and budget.spent + cost > budget.limit:
                    return False
                budget.spent += cost
            pts = column_points(t, H, betas[who], sign, modes, rtol)
            n_columns += 1
            for i, p in zip(who, pts):
                curves[i].pts[t] = p
        return True

    solve({float(t): list(range(betas.size)) for t in taus}, bounded=False)
    for c in curves:
        c.start()
    rnd = 0
    if on_round is not None:
        on_round(rnd, n_columns)
    while True:
        requests: dict[float, list[int]] = {}
        plans = []
        for i, c in enumerate(curves):
            want, splits = c.requests()
            for t in want:
                requests.setdefault(t, []).append(i)
            plans.append(splits)
        if not any(plans):
            break
        if not solve(requests):
            msg = (f"cost budget ({budget.limit:g} s modelled) ran out; curve not fully "
                   "refined")
            for c, splits in zip(curves, plans):
                if splits and not c.status:
                    c.status, c.message = 1, msg
            break
        for c, splits in zip(curves, plans):
            c.after(splits)
        rnd += 1
        if on_round is not None:
            on_round(rnd, n_columns)

    out = []
    for b, c in zip(betas, curves):
        bf = float(b)

        def evaluate(t: float, bf=bf) -> EfficiencyPoint:
            return column_points(t, H, [bf], sign, modes, rtol)[0]

        out.append(_assemble(bf, H, sign, c.pts, crit, len(c.pts), c.status, c.message,
                             c.unresolved_at_zero, evaluate))
    return out
