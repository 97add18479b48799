"""Exact response of a damped linear oscillator to a release protocol (beyond the paper).

Solves, for stiffness ``k > 0`` and damping ``c >= 0`` (any regime: under-, critically
or over-damped),

    g'' + c g' + k g = k f(T),   g(0) = 1,  g'(0) = 0,                    (*)

where f = F/F0 is a :class:`lamsa.core.release.ReleaseProtocol`.  (*) is the common
kernel of two models of the paper:

* the 1D mass-spring (SI eq:massspring_Z1) with k = 1, c = Gamma: Z1 = (1 - 1/beta)(1 - g);
* each mode of the linear shell (SI eq:linearized_beam_damped projected on sin(n pi X))
  with k = (n pi)^4, c = H (see :mod:`lamsa.core.shell.protocols`).

Method (derivation in docs/protocols.md).  With the roots r1, r2 of r^2 + c r + k and
divided differences of x -> exp(x T) at the nodes,

    phi1(T) = exp[r1, r2](T)                 impulse response, phi1(0) = 0, phi1'(0) = 1
    phi0(T) = exp(r2 T) - r2 phi1(T)         free response,    phi0(0) = 1, phi0'(0) = 0
    k int_0^T phi1(T-s) e^{sigma s} ds = k exp[r1, r2, sigma](T).

The exponential release is sigma = -1/tau, the cosine release the real part with
sigma = i pi/(2 tau); a piecewise-linear f (the linear ramp, a table, a sampled
callable) is propagated exactly piece by piece with the polynomial particular solution
a + b (s - c/k).  Divided differences are evaluated without cancellation (series about
the mean node when the nodes are close), so resonances (sigma equal to a root, e.g. an
overdamped mode with k tau^2 - c tau + 1 = 0, or undamped cosine forcing at
k = (pi/(2 tau))^2) need no special case.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from .release import ReleaseProtocol

__all__ = ["protocol_response", "free_response", "oscillator_roots"]

# Nodes closer than this (|x_i - x_j| T) use the series of the divided difference.
_SERIES_RADIUS = 0.5
_SERIES_TERMS = 18  # |u| <= 1/3: the truncation error is below 1e-20 of the leading term
# A callable protocol is replaced by its piecewise-linear interpolant on this many points.
CALLABLE_SAMPLES = 4001
# Pieces of a piecewise-linear forcing whose free responses are computed in one batch
# (bounds the temporaries to ~_PIECE_CHUNK x modes complex numbers).
_PIECE_CHUNK = 2048
#: tables of more pieces than this go through the compiled loop
#: (lamsa.core.oscillator_kernels; shorter ones do not pay numba's import)
_COMPILED_MIN_PIECES = 64
#: False: always the numpy loop (the reference of tests/test_reprospeed.py)
COMPILED_PIECES = True


def oscillator_roots(k, c) -> tuple[np.ndarray, np.ndarray]:
    """Roots r1, r2 of r^2 + c r + k = 0 (complex), r2 the one of larger magnitude.

    r1 = k / r2 avoids the cancellation of -c/2 + sqrt(c^2/4 - k) when k << c^2.
    """
    k = np.asarray(k, dtype=complex)
    c = np.asarray(c, dtype=complex)
    r2 = -0.5 * c - np.sqrt(0.25 * c * c - k)
    r1 = k / r2
    return r1, r2


def _expm1_over(z):
    """E(z) = (exp(z) - 1)/z with E(0) = 1 (complex, accurate near 0)."""
    z = np.asarray(z, dtype=complex)
    out = np.ones_like(z)
    nz = z != 0
    out[nz] = np.expm1(z[nz]) / z[nz]
    return out


def _dd1(a, b, t):
    """Divided difference (e^{a t} - e^{b t})/(a - b), stable for a ~ b and Re a, Re b <= 0."""
    a, b, t = np.broadcast_arrays(
        np.asarray(a, dtype=complex), np.asarray(b, dtype=complex), np.asarray(t, dtype=float)
    )
    swap = a.real > b.real  # base on the node of larger real part: |e^{(a-b)t}| <= 1
    lo = np.where(swap, b, a)
    hi = np.where(swap, a, b)
    return t * np.exp(hi * t) * _expm1_over((lo - hi) * t)


def _dd2(x0, x1, x2, t):
    """Second divided difference of x -> e^{x t} at three (complex) nodes, stable."""
    x0, x1, x2, t = np.broadcast_arrays(
        np.asarray(x0, dtype=complex),
        np.asarray(x1, dtype=complex),
        np.asarray(x2, dtype=complex),
        np.asarray(t, dtype=float),
    )
    d01, d02, d12 = np.abs(x0 - x1), np.abs(x0 - x2), np.abs(x1 - x2)
    dmax = np.maximum(np.maximum(d01, d02), d12)
    out = np.empty(x0.shape, dtype=complex)
    close = dmax * t < _SERIES_RADIUS
    far = ~close
    if np.any(far):
        a, b, c, tt = x0[far], x1[far], x2[far], t[far]
        # order the nodes (p, m, q) with |p - q| the largest distance
        use01 = d01[far] >= np.maximum(d02[far], d12[far])
        use12 = (~use01) & (d12[far] >= d02[far])
        p = np.where(use01, a, np.where(use12, b, a))
        q = np.where(use01, b, c)
        m = np.where(use01, c, np.where(use12, a, b))
        out[far] = (_dd1(p, m, tt) - _dd1(m, q, tt)) / (p - q)
    if np.any(close):
        a, b, c, tt = x0[close], x1[close], x2[close], t[close]
        mean = (a + b + c) / 3.0
        u = [(a - mean) * tt, (b - mean) * tt, (c - mean) * tt]
        # h_k(u0, u1, u2): complete homogeneous symmetric polynomials, by adding variables
        h1 = [np.ones_like(a)]
        for _ in range(_SERIES_TERMS):
            h1.append(h1[-1] * u[0])
        h2 = [h1[0]]
        for j in range(1, _SERIES_TERMS + 1):
            h2.append(h1[j] + u[1] * h2[j - 1])
        h3 = [h2[0]]
        for j in range(1, _SERIES_TERMS + 1):
            h3.append(h2[j] + u[2] * h3[j - 1])
        total = np.zeros_like(a)
        for j in range(_SERIES_TERMS, -1, -1):
            total = total + h3[j] / math.factorial(j + 2)
        out[close] = tt * tt * np.exp(mean * tt) * total
    return out


def free_response(k, c, t):
    """(phi0, phi0', phi1, phi1') of y'' + c y' + k y = 0 at times t >= 0.

    phi0: y(0) = 1, y'(0) = 0;  phi1: y(0) = 0, y'(0) = 1.  Real arrays.
    """
    r1, r2 = oscillator_roots(k, c)
    phi1 = _dd1(r1, r2, t)
    e2 = np.exp(r2 * t)
    dphi1 = r1 * phi1 + e2
    phi0 = e2 - r2 * phi1
    dphi0 = -np.asarray(k, dtype=float) * phi1
    return phi0.real, dphi0.real, phi1.real, dphi1.real


def _exp_forced(k, c, sigma, t):
    """Particular Duhamel term k int_0^t phi1(t - s) e^{sigma s} ds and its t-derivative."""
    r1, r2 = oscillator_roots(k, c)
    d2 = _dd2(r1, r2, sigma, t)
    d1 = _dd1(r2, sigma, t)
    kk = np.asarray(k, dtype=float)
    return kk * d2, kk * (r1 * d2 + d1)


def _propagate_linear(y0, v0, a, b, k, c, s):
    """State at local time s >= 0 under forcing k (a + b s), from (y0, v0) at s = 0."""
    phi0, dphi0, phi1, dphi1 = free_response(k, c, s)
    yp0 = a - b * c / k
    y = a + b * (s - c / k) + (y0 - yp0) * phi0 + (v0 - b) * phi1
    v = b + (y0 - yp0) * dphi0 + (v0 - b) * dphi1
    return y, v


def _piecewise_linear(ts, fs, k, c, T):
    """(*) for f piecewise linear through (ts, fs), held at fs[-1] after ts[-1]."""
    ts = np.asarray(ts, dtype=float)
    fs = np.asarray(fs, dtype=float)
    slopes = np.append(np.diff(fs) / np.diff(ts), 0.0)
    npiece = ts.size
    ys, vs = _piece_states(ts, fs, slopes, k, c)
    idx = np.clip(np.searchsorted(ts, T, side="right") - 1, 0, npiece - 1)  # T.shape
    s = T - ts[idx]
    # broadcast: piece quantities have shape T.shape + k.shape; move k axes first
    ysel = np.moveaxis(ys[idx], range(T.ndim), range(k.ndim, k.ndim + T.ndim))
    vsel = np.moveaxis(vs[idx], range(T.ndim), range(k.ndim, k.ndim + T.ndim))
    kb, cb = _expand(k, T), _expand(c, T)
    return _propagate_linear(ysel, vsel, fs[idx], slopes[idx], kb, cb, s)


# The states at the pieces' starts depend on the table and the modes, not on T: a search
# for lift-off evaluates R at thousands of single T on one table (the latch's replayed
# force: ~750 pieces x 201 modes, 2 ms a table, was >99 % of `lamsa latch --friction 1`'s
# minutes), so the last few tables' states are kept.  Keyed on the exact bytes of the
# inputs (no identity tricks: equal tables give equal states), bounded in bytes.
_STATES: dict = {}
_STATES_MAX_BYTES = 64 * 2**20
_STATES_LOCK = threading.Lock()


def _piece_states(ts, fs, slopes, k, c):
    """States (y, v) at the start of every piece of the table (ts, fs), shape
    (len(ts),) + k.shape; cached (read-only arrays), see _STATES."""
    kk = np.asarray(k, dtype=float)
    cc = np.broadcast_to(np.asarray(c, dtype=float), kk.shape)
    # the path is part of the key: the tests compare the compiled and the numpy loop
    key = (COMPILED_PIECES, ts.tobytes(), fs.tobytes(), kk.tobytes(), cc.tobytes(), kk.shape)
    hit = _STATES.get(key)
    if hit is not None:
        return hit
    ys, vs = _piece_states_uncached(ts, fs, slopes, kk, cc)
    ys.setflags(write=False)
    vs.setflags(write=False)
    size = ys.nbytes + vs.nbytes
    if size <= _STATES_MAX_BYTES:
        with _STATES_LOCK:  # the sweep and figure layers call this from threads
            while _STATES and size + sum(a.nbytes + b.nbytes for a, b in _STATES.values()) \
                    > _STATES_MAX_BYTES:
                _STATES.pop(next(iter(_STATES)))  # oldest first (insertion order)
            _STATES[key] = (ys, vs)
    return ys, vs


def _piece_states_uncached(ts, fs, slopes, k, c):
    npiece = ts.size
    # state at the start of each piece (shape (npiece,) + k.shape)
    ys = np.empty((npiece,) + k.shape)
    vs = np.empty((npiece,) + k.shape)
    ys[0], vs[0] = 1.0, 0.0
    # The free responses of all pieces are computed together, a chunk of pieces at a time
    # (the elementwise formulas of _propagate_linear, batched over the pieces: the same
    # numbers to rounding, tests/test_oscillator.py); only the cheap linear update runs
    # piece by piece.  Issue 20: the latch's hand-over tables have thousands of pieces.
    kk = np.asarray(k, dtype=float)
    cc = np.broadcast_to(np.asarray(c, dtype=float), kk.shape)
    yp_shift = cc / kk
    ext = (1,) * kk.ndim
    compiled = COMPILED_PIECES and kk.ndim == 1 and npiece > _COMPILED_MIN_PIECES
    if compiled:
        # long tables (the latch's hand-over): the same loop compiled (issue 20;
        # lamsa.core.oscillator_kernels, equal to rounding: tests/test_reprospeed.py)
        from .oscillator_kernels import piece_states

        r1, r2 = oscillator_roots(kk, cc)
        ys, vs = piece_states(ts, fs, slopes, kk, np.ascontiguousarray(cc, dtype=float),
                              np.ascontiguousarray(r1), np.ascontiguousarray(r2))
    for lo in range(0, 0 if compiled else npiece - 1, _PIECE_CHUNK):
        hi = min(lo + _PIECE_CHUNK, npiece - 1)
        h = (ts[lo + 1:hi + 1] - ts[lo:hi]).reshape((-1,) + ext)
        phi0, dphi0, phi1, dphi1 = free_response(kk[None], cc[None], h)
        for j, i in enumerate(range(lo, hi)):
            a, b = fs[i], slopes[i]
            dy = ys[i] - (a - b * yp_shift)
            dv = vs[i] - b
            ys[i + 1] = a + b * (h[j] - yp_shift) + dy * phi0[j] + dv * phi1[j]
            vs[i + 1] = b + dy * dphi0[j] + dv * dphi1[j]
    return ys, vs


def _expand(x, T):
    """x (modes) with trailing singleton axes so that it broadcasts against T."""
    return np.asarray(x).reshape(np.shape(x) + (1,) * np.ndim(T))


def protocol_response(protocol: ReleaseProtocol, k, c, T) -> tuple[np.ndarray, np.ndarray]:
    """Exact g(T), g'(T) of g'' + c g' + k g = k f(T), g(0) = 1, g'(0) = 0 (beyond the paper).

    Parameters
    ----------
    protocol : ReleaseProtocol
        f = F/F0 (SI eq:relaxation); a callable protocol is replaced by its
        piecewise-linear interpolant on ``CALLABLE_SAMPLES`` points (error O(h^2 f'')).
    k : float or array_like
        Stiffness k > 0 [-], one value per oscillator (mode).
    c : float or array_like
        Damping c >= 0 [-], broadcast against ``k``.
    T : array_like
        Times T >= 0 [-].

    Returns
    -------
    g, gdot : ndarray
        Shape ``broadcast(k, c).shape + T.shape``.
    """
    k = np.asarray(k, dtype=float)
    c = np.asarray(c, dtype=float)
    k, c = np.broadcast_arrays(k, c)
    if np.any(~np.isfinite(k)) or np.any(k <= 0):
        raise ValueError("k must be > 0 (allowed range: (0, inf))")
    if np.any(~np.isfinite(c)) or np.any(c < 0):
        raise ValueError("c must be >= 0 (allowed range: [0, inf))")
    T = np.asarray(T, dtype=float)
    if np.any(~np.isfinite(T)) or np.any(T < 0):
        raise ValueError("T must be finite and >= 0")
    kind = protocol.kind
    kb, cb = _expand(k, T), _expand(c, T)
    if kind == "step":
        phi0, dphi0, _, _ = free_response(kb, cb, T)
        return phi0, dphi0
    if kind == "exponential":
        phi0, dphi0, _, _ = free_response(kb, cb, T)
        p, dp = _exp_forced(kb, cb, -1.0 / protocol.tau, T)
        return phi0 + p.real, dphi0 + dp.real
    if kind == "cosine":
        tau = protocol.tau
        Tin = np.minimum(T, tau)
        phi0, dphi0, _, _ = free_response(kb, cb, Tin)
        p, dp = _exp_forced(kb, cb, 0.5j * np.pi / tau, Tin)
        g, v = phi0 + p.real, dphi0 + dp.real
        # after tau: free motion from the state at tau
        g_tau, v_tau = _cosine_state_at_tau(k, c, tau)
        after = np.broadcast_to(T > tau, g.shape)
        if np.any(after):
            f0, df0, f1, df1 = free_response(kb, cb, np.maximum(T - tau, 0.0))
            ga = _expand(g_tau, T) * f0 + _expand(v_tau, T) * f1
            va = _expand(g_tau, T) * df0 + _expand(v_tau, T) * df1
            g = np.where(after, ga, g)
            v = np.where(after, va, v)
        return g, v
    if kind == "linear":
        return _piecewise_linear([0.0, protocol.tau], [1.0, 0.0], k, c, T)
    if kind == "tabulated":
        ts, fs = protocol.table
        return _piecewise_linear(ts, fs, k, c, T)
    # callable: piecewise-linear interpolant through its kinks and a uniform grid
    tmax = float(np.max(T)) if T.size else 0.0
    grid = np.linspace(0.0, max(tmax, 1e-300), CALLABLE_SAMPLES)
    if math.isfinite(protocol.t_end):
        grid = grid[grid < protocol.t_end]
    ts = np.unique(np.concatenate([grid, [kk for kk in protocol.kinks if kk <= tmax]]))
    if ts.size < 2:
        ts = np.array([0.0, max(tmax, 1.0)])
    fs = protocol.value(ts)
    fs[0] = 1.0
    return _piecewise_linear(ts, fs, k, c, T)


def _cosine_state_at_tau(k, c, tau):
    phi0, dphi0, _, _ = free_response(k, c, np.full(k.shape, tau))
    p, dp = _exp_forced(k, c, 0.5j * np.pi / tau, np.full(k.shape, tau))
    return phi0 + p.real, dphi0 + dp.real
