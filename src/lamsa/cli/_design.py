"""``lamsa design``: the design of a physical device that jumps highest or most efficiently
(issue 12; docs/design.md).  A thin layer over :func:`lamsa.designer.design`."""

from __future__ import annotations

import os
import sys

from . import _limits as L
from ._common import UserError, add_output, print_json, real

OBJECTIVES = ("jump_height", "efficiency")
VARIABLES = ("thickness", "radius", "length", "release_time", "thickness_profile",
             "curvature_profile")
PLOT_SUFFIXES = (".png", ".pdf", ".svg")
#: same limits as lamsa.designer (MAX_MAXITER, MAX_POPSIZE, MAX_DESIGN_COEFFICIENTS)
LIMITS = {"maxiter": (1, 500), "popsize": (2, 100), "coefficients": (1, 6),
          "seed": (0, 2**32 - 1), "rod_segments": (8, 256), "threads": (1, 64)}


def register(sub) -> None:
    p = sub.add_parser(
        "design", help="the thickness, curvature, length, release time and profile that jump best",
        description="Optimise the design variables of a physical device (a TOML file, "
        "docs/device.md) for the jump height or the efficiency, within bounds and constraints: "
        "a global stage (differential evolution) then a local polish (Nelder-Mead).  Reports "
        "the optimum, the objective there and at the start, the gain, the active constraints "
        "and the sensitivity to each variable.  docs/design.md.")
    p.add_argument("device", metavar="DEVICE.toml", help="the starting device")
    p.add_argument("--objective", default="jump_height", choices=OBJECTIVES,
                   help="jump_height (m, default) or efficiency (%%)")
    p.add_argument("--vary", default="thickness,radius", metavar="VARS",
                   help="comma-separated, of: " + ", ".join(VARIABLES) + " (default "
                        "thickness,radius)")
    p.add_argument("--bounds", action="append", default=[], metavar="NAME=LO:HI,...",
                   help="box of a variable, with units: thickness=0.1mm:0.5mm, radius=5cm:20cm, "
                        "release_time=0.1ms:5ms, thickness_profile=-0.4:0.4 (every coefficient); "
                        "default [start/2, 2 start] (release time: factor 10), coefficients "
                        "[-0.5, 0.5]; repeatable")
    p.add_argument("--constraint", action="append", default=[], metavar="C",
                   help="latch_force<=2N, energy<=5mJ, thickness>=0.1mm (thinnest point), "
                        "mass=2g or mass (the start's mass kept); repeatable")
    p.add_argument("--model", default="auto", choices=("auto", "linear", "nonlinear"),
                   help="auto (default): linear where its documented error at the largest K of "
                        "the bounds is < 1 %%, else the non-linear rod")
    p.add_argument("--coefficients", default="2", metavar="N",
                   help="cosine coefficients varied per profile (1..6, default 2)")
    p.add_argument("--seed", default="0", help="seed of the global stage (default 0)")
    p.add_argument("--maxiter", default="20", help="generations of the global stage (1..500)")
    p.add_argument("--popsize", default="8",
                   help="population per variable of the global stage (2..100)")
    p.add_argument("--rod-segments", dest="rod_segments", default="32",
                   help="rod resolution N of a non-linear design (8..256, default 32)")
    p.add_argument("--threads", default="auto", metavar="N",
                   help="threads evaluating each generation as a batch (1..64; default auto: "
                        "one per core for the rod, 1 for the linear model; the answers are the "
                        "same bit for bit, docs/design.md)")
    add_output(p, "--plot", dest="plot", default=None, metavar="FILE", suffixes=PLOT_SUFFIXES,
               help="the design figure: both strips to scale, R(T), objective vs release time")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--max-cost", type=real(1.0, L.DESIGN_COST_CEILING_S),
                   default=L.DESIGN_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds the design may take, a worst case (every "
                        f"evaluation at the dearest corner of the bounds; default "
                        f"{L.DESIGN_COST_MAX_S:g}): a larger run is refused before any "
                        "solve (docs/limits.md)")
    p.set_defaults(func=run, _own_progress=True)


def _int(name: str, text) -> int:
    lo, hi = LIMITS[name]
    flag = "--" + name.replace("_", "-")
    try:
        v = int(str(text).strip())
    except ValueError:
        raise UserError(f"{flag} must be an integer in [{lo}, {hi}], got {text!r}") from None
    if not lo <= v <= hi:
        raise UserError(f"{flag} must be an integer in [{lo}, {hi}], got {v}")
    return v


def _validate(args) -> dict:
    out = {k: _int(k, getattr(args, k)) for k in LIMITS
           if not (k == "threads" and str(args.threads).strip() == "auto")}
    out.setdefault("threads", None)
    vary = tuple(v.strip() for v in str(args.vary).split(",") if v.strip())
    bad = [v for v in vary if v not in VARIABLES]
    if bad or not vary:
        raise UserError(f"--vary: unknown variable(s) {', '.join(bad) or '(none)'}; allowed: "
                        f"{', '.join(VARIABLES)}")
    out["vary"] = vary
    if args.plot is not None:
        if not args.plot.lower().endswith(PLOT_SUFFIXES):
            raise UserError(f"--plot must end in {', '.join(PLOT_SUFFIXES)}, got {args.plot!r}")
        folder = os.path.dirname(os.path.abspath(args.plot))
        if not os.path.isdir(folder):
            raise UserError(f"--plot: folder {folder!r} does not exist")
    if not os.path.isfile(args.device):
        raise UserError(f"device file {args.device!r} not found")
    return out


def run(args) -> int:
    opts = _validate(args)
    from lamsa.designer import design, design_cost, parse_bounds, parse_constraint
    from lamsa.device import Device, DeviceError

    try:
        bounds = {}
        for text in args.bounds:
            bounds.update(parse_bounds(text))
        constraints = [parse_constraint(c) for c in args.constraint]
        device = Device.from_toml(args.device)
        cost = design_cost(device, args.objective, opts["vary"], bounds=bounds,
                           constraints=constraints, model=args.model,
                           n_coefficients=opts["coefficients"], maxiter=opts["maxiter"],
                           popsize=opts["popsize"], rod_segments=opts["rod_segments"],
                           figure=args.plot is not None)
    except (DeviceError, ValueError, TypeError) as exc:
        raise UserError(str(exc)) from None
    check_cost(cost, args.max_cost)
    show = not args.quiet and sys.stderr.isatty()
    bar = None
    total = cost["evaluations"]
    if show:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
        )

        bar = Progress(SpinnerColumn(), TextColumn("{task.description}"), BarColumn(),
                       TimeElapsedColumn(), console=Console(stderr=True), transient=True)
        bar.start()
        task = bar.add_task(f"design: 0 of at most {total} evaluations", total=total)

    def progress(n):
        if bar is not None:
            bar.update(task, completed=min(n, total),
                       description=f"design: {n} of at most {total} evaluations")

    try:
        res = design(device, args.objective, opts["vary"], bounds=bounds,
                     constraints=constraints, model=args.model,
                     n_coefficients=opts["coefficients"], seed=opts["seed"],
                     maxiter=opts["maxiter"], popsize=opts["popsize"],
                     rod_segments=opts["rod_segments"], progress=progress,
                     threads=opts["threads"])
    except (DeviceError, ValueError, TypeError) as exc:
        raise UserError(str(exc)) from None
    finally:
        if bar is not None:
            bar.stop()
    if args.plot is not None:
        from lamsa.designer import design_figure_data
        from lamsa.plotting.design import save_design_figure

        from ._common import write_file

        data = design_figure_data(res)
        write_file(args.plot, lambda tmp: save_design_figure(data, tmp),
                   overwrite=args.overwrite)
    if args.json:
        print_json(res.to_dict())
        return 0
    print_table(res)
    return 0


def check_cost(cost: dict, limit: float) -> None:
    """Refuse a design whose modelled cost (lamsa.designer.design_cost) exceeds ``limit``."""
    if cost["seconds"] > limit:
        lo, hi = cost["tau_range"]
        rod = cost["model"] == "nonlinear"
        hints = ("a smaller --maxiter or --popsize, fewer varied variables or coefficients"
                 + (", fewer --rod-segments, the efficiency objective (no flight) or "
                    "--model linear" if rod else ""))
        raise UserError(
            f"--maxiter x --popsize x --vary{' x --rod-segments' if rod else ''}: the design "
            f"is estimated at up to {cost['seconds']:.3g} s of computing ({cost['evaluations']} "
            f"evaluations at up to {cost['per_evaluation_s']:.3g} s each, {cost['model']} "
            f"model, tau in [{lo:.3g}, {hi:.3g}]), over the limit --max-cost {limit:g} s "
            f"(docs/limits.md); use {hints}, or raise --max-cost")


def _fmt(v, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, list):
        return "[" + ", ".join(f"{x:.4g}" for x in v) + "]" if v else "uniform"
    return f"{v:.{digits}g}"


def print_table(res) -> None:
    unit = res.objective_unit
    print(f"objective: {res.objective} [{unit}], model {res.model} ({res.model_reason})")
    print(f"  start   {_fmt(res.objective_start)} {unit}")
    print(f"  optimum {_fmt(res.objective_optimum)} {unit}  (gain {_fmt(res.gain)} {unit})")
    w = max(len(k) for k in res.optimum)
    print(f"  {'variable':<{w}}  {'start':>24}  {'optimum':>24}")
    for k in res.optimum:
        print(f"  {k:<{w}}  {_fmt(res.start[k]):>24}  {_fmt(res.optimum[k]):>24}")
    for k in ("latch_force_N", "stored_energy_J", "mass_kg", "min_thickness_m", "t_jump_s",
              "jump_height_m", "efficiency_percent"):
        print(f"  {k:<{w}}  {_fmt(res.answer_start.get(k)):>24}  "
              f"{_fmt(res.answer_optimum.get(k)):>24}")
    print("active: " + (", ".join(res.active_constraints) or "none"))
    print("sensitivity: " + ", ".join(f"{k} = {_fmt(v, 3)}" for k, v in res.sensitivity.items()))
    print(f"{res.n_evaluations} evaluations; {res.message}")
