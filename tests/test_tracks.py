"""Tracks CSV reading/validation, the triangle amplitude and the simulator (SI sec:experiments)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lamsa.core.freebeam import K1
from lamsa.tracks import (
    COLUMNS,
    TracksError,
    TrackSimulation,
    read_tracks,
    simulate_tracks,
    simulated_amplitude,
    strip_time_scale,
    triangle_amplitude,
    write_tracks,
)

HEADER = ",".join(COLUMNS)
GOOD = ["0.000,0,0,0.5,0.2,1,0", "0.001,0,0,0.5,0.21,1,0", "0.002,0,0,0.5,0.22,1,0"]


def _write(tmp_path, lines, name="t.csv"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


def test_paper_triangle_level_ends():
    """Level ends: d_x = x_right - x_left, d_z = z_mid - z_left as in SI fig:triangle."""
    a, dx, dz = triangle_amplitude(0.0, 1.0, 0.03, 1.02, 0.06, 1.0)
    assert dx == pytest.approx(0.06, rel=1e-14) and dz == pytest.approx(0.02, rel=1e-12)
    assert a == pytest.approx(0.02 / 0.06**2, rel=1e-12)  # rounding of the inputs


@settings(max_examples=60, deadline=None)
@given(psi=st.floats(-3.1, 3.1), cx=st.floats(-1, 1), cz=st.floats(-1, 1),
       sag=st.floats(-0.02, 0.02))
def test_amplitude_invariant_under_rigid_motion(psi, cx, cz, sag):
    pts = np.array([[-0.03, 0.0], [0.001, sag], [0.03, 0.0005]])
    a0 = triangle_amplitude(*pts.ravel())[0]
    R = np.array([[math.cos(psi), -math.sin(psi)], [math.sin(psi), math.cos(psi)]])
    moved = pts @ R.T + np.array([cx, cz])
    # rounding of coordinates ~1 m in size, relative to sizes 0.03 m: ~1e-13
    assert triangle_amplitude(*moved.ravel())[0] == pytest.approx(a0, rel=1e-9, abs=1e-9)


def test_time_scale_of_paper_strip():
    rho, h, ell, E = 1.4e3, 0.3e-3, 6.7e-2, 2.3e9
    ts = strip_time_scale(ell, h, rho, E)
    assert ts == pytest.approx(ell**2 / h * math.sqrt(12 * rho / E), rel=1e-14)  # I = h^3/12
    assert ts == pytest.approx(0.04044, abs=1e-5)  # 40.4 ms, rounded by hand
    with pytest.raises(ValueError, match="thickness must be > 0"):
        strip_time_scale(ell, 0.0, rho, E)


@pytest.mark.parametrize("kw", [dict(), dict(kappa0=30.0, phase=1.0, t0=0.37),
                                dict(H=0.0, spin=-5.0, velocity=(2.0, 3.0)),
                                dict(H=8.0, mode3=0.05, amplitude=-0.3)])
def test_simulated_amplitude_is_closed_form(kw):
    sim = TrackSimulation(**kw)
    tr = simulate_tracks(sim)
    # rigid motion and rotation leave a(t) exact up to rounding of O(1 m) coordinates
    np.testing.assert_allclose(tr.amplitude(), simulated_amplitude(sim), rtol=1e-12, atol=1e-12)
    a, dx, dz = triangle_amplitude(tr.x_left, tr.z_left, tr.x_mid, tr.z_mid, tr.x_right, tr.z_right)
    np.testing.assert_allclose(dx, sim.length, rtol=1e-13)  # linear kinematics: chord = l


def test_simulated_amplitude_solves_mode_equation():
    """Independent check: a'' + (H/t_s) a' + (k1^4/t_s^2)(a - a_eq) = 0 (finite differences)."""
    sim = TrackSimulation(H=3.0, fps=200000.0, duration=0.02)
    t = sim.times()
    a = simulated_amplitude(sim, t)
    dt = t[1] - t[0]
    d1 = (a[2:] - a[:-2]) / (2 * dt)
    d2 = (a[2:] - 2 * a[1:-1] + a[:-2]) / dt**2
    lhs = d2 + sim.H / sim.t_s * d1 + K1**4 / sim.t_s**2 * (a[1:-1] + sim.curvature / 8)
    scale = K1**4 / sim.t_s**2 * np.max(np.abs(a + sim.curvature / 8))
    # central differences: relative error (omega dt)^2/12 ~ 1e-6
    assert np.max(np.abs(lhs)) < 3e-6 * scale


def test_gravity_moves_only_the_centre_of_mass():
    sim = TrackSimulation(H=0.0, spin=0.0, amplitude=0.0, velocity=(0.0, 1.0))
    tr = simulate_tracks(sim)
    zc = (tr.z_left + tr.z_right) / 2
    np.testing.assert_allclose(zc - zc[0], tr.t - 0.5 * 9.81 * tr.t**2, atol=1e-14)  # ballistic
    np.testing.assert_allclose(tr.amplitude(), -sim.curvature / 8, rtol=1e-12)


def test_round_trip_is_exact(tmp_path):
    tr = simulate_tracks(TrackSimulation(noise=1e-4, seed=3))
    p = write_tracks(tmp_path / "s.csv", tr)
    back = read_tracks(p)
    for c in COLUMNS:
        np.testing.assert_array_equal(getattr(back, c), getattr(tr, c))  # repr round trip
    assert back.comments[0].startswith("SIMULATED")


def test_columns_any_order_extra_columns_comments(tmp_path):
    lines = ["# a comment", "", "frame,z_right,x_right,z_mid,x_mid,z_left,x_left,t",
             "1,0,1,0.2,0.5,0,0,0.0", "# mid comment", "2,0,1,0.3,0.5,0,0,0.1"]
    tr = read_tracks(_write(tmp_path, lines))
    np.testing.assert_array_equal(tr.t, [0.0, 0.1])
    np.testing.assert_array_equal(tr.z_mid, [0.2, 0.3])


@pytest.mark.parametrize("lines, match", [
    ([], "no header"),
    (["# only a comment"], "no header"),
    ([HEADER], "no data rows"),
    (["t,x_left,z_left,x_mid,z_mid,x_right", *GOOD], r"line 1: header lacks column\(s\) z_right"),
    ([HEADER + ",t", *GOOD], "line 1: column 't' appears twice"),
    ([HEADER, GOOD[0], "0.001,0,0,0.5,abc,1,0"], "line 3: column 'z_mid': not a number: 'abc'"),
    ([HEADER, GOOD[0], "0.001,0,0,nan,0.2,1,0"], "line 3: NaN in column 'x_mid'"),
    ([HEADER, GOOD[0], "0.001,0,0,0.5,,1,0"], "line 3: empty cell in column 'z_mid'"),
    ([HEADER, GOOD[0], "0.001,0,0,inf,0.2,1,0"], "line 3: infinite value in column 'x_mid'"),
    ([HEADER, GOOD[0], "0.001,0,0,0.5,0.2,1"], "line 3: expected 7 fields"),
    (["# c", HEADER, GOOD[0], GOOD[1], GOOD[1]], r"line 5: time t=0.001 is not greater than t=0.001 "
                                                 r"on line 4"),
    ([HEADER, GOOD[1], GOOD[0]], "line 3: time t=0.0 is not greater"),
])
def test_bad_files_name_the_line(tmp_path, lines, match):
    with pytest.raises(TracksError, match=match):
        read_tracks(_write(tmp_path, lines))


def test_missing_file(tmp_path):
    with pytest.raises(TracksError, match="cannot read"):
        read_tracks(tmp_path / "nope.csv")


@pytest.mark.parametrize("kw, match", [
    (dict(H=2 * K1**2), "H must be < 2 k"), (dict(H=-1.0), "H must be >= 0"),
    (dict(noise=-1e-3), "noise must be >= 0"), (dict(kappa0=0.0), "kappa0 must be nonzero"),
    (dict(fps=0.0), "fps must be > 0"), (dict(fps=10.0, duration=0.01), "at least two frames"),
])
def test_simulation_validation(kw, match):
    with pytest.raises(ValueError, match=match):
        TrackSimulation(**kw)
