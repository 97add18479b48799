"""``lamsa latch``: a latch mechanism (geometry, friction, motor) releasing a body (docs/latch.md).

Beyond the paper: the latch force F(T) is produced by the latch (LaMSA template model)
instead of prescribed; the run reports it, the template metrics, the effective release
tau and the jump with that prescribed release.  All groups are dimensionless
(docs/latch.md lists their physical meaning and defaults).
"""

from __future__ import annotations

import math

from ._common import UserError, print_json

BODIES = ("shell", "massspring", "rod")
GEOMETRIES = ("parabolic", "circular")


def register(sub) -> None:
    p = sub.add_parser(
        "latch",
        help="release a body by a latch mechanism (geometry, friction, unlatching motor)",
        description="Couple a LaMSA template latch (surface shape, mass, Coulomb friction, "
        "unlatching motor) to a body; report the latch force it produces, unlatching time, "
        "lift-off, take-off velocity, efficiency, the template metrics, the effective "
        "release tau and the jump with the fitted prescribed release (docs/latch.md). "
        "Every flag has a default: `lamsa latch --body shell --json` runs an example.",
    )
    p.add_argument("--body", choices=BODIES, default="shell",
                   help="shell (linear arch, default), massspring (SI 1D model) or rod "
                        "(non-linear rod, --curvature K, --segments N)")
    p.add_argument("--geometry", choices=GEOMETRIES, default="parabolic",
                   help="latch surface: parabolic (default) or circular")
    p.add_argument("--latch-mass", type=float, default=1.0,
                   help="M = latch mass / body mass > 0 (default 1; 'inf' with --latch-speed: "
                        "a prescribed latch path)")
    p.add_argument("--friction", type=float, default=0.1,
                   help="Coulomb coefficient mu >= 0 at the contact (default 0.1)")
    p.add_argument("--motor-force", type=float, default=None,
                   help="motor stall force / holding force F0, >= 0 (default 1)")
    p.add_argument("--motor-speed", type=float, default=None,
                   help="motor's unloaded speed V_max > 0, 'inf' for a constant force "
                        "(default 1)")
    p.add_argument("--latch-speed", type=float, default=None,
                   help="no motor: the latch starts with this speed V0 >= 0 and coasts "
                        "(excludes --motor-force/--motor-speed)")
    p.add_argument("--latch-radius", type=float, default=0.1,
                   help="R > 0: radius of curvature of the latch surface at its apex "
                        "(default 0.1)")
    p.add_argument("--runway", type=float, default=0.0,
                   help="D >= 0: flat runway before the curved part (default 0)")
    p.add_argument("--latch-width", type=float, default=None,
                   help="W > 0: extent of the parabola past the runway (default R; the "
                        "circle's is R)")
    p.add_argument("--contact-start", type=float, default=0.0,
                   help="X0 >= 0: latched contact position on the surface (default 0)")
    p.add_argument("--beta", type=float, default=None,
                   help="body's beta (default: shell 1, massspring 5, rod 10)")
    p.add_argument("--damping", type=float, default=0.1,
                   help="H (shell) or Gamma (massspring) >= 0 (default 0.1)")
    p.add_argument("--mass-ratio", type=float, default=0.1,
                   help="massspring only: m2/m1 >= 0 (default 0.1)")
    p.add_argument("--curvature", type=float, default=1.0,
                   help="rod only: K = l |kappa0| in [0.001, 6] (default 1)")
    p.add_argument("--segments", type=int, default=64,
                   help="rod only: rod segments N, even, in [8, 128] (default 64; the "
                        "cost grows like N^3)")
    p.add_argument("--modes", type=int, default=7,
                   help="shell: dynamic modes n <= N (the rest quasi-static; default 7, "
                        "at most 9)")
    p.add_argument("--dt", type=float, default=1e-3,
                   help="output sampling step in [1e-5, 1] (default 1e-3; at most 200000 "
                        "samples up to --t-max)")
    p.add_argument("--t-max", type=float, default=50.0,
                   help="give up after this time, (0, 100] (default 50)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def _check(flag, key, value):
    if value is None:
        return
    from lamsa.core import latch_limits  # pure Python: no numpy yet

    try:
        latch_limits.check(key, value)
    except (TypeError, ValueError) as exc:
        raise UserError(f"--{flag}: {exc}") from None


def validate(args) -> None:
    """Check every flag before importing the heavy layers (one-line errors; the ranges of
    docs/limits.md 'Latch mechanism', lamsa.core.latch_limits)."""
    beta_key = "massspring beta" if args.body == "massspring" else "shell beta"
    for flag, key, value in [
        ("latch-mass", "latch mass", args.latch_mass), ("friction", "friction", args.friction),
        ("motor-force", "motor force", args.motor_force),
        ("motor-speed", "motor speed", args.motor_speed),
        ("latch-speed", "latch speed", args.latch_speed),
        ("latch-radius", "latch radius", args.latch_radius), ("runway", "runway", args.runway),
        ("latch-width", "latch width", args.latch_width),
        ("beta", beta_key, args.beta), ("damping", "damping", args.damping),
        ("mass-ratio", "mass ratio", args.mass_ratio), ("modes", "modes", args.modes),
        ("dt", "time step dt", args.dt), ("t-max", "t_max", args.t_max),
    ]:
        _check(flag, key, value)
    if not (math.isfinite(args.contact_start) and args.contact_start >= 0):
        raise UserError(f"--contact-start must be a finite number >= 0, got {args.contact_start}")
    _check("curvature", "curvature", args.curvature)
    _check("segments", "segments", args.segments)
    if args.segments % 2:
        raise UserError(f"--segments must be even (a node at the centre), got {args.segments}")
    if args.latch_speed is not None and (args.motor_force is not None
                                         or args.motor_speed is not None):
        raise UserError("--latch-speed excludes --motor-force/--motor-speed (a given latch "
                        "speed means no motor)")
    if math.isinf(args.latch_mass) and args.latch_speed is None:
        raise UserError("--latch-mass inf (a prescribed path) needs --latch-speed")
    from lamsa.core.latch_limits import MAX_SAMPLES

    if args.t_max / args.dt > MAX_SAMPLES:
        raise UserError(f"--t-max/--dt = {args.t_max / args.dt:.3g} samples exceeds the limit "
                        f"{MAX_SAMPLES}")


def run(args) -> int:
    validate(args)
    from lamsa.latch import make_body, make_latch, run_latch, to_record

    try:
        body = make_body(args.body, beta=args.beta, damping=args.damping,
                         mass_ratio=args.mass_ratio, curvature=args.curvature,
                         modes=args.modes, segments=args.segments)
    except RuntimeError as exc:  # the rod's statics found no latched equilibrium
        raise UserError(f"--curvature/--beta: no latched rod: {exc}") from None
    except ValueError as exc:
        raise UserError(f"--body {args.body}: {exc}") from None
    latch = make_latch(args.geometry, latch_mass=args.latch_mass, friction=args.friction,
                       motor_force=args.motor_force, motor_speed=args.motor_speed,
                       latch_speed=args.latch_speed, latch_radius=args.latch_radius,
                       runway=args.runway, latch_width=args.latch_width,
                       contact_start=args.contact_start)
    res = run_latch(body, latch, dt=args.dt, t_max=args.t_max)
    rec = to_record(res, args.body)
    if args.json:
        print_json(rec)
        return 0
    lt = rec["latch"]
    print(f"latch: {lt['geometry']} R={lt['latch_radius']:g} runway={lt['runway']:g} "
          f"M={lt['latch_mass']:g} mu={lt['friction']:g} motor={lt['motor']} -> body "
          f"{args.body} {rec['body_parameters']}")
    print(f"  status: {rec['status']}: {rec['message']}")
    if rec["stuck"]:
        print(f"  stuck: {rec['reason']}")
        return 0

    def fmt(x):
        return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) \
            else f"{x:.6g}"

    for key in ("unlatch_time", "takeoff_time", "takeoff_velocity", "efficiency_percent",
                "peak_power", "peak_kinetic_energy", "peak_acceleration"):
        print(f"  {key:<20} {fmt(rec[key])}")
    er = rec["effective_release"]
    if er:
        print(f"  effective release: best {er['best']} tau = {er['tau']:.6g} (RMS residual "
              f"{er['residual']:.3g}); exponential tau = {er['fits']['exponential']['tau']:.6g} "
              f"(RMS {er['fits']['exponential']['residual']:.3g})")
        cmp = rec["prescribed_comparison"]
        for k in ("best_fit", "exponential_fit", "replayed_force"):
            if cmp[k]:
                print(f"  jump with {k:<16} T_jump {fmt(cmp[k]['takeoff_time'])}, V "
                      f"{fmt(cmp[k]['takeoff_velocity'])}, efficiency "
                      f"{fmt(cmp[k]['efficiency'])} %")
    return 0
