"""Phase-diagram speed: column solver vs a per-point brentq scan and Chebfun (chebpy).

Issue 3 goals: a 512 x 512 (beta, tau) slice at one H in under 2 s with converged modes,
and at least 1000x the per-point speed of a brentq scan at equal accuracy.  Two slices
at H = 0.1 are timed (each after a warm-up, in-process, threads = CPU count):

* ``paper``: the range of the paper's Fig. 2A, beta 0.1..10, tau 0.02..8 (linear);
* ``hard``: beta 0.1..30, tau 1e-3..3 (log): down to tau = 1e-3, where the converged
  series needs ~6000 modes.

For each, 12 random points are re-solved by (a) a brentq scan of R on a uniform grid
(same converged modes, polished to the sweep's relative accuracy 1e-6) and the ratio of
the per-point times is printed with the points where the two disagree, and why.
(b) Chebfun's Python port: on a few points of the paper slice, chebpy builds R (converged
modes) on the same window and takes its first root; it is also run the way the paper
used Chebfun, on R truncated at n_modes = ceil(sqrt(2/(pi tau))) (SI "Phase diagram"),
against our sweep with ``modes='paper'`` on the same points.

Run: ``.venv/bin/python benchmarks/bench_phase.py [N]`` (N = 512 by default; ~4 min, most
of it in chebpy).  Times on this shared 2-core machine vary by 10-30 % from run to run;
each slice is timed 3 times and the best is compared with the goal.
"""

from __future__ import annotations

import math
import sys
import time
import warnings

import numpy as np
from scipy.optimize import brentq

from lamsa.core.shell.modal import ModalSeries, ShellParameters, paper_mode_count
from lamsa.core.shell.sweep_kernels import column_modes, solve_column
from lamsa.sweep import sweep

H = 0.1
N = int(sys.argv[1]) if len(sys.argv) > 1 else 512
SLICES = {
    "paper": (np.linspace(0.1, 10.0, N), np.linspace(0.02, 8.0, N),
              "linear; the goal's slice: the paper's Fig. 2A range"),
    "hard": (np.geomspace(0.1, 30.0, N), np.geomspace(1e-3, 3.0, N),
             "log; stress test beyond the paper's range, tau down to 1e-3"),
}
T_RTOL = 1e-6  # the sweep's target relative bracket of T_jump; the scan polishes to the same
GOAL_S = 2.0
REPEAT = 3


def window(beta, tau):
    """Time window of the scan: the release has decayed to 1 % of the weight margin, plus
    two periods 2/pi (jumps happen before; the certified sweep needs no window)."""
    return tau * max(0.0, math.log(100 * 2 * beta * abs(6 - 5 / (8 * beta)))) + 4 / math.pi


def brentq_scan(beta, tau, t_window, n_modes):
    """First sign change of R on a uniform grid (step min(1/pi^2, tau)/40), polished by brentq
    to the sweep's accuracy (relative T_RTOL)."""
    s = ModalSeries(ShellParameters(beta, tau, H), n_modes)
    h = min(1 / math.pi**2, tau) / 40
    T = np.arange(0.0, t_window + h, h)
    R = s.reaction_force(T)
    k = np.flatnonzero(R <= 0)
    if k.size == 0:
        return False, math.nan
    k = k[0]
    if k == 0:
        return True, 0.0
    f = lambda t: float(s.reaction_force(np.array([t]))[0])  # noqa: E731
    return True, brentq(f, T[k - 1], T[k], xtol=1e-12, rtol=T_RTOL)


def time_slice(name):
    beta, tau, spacing = SLICES[name]
    sweep(beta[:4], tau[:: max(1, N // 4)], [H], progress=False)  # compile, warm the tables
    walls = []
    for _ in range(REPEAT):  # the best of REPEAT runs (timeit's convention on a noisy machine)
        t0 = time.perf_counter()
        ds = sweep(beta, tau, [H], progress=False, t_rtol=T_RTOL)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    per_point = wall / (N * N)
    verdict = "under the goal" if wall < GOAL_S else f"over the goal by {100 * (wall / GOAL_S - 1):.0f} %"
    print(f"[{name}] {N}x{N} slice at H = {H}, beta {beta[0]:g}..{beta[-1]:g}, tau "
          f"{tau[0]:g}..{tau[-1]:g} ({spacing}), converged modes ({int(ds['n_modes'].min())}.."
          f"{int(ds['n_modes'].max())}): best of {REPEAT} {wall:.2f} s (median "
          f"{float(np.median(walls)):.2f} s; {per_point * 1e6:.2f} us/point); "
          f"{wall / GOAL_S:.2f} of the 2 s goal ({verdict})")
    print(f"  fallback points re-solved by jump(): {int(ds['fallback'].sum())}, "
          f"uncertified: {int((~ds['certified']).sum())}")
    return beta, tau, ds, per_point


def compare_scan(name, beta, tau, ds, per_point):
    rng = np.random.default_rng(1)
    idx = [(int(rng.integers(N)), int(rng.integers(N))) for _ in range(12)]
    t_scan, dis = 0.0, []
    for i, k in idx:
        b, t = float(beta[i]), float(tau[k])
        nm, _ = column_modes(t, H, [b], -1, "converged", 1e-6)
        a = time.perf_counter()
        jumped, tj = brentq_scan(b, t, window(b, t), nm)
        t_scan += time.perf_counter() - a
        ref = ds.isel(damping=0, beta=i, tau=k)
        if bool(ref.jumped) != jumped or (jumped and abs(tj - float(ref.t_jump)) >
                                          float(ref.t_jump_error) + 1e-9):
            why = ("the scan has a finite window and cannot see a later lift-off"
                   if not jumped else "a dip between two scan samples went below 0 unseen"
                   if tj > float(ref.t_jump) else "bracket")
            dis.append((b, t, bool(ref.jumped), float(ref.t_jump), jumped, tj, why))
    per_scan = t_scan / len(idx)
    ratio = per_scan / per_point
    print(f"  (a) brentq scan: {per_scan * 1e3:.1f} ms/point -> ratio {ratio:.0f}x (goal >= 1000x: "
          f"{'met' if ratio >= 1000 else 'NOT met'}); disagrees on {len(dis)}/{len(idx)} points")
    for d in dis:
        print("      beta=%.4g tau=%.4g sweep=(%s, %.6g) scan=(%s, %.6g): %s" % d)


def cheb_first_root(series, t_window):
    """chebpy: R as a Chebyshev interpolant on [0, window], its smallest root (NaN if none)
    and whether the constructor converged."""
    from chebpy import chebfun

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        f = chebfun(lambda x: series.reaction_force(x), [0.0, t_window])
        r = f.roots()
    converged = not any("did not converge" in str(x.message) for x in w)
    return (float(r.min()) if r.size else math.nan), converged


def compare_chebpy(beta, tau, ds, per_point):
    try:
        import chebpy  # noqa: F401
    except ImportError:
        print("  (b) chebpy (PyPI 'chebfun') is not installed: Chebfun ratios not measured")
        return
    rng = np.random.default_rng(2)
    pts = [(int(rng.integers(N)), int(rng.integers(N))) for _ in range(12)]
    # converged modes: a few points only (a non-converging construction takes seconds)
    t_c, dis, unres = 0.0, 0, 0
    for i, k in pts[:2]:
        b, t = float(beta[i]), float(tau[k])
        nm, _ = column_modes(t, H, [b], -1, "converged", 1e-6)
        s = ModalSeries(ShellParameters(b, t, H), nm)
        a = time.perf_counter()
        tj, conv = cheb_first_root(s, window(b, t))
        t_c += time.perf_counter() - a
        ref = ds.isel(damping=0, beta=i, tau=k)
        unres += not conv
        if bool(ref.jumped) != np.isfinite(tj) or (np.isfinite(tj) and abs(tj - float(ref.t_jump))
                                                   > float(ref.t_jump_error) + 1e-9):
            dis += 1
    per_c = t_c / 2
    print(f"  (b) chebpy, converged modes: {per_c * 1e3:.0f} ms/point -> ratio {per_c / per_point:.0f}x; "
          f"disagrees on {dis}/2; constructor not converged on {unres}/2 (R with hundreds of "
          f"modes, frequencies up to (n pi)^2, needs more than its 65537 points)")
    # the paper's way: truncation ceil(sqrt(2/(pi tau))), against our sweep with modes='paper'
    b_p = np.array([beta[i] for i, _ in pts])
    t_p = np.array([tau[k] for _, k in pts])
    a = time.perf_counter()
    ours = [solve_column(float(t), H, np.array([b]), modes="paper") for b, t in zip(b_p, t_p)]
    t_ours = (time.perf_counter() - a) / len(pts)
    t_c, dis, notes = 0.0, 0, []
    for (b, t), o in zip(zip(b_p, t_p), ours):
        s = ModalSeries(ShellParameters(float(b), float(t), H), paper_mode_count(float(t)))
        a = time.perf_counter()
        tj, conv = cheb_first_root(s, window(float(b), float(t)))
        t_c += time.perf_counter() - a
        jo, to, eo = bool(o.jumped[0]), float(o.t_jump[0]), float(o.t_jump_error[0])
        if jo != np.isfinite(tj) or (jo and abs(tj - to) > eo + 1e-8):
            dis += 1
            notes.append((float(b), float(t), jo, to, tj,
                          "lift-off after chebpy's window" if jo and not np.isfinite(tj) else
                          "a root chebpy misses or a graze it resolves differently"))
    per_c = t_c / len(pts)
    print(f"  (b') chebpy as in the paper (n_modes = ceil(sqrt(2/(pi tau)))): {per_c * 1e3:.1f} ms/point "
          f"vs our solver with modes='paper', one point per call (no column sharing) "
          f"{t_ours * 1e3:.1f} ms/point -> ratio {per_c / t_ours:.0f}x, per point of the slice "
          f"{per_c / per_point:.0f}x; disagrees on {dis}/{len(pts)}")
    for nte in notes:
        print("      beta=%.4g tau=%.4g ours=(%s, %.6g) chebpy=%.6g: %s" % nte)


def main():
    solve_column(0.3, H, SLICES["paper"][0][:3])  # compile
    for name in SLICES:
        beta, tau, ds, per_point = time_slice(name)
        compare_scan(name, beta, tau, ds, per_point)
        if name == "paper":
            compare_chebpy(beta, tau, ds, per_point)


if __name__ == "__main__":
    main()
