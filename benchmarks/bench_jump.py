"""Benchmark: one converged `jump` vs one paper-truncated and vs a per-point brentq scan.

Prints times and ratios measured in the same run (the machine is noisy: ratios, not seconds,
are what to compare).  The brentq scan samples R (same converged modes) on a uniform grid of
step tau/10 up to a window, takes the first sign change and polishes it with brentq: it is the
naive method, with no certificate that a root was not skipped.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.optimize import brentq

from lamsa.core.shell.jump import jump
from lamsa.core.shell.modal import ModalSeries, ShellParameters

CASES = [(10.0, 0.01, 0.1), (1.0, 0.1, 1.0), (2.0, 0.003, 0.0), (30.0, 1.0, 0.01)]


def best_of(func, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t0)
    return min(times), out


def brentq_scan(beta, tau, H, n_modes, t_window=3.0):
    m = ModalSeries(ShellParameters(beta, tau, H), n_modes)
    step = min(tau, 1 / math.pi**2) / 10
    T = np.arange(0.0, t_window, step)
    R = m.reaction_force(T)
    k = np.flatnonzero(R <= 0)
    if not k.size:
        return math.nan
    i = k[0]
    return brentq(lambda t: float(m.reaction_force(t)), T[i - 1], T[i], xtol=1e-14)


def main() -> None:
    print(f"{'case (beta, tau, H)':24s} {'converged':>10s} {'paper':>10s} {'brentq scan':>12s}"
          f" {'conv/paper':>10s} {'scan/conv':>10s}  T_jump conv / paper / scan")
    for beta, tau, H in CASES:
        args = (beta, tau, H)
        t_conv, r = best_of(lambda a=args: jump(*a))
        t_pap, rp = best_of(lambda a=args: jump(*a, modes="paper"))
        t_scan, ts = best_of(lambda a=args, n=r.n_modes: brentq_scan(*a, n), repeat=3)
        print(f"{str((beta, tau, H)):24s} {t_conv:10.4f} {t_pap:10.4f} {t_scan:12.4f}"
              f" {t_conv / t_pap:10.2f} {t_scan / t_conv:10.2f}  {r.t_jump:.9g} / {rp.t_jump:.9g} / {ts:.9g}")


if __name__ == "__main__":
    main()
