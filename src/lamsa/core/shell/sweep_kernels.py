"""Compiled kernels of the column solver: certified first passage of S below many thresholds.

Beyond the paper (which scans every (beta, tau, H) point with Chebfun, SI "Phase
diagram").  The modal sums of SI eq:R give R(T) = 1/(2 beta) - F0(beta) S(T; tau, H)
with S independent of beta (see :mod:`lamsa.core.shell.modal`).  For a fixed
(tau, H) the lift-off of *every* beta is a first passage of one function,

    Y(T) = sigma S(T) <= lambda_beta,   sigma = -sign(F0),  lambda = -1/(2 beta |F0|),

so one march along T serves a whole column of beta.  With the under-damped modes
written as z_n(T) = exp((-H/2 + i omega_n) T),

    S(T)  = K' f(T) + Re sum_n A_n z_n(T),      A_n = c_n (a_n - i b_n/omega_n),
    S'(T) = -K' f(T)/tau + Re sum_n A_n (-H/2 + i omega_n) z_n(T),
    K'    = 1/2 - sum_{all n} c_n a_n,  f(T) = exp(-T/tau),

and the march carries the weighted state w_n = A_n z_n (sigma folded into A and K'),
advanced by steps h_j = h_max 2^(-j/4) whose factors rho_j,n = exp((-H/2 + i omega_n)
h_j) depend on H only (one lazily filled table per H and thread serves every tau): an
evaluation costs one complex multiply-add per mode and no trigonometric call.

Certificate (shifted by the rigorous truncation bound eps of |S - S_N|): every
step is cleared *before* it is taken.  For splits k (low modes n < cut_k, cut =
0, 1, 2, 4, ..., N; prefix sums recorded in the same pass as the full sum) and T = a + x,

    (i)  Y >= Y_lo(a) + Y_lo'(a) x - M2_lo x^2/2 - A_hi - eps,
    (ii) Y >= Y(a) + (Y_lo'(a) - L_hi) x - M2_lo x^2/2 - eps,

with M2_lo = |K'| f(a)/tau^2 + e^{-Ha/2} sum_lo |A_n s_n^2|, A_hi = e^{-Ha/2}
sum_hi |A_n| and L_hi = e^{-Ha/2} sum_hi |A_n s_n| (|z_n| = e^{-HT/2} decreases);
the march steps by the largest tabulated step below the largest x for which some
bound stays above the strictest pending threshold lambda*, which clears it for every
pending beta.  Low modes have a small second-derivative bound, high modes a small
amplitude sum, so near a root or a shallow dip the steps shrink much faster than
with one global Lipschitz constant.  A crossing is proven where Y + eps <= lambda,
by a probe just past the Newton prediction of the root; the bracket [a, b] (a
cleared, crossing proven at b) shrinks until b - a <= t_tol, and the first root
of the full series lies in (a, b].  A point that can neither be cleared nor shown
to cross is a near-graze: the beta is flagged uncertain (the caller retries it with
4x, then 16x the modes, and re-solves what is left with :func:`lamsa.core.shell.jump.jump`).
"""

from __future__ import annotations

import math
import sys
import threading
from dataclasses import dataclass

import numpy as np
from numba import njit, uint64

from .. import limits
from .._validate import check_sign
from ..limits import SERIES_MODES_MAX
from .jump import DEFAULT_RTOL, _sup_t_exp, jump, resolve_modes
from .modal import ModalSeries, ShellParameters, _tail_sum, modes_for_tolerance


def _import_numba_without_blas_probe() -> None:
    """Import numba's array-math layer without its import-time BLAS probe (issue 20, cold start).

    ``numba.np.arraymath`` imports ``scipy.linalg.cython_blas`` when it is first imported
    (numba loads it with the first compiled or cached function) only to decide whether
    np.correlate/np.convolve in jitted code use BLAS for their inner product; that import
    pulls in scipy.linalg and numpy.f2py, ~0.2 s of CPU the phase path never uses (no kernel
    here calls np.dot, np.linalg, np.correlate or np.convolve).  With the probe failing,
    those two use numba's own loop; np.dot/np.linalg still import scipy's BLAS when a kernel
    that uses them is compiled (numba.np.linalg.ensure_blas), so nothing else changes.
    Skipped where scipy.linalg or numba.np.arraymath is loaded already (nothing to spare).
    """
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    key = "scipy.linalg.cython_blas"
    sys.modules[key] = None  # type: ignore[assignment]  # makes `import key` raise ImportError
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        if sys.modules.get(key, 0) is None:
            del sys.modules[key]


_import_numba_without_blas_probe()

__all__ = ["march", "step_table", "step_sizes", "solve_column", "column_modes", "ColumnResult",
           "ColumnPrep"]

#: floating-point licences of the small scalar kernels: contraction (FMA), reassociation,
#: reciprocals, no signed zeros; not 'nnan'/'ninf' (inf widths are meaningful) nor 'afn'.
#: Their rounding differences are far inside the 0.999 safety factor on every width.
_FM = {"nsz", "arcp", "contract", "reassoc"}

#: number of tabulated step levels below h_max (ratio 2^(1/LEVEL_SPLIT) between levels)
LEVEL_SPLIT = 4
N_LEVELS = 48 * LEVEL_SPLIT

ST_PENDING = 0
ST_ROOT = 1
ST_UNCERTAIN = 2
#: evaluations the march may spend on one threshold (tiny steps past a shallow dip)
#: before it hands the point to jump()
GRAZE_EVALS = 20_000
#: near-grazing points of a column are retried in the kernel with these many times the
#: modes, in turn (jump() gets what the last retry cannot settle)
RETRY_MODE_FACTORS = (4, 16)
#: largest tabulated step (the split bounds make the release term harmless)
H_MAX = 1.0 / math.pi**2


def step_sizes(h_max: float = H_MAX) -> np.ndarray:
    """The tabulated steps h_j = h_max 2^(-j/LEVEL_SPLIT), j = 0..N_LEVELS-1."""
    return h_max * 2.0 ** (-np.arange(N_LEVELS, dtype=float) / LEVEL_SPLIT)


@dataclass
class StepTable:
    """rho_j,n = exp((-H/2 + i omega_n) h_j) for the first ``width`` odd modes at one H.

    omega_n = sqrt((n pi)^4 - H^2/4) is computed exactly as in
    :class:`lamsa.core.shell.modal.ModalSeries`, and rho does not depend on tau: one
    table serves every column at this H.  Rows are filled on first use by the march
    (``have``), since a column uses a few dozen of the N_LEVELS step sizes.
    """

    H: float
    width: int
    om: np.ndarray
    hj: np.ndarray
    RR: np.ndarray
    RI: np.ndarray
    have: np.ndarray
    #: the exponents s_n = -H/2 + i omega_n and |s_n| (the same expressions as
    #: :func:`_family_arrays` and :func:`_split_bounds` evaluate: sliced, equal values)
    s: np.ndarray | None = None
    abs_s: np.ndarray | None = None


# one table per thread (rows are filled lazily inside the compiled march, so a table
# is never shared between threads)
_TABLES = threading.local()


def step_table(H: float, n_odd: int) -> StepTable:
    """The calling thread's table for damping H with at least ``n_odd`` modes."""
    cache = getattr(_TABLES, "cache", None)
    if cache is None:
        cache = _TABLES.cache = {}
    tab = cache.get(H)
    if tab is None or tab.width < n_odd:
        width = 1 << max(6, int(math.ceil(math.log2(max(n_odd, 1)))))
        n = np.arange(1, 2 * width, 2, dtype=float)
        om = np.sqrt((n * math.pi) ** 4 - 0.25 * H**2)
        s = -0.5 * H + 1j * om
        tab = StepTable(H, width, om, step_sizes(), np.empty((N_LEVELS, width)),
                        np.empty((N_LEVELS, width)), np.zeros(N_LEVELS, np.uint8), s, np.abs(s))
        if len(cache) >= 4:
            cache.clear()
        cache[H] = tab
    return tab


@njit(cache=True, nogil=True)
def _ensure_level(RR, RI, have, om, H, hj, lev):
    """Fill row ``lev`` of the step table on first use."""
    if have[lev] == 0:
        h = hj[lev]
        e = math.exp(-0.5 * H * h)
        for n in range(RR.shape[1]):
            x = om[n] * h
            RR[lev, n] = e * math.cos(x)
            RI[lev, n] = e * math.sin(x)
        have[lev] = 1


@njit(cache=True, nogil=True, fastmath=True)
def _velocity(wr, wi, Eq, s, delta, fval, tau, Wv):
    """V/F0 at t + delta from the weighted state w_n = A_n z_n at t: f' W_c + Re sum
    Eq_n w_n exp(s_n delta), Eq_n = E_n/A_n (third-order Taylor of exp(s delta); the
    weights E_n ~ n^-5 make the error negligible for the tiny delta used)."""
    acc = 0.0
    for n in range(Eq.shape[0]):
        x = s[n] * delta
        e = Eq[n] * (1.0 + x * (1.0 + x * (0.5 + x / 6.0)))
        acc += e.real * wr[n] - e.imag * wi[n]
    fp = -fval * math.exp(-delta / tau) / tau if tau > 0 else 0.0
    return fp * Wv + acc


@njit(cache=True, nogil=True, fastmath=True)
def _probe_cross(wr, wi, rr, ri, cut, ahigh, ea, base, thr):
    """Is Y <= thr one tabulated step ahead?  (state unchanged)

    Y = base + Re sum w_n rho_n is summed from the low modes up, split by split; after
    the modes n < cut[k] the rest is within +-e^{-Ha/2} sum_{n >= cut[k]} |A_n| (|w_n|
    only decreases), so the answer is often proven before the high modes are read.
    Returns (proven Y <= thr, the partial value of Y)."""
    y = 0.0
    start = uint64(0)
    for k in range(cut.shape[0]):
        stop = uint64(cut[k])
        for n in range(start, stop):
            y += wr[n] * rr[n] - wi[n] * ri[n]
        v = base + y
        r = ea * ahigh[k]
        if v + r <= thr:
            return True, v
        if v - r > thr:
            return False, v
        start = stop
    return False, base + y


@njit(cache=True, nogil=True)
def _probe_level(wr, wi, RR, RI, have, om, H, hj, lev, cut, ahigh, ea, base, thr):
    """:func:`_probe_cross` one step h_lev ahead (the table row filled on first use)."""
    _ensure_level(RR, RI, have, om, H, hj, lev)
    return _probe_cross(wr, wi, RR[lev], RI[lev], cut, ahigh, ea, base, thr)


@njit(cache=True, nogil=True, fastmath=True)
def _commit(wr, wi, rr, ri, om, H, cut, ylo, yplo):
    """Advance the state in place, w <- w rho, and return (Re sum w, Re sum s w) with the
    prefix sums over the first cut[k] modes in ylo[k], yplo[k] (the 'low' parts of the
    split bounds); Re(s w) = -H/2 Re w - omega Im w."""
    y = 0.0
    yo = 0.0
    start = uint64(0)  # unsigned: no negative-index wraparound, so the loop vectorises
    for k in range(cut.shape[0]):
        stop = uint64(cut[k])
        for n in range(start, stop):
            vr = wr[n] * rr[n] - wi[n] * ri[n]
            vi = wr[n] * ri[n] + wi[n] * rr[n]
            wr[n] = vr
            wi[n] = vi
            y += vr
            yo += om[n] * vi
        ylo[k] = y
        yplo[k] = -0.5 * H * y - yo
        start = stop
    return y, -0.5 * H * y - yo


#: levels per factor e of the step (the guess of :func:`_level_at_most`)
_LEVELS_PER_E = LEVEL_SPLIT / math.log(2.0)


@njit(cache=True, error_model="numpy")
def _level_at_most(hj, w):
    """Index of the largest tabulated step <= w (the smallest step if none)."""
    n = hj.shape[0]
    if w >= hj[0]:
        return 0
    # hj is decreasing geometrically (ratio 2^(1/LEVEL_SPLIT)): direct index, then fix
    # up (the loops make the answer exact whatever the guess)
    k = int(math.log(hj[0] / w) * _LEVELS_PER_E)
    k = min(max(k, 0), n - 1)
    while k < n - 1 and hj[k] > w:
        k += 1
    while k > 0 and hj[k - 1] <= w:
        k -= 1
    return k


@njit(cache=True, error_model="numpy")
def _level_at_least(hj, w):
    """Index of the smallest tabulated step >= w (0 if w > hj[0])."""
    k = _level_at_most(hj, w)
    if hj[k] < w and k > 0:
        k -= 1
    return k


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _quad_width(G, b1, M2):
    """Largest w with G + b1 x - M2 x^2/2 > 0 on [0, w] (G > 0, M2 >= 0)."""
    if M2 <= 0.0:
        return math.inf if b1 >= 0.0 else G / (-b1)
    disc = math.sqrt(b1 * b1 + 2.0 * M2 * G)
    if b1 >= 0.0:
        return (b1 + disc) / M2
    return 2.0 * G / (disc - b1)


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _clear_width(ya, ypa, f, ea, Kp, tau, inv_tau, eps, lam, ylo, yplo,
                 ahigh, lhigh, m2low):
    """Certified clearing width from the current point (module docstring, split bounds).

    For every split k (low modes n < cut[k], high modes bounded uniformly):
    (i)  Y >= Y_lo(a) + Y_lo'(a) x - M2_lo x^2/2 - A_hi - eps,
    (ii) Y >= Y(a) + (Y_lo'(a) - L_hi) x - M2_lo x^2/2 - eps,
    with M2_lo = |K'| f/tau^2 + e^{-Ha/2} sum_lo |A_n s_n^2|, A_hi = e^{-Ha/2} sum_hi |A_n|,
    L_hi = e^{-Ha/2} sum_hi |A_n s_n| (|z_n(T)| = e^{-HT/2} decreases); returns the
    largest x for which some bound stays above lam (0 if none)."""
    best = 0.0
    fK = abs(Kp) * f
    G2 = ya - eps - lam
    # from the last split down: the widest bound is usually one of the last (few high
    # modes), and the others are then rejected by _below without a square root
    for k in range(ylo.shape[0] - 1, -1, -1):
        M2 = fK * inv_tau * inv_tau + ea * m2low[k]
        yl = Kp * f + ylo[k]
        ypl = -Kp * f * inv_tau + yplo[k]
        G = yl - ea * ahigh[k] - eps - lam
        if G > 0.0 and not _below(G, ypl, M2, best):
            w = _quad_width(G, ypl, M2)
            if w > best:
                best = w
        G = G2
        b1 = ypl - ea * lhigh[k]
        if G > 0.0 and not _below(G, b1, M2, best):
            w = _quad_width(G, b1, M2)
            if w > best:
                best = w
    return best


@njit(cache=True, fastmath=_FM, error_model="numpy")
def _below(G, b1, M2, best):
    """Is :func:`_quad_width` (G, b1, M2) proven below ``best`` without its square root?

    For b1 < 0 the width 2G/(disc - b1), disc = sqrt(b1^2 + 2 M2 G) >= max(-b1,
    sqrt(2 M2 G)), is at most G/(-b1) and at most sqrt(2G/M2); the relative margin 1e-9
    exceeds any rounding of either test or of the width itself, so a candidate skipped
    here could not have raised the maximum: :func:`_clear_width` returns the same value
    (issue 20: the splits' square roots were a fifth of the march on few-mode columns)."""
    if best <= 0.0 or b1 >= 0.0:
        return False
    g = G * (1.0 + 1e-9)
    return g <= best * (-b1) or 2.0 * g <= best * best * M2


@njit(cache=True, nogil=True, error_model="numpy")
def march(
    t, f, wr, wi, om, Eq, s, hj, RR, RI, have, rfac, Kp, tau, cut, ahigh, lhigh, m2low, H,
    eps, Wv, lam, j, t_end, t_rtol,
    status, t_root, t_err, vel, minloc, minsamp,
    loc_min,
):
    """Certified first passage of Y = sigma S below the sorted thresholds ``lam``.

    The state is the weighted modal state w_n = A_n z_n(t) (real parts ``wr``,
    imaginary parts ``wi``, advanced in place; sigma folded into A and K' by
    :func:`_family_arrays`), so Y = K' f + Re sum w_n and
    Y' = -K' f/tau + Re sum s_n w_n; ``RR``, ``RI`` hold rho_j,n for the
    tabulated steps ``hj`` (any number of columns >= the number of modes; row j is
    filled on first use, flagged in ``have``; ``om`` has the table's width).
    Resumable: starts at time ``t`` with release value ``f`` and state ``w``,
    pending thresholds lam[j:] (descending), and stops at ``t_end`` or when every
    threshold is resolved.  Every step is cleared *before* it is taken by the split
    second-order bounds of :func:`_clear_width` (no rejected steps); a crossing is
    proven by a probe just past the Newton prediction of the root.  Fills, per
    threshold: ``status`` (1 root, 2 near-graze, uncertain), ``t_root`` and its
    certified bracket width ``t_err``, ``vel`` (V/F0 at the root), ``minloc``
    (smallest sampled local minimum of Y before the root, +inf if none) and
    ``minsamp`` (smallest sample so far).  ``loc_min`` (1-element array) carries the
    running smallest local minimum.

    Returns (t, f, j, n_evals).
    """
    nm = wr.shape[0]
    nk = cut.shape[0]
    ylo = np.empty(nk)
    yplo = np.empty(nk)
    inv_tau = 1.0 / tau if tau > 0 else 0.0
    # sums at the current state (a zero step: rho = 1)
    one_r = np.ones(nm)
    one_i = np.zeros(nm)
    y0, yp0 = _commit(wr, wi, one_r, one_i, om, H, cut, ylo, yplo)
    ya = Kp * f + y0
    ypa = -Kp * f * inv_tau + yp0
    n_evals = 1
    J = lam.shape[0]
    prev_dir = 0.0
    smin = ya
    while j < J and t == 0.0 and ya + eps <= lam[j]:  # R0 <= 0: lift-off at once
        status[j] = ST_ROOT
        t_root[j] = 0.0
        t_err[j] = 0.0
        vel[j] = _velocity(wr, wi, Eq, s, 0.0, f, tau, Wv)
        minloc[j] = math.inf
        minsamp[j] = ya
        j += 1
    while j < J and t < t_end:
        lamj = lam[j]
        b = math.inf
        yb = 0.0
        graze = False
        ev0 = n_evals
        while True:
            t_tol = t_rtol * max(t, 1e-3)
            if b < math.inf and b - t <= t_tol:
                break
            ea = math.exp(-0.5 * H * t)
            wc = 0.999 * _clear_width(ya, ypa, f, ea, Kp, tau, inv_tau, eps, lamj,
                                      ylo, yplo, ahigh, lhigh, m2low)
            if b < math.inf:
                wc = min(wc, b - t)
            # probe for a proven crossing just past the Newton prediction of the root
            if ypa < 0.0 and b - t > t_tol:
                dx = (ya + eps - lamj) / (-ypa)
                dx = max(dx, wc) + 0.3 * t_tol
                lx = _level_at_least(hj, dx)
                if hj[lx] >= dx and t + hj[lx] < b and hj[lx] < 4.0 * max(wc, t_tol):
                    crossed, yw = _probe_level(wr, wi, RR, RI, have, om, H, hj, lx, cut, ahigh,
                                               ea, Kp * f * rfac[lx], lamj - eps)
                    n_evals += 1
                    if crossed:
                        b = t + hj[lx]
                        yb = yw
                        continue
            lev = _level_at_most(hj, wc)
            if hj[lev] > wc or hj[lev] < 1e-11 * max(t, 1e-3) or n_evals - ev0 > GRAZE_EVALS:
                # cannot clear a useful step: shrink the bracket from the right by
                # probes for a proven crossing inside it, or a near-graze
                if b < math.inf:
                    shrunk = False
                    lp = _level_at_most(hj, 0.5 * (b - t))
                    while hj[lp] >= 0.25 * t_tol and t + hj[lp] < b:
                        crossed, yw = _probe_level(wr, wi, RR, RI, have, om, H, hj, lp, cut, ahigh,
                                                   ea, Kp * f * rfac[lp], lamj - eps)
                        n_evals += 1
                        if crossed:
                            b = t + hj[lp]
                            yb = yw
                            shrunk = True
                            break
                        lp += LEVEL_SPLIT  # half the step
                        if lp >= hj.shape[0]:
                            break
                    if shrunk:
                        continue
                    break
                t_cap = 1e-4 * max(t, 1e-3)
                lp = _level_at_most(hj, 0.25 * t_tol)
                while lp > 0 and hj[lp] < t_cap:
                    lp -= 1
                    crossed, yw = _probe_level(wr, wi, RR, RI, have, om, H, hj, lp, cut, ahigh,
                                               ea, Kp * f * rfac[lp], lamj - eps)
                    n_evals += 1
                    if crossed:
                        b = t + hj[lp]
                        yb = yw
                        break
                if b < math.inf:
                    break
                graze = True
                break
            w = hj[lev]
            _ensure_level(RR, RI, have, om, H, hj, lev)
            y1, yp1 = _commit(wr, wi, RR[lev], RI[lev], om, H, cut, ylo, yplo)
            n_evals += 1
            fb = f * rfac[lev]
            yw = Kp * fb + y1
            ypw = -Kp * fb * inv_tau + yp1
            t = t + w
            f = fb
            if prev_dir < 0.0 and ypw >= 0.0:
                m = min(ya, yw)  # the minimum lies in this step
                if m < loc_min[0]:
                    loc_min[0] = m
            if ypw != 0.0:
                prev_dir = ypw
            if yw < smin:
                smin = yw
            ya = yw
            ypa = ypw
            if b == math.inf and t >= t_end:
                break
        if graze:
            status[j] = ST_UNCERTAIN
            t_root[j] = t
            t_err[j] = math.inf
            minloc[j] = loc_min[0]
            minsamp[j] = smin
            j += 1
            continue
        if b < math.inf:
            frac = (ya - lamj) / (ya - yb) if ya != yb else 0.0
            frac = min(max(frac, 0.0), 1.0)
            tr = t + frac * (b - t)
            status[j] = ST_ROOT
            t_root[j] = tr
            t_err[j] = b - t
            vel[j] = _velocity(wr, wi, Eq, s, tr - t, f, tau, Wv)
            minloc[j] = loc_min[0]
            minsamp[j] = smin
            j += 1
    for k in range(j, J):
        minsamp[k] = smin
        minloc[k] = loc_min[0]
    return t, f, j, n_evals


# ----------------------------------------------------------------------------- driver
@njit(cache=True, nogil=True)
def _family_results(idx, q, st, tr, te, vel, mloc, msmp, no_jump, F0, E0, jumped, t_jump,
                    t_err, eff, vto, margin, certified, fallback):
    """Scatter one sign family's march results into the column's arrays (positions ``idx``).

    Per threshold k: a root (status 1) gives the lift-off, V = F0 vel, the efficiency
    100 V^2/(2 E0), the margin |F0| (q + smallest local minimum before it) (nan if none)
    and certified = (bracket <= 1e-4 max(T, 1e-3)), else a fallback; a certified no-jump
    gives margin |F0| (q + smallest sample), certified; a near-graze (status 2) a
    fallback; the rest (undetermined) the margin of the smallest sample.  Element by
    element the same IEEE operations as the numpy expressions it replaces (issue 20: one
    call instead of ~25 array operations holding the GIL), so the values are identical.
    """
    for k in range(idx.shape[0]):
        i = idx[k]
        if st[k] == ST_ROOT:
            jumped[i] = True
            t_jump[i] = tr[k]
            t_err[i] = te[k]
            V = F0[i] * vel[k]
            vto[i] = V
            eff[i] = 100.0 * 0.5 * V * V / E0[i]
            if math.isfinite(mloc[k]):
                margin[i] = abs(F0[i]) * (q[k] + mloc[k])
            else:
                margin[i] = math.nan
            certified[i] = te[k] <= 1e-4 * max(tr[k], 1e-3)
            if not certified[i]:
                fallback[i] = True
        elif no_jump[k]:
            margin[i] = abs(F0[i]) * (q[k] + msmp[k])
            certified[i] = True
        elif st[k] == ST_UNCERTAIN:
            fallback[i] = True
        else:  # undetermined: no lift-off found, none excluded
            margin[i] = abs(F0[i]) * (q[k] + msmp[k])


def _family_arrays(series, sigma, s=None):
    """Y = sigma S = K' f + Re sum A_n z_n with the sign folded in (A = sigma c (a - i b/omega),
    K' = sigma (1/2 - sum_{all n} c a)), the exponents s, and V/F0 = f' Wv + Re sum Eq_n A_n z_n.

    ``s``: the exponents -H/2 + i omega_n if known (:class:`StepTable` holds them per H)."""
    iu = series._iu
    full = iu.size == series.n.size  # every mode under-damped: the arrays as they are
    if full:
        a, b, w, c = series._a, series._b, series._w, series._c
    else:
        a, b, w, c = series._a[iu], series._b[iu], series._w[iu], series._c[iu]
    H, tau = series.params.H, series.params.tau
    if s is None:
        s = -0.5 * H + 1j * w
    A = sigma * (c * (a - 1j * b / w))
    # the quasi-static part summed over all modes, as ModalSeries (and the printed
    # eq:R) does: only the oscillation is truncated, so S here is the series' S exactly
    Kp = sigma * series._Kc
    # V/F0 = f' (sum w_n - sum w_n a_n) + Re sum E_n z_n (modal.com_velocity); the
    # weights w_n = 4 sin(n pi/2)/(n pi lambda_n) fall like n^-5: 101 odd modes suffice
    nv = min(iu.size, 101)
    if full and series._wv0 is not None:  # 4 s/(n pi lambda), cached (modal._odd_modes)
        wn = series._wv0[:nv]
    else:
        wn = (4.0 * series._sin / (series.n * math.pi * series._lam))[iu][:nv]
    E = wn * ((b[:nv] - 0.5 * H * a[:nv]) + 1j * (a[:nv] * w[:nv] ** 2 + 0.5 * H * b[:nv]) / w[:nv])
    Wv = series._Wc if tau > 0 else 0.0
    # the march carries w_n = A_n z_n; A_n != 0 since b_n = lambda_n tau/D_n + H a_n/2 > 0
    Eq = E / A[:nv]
    return np.ascontiguousarray(A), np.ascontiguousarray(Eq), np.ascontiguousarray(s), Kp, Wv


def _split_bounds(A, s, abs_s=None):
    """Split points cut_k = 0, 1, 2, 4, ..., N and per split the uniform bounds
    (sum_hi |A_n|, sum_hi |A_n s_n|, sum_lo |A_n s_n^2|) used by :func:`_clear_width`
    (``abs_s``: |s| if known)."""
    nm = A.size
    cut = [0]
    c = 1
    while c < nm:
        cut.append(c)
        c *= 2
    cut.append(nm)
    cut = np.array(cut, dtype=np.int64)
    a = np.abs(A)
    if abs_s is None:
        abs_s = np.abs(s)
    a1 = a * abs_s
    a2 = a1 * abs_s
    ca = np.concatenate(([0.0], np.cumsum(a)))
    c1 = np.concatenate(([0.0], np.cumsum(a1)))
    c2 = np.concatenate(([0.0], np.cumsum(a2)))
    return cut, ca[-1] - ca[cut], c1[-1] - c1[cut], c2[cut]


@njit(cache=True, nogil=True)
def _q0_extremes(B, rot, n):
    """(min, max) of Re sum B_m exp(i Om_m k dT) over k = 0..n by rotation (no trig calls)."""
    z = B.copy()
    lo = math.inf
    hi = -math.inf
    for _k in range(n + 1):
        v = 0.0
        for m in range(z.shape[0]):
            v += z[m].real
            z[m] = z[m] * rot[m]
        lo = min(lo, v)
        hi = max(hi, v)
    return lo, hi


def _q0_bounds(series, n_samples: int):
    """Proven (min Q0, min -Q0) over one period 2/pi (per |F0|), at least as sharp as a
    Lipschitz-slack scan with ``n_samples`` samples (jump._q0_lower_bound).

    Q0(T) = Re sum B_n exp(i Om_n T), B_n = c_n (a_n - i b_n/Om_n), Om_n = (n pi)^2
    (modal.Q0).  Split bound: the modes with n beyond a split M are bounded by their
    amplitude sum, the low part is sampled with step dT and bounded between samples by
    sup|Q0_low''| dT^2/8; M and dT make both slacks half of the Lipschitz scan's.
    """
    P = 2.0 / math.pi
    LQ = series.Q0_lipschitz()
    Om = series._om2  # (n pi)^2
    B = series._c * (series._a - 1j * series._b / Om)
    target = 0.25 * LQ * P / n_samples  # half the Lipschitz scan's slack 0.5 LQ P/n
    absB = np.abs(B)
    tail = np.concatenate((np.cumsum(absB[::-1])[::-1], [0.0]))  # tail[m] = sum_{k>=m}
    M = int(np.argmax(tail <= 0.5 * target))
    M2 = float(np.sum(absB[:M] * Om[:M] ** 2))
    n = max(16, int(math.ceil(P / math.sqrt(4.0 * target / M2)))) if M2 > 0 else 16
    dT = P / n
    rot = np.exp(1j * Om[:M] * dT)
    lo, hi = _q0_extremes(np.ascontiguousarray(B[:M]), np.ascontiguousarray(rot), n)
    slack = M2 * dT * dT / 8.0 + tail[M]
    return lo - slack, -hi - slack


@dataclass(frozen=True)
class ColumnResult:
    """Solutions for one (tau, H) and many beta (arrays in the order of ``beta``).

    ``fallback`` marks the points re-solved one by one with :func:`jump.jump`
    (tau = 0, over-damped modes, near-grazing or undetermined points).
    """

    beta: np.ndarray
    tau: float
    H: float
    jumped: np.ndarray
    t_jump: np.ndarray
    t_jump_error: np.ndarray
    efficiency_percent: np.ndarray
    margin: np.ndarray
    certified: np.ndarray
    fallback: np.ndarray
    n_modes: int
    truncation_bound: float
    n_evaluations: int
    #: V(T_jump), the signed take-off velocity as jump() gives it (nan where no jump)
    takeoff_velocity: np.ndarray | None = None


@njit(cache=True, nogil=True, error_model="numpy")
def _tail_block_end_nb(tau, H, n_max, first):
    """:func:`lamsa.core.shell.modal._tail_block_end` (compiled)."""
    q = abs(1.0 - H * tau)
    n1 = math.sqrt(math.sqrt(2.0 * q) / tau) / math.pi if q > 0 else 0.0
    n_cond = max(n1, math.sqrt(H / math.sqrt(2.0)) / math.pi)
    M = int(max(max(first + 2.0, 4.0 * n_max), math.ceil(n_cond) + 2.0))
    M = min(M, first + 2_000_000)
    if M % 2 == 0:
        M += 1
    return M


@njit(cache=True, nogil=True, error_model="numpy")
def _tail_term_nb(tau, H, n):
    """One term of :func:`lamsa.core.shell.modal._tail_terms` (the energy bound for an over-
    or critically damped mode, as there)."""
    q = abs(1.0 - H * tau)
    lam = (n * math.pi) ** 4
    w2 = lam - 0.25 * H * H
    D = 1.0 - H * tau + lam * tau * tau
    if w2 <= 0.0 or D <= 0.0:
        return 2.0 / (n * math.pi) * (1.0 / tau + abs(H - 1.0 / tau)) / math.sqrt(lam)
    a = q / D
    b = lam * tau / D + 0.5 * H * a
    return 2.0 / (n * math.pi) * (2.0 * a + b / math.sqrt(w2))


@njit(cache=True, nogil=True, error_model="numpy")
def _tail_remainder_nb(tau, H, M):
    """:func:`lamsa.core.shell.modal._tail_remainder` (compiled)."""
    q = abs(1.0 - H * tau)
    pi = math.pi
    C5 = (2 / pi) * (4 * q / (pi**4 * tau**2))
    C3 = (2 / pi) * (2 / tau) * math.sqrt(2.0) / pi**2
    C7 = (2 / pi) * (H * q / (pi**4 * tau**2)) * math.sqrt(2.0) / pi**2
    Mf = float(M)
    return C3 / (4 * Mf**2) + C5 / (8 * Mf**4) + C7 / (12 * Mf**6)


@njit(cache=True, nogil=True, error_model="numpy")
def _tail_sum_nb(tau, H, n_max):
    """:func:`lamsa.core.shell.modal._tail_sum` (compiled, the same rigorous bound)."""
    first = n_max + 1 if n_max % 2 == 0 else n_max + 2
    M = _tail_block_end_nb(tau, H, n_max, first)
    total = 0.0
    for n in range(first, M + 1, 2):
        total += _tail_term_nb(tau, H, float(n))
    return total + _tail_remainder_nb(tau, H, M)


@njit(cache=True, nogil=True, error_model="numpy")
def _modes_nb(tau, H, tol, n_cap):
    """:func:`lamsa.core.shell.modal.modes_for_tolerance` for a bound ``tol`` on the tail of
    S (compiled; the bisection reads the explicit blocks from suffix sums of one array
    of terms).  Returns -1 if an over-damped mode lies in the tail (the caller then
    uses the Python version)."""
    guess = int(math.sqrt(1.0 / (2 * math.pi**3 * tau * tol))) | 1
    lo = 1
    hi = max(3, guess)
    while True:
        v = _tail_sum_nb(tau, H, hi)
        if math.isnan(v):
            return -1
        if v <= tol:
            break
        lo = hi
        hi = 2 * hi + 1
        if hi > n_cap:
            return n_cap
    n0 = lo + 2 if lo % 2 == 1 else lo + 1  # first odd mode above lo
    first_hi = hi + 2 if hi % 2 == 1 else hi + 1
    Mtop = _tail_block_end_nb(tau, H, hi, first_hi)
    m = (Mtop - n0) // 2 + 1
    suffix = np.zeros(m + 1)
    for i in range(m - 1, -1, -1):
        v = _tail_term_nb(tau, H, float(n0 + 2 * i))
        if math.isnan(v):
            return -1
        suffix[i] = suffix[i + 1] + v
    while hi - lo > 2:
        mid = ((lo + hi) // 2) | 1
        first = mid + 2 if mid % 2 == 1 else mid + 1
        M = _tail_block_end_nb(tau, H, mid, first)
        tot = 0.0
        if M >= first:
            tot = suffix[(first - n0) // 2] - suffix[(M - n0) // 2 + 1]
        if tot + _tail_remainder_nb(tau, H, M) > tol:
            lo = mid
        else:
            hi = mid
    return hi


def _strictest_tolerance(beta: np.ndarray, sign: int, rtol: float) -> tuple[int, float]:
    """(k, tol_S[k]): the beta of the column that needs the most modes and its bound on the
    tail of S (independent of tau and H)."""
    F0 = 6.0 * sign + 5.0 / (8.0 * beta)
    R0 = 0.5 / beta - 0.5 * F0
    with np.errstate(divide="ignore"):
        tol_S = rtol * np.maximum(np.abs(R0), 0.5 / beta) / np.abs(F0)
    k = int(np.argmin(tol_S))
    return k, float(tol_S[k])


def column_modes(tau: float, H: float, beta, sign: int, modes, rtol: float,
                 _strictest: tuple[int, float] | None = None) -> tuple[int, str]:
    """One mode count for the whole column: the largest that any beta of it needs.

    ``_strictest``: :func:`_strictest_tolerance` of (beta, sign, rtol), computed once for
    many columns (:class:`ColumnPrep`)."""
    beta = np.asarray(beta, dtype=float)
    if isinstance(modes, str) and modes == "converged":
        k, tol = _strictest if _strictest is not None else _strictest_tolerance(beta, sign, rtol)
        if not math.isfinite(tol):
            return 1, "converged"
        n = _modes_nb(tau, H, tol, 400_001) if tau > 0 else -1
        if n > 0:
            return int(n), "converged"
        p = ShellParameters(float(beta[k]), tau, H, sign)
        return modes_for_tolerance(p, tol * abs(p.F0), exact=False), "converged"
    return resolve_modes(ShellParameters(float(beta.flat[0]), tau, H, sign), modes, rtol)


def _check_beta(beta) -> np.ndarray:
    """beta as a 1-d float array, every value finite and within the allowed range."""
    if isinstance(beta, (str, bytes)):
        limits.check_real_scalar("beta", beta)  # raises, naming the parameter
    beta = np.atleast_1d(np.asarray(beta, dtype=float))
    bad = ~(np.isfinite(beta) & (beta >= limits.BETA_MIN) & (beta <= limits.BETA_MAX))
    if bad.any():  # raises, naming the value and the range
        limits.check_range("beta", float(beta[np.argmax(bad)]), limits.BETA_MIN, limits.BETA_MAX)
    return beta


@dataclass(frozen=True)
class ColumnPrep:
    """The parts of :func:`solve_column` that depend on (beta, sign, rtol) only, not on
    (tau, H): computed once by :meth:`of` and shared by every column of a chunk (beyond the
    paper; issue 20: it spares each column this Python work, which holds the GIL while
    other columns march).  The same expressions as solve_column evaluates without it, so
    the results are bit-identical (tests/test_sweep.py)."""

    beta: np.ndarray
    sign: int
    rtol: float
    F0: np.ndarray
    E0: np.ndarray
    zero: np.ndarray
    #: per sign family (sigma, idx, q, lam): the betas in ascending q = 1/(2 beta |F0|)
    families: tuple
    strictest: tuple

    @classmethod
    def of(cls, beta, sign: int = -1, rtol: float = DEFAULT_RTOL) -> ColumnPrep:
        beta = _check_beta(beta)
        rtol = limits.check_range("rtol", rtol, limits.RTOL_MIN, limits.RTOL_MAX)
        sign = check_sign("curvature_sign", sign)
        F0, E0, zero, families = _beta_families(beta, sign)
        return cls(beta, sign, rtol, F0, E0, zero, families,
                   _strictest_tolerance(beta, sign, rtol))


def _beta_families(beta: np.ndarray, sign: int):
    """F0, E0 (SI eq:groups, per F0), the F0 = 0 mask and the two sign families of a column."""
    F0 = 6.0 * sign + 5.0 / (8.0 * beta)
    E0 = 3.0 / 8.0 - sign / (192.0 * beta) - 1.0 / (10240.0 * beta**2)
    zero = F0 == 0
    families = []
    for sigma, sel in ((1.0, F0 < 0), (-1.0, F0 > 0)):
        idx = np.flatnonzero(sel)
        if idx.size == 0:
            continue
        q = 0.5 / (beta[idx] * np.abs(F0[idx]))
        order = np.argsort(q, kind="stable")  # ascending q = descending lambda
        idx, q = idx[order], q[order]
        families.append((sigma, idx, q, np.ascontiguousarray(-q)))
    return F0, E0, zero, tuple(families)


def solve_column(tau, H, beta, sign=-1, modes="converged", *, rtol=DEFAULT_RTOL,
                 t_rtol: float = 1e-6, max_evals: int = 400_000,
                 _retry: tuple = RETRY_MODE_FACTORS, _modes_override: int = 0,
                 _finish: bool = True, prep: ColumnPrep | None = None) -> ColumnResult:
    """Jump or not, T_jump, efficiency and margin for every beta at one (tau, H).

    Beyond the paper.  Implements the criterion of SI eq:R (first zero of R) for all
    beta at once by the certified first passage of S (module docstring), with the
    no-jump certificates of :mod:`lamsa.core.shell.jump` (transient bound for H > 0,
    quasi-periodic bound for small H), which scale with |F0| and so are thresholds
    on q = 1/(2 beta |F0|).  Points it cannot settle are re-solved by ``jump``.

    Parameters
    ----------
    tau, H : float
        Release time >= 0 and damping >= 0 [-] (SI eq:groups).
    beta : array_like
        Elastogravity numbers > 0 [-].
    modes : 'converged' | 'paper' | int
        As in :func:`jump.jump`; 'converged' takes the largest count any beta needs.
    t_rtol : float
        Target relative width of the certified bracket of T_jump.
    max_evals : int
        Evaluation budget of the march per sign family; thresholds still pending
        then are reported undetermined (jumped False, certified False), as ``jump``
        reports points it cannot prove.
    prep : ColumnPrep, optional
        ``ColumnPrep.of(beta, sign, rtol)``, shared by many columns (then ``beta``,
        ``sign`` and ``rtol`` are taken from it); the results are the same without it.
    """
    if prep is None:
        prep = ColumnPrep.of(beta, sign, rtol)
    beta, sign, rtol = prep.beta, prep.sign, prep.rtol
    _, tau, H = limits.check_shell_groups(1.0, tau, H)
    t_rtol = limits.check_range("t_rtol", t_rtol, limits.T_RTOL_MIN, limits.T_RTOL_MAX)
    nb = beta.size
    jumped = np.zeros(nb, bool)
    t_jump = np.full(nb, np.nan)
    t_err = np.full(nb, np.nan)
    eff = np.zeros(nb)
    vto = np.full(nb, np.nan)
    margin = np.full(nb, np.nan)
    certified = np.zeros(nb, bool)
    fallback = np.zeros(nb, bool)
    over = H * H / 4.0 >= math.pi**4
    n_evals = 0
    if tau == 0 or over:
        fallback[:] = True
        n_modes, trunc = 0, math.inf
    else:
        n_modes, policy = column_modes(tau, H, beta, sign, modes, rtol, prep.strictest)
        if _modes_override > 0:  # a retry of near-grazing points with more modes
            n_modes = _modes_override
        p1 = ShellParameters(1.0, tau, H, sign)
        series = ModalSeries(p1, n_modes)
        trunc = _tail_sum_nb(tau, H, n_modes)
        if not math.isfinite(trunc):
            trunc = _tail_sum(p1, n_modes)
        series._tail_cache = trunc  # the same bound (used by series.transient_bound)
        eps = trunc if policy == "converged" else 0.0
        F0, E0, zero = prep.F0, prep.E0, prep.zero
        margin[zero] = 0.5 / beta[zero]
        certified[zero] = True
        nu = series._iu.size
        tab = step_table(H, nu)
        w_u = series._w if nu == series.n.size else series._w[series._iu]
        if not np.array_equal(tab.om[:nu], w_u):
            raise AssertionError("step table frequencies differ from the modal series")
        hj = tab.hj
        rfac = np.exp(-hj / tau)
        Kp_qp, d1, d0 = series.periodic_split()
        m0 = None  # computed when a no-jump certificate is first needed
        fam = bounds = None
        P = 2.0 / math.pi
        for sigma, idx, q, lam in prep.families:
            if fam is None:  # the two families differ by the sign only
                fam = _family_arrays(series, 1.0, tab.s[:nu])
                bounds = _split_bounds(fam[0], fam[2], tab.abs_s[:nu])
            A, Eq, s, Kp, Wv = fam
            if sigma < 0:
                A, Eq, Kp = -A, -Eq, -Kp
            cut, ahigh, lhigh, m2low = bounds
            J = lam.size
            st = np.zeros(J, np.int64)
            tr = np.full(J, np.nan)
            te = np.full(J, np.nan)
            vel = np.zeros(J)
            mloc = np.full(J, np.inf)
            msmp = np.full(J, np.inf)
            locmin = np.array([np.inf])
            wr = np.ascontiguousarray(A.real)  # the weighted state w = A z at T = 0
            wi = np.ascontiguousarray(A.imag)
            t, f, j = 0.0, 1.0, 0
            Jeff = J
            no_jump = np.zeros(J, bool)
            fam_evals = 0
            t1 = tau * max(0.0, math.log(100.0 / q[0])) + 2 * P
            while True:
                t, f, j, ne = march(t, f, wr, wi, tab.om, Eq, s, hj, tab.RR, tab.RI, tab.have, rfac,
                                    Kp, tau, cut, ahigh, lhigh, m2low, H, eps, Wv, lam[:Jeff],
                                    j, t1, t_rtol, st, tr, te, vel, mloc, msmp, locmin)
                n_evals += ne
                fam_evals += ne
                if j >= Jeff:
                    break
                # certificates for the pending thresholds j..Jeff-1 on [t, inf)
                level = series.transient_bound(t) / abs(p1.F0) if (H > 0) else math.inf
                fr = math.exp(-t / tau)
                if m0 is None:
                    m0 = _q0_bounds(series, int(min(max(2000, 40 * series.Q0_lipschitz()),
                                                    4_000_000)))
                m0s = m0[0] if sigma > 0 else m0[1]
                if H > 0:
                    drift = d1 * _sup_t_exp(-0.5 * H, t) + d0 * math.exp(-0.5 * H * t)
                    osc = min(0.0, m0s * math.exp(-0.5 * H * t))
                else:
                    drift, osc = 0.0, min(0.0, m0s)
                level = min(level, abs(Kp_qp) * fr - osc + drift + eps)
                k0 = j + int(np.searchsorted(q[j:Jeff], level, side="right"))
                no_jump[k0:Jeff] = True
                Jeff = k0
                if j >= Jeff:
                    break
                t1 = 2 * t1 + P
                if t1 > 2000.0 / max(H, 1e-3) or t1 > 5e4 or fam_evals > max_evals:
                    break
                if H == 0 and abs(Kp_qp) * math.exp(-t / tau) < 1e-15:
                    # H = 0: S = K' f + Q0 is periodic once f has decayed, so marching
                    # on cannot change the answer: the rest is undetermined
                    break
            _family_results(idx, q, st, tr, te, vel, mloc, msmp, no_jump, F0, E0, jumped,
                            t_jump, t_err, eff, vto, margin, certified, fallback)
    redo = np.flatnonzero(fallback)
    retry = _retry if not (tau == 0 or over) and policy == "converged" else ()
    for factor in retry:
        if not redo.size:
            break
        # near-grazing points: retry in the kernel with more modes (smaller truncation
        # bound eps, so a dip within the old +-eps band of a threshold can be decided);
        # what the last retry still cannot settle goes to jump()
        sub = solve_column(tau, H, beta[redo], sign, modes, rtol=rtol, t_rtol=t_rtol,
                           max_evals=max_evals, _retry=(), _modes_override=min(factor * n_modes, SERIES_MODES_MAX),
                           _finish=False)
        jumped[redo], t_jump[redo], t_err[redo] = sub.jumped, sub.t_jump, sub.t_jump_error
        eff[redo], margin[redo], certified[redo] = (sub.efficiency_percent, sub.margin,
                                                    sub.certified)
        fallback[redo] = sub.fallback
        vto[redo] = sub.takeoff_velocity
        n_evals += sub.n_evaluations
        redo = redo[sub.fallback]
    def solve_one(i):
        r = jump(float(beta[i]), tau, H, sign, modes, rtol=rtol)
        jumped[i], t_jump[i], t_err[i] = r.jumped, r.t_jump, r.t_jump_error
        eff[i], margin[i], certified[i] = r.efficiency_percent, r.margin, r.certified
        vto[i] = r.takeoff_velocity
        return r

    if _finish and over and tau > 0 and modes == "converged":
        n_evals += _monotone_column(beta[redo], redo, sign, solve_one, margin, certified)
    else:
        for i in redo if _finish else ():
            n_evals += solve_one(i).n_evaluations
    return ColumnResult(beta, tau, H, jumped, t_jump, t_err, eff, margin, certified, fallback,
                        n_modes, trunc, n_evals, vto)


def _monotone_column(beta, idx, sign: int, solve_one, margin, certified) -> int:
    """Solve the points ``idx`` (with betas ``beta``) of a column with jump(), inferring the
    certified no-jumps (beyond the paper; used where the compiled march does not apply).

    R = |F0| (q + Y) with Y = sigma S independent of beta, q = 1/(2 beta |F0|) and
    sigma = -sign(F0) (module docstring): within one sign family, R_beta > 0 for all T
    exactly when Y > -q_beta for all T.  So a certified no-jump at q_k (the full series:
    jump() proves R > 0 including the tail) proves no jump for every q >= q_k, with
    margin |F0| (q - q_k + margin_k/|F0_k|).  Points are solved from the smallest q up
    (jumps first, each needs its own T_jump), bisecting for the first certified no-jump.
    Returns the number of evaluations.
    """
    F0 = 6.0 * sign + 5.0 / (8.0 * beta)
    n_evals = 0
    for k in np.flatnonzero(F0 == 0):  # no latch force: in no family
        n_evals += solve_one(idx[k]).n_evaluations
    for fam in (F0 < 0, F0 > 0):
        loc = np.flatnonzero(fam)
        if loc.size == 0:
            continue
        q = 0.5 / (beta[loc] * np.abs(F0[loc]))
        order = loc[np.argsort(q, kind="stable")]
        qs = np.sort(q, kind="stable")
        n = order.size
        done = {}

        def get(k, done=done, order=order):
            if k not in done:
                done[k] = solve_one(idx[order[k]])
            return done[k]

        def no_jump(r):
            return not r.jumped and r.certified

        k_nj = None  # first certified no-jump found by bisection (an efficiency device only:
        r0 = get(0)  # the inference below is rigorous whatever the outcome of the search)
        if no_jump(r0):
            k_nj = 0
        elif r0.jumped:
            lo, hi = 1, n
            while lo < hi:
                mid = (lo + hi) // 2
                r = get(mid)
                if r.jumped:
                    lo = mid + 1
                elif r.certified:
                    hi = mid
                else:  # undetermined: no inference, every point is solved
                    lo = hi = n
            if lo < n and lo in done and no_jump(done[lo]):
                k_nj = lo
        for k in range(n):
            if k_nj is None or k <= k_nj:
                get(k)
        n_evals += sum(r.n_evaluations for r in done.values())
        if k_nj is not None:
            base = done[k_nj].margin / abs(F0[order[k_nj]]) - qs[k_nj]
            for k in range(k_nj + 1, n):
                i = idx[order[k]]
                margin[i] = abs(F0[order[k]]) * (qs[k] + base)
                certified[i] = True
    return n_evals
