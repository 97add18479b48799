"""Benchmark: peak memory of a 1024 x 1024 phase slice, whole command (issue 20).

``lamsa phase --beta 0.2:30:1024 --tau 1e-3:3:1024:log --damping 0.1 -o m.nc`` runs as a
fresh process; its peak resident set size is the ``ru_maxrss`` of its resource usage
(``os.wait4``).  Baseline in the same run: ``python -c "import numpy"``.  Goal: the
peak within 2 GB.  Usage: ``python benchmarks/bench_memory.py [N]`` (N x N, default 1024).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")
ENV = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))


def peak(argv, cwd):
    """(peak RSS [MiB], wall [s], CPU [s]) of ``python argv`` run as a child."""
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, *argv], cwd=cwd, env=ENV,
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(argv)} failed: {p.stderr.read().decode()[-2000:]}")
    return ru.ru_maxrss / 1024.0, wall, ru.ru_utime + ru.ru_stime  # ru_maxrss: KiB on Linux


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1024
    with tempfile.TemporaryDirectory() as d:
        base, _, _ = peak(["-c", "import numpy"], d)
        rss, wall, cpu = peak(["-m", "lamsa.cli", "phase", "--beta", f"0.2:30:{n}", "--tau",
                               f"1e-3:3:{n}:log", "--damping", "0.1", "-o", "m.nc", "--quiet"], d)
        size = Path(d, "m.nc").stat().st_size / 2**20
    print(f"machine load (1 min): {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"python -c 'import numpy'   peak RSS {base:8.1f} MiB")
    print(f"phase {n} x {n} -o m.nc     peak RSS {rss:8.1f} MiB  (goal 2048 MiB; ratio "
          f"{rss / 2048:.2f}); wall {wall:.1f} s, CPU {cpu:.1f} s; file {size:.1f} MiB")


if __name__ == "__main__":
    main()
