"""Free-free beam modes (SI sec:experiments): roots of cos k cosh k = 1, mode shapes."""

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad
from scipy.linalg import eigh

from lamsa.core.freebeam import (
    K1,
    damping_from_ratio,
    damping_from_ratio_derivative,
    freefree_mode,
    freefree_omega,
    freefree_roots,
    midpoint_sag,
    mode_norm_factor,
    ratio_from_damping,
)

# Tabulated roots (Blevins, "Formulas for natural frequency and mode shape", table 8-1),
# printed to 10 decimals: agreement to 1e-10 is the precision of the table.
TABLE = [4.7300407449, 7.8532046241, 10.9956078380, 14.1371654913]
TABLE_TOL = 1e-10


def test_roots_match_table():
    k = freefree_roots(4)
    np.testing.assert_allclose(k, TABLE, rtol=0, atol=TABLE_TOL)
    assert k[0] == pytest.approx(K1, abs=1e-14)  # the module constant is the computed root


def test_roots_solve_the_equation():
    k = freefree_roots(12)
    eps = np.finfo(float).eps
    # k itself is known to ~eps*k (its rounding), and |d/dk (cos k - sech k)| <= 1.1,
    # so the residual can be no smaller than ~eps*k; allow 2 eps k.
    assert np.all(np.abs(np.cos(k) - 1 / np.cosh(k)) < 2 * eps * k)
    # cos k cosh k - 1 amplifies that by cosh k; relative to cosh k the same bound holds.
    assert np.all(np.abs(np.cos(k) * np.cosh(k) - 1) / np.cosh(k) < 2 * eps * k)


def test_no_root_skipped():
    """Sign changes of cos k - sech k on a fine grid: exactly one per bracket, none in (0, pi]."""
    N = 10
    kk = np.linspace(1e-3, (N + 1) * np.pi, 200001)
    f = np.cos(kk) - 1 / np.cosh(kk)
    assert np.all(f[kk <= np.pi] < 0)  # only the rigid-body root k = 0 below pi
    changes = kk[:-1][np.sign(f[:-1]) != np.sign(f[1:])]
    assert changes.size == N
    # grid spacing 5.5e-4: each located sign change lies within one step of a root
    np.testing.assert_allclose(changes, freefree_roots(N), atol=(kk[1] - kk[0]) * 1.01)


def test_asymptote():
    """k_n -> (2n+1) pi/2 with k_n - (2n+1)pi/2 ~ (-1)^(n+1) 2 exp(-(2n+1)pi/2)."""
    n = np.arange(1, 9)
    k0 = (2 * n + 1) * np.pi / 2
    delta = freefree_roots(8) - k0
    pred = (-1.0) ** (n + 1) * 2 * np.exp(-k0)
    # next-order correction is O(delta^2) (from e^{-delta} and sin delta ~ delta), and
    # delta = k_n - k0 carries the rounding of k_n and k0, ~ 2 eps k0.
    eps = np.finfo(float).eps
    assert np.all(np.abs(delta - pred) < 3 * delta**2 + 4 * eps * k0)
    assert np.all(np.abs(np.diff(np.abs(delta))) > 0)  # monotone approach


def test_fem_eigenvalues_converge_at_fourth_order():
    """Independent check: Hermite-cubic beam elements, free-free, eigenvalues -> k_n^4."""

    def fem_k(ne):
        L = 1.0 / ne
        Ke = np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                       [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]]) / L**3
        Me = L / 420 * np.array([[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                                 [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]])
        n = 2 * (ne + 1)
        K, M = np.zeros((n, n)), np.zeros((n, n))
        for e in range(ne):
            idx = slice(2 * e, 2 * e + 4)
            K[idx, idx] += Ke
            M[idx, idx] += Me
        lam = eigh(K, M, eigvals_only=True)
        return lam[2:5] ** 0.25  # two rigid-body zeros first

    exact = freefree_roots(3)
    ns = np.array([8, 16, 32])
    err = np.array([np.abs(fem_k(ne) - exact)[0] for ne in ns]) / exact[0]
    slope = np.polyfit(np.log(ns), np.log(err), 1)[0]
    # Hermite cubics: eigenvalue error O(h^4) for a 4th-order operator
    assert -4.6 < slope < -3.5
    np.testing.assert_allclose(fem_k(64), exact, rtol=1e-6)  # h^4 error at 64 elements


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6])
def test_mode_boundary_conditions_and_ode(n):
    k = freefree_roots(n)[-1]
    ends = np.array([0.0, 1.0])
    # free ends: zero moment and shear; the mode is O(1), derivatives O(k^m): rounding ~ eps k^m e^0
    assert np.all(np.abs(freefree_mode(k, ends, 2)) < 1e-12 * k**2)
    assert np.all(np.abs(freefree_mode(k, ends, 3)) < 1e-12 * k**3)
    X = np.linspace(0, 1, 101)
    np.testing.assert_allclose(freefree_mode(k, X, 4), k**4 * freefree_mode(k, X), atol=1e-10 * k**4)


def test_derivatives_against_finite_differences():
    k = freefree_roots(3)[-1]
    X = np.linspace(0.05, 0.95, 19)
    h = 1e-5
    for m in range(1, 5):
        fd = (freefree_mode(k, X + h, m - 1) - freefree_mode(k, X - h, m - 1)) / (2 * h)
        # central difference error ~ h^2 k^(m+2) / 6
        np.testing.assert_allclose(freefree_mode(k, X, m), fd, atol=h**2 * k ** (m + 2))


def test_normalization_and_orthogonality():
    ks = freefree_roots(5)
    for i, ki in enumerate(ks):
        assert mode_norm_factor(ki) == pytest.approx(1.0, abs=1e-12)  # classical: int phi^2 = 1
        # orthogonal to the rigid modes 1 and X - 1/2 (so gravity cannot excite it)
        assert abs(quad(lambda x, ki=ki: freefree_mode(ki, x), 0, 1, epsabs=1e-13)[0]) < 1e-11
        assert abs(quad(lambda x, ki=ki: (x - 0.5) * freefree_mode(ki, x), 0, 1, epsabs=1e-13)[0]) < 1e-11
        for j, kj in enumerate(ks):
            val = quad(lambda x, ki=ki, kj=kj: freefree_mode(ki, x) * freefree_mode(kj, x), 0, 1,
                       epsabs=1e-13, limit=200)[0]
            assert val == pytest.approx(1.0 if i == j else 0.0, abs=1e-10)  # quad accuracy


def test_symmetry_and_midpoint_sag():
    ks = freefree_roots(6)
    X = np.linspace(0, 1, 41)
    for n, k in enumerate(ks, start=1):
        np.testing.assert_allclose(freefree_mode(k, 1 - X), (-1) ** (n + 1) * freefree_mode(k, X),
                                   atol=1e-11)
        if n % 2 == 0:
            assert abs(midpoint_sag(k)) < 1e-12  # antisymmetric modes leave d_z unchanged
        else:
            assert abs(midpoint_sag(k)) > 0.5


def test_paper_mode_coefficient_is_a_typo():
    """The SI's (cos k + cosh k)/(sin k - sinh k) breaks Z_XX(1) = 0; ours does not."""
    k = K1
    sig_paper = -(math.cos(k) + math.cosh(k)) / (math.sin(k) - math.sinh(k))
    # phi'' of cosh+cos - sig(sinh+sin) at X = 1 (divided by k^2)
    def phi2_at_1(sig):
        return math.cosh(k) - math.cos(k) - sig * (math.sinh(k) - math.sin(k))
    sig_ours = (math.cosh(k) - math.cos(k)) / (math.sinh(k) - math.sin(k))
    assert abs(phi2_at_1(sig_ours)) < 1e-12
    assert abs(phi2_at_1(sig_paper)) > 1e-2


def test_omega_and_ratio_inversion_sympy():
    H, k, r, T = sp.symbols("H k r T", positive=True)
    omega = sp.sqrt(k**4 - H**2 / 4)
    # exp(-HT/2) cos(omega T) solves q'' + H q' + k^4 q = 0 (mode of Z_XXXX + Z_TT + H Z_T = 0)
    q = sp.exp(-H * T / 2) * sp.cos(omega * T)
    assert sp.simplify(sp.diff(q, T, 2) + H * sp.diff(q, T) + k**4 * q) == 0
    # the SI's printed form (H/2) sqrt(4k^4/H^2 - 1) is the same omega
    assert sp.simplify((H / 2) * sp.sqrt(4 * k**4 / H**2 - 1) - omega) == 0
    # r = (H/2)/omega inverts to H = 2 r k^2 / sqrt(1 + r^2)
    sol = sp.solve(sp.Eq(r**2 * (k**4 - H**2 / 4), H**2 / 4), H)
    assert any(sp.simplify(s - 2 * r * k**2 / sp.sqrt(1 + r**2)) == 0 for s in sol)
    expr = 2 * r * k**2 / sp.sqrt(1 + r**2)
    assert sp.simplify(sp.diff(expr, r) - 2 * k**2 * (1 + r**2) ** sp.Rational(-3, 2)) == 0


@pytest.mark.parametrize("H", [0.0, 0.1, 2.0, 10.0, 40.0])
def test_ratio_round_trip(H):
    r = ratio_from_damping(H)
    assert damping_from_ratio(r) == pytest.approx(H, rel=1e-13, abs=1e-15)  # rounding only
    h = 1e-6
    fd = (damping_from_ratio(r + h) - damping_from_ratio(max(r - h, 0))) / (r + h - max(r - h, 0))
    assert damping_from_ratio_derivative(r) == pytest.approx(fd, rel=1e-6)  # FD truncation


def test_overdamped_raises():
    with pytest.raises(ValueError, match="H must be < 2 k"):
        freefree_omega(K1, 2 * K1**2)
    assert freefree_omega(K1, 0.0) == pytest.approx(K1**2, rel=1e-15)
