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
