"""lamsa.uncertainty: model choice, the rod through the device layer, Monte Carlo (issue 19)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from lamsa.device import Device, DeviceError
from lamsa.uncertainty import OUTPUT_KEYS, monte_carlo, sample_inputs

PET = dict(length="5 cm", width="1 cm", thickness="0.25 mm", radius_of_curvature="30 cm",
           material="PET", release_time="1 ms", damping=0.1)
# K = l kappa0 = 3 with beta ~ 1 (short flight, so the rod is cheap), tau = 0.049
DEEP = dict(length="5 cm", width="1 cm", thickness="0.1 mm", curvature="60 1/m",
            modulus="0.5 GPa", density="1000 kg/m^3", release_time="6 ms", damping=0.0)


# ------------------------------------------------------------------ model choice
def test_auto_picks_linear_at_small_K():
    p = Device(**PET).predict()
    assert p.model == "linear" and "auto" in p.model_reason
    assert "nonlinear" not in p.predictions
    assert p.groups["curvature_length"] == pytest.approx(0.05 / 0.3, rel=1e-14)


def test_auto_picks_the_rod_at_K3():
    dev = Device(**DEEP)
    assert dev.groups()["curvature_length"] == pytest.approx(3.0, rel=1e-14)
    p = dev.predict()
    assert p.model == "nonlinear" and "rod" in p.model_reason
    nl = p.predictions["nonlinear"]
    assert nl["resolution_converged"]
    # its own error estimates are below 1 % (auto's target)
    for key, err in (("t_jump_s", "t_jump_error_s"), ("efficiency_percent",
                     "efficiency_error_percent"), ("jump_height_m", "jump_height_error_m")):
        assert nl[err] < 0.01 * nl[key], key
    # the top level is the rod's, and the linear answer is there too, with the difference
    assert p.t_jump_s == nl["t_jump_s"] and "linear" in p.predictions
    assert p.predictions["difference_percent"]["efficiency_percent"] > 10  # K = 3: ~30 %
    d = p.to_dict()
    assert d["model"] == "nonlinear" and set(d["predictions"]) >= {"linear", "nonlinear"}


@pytest.mark.slow  # the rod resolves K = 0.2 to 1 % at N = 128-256 (~10-40 s)
def test_small_K_models_agree_within_their_errors():
    # K = 0.2, H = 0 (the rod's flight then has no drag: its height is ballistic too)
    # (beta ~ 1 kept by a 15x stiffer strip; tau = 0.19)
    dev = Device(**dict(DEEP, curvature="4 1/m", modulus="7.5 GPa"))
    p = dev.predict(model="nonlinear")
    lin, nl = p.predictions["linear"], p.predictions["nonlinear"]
    lin_err = lin["model_error_percent"] / 100  # the documented linear-theory error at K
    for key, err in (("t_jump_s", "t_jump_error_s"), ("takeoff_velocity_m_s",
                     "takeoff_velocity_error_m_s"), ("efficiency_percent",
                     "efficiency_error_percent"), ("jump_height_m", "jump_height_error_m")):
        assert abs(lin[key] - nl[key]) <= lin_err * abs(lin[key]) + nl[err], key


def test_linear_forced_at_large_K_warns():
    p = Device(**DEEP).predict(model="linear")
    assert p.model == "linear"
    assert any("linear theory is off" in w for w in p.warnings)


def test_closed_arc_and_no_jump_warn_not_crash():
    # K >= 2 pi: a warning, the linear formal answer, no crash
    p = Device(**dict(DEEP, curvature="140 1/m")).predict()
    assert p.model == "linear" and any("2 pi" in w for w in p.warnings)
    # beta below the threshold: no jump, and why
    heavy = Device(**dict(PET, radius_of_curvature="30 cm", modulus="0.05 GPa")).predict()
    assert heavy.groups["beta"] < 0.5 and not heavy.jumped
    assert any("below the jumping threshold" in w for w in heavy.warnings)
    # a release far slower than the phase boundary
    slow = Device(**dict(PET, release_time="5 s")).predict()
    assert not slow.jumped and any("too slow" in w for w in slow.warnings)
    assert slow.t_jump_s is None and slow.jump_height_m == 0.0


# ------------------------------------------------------------------ Monte Carlo
def test_zero_uncertainty_equals_deterministic():
    dev = Device(**PET)
    p = dev.predict(model="linear", samples=16)
    u = p.uncertainty
    assert u["samples"] == 16 and u["jump_probability"] == 1.0
    for key in OUTPUT_KEYS:
        # identical samples are solved once with jump(): equal up to the rounding of a mean
        assert math.isclose(u[key]["mean"], getattr(p, key), rel_tol=1e-14), key
        assert u[key]["std"] <= 1e-14 * abs(u[key]["mean"]), key


def test_monte_carlo_is_seeded_and_matches_point_solves():
    dev = Device(**dict(PET, modulus="3.8 ± 0.4 GPa", release_time="1 ± 0.1 ms"))
    a = dev.predict(model="linear", samples=40, seed=3).uncertainty
    b = dev.predict(model="linear", samples=40, seed=3).uncertainty
    c = dev.predict(model="linear", samples=40, seed=4).uncertainty
    assert a == b and a["t_jump_s"] != c["t_jump_s"]
    # each sample of the batch kernels equals the deterministic prediction of that device
    summary, per, jumped = monte_carlo(dev, "linear", 40, 3, return_samples=True)
    over, _ = sample_inputs(dev, 40, 3)
    for k in (0, 17, 39):
        one = dev.replace(modulus=f"{float(over['modulus'][k])!r} Pa",
                          release_time=f"{float(over['release_time'][k])!r} s").predict(
                              model="linear")
        # column solver vs jump(): both certified to ~1e-7 relative in T_jump
        assert per["t_jump_s"][k] == pytest.approx(one.t_jump_s, rel=1e-6)
        assert per["efficiency_percent"][k] == pytest.approx(one.efficiency_percent, rel=1e-6)
        assert per["jump_height_m"][k] == pytest.approx(one.jump_height_m, rel=1e-6)
        assert per["stored_energy_J"][k] == pytest.approx(one.stored_energy_J, rel=1e-13)
        # the batch peak power uses 41+ modes and a coarser grid: 2e-3 (measured < 1.3e-3)
        assert per["peak_power_W"][k] == pytest.approx(one.peak_power_W, rel=2e-3)


def test_monte_carlo_standard_error_falls_as_inverse_sqrt_n():
    # gravity alone uncertain: one (tau, H) column serves every sample (cheap).  The spread
    # of the mean over 16 seeds at N = 50, 200, 800 follows N^-1/2.
    dev = Device(**dict(PET, gravity="9.81 ± 1.5 m/s^2"))
    ns = (50, 200, 800)
    spread = []
    for n in ns:
        means = [monte_carlo(dev, "linear", n, seed, peak_power=False)["t_jump_s"]["mean"]
                 for seed in range(16)]
        spread.append(np.std(means, ddof=1))
    slope = np.polyfit(np.log(ns), np.log(spread), 1)[0]
    # 16 seeds: each spread is known to ~18 %, the slope over a factor 16 in N to ~0.12
    assert -0.5 - 0.2 < slope < -0.5 + 0.2, slope
    # and the spread of the mean is the sample std / sqrt(N)
    u = monte_carlo(dev, "linear", 800, 0, peak_power=False)
    assert spread[-1] == pytest.approx(u["t_jump_s"]["std"] / math.sqrt(800), rel=0.5)


def test_uncertainty_object_and_cli(capsys, tmp_path):
    from lamsa.cli import main

    png = tmp_path / "mc.png"
    assert main(["predict", "--length", "5cm", "--width", "1cm", "--thickness", "0.25mm",
                 "--radius", "30cm", "--material", "PET", "--modulus", "3.8 ± 0.3 GPa",
                 "--release-time", "1ms", "--damping", "0.1", "--samples", "60",
                 "--plot", str(png), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    u = out["uncertainty"]
    for key in OUTPUT_KEYS:
        assert set(u[key]) == {"mean", "std", "p05", "p95"}, key
        assert u[key]["p05"] <= u[key]["mean"] <= u[key]["p95"], key
    assert u["samples"] == 60 and u["jump_probability"] == 1.0
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_monte_carlo_through_the_rod():
    dev = Device(**dict(DEEP, modulus="0.5 ± 0.05 GPa"))
    p = dev.predict(model="nonlinear", samples=4)
    u = p.uncertainty
    assert u["model"] == "nonlinear" and u["samples"] == 4
    assert u["t_jump_s"]["p05"] <= u["t_jump_s"]["mean"] <= u["t_jump_s"]["p95"]
    assert u["jump_height_m"]["mean"] > 0


def test_bad_samples():
    dev = Device(**PET)
    with pytest.raises(DeviceError, match="samples"):
        dev.predict(samples=-1)
    with pytest.raises(DeviceError, match="samples"):
        dev.predict(samples=10**9)
    with pytest.raises(DeviceError, match="model"):
        dev.predict(model="quadratic")


# -------------------------------------- the linear Monte Carlo's cost bound (issue 17)

def _instantaneous(damping="0.1 ± 0.02"):
    return Device(length="10 mm", width="2 mm", thickness="0.05 mm",
                  radius_of_curvature="500 mm", modulus="0.5 GPa", density="900 kg/m^3",
                  release_time="0 ms", damping=damping)


def test_linear_monte_carlo_of_an_instantaneous_release_is_refused_before_any_solve():
    # fuzz finding: `predict dev.toml` with release_time "0 ms" and damping "0.1 ± 0.02" ran
    # the default 1000 samples, each distinct H a filtered tau = 0 column solve (~8 s CPU):
    # hours without a bound (--samples 6 took 56 s CPU).  predict_cost now costs the linear
    # Monte Carlo, checked before any solve (the nominal answer included)
    from lamsa.uncertainty import predict_cost

    cost = predict_cost(_instantaneous(), "linear")
    assert cost["samples"] == 1000 and cost["seconds"] == pytest.approx(35_000)
    with pytest.raises(DeviceError, match=r"1000 samples of an instantaneous release .* "
                                          r"estimated at 3.5e\+04 s .* max_cost 7200"):
        _instantaneous().predict(model="linear", max_cost=7200)
    with pytest.raises(DeviceError, match="3 samples .* over the limit max_cost 100 s"):
        _instantaneous().predict(model="linear", samples=3, max_cost=100)
    # no ±: every draw the same device, one deterministic answer, not costed
    assert predict_cost(_instantaneous(damping=0.1), "linear", samples=50)["seconds"] == 0


def test_linear_monte_carlo_cost_counts_the_distinct_columns():
    # the model against a separate count: one column per distinct (tau, H) of the draws,
    # every beta of it at once (column_cost)
    from lamsa.core.shell.efficiency_cost import column_cost
    from lamsa.uncertainty import groups_si, linear_monte_carlo_cost, sample_inputs

    dev = _instantaneous()
    over, _ = sample_inputs(dev, 50, 0)
    g = groups_si(**dev.si(over))
    pairs = {(float(t), float(h)) for t, h in zip(np.broadcast_to(g["tau"], (50,)), g["H"])}
    assert len(pairs) == 50  # H drawn from a normal: all distinct
    assert linear_monte_carlo_cost(g, "exponential") == pytest.approx(
        sum(column_cost(t, h, 1) for t, h in pairs))
    g1 = {k: np.broadcast_to(np.asarray(v, float), (50,)) for k, v in
          groups_si(**_instantaneous(damping=0.1).si()).items()}
    assert linear_monte_carlo_cost(g1, "exponential") == pytest.approx(
        column_cost(0.0, 0.1, 50))


def test_predict_max_cost_refuses_the_linear_monte_carlo(tmp_path, capsys):
    # the command line: one line, before any solve
    from lamsa.cli import main

    dev = tmp_path / "d.toml"
    dev.write_text('[strip]\nlength = "10 mm"\nwidth = "2 mm"\nthickness = "0.05 mm"\n'
                   'radius_of_curvature = "500 mm"\nmodulus = "0.5 GPa"\n'
                   'density = "900 kg/m^3"\n[latch]\nrelease_time = "0 ms"\n'
                   '[environment]\ndamping = "0.1 ± 0.02"\n')
    assert main(["predict", str(dev), "--model", "linear", "--samples", "3",
                 "--max-cost", "100"]) == 2
    err = capsys.readouterr().err
    assert "estimated at 105 s" in err and "--max-cost" in err and len(err.splitlines()) == 1
    assert main(["predict", str(dev), "--model", "linear"]) == 2  # 1000 samples, 7 200 s
    assert "3.5e+04 s" in capsys.readouterr().err
