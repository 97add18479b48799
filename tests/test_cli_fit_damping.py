"""``lamsa simulate-tracks`` and ``lamsa fit-damping`` in-process (SI sec:experiments)."""

import json

import pytest

from lamsa.cli import main
from lamsa.tracks import COLUMNS

MAT = ["--length", "6.7e-2", "--thickness", "0.3e-3", "--density", "1.4e3", "--modulus", "2.3e9"]
HEADER = ",".join(COLUMNS)


@pytest.fixture
def clean_csv(tmp_path, capsys):
    p = tmp_path / "clean.csv"
    assert main(["simulate-tracks", "-o", str(p)]) == 0
    capsys.readouterr()
    return p


def test_fit_clean_json(clean_csv, capsys):
    assert main(["fit-damping", str(clean_csv), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("H", "H_stderr", "decay_rate", "frequency_hz", "omega_1", "residual_rms",
                "n_samples"):
        assert key in out
    assert "H_from_time_scale" not in out
    assert out["H"] == pytest.approx(2.0, abs=1e-6)  # clean data, exact model form
    assert out["n_samples"] == 201


def test_fit_with_materials(clean_csv, capsys, tmp_path):
    png = tmp_path / "fit.png"
    assert main(["fit-damping", str(clean_csv), "--json", "--plot", str(png), *MAT]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["H_from_time_scale"] == pytest.approx(2.0, abs=1e-6)
    assert out["time_scale"] == pytest.approx(0.04044, abs=1e-5)  # 40.4 ms by hand
    assert png.stat().st_size > 1000 and cap.err == ""


def test_text_output_and_warning(tmp_path, capsys):
    p = tmp_path / "n.csv"
    assert main(["simulate-tracks", "-o", str(p), "--noise", "1e-5", "--seed", "4",
                 "--damping", "1.5"]) == 0
    capsys.readouterr()
    mat = MAT[:-1] + ["4.6e9"]  # E doubled: t_s too small by sqrt(2)
    assert main(["fit-damping", str(p), *mat]) == 0
    cap = capsys.readouterr()
    assert "H " in cap.out and "H from t_s" in cap.out
    assert "warning: the two estimates of H disagree" in cap.err


def _bad(tmp_path, lines):
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


GOOD = [f"{i * 5e-4!r},0,0,0.03,0.005,0.06,0" for i in range(3)]


@pytest.mark.parametrize("lines, match", [
    (["t,x_left,z_left,x_mid,z_mid,x_right", *GOOD], "line 1: header lacks column(s) z_right"),
    ([HEADER, GOOD[0], "0.001,0,0,0.03,oops,0.06,0"], "line 3: column 'z_mid': not a number"),
    ([HEADER, GOOD[0], "0.001,0,nan,0.03,0.005,0.06,0"], "line 3: NaN in column 'z_left'"),
    ([HEADER, GOOD[0], GOOD[1], GOOD[0]], "line 4: time t=0.0 is not greater than"),
    ([HEADER, GOOD[0], GOOD[1], GOOD[1]], "line 4: time t=0.0005 is not greater than"),
    ([HEADER], "no data rows"),
])
def test_bad_files_exit_2(tmp_path, capsys, lines, match):
    assert main(["fit-damping", str(_bad(tmp_path, lines))]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert cap.err.count("\n") == 1 and match in cap.err and "Traceback" not in cap.err


@pytest.mark.parametrize("args, match", [
    (["--duration", "0.005"], "fewer than one oscillation period"),
    (["--amplitude", "0", "--noise", "1e-4"], "no oscillation"),
    (["--amplitude", "0"], "no oscillation: it is constant"),
    (["--fps", "2000", "--duration", "0.003"], "too few samples"),
])
def test_unfittable_records_exit_2(tmp_path, capsys, args, match):
    p = tmp_path / "u.csv"
    assert main(["simulate-tracks", "-o", str(p), *args]) == 0
    capsys.readouterr()
    assert main(["fit-damping", str(p)]) == 2
    cap = capsys.readouterr()
    assert cap.err.count("\n") == 1 and match in cap.err


def test_user_errors_exit_2(tmp_path, capsys, clean_csv):
    assert main(["fit-damping", str(tmp_path / "missing.csv")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main(["fit-damping", str(clean_csv), "--length", "0.067"]) == 2
    assert "material constants go together" in capsys.readouterr().err
    assert main(["simulate-tracks", "-o", str(tmp_path / "x.csv"), "--damping", "100"]) == 2
    assert "H must be < 2 k^2" in capsys.readouterr().err
    assert main(["simulate-tracks", "-o", str(tmp_path / "no" / "x.csv")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_airborne_figure_quick(tmp_path):
    from lamsa.figures import registry

    fig = registry()["si_airborne_fit"]
    paths = fig.make(tmp_path, True)
    assert len(paths) == 1 and paths[0].stat().st_size > 10000
