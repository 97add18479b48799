"""Does the linear shell jump, when, and how efficiently (SI "Jumping behavior", "Efficiency").

Implements the jump criterion of SI eq:R (first T > 0 with R(T) = 0), the take-off
kinetic energy K_trans = V^2/2 with V = d/dT int_0^1 Z dX, and the efficiency
100 K_trans / E0 (SI eq:stored_energy).  Beyond the paper: the series is converged
to a stated tolerance with a rigorous tail bound, the first root is certified
(:mod:`lamsa.core.liftoff`), and "no jump" is certified without a time window:

* H > 0 (or an over-damped mode): R(T) -> 1/(2 beta); a rigorous bound on what is
  left of the release and of the oscillation gives a time T* after which R > 0.
* small H, all modes under-damped: R = 1/(2b) - F0 [f K' + e^{-HT/2} Q(T)] where Q is
  within d1 T + d0 of the exactly periodic Q0 (frequencies (n pi)^2, period 2/pi);
  a certified lower bound of Q0 over one period closes the argument (for H = 0 the
  drift vanishes and R is periodic once the release transient has decayed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import limits
from .._validate import check_int
from ..liftoff import first_zero
from .modal import ModalSeries, ShellParameters, modes_for_tolerance, paper_mode_count

__all__ = ["JumpResult", "jump", "jump_parameters", "resolve_modes", "DEFAULT_RTOL",
           "physical_warnings", "beta_zero_energy"]

#: default tolerance on R, relative to the latched reaction R0 = 1/(2 beta) - F0/2
DEFAULT_RTOL = 1e-6
#: modes used for tau = 0, where the series of R converges only conditionally
TAU0_MODES = (201, 401, 801)
#: order p of the smooth filter exp(-(n/N)^p) applied to the tau = 0 series
TAU0_FILTER = 8

#: largest sampling step relative to the time reached (see _search_window)
H_REL = 1.0 / 200.0

STATUS_OK = 0
STATUS_UNCERTIFIED = 1
STATUS_UNDETERMINED = 2


@dataclass(frozen=True)
class JumpResult:
    """One solve of the linear shell's release (frozen; ``status``/``message`` say how it went).

    Attributes
    ----------
    jumped : bool
        The end reaction reached zero.
    t_jump : float
        Lift-off time T_jump (nan if no jump) [-].
    takeoff_velocity : float
        V(T_jump), vertical centre-of-mass velocity at lift-off (nan if no jump) [-].
    kinetic_energy : float
        K_trans = V^2/2 (0 if no jump) [-].
    efficiency_percent : float
        100 K_trans / E0 (0 if no jump) [%].
    margin : float
        For a jump, the smallest local minimum of R before lift-off that the search's
        sampling resolves (ripples of the high modes finer than its step are not minima
        it sees; nan if R falls monotonically to zero); for no jump, the smallest R found (a proven lower bound
        is ``margin_lower_bound``).
    n_modes : int
        Highest mode index n used (n = 1..n_modes; even modes vanish by symmetry).
    mode_policy : str
        'converged', 'paper' or 'fixed'.
    truncation_bound : float
        Rigorous bound on |R - R_N| for all T (inf for tau = 0).
    t_jump_error : float
        Error bound (tau > 0) or estimate (tau = 0) of T_jump.
    certified : bool
        The answer (root, no earlier root / no root at all) is proven for the full series.
    """

    beta: float
    tau: float
    H: float
    sign: int
    latch_force: float
    stored_energy: float
    jumped: bool
    t_jump: float
    takeoff_velocity: float
    kinetic_energy: float
    efficiency_percent: float
    margin: float
    margin_lower_bound: float
    n_modes: int
    mode_policy: str
    truncation_bound: float
    t_jump_error: float
    certified: bool
    status: int
    message: str
    n_evaluations: int = 0

    @property
    def success(self) -> bool:
        return self.status == STATUS_OK

    @property
    def t_jump_over_T1(self) -> float:
        """T_jump / T1 with T1 = 2 pi/omega_1 the fundamental period (SI "Phase diagram")."""
        w1 = math.sqrt(max(math.pi**4 - 0.25 * self.H**2, 0.0))
        return self.t_jump * w1 / (2 * math.pi) if w1 > 0 else math.nan

    def as_dict(self) -> dict:
        from dataclasses import asdict

        return asdict(self)


def resolve_modes(params: ShellParameters, modes, rtol: float = DEFAULT_RTOL) -> tuple[int, str]:
    """Mode count and policy name for ``modes`` in {'converged', 'paper', int}."""
    if isinstance(modes, str):
        if modes == "paper":
            return paper_mode_count(params.tau), "paper"
        if modes == "converged":
            if params.tau == 0:
                return TAU0_MODES[-1], "converged"
            tol = rtol * max(abs(params.R0), params.R_inf)
            return modes_for_tolerance(params, tol), "converged"
        raise ValueError(f"modes must be 'converged', 'paper' or a positive integer, got {modes!r}")
    return check_int("modes", modes, minimum=1), "fixed"


def _sampling_step(series: ModalSeries, t0: float = 0.0) -> float:
    """Largest sampling step: resolves the release (tau) during it, the fundamental after."""
    p = series.params
    scales = [1.0 / math.pi**2]
    if p.tau > 0 and t0 < 10 * p.tau:
        scales.append(p.tau)
    return min(scales) / 40.0


def _search(series: ModalSeries, t0, t1, floor, coarse=None):
    """Certified first zero of R_N on [t0, t1], split at 10 tau so that the sampling step
    resolves the release only while it lasts (see :func:`_search_window`)."""
    t_split = 10.0 * series.params.tau
    if t0 < t_split < t1:
        first = _search_window(series, t0, t_split, floor, coarse)
        if first.found:
            return first
        return _merge(first, _search_window(series, t_split, t1, floor, coarse))
    return _search_window(series, t0, t1, floor, coarse)


def _search_window(series: ModalSeries, t0, t1, floor, coarse=None):
    """Certified first zero of R_N on [t0, t1].

    With a ``coarse`` series (n_max = M < N, tail bound eps_M) the search first clears
    time with g = R_M - eps_M <= R_N, which is cheap, and evaluates the full series only
    where g fails to stay positive (near lift-off or a grazing dip).
    """
    from dataclasses import replace

    # the largest step: the sampling step, or a fixed fraction H_REL of the time reached (late
    # stretches, where R is smooth or its oscillation small, are cleared in long strides by the
    # Lipschitz steps of first_zero: the cost grows with log T, not T)
    h = _sampling_step(series, t0)
    if coarse is None or coarse.n_max >= series.n_max:
        return first_zero(series.reaction_force, series.lipschitz, t0, t1, h0=h * 1e-3,
                          floor=floor, h_max=h, h_rel=H_REL)
    eps_c = coarse.tail_bound()

    def g(T):
        return coarse.reaction_force(T) - eps_c

    t = t0
    pieces = []
    while True:
        s1 = first_zero(g, coarse.lipschitz, t, t1, h0=h * 1e-3, floor=floor, h_max=h, h_rel=H_REL)
        # g = R_M - eps_M: report sampled values as values of R_M (within eps_M of R_N)
        s1 = replace(s1, min_sample=s1.min_sample + eps_c, min_local=s1.min_local + eps_c)
        pieces.append(s1)
        if not s1.found:
            return _combine(pieces, s1)
        tc = s1.t_root
        start = s1.t_low if not math.isnan(s1.t_low) and s1.t_low < tc else tc
        # end of the stretch where g <= 0: there the full series is needed
        te = tc
        step = max(h * 0.05, 1e-9)
        while te < t1:
            te = min(te + step, t1)
            if float(g(np.array([te]))[0]) > eps_c:
                break
            step *= 1.5
        s2 = first_zero(series.reaction_force, series.lipschitz, start, te, h0=h * 1e-3,
                        floor=floor, h_max=h, h_rel=H_REL)
        pieces.append(s2)
        if s2.found or te >= t1:
            return _combine(pieces, s2)
        t = te


def _combine(pieces, last):
    """Merge the pieces of a two-level search (coarse pieces' low stretches are re-searched
    by the following fine piece, so only fine pieces' t_low count)."""
    from dataclasses import replace

    lbs = [p.lower_bound for p in pieces[1::2]] or [pieces[0].lower_bound]
    lbs += [p.lower_bound for p in pieces[0::2] if p.lower_bound > 0]
    lows = [p.t_low for p in pieces[1::2] if not math.isnan(p.t_low)]
    if len(pieces) == 1:
        lows = [pieces[0].t_low] if not math.isnan(pieces[0].t_low) else []
    locs = [(p.min_local, p.t_min_local) for p in pieces if not math.isnan(p.min_local)]
    best = min(locs) if locs else (math.nan, math.nan)
    return replace(
        last,
        lower_bound=min(lbs),
        min_sample=min(p.min_sample for p in pieces),
        min_local=best[0],
        t_min_local=best[1],
        t_low=min(lows) if lows else math.nan,
        n_evals=sum(p.n_evals for p in pieces),
    )


def _coarse_series(series: ModalSeries):
    p = series.params
    tol = 0.05 * min(p.R_inf, abs(p.R0))
    M = modes_for_tolerance(p, tol)
    return ModalSeries(p, M) if M < series.n_max // 2 else None


def _refine_min(series: ModalSeries, t: float, h: float, t_end: float = math.inf) -> float:
    """R at the local minimum near t (full series), by a bounded scalar minimisation."""
    from .._brent import fminbound  # Brent's localmin, as minimize_scalar(method="bounded")

    if math.isnan(t):
        return math.nan

    def R(x):
        return float(series.reaction_force(np.array([x]))[0])

    a, b = max(0.0, t - 2 * h), min(t + 2 * h, t_end)
    x, fun = fminbound(R, a, b, xatol=1e-12)
    # a window cut at the lift-off time t_end: a minimiser at its right end is R falling to
    # the root, not a local minimum (R(t_end) ~ 0 would be reported as the margin); halve
    # the window's right part towards the sampled minimum t until the minimiser is interior
    # (fminbound locates x to about xatol + sqrt(eps)|x| = 1.5e-8 |x|: 'at the end' is
    # within 1e-7 |b|)
    while b == t_end and x >= b - 1e-7 * max(1.0, b) and b - t > 1e-6 * max(1.0, t):
        b = t + 0.5 * (b - t)
        x, fun = fminbound(R, a, b, xatol=1e-12)
    return float(min(fun, R(t)))


def _velocity(series: ModalSeries, t: float) -> float:
    return float(series.com_velocity(np.array([t]))[0])


def _q0_lower_bound(series: ModalSeries) -> float:
    """Proven lower bound of -F0 Q0(T) over one period 2/pi (cached on the series).

    Samples one period and subtracts the Lipschitz slack L h/2; the sampling is refined
    until the slack is below a quarter of the gap between the sampled minimum and
    -1/(2 beta) (the level that matters for lift-off), or 4e6 samples.
    """
    cached = getattr(series, "_q0_lb", None)
    if cached is not None:
        return cached
    F0 = series.params.F0
    R_inf = series.params.R_inf
    P = 2.0 / math.pi
    LQ = abs(F0) * series.Q0_lipschitz()
    n = 2000
    while True:
        # samples at T = linspace(0, P, n + 1), by one FFT (ModalSeries.Q0_period_samples)
        vmin = float(np.min(-F0 * series.Q0_period_samples(n)))
        slack = 0.5 * LQ * (P / n)
        gap = vmin + R_inf
        if gap <= 0 or slack <= 0.25 * gap or n >= 4_000_000:
            break
        n = int(min(4_000_000, n * max(2.0, 1.5 * slack / (0.25 * gap))))
    series._q0_lb = vmin - slack
    return series._q0_lb


def _certify_no_jump(series, eps, t_searched) -> tuple[bool, float]:
    """Quasi-periodic certificate that R > 0 for all T >= t_searched (see module docstring)."""
    p = series.params
    Kp, d1, d0 = series.periodic_split()
    m0 = _q0_lower_bound(series)
    f1 = math.exp(-t_searched / p.tau)
    if p.H > 0:
        drift = d1 * _sup_t_exp(-0.5 * p.H, t_searched) + d0 * math.exp(-0.5 * p.H * t_searched)
        osc = min(0.0, m0 * math.exp(-0.5 * p.H * t_searched))
    else:
        drift = 0.0
        osc = min(0.0, m0)
    bound = p.R_inf - abs(p.F0 * Kp) * f1 + osc - abs(p.F0) * drift - eps
    return bound > 0, bound


def _sup_t_exp(m: float, Ta: float) -> float:
    Tpk = 1.0 / (-m)
    Ts = max(Ta, Tpk)
    return Ts * math.exp(m * Ts)


def jump(
    beta: float,
    tau: float,
    H: float,
    sign: int = -1,
    modes="converged",
    *,
    rtol: float = DEFAULT_RTOL,
) -> JumpResult:
    """Lift-off time, take-off velocity and efficiency of the released linear shell.

    Implements SI eq:R (first zero), SI "Efficiency of jumping" (K_trans, E0) with the
    exponential release SI eq:latch.

    Parameters
    ----------
    beta, tau, H : float
        beta > 0, tau >= 0 (0 = instantaneous release), H >= 0 [-] (SI eq:groups), each
        within its range of :mod:`lamsa.core.limits` (docs/limits.md); every damping
        regime (under-, critically, over-damped modes, mixed) is covered.
    sign : {-1, 1}
        Curvature sign kappa0/|kappa0| (-1: the paper's arch).
    modes : 'converged' | 'paper' | int
        'converged' (default) takes enough modes for a rigorous tail bound
        <= rtol * max(R0, 1/(2 beta)) on R; 'paper' the paper's
        ceil(sqrt(2/(pi tau))); an integer that many (n = 1..modes).
    rtol : float
        Relative tolerance on R for 'converged'.

    Returns
    -------
    JumpResult
    """
    beta, tau, H = limits.check_shell_groups(beta, tau, H)
    return jump_parameters(ShellParameters(beta, tau, H, sign), modes, rtol=rtol)


def jump_parameters(params: ShellParameters, modes="converged", *,
                    rtol: float = DEFAULT_RTOL) -> JumpResult:
    """:func:`jump` for a validated parameter object.

    The release dynamics only use ``params.F0``, ``params.E0``, ``params.R0`` and
    ``params.R_inf`` besides (tau, H), so a subclass of :class:`ShellParameters` with
    other statics (a curvature profile, :mod:`lamsa.core.shell.profiled`) reuses the
    certified series unchanged.
    """
    limits.check_shell_groups(params.beta, params.tau, params.H)
    rtol = limits.check_range("rtol", rtol, limits.RTOL_MIN, limits.RTOL_MAX)
    n_modes, policy = resolve_modes(params, modes, rtol)
    if params.tau == 0:
        return _jump_tau0(params, modes, policy, n_modes)
    series = ModalSeries(params, n_modes)
    eps = series.tail_bound()
    res = _jump_series(series, eps, policy)
    if policy == "converged" and res.jumped and not res.certified:
        # an earlier dip came within the truncation bound: tighten once
        n2 = modes_for_tolerance(params, eps * 1e-2)
        if n2 > n_modes:
            series = ModalSeries(params, n2)
            res = _jump_series(series, series.tail_bound(), policy)
    elif policy == "converged" and not res.jumped and not res.certified and eps >= 0.1 * params.R_inf:
        # no lift-off, but the truncation band (relative to R0) is not small against the
        # level 1/(2 beta) that R tends to (large beta): tighten once, relative to that level
        n2 = modes_for_tolerance(params, min(eps * 1e-2, 0.05 * params.R_inf))
        if n2 > n_modes:
            series = ModalSeries(params, n2)
            res = _jump_series(series, series.tail_bound(), policy)
    return res


def _jump_series(series: ModalSeries, eps: float, policy: str) -> JumpResult:
    p = series.params
    P = 2.0 / math.pi
    # time after which the transient bound alone proves R > 0 (H > 0); where it cannot
    # (the tail bound of a short series exceeds 1/(2 beta)), the time after which the
    # truncated series R_N > 0 is proven ends the search of R_N (beyond the paper)
    t_star = t_star_n = math.inf
    if p.H > 0 or series._over:
        t_star = _time_bound(series)
        if not math.isfinite(t_star):
            t_star_n = _time_bound(series, truncated=True)
    t_end = min(t_star, t_star_n)
    periodic_ok = not series._over
    # direct window: the release transient plus a few periods
    t_release = p.tau * max(0.0, math.log(max(abs(p.F0), 1e-300) / (0.01 * p.R_inf))) + 2 * P
    t1 = min(t_end, t_release)
    n_evals = 0
    coarse = _coarse_series(series)
    search = _search(series, 0.0, t1, eps, coarse)
    n_evals += search.n_evals
    cert_msg = ""
    t_cap = max(100.0, 50.0 * p.tau, min(2000.0, 20.0 / p.H) if p.H > 0 else 0.0)
    if series._over and math.isfinite(t_end):
        # over-damped modes creep back over T ~ H/pi^4: the certificate's own time (< 1e7)
        # is reached (cheaply: the samples stride once the oscillating modes have decayed)
        t_cap = max(t_cap, t_end)
    while not search.found:
        if t1 >= t_star:
            certified = math.isnan(search.t_low) and search.lower_bound > eps
            break
        if t1 >= t_star_n:
            certified = False
            cert_msg = (
                "the truncated series (%d modes) has no lift-off (R_N > 0 proven for all T), "
                "but its truncation bound %.2g is not below 1/(2 beta) = %.2g: the full "
                "series is not certified" % (series.n_max, eps, p.R_inf)
            )
            break
        if periodic_ok:
            ok, bound = _certify_no_jump(series, eps, t1)
            if ok:
                certified = math.isnan(search.t_low) and search.lower_bound > eps
                break
            Kp = series.periodic_split()[0]
            transient_gone = abs(p.F0 * Kp) * math.exp(-t1 / p.tau) < 1e-3 * abs(bound)
        else:
            bound, transient_gone = -math.inf, False
        t_next = min(t_end, 2 * t1 + P)
        if (p.H == 0 and transient_gone) or t_next > t_cap:
            # for H = 0 a longer window cannot help once the release transient has decayed
            certified = False
            cert_msg = (
                "could not prove that R stays positive after T = %.4g (R comes within %.2g of 0)"
                % (t1, max(-bound, 0.0))
            ) if math.isfinite(bound) else (
                "could not prove that R stays positive after T = %.4g" % t1)
            break
        more = _search(series, t1, t_next, eps, coarse)
        n_evals += more.n_evals
        search = _merge(search, more)
        t1 = t_next
    if search.found:
        t_jump = search.t_root
        V = _velocity(series, t_jump)
        dR = abs(float(series.reaction_force_derivative(np.array([t_jump]))[0]))
        err_up = eps / dR if dR > 0 else math.inf
        err_low = t_jump - search.t_low if not math.isnan(search.t_low) else 0.0
        t_err = max(err_up, err_low, 1e-15 * t_jump)
        certified = not search.graze and t_err <= 1e-4 * max(t_jump, 1e-3)
        K = 0.5 * V * V
        msg = "lift-off certified" if certified else (
            "lift-off found; an earlier dip of R came within the truncation bound "
            "or touched zero (grazing)" if not search.graze else "grazing contact: R touches 0"
        )
        return JumpResult(
            p.beta, p.tau, p.H, p.sign, p.F0, p.E0, True, t_jump, V, K, 100.0 * K / p.E0,
            _refine_min(series, search.t_min_local, _sampling_step(series), t_jump), search.lower_bound,
            _modes_used(series), policy, eps, t_err, certified,
            STATUS_OK if certified else STATUS_UNCERTIFIED, msg, n_evals,
        )
    margin = min(search.min_sample, _refine_min(series, search.t_min_local, _sampling_step(series)))
    status = STATUS_OK if certified else STATUS_UNDETERMINED
    msg = "no jump: R > 0 for all T (certified)" if certified else ("no jump found; " + cert_msg)
    return JumpResult(
        p.beta, p.tau, p.H, p.sign, p.F0, p.E0, False, math.nan, math.nan, 0.0, 0.0, margin,
        search.lower_bound, _modes_used(series), policy, eps, math.nan, certified, status, msg,
        n_evals,
    )


def _modes_used(series: ModalSeries) -> int:
    """Highest mode index of the series: n_max, or more where over-damped modes (always all
    included) reach beyond it."""
    return max(series.n_max, int(series.n[-1]))


def _merge(first, second):
    """Merge two consecutive (already combined) searches."""
    from dataclasses import replace

    locs = [(p.min_local, p.t_min_local) for p in (first, second) if not math.isnan(p.min_local)]
    best = min(locs) if locs else (math.nan, math.nan)
    lows = [p.t_low for p in (first, second) if not math.isnan(p.t_low)]
    return replace(
        second,
        lower_bound=min(first.lower_bound, second.lower_bound),
        min_sample=min(first.min_sample, second.min_sample),
        min_local=best[0],
        t_min_local=best[1],
        t_low=min(lows) if lows else math.nan,
        n_evals=first.n_evals + second.n_evals,
    )


def _time_bound(series: ModalSeries, truncated: bool = False) -> float:
    """Smallest (to 1%) T* with transient_bound(T*) < R_inf: R > 0 for all T >= T*
    (R_N > 0 with ``truncated``); inf if T* > 1e7."""
    target = series.params.R_inf

    def bound(t):
        return series.transient_bound(t, truncated)

    lo, hi = 0.0, 1.0
    while bound(hi) >= target:
        lo, hi = hi, 2 * hi
        if hi > 1e7:
            return math.inf
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if bound(mid) >= target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 0.01 * hi:
            break
    return hi


def _jump_tau0(params: ShellParameters, modes, policy: str, n_modes: int) -> JumpResult:
    """tau = 0: the series of R converges only conditionally; converge T_jump empirically."""
    if policy == "converged":
        results = [_jump_series_fixed(params, n) for n in TAU0_MODES]
        best, prev = results[-1], results[-2]
        if best.jumped and prev.jumped:
            est = abs(best.t_jump - prev.t_jump)
        else:
            est = 0.0 if best.jumped == prev.jumped else math.inf
        msg = (
            "tau = 0: the modal series of R converges only conditionally; smoothly filtered "
            f"series, T_jump changed by {est:.2e} from n = {prev.n_modes} to {best.n_modes} "
            "modes (narrow early dips of R deepen as modes are added: not certified; "
            "see docs/model.md section 6)"
        )
        from dataclasses import replace

        return replace(best, mode_policy="converged", t_jump_error=est, message=msg,
                       status=STATUS_UNCERTIFIED, certified=False)
    res = _jump_series_fixed(params, n_modes)
    from dataclasses import replace

    return replace(res, mode_policy=policy)


def _jump_series_fixed(params: ShellParameters, n_modes: int) -> JumpResult:
    series = ModalSeries(params, n_modes, filter_order=TAU0_FILTER)
    from dataclasses import replace

    res = _jump_series_tau0(series)
    return replace(res, certified=False, status=STATUS_UNCERTIFIED)


def _jump_series_tau0(series: ModalSeries) -> JumpResult:
    p = series.params
    P = 2.0 / math.pi
    t1 = P if p.H == 0 else max(P, _time_bound_truncated(series))
    search = _search(series, 0.0, t1, 0.0)
    if search.found:
        t = search.t_root
        V = _velocity(series, t)
        K = 0.5 * V * V
        return JumpResult(
            p.beta, 0.0, p.H, p.sign, p.F0, p.E0, True, t, V, K, 100 * K / p.E0, search.min_local,
            search.lower_bound, series.n_max, "fixed", math.inf, math.nan, False, 1,
            "tau = 0: lift-off of the truncated series", search.n_evals,
        )
    return JumpResult(
        p.beta, 0.0, p.H, p.sign, p.F0, p.E0, False, math.nan, math.nan, 0.0, 0.0,
        search.min_sample, search.lower_bound, series.n_max, "fixed", math.inf, math.nan, False, 1,
        "tau = 0: no lift-off of the truncated series", search.n_evals,
    )


def _time_bound_truncated(series: ModalSeries) -> float:
    """For tau = 0, H > 0: T* after which the truncated oscillation cannot reach R = 0."""
    p = series.params
    amp = float(np.sum(np.abs(series._c) * (1 + 0.5 * p.H / np.maximum(series._w, 1e-300))))
    ratio = abs(p.F0) * amp / p.R_inf
    return 2.0 / p.H * math.log(max(ratio, 1.0)) + 1e-9 if p.H > 0 else math.inf


def beta_zero_energy(sign: int = -1) -> float:
    """The beta below which the stored energy E0 of SI eq:stored_energy is negative.

    Beyond the paper (derived here): 30720 beta^2 E0 = 11520 beta^2 - 160 sign beta - 3
    (SI eq:stored_energy, with sign = kappa0/|kappa0|), whose positive root is
    beta_E = (160 sign + sqrt(160^2 + 12 * 11520)) / 23040: 0.010624 for the arch
    (sign = -1), 0.024512 for sign = +1 (tests/test_jump.py checks E0(beta_E) = 0).
    """
    sign = -1 if sign < 0 else 1
    return (160.0 * sign + math.sqrt(160.0**2 + 12.0 * 11520.0)) / 23040.0


def physical_warnings(res) -> list:
    """Where a linear-shell answer is outside what the linear theory means physically.

    Beyond the paper (docs/limits.md "Heavy shells"): the series answers every beta, but

    * E0 <= 0 (beta <= :func:`beta_zero_energy`): the latched shell stores no energy over
      the flat state, so the efficiency 100 K_trans/E0 is not a meaningful ratio (it comes
      out negative or huge);
    * a lift-off with V < 0: R reaches 0 while the centre of mass moves down, i.e. the
      linear shell's centre passes below the floor (Z < 0), which a real shell cannot do.

    Returns a list of one-line messages (empty for an ordinary answer).
    """
    out = []
    E0 = float(res.stored_energy)
    if E0 <= 0:
        out.append(
            "stored energy E0 = %.4g <= 0 (beta = %.4g is at or below beta_E = %.4g, where "
            "SI eq:stored_energy vanishes): the efficiency 100 K/E0 is not a meaningful "
            "ratio here" % (E0, res.beta, beta_zero_energy(res.sign)))
    if res.jumped and math.isfinite(res.takeoff_velocity) and res.takeoff_velocity < 0:
        out.append(
            "R reaches 0 while the centre of mass moves down (V = %.4g < 0): the linear "
            "theory's shell passes below the floor (Z < 0) there, which a real shell cannot "
            "do; this is not a jump of a real heavy shell" % res.takeoff_velocity)
    return out
