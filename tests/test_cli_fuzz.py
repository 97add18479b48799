"""Property-based fuzz of every CLI sub-command (issue 17, "Make it impossible, not patched").

The sub-commands are discovered from the parser (``lamsa.cli.build_parser``), so commands
added later are covered without editing this file.  Each example is a random argument
vector: numbers from the whole float range (0, +-inf, NaN, huge, tiny, and ordinary values),
huge and negative counts, junk strings, bad ranges, bad and good paths.  Every run must end
with exit status 0 or 2, print no traceback, and stay within its time and memory limits.

Runs are forked from a forkserver that has imported the library once (fast, and a hang or
a runaway allocation kills only the child); a small sample also runs as a real process
(``python -m lamsa.cli``) for the console script's exit status.

Example counts: ``FUZZ_EXAMPLES`` per sub-command in the default run, ``FUZZ_EXAMPLES_SLOW``
in the test marked slow; ``LAMSA_FUZZ_EXAMPLES=2000`` runs the issue's full check.  CI
derandomises hypothesis (``HYPOTHESIS_PROFILE=ci``, tests/conftest.py).
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lamsa.cli
from lamsa.cli import build_parser

sys.path.insert(0, str(Path(__file__).parent))
import _fuzz_child  # noqa: E402 - the forked child's entry point, beside this file

SRC = str(Path(lamsa.cli.__file__).resolve().parents[2])

#: examples per sub-command: default run (bounded, ~1-3 s per sub-command), slow run
FUZZ_EXAMPLES = int(os.environ.get("LAMSA_FUZZ_EXAMPLES", "4"))
FUZZ_EXAMPLES_SLOW = int(os.environ.get("LAMSA_FUZZ_EXAMPLES", "8"))
#: wall-clock limit of one run [s]: a refusal takes < 1 s; an accepted run inside the
#: documented ranges must finish (generous for a 2-core machine shared with other work)
TIME_LIMIT_S = float(os.environ.get("LAMSA_FUZZ_TIME_LIMIT", "120"))
#: memory limit of one run (RLIMIT_DATA, private memory) [bytes]: every size a user can ask
#: for is capped far below this
MEMORY_LIMIT = 6 * 2**30

#: sub-commands that cannot run unattended, with the reason
SKIP = {
    "explore": "starts a web server and waits for a browser; its parsing is covered by "
               "tests/test_explorer*.py",
}

# --------------------------------------------------------------------------- the parser

def _subparsers():
    parser = build_parser()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


SUBPARSERS = _subparsers()
COMMANDS = sorted(SUBPARSERS)

# ----------------------------------------------------------------------------- values

FLOATS = st.one_of(
    st.sampled_from(["0", "-0", "inf", "-inf", "nan", "1e308", "-1e308", "1e-308", "5e-324",
                     "1e300", "1e-300", "1e6", "1e-6", "-1", "1", "0.5", "2", "10", "1e4",
                     "19.8", "25", "1e3", "0.05", "0.01", "3", "0.1"]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=1e-4, max_value=50).map(lambda x: f"{x:.4g}"),
)
INTS = st.one_of(
    st.sampled_from(["0", "-1", "1", "2", "3", "8", "15", "16", "64", "100000", "100000000",
                     "99999999999999999999", "1.5", "1e3"]),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
)
JUNK = st.one_of(
    st.sampled_from(["", " ", "abc", ",", ":", "::", "1:2", "1:2:3:4:5", "1,,2", "0x10",
                     "\u00e9", "--", "-", "1:2:3:lin", "a:b:c", "1;2", "-x"]),
    st.text(max_size=20),
)


def _axes():
    num = st.sampled_from(["0", "-1", "1e-300", "1e300", "inf", "nan", "0.1", "1", "10", "3",
                           "0.001", "30", "-1e6", "1e-6", "25"])
    n = st.sampled_from(["0", "1", "2", "3", "-5", "100000", "1000000", "x"])
    rng = st.builds(lambda a, b, k, log: f"{a}:{b}:{k}" + (":log" if log else ""),
                    num, num, n, st.booleans())
    lst = st.lists(num, min_size=1, max_size=3).map(",".join)
    return st.one_of(rng, lst)


AXES = _axes()


def _logu(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: f"{10 ** e:.4g}")


def _small_axis(values):
    """A small axis (<= 4 points) of plausible values: the grid stays cheap."""
    return st.one_of(st.lists(values, min_size=1, max_size=3).map(",".join),
                     st.tuples(values, values, st.integers(1, 4), st.booleans()).map(
                         lambda t: f"{min(t[0], t[1], key=float)}:{max(t[0], t[1], key=float)}"
                                   f":{t[2]}" + (":log" if t[3] else "")))


_BETA = st.one_of(_logu(1e-6, 1e6), st.sampled_from(["1e-6", "1e6", "0.1", "1", "10", "30"]))
_TAU = st.one_of(_logu(1e-6, 1e4), st.sampled_from(["0", "1e-6", "1e4", "0.01", "0.1", "1"]))
_H = st.one_of(st.floats(0, 60).map(lambda x: f"{x:.4g}"), _logu(1e-3, 1e4),
               st.sampled_from(["0", "19.7", "19.8", "25", "50", "1e4"]))
#: plausible values by option name: most of an argument vector valid, so that the run
#: reaches the computation (hangs and runaway costs show only there)
SANE = {
    ("jump", "beta"): _BETA, ("jump", "tau"): _TAU, ("jump", "damping"): _H,
    ("plot-release", "beta"): _BETA, ("plot-release", "tau"): _TAU,
    ("plot-release", "damping"): _H,
    ("phase", "beta"): _small_axis(_BETA), ("phase", "tau"): _small_axis(_TAU),
    ("phase", "damping"): _small_axis(_H),
    ("efficiency", "beta"): _small_axis(_BETA), ("efficiency", "tau"): _small_axis(_TAU),
    ("efficiency", "damping"): _small_axis(_H),
    ("boundary", "beta"): _small_axis(st.one_of(_logu(1e-6, 4000), st.just("0.05"))),
    ("boundary", "damping"): _H, ("boundary", "n_scan"): st.sampled_from(["2", "4", "8"]),
    ("massspring", "beta"): _logu(1e-6, 1e6), ("massspring", "tau"): _TAU,
    ("massspring", "gamma"): _logu(1e-3, 1e6), ("massspring", "mu"): _logu(1e-3, 1e6),
    ("elastica", "curvature"): _logu(1e-6, 1e3), ("elastica", "beta"): _BETA,
    ("nonlinear", "curvature"): st.floats(1e-6, 6.28).map(lambda x: f"{x:.4g}"),
    ("nonlinear", "beta"): _BETA, ("nonlinear", "tau"): st.sampled_from(["0.05", "0.5", "0"]),
    ("nonlinear", "segments"): st.sampled_from(["4", "8", "16"]),
    ("animate", "curvature"): st.floats(0.5, 6).map(lambda x: f"{x:.3g}"),
    ("animate", "beta"): _BETA, ("animate", "tau"): st.sampled_from(["0.05", "0.5"]),
    ("animate", "segments"): st.sampled_from(["4", "8"]),
    ("animate", "frames"): st.sampled_from(["2", "5"]),
    # latch (docs/latch.md, docs/limits.md "Latch mechanism"): inside and on the ranges
    ("latch", "latch_mass"): st.one_of(_logu(0.05, 1e4), st.sampled_from(["inf", "0.05"])),
    ("latch", "friction"): st.one_of(st.floats(0, 10).map(lambda x: f"{x:.3g}"),
                                     st.just("0")),
    ("latch", "motor_force"): st.one_of(_logu(1e-3, 1e3), st.sampled_from(["0", "1e3"])),
    ("latch", "motor_speed"): st.one_of(_logu(1e-3, 1e3), st.sampled_from(["inf", "1e-3"])),
    ("latch", "latch_speed"): st.one_of(_logu(1e-3, 1e3), st.just("0")),
    ("latch", "latch_radius"): _logu(1e-3, 1e2),
    ("latch", "latch_width"): _logu(1e-3, 1e2),
    ("latch", "runway"): st.sampled_from(["0", "0.1", "10"]),
    ("latch", "contact_start"): st.sampled_from(["0", "0.01", "0.05"]),
    ("latch", "beta"): _logu(0.11, 1e6),
    ("latch", "damping"): st.one_of(st.floats(0, 100).map(lambda x: f"{x:.3g}"),
                                    st.just("0")),
    ("latch", "curvature"): _logu(1e-3, 6),
    ("latch", "segments"): st.sampled_from(["8", "16", "64", "128"]),
    ("latch", "modes"): st.sampled_from(["1", "3", "9"]),
    ("latch", "dt"): st.sampled_from(["1e-5", "1e-3", "0.01", "1"]),
    ("latch", "t_max"): st.sampled_from(["0.5", "5", "50", "100"]),
    # design (docs/design.md): small searches, so that a run finishes inside the limit
    ("design", "vary"): st.lists(st.sampled_from(["thickness", "radius", "length",
                                                  "release_time", "thickness_profile",
                                                  "curvature_profile"]),
                                 min_size=1, max_size=3, unique=True).map(",".join),
    ("design", "maxiter"): st.sampled_from(["1", "2", "3", "5"]),
    ("design", "popsize"): st.sampled_from(["2", "3", "5"]),
    ("design", "coefficients"): st.sampled_from(["1", "2"]),
    ("design", "rod_segments"): st.sampled_from(["8", "16"]),
    ("design", "constraint"): st.sampled_from(["latch_force<=2N", "energy<=5mJ",
                                               "thickness>=0.1mm", "mass=2g", "mass"]),
    ("design", "bounds"): st.sampled_from(["thickness=0.1mm:0.5mm", "radius=5cm:20cm",
                                           "release_time=0.1ms:5ms",
                                           "thickness_profile=-0.4:0.4"]),
}


#: options always given (with these values) when the predicate holds for the argument
#: vector drawn so far: the rod's --max-cost (a modelled worst case, lamsa.core.rod_cost)
#: defaults to 300 s for a run and 14 400 s for a map, far beyond TIME_LIMIT_S; 20 modelled
#: s keeps every accepted rod vector inside it (the model over-estimates, docs/limits.md)
_ROD_COST = st.sampled_from(["1", "5", "20"])


def _figure_names():
    from lamsa.figures import registry  # imported only when reproduce is fuzzed

    return sorted(registry())


#: ``reproduce`` writing figures: one or two registered figures, or junk (a full
#: reproduction is a ~30-minute campaign by design, with its progress bar: benchmarks/,
#: not the fuzz's time limit)
_FIGURES = st.deferred(lambda: st.one_of(
    st.lists(st.sampled_from(_figure_names()), min_size=1, max_size=2).map(",".join),
    JUNK, FLOATS))
FORCED = {
    ("phase", "max_cost"): (lambda argv: "nonlinear" in " ".join(argv), _ROD_COST),
    ("nonlinear", "max_cost"): (lambda argv: True, _ROD_COST),
    ("animate", "max_cost"): (lambda argv: True, _ROD_COST),
    # boundary's default 600 modelled s is beyond TIME_LIMIT_S too (a shell model that
    # over-estimates 2-25x, docs/limits.md)
    ("boundary", "max_cost"): (lambda argv: True, st.sampled_from(["1", "10", "40"])),
    # design's default 1 200 modelled s too (lamsa.designer.design_cost: the rod's flight to
    # its cap; the linear model at 0.1 s an evaluation, ~7x over)
    ("design", "max_cost"): (lambda argv: True, st.sampled_from(["1", "20", "100"])),
    ("reproduce", "only"): (lambda argv: True, _FIGURES),
}
#: switches always given: ``reproduce`` figures with their coarse grids (the full grids
#: are minutes per figure for some, e.g. latch_zone ~650 s)
FORCED_SWITCHES = {("reproduce", "quick")}


@st.composite
def paths(draw, base: Path, *, kind: str):
    """Output/input path: missing folder, existing folder, existing file, fresh file..."""
    choice = draw(st.sampled_from(["fresh", "fresh", "missing-dir", "existing-dir",
                                   "existing-file", "dir-as-file", "odd-name", "tracks"]))
    suffix = draw(st.sampled_from([".nc", ".zarr", ".png", ".csv", ".gif", ".mp4", ".json",
                                   ".txt", ".toml", ""]))
    if choice == "fresh":
        return str(base / f"out{suffix}")
    if choice == "missing-dir":
        return str(base / "no" / "such" / f"out{suffix}")
    if choice == "existing-dir":
        return str(base)
    if choice == "existing-file":
        return str(base / f"existing{suffix}")
    if choice == "dir-as-file":
        return str(base / "existing.txt" / f"out{suffix}")
    if choice == "tracks":
        return str(base / "tracks.csv")
    return draw(st.sampled_from(["", ".", "..", "/", "/proc/version", "\u00e9.png"]))


def _value_strategy(action, base: Path, outs=frozenset()):
    t = getattr(action.type, "__name__", "")
    name = action.dest
    if action.choices:
        return st.one_of(st.sampled_from(sorted(map(str, action.choices))), JUNK)
    if name in outs or name in ("output", "plot", "tracks", "device", "store") or \
            "path" in name or "file" in name:
        return st.one_of(paths(base, kind="any"), JUNK)
    if t == "axis" or name in ("beta", "tau", "damping", "curvature") and t != "number":
        return st.one_of(AXES, FLOATS, JUNK)
    if t in ("integer", "int") or action.type is int:
        return st.one_of(INTS, JUNK)
    if t == "modes":
        return st.one_of(st.sampled_from(["converged", "paper"]), INTS, JUNK)
    return st.one_of(FLOATS, INTS, JUNK)


@st.composite
def argv_for(draw, command: str, base: Path, sane: float = 0.5):
    p = SUBPARSERS[command]
    outs = frozenset(d for d, *_ in (p.get_default("_outputs") or ())) | \
        frozenset(d for d, *_ in (p.get_default("_inputs") or ()))
    argv = [command]
    positionals = []
    for action in p._actions:
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            continue
        if action.dest in ("debug",):
            continue
        if not action.option_strings:  # positional
            if draw(st.integers(0, 9)) > 0:  # usually given
                strat = _value_strategy(action, base, outs)
                if (command, action.dest) in SANE and draw(st.floats(0, 1)) < sane:
                    strat = SANE[(command, action.dest)]
                positionals.append(draw(strat))
            continue
        flag = draw(st.sampled_from(action.option_strings))
        if action.nargs == 0:  # a switch
            if (command, action.dest) in FORCED_SWITCHES or draw(st.booleans()):
                argv.append(flag)
            continue
        forced = FORCED.get((command, action.dest))
        if forced and forced[0](argv):
            argv.append(f"{flag}={draw(forced[1])}")
            continue
        include = action.required or draw(st.integers(0, 3)) == 0
        if action.required and draw(st.integers(0, 19)) == 0:
            include = False  # sometimes leave a required option out
        if not include:
            continue
        n = action.nargs if isinstance(action.nargs, int) else 1
        strat = _value_strategy(action, base, outs)
        if (command, action.dest) in SANE and draw(st.floats(0, 1)) < sane:
            strat = SANE[(command, action.dest)]
        values = [draw(strat) for _ in range(n)]
        argv += [flag, *values] if n > 1 or draw(st.booleans()) else [f"{flag}={values[0]}"]
    if argv[1:] and draw(st.integers(0, 9)) == 0:
        argv.append(draw(JUNK))  # a stray word
    return argv + positionals if positionals and draw(st.booleans()) else \
        argv[:1] + positionals + argv[1:]


# ------------------------------------------------------------------------------ running

_CTX = None


def _context():
    global _CTX
    if _CTX is None:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["_fuzz_child", "lamsa.cli", "lamsa.cli._common", "numpy",
                                    "scipy.optimize", "lamsa.core.shell.jump"])
        _CTX = ctx
    return _CTX


def _prepare(base: Path) -> None:
    (base / "existing.txt").write_text("not lamsa output\n")
    for s in (".nc", ".png", ".csv", ".gif", ".mp4", ".json", ".toml", ""):
        (base / f"existing{s}").write_text("keep\n")
    (base / "device.toml").write_text(_DEVICE)
    src = Path(__file__).with_name("data_tracks_small.csv")
    if src.exists():
        (base / "tracks.csv").write_text(src.read_text())
    else:
        (base / "tracks.csv").write_text(_small_tracks())


#: a valid device file (as examples/pet_strip.toml; docs/device.md)
_DEVICE = """[strip]
length = "5 cm"
width = "1 cm"
thickness = "0.25 mm"
radius_of_curvature = "30 cm"
material = "PET"

[latch]
release_time = "1 ms"
protocol = "exponential"

[environment]
damping = 0.1
"""


def _small_tracks() -> str:
    """A short simulated record (no library call: the fuzz must not depend on it)."""
    lines = ["# SIMULATED for the fuzz test", "t,x_left,z_left,x_mid,z_mid,x_right,z_right"]
    for i in range(200):
        t = i / 2000
        a = 0.01 * math.exp(-25 * t) * math.cos(2 * math.pi * 88 * t)
        lines.append(f"{t!r},{-0.03!r},{0.0!r},{0.0!r},{0.005 + a!r},{0.03!r},{0.0!r}")
    return "\n".join(lines) + "\n"


def run_forked(argv, base: Path):
    """Run ``main(argv)`` in a forked child under the limits: (status, stdout, stderr, s)."""
    ctx = _context()
    work = Path(tempfile.mkdtemp(dir=base))
    _prepare(work)
    argv = [a.replace(str(base), str(work)) for a in argv]
    out, err = work / ".stdout", work / ".stderr"
    t0 = time.monotonic()
    p = ctx.Process(target=_fuzz_child.child,
                    args=(argv, str(work), str(out), str(err), MEMORY_LIMIT))
    p.start()
    p.join(TIME_LIMIT_S)
    elapsed = time.monotonic() - t0
    if p.is_alive():
        p.kill()
        p.join()
        return "timeout", out.read_text(errors="replace"), err.read_text(errors="replace"), \
            elapsed
    return p.exitcode, out.read_text(errors="replace"), err.read_text(errors="replace"), \
        elapsed


def check(argv, status, out, err, elapsed):
    what = f"lamsa {' '.join(argv)}"
    if os.environ.get("LAMSA_FUZZ_LOG"):
        with open(os.environ["LAMSA_FUZZ_LOG"], "a") as f:
            f.write(f"{elapsed:7.2f}s {status} {what[:300]!r} | {err.strip()[-200:]!r}\n")
    assert status != "timeout", f"{what}: no answer within {TIME_LIMIT_S} s"
    assert status in (0, 2), f"{what}: exit status {status}\nstderr: {err[-3000:]}"
    assert "Traceback" not in err, f"{what}: traceback\n{err[-3000:]}"
    if status == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert lines and "error" in lines[-1], f"{what}: status 2 without an error line: {err}"


#: appended in the default run only, where a whole computation is too long for the budget
CHEAP = {"reproduce": ["--list"]}  # a full --quick reproduction takes minutes


def _fuzz(command: str, n: int, tmp_path_factory, derandomize: bool | None = None,
          extra_argv=()):
    if command in SKIP:
        pytest.skip(SKIP[command])
    base = tmp_path_factory.mktemp(f"fuzz-{command}")
    extra = {} if derandomize is None else {"derandomize": derandomize}

    @settings(max_examples=n, deadline=None, database=None,
              suppress_health_check=list(HealthCheck), **extra)
    @given(argv=st.floats(0, 1).flatmap(lambda sane: argv_for(command, base, sane)))
    def prop(argv):
        argv = [*argv, *extra_argv]
        check(argv, *run_forked(argv, base))

    prop()


@pytest.mark.parametrize("command", COMMANDS)
def test_fuzz_every_subcommand(command, tmp_path_factory):
    # the default run always uses the same examples (it gates everybody's test run); the
    # slow run and LAMSA_FUZZ_EXAMPLES runs explore new ones (unless HYPOTHESIS_PROFILE=ci)
    _fuzz(command, FUZZ_EXAMPLES, tmp_path_factory, derandomize=True,
          extra_argv=CHEAP.get(command, ()))


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS)
def test_fuzz_every_subcommand_more(command, tmp_path_factory):
    _fuzz(command, FUZZ_EXAMPLES_SLOW, tmp_path_factory)


def test_discovers_every_registered_command():
    # every module in COMMAND_MODULES that exists registers at least one sub-command
    import importlib.util

    present = [m for m in lamsa.cli.COMMAND_MODULES
               if importlib.util.find_spec(f"lamsa.cli._{m}") is not None]
    assert len(COMMANDS) >= len(present) >= 13


@settings(max_examples=4, deadline=None, database=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_fuzz_sample_as_real_process(data, tmp_path_factory):
    """A sample through the console script itself: real exit status, real stderr."""
    command = data.draw(st.sampled_from([c for c in COMMANDS if c not in SKIP]))
    base = tmp_path_factory.mktemp("fuzz-proc")
    _prepare(base)
    argv = data.draw(argv_for(command, base))
    env = dict(os.environ, PYTHONPATH=SRC, LAMSA_CRASH_DIR=str(base / "crash"))
    t0 = time.monotonic()
    try:
        r = subprocess.run([sys.executable, "-m", "lamsa.cli", *argv], capture_output=True,
                           text=True, timeout=TIME_LIMIT_S, env=env, cwd=base)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lamsa {' '.join(argv)}: no answer within {TIME_LIMIT_S} s")
    check(argv, r.returncode, r.stdout, r.stderr, time.monotonic() - t0)
