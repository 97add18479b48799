"""Verification campaign of the profiled linear model at its default settings (issue 12).

Run ``nice -n 19 python benchmarks/verify_profiled.py [--quick]``.  For a spread of
thickness/curvature profiles and groups (beta, tau, H) it compares what ``lamsa jump
--thickness-profile ... --curvature-profile ... --json`` reports (``profiled_jump`` at its
defaults) with (a) the same Galerkin model at a much finer basis (degree 240; 320 as a check
of the reference itself) and (b) the independent cubic-Hermite FEM + expm reference of
tests/_hermite_strip.py at 96 elements.  Prints the relative differences of T_jump and of
the efficiency; the hidden references' tolerances are 1e-4 and 0.5 % (docs/profiled.md,
section 5).  Beyond the paper.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

from lamsa.core.shell import profiled as P

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

PROFILES = [
    ((0.3,), ()), ((0.3, -0.2, 0.1), ()), ((), (0.5,)), ((), (0.8, 0.3)),
    ((0.3, -0.2, 0.1), (0.8, 0.3)), ((-0.4,), (0.5,)), ((0.95,), ()),  # t_min = 0.05
    ((-0.9, 0.05), (0.2,)),
]
GROUPS = [(1.0, 1e-3, 0.1), (10.0, 0.01, 0.0), (10.0, 0.05, 0.1), (100.0, 0.2, 1.0),
          (1.0, 1.0, 3.0), (10.0, 0.05, 10.0), (30.0, 0.02, 25.0)]  # 25 > 2 pi^2: over-damped
#: ``--extra``: near the positivity limit and over-damped fundamentals that still jump
EXTRA_PROFILES = [((0.95,), ()), ((-0.95,), ()), ((0.3,), (0.5,)), ((0.5, 0.3), ())]
EXTRA_GROUPS = [(100.0, 1e-3, 25.0), (100.0, 0.01, 25.0), (1.0, 0.3, 0.5), (1.0, 1e-3, 0.0),
                (10.0, 1e-3, 3.0), (3.0, 0.1, 0.1)]


def main() -> None:
    quick = "--quick" in sys.argv
    hermite = "--hermite" in sys.argv
    if hermite:
        from _hermite_strip import HermiteStrip
    profiles = PROFILES[:3] if quick else PROFILES
    groups = GROUPS
    if "--extra" in sys.argv:
        profiles, groups = EXTRA_PROFILES, EXTRA_GROUPS
    worst_t = worst_e = 0.0
    print(f"{'thickness':>18} {'curvature':>11} {'beta':>5} {'tau':>6} {'H':>5} {'T_jump':>10} "
          f"{'eff %':>8} {'dT/T ref':>9} {'deff/eff':>9} {'ref 240-320':>11} {'herm dT/T':>9}"
          f" {'cpu s':>6}")
    for thick, curv in profiles:
        for beta, tau, H in groups:
            c0 = time.process_time()
            with threadpool_limits(limits=1, user_api="blas"):
                try:
                    res = P.profiled_jump(beta, tau, H, -1, thick, curv)
                except ValueError as e:
                    print(f"{str(thick):>18} {str(curv):>11} {beta:5g} {tau:6g} {H:5g} refused: {e}")
                    continue
                if not res.jumped:
                    print(f"{str(thick):>18} {str(curv):>11} {beta:5g} {tau:6g} {H:5g} no jump "
                          f"({res.status})")
                    continue
                if thick:
                    ref = {}
                    for N in (240,) if quick else (240, 320):
                        _, s, t, V, _ = P._galerkin_jump(beta, tau, H, -1, P.Profile(thick, curv), N)
                        E0 = P.profiled_statics(beta, -1, thick, curv, n_grid=N).E0
                        ref[N] = (t, 50.0 * V * V / E0)
                    tr, er = ref[240]
                    rr = abs(ref[240][0] - ref[320][0]) / tr if 320 in ref else math.nan
                else:  # series route: refined by a tighter rtol
                    r2 = P.profiled_jump(beta, tau, H, -1, thick, curv, rtol=1e-9)
                    tr, er, rr = r2.t_jump, r2.efficiency_percent, math.nan
            dt = abs(res.t_jump - tr) / tr
            de = abs(res.efficiency_percent - er) / er
            hd = math.nan
            if hermite and thick:
                Th, Vh, eh = HermiteStrip(thick, curv, beta, -1, n_el=96).liftoff(tau, H)
                hd = abs(res.t_jump - Th) / Th
            worst_t, worst_e = max(worst_t, dt), max(worst_e, de)
            flag = " <-- OUT" if dt > 1e-4 or de > 5e-3 else ""
            print(f"{str(thick):>18} {str(curv):>11} {beta:5g} {tau:6g} {H:5g} {res.t_jump:10.6f} "
                  f"{res.efficiency_percent:8.4f} {dt:9.2e} {de:9.2e} {rr:11.2e} {hd:9.2e} "
                  f"{time.process_time() - c0:6.1f}{flag}", flush=True)
    print(f"worst |dT_jump|/T_jump = {worst_t:.2e} (tolerance 1e-4), worst |d eff|/eff = "
          f"{worst_e:.2e} (tolerance 5e-3)")


if __name__ == "__main__":
    main()
