"""``lamsa boundary``: the largest jumping tau for each beta, with every jumping interval."""

from __future__ import annotations

from ._common import UserError, print_json
from ._phase import _modes, axis


def register(sub) -> None:
    p = sub.add_parser(
        "boundary",
        help="phase boundary: largest tau that still jumps for each beta (SI eq:tauboundary)",
    )
    p.add_argument("--damping", type=float, required=True, help="damping H >= 0")
    p.add_argument("--beta", required=True, help="beta axis (A:B:N, A:B:N:log or list; > 0)")
    p.add_argument("--tau-min", type=float, default=1e-3, help="smallest tau scanned (> 0)")
    p.add_argument("--tau-max", type=float, default=None,
                   help="largest tau scanned (default 3 x max(24 beta/pi^3, 0.3), extended "
                        "while the shell still jumps there)")
    p.add_argument("--n-scan", type=int, default=120, help="log-spaced tau scan points")
    p.add_argument("--tol", type=float, default=1e-4, help="relative tolerance on each end")
    p.add_argument("--modes", default="converged", help="converged | paper | N")
    p.add_argument("--json", action="store_true",
                   help="accepted for symmetry with the other commands: the output is always JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.sweep import boundary

    beta = axis("beta", args.beta, positive=True)
    if args.damping < 0:
        raise UserError("--damping must be >= 0")
    if args.tau_min <= 0 or (args.tau_max is not None and args.tau_max <= args.tau_min):
        raise UserError("--tau-min must be > 0 and below --tau-max")
    if args.n_scan < 2:
        raise UserError("--n-scan must be >= 2")
    if not 0 < args.tol < 0.1:
        raise UserError("--tol must be in (0, 0.1)")
    res = boundary(beta, args.damping, tau_min=args.tau_min, tau_max=args.tau_max,
                   n_scan=args.n_scan, tol=args.tol, modes=_modes(args.modes))
    print_json(res)
    return 0

