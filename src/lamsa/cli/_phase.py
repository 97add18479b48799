"""``lamsa phase``: phase diagram of the linear shell over (beta, tau, H) (SI "Phase diagram")."""

from __future__ import annotations

from . import _limits as L
from ._common import (
    UserError,
    add_max_memory,
    add_output,
    axis_size,
    axis_type,
    check_memory,
    count,
    modes_type,
    parse_axis,
    parse_modes,
    progress_enabled,
    real,
    text,
)

#: axis argument types of the linear-shell grids (ranges: lamsa.core.limits)
BETA_AXIS = axis_type(L.BETA_MIN, L.BETA_MAX, positive=True)
TAU_AXIS = axis_type(L.TAU_MIN, L.TAU_MAX, allow_zero=True)
DAMPING_AXIS = axis_type(0.0, L.H_MAX, max_points=L.DAMPING_VALUES_MAX)
CURVATURE_AXIS = axis_type(L.K_MIN, L.ROD_K_MAX, max_points=L.NONLINEAR_MAP_POINTS_MAX,
                           reason="K = l |kappa0| > 0, below 2 pi (a closed circle)")

#: largest --tau-block (one block is one zarr chunk of n_beta x tau_block values per variable)
MAX_TAU_BLOCK = 4096
#: longest --dask-timeout [s] (a day)
MAX_DASK_TIMEOUT = 86400.0


def register(sub) -> None:
    p = sub.add_parser(
        "phase",
        help="phase diagram: jump or not, T_jump, efficiency over a (beta, tau, H) grid",
        description="Each axis is A:B:N (linear), A:B:N:log (log-spaced, endpoints included) "
                    "or a comma-separated list; a leading minus is read as part of the value.",
    )
    p.add_argument("--model", choices=("linear", "nonlinear"), default="linear",
                   help="linear: the paper's shell over (beta, tau, H) (default); nonlinear: "
                        "the fully non-linear rod over (curvature, tau) at one beta and H, "
                        "with linear_error_percent against the linear shell "
                        "(docs/nonlinear.md)")
    p.add_argument("--curvature", type=CURVATURE_AXIS, default=None,
                   help=f"--model nonlinear: K = l|kappa0| axis (values in [{L.K_MIN:g}, "
                        "2 pi))")
    p.add_argument("--segments", type=count(L.SEGMENTS_MIN, L.SEGMENTS_MAX, even=True),
                   default=None,
                   help=f"--model nonlinear: rod segments N (default 64; even, in "
                        f"[{L.SEGMENTS_MIN}, {L.SEGMENTS_MAX}], divisible by 16 and >= 32 "
                        "with the error estimate)")
    p.add_argument("--no-error-estimate", action="store_true",
                   help="--model nonlinear: skip the N/2, N/4, N/8 runs of the error "
                        "estimate (~15 %% of the work; t_jump_error, efficiency_error NaN)")
    p.add_argument("--beta", type=BETA_AXIS, required=True,
                   help=f"beta axis (values in [{L.BETA_MIN:g}, {L.BETA_MAX:g}]; one value "
                        "with --model nonlinear)")
    p.add_argument("--tau", type=TAU_AXIS, required=True,
                   help=f"tau axis (values 0 or in [{L.TAU_MIN:g}, {L.TAU_MAX:g}])")
    p.add_argument("--damping", type=DAMPING_AXIS, required=True,
                   help=f"damping values H1,H2,... (in [0, {L.H_MAX:g}])")
    p.add_argument("--modes", default="converged", type=modes_type(),
                   help="converged | paper | N (default converged)")
    p.add_argument("--rtol", type=real(L.RTOL_MIN, L.RTOL_MAX), default=1e-6,
                   help="tolerance on R for 'converged'")
    p.add_argument("--scheduler", default=None, type=text(1000),
                   help="'local' (start a LocalCluster) or a dask scheduler address; "
                        "default: in-process")
    add_output(p, "-o", "--output", dest="output", kind="store", suffixes=(".nc", ".zarr"),
               required=True, help="OUT.nc or OUT.zarr")
    add_output(p, "--plot", dest="plot", suffixes=(".png",), default=None,
               help="also draw the diagram to FILE.png, one panel per H (log axes where an "
                    "axis is log-spaced; --model nonlinear: the map of where the linear "
                    "theory is within 1, 5, 20 %%)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted .zarr sweep: blocks whose checksums verify are "
                        "kept, damaged and missing ones recomputed (docs/sweeps.md)")
    p.add_argument("--tau-block", type=count(1, MAX_TAU_BLOCK), default=None, metavar="N",
                   help="tau values per block of the store (default: about n_tau/8, at most "
                        f"32; in [1, {MAX_TAU_BLOCK}])")
    p.add_argument("--dask-timeout", type=real(0.0, MAX_DASK_TIMEOUT, lo_open=True),
                   default=60.0, metavar="SECONDS",
                   help="longest wait on dask: connecting, no worker left, scheduler gone "
                        "(default 60); then exit 2, finished blocks kept")
    p.add_argument("--dashboard", nargs="?", const="127.0.0.1:8787", default=None,
                   type=text(200), metavar="ADDRESS",
                   help="with --scheduler local: serve the dask dashboard (default address "
                        "127.0.0.1:8787); off unless given")
    p.add_argument("--max-cost", type=real(1.0, L.NONLINEAR_MAP_COST_CEILING_S), default=None,
                   metavar="SECONDS",
                   help="modelled CPU seconds the grid may take (default "
                        f"{L.PHASE_COST_MAX_S:g} for the linear shell, one column solve per "
                        "(tau, H); --model nonlinear: a worst case with no point lifting "
                        f"off, default {L.NONLINEAR_MAP_COST_MAX_S:g}; at most "
                        f"{L.NONLINEAR_MAP_COST_CEILING_S:g}): a larger grid is refused "
                        "before any work (docs/limits.md)")
    add_max_memory(p)
    p.set_defaults(func=run, _validate=validate, _own_progress=True)


def axis(name: str, text: str, positive: bool = False):
    """An axis of the sweep (:func:`parse_axis`)."""
    return parse_axis(name, text, positive=positive)


def validate(args) -> None:
    """Checks that need several arguments: exclusive flags, the grid's memory estimate."""
    if args.overwrite and args.resume:
        raise UserError("--overwrite and --resume exclude each other")
    out = str(args.output).rstrip("/")
    if args.resume and not out.endswith(".zarr"):
        raise UserError("--resume needs a .zarr output (netCDF is written only at the end)")
    if args.dashboard is not None and args.scheduler != "local":
        raise UserError("--dashboard: only with --scheduler local (a running cluster serves "
                        "its own dashboard)")
    if args.model == "nonlinear":
        validate_nonlinear(args)
        return
    for flag, value in (("--curvature", args.curvature), ("--segments", args.segments)):
        if value is not None:
            raise UserError(f"{flag}: only with --model nonlinear")
    if args.no_error_estimate:
        raise UserError("--no-error-estimate: only with --model nonlinear")
    n = axis_size(args.beta) * axis_size(args.tau) * axis_size(args.damping)
    check_memory(f"a phase grid of {n} points", n * L.PHASE_BYTES_PER_POINT, args.max_memory)
    check_grid_cost(args)


def check_grid_cost(args) -> None:
    """The linear grid's modelled cost (one column solve per (tau, H), every beta at once;
    lamsa.core.shell.efficiency_cost.column_cost) against --max-cost (pure Python, before
    any import).  Fuzz finding (issue 17): `--beta 1e-6:0.1:4 --tau 0` ran for over 120 s
    with no bound, each tau = 0 point a filtered solve of ~20-35 s a beta."""
    from lamsa.core.shell.efficiency_cost import column_cost  # pure Python

    from ._efficiency import axis_values

    n_beta = axis_size(args.beta)
    Hs = axis_values(args.damping)
    over = sum(1 for h in Hs if h * h / 4.0 >= 3.141592653589793**4)
    h_under, h_over = 0.0, 2.0 * 3.141592653589793**2
    est = 0.0
    for tau in axis_values(args.tau):  # <= 1e5 values: the H are counted, not looped
        if tau <= 0:
            est += len(Hs) * column_cost(0.0, 0.0, n_beta)
            continue
        est += (len(Hs) - over) * column_cost(tau, h_under, n_beta, args.rtol,
                                              modes=args.modes)
        est += over * column_cost(tau, h_over, n_beta, args.rtol, modes=args.modes)
    limit = L.PHASE_COST_MAX_S if args.max_cost is None else args.max_cost
    if est > limit:
        raise UserError(f"--beta x --tau x --damping: the grid is estimated at {est:.3g} s of "
                        f"computing, over the limit --max-cost {limit:g} s (docs/limits.md); "
                        f"use fewer points (tau = 0 costs ~35 s a beta, an over-damped H "
                        f"~0.05 s a point), or raise --max-cost")


def validate_nonlinear(args) -> None:
    """--model nonlinear: one beta, one H, the rod's tau range, the map's size limit."""
    import math

    from ._common import _axis_spec

    if args.curvature is None:
        raise UserError("--model nonlinear needs --curvature K1:K2:N (or a list)")
    if args.tau_block is not None:
        raise UserError("--tau-block: not with --model nonlinear (a store block is one "
                        "curvature row)")
    for flag, value in (("--beta", args.beta), ("--damping", args.damping)):
        if axis_size(value) != 1:
            raise UserError(f"{flag}: --model nonlinear takes one value (a map is over "
                            "curvature and tau)")
    n_k, n_t = axis_size(args.curvature), axis_size(args.tau)
    n = n_k * n_t
    if n > L.NONLINEAR_MAP_POINTS_MAX:
        raise UserError(f"--curvature x --tau: {n_k} x {n_t} = {n} points exceed the limit "
                        f"{L.NONLINEAR_MAP_POINTS_MAX} of a non-linear map (docs/limits.md)")
    # pure Python checks (no numpy before the arguments are valid)
    _axis_spec("--tau: ", args.tau, True, L.ROD_TAU_MIN, L.ROD_TAU_MAX, False,
               L.AXIS_POINTS_MAX, "the rod's release time range, as lamsa nonlinear")
    spec = _axis_spec("--curvature: ", args.curvature, True, L.K_MIN, L.ROD_K_MAX, False,
                      L.AXIS_POINTS_MAX, "")
    if max(spec[1] if spec[0] == "list" else spec[1:3]) >= 2 * math.pi:
        raise UserError("--curvature: values must be < 2 pi (K >= 2 pi closes the arch "
                        "into a circle)")
    seg = 64 if args.segments is None else args.segments
    if not args.no_error_estimate and (seg % 16 or seg < 32):
        raise UserError(f"--segments: {seg} with the error estimate needs N divisible by 16 "
                        "and >= 32 (or give --no-error-estimate)")
    check_memory(f"a non-linear map of {n} points", n * L.NONLINEAR_MAP_BYTES_PER_POINT,
                 args.max_memory)
    from lamsa.core.rod_cost import map_cost  # pure Python

    from ._efficiency import axis_values

    limit = L.NONLINEAR_MAP_COST_MAX_S if args.max_cost is None else args.max_cost
    est = map_cost(n_k, axis_values(args.tau), seg, not args.no_error_estimate)
    if est > limit:
        raise UserError(f"--curvature x --tau x --segments: the map is estimated at up to "
                        f"{est:.3g} s of computing (every point to t_max = 5 + 20 tau), over "
                        f"the limit --max-cost {limit:g} s (docs/limits.md); use fewer points, "
                        f"fewer segments, smaller tau, --no-error-estimate, or raise "
                        f"--max-cost")


def parse_grid(args):
    import numpy as np

    beta = axis("beta", args.beta, positive=True)
    tau = axis("tau", args.tau)
    damping = axis("damping", args.damping)
    if np.any(tau < 0):
        raise UserError("--tau: values must be >= 0")
    if np.any(damping < 0):
        raise UserError("--damping: values must be >= 0")
    return beta, tau, damping


def run(args) -> int:
    from pathlib import Path

    if args.model == "nonlinear":
        return run_nonlinear(args)
    beta, tau, damping = parse_grid(args)
    modes = _modes(args.modes)
    _require_backends(args)
    import sys

    from lamsa.sweep import silence_dask_logs, sweep_arrays

    if args.scheduler is not None:
        silence_dask_logs()  # lamsa reports every dask failure in one line
    # plain arrays: a netCDF output is written without importing xarray (issue 20)
    grid = sweep_arrays(beta, tau, damping, modes=modes, rtol=args.rtol,
                        scheduler=args.scheduler, output=Path(args.output),
                        overwrite=args.overwrite, resume=args.resume,
                        progress=progress_enabled(args), tau_block=args.tau_block,
                        timeout=args.dask_timeout, dashboard=args.dashboard,
                        on_message=lambda msg: print(f"lamsa phase: {msg}", file=sys.stderr))
    n = int(grid["jumped"].size)
    print(f"{args.output}: {n} points, {int(grid['jumped'].sum())} jump, "
          f"{int((~grid['certified']).sum())} not certified, "
          f"{int(grid['fallback'].sum())} re-solved point by point")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from lamsa.plotting.phase import plot_phase_slices

        from ._common import save_figure

        fig, _ = plot_phase_slices(grid.to_dataset())
        save_figure(fig, args.plot, overwrite=args.overwrite)
        print(f"figure: {args.plot}")
    return 0


def run_nonlinear(args) -> int:
    from pathlib import Path

    beta, tau, damping = parse_grid(args)
    K = axis("curvature", args.curvature, positive=True)
    modes = _modes(args.modes)
    _require_backends(args)
    import sys

    from lamsa.nonlinear_map import nonlinear_map
    from lamsa.sweep import silence_dask_logs

    if args.scheduler is not None:
        silence_dask_logs()
    ds = nonlinear_map(K, tau, beta=float(beta[0]), H=float(damping[0]),
                       n_segments=64 if args.segments is None else args.segments,
                       error_estimate=not args.no_error_estimate, modes=modes, rtol=args.rtol,
                       scheduler=args.scheduler, output=Path(args.output),
                       overwrite=args.overwrite, resume=args.resume,
                       progress=progress_enabled(args), timeout=args.dask_timeout,
                       dashboard=args.dashboard,
                       on_message=lambda msg: print(f"lamsa phase: {msg}", file=sys.stderr))
    n = int(ds["jumped"].size)
    err = ds["linear_error_percent"].values
    import numpy as np

    finite = np.isfinite(err)
    print(f"{args.output}: {n} points, {int(ds['jumped'].sum())} jump, "
          f"{int((~ds['certified']).sum())} not certified, "
          f"linear theory within 5 % at {int((np.abs(err[finite]) <= 5).sum())} of "
          f"{int(finite.sum())} points with a linear reference")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from lamsa.figures.nonlinear import linear_validity_figure

        from ._common import save_figure

        fig, _ = linear_validity_figure(ds)
        save_figure(fig, args.plot, overwrite=args.overwrite)
        print(f"figure: {args.plot}")
    return 0


def _modes(value):
    """parse_modes with any argparse-style error turned into a one-line UserError."""
    import argparse

    if not isinstance(value, str):
        return value
    try:
        return parse_modes(value)
    except argparse.ArgumentTypeError as exc:
        raise UserError(f"--modes: {exc}") from None


def _require_backends(args) -> None:
    """The optional packages this run needs (one line naming the pip extra if missing)."""
    from lamsa._optional import require

    if args.scheduler:
        require("distributed", feature="--scheduler")
    out = str(args.output)
    if out.endswith(".zarr"):
        require("zarr", feature="-o OUT.zarr")
    elif out.endswith(".nc"):
        require("netCDF4", feature="-o OUT.nc")
