"""Benchmark: ``lamsa efficiency`` on the column path against the jump() path (issue 20).

The issue's command ``lamsa efficiency --beta 1,10 --damping 0.1 --tau 0.001:10:60:log
--json`` as a whole command (a fresh ``python -m lamsa.cli`` process: imports, numba cache
loading and all), once with the default column path and once with ``--method jump`` (the
code of before, kept as the reference), both measured in this run: wall clock and CPU
(user + sys) time, and their ratio.  The answers are compared too: every pessimal tau of
the jump() path must be reported by the column path to 1e-4 in tau.

Goal (issue 20): the whole command under 3 s (about 10x the jump() path).

Usage: ``python benchmarks/bench_efficiency.py [--repeat N] [--quick]`` (``--quick``: a
20-point grid, a few seconds).  A loaded machine inflates the wall times: read the CPU
column and the ratio, and state the load (printed).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))


def run_once(argv):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "lamsa.cli", *argv], env=ENV,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if r.returncode != 0:
        raise SystemExit(f"lamsa {' '.join(argv)} failed ({r.returncode}): {r.stderr[-2000:]}")
    return wall, cpu, json.loads(r.stdout)


def best(argv, repeat):
    runs = [run_once(argv) for _ in range(repeat)]
    return min(w for w, _, _ in runs), min(c for _, c, _ in runs), runs[-1][2]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs per path (best taken)")
    ap.add_argument("--quick", action="store_true", help="a 20-point grid")
    a = ap.parse_args(argv)
    n = 20 if a.quick else 60
    cmd = ["efficiency", "--beta", "1,10", "--damping", "0.1", "--tau",
           f"0.001:10:{n}:log", "--json"]
    print(f"lamsa {' '.join(cmd)}")
    print(f"load average before: {os.getloadavg()[0]:.2f} ({os.cpu_count()} CPUs)")
    run_once(cmd)  # warm the numba cache of this checkout (compiles on a first run)
    w_new, c_new, new = best(cmd, a.repeat)
    # the reference path under a generous cost limit: its own budget (each point costed as
    # the dearest, docs/limits.md) would otherwise stop its refinement early
    w_old, c_old, old = best([*cmd, "--method", "jump", "--max-cost", "3600"], a.repeat)
    print(f"load average after:  {os.getloadavg()[0]:.2f}")
    print(f"{'path':<26s} {'wall [s]':>9s} {'CPU [s]':>9s}")
    print(f"{'--method jump (before)':<26s} {w_old:9.2f} {c_old:9.2f}")
    print(f"{'columns (default, after)':<26s} {w_new:9.2f} {c_new:9.2f}")
    print(f"ratio before/after: wall {w_old / w_new:.1f}x, CPU {c_old / c_new:.1f}x")
    ok = True
    for rn, ro in zip(new, old):
        miss = [t for t in ro["pessimal_tau_found"]
                if not any(abs(t - x) <= 1e-4 for x in rn["pessimal_tau_found"])]
        same_tau = rn["tau"] == ro["tau"]
        print(f"beta = {rn['beta']:g}: {len(rn['tau'])} tau (jump path {len(ro['tau'])}, "
              f"{'same' if same_tau else 'different'} set), pessimal found "
              f"{len(rn['pessimal_tau_found'])} (jump path {len(ro['pessimal_tau_found'])}), "
              f"missed to 1e-4: {len(miss)}")
        ok &= not miss
    print("every pessimal tau of the jump() path reported: " + ("yes" if ok else "NO"))
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
