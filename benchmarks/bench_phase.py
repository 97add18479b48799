"""Phase-diagram speed: column solver vs a per-point brentq scan and Chebfun (chebpy).

Prints the wall time of a 512 x 512 (beta, tau) slice at one H (converged modes),
the per-point time of each method on the same sample points, the ratios, and how
many points each disagrees on (and why).  Run: ``.venv/bin/python benchmarks/bench_phase.py``.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from scipy.optimize import brentq

from lamsa.core.shell.modal import ModalSeries, ShellParameters
from lamsa.core.shell.sweep_kernels import column_modes, solve_column
from lamsa.sweep import sweep

H = 0.1
N = int(sys.argv[1]) if len(sys.argv) > 1 else 512
BETA = np.geomspace(0.1, 30.0, N)
TAU = np.geomspace(1e-3, 3.0, N)
T_RTOL = 1e-6  # the sweep's target relative bracket of T_jump; the scan polishes to the same


def brentq_scan(beta, tau, H, t_window, n_modes):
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


def main():
    solve_column(0.3, H, BETA[:3])  # compile
    t0 = time.perf_counter()
    ds = sweep(BETA, TAU, [H], progress=False, t_rtol=T_RTOL)
    wall = time.perf_counter() - t0
    per_point = wall / (N * N)
    print(f"{N}x{N} slice at H = {H}, beta {BETA[0]:g}..{BETA[-1]:g}, tau {TAU[0]:g}..{TAU[-1]:g} "
          f"(log), converged modes ({int(ds['n_modes'].min())}..{int(ds['n_modes'].max())}): "
          f"{wall:.2f} s ({per_point * 1e6:.2f} us/point); ratio to the goal 2 s: {wall / 2:.2f}")
    print(f"  fallback points re-solved by jump(): {int(ds['fallback'].sum())}, "
          f"uncertified: {int((~ds['certified']).sum())}")
    rng = np.random.default_rng(1)
    idx = [(rng.integers(N), rng.integers(N)) for _ in range(12)]
    t_scan, dis = 0.0, []
    for i, k in idx:
        b, t = BETA[i], TAU[k]
        nm, _ = column_modes(t, H, [b], -1, "converged", 1e-6)
        win = t * max(0.0, math.log(100 * 2 * b * abs(6 - 5 / (8 * b)))) + 4 / math.pi
        a = time.perf_counter()
        jumped, tj = brentq_scan(b, t, H, win, nm)
        t_scan += time.perf_counter() - a
        ref = ds.isel(damping=0, beta=i, tau=k)
        if bool(ref.jumped) != jumped or (jumped and abs(tj - float(ref.t_jump)) >
                                          float(ref.t_jump_error) + 1e-9):
            why = ("the scan has a finite window and cannot see a later lift-off"
                   if not jumped else "a dip between two scan samples went below 0 unseen"
                   if tj > float(ref.t_jump) else "bracket")
            dis.append((b, t, bool(ref.jumped), float(ref.t_jump), jumped, tj, why))
    per_scan = t_scan / len(idx)
    print(f"(a) brentq scan: {per_scan * 1e3:.1f} ms/point -> ratio {per_scan / per_point:.0f}x "
          f"(goal >= 1000x: {per_scan / per_point / 1000:.2f} of it); disagrees on "
          f"{len(dis)}/{len(idx)} sample points")
    for d in dis:
        print("    beta=%.4g tau=%.4g sweep=(%s, %.6g) scan=(%s, %.6g): %s" % d)
    try:
        import chebpy  # noqa: F401
    except ImportError:
        print("(b) chebpy (PyPI 'chebfun') is not installed: Chebfun ratio not measured")
        return
    from chebpy import chebfun

    t_cheb, dis_c = 0.0, 0
    for i, k in idx:
        b, t = BETA[i], TAU[k]
        nm, _ = column_modes(t, H, [b], -1, "converged", 1e-6)
        s = ModalSeries(ShellParameters(b, t, H), nm)
        win = t * max(0.0, math.log(100 * 2 * b * abs(6 - 5 / (8 * b)))) + 4 / math.pi
        a = time.perf_counter()
        f = chebfun(lambda x, s=s: s.reaction_force(x), [0, win])
        r = f.roots()
        t_cheb += time.perf_counter() - a
        tj = float(r.min()) if r.size else math.nan
        ref = ds.isel(damping=0, beta=i, tau=k)
        if bool(ref.jumped) != bool(r.size) or (r.size and abs(tj - float(ref.t_jump)) > 1e-6):
            dis_c += 1
    per_c = t_cheb / len(idx)
    print(f"(b) chebpy: {per_c * 1e3:.1f} ms/point -> ratio {per_c / per_point:.0f}x; "
          f"disagrees on {dis_c}/{len(idx)} (a polynomial of the full-mode R is not resolved)")


if __name__ == "__main__":
    main()
