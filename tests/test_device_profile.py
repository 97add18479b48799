"""The ``[profile]`` section of a device file (issue 12; docs/device.md, docs/profiled.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from lamsa.cli import main
from lamsa.device import Device, DeviceError

BASE = """[strip]
length = "5 cm"
width = "1 cm"
thickness = "0.25 mm"
radius_of_curvature = "30 cm"
modulus = "4 GPa"
density = "1380 kg/m^3"

[latch]
release_time = "1 ms"

[environment]
damping = 0.1
"""


def write(tmp_path: Path, profile: str, name="dev.toml") -> Path:
    p = tmp_path / name
    p.write_text(BASE + "\n[profile]\n" + profile)
    return p


def test_profile_coefficients_reach_the_device_and_predict(tmp_path):
    path = write(tmp_path, "thickness = [-0.3]\ncurvature = [0.2, 0.0, -0.1]\n")
    dev = Device.from_toml(path)
    assert dev.profile.thickness == (-0.3,) and dev.profile.curvature == (0.2, 0.0, -0.1)
    assert dev.to_fields()["thickness_profile"] == [-0.3]
    pred = dev.predict(model="linear")
    # the same strip through lamsa.core.shell.profiled directly: same solver, same numbers
    from lamsa.core.shell.profiled import profiled_jump

    g = dev.groups()
    res = profiled_jump(g["beta"], g["tau"], g["damping"], -1, (-0.3,), (0.2, 0.0, -0.1))
    assert pred.efficiency_percent == pytest.approx(res.efficiency_percent, rel=1e-12)
    assert pred.t_jump_s == pytest.approx(res.t_jump * dev.scales()["time"].to("s").magnitude,
                                          rel=1e-12)


def test_curvature_only_profile_peak_power_scales_with_F0(tmp_path):
    # t = 1: V(T) = (F0_profiled / F0_uniform) V_uniform(T) (docs/profiled.md section 2); the
    # peak power is checked against a finite difference of the profiled Galerkin V^2/2
    path = write(tmp_path, "curvature = [0.3]\n")
    dev = Device.from_toml(path)
    pred = dev.predict(model="linear")
    from lamsa.core.shell.profiled import profiled_release

    g = dev.groups()
    rel = profiled_release(g["beta"], g["tau"], g["damping"], -1, (), (0.3,))
    T = np.linspace(0.0, pred.t_jump_s / dev.scales()["time"].to("s").magnitude, 20001)
    V = rel.com_velocity(T)
    P = np.max(np.gradient(0.5 * V * V, T)) * dev.scales()["power"].to("W").magnitude
    # Galerkin basis (~1e-5) and a 20001-point difference against the series: 1e-3 is ample
    assert pred.peak_power_W == pytest.approx(P, rel=1e-3)


def test_profile_table_csv_normalised(tmp_path):
    X = np.linspace(0.0, 1.0, 201)
    h = 0.25 * (1.0 - 0.3 * np.cos(2 * math.pi * X))  # mm: mean 0.25, b1 = -0.3
    csv = tmp_path / "h.csv"
    csv.write_text("X, thickness_mm\n" + "\n".join(f"{float(x)!r}, {float(v)!r}" for x, v in zip(X, h)))
    dev = Device.from_toml(write(tmp_path, 'thickness = "h.csv"\ncoefficients = 3\n'))
    b = dev.profile.thickness
    # piecewise-linear interpolant of 201 samples projected on the cosines: O(dX^2) = 2.5e-5
    assert b[0] == pytest.approx(-0.3, abs=1e-4)
    assert all(abs(v) < 1e-4 for v in b[1:])


@pytest.mark.parametrize("profile, fragment", [
    ("thickness = [1.2]\n", "must be > 0"),
    ("thickness = [-0.99]\n", "thinnest point"),
    ('thickness = "asym.csv"\n', "symmetric"),
    ("thickness = 0.3\n", "list of cosine coefficients"),
    ('thickness = ["a"]\n', "list of numbers"),
    ("shape = [0.1]\n", "unknown field profile.shape"),
    ("coefficients = 40\n", "profile.coefficients"),
    ('curvature = "missing.csv"\n', "cannot read"),
])
def test_bad_profile_refused_exit_2(tmp_path, capsys, profile, fragment):
    (tmp_path / "asym.csv").write_text("0, 1\n0.5, 1.2\n1, 0.8\n")
    path = write(tmp_path, profile)
    with pytest.raises(DeviceError, match=fragment):
        Device.from_toml(path)
    assert main(["predict", str(path), "--json"]) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_profile_predict_refuses_rod_and_monte_carlo(tmp_path):
    dev = Device.from_toml(write(tmp_path, "thickness = [0.2]\n"))
    with pytest.raises(DeviceError, match="linear"):
        dev.predict(model="nonlinear")
    with pytest.raises(DeviceError, match="Monte Carlo"):
        dev.predict(model="linear", samples=10)


def test_design_starts_from_the_device_profile(tmp_path, capsys):
    path = write(tmp_path, "curvature = [0.1]\n")
    assert main(["design", str(path), "--vary", "curvature_profile", "--coefficients", "1",
                 "--objective", "efficiency", "--model", "linear", "--maxiter", "2",
                 "--popsize", "3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["start"]["curvature_profile"] == [0.1]
    assert d["objective_optimum"] >= d["objective_start"] - 1e-9  # the start is evaluated
