"""The effective-release fit and the quantities derived from a latch run do not depend on
the output sampling step ``dt`` (beyond the paper; docs/latch.md section 5, "How the fit
samples the force")."""

import math

import numpy as np
import pytest

from lamsa.core import latch as C
from lamsa.core import release as REL
from lamsa.latch import fit_release, make_body, make_latch, run_latch, to_record

# The contact ODE is adaptive and never sees dt (the output grid only reads its dense
# output), so the force samples the fit uses are the same numbers at every dt, and so is the
# fit: only rounding could differ.  1e-9 is the fit's own resolution (bounded search with
# xatol 1e-10 on log tau) with room; it is far below the fit's accuracy against the exact
# force (1e-6, test below), so it checks that nothing sampled at dt leaks in (before the
# fix, dt = 5e-2 moved the shell's tau by 2.6e-3 and its residual by 41 %).
SAME_INPUT_RTOL = 1e-9
# Event times are roots polished to xtol 1e-13 (contact: the solver's event location on the
# same dense output; free phase: brentq on the exact modal propagation, stepped at
# min(dt, 5e-4) (shell) or min(dt, 0.05) (point mass), so the bracket changes with dt but
# not the root): 1e-9 relative leaves room for the velocity at a root moved by 1e-13.
EVENT_RTOL = 1e-9

CASES = [
    ("massspring", {}, 0.1),
    ("massspring", {}, 0.03),
    ("shell", {}, 0.1),
    ("shell", {}, 0.03),   # T_u = 0.105: dt = 5e-2 gives two output samples in contact
    ("rod", {"curvature": 0.05, "segments": 16}, 0.1),
]


@pytest.mark.parametrize("body,kw,R", CASES)
def test_fit_and_metrics_do_not_depend_on_the_output_dt(body, kw, R):
    b = make_body(body, **kw)
    lt = make_latch("parabolic", latch_radius=R)
    fine, coarse = (to_record(run_latch(b, lt, dt=dt)) for dt in (1e-3, 5e-2))
    assert fine["jumped"] and coarse["jumped"]
    ef, ec = fine["effective_release"], coarse["effective_release"]
    assert ef["best"] == ec["best"]
    for k in ef["fits"]:
        assert ec["fits"][k]["tau"] == pytest.approx(ef["fits"][k]["tau"],
                                                     rel=SAME_INPUT_RTOL)
        assert ec["fits"][k]["residual"] == pytest.approx(ef["fits"][k]["residual"],
                                                          rel=SAME_INPUT_RTOL)
    assert ec["window"] == pytest.approx(ef["window"], rel=EVENT_RTOL)
    # the peaks: on the dense samples (contact) and on a grid from the hand-over state to
    # the lift-off root (free phase), both fixed by the run, not by dt
    for k in ("takeoff_time", "takeoff_velocity", "efficiency_percent", "unlatch_time",
              "peak_power", "peak_kinetic_energy", "peak_acceleration"):
        assert coarse[k] == pytest.approx(fine[k], rel=EVENT_RTOL), k
    cf, cc = fine["prescribed_comparison"], coarse["prescribed_comparison"]
    for k in ("best_fit", "exponential_fit", "replayed_force"):
        for q in ("takeoff_time", "takeoff_velocity", "efficiency"):
            assert cc[k][q] == pytest.approx(cf[k][q], rel=SAME_INPUT_RTOL), (k, q)


@pytest.mark.parametrize("body", ["massspring", "shell"])
def test_replayed_force_is_the_coupled_jump_at_a_coarse_dt(body):
    """The replayed table comes from the dense samples (every 5e-4), not from the output:
    at dt = 5e-2 it still gives the coupled jump (before: 1e-4 (point mass) and 1e-2
    (shell) off in V)."""
    b = make_body(body)
    rec = to_record(run_latch(b, make_latch("parabolic", latch_radius=0.1), dt=5e-2))
    rp = rec["prescribed_comparison"]["replayed_force"]
    # piecewise linear at 5e-4: h^2 |f''|/8 ~ 1e-6 with |f''| ~ 1/T_u^2 ~ 20; the shell adds
    # its 201-mode replay against 7 dynamic modes + quasi-static tail (1e-5 relative on V,
    # docs/latch.md section 5)
    tol = 1e-6 if body == "massspring" else 5e-6
    assert rp["takeoff_velocity"] == pytest.approx(rec["takeoff_velocity"], rel=tol)
    assert rp["takeoff_time"] == pytest.approx(rec["takeoff_time"], rel=tol)


def test_fit_of_the_dense_force_matches_the_closed_form_force():
    """Independent check: a latch on a prescribed path (M = inf, X = V0 T) on the point
    mass has f = 1 - (u'' + Gamma u' + u)/(1 - 1/beta), u = (V0 T)^2/(2 R), in closed form
    until it reaches 0 (tests/test_latch.py); fitting that closed form, sampled 20001 times,
    gives the fit of the run at any dt."""
    beta, G, R, V0 = 5.0, 0.1, 0.5, 0.3
    body = C.massspring_body(beta, G, 0.1)
    lt = C.Latch(C.LatchGeometry("parabolic", R, width=2.0), C.Motor("speed", 0.0, V0),
                 math.inf, 0.0)
    Ts = np.roots([0.5 * V0**2 / R, G * V0**2 / R, V0**2 / R - (1 - 1 / beta)])
    t_u = float(Ts[Ts > 0][0])
    T = np.linspace(0.0, t_u, 20001)
    u, du, ddu = (V0 * T) ** 2 / (2 * R), V0**2 * T / R, V0**2 / R
    f = 1.0 - (ddu + G * du + u) / (1.0 - 1.0 / beta)
    # (f(0+): the moving latch changes f at once at T = 0+, and the fit sees the right limit)
    ref = fit_release(T, f, t_u)
    for dt in (1e-3, 5e-2):
        res = run_latch(body, lt, dt=dt)
        assert res.run.unlatch_time == pytest.approx(t_u, rel=1e-9)  # event xtol 1e-13
        # the run's samples: ODE rtol 1e-10 and linear interpolation between samples 1e-4
        # apart (closed form: 5e-5 apart), h^2 |f''|/8 ~ 3e-10 (f'' = -0.225); the fit's
        # tau moves by ~ (sample error)/(df/dlog tau) ~ 1e-9: 1e-7 leaves room
        for k in ref.tau:
            assert res.fit.tau[k] == pytest.approx(ref.tau[k], rel=1e-7), (dt, k)
            assert res.fit.residual[k] == pytest.approx(ref.residual[k], rel=1e-6,
                                                        abs=1e-9), (dt, k)


@pytest.mark.parametrize("name,tau", [("exponential", 0.04), ("linear", 0.2),
                                      ("cosine", 0.2)])
def test_fit_recovers_an_analytic_release_from_samples_1e_4_apart(name, tau):
    """The fit as run_latch drives it: samples every 1e-4 (the dense samples' spacing) of a
    prescribed release, the window set by its end (exponential: where it is e^-25)."""
    t_end = tau if name != "exponential" else 25 * tau
    T = np.arange(0.0, t_end + 0.5e-4, 1e-4)
    fit = fit_release(T, REL.get_protocol(name, tau).value(T), t_end)
    assert fit.best == name
    # linear interpolation between samples 1e-4 apart: h^2 |f''|/8 ~ 1e-9/tau^2 ~ 1e-6 for
    # the exponential at tau = 0.04 (0 for the linear ramp, 3e-8 for the cosine); exp(-25)
    # ~ 1e-11 is cut at the window's middle; the search resolves log tau to 1e-10
    assert fit.best_tau == pytest.approx(tau, rel=1e-6)
    assert fit.best_residual < 1e-6


@pytest.mark.parametrize("geometry,motor", [("parabolic", C.Motor("linear", 1.0, 2.0)),
                                            ("circular", C.Motor("constant", 0.6)),
                                            ("parabolic", C.Motor("speed", 0.0, 0.5))])
def test_vectorised_massspring_force_is_the_scalar_one(geometry, motor):
    """_Contact.ms_forces (the dense samples) against _Contact.force, state by state."""
    body = C.massspring_body(5.0, 0.1, 0.1)
    lt = C.Latch(C.LatchGeometry(geometry, 0.3, runway=0.05), motor, 1.0, 0.2)
    cx = C._Contact(body, lt)
    rng = np.random.default_rng(3)
    Y = np.vstack([rng.uniform(0.0, 0.3, 50), rng.uniform(0.0, 3.0, 50), np.zeros((3, 50))])
    ref = [cx.force(Y[:, j])[0] for j in range(Y.shape[1])]
    # the same formula with numpy's vectorised geometry instead of its scalar copy: rounding
    np.testing.assert_allclose(cx.ms_forces(Y), ref, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("body", ["massspring", "shell"])
def test_dense_kinematics_is_body_state(body):
    """_Contact.dense_kinematics (the peaks' dense samples) against _Contact.body_state, at
    states of a run's contact phase."""
    b = make_body(body)
    cx = C._Contact(b, make_latch("parabolic", latch_radius=0.1))
    nd = 0 if body == "massspring" else b.n_modes
    rng = np.random.default_rng(5)
    Y = np.vstack([rng.uniform(0.9, 1.0, (nd, 20)), rng.uniform(-1.0, 1.0, (nd, 20)),
                   rng.uniform(0.0, 0.1, 20), rng.uniform(0.0, 1.0, 20), np.zeros((3, 20))])
    f = cx.ms_forces(Y) if body == "massspring" else cx.shell_forces(Y)
    vel, acc = cx.dense_kinematics(Y, f)
    ref = np.array([cx.body_state(Y[:, j])[2:4] for j in range(20)])
    # the same formulas, summed in another order: rounding
    np.testing.assert_allclose(vel, ref[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(acc, ref[:, 1], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("body,tol", [
    # point mass: both grids 1e-4 apart, each low by <= h^2 |P''|/8 ~ 1e-9
    ("massspring", 1e-8),
    # shell: after unlatching the 201 free modes ring at frequencies up to ~4e5, which
    # neither grid resolves (2e-5 relative measured on P, 4e-5 on the acceleration at
    # R = 0.03): the shell's peaks are determined to ~1e-4
    ("shell", 1e-4)])
def test_peaks_match_the_maxima_of_fine_output_samples(body, tol):
    """The dense peaks against the plain maxima of the output samples at dt = 1e-4 (the
    rows written by the contact recorder and the free phase's stepping, another code path)."""
    run = C.simulate(make_body(body), make_latch("parabolic", latch_radius=0.1), dt=1e-4,
                     t_max=4.0)
    up = run.T <= run.T_jump
    v, a = run.velocity[up], run.acceleration[up]
    assert run.metrics["peak_power"] == pytest.approx(np.max(v * a), rel=tol)
    assert run.metrics["peak_kinetic_energy"] == pytest.approx(np.max(0.5 * v * v), rel=tol)
    assert run.metrics["peak_acceleration"] == pytest.approx(np.max(a), rel=tol)
