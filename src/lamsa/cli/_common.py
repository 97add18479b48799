"""Helpers shared by the CLI sub-commands: errors, argument types, output paths, progress.

This module is the one place where command-line input is validated (issue 17):

* argument *types* (:func:`real`, :func:`count`, :func:`axis_type`, :func:`modes_type`,
  :func:`text`) are argparse ``type=`` callables, so every number, range and size is
  checked while the command line is parsed, before any heavy library is imported;
  their limits come from :mod:`lamsa.core.limits` (value ranges) and
  :mod:`lamsa.cli._limits` (sizes), both listed with their reasons in docs/limits.md;
* output and input paths are declared with :func:`add_output` / :func:`add_input` and
  checked by :func:`check_paths` (called by ``lamsa.cli.main`` right after parsing,
  before the command runs): a missing or unwritable directory, a directory where a file
  is expected, an existing file without ``--overwrite``, an unreadable or oversized input;
* :func:`write_file` writes every output atomically (``lamsa.output.atomic_write``).

Only the standard library is imported at module level: numpy and the rest are imported
inside the functions that need them (fast cold start, issue 20).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from . import _limits as L

__all__ = [
    "UserError", "print_json", "parse_axis", "parse_modes", "to_jsonable", "real", "count",
    "axis_type", "modes_type", "text", "add_output", "add_input", "check_paths", "write_file",
    "progress_enabled", "Progress", "check_memory", "warn",
]


class UserError(ValueError):
    """A mistake in the user's input: printed as one line, exit status 2."""


def warn(command: str, message: str) -> None:
    """One warning line on stderr, ``lamsa COMMAND: warning: ...``."""
    print(f"lamsa {command}: warning: {message}", file=sys.stderr)


# ------------------------------------------------------------------------------ JSON output

def to_jsonable(obj):
    """Convert numpy scalars/arrays and non-finite floats to JSON-friendly values (NaN -> null)."""
    if isinstance(obj, dict):
        return {k: to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if hasattr(obj, "tolist") and hasattr(obj, "ndim"):  # numpy arrays and scalars
        return to_jsonable(obj.tolist())
    if isinstance(obj, bool):
        return obj
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        value = float(obj)
        return value if math.isfinite(value) else None
    return obj


def print_json(obj, stream=None) -> None:
    """Print ``obj`` as one JSON document (NaN/inf become null)."""
    stream = stream or sys.stdout
    json.dump(to_jsonable(obj), stream, indent=2, allow_nan=False)
    stream.write("\n")


# ------------------------------------------------------------------------ argument types

def _fmt(x: float) -> str:
    return "inf" if x == math.inf else ("-inf" if x == -math.inf else f"{x:g}")


def _range_text(lo, hi, lo_open=False, hi_open=False, allow_zero=False) -> str:
    rng = f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"
    return ("0 or " + rng) if allow_zero else rng


def _float(s: str) -> float:
    s = str(s).strip()
    try:
        return float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {s!r}") from None


def _in_range(v: float, lo, hi, lo_open, hi_open, allow_zero) -> bool:
    if math.isnan(v):
        return False
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    return (ok_lo and ok_hi) or (allow_zero and v == 0.0)


def real(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False,
         hi_open: bool = False, allow_zero: bool = False, allow_inf: bool = False,
         reason: str = ""):
    """An argparse ``type`` for a real number in a range (refuses NaN; inf only if inside,
    or ``allow_inf``: +inf admitted besides the range).

    The error names the allowed range and, if given, why (docs/limits.md).
    """
    def parse(s: str) -> float:
        v = _float(s)
        if allow_inf and v == math.inf:
            return v
        if not _in_range(v, lo, hi, lo_open, hi_open, allow_zero):
            rng = _range_text(lo, hi, lo_open, hi_open, allow_zero)
            if allow_inf:
                rng += " or inf"
            why = f"; {reason}" if reason else ""
            if math.isnan(v):
                raise argparse.ArgumentTypeError(
                    f"{str(s).strip()} is not a finite number; allowed range {rng}{why} "
                    "(docs/limits.md)")
            raise argparse.ArgumentTypeError(
                f"{str(s).strip()} is outside the allowed range {rng}{why} (docs/limits.md)")
        return v

    parse.__name__ = "number"
    return parse


def count(lo: int, hi: int, *, even: bool = False, reason: str = ""):
    """An argparse ``type`` for an integer size in [lo, hi] (the limit from docs/limits.md)."""
    def parse(s: str) -> int:
        s = str(s).strip()
        try:
            n = int(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {s!r}") from None
        if not lo <= n <= hi:
            why = f" ({reason})" if reason else ""
            raise argparse.ArgumentTypeError(
                f"{n} is outside the allowed range [{lo}, {hi}]{why} (docs/limits.md)")
        if even and n % 2:
            raise argparse.ArgumentTypeError(f"must be even, got {n}")
        return n

    parse.__name__ = "integer"
    return parse


def text(max_len: int = 10_000):
    """An argparse ``type`` for free text of bounded length (no NUL)."""
    def parse(s: str) -> str:
        if len(s) > max_len or "\x00" in s:
            raise argparse.ArgumentTypeError(f"at most {max_len} characters, no NUL byte")
        return s

    parse.__name__ = "text"
    return parse


def parse_axis(name: str, text: str, *, positive: bool = False, lo: float = -math.inf,
               hi: float = math.inf, allow_zero: bool = False,
               max_points: int = L.AXIS_POINTS_MAX, reason: str = ""):
    """Parse an axis: ``A:B:N`` (linear), ``A:B:N:log`` (log-spaced, as numpy.logspace,
    endpoints included) or a comma-separated list ``v1,v2,...``; a numpy array.

    Raises :class:`UserError` naming ``name`` for an empty or inverted range, N outside
    [1, ``max_points``], non-positive values on a log axis, non-finite numbers or values
    outside [``lo``, ``hi``] (``allow_zero``: 0 also allowed).  The size is checked
    before anything is allocated.
    """
    spec = _axis_spec(f"--{name}: ", text, positive, lo, hi, allow_zero, max_points, reason)
    import numpy as np

    if spec[0] == "list":
        return np.array(spec[1], dtype=float)
    _, a, b, n, log = spec
    if log:
        values = np.logspace(math.log10(a), math.log10(b), n)
        values[0], values[-1] = a, b
        return values
    return np.linspace(a, b, n)


def axis_size(text: str) -> int:
    """Number of points of an axis that :func:`axis_type` accepted."""
    spec = _axis_spec("", text, False, -math.inf, math.inf, False, 2**62, "")
    return len(spec[1]) if spec[0] == "list" else spec[3]


def _axis_spec(prefix, text, positive, lo, hi, allow_zero, max_points, reason):
    """The checked axis: ("list", values) or ("range", a, b, n, log); pure Python, so it
    runs at parse time, before numpy is imported."""
    text = str(text).strip()
    if not text:
        raise UserError(f"{prefix}empty value")
    if len(text) > 100_000:
        raise UserError(f"{prefix}value too long ({len(text)} characters)")
    if ":" in text:
        parts = text.split(":")
        if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3].strip() != "log"):
            raise UserError(f"{prefix}expected A:B:N or A:B:N:log, got {text!r}")
        try:
            a, b = float(parts[0]), float(parts[1])
        except ValueError:
            raise UserError(f"{prefix}not a number in {text!r}") from None
        try:
            n = int(parts[2])
        except ValueError:
            raise UserError(f"{prefix}N must be an integer >= 1, got {parts[2]!r}") from None
        if n < 1:
            raise UserError(f"{prefix}N must be an integer >= 1, got {n}")
        if n > max_points:
            raise UserError(f"{prefix}N = {n} points exceeds the limit {max_points} "
                            "(docs/limits.md)")
        if not (math.isfinite(a) and math.isfinite(b)):
            raise UserError(f"{prefix}range ends must be finite, got {text!r}")
        if b < a or (b == a and n > 1):
            raise UserError(f"{prefix}empty or inverted range {a:g} to {b:g}")
        log = len(parts) == 4
        if log and (a <= 0 or b <= 0):
            raise UserError(f"{prefix}a log axis needs values > 0, got {text!r}")
        spec, checked = ("range", a, b, n, log), [a, b]
    else:
        items = [v for v in text.split(",") if v.strip() != ""]
        if not items:
            raise UserError(f"{prefix}empty list")
        if len(items) > max_points:
            raise UserError(f"{prefix}{len(items)} values exceed the limit {max_points} "
                            "(docs/limits.md)")
        try:
            values = [float(v) for v in items]
        except ValueError:
            raise UserError(f"{prefix}not a number in {text!r}") from None
        seen = set()
        for v in values:
            if v in seen:  # a grid axis with a repeated value (fuzz finding, issue 17)
                raise UserError(f"{prefix}{v:g} is given twice in {text!r}: the values of an "
                                "axis must be distinct")
            seen.add(v)
        spec, checked = ("list", values), values
    if not all(math.isfinite(v) for v in checked):
        raise UserError(f"{prefix}values must be finite, got {text!r}")
    bad = [v for v in checked if not _in_range(v, lo, hi, False, False, allow_zero)]
    if positive and lo <= 0 and not bad and any(v <= 0 for v in checked):
        # a positive axis without a lower bound of its own: the range is (0, hi]
        bad = [v for v in checked if v <= 0]
        raise UserError(f"{prefix}{bad[0]:g} is outside the allowed range "
                        f"{_range_text(0.0, hi, lo_open=True)} (docs/limits.md)")
    if bad:
        why = f"; {reason}" if reason else ""
        raise UserError(f"{prefix}{bad[0]:g} is outside the allowed range "
                        f"{_range_text(lo, hi, allow_zero=allow_zero)}{why} (docs/limits.md)")
    return spec


def axis_type(lo: float = -math.inf, hi: float = math.inf, *, allow_zero: bool = False,
              positive: bool = False, max_points: int = L.AXIS_POINTS_MAX, reason: str = ""):
    """An argparse ``type`` for an axis (see :func:`parse_axis`): checks the text (values,
    range, size) and returns it unchanged, for :func:`parse_axis` to expand later."""
    def parse(s: str):
        try:
            _axis_spec("", s, positive, lo, hi, allow_zero, max_points, reason)
            return s
        except UserError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = "axis"
    return parse


def parse_modes(text: str, *, max_modes: int = L.MODES_MAX):
    """``converged`` | ``paper`` | a positive integer N <= ``max_modes`` (an argparse ``type``)."""
    text = str(text).strip()
    if text in ("converged", "paper"):
        return text
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be 'converged', 'paper' or a positive integer, got {text!r}"
        ) from None
    if n < 1:
        raise argparse.ArgumentTypeError(
            f"must be 'converged', 'paper' or a positive integer, got {text!r}"
        )
    if n > max_modes:
        raise argparse.ArgumentTypeError(
            f"{n} modes exceed the limit {max_modes} (docs/limits.md)")
    return n


def modes_type(max_modes: int = L.MODES_MAX):
    def parse(s: str):
        return parse_modes(s, max_modes=max_modes)

    parse.__name__ = "modes"
    return parse


# ----------------------------------------------------------------------------- paths

def add_overwrite(p) -> None:
    """Add ``--overwrite`` to parser ``p`` unless it has it already."""
    if "--overwrite" not in p._option_string_actions:
        p.add_argument("--overwrite", action="store_true",
                       help="replace existing output files (refused otherwise)")


def add_output(p, *flags, dest: str, suffixes=None, kind: str = "file", **kwargs) -> None:
    """Declare an output path option; :func:`check_paths` checks it before the command runs.

    ``kind`` is ``file`` (a file; ``suffixes`` the allowed endings), ``dir`` (a folder,
    created if missing) or ``store`` (``.nc`` file or ``.zarr`` folder).
    """
    p.add_argument(*flags, dest=dest, type=text(4096), **kwargs)
    outs = list(p.get_default("_outputs") or [])
    outs.append((dest, flags[-1], kind, tuple(suffixes) if suffixes else None))
    p.set_defaults(_outputs=outs)
    add_overwrite(p)


def add_input(p, *flags, dest: str | None = None, max_bytes: int = L.INPUT_BYTES_MAX,
              **kwargs) -> None:
    """Declare an input file (positional if ``flags`` is one bare name)."""
    if dest is None:
        p.add_argument(*flags, type=text(4096), **kwargs)
        dest = flags[0]
    else:
        p.add_argument(*flags, dest=dest, type=text(4096), **kwargs)
    ins = list(p.get_default("_inputs") or [])
    ins.append((dest, kwargs.get("metavar") or flags[-1], max_bytes))
    p.set_defaults(_inputs=ins)


def _check_parent(label: str, p: Path) -> None:
    parent = p.absolute().parent
    if not parent.exists():
        raise UserError(f"{label}: cannot write {p}: the directory {parent} does not exist")
    if not parent.is_dir():
        raise UserError(f"{label}: cannot write {p}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"{label}: cannot write {p}: the directory {parent} is not writable")


def _probe(label: str, p: Path, folder: Path) -> None:
    """Create and remove a temporary file in ``folder``, as the atomic write will: the
    permission bits (``os.access``) do not tell everything (root in ``/proc``, a read-only
    mount, a full disk: `phase -o /proc/x.nc` failed after the computation, issue 17)."""
    import tempfile

    try:
        fd, tmp = tempfile.mkstemp(prefix=".lamsa-probe-", dir=folder)
    except OSError as exc:
        raise UserError(f"{label}: cannot write {p}: cannot create a file in {folder} "
                        f"({exc.strerror or exc})") from None
    os.close(fd)
    try:
        os.unlink(tmp)
    except OSError:
        pass


def check_output_file(label: str, path: str, *, overwrite: bool, suffixes=None) -> Path:
    """Refuse a file output that cannot or must not be written (before any computation)."""
    p = Path(path)
    if suffixes and p.suffix.lower() not in suffixes:
        raise UserError(f"{label} {path}: expected a file ending in {', '.join(suffixes)}")
    from lamsa.output import check_output_path

    try:
        out = check_output_path(p, overwrite=overwrite)
    except ValueError as exc:
        raise UserError(f"{label}: cannot write {exc}") from None
    _probe(label, p, Path(out).absolute().parent)
    return out


def check_output_folder(label: str, path: str, *, overwrite: bool) -> Path:
    """A folder output (``reproduce -o DIR``): created if missing; an existing non-empty
    folder is refused without ``--overwrite``."""
    p = Path(path)
    if str(path).strip() == "":
        raise UserError(f"{label}: empty path")
    if p.exists() and not p.is_dir():
        raise UserError(f"{label} {p}: exists and is not a folder")
    if p.is_dir():
        if not os.access(p, os.W_OK | os.X_OK):
            raise UserError(f"{label} {p}: the folder is not writable")
        if not overwrite and any(not c.name.startswith(".") for c in p.iterdir()):
            raise UserError(f"{label} {p}: the folder is not empty; pass --overwrite to "
                            "replace the files lamsa writes there")
        _probe(label, p, p)
        return p
    _check_parent(label, p)
    return p


def check_paths(args) -> None:
    """Check every declared input and output of parsed ``args`` (raises :class:`UserError`)."""
    overwrite = bool(getattr(args, "overwrite", False))
    for dest, label, max_bytes in getattr(args, "_inputs", None) or ():
        value = getattr(args, dest, None)
        if value is None:
            continue
        p = Path(value)
        if not p.exists():
            raise UserError(f"{label}: cannot read {value}: no such file")
        if p.is_dir():
            raise UserError(f"{label}: cannot read {value}: is a directory, expected a file")
        if not p.is_file():
            raise UserError(f"{label}: cannot read {value}: not a regular file")
        if not os.access(p, os.R_OK):
            raise UserError(f"{label}: cannot read {value}: permission denied")
        size = p.stat().st_size
        if size > max_bytes:
            raise UserError(f"{label} {value}: {size} bytes exceed the input limit "
                            f"{max_bytes} (docs/limits.md)")
    for dest, label, kind, suffixes in getattr(args, "_outputs", None) or ():
        value = getattr(args, dest, None)
        if value is None:
            continue
        if kind == "dir":
            check_output_folder(label, value, overwrite=overwrite)
        elif kind == "store":
            name = str(value).rstrip("/")
            if name.endswith(".zarr"):
                p = Path(name)
                if p.exists() and not p.is_dir():
                    raise UserError(f"{label} {value}: exists and is not a folder")
                _check_parent(label, p)
            else:
                check_output_file(label, value, overwrite=overwrite or
                                  bool(getattr(args, "resume", False)), suffixes=suffixes)
        else:
            check_output_file(label, value, overwrite=overwrite, suffixes=suffixes)


def write_file(path, write, *, overwrite: bool) -> Path:
    """Write one output file atomically: ``write(tmp_path)`` fills a temporary file in the
    same folder, which then replaces ``path`` (``lamsa.output.atomic_write``)."""
    from lamsa.output import atomic_write

    return atomic_write(path, write, overwrite=overwrite)


def save_figure(fig, path, *, overwrite: bool, dpi: int = 150) -> Path:
    """``fig.savefig`` through :func:`write_file`, closing the figure afterwards."""
    try:
        return write_file(path, lambda tmp: fig.savefig(tmp, dpi=dpi), overwrite=overwrite)
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


# ---------------------------------------------------------------------------- memory

def parse_bytes(s: str) -> int:
    """``8G``, ``512M``, ``2.5GiB``, ``1e9``: a byte count (an argparse ``type``)."""
    t = str(s).strip().upper().removesuffix("IB").removesuffix("B")
    mult = {"K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
    factor = 1
    if t and t[-1] in mult:
        factor, t = mult[t[-1]], t[:-1]
    try:
        v = float(t) * factor
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a size such as 8G or 512M, got {s!r}") \
            from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected a size > 0, got {s!r}")
    return int(min(v, 2**62))


def available_memory() -> int | None:
    """Memory the machine can give now [bytes] (MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import psutil

        return int(psutil.virtual_memory().available)
    except Exception:  # noqa: BLE001 - psutil missing or unsupported platform
        return None


def add_max_memory(p) -> None:
    p.add_argument("--max-memory", type=parse_bytes, default=None, metavar="SIZE",
                   help="memory the computation may use (e.g. 8G; default: 80%% of the "
                        "memory available now)")


def _human(n: float) -> str:
    for unit, f in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= f:
            return f"{n / f:.1f} {unit}"
    return f"{int(n)} B"


def check_memory(what: str, estimate: float, max_memory: int | None) -> None:
    """Refuse a computation whose memory ``estimate`` [bytes] exceeds the limit: ``--max-memory``
    if given, else 80 % of the memory available now (docs/limits.md)."""
    if max_memory is None:
        avail = available_memory()
        if avail is None:
            return
        limit, source = 0.8 * avail, f"80% of the {_human(avail)} available"
    else:
        limit, source = float(max_memory), "--max-memory"
    if estimate > limit:
        raise UserError(f"{what} needs about {_human(estimate)} of memory, over the limit "
                        f"{_human(limit)} ({source}); use a smaller grid or raise --max-memory")


# -------------------------------------------------------------------------- progress

def progress_enabled(args=None) -> bool:
    """Progress displays are on only on a terminal and without ``--quiet``."""
    if args is not None and getattr(args, "quiet", False):
        return False
    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class Progress:
    """A rich progress bar on stderr over ``total`` steps, or nothing when disabled."""

    def __init__(self, total: int, label: str, enabled: bool):
        self._p = None
        if enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeElapsedColumn,
            )
            from rich.progress import Progress as _P

            self._p = _P(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                         TimeElapsedColumn(), console=Console(stderr=True), transient=True,
                         redirect_stdout=False, redirect_stderr=False)
            self._p.start()
            self._task = self._p.add_task(label, total=total)

    def advance(self, description: str | None = None) -> None:
        if self._p is not None:
            self._p.update(self._task, advance=1, description=description or None)

    def log(self, message: str) -> None:
        """A line on stderr above the bar (or plainly when the bar is off)."""
        if self._p is not None:
            self._p.console.print(message, markup=False, highlight=False)
        else:
            print(message, file=sys.stderr)

    def describe(self, description: str) -> None:
        if self._p is not None:
            self._p.update(self._task, description=description)

    def close(self) -> None:
        if self._p is not None:
            self._p.stop()
            self._p = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class Spinner:
    """A rich spinner with the elapsed time on stderr while a command computes."""

    def __init__(self, label: str, enabled: bool):
        self._live = None
        if enabled:
            from rich.console import Console
            from rich.progress import Progress as _P
            from rich.progress import SpinnerColumn, TextColumn, TimeElapsedColumn

            self._live = _P(SpinnerColumn(), TextColumn(label), TimeElapsedColumn(),
                            console=Console(stderr=True), transient=True,
                            redirect_stdout=False, redirect_stderr=False)
            self._live.add_task(label, total=None)

    def __enter__(self):
        if self._live is not None:
            self._live.start()
        return self

    def __exit__(self, *exc):
        if self._live is not None:
            self._live.stop()
        return False
