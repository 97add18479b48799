"""Lift-off of a column of beta with the modal set-up compiled: the fast path of efficiency curves.

Beyond the paper.  :func:`lamsa.core.shell.sweep_kernels.solve_column` spends ~90 % of a
small column's time building the modal series in Python (:class:`ModalSeries`, the split
bounds, the no-jump certificates) and ~10 % in the compiled march.  Along an efficiency
curve most points are a plain lift-off: every threshold of the column is crossed, certified,
in the first stretch of the march.  :func:`column_roots` builds exactly the march's inputs
(the weighted modal state A_n, the exponents s_n, K', the velocity weights and the split
bounds of :mod:`lamsa.core.shell.sweep_kernels`, the same formulas: SI eq:an, eq:bn, eq:R
in the regular form of docs/model.md) in one compiled call, runs the same
:func:`~lamsa.core.shell.sweep_kernels.march` over the same first stretch, and returns the
answer only where **every** beta of the column ends in a certified root there.  Anything
else (a no-jump, which needs the certificates; a near-graze; tau = 0; over-damped modes;
a mode policy other than 'converged') returns None, and the caller solves the column with
``solve_column``, so each answer is one ``solve_column`` would give (to rounding of the
coefficients, far inside the truncation bound eps the certificate carries).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .jump import DEFAULT_RTOL
from .sweep_kernels import (
    ST_ROOT,
    _modes_nb,
    _tail_sum_nb,
    march,
    step_table,
)

__all__ = ["column_roots"]

#: as solve_column: the largest mode count the 'converged' policy may ask for
_N_CAP = 400_001


@njit(cache=True, nogil=True, error_model="numpy")
def _setup(tau, H, n_modes, om):
    """The march's inputs for Y = S (sigma = +1) with odd modes n = 1, 3, ..., <= n_modes.

    As ModalSeries + sweep_kernels._family_arrays + _split_bounds (the same formulas):
    c_n = 2 sin(n pi/2)/(n pi), D_n = 1 - H tau + lambda_n tau^2, a_n = (1 - H tau)/D_n,
    b_n = lambda_n tau/D_n + H a_n/2, A_n = c_n (a_n - i b_n/omega_n), s_n = -H/2 + i omega_n;
    K' = 1/2 - sum_{all n} c_n a_n and W_c = 5/384 - sum_{all n} w_n a_n with the modes
    beyond the series summed explicitly (modal._quasi_static_sums); ``om`` holds omega_n
    from the step table (bit-identical to the march's factors)."""
    m = (n_modes + 1) // 2
    Ar = np.empty(m)
    Ai = np.empty(m)
    sr = np.empty(m)
    si = np.empty(m)
    nv = min(m, 101)
    Eqr = np.empty(nv)
    Eqi = np.empty(nv)
    q1 = 1.0 - H * tau
    Kc = 0.5
    Wc = 5.0 / 384.0
    for k in range(m):
        n = 2.0 * k + 1.0
        sg = 1.0 if (k % 2) == 0 else -1.0  # sin(n pi/2) for n = 2k + 1
        npi = n * math.pi
        lam = npi**4
        c = 2.0 * sg / npi
        w = om[k]
        D = q1 + lam * tau * tau
        a = q1 / D
        b = lam * tau / D + 0.5 * H * a
        Ar[k] = c * a
        Ai[k] = -c * b / w
        sr[k] = -0.5 * H
        si[k] = w
        wn = 4.0 * sg / (npi * lam)
        Kc -= c * a
        Wc -= wn * a
        if k < nv:
            er = wn * (b - 0.5 * H * a)
            ei = wn * (a * w * w + 0.5 * H * b) / w
            # Eq = E / A (complex division)
            den = Ar[k] * Ar[k] + Ai[k] * Ai[k]
            Eqr[k] = (er * Ar[k] + ei * Ai[k]) / den
            Eqi[k] = (ei * Ar[k] - er * Ai[k]) / den
    # the quasi-static part beyond the series (modal._quasi_static_sums)
    qa = abs(q1)
    m_alt = (2.0 * qa / (math.pi**5 * tau**2 * 1e-17)) ** 0.2 if qa > 0 else 0.0
    n_last = 2 * m - 1
    M = int(max(4.0 * n_last, min(m_alt + 2.0, 40001.0)))
    first = n_last + 2
    for n_i in range(first, M + 1, 2):
        n = float(n_i)
        sg = 1.0 if ((n_i // 2) % 2) == 0 else -1.0
        npi = n * math.pi
        lam = npi**4
        an = q1 / (q1 + lam * tau * tau)
        Kc -= 2.0 * sg / npi * an
        Wc -= 4.0 * sg / (npi * lam) * an
    # split points cut = 0, 1, 2, 4, ..., m and the bounds of sweep_kernels._split_bounds
    nk = 2
    c2 = 1
    while c2 < m:
        nk += 1
        c2 *= 2
    cut = np.empty(nk, np.int64)
    cut[0] = 0
    c2 = 1
    i = 1
    while c2 < m:
        cut[i] = c2
        i += 1
        c2 *= 2
    cut[nk - 1] = m
    ca = np.zeros(m + 1)
    c1 = np.zeros(m + 1)
    cc2 = np.zeros(m + 1)
    for k in range(m):
        amp = math.hypot(Ar[k], Ai[k])
        sabs = math.hypot(sr[k], si[k])
        ca[k + 1] = ca[k] + amp
        c1[k + 1] = c1[k] + amp * sabs
        cc2[k + 1] = cc2[k] + amp * sabs * sabs
    ahigh = np.empty(nk)
    lhigh = np.empty(nk)
    m2low = np.empty(nk)
    for i in range(nk):
        ahigh[i] = ca[m] - ca[cut[i]]
        lhigh[i] = c1[m] - c1[cut[i]]
        m2low[i] = cc2[cut[i]]
    return Ar, Ai, sr, si, Eqr, Eqi, Kc, Wc, cut, ahigh, lhigh, m2low


def column_roots(tau: float, H: float, beta: np.ndarray, sign: int = -1,
                 rtol: float = DEFAULT_RTOL, t_rtol: float = 1e-6):
    """(t_jump, t_jump_error, takeoff_velocity, efficiency_percent) arrays for every beta,
    or None where not every beta of the column lifts off, certified, in the first stretch
    of the march (module docstring; the caller then uses ``solve_column``).

    Beyond the paper; the 'converged' mode policy of :func:`solve_column` (the largest
    mode count any beta needs for ``rtol`` on R), its certified first passage and its
    velocity formula.  ``beta`` must lie in the model's range (checked by the caller).
    """
    beta = np.asarray(beta, dtype=float)
    if not (tau > 0) or H * H / 4.0 >= math.pi**4:
        return None
    F0 = 6.0 * sign + 5.0 / (8.0 * beta)
    if np.any(F0 == 0):
        return None
    R0 = 0.5 / beta - 0.5 * F0
    tol_S = rtol * np.maximum(np.abs(R0), 0.5 / beta) / np.abs(F0)
    n_modes = int(_modes_nb(float(tau), float(H), float(np.min(tol_S)), _N_CAP))
    if n_modes <= 0:
        return None
    eps = _tail_sum_nb(float(tau), float(H), n_modes)
    if not math.isfinite(eps):
        return None
    m = (n_modes + 1) // 2
    tab = step_table(float(H), m)
    Ar, Ai, sr, si, Eqr, Eqi, Kc, Wc, cut, ahigh, lhigh, m2low = _setup(
        float(tau), float(H), n_modes, tab.om)
    s = sr + 1j * si
    Eq0 = Eqr + 1j * Eqi
    hj = tab.hj
    rfac = np.exp(-hj / tau)
    P = 2.0 / math.pi
    E0 = 3.0 / 8.0 - sign / (192.0 * beta) - 1.0 / (10240.0 * beta**2)
    nb = beta.size
    t_jump = np.empty(nb)
    t_err = np.empty(nb)
    V = np.empty(nb)
    for sigma, sel in ((1.0, F0 < 0), (-1.0, F0 > 0)):
        idx = np.flatnonzero(sel)
        if idx.size == 0:
            continue
        q = 0.5 / (beta[idx] * np.abs(F0[idx]))
        order = np.argsort(q, kind="stable")
        idx, q = idx[order], q[order]
        lam = np.ascontiguousarray(-q)
        J = lam.size
        st = np.zeros(J, np.int64)
        tr = np.full(J, np.nan)
        te = np.full(J, np.nan)
        vel = np.zeros(J)
        mloc = np.full(J, np.inf)
        msmp = np.full(J, np.inf)
        wr = sigma * Ar
        wi = sigma * Ai
        # as solve_column: A, Eq and K' flip with the family, W_c does not (V/F0 is the
        # series' own, whatever the sign of F0)
        Eq = sigma * Eq0
        t1 = tau * max(0.0, math.log(100.0 / q[0])) + 2 * P
        _, _, j, _ = march(0.0, 1.0, wr, wi, tab.om, np.ascontiguousarray(Eq), s, hj, tab.RR,
                           tab.RI, tab.have, rfac, sigma * Kc, float(tau), cut, ahigh, lhigh,
                           m2low, float(H), eps, Wc, lam, 0, t1, t_rtol, st, tr, te, vel,
                           mloc, msmp, np.array([np.inf]))
        if j < J or np.any(st != ST_ROOT) or np.any(te > 1e-4 * np.maximum(tr, 1e-3)):
            return None
        t_jump[idx] = tr
        t_err[idx] = te
        V[idx] = F0[idx] * vel
    eff = 100.0 * 0.5 * V * V / E0
    return t_jump, t_err, V, eff
