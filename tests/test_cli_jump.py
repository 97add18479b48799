"""The `lamsa jump`, `plot-release` and `reproduce` commands (CLI contract of the first issue)."""

import json

import pytest

from lamsa.cli import main

JUMP_KEYS = {
    "beta", "tau", "damping", "latch_force", "stored_energy", "jumped", "t_jump",
    "efficiency_percent", "takeoff_velocity", "n_modes", "margin",
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_jump_json_contract(capsys):
    code, out, err = run(capsys, "jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--json")
    assert code == 0
    rec = json.loads(out)
    assert JUMP_KEYS <= set(rec)
    assert rec["jumped"] is True and rec["t_jump"] == pytest.approx(0.142919, rel=1e-5)
    assert rec["latch_force"] == pytest.approx(-6 + 5 / 80)
    assert rec["paper_truncation"]["n_modes"] == 8


def test_jump_no_jump_json(capsys):
    code, out, _ = run(capsys, "jump", "--beta", "1", "--tau", "3", "--damping", "0", "--json")
    rec = json.loads(out)
    assert code == 0 and rec["jumped"] is False
    assert rec["t_jump"] is None and rec["efficiency_percent"] == 0


def test_jump_table_and_options(capsys):
    code, out, _ = run(capsys, "jump", "--beta", "2", "--tau", "0.05", "--damping", "1",
                       "--curvature-sign", "1", "--modes", "50")
    assert code == 0 and "latch force" in out and "50 (fixed)" in out


@pytest.mark.parametrize(
    "argv,fragment",
    [
        # ranges from lamsa.core.limits (docs/limits.md), checked while parsing
        (["--beta", "0", "--tau", "1", "--damping", "1"], "--beta: 0 is outside the allowed"),
        (["--beta", "-2", "--tau", "1", "--damping", "1"], "--beta: -2 is outside"),
        (["--beta", "1", "--tau", "-1", "--damping", "1"], "--tau: -1 is outside"),
        (["--beta", "1", "--tau", "1", "--damping", "-1"], "--damping: -1 is outside"),
        (["--beta", "nan", "--tau", "1", "--damping", "1"], "--beta: nan is not a finite"),
        (["--beta", "1", "--tau", "inf", "--damping", "1"], "--tau: inf is outside"),
        (["--beta", "1", "--tau", "1", "--damping", "1", "--modes", "fast"], "--modes"),
        (["--beta", "1", "--tau", "1", "--damping", "1", "--modes", "0"], "--modes"),
        (["--beta", "1", "--tau", "0", "--damping", "1", "--modes", "paper"], "tau > 0"),
    ],
)
def test_jump_bad_input_exit_2_one_line(capsys, argv, fragment):
    code, out, err = run(capsys, "jump", *argv)
    assert code == 2
    assert fragment in err and "Traceback" not in err
    assert len([line for line in err.splitlines() if "error" in line]) == 1


def test_plot_release_writes_png(tmp_path, capsys):
    path = tmp_path / "r.png"
    code, out, _ = run(capsys, "plot-release", "--beta", "10", "--tau", "0.05", "--damping", "0.1",
                       "-o", str(path))
    assert code == 0 and path.stat().st_size > 10_000


def test_plot_release_bad_suffix(tmp_path, capsys):
    code, _, err = run(capsys, "plot-release", "--beta", "10", "--tau", "0.05", "--damping", "0.1",
                       "-o", str(tmp_path / "r.txt"))
    assert code == 2 and ".png" in err


def test_reproduce_lists_and_writes_release_figure(tmp_path, capsys):
    code, out, _ = run(capsys, "reproduce", "--list", "-o", str(tmp_path))
    assert code == 0 and "release_beta10_tau0.01_H0.1" in out
    code, out, _ = run(capsys, "reproduce", "--quick", "--only", "release_beta10_tau0.01_H0.1",
                       "-o", str(tmp_path))
    assert code == 0 and (tmp_path / "release_beta10_tau0.01_H0.1.png").exists()
    code, _, err = run(capsys, "reproduce", "--only", "nope", "-o", str(tmp_path / "new"))
    assert code == 2 and "unknown figure" in err


@pytest.mark.parametrize(
    "text,fragment",
    [
        ("1:0:3", "empty or inverted range"),
        ("0:1:3:log", "a log axis needs values > 0"),
        ("1:2:0", "N must be an integer >= 1"),
        ("1:2:x", "N must be an integer >= 1"),
        ("a,b", "not a number"),
        ("1:2:3:lin", "expected A:B:N"),
    ],
)
def test_parse_axis_keeps_its_specific_message(text, fragment):
    from lamsa.cli._common import UserError, parse_axis

    with pytest.raises(UserError, match=fragment):
        parse_axis("tau", text)


def test_cli_jump_warns_about_a_heavy_shell(capsys):
    from lamsa.cli import main

    assert main(["jump", "--beta", "1e-3", "--tau", "1e-3", "--damping", "0", "--json"]) == 0
    out, err = capsys.readouterr()
    rec = json.loads(out)
    assert len(rec["warnings"]) == 2 and err.count("warning:") == 2
    assert main(["jump", "--beta", "10", "--tau", "0.01", "--damping", "0.1", "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["warnings"] == [] and "warning" not in err
