"""``lamsa elastica --curvature K [--beta B] [--json]``: latched non-linear statics."""

from __future__ import annotations

import math

from . import _limits as L
from ._common import UserError, print_json, real


def register(sub) -> None:
    p = sub.add_parser("elastica", help="latch force and stored energy of the latched elastica")
    # the ranges are the core's (lamsa.core.limits, checked again by latched_state)
    p.add_argument("--curvature", type=real(L.ELASTICA_K_MIN, L.ELASTICA_K_MAX), required=True,
                   help=f"K = l |kappa0| in [{L.ELASTICA_K_MIN:g}, {L.ELASTICA_K_MAX:g}]")
    p.add_argument("--beta", type=real(L.ELASTICA_BETA_MIN, L.BETA_MAX, allow_inf=True),
                   default=math.inf,
                   help=f"elastogravity number in [{L.ELASTICA_BETA_MIN:g}, {L.BETA_MAX:g}] or "
                        "inf (default inf: weak gravity)")
    p.add_argument("--method", choices=("shooting", "elliptic"), default="shooting",
                   help="elliptic: the paper's weak-gravity closed form (needs beta = inf)")
    p.add_argument("--json", action="store_true", help="print one JSON document")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.core.elastica import latched_state

    try:
        st = latched_state(args.curvature, args.beta, method=args.method)
    except RuntimeError as exc:  # the solver's own account of a failure: an answer, not a bug
        raise UserError(f"--curvature {args.curvature:g} --beta {args.beta:g}: no latched "
                        f"state found ({exc})") from None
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
