"""``lamsa massspring``: lift-off of the 1D mass-spring LaMSA model (SI "mass-spring")."""

from __future__ import annotations

import sys

from . import _limits as L
from ._common import print_json, real


def register(sub) -> None:
    p = sub.add_parser(
        "massspring",
        help="jump time and velocity of the 1D mass-spring LaMSA model (SI eq:massspring_Z1)",
    )
    p.add_argument("--protocol", choices=("exponential", "linear", "cosine"),
                   default="exponential", help="latch release F(T)/F0 (SI eq:relaxation)")
    p.add_argument("--beta", type=real(L.MS_BETA_MIN, L.MS_BETA_MAX), required=True,
                   help=f"k l0/(m1 g) in [{L.MS_BETA_MIN:g}, {L.MS_BETA_MAX:g}]")
    p.add_argument("--gamma", type=real(0.0, L.MS_GAMMA_MAX), default=0.1,
                   help=f"damping Gamma in [0, {L.MS_GAMMA_MAX:g}] (default 0.1)")
    p.add_argument("--mu", type=real(0.0, L.MS_MU_MAX), default=0.1,
                   help=f"mass ratio m2/m1 in [0, {L.MS_MU_MAX:g}] (default 0.1)")
    p.add_argument("--tau", type=real(L.MS_TAU_MIN, L.MS_TAU_MAX, allow_zero=True,
                                      reason="tau = 0 is the instantaneous release"),
                   required=True,
                   help=f"release time scale tau: 0 (instantaneous) or in "
                        f"[{L.MS_TAU_MIN:g}, {L.MS_TAU_MAX:g}]")
    p.add_argument("--method", choices=("exact", "closed_form", "numerical"), default="exact",
                   help="solution used by the lift-off finder (default exact)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.core.massspring import MassSpringParams, jump
    from lamsa.core.release import get_protocol

    params = MassSpringParams(args.beta, args.gamma, args.mu)
    protocol = get_protocol(args.protocol, args.tau)
    res = jump(params, protocol, method=args.method)
    if args.json:
        print_json({
            "protocol": args.protocol,
            "beta": params.beta,
            "gamma": params.gamma,
            "mu": params.mu,
            "tau": protocol.tau,
            "jumped": bool(res.jumped),
            "t_jump": res.T_jump if res.jumped else None,
            "velocity": res.velocity if res.jumped else None,
        })
    else:
        print(f"1D mass-spring: protocol={args.protocol} beta={params.beta:g} "
              f"gamma={params.gamma:g} mu={params.mu:g} tau={protocol.tau:g}")
        if res.jumped:
            print(f"  jumps at T_jump = {res.T_jump:.10g} with velocity Z1' = {res.velocity:.10g}")
        else:
            print("  does not jump")
        print(f"  {res.message}")
    if res.status == "undecided":  # neither a lift-off nor a certificate: say so, exit 1
        print(f"lamsa massspring: undecided: {res.message}", file=sys.stderr)
        return 1
    return 0
