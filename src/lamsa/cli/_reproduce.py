"""``lamsa reproduce -o DIR``: write every registered figure of the paper."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ._common import UserError


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="write every registered figure into a folder")
    p.add_argument("-o", "--output", required=True, help="output folder (created if missing)")
    p.add_argument("--quick", action="store_true", help="coarse grids (seconds, for the demo)")
    p.add_argument("--only", default=None, help="comma-separated figure names to make")
    p.add_argument("--list", action="store_true", help="list the registered figures and exit")
    p.set_defaults(func=run)


def run(args) -> int:
    from lamsa.figures import registry

    figs = registry()
    if args.list:
        for fig in figs.values():
            print(f"{fig.name:32s} {fig.paper_ref}")
        return 0
    names = list(figs)
    if args.only:
        names = [n.strip() for n in args.only.split(",") if n.strip()]
        unknown = [n for n in names if n not in figs]
        if unknown:
            raise UserError(f"unknown figure(s): {', '.join(unknown)}; see --list")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UserError(f"-o {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names:
        fig = figs[name]
        t0 = time.perf_counter()
        paths = fig.make(out, bool(args.quick))
        written += paths
        print(f"  {name:32s} {time.perf_counter() - t0:6.1f} s  {fig.paper_ref}", file=sys.stderr)
    for path in written:
        print(path)
    return 0
