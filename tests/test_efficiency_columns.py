"""The fast efficiency path (lamsa.core.shell.efficiency_columns) against the old jump() path.

Two separately written solvers: the column solver's certified first passage of S
(sweep_kernels) and jump()'s certified lift-off (liftoff.first_zero).  Every comparison
is within the certified error bounds the two report.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lamsa.core.shell import efficiency as eff
from lamsa.core.shell.efficiency_columns import column_points, efficiency_curves
from lamsa.core.shell.modal import com_velocity
from lamsa.core.shell.statics import stored_energy

H_SI = 0.1  # the damping of SI fig:pessimal


def _efficiency_bound(beta, tau, H, sign, pa, pb):
    """How far apart two certified efficiencies at one point may lie.

    E = 100 V(T_jump)^2/(2 E0): both T_jump lie within their certified brackets, so the
    two E differ by at most |dE/dT| (err_a + err_b) (dE/dT from the modal V by a central
    difference; doubled, since E is evaluated at two different T inside the brackets),
    plus the truncation of V: both series are truncated at 1e-6 relative on R, which
    moves V, and so E, by ~1e-6 relative; 1e-5 relative leaves a factor 10."""
    T = 0.5 * (pa.t_jump + pb.t_jump)
    h = max(1e-7, 1e-5 * T)
    E0 = stored_energy(beta, sign)
    V = com_velocity(np.array([T - h, T + h]), beta, tau, H, sign, n_max=801)
    dE = abs(100.0 * (V[1] ** 2 - V[0] ** 2) / (2.0 * E0) / (2.0 * h))
    # floor 1e-12 %: a lift-off at T = 0 has V = 0 up to rounding (~1e-13), E ~ V^2
    return 2.0 * dE * (pa.t_jump_error + pb.t_jump_error) + 1e-5 * max(
        pa.efficiency_percent, pb.efficiency_percent) + 1e-12


def _assert_points_agree(beta, tau, H, sign, pa, pb):
    assert pa.jumped == pb.jumped, (beta, tau, H)
    if not pa.jumped:
        assert pa.efficiency_percent == pb.efficiency_percent == 0.0
        return
    # T_jump of the full series lies in both certified brackets
    assert abs(pa.t_jump - pb.t_jump) <= pa.t_jump_error + pb.t_jump_error, (beta, tau, H)
    assert abs(pa.efficiency_percent - pb.efficiency_percent) <= _efficiency_bound(
        beta, tau, H, sign, pa, pb), (beta, tau, H)
    # the take-off velocity carries the sign jump() gives it (where it is not rounding)
    if max(pa.efficiency_percent, pb.efficiency_percent) > 1e-9:
        assert math.copysign(1.0, pa.takeoff_velocity) == math.copysign(1.0, pb.takeoff_velocity)


@pytest.mark.parametrize("beta,tau,H,sign", [
    (10.0, 0.39969, H_SI, -1),   # just below the first pessimal release (k = 0)
    (10.0, 0.39970, H_SI, -1),   # just above it: the lift-off moved on by a period
    (1.0, 0.3138, H_SI, -1),
    (1.0, 0.01, 1.0, -1),
    (10.0, 2.9, H_SI, -1),       # beyond the phase boundary (2.852): no jump
    (3.0, 0.2, 2.0, 1),          # the other curvature sign: R(0) < 0, lift-off at T = 0
])
def test_column_points_equal_jump_points_at_fixed_points(beta, tau, H, sign):
    (pa,) = column_points(tau, H, [beta], sign)
    pb = eff.efficiency_point(beta, tau, H, sign)
    _assert_points_agree(beta, tau, H, sign, pa, pb)


def test_column_points_equal_jump_points_at_random_points():
    rng = np.random.default_rng(20)  # fixed seed: the same 10 points in every run
    beta = 10 ** rng.uniform(-0.5, 1.7, 10)
    tau = 10 ** rng.uniform(-2.5, 0.5, 10)
    H = 10 ** rng.uniform(-2, 1, 10)
    for b, t, h in zip(beta, tau, H):
        (pa,) = column_points(float(t), float(h), [float(b)])
        pb = eff.efficiency_point(float(b), float(t), float(h))
        _assert_points_agree(float(b), float(t), float(h), -1, pa, pb)


def test_one_column_serves_every_beta():
    # a column of several betas gives each beta what a column of that beta alone gives,
    # within the certified bounds (the mode count is the largest any beta needs)
    betas = [0.5, 1.0, 4.0, 10.0, 30.0]
    many = column_points(0.2, H_SI, betas)
    for b, pa in zip(betas, many):
        (pb,) = column_points(0.2, H_SI, [b])
        _assert_points_agree(b, 0.2, H_SI, -1, pa, pb)


@pytest.fixture(scope="module")
def both_paths():
    # a coarse start over three pessimal dips of beta = 10 and the first dips of beta = 1
    taus = np.linspace(0.3, 0.6, 4)
    fast = efficiency_curves([1.0, 10.0], H_SI, taus)
    old = [eff.efficiency_curve(b, H_SI, taus) for b in (1.0, 10.0)]
    return fast, old


def test_fast_curves_have_the_old_points(both_paths):
    fast, old = both_paths
    for a, b in zip(fast, old):
        assert a.beta == b.beta and a.status == b.status == 0
        # the refinement decides on the end points of an interval only: the same values
        # (within the certified bounds) give the same tau set
        np.testing.assert_array_equal(a.tau, b.tau)
        np.testing.assert_array_equal(a.jumped, b.jumped)
        assert a.n_evaluations == b.n_evaluations == a.tau.size
        assert [(d.tau_low, d.tau_high, d.kind) for d in a.discontinuities] == \
            [(d.tau_low, d.tau_high, d.kind) for d in b.discontinuities]


def test_fast_curves_values_within_certified_bounds(both_paths):
    fast, old = both_paths
    for a, b in zip(fast, old):
        for k, t in enumerate(a.tau):
            pa, pb = (eff.EfficiencyPoint(float(t), bool(c.jumped[k]), float(c.t_jump[k]),
                                          float(c.takeoff_velocity[k]),
                                          float(c.efficiency_percent[k]), bool(c.certified[k]),
                                          0, float(c.t_jump_error[k])) for c in (a, b))
            _assert_points_agree(a.beta, float(t), H_SI, -1, pa, pb)


def test_fast_curves_report_every_old_pessimal_tau(both_paths):
    fast, old = both_paths
    for a, b in zip(fast, old):
        pa = [m.tau for m in eff.find_pessimal(a)]
        pb = [m.tau for m in eff.find_pessimal(b)]
        assert len(pb) >= 1
        for t in pb:  # every pessimal tau of the old path, to 1e-4 in tau (the goal)
            assert min(abs(t - x) for x in pa) <= 1e-4


def test_no_refine_keeps_exactly_the_grid():
    taus = np.geomspace(0.01, 3.0, 10)
    off = {"efficiency_atol": math.inf, "log_efficiency_tol": math.inf,
           "t_jump_tol": math.inf, "tau_rtol": 1.0}
    (c,) = efficiency_curves([10.0], H_SI, taus, **off)
    np.testing.assert_array_equal(c.tau, taus)


def test_budget_runs_out_with_status_1():
    (c,) = efficiency_curves([10.0], H_SI, np.linspace(0.3, 0.9, 4), max_evaluations=6)
    assert c.status == 1 and "budget" in c.message
    assert c.tau.size <= 6


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="beta"):
        efficiency_curves([-1.0], H_SI, [0.1, 0.2])
    with pytest.raises(ValueError, match="tau"):
        efficiency_curves([1.0], H_SI, [-0.1, 0.2])
    with pytest.raises(ValueError, match="curvature_sign"):
        column_points(0.3, H_SI, [1.0], sign=2)


def test_compiled_setup_equals_solve_column_on_random_columns():
    # column_roots (modal set-up compiled, one stretch of the march) against solve_column
    # (ModalSeries in Python, the full march with certificates and fall-backs): wherever
    # column_roots answers, every beta lifts off in both and the T_jump agree within the
    # sum of the certified bracket widths
    from lamsa.core.shell.column_roots import column_roots
    from lamsa.core.shell.sweep_kernels import solve_column

    rng = np.random.default_rng(17)  # fixed seed: the same 40 columns in every run
    answered = 0
    for k in range(40):
        tau, H = 10 ** rng.uniform(-3, 1), 10 ** rng.uniform(-2, 1.2)
        betas = 10 ** rng.uniform(-0.9, 2, int(rng.integers(1, 4)))
        sign = 1 if k % 5 == 0 else -1
        fast = column_roots(tau, H, betas, sign)
        if fast is None:
            continue
        answered += 1
        tj, te, V, E = fast
        c = solve_column(tau, H, betas, sign)
        assert c.jumped.all() and c.certified.all(), (tau, H, betas)
        assert np.all(np.abs(tj - c.t_jump) <= te + c.t_jump_error), (tau, H, betas)
        # E from V(T_jump): the same T_jump to ~1e-10 of the bracket here, so E agrees to
        # 1e-9 relative, up to V ~ 1e-13 rounding where the lift-off is at T = 0 (abs 1e-20 %)
        np.testing.assert_allclose(E, c.efficiency_percent, rtol=1e-9, atol=1e-20)
    assert answered >= 15  # most random columns are plain lift-offs (measured: 30 of 40)


@pytest.mark.parametrize("beta,H", [(10.0, H_SI), (1.0, 2.0)])
def test_vectorised_scan_keeps_the_predicted_pessimal_taus(beta, H):
    # the scan of the re-derived eq:pessimal is vectorised; its roots are still polished
    # by the scalar minimum, so on the same brackets they are the same numbers
    for k in (0, 2):
        T = eff.pessimal_times(H, k)

        def fun(t, T=T):
            return eff._R1_min_near(T, beta, t, H, -1)

        def scan(ts, T=T):
            return eff._R1_min_near_many(T, beta, ts, H, -1)

        old = eff._roots_in_tau(fun, 1e-3, 3.0, n=60)
        new = eff._roots_in_tau(fun, 1e-3, 3.0, n=60, scan=scan)
        assert new == old


def test_cost_budget_stops_the_refinement():
    from lamsa.core.shell.efficiency_columns import CostBudget
    from lamsa.core.shell.efficiency_cost import column_cost

    taus = np.linspace(0.3, 0.9, 4)
    grid = sum(column_cost(float(t), H_SI, 1) for t in taus)
    budget = CostBudget(grid + 5 * column_cost(0.3, H_SI, 1))  # the grid and ~5 columns more
    (c,) = efficiency_curves([10.0], H_SI, taus, budget=budget)
    assert c.status == 1 and "cost budget" in c.message
    assert budget.spent <= budget.limit
    assert 4 < c.tau.size <= 4 + 6  # 5 columns and rounding of the per-column cost


def test_cost_model_is_pure_python_and_monotone_in_modes():
    # the CLI estimates a run's cost before numpy is imported: math only
    import lamsa.core.shell.efficiency_cost as ec

    src = open(ec.__file__).read()
    assert "import numpy" not in src and "numba" not in src
    # fewer modes are cheaper: the cost falls as tau grows from 1e-5 to 1 (then rises
    # slowly with the length of the march)
    costs = [ec.column_cost(t, H_SI, 2) for t in (1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)]
    assert costs == sorted(costs, reverse=True)
