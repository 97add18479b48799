"""``lamsa animate``: render the release, lift-off and flight of the non-linear rod."""

from __future__ import annotations

import shutil
from pathlib import Path

from . import _limits as L
from ._common import Progress, UserError, add_output, count, progress_enabled, real, write_file
from ._nonlinear import _add_model_args, check_run_cost, solve


def register(sub) -> None:
    p = sub.add_parser("animate", help="animate a non-linear jump (GIF or MP4)")
    _add_model_args(p)
    add_output(p, "-o", "--output", dest="output", suffixes=(".gif", ".mp4"), required=True,
               help="output file, .gif or .mp4 (MP4 needs ffmpeg)")
    p.add_argument("--frames", type=count(2, L.FRAMES_MAX), default=120,
                   help=f"number of frames in [2, {L.FRAMES_MAX}] (default 120)")
    p.add_argument("--fps", type=count(1, L.FPS_MAX), default=24,
                   help=f"frames per second in [1, {L.FPS_MAX}] (default 24)")
    p.add_argument("--max-cost", type=real(1.0, L.ROD_RUN_COST_CEILING_S),
                   default=L.ROD_RUN_COST_MAX_S, metavar="SECONDS",
                   help="modelled CPU seconds of the two rod runs (one to count the steps, "
                        "one recording the frames), a worst case with no lift-off (default "
                        f"{L.ROD_RUN_COST_MAX_S:g}): a larger run is refused before any work "
                        "(docs/limits.md)")
    p.set_defaults(func=run, _validate=validate)


def validate(args) -> None:
    # run() solves the rod twice, with the flight and without the error estimate
    check_run_cost(args.segments, args.tau, args.max_cost, flight=True, error_estimate=False,
                   runs=2)
    if Path(args.output).suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
        gif = Path(args.output).with_suffix(".gif")
        raise UserError(f"-o {args.output}: MP4 needs ffmpeg, which is not installed (not on "
                        f"PATH); install ffmpeg or write a GIF instead: -o {gif}")


def run(args) -> int:
    out = Path(args.output)
    first = solve(args, flight=True)
    n_steps = max(1, len(first.times) - 1)
    every = max(1, n_steps // args.frames)
    r = solve(args, flight=True, frame_every=every)
    from lamsa.plotting.nonlinear import animate_jump

    bar = Progress(len(r.frames), f"rendering {out.name}", progress_enabled(args))

    def step(i, n):
        bar.advance()

    try:
        write_file(out, lambda tmp: animate_jump(r, tmp, fps=args.fps, progress=step),
                   overwrite=args.overwrite)
    except (RuntimeError, FileNotFoundError) as exc:  # e.g. the ffmpeg writer failed
        raise UserError(f"cannot write {out}: {exc}") from None
    finally:
        bar.close()
    print(out)
    return 0
