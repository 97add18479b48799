"""Small grids point by point (issue 20, cold start): lamsa.sweep.solve_chunk_points, which
solves each point with the numba-free jump(), against the column solver (solve_chunk /
solve_column), a separately written method: the same jumped and certified flags, T_jump
inside both certified brackets, the efficiency within what the brackets allow."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lamsa.core.shell.modal import ModalSeries, ShellParameters
from lamsa.sweep import (
    SMALL_GRID_COST_S,
    SMALL_GRID_POINTS,
    small_grid_cost,
    solve_chunk,
    solve_chunk_points,
    sweep_arrays,
)

VARS = ("jumped", "t_jump", "t_jump_error", "efficiency_percent", "margin", "certified",
        "fallback", "t_jump_over_T1")


def _velocity_slope(beta, tau, H, t):
    """|dV/dT| / |V| at t (central difference of the modal V), for the efficiency tolerance."""
    s = ModalSeries(ShellParameters(beta, tau, H), 201)
    d = 1e-6 * max(t, 1e-3)
    v = s.com_velocity(np.array([t - d, t, t + d]))
    return abs(v[2] - v[0]) / (2 * d) / max(abs(v[1]), 1e-300)


def _agree(small, cols, beta, taus, H):
    """Assert the point-by-point chunk ``small`` agrees with the column chunk ``cols``."""
    assert np.array_equal(small["certified"], cols["certified"])
    assert np.array_equal(small["jumped"], cols["jumped"])
    assert not small["fallback"].any()
    for i, b in enumerate(beta):
        for k, tau in enumerate(taus):
            if not small["jumped"][i, k]:
                assert math.isnan(small["t_jump"][i, k]) and small["efficiency_percent"][i, k] == 0
                continue
            e_s, e_c = small["t_jump_error"][i, k], cols["t_jump_error"][i, k]
            dt = abs(small["t_jump"][i, k] - cols["t_jump"][i, k])
            # both T_jump carry certified error bounds (the root of the full series lies in
            # both): they must overlap; 1e-13 for the rounding of the two brackets' ends
            assert dt <= e_s + e_c + 1e-13, (b, tau, H, dt, e_s, e_c)
            # efficiency 100 V^2/(2 E0): relative change 2 |V'/V| dt over the brackets,
            # plus 1e-9 relative for the two velocity sums' rounding (different code paths)
            eff = cols["efficiency_percent"][i, k]
            tol = 2 * _velocity_slope(float(b), float(tau), H, cols["t_jump"][i, k]) * (
                e_s + e_c) * eff
            assert abs(small["efficiency_percent"][i, k] - eff) <= tol + 1e-9 * (eff + 1e-12)
    # T_jump/T1 is the same function of T_jump on both paths
    assert np.array_equal(np.isnan(small["t_jump_over_T1"]), np.isnan(cols["t_jump_over_T1"]))


@pytest.mark.parametrize("beta,taus,H", [
    ([1.0, 10.0], [0.01, 0.1], 0.1),          # the grid of the cold-start goal
    ([0.15, 0.3, 2.0, 30.0], [0.05], 0.0),   # no-jumps (small beta) and H = 0
    ([0.5, 5.0], [0.3, 1.5], 1.0),            # strong damping, slow release
])
def test_small_chunk_matches_columns_fixed(beta, taus, H):
    small = solve_chunk_points(beta, taus, H)
    cols = solve_chunk(beta, taus, H)
    assert not cols["fallback"].any()  # the reference is the column solver itself
    _agree(small, cols, np.asarray(beta), np.asarray(taus), H)


@settings(max_examples=12, deadline=None, database=None)
@given(beta=st.floats(0.1, 50.0), tau=st.floats(3e-3, 3.0),
       H=st.sampled_from([0.0, 0.01, 0.1, 1.0]))
@example(beta=0.552, tau=0.3414, H=0.01)  # a no-jump with R within 1e-3 of zero
@example(beta=0.308, tau=0.00481, H=1.0)  # near the phase boundary of its column
def test_small_chunk_matches_columns_random(beta, tau, H):
    # log-uniform in effect: hypothesis shrinks toward the ends, which are the hard cases
    small = solve_chunk_points([beta], [tau], H)
    cols = solve_chunk([beta], [tau], H)
    if small["fallback"].any() or cols["fallback"].any():
        # a chunk jump() could not certify tightly went to the columns (identical then)
        return
    _agree(small, cols, np.array([beta]), np.array([tau]), H)


def test_small_chunk_hands_a_loose_point_to_the_columns():
    # t_rtol 1e-12 is tighter than jump()'s certified T_jump bound (~1e-8 here): the chunk
    # must come from the column solver, bit for bit
    small = solve_chunk_points([1.0, 10.0], [0.1], 0.1, t_rtol=1e-12)
    cols = solve_chunk([1.0, 10.0], [0.1], 0.1, t_rtol=1e-12)
    for v in VARS + ("n_modes",):
        np.testing.assert_array_equal(small[v], cols[v])


def test_small_grid_cost_limits():
    assert small_grid_cost([1.0, 10.0], [0.01, 0.1], [0.1]) <= SMALL_GRID_COST_S
    n = int(math.isqrt(SMALL_GRID_POINTS)) + 1
    assert small_grid_cost(np.linspace(1, 2, n), np.linspace(0.1, 1, n), [0.1]) == math.inf
    assert small_grid_cost([1.0], [0.0], [0.1]) == math.inf  # tau = 0: the column's fallback
    assert small_grid_cost([1.0], [0.1], [20.0]) == math.inf  # over-damped first mode
    # many modes (tau 1e-3: ~6000 each) price a 16-point grid over the budget
    full = small_grid_cost(np.linspace(1, 2, 4), np.geomspace(1e-3, 2e-3, 4), [0.1])
    assert full > SMALL_GRID_COST_S
    part = small_grid_cost(np.linspace(1, 2, 4), np.geomspace(1e-3, 2e-3, 4), [0.1],
                           stop_above=SMALL_GRID_COST_S)
    assert SMALL_GRID_COST_S < part < full  # stopped counting once over the budget


def test_sweep_small_grid_equals_column_sweep(tmp_path):
    a = sweep_arrays([1.0, 10.0], [0.01, 0.1], [0.0, 0.1], output=tmp_path / "a.nc")
    b = sweep_arrays([1.0, 10.0], [0.01, 0.1], [0.0, 0.1], small_grid=False)
    assert a.attrs["method"].startswith("lamsa.core.shell.jump.jump point by point")
    assert b.attrs["method"].startswith("certified first passage")
    for h, H in enumerate([0.0, 0.1]):
        _agree({k: a[k][h] for k in VARS}, {k: b[k][h] for k in VARS},
               np.array([1.0, 10.0]), np.array([0.01, 0.1]), H)
    assert a["chunk_done"].all() and a.attrs["complete"] == 1
    assert (tmp_path / "a.nc").is_file()
