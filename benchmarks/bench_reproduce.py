"""Benchmark: the full reproduction's dearest work, new paths against the old (issue 20).

1. ``latch_zone``: latch runs of the figure's full grids (the shell's 16 x 16 and the
   point mass's 32 x 32, a fixed random sample of points) through the old path
   (scipy ``solve_ivp`` for the shell's contact phase, the numpy hand-over loop) and the
   new one (``lamsa.core.latch_ivp``, ``lamsa.core.oscillator_kernels``), both in this
   run: CPU seconds and their ratio, and the largest relative difference of the results.
2. ``--runner FIGS``: ``lamsa reproduce --only FIGS`` as whole commands with
   ``--workers 1`` and ``--workers 2`` (wall and CPU of the process and its workers).

Goal (issue 20): ``lamsa reproduce -o DIR`` under 3 minutes on 2 cores.

Usage: ``python benchmarks/bench_reproduce.py [--points N] [--runner FIGS]``.  A loaded
machine inflates every time: read the CPU columns and the ratios, and state the load
(printed).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SRC = str(Path(__file__).resolve().parents[1] / "src")
sys.path.insert(0, SRC)
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))


def latch_points(body_name: str, n_points: int, seed: int = 0):
    from lamsa.figures import latch as fl

    k = fl.ZONE_SIZES[body_name][1]
    F = np.geomspace(*fl.ZONE_FORCES, k)
    R = np.geomspace(*fl.ZONE_RADII, k)
    rng = np.random.default_rng(seed)
    return [(float(F[i]), float(R[j])) for i, j in
            zip(rng.integers(0, k, n_points), rng.integers(0, k, n_points))]


def run_points(body_name, points, compiled: bool):
    from lamsa.core import latch as C
    from lamsa.core import oscillator as osc
    from lamsa.figures import latch as fl
    from lamsa.latch import make_body, make_latch

    C.COMPILED_SHELL_CONTACT = osc.COMPILED_PIECES = compiled
    try:
        body = make_body(body_name)
        out = []
        c0 = time.process_time()
        for F, R in points:
            lt = make_latch("parabolic", friction=fl.ZONE_FRICTION, motor_force=F,
                            latch_radius=R)
            r = C.simulate(body, lt, dt=1e-2)
            out.append((r.status, r.takeoff_velocity, r.efficiency, r.unlatch_time))
        return time.process_time() - c0, out
    finally:
        C.COMPILED_SHELL_CONTACT = osc.COMPILED_PIECES = True


def bench_latch(n_points: int):
    print(f"latch_zone runs ({n_points} random points of each full grid), CPU seconds:")
    print(f"{'body':12s} {'old':>8s} {'new':>8s} {'ratio':>7s}  max rel. diff  same status")
    for body in ("shell", "massspring"):
        pts = latch_points(body, n_points)
        run_points(body, pts[:2], True)  # load the numba caches
        old_cpu, old = run_points(body, pts, False)
        new_cpu, new = run_points(body, pts, True)
        same = all(a[0] == b[0] for a, b in zip(old, new))
        a = np.array([o[1:] for o in old], float)
        b = np.array([o[1:] for o in new], float)
        ok = np.isfinite(a) & (a != 0)
        diff = float(np.max(np.abs(a[ok] - b[ok]) / np.abs(a[ok]))) if ok.any() else 0.0
        print(f"{body:12s} {old_cpu:8.2f} {new_cpu:8.2f} {old_cpu / new_cpu:6.1f}x  "
              f"{diff:12.2e}  {same}")


def run_cmd(argv):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "lamsa.cli", *argv], env=ENV,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"lamsa {' '.join(argv)} failed: {r.stderr[-2000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def bench_runner(figs: str):
    print(f"lamsa reproduce --only {figs}: whole commands")
    res = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            res[workers] = run_cmd(["reproduce", "-o", d, "--only", figs, "--quiet",
                                    "--workers", str(workers)])
        print(f"  --workers {workers}: {res[workers][0]:7.1f} s wall, "
              f"{res[workers][1]:7.1f} s CPU")
    print(f"  wall ratio workers 1 / 2: {res[1][0] / res[2][0]:.2f}x")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=12, help="latch runs per body and path")
    ap.add_argument("--runner", default=None, help="figures for the workers comparison")
    a = ap.parse_args(argv)
    print(f"load average before: {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")
    bench_latch(a.points)
    if a.runner:
        bench_runner(a.runner)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
