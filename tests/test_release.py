"""Release protocols (SI eq:relaxation) and the exact oscillator kernel (beyond the paper)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lamsa.core import release as R
from lamsa.core.oscillator import _dd2, protocol_response

# Closed forms evaluated in floating point: agreement to rounding.
RTOL_CLOSED = 1e-13


@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
@pytest.mark.parametrize("tau", [0.01, 0.5, 3.0])
def test_eq_relaxation_values(name, tau):
    p = R.get_protocol(name, tau)
    T = np.linspace(0, 3 * tau, 301)
    expected = {
        "exponential": np.exp(-T / tau),
        "linear": np.where(T < tau, 1 - T / tau, 0.0),
        "cosine": np.where(T < tau, np.cos(np.pi * T / (2 * tau)), 0.0),
    }[name]
    np.testing.assert_allclose(p.value(T), expected, rtol=RTOL_CLOSED, atol=1e-16)
    assert p.value(0.0) == 1.0
    assert np.all(p.value(-1.0) == 1.0)  # latched before release
    assert p.t_end == (math.inf if name == "exponential" else tau)


@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
def test_eq_relaxation_derivative_matches_finite_difference(name):
    tau = 0.7
    p = R.get_protocol(name, tau)
    T = np.linspace(0.013, 2.0, 97)
    T = T[np.abs(T - tau) > 1e-3]  # away from the kink at tau
    h = 1e-6
    fd = (p.value(T + h) - p.value(T - h)) / (2 * h)
    # central difference: error h^2 f'''/6 ~ 1e-12 / tau^3, plus rounding 1e-16/h = 1e-10
    np.testing.assert_allclose(p.derivative(T), fd, atol=1e-8)


def test_tau_zero_is_step():
    for name in ("exponential", "linear", "cosine"):
        p = R.get_protocol(name, 0.0)
        assert p.kind == "step" and p.t_end == 0.0
    s = R.step()
    assert s.value(0.0) == 1.0 and s.value(1e-300) == 0.0


@pytest.mark.parametrize(
    "bad", [dict(T=[0, 2, 1], F=[1, 0.5, 0]), dict(T=[0, 1, 1], F=[1, 0.5, 0]),
            dict(T=[0.1, 1], F=[1, 0]), dict(T=[0, 1], F=[0.9, 0]),
            dict(T=[0, np.nan], F=[1, 0]), dict(T=[0, 1], F=[1, np.inf]), dict(T=[0], F=[1])],
)
def test_tabulated_validation(bad):
    with pytest.raises(ValueError, match="release table|at least|same length"):
        R.tabulated(bad["T"], bad["F"])


def test_tabulated_is_piecewise_linear_and_holds_last_value():
    p = R.tabulated([0, 1, 2], [1, 0.2, 0.1])
    assert p.value(0.5) == pytest.approx(0.6, rel=RTOL_CLOSED)
    assert p.value(5.0) == pytest.approx(0.1, rel=RTOL_CLOSED)
    assert p.t_end == math.inf and p.final_value == 0.1
    q = R.tabulated([0, 1, 2, 3], [1, 0.0, 0.0, 0.0])
    assert q.t_end == 1.0 and q.kinks == (0.0, 1.0)


def test_callable_validation():
    with pytest.raises(ValueError, match="F\\(0\\) must be 1"):
        R.from_callable(lambda t: 0.5 + 0 * t)
    with pytest.raises(ValueError, match="finite"):
        R.from_callable(lambda t: np.where(t > 1, np.nan, 1.0))
    with pytest.raises(ValueError, match="callable"):
        R.from_callable(3.0)
    p = R.from_callable(lambda t: 1.0 / (1.0 + t * t))
    assert p.value(1.0) == pytest.approx(0.5, rel=RTOL_CLOSED)
    scalar_only = R.from_callable(lambda t: math.exp(-t))  # not vectorised: wrapped
    assert scalar_only.value(np.array([0.0, 1.0]))[1] == pytest.approx(math.exp(-1))


def test_get_protocol_rejects_unknown_and_negative_tau():
    with pytest.raises(ValueError, match="protocol must be one of"):
        R.get_protocol("quadratic", 1.0)
    with pytest.raises(ValueError, match="tau must be >= 0"):
        R.exponential(-1.0)


def test_tail_integral_matches_quadrature():
    for p in (R.exponential(0.7), R.linear(0.7), R.cosine(0.7), R.tabulated([0, 1, 2], [1, .3, .2])):
        for T0 in (0.0, 0.3, 1.5):
            s = np.linspace(T0, T0 + 60, 600001)
            q = np.trapezoid(np.abs(p.value(s) - p.final_value), s)
            # trapezoid on a 1e-4 grid: error ~1e-9; the table bound is exact on its nodes
            assert p.tail_integral(T0) == pytest.approx(q, abs=1e-7)


# ---------------------------------------------------------------- oscillator kernel
def _ivp(p, k, c, T):
    def rhs(t, y):
        return [y[1], k * p.value(t) - c * y[1] - k * y[0]]

    sol = solve_ivp(rhs, (0, T[-1]), [1.0, 0.0], t_eval=T, method="DOP853", rtol=1e-12,
                    atol=1e-13, max_step=min(0.05, 0.3 / math.sqrt(k)))
    return sol.y


PROTOCOLS = [R.exponential(0.7), R.linear(0.7), R.cosine(0.7), R.step(),
             R.tabulated([0, 0.3, 1.0], [1, 0.5, 0.2])]
# (k, c): underdamped, undamped, a shell mode, overdamped, critical, exp resonance
REGIMES = [(1.0, 0.1), (1.0, 0.0), (np.pi**4, 0.1), (1.0, 3.0), (1.0, 2.0),
           (1.0, 1 / 0.7 + 0.7)]


@pytest.mark.parametrize("p", PROTOCOLS, ids=lambda p: p.kind)
@pytest.mark.parametrize("k,c", REGIMES)
def test_protocol_response_matches_solve_ivp(p, k, c):
    T = np.linspace(0, 5, 41)
    g, v = protocol_response(p, k, c, T)
    ref = _ivp(p, k, c, T)
    # solve_ivp at rtol 1e-12 stepping over the kinks (no restart): ~1e-11 observed
    np.testing.assert_allclose(g, ref[0], atol=1e-9)
    np.testing.assert_allclose(v, ref[1], atol=1e-9 * max(1, math.sqrt(k)))


def test_undamped_cosine_resonance_is_regular():
    # k = (pi/(2 tau))^2, c = 0: the paper's cosine formula divides by zero here
    tau = np.pi / 2
    T = np.linspace(0, 4, 21)
    g, v = protocol_response(R.cosine(tau), 1.0, 0.0, T)
    inside = T <= tau
    # exact resonant solution of g'' + g = cos T, g(0)=1, g'(0)=0: cos T + T sin T / 2
    np.testing.assert_allclose(g[inside], np.cos(T[inside]) + T[inside] * np.sin(T[inside]) / 2,
                               rtol=RTOL_CLOSED, atol=1e-15)


def test_dd2_series_and_recursion_agree_at_the_switch():
    x0, x1 = -0.1 + 2j, -0.1 - 2j
    t = 1.0
    for sep in (0.49, 0.51):  # either side of _SERIES_RADIUS = 0.5
        x2 = x0 + sep
        a = _dd2(x0, x1, x2, t)
        direct = ((np.exp(x0 * t) - np.exp(x2 * t)) / (x0 - x2)
                  - (np.exp(x1 * t) - np.exp(x2 * t)) / (x1 - x2)) / (x0 - x1)
        assert abs(a - direct) < 1e-14  # well-separated pair: direct formula is accurate
    # three coincident nodes: f[x, x, x] = t^2 e^{x t} / 2
    assert _dd2(-0.3, -0.3, -0.3, 2.0) == pytest.approx(4 * np.exp(-0.6) / 2, rel=RTOL_CLOSED)


def test_callable_is_second_order_accurate():
    p = R.from_callable(lambda t: np.exp(-t * t))
    T = np.linspace(0, 5, 11)
    g, _ = protocol_response(p, 1.0, 0.1, T)
    ref = _ivp(p, 1.0, 0.1, T)
    # piecewise-linear interpolant on 4001 points over [0, 5]: error ~ h^2 |f''|/8 ~ 5e-7
    np.testing.assert_allclose(g, ref[0], atol=1e-6)
