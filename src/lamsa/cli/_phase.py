"""``lamsa phase``: phase diagram of the linear shell over (beta, tau, H) (SI "Phase diagram")."""

from __future__ import annotations

import sys

import numpy as np

from ._common import UserError, parse_axis, parse_modes


def register(sub) -> None:
    p = sub.add_parser(
        "phase",
        help="phase diagram: jump or not, T_jump, efficiency over a (beta, tau, H) grid",
        description="Each axis is A:B:N (linear), A:B:N:log (log-spaced, endpoints included) "
                    "or a comma-separated list.",
    )
    p.add_argument("--beta", required=True, help="beta axis (values > 0)")
    p.add_argument("--tau", required=True, help="tau axis (values >= 0)")
    p.add_argument("--damping", required=True, help="damping values H1,H2,... (>= 0)")
    p.add_argument("--modes", default="converged", help="converged | paper | N (default converged)")
    p.add_argument("--rtol", type=float, default=1e-6, help="tolerance on R for 'converged'")
    p.add_argument("--scheduler", default=None,
                   help="'local' (start a LocalCluster) or a dask scheduler address; "
                        "default: in-process")
    p.add_argument("-o", "--output", required=True, help="OUT.nc or OUT.zarr")
    p.add_argument("--plot", default=None, help="also draw the first H slice to FILE.png")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument("--resume", action="store_true", help="continue an interrupted .zarr sweep")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def axis(name: str, text: str, positive: bool = False) -> np.ndarray:
    """An axis of the sweep (:func:`parse_axis`)."""
    return parse_axis(name, text, positive=positive)


def parse_grid(args):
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

    from lamsa.sweep import sweep

    beta, tau, damping = parse_grid(args)
    modes = _modes(args.modes)
    if args.overwrite and args.resume:
        raise UserError("--overwrite and --resume exclude each other")
    if args.plot is not None and not str(args.plot).endswith(".png"):
        raise UserError(f"--plot: expected FILE.png, got {args.plot!r}")
    progress = (not args.quiet) and sys.stderr.isatty()
    ds = sweep(beta, tau, damping, modes=modes, rtol=args.rtol, scheduler=args.scheduler,
               output=Path(args.output), overwrite=args.overwrite, resume=args.resume,
               progress=progress)
    n = int(ds["jumped"].size)
    print(f"{args.output}: {n} points, {int(ds['jumped'].sum())} jump, "
          f"{int((~ds['certified']).sum())} not certified, "
          f"{int(ds['fallback'].sum())} re-solved point by point")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from lamsa.plotting.phase import plot_phase_slice

        fig, _ = plot_phase_slice(ds, float(ds["damping"].values[0]))
        fig.savefig(args.plot, dpi=150)
        print(f"figure: {args.plot}")
    return 0


def _modes(text):
    """parse_modes with any argparse-style error turned into a one-line UserError."""
    import argparse

    try:
        return parse_modes(text)
    except argparse.ArgumentTypeError as exc:
        raise UserError(f"--modes: {exc}") from None
