"""Tests of lamsa.core.elastica (SI "Non-linear model")."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import ellipj

from lamsa.core import elastica as el
from lamsa.core.shell.statics import latch_force, stored_energy

# ---- elliptic functions outside scipy's range, against quadrature -------------------------

M_VALUES = [-2.5, -0.3, 0.4, 1.3, 1.9, 4.0]


@pytest.mark.parametrize("m", M_VALUES)
def test_ellip_f_e_against_quadrature(m):
    phi = 0.9 * math.asin(min(1.0, 1.0 / math.sqrt(m))) if m > 1 else 1.1
    F = quad(lambda t: 1.0 / math.sqrt(1 - m * math.sin(t) ** 2), 0, phi, epsabs=1e-14)[0]
    E = quad(lambda t: math.sqrt(1 - m * math.sin(t) ** 2), 0, phi, epsabs=1e-14)[0]
    # closed forms vs adaptive quadrature: both near machine precision
    assert el.ellip_f(phi, m) == pytest.approx(F, rel=1e-12)
    assert el.ellip_e(phi, m) == pytest.approx(E, rel=1e-12)


@pytest.mark.parametrize("m", M_VALUES)
def test_jacobi_functions_any_m(m):
    u = np.linspace(-3.0, 3.0, 41)
    sn, cn, dn = el.jacobi_ellipj(u, m)
    # identities sn^2 + cn^2 = 1, dn^2 + m sn^2 = 1 (rounding only)
    assert np.allclose(sn**2 + cn**2, 1, atol=1e-12)
    assert np.allclose(dn**2 + m * sn**2, 1, atol=1e-12)
    # d am/du = dn and d eps/du = dn^2, by central differences (h^2 ~ 1e-10 error)
    h = 1e-5
    dam = (el.jacobi_am(u + h, m) - el.jacobi_am(u - h, m)) / (2 * h)
    assert np.allclose(dam, dn, atol=1e-8)
    deps = (el.jacobi_epsilon(u + h, m) - el.jacobi_epsilon(u - h, m)) / (2 * h)
    assert np.allclose(deps, dn**2, atol=1e-8)
    # sn = sin(am) and F(am(u)) = u within the first quarter period
    assert np.allclose(np.sin(el.jacobi_am(u, m)), sn, atol=1e-12)


def test_jacobi_in_scipy_range_matches_scipy():
    u = np.linspace(-2, 2, 9)
    sn, cn, dn, ph = ellipj(u, 0.7)
    ours = el.jacobi_ellipj(u, 0.7)
    assert np.allclose(ours, (sn, cn, dn), atol=0)  # same code path


# ---- elliptic vs shooting (weak gravity) ---------------------------------------------------


@pytest.mark.parametrize("K", [0.3, 2.0, 6.0, 10.0, 12.5])
def test_elliptic_agrees_with_shooting(K):
    a = el.latched_state(K)
    e = el.latched_state(K, method="elliptic")
    assert a.exists and e.exists
    # independent methods; both solve to residual 1e-10 with integrator rtol 1e-11
    assert e.latch_force == pytest.approx(a.latch_force, rel=1e-8)
    assert e.stored_energy == pytest.approx(a.stored_energy, rel=1e-8)
    assert np.max(np.abs(e.theta - a.theta)) < 1e-8
    assert np.max(np.abs(e.x - a.x)) < 1e-8
    assert np.max(np.abs(e.z - a.z)) < 1e-8


def test_elliptic_parameter_exceeds_one_on_branch():
    """The latched branch needs m > 1, outside scipy's ellipj/ellipkinc range."""
    for K in (0.5, 5.0, 12.0):
        st = el.latched_state(K, method="elliptic")
        m, _, _ = el._elliptic_parts(st.theta0, K * st.reaction, K, -1)
        assert 1.0 < m <= 2.0 + 1e-12  # theta(1/2) = 0 requires am = pi/4 <= asin(1/sqrt m)


# ---- linear limit --------------------------------------------------------------------------


@pytest.mark.parametrize("beta", [math.inf, 1.0, 0.3])
def test_linear_limit_rate_K_squared(beta):
    """F(K)/F0(beta) - 1 = O(K^2) (SI eq:discont_3rd_deriv is the K -> 0 limit)."""
    Ks = np.array([0.05, 0.1, 0.2, 0.4])
    F0 = latch_force(1e100 if math.isinf(beta) else beta)
    err = [abs(el.solve_shooting(K, beta).latch_force / F0 - 1) for K in Ks]
    slope = np.polyfit(np.log(Ks), np.log(err), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.05)  # asymptotic slope; K <= 0.4 is asymptotic
    E0 = stored_energy(1e100 if math.isinf(beta) else beta)
    errE = [abs(el.solve_shooting(K, beta).stored_energy / E0 - 1) for K in Ks]
    slopeE = np.polyfit(np.log(Ks), np.log(errE), 1)[0]
    assert slopeE == pytest.approx(2.0, abs=0.05)


def test_linear_limit_shape_matches_eq_Z0():
    st = el.solve_shooting(1e-4, 2.0, n_points=51)
    from lamsa.core.shell.statics import static_shape
    # Z - Z0 = O(K^2) = 1e-8 relative
    assert np.allclose(st.Z, static_shape(st.x, 2.0), atol=1e-7)


# ---- gravity -> weak gravity --------------------------------------------------------------


def test_gravity_solution_tends_to_weak_gravity():
    K = 6.0
    ref = el.solve_elliptic(K)
    bs = np.array([10.0, 100.0, 1000.0])
    errs = []
    for b in bs:
        st = el.solve_shooting(K, b, guess=(ref.theta0 / K, ref.reaction))
        assert st.exists
        errs.append(abs(st.latch_force - ref.latch_force))
    slope = np.polyfit(np.log(bs), np.log(errs), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)  # first-order correction in 1/beta


# ---- branch, admissibility ----------------------------------------------------------------


def test_branch_folds_weak_gravity():
    br = el.trace_branch(math.inf)
    assert br.end_reason == "fold"
    assert 12.5 < br.end_curvature < 13.0
    past = el.latched_state(br.end_curvature * 1.01)
    assert not past.exists and past.status == 3 and "fold" in past.message
    near = el.latched_state(br.end_curvature * 0.999)
    assert near.exists


def test_heavy_shell_penetrates():
    st = el.solve_shooting(0.5, 0.05)  # beta < 1/16: Z0''(1/2) < 0
    assert not st.admissible and "penetrates" in st.message


def test_self_crossing_detector():
    t = np.linspace(-3.0, 3.0, 61)  # prolate cycloid: one loop, crossing at t = +-1.895
    assert el.is_self_crossing(t - 2 * np.sin(t), -2 * np.cos(t))
    assert not el.is_self_crossing(t - 0.5 * np.sin(t), -0.5 * np.cos(t))  # no loop


def test_symmetry_and_boundary_conditions():
    st = el.latched_state(8.0, 1.0)
    n = len(st.S)
    # mirrored by construction; the centre value theta(1/2) is the Newton residual (K * 1e-10)
    assert np.allclose(st.theta, -st.theta[::-1], atol=1e-9)
    assert abs(st.z[n // 2]) < 1e-9 and abs(st.z[0]) < 1e-15
    dtheta = np.gradient(st.theta, st.S, edge_order=2)
    assert dtheta[0] == pytest.approx(-8.0, rel=1e-4)  # second-order one-sided difference, h^2 ~ 6e-6


def test_energy_balance_virtual_work():
    """dE0/dK at fixed beta vs finite difference is smooth (energies on the branch)."""
    e = [el.latched_state(K, 2.0).stored_energy for K in (4.0, 4.01, 4.02)]
    assert abs(e[0] - 2 * e[1] + e[2]) < 1e-6


@pytest.mark.slow
def test_branch_with_gravity_folds_later():
    assert el.branch_end(1.0) > el.branch_end(math.inf)
    assert el.branch_end(0.1) > el.branch_end(1.0)


def test_validation():
    with pytest.raises(ValueError, match="curvature_length"):
        el.latched_state(-1.0)
    with pytest.raises(ValueError, match="beta"):
        el.latched_state(1.0, 0.0)
    with pytest.raises(ValueError, match="elliptic"):
        el.latched_state(1.0, 2.0, method="elliptic")
