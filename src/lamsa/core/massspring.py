"""The simplified 1D mass-spring LaMSA model (SI "Simplified 1D mass-spring system").

Implements SI eq:massspring_Z1 with the conditions SI eq:masspring_cond,

    Z1'' + Gamma Z1' + Z1 = (1 - 1/beta)(1 - F(T)),   Z1(0) = Z1'(0) = 0,

lift-off (jump) at the first T with Z1(T) = 1 + mu/beta, for any release protocol
F(T)/F0 (SI eq:relaxation and :mod:`lamsa.core.release`).  Three independent solutions:

``closed_form``
    the paper's printed solutions SI eq:solexp, eq:sollin, eq:solcos (with the outer
    solution for T > tau), in which the undefined macro ``\\Zinf`` is the asymptote
    Z_inf = 1 - 1/beta.  Valid for 0 <= Gamma < 2 (the paper's underdamped case); the
    cosine formula is singular at the undamped resonance Gamma = 0, tau = pi/2.
``exact``
    Z1 = Z_inf (1 - g) with g the exact, regime-independent oscillator response of
    :func:`lamsa.core.oscillator.protocol_response` (k = 1, c = Gamma); any protocol,
    any Gamma >= 0 (beyond the paper).
``numerical``
    ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12) restarted at the kinks of F.

:func:`jump` finds the first lift-off with a certificate that no earlier (grazing)
crossing was skipped, and certifies "never jumps" with an energy bound (docs/protocols.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from . import limits
from ._validate import check_nonnegative, check_positive
from .oscillator import protocol_response
from .release import ReleaseProtocol

__all__ = [
    "MassSpringParams",
    "MassSpringJump",
    "closed_form",
    "exact_response",
    "numerical_response",
    "jump",
    "overdamped_bound",
    "step_response_max",
    "monotone_release_bound",
    "METHODS",
    "GRAZE_TOL",
]

METHODS = ("exact", "closed_form", "numerical")
# A maximum of Z1 below the target by less than this counts as touching it: the
# evaluation of Z1 itself is accurate to ~1e-15, so closer calls cannot be decided.
GRAZE_TOL = 1e-12
# solve_ivp tolerances of the numerical solution (DOP853 reaches them on this smooth ODE).
NUM_RTOL, NUM_ATOL = 1e-12, 1e-14


@dataclass(frozen=True)
class MassSpringParams:
    """Dimensionless groups of the 1D mass-spring model (SI eq:massspring_Z1).

    Attributes
    ----------
    beta : float
        k l0/(m1 g) > 0, spring over gravity [-].
    gamma : float
        Gamma = gamma/(k m1)^(1/2) >= 0, damping [-].
    mu : float
        m2/m1 >= 0, mass ratio [-].
    """

    beta: float
    gamma: float = 0.1
    mu: float = 0.1

    def __post_init__(self):
        object.__setattr__(self, "beta", check_positive("beta", self.beta))
        object.__setattr__(self, "gamma", check_nonnegative("gamma", self.gamma))
        object.__setattr__(self, "mu", check_nonnegative("mu", self.mu))
        # the model's valid ranges (docs/limits.md)
        limits.check_range("beta", self.beta, limits.MS_BETA_MIN, limits.MS_BETA_MAX)
        limits.check_range("gamma", self.gamma, 0.0, limits.MS_GAMMA_MAX)
        limits.check_range("mu", self.mu, 0.0, limits.MS_MU_MAX)

    @property
    def asymptote(self) -> float:
        """Z_inf = 1 - 1/beta: the paper's undefined ``\\Zinf``, the rest position after
        release (SI eq:solexp)."""
        return 1.0 - 1.0 / self.beta

    @property
    def target(self) -> float:
        """Lift-off height 1 + mu/beta (SI eq:masspring_cond) [-]; always > Z_inf."""
        return 1.0 + self.mu / self.beta


@dataclass(frozen=True)
class MassSpringJump:
    """Lift-off of the 1D mass-spring model (SI eq:masspring_cond).

    Attributes
    ----------
    jumped : bool
        Whether Z1 reaches 1 + mu/beta.
    T_jump : float
        First time with Z1 = 1 + mu/beta [-]; ``nan`` if it does not jump.
    velocity : float
        Z1'(T_jump) [-] (the efficiency is proportional to its square); ``nan`` if not.
    status : str
        ``"jumped"``, ``"grazing"`` (the maximum touches the target within GRAZE_TOL),
        ``"never"`` (certified: an energy bound keeps Z1 below the target for all later
        T) or ``"undecided"`` (neither by ``T_max``).
    message : str
        Human-readable account, including the certificate.
    method : str
        ``"exact"``, ``"closed_form"`` or ``"numerical"``.
    T_certified : float
        Time up to which no crossing was skipped (the scan end) [-].
    margin : float
        ``"never"``: target - (upper bound of Z1 for all T); otherwise 0 [-].
    """

    jumped: bool
    T_jump: float
    velocity: float
    status: str
    message: str
    method: str
    params: MassSpringParams
    protocol: ReleaseProtocol
    T_certified: float
    margin: float = 0.0

    @property
    def success(self) -> bool:
        """True when the answer is decided (jumped, grazing or certified never)."""
        return self.status != "undecided"


# --------------------------------------------------------------------- closed forms
def _omega(gamma: float) -> float:
    if not 0 <= gamma < 2:
        raise ValueError(
            f"gamma must be in [0, 2) for the paper's closed forms (underdamped), got {gamma!r}"
        )
    return math.sqrt(1.0 - 0.25 * gamma * gamma)


def _outer(T, tau, z_tau, v_tau, zinf, gamma, omega):
    """Homogeneous continuation for T > tau (the paper's outer solution, SI eq:solcos)."""
    s = T - tau
    a = z_tau - zinf
    b = (v_tau + 0.5 * gamma * a) / omega
    e = np.exp(-0.5 * gamma * s)
    cs, sn = np.cos(omega * s), np.sin(omega * s)
    z = zinf + e * (a * cs + b * sn)
    v = e * ((omega * b - 0.5 * gamma * a) * cs - (omega * a + 0.5 * gamma * b) * sn)
    return z, v


def _inner_exponential(T, tau, zinf, gamma, omega):
    """SI eq:solexp with omega_0e = 1/tau - Gamma/2 (checked: correct as printed)."""
    w0e = 1.0 / tau - 0.5 * gamma
    Q = omega**2 + w0e**2  # = 1 - Gamma/tau + 1/tau^2 > 0 for Gamma < 2
    K = (gamma * Q + 2.0 * w0e) / (2.0 * omega)
    cs, sn = np.cos(omega * T), np.sin(omega * T)
    # e^{-Gamma T/2} e^{-omega_0e T} = e^{-T/tau} taken as one exponential: as printed,
    # e^{-omega_0e T} overflows for Gamma T/2 > 709 (inf * 0 = nan: the scan then hung,
    # tau ~ 600, Gamma ~ 1; fuzz finding, issue 17)
    e = np.exp(-0.5 * gamma * T)
    eT = np.exp(-T / tau)
    eG = eT + e * (-(1.0 - Q) * cs + K * sn)  # e^{-Gamma T/2} G
    edG = -w0e * eT + e * ((1.0 - Q) * omega * sn + K * omega * cs)  # e^{-Gamma T/2} G'
    z = zinf * (1.0 - eG / Q)
    v = -zinf * (edG - 0.5 * gamma * eG) / Q
    return z, v


def _inner_linear(T, tau, zinf, gamma, omega):
    """SI eq:sollin, T <= tau, with D = omega^2 + (Gamma/2)^2 (= 1 identically)."""
    D = omega**2 + 0.25 * gamma**2
    a1 = (1.0 + gamma / (tau * D)) / D - 1.0
    b1 = -(gamma / (2 * omega) + (-0.5 * gamma + (omega**2 - 0.25 * gamma**2) / (tau * D))
           / (omega * D))
    e = np.exp(-0.5 * gamma * T)
    cs, sn = np.cos(omega * T), np.sin(omega * T)
    z = zinf * (1.0 - (1.0 - T / tau + gamma / (tau * D)) / D + e * (a1 * cs + b1 * sn))
    v = zinf * (1.0 / (tau * D) + e * ((omega * b1 - 0.5 * gamma * a1) * cs
                                       - (omega * a1 + 0.5 * gamma * b1) * sn))
    return z, v


def _inner_cosine(T, tau, zinf, gamma, omega):
    """SI eq:solcos, T <= tau, with S(T), C(T) and b_pm = omega +- pi/(2 tau)."""
    w0 = 0.5 * np.pi / tau
    eg = np.exp(0.5 * gamma * T)
    S = np.zeros_like(T)
    C = np.zeros_like(T)
    for b in (omega + w0, omega - w0):
        den = gamma**2 + 4.0 * b * b
        if den == 0:
            raise ValueError(
                "the paper's cosine closed form is singular at the undamped resonance "
                "gamma = 0, tau = pi/2; use method='exact'"
            )
        S = S + (eg * (2 * gamma * np.cos(b * T) + 4 * b * np.sin(b * T)) - 2 * gamma) / den
        C = C + (4 * b + 2 * eg * (-2 * b * np.cos(b * T) + gamma * np.sin(b * T))) / den
    e = 1.0 / eg
    cs, sn = np.cos(omega * T), np.sin(omega * T)
    wp = e / (2 * omega) * (S * sn - C * cs)
    dwp = 0.5 * e * (S * cs + C * sn) - 0.5 * gamma * wp
    z = zinf * (1.0 - e * (cs + gamma / (2 * omega) * sn) - wp)
    v = zinf * (e * sn / omega - dwp)
    return z, v


_INNER = {"exponential": _inner_exponential, "linear": _inner_linear, "cosine": _inner_cosine}


def closed_form(T, params: MassSpringParams, protocol: ReleaseProtocol):
    """Z1(T), Z1'(T) from the paper's closed forms SI eq:solexp, eq:sollin, eq:solcos.

    Parameters
    ----------
    T : array_like
        Times T >= 0 [-].
    params : MassSpringParams
        beta, Gamma (0 <= Gamma < 2 here), mu.
    protocol : ReleaseProtocol
        Exponential, linear or cosine (the step, tau = 0, uses the free response).

    Returns
    -------
    Z1, Z1dot : ndarray
        Height and velocity of m1 [-].
    """
    T = np.asarray(T, dtype=float)
    gamma, zinf = params.gamma, params.asymptote
    omega = _omega(gamma)
    if protocol.kind == "step":  # tau -> 0: the outer solution from Z1 = Z1' = 0
        return _outer(T, 0.0, 0.0, 0.0, zinf, gamma, omega)
    if protocol.kind not in _INNER:
        raise ValueError(
            f"closed forms exist for exponential, linear and cosine protocols, not {protocol.kind!r}"
        )
    tau = protocol.tau
    inner = _INNER[protocol.kind]
    if protocol.kind == "exponential":
        return inner(T, tau, zinf, gamma, omega)
    z, v = inner(np.minimum(T, tau), tau, zinf, gamma, omega)
    z_tau, v_tau = inner(np.array([tau]), tau, zinf, gamma, omega)
    zo, vo = _outer(T, tau, z_tau[0], v_tau[0], zinf, gamma, omega)
    return np.where(T > tau, zo, z), np.where(T > tau, vo, v)


def exact_response(T, params: MassSpringParams, protocol: ReleaseProtocol):
    """Z1(T), Z1'(T) for any protocol and any Gamma >= 0 (beyond the paper).

    Z1 = Z_inf (1 - g), g'' + Gamma g' + g = F(T)/F0, g(0) = 1, g'(0) = 0, solved by
    :func:`lamsa.core.oscillator.protocol_response` (SI eq:massspring_Z1).
    """
    T = np.asarray(T, dtype=float)
    g, dg = protocol_response(protocol, 1.0, params.gamma, T)
    zinf = params.asymptote
    return zinf * (1.0 - g), -zinf * dg


class _NumericalSolution:
    """Lazily extended solve_ivp solution of SI eq:massspring_Z1, restarted at kinks."""

    def __init__(self, params: MassSpringParams, protocol: ReleaseProtocol):
        self.params, self.protocol = params, protocol
        self.segments: list[tuple[float, float, object]] = []
        self.t_end, self.state = 0.0, np.zeros(2)

    def _rhs_factory(self, start: float):
        p, F = self.params, self.protocol
        zinf, gamma = p.asymptote, p.gamma
        right = np.nextafter(start, math.inf)

        tau = F.tau
        if F.kind == "exponential":  # scalar fast paths (the array call dominated long runs)
            def fval(t):
                return math.exp(-max(t, 0.0) / tau)
        elif F.kind == "linear":
            def fval(t):
                return min(max(1.0 - t / tau, 0.0), 1.0)
        elif F.kind == "cosine":
            def fval(t):
                return 0.0 if t >= tau else math.cos(0.5 * math.pi * max(t, 0.0) / tau)
        else:
            def fval(t):
                return float(F.value(t))

        def rhs(t, y):  # right limit of F at the segment start (the step's jump)
            f = fval(max(t, right))
            return [y[1], zinf * (1.0 - f) - gamma * y[1] - y[0]]

        return rhs

    def extend_to(self, T: float) -> None:
        while self.t_end < T:
            nxt = [k for k in self.protocol.kinks if k > self.t_end]
            stop = min([T + 1.0] + nxt)
            sol = solve_ivp(
                self._rhs_factory(self.t_end), (self.t_end, stop), self.state,
                method="DOP853", rtol=NUM_RTOL, atol=NUM_ATOL, dense_output=True,
            )
            if not sol.success:  # pragma: no cover - DOP853 does not fail on this ODE
                raise RuntimeError(f"solve_ivp failed: {sol.message}")
            self.segments.append((self.t_end, stop, sol.sol))
            self.t_end, self.state = stop, sol.y[:, -1]

    def __call__(self, T):
        T = np.asarray(T, dtype=float)
        if T.size:
            self.extend_to(float(np.max(T)))
        z, v = np.zeros_like(T), np.zeros_like(T)
        if not self.segments:
            return z, v
        # the segment of each T by bisection (a loop over all segments made a long scan,
        # ~ T/4 segments, quadratic: minutes for tau ~ 700; fuzz finding, issue 17)
        starts = np.fromiter((seg[0] for seg in self.segments), float, len(self.segments))
        idx = np.clip(np.searchsorted(starts, T, side="right") - 1, 0, len(starts) - 1)
        for i in np.unique(idx):
            m = idx == i
            y = self.segments[i][2](T[m])
            z[m], v[m] = y[0], y[1]
        return z, v


def numerical_response(params: MassSpringParams, protocol: ReleaseProtocol) -> Callable:
    """A callable ``T -> (Z1, Z1')`` from solve_ivp (DOP853, rtol 1e-12), any protocol.

    Independent of the closed forms: integrates SI eq:massspring_Z1 directly, restarting
    at each kink of F and extending itself on demand.
    """
    return _NumericalSolution(params, protocol)


# ------------------------------------------------------------------------- lift-off
def _evaluator(params, protocol, method):
    if method == "exact":
        return lambda T: exact_response(T, params, protocol)
    if method == "closed_form":
        return lambda T: closed_form(T, params, protocol)
    if method == "numerical":
        return numerical_response(params, protocol)
    raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")


def _release_in_unit_interval(protocol: ReleaseProtocol) -> bool:
    """Whether 0 <= F(T)/F0 <= 1 for all T >= 0, as every solution here sees it.

    True for the step, exponential, linear and cosine releases (SI eq:relaxation) and for
    a table whose samples lie in [0, 1] (its piecewise-linear interpolant then does too);
    False for a callable (its values are not known everywhere).
    """
    if protocol.kind in ("step", "exponential", "linear", "cosine"):
        return True
    if protocol.kind == "tabulated" and protocol.samples is not None:
        fs = np.asarray(protocol.samples[1], dtype=float)
        return bool(np.all((fs >= 0.0) & (fs <= 1.0)))
    return False


def _release_monotone(protocol: ReleaseProtocol) -> bool:
    """Whether F/F0 is non-increasing in T >= 0 with values in [0, 1]: the step, exponential,
    linear and cosine releases (SI eq:relaxation), a table whose samples are non-increasing
    in [0, 1] (its piecewise-linear interpolant, held after the last sample, then is too)."""
    if protocol.kind in ("step", "exponential", "linear", "cosine"):
        return True
    if protocol.kind == "tabulated" and protocol.samples is not None:
        fs = np.asarray(protocol.samples[1], dtype=float)
        return bool(np.all((fs >= 0.0) & (fs <= 1.0)) and np.all(np.diff(fs) <= 0.0))
    return False


def step_response_max(gamma: float) -> float:
    """sup over x >= 0 of the unit step response S of z'' + Gamma z' + z = 1 from rest
    (beyond the paper; docs/protocols.md section 3): 1 + exp(-pi Gamma / sqrt(4 - Gamma^2))
    for 0 <= Gamma < 2 (the first overshoot; S'(x) = h(x) vanishes at omega x = k pi, where
    S = 1 - (-1)^k exp(-k pi Gamma/(2 omega)), omega = sqrt(1 - Gamma^2/4)), 1 for Gamma >= 2
    (S is monotone).  S >= 0 throughout (its minima are 1 - exp(-2 k pi Gamma/(2 omega)))."""
    gamma = check_nonnegative("gamma", gamma)
    if gamma >= 2.0:
        return 1.0
    return 1.0 + math.exp(-math.pi * gamma / math.sqrt(4.0 - gamma * gamma))


def monotone_release_bound(params: MassSpringParams) -> float:
    """sup over T of Z1(T) for any Gamma >= 0 and a release with F/F0 non-increasing in
    [0, 1] (beyond the paper; derivation in docs/protocols.md section 3):
    max(Z_inf S_max, 0), S_max = :func:`step_response_max` (Gamma).

    With G = 1 - F/F0 (non-decreasing, in [0, 1]) and the step response S (in [0, S_max]),
    Z1(T) = Z_inf int_0^T h(T - s) G(s) ds = Z_inf (S(T) G(0) + int_0^T S(T - s) dG(s)) by
    parts, and the bracket lies in [0, S_max G(T)].  For Gamma >= 2 this is
    :func:`overdamped_bound`; for beta <= 1 (Z_inf <= 0) it proves Z1 <= 0 at once.
    """
    return max(params.asymptote * step_response_max(params.gamma), 0.0)


def overdamped_bound(params: MassSpringParams) -> float:
    """sup over T of Z1(T) for Gamma >= 2 and any release with 0 <= F/F0 <= 1 (beyond the
    paper; derivation in docs/protocols.md section 3): max(Z_inf, 0).

    Z1 = Z_inf int_0^T h(T - s) (1 - F(s)/F0) ds with the impulse response h of
    z'' + Gamma z' + z; for Gamma >= 2, h >= 0 and int_0^inf h = 1, so the integral lies in
    [0, 1].  The bound is reached as T -> inf when F -> 0 (Z1 -> Z_inf).
    """
    if params.gamma < 2.0:
        raise ValueError(f"gamma must be >= 2 (critically or over-damped), got {params.gamma!r}")
    return max(params.asymptote, 0.0)


def jump(
    params: MassSpringParams,
    protocol: ReleaseProtocol,
    *,
    method: str = "exact",
    T_max: float | None = None,
) -> MassSpringJump:
    """First lift-off Z1(T_jump) = 1 + mu/beta of the mass-spring model (SI eq:masspring_cond).

    No crossing is skipped: on each interval [a, b] of the scan
    max Z1 <= max(Z1(a), Z1(b)) + M (b - a)^2/8 with M a bound on |Z1''| from the ODE
    and the energy estimate rho(t) = |(Z1 - Z_inf, Z1')| <= rho(a) + |Z_inf| int_a^t |F|;
    intervals whose bound reaches the target are bisected until they either clear it or
    hold a crossing (polished with brentq) or a maximum within GRAZE_TOL of it.
    "Never jumps" is certified once Z_inf (1 - F_c) + rho(T) + |Z_inf| int_T^inf |F - F_c|
    stays below the target (docs/protocols.md).  For Gamma >= 2 (critically or over-damped)
    and 0 <= F/F0 <= 1 it is certified at once, for all T and any method, by
    :func:`overdamped_bound` (beyond the paper: the slow mode decays like 1/Gamma, so the
    energy bound would need T ~ Gamma log(1/margin), past T_max; docs/protocols.md section 3).

    Parameters
    ----------
    params : MassSpringParams
    protocol : ReleaseProtocol
    method : {"exact", "closed_form", "numerical"}
    T_max : float, optional
        Give up (status ``"undecided"``) after this time [-]; default 2000 + 50 t_scale.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if protocol.kind in ("exponential", "linear", "cosine"):
        limits.check_range("tau", protocol.tau, limits.MS_TAU_MIN, limits.MS_TAU_MAX,
                           allow_zero=True, reason="tau = 0 is the instantaneous release")
    elif math.isfinite(protocol.tau):
        limits.check_range("tau", protocol.tau, 0.0, limits.MS_TAU_MAX)
    zinf, target, gamma = params.asymptote, params.target, params.gamma
    if gamma >= 2.0 and _release_in_unit_interval(protocol):
        # critically or over-damped: exact bound for all T, no scan (overdamped_bound)
        sup_z = overdamped_bound(params)
        return MassSpringJump(
            False, math.nan, math.nan, "never",
            f"never jumps: Gamma = {gamma:g} >= 2 (critically or over-damped) and "
            f"0 <= F/F0 <= 1, so Z1 <= max(Z_inf, 0) = {sup_z:.12g} < 1 + mu/beta = "
            f"{target:.12g} for all T (non-negative impulse response of integral 1)",
            method, params, protocol, math.inf, float(target - sup_z))
    monotone_release = _release_monotone(protocol)
    s_max = step_response_max(gamma)
    if monotone_release:
        # any Gamma: Z1 <= max(Z_inf S_max, 0) for all T (monotone_release_bound); decides at
        # once every heavy shell (beta <= 1) and every release whose overshoot cannot reach
        # the target (the scan to the energy certificate took ~ tau ln(tau/margin): 7-23 s of
        # DOP853 at tau = 1e3, beta = 1e-6 with --method numerical; fuzz finding, issue 17)
        sup_z = monotone_release_bound(params)
        if sup_z < target:
            return MassSpringJump(
                False, math.nan, math.nan, "never",
                f"never jumps: F/F0 is non-increasing in [0, 1], so Z1 <= max(Z_inf S_max, 0) "
                f"= {sup_z:.12g} < 1 + mu/beta = {target:.12g} for all T (S_max = "
                f"{s_max:.12g}, the largest step response at Gamma = {gamma:g})",
                method, params, protocol, math.inf, float(target - sup_z))
    ev = _evaluator(params, protocol, method)
    A = abs(zinf)
    Fsup = protocol.sup_abs
    Fc = protocol.final_value
    t_scale = protocol.tau if math.isfinite(protocol.tau) else 1.0
    if T_max is None:
        T_max = 2000.0 + 50.0 * t_scale
    T_max = check_positive("T_max", T_max)
    c_rho = math.sqrt(1.0 + gamma * gamma)

    monotone = protocol.kind in ("step", "exponential", "linear", "cosine")

    def bound_M(t_a, z_a, v_a, width):
        # sup |F| on [t_a, t_a + width]: F(t_a) for the paper's non-increasing releases (a
        # slow release then gets a bound that shrinks with F, not sup |F| = 1 for ever: with
        # a small margin, tau ~ 300 took 1e6 intervals before), else sup |F| overall
        f = min(Fsup, abs(float(protocol.value(t_a)))) if monotone else Fsup
        rho = math.hypot(z_a - zinf, v_a)
        return A * f + c_rho * (rho + A * f * width)

    def result(status, T_jump=math.nan, velocity=math.nan, msg="", T_cert=math.nan, margin=0.0):
        return MassSpringJump(
            status in ("jumped", "grazing"), T_jump, velocity, status, msg, method,
            params, protocol, T_cert, margin,
        )

    def scan(a, b, depth=0):
        """First crossing in [a, b] or None; grids of 33 points, recursive refinement."""
        ts = np.linspace(a, b, 33)
        z, v = ev(ts)
        h = z - target
        for i in range(ts.size - 1):
            ta, tb = ts[i], ts[i + 1]
            if h[i] >= 0:
                return ("cross", ta)
            if h[i + 1] >= 0:
                # one crossing only if Z1' > 0 throughout (|Z1''| <= M); else refine
                M = bound_M(ta, z[i], v[i], tb - ta)
                if v[i] - M * (tb - ta) > 0 or tb - ta < 1e-9 * max(1.0, tb):
                    return ("cross", brentq(lambda t: ev(np.array([t]))[0][0] - target, ta, tb,
                                            xtol=1e-15))
                found = scan(ta, tb, depth + 1)
                if found is not None:
                    return found
                continue
            M = bound_M(ta, z[i], v[i], tb - ta)
            if max(h[i], h[i + 1]) + M * (tb - ta) ** 2 / 8.0 < 0:
                continue
            if M * (tb - ta) ** 2 / 8.0 < GRAZE_TOL or depth > 60:
                # too close to decide further: a maximum touching the target within GRAZE_TOL
                if max(h[i], h[i + 1]) >= -2 * GRAZE_TOL:
                    return ("graze", ta if h[i] >= h[i + 1] else tb)
                continue
            found = scan(ta, tb, depth + 1)
            if found is not None:
                return found
        return None

    window = 4.0
    a = 0.0
    while a < T_max:
        b = min(a + window, T_max)
        # do not straddle kinks needlessly: Z1 is C^1 everywhere, the bound holds anyway
        found = scan(a, b)
        if found is not None:
            kind, t = found
            z, v = ev(np.array([t]))
            status = "jumped" if kind == "cross" else "grazing"
            msg = (f"lift-off at T = {t:.12g} with Z1' = {v[0]:.6g}; no earlier crossing "
                   f"(bound |Z1''| <= M on every scanned interval)")
            if kind == "graze":
                msg = (f"the maximum of Z1 at T = {t:.12g} touches 1 + mu/beta within "
                       f"{GRAZE_TOL:g}: counted as a (grazing) lift-off")
            return result(status, float(t), float(v[0]), msg, float(t))
        # certificate that Z1 stays below the target after b
        if math.isfinite(Fc):
            zb, vb = ev(np.array([b]))
            zc = zinf * (1.0 - Fc)
            rho = math.hypot(zb[0] - zc, vb[0])
            tail = protocol.tail_integral(b)
            upper = zc + rho + A * tail
            if monotone_release:
                # the forced part after b, by parts against the step response: at most
                # S_max |Z_inf| |F(b) - F_c| (docs/protocols.md section 3), not the integral
                # of |F - F_c| (a factor ~ tau / S_max sharper for a slow release)
                fb = float(np.asarray(protocol.value(np.array([b])), dtype=float).ravel()[0])
                upper = min(upper, zc + rho + s_max * A * abs(fb - Fc))
            if upper < target:
                return result(
                    "never", msg=(
                        f"never jumps: for T >= {b:.6g}, Z1 <= {upper:.12g} < 1 + mu/beta = "
                        f"{target:.12g} (energy bound), and no crossing before"),
                    T_cert=float(b), margin=float(target - upper))
        a = b
        if a >= 100.0:
            # late windows grow geometrically (the bounds clear any width; a slow release
            # with tau ~ 1e6 is then scanned in ~ log T windows, not T/4)
            window = max(window, 0.125 * a)
    return result(
        "undecided",
        msg=f"no lift-off found up to T_max = {T_max:g} and no certificate that none follows",
        T_cert=float(T_max),
    )
