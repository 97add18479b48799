"""Benchmark of the profiled strip (issue 12): run ``python benchmarks/bench_profiled.py``.

Goals (docs/design.md, "Speed"):

1. one linear evaluation of a profiled strip, the eigenproblem cached per profile, < 20 ms;
2. a linear design run with 4 profile coefficients (2 thickness + 2 curvature) < 60 s on
   2 cores.

Baselines measured in the same run, for ratios: one uniform ``jump`` (the certified series)
at the same groups, and the cost of one *new* thickness profile (eigenproblems included),
which is what each step of a design run pays.  Best-of-5 times; the machine is noisy.
3. batched evaluations (docs/design.md, "Batched evaluations"): a rod design and a linear
   design, each run serially (threads=1) and batched on one thread per core, in the same
   run: CPU and wall time of both, their ratio, and that the two results are identical.

``--quick`` skips the design runs; ``--batch`` runs part 3 only.
"""

from __future__ import annotations

import itertools
import os
import sys
import time

import scipy.linalg  # noqa: F401  (loaded before any BLAS limit, as lamsa.design does)
from threadpoolctl import threadpool_limits

from lamsa.core.shell.jump import jump
from lamsa.core.shell.profiled import Profile, profiled_jump

CASES = [(10.0, 0.01, 0.1), (1.0, 0.05, 0.1), (10.0, 0.2, 0.0), (10.0, 0.05, 3.0),
         (1.0, 1e-3, 0.1), (10.0, 10.0, 0.1)]  # fast release; slow release, no jump
PROFILES = [Profile((0.3, -0.1), (0.2,)), Profile((-0.2, 0.1, 0.05, 0.02), ())]
_FRESH = itertools.count(1)


#: best CPU time (time.process_time) of the last best_of: on a shared machine the CPU time
#: of this process is closer to what a quiet machine would show than the wall time
CPU = {}


def best_of(func, repeat=5):
    times, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = func()
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    CPU["last"] = min(cpus)
    return min(times), out


def one_evaluation() -> None:
    print("1. one evaluation (profiled_jump, error_estimate=False, eigenproblem cached)")
    print(f"{'beta':>5} {'tau':>6} {'H':>5} {'profile':>28} {'uniform jump':>13} {'(cpu)':>8} "
          f"{'profiled':>10} {'(cpu)':>8} {'new profile':>12} {'cpu ratio':>9}")
    worst = worst_cpu = 0.0
    for beta, tau, H in CASES:
        t_u, _ = best_of(lambda b=beta, t=tau, h=H: jump(b, t, h))
        c_u = CPU["last"]
        for prof in PROFILES:
            profiled_jump(beta, tau, H, -1, prof)  # build and cache the eigenproblems
            t_f, r = best_of(lambda b=beta, t=tau, h=H, p=prof: profiled_jump(
                b, t, h, -1, p, error_estimate=False))
            c_f = CPU["last"]
            # profiles never solved before (not in the caches), as a design run meets them,
            # with one BLAS thread as lamsa.design runs
            fresh = [Profile(tuple(v * (1 + 1e-3 * next(_FRESH)) for v in prof.thickness),
                             prof.curvature) for _ in range(5)]
            it = iter(fresh)
            with threadpool_limits(limits=1, user_api="blas"):
                t_n, _ = best_of(lambda b=beta, t=tau, h=H, it=it: profiled_jump(
                    b, t, h, -1, next(it), error_estimate=False))
            worst = max(worst, t_f)
            worst_cpu = max(worst_cpu, c_f)
            label = f"b={prof.thickness}"[:28]
            print(f"{beta:5g} {tau:6g} {H:5g} {label:>28} {t_u * 1e3:11.1f}ms {c_u * 1e3:6.1f}ms "
                  f"{t_f * 1e3:8.1f}ms {c_f * 1e3:6.1f}ms {t_n * 1e3:10.1f}ms "
                  f"{c_f / max(c_u, 1e-9):9.2f}")
    print(f"   worst cached evaluation {worst * 1e3:.1f} ms wall, {worst_cpu * 1e3:.1f} ms CPU "
          f"(goal < 20 ms)")


def design_run() -> None:
    import lamsa
    from lamsa.device import Device

    dev = Device(length="5 cm", width="1 cm", thickness="0.25 mm", radius_of_curvature="30 cm",
                 modulus="4 GPa", density="1380 kg/m^3", release_time="1 ms", damping=0.1)
    t_u, _ = best_of(lambda: jump(*[float(dev.groups()[k]) for k in ("beta", "tau",
                                                                     "damping")]))
    c_u = CPU["last"]
    t0, c0 = time.perf_counter(), time.process_time()
    res = lamsa.design(dev, "efficiency", ("thickness_profile", "curvature_profile"),
                       n_coefficients=2, model="linear")
    dt = time.perf_counter() - t0
    dc = time.process_time() - c0
    print("2. linear design run, 4 profile coefficients (default maxiter 20, popsize 8)")
    n = res.n_evaluations
    print(f"   {dt:.1f} s wall, {dc:.1f} s CPU for {n} evaluations ({dc / n * 1e3:.1f} ms CPU "
          f"each; one uniform jump {c_u * 1e3:.1f} ms CPU, ratio {dc / n / max(c_u, 1e-9):.2f});"
          f" efficiency {res.objective_start:.2f} -> {res.objective_optimum:.2f} % "
          f"(goal < 60 s)")


def _timed(func):
    t0, c0 = time.perf_counter(), time.process_time()
    out = func()
    return time.perf_counter() - t0, time.process_time() - c0, out


def batched_runs() -> None:
    import json
    from pathlib import Path

    import lamsa
    from lamsa.device import Device

    threads = os.cpu_count() or 1
    steel = Device.from_toml(Path(__file__).resolve().parents[1] / "examples"
                             / "spring_steel_strip.toml")
    pet = Device(length="5 cm", width="1 cm", thickness="0.25 mm",
                 radius_of_curvature="30 cm", modulus="4 GPa", density="1380 kg/m^3",
                 release_time="1 ms", damping=0.1)
    runs = [("rod, release_time + thickness, N = 32, maxiter 6, popsize 6", steel,
             ("release_time", "thickness"), dict(model="nonlinear", maxiter=6, popsize=6)),
            ("linear, 2 + 2 profile coefficients, maxiter 8, popsize 8", pet,
             ("thickness_profile", "curvature_profile"),
             dict(model="linear", n_coefficients=2, maxiter=8, popsize=8))]
    print(f"3. batched evaluations: serial (threads=1) vs batched (threads={threads})")
    for label, dev, vary, kw in runs:
        lamsa.design(dev, "efficiency", vary, **dict(kw, maxiter=1, popsize=2), threads=1)
        out = {}
        for th in (1, threads, 1, threads):  # interleaved: the load drifts
            w, c, r = _timed(lambda th=th, dev=dev, vary=vary, kw=kw: lamsa.design(
                dev, "efficiency", vary, threads=th, **kw))
            best = out.get(th)
            if best is None or w < best[0]:
                out[th] = (w, c, r)
        (w1, c1, r1), (wn, cn, rn) = out[1], out[threads]
        same = (json.dumps(r1.to_dict(), sort_keys=True, default=str)
                == json.dumps(rn.to_dict(), sort_keys=True, default=str))
        print(f"   {label}: {r1.n_evaluations} evaluations; serial {w1:.2f} s wall "
              f"{c1:.2f} s CPU; batched {wn:.2f} s wall {cn:.2f} s CPU; wall ratio "
              f"{w1 / wn:.2f}, CPU ratio {c1 / cn:.2f}; identical: {same} "
              f"(load {os.getloadavg()[0]:.1f})")


def column_runs() -> None:
    """A linear design whose candidates share (tau, H) (--vary radius: only beta moves),
    its uniform strips through the column solver vs the per-candidate series."""
    import lamsa
    import lamsa.designer as designer
    from lamsa.device import Device

    pet = Device(length="5 cm", width="1 cm", thickness="0.25 mm",
                 radius_of_curvature="30 cm", modulus="4 GPa", density="1380 kg/m^3",
                 release_time="1 ms", damping=0.1)
    print("4. uniform strips sharing (tau, H): column solver vs one series jump each")
    out = {}
    try:
        for cols in (True, False, True, False):
            designer.USE_COLUMNS = cols
            w, c, r = _timed(lambda: lamsa.design(pet, "jump_height", ("radius",),
                                                  model="linear", threads=1))
            if cols not in out or w < out[cols][0]:
                out[cols] = (w, c, r)
    finally:
        designer.USE_COLUMNS = True
    (wc, cc, rc), (ws, cs, rs) = out[True], out[False]
    print(f"   linear, --vary radius (maxiter 20, popsize 8), {rs.n_evaluations} evaluations: "
          f"series {ws:.2f} s wall {cs:.2f} s CPU; column {wc:.2f} s wall {cc:.2f} s CPU; "
          f"CPU ratio {cs / cc:.2f}; optimum {rs.objective_optimum:.6g} vs "
          f"{rc.objective_optimum:.6g} m (load {os.getloadavg()[0]:.1f})")


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    if "--batch" in sys.argv:
        batched_runs()
        column_runs()
        print(f"load average {os.getloadavg()[0]:.1f}")
        return
    one_evaluation()
    if "--quick" not in sys.argv:
        design_run()
        batched_runs()
        column_runs()
    print(f"load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
