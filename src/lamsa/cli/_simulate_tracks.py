"""``lamsa simulate-tracks -o FILE.csv``: tracks of an airborne strip from the linear theory.

Beyond the paper: the forward model of the measurement of SI sec:experiments
(lamsa.tracks.simulate_tracks, docs/experiments.md).  Defaults are the paper's strip.
"""

from __future__ import annotations

import sys

from ._common import UserError


def register(sub) -> None:
    from lamsa.tracks import TrackSimulation

    d = TrackSimulation()
    p = sub.add_parser(
        "simulate-tracks",
        help="write simulated tracked points (CSV) of an airborne strip with damping H",
        description=(
            "Simulate the two ends and the midpoint of a free-free strip oscillating in its "
            "damped fundamental mode about its natural curvature (linearized theory of the "
            "SI), carried by a damped ballistic flight with a slow rotation, plus Gaussian "
            "noise.  Defaults: the paper's strip (rho=1.4e3, h=0.3e-3, l=6.7e-2, E=2.3e9, "
            "kappa0=-pi/l).  The file says in its comments that it is simulated."
        ),
    )
    p.add_argument("-o", "--output", required=True, metavar="FILE.csv", help="output CSV")
    p.add_argument("--damping", type=float, default=d.H, help=f"H [-] (default {d.H})")
    p.add_argument("--noise", type=float, default=d.noise,
                   help="std of Gaussian noise on each coordinate [m] (default 0)")
    p.add_argument("--fps", type=float, default=d.fps, help=f"frame rate [1/s] (default {d.fps:g})")
    p.add_argument("--duration", type=float, default=d.duration,
                   help=f"record length [s] (default {d.duration:g})")
    p.add_argument("--seed", type=int, default=d.seed, help="noise seed (default 0)")
    p.add_argument("--length", type=float, default=d.length, help=f"l [m] (default {d.length:g})")
    p.add_argument("--thickness", type=float, default=d.thickness,
                   help=f"h [m] (default {d.thickness:g})")
    p.add_argument("--density", type=float, default=d.density,
                   help=f"rho [kg/m^3] (default {d.density:g})")
    p.add_argument("--modulus", type=float, default=d.modulus,
                   help=f"E [Pa] (default {d.modulus:g})")
    p.add_argument("--time-scale", type=float, default=None,
                   help="t_s [s]; overrides the material constants")
    p.add_argument("--kappa0", type=float, default=None,
                   help="natural curvature [1/m], negative = arch (default -pi/l)")
    p.add_argument("--amplitude", type=float, default=d.amplitude,
                   help="initial mode amplitude / equilibrium altitude [-] "
                        f"(default {d.amplitude:g})")
    p.add_argument("--phase", type=float, default=d.phase, help="initial phase [rad] (default 0)")
    p.add_argument("--mode3", type=float, default=d.mode3,
                   help="amplitude of the third mode, same units as --amplitude (default 0)")
    p.add_argument("--velocity", type=float, nargs=2, default=list(d.velocity),
                   metavar=("VX", "VZ"),
                   help=f"initial centre-of-mass velocity [m/s] (default {d.velocity})")
    p.add_argument("--spin", type=float, default=d.spin,
                   help=f"initial rotation rate [rad/s] (default {d.spin:g})")
    p.add_argument("--gravity", type=float, default=d.gravity,
                   help=f"g [m/s^2] (default {d.gravity:g})")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.tracks import TrackSimulation, simulate_tracks, write_tracks

    sim = TrackSimulation(
        H=args.damping, length=args.length, thickness=args.thickness, density=args.density,
        modulus=args.modulus, time_scale=args.time_scale, kappa0=args.kappa0,
        amplitude=args.amplitude, phase=args.phase, mode3=args.mode3, fps=args.fps,
        duration=args.duration, noise=args.noise, seed=args.seed,
        velocity=tuple(args.velocity), spin=args.spin, gravity=args.gravity,
    )
    tracks = simulate_tracks(sim)
    try:
        write_tracks(args.output, tracks)
    except OSError as exc:
        raise UserError(f"-o {args.output}: cannot write: {exc.strerror or exc}") from None
    print(
        f"wrote {args.output}: {tracks.n_samples} frames, H={sim.H:g}, "
        f"{sim.omega / 6.283185307179586:.4g} Hz, decay {sim.decay_rate:.4g} 1/s, "
        f"t_s={sim.t_s:.4g} s",
        file=sys.stderr,
    )
    return 0
