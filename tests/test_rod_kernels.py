"""The step kernel of the non-linear rod after the issue-20 speed work.

Two changes alter rounding-level digits, each checked here against a second method: the
two-ended tridiagonal solve (against a dense LU solve) and the Newton predictor of the
position multipliers (against the cold start from zero that the kernel used before).
"""

import numpy as np
import pytest

from lamsa.core import rod
from lamsa.core import rod_kernels as k


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 10, 66, 67, 130])
def test_twisted_tridiagonal_solve_equals_dense_solve(n):
    rng = np.random.default_rng(n)
    a, c = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    b = -(np.abs(a) + np.abs(c) + rng.uniform(0.1, 1, n))  # diagonally dominant, as RATTLE's
    d = rng.uniform(-1, 1, n)
    a[0] = c[-1] = 0.0
    A = np.diag(b) + np.diag(a[1:], -1) + np.diag(c[:-1], 1)
    want = np.linalg.solve(A, d)
    got, cp, dp = np.empty(n), np.empty(n), np.empty(n)
    k._tridiag_twisted(a, b, c, d, got, cp, dp)
    # both backward stable on a diagonally dominant system (condition number < 20):
    # rounding of a few ulps per row, 1e-13 relative leaves a wide margin
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * np.max(np.abs(want)))


@pytest.mark.parametrize("K,tau,H", [(3.0, 0.05, 0.1), (0.05, 0.005, 0.3), (6.0, 0.5, 0.0)])
def test_newton_predictor_agrees_with_cold_start(K, tau, H):
    """The position Newton from the extrapolated multipliers (one solve per step) against
    the start from zero of every step (two solves): both converge to the Newton tolerance."""
    N, beta = 32, 10.0
    st = rod.latched_state(K, beta, N)
    _, m, kap, B, Hn = rod._profile_arrays(N, K, H)
    dt = rod.default_time_step(N, tau)
    steps = int(1.0 / dt)
    fv = np.exp(-dt * np.arange(steps + 1) / tau)
    runs = []
    for count in (-1.0, 0.0):  # -1: predictor off
        x, z, vx, vz = st.x.copy(), st.z.copy(), np.zeros(N + 1), np.zeros(N + 1)
        hist = np.zeros(2 * N + 5)
        hist[0] = count
        runs.append(k.integrate(x, z, vx, vz, m, 1 / N, kap, B, K / beta, Hn, dt, fv,
                                st.latch_force, N // 2, True, steps, 0, np.nan, np.nan,
                                rod._NEWTON_TOL, 0, False, 0, hist))
    cold, warm = runs
    assert cold[1] == warm[1] == 1 and cold[0] == warm[0]  # lift-off at the same step
    n = cold[0]
    R = [np.minimum(r[2][:n, 0], r[2][:n, 1]) for r in runs]
    # the reaction is the contact multiplier, fixed only to the Newton tolerance (1e-12 of
    # ds^2 on the end height) divided by (dt^2/2)/m_0: ~1e-7 of max |R| at K = 0.05 (measured
    # 3e-7 at N = 64, 2e-11 at K = 3); 1e-5 leaves a factor 30
    assert np.max(np.abs(R[0] - R[1])) <= 1e-5 * np.max(np.abs(R[0]))
    # the motion itself (V_com) to ~1e-11 relative (measured <= 8e-12 over these cases)
    V = [r[2][:n, 2] for r in runs]
    assert np.max(np.abs(V[0] - V[1])) <= 1e-9 * np.max(np.abs(V[0]))


def test_turning_angle_equals_atan2_to_rounding():
    """The joints' turning angle: a Taylor series of atan for |y| <= x/8 (beyond the
    paper; rod_kernels._turn), math.atan2 elsewhere."""
    import math

    from numba import njit

    turn = njit(lambda y, x: k._turn(y, x))
    rng = np.random.default_rng(0)
    t = np.concatenate([rng.uniform(-0.125, 0.125, 20000), rng.uniform(-1e-6, 1e-6, 2000),
                        [0.0, -0.0, 0.125, -0.125, 1e-300]])
    x = rng.uniform(1e-5, 1.0, t.size)
    for yi, xi in zip(t * x, x):
        want = math.atan2(yi, xi)
        # series truncated at t^17 (< 3e-17 relative) plus the rounding of ~10 operations:
        # measured <= 1.01 ulp; 2 ulp (4.5e-16 relative) is the bound asserted
        assert abs(turn(yi, xi) - want) <= 4.5e-16 * abs(want)
    for yi, xi in ((1.0, 1.0), (0.2, 1.0), (-3.0, 1.0), (0.1, -1.0), (1.0, 0.0)):
        assert turn(yi, xi) == math.atan2(yi, xi)  # outside the series' range: atan2 itself
