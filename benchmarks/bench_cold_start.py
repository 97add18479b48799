"""Benchmark: whole-command (cold start) times of the ``lamsa`` CLI (issue 20).

Each command runs as a fresh process (``python -m lamsa.cli ...``), best of ``REPEAT``,
wall clock and CPU (user + sys) time.  Baselines measured in the same run:
``python -c pass`` (the interpreter alone), ``python -c "import numpy"`` and the same
computation in-process (already imported), so the ratios say how much of the whole command
is fixed cost.  Goals (issue 20, quiet machine): jump < 0.5 s, a 2 x 2 phase grid < 1 s, the
512 x 512 slice beta 0.2-30, tau 1e-3-3 (log), H = 0.1 < 2 s.

The small-grid path (a grid of at most 64 points solved point by point with the numba-free
``jump()``, ``lamsa.sweep.solve_chunk_points``) is compared with the column path it replaces
(``sweep_arrays(..., small_grid=False)``: numba's import and cache load plus the columns),
both as fresh processes in the same run, and the before/after ratio printed.

Usage: ``python benchmarks/bench_cold_start.py [--quick] [--slice] [--before SRC | --before-rev REV]``
(``--quick`` skips the 512 x 512 slice, ``--slice`` runs only it; ``--before SRC`` also runs
each command with ``PYTHONPATH=SRC``, e.g. a checkout of the code before issue 20, and prints
the before/after ratios; ``--before-rev REV`` makes SRC from ``git archive REV src``, warmed
by one run so numba's caches there are compiled before timing).  Before and after alternate
run by run, so a changing load hits both alike.  A loaded machine inflates the wall times:
read the CPU column and the ratios.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")
REPEAT = 3
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))


def run_once(argv, cwd, env=None):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, *argv], cwd=cwd, env=env or ENV, capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed ({r.returncode}): {r.stderr[-2000:]}")
    return wall, cpu


def best(argv, cwd, clean=(), env=None):
    walls, cpus = [], []
    for _ in range(REPEAT):
        for p in clean:
            Path(cwd, p).unlink(missing_ok=True)
        w, c = run_once(argv, cwd, env)
        walls.append(w)
        cpus.append(c)
    return min(walls), min(cpus)


def best_pair(argv, cwd, clean, env_a, env_b):
    """best() of the same command under two environments, alternating run by run."""
    res = {0: ([], []), 1: ([], [])}
    for _ in range(REPEAT):
        for k, env in enumerate((env_a, env_b)):
            for p in clean:
                Path(cwd, p).unlink(missing_ok=True)
            w, c = run_once(argv, cwd, env)
            res[k][0].append(w)
            res[k][1].append(c)
    return [(min(res[k][0]), min(res[k][1])) for k in (0, 1)]


def archive_src(rev: str, dest: str) -> str:
    """``git archive REV src`` unpacked under dest; returns the src path."""
    import io
    import tarfile

    root = Path(__file__).resolve().parents[1]
    tar = subprocess.run(["git", "archive", rev, "src"], cwd=root, capture_output=True,
                         check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(dest, filter="data")
    return str(Path(dest, "src"))


def in_process(args, cwd, clean=()):
    """The same command through lamsa.cli.main in this process, after one warm-up run."""
    import contextlib
    import io

    sys.path.insert(0, SRC)
    from lamsa.cli import main

    old = os.getcwd()
    os.chdir(cwd)
    with contextlib.redirect_stdout(io.StringIO()):
        return _timed(main, args, clean, old)


def _timed(main, args, clean, old):
    try:
        for p in clean:
            Path(p).unlink(missing_ok=True)
        main(list(args))  # warm: imports and numba caches loaded
        times = []
        for _ in range(REPEAT):
            for p in clean:
                Path(p).unlink(missing_ok=True)
            t0 = time.perf_counter()
            main(list(args))
            times.append(time.perf_counter() - t0)
        return min(times)
    finally:
        os.chdir(old)


def main() -> None:
    quick = "--quick" in sys.argv
    only_slice = "--slice" in sys.argv
    before = sys.argv[sys.argv.index("--before") + 1] if "--before" in sys.argv else None
    tmp_before = None
    if "--before-rev" in sys.argv:
        tmp_before = tempfile.TemporaryDirectory()
        before = archive_src(sys.argv[sys.argv.index("--before-rev") + 1], tmp_before.name)
    env_before = dict(os.environ, PYTHONPATH=before) if before else None
    cases = [
        ("jump", ["jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--json"], (),
         0.5),
        ("phase 2x2", ["phase", "--beta", "1,10", "--tau", "0.01,0.1", "--damping", "0.1",
                       "-o", "p.nc", "--quiet"], ("p.nc",), 1.0),
    ]
    if only_slice:
        cases = []
    if not quick:
        cases.append(("phase 512x512", ["phase", "--beta", "0.2:30:512", "--tau",
                                        "1e-3:3:512:log", "--damping", "0.1", "-o", "q.nc",
                                        "--quiet"], ("q.nc",), 2.0))
    with tempfile.TemporaryDirectory() as d:
        base_w, base_c = best(["-c", "pass"], d)
        np_w, np_c = best(["-c", "import numpy"], d)
        print(f"machine load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
        print(f"{'baseline':28s} {'wall [s]':>9s} {'cpu [s]':>8s}")
        print(f"{'python -c pass':28s} {base_w:9.3f} {base_c:8.3f}")
        print(f"{'python -c import numpy':28s} {np_w:9.3f} {np_c:8.3f}")
        print()
        print(f"{'command':16s} {'wall [s]':>9s} {'cpu [s]':>8s} {'in-proc [s]':>11s} "
              f"{'goal [s]':>8s} {'wall/numpy':>10s} {'fixed cost [s]':>14s}")
        for label, args, clean, goal in cases:
            argv = ["-m", "lamsa.cli", *args]
            if env_before is not None:
                for env in (ENV, env_before):  # warm: numba caches compiled in both trees
                    for p in clean:
                        Path(d, p).unlink(missing_ok=True)
                    run_once(argv, d, env)
                (w, c), (bw, bc) = best_pair(argv, d, clean, ENV, env_before)
            else:
                w, c = best(argv, d, clean)
            ip = in_process(args, d, clean)
            print(f"{label:16s} {w:9.3f} {c:8.3f} {ip:11.3f} {goal:8.1f} {w / np_w:10.2f} "
                  f"{w - ip:14.3f}")
            if env_before is not None:
                print(f"{'  before':16s} {bw:9.3f} {bc:8.3f}   before/after: CPU {bc / c:.2f}x, "
                      f"wall {bw / w:.2f}x")
        print()
        if only_slice:
            return
        print("small grids: point by point with jump() vs the column path (fresh processes)")
        print(f"{'grid':24s} {'columns wall/cpu [s]':>21s} {'points wall/cpu [s]':>20s} "
              f"{'ratio wall':>10s} {'ratio cpu':>9s}")
        for label, grid in SMALL_GRIDS:
            col = best(["-c", SMALL_PROBE.format(grid=grid, small=False)], d, ("s.nc",))
            pts = best(["-c", SMALL_PROBE.format(grid=grid, small=True)], d, ("s.nc",))
            print(f"{label:24s} {col[0]:10.3f} {col[1]:10.3f} {pts[0]:9.3f} {pts[1]:10.3f} "
                  f"{col[0] / pts[0]:10.2f} {col[1] / pts[1]:9.2f}")


#: a fresh process that sweeps one grid to s.nc by the column path or the small-grid path
SMALL_PROBE = ("from lamsa.sweep import sweep_arrays; "
               "sweep_arrays(*{grid}, output='s.nc', progress=False, small_grid={small})")
SMALL_GRIDS = [
    ("2 x 2 (the goal's grid)", "([1.0, 10.0], [0.01, 0.1], [0.1])"),
    ("4 x 4, tau 0.05-1", "([0.5, 2.0, 8.0, 30.0], [0.05, 0.2, 0.5, 1.0], [0.1])"),
    ("2 x 2 x 2 H, tau 0.3-1", "([1.0, 10.0], [0.3, 1.0], [0.0, 0.1])"),
]


if __name__ == "__main__":
    main()
