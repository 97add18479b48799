"""``lamsa nonlinear``: one fully non-linear jump of the discrete rod (beyond the paper)."""

from __future__ import annotations

from . import _limits as L
from ._common import UserError, count, print_json, real
from ._profile_args import add_profile_args, profile_of

PROTOCOLS = ("exponential", "linear", "cosine", "step")


def _add_model_args(p) -> None:
    p.add_argument("--curvature", type=real(L.K_MIN, L.ROD_K_MAX, hi_open=True), required=True,
                   help=f"K = l |kappa0| in [{L.K_MIN:g}, 2 pi)")
    p.add_argument("--beta", type=real(L.BETA_MIN, L.BETA_MAX), required=True,
                   help=f"elastogravity number beta in [{L.BETA_MIN:g}, {L.BETA_MAX:g}]")
    p.add_argument("--tau", type=real(L.ROD_TAU_MIN, L.ROD_TAU_MAX, allow_zero=True),
                   required=True,
                   help=f"release time tau: 0 (step protocol) or in [{L.ROD_TAU_MIN:g}, "
                        f"{L.ROD_TAU_MAX:g}]")
    p.add_argument("--damping", type=real(0.0, L.H_MAX), default=0.0,
                   help=f"H in [0, {L.H_MAX:g}]: transverse drag (axial drag H/2), default 0")
    p.add_argument("--protocol", default="exponential", choices=PROTOCOLS,
                   help="release protocol: exponential (default), linear, cosine, step")
    p.add_argument("--segments", type=count(L.SEGMENTS_MIN, L.SEGMENTS_MAX, even=True),
                   default=64,
                   help=f"number of rod segments N (even, in [{L.SEGMENTS_MIN}, "
                        f"{L.SEGMENTS_MAX}]; cost grows as N^3)")


def register(sub) -> None:
    p = sub.add_parser("nonlinear", help="fully non-linear jump of a deep arch (discrete rod)")
    _add_model_args(p)
    p.add_argument("--no-flight", action="store_true", help="stop at lift-off (no apex)")
    p.add_argument("--no-error-estimate", action="store_true",
                   help="skip the N/2, N/4 runs of the error estimate (~15 %% of the work)")
    p.add_argument("--json", action="store_true", help="print one JSON record")
    p.add_argument("--max-cost", type=real(1.0, L.ROD_RUN_COST_CEILING_S),
                   default=L.ROD_RUN_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds the run may take, a worst case with no "
                        f"lift-off (default {L.ROD_RUN_COST_MAX_S:g}): a larger run is "
                        "refused before any work (docs/limits.md)")
    add_profile_args(p)
    p.set_defaults(func=run, _validate=validate)


def validate(args) -> None:
    """The run's modelled cost against --max-cost (pure Python, before any import)."""
    check_run_cost(args.segments, args.tau, args.max_cost, flight=not args.no_flight,
                   error_estimate=not args.no_error_estimate,
                   thickness=args.thickness_profile or (),
                   curvature=args.curvature_profile or ())


def check_run_cost(segments: int, tau: float, limit: float, *, flight: bool = True,
                   error_estimate: bool = False, t_max: float | None = None,
                   thickness=(), curvature=(), runs: int = 1) -> None:
    """Refuse ``runs`` rod runs whose modelled cost (lamsa.core.rod_cost.run_cost, a
    profiled rod at its finer step) exceeds limit."""
    from lamsa.core.rod_cost import run_cost  # pure Python

    est = runs * run_cost(segments, tau, flight=flight, error_estimate=error_estimate,
                          t_max=t_max, thickness=thickness, curvature=curvature)
    if est > limit:
        what = "--segments x --tau" + (" x --thickness-profile" if thickness else "")
        hints = ("fewer segments, a smaller tau"
                 + (", a flatter thickness profile" if thickness else "")
                 + (", --no-flight, --no-error-estimate" if runs == 1 else ""))
        raise UserError(f"{what}: the run is estimated at up to {est:.3g} s of "
                        f"computing (no lift-off before t_max, the flight to its cap), over "
                        f"the limit --max-cost {limit:g} s (docs/limits.md); use {hints}, "
                        f"or raise --max-cost")


def solve(args, **kwargs):
    from lamsa.core.rod import nonlinear_jump

    if hasattr(args, "thickness_profile"):  # issue 12 (lamsa nonlinear; not lamsa animate)
        prof = profile_of(args)
        kwargs.update(thickness=prof.thickness, curvature=prof.curvature)
    try:
        return nonlinear_jump(args.curvature, args.beta, args.tau, args.damping,
                              protocol=args.protocol, n_segments=args.segments, **kwargs)
    except RuntimeError as exc:
        # the latched state is found by continuation in K from a flat rod; a failure names
        # a continuation step, not what the user asked for: say that instead (issue 17)
        raise UserError(
            f"no latched state for --curvature {args.curvature:g} --beta {args.beta:g} "
            f"({args.segments} segments): the statics solver found no equilibrium of the rod "
            "pressed flat at its centre"
            + (" (gravity this strong, beta << 1, sags the rod beyond the latch)"
               if args.beta < 0.1 else "") + f"; solver: {_strip_k(str(exc))}") from None


def _strip_k(msg: str) -> str:
    """The solver's message without the continuation parameters it names."""
    import re

    return re.sub(r"\s*\(K=[^)]*\)", "", msg).strip() or "did not converge"


def run(args) -> int:
    r = solve(args, flight=not args.no_flight,
              error_estimate=not getattr(args, "no_error_estimate", True))
    if args.json:
        print_json(r.to_dict())
        return 0
    print(f"non-linear rod: K = {r.curvature_length:g}, beta = {r.beta:g}, tau = {r.tau:g}, "
          f"H = {r.damping:g}, protocol {r.protocol}, N = {r.n_segments}, dt = {r.dt:.3g}")
    if not r.jumped:
        print(f"  no jump: {r.message}")
        return 0
    cert = "certified" if r.liftoff_certified else "NOT certified"
    def pm(e, digits=2):
        return "" if e != e else f" ± {e:.{digits}g}"  # nan: not estimated

    print(f"  T_jump            = {r.t_jump:.6g}{pm(r.t_jump_error)}   (lift-off {cert})")
    print(f"  take-off velocity = {r.takeoff_velocity:.6g}{pm(r.takeoff_velocity_error)}"
          f" [l^2|kappa0|/t0] = {r.takeoff_velocity_rod:.6g} [l/t0]")
    print(f"  efficiency        = {r.efficiency_percent:.4g}{pm(r.efficiency_error)} %")
    print(f"  jump height       = {r.jump_height:.6g}{pm(r.jump_height_error)} [l^2|kappa0|]"
          f" = {r.jump_height_rod:.6g} [l]")
    if r.error_segments:
        print(f"  error estimates from N = {', '.join(map(str, r.error_segments))} "
              f"(first-order Richardson, docs/nonlinear.md)")
    print(f"  energy ledger closes to {r.energy_error:.2g} (relative to E0)")
    return 0
