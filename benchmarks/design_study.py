"""The profile-design study of docs/design.md (issue 12): refined optima, not scans.

Run ``nice -n 19 python benchmarks/design_study.py [--quick] [--out FILE.json]``.

For H = 0.1, the arch (s = -1), beta in (1, 10), tau in (0.01, 0.05, 0.2): the efficiency of
the uniform strip and the optimum (``lamsa.designer.design_profile``: differential
evolution, then a Nelder-Mead polish; the optimum re-solved with the resolution check) of

* a curvature profile alone (a1, a2),
* a thickness profile alone (b1, b2),
* both (b1, b2, a1, a2),

coefficients in [-0.5, 0.5], thinnest point >= 0.3 of the mean; differential evolution with
8 generations of 5 per variable (the designer's default is 20 x 8; the 2-core machine shared by
~7 sessions allowed no more), the polish as in the designer.  Then (pessimal dips) the
efficiency against tau over [0.005, 0.5] for the uniform strip and for the thickness optimum at
tau = 0.05, and (non-linear rod) the uniform strip and the linear optima evaluated in the
profiled rod at K = 1 and 3 with N = 128 segments and the rod's Richardson error estimate.
Beyond the paper.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import scipy.linalg  # noqa: F401  (loaded before the BLAS limit: see designer._one_blas_thread)
from threadpoolctl import threadpool_limits

from lamsa.core.rod import nonlinear_jump
from lamsa.core.shell.profiled import profiled_jump
from lamsa.designer import design_profile

H = 0.1
BETAS = (1.0, 10.0)
TAUS = (0.01, 0.05, 0.2)
KINDS = {"curvature": (0, 2), "thickness": (2, 0), "both": (2, 2)}
ROD_N = 128


def eff(beta, tau, b=(), a=()):
    r = profiled_jump(beta, tau, H, -1, b, a)
    return float(r.efficiency_percent) if r.jumped else 0.0


def main() -> None:
    quick = "--quick" in sys.argv
    out_path = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else None
    maxiter, popsize = (4, 4) if quick else (8, 5)
    betas = BETAS
    if "--beta" in sys.argv:  # one beta per process (the study runs in two halves)
        betas = (float(sys.argv[sys.argv.index("--beta") + 1]),)
    rows = []
    c0 = time.process_time()
    with threadpool_limits(limits=1, user_api="blas"):
        for beta in betas:
            for tau in TAUS:
                row = {"beta": beta, "tau": tau, "H": H, "uniform": eff(beta, tau)}
                for kind, (nt, nc) in KINDS.items():
                    r = design_profile(beta, tau, H, n_thickness=nt, n_curvature=nc,
                                       maxiter=maxiter, popsize=popsize)
                    row[kind] = {"efficiency": r.objective, "b": list(r.thickness_profile),
                                 "a": list(r.curvature_profile), "active": list(r.active),
                                 "n_evaluations": r.n_evaluations, "success": r.success}
                    print(f"beta={beta:g} tau={tau:g} {kind:9s} uniform {row['uniform']:.2f} -> "
                          f"{r.objective:.2f} % b={np.round(r.thickness_profile, 3).tolist()} "
                          f"a={np.round(r.curvature_profile, 3).tolist()} active={r.active} "
                          f"({r.n_evaluations} evals, cpu {time.process_time() - c0:.0f} s)",
                          flush=True)
                rows.append(row)
        # pessimal dips: efficiency against tau, uniform and the thickness optimum at tau = 0.05
        taus = np.geomspace(0.005, 0.5, 41)
        dips = {}
        for beta in betas:
            best = next(r for r in rows if r["beta"] == beta and r["tau"] == 0.05)["thickness"]
            dips[str(beta)] = {
                "tau": taus.tolist(), "b": best["b"],
                "uniform": [eff(beta, t) for t in taus],
                "profiled": [eff(beta, t, tuple(best["b"])) for t in taus]}
            print(f"dips beta={beta:g}: uniform {np.round(dips[str(beta)]['uniform'], 2).tolist()}")
            print(f"  b={np.round(best['b'], 3).tolist()}: "
                  f"{np.round(dips[str(beta)]['profiled'], 2).tolist()}", flush=True)
        # the non-linear rod at K = 1, 3
        rod = []
        for row in rows:
            for name in ("uniform", "thickness", "both"):
                b, a = ((), ()) if name == "uniform" else (tuple(row[name]["b"]),
                                                          tuple(row[name]["a"]))
                lin = row["uniform"] if name == "uniform" else row[name]["efficiency"]
                rec = {"beta": row["beta"], "tau": row["tau"], "profile": name, "b": list(b),
                       "a": list(a), "linear": lin}
                for K in (1.0, 3.0):
                    run = nonlinear_jump(K, row["beta"], row["tau"], H, "exponential", ROD_N,
                                         flight=False, error_estimate=True, thickness=b,
                                         curvature=a)
                    rec[f"K{K:g}"] = float(run.efficiency_percent) if run.jumped else 0.0
                    rec[f"K{K:g}_error"] = float(run.efficiency_error)
                rod.append(rec)
                print(f"rod beta={row['beta']:g} tau={row['tau']:g} {name:9s} linear {lin:.2f} "
                      f"K=1 {rec['K1']:.2f} (+-{rec['K1_error']:.2f}) K=3 {rec['K3']:.2f} "
                      f"(+-{rec['K3_error']:.2f})", flush=True)
    print(f"cpu {time.process_time() - c0:.0f} s")
    if out_path:
        with open(out_path, "w") as fh:
            json.dump({"rows": rows, "dips": dips, "rod": rod, "rod_segments": ROD_N,
                       "maxiter": maxiter, "popsize": popsize}, fh, indent=1)


if __name__ == "__main__":
    main()
