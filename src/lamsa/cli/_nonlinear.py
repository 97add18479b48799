"""``lamsa nonlinear``: one fully non-linear jump of the discrete rod (beyond the paper)."""

from __future__ import annotations

from ._common import UserError, print_json


def _add_model_args(p) -> None:
    p.add_argument("--curvature", type=float, required=True, help="K = l |kappa0| (> 0, < 2 pi)")
    p.add_argument("--beta", type=float, required=True, help="elastogravity number beta > 0")
    p.add_argument("--tau", type=float, required=True, help="release time tau >= 0")
    p.add_argument("--damping", type=float, default=0.0,
                   help="H: transverse drag (axial drag H/2), default 0")
    p.add_argument("--protocol", default="exponential",
                   help="release protocol: exponential (default), linear, cosine, step")
    p.add_argument("--segments", type=int, default=64, help="number of rod segments N (even)")


def register(sub) -> None:
    p = sub.add_parser("nonlinear", help="fully non-linear jump of a deep arch (discrete rod)")
    _add_model_args(p)
    p.add_argument("--no-flight", action="store_true", help="stop at lift-off (no apex)")
    p.add_argument("--json", action="store_true", help="print one JSON record")
    p.set_defaults(func=run)


def solve(args, **kwargs):
    from lamsa.core.rod import nonlinear_jump

    try:
        return nonlinear_jump(args.curvature, args.beta, args.tau, args.damping,
                              protocol=args.protocol, n_segments=args.segments, **kwargs)
    except RuntimeError as exc:
        raise UserError(str(exc)) from None


def run(args) -> int:
    r = solve(args, flight=not args.no_flight)
    if args.json:
        print_json(r.to_dict())
        return 0
    print(f"non-linear rod: K = {r.curvature_length:g}, beta = {r.beta:g}, tau = {r.tau:g}, "
          f"H = {r.damping:g}, protocol {r.protocol}, N = {r.n_segments}, dt = {r.dt:.3g}")
    if not r.jumped:
        print(f"  no jump: {r.message}")
        return 0
    cert = "certified" if r.liftoff_certified else "NOT certified"
    print(f"  T_jump            = {r.t_jump:.6g}   (lift-off {cert})")
    print(f"  take-off velocity = {r.takeoff_velocity:.6g} [l^2|kappa0|/t0]"
          f" = {r.takeoff_velocity_rod:.6g} [l/t0]")
    print(f"  efficiency        = {r.efficiency_percent:.4g} %")
    print(f"  jump height       = {r.jump_height:.6g} [l^2|kappa0|] = {r.jump_height_rod:.6g} [l]")
    print(f"  energy ledger closes to {r.energy_error:.2g} (relative to E0)")
    return 0
