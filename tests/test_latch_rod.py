"""The latch coupled to the non-linear rod (beyond the paper; docs/latch.md section 3):
lamsa.core.latch_rod, through lamsa.core.latch.simulate and lamsa.latch."""

import math

import numpy as np
import pytest

from lamsa.core import latch as C
from lamsa.core.latch_rod import rod_body
from lamsa.core.release import tabulated
from lamsa.core.rod import default_time_step, nonlinear_jump
from lamsa.latch import make_latch, run_latch, to_record


def _ledger_residual(run):
    """max |W_motor - (dKE_latch + friction + dE_body + damping)| over the samples."""
    led = run.ledger
    d = lambda a: a - a[0]  # noqa: E731
    rhs = d(led["latch_kinetic_energy"]) + d(led["friction_loss"]) + d(led["body_energy"]) \
        + d(led["damping_loss"])
    return float(np.max(np.abs(d(led["motor_work"]) - rhs)))


# ----------------------------------------------------------------- small K: the shell
def test_rod_coupled_tends_to_shell_coupled_at_small_curvature():
    """K = 0.05: the rod is the linear shell up to O(K^2) (docs/nonlinear.md); the latch
    coupled to either must give the same release and jump, the rod's error falling with N."""
    lt = make_latch("parabolic")  # the defaults: M = 1, mu = 0.1, F = 1, V_max = 1, R = 0.1
    shell = C.simulate(C.shell_body(1.0, 0.1, 7), lt, dt=1e-3)
    errs = {}
    for N in (16, 64):
        rod = C.simulate(rod_body(1.0, 0.1, 0.05, N), lt, dt=1e-3)
        assert rod.status == shell.status == "jumped"
        assert rod.unlatch_reason == shell.unlatch_reason == "separation"
        errs[N] = max(abs(rod.T_jump / shell.T_jump - 1),
                      abs(rod.takeoff_velocity / shell.takeoff_velocity - 1))
        if N == 64:
            # 2e-3: the rod's own discretisation error at N = 64 (first order in 1/N,
            # docs/nonlinear.md; measured 5e-4 in T_jump and 7e-4 in V with a prescribed
            # cosine release of the same tau against the shell) plus the unlatching time
            # resolved to the rod's step 0.2/N^2 = 4.9e-5 (2.2e-4 of T_u); measured
            # here: 1.2e-4 (T_jump), 4.5e-4 (V), 1.6e-4 (T_u)
            tol = 2e-3
            assert rod.unlatch_time == pytest.approx(shell.unlatch_time, rel=tol)
            assert rod.T_jump == pytest.approx(shell.T_jump, rel=tol)
            assert rod.takeoff_velocity == pytest.approx(shell.takeoff_velocity, rel=tol)
            assert rod.efficiency == pytest.approx(shell.efficiency, rel=2 * tol)  # ~ V^2
            for key in ("peak_power", "peak_kinetic_energy", "peak_acceleration"):
                # peaks of sampled series (rod: V' by central differences at its step)
                assert rod.metrics[key] == pytest.approx(shell.metrics[key], rel=5e-3), key
            # the latch force histories agree sample by sample (same output grid)
            fr = np.interp(shell.T, rod.T, rod.f)
            upto = shell.T < shell.unlatch_time
            # 5e-3 of F0: the unlatching edge of f is steep (|f'| ~ 10) and the rod's
            # samples sit on its own step grid (interpolation) + the 1/N error
            assert np.max(np.abs(fr[upto] - shell.f[upto])) < 5e-3
    assert errs[64] < 0.25 * errs[16]  # converging in N (first order or better)


def test_rod_infinitely_fast_latch_is_the_instantaneous_release():
    """V0 = 1e3 on a curved surface: the contact force would be tensile in the first step, so
    the latch lets go at T = 0 and the rod jumps as under the step release (SI
    eq:relaxation, tau = 0) of lamsa.core.rod.nonlinear_jump."""
    lt = make_latch("parabolic", latch_mass=math.inf, latch_speed=1e3, friction=0.0)
    run = C.simulate(rod_body(1.0, 0.1, 1.0, 64), lt, dt=1e-3)
    assert run.unlatch_time == 0.0 and run.status == "jumped"
    ref = nonlinear_jump(1.0, 1.0, 0.0, 0.1, "step", 64, dt=default_time_step(64, 0.0),
                         flight=False)
    # 5e-4: the step protocol still pushes in the first half kick (f(0) = 1, an impulse
    # F_h dt/2 ~ 1.3e-4 of the take-off momentum), the latch is gone at 0+; measured
    # 1.1e-4 (T_jump), 1.7e-5 (V)
    assert run.T_jump == pytest.approx(ref.t_jump, rel=5e-4)
    assert run.takeoff_velocity == pytest.approx(ref.takeoff_velocity, rel=5e-4)


# ----------------------------------------------------------------- energy ledger
@pytest.mark.parametrize("kind,R,mu,motor", [("parabolic", 0.1, 0.1, ("linear", 1.0, 1.0)),
                                              ("circular", 0.3, 0.3, ("linear", 2.0, 0.5)),
                                              ("parabolic", 0.2, 0.0, ("constant", 0.5, None))])
def test_rod_energy_ledger_closes(kind, R, mu, motor):
    """Motor work = latch kinetic energy + friction loss + body energy + damping loss, and
    the friction loss equals its integral mu F V (1 + p^2)/(1 + mu p) over the samples."""
    mk, F, V = motor
    lt = make_latch(kind, latch_radius=R, friction=mu, motor_force=F,
                    motor_speed=V if V else math.inf, motor=mk)
    res = {}
    for N in (16, 32):
        body = rod_body(1.0, 0.1, 1.0, N)
        run = C.simulate(body, lt, dt=1e-3)
        assert run.status == "jumped"
        res[N] = _ledger_residual(run) / body.stored_energy
    # the residual is RATTLE's own energy error, O(dt^2) with dt = 0.2/N^2: a doubling of N
    # divides it by 16 (measured 15.9-16.4 on four latches); > 12 leaves room for the
    # higher-order terms.  The contact's work is booked with the same multipliers on
    # body, latch and friction (docs/latch.md), so nothing else is left
    assert res[16] / res[32] > 12
    # 3e-6 of E0 at N = 32 (dt = 2e-4): measured 3.6e-7 - 1.5e-6 on four latches
    assert res[32] < 3e-6
    # independent: the friction loss from the sampled force, latch speed and slope
    c = run.T <= run.unlatch_time
    p = np.asarray(lt.geometry.slope(run.X[c]))
    pf = C.friction_power(run.f[c] * body.hold, p, mu, run.V_latch[c])
    integ = float(np.trapezoid(pf, run.T[c]))
    booked = float(run.ledger["friction_loss"][c][-1])
    # 2e-3 relative: the trapezoidal rule on the output grid (dt = 1e-3) against the
    # rod-step quadrature of the kernel; f changes over ~0.2.  abs 1e-6 E0: the kernel books
    # the contact's discrete dissipation 1/2 (lam + mu) dY - 1/2 (lam q_old + mu q_new) dX,
    # which without friction is (lam - mu)(p_old - p_new) dX/4 per step, O(dt) in all
    # (measured 1.3e-7 at mu = 0, N = 32)
    assert booked == pytest.approx(integ, rel=2e-3, abs=1e-6 * body.stored_energy)


# ----------------------------------------------------------------- prescribed latch path
@pytest.mark.parametrize("kind,V0,why,tol", [
    # separation: it falls between two rod steps; the run's last half kick used the
    # velocity multiplier and the step from t_n is free, the replay applies f(t_n) =
    # max((lam_n + mu_n)/2, 0) in both half kicks: an impulse mismatch ~ f_n F_h dt with
    # f_n <= |f'| dt (the circle's force falls steeply); measured 9.4e-6
    ("circular", 0.5, "separation", 5e-5),
    # the edge: f drops from ~0.43 to 0 within one rod step; the replay's drop is
    # linear over that step, the run's at its start: O(F dt) impulse, 9e-5 measured
    ("parabolic", 0.5, "edge", 3e-4),
])
def test_rod_prescribed_latch_path_reproduces_the_prescribed_protocol_jump(kind, V0, why, tol):
    """An infinitely heavy latch moves along X = V0 T (a prescribed path): the rod's centre
    follows the surface exactly, and the force it produced, replayed as a prescribed
    protocol through lamsa.core.rod.nonlinear_jump, gives the same jump."""
    lt = make_latch(kind, latch_mass=math.inf, latch_speed=V0, friction=0.0)
    body = rod_body(1.0, 0.1, 1.0, 64)
    run = C.simulate(body, lt, dt=1e-3)
    assert run.status == "jumped" and run.unlatch_reason == why
    c = run.T < run.unlatch_time
    assert np.allclose(run.X[c], V0 * run.T[c], rtol=1e-12, atol=1e-14)  # prescribed
    # the contact holds: centre height = y_L(X) (Newton tolerance 1e-12 ds)
    assert np.max(np.abs(run.rise[c] - lt.geometry.height(run.X[c]))) < 1e-11
    ts, fs, h = run.fine_force
    ts, fs = np.r_[ts, ts[-1] + 1e-12], np.r_[fs, 0.0]
    fs[0] = 1.0
    ref = nonlinear_jump(1.0, 1.0, 0.0, 0.1, tabulated(ts, fs), 64,
                         dt=default_time_step(64, 0.0), t_max=2.0, flight=False)
    assert ref.jumped
    assert run.T_jump == pytest.approx(ref.t_jump, rel=tol)
    assert run.takeoff_velocity == pytest.approx(ref.takeoff_velocity, rel=tol)


def test_rod_replay_in_run_latch_matches_the_coupled_jump():
    res = run_latch(rod_body(10.0, 0.1, 1.0, 32), make_latch("parabolic"), dt=1e-3)
    rec = to_record(res)
    for key in ("takeoff_time", "takeoff_velocity", "peak_power", "peak_kinetic_energy",
                "peak_acceleration", "unlatch_time", "stuck", "efficiency_percent"):
        assert key in rec
    cmp = rec["prescribed_comparison"]
    # smooth separation: the replay equals the run to ~1e-6 (see the test above)
    assert cmp["replayed_force"]["takeoff_time"] == pytest.approx(rec["takeoff_time"], rel=1e-5)
    assert rec["effective_release"]["best"] in ("cosine", "linear", "exponential")


# ----------------------------------------------------------------- stuck latch
def test_rod_stuck_boundary_matches_closed_form():
    """Resting on the curve with slope p0: stuck iff F <= (mu - p0)/(1 + mu p0)."""
    body = rod_body(1.0, 0.1, 1.0, 16)
    R, mu, x0 = 0.2, 0.5, 0.06
    thr = (mu - 0.3) / (1 + mu * 0.3)
    for F, stuck in [(0.999 * thr, True), (1.001 * thr, False)]:
        lt = C.Latch(C.LatchGeometry("parabolic", R, start=x0), C.Motor("constant", F), 1.0, mu)
        run = C.simulate(body, lt, dt=1e-2, t_max=0.05)
        assert run.stuck is stuck
        if not stuck:
            assert run.V_latch[-1] > 0


def test_rod_coasting_latch_stops_and_is_stuck():
    lt = C.Latch(C.LatchGeometry("parabolic", 0.5, width=0.1), C.Motor("speed", 0.0, 0.05),
                 1.0, 0.5)
    run = C.simulate(rod_body(1.0, 0.1, 1.0, 16), lt, dt=1e-3)
    assert run.stuck and run.status == "stuck" and "static friction holds" in run.reason
    assert run.V_latch[-1] == 0.0


def test_rod_body_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="segments"):
        rod_body(1.0, 0.1, 1.0, 7)
    with pytest.raises(ValueError, match="curvature"):
        rod_body(1.0, 0.1, 7.0, 16)
