"""Release dynamics of the linearized shell as modal sums, every damping regime.

Implements SI eq:Z, eq:zeta, eq:Avarphi, eq:an, eq:bn and eq:R (exponential
release SI eq:latch) in a re-derived, regular form; the derivation is in
docs/model.md.  With lambda_n = (n pi)^4, c_n = 2 sin(n pi/2)/(n pi) and the
normalised release f(T) = F(T)/F0 = exp(-T/tau), the amplitude of sine mode n,
normalised by its latched value, solves

    g_n'' + H g_n' + lambda_n g_n = lambda_n f(T),   g_n(0) = 1,  g_n'(0) = 0,

and with the unlatched static shape U(X) (SI eq:w, U = -w)

    Z(X, T) = U(X) + F0 sum_n 2 sin(n pi/2)/lambda_n  g_n(T) sin(n pi X),
    R(T)    = Z_XXX(0, T) = 1/(2 beta) - F0 S(T),      S(T) = sum_n c_n g_n(T),
    V(T)    = d/dT int_0^1 Z dX = F0 sum_n 4 sin(n pi/2)/(n pi lambda_n) g_n'(T).

Splitting g_n = f + h_n and using sum_n c_n = 1/2 exactly gives the rapidly
convergent S = f/2 + sum_n c_n h_n with, for an under-damped mode
(omega_n^2 = lambda_n - H^2/4 > 0) and tau > 0,

    D_n = 1 - H tau + lambda_n tau^2 (> 0),   a_n = (1 - H tau)/D_n,
    b_n = lambda_n tau/D_n + H a_n/2,
    h_n = exp(-H T/2) (a_n cos omega_n T + b_n sin(omega_n T)/omega_n) - a_n f(T).

No factor (1 - H tau)^(1/4) appears, so H tau = 1 is a regular point (the
paper's three branches of eq:R are one formula).  Over-damped modes
(H >= 2 n^2 pi^2, left out by the paper) are written with divided differences of
exp(z T) over the characteristic roots, which stay finite and accurate when the
release rate 1/tau coincides with a modal decay rate.  tau = 0 (instantaneous
release) is the limit a_n = 1, b_n = H/2, f = 0 for T > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import limits
from .._validate import check_int, check_nonnegative, check_positive, check_sign
from . import statics

__all__ = [
    "ShellParameters",
    "ModalSeries",
    "paper_mode_count",
    "modes_for_tolerance",
    "reaction_force",
    "com_velocity",
    "shape",
]


@dataclass(frozen=True)
class ShellParameters:
    """The dimensionless groups of the linear shell, validated once (SI eq:groups).

    Parameters
    ----------
    beta : float
        Elastogravity number E I |kappa0| / (rho g h l^2), > 0 [-].
    tau : float
        Unlatching time t_u (E I/(rho h l^4))^(1/2), >= 0 [-]; 0 = instantaneous release.
    H : float
        Damping 2 eta l^2 / (E I rho h)^(1/2), >= 0 [-].
    sign : {-1, 1}
        Curvature sign kappa0/|kappa0|; -1 (an arch) is the paper's case.
    """

    beta: float
    tau: float
    H: float
    sign: int = -1

    def __post_init__(self):
        object.__setattr__(self, "beta", check_positive("beta", self.beta))
        object.__setattr__(self, "tau", check_nonnegative("tau", self.tau))
        object.__setattr__(self, "H", check_nonnegative("damping H", self.H))
        object.__setattr__(self, "sign", check_sign("curvature_sign", self.sign))

    @cached_property  # read on every evaluation of R: computed (and validated) once
    def F0(self) -> float:
        """Signed latch force [Z0_XXX] at X = 1/2 (SI eq:discont_3rd_deriv)."""
        return statics.latch_force(self.beta, self.sign)

    @property
    def E0(self) -> float:
        """Stored energy of the latched shell (SI eq:stored_energy)."""
        return statics.stored_energy(self.beta, self.sign)

    @property
    def R_inf(self) -> float:
        """Reaction once the release is over and the motion has decayed: 1/(2 beta)."""
        return 0.5 / self.beta

    @property
    def R0(self) -> float:
        """Reaction of the latched shell, R(0) = 1/(2 beta) - F0/2."""
        return statics.static_reaction(self.beta, self.sign)

    @property
    def omega1(self) -> float:
        """Angular frequency of the fundamental (n = 1) mode, sqrt(pi^4 - H^2/4) (nan if over-damped)."""
        w2 = math.pi**4 - 0.25 * self.H**2
        return math.sqrt(w2) if w2 > 0 else float("nan")


def paper_mode_count(tau: float) -> int:
    """The paper's truncation n_modes = ceil(sqrt(2/(pi tau))) (SI "Phase diagram").

    Raises ValueError for tau = 0, where the paper's rule asks for infinitely many modes.
    """
    tau = check_nonnegative("tau", tau)
    if tau == 0:
        raise ValueError("modes='paper' needs tau > 0: ceil(sqrt(2/(pi tau))) is infinite at tau = 0")
    return max(1, math.ceil(math.sqrt(2.0 / (math.pi * tau))))


def _phi1(x):
    """(exp(x) - 1)/x, accurate near 0 (elementwise)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-5
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 + x / 2.0 + x * x / 6.0, np.expm1(safe) / safe)


def _dd2(x, y, T):
    """Divided difference of z -> exp(z T) over the real nodes {x, y} (elementwise in T)."""
    d = x - y
    if abs(d) * np.max(np.abs(T), initial=0.0) > 1.0:
        return (np.exp(x * T) - np.exp(y * T)) / d
    return np.exp(y * T) * T * _phi1(d * T)


def _dd3(nodes, T):
    """Divided difference of z -> exp(z T) over three real nodes, stable when two coincide."""
    lo, mid, hi = sorted(nodes)
    if (hi - lo) * np.max(np.abs(T), initial=0.0) < 1e-7:
        return 0.5 * T * T * np.exp((lo + mid + hi) / 3.0 * T)
    return (_dd2(hi, mid, T) - _dd2(lo, mid, T)) / (hi - lo)


def _sup_tk_exp(k: int, m: float, Ta: float) -> float:
    """sup over T >= Ta of T^k exp(m T) for m < 0 (used in rigorous bounds)."""
    if k == 0:
        return math.exp(m * Ta)
    Tpk = k / (-m)
    Tstar = max(Ta, Tpk)
    return Tstar**k * math.exp(m * Tstar)


@dataclass(frozen=True)
class _Overdamped:
    """One over-damped (or critically damped) mode written with divided differences."""

    index: int
    r1: float  # -H/2 + kappa (slow root)
    r2: float  # -H/2 - kappa


@dataclass
class ModalSeries:
    """The modal solution truncated after mode ``n_max`` (all n = 1..n_max; even ones vanish).

    Implements SI eq:Z with eq:zeta, eq:an, eq:bn and eq:R in the regular form of the
    module docstring.  Methods evaluate R(T), R'(T), V(T), Z(X, T) and Z_T(X, T), and
    give rigorous bounds used by the certified lift-off finder (:mod:`lamsa.core.liftoff`):
    :meth:`tail_bound` (|R - R_N| for all T >= 0) and :meth:`lipschitz` (sup |R_N'|
    after a time).
    """

    params: ShellParameters
    n_max: int
    filter_order: int | None = None
    n: np.ndarray = field(init=False, repr=False)
    _c: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.n_max = check_int("modes", self.n_max, minimum=1)
        if self.n_max > limits.SERIES_MODES_MAX:
            raise ValueError(f"modes = {self.n_max} is outside the allowed range "
                             f"[1, {limits.SERIES_MODES_MAX}]")
        p = self.params
        # every over-damped mode (n^2 pi^2 <= H/2) is always included: its particular part is
        # not separated from its homogeneous part (they diverge separately at resonance)
        n_top = max(self.n_max, int(math.sqrt(0.5 * p.H) / math.pi) + 1)
        # odd modes only: sin(n pi/2) = +-1
        n, s, lam, c0, wv0, om2 = _odd_modes(1, n_top)
        self.n = n
        self._om2 = om2  # (n pi)^2, the frequencies of Q0
        self._q0_lip = None
        self._sin = s
        self._lam = lam
        # optional smooth spectral filter exp(-(n/N)^p) (beyond the paper): used for tau = 0,
        # where the sharply truncated, conditionally convergent series shows Gibbs-like overshoot
        if self.filter_order:
            self._sigma = np.exp(-((n / self.n_max) ** self.filter_order))
            self._c = 2.0 * s / (n * math.pi) * self._sigma
            self._wv0 = None
        else:
            self._sigma = np.ones_like(n)
            self._c = c0  # 2 s/(n pi) (times sigma = 1: the same values)
            self._wv0 = wv0  # 4 s/(n pi lambda), :meth:`_wV`
        w2 = self._lam - 0.25 * p.H**2
        under = w2 > 0
        self._under = under
        tau, H = p.tau, p.H
        if w2[0] > 0:  # every mode under-damped (w2 grows with n): the same values as below
            self._w = np.sqrt(w2)
            if tau > 0:
                D = 1.0 - H * tau + self._lam * tau * tau
                self._a = (1.0 - H * tau) / D
                self._b = self._lam * tau / D + 0.5 * H * self._a
            else:
                self._a = np.ones_like(n)
                self._b = np.full_like(n, 0.5 * H)
            self._over = []
            self._iu = np.arange(n.size)
            c_u, a_u, wv_u = self._c, self._a, self._wV()
        else:
            self._w = np.sqrt(np.where(under, w2, 0.0))
            if tau > 0:
                D = 1.0 - H * tau + self._lam * tau * tau
                Du = np.where(under, D, 1.0)
                self._a = np.where(under, (1.0 - H * tau) / Du, 0.0)
                self._b = np.where(under, self._lam * tau / Du + 0.5 * H * self._a, 0.0)
            else:
                self._a = np.where(under, 1.0, 0.0)
                self._b = np.where(under, 0.5 * H, 0.0)
            self._over = [
                _Overdamped(int(k), -0.5 * H + math.sqrt(-w2[k]), -0.5 * H - math.sqrt(-w2[k]))
                for k in np.flatnonzero(~under)
            ]
            # split the under-damped modes for speed
            self._iu = np.flatnonzero(under)
            c_u, a_u, wv_u = self._c[under], self._a[under], self._wV()[under]
        self._lip_consts = None
        self._tail_cache = None
        self._transient_sums = None
        # quasi-static (particular) part summed over ALL modes, as the paper's closed-form
        # y-term does: S = f K_c + sum_{n <= N} c_n hom_n, V = F0 (f' W_c + sum w_n hom_n')
        self._Kc, self._Wc = _quasi_static_sums(p, n[-1], c_u, a_u, wv_u)

    def _wV(self):
        """Weights of g_n' in V: 4 sin(n pi/2)/(n pi lambda_n)."""
        if self._wv0 is not None:  # no filter (sigma = 1): the cached, equal values
            return self._wv0
        return 4.0 * self._sin / (self.n * math.pi * self._lam) * self._sigma

    # ----------------------------------------------------------------- release
    def release(self, T):
        """f(T) = F(T)/F0 = exp(-T/tau) (SI eq:latch).

        For tau = 0 this returns 0 for every T >= 0: in the modal sums the latched
        value at T = 0 is carried by the homogeneous part (a_n = 1), so the step is
        represented as f = 0 from T = 0 on.
        """
        T = np.asarray(T, dtype=float)
        if self.params.tau == 0:
            return np.zeros_like(T)
        return np.exp(-T / self.params.tau)

    def release_derivative(self, T):
        """f'(T) (0 for tau = 0, T > 0)."""
        T = np.asarray(T, dtype=float)
        if self.params.tau == 0:
            return np.zeros_like(T)
        return -np.exp(-T / self.params.tau) / self.params.tau

    # ------------------------------------------------------------- mode values
    def _h_under(self, T, deriv: bool = False):
        """Homogeneous part hom_n(T) = g_n - P_n f (or its derivative) of the under-damped
        modes, array of shape T.shape + (modes,)."""
        p = self.params
        iu = self._iu
        a, b, w = self._a[iu], self._b[iu], self._w[iu]
        T = np.asarray(T, dtype=float)[..., None]
        damp = np.exp(-0.5 * p.H * T)
        wT = w * T
        cos = np.cos(wT)
        sinc = T * np.sinc(wT / math.pi)  # sin(w T)/w, -> T as w -> 0
        if not deriv:
            return damp * (a * cos + b * sinc)
        return damp * ((b - 0.5 * p.H * a) * cos - (a * w * w + 0.5 * p.H * b) * sinc)

    def _h_over(self, mode: _Overdamped, T, deriv: bool = False):
        """h_n(T) of one over-damped mode via divided differences (finite at resonance)."""
        p = self.params
        T = np.asarray(T, dtype=float)
        r1, r2 = mode.r1, mode.r2
        if p.tau == 0:  # g = exp(-H T/2)(cosh k T + (H/2) sinh(k T)/k) = e' + H e, e = e[r1, r2]
            e2 = _dd2(r1, r2, T)
            de2 = r1 * e2 + np.exp(r2 * T)
            if not deriv:
                return de2 + p.H * e2
            lam = self._lam[mode.index]
            return -p.H * de2 - lam * e2 + p.H * de2  # g'' + H g' + lam g = 0 with g = e' + H e
        r = -1.0 / p.tau
        mu = r * r + p.H * r
        e3 = _dd3((r, r1, r2), T)
        e2 = _dd2(r1, r2, T)
        if not deriv:
            return -mu * e3 - r * e2
        de2 = r1 * e2 + np.exp(r2 * T)
        de3 = r * e3 + e2  # Leibniz rule for divided differences: (z g)[r,r1,r2] = r g[r,r1,r2] + g[r1,r2]
        return -mu * de3 - r * de2

    def _weighted_sum(self, T, weights, deriv: bool = False):
        T = np.asarray(T, dtype=float)
        out = np.zeros(T.shape)
        if self._iu.size:
            out = out + self._h_under(T, deriv) @ weights[self._iu]
        for mode in self._over:
            out = out + weights[mode.index] * self._h_over(mode, T, deriv)
        return out

    # ---------------------------------------------------------------- outputs
    def S(self, T):
        """S(T) = sum_n c_n g_n(T) with R = 1/(2 beta) - F0 S (eq:R, regular form).

        The quasi-static part f(T) K_c is summed over all modes; only the oscillation
        (homogeneous part) is truncated after mode n_max, as in the paper's eq:R.
        """
        T = np.asarray(T, dtype=float)
        base = self._Kc * self.release(T)
        return base + self._chunked(T, lambda t: self._weighted_sum(t, self._c))

    def S_derivative(self, T):
        """S'(T)."""
        T = np.asarray(T, dtype=float)
        base = self._Kc * self.release_derivative(T)
        return base + self._chunked(T, lambda t: self._weighted_sum(t, self._c, deriv=True))

    def reaction_force(self, T):
        """End reaction R(T) = Z_XXX(0, T) (SI eq:R), oscillation truncated after mode n_max."""
        return self.params.R_inf - self.params.F0 * self.S(T)

    def reaction_force_derivative(self, T):
        """dR/dT."""
        return -self.params.F0 * self.S_derivative(T)

    def com_velocity(self, T):
        """V(T) = d/dT int_0^1 Z dX, vertical velocity of the centre of mass (SI "Efficiency")."""
        T = np.asarray(T, dtype=float)
        w = self._wV()
        base = self._Wc * self.release_derivative(T)
        return self.params.F0 * (base + self._chunked(T, lambda t: self._weighted_sum(t, w, True)))

    def com_height(self, T):
        """int_0^1 Z dX (centre-of-mass height in units of l^2 |kappa0|)."""
        T = np.asarray(T, dtype=float)
        p = self.params
        U_mean = -1.0 / (120 * p.beta) + 1.0 / (48 * p.beta) + p.sign / 6.0 - 0.5 * (
            1.0 / (24 * p.beta) + 0.5 * p.sign
        )
        w = self._wV()
        base = self._Wc * self.release(T)
        return U_mean + p.F0 * (base + self._chunked(T, lambda t: self._weighted_sum(t, w)))

    def _modal_g(self, T, deriv=False):
        """g_n(T) (or g_n') for the modes of the series: P_n f + hom_n, or f + h_n (over-damped)."""
        T = np.atleast_1d(np.asarray(T, dtype=float))
        G = np.zeros(T.shape + self.n.shape)
        f = self.release_derivative(T) if deriv else self.release(T)
        iu = self._iu
        if iu.size:
            G[..., iu] = f[..., None] * (1.0 - self._a[iu]) + self._h_under(T, deriv)
        for mode in self._over:
            G[..., mode.index] = f + self._h_over(mode, T, deriv)
        return G

    def shape(self, X, T):
        """Z(X, T) on the grid X (shape (len(T), len(X))) (SI eq:Z)."""
        X = np.asarray(X, dtype=float)
        p = self.params
        G = self._modal_g(T)
        coef = p.F0 * 2.0 * self._sin / self._lam
        modes = np.sin(np.pi * np.outer(self.n, X))
        return statics.quasi_static_shape(X, p.beta, p.sign)[None, :] + (G * coef) @ modes

    def velocity(self, X, T):
        """Z_T(X, T) on the grid X (shape (len(T), len(X)))."""
        X = np.asarray(X, dtype=float)
        G = self._modal_g(T, deriv=True)
        coef = self.params.F0 * 2.0 * self._sin / self._lam
        return (G * coef) @ np.sin(np.pi * np.outer(self.n, X))

    @staticmethod
    def _chunked(T, func, chunk: int = 1 << 22):
        """Evaluate ``func`` on T in pieces so that T.size * modes stays within memory."""
        T = np.asarray(T, dtype=float)
        if T.ndim == 0:
            return func(T[None])[0]
        flat = T.ravel()
        return func(flat).reshape(T.shape) if flat.size < 4096 else _chunk_eval(flat, func, T.shape)

    # ------------------------------------------------------------ rigorous bounds
    def _under_amplitudes(self, start: int = 0):
        """Per-mode sup_T |h_n| and its pieces for the under-damped modes from index start."""
        iu = self._iu[self._iu >= start]
        a, b, w, c = self._a[iu], self._b[iu], self._w[iu], self._c[iu]
        H = self.params.H
        cap = min(1.0 / w.min(), 2.0 / (math.e * H)) if (H > 0 and w.size) else None
        sw = 1.0 / w if cap is None else np.minimum(1.0 / w, 2.0 / (math.e * H))
        return iu, a, b, w, c, sw

    def tail_bound(self) -> float:
        """Rigorous bound on |R(T) - R_N(T)| for all T >= 0 (modes beyond n_max).

        Uses |h_n| <= 2|a_n| + |b_n|/omega_n and, beyond an explicit block of modes,
        the integral bound on sum_{n > M odd} n^-p.  Infinite for tau = 0, where the
        modal series converges only conditionally.
        """
        p = self.params
        if p.tau == 0:
            return math.inf
        return abs(p.F0) * self._tail()

    def _tail(self) -> float:
        """:func:`_tail_sum` for this series (cached: it does not depend on T)."""
        if self._tail_cache is None:
            # from the last mode of the series: every over-damped mode is in it (n_top)
            self._tail_cache = _tail_sum(self.params, max(self.n_max, int(self.n[-1])))
        return self._tail_cache

    def transient_bound(self, T: float, truncated: bool = False) -> float:
        """Rigorous bound on sup_{T' >= T} |R(T') - 1/(2 beta)| for the infinite series (tau > 0).

        ``truncated=True`` bounds the truncated series R_N instead (beyond the paper):
        R_N - 1/(2 beta) = -F0 (K_c f + sum_{n <= N} c_n hom_n) with no tail term, so it
        falls below 1/(2 beta) even where the tail bound does not (few modes).
        """
        p = self.params
        f = math.exp(-T / p.tau) if p.tau > 0 else 0.0
        if p.tau == 0:
            return math.inf
        if truncated:
            _, s_h = self._transient_pair()
            total = f * abs(self._Kc) + math.exp(-0.5 * p.H * T) * s_h
            for mode in self._over:
                total += abs(self._c[mode.index]) * self._over_sup(mode, T)
            return abs(p.F0) * total
        s_f, s_h = self._transient_pair()
        damp = math.exp(-0.5 * p.H * T)
        total = f * (0.5 + s_f)
        total += damp * s_h
        for mode in self._over:
            total += abs(self._c[mode.index]) * self._over_sup(mode, T)
        return abs(p.F0) * (total + self._tail())

    def _transient_pair(self):
        """(sum |c_n a_n|, sum |c_n| (|a_n| + |b_n|/omega_n)) over the under-damped modes (cached)."""
        if self._transient_sums is None:  # they do not depend on T
            if self._iu.size == self.n.size:  # all under-damped: the same values, no copies
                a, b, w, c = self._a, self._b, self._w, self._c
            else:
                iu, a, b, w, c, sw = self._under_amplitudes()
            self._transient_sums = (float(np.sum(np.abs(c * a))),
                                    float(np.sum(np.abs(c) * (np.abs(a) + np.abs(b) / w))))
        return self._transient_sums

    def _over_sup(self, mode: _Overdamped, Ta: float, deriv: bool = False) -> float:
        """sup_{T >= Ta} |h_n(T)| (or |h_n'|) for an over-damped mode.

        The smaller of two rigorous bounds: the exponential (partial-fraction) form
        h = sum_j w_j exp(r_j T), and the mean-value bounds |e[.,.]| <= T e^{m T},
        |e[.,.,.]| <= T^2 e^{m T}/2 (m the largest node), which stay finite at resonance.
        """
        p = self.params
        r1, r2 = mode.r1, mode.r2
        k = 1 if deriv else 0
        if p.tau == 0:
            # g = e' + H e with e = e[r1, r2]: weights of exp(r1 T), exp(r2 T)
            if r1 - r2 > 0:
                w1, w2 = (r1 + p.H) / (r1 - r2), -(r2 + p.H) / (r1 - r2)
                return abs(w1) * abs(r1) ** k * math.exp(r1 * Ta) + abs(w2) * abs(
                    r2
                ) ** k * math.exp(r2 * Ta)
            lam = self._lam[mode.index]
            if not deriv:
                return _sup_tk_exp(0, r1, Ta) * (1 + abs(r1)) + p.H * _sup_tk_exp(1, r1, Ta)
            return lam * _sup_tk_exp(1, r1, Ta) + p.H * (abs(r1) * _sup_tk_exp(1, r1, Ta) + 1)
        r = -1.0 / p.tau
        mu = r * r + p.H * r
        amu = abs(mu)
        m3 = max(r, r1)
        if not deriv:
            mv = amu * 0.5 * _sup_tk_exp(2, m3, Ta) + abs(r) * _sup_tk_exp(1, r1, Ta)
        else:
            mv = amu * (abs(r) * 0.5 * _sup_tk_exp(2, m3, Ta) + _sup_tk_exp(1, r1, Ta)) + abs(r) * (
                abs(r1) * _sup_tk_exp(1, r1, Ta) + _sup_tk_exp(0, r2, Ta)
            )
        gaps = (abs(r - r1), abs(r - r2), abs(r1 - r2))
        if min(gaps) > 0:
            w = (
                -mu / ((r - r1) * (r - r2)),
                -mu / ((r1 - r) * (r1 - r2)) - r / (r1 - r2),
                -mu / ((r2 - r) * (r2 - r1)) + r / (r1 - r2),
            )
            pf = sum(abs(wj) * abs(rj) ** k * math.exp(rj * Ta) for wj, rj in zip(w, (r, r1, r2)))
            return min(mv, pf)
        return mv

    def lipschitz(self, Ta: float) -> float:
        """Bound on sup_{T >= Ta} |R_N'(T)| of the truncated series (rigorous, finite n_max)."""
        p = self.params
        if self._lip_consts is None:
            iu, a, b, w, c, sw = self._under_amplitudes()
            H = p.H
            amp = (
                np.abs(b - 0.5 * H * a) + np.abs(a * w * w + 0.5 * H * b) * np.minimum(1.0 / w, sw)
                if w.size
                else np.zeros(0)
            )
            self._lip_consts = (0.5 + float(np.sum(np.abs(c * a))), float(np.sum(np.abs(c) * amp)))
        A, B = self._lip_consts
        damp = math.exp(-0.5 * p.H * Ta)
        fp = math.exp(-Ta / p.tau) / p.tau if p.tau > 0 else 0.0
        total = fp * A + damp * B
        for mode in self._over:
            total += abs(self._c[mode.index]) * self._over_sup(mode, Ta, deriv=True)
        return abs(p.F0) * total

    # quantities for the quasi-periodic certificate of "no jump"
    def periodic_split(self):
        """Pieces of R = 1/(2b) - F0 [f K' + e^{-HT/2} Q(T)] (all modes under-damped, tau > 0).

        Returns K' = 1/2 - sum c_n a_n, and the drift constants (d1, d0) with
        |Q(T) - Q0(T)| <= d1 T + d0 where Q0 uses the commensurate frequencies (n pi)^2.
        """
        if self._over or self.params.tau == 0:
            raise ValueError("periodic split needs tau > 0 and no over-damped mode")
        a, b, w, c = self._a, self._b, self._w, self._c
        Om = self._om2  # (n pi)^2
        Kp = self._Kc
        d1 = float(np.sum(np.abs(c) * (np.abs(a) + np.abs(b) / w) * np.abs(w - Om)))
        d0 = float(np.sum(np.abs(c * b) * np.abs(1.0 / w - 1.0 / Om)))
        return Kp, d1, d0

    def Q0(self, T):
        """Q0(T) = sum c_n (a_n cos (n pi)^2 T + b_n sin((n pi)^2 T)/(n pi)^2), period 2/pi."""
        T = np.asarray(T, dtype=float)
        Om = (self.n * math.pi) ** 2

        def f(t):
            tt = t[..., None]
            return (np.cos(Om * tt) * self._a + np.sin(Om * tt) * (self._b / Om)) @ self._c

        return self._chunked(T, f)

    def Q0_period_samples(self, n_samples: int) -> np.ndarray:
        """Q0 at T_j = j P/n, j = 0..n (P = 2/pi, both ends of one period), by one FFT.

        Beyond the paper (numerics): Om_n T_j = (n pi)^2 (2/pi) j/n_s = 2 pi n^2 j/n_s, so
        Q0(T_j) = Re sum_k A_k exp(2 pi i k j/n_s) with A_k = sum over n^2 = k (mod n_s) of
        c_n (a_n - i b_n/Om_n): an inverse DFT, O(n_s log n_s) instead of n_s x modes
        cos/sin evaluations, and the phases are reduced modulo 2 pi exactly (in integers),
        where cos(Om_n T) of the direct sum carries a rounding of eps Om_n T in its phase.
        ``tests/test_q0_fft.py`` checks it against :meth:`Q0`.
        """
        n_samples = int(n_samples)
        if n_samples < 1:
            raise ValueError(f"n_samples: must be >= 1, got {n_samples}")
        Om = (self.n * math.pi) ** 2
        C = self._c * (self._a - 1j * self._b / Om)
        k = (np.rint(self.n).astype(np.int64) ** 2) % n_samples
        A = np.zeros(n_samples, complex)
        np.add.at(A, k, C)
        q = np.fft.ifft(A).real * n_samples  # ifft has the factor 1/n_s
        return np.append(q, q[0])

    def Q0_lipschitz(self) -> float:
        if self._q0_lip is None:  # cached: it does not depend on T
            Om = self._om2  # (n pi)^2
            self._q0_lip = float(np.sum(np.abs(self._c) * (np.abs(self._a) * Om + np.abs(self._b))))
        return self._q0_lip


def _quasi_static_sums(p: ShellParameters, n_last: float, c, a, wV) -> tuple[float, float]:
    """K_c = 1/2 - sum_{all under-damped n} c_n a_n and W_c = 5/384 - sum w_n a_n.

    1/2 = sum c_n and 5/384 = sum 4 sin(n pi/2)/(n pi)^5 exactly (Dirichlet beta(1), beta(5)).
    The modes of the series are summed from the arrays, those beyond explicitly up to
    M.  Beyond the modes with D_n <= 0 the terms alternate in sign (sin(n pi/2)) and
    fall in size, so the remainder is below the first omitted term,
    2|1 - H tau|/(pi^5 tau^2 M^5) < 1e-17: M = max(4 N, that M), at most 40001.
    """
    if p.tau == 0:
        return 0.0, 0.0  # f = 0 for T >= 0
    Kc = 0.5 - float((c * a).sum())  # ndarray.sum: np.sum's add.reduce, without its dispatch
    Wc = 5.0 / 384.0 - float((wV * a).sum())
    q = abs(1.0 - p.H * p.tau)
    m_alt = (2.0 * q / (math.pi**5 * p.tau**2 * 1e-17)) ** 0.2 if q > 0 else 0.0
    M = int(max(4 * n_last, min(m_alt + 2, 40001)))
    first = int(n_last) + 2
    if M >= first:
        n, s, lam, c, wv, _ = _odd_modes(first, M)
        an = (1.0 - p.H * p.tau) / (1.0 - p.H * p.tau + lam * p.tau**2)
        Kc -= float((c * an).sum())  # c = 2 s/(n pi), wv = 4 s/(n pi lambda)
        Wc -= float((wv * an).sum())
    return Kc, Wc


#: odd modes n < 2 _ODD_CACHE_MAX whose arrays :func:`_odd_modes` keeps (6 arrays of this
#: many doubles: 3.1 MB); beyond, they are computed afresh
_ODD_CACHE_MAX = 1 << 16
_ODD_CACHE: tuple = ()


def _odd_modes(first: int, last: int):
    """(n, sin(n pi/2), lambda_n = (n pi)^4, 2 sin(n pi/2)/(n pi), 4 sin(n pi/2)/(n pi lambda_n),
    (n pi)^2) for the odd n in [first, last] (``first`` odd; read-only views).

    Beyond the paper (issue 20, speed): the phase sweep builds a series per tau column, and
    these tau-independent arrays were the larger part of it.  They are computed once for
    every odd n below 2 _ODD_CACHE_MAX with exactly the element-wise expressions used
    before (so every value is the same, bit for bit: tests/test_modal.py) and sliced.
    """
    global _ODD_CACHE
    k0 = (first - 1) // 2
    k1 = (last - 1) // 2 + 1 if last >= first else k0
    if k1 > _ODD_CACHE_MAX:
        return _odd_mode_arrays(np.arange(first, last + 1, 2, dtype=float))
    cache = _ODD_CACHE
    if not cache or cache[0].size < k1:
        size = min(_ODD_CACHE_MAX, max(k1, 2 * (cache[0].size if cache else 0), 1024))
        cache = _odd_mode_arrays(np.arange(1, 2 * size, 2, dtype=float))
        for a in cache:
            a.setflags(write=False)
        _ODD_CACHE = cache  # one assignment: threads see the old or the new tuple
    return tuple(a[k0:k1] for a in cache)


def _odd_mode_arrays(n: np.ndarray):
    """The arrays of :func:`_odd_modes` for the odd modes ``n``."""
    s = np.where((n.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)  # sin(n pi/2)
    lam = (n * math.pi) ** 4
    return n, s, lam, 2.0 * s / (n * math.pi), 4.0 * s / (n * math.pi * lam), (n * math.pi) ** 2


def _chunk_eval(flat, func, shape, budget: int = 1 << 22):
    return func(flat).reshape(shape) if flat.size == 0 else np.concatenate(
        [func(flat[i : i + max(1, budget // 4096)]) for i in range(0, flat.size, max(1, budget // 4096))]
    ).reshape(shape)


def _tail_block_end(p: ShellParameters, n_max: int, first: int) -> int:
    """Last (odd) index of the explicit block of :func:`_tail_sum`: up to where the
    asymptotic bounds hold, at least 4 n_max."""
    tau, H = p.tau, p.H
    q = abs(1.0 - H * tau)
    n_cond = max(
        math.sqrt(math.sqrt(2.0 * q) / tau) / math.pi if q > 0 else 0.0,
        math.sqrt(H / math.sqrt(2.0)) / math.pi,
    )
    M = int(max(first + 2, 4 * n_max, math.ceil(n_cond) + 2))
    M = min(M, first + 2_000_000)
    if M % 2 == 0:
        M += 1
    return M


def _tail_terms(p: ShellParameters, n: np.ndarray) -> np.ndarray:
    """|c_n| sup|h_n| <= 2/(n pi) (2 a_n + b_n/omega_n) for the odd modes ``n``."""
    tau, H = p.tau, p.H
    q = abs(1.0 - H * tau)
    lam = (n * math.pi) ** 4
    w2 = lam - 0.25 * H * H
    D = 1.0 - H * tau + lam * tau * tau
    ok = (w2 > 0) & (D > 0)
    Ds = np.where(ok, D, 1.0)
    a = q / Ds
    b = lam * tau / Ds + 0.5 * H * a
    under = 2.0 * a + b / np.sqrt(np.where(ok, w2, 1.0))
    return 2.0 / (n * math.pi) * np.where(ok, under, _energy_amplitude(tau, H) / np.sqrt(lam))


def _energy_amplitude(tau: float, H: float) -> float:
    """sqrt(lambda_n) sup_T |h_n(T)| <= 1/tau + |H - 1/tau|, valid in every damping regime.

    Beyond the paper (docs/model.md, "Bounds valid in every damping regime"): h = g - f
    solves h'' + H h' + lambda h = (H/tau - 1/tau^2) f, h(0) = 0, h'(0) = 1/tau; the energy
    E = (h'^2 + lambda h^2)/2 has E' = -H h'^2 + h' q <= sqrt(2E)|q|, so
    sqrt(2E) <= 1/tau + int_0^inf |q| dT = 1/tau + |H - 1/tau| and |h| <= sqrt(2E/lambda).
    Used for the over- and critically damped modes, where the under-damped form is void.
    """
    return 1.0 / tau + abs(H - 1.0 / tau)


def _tail_remainder(p: ShellParameters, M: int) -> float:
    """Integral bound of the modes beyond M (odd n >= M + 2): lam tau^2 >= 2 q and
    lam >= H^2/sqrt(2) give a <= 2q/(lam tau^2), b <= 2/tau + H q/(lam tau^2) and
    omega >= sqrt(lam/2), so |c_n| sup|h_n| <= C3/n^3 + C5/n^5 + C7/n^7."""
    tau, H = p.tau, p.H
    q = abs(1.0 - H * tau)
    pi = math.pi
    C5 = (2 / pi) * (4 * q / (pi**4 * tau**2))
    C3 = (2 / pi) * (2 / tau) * math.sqrt(2) / pi**2
    C7 = (2 / pi) * (H * q / (pi**4 * tau**2)) * math.sqrt(2) / pi**2
    return C3 / (4 * M**2) + C5 / (8 * M**4) + C7 / (12 * M**6)


def _tail_sum(p: ShellParameters, n_max: int) -> float:
    """sum over odd n > n_max of |c_n| sup|h_n| (tau > 0), explicit then by an integral bound."""
    first = n_max + 1 if n_max % 2 == 0 else n_max + 2
    M = _tail_block_end(p, n_max, first)
    total = 0.0
    if M >= first:
        n = np.arange(first, M + 1, 2, dtype=float)
        total += float(np.sum(_tail_terms(p, n)))
    return total + _tail_remainder(p, M)


def modes_for_tolerance(p: ShellParameters, tol: float, n_cap: int = 400_001,
                        exact: bool = True) -> int:
    """Smallest (odd) n_max whose rigorous tail bound on R is <= ``tol`` (tau > 0).

    ``exact=False`` skips the last two checks with :func:`_tail_sum` and trusts the
    fast evaluation of the same bound (it differs by rounding only, so the answer is
    the same but for a tie within rounding; the column solver uses it)."""
    if p.tau == 0:
        raise ValueError("tau = 0: the modal series of R converges only conditionally")
    F = abs(p.F0)
    if F == 0:
        return 1
    # asymptotic estimate, then fix up by doubling/bisection on the rigorous bound
    guess = int(math.sqrt(F / (2 * math.pi**3 * p.tau * tol))) | 1
    lo, hi = 1, max(3, guess)
    while F * _tail_sum(p, hi) > tol:
        lo, hi = hi, 2 * hi + 1
        if hi > n_cap:
            return n_cap
    # bisection on a fast evaluation of the same bound (the explicit block from suffix
    # sums of one array of terms), then the exact bound decides the last step, so the
    # answer is the smallest odd n_max > lo whose rigorous bound is <= tol
    fast = _TailTable(p, lo, hi)
    while hi - lo > 2:
        mid = ((lo + hi) // 2) | 1
        if F * fast(mid) > tol:
            lo = mid
        else:
            hi = mid
    if not exact:
        return hi
    while hi > 3 and F * _tail_sum(p, hi - 2) <= tol:
        hi -= 2
    while F * _tail_sum(p, hi) > tol:
        hi += 2
    return hi


class _TailTable:
    """:func:`_tail_sum` for every n_lo < n_max <= n_top from one array of per-mode terms."""

    def __init__(self, p: ShellParameters, n_lo: int, n_top: int):
        self.p = p
        self.n0 = n_lo + 1 if n_lo % 2 == 0 else n_lo + 2  # first odd mode above n_lo
        M = _tail_block_end(p, n_top, n_top + 1 if n_top % 2 == 0 else n_top + 2)
        n = np.arange(self.n0, M + 1, 2, dtype=float)
        self.suffix = np.concatenate((np.cumsum(_tail_terms(p, n)[::-1])[::-1], [0.0]))

    def __call__(self, n_max: int) -> float:
        first = n_max + 1 if n_max % 2 == 0 else n_max + 2
        M = _tail_block_end(self.p, n_max, first)
        total = 0.0
        if M >= first:
            i0 = (first - self.n0) // 2
            total = float(self.suffix[i0] - self.suffix[(M - self.n0) // 2 + 1])
        return total + _tail_remainder(self.p, M)


def reaction_force(T, beta, tau, H, sign=-1, n_max: int = 2001):
    """R(T) of SI eq:R truncated after mode n_max (convenience wrapper)."""
    return ModalSeries(ShellParameters(beta, tau, H, sign), n_max).reaction_force(T)


def com_velocity(T, beta, tau, H, sign=-1, n_max: int = 2001):
    """V(T) = d/dT int Z dX (convenience wrapper)."""
    return ModalSeries(ShellParameters(beta, tau, H, sign), n_max).com_velocity(T)


def shape(X, T, beta, tau, H, sign=-1, n_max: int = 401):
    """Z(X, T) of SI eq:Z (convenience wrapper); shape (len(T), len(X))."""
    return ModalSeries(ShellParameters(beta, tau, H, sign), n_max).shape(X, T)
