"""``lamsa massspring`` (SI "Simplified 1D mass-spring system")."""

import json

import pytest

from lamsa.cli import main
from lamsa.core import release as R
from lamsa.core.massspring import MassSpringParams, jump

KEYS = {"protocol", "beta", "gamma", "mu", "tau", "jumped", "t_jump", "velocity"}


@pytest.mark.parametrize("protocol", ["exponential", "linear", "cosine"])
def test_json_keys_and_values(protocol, capsys):
    rc = main(["massspring", "--protocol", protocol, "--beta", "5", "--gamma", "0.1",
               "--mu", "0.1", "--tau", "0.8", "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == KEYS
    ref = jump(MassSpringParams(5, 0.1, 0.1), R.get_protocol(protocol, 0.8))
    assert out["jumped"] is True
    assert out["t_jump"] == pytest.approx(ref.T_jump, rel=1e-15)  # same computation
    assert out["velocity"] == pytest.approx(ref.velocity, rel=1e-15)


def test_json_null_when_no_jump(capsys):
    assert main(["massspring", "--beta", "2", "--tau", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["jumped"] is False and out["t_jump"] is None and out["velocity"] is None


def test_text_output(capsys):
    assert main(["massspring", "--beta", "10", "--tau", "0.5", "--protocol", "linear"]) == 0
    assert "jumps at T_jump" in capsys.readouterr().out


@pytest.mark.parametrize("argv,match", [
    (["--beta", "-1", "--tau", "1"], "--beta: -1 is outside the allowed range"),
    (["--beta", "5", "--tau", "-1"], "--tau: -1 is outside the allowed range"),
    (["--beta", "5", "--tau", "1", "--gamma", "-0.1"], "--gamma: -0.1 is outside"),
])
def test_bad_input_is_one_line_exit_2(argv, match, capsys):
    assert main(["massspring", *argv]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_unknown_protocol_exit_2(capsys):
    # argparse usage errors: main() returns argparse's status 2 (no SystemExit, no traceback)
    assert main(["massspring", "--beta", "5", "--tau", "1", "--protocol", "quadratic"]) == 2


# ---------------------------------------------------------- fuzz findings (issue 17)
def _run_cli(argv, timeout=30):
    """``lamsa massspring`` as a real process, killed after ``timeout`` s (the hangs were
    minutes; a cold start with imports is ~1-3 s, more under load)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    return subprocess.run([sys.executable, "-m", "lamsa.cli", "massspring", *argv],
                          capture_output=True, text=True, timeout=timeout, env=env)


@pytest.mark.parametrize("argv", [
    ["--beta", "1e6", "--gamma", "1e6", "--tau", "1.549e-05"],
    ["--protocol", "cosine", "--beta", "15", "--gamma", "2.792e5", "--tau", "15"],
    ["--beta", "599", "--gamma", "599", "--tau", "0"],
    ["--beta", "802", "--gamma", "802", "--tau", "0"],
])
def test_heavy_damping_answers_never_at_once(argv):
    # hung (first two) or exited 1 "undecided ... T_max = 2000" (last two) before
    p = _run_cli([*argv, "--json"])
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["jumped"] is False and "Traceback" not in p.stderr


@pytest.mark.parametrize("tau", ["2.2250738585e-313", "1e-300", "9e-6"])
def test_subnormal_or_tiny_tau_refused_with_range(tau):
    # 2.2250738585e-313 hung (1/tau overflows); now refused while parsing
    p = _run_cli(["--beta", "1", "--tau", tau])
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "--tau" in p.stderr and "0 or [1e-05, 1000]" in p.stderr
    assert p.stderr.strip().count("\n") == 0


@pytest.mark.parametrize("argv", [
    ["--beta", "176992.5", "--gamma", "1.4537", "--tau", "310.04"],
    ["--beta", "437888.9", "--gamma", "0.01934", "--mu", "0", "--tau", "145.1",
     "--method", "closed_form"],
])
def test_slow_release_small_margin_answers(argv):
    # ran > 20 s (minutes) before: the scan's |Z1''| bound used sup |F| = 1 for ever, now
    # the sup over each interval (F decays); fuzz findings of issue 17
    p = _run_cli(argv)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr


def test_closed_form_exponential_late_times_answer():
    # e^{-omega_0e T} of SI eq:solexp overflowed for Gamma T/2 > 709 (nan, then a hang)
    p = _run_cli(["--beta", "2951.36", "--gamma", "0.94707", "--mu", "0", "--tau", "347.46",
                  "--method", "closed_form"])
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr


@pytest.mark.parametrize("gamma", ["0.1", "1"])
def test_slow_release_numerical_fuzz_finding_answers(gamma):
    # fuzz finding (issue 17): 7.5-23 s with no bound before (DOP853 to T ~ 7e3); now the
    # monotone-release bound answers at once (Z_inf < 0); 60 s: a generous subprocess limit
    p = _run_cli(["--beta", "1e-6", "--gamma", gamma, "--tau", "1e3", "--method", "numerical",
                  "--json"], timeout=60)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["jumped"] is False
