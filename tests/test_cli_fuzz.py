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
import _fuzz_inputs  # noqa: E402 - generated input files (tracks, devices, stores)

SRC = str(Path(lamsa.cli.__file__).resolve().parents[2])

#: examples per sub-command: default run (bounded, ~1-3 s per sub-command), slow run
FUZZ_EXAMPLES = int(os.environ.get("LAMSA_FUZZ_EXAMPLES", "4"))
FUZZ_EXAMPLES_SLOW = int(os.environ.get("LAMSA_FUZZ_EXAMPLES", "4"))
#: the default run draws its few examples in the ``wild`` mode only (mostly refused at parse
#: time: its cost stays ~1-3 s per sub-command); the slow run and every campaign
#: (``LAMSA_FUZZ_EXAMPLES``) mix the valid, mutant and wild modes (``_example``), whose
#: valid vectors reach the computations (seconds each)
DEFAULT_MODES = ("wild",) if "LAMSA_FUZZ_EXAMPLES" not in os.environ else None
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
    return st.one_of(st.lists(values, min_size=1, max_size=3, unique_by=float).map(",".join),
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
#: defaults to 300 s for a run and 14 400 s for a map, far beyond TIME_LIMIT_S; 20-40
#: modelled s keeps every accepted rod vector inside it (the model over-estimates,
#: docs/limits.md) and admits the flight of a small rod (N = 4: 3 s, N = 16: 6 s modelled);
#: 1 s refuses every run with a flight (the cost check itself)
_ROD_COST = st.sampled_from(["20", "40", "1"])  # the simplest draw accepts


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
    # the linear grid's default 14 400 modelled s too (tau = 0: ~35 s a beta)
    ("phase", "max_cost"): (lambda argv: True, st.sampled_from(["20", "40", "100", "1"])),
    ("nonlinear", "max_cost"): (lambda argv: True, _ROD_COST),
    ("animate", "max_cost"): (lambda argv: True, _ROD_COST),
    # predict's default 7 200 modelled s too (lamsa.uncertainty.predict_cost: the rod's whole
    # resolution ladder, >= 410 s at any tau): 1-40 refuses every rod prediction (the cost
    # check itself), the linear model is not costed (fuzz finding: tau = 15.9, > 120 s)
    ("predict", "max_cost"): (lambda argv: True, _ROD_COST),
    # boundary's default 600 modelled s is beyond TIME_LIMIT_S too (a shell model that
    # over-estimates 2-25x, docs/limits.md)
    ("boundary", "max_cost"): (lambda argv: True, st.sampled_from(["10", "40", "1"])),
    # design's default 3 600 modelled s too (lamsa.designer.design_cost: the rod's flight to
    # its cap; the linear model 1.4-7x over the CPU: --max-cost 100 admitted a profile design
    # of 24 s CPU that took > 120 s wall at load 11 with --threads 2)
    ("design", "max_cost"): (lambda argv: True, st.sampled_from(["30", "10", "1"])),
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


# ------------------------------------------------------------- valid argument vectors
# Most examples must reach the computation: hangs, crashes and runaway costs show only
# there (issue 17).  An example is drawn in one of three modes (``_example``):
#
# * ``valid`` (half): every option given is drawn from VALID, a plausible value inside the
#   documented ranges (docs/limits.md) and cheap (small grids, few segments, short
#   records: an accepted run takes seconds), required options always given, input files
#   generated well-formed (tests/_fuzz_inputs.py); the run should mostly exit 0;
# * ``mutant`` (a quarter): a valid vector with one thing wrong: one value replaced by a
#   wild one (junk, extreme floats, bad ranges, bad paths), a required option left out,
#   a stray word, or an input file mutated (missing column, NaN, huge field, empty...);
# * ``wild`` (a quarter): every option drawn as before the valid mode, from SANE with a
#   random probability ``sane`` and from the whole float range, junk and bad paths
#   otherwise (the default run's only mode: DEFAULT_MODES).

from _fuzz_inputs import DEVICE_FLAG_VALUES, device_toml, sweep_store, tracks_csv  # noqa: E402,I001


def _fresh(*suffixes):
    """A fresh output file named after its option, in the example's folder."""
    return lambda base, dest: st.sampled_from(suffixes).map(
        lambda s: str(base / f"{dest}{s}"))


def _f(lo, hi, fmt=".4g"):
    return st.floats(lo, hi).map(lambda x: f"{x:{fmt}}")


_BETA_OK = st.one_of(_logu(1e-2, 1e4), st.sampled_from(["0.1", "1", "10", "30", "1e-6",
                                                         "1e6", "0.05", "5"]))
_TAU_OK = st.one_of(_logu(1e-3, 100), st.sampled_from(["0", "0.01", "0.1", "1", "1e-4",
                                                       "1e4", "3"]))
_TAU_POS = st.one_of(_logu(1e-3, 100), st.sampled_from(["0.01", "0.1", "1", "1e4"]))
_H_OK = st.one_of(_f(0, 60), _logu(1e-3, 1e4), st.sampled_from(["0", "0.1", "19.7",
                                                                "19.8", "25", "1e4"]))
_PROFILE = st.sampled_from(["0.1", "0.2,-0.1", "-0.3", "0.05,0.05,0.05", "0.5", "0",
                            "0.3,0.2,0.1,0.05"])
_MODES_OK = st.sampled_from(["converged", "converged", "paper", "1", "3", "50", "2000"])
_ROD_K = _f(0.05, 4.5, ".3g")
_ROD_TAU = st.sampled_from(["0", "0.01", "0.05", "0.2", "1"])

VALID = {
    "jump": {"beta": _BETA_OK, "tau": _TAU_OK, "damping": _H_OK, "modes": _MODES_OK,
             "rtol": st.one_of(_logu(1e-8, 0.1), st.sampled_from(["1e-10", "0.1"])),
             "thickness_profile": _PROFILE, "curvature_profile": _PROFILE},
    "plot-release": {"beta": _BETA_OK, "tau": _TAU_OK, "damping": _H_OK,
                     "output": _fresh(".png", ".pdf", ".svg", ".jpg"),
                     "thickness_profile": _PROFILE, "curvature_profile": _PROFILE},
    "phase": {"beta": _small_axis(_BETA_OK), "tau": _small_axis(_TAU_OK),
              "damping": _small_axis(_H_OK), "output": _fresh(".nc", ".zarr"),
              "plot": _fresh(".png"), "modes": _MODES_OK, "rtol": _logu(1e-8, 0.1),
              "model": st.sampled_from(["linear"] * 3 + ["nonlinear"]),
              "curvature": _small_axis(_ROD_K), "segments": st.sampled_from(["16", "32"]),
              "tau_block": st.sampled_from(["1", "2", "8"]),
              "dask_timeout": st.sampled_from(["1", "60"]),
              "max_memory": st.sampled_from(["1G", "8G", "100M"])},
    "boundary": {"beta": _small_axis(st.one_of(_logu(1e-2, 100), st.just("0.05"))),
                 "damping": _H_OK, "n_scan": st.sampled_from(["2", "4", "8", "16"]),
                 "tau_min": st.sampled_from(["1e-3", "1e-2", "0.1"]),
                 "tau_max": st.sampled_from(["1", "10", "100"]),
                 "tol": st.one_of(_logu(1e-6, 0.5), st.just("1e-10")),
                 "modes": _MODES_OK},
    "efficiency": {"beta": _small_axis(_BETA_OK), "damping": _small_axis(_H_OK),
                   "tau": _small_axis(_TAU_POS), "modes": _MODES_OK,
                   "rtol": _logu(1e-8, 0.1), "tau_rtol": _logu(1e-4, 1),
                   "max_evaluations": st.sampled_from(["1", "10", "50", "200"]),
                   "output": _fresh(".nc"), "plot": _fresh(".png")},
    "elastica": {"curvature": st.one_of(_logu(1e-3, 30), st.sampled_from(
                     ["1e-8", "1", "3", "6", "13", "1e3"])),
                 "beta": st.one_of(_logu(1e-2, 1e6), st.sampled_from(["inf", "inf", "1e-4"]))},
    "case": {"modulus": st.one_of(st.just("0"), _logu(1e2, 1e7), st.just("1e12"))},
    "massspring": {"beta": _logu(1e-2, 1e4), "gamma": st.one_of(_f(0, 3), _logu(1e-3, 1e3)),
                   "mu": st.one_of(_logu(1e-3, 10), st.just("0")),
                   "tau": st.one_of(st.just("0"), _logu(1e-3, 10))},
    "fit-damping": {"tracks": lambda base, dest: tracks_csv(base, mutated=0.0),
                    "length": _logu(1e-2, 0.2), "thickness": _logu(1e-5, 1e-3),
                    "density": _logu(500, 8000), "modulus": _logu(1e8, 2e11),
                    "rtol": _logu(1e-3, 10), "plot": _fresh(".png", ".pdf", ".svg")},
    "simulate-tracks": {"output": _fresh(".csv"), "damping": _f(0, 10),
                        "noise": st.sampled_from(["0", "1e-6", "1e-4"]),
                        "fps": st.sampled_from(["100", "1000", "5000"]),
                        "duration": st.sampled_from(["0.01", "0.05", "0.2", "1"]),
                        "seed": st.integers(0, 1000).map(str),
                        "length": _logu(1e-2, 0.2), "thickness": _logu(1e-5, 1e-3),
                        "density": _logu(500, 8000), "modulus": _logu(1e8, 2e11),
                        "time_scale": _logu(1e-4, 1e-1), "kappa0": _f(-200, -1),
                        "amplitude": _f(-1, 1), "phase": _f(-7, 7), "mode3": _f(-0.5, 0.5),
                        "velocity": _f(-5, 5), "spin": _f(-50, 50),
                        "gravity": st.sampled_from(["0", "9.81", "1.62"])},
    "nonlinear": {"curvature": _ROD_K, "beta": _logu(0.5, 1e3), "tau": _ROD_TAU,
                  "damping": _f(0, 5), "segments": st.sampled_from(["4", "8", "16"]),
                  "thickness_profile": _PROFILE, "curvature_profile": _PROFILE},
    "animate": {"curvature": _ROD_K, "beta": _logu(0.5, 1e3), "tau": _ROD_TAU,
                "damping": _f(0, 5), "segments": st.sampled_from(["4", "8"]),
                "output": _fresh(".gif"), "frames": st.sampled_from(["2", "3", "5"]),
                "fps": st.sampled_from(["1", "10", "24", "100"])},
    "reproduce": {"output": lambda base, dest: st.just(str(base / "figures")),
                  "only": st.deferred(lambda: st.sampled_from(_figure_names())),
                  "workers": st.sampled_from(["1", "2"])},
    "predict": {"device": lambda base, dest: device_toml(base, mutated=0.0),
                **DEVICE_FLAG_VALUES,
                "samples": st.sampled_from(["0", "2", "5", "20"]),
                "seed": st.integers(0, 2**32).map(str), "plot": _fresh(".png", ".svg")},
    "verify": {"store": lambda base, dest: sweep_store(base)},
    "latch": {**{k[1]: v for k, v in SANE.items() if k[0] == "latch"},
              "segments": st.sampled_from(["8", "16", "32"]),
              "mass_ratio": st.one_of(_logu(1e-3, 10), st.just("0")),
              "t_max": st.sampled_from(["0.5", "5", "20"])},
    # design: no instantaneous release in the valid devices (each evaluation at tau = 0 is
    # the filtered series, ~8 s: every design refused by the forced --max-cost)
    "design": {"device": lambda base, dest: device_toml(base, mutated=0.0, deep=False,
                                                        instant=False),
               **{k[1]: v for k, v in SANE.items() if k[0] == "design"},
               "model": st.sampled_from(["linear", "linear", "auto"]),
               "seed": st.integers(0, 100).map(str), "threads": st.sampled_from(["1", "2"]),
               "plot": _fresh(".png")},
}
#: chance that an optional option is given in a valid vector (default 1/4): predict has
#: 15 device flags, and a flag overrides the file (two curvatures conflict)
VALID_INCLUDE = {"predict": 0.06}
#: options always given in a valid vector although the parser does not require them
VALID_REQUIRED = {("reproduce", "output")}
#: switches never given in a valid vector (each turns the vector invalid or leaves the
#: computation: ``phase --resume`` of a fresh .nc, ``reproduce --list``)
VALID_SWITCHES_OFF = {("phase", "resume"), ("reproduce", "list"), ("phase", "overwrite")}


def _valid_fix(command: str, opts: dict, draw) -> None:
    """Make a valid vector consistent across its options (``opts``: dest -> value list)."""
    def drop(*dests):
        for d in dests:
            opts.pop(d, None)

    if command in ("jump", "plot-release") and ("thickness_profile" in opts or
                                                "curvature_profile" in opts):
        # a profiled strip: the exponential release, 'converged' modes (docs/profiled.md)
        drop("protocol", "modes")
    elif command == "fit-damping":  # the material constants go together
        keys = ("length", "thickness", "density", "modulus")
        if any(k in opts for k in keys):
            for k in keys:
                opts.setdefault(k, [draw(VALID[command][k])])
    elif command == "case":
        if opts.get("name") != ["larva"]:
            drop("section", "density", "curl_time_scale", "modulus")
    elif command == "elastica":
        if opts.get("method") == ["elliptic"]:
            opts["beta"] = ["inf"]
    elif command == "phase":
        if opts.get("model") == ["nonlinear"]:
            opts["beta"] = [draw(_BETA_OK)]
            opts["damping"] = [draw(_f(0, 5))]
            opts["tau"] = [draw(_small_axis(_ROD_TAU))]
            opts.setdefault("curvature", [draw(_small_axis(_ROD_K))])
            drop("tau_block", "modes", "rtol")
            if "segments" in opts and "no_error_estimate" not in opts:
                opts["segments"] = ["32"]
        else:
            drop("curvature", "segments", "no_error_estimate")
    elif command == "latch":
        if "latch_speed" in opts:
            drop("motor_force", "motor_speed")
        elif opts.get("latch_mass") == ["inf"]:
            opts["latch_mass"] = ["1"]
        if opts.get("body") != ["rod"]:
            drop("curvature", "segments")
        if opts.get("body") == ["massspring"] and "beta" in opts and \
                float(opts["beta"][0]) <= 1:  # the mass-spring's beta is > 1
            opts["beta"] = [draw(_logu(1.1, 1e3))]
    elif command == "predict":
        if opts.get("model") != ["linear"] and opts.get("samples", ["0"]) != ["0"]:
            opts["samples"] = ["2"]
        if "plot" in opts:
            opts.setdefault("samples", ["5"])
            if opts["samples"] == ["0"]:
                opts["samples"] = ["2"]
        # a flag replaces the file's alternative forms, but two flags of one group conflict
        for group in (("radius_of_curvature", "curvature", "rise"),
                      ("damping", "drag_coefficient", "decay_rate")):
            drop(*[d for d in group if d in opts][1:])
    elif command == "design":
        if opts.get("model") != ["linear"]:
            opts["maxiter"], opts["popsize"] = ["1"], ["2"]


LAST_MODE = None


def _example(command: str, base: Path, modes=None):
    """One argument vector: valid (1/2), mutant (1/4) or wild (1/4), or one of ``modes``."""
    return st.sampled_from(list(modes or ("valid", "valid", "mutant", "wild"))).flatmap(
        lambda mode: argv_for(command, base, mode=mode) if mode != "wild" else
        st.floats(0, 1).flatmap(lambda sane: argv_for(command, base, sane)))


def _valid_strategy(command, dest, base):
    v = VALID.get(command, {}).get(dest)
    if v is not None and not isinstance(v, st.SearchStrategy):
        return v(base, dest)
    return v


@st.composite
def argv_for(draw, command: str, base: Path, sane: float = 0.5, mode: str = "wild"):
    """An argument vector for ``command``: ``mode`` valid, mutant or wild (above)."""
    global LAST_MODE
    LAST_MODE = mode  # for campaign drivers counting the outcomes per mode
    p = SUBPARSERS[command]
    outs = frozenset(d for d, *_ in (p.get_default("_outputs") or ())) | \
        frozenset(d for d, *_ in (p.get_default("_inputs") or ()))
    valid = mode in ("valid", "mutant")
    include_p = VALID_INCLUDE.get(command, 0.25)
    opts: dict = {}  # dest -> list of values (a switch: [])
    joined: dict = {}  # dest -> written --flag=value (else --flag value)
    flags: dict = {}  # dest -> the flag spelling drawn
    actions = {}
    positional = []
    for action in p._actions:
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            continue
        if action.dest in ("debug",):
            continue
        actions[action.dest] = action
        if not action.option_strings:  # positional
            positional.append(action.dest)
            if valid or draw(st.integers(0, 9)) > 0:  # usually given
                strat = _value_strategy(action, base, outs)
                # the wild mode draws from SANE only (the strategies before the valid mode)
                good = _valid_strategy(command, action.dest, base) if valid else \
                    SANE.get((command, action.dest))
                if action.choices and valid:
                    good = st.sampled_from(sorted(map(str, action.choices)))
                if good is not None and (valid or draw(st.floats(0, 1)) < sane):
                    strat = good
                opts[action.dest] = [draw(strat)]
            continue
        flags[action.dest] = draw(st.sampled_from(action.option_strings))
        if action.nargs == 0:  # a switch
            if (command, action.dest) in FORCED_SWITCHES or (
                    draw(st.booleans()) and not (
                        valid and (command, action.dest) in VALID_SWITCHES_OFF)):
                opts[action.dest] = []
            continue
        n = action.nargs if isinstance(action.nargs, int) else 1
        good = _valid_strategy(command, action.dest, base)
        if good is None and action.choices:
            good = st.sampled_from(sorted(map(str, action.choices)))
        forced = FORCED.get((command, action.dest))
        if forced and forced[0]([command, *(v for vs in opts.values() for v in vs)]):
            opts[action.dest] = [draw(good if valid and good is not None else forced[1])]
            joined[action.dest] = True
            continue
        if valid:
            required = action.required or (command, action.dest) in VALID_REQUIRED
            if not required and (good is None or draw(st.floats(0, 1)) >= include_p):
                continue
            opts[action.dest] = [draw(good if good is not None else
                                      _value_strategy(action, base, outs))
                                 for _ in range(n)]
            joined[action.dest] = n == 1 and not draw(st.booleans())
            continue
        include = action.required or draw(st.integers(0, 3)) == 0
        if action.required and draw(st.integers(0, 19)) == 0:
            include = False  # sometimes leave a required option out
        if not include:
            continue
        strat = _value_strategy(action, base, outs)
        good = SANE.get((command, action.dest))
        if good is not None and draw(st.floats(0, 1)) < sane:
            strat = good
        opts[action.dest] = [draw(strat) for _ in range(n)]
        joined[action.dest] = n == 1 and not draw(st.booleans())
    stray = None
    if valid:
        _valid_fix(command, opts, draw)
        # forced options after the fix (phase --max-cost with --model nonlinear)
        for (c, dest), (pred, strat) in FORCED.items():
            if c == command and dest not in opts and dest in actions and \
                    pred([command, *(v for vs in opts.values() for v in vs)]):
                opts[dest] = [draw(strat)]
    if mode == "mutant":
        what = draw(st.sampled_from(["value", "value", "value", "drop", "stray", "file"]))
        given = sorted(d for d, vs in opts.items() if vs)
        if what == "file" and command in MUTABLE_FILES:
            dest, strat = MUTABLE_FILES[command]
            if dest in opts:
                opts[dest] = [draw(strat(base))]
        elif what == "drop" and opts:
            opts.pop(draw(st.sampled_from(sorted(opts))))
        elif what == "stray" or not given:
            stray = draw(JUNK)
        else:
            dest = draw(st.sampled_from(given))
            k = draw(st.integers(0, len(opts[dest]) - 1))
            opts[dest][k] = draw(_value_strategy(actions[dest], base, outs))
    elif not valid and len(opts) > len([d for d in positional if d in opts]) and \
            draw(st.integers(0, 9)) == 0:
        stray = draw(JUNK)  # a stray word
    argv = [command]
    pos = []
    for dest, values in opts.items():
        if dest in positional:
            pos += values
            continue
        flag = flags[dest]
        if not values:
            argv.append(flag)
        elif len(values) == 1 and joined.get(dest, True):
            argv.append(f"{flag}={values[0]}")
        else:
            argv += [flag, *values]
    if stray is not None:
        argv.append(stray)
    return argv + pos if pos and draw(st.booleans()) else argv[:1] + pos + argv[1:]


#: input files of a valid vector that a mutant replaces by a damaged one
MUTABLE_FILES = {
    "fit-damping": ("tracks", lambda base: tracks_csv(base, mutated=1.0)),
    "predict": ("device", lambda base: device_toml(base, mutated=1.0)),
    "design": ("device", lambda base: device_toml(base, mutated=1.0, deep=False)),
}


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
    _fuzz_inputs.materialise(argv, work)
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


def _verify_not_intact(out: str, err: str) -> bool:
    """``verify``'s documented answer for a store with damaged or missing blocks: exit 1,
    saying "not intact" (text) or ``"intact": false`` (--json)."""
    if "not intact" in err:
        return True
    try:
        import json

        return json.loads(out).get("intact") is False
    except (ValueError, AttributeError):
        return False


#: exit statuses other than 0 and 2 that a command documents, with the check that its
#: output says so: ``verify`` answers 1 for a store with damaged or missing blocks (its
#: --help; the fuzz damages stores on purpose, tests/_fuzz_inputs.py)
DOCUMENTED_STATUS = {("verify", 1): _verify_not_intact}


def check(argv, status, out, err, elapsed):
    what = f"lamsa {' '.join(argv)}"
    inputs = _fuzz_inputs.describe(argv)
    if inputs:
        what += f"\ninput files:\n{inputs}"
    said = DOCUMENTED_STATUS.get((argv[0] if argv else "", status))
    if said is not None and "internal error" not in err and said(out, err):
        status = 0  # the documented answer (a damaged store), not a failure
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
          extra_argv=(), modes=None):
    if command in SKIP:
        pytest.skip(SKIP[command])
    base = tmp_path_factory.mktemp(f"fuzz-{command}")
    extra = {} if derandomize is None else {"derandomize": derandomize}

    @settings(max_examples=n, deadline=None, database=None,
              suppress_health_check=list(HealthCheck), **extra)
    @given(argv=_example(command, base, modes))
    def prop(argv):
        argv = [*argv, *extra_argv]
        check(argv, *run_forked(argv, base))

    prop()


@pytest.mark.parametrize("command", COMMANDS)
def test_fuzz_every_subcommand(command, tmp_path_factory):
    # the default run always uses the same examples (it gates everybody's test run); the
    # slow run and LAMSA_FUZZ_EXAMPLES runs explore new ones (unless HYPOTHESIS_PROFILE=ci)
    _fuzz(command, FUZZ_EXAMPLES, tmp_path_factory, derandomize=True,
          extra_argv=CHEAP.get(command, ()) if DEFAULT_MODES else (), modes=DEFAULT_MODES)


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
    argv = data.draw(_example(command, base, DEFAULT_MODES))
    _fuzz_inputs.materialise(argv, base)
    env = dict(os.environ, PYTHONPATH=SRC, LAMSA_CRASH_DIR=str(base / "crash"))
    t0 = time.monotonic()
    try:
        r = subprocess.run([sys.executable, "-m", "lamsa.cli", *argv], capture_output=True,
                           text=True, timeout=TIME_LIMIT_S, env=env, cwd=base)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lamsa {' '.join(argv)}: no answer within {TIME_LIMIT_S} s")
    check(argv, r.returncode, r.stdout, r.stderr, time.monotonic() - t0)


@settings(max_examples=15, deadline=None, database=None, derandomize=True,
          suppress_health_check=list(HealthCheck))
@given(data=st.data())
def test_generated_inputs_are_well_formed(data, tmp_path_factory):
    """The valid input files of the strategies are valid (else the fuzz's valid vectors
    would only test refusals): a tracks CSV reads, a device file builds a Device."""
    from lamsa.device import Device
    from lamsa.tracks import read_tracks

    base = tmp_path_factory.mktemp("fuzz-inputs")
    tracks = data.draw(_fuzz_inputs.tracks_csv(base, mutated=0.0))
    device = data.draw(_fuzz_inputs.device_toml(base, mutated=0.0))
    _fuzz_inputs.materialise([tracks, device], base)
    assert read_tracks(tracks).n_samples >= 40
    assert Device.from_toml(device).groups()["beta"] > 0
