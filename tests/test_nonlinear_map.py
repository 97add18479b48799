"""Non-linear maps over (K, tau) (issue 20): `lamsa phase --model nonlinear`.

The map shares the latched states along tau and drops the energy ledger; every point must
equal the per-point path (`nonlinear_jump`, as `lamsa nonlinear --no-flight`) bit for bit,
and `linear_error_percent` must vanish with K to within the rod's own discretisation error.
"""

import math

import numpy as np
import pytest

from lamsa.cli import main
from lamsa.core.rod import latched_state, latched_states, nonlinear_jump
from lamsa.nonlinear_map import nonlinear_map, solve_row
from lamsa.sweep import SweepError, open_sweep

BETA, H = 10.0, 0.1


def test_map_points_equal_single_runs():
    K, tau = [0.3, 2.5], [0.01, 0.2]
    ds = nonlinear_map(K, tau, beta=BETA, H=H, n_segments=32, threads=2)
    assert ds["efficiency_percent"].dims == ("curvature", "tau")
    for i, k in enumerate(K):
        for j, t in enumerate(tau):
            r = nonlinear_jump(k, BETA, t, H, n_segments=32, flight=False, error_estimate=True)
            # exact: the shared latched state is the same computation, and dropping the
            # ledger does not touch the motion (rod_kernels.integrate), so no tolerance
            assert ds["efficiency_percent"].values[i, j] == r.efficiency_percent
            assert ds["t_jump"].values[i, j] == r.t_jump
            assert ds["t_jump_error"].values[i, j] == r.t_jump_error
            assert ds["efficiency_error"].values[i, j] == r.efficiency_error
            assert ds["margin"].values[i, j] == r.liftoff_margin / k
            assert bool(ds["certified"].values[i, j]) == r.liftoff_certified
            lin = ds["efficiency_linear_percent"].values[j]
            assert ds["linear_error_percent"].values[i, j] == pytest.approx(
                100 * (r.efficiency_percent - lin) / lin, rel=1e-12)  # same formula, rounding


def test_shared_state_and_ledger_switch_are_bit_identical():
    a = nonlinear_jump(1.5, BETA, 0.05, H, n_segments=16, flight=True)
    st = latched_state(1.5, BETA, 16)
    b = nonlinear_jump(1.5, BETA, 0.05, H, n_segments=16, flight=True, latched=st, ledger=False)
    # exact: same arithmetic on the same state (see above)
    assert (a.t_jump, a.efficiency_percent, a.jump_height) == (b.t_jump, b.efficiency_percent,
                                                               b.jump_height)
    # the ledger is kept only with ledger=True: ~1e-5 at N = 16 with drag (trapezoidal
    # dissipation, docs/nonlinear.md "Energy ledger"), nan without
    assert a.energy_error < 1e-4 and math.isnan(b.energy_error)
    with pytest.raises(ValueError, match="latched"):
        nonlinear_jump(1.0, BETA, 0.05, H, n_segments=16, latched=st)
    assert sorted(latched_states(1.0, BETA, 32, error_estimate=True)) == [4, 8, 16, 32]


def test_linear_error_vanishes_with_curvature():
    tau = [0.05]
    rows = {k: solve_row(k, BETA, tau, 0.0, n_segments=32,
                         eff_linear=None) for k in (0.01, 0.2, 0.4)}
    from lamsa.nonlinear_map import linear_reference

    lin = linear_reference(BETA, tau, 0.0)["efficiency_linear_percent"][0]
    e = {k: 100 * (r["efficiency_percent"][0] - lin) / lin for k, r in rows.items()}
    # at K -> 0 the rod is the linear shell up to its discretisation error at N = 32, which
    # its own error estimate bounds (docs/nonlinear.md "Error estimate": >= 2.6x margin)
    assert abs(e[0.01]) <= 100 * rows[0.01]["efficiency_error"][0] / lin
    # the non-linear part grows as K^2 (docs/nonlinear.md: -2.64, -2.68 % per K^2): the
    # discretisation offset cancels in the differences; 10 %: the K^4 term at K = 0.4
    ratio = (e[0.4] - e[0.01]) / (e[0.2] - e[0.01])
    assert ratio == pytest.approx((0.4**2 - 0.01**2) / (0.2**2 - 0.01**2), rel=0.1)


def test_zarr_rows_resume_and_damage(tmp_path):
    out = tmp_path / "m.zarr"
    kw = dict(beta=BETA, H=H, n_segments=16, error_estimate=False, output=out)
    K, tau = [0.5, 1.0, 2.0], [0.02, 0.1]
    part = nonlinear_map(K, tau, max_rows=1, **kw)
    assert part.attrs["complete"] == 0 and int(part["row_done"].sum()) == 1
    full = nonlinear_map(K, tau, resume=True, **kw)
    assert full.attrs["complete"] == 1
    ref = nonlinear_map(K, tau, beta=BETA, H=H, n_segments=16, error_estimate=False)
    # exact: each row is computed identically whichever run computes it
    np.testing.assert_array_equal(full["efficiency_percent"].values,
                                  ref["efficiency_percent"].values)
    import zarr

    g = zarr.open_group(str(out), mode="r+")
    g["t_jump"][1, 0] = 123.0  # damage a stored row
    from lamsa.store import verify

    rep = verify(out)
    assert [b.status for b in rep.blocks] == ["complete", "damaged", "complete"]
    assert "row K=1" in rep.blocks[1].describe()
    msgs = []
    again = nonlinear_map(K, tau, resume=True, on_message=msgs.append, **kw)
    assert any("damaged row" in m for m in msgs)
    np.testing.assert_array_equal(again["t_jump"].values, ref["t_jump"].values)
    np.testing.assert_array_equal(open_sweep(out)["t_jump"].values, ref["t_jump"].values)
    assert verify(out).intact
    with pytest.raises(SweepError, match="n_segments"):
        nonlinear_map(K, tau, resume=True, **{**kw, "n_segments": 32})


def test_cli_nonlinear_map_netcdf_and_plot(tmp_path, capsys):
    out, png = tmp_path / "m.nc", tmp_path / "m.png"
    rc = main(["phase", "--model", "nonlinear", "--curvature", "0.5:2:2", "--tau",
               "0.02:0.2:2:log", "--beta", "10", "--damping", "0.1", "--segments", "32",
               "-o", str(out), "--plot", str(png), "--quiet"])
    assert rc == 0
    ds = open_sweep(out)
    assert ds["linear_error_percent"].dims == ("curvature", "tau")
    for v in ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "margin",
              "t_jump_error", "certified", "fallback", "n_modes"):
        assert v in ds
    assert png.stat().st_size > 1000
    assert "4 points" in capsys.readouterr().out


@pytest.mark.parametrize("extra,msg", [
    (["--beta", "1,2"], "--beta: --model nonlinear takes one value"),
    (["--curvature", "0.5:7:3"], "2 pi"),
    (["--curvature", "0:1:3"], "0 is outside the allowed range"),
    (["--curvature", "0.1:1:200", "--tau", "0.01:1:100:log"], "exceed the limit"),
    (["--tau", "1e-6"], "outside the allowed range"),  # below ROD_TAU_MIN = 1e-5
    (["--segments", "24"], "divisible by 16"),
    (["--tau-block", "2"], "--tau-block"),
])
def test_cli_nonlinear_map_bad_input(tmp_path, capsys, extra, msg):
    base = {"--curvature": "0.5,1", "--tau": "0.1", "--beta": "10", "--damping": "0.1"}
    args = ["phase", "--model", "nonlinear", "-o", str(tmp_path / "x.nc"), "--quiet"]
    for k, v in base.items():
        if k not in extra:
            args += [k, v]
    args += extra
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert msg in err and "\n" not in err and "Traceback" not in err


def test_cli_curvature_needs_nonlinear_model(tmp_path, capsys):
    rc = main(["phase", "--curvature", "1", "--beta", "1", "--tau", "0.1", "--damping", "0",
               "-o", str(tmp_path / "x.nc"), "--quiet"])
    assert rc == 2 and "--model nonlinear" in capsys.readouterr().err


def test_map_on_dask_equals_in_process():
    distributed = pytest.importorskip("distributed")
    kw = dict(beta=BETA, H=H, n_segments=16, error_estimate=False)
    local = nonlinear_map([0.5, 2.0], [0.05], **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            dist = nonlinear_map([0.5, 2.0], [0.05], client=client, **kw)
    # exact: the same rows computed on another thread
    np.testing.assert_array_equal(local["efficiency_percent"].values,
                                  dist["efficiency_percent"].values)
    np.testing.assert_array_equal(local["row_checksum"].values, dist["row_checksum"].values)


@pytest.mark.parametrize("tau,H,flight", [(0.05, 0.3, True), (3.0, 1.0, False)])
def test_runs_in_pieces_equal_one_long_run(monkeypatch, tau, H, flight):
    """The contact phase and the flight run in pieces of growing length (the protocol and
    the series are not allocated for all of t_max): the same answer as one piece."""
    from lamsa.core import rod

    monkeypatch.setattr(rod, "_FIRST_PIECE", 10**9)
    one = nonlinear_jump(0.5, 0.5 if tau > 1 else BETA, tau, H, n_segments=16, flight=flight)
    monkeypatch.setattr(rod, "_FIRST_PIECE", 7)  # many pieces, boundaries everywhere
    many = nonlinear_jump(0.5, 0.5 if tau > 1 else BETA, tau, H, n_segments=16, flight=flight)
    # exact: the pieces carry the state, multipliers and protocol values over unchanged
    for a, b in ((one.t_jump, many.t_jump), (one.efficiency_percent, many.efficiency_percent),
                 (one.jump_height, many.jump_height), (one.status, many.status)):
        assert a == b or (a != a and b != b)
    np.testing.assert_array_equal(one.series[:, [0, 1, 2, 3, 9]], many.series[:, [0, 1, 2, 3, 9]])
    # the ledger's running sums are added piece by piece: rounding only (1e-12 of E0)
    np.testing.assert_allclose(one.series[:, 4:9], many.series[:, 4:9], rtol=0,
                               atol=1e-12 * one.stored_energy)
