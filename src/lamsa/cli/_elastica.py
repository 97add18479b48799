"""``lamsa elastica --curvature K [--beta B] [--json]``: latched non-linear statics."""

from __future__ import annotations

import math

from ._common import UserError, print_json


def register(sub) -> None:
    p = sub.add_parser("elastica", help="latch force and stored energy of the latched elastica")
    p.add_argument("--curvature", type=float, required=True, help="K = l |kappa0| > 0")
    p.add_argument("--beta", type=float, default=math.inf,
                   help="elastogravity number (default inf: weak gravity)")
    p.add_argument("--method", choices=("shooting", "elliptic"), default="shooting",
                   help="elliptic: the paper's weak-gravity closed form (needs beta = inf)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.core.elastica import latched_state

    if not (math.isfinite(args.curvature) and args.curvature > 0):
        raise UserError(f"--curvature must be a finite number > 0 (allowed range: (0, inf)), "
                        f"got {args.curvature}")
    if not args.beta > 0:
        raise UserError(f"--beta must be > 0 (allowed range: (0, inf]), got {args.beta}")
    st = latched_state(args.curvature, args.beta, method=args.method)
    out = {
        "curvature_length": st.curvature_length,
        "beta": st.beta,
        "latch_force": st.pressing_force,  # force pushing the centre down [E I |kappa0|/l]
        "latch_force_linear": -st.latch_force_linear,
        "stored_energy": st.stored_energy,
        "stored_energy_linear": st.stored_energy_linear,
        "bending_energy": st.bending_energy,
        "gravitational_energy": st.gravitational_energy,
        "theta0": st.theta0,
        "method": st.method,
        "exists": st.exists,
        "message": st.message,
    }
    if args.json:
        print_json(out)
    else:
        print(f"K = {st.curvature_length:g}, beta = {st.beta:g} ({st.method})")
        if not st.exists:
            print(f"  no admissible latched solution: {st.message}")
        else:
            print(f"  latch force   {st.pressing_force:.8g}   (linear {-st.latch_force_linear:.8g})"
                  "  [E I |kappa0| / l]")
            print(f"  stored energy {st.stored_energy:.8g}   (linear {st.stored_energy_linear:.8g})"
                  "  [E I kappa0^2 l]")
            print(f"  end angle theta0 = {st.theta0:.6g} rad")
    return 0
