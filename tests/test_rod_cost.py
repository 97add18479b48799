"""The cost model of the non-linear rod (lamsa.core.rod_cost) and the --max-cost refusals of
``lamsa nonlinear`` and ``lamsa phase --model nonlinear``."""

from __future__ import annotations

import ast
import inspect
import time

import pytest

from lamsa.cli import build_parser, main
from lamsa.core import rod, rod_cost


def test_model_is_pure_python():
    tree = ast.parse(inspect.getsource(rod_cost))
    names = {a.name for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))
             for a in n.names}
    mods = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not ({"numpy", "scipy", "numba"} & (names | mods))


def test_time_step_rule_is_the_rods():
    # the model copies the rod's constants (numpy-free): they must not drift apart
    assert (rod_cost.DT_FRACTION, rod_cost.STEPS_PER_TAU, rod_cost.ERROR_LEVELS) == \
        (rod._DT_FRACTION, rod._STEPS_PER_TAU, rod.ERROR_LEVELS)
    for n in (4, 16, 64, 256):
        for tau in (0.0, 1e-3, 0.05, 1.0, 10.0):
            assert rod_cost.time_step(n, tau) == rod.default_time_step(n, tau)


def test_cost_grows_with_segments_tau_and_error_estimate():
    assert rod_cost.run_cost(64, 1.0) < rod_cost.run_cost(128, 1.0)
    assert rod_cost.run_cost(64, 0.1) < rod_cost.run_cost(64, 10.0)
    assert rod_cost.run_cost(64, 1.0) < rod_cost.run_cost(64, 1.0, error_estimate=True)
    assert rod_cost.run_cost(64, 1.0, flight=False) < rod_cost.run_cost(64, 1.0)
    one = rod_cost.run_cost(32, 0.5, flight=False, error_estimate=True, latched=False)
    assert rod_cost.map_cost(3, [0.5, 0.5], 32) > 6 * one


def _cpu(f):
    t0 = time.process_time()
    r = f()
    return time.process_time() - t0, r


@pytest.mark.parametrize("n, steps", [(16, 20_000), (64, 20_000)])
def test_estimate_bounds_measured_cpu_of_runs_without_lift_off(n, steps):
    # tau = 10: the latch still holds at T <= 1, so the run takes every step to t_max (the
    # model's worst case is then the actual work)
    rod.nonlinear_jump(2.0, 10.0, 10.0, 0.1, n_segments=8, flight=False, t_max=0.01)  # compile
    dt = rod.default_time_step(n, 10.0)
    t_max = min(steps * dt, 1.0)
    cpu, r = _cpu(lambda: rod.nonlinear_jump(2.0, 10.0, 10.0, 0.1, n_segments=n,
                                             flight=False, t_max=t_max))
    assert not r.jumped
    est = rod_cost.run_cost(n, 10.0, flight=False, t_max=t_max)
    assert cpu <= est
    # within a factor 20: the constants are rounded up ~1.5-2x from the slowest step
    # measured at load 11-12, and a quiet machine steps up to a few times faster still
    assert est <= 20 * max(cpu, 1e-3)


def test_estimate_bounds_a_run_that_lifts_off():
    rod.nonlinear_jump(2.0, 10.0, 0.05, 0.1, n_segments=16, flight=False, t_max=0.01)
    cpu, r = _cpu(lambda: rod.nonlinear_jump(2.0, 10.0, 0.05, 0.1, n_segments=32, flight=False,
                                             error_estimate=True))
    assert r.jumped
    # lift-off comes long before t_max: the worst case over-estimates by ~20-80x here
    assert cpu <= rod_cost.run_cost(32, 0.05, flight=False, error_estimate=True)


def _refused(capsys, argv):
    t0 = time.perf_counter()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--max-cost" in err and "estimated at up to" in err
    assert time.perf_counter() - t0 < 30  # refused before any work (generous: a loaded machine)
    return err


def test_nonlinear_refuses_a_costly_run(capsys):
    err = _refused(capsys, ["nonlinear", "--curvature", "2", "--beta", "10", "--tau", "10",
                            "--segments", "256"])
    assert "5.22e+03 s" in err and "300 s" in err  # the estimate and the default limit


def test_nonlinear_max_cost_lowers_the_limit(capsys):
    err = _refused(capsys, ["nonlinear", "--curvature", "2", "--beta", "10", "--tau", "0.05",
                            "--segments", "8", "--max-cost", "1"])
    assert "--max-cost 1 s" in err


def test_phase_nonlinear_refuses_a_costly_map(tmp_path, capsys):
    out = tmp_path / "m.nc"
    _refused(capsys, ["phase", "--model", "nonlinear", "--curvature", "0.05:6:128",
                      "--tau", "0.005:0.5:128:log", "--beta", "10", "--damping", "0.1",
                      "-o", str(out)])
    assert not out.exists()
    _refused(capsys, ["phase", "--model", "nonlinear", "--curvature", "1,2", "--tau", "1",
                      "--beta", "10", "--damping", "0.1", "--segments", "32",
                      "--max-cost", "1", "-o", str(out)])


def test_phase_max_cost_of_the_linear_grid(tmp_path, capsys):
    # --max-cost bounds the linear grid too (issue 17 fuzz finding: `--beta 1e-6:0.1:4 --tau
    # 0` ran for over 120 s, each tau = 0 point a filtered solve of ~20-35 s a beta): refused
    # before any work with the estimate (4 x 35 s), a cheap grid accepted under its limit
    assert main(["phase", "--beta", "1e-6:0.1:4", "--tau", "0", "--damping", "0.03162",
                 "--max-cost", "100", "-o", str(tmp_path / "p.nc")]) == 2
    err = capsys.readouterr().err
    assert "estimated at 140 s" in err and "--max-cost 100 s" in err
    assert not (tmp_path / "p.nc").exists()
    assert main(["phase", "--beta", "1", "--tau", "1", "--damping", "0", "--max-cost", "5",
                 "-o", str(tmp_path / "p.nc"), "--quiet"]) == 0


def _accepted(argv):
    args = build_parser().parse_args(argv)
    if getattr(args, "_validate", None) is not None:
        args._validate(args)


def test_defaults_and_the_documented_map_are_accepted(tmp_path):
    # docs/nonlinear.md: 64 x 64, K in [0.05, 6], tau in [0.005, 0.5] log, N = 64
    _accepted(["phase", "--model", "nonlinear", "--curvature", "0.05:6:64",
               "--tau", "0.005:0.5:64:log", "--beta", "10", "--damping", "0.1",
               "-o", str(tmp_path / "m.nc")])
    for tau in ("0", "1", "10"):  # the default N = 64 at every tau
        _accepted(["nonlinear", "--curvature", "2", "--beta", "10", "--tau", tau])


def test_dask_progress_goes_to_stderr():
    pytest.importorskip("rich")
    from lamsa.sweep import _Progress

    bar = _Progress(1, "x")
    try:
        assert bar._p.console.stderr
    finally:
        bar.close()


# ----------------------------------------------------- profiled rods and lamsa animate

def test_min_thickness_is_the_profiles():
    from lamsa.core.shell.profiled import MIN_THICKNESS

    assert rod_cost._MIN_THICKNESS == MIN_THICKNESS


@pytest.mark.parametrize("thickness", [(0.3,), (-0.5,), (0.9,), (-0.97,), (0.3, 0.2),
                                       (0.2, -0.3, 0.25), (0.0, 0.0, 0.6), (0.5, 0.45)])
@pytest.mark.parametrize("n", [8, 64, 256])
def test_profile_step_factor_bounds_the_rods_own_step(thickness, n):
    # the rod shrinks its step by sqrt(max(B L/m)) (lamsa.core.rod.nonlinear_jump); the
    # model's factor, from the coefficients alone, must never be smaller (it is a bound)
    import numpy as np

    from lamsa.core.shell.profiled import Profile

    try:
        Profile(thickness)
    except ValueError:
        pytest.skip("profile refused by the library (thinner than MIN_THICKNESS)")
    _, m, _, B, _ = rod._profile_arrays(n, 2.0, 0.0, thickness)
    actual = max(1.0, float(np.sqrt(np.max(B * rod._masses(n) / m))))
    factor = rod_cost.profile_step_factor(thickness)
    assert factor >= actual
    for tau in (0.0, 0.01, 1.0):
        assert rod_cost.time_step(n, tau, thickness) <= rod.default_time_step(n, tau) / actual


def test_estimate_bounds_a_profiled_run_without_lift_off():
    prof = (0.7, -0.1)
    rod.nonlinear_jump(2.0, 10.0, 10.0, 0.1, n_segments=8, flight=False, t_max=0.01,
                       thickness=prof)  # compile
    cpu, r = _cpu(lambda: rod.nonlinear_jump(2.0, 10.0, 10.0, 0.1, n_segments=32,
                                             flight=False, t_max=0.5, thickness=(0.65, -0.1)))
    assert not r.jumped
    assert cpu <= rod_cost.run_cost(32, 10.0, flight=False, t_max=0.5, thickness=(0.65, -0.1))


def test_profiled_run_costs_more():
    base = rod_cost.run_cost(64, 1.0, flight=False)  # the flight's cap is a step count
    assert rod_cost.run_cost(64, 1.0, flight=False, thickness=(0.9,)) > 2 * base
    assert rod_cost.run_cost(64, 1.0, flight=False, curvature=(0.5,)) > base
    assert rod_cost.profile_step_factor(()) == 1.0


def test_nonlinear_refuses_a_costly_profiled_run(capsys):
    argv = ["nonlinear", "--curvature", "2", "--beta", "10", "--tau", "10"]
    _accepted(argv)  # uniform: 126 s modelled, under the default 300 s
    err = _refused(capsys, [*argv, "--thickness-profile", "9"])
    assert "--thickness-profile" in err and "300 s" in err


def test_animate_refuses_a_costly_run(tmp_path, capsys):
    # issue 17 leftover: animate solved the rod twice with no cost check
    out = tmp_path / "j.gif"
    err = _refused(capsys, ["animate", "--curvature", "2", "--beta", "10", "--tau", "10",
                            "--segments", "256", "-o", str(out)])
    assert "300 s" in err and not out.exists()
    _refused(capsys, ["animate", "--curvature", "2", "--beta", "10", "--tau", "0.05",
                      "--segments", "8", "--max-cost", "1", "-o", str(out)])
    _accepted(["animate", "--curvature", "2", "--beta", "10", "--tau", "0.05",
               "-o", str(out)])  # the defaults


def test_latch_rod_cost_is_bounded_by_its_limits():
    # `lamsa latch --body rod` has no --max-cost: its own limits bound it.  Each phase
    # (contact, then the free rod after unlatching) is at most MAX_ROD_WORK node-steps and
    # t_max/h (contact) or FREE_SPAN/h (free) steps of h = 0.2/N^2; the worst case over the
    # allowed N and t_max, costed with this model, is a few seconds (docs/limits.md):
    # measured, a crawling latch at N = 128 (contact to the work limit) 3.2 s CPU in all
    import math

    from lamsa.cli._limits import ROD_RUN_COST_MAX_S
    from lamsa.core.latch_limits import RANGES
    from lamsa.core.latch_rod import FREE_SPAN, MAX_ROD_WORK, SEGMENTS_RANGE

    t_max = RANGES["t_max"][1]
    worst = 0.0
    for n in range(SEGMENTS_RANGE[0], SEGMENTS_RANGE[1] + 1, 2):
        h = rod_cost.time_step(n, 0.0)
        steps = (min(math.ceil(t_max / h), MAX_ROD_WORK // n)
                 + min(math.ceil(FREE_SPAN / h), MAX_ROD_WORK // n))
        worst = max(worst, rod_cost.latched_cost(n) + steps * rod_cost.step_cost(n))
    assert 5 < worst < 6  # N = 128: 2 x 78 125 steps, 5.85 s modelled
    assert worst < ROD_RUN_COST_MAX_S / 50
