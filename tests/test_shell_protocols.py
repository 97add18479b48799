"""The linear shell released by any protocol (beyond the paper; SI eq:R with any f)."""

import math

import numpy as np
import pytest

from lamsa.core import release as R
from lamsa.core.oscillator import protocol_response
from lamsa.core.shell.modal import ModalSeries, ShellParameters
from lamsa.core.shell.protocols import (
    ProtocolSeries,
    jump_protocol,
    modal_amplitudes,
    reaction_force_protocol,
)

T = np.linspace(0, 1.5, 151)


@pytest.mark.parametrize("name", ["exponential", "linear", "cosine"])
@pytest.mark.parametrize("H", [0.0, 0.1, 30.0])  # H = 30 > 2 pi^2: mode 1 over-damped
def test_fast_modal_amplitudes_match_the_exact_kernel(name, H):
    n = np.arange(1, 22, 2.0)
    p = R.get_protocol(name, 0.13)
    g, v = modal_amplitudes(p, n, H, T)
    g2, v2 = protocol_response(p, (n * np.pi) ** 4, H, T)
    # two exact formulas; the kernel loses ~ omega_n T eps to phase rounding (n <= 21)
    np.testing.assert_allclose(g, g2, atol=1e-11)
    np.testing.assert_allclose(v, v2, atol=1e-11 * (21 * np.pi) ** 2)


def test_undamped_cosine_resonant_mode_is_regular():
    tau = 1 / (2 * np.pi)  # (pi/(2 tau))^2 = pi^4: mode 1 forced at resonance
    g, _ = modal_amplitudes(R.cosine(tau), [1.0], 0.0, T)
    w = np.pi**2
    inside = T <= tau
    # g'' + w^2 g = w^2 cos(w T), g(0) = 1, g'(0) = 0  ->  cos wT + (w T/2) sin wT
    np.testing.assert_allclose(g[0, inside], np.cos(w * T[inside])
                               + 0.5 * w * T[inside] * np.sin(w * T[inside]), atol=1e-13)


@pytest.mark.parametrize("beta,tau,H", [(1.0, 0.05, 0.1), (10.0, 0.2, 0.1), (1.0, 0.01, 1.0),
                                        (0.5, 0.3, 0.0)])
def test_exponential_through_protocol_path_equals_modal_solution(beta, tau, H):
    """The first issue's ModalSeries (eq:R regular form) vs the general-protocol path."""
    ms = ModalSeries(ShellParameters(beta, tau, H), 401)
    ps = ProtocolSeries(beta, H, R.exponential(tau), 401)
    # same truncation, two derivations: agreement to rounding of ~200-term sums
    np.testing.assert_allclose(ps.reaction_force(T), ms.reaction_force(T), atol=1e-12)
    np.testing.assert_allclose(ps.com_velocity(T), ms.com_velocity(T), atol=1e-12)


@pytest.mark.parametrize("beta,tau,H", [(1.0, 0.05, 0.1), (10.0, 0.3, 1.0)])
def test_eq_R_printed_branch_Htau_lt_1(beta, tau, H):
    """The paper's eq:R (H tau < 1), with its closed-form particular term, term by term."""
    n = np.arange(1, 4002, 2.0)
    lam = (n * np.pi) ** 4
    w = np.sqrt(lam - H * H / 4)
    sn = np.where((n.astype(int) // 2) % 2 == 0, 1.0, -1.0)
    Tc = T[:, None]
    series = np.sum(2 / (1 + lam * tau**2 / (1 - H * tau)) / (n * np.pi) * sn
                    * np.exp(-H * Tc / 2) * (np.cos(w * Tc) + (H / 2 + lam * tau / (1 - H * tau))
                                             / w * np.sin(w * Tc)), axis=1)
    q = (1 - H * tau) ** 0.25 / (2 * math.sqrt(2 * tau))
    K = math.cosh(q) * math.cos(q) / (math.cosh(q) ** 2 * math.cos(q) ** 2
                                      + math.sinh(q) ** 2 * math.sin(q) ** 2)
    F0 = 6 * -1 + 5 / (8 * beta)
    printed = 1 / (2 * beta) - F0 * (series + 0.5 * np.exp(-T / tau) * K)
    ps = ProtocolSeries(beta, H, R.exponential(tau), 4001)
    # the printed sum converges like 1/N^2 (terms c_n a_n ~ n^-5 but the cos part only
    # ~ n^-1 a_n): with N = 4001 the truncation is below |F0| 2/(pi^3 tau^2 N^2) ~ 1e-6
    np.testing.assert_allclose(ps.reaction_force(T), printed, atol=2e-6)


def test_tail_bound_is_rigorous():
    for name in ("exponential", "linear", "cosine"):
        p = R.get_protocol(name, 0.07)
        a, b = ProtocolSeries(1.0, 0.1, p, 101), ProtocolSeries(1.0, 0.1, p, 3001)
        diff = np.max(np.abs(a.reaction_force(T) - b.reaction_force(T)))
        assert diff <= a.tail_bound()  # the bound covers the dropped modes 103..3001
        assert diff > 1e-3 * a.tail_bound()  # ... and is not absurdly loose


@pytest.mark.parametrize("name", ["linear", "cosine"])
def test_linear_and_cosine_match_method_of_lines(name):
    from lamsa.core.shell.numerical import solve_mol

    p = R.get_protocol(name, 0.1)
    ps = ProtocolSeries(1.0, 0.1, p, 4001)  # tail bound ~1e-7 on R
    err = []
    for n_grid in (32, 64):
        sol = solve_mol(1.0, 0.1, 0.1, protocol=p, t_end=0.5, n_grid=n_grid)
        err.append(np.max(np.abs(ps.reaction_force(sol.T) - sol.R)))
        if n_grid == 64:
            # V converges fast in the MOL basis (~3.5e-9 measured at n_grid = 64)
            np.testing.assert_allclose(ps.com_velocity(sol.T), sol.V, atol=1e-8)
    # MOL reaction error falls at least like n_grid^-2 towards the modal value
    # (measured n_grid^-2.5 .. -2.7: 6.7e-4 at 32, 1.2e-4 at 64, 1.8e-5 at 128)
    assert err[1] < err[0] / 4
    assert err[1] < 2e-4


@pytest.mark.parametrize("name", ["linear", "cosine"])
def test_liftoff_matches_method_of_lines(name):
    from lamsa.core.shell.numerical import liftoff_mol

    p = R.get_protocol(name, 0.1)
    a = jump_protocol(1.0, 0.1, 0.1, p)
    b = liftoff_mol(1.0, 0.1, 0.1, protocol=p, t_max=1.0, n_grid=96, error_estimate=False)
    assert a.jumped and b.jumped
    # MOL R error ~4e-5 at n_grid = 96 over |dR/dT| at lift-off: <= 2e-6 in T (measured;
    # n_grid = 64 gives 7e-6 for the cosine, consistent with its 1.3e-4 error in R)
    assert a.t_jump == pytest.approx(b.t_jump, abs=5e-6)
    assert a.takeoff_velocity == pytest.approx(b.velocity, abs=1e-5)


def test_jump_exponential_equals_first_issue_jump():
    from lamsa.core.shell.jump import jump

    a, b = jump_protocol(10.0, 0.2, 0.1, "exponential"), jump(10.0, 0.2, 0.1)
    # both converge R to 1e-8 relative; T_jump error = that / |R'|
    assert a.t_jump == pytest.approx(b.t_jump, abs=1e-8)
    assert a.efficiency_percent == pytest.approx(b.efficiency_percent, rel=1e-7)


def test_table_and_callable_protocols():
    lin = reaction_force_protocol(T, 1.0, 0.2, 0.1, R.linear(0.2), modes=801)
    tab = reaction_force_protocol(T, 1.0, 0.2, 0.1, R.tabulated([0, 0.2], [1, 0]), modes=801)
    np.testing.assert_allclose(tab, lin, atol=1e-12)  # the same exact propagation
    cal = ProtocolSeries(1.0, 0.1, R.from_callable(lambda t: np.exp(-t / 0.2), tau=0.2), 801,
                         callable_horizon=2.0, callable_samples=2001).reaction_force(T)
    ex = reaction_force_protocol(T, 1.0, 0.2, 0.1, R.exponential(0.2), modes=801)
    # callable tabulated on 2001 points over [0, 2]: h = 1e-3, error ~ h^2 f''/8 |F0|
    np.testing.assert_allclose(cal, ex, atol=1e-4)


def test_slow_release_never_jumps_certified():
    r = jump_protocol(1.0, 3.0, 0.1, "linear")
    assert not r.jumped and r.certified and r.success


def test_protocol_shape_equals_modal_shape_for_the_exponential_release():
    """ProtocolSeries.shape (SI eq:Z, any f) vs ModalSeries.shape: the two modal codes."""
    from lamsa.core.shell.modal import ModalSeries, ShellParameters
    from lamsa.core.shell.protocols import shape_protocol

    X = np.linspace(0.0, 1.0, 41)
    T = np.array([0.0, 0.01, 0.05, 0.2])
    a = shape_protocol(X, T, 10.0, 0.02, 0.3, "exponential", modes=201)
    b = ModalSeries(ShellParameters(10.0, 0.02, 0.3), 201).shape(X, T)
    # same sum, two implementations of g_n: agree to rounding (2.8e-17 measured)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-13)


@pytest.mark.parametrize("name", ["linear", "cosine"])
def test_protocol_shape_matches_method_of_lines(name):
    """Z(X, T) of ProtocolSeries.shape vs the independent method-of-lines solver (eq:Z)."""
    from lamsa.core.shell.numerical import solve_mol
    from lamsa.core.shell.protocols import shape_protocol
    from lamsa.core.shell.statics import static_shape

    p = R.get_protocol(name, 0.1)
    X = np.linspace(0.0, 1.0, 41)
    sol = solve_mol(1.0, 0.1, 0.1, protocol=p, t_end=0.4, n_grid=64)
    for t in (0.05, 0.3):
        z = shape_protocol(X, [t], 1.0, 0.1, 0.1, p, modes=401)[0]
        # the shape converges fast in both methods (1.4e-10 measured at T = 0.05)
        np.testing.assert_allclose(z, sol.shape(X, t), rtol=0, atol=1e-8)
    # latched at T = 0: the static shape SI eq:Z0 (series tail ~ 1/N^3 of the point load)
    z0 = shape_protocol(X, [0.0], 1.0, 0.1, 0.1, p, modes=401)[0]
    np.testing.assert_allclose(z0, static_shape(X, 1.0), rtol=0, atol=1e-8)


def test_piece_states_cache_gives_the_uncached_numbers():
    """The states at the pieces' starts are kept per table (lamsa.core.oscillator._STATES):
    a warm call returns exactly what a cold one computes, for both loops."""
    from lamsa.core import oscillator as O

    rng = np.random.default_rng(3)
    ts = np.cumsum(rng.uniform(1e-3, 1e-2, 300))
    ts[0] = 0.0
    fs = np.clip(1.0 - ts / ts[-1] + 0.01 * rng.standard_normal(ts.size), 0.0, 1.0)
    fs[0] = 1.0
    prot = R.tabulated(ts, fs)
    k = (np.arange(1, 41) * np.pi) ** 4
    T = np.linspace(0.0, ts[-1] * 1.2, 57)
    for compiled in (True, False):
        O.COMPILED_PIECES = compiled
        try:
            O._STATES.clear()
            cold = protocol_response(prot, k, 0.3, T)
            warm = protocol_response(prot, k, 0.3, T)
        finally:
            O.COMPILED_PIECES = True
        for a, b in zip(cold, warm):
            np.testing.assert_array_equal(a, b)  # the same arrays: bit for bit
    assert all(not a.flags.writeable for pair in O._STATES.values() for a in pair)


def test_search_budget_answers_undetermined():
    # issue 17: a replayed force table could be searched for minutes; with max_evals the
    # search stops there and says so (not a no-jump, not a lift-off).  H = 0 and a light
    # shell: no certificate, the search runs to t_max = 100 (~29 000 evaluations)
    from lamsa.core.shell.jump import STATUS_UNDETERMINED
    from lamsa.core.shell.protocols import jump_protocol

    T = np.linspace(0.0, 1.5, 400)
    prot = R.tabulated(T, np.exp(-T / 0.3))
    cut = jump_protocol(0.5, prot.tau, 0.0, prot, -1, 201, max_evals=2000, t_max=100.0)
    assert not cut.jumped and cut.status == STATUS_UNDETERMINED and "budget" in cut.message
    # checked per block of first_zero (512 samples and their bisections)
    assert cut.n_evaluations < 2000 + 2 * 512
    # a budget above the search's own count changes nothing
    full = jump_protocol(10.0, prot.tau, 0.1, prot, -1, 201)
    same = jump_protocol(10.0, prot.tau, 0.1, prot, -1, 201, max_evals=10 * full.n_evaluations)
    assert same.t_jump == full.t_jump and same.message == full.message


def test_tabulated_table_is_cached_and_equal_to_the_samples():
    T = np.linspace(0.0, 1.0, 50)
    prot = R.tabulated(T, 1.0 - T)
    ts, fs = prot.table
    assert prot.table[0] is ts and not ts.flags.writeable
    assert np.array_equal(ts, np.asarray(prot.samples[0])) and np.array_equal(
        fs, np.asarray(prot.samples[1]))
