"""``lamsa reproduce -o DIR``: write every registered figure of the paper."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

from ._common import Progress, UserError, add_output, progress_enabled, text

#: the limit of --workers (lamsa.figures.runner.MAX_WORKERS; repeated here so that the
#: command's module stays light to import; tests/test_reproduce_runner.py checks they agree)
MAX_WORKERS = 32
#: --workers default of a full run: the CPU count, at most this
DEFAULT_MAX_WORKERS = 4


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="write every registered figure into a folder")
    add_output(p, "-o", "--output", dest="output", kind="dir", default=None,
               help="output folder (created if missing; needed unless --list)")
    p.add_argument("--quick", action="store_true", help="coarse grids (seconds, for the demo)")
    p.add_argument("--only", default=None, type=text(10_000),
                   help="comma-separated figure names to make")
    p.add_argument("--list", action="store_true", help="list the registered figures and exit")
    p.add_argument("--workers", default=None, type=int,
                   help=f"worker processes (1 to {MAX_WORKERS}; 1: everything in this process; "
                        "default: the CPU count, at most 4, for a full run of several "
                        "figures or of one with several jobs, 1 for --quick)")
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
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise UserError(f"--workers must be in [1, {MAX_WORKERS}], got {args.workers}")
    if args.list:
        args._outputs = []  # nothing is written
    elif args.output is None:
        raise UserError("-o/--output DIR is required (except with --list)")


def _workers(args, figs: list) -> int:
    if args.workers is not None:
        return args.workers
    # --quick: seconds of work, starting processes costs more; one figure without jobs:
    # nothing to share out
    n_tasks = sum(len(f.jobs(False)) if f.jobs is not None else 1 for f in figs)
    if args.quick or n_tasks < 2:
        return 1
    return max(1, min(os.cpu_count() or 1, DEFAULT_MAX_WORKERS))


def run(args) -> int:
    from lamsa.figures import registry
    from lamsa.figures.runner import make_figures

    figs = registry()
    if args.list:
        for fig in figs.values():
            print(f"{fig.name:32s} {fig.paper_ref}")
        return 0
    names = _only(args) or list(figs)
    unknown = [n for n in names if n not in figs]
    if unknown:
        raise UserError(f"unknown figure(s): {', '.join(unknown)}; see --list")
    workers = _workers(args, [figs[n] for n in names])
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    # each figure is made in a private folder inside DIR, then its files are moved into
    # DIR one by one (os.replace: atomic), so DIR never holds a half-written figure
    work = Path(tempfile.mkdtemp(prefix=".lamsa-reproduce-", dir=out))
    written = []
    timings = {}
    start_wall, start_cpu = time.perf_counter(), _cpu_with_children()
    bar = Progress(len(names), "figures", progress_enabled(args))

    def done(rec):
        for path in rec.paths:
            dest = out / Path(path).relative_to(rec.outdir)
            dest.parent.mkdir(parents=True, exist_ok=True)
            if dest.exists() and not args.overwrite:
                raise UserError(f"{dest}: exists; pass --overwrite to replace it")
            os.replace(path, dest)
            written.append(dest)
        fig = figs[rec.name]
        timings[rec.name] = {"wall_s": round(rec.wall_s, 3), "cpu_s": round(rec.cpu_s, 3),
                             "paper_ref": fig.paper_ref}
        if workers > 1:
            timings[rec.name].update(jobs_cpu_s=round(rec.jobs_cpu_s, 3),
                                     finished_at_s=round(time.perf_counter() - start_wall, 3))
        bar.advance()
        if not getattr(args, "quiet", False):
            bar.log(f"  {rec.name:32s} {rec.wall_s:6.1f} s  {fig.paper_ref}")

    try:
        # results that several figures share are computed once in this run (the run
        # cache of lamsa.figures.shared; with workers, the figures' declared jobs)
        make_figures([figs[n] for n in names], work, bool(args.quick), workers=workers,
                     on_done=done, on_status=bar.describe)
        written.append(_write_timings(out, {n: timings[n] for n in names}, bool(args.quick),
                                      time.perf_counter() - start_wall,
                                      _cpu_with_children() - start_cpu, workers))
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


def _cpu_with_children() -> float:
    """CPU seconds (user + sys) of this process and of its finished worker processes."""
    import resource

    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + ch.ru_utime + ch.ru_stime


def _write_timings(out: Path, timings: dict, quick: bool, wall: float, cpu: float,
                   workers: int = 1) -> Path:
    """DIR/timings.json: each figure's wall and CPU seconds (CPU of the process that made
    it: the threads of the phase sweeps add up; with workers, plus its share of its jobs),
    the totals (this process and its workers) and the machine's load."""
    import json
    import platform

    from lamsa.output import atomic_write

    rec = {
        "figures": timings,
        "total_wall_s": round(wall, 3),
        "total_cpu_s": round(cpu, 3),
        "quick": quick,
        "workers": workers,
        "cpu_count": os.cpu_count(),
        "load_average_1min_at_end": round(os.getloadavg()[0], 2),
        "machine": platform.machine(),
        "python": platform.python_version(),
    }
    path = out / "timings.json"
    atomic_write(path, lambda tmp: tmp.write_text(json.dumps(rec, indent=2) + "\n"),
                 overwrite=True)
    return path
