"""1D mass-spring LaMSA model (SI "Simplified 1D mass-spring system", eq:massspring_Z1)."""

import math

import numpy as np
import pytest
import sympy as sp

from lamsa.core import release as R
from lamsa.core.massspring import (
    GRAZE_TOL,
    MassSpringParams,
    closed_form,
    exact_response,
    jump,
    numerical_response,
)

# Closed forms evaluated in floating point: agreement to rounding (amplified by ~10).
ATOL_CLOSED = 1e-13
# solve_ivp DOP853 at rtol 1e-12 / atol 1e-14 over T <= 40: global error ~1e-11 observed.
ATOL_NUMERICAL = 1e-9

CASES = [(2.3, 0.1, 0.1), (5.0, 0.1, 0.1), (10.0, 0.1, 0.1), (5.0, 0.0, 0.1), (3.0, 1.5, 0.2)]
TAUS = [0.05, 0.8, 3.0]


@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
@pytest.mark.parametrize("beta,gamma,mu", CASES)
def test_eq_solexp_sollin_solcos_match_numerical_solution(name, beta, gamma, mu):
    params = MassSpringParams(beta, gamma, mu)
    T = np.linspace(0, 40, 801)
    for tau in TAUS:
        p = R.get_protocol(name, tau)
        z, v = closed_form(T, params, p)
        zn, vn = numerical_response(params, p)(T)
        np.testing.assert_allclose(z, zn, atol=ATOL_NUMERICAL)
        np.testing.assert_allclose(v, vn, atol=ATOL_NUMERICAL)
        ze, ve = exact_response(T, params, p)
        np.testing.assert_allclose(z, ze, atol=ATOL_CLOSED)
        np.testing.assert_allclose(v, ve, atol=ATOL_CLOSED)


def _sympy_solution(name):
    """Solve SI eq:massspring_Z1 from scratch with sympy for beta=5, Gamma=1/10, tau=4/5."""
    T = sp.symbols("T", nonnegative=True)
    Z = sp.Function("Z")
    beta, gamma, tau = sp.Integer(5), sp.Rational(1, 10), sp.Rational(4, 5)
    F = {"exponential": sp.exp(-T / tau), "linear": 1 - T / tau,
         "cosine": sp.cos(sp.pi * T / (2 * tau))}[name]
    ode = sp.Eq(Z(T).diff(T, 2) + gamma * Z(T).diff(T) + Z(T), (1 - 1 / beta) * (1 - F))
    sol = sp.dsolve(ode, Z(T), ics={Z(0): 0, Z(T).diff(T).subs(T, 0): 0}).rhs
    return sp.lambdify(T, sol, "numpy"), sp.lambdify(T, sol.diff(T), "numpy")


@pytest.mark.slow  # sympy dsolve: ~6 s for the three protocols
@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
def test_eq_massspring_closed_forms_match_sympy_derivation(name):
    zf, vf = _sympy_solution(name)
    params, tau = MassSpringParams(5.0, 0.1, 0.1), 0.8
    T = np.linspace(0, tau if name != "exponential" else 30, 81)  # inner solution
    z, v = closed_form(T, params, R.get_protocol(name, tau))
    np.testing.assert_allclose(z, np.real(zf(T)), atol=ATOL_CLOSED)
    np.testing.assert_allclose(v, np.real(vf(T)), atol=ATOL_CLOSED)


def test_closed_form_step_is_the_tau_to_zero_limit():
    params = MassSpringParams(5.0, 0.1, 0.1)
    T = np.linspace(0, 20, 201)
    z0, _ = closed_form(T, params, R.step())
    for name in ("exponential", "linear", "cosine"):
        z, _ = closed_form(T, params, R.get_protocol(name, 1e-7))
        # the release takes 1e-7: Z1 differs by O(tau) * |Z1'| <= 1e-7
        np.testing.assert_allclose(z, z0, atol=1e-6)


def test_closed_form_domain():
    with pytest.raises(ValueError, match="gamma must be in \\[0, 2\\)"):
        closed_form([1.0], MassSpringParams(5, 2.0, 0.1), R.linear(1))
    with pytest.raises(ValueError, match="singular at the undamped resonance"):
        closed_form([1.0], MassSpringParams(5, 0.0, 0.1), R.cosine(np.pi / 2))
    with pytest.raises(ValueError, match="beta must be > 0"):
        MassSpringParams(0.0)


@pytest.mark.parametrize("beta", [2.3, 5.0, 10.0])
@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
def test_jump_agrees_across_methods(beta, name):
    params = MassSpringParams(beta, 0.1, 0.1)
    for tau in (0.1, 1.0, 2.5):
        res = [jump(params, R.get_protocol(name, tau), method=m)
               for m in ("exact", "closed_form", "numerical")]
        assert len({r.status for r in res}) == 1, [r.message for r in res]
        if res[0].jumped:
            # the crossing is polished by brentq to 1e-15 on solutions that agree to 1e-11
            for r in res[1:]:
                assert r.T_jump == pytest.approx(res[0].T_jump, abs=1e-9)
                assert r.velocity == pytest.approx(res[0].velocity, abs=1e-9)
            z, v = exact_response([res[0].T_jump], params, R.get_protocol(name, tau))
            assert z[0] == pytest.approx(params.target, abs=1e-13)  # root is a root
            assert v[0] > 0  # rising through the target
            # no earlier crossing: a fine grid stays below the target before T_jump
            Tg = np.linspace(0, res[0].T_jump, 20001)[:-1]
            assert np.all(exact_response(Tg, params, R.get_protocol(name, tau))[0]
                          < params.target)


def _step_first_max(beta, gamma):
    """First maximum of Z1 after a step release: A (1 + exp(-Gamma pi/(2 omega)))."""
    omega = math.sqrt(1 - gamma**2 / 4)
    A = 1 - 1 / beta
    return math.pi / omega, A * (1 + math.exp(-gamma * math.pi / (2 * omega)))


@pytest.mark.parametrize("method", ["exact", "closed_form"])
def test_liftoff_does_not_miss_a_grazing_crossing(method):
    beta, gamma = 5.0, 0.1
    T_max, z_max = _step_first_max(beta, gamma)
    # mu chosen so that the target sits 1e-10 below the first maximum: the window above
    # the target is only ~2e-5 wide, which a uniform grid of step 1e-3 would miss
    mu = beta * (z_max - 1e-10 - 1.0)
    r = jump(MassSpringParams(beta, gamma, mu), R.step(), method=method)
    assert r.status == "jumped"
    assert r.T_jump == pytest.approx(T_max, abs=1e-4)  # within the window around the max
    assert 0 < r.velocity < 1e-4
    coarse = np.arange(0, 10, 1e-3)
    z, _ = exact_response(coarse, MassSpringParams(beta, gamma, mu), R.step())
    assert np.all(z < 1 + mu / beta)  # ... which the coarse grid indeed misses


def test_liftoff_exact_tangency_counts_as_grazing_and_just_above_never():
    beta, gamma = 5.0, 0.1
    T_max, z_max = _step_first_max(beta, gamma)
    touch = jump(MassSpringParams(beta, gamma, beta * (z_max - 1.0)), R.step())
    assert touch.jumped and touch.status in ("jumped", "grazing")
    assert touch.T_jump == pytest.approx(T_max, abs=1e-5)  # sqrt(GRAZE_TOL) window
    above = jump(MassSpringParams(beta, gamma, beta * (z_max + 1e-9 - 1.0)), R.step())
    assert above.status == "never" and not above.jumped
    assert math.isnan(above.T_jump) and math.isnan(above.velocity)
    assert GRAZE_TOL < 1e-9  # the 1e-9 gap is decidable


def test_never_jumps_is_certified_for_heavy_or_slow_release():
    r = jump(MassSpringParams(2.0, 0.1, 0.1), R.step())  # 2 (1 - 1/beta) = 1 < target
    assert r.status == "never" and r.margin > 0
    r = jump(MassSpringParams(10.0, 0.1, 0.1), R.exponential(50.0))
    assert r.status == "never" and "energy bound" in r.message


def test_undamped_decides_within_one_period_after_release():
    r = jump(MassSpringParams(5.0, 0.0, 0.1), R.linear(2.0))
    assert r.status in ("jumped", "never")
    # undamped, fully released by tau = 2: Z1 = A + rho cos(...) afterwards
    z, v = exact_response([2.0], MassSpringParams(5.0, 0.0, 0.1), R.linear(2.0))
    peak = 0.8 + math.hypot(z[0] - 0.8, v[0])
    assert r.jumped == (peak >= 1.02)


def test_any_protocol_table_and_callable():
    params = MassSpringParams(10.0, 0.1, 0.1)
    table = R.tabulated([0, 1.0], [1, 0])  # the linear ramp as a table
    a, b = jump(params, table), jump(params, R.linear(1.0))
    assert a.T_jump == pytest.approx(b.T_jump, abs=1e-12)  # same exact propagation
    c = jump(params, R.from_callable(lambda t: np.exp(-t / 0.5), tau=0.5), method="numerical")
    d = jump(params, R.exponential(0.5))
    assert c.T_jump == pytest.approx(d.T_jump, abs=1e-8)  # solve_ivp vs exact


# ------------------------------------------------- over-damped certificate (issue 17)
def _radau_max_z1(beta, gamma, protocol, T_end):
    """max Z1 on [0, T_end] from solve_ivp (Radau: stiff at large Gamma) of SI
    eq:massspring_Z1 written out here, independently of lamsa.core.massspring."""
    from scipy.integrate import solve_ivp

    zinf = 1.0 - 1.0 / beta

    def rhs(t, y):
        return [y[1], zinf * (1.0 - float(protocol.value(t))) - gamma * y[1] - y[0]]

    stops = sorted({0.0, *[k for k in protocol.kinks if 0 < k < T_end], T_end})
    y0, zmax, zlast = [0.0, 0.0], 0.0, 0.0
    for a, b in zip(stops[:-1], stops[1:]):
        sol = solve_ivp(rhs, (a, b), y0, method="Radau", rtol=1e-10, atol=1e-13,
                        t_eval=np.linspace(a, b, 2001))
        assert sol.success
        zmax, zlast, y0 = max(zmax, float(sol.y[0].max())), float(sol.y[0, -1]), sol.y[:, -1]
    return zmax, zlast


@pytest.mark.parametrize("name,tau", [("step", 0.0), ("exponential", 0.7), ("linear", 2.0),
                                      ("cosine", 3.0)])
@pytest.mark.parametrize("beta,gamma", [(10.0, 2.0), (3.0, 5.0), (50.0, 40.0), (0.5, 3.0)])
def test_overdamped_bound_against_solve_ivp(name, tau, beta, gamma):
    from lamsa.core.massspring import overdamped_bound

    p = MassSpringParams(beta, gamma, 0.1)
    prot = R.get_protocol(name, tau)
    bound = overdamped_bound(p)
    # long enough for the slow mode (rate ~ 1/Gamma) to have decayed to ~e^-12
    T_end = tau + 12.0 * max(gamma, 1.0)
    zmax, zlast = _radau_max_z1(beta, gamma, prot, T_end)
    # Radau at rtol 1e-10: the bound holds to its error
    assert zmax <= bound + 1e-9
    # and it is sharp (Z1 -> Z_inf for beta > 1, Z1(0) = 0 otherwise); Z1(T_end) is within
    # ~e^-12 |Z_inf| (the slow mode) of Z_inf
    assert zmax == pytest.approx(bound, abs=1e-4)
    assert zlast == pytest.approx(p.asymptote, abs=1e-4)
    r = jump(p, prot)
    assert r.status == "never" and not r.jumped and r.margin == pytest.approx(p.target - bound)
    assert math.isinf(r.T_certified)


def test_overdamped_bound_is_refused_when_under_damped():
    from lamsa.core.massspring import overdamped_bound

    with pytest.raises(ValueError, match="gamma must be >= 2"):
        overdamped_bound(MassSpringParams(5.0, 1.9, 0.1))


def test_underdamped_near_critical_still_scans_and_jumps():
    # just below Gamma = 2 the scan (not the bound) decides, consistently with solve_ivp
    p = MassSpringParams(1e3, 1.99, 0.0)
    a, b = jump(p, R.step()), jump(p, R.step(), method="numerical")
    assert a.success and a.status == b.status


@pytest.mark.parametrize("beta,gamma,name,tau", [
    (1e6, 1e6, "exponential", 1.549e-05), (15.0, 2.792e5, "cosine", 15.0),
    (599.0, 599.0, "step", 0.0), (802.0, 802.0, "step", 0.0),
])
def test_heavy_damping_fuzz_findings_are_certified_never(beta, gamma, name, tau):
    # fuzz findings of issue 17 (hang, hang, "undecided" at T_max = 2000)
    for method in ("exact", "numerical", "closed_form"):
        r = jump(MassSpringParams(beta, gamma, 0.1), R.get_protocol(name, tau), method=method)
        assert r.status == "never"


@pytest.mark.parametrize("tau", [2.2250738585e-313, 1e-300, 9.9e-6, 1e3 * (1 + 1e-15)])
@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
def test_tau_outside_range_is_refused(name, tau):
    from lamsa.core import limits

    with pytest.raises(ValueError, match=r"tau = .* outside the allowed range 0 or \[1e-05, 1000\]"):
        jump(MassSpringParams(1.0, 0.1, 0.1), R.get_protocol(name, tau))
    assert limits.MS_TAU_MIN == 1e-5


@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
def test_tau_min_is_the_step_to_within_tau(name):
    # at the smallest tau the release is a step: T_jump moves by O(tau) (tau/2 for linear)
    from lamsa.core.limits import MS_TAU_MIN

    p = MassSpringParams(10.0, 0.1, 0.1)
    r0, r = jump(p, R.step()), jump(p, R.get_protocol(name, MS_TAU_MIN))
    assert r.jumped and 0 < r.T_jump - r0.T_jump < 2 * MS_TAU_MIN


# ------------------------------------ monotone releases, any Gamma (issue 17, fuzz finding)
@pytest.mark.parametrize("name,tau", [("step", 0.0), ("exponential", 0.7), ("linear", 2.0),
                                      ("cosine", 3.0)])
@pytest.mark.parametrize("beta,gamma", [(2.0, 0.0), (2.0, 0.3), (10.0, 1.5), (0.5, 0.3)])
def test_monotone_release_bound_against_solve_ivp(name, tau, beta, gamma):
    from lamsa.core.massspring import monotone_release_bound, step_response_max

    p = MassSpringParams(beta, gamma, 0.1)
    prot = R.get_protocol(name, tau)
    bound = monotone_release_bound(p)
    zmax, _ = _radau_max_z1(beta, gamma, prot, tau + 30.0)
    assert zmax <= bound + 1e-9  # Radau at rtol 1e-10: the bound holds to its error
    if name == "step" and beta > 1:
        # sharp for the step: the first overshoot Z_inf S_max at omega T = pi; the 2001
        # samples per segment (spacing 0.015) see the peak within ~1e-4 (curvature ~ Z_inf)
        assert zmax == pytest.approx(bound, abs=1e-3)
    if gamma == 0:
        assert step_response_max(0.0) == 2.0  # 1 - cos T


def test_step_response_max_matches_the_closed_form_response():
    from lamsa.core.massspring import step_response_max

    T = np.linspace(0, 60, 600001)
    for gamma in (0.0, 0.05, 0.7, 1.99, 2.0, 3.0):
        if gamma < 2:
            w = math.sqrt(1 - gamma**2 / 4)
            S = 1 - np.exp(-gamma * T / 2) * (np.cos(w * T) + gamma / (2 * w) * np.sin(w * T))
        else:
            r1 = -gamma / 2 + math.sqrt(gamma**2 / 4 - 1)
            r2 = -gamma / 2 - math.sqrt(gamma**2 / 4 - 1)
            S = (1 - (r2 * np.exp(r1 * T) - r1 * np.exp(r2 * T)) / (r2 - r1) if r1 != r2
                 else 1 - (1 + T) * np.exp(-T))
        assert S.min() >= -1e-12  # S >= 0 (the by-parts bound needs it); round-off
        # the grid (spacing 1e-4) meets the peak within ~1e-8 (S'' ~ 1 there)
        assert S.max() == pytest.approx(step_response_max(gamma), abs=1e-7)


@pytest.mark.parametrize("gamma", [0.1, 1.0, 1e-3])
def test_heavy_shell_slow_release_numerical_answers_at_once(gamma):
    # fuzz finding (issue 17): beta = 1e-6, tau = 1e3, --method numerical integrated DOP853 to
    # T ~ 7e3 (7.5-23 s, 34 s CPU at load 4); Z_inf < 0 proves Z1 <= 0 for all T at once
    r = jump(MassSpringParams(1e-6, gamma, 0.1), R.exponential(1e3), method="numerical")
    assert r.status == "never" and math.isinf(r.T_certified)  # no scan
    assert r.margin == pytest.approx(1 + 0.1 / 1e-6)


def test_slow_release_tail_certificate_is_sharper():
    # beta > 1 with an overshoot that could reach the target: the scan still runs, and its
    # "never" certificate now uses S_max |Z_inf| |F(T) - F_c| for the forced part after T
    # instead of |Z_inf| int_T^inf |F - F_c| (~ tau times larger): reached at T ~ 3.4 tau
    # (ln(S_max |Z_inf| / margin) ~ ln(1.85 * 0.9 / 0.027)), ~9 tau before
    p = MassSpringParams(10.0, 0.1, 0.1)
    a = jump(p, R.exponential(100.0), method="numerical")
    b = jump(p, R.exponential(100.0), method="exact")
    assert a.status == b.status == "never"
    assert a.T_certified < 5 * 100.0 and b.T_certified < 5 * 100.0
