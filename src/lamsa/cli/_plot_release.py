"""``lamsa plot-release``: R(T) up to lift-off and snapshots of Z(X, T)."""

from __future__ import annotations

from pathlib import Path

from ._common import UserError


def register(sub) -> None:
    p = sub.add_parser("plot-release", help="draw R(T) up to lift-off and shape snapshots")
    p.add_argument("--beta", type=float, required=True)
    p.add_argument("--tau", type=float, required=True)
    p.add_argument("--damping", type=float, required=True)
    p.add_argument("--curvature-sign", type=int, default=-1, choices=(-1, 1))
    p.add_argument("-o", "--output", required=True, help="output image (.png, .pdf, .svg)")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.figures.release import release_figure

    out = Path(args.output)
    if out.suffix.lower() not in (".png", ".pdf", ".svg", ".jpg"):
        raise UserError(f"-o {out}: use a .png, .pdf, .svg or .jpg file")
    fig, res = release_figure(args.beta, args.tau, args.damping, args.curvature_sign)
    fig.savefig(out, dpi=150)
    print(out)
    return 0
