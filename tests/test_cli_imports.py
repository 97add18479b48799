"""Cold start (issue 20): a sub-command imports only the layers it needs.

Each command runs in a fresh interpreter; afterwards ``sys.modules`` is inspected.  No
timing here (speed goals are benchmarks: benchmarks/bench_cold_start.py).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import lamsa.cli

SRC = str(Path(lamsa.cli.__file__).resolve().parents[2])
HEAVY = ("xarray", "dask", "distributed", "matplotlib", "pandas", "pint", "zarr", "netCDF4",
         "rich", "numba")

PROBE = """
import json, sys
from lamsa.cli import main
rc = main(sys.argv[1:])
sys.stdout.flush()
print(json.dumps({"rc": rc, "mods": sorted(sys.modules)}), file=sys.stderr)
"""


def modules_after(*argv, cwd=None, full=False):
    """(exit status, top-level names of the modules imported); ``full``: dotted names."""
    env = dict(os.environ, PYTHONPATH=SRC)
    r = subprocess.run([sys.executable, "-c", PROBE, *map(str, argv)], capture_output=True,
                       text=True, env=env, timeout=300, cwd=cwd)
    rec = json.loads(r.stderr.strip().splitlines()[-1])
    mods = set(rec["mods"])
    return rec["rc"], mods if full else {m.split(".")[0] for m in mods}


def test_jump_imports_no_scipy_optimize():
    # scipy.optimize (with scipy.linalg and scipy.sparse under it) cost more CPU than the
    # whole jump: lift-off and the margin use lamsa.core._brent (issue 20)
    rc, mods = modules_after("jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1",
                             "--json", full=True)
    assert rc == 0
    assert not {"scipy.optimize", "scipy.linalg", "scipy.sparse"} & mods


def test_phase_netcdf_imports_no_xarray(tmp_path):
    # a small phase grid written to .nc is solved point by point with jump() and needs
    # netCDF4 only: no numba (its import and first cache load cost ~1 s), no xarray, and so
    # none of the dask/pint/distributed that xarray imports while it builds and writes a
    # Dataset (issue 20)
    rc, mods = modules_after("phase", "--beta", "1,10", "--tau", "0.01,0.1", "--damping",
                             "0.1", "-o", "x.nc", cwd=tmp_path)
    assert rc == 0 and (tmp_path / "x.nc").is_file()
    bad = (set(HEAVY) - {"netCDF4"}) & mods
    assert not bad, sorted(bad)


def test_phase_column_grid_imports_numba_but_no_xarray(tmp_path):
    # a grid over the small-grid limit (81 > 64 points) takes the column solver (numba)
    rc, mods = modules_after("phase", "--beta", "1:10:9", "--tau", "0.05:0.5:9",
                             "--damping", "0.1", "-o", "x.nc", cwd=tmp_path)
    assert rc == 0 and (tmp_path / "x.nc").is_file()
    assert "numba" in mods
    bad = (set(HEAVY) - {"numba", "netCDF4"}) & mods
    assert not bad, sorted(bad)


@pytest.mark.parametrize("argv,allowed", [
    # the linear shell needs numpy and scipy only (plus numba for the column solver)
    (["jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--json"], set()),
    pytest.param(["jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1"], set(),
                 marks=pytest.mark.slow),
    pytest.param(["massspring", "--beta", "5", "--tau", "1", "--json"], set(),
                 marks=pytest.mark.slow),
    pytest.param(["elastica", "--curvature", "2", "--beta", "1", "--json"], set(),
                 marks=pytest.mark.slow),
])
def test_command_imports_no_heavy_library(argv, allowed):
    rc, mods = modules_after(*argv)
    assert rc == 0
    assert not (set(HEAVY) - allowed) & mods, sorted((set(HEAVY) - allowed) & mods)


@pytest.mark.parametrize("argv", [
    ["phase", "--beta", "3:1:4", "--tau", "0.1", "--damping", "0.1", "-o", "x.nc"],
    pytest.param(["jump", "--beta", "1e300", "--tau", "0.01", "--damping", "0.1"],
                 marks=pytest.mark.slow),
    pytest.param(["efficiency", "--beta", "1", "--damping", "0.1", "--tau", "0.1",
                  "--tau-rtol", "0"], marks=pytest.mark.slow),
    pytest.param(["nonlinear", "--curvature", "9", "--beta", "1", "--tau", "0.1"],
                 marks=pytest.mark.slow),
])
def test_refusal_imports_nothing_heavy(argv, tmp_path):
    rc, mods = modules_after(*argv, cwd=tmp_path)
    assert rc == 2
    assert not {"numpy", "scipy", *HEAVY} & mods, sorted({"numpy", "scipy", *HEAVY} & mods)


def test_only_the_named_command_is_imported():
    code = ("import sys; from lamsa.cli import main; main(['massspring', '--beta', '5', "
            "'--tau', '1', '--json']); print(sorted(m for m in sys.modules "
            "if m.startswith('lamsa.cli._')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=SRC), timeout=120)
    mods = eval(r.stdout.strip().splitlines()[-1])  # a printed list of names
    assert set(mods) <= {"lamsa.cli._common", "lamsa.cli._limits", "lamsa.cli._massspring"}


def test_simulate_tracks_refusal_imports_no_scipy(tmp_path):
    # the parser takes its defaults from lamsa.tracks.TrackSimulation (numpy only): the free
    # beam's roots used to import scipy.optimize (~0.5 s) before any argument was checked
    rc, mods = modules_after("simulate-tracks", "--fps", "1e9", "-o", "x.csv", cwd=tmp_path)
    assert rc == 2
    assert not {"scipy", *HEAVY} & mods, sorted({"scipy", *HEAVY} & mods)
