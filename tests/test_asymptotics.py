"""SI eq:tauboundary, eq:betacrit and eq:cond_betacrit re-derived (sympy) and checked numerically."""

import math

import numpy as np
import pytest
import sympy as sp

from lamsa.core.shell import asymptotics as asy
from lamsa.core.shell.modal import ModalSeries, ShellParameters

CLOSED_FORM = 1e-14  # closed forms agree to rounding


def test_eq_betacrit_two_printed_forms_agree():
    # main text (1/2)(5/2 + pi)/(12 + pi) vs SI (5 + 2 pi)/(4 (12 + pi))
    assert sp.simplify(sp.Rational(1, 2) * (sp.Rational(5, 2) + sp.pi) / (12 + sp.pi)
                       - (5 + 2 * sp.pi) / (4 * (12 + sp.pi))) == 0
    assert abs(asy.beta_crit() - asy.beta_crit_main_text()) < CLOSED_FORM
    assert abs(asy.beta_crit() - 0.186) < 5e-4  # the paper prints 0.186


def test_eq_betacrit_derivation_sympy():
    # one-mode tau -> 0 limit: min_T R = 1/(2b) + (2/pi) F0, F0 = -6 + 5/(8b); set = 1
    b = sp.symbols("beta", positive=True)
    sol = sp.solve(sp.Eq(1 / (2 * b) + 2 / sp.pi * (-6 + sp.Rational(5, 8) / b), 1), b)
    assert len(sol) == 1
    assert abs(float(sol[0]) - asy.beta_crit()) < CLOSED_FORM
    assert abs(float(asy.first_mode_minimum(asy.beta_crit())) - 1.0) < 1e-12


def test_eq_cond_betacrit_zero_latch_force():
    b = sp.symbols("beta", positive=True)
    assert sp.solve(sp.Eq(-6 + sp.Rational(5, 8) / b, 0), b) == [sp.Rational(5, 48)]
    assert ShellParameters(asy.beta_zero_force(), 0.1, 0.0).F0 == pytest.approx(0.0, abs=1e-13)


def test_eq_tauboundary_derivation_sympy():
    # R ~ 1/(2 beta) + 12 sin(pi^2 T)/(pi^3 tau) with sin = -1 (SI eq:Rasym1, n = 1)
    b, t = sp.symbols("beta tau", positive=True)
    sol = sp.solve(sp.Eq(1 / (2 * b) - 12 / (sp.pi**3 * t), 0), t)
    assert sp.simplify(sol[0] - 24 * b / sp.pi**3) == 0
    assert asy.tau_boundary(2.0) == pytest.approx(48 / math.pi**3, rel=CLOSED_FORM)


def test_eq_Rasym1_matches_modal_series_at_large_tau():
    # the large-tau limit behind eq:tauboundary: after the release (T >> tau) S is
    # sum c_n sin(Om_n T)/(Om_n tau) up to O(1/tau^2); check with the modal series
    tau = 50.0
    s = ModalSeries(ShellParameters(10.0, tau, 0.0), 61)
    T = np.linspace(20 * tau, 20 * tau + 1, 201)
    n = np.arange(1, 62, 2)
    c = 2 * np.sin(n * np.pi / 2) / (n * np.pi)
    asym = (c[None, :] * np.sin(np.outer(T, (n * np.pi) ** 2)) / ((n * np.pi) ** 2 * tau)).sum(1)
    # neglected terms are O(1/tau^2) relative to the O(1/tau) series
    assert np.max(np.abs(s.S(T) - asym)) < 5.0 / tau**2


def test_tau_boundary_rejects_negative():
    with pytest.raises(ValueError, match="beta"):
        asy.tau_boundary(-1.0)
