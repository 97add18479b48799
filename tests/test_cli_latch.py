"""``lamsa latch`` (docs/latch.md): defaults run, the issue's JSON keys, stuck is an answer."""

import json

import pytest

from lamsa.cli import main

KEYS = ("takeoff_time", "takeoff_velocity", "peak_power", "peak_kinetic_energy",
        "peak_acceleration", "unlatch_time", "stuck")


def _run(capsys, *argv):
    rc = main(["latch", *argv])
    out = capsys.readouterr()
    return rc, out


def test_default_shell_example_runs(capsys):
    rc, out = _run(capsys, "--body", "shell", "--json")
    assert rc == 0
    rec = json.loads(out.out)
    for key in KEYS:
        assert key in rec
    assert rec["stuck"] is False and rec["jumped"] is True
    assert rec["effective_release"]["best"] in ("exponential", "linear", "cosine")
    assert rec["prescribed_comparison"]["replayed_force"]["jumped"] is True


def test_massspring_with_given_latch_speed(capsys):
    rc, out = _run(capsys, "--body", "massspring", "--geometry", "circular",
                   "--latch-speed", "0.2", "--latch-mass", "2", "--friction", "0", "--json")
    assert rc == 0
    rec = json.loads(out.out)
    assert rec["latch"]["motor"] == "speed" and rec["latch"]["latch_speed"] == 0.2
    assert rec["unlatch_time"] > 0


def test_stuck_latch_is_an_answer(capsys):
    rc, out = _run(capsys, "--body", "massspring", "--friction", "0.5", "--motor-force",
                   "0.3", "--json")
    assert rc == 0
    rec = json.loads(out.out)
    assert rec["stuck"] is True and "tan(phi - theta0)" in rec["reason"]


def test_rod_example_runs(capsys):
    rc, out = _run(capsys, "--body", "rod", "--segments", "16", "--json")
    assert rc == 0
    rec = json.loads(out.out)
    for key in KEYS:
        assert key in rec
    assert rec["body"] == "rod" and rec["jumped"] is True and rec["stuck"] is False
    assert rec["body_parameters"]["segments"] == 16
    assert rec["prescribed_comparison"]["replayed_force"]["jumped"] is True


def test_rod_stuck_latch_is_an_answer(capsys):
    rc, out = _run(capsys, "--body", "rod", "--segments", "16", "--friction", "0.5",
                   "--motor-force", "0.3", "--json")
    assert rc == 0
    rec = json.loads(out.out)
    assert rec["stuck"] is True and "tan(phi - theta0)" in rec["reason"]


@pytest.mark.parametrize("argv,needle", [
    (["--body", "rod", "--segments", "7"], "segments"),
    (["--body", "rod", "--curvature", "7"], "curvature"),
    (["--latch-mass", "-1"], "latch-mass"),
    (["--latch-speed", "1", "--motor-force", "2"], "latch-speed"),
    (["--modes", "1000"], "modes"),
    (["--body", "massspring", "--beta", "1"], "beta"),
])
def test_bad_input_is_one_line_and_status_2(capsys, argv, needle):
    rc, out = _run(capsys, *argv)
    assert rc == 2
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in out.err
