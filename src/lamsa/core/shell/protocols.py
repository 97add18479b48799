"""The linear shell released by any protocol (beyond the paper, which treats exp(-T/tau)).

With s the curvature sign, lambda_n = (n pi)^4, c_n = 2 sin(n pi/2)/(n pi) (odd n) and
f(T) = F(T)/F0 any :class:`lamsa.core.release.ReleaseProtocol`, the amplitude of sine
mode n of SI eq:linearized_beam_damped, normalised by its latched value, solves

    g_n'' + H g_n' + lambda_n g_n = lambda_n f(T),   g_n(0) = 1,  g_n'(0) = 0,

and (SI eq:Z, eq:R and "Efficiency of jumping", derivation in docs/protocols.md)

    R(T) = 1/(2 beta) - F0 S(T),   S = sum_n c_n g_n = f/2 + sum_n c_n h_n,  h_n = g_n - f,
    V(T) = F0 sum_n 4 sin(n pi/2)/(n pi lambda_n) g_n'(T),
    efficiency = 100 V(T_jump)^2/2 / E0.

g_n is computed exactly for every protocol: under-damped modes use the particular
solution of each forcing piece plus the free response (real arithmetic, fast); an
over-damped mode or a near-resonant one (undamped cosine forcing at lambda_n close to
(pi/(2 tau))^2) falls back to the divided-difference kernel
:func:`lamsa.core.oscillator.protocol_response`, which is exact in every regime.  A
table is propagated exactly piece by piece; a callable is replaced once by its
piecewise-linear table (``callable_samples`` points on [0, ``callable_horizon``]).

Truncation bound (rigorous, any protocol): h_n solves the oscillator forced by
-(f'' + H f') with h_n(0) = 0, h_n'(0) = -f'(0), so with the energy
(h'^2 + lambda h^2)/2,  |h_n'| <= J and |h_n| <= J/(n pi)^2 for all T, where
J = |f'(0+)| + sum_kinks |jump of f'| + int |f'' + H f'| (the "release variation").
Then |S - S_N| <= (2 J/pi^3) sum_{n > N odd} n^-3 <= J/(2 pi^3 N^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validate import check_int, check_nonnegative, check_positive, check_sign
from ..oscillator import protocol_response
from ..release import ReleaseProtocol, get_protocol, tabulated
from . import statics

__all__ = [
    "ProtocolSeries",
    "modal_amplitudes",
    "release_variation",
    "modes_for_tolerance_protocol",
    "reaction_force_protocol",
    "com_velocity_protocol",
    "jump_protocol",
    "shape_protocol",
]

# Under-damped cosine modes with |lambda - w0^2 + i H w0| below this fraction of lambda
# use the divided-difference kernel (the particular solution would lose digits).
_RESONANCE_RTOL = 1e-4
# Elements (modes x times) evaluated at once.
_CHUNK = 1 << 20


def _as_protocol(protocol, tau: float) -> ReleaseProtocol:
    if protocol is None:
        protocol = "exponential"
    if isinstance(protocol, str):
        return get_protocol(protocol, tau)
    if not isinstance(protocol, ReleaseProtocol):
        raise ValueError(f"protocol must be a name or a ReleaseProtocol, got {protocol!r}")
    return protocol


def _tabulate_callable(protocol: ReleaseProtocol, horizon: float, n: int) -> ReleaseProtocol:
    """A callable protocol as a fixed piecewise-linear table (consistent between calls)."""
    top = min(horizon, protocol.t_end)
    ts = np.unique(np.concatenate([np.linspace(0.0, top, n),
                                   [k for k in protocol.kinks if k <= top]]))
    fs = protocol.value(ts)
    fs[0] = 1.0
    if math.isfinite(protocol.t_end) and top >= protocol.t_end:
        fs[-1] = 0.0
    return tabulated(ts, fs)


def release_variation(protocol: ReleaseProtocol, H: float) -> float:
    """J = |f'(0+)| + sum |jumps of f'| + int_0^inf |f'' + H f'| dT (docs/protocols.md).

    Bounds every h_n' (and (n pi)^2 h_n) of :class:`ProtocolSeries` for all T [-];
    inf for the step (tau = 0), whose modal series converges only conditionally.
    """
    k, tau = protocol.kind, protocol.tau
    if k == "step":
        return math.inf
    if k == "exponential":
        return 1.0 / tau + abs(1.0 / tau - H)
    if k == "linear":
        return 2.0 / tau + H
    if k == "cosine":
        return math.pi / tau + H
    if k == "tabulated":
        ts, fs = protocol.table
        slopes = np.append(np.diff(fs) / np.diff(ts), 0.0)
        return float(abs(slopes[0]) + np.sum(np.abs(np.diff(slopes)))
                     + H * np.sum(np.abs(slopes[:-1]) * np.diff(ts)))
    return math.inf


def modal_amplitudes(protocol: ReleaseProtocol, n, H: float, T):
    """g_n(T) and g_n'(T) for odd (or any) mode numbers ``n`` and times ``T`` (beyond the paper).

    Parameters
    ----------
    protocol : ReleaseProtocol
        f = F/F0 (SI eq:relaxation, or any); callables should be tabulated first.
    n : array_like
        Mode numbers (1-D) [-].
    H : float
        Damping H >= 0 [-].
    T : array_like
        Times T >= 0 (1-D) [-].

    Returns
    -------
    g, gdot : ndarray, shape (len(n), len(T))
    """
    n = np.atleast_1d(np.asarray(n, dtype=float))
    T = np.atleast_1d(np.asarray(T, dtype=float))
    H = check_nonnegative("damping H", H)
    lam = (n * math.pi) ** 4
    g = np.empty((n.size, T.size))
    v = np.empty((n.size, T.size))
    w2 = lam - 0.25 * H * H
    fast = w2 > 0
    kind = protocol.kind
    if kind == "cosine":
        w0 = 0.5 * math.pi / protocol.tau
        fast &= np.abs(lam - w0 * w0 + 1j * H * w0) > _RESONANCE_RTOL * lam
    if kind not in ("exponential", "linear", "cosine", "step"):
        fast[:] = False
    idx = np.flatnonzero(fast)
    if idx.size:
        g[idx], v[idx] = _underdamped(protocol, lam[idx], np.sqrt(w2[idx]), H, T)
    slow = np.flatnonzero(~fast)
    if slow.size:
        g[slow], v[slow] = protocol_response(protocol, lam[slow], H, T)
    return g, v


def _free(w, H, t):
    """phi0, phi0', phi1, phi1' of an under-damped mode (arrays broadcast)."""
    e = np.exp(-0.5 * H * t)
    cs, sn = np.cos(w * t), np.sin(w * t)
    phi1 = e * sn / w
    dphi1 = e * (cs - 0.5 * H * sn / w)
    phi0 = e * (cs + 0.5 * H * sn / w)
    dphi0 = -(w * w + 0.25 * H * H) * phi1
    return phi0, dphi0, phi1, dphi1


def _underdamped(protocol, lam, w, H, T):
    """Particular solution of the forcing piece + free response, under-damped modes."""
    lam, w = lam[:, None], w[:, None]
    Tm = T[None, :]
    kind, tau = protocol.kind, protocol.tau
    if kind == "step":
        phi0, dphi0, _, _ = _free(w, H, Tm)
        return phi0, dphi0
    if kind == "exponential":
        P = lam * tau * tau / (1.0 - H * tau + lam * tau * tau)
        f = np.exp(-Tm / tau)
        phi0, dphi0, phi1, dphi1 = _free(w, H, Tm)
        # g = P f + (1 - P) phi0 + (P/tau) phi1
        return (P * f + (1 - P) * phi0 + (P / tau) * phi1,
                -P * f / tau + (1 - P) * dphi0 + (P / tau) * dphi1)
    Tin = np.minimum(Tm, tau)
    phi0, dphi0, phi1, dphi1 = _free(w, H, Tin)
    if kind == "linear":
        # y_p = 1 - (T - H/lam)/tau: g = y_p - H/(lam tau) phi0 + phi1/tau
        g = 1.0 - (Tin - H / lam) / tau - H / (lam * tau) * phi0 + phi1 / tau
        v = -1.0 / tau - H / (lam * tau) * dphi0 + dphi1 / tau
        gt = 1.0 - (tau - H / lam) / tau
        pt0, dpt0, pt1, dpt1 = _free(w, H, tau)
        g_tau = gt - H / (lam * tau) * pt0 + pt1 / tau
        v_tau = -1.0 / tau - H / (lam * tau) * dpt0 + dpt1 / tau
    else:  # cosine: y_p = Re[lam e^{i w0 T}/P(i w0)]
        w0 = 0.5 * math.pi / tau
        Pr, Pi = lam - w0 * w0, H * w0
        den = Pr * Pr + Pi * Pi
        A, B = lam * Pr / den, lam * Pi / den  # y_p = A cos + B sin
        cs, sn = np.cos(w0 * Tin), np.sin(w0 * Tin)
        g = A * cs + B * sn + (1 - A) * phi0 - B * w0 * phi1
        v = w0 * (B * cs - A * sn) + (1 - A) * dphi0 - B * w0 * dphi1
        pt0, dpt0, pt1, dpt1 = _free(w, H, tau)
        g_tau = B + (1 - A) * pt0 - B * w0 * pt1  # cos(pi/2) = 0, sin = 1
        v_tau = -w0 * A + (1 - A) * dpt0 - B * w0 * dpt1
    after = Tm > tau
    if np.any(after):
        s = np.maximum(Tm - tau, 0.0)
        q0, dq0, q1, dq1 = _free(w, H, s)
        g = np.where(after, g_tau * q0 + v_tau * q1, g)
        v = np.where(after, g_tau * dq0 + v_tau * dq1, v)
    return g, v


def modes_for_tolerance_protocol(protocol: ReleaseProtocol, H: float, tol: float,
                                 n_cap: int = 100_001) -> int:
    """Smallest odd N with the rigorous bound J/(2 pi^3 N^2) <= tol on |S - S_N|."""
    J = release_variation(protocol, H)
    if not math.isfinite(J):
        raise ValueError("no truncation bound for the step (tau = 0); give modes explicitly")
    N = max(1, math.ceil(math.sqrt(J / (2 * math.pi**3 * tol))))
    N = N + 1 if N % 2 == 0 else N
    return min(N, n_cap if n_cap % 2 else n_cap - 1)


@dataclass
class ProtocolSeries:
    """Modal solution of the linear shell for any release protocol (beyond the paper).

    Same public methods as :class:`lamsa.core.shell.modal.ModalSeries` used by the
    lift-off search: :meth:`reaction_force`, :meth:`reaction_force_derivative`,
    :meth:`com_velocity`, :meth:`tail_bound`, :meth:`lipschitz`, and
    :meth:`no_jump_after` (certificate that R > 0 for all later times).

    Parameters
    ----------
    beta : float
        Elastogravity number > 0 [-].
    H : float
        Damping >= 0 [-].
    protocol : ReleaseProtocol
        f = F/F0; a callable is tabulated on ``callable_samples`` points over
        [0, ``callable_horizon``] and held there.
    n_max : int
        Highest mode number (odd modes 1..n_max are used).
    sign : {-1, 1}
        Curvature sign (-1: the paper's arch).
    """

    beta: float
    H: float
    protocol: ReleaseProtocol
    n_max: int
    sign: int = -1
    callable_horizon: float = 20.0
    callable_samples: int = 20001
    n: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.beta = check_positive("beta", self.beta)
        self.H = check_nonnegative("damping H", self.H)
        self.sign = check_sign("curvature_sign", self.sign)
        self.n_max = check_int("modes", self.n_max, minimum=1)
        if self.protocol.kind == "callable":
            self.protocol = _tabulate_callable(
                self.protocol, check_positive("callable_horizon", self.callable_horizon),
                check_int("callable_samples", self.callable_samples, minimum=2))
        self.n = np.arange(1, self.n_max + 1, 2, dtype=float)
        sgn = np.where((self.n.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)
        self._lam = (self.n * math.pi) ** 4
        self._sin = sgn  # sin(n pi/2)
        self._c = 2.0 * sgn / (self.n * math.pi)
        self._w = 4.0 * sgn / (self.n * math.pi * self._lam)
        self.F0 = statics.latch_force(self.beta, self.sign)
        self.E0 = statics.stored_energy(self.beta, self.sign)
        self.J = release_variation(self.protocol, self.H)

    @property
    def R_inf(self) -> float:
        """1/(2 beta) - F0 F_c/2: the reaction once F has settled at F_c (0 normally)."""
        return 0.5 / self.beta - 0.5 * self.F0 * self.protocol.final_value

    def _sums(self, T, weights, deriv: bool):
        T = np.atleast_1d(np.asarray(T, dtype=float))
        flat = T.ravel()
        out = np.empty(flat.shape)
        step = max(1, _CHUNK // max(self.n.size, 1))
        for i in range(0, flat.size, step):
            t = flat[i:i + step]
            g, v = modal_amplitudes(self.protocol, self.n, self.H, t)
            if weights is self._c and not deriv:
                # S = f/2 + sum c_n (g_n - f): the exact sum_n c_n = 1/2 absorbs f
                out[i:i + step] = 0.5 * self.protocol.value(t) + weights @ (
                    g - self.protocol.value(t)[None, :])
            elif weights is self._c:
                out[i:i + step] = 0.5 * self.protocol.derivative(t) + weights @ (
                    v - self.protocol.derivative(t)[None, :])
            else:
                out[i:i + step] = weights @ (v if deriv else g)
        return out.reshape(T.shape)

    def S(self, T):
        """S(T) = sum_n c_n g_n(T) (SI eq:R in the split form), R = 1/(2 beta) - F0 S."""
        return self._sums(T, self._c, False)

    def reaction_force(self, T):
        """End reaction R(T) = Z_XXX(0, T) (SI eq:R), modes 1..n_max, any protocol."""
        return 0.5 / self.beta - self.F0 * self._sums(T, self._c, False)

    def reaction_force_derivative(self, T):
        """dR/dT (the step's delta in f' at T = 0 excluded)."""
        return -self.F0 * self._sums(T, self._c, True)

    def com_velocity(self, T):
        """V(T) = d/dT int_0^1 Z dX (SI "Efficiency of jumping"), any protocol."""
        return self.F0 * self._sums(T, self._w, True)

    def shape(self, X, T):
        """Z(X, T) on the grid X, shape (len(T), len(X)) (SI eq:Z with any protocol).

        Z = U(X) + F0 sum_n 2 sin(n pi/2)/lambda_n g_n(T) sin(n pi X), U the unlatched
        static shape (SI eq:w), modes 1..n_max; the same form as
        :meth:`lamsa.core.shell.modal.ModalSeries.shape` (docs/protocols.md).
        """
        X = np.atleast_1d(np.asarray(X, dtype=float))
        T = np.atleast_1d(np.asarray(T, dtype=float))
        coef = self.F0 * 2.0 * self._sin / self._lam
        modes = np.sin(np.pi * np.outer(self.n, X))
        out = np.empty((T.size, X.size))
        step = max(1, _CHUNK // max(self.n.size, 1))
        for i in range(0, T.size, step):
            g, _ = modal_amplitudes(self.protocol, self.n, self.H, T[i:i + step])
            out[i:i + step] = (g.T * coef) @ modes
        return statics.quasi_static_shape(X, self.beta, self.sign)[None, :] + out

    def tail_bound(self) -> float:
        """Rigorous bound on |R - R_N| for all T >= 0: |F0| J/(2 pi^3 N^2)."""
        return abs(self.F0) * self.J / (2 * math.pi**3 * self.n_max**2)

    def lipschitz(self, Ta: float = 0.0) -> float:
        """L >= sup_{T >= Ta} |R_N'(T)|: |F0| (|sum c_n| sup|f'| + sum |c_n| J)."""
        p, k = self.protocol, self.protocol.kind
        if k == "exponential":
            fp = math.exp(-max(Ta, 0.0) / p.tau) / p.tau
        elif k in ("linear", "cosine"):
            fp = 0.0 if Ta >= p.tau else (1.0 if k == "linear" else 0.5 * math.pi) / p.tau
        elif k == "tabulated":
            ts, fs = p.table
            sl = np.abs(np.diff(fs) / np.diff(ts))
            keep = ts[1:] > Ta
            fp = float(np.max(sl[keep])) if np.any(keep) else 0.0
        else:
            fp = 0.0
        return abs(self.F0) * (abs(float(np.sum(self._c))) * fp
                               + float(np.sum(np.abs(self._c))) * self.J)

    def no_jump_after(self, T: float) -> tuple[bool, float]:
        """Certificate that R(T') > 0 for every T' >= T (beyond the paper).

        From the state at T, each h_n obeys |h_n(T')| <= (E_n + J_tail(T))/(n pi)^2 with
        E_n = sqrt(h_n'^2 + lambda_n h_n^2) at T and J_tail the variation of f left after
        T; adding |f|/2 and the truncation bound gives a lower bound of R on [T, inf).
        Returns (proved, lower bound).
        """
        p = self.protocol
        if not math.isfinite(self.J):
            return False, -math.inf
        settled = T >= p.t_end or (p.kind == "tabulated" and T >= p.samples[0][-1])
        if p.kind == "exponential":
            # the forcing -(f'' + H f') of h_n left after T
            jt = abs(1.0 / p.tau - self.H) * math.exp(-T / p.tau)
        elif settled:
            jt = 0.0
        else:
            return False, -math.inf
        g, v = modal_amplitudes(p, self.n, self.H, np.array([T]))
        f, fp = float(p.value(T)), float(p.derivative(T))
        h, hp = g[:, 0] - f, v[:, 0] - fp
        E = np.sqrt(hp * hp + self._lam * h * h)
        drift = float(np.sum(np.abs(self._c) * (E + jt) / np.sqrt(self._lam)))
        # |f(T') - F_c| <= |f(T) - F_c| for T' >= T (monotone exponential; 0 once settled)
        lower = self.R_inf - abs(self.F0) * (0.5 * abs(f - p.final_value) + drift) \
            - self.tail_bound()
        return lower > 0, lower


def _series(beta, tau, H, protocol, sign, modes, rtol):
    prot = _as_protocol(protocol, tau)
    if modes is None or modes == "converged":
        F0 = statics.latch_force(check_positive("beta", beta), check_sign("curvature_sign", sign))
        scale = max(abs(statics.static_reaction(beta, sign)), 0.5 / beta)
        n = modes_for_tolerance_protocol(prot, H, rtol * scale / max(abs(F0), 1e-300))
    else:
        n = check_int("modes", modes, minimum=1)
    return ProtocolSeries(beta, H, prot, n, sign)


def reaction_force_protocol(T, beta: float, tau: float, H: float, protocol="exponential",
                            sign: int = -1, modes="converged", rtol: float = 1e-8):
    """R(T) of the linear shell for any release protocol (SI eq:R; beyond the paper).

    ``protocol`` is a name (with time scale ``tau``) or a ReleaseProtocol; ``modes`` is
    'converged' (rigorous tail bound <= rtol max(|R0|, 1/(2 beta))) or an integer n_max.
    """
    return _series(beta, tau, H, protocol, sign, modes, rtol).reaction_force(T)


def com_velocity_protocol(T, beta: float, tau: float, H: float, protocol="exponential",
                          sign: int = -1, modes="converged", rtol: float = 1e-8):
    """V(T) = d/dT int_0^1 Z dX for any release protocol (SI "Efficiency"; beyond the paper)."""
    return _series(beta, tau, H, protocol, sign, modes, rtol).com_velocity(T)


def shape_protocol(X, T, beta: float, tau: float, H: float, protocol="exponential",
                   sign: int = -1, modes: int = 401):
    """Z(X, T) for any release protocol, modes 1..``modes`` (SI eq:Z; beyond the paper).

    Returns an array of shape (len(T), len(X)).
    """
    return _series(beta, tau, H, protocol, sign, modes, 1e-8).shape(X, T)


def jump_protocol(beta: float, tau: float, H: float, protocol="exponential", sign: int = -1,
                  modes="converged", *, rtol: float = 1e-8, t_max: float | None = None,
                  max_tail_rel: float = math.inf, max_evals: int | None = None):
    """Lift-off time, take-off velocity and efficiency for any release protocol.

    Beyond the paper (SI eq:R and "Efficiency of jumping" with any f): the first zero of
    R is found by :func:`lamsa.core.liftoff.first_zero` with the rigorous Lipschitz bound
    :meth:`ProtocolSeries.lipschitz`; "no jump" is certified by
    :meth:`ProtocolSeries.no_jump_after` (needs H > 0, or a small enough oscillation).
    The step (tau = 0) is delegated to :func:`lamsa.core.shell.jump.jump`.

    ``max_tail_rel``: when the truncation bound of R exceeds ``max_tail_rel`` |F0| nothing
    is searched (STATUS_UNDETERMINED at once): the Lipschitz bound grows with the same
    variation J, so such a search takes ~J steps to certify nothing (a table whose force
    drops within 1e-12 at the edge has J ~ 1e12: minutes; a fuzz finding of issue 17).

    ``max_evals``: a budget of evaluations of R for the whole search (None: unbounded);
    a search that spends it before a lift-off or a certificate is STATUS_UNDETERMINED,
    "no lift-off up to T = ..." (beyond the paper: a cost bound of issue 17, used by the
    latch comparisons, whose replayed force tables can need ~J evaluations).

    Returns
    -------
    lamsa.core.shell.jump.JumpResult
    """
    from ..liftoff import first_zero
    from .jump import STATUS_OK, STATUS_UNCERTIFIED, STATUS_UNDETERMINED, JumpResult
    from .jump import jump as jump_exponential

    prot = _as_protocol(protocol, tau)
    if prot.kind == "step":
        return jump_exponential(beta, 0.0, H, sign, modes if modes != "paper" else "converged")
    series = _series(beta, tau, H, prot, sign, modes, rtol)
    policy = "converged" if modes in (None, "converged") else "fixed"
    eps = series.tail_bound()
    p_args = (series.beta, prot.tau, series.H, series.sign, series.F0, series.E0)
    if eps > max_tail_rel * abs(series.F0):
        msg = (f"not searched: the truncation bound of R at {series.n_max} modes, "
               f"{eps:.3g}, exceeds {max_tail_rel:g} |F0| (the release varies too fast, "
               "e.g. a jump in f, for these modes)")
        return JumpResult(*p_args, False, math.nan, math.nan, 0.0, 0.0, math.nan, math.nan,
                          series.n_max, policy, eps, math.nan, False, STATUS_UNDETERMINED,
                          msg, 0)
    ts = prot.tau
    period = 2.0 / math.pi
    t_release = prot.t_end if math.isfinite(prot.t_end) else ts * max(
        1.0, math.log(max(abs(series.F0), 1e-300) / (0.01 * series.R_inf)))
    t1 = t_release + 2 * period
    t_max = t_max if t_max is not None else 2000.0 / max(H, 1e-3)
    h0 = min(0.01, ts / 8.0)
    budget = max_evals if max_evals is not None else 50_000_000  # first_zero's own cap
    search = first_zero(series.reaction_force, series.lipschitz, 0.0, t1, h0=h0, floor=eps,
                        max_evals=budget)
    n_ev = search.n_evals
    lower = search.lower_bound
    certified = False
    msg = ""
    while not search.found:
        if search.t_cleared < t1:  # the budget ran out inside the window
            msg = (f"no lift-off found up to T = {search.t_cleared:.4g}: the search's budget "
                   f"of {budget} evaluations of R was spent there (not a proof of none)")
            break
        ok, bound = series.no_jump_after(t1)
        if ok:
            certified = lower > eps
            msg = f"no jump: R > {min(bound, lower):.3g} > 0 for all T (certified)"
            break
        if t1 >= t_max:
            msg = f"no jump found up to T = {t1:.4g}; R > 0 after it not proven"
            break
        t0, t1 = t1, min(2 * t1 + period, t_max)
        search = first_zero(series.reaction_force, series.lipschitz, t0, t1, h0=h0, floor=eps,
                            max_evals=max(budget - n_ev, 1))
        n_ev += search.n_evals
        lower = min(lower, search.lower_bound)
    if search.found:
        t = search.t_root
        V = float(series.com_velocity(np.array([t]))[0])
        dR = abs(float(series.reaction_force_derivative(np.array([t]))[0]))
        t_err = max(eps / dR if dR > 0 else math.inf, 1e-15 * t)
        certified = lower > eps and not search.graze and t_err <= 1e-6 * max(t, 1e-3)
        K = 0.5 * V * V
        msg = "lift-off certified" if certified else (
            "grazing contact: R touches 0" if search.graze else
            "lift-off found; an earlier dip of R came within the truncation bound")
        return JumpResult(*p_args, True, t, V, K, 100.0 * K / series.E0, search.min_local,
                          lower, series.n_max, policy, eps, t_err, certified,
                          STATUS_OK if certified else STATUS_UNCERTIFIED, msg, n_ev)
    return JumpResult(*p_args, False, math.nan, math.nan, 0.0, 0.0, search.min_sample, lower,
                      series.n_max, policy, eps, math.nan, certified,
                      STATUS_OK if certified else STATUS_UNDETERMINED, msg, n_ev)
