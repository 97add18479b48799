"""``lamsa reproduce -o DIR``: write every registered figure of the paper."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

from ._common import Progress, UserError, add_output, progress_enabled, text


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="write every registered figure into a folder")
    add_output(p, "-o", "--output", dest="output", kind="dir", default=None,
               help="output folder (created if missing; needed unless --list)")
    p.add_argument("--quick", action="store_true", help="coarse grids (seconds, for the demo)")
    p.add_argument("--only", default=None, type=text(10_000),
                   help="comma-separated figure names to make")
    p.add_argument("--list", action="store_true", help="list the registered figures and exit")
    # the progress display (which figure, how many left, elapsed) is on stderr, off with
    # --quiet or when stderr is not a terminal; each figure's time goes to DIR/timings.json
    p.set_defaults(func=run, _validate=validate, _own_progress=True)


def _only(args) -> list[str] | None:
    if args.only is None:
        return None
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    if not names:
        raise UserError(f"--only {args.only!r}: no figure name given; see --list")
    return names


def validate(args) -> None:
    _only(args)
    if args.list:
        args._outputs = []  # nothing is written
    elif args.output is None:
        raise UserError("-o/--output DIR is required (except with --list)")


def run(args) -> int:
    from lamsa.figures import registry, run_cache

    figs = registry()
    if args.list:
        for fig in figs.values():
            print(f"{fig.name:32s} {fig.paper_ref}")
        return 0
    names = _only(args) or list(figs)
    unknown = [n for n in names if n not in figs]
    if unknown:
        raise UserError(f"unknown figure(s): {', '.join(unknown)}; see --list")
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    # each figure is made in a private folder inside DIR, then its files are moved into
    # DIR one by one (os.replace: atomic), so DIR never holds a half-written figure
    work = Path(tempfile.mkdtemp(prefix=".lamsa-reproduce-", dir=out))
    written = []
    timings = {}
    start_wall, start_cpu = time.perf_counter(), time.process_time()
    bar = Progress(len(names), "figures", progress_enabled(args))
    try:
        # results that several figures share are computed once in this run
        # (lamsa.figures.shared); the cache ends with the run
        with run_cache():
            for k, name in enumerate(names):
                fig = figs[name]
                bar.describe(f"figure {k + 1}/{len(names)}: {name} "
                             f"({len(names) - k - 1} left after it)")
                t0, c0 = time.perf_counter(), time.process_time()
                for path in fig.make(work, bool(args.quick)):
                    dest = out / Path(path).relative_to(work)
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    if dest.exists() and not args.overwrite:
                        raise UserError(f"{dest}: exists; pass --overwrite to replace it")
                    os.replace(path, dest)
                    written.append(dest)
                wall, cpu = time.perf_counter() - t0, time.process_time() - c0
                timings[name] = {"wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
                                 "paper_ref": fig.paper_ref}
                bar.advance()
                if not getattr(args, "quiet", False):
                    bar.log(f"  {name:32s} {wall:6.1f} s  {fig.paper_ref}")
        written.append(_write_timings(out, timings, bool(args.quick),
                                      time.perf_counter() - start_wall,
                                      time.process_time() - start_cpu))
    finally:
        bar.close()
        shutil.rmtree(work, ignore_errors=True)
    if written:  # the contact sheet: every figure in DIR with its caption (issue 16)
        from lamsa.figures.contact_sheet import write_contact_sheet

        try:
            written.append(write_contact_sheet(out, figs, quick=bool(args.quick),
                                               overwrite=args.overwrite))
        except FileExistsError as exc:
            raise UserError(str(exc)) from None
    for path in written:
        print(path)
    return 0


def _write_timings(out: Path, timings: dict, quick: bool, wall: float, cpu: float) -> Path:
    """DIR/timings.json: each figure's wall and CPU seconds (CPU of this process: the
    threads of the phase sweeps add up), the totals and the machine's load."""
    import json
    import platform

    from lamsa.output import atomic_write

    rec = {
        "figures": timings,
        "total_wall_s": round(wall, 3),
        "total_cpu_s": round(cpu, 3),
        "quick": quick,
        "cpu_count": os.cpu_count(),
        "load_average_1min_at_end": round(os.getloadavg()[0], 2),
        "machine": platform.machine(),
        "python": platform.python_version(),
    }
    path = out / "timings.json"
    atomic_write(path, lambda tmp: tmp.write_text(json.dumps(rec, indent=2) + "\n"),
                 overwrite=True)
    return path
