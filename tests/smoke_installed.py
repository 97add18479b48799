"""Smoke test of an installed lamsa (wheel or sdist) in a clean venv: ``make dist-check``.

Run from outside the source tree, so that ``import lamsa`` finds the installed package.
Checks: the version agrees with the package metadata (``lamsa --version`` too), the
top-level conveniences import lazily, one jump solves, and a feature whose optional
dependency is missing stops with one line naming the extra.
"""

import json
import os
import subprocess
import sys
import tempfile
from importlib.metadata import version
from pathlib import Path

import lamsa

os.chdir(tempfile.mkdtemp(prefix="lamsa-smoke-"))  # outputs land in a fresh folder
assert "site-packages" in str(Path(lamsa.__file__).resolve()), lamsa.__file__
assert lamsa.__version__ == version("lamsa"), (lamsa.__version__, version("lamsa"))
assert "numba" not in sys.modules, "import lamsa must not import numba"
exe = Path(sys.executable).parent / "lamsa"
out = subprocess.run([exe, "--version"], capture_output=True, text=True, check=True).stdout
assert out.strip() == f"lamsa {version('lamsa')}", out
r = lamsa.jump(beta=10, tau=0.01, H=0.1)
assert r.certified and 0 < r.t_jump < 1, r
res = subprocess.run([exe, "jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--json"],
                     capture_output=True, text=True, check=True)
assert abs(json.loads(res.stdout)["t_jump"] - r.t_jump) < 1e-12
for module, extra, args in (("zarr", "zarr", ["-o", "x.zarr"]),
                            ("distributed", "dask", ["-o", "x.nc", "--scheduler", "local"])):
    try:
        __import__(module)
        continue  # installed after all: nothing to check
    except ImportError:
        pass
    res = subprocess.run([exe, "phase", "--beta", "1", "--tau", "0.1", "--damping", "0", *args],
                         capture_output=True, text=True)
    assert res.returncode == 2 and f"lamsa[{extra}]" in res.stderr, (res.returncode, res.stderr)
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
# the demo's path (figures with phase diagrams and xarray) needs no extra
res = subprocess.run([exe, "reproduce", "--quick", "--only", "si_phase_H0,si_stored_energy",
                      "-o", "smoke-figures"], capture_output=True, text=True)
assert res.returncode == 0, res.stderr
# two figures, the contact sheet index.html and the run's timings.json
names = sorted(p.name for p in Path("smoke-figures").iterdir())
assert sum(n.endswith(".png") for n in names) == 2, names
assert "index.html" in names and "timings.json" in names, names
print(f"lamsa {lamsa.__version__} installed and working: T_jump = {r.t_jump:.6f}")
