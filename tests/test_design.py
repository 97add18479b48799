"""The profile designer (issue 12; docs/design.md): its optimisation core on a closed-form
problem, and one small design run that must never return an infeasible design."""

from __future__ import annotations

import numpy as np
import pytest

from lamsa.designer import design_profile, optimise


def test_optimise_finds_closed_form_constrained_optimum():
    # max -(x - 0.8)^2 - (y + 0.2)^2 on [-1, 1]^2 with x <= 0.5: optimum (0.5, -0.2), value -0.09
    seen = []

    def f(x):
        seen.append(x.copy())
        return -((x[0] - 0.8) ** 2) - (x[1] + 0.2) ** 2

    x, fx, n = optimise(f, [(-1, 1), (-1, 1)], lambda x: x[0] <= 0.5, seed=1)
    # Nelder-Mead polish to xatol 1e-4 on a constraint kink: 2e-3 leaves room for the kink
    assert x[0] == pytest.approx(0.5, abs=2e-3) and x[1] == pytest.approx(-0.2, abs=2e-3)
    assert fx == pytest.approx(-0.09, abs=2e-3)
    assert x[0] <= 0.5  # never infeasible
    assert all(p[0] <= 0.5 for p in seen)  # infeasible points are never even evaluated


def test_optimise_multimodal_global_stage():
    # two peaks, the higher one narrow and far from the start: the global stage must find it
    def f(x):
        return np.exp(-((x[0] + 0.7) ** 2) / 0.01) * 2.0 + np.exp(-((x[0] - 0.5) ** 2) / 0.1)

    x, fx, _ = optimise(f, [(-1, 1)], x_start=[0.5], seed=0)
    assert x[0] == pytest.approx(-0.7, abs=1e-3) and fx == pytest.approx(2.0, rel=1e-5)


def test_design_profile_curvature_only_never_worse_and_feasible():
    res = design_profile(10.0, 0.2, 0.1, n_thickness=0, n_curvature=1, maxiter=3, popsize=4)
    assert res.objective >= res.objective_start - 1e-9  # the start (uniform) is evaluated
    assert res.curvature_profile and not res.thickness_profile
    assert np.all(np.abs(res.x) <= 0.5)


def test_optimise_never_returns_a_too_thin_profile():
    # surrogate objective (cheap) whose unconstrained optimum b = 0.9 is too thin (t_min = 0.1):
    # the constrained optimum is t_min = 0.5, b = 0.5, on the constraint
    from lamsa.core.shell.profiled import Profile

    def feasible(x):
        return Profile((float(x[0]),)).min_thickness >= 0.5

    x, fx, _ = optimise(lambda x: -((x[0] - 0.9) ** 2), [(-0.95, 0.95)], feasible, seed=2)
    assert Profile((float(x[0]),)).min_thickness >= 0.5
    assert x[0] == pytest.approx(0.5, abs=2e-3)  # the kink of the constraint: see above


# ------------------------------------------------------------------ the physical designer
import json  # noqa: E402
from pathlib import Path  # noqa: E402

import lamsa  # noqa: E402
from lamsa.designer import design_figure_data, parse_bounds, parse_constraint  # noqa: E402
from lamsa.device import Device  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PET = dict(length="5 cm", width="1 cm", thickness="0.25 mm", radius_of_curvature="30 cm",
           modulus="4 GPa", density="1380 kg/m^3", release_time="1 ms", damping=0.1)


def _EI_mu(h=0.25e-3, w=0.01, E=4e9, rho=1380.0):
    return E * w * h**3 / 12, rho * w * h


def test_design_radius_under_latch_force_limit_closed_form():
    # With a uniform strip F0 = -6 + 5/(8 beta) (SI eq:discont_3rd_deriv, arch), so the latch
    # force |F0| EI kappa0/l = 6 EI/(R l) - 5 mu g l/8 decreases with the radius R, and the
    # height (~ kappa0^2) grows as R falls: the optimum sits on the limit, at
    # R* = 6 EI / (l (F + 5 mu g l/8)).
    EI, mu = _EI_mu()
    l, g = 0.05, 9.81
    R_star = 0.2
    F = 6 * EI / (R_star * l) - 5 * mu * g * l / 8
    res = lamsa.design(Device(**PET), "jump_height", ("radius",), bounds={"radius": ("5 cm", "60 cm")},
                       constraints=[f"latch_force<={F!r} N"], model="linear", maxiter=6,
                       popsize=5)
    R = res.optimum["radius_m"]
    # the polish stops within xatol = 1e-4 (in ln R) of a kink of the objective (the
    # constraint): 1e-3 relative leaves room for it
    assert R == pytest.approx(R_star, rel=1e-3)
    assert R >= R_star * (1 - 1e-12)  # never on the infeasible side
    assert abs(res.answer_optimum["latch_force_N"]) <= F
    assert any(a.startswith("latch_force") for a in res.active_constraints)
    assert res.objective_optimum > res.objective_start and res.gain > 0
    # independent check of the constraint through the device layer (jump() + units)
    pred = res.optimal_device.predict(model="linear")
    assert pred.latch_force_N <= F * (1 + 1e-12)  # same formula by another path: rounding
    assert pred.jump_height_m == pytest.approx(res.objective_optimum, rel=1e-6)  # 2 solvers


def test_design_fixed_mass_and_energy_never_violated():
    d = Device(**PET)
    m0 = 1380 * 0.01 * 0.25e-3 * 0.05
    res = lamsa.design(d, "jump_height", "thickness,length,radius",
                       constraints=["mass", "energy<=2e-5 J"], model="linear", maxiter=4,
                       popsize=4)
    opt = res.answer_optimum
    # the mass is eliminated exactly (thickness = m/(rho w l)): rounding only
    assert opt["mass_kg"] == pytest.approx(m0, rel=1e-12)
    assert opt["stored_energy_J"] <= 2e-5
    assert res.objective_optimum >= res.objective_start  # the start is feasible and evaluated
    # every candidate the search kept is feasible: re-evaluate the optimum from its device
    pred = res.optimal_device.predict(model="linear")
    assert pred.stored_energy_J <= 2e-5 * (1 + 1e-12)  # another path to the same formula


def test_design_thickness_profile_respects_thinnest_point():
    d = Device(**dict(PET, radius_of_curvature="10 cm"))
    res = lamsa.design(d, "efficiency", ("thickness_profile",), constraints=["thickness>=0.2mm"],
                       n_coefficients=1, bounds={"thickness_profile": (-0.6, 0.6)},
                       model="linear", maxiter=3, popsize=4)
    b = res.optimum["thickness_profile"]
    from lamsa.core.shell.profiled import Profile

    assert 0.25e-3 * Profile(tuple(b)).min_thickness >= 0.2e-3
    assert res.answer_optimum["min_thickness_m"] >= 0.2e-3
    assert res.objective_optimum >= res.objective_start - 1e-9
    data = design_figure_data(res)
    for key in ("start", "optimum"):
        o = data[key]["outline"]
        # drawn to scale: the centre line spans about the chord of a 5 cm arc, faces 2 h/2 apart
        assert 0.045 < o["x"][-1] - o["x"][0] < 0.05
        assert np.all(np.isfinite(data[key]["objective_vs_release_time"])
                      | np.isnan(data[key]["objective_vs_release_time"]))
        assert data[key]["reaction"]["R_N"].size == data[key]["reaction"]["t_s"].size


@pytest.mark.parametrize("text, fragment", [
    ("latch_force<=2", "quantity in N"), ("latch_force>=2N", "'<='"), ("energy<=5 m", "J"),
    ("speed<=1m/s", "unknown quantity"), ("thickness>=-1mm", "> 0"), ("energy", "limit"),
])
def test_parse_constraint_refuses(text, fragment):
    with pytest.raises(ValueError, match=fragment):
        parse_constraint(text)


def test_parse_constraint_and_bounds_units():
    c = parse_constraint("energy<=5mJ")
    assert (c.name, c.op, c.value) == ("energy", "<=", pytest.approx(5e-3, rel=1e-15))
    assert parse_constraint("latch_force<=2N").value == 2.0
    assert parse_constraint("mass").value is None
    b = parse_bounds("thickness=0.1mm:0.5mm,thickness_profile=-0.4:0.4")
    assert b["thickness"] == (pytest.approx(1e-4), pytest.approx(5e-4))
    assert b["thickness_profile"] == (-0.4, 0.4)
    assert parse_bounds(b) == b  # SI numbers pass through (lamsa.design re-reads its bounds)
    for bad in ("thickness=1:2", "radius=5cm", "length=2cm:1cm", "foo=1:2"):
        with pytest.raises(ValueError):
            parse_bounds(bad)


def test_cli_design_json_and_plot(tmp_path, capsys):
    from lamsa.cli import main

    out = tmp_path / "design.png"
    assert main(["design", str(EXAMPLES / "pet_strip.toml"), "--objective", "efficiency",
                 "--vary", "radius,release_time", "--constraint", "latch_force<=0.04N",
                 "--bounds", "release_time=0.5ms:2ms", "--bounds", "radius=15cm:60cm",
                 "--model", "linear", "--maxiter", "3", "--popsize", "4", "--json",
                 "--plot", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("objective", "model", "optimum", "start", "objective_optimum", "objective_start",
                "gain", "active_constraints", "sensitivity", "constraints", "bounds",
                "optimal_device", "answers"):
        assert key in d, key
    assert d["objective"] == "efficiency" and d["model"] == "linear"
    assert set(d["sensitivity"]) == {"d_objective_d_ln_radius", "d_objective_d_ln_release_time"}
    assert d["bounds"]["release_time"] == [pytest.approx(5e-4), pytest.approx(2e-3)]
    assert 5e-4 <= d["optimum"]["release_time_s"] <= 2e-3
    assert abs(d["answers"]["optimum"]["latch_force_N"]) <= 0.04
    assert out.stat().st_size > 1000


@pytest.mark.parametrize("extra, fragment", [
    (["--vary", "width"], "--vary"), (["--constraint", "latch_force<=2kg"], "N"),
    (["--bounds", "radius=1:2"], "radius"), (["--maxiter", "0"], "--maxiter"),
    (["--threads", "0"], "--threads"), (["--threads", "two"], "--threads"),
    (["--plot", "x.txt"], "--plot"), (["--objective", "speed"], "invalid choice"),
])
def test_cli_design_bad_input_exit_2(extra, fragment, capsys):
    from lamsa.cli import main

    with pytest.raises(SystemExit) as e:
        rc = main(["design", str(EXAMPLES / "pet_strip.toml"), *extra])
        raise SystemExit(rc)
    assert e.value.code == 2
    assert fragment in capsys.readouterr().err


@pytest.mark.slow
def test_design_nonlinear_rod_respects_constraints():
    # the rod path (spring-steel example, K = 1.24: auto chooses the rod) at a coarse N
    dev = Device.from_toml(EXAMPLES / "spring_steel_strip.toml")
    start = dev.si()
    res = lamsa.design(dev, "efficiency", ("release_time",), model="auto", rod_segments=16,
                       constraints=["energy<=1J"], maxiter=2, popsize=3)
    assert res.model == "nonlinear" and "linear theory" in res.model_reason
    assert res.answer_optimum["stored_energy_J"] <= 1.0
    assert res.objective_optimum >= res.objective_start - 1e-9
    assert res.optimum["length_m"] == pytest.approx(float(start["length"]), rel=1e-15)
    data = design_figure_data(res)
    assert data["optimum"]["reaction"]["R_N"].size > 10


def test_one_blas_thread_reaches_scipys_openblas():
    # scipy.linalg brings its own OpenBLAS, imported lazily by the profiled model: the limit
    # must cover it (it did not: a design evaluation cost 220 ms CPU instead of 24 ms)
    threadpoolctl = pytest.importorskip("threadpoolctl")
    from lamsa.designer import _one_blas_thread

    with _one_blas_thread():
        import scipy.linalg  # noqa: F401

        blas = [i for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]
        assert blas and all(i["num_threads"] == 1 for i in blas)


# ------------------------------------------------------------ batched evaluations (issue 12)
def _same(r1, r2):
    # bit for bit: json writes every float as its shortest round-trip repr (NaN as NaN)
    return (json.dumps(r1.to_dict(), sort_keys=True, default=str)
            == json.dumps(r2.to_dict(), sort_keys=True, default=str))


def test_optimise_batch_sees_generations_in_order_and_changes_nothing():
    def f(x):
        return -((x[0] - 0.3) ** 2) - 2 * (x[1] + 0.1) ** 2

    sizes = []

    def batch(xs):
        sizes.append(len(xs))
        assert all(-1 <= v <= 1 for x in xs for v in x) and all(x[0] <= 0.6 for x in xs)
        return [f(x) for x in xs]  # the same values as f: the result must not change

    def feasible(x):
        return x[0] <= 0.6

    a = optimise(f, [(-1, 1), (-1, 1)], feasible, seed=3, maxiter=5, popsize=6)
    b = optimise(f, [(-1, 1), (-1, 1)], feasible, seed=3, maxiter=5, popsize=6, batch=batch)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1] and a[2] == b[2]
    assert max(sizes) > 1  # whole generations reached the batch


def test_design_rod_batch_on_threads_equals_serial_bit_for_bit():
    # the rod candidates of a generation run on 2 threads (the numba kernels release the
    # GIL): every answer, the optimum and the count are those of the serial run exactly
    dev = Device.from_toml(EXAMPLES / "spring_steel_strip.toml")
    kw = dict(model="nonlinear", rod_segments=16, maxiter=2, popsize=3)
    serial = lamsa.design(dev, "efficiency", ("release_time", "thickness"), threads=1, **kw)
    batched = lamsa.design(dev, "efficiency", ("release_time", "thickness"), threads=2, **kw)
    assert _same(serial, batched) and serial.n_evaluations == batched.n_evaluations > 10


def test_design_linear_profiles_batch_on_threads_equals_serial_bit_for_bit():
    kw = dict(n_coefficients=1, model="linear", maxiter=2, popsize=3)
    serial = lamsa.design(Device(**PET), "efficiency", ("thickness_profile",), threads=1, **kw)
    batched = lamsa.design(Device(**PET), "efficiency", ("thickness_profile",), threads=2, **kw)
    assert _same(serial, batched)


def test_design_threads_refused():
    with pytest.raises(ValueError, match="threads"):
        lamsa.design(Device(**PET), "efficiency", ("radius",), threads=0)
    with pytest.raises(ValueError, match="threads"):
        lamsa.design(Device(**PET), "efficiency", ("radius",), threads=10_000)


def test_column_solver_serves_uniform_strips_sharing_tau_and_H():
    # --vary radius: every candidate has the same (tau, H), only beta moves, so one column
    # solve serves the batch; compared with the per-candidate series (jump) of the serial path
    from lamsa.designer import SEARCH_RTOL, _one_blas_thread, _Problem

    def problem(columns):
        p = _Problem(Device(**PET), "efficiency", ("radius",), {"radius": (0.05, 0.6)},
                     (parse_constraint("latch_force<=0.02N"),), "linear", 2, 96, 32)
        p.use_columns = columns
        return p

    xs = [np.array([v]) for v in np.log(np.geomspace(0.05, 0.6, 12))]
    with _one_blas_thread():
        col = problem(True).evaluate_many(xs)
        ser = problem(False).evaluate_many(xs)
    assert sum(a.get("message", "").startswith("column") for a in col) >= 2
    assert any(not a["feasible"] for a in ser) and any(a["feasible"] for a in ser)
    for a, b in zip(col, ser):
        assert a["feasible"] == b["feasible"] and a.get("jumped") == b.get("jumped")
        if not b["feasible"] or not b["jumped"]:
            continue
        assert a["certified"] and b["certified"]
        # both truncate the modal series of R at SEARCH_RTOL (1e-4 relative): the lift-off
        # and V^2 move by at most that order (measured: 3e-6 in T_jump, 1e-6 in efficiency)
        assert a["t_jump_s"] == pytest.approx(b["t_jump_s"], rel=SEARCH_RTOL)
        assert a["efficiency_percent"] == pytest.approx(b["efficiency_percent"],
                                                        rel=2 * SEARCH_RTOL)
        assert a["latch_force_N"] == b["latch_force_N"]  # the same statics code


def test_design_profile_threads_equal_serial_bit_for_bit():
    kw = dict(n_thickness=1, n_curvature=0, maxiter=1, popsize=3)
    a = design_profile(10.0, 0.05, 0.1, threads=1, **kw)
    b = design_profile(10.0, 0.05, 0.1, threads=2, **kw)
    assert np.array_equal(a.x, b.x) and a.objective == b.objective
    assert a.n_evaluations == b.n_evaluations and np.array_equal(a.sensitivity, b.sensitivity,
                                                                   equal_nan=True)


# ------------------------------------------------------ cost model (issue 17, fuzz finding)
def test_design_evaluations_bound_the_count():
    # the bound of lamsa.designer.design_evaluations against real runs (cached and
    # infeasible points make them fewer)
    from lamsa.designer import design_evaluations

    for vary, maxiter, popsize in ((("radius",), 2, 2), (("radius", "release_time"), 3, 3)):
        res = lamsa.design(Device(**PET), "jump_height", vary, model="linear",
                           maxiter=maxiter, popsize=popsize)
        assert 0 < res.n_evaluations <= design_evaluations(len(vary), maxiter, popsize)
    # scipy's sobol population: popsize x n rounded up to a power of 2, at least 5
    assert design_evaluations(2, 20, 8) == 1 + 21 * 16 + 120 + 1 + 4
    assert design_evaluations(1, 0, 2) == 1 + 8 + 60 + 1 + 2


def test_design_cost_bounds_the_measured_rod_runs():
    # measured (CPU s, load ~5): the rod at N = 16 for the jump height, maxiter 1,
    # popsize 2: 88 evaluations, 11.4 s; --maxiter 2 at N = 32: 95 s wall (fuzz finding)
    from lamsa.designer import design_cost

    dev = Device.from_toml(EXAMPLES / "pet_strip.toml")
    small = design_cost(dev, model="nonlinear", maxiter=1, popsize=2, rod_segments=16)
    assert small["model"] == "nonlinear" and small["seconds"] > 11.4
    fuzz = design_cost(dev, model="nonlinear", maxiter=2)
    assert 95 < fuzz["seconds"] and fuzz["evaluations"] == 1 + 3 * 16 + 120 + 1 + 4
    # the default linear run (~13 s CPU for 871 evaluations of a 6-variable profile run,
    # docs/design.md) stays far inside the default limit; 500 x 100 is refused
    assert design_cost(dev)["seconds"] < 100
    from lamsa.cli._limits import DESIGN_COST_MAX_S

    assert design_cost(dev, maxiter=500, popsize=100)["seconds"] > DESIGN_COST_MAX_S


def test_cli_design_refuses_a_costly_rod_run_before_any_solve(capsys, monkeypatch):
    import lamsa.designer as dz
    from lamsa.cli import main

    def forbidden(*a, **k):
        raise AssertionError("design() ran")

    monkeypatch.setattr(dz, "design", forbidden)
    rc = main(["design", str(EXAMPLES / "pet_strip.toml"), "--model", "nonlinear",
               "--maxiter", "2", "--max-cost", "100"])
    err = capsys.readouterr().err
    assert rc == 2 and "--max-cost 100 s" in err and "estimated at up to" in err
    assert "174 evaluations" in err and len(err.strip().splitlines()) == 1
    assert main(["design", str(EXAMPLES / "pet_strip.toml"), "--max-cost", "0"]) == 2
    assert "--max-cost: 0 is outside the allowed range" in capsys.readouterr().err


def test_design_cost_bounds_a_profile_design_near_its_edge(tmp_path):
    # fuzz finding (issue 17): admitted at 34 modelled s, it took 23.7 s CPU (60 s wall at
    # load 11, threads 1; > 120 s with --threads 2): jump() near the candidates' jump/no-jump
    # edge samples R ~1000 times at ~0.33 us per mode, dearer than the 0.1 s fixed
    from lamsa.designer import design_cost

    toml = tmp_path / "d.toml"
    toml.write_text('[strip]\nlength = "107.9 mm"\nwidth = "15.41 mm"\nthickness = "0.3333 mm"\n'
                    'curvature = "0.6212 1/m"\nmodulus = "1.5 GPa"\ndensity = "3085 kg/m^3"\n'
                    '[latch]\nrelease_time = "2 ms"\nprotocol = "exponential"\n'
                    '[environment]\ndrag_coefficient = "0.001799 N s/m^2"\n')
    c = design_cost(Device.from_toml(toml), vary="thickness,radius,curvature_profile",
                    n_coefficients=1, maxiter=2, figure=True)
    assert c["model"] == "linear" and c["evaluations"] == 284 and c["seconds"] > 23.7


def test_design_cost_of_an_instantaneous_release(tmp_path):
    # fuzz finding (issue 17): a device with release_time = 0 (the step) made design_cost
    # divide by zero (exit 1, "a bug in lamsa") before any solve
    from lamsa.core.shell.efficiency_cost import series_modes
    from lamsa.designer import design_cost

    assert series_modes(0.0) == series_modes(0.0, modes="paper") == 400001.0
    dev = Device(**dict(PET, release_time="0 s"))
    c = design_cost(dev, vary="thickness", maxiter=1, popsize=2)
    assert c["tau_range"] == (0.0, 0.0) and c["seconds"] > 0
