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
    from lamsa.figures import registry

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
    bar = Progress(len(names), "figures", progress_enabled(args))
    try:
        for k, name in enumerate(names):
            fig = figs[name]
            bar.describe(f"figure {k + 1}/{len(names)}: {name}")
            t0 = time.perf_counter()
            for path in fig.make(work, bool(args.quick)):
                dest = out / Path(path).relative_to(work)
                dest.parent.mkdir(parents=True, exist_ok=True)
                if dest.exists() and not args.overwrite:
                    raise UserError(f"{dest}: exists; pass --overwrite to replace it")
                os.replace(path, dest)
                written.append(dest)
            bar.advance()
            if not getattr(args, "quiet", False):
                bar.log(f"  {name:32s} {time.perf_counter() - t0:6.1f} s  {fig.paper_ref}")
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
