"""``lamsa animate``: render the release, lift-off and flight of the non-linear rod."""

from __future__ import annotations

from pathlib import Path

from ._common import UserError
from ._nonlinear import _add_model_args, solve


def register(sub) -> None:
    p = sub.add_parser("animate", help="animate a non-linear jump (GIF or MP4)")
    _add_model_args(p)
    p.add_argument("-o", "--output", required=True, help="output file, .gif or .mp4")
    p.add_argument("--frames", type=int, default=120, help="number of frames (default 120)")
    p.add_argument("--fps", type=int, default=24, help="frames per second (default 24)")
    p.set_defaults(func=run)


def run(args) -> int:
    out = Path(args.output)
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise UserError(f"-o {out}: the file must end in .gif or .mp4")
    if args.frames < 2:
        raise UserError(f"--frames must be >= 2, got {args.frames}")
    first = solve(args, flight=True)
    n_steps = max(1, len(first.times) - 1)
    every = max(1, n_steps // args.frames)
    r = solve(args, flight=True, frame_every=every)
    from lamsa.plotting.nonlinear import animate_jump

    try:
        animate_jump(r, out, fps=args.fps)
    except (RuntimeError, ValueError) as exc:  # e.g. no ffmpeg for .mp4
        raise UserError(f"cannot write {out}: {exc}") from None
    print(out)
    return 0
