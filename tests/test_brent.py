"""lamsa.core._brent (Brent's zero and localmin) against scipy.optimize and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq as sp_brentq
from scipy.optimize import minimize_scalar

from lamsa.core._brent import brentq, fminbound

EPS = np.finfo(float).eps

ROOT_CASES = [  # (f, a, b, exact root)
    (lambda x: x - 0.3, 0.0, 1.0, 0.3),
    (lambda x: x**3 - 2.0, 0.0, 2.0, 2.0 ** (1 / 3)),
    (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),
    (lambda x: math.exp(x) - 10.0, -5.0, 10.0, math.log(10.0)),
    (lambda x: (x - 1e-3) ** 3, -1.0, 1.0, 1e-3),  # triple root: slow, bisection-safeguarded
    (lambda x: math.atan(1e6 * (x - 0.5)), 0.0, 3.0, 0.5),  # nearly a step
]


@pytest.mark.parametrize("f, a, b, x0", ROOT_CASES)
def test_brentq_closed_form_roots(f, a, b, x0):
    xtol = 1e-14
    x = brentq(f, a, b, xtol=xtol, rtol=4 * EPS, maxiter=1000)  # the triple root: ~140
    # the bracket is shrunk to xtol + rtol |x|; a triple root is flat, so |x - x0| is
    # bounded by that width (the sign change lies within it), never more
    assert abs(x - x0) <= 2 * (xtol + 4 * EPS * abs(x0))


@pytest.mark.parametrize("f, a, b, x0", ROOT_CASES)
def test_brentq_agrees_with_scipy(f, a, b, x0):
    ours = brentq(f, a, b, xtol=1e-13, rtol=4 * EPS, maxiter=1000)
    ref = sp_brentq(f, a, b, xtol=1e-13, rtol=4 * EPS, maxiter=1000)
    # both stop within xtol + rtol |x| of the same sign change: twice that apart at most
    assert abs(ours - ref) <= 2 * (1e-13 + 4 * EPS * abs(ref))


def test_brentq_random_polynomials():
    rng = np.random.default_rng(20)
    for _ in range(200):
        roots = np.sort(rng.uniform(-3, 3, 3))
        p = np.poly(roots)
        f = lambda x, p=p: float(np.polyval(p, x))  # noqa: E731
        a, b = roots[0] - 0.5 * rng.uniform(0.01, 1), 0.5 * (roots[0] + roots[1])
        if f(a) * f(b) >= 0:
            continue
        x = brentq(f, a, b, xtol=1e-12)
        # the bracket holds only the first root; stopping width xtol + rtol |x|
        assert abs(x - roots[0]) <= 2e-12 + 1e-14
        assert abs(x - sp_brentq(f, a, b, xtol=1e-12)) <= 4e-12  # both within 2e-12 of it


def test_brentq_refuses_a_non_bracket():
    with pytest.raises(ValueError, match="different signs"):
        brentq(lambda x: x * x + 1, -1.0, 1.0)
    assert brentq(lambda x: x, 0.0, 1.0) == 0.0  # an end that is a root is returned as is


MIN_CASES = [  # (f, a, b, exact minimiser)
    (lambda x: (x - 0.3) ** 2 + 1.0, 0.0, 1.0, 0.3),
    (lambda x: math.cos(x), 2.0, 4.0, math.pi),
    (lambda x: x**4 - 3 * x + 1, -2.0, 2.0, (3 / 4) ** (1 / 3)),
    (lambda x: math.exp(x), 0.0, 1.0, 0.0),  # minimum at the end of the interval
]


@pytest.mark.parametrize("f, a, b, x0", MIN_CASES)
def test_fminbound_against_closed_form_and_scipy(f, a, b, x0):
    x, fx = fminbound(f, a, b, xatol=1e-10)
    ref = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-10})
    # x is located to ~xatol + sqrt(eps)|x| (1e-7 covers sqrt(eps) pi); at an interior
    # minimum f is flat: f(x) - f(x0) ~ f'' dx^2/2, far below 1e-12; at an end (exp on
    # [0, 1]) f rises with slope |f'| <= 1 over the gap x - x0 <= xatol
    assert abs(x - x0) <= 1e-7
    assert f(x0) - 1e-15 <= fx <= f(x0) + 1e-12 * max(1.0, abs(f(x0))) + 1e-10
    assert abs(fx - ref.fun) <= 1e-12 * max(1.0, abs(ref.fun))
    assert fx == f(x)


def test_fminbound_random_quartics_match_scipy():
    rng = np.random.default_rng(2020)
    for _ in range(200):
        c = rng.normal(size=5)
        c[0] = abs(c[0]) + 0.1
        f = lambda x, c=c: float(np.polyval(c, x))  # noqa: E731
        a, b = sorted(rng.uniform(-2, 2, 2))
        x, fx = fminbound(f, a, b, xatol=1e-12)
        ref = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": 1e-12})
        # a local method: both follow the same golden/parabolic rule and end at the same
        # local minimum (or end of [a, b]), each located to xatol/3 + sqrt(eps)|x|
        assert abs(x - ref.x) <= 2 * (1e-12 + math.sqrt(EPS) * max(abs(x), 1.0))
        assert fx == f(x)
