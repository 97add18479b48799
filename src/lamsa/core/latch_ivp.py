"""Compiled DOP853 with terminal events for the shell's latch contact phase (beyond the paper).

The contact ODE of :mod:`lamsa.core.latch` (docs/latch.md) on the linear shell takes
~1e3-1e4 DOP853 steps a run; through ``scipy.integrate.solve_ivp`` each step costs ~0.5 ms
of interpreter overhead (stages, error norm, dense output, four event functions), which
made the ``latch_zone`` figure the largest cost of ``lamsa reproduce`` (issue 20).
:func:`shell_contact_ivp` runs the same method in one compiled call: the explicit
Runge-Kutta pair of Dormand and Prince of order 8(5,3) (Hairer, Norsett & Wanner,
*Solving ODEs I*, sec. II.5 and II.10) with the step control, initial step, error norm,
dense output and event location that ``solve_ivp(method="DOP853", events=...)``
documents (its coefficient tables are taken from scipy, not retyped), and Brent's
method on the dense output for the event roots (written for this module, as
:mod:`lamsa.core._brent`).  The same arithmetic in the same order except the
stage sums (loops here, BLAS there); the error estimate is a small difference of such
sums, so the two paths' step sequences drift apart by rounding and their runs agree to
the method's global error at rtol 1e-8 (tests/test_latch_ivp.py: fixed and random
latches, 1e-6 relative).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .latch_kernels import shell_rhs

__all__ = ["shell_contact_ivp", "DenseSolution"]

# the DOP853 tables of scipy (the method's published coefficients, Hairer's dop853.f)
from scipy.integrate._ivp import dop853_coefficients as _dc  # noqa: E402

_NS = int(_dc.N_STAGES)                      # 12
_A = np.ascontiguousarray(_dc.A[:_NS, :_NS], dtype=float)
_B = np.ascontiguousarray(_dc.B, dtype=float)
_C = np.ascontiguousarray(_dc.C[:_NS], dtype=float)
_E3 = np.ascontiguousarray(_dc.E3, dtype=float)
_E5 = np.ascontiguousarray(_dc.E5, dtype=float)
_D = np.ascontiguousarray(_dc.D, dtype=float)
_A_EXTRA = np.ascontiguousarray(_dc.A[_NS + 1:], dtype=float)
_C_EXTRA = np.ascontiguousarray(_dc.C[_NS + 1:], dtype=float)
_NSE = int(_dc.N_STAGES_EXTENDED)            # 16
_NP = int(_dc.INTERPOLATOR_POWER)            # 7

_EPS = float(np.finfo(float).eps)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / 8.0  # -1/(error estimator order 7 + 1)

# status codes of shell_contact_ivp
FINISHED, EVENT, FAILED, BUDGET = 0, 1, -1, 2
# events, in the order of _Contact.events(): stop (only with a latch of finite mass),
# edge, separation, lift-off; all terminal, direction -1
EV_STOP, EV_EDGE, EV_SEPARATION, EV_LIFTOFF = 0, 1, 2, 3


@njit(cache=True)
def _rhs(y, P, w, k):
    nd = int(P[0])
    return shell_rhs(y, nd, w, k, P[1], P[2], P[3], P[4], P[5], P[6], P[7], int(P[8]),
                     P[9], P[10], P[11], P[12], int(P[13]), P[14], P[15])


@njit(cache=True)
def _events(y, P, w, cn, out):
    """The event functions at y (same formulas as lamsa.core.latch._Contact.events)."""
    nd = int(P[0])
    hold, wsum, y0, C = P[2], P[3], P[4], P[5]
    D, R, xe = P[9], P[10], P[11]
    gkind = int(P[8])
    F0, beta = P[16], P[17]
    X = y[2 * nd]
    V = y[2 * nd + 1]
    xi = max(min(X, xe) - D, 0.0)
    if gkind == 0:
        h = 0.5 * xi * xi / R
    else:
        h = xi * xi / (R + math.sqrt(max(R * R - xi * xi, 0.0)))
    wg = 0.0
    for i in range(nd):
        wg += w[i] * y[i]
    f = 1.0 - ((h - y0) - hold * (wsum - wg)) / C
    s = 0.0
    for i in range(nd):
        s += cn[i] * (y[i] - f)
    out[EV_STOP] = V
    out[EV_EDGE] = xe - X
    out[EV_SEPARATION] = f
    out[EV_LIFTOFF] = 0.5 / beta - F0 * (0.5 * f + s)


@njit(cache=True)
def _norm(x):
    s = 0.0
    for v in x:
        s += v * v
    return math.sqrt(s) / math.sqrt(x.size)


@njit(cache=True)
def _dense_eval(t, t_old, h, y_old, F, out):
    """The DOP853 dense output of one step at t (scipy's Dop853DenseOutput)."""
    x = (t - t_old) / h
    n = y_old.size
    for j in range(n):
        out[j] = 0.0
    for i in range(_NP):
        f = F[_NP - 1 - i]
        fac = x if i % 2 == 0 else 1.0 - x
        for j in range(n):
            out[j] = (out[j] + f[j]) * fac
    for j in range(n):
        out[j] += y_old[j]


@njit(cache=True)
def _event_root(ev, t_old, t_new, h, y_old, F, P, w, cn, ga, gb, tmp, evs, count):
    """Brent's method for event ``ev`` on the step's dense output, xtol = rtol = 4 eps
    (solve_ivp's solve_event_equation); ga, gb: the event at t_old and t_new."""
    a, b = t_old, t_new
    fa, fb = ga, gb
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    xtol = 4.0 * _EPS
    rtol = 4.0 * _EPS
    c, fc = a, fa
    d = b - a
    e = d
    for _ in range(200):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = b - a
            e = d
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if fb == 0.0 or abs(m) <= tol:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p = 2.0 * m * s
                q = 1.0 - s
            else:
                q = fa / fc
                r = fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            else:
                p = -p
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e = d
                d = p / q
            else:
                d = m
                e = m
        else:
            d = m
            e = m
        a, fa = b, fb
        if abs(d) > tol:
            b += d
        else:
            b += tol if m > 0 else -tol
        _dense_eval(b, t_old, h, y_old, F, tmp)
        _events(tmp, P, w, cn, evs)
        count[0] += 1
        fb = evs[ev]
    return b


@njit(cache=True)
def _integrate(y0, t0, t_bound, rtol, atol, P, w, k, cn, use_stop, budget, max_steps,
               A, B, Cc, E3, E5, Dm, AX, CX):
    n = y0.size
    nfev = 0
    # ---- initial derivative and step (scipy's select_initial_step, order 7)
    f = _rhs(y0, P, w, k)
    nfev += 1
    interval = abs(t_bound - t0)
    scale = np.empty(n)
    for j in range(n):
        scale[j] = atol + abs(y0[j]) * rtol
    d0 = _norm(y0 / scale)
    d1 = _norm(f / scale)
    if d0 < 1e-5 or d1 < 1e-5:
        h0 = 1e-6
    else:
        h0 = 0.01 * d0 / d1
    h0 = min(h0, interval)
    y1 = y0 + h0 * f
    f1 = _rhs(y1, P, w, k)
    nfev += 1
    d2 = _norm((f1 - f) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100 * h0, h1, interval)
    # ---- storage of the steps (grown by doubling)
    cap = 256
    ts = np.empty(cap + 1)
    hs = np.empty(cap)
    Ys = np.empty((cap + 1, n))
    Fs = np.empty((cap, _NP, n))
    ts[0] = t0
    Ys[0] = y0
    nst = 0
    K = np.empty((_NSE, n))
    t = t0
    y = y0.copy()
    g_old = np.empty(4)
    g_new = np.empty(4)
    evs = np.empty(4)
    tmp = np.empty(n)
    _events(y, P, w, cn, g_old)
    nfev += 1  # the lift-off event's body_state evaluates the right-hand side
    status = FINISHED
    ev_hit = -1
    t_ev = np.nan
    y_ev = np.full(n, np.nan)
    while True:
        if nfev > budget:
            status = BUDGET
            break
        if nst >= max_steps:
            status = FAILED
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        ok = False
        while True:
            if h_abs < min_step:
                break
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            # ---- one Runge-Kutta step (scipy's rk_step)
            for j in range(n):
                K[0, j] = f[j]
            for s in range(1, _NS):
                ys = y.copy()
                for j in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += K[r, j] * A[s, r]
                    ys[j] = y[j] + acc * h
                K[s] = _rhs(ys, P, w, k)
                nfev += 1
            if nfev + 1 > budget:  # the stages and f_new below: over the budget
                break
            y_new = np.empty(n)
            for j in range(n):
                acc = 0.0
                for r in range(_NS):
                    acc += K[r, j] * B[r]
                y_new[j] = y[j] + h * acc
            f_new = _rhs(y_new, P, w, k)
            nfev += 1
            K[_NS] = f_new
            # ---- the error norm of DOP853 (scipy's _estimate_error_norm)
            e5 = 0.0
            e3 = 0.0
            for j in range(n):
                sc = atol + max(abs(y[j]), abs(y_new[j])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(_NS + 1):
                    a5 += K[r, j] * E5[r]
                    a3 += K[r, j] * E3[r]
                a5 /= sc
                a3 /= sc
                e5 += a5 * a5
                e3 += a3 * a3
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if err < 1:
                if err == 0:
                    factor = _MAX_FACTOR
                else:
                    factor = min(_MAX_FACTOR, _SAFETY * err ** _ERR_EXP)
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                ok = True
                break
            h_abs *= max(_MIN_FACTOR, _SAFETY * err ** _ERR_EXP)
            rejected = True
        if nfev + 1 > budget:
            status = BUDGET
            break
        if not ok:
            status = FAILED
            break
        # ---- dense output of the accepted step (scipy's _dense_output_impl)
        for s in range(_NS + 1, _NSE):
            ys = y.copy()
            for j in range(n):
                acc = 0.0
                for r in range(s):
                    acc += K[r, j] * AX[s - _NS - 1, r]
                ys[j] = y[j] + acc * h
            K[s] = _rhs(ys, P, w, k)
            nfev += 1
        if nfev + 1 > budget:  # the lift-off event's evaluation below
            status = BUDGET
            break
        if nst >= cap:
            cap2 = 2 * cap
            ts2 = np.empty(cap2 + 1)
            ts2[:nst + 1] = ts[:nst + 1]
            hs2 = np.empty(cap2)
            hs2[:nst] = hs[:nst]
            hs = hs2
            Ys2 = np.empty((cap2 + 1, n))
            Ys2[:nst + 1] = Ys[:nst + 1]
            Fs2 = np.empty((cap2, _NP, n))
            Fs2[:nst] = Fs[:nst]
            ts, Ys, Fs, cap = ts2, Ys2, Fs2, cap2
        Fst = Fs[nst]
        hs[nst] = h
        for j in range(n):
            dy = y_new[j] - y[j]
            Fst[0, j] = dy
            Fst[1, j] = h * K[0, j] - dy
            Fst[2, j] = 2 * dy - h * (f_new[j] + K[0, j])
        for i in range(_NP - 3):
            for j in range(n):
                acc = 0.0
                for r in range(_NSE):
                    acc += Dm[i, r] * K[r, j]
                Fst[3 + i, j] = h * acc
        t_old = t
        y_old = y
        t = t_new
        y = y_new
        f = f_new
        nst += 1
        ts[nst] = t
        Ys[nst] = y
        # ---- events (solve_ivp's find_active_events / handle_events, all terminal)
        _events(y, P, w, cn, g_new)
        nfev += 1
        nroot = np.zeros(1, np.int64)
        best = np.inf
        for ev in range(4):
            if ev == EV_STOP and not use_stop:
                continue
            down = g_old[ev] >= 0 and g_new[ev] <= 0
            if down:
                root = _event_root(ev, t_old, t, h, y_old, Fst, P, w, cn, g_old[ev],
                                   g_new[ev], tmp, evs, nroot)
                if ev == EV_LIFTOFF:  # its evaluations go through the right-hand side
                    nfev += 2 + nroot[0]
                    if nfev > budget:
                        status = BUDGET
                        break
                if root < best:
                    best = root
                    ev_hit = ev
        if status == BUDGET:
            break
        if ev_hit >= 0:
            t_ev = best
            _dense_eval(t_ev, t_old, h, y_old, Fst, y_ev)
            ts[nst] = t_ev
            Ys[nst] = y_ev
            status = EVENT
            break
        for ev in range(4):
            g_old[ev] = g_new[ev]
        if t - t_bound >= 0:
            status = FINISHED
            break
    return (status, ev_hit, t_ev, y_ev, ts[:nst + 1].copy(), hs[:nst].copy(),
            Ys[:nst + 1].copy(), Fs[:nst].copy(), nfev)


class DenseSolution:
    """The dense output of a :func:`shell_contact_ivp` run: ``sol(t)`` for a scalar t
    (state vector) or an array (states in columns), as ``solve_ivp``'s ``sol``; ``t``:
    the step ends (the last one the event time)."""

    def __init__(self, ts, hs, Fs, Ys):
        self.t, self._h, self._F, self._Y = ts, hs, Fs, Ys

    def __call__(self, t):
        t = np.asarray(t, dtype=float)
        tt = np.atleast_1d(t).ravel()
        # the step of each t: solve_ivp's OdeSolution picks it the same way
        seg = np.clip(np.searchsorted(self.t, tt, side="left") - 1, 0, self._h.size - 1)
        out = _dense_many(tt, seg, self.t, self._h, self._Y, self._F)
        return out[0] if t.ndim == 0 else out.T


@njit(cache=True)
def _dense_many(tt, seg, ts, hs, Ys, Fs):
    out = np.empty((tt.size, Ys.shape[1]))
    for i in range(tt.size):
        s = seg[i]
        _dense_eval(tt[i], ts[s], hs[s], Ys[s], Fs[s], out[i])
    return out


def shell_contact_ivp(cx, t0: float, t_bound: float, y0, rtol: float, atol: float,
                      budget: int, max_steps: int = 10_000_000):
    """Integrate the shell contact of ``cx`` (a ``lamsa.core.latch._Contact``) from t0
    until its first terminal event or ``t_bound``, as ``solve_ivp(cx.rhs, (t0, t_bound),
    y0, method="DOP853", rtol=rtol, atol=atol, events=cx.events()[0],
    dense_output=True)`` does.

    Returns (status, event index or -1, DenseSolution, final t, final y, nfev): status
    FINISHED (t_bound reached), EVENT (the state at the event time), FAILED (step too
    small) or BUDGET (more than ``budget`` right-hand sides, counted as the solve_ivp
    path counts them: the stages, the dense output's extra stages and the lift-off
    event's evaluations).
    """
    b = cx.b
    (nd, w, k, c, hold, wsum, y0c, C, gain, mu, gk, D, R, xe, xcap, mk, mf, ms) = cx._kargs
    P = np.array([nd, c, hold, wsum, y0c, C, gain, mu, gk, D, R, xe, xcap, mk, mf, ms,
                  float(b.F0), float(b.beta)], dtype=float)
    cn = np.ascontiguousarray(b.cn, dtype=float)
    y0 = np.ascontiguousarray(y0, dtype=float)
    status, ev, t_ev, y_ev, ts, hs, Ys, Fs, nfev = _integrate(
        y0, float(t0), float(t_bound), float(rtol), float(atol), P, w, k, cn,
        bool(cx.gain > 0), int(budget), int(max_steps), _A, _B, _C, _E3, _E5, _D,
        _A_EXTRA, _C_EXTRA)
    sol = DenseSolution(ts, hs, Fs, Ys) if hs.size else None
    return int(status), int(ev), sol, float(ts[-1]), Ys[-1].copy(), int(nfev)
