"""Benchmark: a 64 x 64 non-linear map (issue 20 goal: under 60 s on 2 cores).

``lamsa phase --model nonlinear`` over K in [0.05, 6] (64 linear) x tau in [0.005, 0.5]
(64 log), beta = 10, H = 0.1, N = 64, with the error estimate (the default), in-process on
every core (:func:`lamsa.nonlinear_map.nonlinear_map`).  The baseline, measured in the same
run: the per-point path, ``nonlinear_jump(..., flight=False, error_estimate=True)`` (its own
latched states and energy ledger, one core), on a sample of points spread over the map,
scaled to the 4096 points and divided by the cores -- i.e. what the map would cost as
independent calls in parallel.  Also printed: the ``lamsa nonlinear`` default per point
(with the flight to the apex), which is what a user looping over the CLI would pay.

``--before SRC`` also runs the same map with the lamsa source tree at SRC (e.g. ``git
archive 627b898 src | tar -x -C /tmp/old``, then ``--before /tmp/old/src``: the code before
the issue-20 kernel work) in a subprocess, in the same run, and prints the CPU ratio
before/after (CPU of the child, so the load of the machine cancels as far as it can).

Usage: ``python benchmarks/bench_nonlinear_map.py [--small] [--before SRC]`` (``--small``:
16 x 16).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import numpy as np

from lamsa.core.rod import nonlinear_jump
from lamsa.nonlinear_map import nonlinear_map

BETA, H, N = 10.0, 0.1, 64


def axes(n):
    return np.linspace(0.05, 6.0, n), np.geomspace(0.005, 0.5, n)


_CHILD = """
import time, numpy as np
from lamsa.nonlinear_map import nonlinear_map
K, tau = np.linspace(0.05, 6.0, {n}), np.geomspace(0.005, 0.5, {n})
nonlinear_map(K[:1], tau[:1], beta={beta!r}, H={H!r}, n_segments={N})
c = time.process_time()
ds = nonlinear_map(K, tau, beta={beta!r}, H={H!r}, n_segments={N})
print(time.process_time() - c)
np.save({out!r}, np.stack([ds["t_jump"].values, ds["efficiency_percent"].values,
                            ds["t_jump_error"].values, ds["efficiency_error"].values]))
"""


def run_before(src, n):
    """CPU seconds of the map with the source tree ``src`` (a subprocess) and its answers."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "before.npy")
        code = _CHILD.format(n=n, beta=BETA, H=H, N=N, out=out)
        env = dict(os.environ, PYTHONPATH=str(src))
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
        return float(r.stdout.strip().splitlines()[-1]), np.load(out)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--small", action="store_true", help="16 x 16 instead of 64 x 64")
    ap.add_argument("--sample", type=int, default=24, help="baseline points sampled")
    ap.add_argument("--before", default=None, help="an older lamsa src/ tree to compare with")
    a = ap.parse_args()
    n = 16 if a.small else 64
    K, tau = axes(n)
    cores = os.cpu_count() or 1
    nonlinear_map(K[:1], tau[:1], beta=BETA, H=H, n_segments=N)  # compile / cache load
    nonlinear_jump(1.0, BETA, 0.05, H, n_segments=N, flight=True, error_estimate=True)
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    ds = nonlinear_map(K, tau, beta=BETA, H=H, n_segments=N)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"map {n} x {n}, N = {N}, beta = {BETA:g}, H = {H:g}, K 0.05..6, tau 0.005..0.5 "
          f"(log), {cores} cores, load before {load0:.1f}: wall {wall:.1f} s, CPU {cpu:.1f} s "
          f"({cpu / ds['jumped'].size * 1e3:.1f} ms CPU per point)")
    rng = np.random.default_rng(1)
    idx = [(int(rng.integers(n)), int(rng.integers(n))) for _ in range(a.sample)]
    cpu_b = 0.0
    same = True
    for i, j in idx:
        c = time.process_time()
        r = nonlinear_jump(float(K[i]), BETA, float(tau[j]), H, n_segments=N, flight=False,
                           error_estimate=True)
        cpu_b += time.process_time() - c
        same &= (r.efficiency_percent == ds["efficiency_percent"].values[i, j]
                 and r.t_jump == ds["t_jump"].values[i, j])
    per_point = cpu_b / len(idx)
    base = per_point * ds["jumped"].size / cores
    print(f"baseline per-point nonlinear_jump(flight=False, error_estimate=True): "
          f"{per_point * 1e3:.1f} ms CPU per point x {ds['jumped'].size} / {cores} cores = "
          f"{base:.1f} s; map points equal to it bit for bit: {same}")
    c = time.process_time()
    for i, j in idx[:4]:
        nonlinear_jump(float(K[i]), BETA, float(tau[j]), H, n_segments=N, error_estimate=True)
    cli = (time.process_time() - c) / 4
    print(f"lamsa nonlinear default (flight to the apex, error estimate): {cli * 1e3:.0f} ms "
          f"CPU per point -> {cli * ds['jumped'].size / cores:.0f} s for the map")
    goal = (f"goal 60 s wall: {'met' if wall < 60 else 'NOT met'} ({wall:.1f} s wall, "
            f"{cpu:.1f} s CPU on {cores} cores at load {load0:.1f})" if n == 64 else
            "(the 60 s goal is for 64 x 64)")
    print(f"ratio baseline / map (wall) = {base / wall:.2f}; CPU ratio = "
          f"{per_point * ds['jumped'].size / cpu:.2f}; {goal}")
    if a.before:
        load1 = os.getloadavg()[0]
        cpu_old, old = run_before(a.before, n)
        c = time.process_time()
        nonlinear_map(K, tau, beta=BETA, H=H, n_segments=N)
        cpu_new = time.process_time() - c
        new = np.stack([ds["t_jump"].values, ds["efficiency_percent"].values])
        dt_rel = np.nanmax(np.abs(new[0] - old[0]) / old[0])
        de_rel = np.nanmax(np.abs(new[1] - old[1]) / old[1])
        within = bool(np.all(np.abs(new[0] - old[0]) <= ds["t_jump_error"].values)
                      and np.all(np.abs(new[1] - old[1]) <= ds["efficiency_error"].values))
        print(f"before ({a.before}), same run, load {load1:.1f}: map CPU {cpu_old:.1f} s; "
              f"this code again: {cpu_new:.1f} s; CPU ratio before/after = "
              f"{cpu_old / cpu_new:.2f}; answers: max relative change t_jump {dt_rel:.1e}, "
              f"efficiency {de_rel:.1e}, within the error estimates: {within}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
