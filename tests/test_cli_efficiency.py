"""Tests of ``lamsa efficiency`` and the efficiency figures of ``lamsa reproduce``."""

from __future__ import annotations

import json

import pytest

from lamsa.cli import main

KEYS = {"beta", "damping", "tau", "efficiency_percent", "t_jump", "pessimal_tau_found",
        "pessimal_tau_predicted"}


def test_json_contract(capsys):
    rc = main(["efficiency", "--beta", "10", "--damping", "0.1", "--tau", "0.35:0.45:3", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out, list) and len(out) == 1
    rec = out[0]
    assert set(rec) == KEYS
    assert rec["beta"] == 10 and rec["damping"] == 0.1
    assert len(rec["tau"]) == len(rec["efficiency_percent"]) == len(rec["t_jump"])
    assert rec["tau"] == sorted(rec["tau"])
    # one pessimal dip (tau ~ 0.3997) lies in [0.35, 0.45]: found and predicted within 1e-3
    # relative (the n = 1 prediction's measured accuracy at beta = 10, docs/efficiency.md)
    assert len(rec["pessimal_tau_found"]) == 1 and len(rec["pessimal_tau_predicted"]) == 1
    assert rec["pessimal_tau_predicted"][0] == pytest.approx(rec["pessimal_tau_found"][0],
                                                             rel=1e-3)


def test_netcdf_and_plot(tmp_path, capsys):
    xr = pytest.importorskip("xarray")
    nc, png = tmp_path / "e.nc", tmp_path / "e.png"
    rc = main(["efficiency", "--beta", "1,10", "--damping", "0.1", "--tau", "0.1:0.3:3",
               "--no-refine", "-o", str(nc), "--plot", str(png)])
    assert rc == 0 and png.stat().st_size > 0
    ds = xr.open_dataset(nc)
    assert ds["efficiency_percent"].dims == ("damping", "beta", "tau")
    for v in ("efficiency_percent", "t_jump", "takeoff_velocity"):
        assert v in ds
    assert ds.sizes["tau"] == 3 and bool(ds["evaluated"].all())
    ds.close()


@pytest.mark.parametrize("argv", [
    ["--beta", "-1", "--damping", "0.1", "--tau", "0.1,0.2"],
    ["--beta", "1", "--damping", "-0.1", "--tau", "0.1,0.2"],
    ["--beta", "1", "--damping", "0.1", "--tau", "0.2:0.1:3"],
    ["--beta", "1", "--damping", "0.1", "--tau", "0.1,0.2", "--tau-rtol", "0"],
])
def test_user_errors_exit_2(argv, capsys):
    assert main(["efficiency", *argv]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err


def test_reproduce_writes_both_figures(tmp_path, capsys):
    rc = main(["reproduce", "--quick", "-o", str(tmp_path), "--only", "fig4_efficiency,si_pessimal"])
    assert rc == 0
    for name in ("fig4_efficiency.png", "si_pessimal.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def _run_json(capsys, *argv):
    assert main(["efficiency", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_fast_path_equals_jump_path(capsys):
    # the default (column) path against the reference jump() path (--method jump): the
    # same refined tau set, the same pessimal tau to 1e-4 (the issue's goal) and
    # efficiencies within the certified bounds (tests/test_efficiency_columns.py checks
    # them point by point; here 1e-3 relative: T_jump certified to ~1e-6 relative, far
    # from a graze dE/dT T/E is O(10))
    argv = ["--beta", "1,10", "--damping", "0.1", "--tau", "0.3:0.5:3"]
    fast = _run_json(capsys, *argv)
    old = _run_json(capsys, *argv, "--method", "jump")
    assert len(fast) == len(old) == 2
    for a, b in zip(fast, old):
        assert set(a) == KEYS and a["beta"] == b["beta"] and a["damping"] == b["damping"]
        assert a["tau"] == b["tau"]
        assert len(a["pessimal_tau_found"]) == len(b["pessimal_tau_found"]) >= 1
        for x, y in zip(a["pessimal_tau_found"], b["pessimal_tau_found"]):
            assert abs(x - y) <= 1e-4
        assert a["pessimal_tau_predicted"] == b["pessimal_tau_predicted"]
        assert a["efficiency_percent"] == pytest.approx(b["efficiency_percent"], rel=1e-3,
                                                        abs=1e-9)


@pytest.mark.parametrize("method", ["columns", "jump"])
def test_no_refine_returns_exactly_the_grid(capsys, method):
    # issue 17: --no-refine used to return 24 tau for a 10-point grid
    out = _run_json(capsys, "--beta", "10", "--damping", "0.1", "--tau", "0.1:3:10",
                    "--no-refine", "--method", method)
    expected = [0.1 + k * (3 - 0.1) / 9 for k in range(10)]
    assert out[0]["tau"] == pytest.approx(expected, rel=1e-12)
    assert len(out[0]["tau"]) == 10


def test_grid_over_the_cost_limit_is_refused_up_front(capsys):
    # 30 x 30 curves of 1000 tau from 1e-5: refused at once with the estimate and the limit
    rc = main(["efficiency", "--beta", "0.1:100:30", "--damping", "0.1:30:30",
               "--tau", "1e-5:1e4:1000:log"])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "--max-cost" in err and "estimated at" in err


@pytest.mark.slow
def test_issue17_small_tau_multi_curve_run_is_bounded(capsys):
    # issue 17: took > 200 s; now the column path (over-damped H = 1e4 by jump() within
    # the column) and the cost budget bound it; a few seconds measured (docs/efficiency.md)
    import time

    t0 = time.process_time()
    out = _run_json(capsys, "--beta", "1e-6,30", "--damping", "0.1,1e4",
                    "--tau", "1e-5:0.5:4:log")
    assert len(out) == 4
    # a CPU-time bound, not a speed goal: 120 s is the issue's bound for any accepted input
    assert time.process_time() - t0 < 120
