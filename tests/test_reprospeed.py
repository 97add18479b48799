"""Issue 20 (full reproduction): the faster paths equal the old ones.

Each test keeps the old code path (written out here) as the reference and compares it with
the library's new one on fixed and random points.
"""

from __future__ import annotations

import numpy as np
import pytest

from lamsa.core import oscillator as osc
from lamsa.core.release import tabulated


def _old_piecewise_states(ts, fs, k, c):
    """The piece-by-piece loop of ``_piecewise_linear`` before issue 20."""
    slopes = np.append(np.diff(fs) / np.diff(ts), 0.0)
    ys = np.empty((ts.size,) + k.shape)
    vs = np.empty((ts.size,) + k.shape)
    ys[0], vs[0] = 1.0, 0.0
    for i in range(ts.size - 1):
        ys[i + 1], vs[i + 1] = osc._propagate_linear(ys[i], vs[i], fs[i], slopes[i], k, c,
                                                     ts[i + 1] - ts[i])
    return ys, vs


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("c", [0.0, 0.1, 3.0])
def test_batched_piecewise_linear_equals_piece_by_piece(seed, c, monkeypatch):
    rng = np.random.default_rng(seed)
    # uneven pieces (a latch table: fine uniform steps, then a few odd ones) and more
    # pieces than one batch, so that the chunk boundaries are crossed
    monkeypatch.setattr(osc, "_PIECE_CHUNK", 37)
    # the batched numpy loop (the compiled one: test_compiled_pieces_equal_piece_by_piece)
    monkeypatch.setattr(osc, "COMPILED_PIECES", False)
    ts = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-5, 2e-3, 300))])
    fs = np.clip(1.0 - ts / ts[-1] + 0.05 * rng.standard_normal(ts.size), 0.0, 1.0)
    k = (np.arange(1, 98, 2) * np.pi) ** 4  # shell modes 1..97 (the latch's hand-over)
    T = np.concatenate([ts[[0, 7, 150, -1]], [ts[-1] + 0.3]])
    ys, vs = _old_piecewise_states(ts, fs, k, c)
    idx = np.clip(np.searchsorted(ts, T, side="right") - 1, 0, ts.size - 1)
    g_old, v_old = osc._propagate_linear(ys[idx].T, vs[idx].T,
                                         fs[idx], np.append(np.diff(fs) / np.diff(ts), 0.0)[idx],
                                         k[:, None], c, T - ts[idx])
    g, v = osc.protocol_response(tabulated(ts, fs), k, c, T)
    # the same elementwise formulas, batched: they differ by rounding only (b c/k is now
    # b (c/k)); 300 pieces accumulate a few ulps of the O(1) state.  The velocity scales
    # as sqrt(k) ~ 1e3: compared relative to its largest value.
    np.testing.assert_allclose(g, g_old, rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, v_old, rtol=0, atol=1e-12 * np.abs(v_old).max())


@pytest.mark.parametrize("seed,n,c", [(s, n, c) for s, n in ((0, 300), (1, 300), (2, 6000))
                                      for c in (0.0, 0.1, 3.0, 1e3)
                                      # c = 1e3 (below) on the 300-piece tables only
                                      if not (n == 6000 and c == 1e3)])
def test_compiled_pieces_equal_piece_by_piece(seed, n, c):
    """lamsa.core.oscillator_kernels.piece_states (the hand-over's long tables) against
    the piece-by-piece loop before issue 20, on uneven random tables (c = 1e3 makes the
    modes n <= 7 over-damped: the complex branch).  Not c = 1e3 on 6000 pieces: there
    both loops' update a + b (h - c/k) cancels terms |b c/k| ~ 5e3 (this table's noise
    gives slopes ~500 and c/k = 10), whose rounding (b c/k here, b (c/k) there) adds up
    to ~2e-10 over the table, a property of the table, not of the kernel."""
    rng = np.random.default_rng(seed)
    ts = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-5, 2e-3 * 300 / n, n))])
    fs = np.clip(1.0 - ts / ts[-1] + 0.05 * rng.standard_normal(ts.size), 0.0, 1.0)
    fs[0] = 1.0  # a release table starts at the latched force
    k = (np.arange(1, 98, 2) * np.pi) ** 4
    T = np.concatenate([ts[[0, 7, 150, -1]], [ts[-1] + 0.3]])
    assert ts.size > osc._COMPILED_MIN_PIECES and osc.COMPILED_PIECES
    ys, vs = _old_piecewise_states(ts, fs, k, c)
    idx = np.clip(np.searchsorted(ts, T, side="right") - 1, 0, ts.size - 1)
    g_old, v_old = osc._propagate_linear(ys[idx].T, vs[idx].T,
                                         fs[idx], np.append(np.diff(fs) / np.diff(ts), 0.0)[idx],
                                         k[:, None], c, T - ts[idx])
    g, v = osc.protocol_response(tabulated(ts, fs), k, c, T)
    # An under-damped mode is propagated in its real form with w = sqrt(k - c^2/4); the
    # old loop has w as the imaginary parts of the complex roots r2 and r1 = k/r2, which
    # differ from it by rounding.  A relative difference eps in w is a phase error
    # eps w T after the table: w <= (97 pi)^2 = 9.3e4, T <= 0.9, so ~2e-11 of the state
    # (measured 1.5e-11 on 6000 pieces); 1e-10 of the largest value leaves 5x.
    np.testing.assert_allclose(g, g_old, rtol=0, atol=1e-10 * np.abs(g_old).max())
    np.testing.assert_allclose(v, v_old, rtol=0, atol=1e-10 * np.abs(v_old).max())


def _old_shell_rhs(cx, t, y):
    """``_Contact.rhs`` of the shell before issue 20 (force() + the generic branch)."""
    from lamsa.core.latch import MAX_RHS_EVALUATIONS, _Budget

    cx.nfev += 1
    if cx.nfev > MAX_RHS_EVALUATIONS:
        raise _Budget
    f, _ = cx.force(y)
    g, v, X, V = cx.split(y)
    p = cx.sl(X)
    m = cx.mot.force_at(V)
    mu = cx.mu
    dV = cx.gain * (f * cx.q(p) + m)
    hold = cx.b.hold
    Pm = hold * m * V
    Pf = hold * mu * f * V * (1.0 + p * p) / (1.0 + mu * p)
    k, c = cx.b.k, cx.b.c
    out = np.empty(y.size)
    nd = cx.nd
    out[:nd] = v
    out[nd:2 * nd] = k * (f - g) - c * v
    out[2 * nd:] = (V, dV, Pm, Pf, hold * hold * c * float(cx.b.w @ (v * v / k)))
    return out


@pytest.mark.parametrize("geometry", ["parabolic", "circular"])
def test_inlined_shell_rhs_is_the_old_one(geometry):
    from lamsa.core.latch import _Contact
    from lamsa.latch import make_body, make_latch

    rng = np.random.default_rng(3)
    cx = _Contact(make_body("shell"), make_latch(geometry, motor_force=2.0, latch_radius=0.3))
    nd = cx.nd
    for _ in range(50):
        y = np.concatenate([1.0 + 0.1 * rng.standard_normal(2 * nd),
                            rng.uniform(0.0, 0.2, 2), rng.standard_normal(3)])
        old = _old_shell_rhs(cx, 0.0, y)
        # the Python reference: the same operations in the same order, identical numbers
        np.testing.assert_array_equal(cx._shell_rhs(y), old)
        # the compiled one: the two 7-term modal sums in another order (numpy's dot vs a
        # loop), so rounding differences of a few ulps, amplified at most by the
        # cancellation in 1 - (h - u_low)/C: 1e-13 relative
        np.testing.assert_allclose(cx.rhs(0.0, y), old, rtol=1e-13, atol=0)


ZONE_POINTS = [(0.3, 0.05), (2.0, 0.1), (10.0, 1.0), (0.05, 0.01)]


def test_zone_points_equal_the_old_path(monkeypatch):
    """Latch runs of the zone map (the figure's defaults) with the new rhs + batched
    hand-over against the old rhs + piece-by-piece hand-over."""
    from lamsa.core import latch as core_latch
    from lamsa.latch import make_body, make_latch

    body = make_body("shell")
    # this test is about the right-hand side and the hand-over: both runs take the
    # solve_ivp path (the compiled contact integrator is compared in test_latch_ivp.py)
    monkeypatch.setattr(core_latch, "COMPILED_SHELL_CONTACT", False)

    def runs():
        out = []
        for F, R in ZONE_POINTS:
            lt = make_latch("parabolic", friction=0.1, motor_force=F, latch_radius=R)
            r = core_latch.simulate(body, lt, dt=1e-2)
            out.append((r.status, r.takeoff_velocity, r.T_jump, r.unlatch_time,
                        r.efficiency))
        return out

    new = runs()

    def old_piecewise(ts, fs, k, c, T):
        # _piecewise_linear before issue 20 (its loop in _old_piecewise_states)
        ts = np.asarray(ts, dtype=float)
        fs = np.asarray(fs, dtype=float)
        slopes = np.append(np.diff(fs) / np.diff(ts), 0.0)
        ys, vs = _old_piecewise_states(ts, fs, k, c)
        idx = np.clip(np.searchsorted(ts, T, side="right") - 1, 0, ts.size - 1)
        s = T - ts[idx]
        ysel = np.moveaxis(ys[idx], range(T.ndim), range(k.ndim, k.ndim + T.ndim))
        vsel = np.moveaxis(vs[idx], range(T.ndim), range(k.ndim, k.ndim + T.ndim))
        kb, cb = osc._expand(k, T), osc._expand(c, T)
        return osc._propagate_linear(ysel, vsel, fs[idx], slopes[idx], kb, cb, s)

    monkeypatch.setattr(core_latch._Contact, "rhs", _old_shell_rhs)
    monkeypatch.setattr(osc, "_piecewise_linear", old_piecewise)
    old = runs()
    for a, b in zip(new, old):
        assert a[0] == b[0]
        # the rhs is bitwise the same; the hand-over differs by rounding (test above), which
        # the free phase and the polished lift-off root carry over unchanged: far below
        # the contact ODE's rtol 1e-8 and the figure's colour resolution
        np.testing.assert_allclose(np.array(a[1:], float), np.array(b[1:], float),
                                   rtol=1e-10, equal_nan=True)


def test_shell_forces_is_force_per_state():
    from lamsa.core.latch import _Contact
    from lamsa.latch import make_body, make_latch

    rng = np.random.default_rng(4)
    cx = _Contact(make_body("shell"), make_latch("parabolic", latch_radius=0.05))
    nd = cx.nd
    Y = np.concatenate([1.0 + 0.01 * rng.standard_normal((2 * nd, 40)),
                        rng.uniform(0.0, 0.1, (2, 40)), np.zeros((3, 40))])
    old = np.array([cx.force(Y[:, j])[0] for j in range(Y.shape[1])])
    # w @ G (matrix product) vs w @ g per column: the 7-term sum may be ordered
    # differently, a few ulps of the O(1) terms before the subtraction in f = 1 - ...
    np.testing.assert_allclose(cx.shell_forces(Y), old, rtol=0, atol=1e-13)
