"""``lamsa efficiency``: efficiency, T_jump and take-off velocity along tau; pessimal tau.

Implements SI "Efficiency of jumping" and SI eq:pessimal through
:mod:`lamsa.core.shell.efficiency` (adaptive tau refinement, pessimal minima located to a
stated tolerance, the re-derived prediction).
"""

from __future__ import annotations

import math
import sys

from . import _limits as L
from ._common import (
    Progress,
    UserError,
    _axis_spec,
    add_output,
    axis_size,
    count,
    modes_type,
    parse_axis,
    print_json,
    progress_enabled,
    real,
    save_figure,
    write_file,
)
from ._jump import RTOL
from ._phase import BETA_AXIS, DAMPING_AXIS, TAU_AXIS


def register(sub) -> None:
    p = sub.add_parser(
        "efficiency",
        help="efficiency, T_jump and take-off velocity along tau; pessimal release times",
        description="Efficiency of jumping of the linear shell against the release time tau "
        "(SI 'Efficiency of jumping'), refined adaptively, with the pessimal tau found "
        "(local minima) and predicted (re-derived SI eq:pessimal).",
    )
    p.add_argument("--beta", type=BETA_AXIS, required=True,
                   help="elastogravity numbers, e.g. 1,10 or A:B:N[:log]")
    p.add_argument("--damping", type=DAMPING_AXIS, required=True,
                   help="damping values H, e.g. 0.1,1,2,10")
    p.add_argument("--tau", type=TAU_AXIS, required=True,
                   help="initial tau grid A:B:N[:log] or a list")
    p.add_argument("--curvature-sign", type=int, default=-1, choices=(-1, 1),
                   help="kappa0/|kappa0|: -1 (arch, default) or 1")
    p.add_argument("--modes", default="converged", type=modes_type(),
                   help="'converged' (default), 'paper' or an integer")
    p.add_argument("--rtol", type=RTOL, default=None, help="tolerance on R (converged modes)")
    p.add_argument("--tau-rtol", type=real(L.TAU_RTOL_MIN, L.TAU_RTOL_MAX), default=1e-4,
                   help="relative width to which discontinuities and minima are located")
    p.add_argument("--max-evaluations", type=count(1, L.EVALUATIONS_MAX), default=4000,
                   help="budget of jump() calls per curve")
    p.add_argument("--method", choices=("columns", "jump"), default="columns",
                   help="'columns' (default): the column solver, one march per (tau, H) "
                        "shared by every beta; 'jump': one jump() solve per point (the "
                        "reference path, ~10x slower; docs/efficiency.md)")
    p.add_argument("--max-cost", type=real(1.0, L.EFFICIENCY_COST_CEILING_S),
                   default=L.EFFICIENCY_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds the run may take (default "
                        f"{L.EFFICIENCY_COST_MAX_S:g}): a larger initial grid is refused "
                        "before any work, the refinement stops at it (docs/limits.md)")
    p.add_argument("--no-refine", action="store_true",
                   help="evaluate the given grid only (pessimal tau: the grid's local minima)")
    p.add_argument("--json", action="store_true", help="print a JSON list, one object per curve")
    add_output(p, "-o", "--output", dest="output", suffixes=(".nc",), default=None,
               help="write an xarray Dataset (netCDF) here")
    add_output(p, "--plot", dest="plot", suffixes=(".png",), default=None,
               help="write a PNG of the curves here")
    p.set_defaults(func=run, _validate=validate, _own_progress=True)


def validate(args) -> None:
    n = axis_size(args.beta) * axis_size(args.damping)
    if n > L.EFFICIENCY_CURVES_MAX:
        raise UserError(f"--beta x --damping: {n} curves exceed the limit "
                        f"{L.EFFICIENCY_CURVES_MAX} (docs/limits.md)")
    from lamsa.core.shell.efficiency_cost import grid_cost

    taus = [t for t in axis_values(args.tau) if t > 0]  # tau = 0: its own limit (compute)
    rtol = 1e-6 if args.rtol is None else args.rtol
    est = grid_cost(taus, axis_values(args.damping), axis_size(args.beta), rtol,
                    getattr(args, "method", "columns"), modes=args.modes)
    if est > args.max_cost:
        raise UserError(f"--tau x --beta x --damping: the initial grid alone is estimated at "
                        f"{est:.3g} s of computing, over the limit --max-cost "
                        f"{args.max_cost:g} s (docs/limits.md); use fewer or larger tau, fewer "
                        f"curves, or raise --max-cost")


def axis_values(text: str) -> list[float]:
    """The values of an axis that :func:`axis_type` accepted, in pure Python (no numpy)."""
    spec = _axis_spec("", text, False, -math.inf, math.inf, True, L.AXIS_POINTS_MAX, "")
    if spec[0] == "list":
        return [float(v) for v in spec[1]]
    _, a, b, n, log = spec
    if n == 1:
        return [a]
    if log:
        la, lb = math.log10(a), math.log10(b)
        return [a] + [10 ** (la + (lb - la) * k / (n - 1)) for k in range(1, n - 1)] + [b]
    return [a + (b - a) * k / (n - 1) for k in range(n)]


def _grid_minima(c) -> list[float]:
    """Local minima of the efficiency among the evaluated grid points (--no-refine)."""
    e = c.efficiency_percent
    return [float(c.tau[i]) for i in range(1, len(e) - 1)
            if c.jumped[i] and e[i] < e[i - 1] and e[i] <= e[i + 1]]


def compute(args):
    """Curves, found and predicted pessimal tau for parsed ``args``: a list of dicts."""
    from lamsa.core.shell.efficiency import (
        DEFAULT_TAU_RTOL,
        efficiency_curve,
        find_pessimal,
        predicted_pessimal_taus,
    )
    from lamsa.core.shell.jump import DEFAULT_RTOL

    betas = parse_axis("beta", args.beta, positive=True)
    Hs = parse_axis("damping", args.damping)
    taus = parse_axis("tau", args.tau)
    if (Hs < 0).any():
        raise UserError("--damping: values must be >= 0")
    if (taus < 0).any():
        raise UserError("--tau: values must be >= 0")
    n_curves = len(betas) * len(Hs)
    if (taus == 0).any() and n_curves > L.EFFICIENCY_TAU0_CURVES_MAX:
        # the tau = 0 point is the filtered instantaneous-release solve (~20-35 s each on a
        # 2-core machine, docs/limits.md): a bounded wait only for a few curves
        raise UserError(f"--tau: tau = 0 (the instantaneous release, ~30 s per curve) is "
                        f"allowed on at most {L.EFFICIENCY_TAU0_CURVES_MAX} curve(s), here "
                        f"{n_curves} (--beta x --damping); drop 0 from --tau or ask for "
                        f"one beta and one damping")
    rtol = DEFAULT_RTOL if args.rtol is None else args.rtol
    kw = {"tau_rtol": args.tau_rtol or DEFAULT_TAU_RTOL}
    if args.no_refine:
        # no interval is ever split: every smoothness criterion off, and a relative
        # bracket width of 1 that every pair of neighbours already satisfies
        kw = {"efficiency_atol": float("inf"), "log_efficiency_tol": float("inf"),
              "t_jump_tol": float("inf"), "tau_rtol": 1.0}
    common = dict(sign=args.curvature_sign, modes=args.modes, rtol=rtol,
                  max_evaluations=max(args.max_evaluations, len(taus)), **kw)
    from lamsa.core.shell.efficiency_columns import CostBudget
    from lamsa.core.shell.efficiency_cost import column_cost

    budget = CostBudget(float(args.max_cost))
    n_left = [n_curves]
    out = []
    bar = Progress(len(Hs) * len(betas), "efficiency curves", progress_enabled(args))

    def curves_at(H):
        if args.method == "jump":
            # the reference path has no cost budget of its own: its evaluation budget is
            # capped so that the points of this curve, each costed as the dearest one
            # (tau at either end of the grid), fit this curve's share of what is left
            per_point = max(column_cost(float(t), float(H), 1, rtol, "jump", args.modes)
                            for t in (taus.min(), taus.max()))
            for beta in betas:
                bar.describe(f"efficiency curve beta={beta:g} H={H:g}")
                share = max(0.0, budget.limit - budget.spent) / max(n_left[0], 1)
                n_max = max(len(taus), min(common["max_evaluations"], int(share / per_point)))
                c = efficiency_curve(float(beta), float(H), taus,
                                     **{**common, "max_evaluations": n_max})
                budget.spent += c.n_evaluations * per_point
                n_left[0] -= 1
                yield float(beta), c
            return
        from lamsa.core.shell.efficiency_columns import efficiency_curves

        def on_round(rnd, n_columns):
            bar.describe(f"efficiency curves H={H:g}: refinement round {rnd}, "
                         f"{n_columns} columns solved")

        cs = efficiency_curves(betas, float(H), taus, on_round=on_round, budget=budget,
                               **common)
        n_left[0] -= len(betas)
        yield from zip((float(b) for b in betas), cs)

    for H in Hs:
        for beta, c in curves_at(H):
            bar.advance()
            found = _grid_minima(c) if args.no_refine else [m.tau for m in find_pessimal(c)]
            jumped = c.tau[c.jumped]
            predicted = []
            if jumped.size and H < 2 * math.pi**2:
                tmax = float(jumped.max())
                nxt = c.tau[c.tau > tmax]
                if nxt.size:
                    tmax = float(nxt.min())
                predicted = [t for t in predicted_pessimal_taus(float(beta), float(H), tmax,
                                                                 sign=args.curvature_sign)
                             if c.tau.min() <= t <= c.tau.max()]
            if c.status != 0:
                print(f"lamsa efficiency: warning: beta={beta:g} H={H:g}: {c.message}",
                      file=sys.stderr)
            out.append({"curve": c, "found": found, "predicted": predicted})
    bar.close()
    return betas, Hs, out


def to_records(results) -> list[dict]:
    recs = []
    for r in results:
        c = r["curve"]
        recs.append({
            "beta": c.beta,
            "damping": c.H,
            "tau": c.tau,
            "efficiency_percent": c.efficiency_percent,
            "t_jump": c.t_jump,
            "pessimal_tau_found": r["found"],
            "pessimal_tau_predicted": r["predicted"],
        })
    return recs


def run(args) -> int:
    if args.output:
        from lamsa._optional import require

        require("netCDF4", feature="--output")
    betas, Hs, results = compute(args)
    if args.output:
        from lamsa.figures.efficiency import curves_to_dataset

        ds = curves_to_dataset([r["curve"] for r in results], betas, Hs,
                               found=[r["found"] for r in results],
                               predicted=[r["predicted"] for r in results])
        write_file(args.output, ds.to_netcdf, overwrite=args.overwrite)
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from lamsa.plotting.efficiency import plot_efficiency_curves

        fig, _ = plot_efficiency_curves([r["curve"] for r in results],
                                        pessimal=[r["found"] for r in results])
        save_figure(fig, args.plot, overwrite=args.overwrite)
    if args.json:
        print_json(to_records(results))
        return 0
    for r in results:
        c = r["curve"]
        print(f"beta = {c.beta:g}, H = {c.H:g}: {c.tau.size} tau values "
              f"({c.n_evaluations} solves), {len(c.discontinuities)} discontinuities")
        print("  pessimal tau found:     " + ", ".join(f"{t:.6g}" for t in r["found"]))
        print("  pessimal tau predicted: " + ", ".join(f"{t:.6g}" for t in r["predicted"]))
        if not args.output and not args.plot:
            print(f"  {'tau':>12s} {'efficiency[%]':>14s} {'T_jump':>10s} {'V':>10s}")
            for t, e, tj, v in zip(c.tau, c.efficiency_percent, c.t_jump, c.takeoff_velocity):
                print(f"  {t:12.6g} {e:14.6g} {tj:10.5g} {v:10.5g}")
    return 0
