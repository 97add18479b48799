"""The modelled cost of ``lamsa predict`` on the rod, checked before any solve (issue 17)."""

from __future__ import annotations

import json

import pytest

from lamsa.device import Device, DeviceError

# the device of the fuzz finding (issue 17): with the flags below, beta ~ 871, tau ~ 15.9,
# H = 0, K ~ 0.2 on the rod: the resolution ladder ran with no bound (killed at 120 s)
FUZZ_TOML = """\
[strip]
length = "18.47 mm"
width = "28.46 mm"
thickness = "0.9988 mm"
radius_of_curvature = "11.44 mm"
material = "Mylar"
modulus = "200 GPa"

[latch]
release_time = "20 ms"
protocol = "step"

[environment]
drag_coefficient = "2.225e-309 N s/m^2"
"""
FUZZ_FLAGS = ["--length", "67 mm", "--curvature=3 1/m", "--material", "resilin",
              "--protocol", "exponential", "--decay-rate=0 1/s", "--model=nonlinear"]
FUZZ_OVERRIDES = dict(length="67 mm", curvature="3 1/m", material="resilin",
                      protocol="exponential", decay_rate="0 1/s")
# K = l kappa0 = 3 with beta ~ 1 (short flight), tau = 0.049 (tests/test_uncertainty.py)
DEEP = dict(length="5 cm", width="1 cm", thickness="0.1 mm", curvature="60 1/m",
            modulus="0.5 GPa", density="1000 kg/m^3", release_time="6 ms", damping=0.0)


@pytest.fixture
def no_rod(monkeypatch):
    """Any rod solve fails the test: the refusal must come before it."""
    import lamsa.core.rod as rod

    def forbidden(*a, **k):
        raise AssertionError("the rod ran")

    monkeypatch.setattr(rod, "resolved_jump", forbidden)
    monkeypatch.setattr(rod, "nonlinear_jump", forbidden)


def _fuzz_device(tmp_path):
    path = tmp_path / "d.toml"
    path.write_text(FUZZ_TOML)
    return path, Device.from_toml(path, **FUZZ_OVERRIDES)


def test_resolved_cost_is_the_ladder_of_resolved_jump():
    from lamsa.core import rod, rod_cost

    assert rod_cost.RESOLVED_SEGMENTS == rod.RESOLVED_SEGMENTS
    tau = 15.9
    ladder = rod_cost.resolved_cost(tau)
    assert ladder == pytest.approx(sum(rod_cost.run_cost(n, tau, error_estimate=True)
                                       for n in rod.RESOLVED_SEGMENTS), rel=1e-15)
    # the N = 256 run (with N/2, N/4, N/8) dominates: >= 410 s modelled at any tau, so
    # predict's default is above nonlinear's 300 s (docs/limits.md)
    for t in (1e-4, 1e-3, 0.01, 0.1, 1.0):
        assert rod_cost.resolved_cost(t) > 400


def test_the_fuzz_vector_is_modelled_over_the_default(tmp_path):
    from lamsa.cli._limits import PREDICT_COST_MAX_S
    from lamsa.core.rod_cost import resolved_cost, run_cost
    from lamsa.uncertainty import predict_cost

    _, dev = _fuzz_device(tmp_path)
    g = dev.groups()
    assert g["beta"] == pytest.approx(871, rel=1e-3) and g["tau"] == pytest.approx(15.9,
                                                                                  rel=1e-2)
    c = predict_cost(dev, "nonlinear", 5)
    assert c["model"] == "nonlinear" and c["samples"] == 5
    assert c["ladder_s"] == resolved_cost(g["tau"])
    # every sample at N <= 64 (the dearer of 32 and 64), to its cap
    assert c["monte_carlo_s"] == pytest.approx(5 * run_cost(64, g["tau"]), rel=1e-12)
    assert c["seconds"] == pytest.approx(c["ladder_s"] + c["monte_carlo_s"], rel=1e-15)
    assert 9_000 < c["ladder_s"] < 10_000 and c["seconds"] > PREDICT_COST_MAX_S
    # without --samples: the ladder alone, still over the default
    c0 = predict_cost(dev, "nonlinear", 0)
    assert c0["samples"] == 0 and c0["seconds"] == c0["ladder_s"] > PREDICT_COST_MAX_S
    # auto picks the linear model here (K ~ 0.2), which is not costed (milliseconds)
    assert predict_cost(dev, "auto", 5)["model"] == "linear"
    assert predict_cost(dev, "linear", 5)["seconds"] == 0.0


def test_auto_on_the_rod_is_costed_too(capsys, no_rod):
    from lamsa.cli import main
    from lamsa.uncertainty import predict_cost

    slow = dict(DEEP, release_time="3 s")  # K = 3: auto picks the rod; tau ~ 24.5
    c = predict_cost(Device(**slow))
    assert c["model"] == "nonlinear" and c["tau"] == pytest.approx(24.5, rel=1e-2)
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in slow.items()]
    assert main(["predict", *flags, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "estimated at up to" in err and f"{c['seconds']:.3g} s" in err


@pytest.mark.parametrize("samples", [["--samples=5"], []])
def test_cli_refuses_the_fuzz_vector_before_any_solve(tmp_path, capsys, no_rod, samples):
    from lamsa.cli import main

    path, _ = _fuzz_device(tmp_path)
    rc = main(["predict", str(path), *FUZZ_FLAGS, *samples, "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1
    assert "estimated at up to" in err and "over the limit --max-cost 7200 s" in err
    assert "or raise --max-cost" in err and "Traceback" not in err
    assert ("5 samples at N <= 64" in err) == bool(samples)
    # a larger limit admits it
    from lamsa.uncertainty import check_predict_cost, predict_cost

    check_predict_cost(predict_cost(Device.from_toml(path, **FUZZ_OVERRIDES), "nonlinear",
                                    5 if samples else 0), 20_000, name="--max-cost")
    assert main(["predict", str(path), *FUZZ_FLAGS, "--max-cost", "0"]) == 2
    assert "--max-cost" in capsys.readouterr().err


def test_library_refuses_with_the_same_message(tmp_path, capsys, no_rod):
    from lamsa.cli import main

    path, dev = _fuzz_device(tmp_path)
    with pytest.raises(ValueError, match="estimated at up to") as exc:
        dev.predict(model="nonlinear", samples=5, max_cost=7200)
    assert isinstance(exc.value, DeviceError)
    main(["predict", str(path), *FUZZ_FLAGS, "--samples=5", "--quiet"])
    cli = capsys.readouterr().err.strip().removeprefix("lamsa predict: error: ")
    assert str(exc.value) == cli.replace("--max-cost", "max_cost")
    with pytest.raises(ValueError, match="max_cost"):
        dev.predict(model="nonlinear", max_cost=-1.0)
    with pytest.raises(TypeError, match="max_cost"):
        dev.predict(model="nonlinear", max_cost="7200")


def test_a_normal_rod_prediction_still_answers(capsys):
    from lamsa.cli import main
    from lamsa.cli._limits import PREDICT_COST_MAX_S
    from lamsa.uncertainty import predict_cost

    dev = Device(**DEEP)
    c = predict_cost(dev)
    assert c["model"] == "nonlinear" and c["seconds"] < PREDICT_COST_MAX_S
    # the default rod Monte Carlo (200 samples) of this device is admitted too
    assert predict_cost(Device(**dict(DEEP, modulus="0.5 ± 0.05 GPa")))["seconds"] < \
        PREDICT_COST_MAX_S
    flags = [f"--{k.replace('_', '-')}={v}" for k, v in DEEP.items()]
    assert main(["predict", *flags, "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["model"] == "nonlinear" and out["jumped"]
    assert out["predictions"]["nonlinear"]["resolution_converged"]


def test_resolved_jump_reports_each_resolution():
    from lamsa.core.rod import resolved_jump

    seen = []
    r = resolved_jump(3.0, 1.0, 0.05, segments=(16,), callback=seen.append)
    assert seen == [16] and r.segments_tried == (16,)


def test_explorer_rod_cost_is_bounded():
    # a user typing a slow rod point in the browser: N = 128 at tau = 10 (the explorer's
    # ranges) is modelled at 572 s, over nonlinear's default 300 s: refused naming N
    from lamsa.cli._limits import ROD_RUN_COST_MAX_S
    from lamsa.core.rod_cost import run_cost
    from lamsa.explorer import compute as C

    lo, hi = C.SEGMENTS_RANGE
    assert run_cost(hi, C.ROD_TAU_RANGE[1], flight=False) > ROD_RUN_COST_MAX_S
    with pytest.raises(C.FieldError, match="estimated at up to 572 s") as exc:
        C.check_rod_cost(hi, C.ROD_TAU_RANGE[1])
    assert exc.value.field == "N"
    # N <= 64 over the whole tau range is admitted (76 s modelled at tau = 10)
    for tau in (C.ROD_TAU_RANGE[0], 1.0, C.ROD_TAU_RANGE[1]):
        assert C.check_rod_cost(64, tau) < ROD_RUN_COST_MAX_S


_COSINE_DEVICE = """[strip]
length = "150 mm"
width = "3 mm"
thickness = "0.8566 mm"
curvature = "2 1/m"
material = "natural rubber"

[latch]
release_time = "0.5 ms"
protocol = "cosine"

[environment]
gravity = "0.1 m/s^2"
"""


def test_linear_answer_under_a_cosine_release_is_costed(tmp_path, capsys, monkeypatch):
    # fuzz finding of issue 17: the linear answer under a cosine release runs its converged
    # series (100 001 modes here: beta 1.1e-4, tau 6.4e-5): 192 s wall, 331 s CPU, with
    # --max-cost 1 accepted because only the rod and the Monte Carlo were costed
    from lamsa import uncertainty as U
    from lamsa.cli import main
    from lamsa.core.shell import protocols

    path = tmp_path / "d.toml"
    path.write_text(_COSINE_DEVICE)
    over = {"thickness": "0.25 mm", "curvature": "3 1/m", "gravity": "9.81 m/s^2"}
    cost = U.predict_cost(Device.from_toml(path, **over), "auto")
    # the budget times the modes at the modelled per-mode cost: ~2.5e3 s (measured 331 s CPU)
    assert cost["model"] == "linear" and cost["answer_s"] > 1e3

    def boom(*a, **k):  # the refusal comes before any solve
        raise AssertionError("jump_protocol ran")

    monkeypatch.setattr(protocols, "jump_protocol", boom)
    rc = main(["predict", str(path), "--thickness", "0.25 mm", "--curvature", "3 1/m",
               "--gravity", "9.81 m/s^2", "--max-cost", "1", "--quiet"])
    assert rc == 2 and "linear model's answer" in capsys.readouterr().err
    # the exponential release is milliseconds: not costed
    assert U.linear_protocol_cost({"beta": 10.0, "tau": 0.01, "damping": 0.1},
                                  "exponential") == 0.0


def test_linear_protocol_cost_of_an_instantaneous_release(tmp_path, capsys):
    # a cosine device with release_time 0 is the step (jump(), milliseconds): the cost
    # model must not build the protocol series, which has no truncation bound at tau = 0
    from lamsa.cli import main

    path = tmp_path / "d.toml"
    path.write_text(_COSINE_DEVICE.replace('"0.5 ms"', '"0 ms"'))
    assert main(["predict", str(path), "--max-cost", "1", "--json", "--quiet"]) == 0
    assert json.loads(capsys.readouterr().out)["model"] == "linear"
