"""Command-line interface: thin wrappers over the library (``lamsa --help``).

Each sub-command lives in its own module ``lamsa.cli._<name>`` exposing
``register(subparsers)``; the module adds a parser and sets ``func`` to a
callable ``func(args) -> int``.

:func:`main` is the one place that answers every outcome (issue 17):

* arguments are validated while parsing (argument types of :mod:`lamsa.cli._common`),
  then every declared input and output path is checked, all before the command runs
  (and before it imports numpy, scipy or xarray: fast cold start, issue 20);
* a user error (``UserError`` / ``ValueError``, argparse usage errors) prints one line
  ``lamsa COMMAND: error: ...`` and exits with status 2;
* any other exception is a bug: one line saying so and where the full traceback was
  saved, exit status 1 (``--debug`` prints the traceback instead);
* a closed stdout (``lamsa ... | head``) ends quietly; Ctrl-C exits with status 130;
* a long command shows a spinner with the elapsed time on stderr (off with ``--quiet``
  or when stderr is not a terminal); commands with steps show their own progress bar.

Only the command named on the command line is imported (``lamsa --help`` imports all).
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import re
import sys

from lamsa._optional import OptionalDependencyError

from ._common import UserError

__all__ = ["main", "UserError", "build_parser"]

# Order = order in ``lamsa --help``.  A module listed here that does not exist yet
# is skipped, so issues can land their commands independently.
COMMAND_MODULES = (
    "jump",
    "plot_release",
    "phase",
    "boundary",
    "efficiency",
    "elastica",
    "case",
    "massspring",
    "fit_damping",
    "simulate_tracks",
    "nonlinear",
    "animate",
    "reproduce",
    "predict",
    "materials",
    "verify",
    "latch",
    "explore",
    "design",
)

#: environment variable naming the folder where tracebacks of internal errors are saved
CRASH_DIR_ENV = "LAMSA_CRASH_DIR"


#: a word that is a value, not an option, although it starts with a minus: a number
#: (``-1``, ``-1e3``, ``-.5``, ``-inf``, ``-nan``), a range or list starting with one
#: (``-1:3:10``, ``-1,2``).  argparse's own pattern knows only ``-1`` and ``-1.5``: it took
#: ``--beta -1e3`` or ``--velocity 1 -2e3`` for a missing value (issue 17).  No option of
#: lamsa looks like this, so every such word is a value (given to the option before it, and
#: refused there with its range if it is outside).
_NEGATIVE_VALUE = re.compile(r"^-(\.?\d|inf(inity)?([:,]|$)|nan([:,]|$))", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        # argparse's hook for words that look like negative numbers (the one place for
        # every option, whatever its nargs)
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str):  # argparse's own usage errors: exit 2, one line
        message = " ".join(message.splitlines())  # an argument holding a newline stays one line
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _add_common_options(p: argparse.ArgumentParser) -> None:
    """``--quiet`` and ``--debug`` on every sub-command (unless it defines them)."""
    if "--quiet" not in p._option_string_actions:
        p.add_argument("--quiet", action="store_true",
                       help="no progress display on stderr")
    if "--debug" not in p._option_string_actions:
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="print the full traceback of an internal error")


def _wanted_command(argv) -> str | None:
    """The sub-command named in ``argv`` (first word not starting with '-'), if any."""
    for tok in argv or ():
        if tok == "--":
            return None
        if not tok.startswith("-"):
            return tok
    return None


def build_parser(argv=None) -> argparse.ArgumentParser:
    """The ``lamsa`` parser; with ``argv``, only the sub-command named there is imported
    and registered (all of them if it is not found, for ``--help`` and error messages)."""
    parser = _Parser(
        prog="lamsa",
        description="Latch-mediated, spring-actuated jumping of elastic bodies.",
    )
    parser.add_argument("--version", action=_VersionAction)
    parser.add_argument("--debug", action="store_true",
                        help="print the full traceback of an internal error")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    wanted = _wanted_command(argv) if argv is not None else None
    done = set()

    def register(name):
        modname = f"lamsa.cli._{name}"
        if name in done or importlib.util.find_spec(modname) is None:
            return
        done.add(name)
        importlib.import_module(modname).register(sub)

    if wanted is not None and wanted.replace("-", "_") in COMMAND_MODULES:
        register(wanted.replace("-", "_"))
    if wanted is None or wanted not in sub.choices:
        for name in COMMAND_MODULES:
            register(name)
    for p in sub.choices.values():
        _add_common_options(p)
    return parser


def _version() -> str:
    from lamsa import __version__

    return __version__


class _VersionAction(argparse.Action):
    """``--version``: looks the version up only when asked (importlib.metadata is slow)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, **kwargs):
        super().__init__(option_strings, dest=dest, nargs=0, help="print the version and exit",
                         default=argparse.SUPPRESS)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"lamsa {_version()}")
        parser.exit(0)


def _subparser(parser, argv):
    """The sub-parser selected by ``argv`` (None if none)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            name = _wanted_command(argv)
            return action.choices.get(name) if name else None
    return None


def _empty_values(sp, args) -> str | None:
    """The flag of a single-value option that argparse left holding a list, if any."""
    for action in getattr(sp, "_actions", ()):
        if action.option_strings and action.nargs is None and \
                not isinstance(action, (argparse._AppendAction, argparse._ExtendAction)) and \
                getattr(action, "default", None) != [] and \
                isinstance(getattr(args, action.dest, None), list) and \
                not getattr(args, action.dest):
            return "/".join(action.option_strings)
    return None


def _save_traceback(command: str) -> str | None:
    """Write the current exception's traceback to a file; returns its path (None on failure)."""
    import datetime
    import tempfile
    import traceback

    folder = os.environ.get(CRASH_DIR_ENV) or os.path.join(tempfile.gettempdir(), "lamsa-crash")
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, f"lamsa-{command}-{stamp}-{os.getpid()}.txt")
        with open(path, "w") as f:
            f.write(f"lamsa {_version()} {command}\nargv: {sys.argv!r}\n\n")
            traceback.print_exc(file=f)
        return path
    except OSError:
        return None


def _quiet_broken_pipe() -> None:
    """stdout was closed by the reader (``| head``): drop what is left, no traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``lamsa`` console script; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (status 2) and --help/--version (status 0)
        return int(exc.code) if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    if getattr(args, "func", None) is None:
        parser.print_help(sys.stderr)
        return 2
    command = args.command
    debug = bool(getattr(args, "debug", False))
    bad = _empty_values(_subparser(parser, argv), args)
    if bad:  # argparse turns `--opt=--` into an empty list instead of refusing it
        print(f"lamsa {command}: error: argument {bad}: expected one value "
              f"(see lamsa {command} --help)", file=sys.stderr)
        return 2
    try:
        from ._common import check_paths

        if getattr(args, "_validate", None) is not None:
            args._validate(args)  # checks that involve several arguments
        check_paths(args)
        if getattr(args, "_own_progress", False):
            status = int(args.func(args) or 0)
        else:
            from ._common import Spinner, progress_enabled

            with Spinner(f"lamsa {command}", progress_enabled(args)):
                status = int(args.func(args) or 0)
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        _quiet_broken_pipe()
        return 0
    except (UserError, ValueError, OptionalDependencyError) as exc:
        print(f"lamsa {command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"lamsa {command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place that answers a bug
        if debug:
            import traceback

            traceback.print_exc()
        where = None if debug else _save_traceback(command)
        saved = f"; the full traceback is in {where}" if where else ""
        print(f"lamsa {command}: internal error (a bug in lamsa, please report it): "
              f"{type(exc).__name__}: {_one_line(exc)[:300]}{saved}", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
