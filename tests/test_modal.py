"""Release dynamics of the linear shell: modal series (SI eq:Z, eq:zeta, eq:an, eq:bn, eq:R)."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lamsa.core.shell import statics
from lamsa.core.shell.modal import (
    ModalSeries,
    ShellParameters,
    modes_for_tolerance,
    paper_mode_count,
)

# Closed-form identities evaluated in floating point: rounding-level agreement.
RTOL_CLOSED = 1e-12


def paper_R_htau_lt_1(T, beta, tau, H, n_modes, sign=-1):
    """SI eq:R, branch H tau < 1, transcribed as printed (series truncated at n_modes)."""
    F0 = statics.latch_force(beta, sign)
    total = np.zeros_like(T)
    for n in range(1, n_modes + 1):
        s = math.sin(n * math.pi / 2)
        if abs(s) < 0.5:
            continue
        lam = (n * math.pi) ** 4
        w = 0.5 * H * math.sqrt(4 * lam / H**2 - 1) if H > 0 else math.sqrt(lam)
        amp = 2 / (1 + lam * tau**2 / (1 - H * tau)) / (n * math.pi) * s
        total += amp * np.exp(-H * T / 2) * (
            np.cos(w * T) + (H / 2 + lam * tau / (1 - H * tau)) / w * np.sin(w * T)
        )
    al = (1 - H * tau) ** 0.25 / (2 * math.sqrt(2 * tau))
    y = 0.5 * np.exp(-T / tau) * math.cosh(al) * math.cos(al) / (
        math.cosh(al) ** 2 * math.cos(al) ** 2 + math.sinh(al) ** 2 * math.sin(al) ** 2
    )
    return 1 / (2 * beta) - F0 * (total + y)


@pytest.mark.parametrize("beta,tau,H", [(10, 0.01, 0.1), (1, 0.3, 2), (2, 0.05, 0.0), (0.5, 0.002, 5)])
def test_eq_R_printed_branch_Htau_lt_1_is_the_regular_series(beta, tau, H):
    """The printed H tau < 1 branch of eq:R equals our regular series at the same truncation."""
    N = paper_mode_count(tau)
    p = ShellParameters(beta, tau, H)
    T = np.linspace(0, 2, 401)
    ours = ModalSeries(p, N).reaction_force(T)
    printed = paper_R_htau_lt_1(T, beta, tau, H, N)
    # the quasi-static part is summed over all modes in both (printed: closed-form y-term)
    np.testing.assert_allclose(printed, ours, atol=1e-11)


@pytest.mark.parametrize("beta,tau,H", [(10, 0.01, 0.1), (1, 0.3, 2), (2, 0.05, 0.0)])
def test_eq_R_yterm_closed_form_equals_mode_sum(beta, tau, H):
    """sum_n c_n P_n (P_n = 1 - a_n) is the printed y-term 1/2 coshA cosA/(cosh^2 cos^2 + sinh^2 sin^2)."""
    m = ModalSeries(ShellParameters(beta, tau, H), 3)
    Kp = m._Kc
    al = (1 - H * tau) ** 0.25 / (2 * math.sqrt(2 * tau))
    closed = 0.5 * math.cosh(al) * math.cos(al) / (
        math.cosh(al) ** 2 * math.cos(al) ** 2 + math.sinh(al) ** 2 * math.sin(al) ** 2
    )
    # the mode sum is truncated at 400001: tail of c_n a_n ~ n^-5 is below 1e-20
    assert Kp == pytest.approx(closed, rel=1e-10, abs=1e-14)


def test_eq_R_printed_branch_Htau_gt_1():
    """H tau > 1: the printed y-term 1/4 [1/cosh a + 1/cos a] is right (it is the H tau < 1
    form continued through complex (1 - H tau)^(1/4)), but the printed series, copied from the
    H tau = 1 branch, is not the solution (documented in docs/model.md)."""
    beta, tau, H = 1.0, 0.5, 4.0
    p = ShellParameters(beta, tau, H)
    m = ModalSeries(p, 3)
    Kp = m._Kc
    al = (H * tau - 1) ** 0.25 / (2 * math.sqrt(tau))
    assert Kp == pytest.approx(0.25 * (1 / math.cosh(al) + 1 / math.cos(al)), rel=1e-10)
    T = np.linspace(0.05, 2, 200)
    printed = np.zeros_like(T)
    for n in range(1, 200, 2):
        lam = (n * math.pi) ** 4
        w = math.sqrt(lam - H * H / 4)
        printed += 4 * math.sin(n * math.pi / 2) / (n * math.pi * math.sqrt(4 * tau**2 * lam - 1)) * np.sin(w * T)
    printed = 1 / (2 * beta) - p.F0 * (np.exp(-H * T / 2) * printed + np.exp(-T / tau) * Kp)
    ours = ModalSeries(p, 801).reaction_force(T)
    assert np.max(np.abs(printed - ours)) > 1e-2  # the printed series is not eq:R


def test_eq_R_continuous_across_Htau_equal_1():
    """The regular form has no (1 - H tau)^(1/4): R is continuous through H tau = 1 to rounding."""
    beta, H = 2.0, 2.0
    T = np.linspace(0, 3, 301)
    taus = [0.5 * (1 - 1e-9), 0.5, 0.5 * (1 + 1e-9)]
    Rs = [ModalSeries(ShellParameters(beta, t, H), 801).reaction_force(T) for t in taus]
    # dR/dtau is O(10): a 5e-10 change of tau moves R by ~5e-9 at most
    np.testing.assert_allclose(Rs[0], Rs[1], atol=1e-8)
    np.testing.assert_allclose(Rs[2], Rs[1], atol=1e-8)
    # and the H tau = 1 printed branch: y-term 1/2 e^{-T/tau}, i.e. sum c_n a_n = 0
    m = ModalSeries(ShellParameters(beta, 0.5, H), 801)
    assert np.max(np.abs(m._a)) == 0.0


def _ode_mode(lam, H, f, T):
    """g'' + H g' + lam g = lam f(T), g(0)=1, g'(0)=0, integrated with tight tolerances."""
    sol = solve_ivp(
        lambda t, y: [y[1], lam * f(t) - H * y[1] - lam * y[0]],
        (0, T[-1]), [1.0, 0.0], t_eval=T, rtol=1e-12, atol=1e-14, method="DOP853",
    )
    return sol.y[0], sol.y[1]


@pytest.mark.parametrize(
    "H,tau",
    [
        (50.0, 0.01),  # mode 1 over-damped (H >= 2 pi^2)
        (2 * math.pi**2, 0.1),  # mode 1 critically damped
        (30.0, None),  # resonance: 1/tau equals a modal decay rate
        (3.0, 0.2),  # under-damped, H tau < 1
        (3.0, 0.5),  # under-damped, H tau > 1
    ],
)
def test_modal_amplitudes_every_damping_regime_against_ode(H, tau):
    lam = math.pi**4
    if tau is None:  # H tau = 1 + lam tau^2: the slow root r1 = -1/tau
        r1 = -H / 2 + math.sqrt(H * H / 4 - lam)
        tau = -1 / r1
        assert abs(1 - H * tau + lam * tau**2) < 1e-12
    p = ShellParameters(1.0, tau, H)
    m = ModalSeries(p, 1)
    T = np.linspace(0, 2, 81)
    G = m._modal_g(T)[:, 0]
    Gd = m._modal_g(T, deriv=True)[:, 0]
    g, gd = _ode_mode(lam, H, lambda t: math.exp(-t / tau), T)
    # ODE integrated at rtol 1e-12: agreement to ~1e-9 (relative to the O(1) amplitude)
    np.testing.assert_allclose(G, g, atol=2e-9)
    np.testing.assert_allclose(Gd, gd, atol=2e-8 * max(1, H))


def test_instantaneous_release_modes_against_ode():
    for H in (0.0, 1.0, 50.0):
        p = ShellParameters(1.0, 0.0, H)
        m = ModalSeries(p, 3)
        T = np.linspace(0, 1, 41)
        G = m._modal_g(T)
        for k, n in enumerate(m.n):
            g, _ = _ode_mode((n * math.pi) ** 4, H, lambda t: 0.0, T)
            np.testing.assert_allclose(G[:, k], g, atol=1e-8)


@pytest.mark.parametrize("sign", [-1, 1])
def test_eq_Z_initial_shape_and_boundary_conditions(sign):
    p = ShellParameters(3.0, 0.02, 0.5, sign)
    m = ModalSeries(p, 4001)
    X = np.linspace(0, 1, 101)
    Z = m.shape(X, [0.0, 0.1])
    # the sine series of the static point-load shape converges like n^-4: ~1e-12 at n = 4001
    np.testing.assert_allclose(Z[0], statics.static_shape(X, 3.0, sign), atol=1e-11)
    assert abs(Z[1, 0]) < 1e-14 and abs(Z[1, -1]) < 1e-12
    np.testing.assert_allclose(Z[1], Z[1, ::-1], atol=1e-12)  # symmetry Z(X) = Z(1-X)
    np.testing.assert_allclose(m.velocity(X, [0.0])[0], 0, atol=1e-9)  # starts at rest
    assert m.reaction_force(0.0) == pytest.approx(p.R0, rel=1e-6)  # sum c_n = 1/2 to ~1/N


def test_com_velocity_is_time_derivative_of_com_height():
    p = ShellParameters(5.0, 0.03, 0.7)
    m = ModalSeries(p, 2001)
    T = np.linspace(0.01, 0.5, 50)
    h = 1e-6
    fd = (m.com_height(T + h) - m.com_height(T - h)) / (2 * h)
    # central difference error ~ h^2 |V'''| ~ 1e-9
    np.testing.assert_allclose(m.com_velocity(T), fd, atol=1e-7)


def test_R_long_time_limit_is_half_weight():
    p = ShellParameters(2.0, 0.1, 3.0)
    m = ModalSeries(p, 801)
    assert m.reaction_force(40.0) == pytest.approx(p.R_inf, rel=1e-12)


@pytest.mark.parametrize("beta,tau,H", [(10, 0.01, 0.1), (1, 0.003, 2), (0.3, 0.5, 0.0)])
def test_tail_bound_and_lipschitz_are_bounds(beta, tau, H):
    p = ShellParameters(beta, tau, H)
    N = 101
    m, ref = ModalSeries(p, N), ModalSeries(p, 2001)
    T = np.linspace(0, 1, 2001)
    # |R - R_N| <= |R_ref - R_N| + tail(ref) must stay below the bound claimed for N
    gap = np.max(np.abs(ref.reaction_force(T) - m.reaction_force(T))) + ref.tail_bound()
    assert gap <= m.tail_bound()
    assert np.max(np.abs(m.reaction_force_derivative(T))) <= m.lipschitz(0.0)
    assert np.max(np.abs(m.reaction_force_derivative(T[T >= 0.5]))) <= m.lipschitz(0.5)


def test_truncation_error_converges_as_modes_squared():
    """The tail of R decays like N^-2 (terms c_n b_n/omega_n ~ n^-3): fit the log-log slope."""
    p = ShellParameters(10.0, 0.01, 0.1)
    T = np.linspace(0.05, 0.3, 400)
    ref = ModalSeries(p, 40001).reaction_force(T)
    Ns = np.array([101, 201, 401, 801, 1601])
    errs = [np.max(np.abs(ModalSeries(p, int(n)).reaction_force(T) - ref)) for n in Ns]
    slope = np.polyfit(np.log(Ns), np.log(errs), 1)[0]
    assert -2.6 < slope < -1.6  # expected -2; sup over T of an oscillating tail scatters
    bounds = [ModalSeries(p, int(n)).tail_bound() for n in Ns]
    assert all(e <= b for e, b in zip(errs, bounds))


def test_modes_for_tolerance_meets_tolerance():
    p = ShellParameters(10.0, 0.01, 0.1)
    for tol in (1e-4, 1e-6):
        n = modes_for_tolerance(p, tol)
        assert ModalSeries(p, n).tail_bound() <= tol
        assert ModalSeries(p, max(1, n - 20)).tail_bound() > tol * 0.9


def test_paper_mode_count():
    assert paper_mode_count(0.01) == math.ceil(math.sqrt(2 / (math.pi * 0.01)))
    assert paper_mode_count(3.0) == 1
    with pytest.raises(ValueError, match="tau"):
        paper_mode_count(0.0)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(beta=0, tau=1, H=1), "beta"),
        (dict(beta=1, tau=-1, H=1), "tau"),
        (dict(beta=1, tau=1, H=-0.1), "damping"),
        (dict(beta=float("inf"), tau=1, H=1), "beta"),
        (dict(beta=1, tau=float("nan"), H=1), "tau"),
    ],
)
def test_bad_parameters_name_parameter(kwargs, name):
    with pytest.raises(ValueError, match=name):
        ShellParameters(**kwargs)


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_beta = st.floats(0.11, 50.0)
_tau = st.one_of(st.just(0.0), st.floats(1e-3, 3.0))
_H = st.one_of(st.just(0.0), st.floats(0.0, 60.0))


@settings(max_examples=40, deadline=None)
@given(beta=_beta, tau=_tau, H=_H, sign=st.sampled_from([-1, 1]), T=st.floats(0.0, 3.0))
def test_property_symmetry_boundary_conditions_and_force_balance(beta, tau, H, sign, T):
    """Z(X) = Z(1-X), Z = 0 at the ends, R(0) = R0, and dV/dT balances the forces:
    2 R = 1/beta - F0 f + dV/dT + H V (integrated SI eq:equilibrium_release)."""
    p = ShellParameters(beta, tau, H, sign)
    m = ModalSeries(p, 301)
    X = np.linspace(0, 1, 21)
    Z = m.shape(X, [T])[0]
    np.testing.assert_allclose(Z, Z[::-1], atol=1e-12)
    assert abs(Z[0]) < 1e-12 and abs(Z[-1]) < 1e-12
    if tau > 0 and T > 1e-3:
        h = 1e-6
        dV = (m.com_velocity(T + h) - m.com_velocity(T - h)) / (2 * h)
        lhs = 2 * m.reaction_force(T)
        rhs = 1 / beta - p.F0 * float(m.release(T)) + dV + H * m.com_velocity(T)
        # an exact identity of the truncated series (the quasi-static sums K_c, W_c obey
        # 1 - 2 K_c = W_c (1 - H tau)/tau^2); what is left is the FD error ~ h^2 |V'''|
        assert lhs == pytest.approx(rhs, abs=1e-6 * (1 + abs(p.F0) / tau))


@pytest.mark.parametrize("first,last", [(1, 1), (1, 2), (3, 201), (1, 5979), (1203, 24001),
                                        (131069, 131075), (200001, 200101)])
def test_odd_mode_cache_gives_the_fresh_values_bit_for_bit(first, last):
    # issue 20: modal._odd_modes slices arrays computed once; every value must be the one
    # the element-wise expressions give for a fresh np.arange (the last two ranges cross
    # or lie beyond the cached block)
    from lamsa.core.shell.modal import _odd_modes

    n = np.arange(first, last + 1, 2, dtype=float)
    s = np.where((n.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)
    lam = (n * math.pi) ** 4
    fresh = (n, s, lam, 2.0 * s / (n * math.pi), 4.0 * s / (n * math.pi * lam),
             (n * math.pi) ** 2)
    got = _odd_modes(first, last)
    assert len(got) == len(fresh)
    for a, b in zip(got, fresh):
        assert a.dtype == b.dtype and np.array_equal(a, b)


@pytest.mark.parametrize("tau,H,n", [(1e-3, 0.1, 5979), (0.3, 0.0, 101), (0.0, 2.0, 41),
                                     (0.05, 250.0, 301)])
def test_series_arrays_are_the_printed_expressions(tau, H, n):
    # the fast path for all-under-damped modes must equal the general masked expressions
    p = ShellParameters(2.0, tau, H)
    m = ModalSeries(p, n)
    nn = np.arange(1, max(n, int(math.sqrt(0.5 * H) / math.pi) + 1) + 1, 2, dtype=float)
    lam = (nn * math.pi) ** 4
    w2 = lam - 0.25 * H**2
    under = w2 > 0
    assert np.array_equal(m._w, np.sqrt(np.where(under, w2, 0.0)))
    if tau > 0:
        D = 1.0 - H * tau + lam * tau * tau
        Du = np.where(under, D, 1.0)
        a = np.where(under, (1.0 - H * tau) / Du, 0.0)
        b = np.where(under, lam * tau / Du + 0.5 * H * a, 0.0)
    else:
        a, b = np.where(under, 1.0, 0.0), np.where(under, 0.5 * H, 0.0)
    assert np.array_equal(m._a, a) and np.array_equal(m._b, b)
    assert np.array_equal(m._iu, np.flatnonzero(under)) and len(m._over) == (~under).sum()
