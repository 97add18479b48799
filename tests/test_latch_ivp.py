"""The compiled DOP853 of the shell's latch contact (lamsa.core.latch_ivp, issue 20)
against scipy's solve_ivp on the same runs: fixed cases (every event and unlatching
kind, both geometries, all three motors) and random latches."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lamsa.core import latch as C
from lamsa.core import latch_ivp as ivp
from lamsa.latch import make_body, make_latch

# Both paths are DOP853 at the shell's rtol 1e-8 with the same step control, but the
# error estimate is a small difference of stage sums ~1e5 (the stiff modes), so the
# summation order (loops here, BLAS there) moves it by ~1e-6 relative and the step
# sequences drift apart after the first rejected step; the runs then agree to the
# method's own global error, mostly ~1e-11
# (measured: 2.6e-8 relative in the take-off velocity at F = 3.47, R = 1, where each is
# within 3e-8 of an rtol 1e-11 reference).  1e-6 leaves a margin of ~40 over that.
RTOL_PATHS = 1e-6

FIXED = [
    # (geometry, latch kwargs): zone-map points (edge, separation), a stuck latch, a
    # heavy and a light latch, the circle, a constant motor, a given latch speed
    # (infinite mass: no stop event), a runway, a start on the curve
    ("parabolic", dict(motor_force=0.3, latch_radius=0.05)),
    ("parabolic", dict(motor_force=2.0, latch_radius=0.1)),
    ("parabolic", dict(motor_force=10.0, latch_radius=1.0)),
    ("parabolic", dict(motor_force=0.05, latch_radius=0.01)),
    pytest.param("parabolic", dict(motor_force=1.0, latch_radius=0.3, latch_mass=5.0),
                 marks=pytest.mark.slow),  # ~7 s: a heavy latch, a long contact
    ("circular", dict(motor_force=1.5, latch_radius=0.2)),
    ("parabolic", dict(motor_force=0.8, latch_radius=0.2, motor="constant")),
    ("parabolic", dict(latch_speed=2.0, latch_radius=0.2, latch_mass=math.inf)),
    ("parabolic", dict(motor_force=1.0, latch_radius=0.1, runway=0.05)),
    ("circular", dict(motor_force=3.0, latch_radius=0.1, contact_start=0.02)),
]


def _both(body, lt, dt=1e-2):
    out = []
    for compiled in (False, True):
        C.COMPILED_SHELL_CONTACT = compiled
        try:
            out.append(C.simulate(body, lt, dt=dt))
        finally:
            C.COMPILED_SHELL_CONTACT = True
    return out


def _same(a, b):
    assert (a.status, a.unlatch_reason, a.stuck) == (b.status, b.unlatch_reason, b.stuck), \
        (a.message, b.message)
    got = np.array([b.takeoff_velocity, b.T_jump, b.unlatch_time, b.efficiency,
                    b.metrics["peak_power"], b.metrics["peak_acceleration"]])
    ref = np.array([a.takeoff_velocity, a.T_jump, a.unlatch_time, a.efficiency,
                    a.metrics["peak_power"], a.metrics["peak_acceleration"]])
    np.testing.assert_allclose(got, ref, rtol=RTOL_PATHS, equal_nan=True)
    # the sampled histories too (the same output grid: the same sample count)
    assert a.T.size == b.T.size
    np.testing.assert_allclose(b.f, a.f, rtol=RTOL_PATHS, atol=RTOL_PATHS)
    np.testing.assert_allclose(b.velocity, a.velocity, rtol=RTOL_PATHS, atol=RTOL_PATHS)


@pytest.mark.parametrize("geometry,kw", FIXED)
def test_compiled_contact_equals_solve_ivp_fixed(geometry, kw):
    body = make_body("shell")
    a, b = _both(body, make_latch(geometry, **kw))
    _same(a, b)


@pytest.mark.parametrize("seed,n", [(20, 3), pytest.param(21, 12, marks=pytest.mark.slow)])
def test_compiled_contact_equals_solve_ivp_random(seed, n):
    rng = np.random.default_rng(seed)
    statuses = set()
    for _ in range(n):
        geometry = ("parabolic", "circular")[rng.integers(2)]
        lt = make_latch(geometry, friction=float(rng.uniform(0.0, 0.3)),
                        motor_force=float(np.exp(rng.uniform(np.log(0.2), np.log(10)))),
                        motor_speed=float(rng.uniform(0.5, 3.0)),
                        latch_radius=float(np.exp(rng.uniform(np.log(0.02), 0.0))),
                        latch_mass=float(np.exp(rng.uniform(-1.0, 1.5))))
        body = make_body("shell", beta=float(rng.uniform(0.5, 5.0)),
                         damping=float(rng.uniform(0.0, 0.5)))
        a, b = _both(body, lt)
        _same(a, b)
        statuses.add(a.status)
    assert "jumped" in statuses


def test_dense_output_and_event_of_one_segment():
    """One contact segment: the event state and the dense output at random times equal
    solve_ivp's (the same method, RTOL_PATHS as above)."""
    from scipy.integrate import solve_ivp

    body = make_body("shell")
    lt = make_latch("parabolic", motor_force=2.0, latch_radius=0.1)
    cx = C._Contact(body, lt)
    nd = body.n_modes
    y = np.concatenate([np.ones(nd), np.zeros(nd), [0.0, 0.0, 0, 0, 0]])
    evs, names = cx.events()
    ref = solve_ivp(cx.rhs, (0.0, 50.0), y, method="DOP853", rtol=C._SHELL_RTOL,
                    atol=C._ATOL, events=evs, dense_output=True)
    status, ev, sol, t_end, y_end, nfev = ivp.shell_contact_ivp(
        cx, 0.0, 50.0, y, C._SHELL_RTOL, C._ATOL, C.MAX_RHS_EVALUATIONS)
    assert ref.status == 1 and status == ivp.EVENT
    hit = [nm for nm, te in zip(names, ref.t_events) if te.size]
    code = {ivp.EV_STOP: "stop", ivp.EV_EDGE: "edge", ivp.EV_SEPARATION: "separation",
            ivp.EV_LIFTOFF: "liftoff"}
    assert hit == [code[ev]]
    te = ref.t_events[names.index(hit[0])][0]
    assert t_end == pytest.approx(te, rel=RTOL_PATHS)
    scale = np.abs(ref.y_events[names.index(hit[0])][0]) + 1e-6  # O(1) states; X ~ 0.1
    assert np.all(np.abs(y_end - ref.y_events[names.index(hit[0])][0]) <= RTOL_PATHS * scale)
    tt = np.sort(np.random.default_rng(1).uniform(0.0, t_end, 25))
    np.testing.assert_allclose(sol(tt), ref.sol(tt), rtol=RTOL_PATHS, atol=RTOL_PATHS)
    np.testing.assert_allclose(sol(tt[3]), ref.sol(tt[3]), rtol=RTOL_PATHS, atol=RTOL_PATHS)
    # the evaluations are counted per step as on the solve_ivp path (its count: the rhs
    # calls), but the step sequences are not identical: the error estimate is a small
    # difference of stage sums ~1e5, so the summation order moves it by ~1e-6 relative,
    # and after the first rejected step the two take slightly different steps (here 517
    # against 553 steps); the budget in evaluations means the same within 10 %
    assert abs(nfev - cx.nfev) <= 0.1 * cx.nfev
