"""CLI `lamsa phase` and `lamsa boundary`: outputs, JSON keys, one-line errors with exit 2."""

import json

import numpy as np
import pytest

from lamsa.cli import main
from lamsa.sweep import open_sweep


def test_phase_writes_netcdf_and_plot(tmp_path, capsys):
    out, png = tmp_path / "p.nc", tmp_path / "p.png"
    rc = main(["phase", "--beta", "0.5:4:3", "--tau", "0.1,0.5", "--damping", "0.1",
               "-o", str(out), "--plot", str(png), "--quiet"])
    assert rc == 0
    ds = open_sweep(out)
    assert ds["jumped"].shape == (1, 3, 2)
    assert png.stat().st_size > 1000
    assert "6 points" in capsys.readouterr().out


def test_phase_log_axis_and_zarr_resume(tmp_path):
    out = tmp_path / "p.zarr"
    args = ["phase", "--beta", "0.5:5:3:log", "--tau", "0.2", "--damping", "0,0.1", "-o",
            str(out), "--quiet"]
    assert main(args) == 0
    ds = open_sweep(out)
    np.testing.assert_allclose(ds["beta"].values, np.logspace(np.log10(0.5), np.log10(5), 3))
    assert main(args) == 2  # exists: refused
    assert main(args + ["--resume"]) == 0  # nothing left to do, same data
    np.testing.assert_array_equal(open_sweep(out)["t_jump"].values, ds["t_jump"].values)
    assert main(args + ["--overwrite"]) == 0


@pytest.mark.parametrize("bad,msg", [
    (["--beta", "2:1:5"], "inverted"),
    (["--beta", "1:2:0"], "N must be"),
    (["--beta", "0:2:3:log"], "log axis"),
    (["--beta=-1,2"], "-1 is outside the allowed range [1e-06, 1e+06]"),
    (["--beta", "-1:3:10"], "-1 is outside the allowed range [1e-06, 1e+06]"),  # a leading minus is read as part of the value (issue 17)
    (["--tau=-0.1,0.2"], "-0.1 is outside the allowed range"),
    (["--tau", ""], "empty"),
    (["--modes", "zero"], "modes"),
])
def test_phase_bad_input_is_one_line_exit_2(tmp_path, capsys, bad, msg):
    base = {"--beta": "1,2", "--tau": "0.1", "--damping": "0.1"}
    args = ["phase", "-o", str(tmp_path / "x.nc"), "--quiet"]
    for k, v in base.items():
        if not any(b.split("=")[0] == k for b in bad):
            args += [k, v]
    args += bad
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "\n" not in err and "Traceback" not in err


def test_phase_unreachable_scheduler(tmp_path, capsys):
    rc = main(["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "-o",
               str(tmp_path / "x.nc"), "--scheduler", "tcp://127.0.0.1:9", "--quiet",
               "--dask-timeout", "2"])  # dask retries a refused connection until the timeout
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "scheduler" in err and "\n" not in err


def test_phase_existing_output_refused(tmp_path, capsys):
    out = tmp_path / "x.nc"
    out.write_text("keep me")
    rc = main(["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "-o", str(out)])
    assert rc == 2 and out.read_text() == "keep me"
    assert "--overwrite" in capsys.readouterr().err


def test_boundary_json(capsys):
    rc = main(["boundary", "--damping", "0.01", "--beta", "1,3", "--n-scan", "24",
               "--tol", "1e-3", "--json"])
    assert rc == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res) >= {"beta", "tau_boundary", "intervals"}
    assert res["beta"] == [1.0, 3.0]
    for tb, ivs in zip(res["tau_boundary"], res["intervals"]):
        assert ivs and tb == ivs[-1][1]
    # SI eq:tauboundary 24 beta/pi^3 holds to ~10% at beta = 3, H = 0.01 (docs/phase.md)
    assert res["tau_boundary"][1] == pytest.approx(24 * 3 / np.pi**3, rel=0.15)


def test_boundary_bad_input(capsys):
    assert main(["boundary", "--damping", "-1", "--beta", "1"]) == 2
    assert main(["boundary", "--damping", "0.1", "--beta", "3:1:4"]) == 2
