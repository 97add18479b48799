"""Latched statics of the linear shell (SI eq:Z0, eq:discont_3rd_deriv, eq:stored_energy)."""

import numpy as np
import pytest
import sympy as sp

from lamsa.core.shell import statics

# Closed forms evaluated in floating point: agreement to rounding.
RTOL_CLOSED = 1e-12

BETAS = [0.12, 0.186, 0.5, 1.0, 2.3, 10.0, 30.0, 1e3]


def _sympy_statics(sign):
    """Solve the latched statics from scratch with sympy (independent of the code)."""
    X, b = sp.symbols("X beta", positive=True)
    c = sp.symbols("c0:4")
    Z = -(X**4) / (24 * b) + c[3] * X**3 + c[2] * X**2 + c[1] * X + c[0]
    eqs = [
        Z.subs(X, 0),
        sp.diff(Z, X, 2).subs(X, 0) - sign,
        Z.subs(X, sp.Rational(1, 2)),
        sp.diff(Z, X).subs(X, sp.Rational(1, 2)),  # symmetry about the latch
    ]
    sol = sp.solve(eqs, c)
    Z = Z.subs(sol)
    F0 = -2 * sp.diff(Z, X, 3).subs(X, sp.Rational(1, 2))
    E0 = sp.integrate((sp.diff(Z, X, 2) - sign) ** 2, (X, 0, sp.Rational(1, 2))) + (
        2 / b
    ) * sp.integrate(Z, (X, 0, sp.Rational(1, 2)))
    return sp.lambdify((X, b), Z), sp.lambdify(b, F0), sp.lambdify(b, sp.simplify(E0))


@pytest.mark.parametrize("sign", [-1, 1])
def test_eq_Z0_matches_sympy_solution(sign):
    Zf, F0f, E0f = _sympy_statics(sign)
    X = np.linspace(0, 0.5, 11)
    for beta in BETAS:
        np.testing.assert_allclose(
            statics.static_shape(X, beta, sign), Zf(X, beta), rtol=RTOL_CLOSED, atol=1e-15
        )
        assert statics.latch_force(beta, sign) == pytest.approx(F0f(beta), rel=RTOL_CLOSED)
        assert statics.stored_energy(beta, sign) == pytest.approx(E0f(beta), rel=RTOL_CLOSED)


@pytest.mark.parametrize("beta", BETAS)
def test_eq_stored_energy_printed_formula_for_arch(beta):
    printed = (-3 + 160 * beta * (1 + 72 * beta)) / (30720 * beta**2)
    assert statics.stored_energy(beta, -1) == pytest.approx(printed, rel=RTOL_CLOSED)


@pytest.mark.parametrize("sign", [-1, 1])
@pytest.mark.parametrize("beta", BETAS)
def test_eq_Z0_boundary_conditions_and_symmetry(beta, sign):
    assert statics.static_shape(0.5, beta, sign) == pytest.approx(0, abs=1e-15)
    assert statics.static_shape(0.0, beta, sign) == 0
    assert statics.static_shape_derivative(0.0, beta, 2, sign) == pytest.approx(sign)
    X = np.linspace(0, 1, 41)
    np.testing.assert_allclose(
        statics.static_shape(X, beta, sign), statics.static_shape(1 - X, beta, sign), atol=1e-15
    )
    # shear jump at the latch, from the two one-sided third derivatives
    left = statics.static_shape_derivative(0.5, beta, 3, sign)
    right = statics.static_shape_derivative(np.nextafter(0.5, 1), beta, 3, sign)
    assert right - left == pytest.approx(statics.latch_force(beta, sign), rel=1e-12)
    # force balance: two end reactions carry the weight 1/beta and the push -F0
    assert 2 * statics.static_reaction(beta, sign) == pytest.approx(
        1 / beta - statics.latch_force(beta, sign), rel=1e-12
    )


def test_latch_force_vanishes_at_5_over_48():
    b = statics.beta_zero_latch_force(-1)
    assert b == pytest.approx(5 / 48, rel=RTOL_CLOSED)
    assert statics.latch_force(b, -1) == pytest.approx(0, abs=1e-14)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "x"])
def test_bad_beta_names_parameter(bad):
    with pytest.raises(ValueError, match="beta"):
        statics.latch_force(bad)


def test_bad_sign():
    with pytest.raises(ValueError, match="curvature_sign"):
        statics.latch_force(1.0, 0)
