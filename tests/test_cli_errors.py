"""CLI edge (issues 17 and 18): every item of the issues' "Found" lists as a regression test.

Each bad input must end in one line on stderr naming the parameter and exit status 2,
before any computation; an internal error in one line naming the saved traceback and exit
status 1.  The commands run in-process through ``main(argv)`` unless the test needs a real
process (exit status of the console script, broken pipe, imports).
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import lamsa.cli
from lamsa.cli import main

SRC = str(Path(lamsa.cli.__file__).resolve().parents[2])


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    """The stderr of a refused command: exactly one line, no traceback."""
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    return lines[0]


def lamsa_proc(*argv, timeout=120, **kw):
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "lamsa.cli", *map(str, argv)],
                          capture_output=True, text=True, timeout=timeout, env=env, **kw)


# ------------------------------------------------------------------ sizes with no limit

@pytest.mark.parametrize("argv,fragment", [
    (["phase", "--beta", "0.1:30:100000", "--tau", "1e-3:3:100000", "--damping", "0.1",
      "-o", "{tmp}/p.nc"], "memory"),
    (["phase", "--beta", "0.1:30:1000000", "--tau", "0.1", "--damping", "0.1",
      "-o", "{tmp}/p.nc"], "exceeds the limit"),
    (["jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--modes", "100000000"],
     "--modes"),
    (["nonlinear", "--curvature", "3", "--beta", "10", "--tau", "0.05", "--segments",
      "100000"], "--segments"),
    (["animate", "--curvature", "3", "--beta", "10", "--tau", "0.05", "--frames", "10000000",
      "-o", "{tmp}/a.gif"], "--frames"),
    (["simulate-tracks", "-o", "{tmp}/t.csv", "--fps", "1e9"], "--fps"),
    (["simulate-tracks", "-o", "{tmp}/t.csv", "--fps", "1e5", "--duration", "100"], "samples"),
    (["efficiency", "--beta", "1:10:2000", "--damping", "0.1", "--tau", "0.1"], "curves"),
    (["boundary", "--beta", "1", "--damping", "0.1", "--n-scan", "100000000"], "--n-scan"),
])
def test_sizes_have_limits_checked_at_parse_time(tmp_path, capsys, argv, fragment):
    code, _, err = run(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert code == 2
    line = one_line_error(err)
    assert fragment in line and "limit" in line


def test_phase_memory_limit_can_be_raised_and_lowered(tmp_path, capsys):
    base = ["phase", "--beta", "1,2", "--tau", "0.1", "--damping", "0.1", "-o",
            str(tmp_path / "p.nc"), "--quiet"]
    code, _, err = run(capsys, *base, "--max-memory", "100")  # 100 bytes: too little
    assert code == 2 and "--max-memory" in one_line_error(err)
    code, _, err = run(capsys, *base, "--max-memory", "1G")
    assert code == 0, err


# ------------------------------------------------------------------------- extreme values

@pytest.mark.parametrize("flag,value", [
    ("--beta", "1e300"), ("--beta", "1e-300"), ("--tau", "1e-300"), ("--tau", "1e300"),
    ("--damping", "1e300"), ("--beta", "inf"), ("--beta", "-inf"), ("--tau", "nan"),
    ("--rtol", "1e-308"), ("--rtol", "0"), ("--rtol", "-1"),
])
def test_jump_extreme_values_refused_with_the_range(capsys, flag, value):
    argv = {"--beta": "10", "--tau": "0.01", "--damping": "0.1"}
    argv[flag] = value
    code, _, err = run(capsys, "jump", *[x for kv in argv.items() for x in kv])
    assert code == 2
    line = one_line_error(err)
    assert flag in line and "allowed range" in line and "docs/limits.md" in line


@pytest.mark.parametrize("argv", [
    ["boundary", "--damping", "0.1", "--beta", "1", "--tol", "1e-20"],
    ["efficiency", "--beta", "1", "--damping", "0.1", "--tau", "0.1", "--tau-rtol", "1e-308"],
    ["elastica", "--curvature", "1e-308", "--beta", "inf", "--method", "elliptic"],
    ["case", "larva", "--modulus", "1e-308"],
    ["massspring", "--beta", "5", "--tau", "1e300"],
    ["boundary", "--damping", "0.1", "--beta", "1e6"],
    ["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "--rtol", "0", "-o", "x.nc"],
    ["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "--rtol", "-1", "-o", "x.nc"],
    ["simulate-tracks", "-o", "x.csv", "--noise", "1e308"],
    ["animate", "--curvature", "3", "--beta", "10", "--tau", "0.05", "--fps", "0", "-o",
     "x.gif"],
    ["nonlinear", "--curvature", "3", "--beta", "10", "--tau", "1e-9"],
])
def test_fuzz_findings_refused_in_one_line(capsys, argv):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert "allowed range" in one_line_error(err)


# -------------------------------------------------------------------------- output paths

OUTPUT_COMMANDS = {
    "plot-release": ["plot-release", "--beta", "10", "--tau", "0.01", "--damping", "0.1",
                     "-o", "{out}.png"],
    "phase": ["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "-o", "{out}.nc"],
    "phase-plot": ["phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1", "-o",
                   "{tmp}/ok.nc", "--plot", "{out}.png"],
    "efficiency": ["efficiency", "--beta", "1", "--damping", "0.1", "--tau", "0.1", "-o",
                   "{out}.nc"],
    "efficiency-plot": ["efficiency", "--beta", "1", "--damping", "0.1", "--tau", "0.1",
                        "--plot", "{out}.png"],
    "animate": ["animate", "--curvature", "3", "--beta", "10", "--tau", "0.05", "-o",
                "{out}.gif"],
    "simulate-tracks": ["simulate-tracks", "-o", "{out}.csv"],
    "fit-damping": ["fit-damping", "{tracks}", "--plot", "{out}.png"],
}


@pytest.fixture
def tracks_csv(tmp_path, capsys):
    p = tmp_path / "tracks.csv"
    assert main(["simulate-tracks", "-o", str(p), "--duration", "0.05"]) == 0
    capsys.readouterr()
    return p


def _fail_if_called(*a, **k):  # the computation must not start
    raise AssertionError("computed before checking the output path")


@pytest.fixture
def no_compute(monkeypatch):
    import lamsa.core.rod
    import lamsa.core.shell.efficiency
    import lamsa.core.shell.efficiency_columns
    import lamsa.figures.release
    import lamsa.fitting
    import lamsa.sweep
    import lamsa.tracks

    monkeypatch.setattr(lamsa.figures.release, "release_figure", _fail_if_called)
    monkeypatch.setattr(lamsa.sweep, "sweep", _fail_if_called)
    monkeypatch.setattr(lamsa.core.shell.efficiency, "efficiency_curve", _fail_if_called)
    monkeypatch.setattr(lamsa.core.shell.efficiency_columns, "efficiency_curves", _fail_if_called)
    monkeypatch.setattr(lamsa.core.rod, "nonlinear_jump", _fail_if_called)
    monkeypatch.setattr(lamsa.tracks, "simulate_tracks", _fail_if_called)
    monkeypatch.setattr(lamsa.fitting, "fit_tracks", _fail_if_called)


@pytest.mark.parametrize("name", sorted(OUTPUT_COMMANDS))
@pytest.mark.parametrize("case", ["missing-dir", "existing-file", "directory", "unwritable"])
def test_output_paths_checked_before_computing(tmp_path, capsys, tracks_csv, no_compute,
                                               name, case):
    argv = OUTPUT_COMMANDS[name]
    suffix = next(a for a in argv if "{out}" in a).split("{out}")[1]
    if case == "missing-dir":
        out = tmp_path / "no" / "such" / "f"
        fragment = "does not exist"
    elif case == "existing-file":
        out = tmp_path / "f"
        Path(f"{out}{suffix}").write_text("keep me")
        fragment = "pass --overwrite"
    elif case == "directory":
        out = tmp_path / "d"
        Path(f"{out}{suffix}").mkdir()
        fragment = "directory"
    else:
        if os.geteuid() == 0:
            pytest.skip("root may write into a read-only directory")
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        out = ro / "f"
        fragment = "not writable"
    argv = [a.format(out=out, tmp=tmp_path, tracks=tracks_csv) for a in argv]
    code, _, err = run(capsys, *argv, "--quiet")
    assert code == 2
    assert fragment in one_line_error(err)
    if case == "existing-file":
        assert Path(f"{out}{suffix}").read_text() == "keep me"


def test_plot_dir_does_not_write_dir_png(tmp_path, capsys, no_compute):
    d = tmp_path / "figs"
    d.mkdir()
    code, _, err = run(capsys, "phase", "--beta", "1", "--tau", "0.1", "--damping", "0.1",
                       "-o", tmp_path / "p.nc", "--plot", d)
    assert code == 2 and ".png" in one_line_error(err)
    assert not (tmp_path / "figs.png").exists()


def test_overwrite_replaces_atomically(tmp_path, capsys):
    out = tmp_path / "t.csv"
    assert main(["simulate-tracks", "-o", str(out), "--duration", "0.01"]) == 0
    first = out.read_text()
    assert main(["simulate-tracks", "-o", str(out), "--duration", "0.01", "--seed", "3",
                 "--noise", "1e-5"]) == 2  # exists
    assert out.read_text() == first
    assert main(["simulate-tracks", "-o", str(out), "--duration", "0.01", "--seed", "3",
                 "--noise", "1e-5", "--overwrite"]) == 0
    assert out.read_text() != first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]  # no temporary left


def test_reproduce_refuses_a_non_empty_folder_without_overwrite(tmp_path, capsys):
    (tmp_path / "mine.txt").write_text("x")
    code, _, err = run(capsys, "reproduce", "--quick", "--only",
                       "release_beta10_tau0.01_H0.1", "-o", tmp_path)
    assert code == 2 and "--overwrite" in one_line_error(err)
    code, _, err = run(capsys, "reproduce", "--quick", "--only",
                       "release_beta10_tau0.01_H0.1", "-o", tmp_path, "--overwrite")
    assert code == 0, err
    assert (tmp_path / "mine.txt").read_text() == "x"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".lamsa")]


def test_reproduce_missing_parent_refused(tmp_path, capsys):
    code, _, err = run(capsys, "reproduce", "--quick", "-o", tmp_path / "a" / "b")
    assert code == 2 and "does not exist" in one_line_error(err)


# ---------------------------------------------------------------------- missing tools

def test_animate_mp4_without_ffmpeg_offers_gif(tmp_path, capsys, monkeypatch, no_compute):
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name, *a, **k: None)
    code, _, err = run(capsys, "animate", "--curvature", "3", "--beta", "10", "--tau", "0.05",
                       "-o", tmp_path / "jump.mp4")
    assert code == 2
    line = one_line_error(err)
    assert "MP4 needs ffmpeg" in line and "jump.gif" in line


# ------------------------------------------------------------------------- broken pipe

def test_broken_pipe_is_quiet():
    env = dict(os.environ, PYTHONPATH=SRC)
    p = subprocess.Popen([sys.executable, "-m", "lamsa.cli", "case", "larva", "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    p.stdout.close()  # the reader goes away at once, as `| head` does after its lines
    _, err = p.communicate(timeout=120)
    assert b"Traceback" not in err and b"BrokenPipe" not in err, err
    assert p.returncode == 0


def test_broken_pipe_through_head():
    env = dict(os.environ, PYTHONPATH=SRC)
    r = subprocess.run(f"'{sys.executable}' -m lamsa.cli case larva --json | head -n 2",
                       shell=True, capture_output=True, text=True, env=env, timeout=120)
    assert "Traceback" not in r.stderr and len(r.stdout.splitlines()) == 2


# ---------------------------------------------------------------------- misleading messages

def test_nonlinear_tiny_beta_says_what_was_asked(capsys):
    code, _, err = run(capsys, "nonlinear", "--curvature", "3", "--beta", "1e-6", "--tau",
                       "0.05")
    assert code == 2
    line = one_line_error(err)
    assert "--curvature 3 --beta 1e-06" in line and "K=" not in line and "latched" in line


def test_phase_range_with_leading_minus(tmp_path, capsys):
    code, _, err = run(capsys, "phase", "--beta", "-1:3:10", "--tau", "0.1", "--damping",
                       "0.1", "-o", tmp_path / "x.nc")
    line = one_line_error(err)
    assert code == 2 and "expected one argument" not in line
    assert "-1 is outside the allowed range [1e-06, 1e+06]" in line


def _numeric_options():
    """(command, flag, nargs) of every option of every sub-command that takes values."""
    import argparse

    parser = lamsa.cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = []
    for name, sp in sorted(sub.choices.items()):
        for action in sp._actions:
            if not action.option_strings or action.nargs == 0 or action.choices:
                continue
            if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
                continue
            n = action.nargs if isinstance(action.nargs, int) else 1
            out.append((name, action.option_strings[-1], n))
    return out


@pytest.mark.parametrize("value", ["-1e3", "-1:3:10", "-.5", "-inf", "-1,2", "-2E-3:1:4:log"])
def test_every_option_reads_a_leading_minus_as_its_value(value):
    # issue 17: `--beta -1e3`, `--beta -1:3:10`, `--velocity 1 -2e3` were read as a missing
    # value ("expected one argument") since argparse knows only -1 and -1.5 as numbers. Every
    # value-taking option of every command (found from the parser) must take the word and
    # then accept it or refuse it with its own message, never misparse it.
    import argparse

    parser = lamsa.cli.build_parser()

    class Refused(Exception):
        pass

    def error(message):
        raise Refused(message)

    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for sp in sub.choices.values():
        sp.error = error
    options = _numeric_options()
    assert len(options) > 50  # the discovery found the options
    for command, flag, n in options:
        argv = [command, flag, *(["1"] * (n - 1)), value]
        try:
            parser.parse_args(argv)
        except Refused as exc:
            msg = str(exc)
            assert not re.search(r"expected (one|\d+|at most one) argument", msg), (argv, msg)
            assert "unrecognized" not in msg, (argv, msg)
            assert msg.startswith(f"argument {flag}") or "required" in msg, (argv, msg)


def test_boundary_null_has_a_reason(capsys):
    code, out, _ = run(capsys, "boundary", "--beta", "0.05", "--damping", "0.1", "--n-scan",
                       "8", "--tol", "1e-2", "--json")
    assert code == 0
    res = json.loads(out)
    assert res["tau_boundary"] == [None]
    assert "beta_crit" in res["reason"][0] and "0.05" in res["reason"][0]


def test_boundary_json_flag_does_something(capsys):
    argv = ["boundary", "--beta", "1", "--damping", "0.1", "--n-scan", "8", "--tol", "1e-2"]
    code, text, _ = run(capsys, *argv)
    assert code == 0 and "tau_boundary" in text
    with pytest.raises(json.JSONDecodeError):
        json.loads(text)
    code, js, _ = run(capsys, *argv, "--json")
    assert code == 0 and json.loads(js)["beta"] == [1.0]


def test_plot_release_heavy_shell_warns(tmp_path, capsys):
    code, _, err = run(capsys, "plot-release", "--beta", "0.05", "--tau", "0.01", "--damping",
                       "0.1", "-o", tmp_path / "r.png")
    assert code == 0 and "warning" in err and "below the floor" in err


# ----------------------------------------------------------- options that do what they say

def test_efficiency_no_refine_evaluates_the_grid_only(capsys):
    code, out, err = run(capsys, "efficiency", "--beta", "10", "--damping", "0.1", "--tau",
                         "0.001:3:10:log", "--no-refine", "--json")
    assert code == 0, err
    (rec,) = json.loads(out)
    assert len(rec["tau"]) == 10


def test_reproduce_list_needs_no_output(capsys):
    code, out, _ = run(capsys, "reproduce", "--list")
    assert code == 0 and "release" in out


def test_reproduce_only_comma_refused(tmp_path, capsys):
    code, _, err = run(capsys, "reproduce", "--only", ",", "-o", tmp_path / "f")
    assert code == 2 and "no figure name" in one_line_error(err)


# ------------------------------------------------------------------------ input files

def test_tracks_csv_with_bom_accepted(tmp_path, capsys, tracks_csv):
    bom = tmp_path / "bom.csv"
    bom.write_bytes(b"\xef\xbb\xbf" + tracks_csv.read_bytes())
    code, out, err = run(capsys, "fit-damping", bom, "--json")
    assert code == 0, err
    assert json.loads(out)["H"] == pytest.approx(2.0, rel=1e-3)  # the simulated H = 2, no noise


def test_tracks_csv_with_a_huge_field_refused(tmp_path, capsys, tracks_csv):
    bad = tmp_path / "huge.csv"
    lines = tracks_csv.read_text().splitlines()
    lines[-1] = lines[-1] + "," + '"' + "9" * 200_000 + '"'
    bad.write_text("\n".join(lines) + "\n")
    code, _, err = run(capsys, "fit-damping", bad)
    assert code == 2 and "huge.csv" in one_line_error(err)


def test_input_file_problems(tmp_path, capsys):
    code, _, err = run(capsys, "fit-damping", tmp_path)
    assert code == 2 and "is a directory" in one_line_error(err)
    code, _, err = run(capsys, "fit-damping", tmp_path / "none.csv")
    assert code == 2 and "no such file" in one_line_error(err)


# ----------------------------------------------------------------------- internal errors

def test_internal_error_is_one_line_exit_1_with_saved_traceback(tmp_path, capsys,
                                                                monkeypatch):
    import lamsa.cli._case as case_mod

    def boom(args):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setenv("LAMSA_CRASH_DIR", str(tmp_path))
    monkeypatch.setattr(case_mod, "run", boom)  # register() picks it up as func
    code, _, err = run(capsys, "case", "larva")
    assert code == 1
    line = one_line_error(err)
    assert "internal error" in line and "bug" in line and "ZeroDivisionError" in line
    (saved,) = list(tmp_path.iterdir())
    assert str(saved) in line and "Traceback" in saved.read_text()
    code, _, err = run(capsys, "case", "larva", "--debug")
    assert code == 1 and "Traceback" in err


def test_console_script_exit_status_and_one_line():
    r = lamsa_proc("jump", "--beta", "1e300", "--tau", "0.01", "--damping", "0.1")
    assert r.returncode == 2 and r.stdout == ""
    assert "allowed range" in one_line_error(r.stderr)
    r = lamsa_proc("no-such-command")
    assert r.returncode == 2 and "Traceback" not in r.stderr


# --------------------------------------------------------------- validate before importing

def test_refusal_imports_no_heavy_library():
    code = ("import sys; from lamsa.cli import main; "
            "rc = main(['phase', '--beta', '3:1:5', '--tau', '0.1', '--damping', '0.1', "
            "'-o', 'x.nc']); "
            "print(rc, sorted(m for m in ('numpy', 'scipy', 'xarray', 'numba') "
            "if m in sys.modules))")
    env = dict(os.environ, PYTHONPATH=SRC)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=60)
    assert r.stdout.split("\n")[0] == "2 []", r.stdout + r.stderr


# ------------------------------------------------- inside the ranges, every command finishes

#: whole-command limit for the found hangs [s]: each answers in a few seconds (the longest,
#: the boundary scan, ~10 s on a loaded 2-core machine); they used to run for minutes
HANG_LIMIT_S = 40

CORE_HANGS = [
    # issue 17: the over-damped regime (H > 2 pi^2) and the other hangs of the Found list
    ["jump", "--beta", "10", "--tau", "0.05", "--damping", "19.8"],
    ["jump", "--beta", "10", "--tau", "0.05", "--damping", "25"],
    ["jump", "--beta", "10", "--tau", "0.01", "--damping", "1000"],
    ["massspring", "--beta", "5", "--tau", "1e6"],
    ["efficiency", "--beta", "10", "--damping", "0.1", "--tau", "0:3:10", "--no-refine"],
    # fuzz finding: a strongly over-damped boundary scan with the paper's truncation
    ["boundary", "--damping", "391.7", "--beta=0.0005718:1:3:log", "--modes", "paper"],
]


@pytest.mark.slow
@pytest.mark.parametrize("argv", CORE_HANGS, ids=[" ".join(a) for a in CORE_HANGS])
def test_found_hangs_answer_within_the_limit(argv):
    try:
        r = lamsa_proc(*argv, "--quiet", timeout=HANG_LIMIT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"lamsa {' '.join(argv)}: no answer within {HANG_LIMIT_S} s")
    assert r.returncode in (0, 2) and "Traceback" not in r.stderr


def test_option_equals_double_dash_is_refused(capsys):
    # fuzz finding: argparse turns `--protocol=--` into an empty list (TypeError later)
    code, _, err = run(capsys, "massspring", "--protocol=--", "--beta=1", "--tau=1")
    assert code == 2 and "--protocol" in one_line_error(err)


def test_efficiency_tau_zero_on_many_curves_is_refused(capsys):
    # slow-fuzz finding: tau = 0 on 12 curves (3 beta x 4 H) ran for over 120 s, each tau = 0
    # point being the ~30 s filtered instantaneous-release solve; refused before any solve
    code, _, err = run(capsys, "efficiency", "--beta", "1,0.1,1e-6", "--damping",
                       "0.03162:3.031:4", "--tau=0:3197:2", "--json", "--quiet")
    assert code == 2 and "tau = 0" in one_line_error(err)


@pytest.mark.parametrize("flag,core_name", [("--beta", "beta"), ("--curvature", "K")])
def test_elastica_cli_ranges_are_the_core_ranges(flag, core_name):
    # issue 17 review: `lamsa elastica --beta 1e-6` passed the CLI's check (the shell's
    # BETA_MIN) but the core's minimum is ELASTICA_BETA_MIN = 1e-4.  The command now takes its
    # bounds from lamsa.core.limits: just outside each bound both refuse, just inside both
    # accept (the core's check is called without solving anything)
    import argparse

    from lamsa.core import elastica, limits

    parser = lamsa.cli.build_parser(["elastica"])
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    parse = sub.choices["elastica"]._option_string_actions[flag].type
    lo, hi = {"beta": (limits.ELASTICA_BETA_MIN, limits.BETA_MAX),
              "K": (limits.ELASTICA_K_MIN, limits.ELASTICA_K_MAX)}[core_name]
    for value, ok in ((lo * (1 - 1e-9), False), (lo, True), (hi, True),
                      (hi * (1 + 1e-9), False)):
        K, beta = (1.0, value) if core_name == "beta" else (value, math.inf)
        try:
            elastica._validate(K, beta, -1)
            core_ok = True
        except ValueError:
            core_ok = False
        try:
            parse(repr(value))
            cli_ok = True
        except argparse.ArgumentTypeError:
            cli_ok = False
        assert core_ok == cli_ok == ok, (flag, value, core_ok, cli_ok)


def test_nonlinear_light_shell_flight_is_bounded(capsys, monkeypatch):
    # fuzz finding (issue 17): `nonlinear --curvature 3 --beta 58376 --tau 0.05` ran the
    # flight to the apex, which lasts ~ beta V/K with gravity K/beta: 2.8e9 steps (20.6 GiB,
    # MemoryError after minutes).  The flight now stops at ROD_FLIGHT_STEPS_MAX steps and says
    # the apex was not reached.  The limit is lowered here so that the test is quick.
    from lamsa.core import limits, rod

    limits_default = limits.ROD_FLIGHT_STEPS_MAX
    monkeypatch.setattr(limits, "ROD_FLIGHT_STEPS_MAX", 3000)
    r = rod.nonlinear_jump(3.0, 58376.0, 0.05, n_segments=8)
    assert r.jumped and r.status == 0 and math.isnan(r.jump_height_rod)
    assert "apex not reached" in r.message and "3000 steps" in r.message
    assert len(r.times) < 3000 + (5 + 20 * 0.05) / r.dt + 10  # contact phase + capped flight
    with pytest.raises(ValueError, match="t_flight_max .* over the limit 3000"):
        rod.nonlinear_jump(3.0, 10.0, 0.05, n_segments=8, t_flight_max=1e3)
    # a heavier shell reaches its apex well inside the real limit: unchanged
    with monkeypatch.context() as mp:
        mp.setattr(limits, "ROD_FLIGHT_STEPS_MAX", limits_default)
        ok = rod.nonlinear_jump(3.0, 10.0, 0.05, n_segments=8)
    assert math.isfinite(ok.jump_height_rod) and "apex reached" in ok.message
    code, out, err = run(capsys, "nonlinear", "--curvature", "3", "--beta", "58376", "--tau",
                         "0.05", "--segments", "8", "--no-error-estimate", "--json")
    assert code == 0 and "Traceback" not in err
    assert "apex not reached" in json.loads(out)["message"]


# ------------------------------------------- costs of explicit modes (fuzz findings)

def test_boundary_refuses_a_costly_scan_before_any_work(capsys):
    # fuzz finding: 120 over-damped columns of 1e5 modes ran for > 120 s with no bound
    t0 = time.perf_counter()
    code, _, err = run(capsys, "boundary", "--damping=31.3", "--beta=31.3",
                       "--modes=400000", "--json")
    assert code == 2 and "--max-cost 600 s" in err and "estimated at" in err
    assert time.perf_counter() - t0 < 20  # refused before any work (generous: load)
    code, _, err = run(capsys, "boundary", "--damping=31.3", "--beta=31.3",
                       "--modes=100000", "--max-cost", "40")
    assert code == 2 and "--max-cost 40 s" in err
    assert len(err.strip().splitlines()) == 1


def test_explicit_modes_enter_the_shell_cost_model():
    from lamsa.core.shell.efficiency_cost import boundary_cost, column_cost, series_modes

    assert series_modes(0.1, modes=1000) == 1000.0
    assert series_modes(0.1, modes="1000") == 1000.0
    assert series_modes(0.5, modes="paper") == 2.0  # ceil(sqrt(2/(pi 0.5)))
    assert series_modes(1e-6, modes=10**9) == 400001.0  # the series' own cap
    assert column_cost(0.1, 0.1, 2, modes=100000) > 10 * column_cost(0.1, 0.1, 2)
    taus = [1e-3 * 1.1**k for k in range(120)]
    assert boundary_cost(taus, 31.3, 1, 1e-4, modes=400000) > 600
    assert boundary_cost(taus, 0.1, 1, 1e-4) < 10


def test_efficiency_costs_explicit_modes(capsys):
    # the initial grid's estimate used the 'converged' mode count whatever --modes said
    code, _, err = run(capsys, "efficiency", "--beta", "10", "--damping", "25",
                       "--tau", "0.01:1:30", "--modes", "400000", "--no-refine")
    assert code == 2 and "--max-cost 60 s" in err


@pytest.mark.skipif(not Path("/proc/version").exists(), reason="needs Linux /proc")
def test_output_in_a_folder_that_takes_no_files_is_refused_before_work(capsys):
    # issue 17 re-check: root passes os.access in /proc, so `phase -o /proc/x.nc` failed
    # only after the computation with an internal error (exit 1); now a probe file is made
    code, _, err = run(capsys, "phase", "--beta", "1:3:3", "--tau", "0.1:1:3",
                       "--damping", "0", "-o", "/proc/x.nc")
    assert code == 2 and "cannot create a file in /proc" in one_line_error(err)
    code, _, err = run(capsys, "plot-release", "--beta", "10", "--tau", "0.05",
                       "--damping", "0.1", "-o", "/proc/x.png")
    assert code == 2 and "/proc/x.png" in one_line_error(err)


# ------------------------------- fuzz findings of the valid-vector strategies (issue 17)

@pytest.mark.parametrize("argv", [
    ["phase", "--beta", "0.1:10:2:log", "--tau=0.1", "--damping=51.1,0.1,0.1", "-o", "{tmp}/p.nc"],
    ["efficiency", "--beta", "1", "--damping", "0.1", "--tau", "0.1,0.1"],
    ["boundary", "--damping", "0.1", "--beta", "0.05,0.05,1"],
])
def test_an_axis_with_a_repeated_value_is_refused(tmp_path, capsys, argv):
    # fuzz finding: `phase ... --damping=51.1,0.1,0.1 --plot F.png` computed the grid, then
    # failed in the figure (pandas InvalidIndexError, exit 1): an axis with a repeated value
    # is refused while parsing, for every command that takes an axis (_common._axis_spec)
    code, _, err = run(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert code == 2
    line = one_line_error(err)
    assert "given twice" in line and "distinct" in line


def test_phase_plot_of_an_unsorted_list_axis(tmp_path, capsys):
    # fuzz finding: `phase --beta 1 --tau 0 --damping 1.5,0,0.1 --plot F.png` said "error:
    # index must be monotonic increasing or decreasing" (xarray's nearest selection of the
    # H panel); a list axis may be given in any order, the panels are drawn from it sorted
    code, out, err = run(capsys, "phase", "--beta", "2,1", "--tau", "0.2,0.1", "--damping",
                         "1.5,0,0.1", "-o", tmp_path / "p.nc", "--plot", tmp_path / "p.png",
                         "--quiet")
    assert code == 0, err
    assert (tmp_path / "p.png").stat().st_size > 0


def test_efficiency_plot_of_curves_that_never_jump(tmp_path, capsys):
    # fuzz finding: `efficiency --beta 1 --damping 0 --tau 1 --plot F.png` (no jump at the
    # one computed tau) said "error: Data cannot be log-scaled because all values are <= 0"
    # (matplotlib, saving the figure): the empty log axes now get limits and a note
    code, out, err = run(capsys, "efficiency", "--beta", "1", "--damping", "0", "--tau", "1",
                         "--plot", tmp_path / "e.png", "--json", "--quiet")
    assert code == 0, err
    assert json.loads(out)[0]["efficiency_percent"] == [0.0]
    assert (tmp_path / "e.png").stat().st_size > 0
