"""``lamsa boundary``: the largest jumping tau for each beta, with every jumping interval."""

from __future__ import annotations

import math

from . import _limits as L
from ._common import UserError, count, modes_type, print_json, real
from ._jump import DAMPING
from ._phase import _modes, axis, axis_type

#: largest beta whose boundary (~ 24 beta/pi^3, SI eq:tauboundary) is scanned to 3x its
#: asymptote within the allowed tau range [TAU_MIN, TAU_MAX] (docs/limits.md)
BOUNDARY_BETA_MAX = math.floor(L.TAU_MAX * math.pi**3 / 72.0)


def register(sub) -> None:
    p = sub.add_parser(
        "boundary",
        help="phase boundary: largest tau that still jumps for each beta (SI eq:tauboundary)",
    )
    p.add_argument("--damping", type=DAMPING, required=True,
                   help=f"damping H in [0, {L.H_MAX:g}]")
    p.add_argument("--beta", type=axis_type(L.BETA_MIN, BOUNDARY_BETA_MAX, positive=True),
                   required=True,
                   help=f"beta axis (A:B:N, A:B:N:log or list; in [{L.BETA_MIN:g}, "
                        f"{BOUNDARY_BETA_MAX}])")
    p.add_argument("--tau-min", type=real(L.TAU_MIN, L.TAU_MAX), default=1e-3,
                   help=f"smallest tau scanned (in [{L.TAU_MIN:g}, {L.TAU_MAX:g}])")
    p.add_argument("--tau-max", type=real(L.TAU_MIN, L.TAU_MAX), default=None,
                   help="largest tau scanned (default 3 x max(24 beta/pi^3, 0.3), extended "
                        "while the shell still jumps there)")
    p.add_argument("--n-scan", type=count(2, L.N_SCAN_MAX), default=120,
                   help="log-spaced tau scan points")
    p.add_argument("--tol", type=real(L.BOUNDARY_TOL_MIN, L.BOUNDARY_TOL_MAX), default=1e-4,
                   help="relative tolerance on each end")
    p.add_argument("--modes", default="converged", type=modes_type(),
                   help="converged | paper | N")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.add_argument("--max-cost", type=real(1.0, L.EFFICIENCY_COST_CEILING_S),
                   default=L.BOUNDARY_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds the scan and the bisection may take (default "
                        f"{L.BOUNDARY_COST_MAX_S:g}): a larger run is refused before any "
                        "work (docs/limits.md)")
    p.set_defaults(func=run, _validate=validate)


def _tau_max(args, beta_max: float) -> float:
    """The top of the first scan (as lamsa.sweep.boundary: 3 x max(24 beta/pi^3, 0.3))."""
    if args.tau_max is not None:
        return args.tau_max
    return min(3.0 * max(24.0 * beta_max / math.pi**3, 0.3), L.TAU_MAX)


def validate(args) -> None:
    if args.tau_max is not None and args.tau_max <= args.tau_min:
        raise UserError(f"--tau-max {args.tau_max:g} must be above --tau-min {args.tau_min:g}")
    from lamsa.core.shell.efficiency_cost import boundary_cost  # pure Python

    from ._efficiency import axis_values

    betas = axis_values(args.beta)
    lo, hi = args.tau_min, _tau_max(args, max(betas))
    if hi <= lo:  # the default top below an explicit --tau-min: the library refuses it
        return
    n = args.n_scan
    taus = [lo * (hi / lo) ** (k / (n - 1)) for k in range(n)]
    est = boundary_cost(taus, args.damping, len(betas), args.tol, modes=args.modes)
    if est > args.max_cost:
        raise UserError(f"--beta x --n-scan x --modes: the scan and its bisection are estimated "
                        f"at {est:.3g} s of computing, over the limit --max-cost "
                        f"{args.max_cost:g} s (docs/limits.md); use fewer beta or scan points, "
                        f"a larger --tau-min or --tol, 'converged' modes, or raise --max-cost")


def _reasons(res, tau_min: float, tau_max: float) -> list:
    """Why a beta has no boundary (tau_boundary null): a one-line reason per beta, else None."""
    from lamsa.core.shell.asymptotics import beta_crit

    bc = beta_crit()
    out = []
    unknown = res.get("undetermined") or [False] * len(res["beta"])
    for b, tb, u in zip(res["beta"], res["tau_boundary"], unknown):
        if tb is not None and not (isinstance(tb, float) and math.isnan(tb)):
            out.append(None)
        elif u:
            out.append(f"undetermined: the certified march settled none of the scanned tau in "
                       f"[{tau_min:g}, {tau_max:g}] (grazes within its truncation band)")
        elif b < bc:
            out.append(f"no jump at any scanned tau in [{tau_min:g}, {tau_max:g}]: beta = {b:g} "
                       f"is below beta_crit = {bc:.4g} (SI eq:betacrit), under which the shell "
                       "does not jump even for an instantaneous release")
        else:
            out.append(f"no jump at any scanned tau in [{tau_min:g}, {tau_max:g}] at this "
                       "damping")
    return out


def run(args) -> int:
    beta = axis("beta", args.beta, positive=True)
    from lamsa.sweep import boundary

    res = boundary(beta, args.damping, tau_min=args.tau_min, tau_max=args.tau_max,
                   n_scan=args.n_scan, tol=args.tol, modes=_modes(args.modes))
    ratio = res.get("scan_ratio", 1.0)
    tau_hi = args.tau_max if args.tau_max is not None else args.tau_min * ratio ** (
        args.n_scan - 1)
    res["reason"] = _reasons(res, args.tau_min, tau_hi)
    if args.json:
        print_json(res)
        return 0
    print(f"phase boundary at H = {res['damping']:g} (scan ratio {ratio:.4g}, "
          f"tolerance {res['tolerance']:g})")
    print(f"  {'beta':>10s} {'tau_boundary':>14s} {'24 beta/pi^3':>14s}  jumping intervals")
    widths = res.get("edge_width") or [None] * len(res["beta"])
    for b, tb, ta, ivs, why, w in zip(res["beta"], res["tau_boundary"], res["tau_asymptotic"],
                                      res["intervals"], res["reason"], widths):
        tbs = "none" if why else f"{tb:.6g}"
        iv = ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in ivs) if ivs else "-"
        print(f"  {b:10.4g} {tbs:>14s} {ta:14.6g}  {iv}")
        if why:
            print(f"  {'':10s} ({why})")
        if w is not None and w > res["tolerance"]:
            print(f"  {'':10s} (an edge is resolved to a relative width of {w:.3g} only, not "
                  f"--tol {res['tolerance']:g}: the certified march cannot settle the points "
                  "near it and jump() reached its budget; docs/limits.md)")
    return 0
