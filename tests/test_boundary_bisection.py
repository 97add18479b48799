"""lamsa.sweep.boundary at H = 0: the bisection steps around the grazing tau the compiled
march cannot settle, instead of handing it to jump() (docs/phase.md, "Boundary
bisection"), and every bracket is confirmed by jump(), a separately written solver.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import lamsa.core.shell.sweep_kernels as sk
from lamsa.core.shell.jump import jump
from lamsa.figures.phase import _fig2a_beta
from lamsa.sweep import boundary

QUICK_TOL = 3e-3  # the quick Fig. 2A setting (lamsa.figures.phase.fig2a)


@pytest.fixture(scope="module")
def h0_quick():
    """Fig. 2A's quick H = 0 boundary, with jump() forbidden: on this grid the bisection
    used to hand two grazing points (beta = 4.86 and 10) to jump(), 10 s of CPU."""
    orig = sk.jump

    def forbidden(*a, **k):
        raise AssertionError(f"jump() called at {a[:3]}")

    sk.jump = forbidden
    try:
        return boundary(_fig2a_beta(True), 0.0, n_scan=24, tol=QUICK_TOL)
    finally:
        sk.jump = orig


def _check_bracket(res, i):
    """jump() (its own brentq scan and certificates) puts the boundary within the reported
    tolerance: a certified jump at lo (1 - tol), a certified no-jump at lo (1 + tol), and
    a lift-off at lo itself.  That one may be a graze jump() cannot certify (R touching 0
    at the very edge of the region: at beta = 0.73 its margin is 8e-8), so only its
    outcome is compared."""
    b, lo, tol, H = res["beta"][i], res["tau_boundary"][i], res["tolerance"], res["damping"]
    assert jump(b, lo, H).jumped, (b, lo)
    below, above = jump(b, lo * (1 - tol), H), jump(b, lo * (1 + tol), H)
    assert below.jumped and below.certified, (b, lo * (1 - tol))
    assert not above.jumped and above.certified, (b, lo * (1 + tol))


def test_h0_boundary_needs_no_jump_fallback(h0_quick):
    top = np.array(h0_quick["tau_boundary"])
    assert math.isnan(top[0])  # beta = 0.15 < beta_crit: no jump at any scanned tau
    assert np.all(np.diff(top[1:]) > 0)
    # the asymptote 24 beta/pi^3 holds at large beta for H = 0 (docs/phase.md: 1 % at
    # beta = 10); 3 % leaves room for the 9 % at beta = 1 growing to 1 % at 10
    asym = np.array(h0_quick["tau_asymptotic"])
    assert abs(top[-1] / asym[-1] - 1) < 0.03


@pytest.mark.parametrize("i", [4, 9])  # beta = 0.53 and 4.86 (the latter a former graze)
def test_h0_bracket_confirmed_by_jump(h0_quick, i):
    _check_bracket(h0_quick, i)


@pytest.mark.slow
def test_h0_every_bracket_confirmed_by_jump(h0_quick):
    for i in range(1, len(h0_quick["beta"])):  # 15-60 s of jump() near grazes (load 1-8)
        if i not in (4, 9):  # those run by default
            _check_bracket(h0_quick, i)


def test_damped_boundary_unchanged_by_the_step_rule():
    # H > 0: the march settles every bisection point, so the quarter points are never
    # tried and the result is the plain geometric bisection's, written out here
    beta = np.array([0.5, 3.0])
    res = boundary(beta, 0.1, n_scan=12, tol=1e-2)
    grid = np.geomspace(1e-3, 3.0 * 24 * beta.max() / math.pi**3, 12)  # boundary()'s scan
    assert res["scan_ratio"] == pytest.approx(grid[1] / grid[0], rel=1e-12)  # the same grid
    for i, b in enumerate(beta):
        row = [bool(sk.solve_column(t, 0.1, np.array([b])).jumped[0]) for t in grid]
        assert not row[-1]
        k = max(k for k in range(11) if row[k] and not row[k + 1])
        lo, hi = grid[k], grid[k + 1]
        while hi - lo > 1e-2 * lo:
            mid = math.sqrt(lo * hi)
            if sk.solve_column(mid, 0.1, np.array([b])).jumped[0]:
                lo = mid
            else:
                hi = mid
        assert res["tau_boundary"][i] == lo


# ----------------------------- bounded bisection where the march resolves nothing (issue 17)
class _Col:
    def __init__(self, jumped, fallback, n=1):
        self.jumped, self.fallback = np.full(n, jumped), np.full(n, fallback)


def test_open_edge_bisection_is_bounded(monkeypatch):
    """The fuzz finding `boundary --damping 1.787e-205 --beta 3017 --n-scan 4` (> 100 s, no
    answer): near an undamped boundary at large beta every probe is open and jump() took
    2-15 s per point.  With a fake march that leaves a wide band open, the bisection calls
    jump() at most BISECT_JUMP_MAX times per edge and reports the bracket it reached."""
    import lamsa.sweep as sw

    edge, calls = 2000.0, []

    def fake(tau, H, beta, sign=-1, modes="converged", *, rtol=None, _finish=True, **kw):
        if len(beta) > 1 or not 100.0 < tau < 5000.0:  # the scan: decided
            return _Col(tau < edge, False, len(beta))
        if not _finish:
            return _Col(False, True)  # open
        calls.append(tau)  # the jump() fallback of solve_column
        return _Col(tau < edge, True)

    monkeypatch.setattr(sk, "solve_column", fake)
    res = sw.boundary(np.array([3017.0, 3017.0]), 0.0, n_scan=4, tol=1e-4)
    assert 2 <= len(calls) <= 2 * sw.BISECT_JUMP_MAX  # one edge per beta, within its budget
    for lo, ivs in zip(res["tau_boundary"], res["intervals"]):
        assert lo < edge and ivs == [[1e-3, lo]]  # the jumping end of the final bracket
    w = res["edge_width"][0]
    assert res["tolerance"] < w < 1.0  # not resolved to tol, and said so
    assert lo * (1 + w) > edge


def test_boundary_cost_covers_the_fuzz_findings():
    """The modelled cost bounds what the three fuzz vectors of issue 17 measured (CPU s,
    load 3-5): H ~ 0, beta 0.05, 0.05, 3017, 4 scan points: 14-15 s (before: no answer in
    100 s); H = 24, beta 1e-6:1:3, 2 scan points (over-damped: jump() at every bisection
    point, ~1.3-1.9 s each near the edge): 27-33 s; H = 31.3, beta 31.3, 1e5 modes: 31-52 s.
    The first two stay under the default limit (600 s); the third is refused by it (its
    edges, were there any, would be bisected with jump() at 1e5 modes, ~40 s a point)."""
    from lamsa.core.shell.efficiency_cost import bisect_jump_cost, boundary_cost

    def taus(lo, hi, n):
        return [lo * (hi / lo) ** (k / (n - 1)) for k in range(n)]

    v1 = boundary_cost(taus(1e-3, 3 * 24 * 3017 / math.pi**3, 4), 1.787e-205, 3, 1e-4)
    v3 = boundary_cost(taus(1e-3, 3 * max(24 / math.pi**3, 0.3), 2),
                       24.0, 3, 1e-4)
    v2 = boundary_cost(taus(1e-3, 3 * 24 * 31.30359563781113 / math.pi**3, 120), 31.3, 1,
                       1e-4, modes=100000)
    assert 14 < v1 < 600 and 27 < v3 < 600 and v2 > 600
    assert bisect_jump_cost(3e-3, 24.0) > 1.3  # measured at a grazing over-damped edge


def test_open_scan_points_are_not_handed_to_jump(monkeypatch):
    """`boundary --damping 0 --beta 3017 --n-scan 40` (> 150 s wall at load 4: 12 scan
    points open to the march near tau ~ 2000, each handed to jump() at 2-15 s): inside the
    scan an open point is skipped, the edge bracketed by the decided points around it; only
    the two ends of the scan are decided by jump() (then the bisection's budget)."""
    import lamsa.sweep as sw

    edge, calls = 2000.0, []

    def fake(tau, H, beta, sign=-1, modes="converged", *, rtol=None, _finish=True, **kw):
        n = len(beta)
        if not 100.0 < tau < 5000.0:
            return _Col(tau < edge, False, n)
        if not _finish:
            return _Col(False, True, n)  # open
        calls.append(tau)
        return _Col(tau < edge, True, n)

    monkeypatch.setattr(sk, "solve_column", fake)
    res = sw.boundary(np.array([3017.0]), 0.0, n_scan=40, tol=1e-4)
    assert 1 <= len(calls) <= sw.BISECT_JUMP_MAX  # the bisection's only: the ends decide
    lo, w = res["tau_boundary"][0], res["edge_width"][0]
    assert lo < edge < lo * (1 + w) and not res["undetermined"][0]
