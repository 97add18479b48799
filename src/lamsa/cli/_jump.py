"""``lamsa jump``: does the linear shell jump, when, and how efficiently (SI eq:R)."""

from __future__ import annotations

import math

from . import _limits as L
from ._common import modes_type, print_json, real, warn
from ._profile_args import add_profile_args, profile_of

#: argument types shared by the linear-shell commands (ranges: lamsa.core.limits)
BETA = real(L.BETA_MIN, L.BETA_MAX)
TAU = real(L.TAU_MIN, L.TAU_MAX, allow_zero=True)
DAMPING = real(0.0, L.H_MAX)
RTOL = real(L.RTOL_MIN, L.RTOL_MAX)

PROTOCOLS = ("exponential", "linear", "cosine")


def register(sub) -> None:
    p = sub.add_parser(
        "jump",
        help="lift-off time, take-off velocity and efficiency of the released linear shell",
        description="Release of the latched linear shell (SI eq:R): certified lift-off time, "
        "take-off velocity and efficiency.",
    )
    p.add_argument("--beta", type=BETA, required=True,
                   help=f"elastogravity number beta in [{L.BETA_MIN:g}, {L.BETA_MAX:g}]")
    p.add_argument("--tau", type=TAU, required=True,
                   help=f"release time tau: 0 (instantaneous) or in [{L.TAU_MIN:g}, {L.TAU_MAX:g}]")
    p.add_argument("--damping", type=DAMPING, required=True,
                   help=f"damping H in [0, {L.H_MAX:g}]")
    p.add_argument("--curvature-sign", type=int, default=-1, choices=(-1, 1),
                   help="kappa0/|kappa0|: -1 (arch, the paper's case, default) or 1")
    p.add_argument("--modes", default="converged", type=modes_type(),
                   help="'converged' (default), 'paper' (ceil(sqrt(2/(pi tau)))) or an integer")
    p.add_argument("--protocol", default="exponential", choices=PROTOCOLS,
                   help="release protocol F(T)/F0 (default exponential, the paper's)")
    p.add_argument("--rtol", type=RTOL, default=None,
                   help="tolerance on R relative to the latched reaction (converged modes)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_profile_args(p)
    p.set_defaults(func=run)


def solve(args):
    """Run the solve for parsed ``args``; returns (result, paper_result or None)."""
    from lamsa.core.shell.jump import DEFAULT_RTOL, jump

    rtol = DEFAULT_RTOL if args.rtol is None else args.rtol
    prof = profile_of(args)
    if not prof.uniform:  # issue 12: profiled strip (docs/profiled.md)
        from lamsa.core.shell.profiled import profiled_jump

        from ._common import UserError

        if args.protocol != "exponential":
            raise UserError("--thickness-profile/--curvature-profile: only the exponential "
                            "release is implemented for a profiled strip")
        if not prof.uniform_thickness and args.modes != "converged":
            raise UserError("--modes: a thickness profile is solved on a Galerkin basis; "
                            "leave --modes at 'converged'")
        res = profiled_jump(args.beta, args.tau, args.damping, args.curvature_sign, prof,
                            modes=args.modes, rtol=rtol)
        paper = None
        if prof.uniform_thickness and args.modes == "converged" and args.tau > 0:
            paper = profiled_jump(args.beta, args.tau, args.damping, args.curvature_sign, prof,
                                  modes="paper")
        return res, paper
    if args.protocol == "exponential":
        res = jump(args.beta, args.tau, args.damping, args.curvature_sign, args.modes, rtol=rtol)
        paper = None
        if args.modes == "converged" and args.tau > 0:
            paper = jump(args.beta, args.tau, args.damping, args.curvature_sign, "paper")
        return res, paper
    from lamsa.core.shell.protocols import jump_protocol

    if args.modes == "paper":
        raise ValueError("--modes paper is defined for the exponential protocol only")
    res = jump_protocol(args.beta, args.tau, args.damping, args.protocol, args.curvature_sign,
                        args.modes, rtol=rtol)
    return res, None


def to_record(res, paper, protocol: str) -> dict:
    rec = {
        "beta": res.beta,
        "tau": res.tau,
        "damping": res.H,
        "latch_force": res.latch_force,
        "stored_energy": res.stored_energy,
        "jumped": res.jumped,
        "t_jump": res.t_jump if res.jumped else None,
        "efficiency_percent": res.efficiency_percent if res.jumped else 0.0,
        "takeoff_velocity": res.takeoff_velocity if res.jumped else None,
        "n_modes": res.n_modes,
        "margin": res.margin,
        # additions beyond the fixed contract
        "curvature_sign": res.sign,
        "protocol": protocol,
        "mode_policy": res.mode_policy,
        "t_jump_over_T1": res.t_jump_over_T1 if res.jumped else None,
        "t_jump_error": res.t_jump_error,
        "truncation_bound": res.truncation_bound,
        "margin_lower_bound": res.margin_lower_bound,
        "certified": res.certified,
        "status": res.status,
        "message": res.message,
        # issue 12: the profiles' cosine coefficients ([] = uniform)
        "thickness_profile": list(getattr(res, "thickness_profile", ())),
        "curvature_profile": list(getattr(res, "curvature_profile", ())),
    }
    if getattr(res, "method", "series") == "galerkin":
        rec["profile_method"] = "galerkin"
        rec["n_grid"] = res.n_grid
    # beyond the fixed contract: where the answer is outside the linear theory's physical
    # meaning (E0 <= 0, a lift-off moving down; lamsa.core.shell.jump.physical_warnings)
    from lamsa.core.shell.jump import physical_warnings

    rec["warnings"] = physical_warnings(res)
    if paper is not None:
        rec["paper_truncation"] = {
            "n_modes": paper.n_modes,
            "jumped": paper.jumped,
            "t_jump": paper.t_jump if paper.jumped else None,
            "efficiency_percent": paper.efficiency_percent,
        }
    return rec


def run(args) -> int:
    res, paper = solve(args)
    rec = to_record(res, paper, args.protocol)
    for w in rec["warnings"]:
        warn("jump", w)
    if args.json:
        print_json(rec)
        return 0
    rows = [
        ("beta, tau, H", f"{res.beta:g}, {res.tau:g}, {res.H:g}  (curvature sign {res.sign:+d}, "
                         f"{args.protocol} release)"),
        ("latch force F0", f"{res.latch_force:.10g}"),
        ("stored energy E0", f"{res.stored_energy:.10g}"),
        ("jumped", "yes" if res.jumped else "no"),
    ]
    if res.jumped:
        rows += [
            ("T_jump", f"{res.t_jump:.10g}  (error <= {res.t_jump_error:.1e})"),
            ("T_jump / T1", f"{res.t_jump_over_T1:.6g}"),
            ("take-off velocity V", f"{res.takeoff_velocity:.10g}"),
            ("efficiency", f"{res.efficiency_percent:.6g} %"),
        ]
    margin = "n/a" if math.isnan(res.margin) else f"{res.margin:.4g}"
    rows += [
        ("margin (smallest R before lift-off)" if res.jumped else "margin (smallest R)", margin),
        ("modes", f"{res.n_modes} ({res.mode_policy}); truncation bound on R {res.truncation_bound:.1e}"),
        ("certified", "yes" if res.certified else "no"),
        ("status", res.message),
    ]
    if paper is not None:
        if paper.jumped and res.jumped:
            d = f"T_jump {paper.t_jump:.8g} (diff {paper.t_jump - res.t_jump:+.2e}), efficiency " \
                f"{paper.efficiency_percent:.6g} % (diff {paper.efficiency_percent - res.efficiency_percent:+.2e})"
        else:
            d = "jumps" if paper.jumped else "does not jump"
        rows.append((f"paper truncation ({paper.n_modes} modes)", d))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    return 0
