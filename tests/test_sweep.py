"""Column solver and sweeps: S independent of beta, agreement with jump(), dask, resume."""

import math

import numpy as np
import pytest
import xarray as xr

from lamsa.core.shell.jump import jump
from lamsa.core.shell.modal import ModalSeries, ShellParameters
from lamsa.core.shell.sweep_kernels import solve_column
from lamsa.sweep import SweepError, open_sweep, sweep, sweep_nonlinear

RNG_SEED = 20261213


def test_eq_R_S_does_not_depend_on_beta():
    # SI eq:R in the regular form: R = 1/(2 beta) - F0(beta) S(T; tau, H)
    T = np.linspace(0.0, 3.0, 301)
    s1 = ModalSeries(ShellParameters(0.3, 0.2, 0.05), 101)
    s2 = ModalSeries(ShellParameters(7.0, 0.2, 0.05), 101)
    assert np.array_equal(s1.S(T), s2.S(T))  # the modal coefficients never see beta
    for s in (s1, s2):
        p = s.params
        # same floating-point expression up to rounding of 1/(2 beta) - F0 S
        assert np.allclose(s.reaction_force(T), 0.5 / p.beta - p.F0 * s.S(T), rtol=0, atol=1e-13)
    # and V = F0 x (a beta-independent sum)
    assert np.allclose(s1.com_velocity(T) / s1.params.F0, s2.com_velocity(T) / s2.params.F0,
                       rtol=1e-13, atol=1e-15)


def _velocity_slope(beta, tau, H, t):
    """|dV/dT| / |V| at t (central difference of the modal V), for the efficiency tolerance."""
    s = ModalSeries(ShellParameters(beta, tau, H), 201)
    d = 1e-6 * max(t, 1e-3)
    v = s.com_velocity(np.array([t - d, t, t + d]))
    return abs(v[2] - v[0]) / (2 * d) / max(abs(v[1]), 1e-300)


def _compare(c, i, r):
    """Assert the column result i agrees with the per-point reference r."""
    if not (c.certified[i] and r.certified):
        return False
    assert c.jumped[i] == r.jumped, (c.beta[i], c.tau, c.H)
    if r.jumped:
        # both T_jump carry certified error bounds: they must overlap
        dt = abs(c.t_jump[i] - r.t_jump)
        assert dt <= c.t_jump_error[i] + r.t_jump_error + 1e-13, (c.beta[i], c.tau, c.H, dt)
        # efficiency 100 V^2/(2 E0): relative change 2 |V'/V| dt, plus rounding
        slope = _velocity_slope(c.beta[i], c.tau, c.H, r.t_jump)
        tol = 2 * slope * (c.t_jump_error[i] + r.t_jump_error) * r.efficiency_percent
        assert abs(c.efficiency_percent[i] - r.efficiency_percent) <= tol + 1e-9 * (
            r.efficiency_percent + 1e-12)
    return True


@pytest.mark.parametrize("tau,H", [(0.1, 0.01), (0.05, 0.0), (1.0, 0.1), (0.5, 0.0)])
def test_column_matches_jump_fixed_points(tau, H):
    betas = np.array([0.15, 0.2, 0.3, 0.5, 1.0, 2.0, 5.0, 10.0])
    c = solve_column(tau, H, betas)
    n = sum(_compare(c, i, jump(b, tau, H)) for i, b in enumerate(betas))
    assert n == betas.size  # every point certified by both


@pytest.mark.parametrize("tau,H", [(2.097, 0.1), (0.4573, 0.1), (0.754, 0.0), (1.5, 1.0)])
def test_column_paper_truncation_is_the_series_of_jump(tau, H):
    # with modes='paper' there is no truncation allowance (eps = 0): the column must solve
    # exactly the series jump() solves, whose quasi-static part runs over all modes
    # (a column summing it over the first n_modes only moved T_jump by ~1e-5 here)
    betas = np.array([0.5, 1.0, 2.677, 4.575, 8.392, 8.818])
    c = solve_column(tau, H, betas, modes="paper")
    for i, b in enumerate(betas):
        r = jump(float(b), tau, H, modes="paper")
        assert c.jumped[i] == r.jumped
        if r.jumped:
            # jump()'s error bar holds the (large) truncation error of the paper's mode
            # count; its T_jump is the root of the truncated series polished to ~1e-14, which
            # the column's bracket (eps = 0: the truncated series itself) must contain
            assert abs(c.t_jump[i] - r.t_jump) <= c.t_jump_error[i] + 1e-12
            # same V: the efficiencies agree to the effect of the bracket, 2 |V'/V| dt
            slope = _velocity_slope(b, tau, H, r.t_jump)
            tol = 2 * slope * c.t_jump_error[i] * r.efficiency_percent
            assert abs(c.efficiency_percent[i] - r.efficiency_percent) <= tol + 1e-9


def _random_points(n_tau, n_beta, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_tau):
        tau = float(np.exp(rng.uniform(np.log(0.03), np.log(3.0))))
        H = float(rng.choice([0.0, 0.01, 0.3]))
        betas = np.exp(rng.uniform(np.log(0.12), np.log(10.0), n_beta))
        # and two points at the phase boundary of this column, where it is hardest
        ref = solve_column(tau, H, np.geomspace(0.12, 10, 64))
        k = np.flatnonzero(np.diff(ref.jumped.astype(int)) != 0)
        if k.size:
            b0, b1 = ref.beta[k[0]], ref.beta[k[0] + 1]
            betas = np.append(betas, [b0 + 0.01 * (b1 - b0), b1 - 0.01 * (b1 - b0)])
        out.append((tau, H, np.sort(betas)))
    return out


def test_column_matches_jump_random():
    checked = 0
    for tau, H, betas in _random_points(4, 5, RNG_SEED):
        c = solve_column(tau, H, betas)
        checked += sum(_compare(c, i, jump(float(b), tau, H)) for i, b in enumerate(betas))
    assert checked >= 20  # (almost) all of the 20-28 points are certified by both


@pytest.mark.slow
def test_column_matches_jump_random_many():
    checked = 0
    for tau, H, betas in _random_points(30, 8, RNG_SEED + 1):
        c = solve_column(tau, H, betas)
        checked += sum(_compare(c, i, jump(float(b), tau, H)) for i, b in enumerate(betas))
    assert checked >= 250


def test_column_root_is_bracketed_and_no_earlier_dip_is_negative():
    tau, H = 0.2, 0.01
    betas = np.geomspace(0.3, 10, 40)
    c = solve_column(tau, H, betas)
    s = ModalSeries(ShellParameters(1.0, tau, H), c.n_modes)
    eps = c.truncation_bound
    for i in np.flatnonzero(c.jumped):
        p = ShellParameters(c.beta[i], tau, H)

        def R(T, p=p):
            return 0.5 / p.beta - p.F0 * s.S(np.atleast_1d(T))

        lo, hi = c.t_jump[i] - c.t_jump_error[i], c.t_jump[i] + c.t_jump_error[i]
        # the truncated R differs from the full one by at most |F0| eps
        assert R(hi)[0] <= abs(p.F0) * eps
        T = np.linspace(0, lo, 4000)
        assert R(T).min() > -abs(p.F0) * eps  # no earlier crossing on a fine grid


@pytest.mark.slow  # ~6 s: jump() at tau = 0 runs three mode counts
def test_column_sign_plus_and_tau0_delegation():
    betas = np.array([0.05, 0.5, 3.0])
    c = solve_column(0.3, 0.1, betas, sign=1)
    for i, b in enumerate(betas):
        r = jump(b, 0.3, 0.1, sign=1)
        assert c.jumped[i] == r.jumped
        if r.jumped:
            assert abs(c.t_jump[i] - r.t_jump) <= c.t_jump_error[i] + r.t_jump_error + 1e-13
    c0 = solve_column(0.0, 0.1, [2.0])
    assert c0.fallback.all()
    assert c0.t_jump[0] == jump(2.0, 0.0, 0.1).t_jump


GRID = dict(beta=np.geomspace(0.15, 8, 5), tau=np.linspace(0.05, 2.0, 6), damping=[0.0, 0.1])


@pytest.fixture(scope="module")
def reference():
    return sweep(**GRID, tau_block=2, progress=False)


def test_sweep_dataset_layout(reference):
    ds = reference
    assert ds["jumped"].dims == ("damping", "beta", "tau")
    assert ds["jumped"].dtype == bool
    for v in ("t_jump", "t_jump_over_T1", "efficiency_percent", "margin"):
        assert v in ds
    assert np.all(np.isnan(ds["t_jump"].values[~ds["jumped"].values]))
    assert ds.attrs["mode_policy"] == "converged" and "lamsa_version" in ds.attrs
    w1 = math.sqrt(math.pi**4 - 0.25 * 0.1**2)
    sl = ds.sel(damping=0.1)
    assert np.allclose(sl["t_jump_over_T1"], sl["t_jump"] * w1 / (2 * math.pi), equal_nan=True)


def test_sweep_on_local_cluster_equals_in_process(reference):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            ds = sweep(**GRID, tau_block=2, client=client, progress=False)
    xr.testing.assert_identical(ds, reference)


def test_sweep_threads_do_not_change_the_result(reference):
    # each column is solved the same way on any thread: results must be bit-identical
    ds = sweep(**GRID, tau_block=3, threads=1, progress=False)
    ds2 = sweep(**GRID, tau_block=3, threads=2, progress=False)
    xr.testing.assert_identical(ds.drop_attrs(), ds2.drop_attrs())
    for v in ("jumped", "t_jump", "margin", "certified"):
        np.testing.assert_array_equal(ds[v].values, reference[v].values)


def test_column_retry_settles_a_near_graze_in_the_kernel(monkeypatch):
    # tau = 0.00515... in a 128-beta column (beta = 22.91...): a dip within the column's
    # truncation band of the threshold before lift-off; the 4x-mode retry decides it in
    # the kernel (jump() needed ~20 s for it)
    import lamsa.core.shell.sweep_kernels as sk

    betas = np.geomspace(0.1, 30, 128)
    tau = float(np.geomspace(1e-3, 3, 128)[26])
    calls = []

    def no_jump(*args, **kwargs):
        calls.append(args)
        raise RuntimeError("handed to jump()")

    monkeypatch.setattr(sk, "jump", no_jump)
    with pytest.raises(RuntimeError):
        solve_column(tau, 0.1, betas, _retry=())  # without the retry: fallback
    k = int(np.flatnonzero(betas == calls[0][0])[0])
    c = solve_column(tau, 0.1, betas)  # with it: no call to jump()
    assert c.certified.all() and not c.fallback.any() and c.jumped[k]
    beta = betas[k]
    s = ModalSeries(ShellParameters(beta, tau, 0.1), 4 * c.n_modes)
    # R changes sign inside the certified bracket (modal R with 4x the modes; R at the
    # bracket ends is far outside that series' truncation error)
    lo, hi = c.t_jump[k] - c.t_jump_error[k], c.t_jump[k] + c.t_jump_error[k]
    assert s.reaction_force(np.array([hi]))[0] <= 0 < s.reaction_force(np.array([lo]))[0]


def test_zarr_interrupted_sweep_resumes_to_same_result(tmp_path, reference):
    out = tmp_path / "phase.zarr"
    part = sweep(**GRID, tau_block=2, output=out, max_chunks=3, progress=False)
    assert 0 < part["chunk_done"].values.mean() < 1
    stored = open_sweep(out)
    done = stored["chunk_done"].values
    assert done.sum() == part["chunk_done"].values.sum()
    # the finished chunks are on disk, identical to the reference
    np.testing.assert_array_equal(stored["t_jump"].values[0][:, done[0]],
                                  reference["t_jump"].values[0][:, done[0]])
    with pytest.raises(SweepError, match="exists"):
        sweep(**GRID, tau_block=2, output=out, progress=False)
    full = sweep(**GRID, tau_block=2, output=out, resume=True, progress=False)
    for v in ("jumped", "t_jump", "efficiency_percent", "margin", "certified"):
        np.testing.assert_array_equal(full[v].values, reference[v].values)
        np.testing.assert_array_equal(open_sweep(out)[v].values, reference[v].values)


def test_netcdf_round_trip_and_refusal(tmp_path, reference):
    out = tmp_path / "phase.nc"
    small = dict(beta=GRID["beta"][:2], tau=GRID["tau"][:2], damping=[0.1])
    ds = sweep(**small, output=out, progress=False)
    back = open_sweep(out)
    np.testing.assert_array_equal(back["t_jump"].values, ds["t_jump"].values)
    with pytest.raises(SweepError, match="exists"):
        sweep(**small, output=out, progress=False)
    with pytest.raises(SweepError, match="zarr"):
        sweep(**small, output=out, resume=True, progress=False)
    with pytest.raises(SweepError, match=".nc or .zarr"):
        sweep(**small, output=tmp_path / "x.txt", progress=False)


def test_sweep_nonlinear_runs_on_the_dask_path():
    distributed = pytest.importorskip("distributed")
    kw = dict(beta=5.0, H=0.1, n_segments=16, flight=False)
    local = sweep_nonlinear([0.1, 0.3], [0.3], **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            dist = sweep_nonlinear([0.1, 0.3], [0.3], client=client, **kw)
    xr.testing.assert_identical(local, dist)
    assert local["jumped"].dims == ("K", "tau")


def test_efficiency_curve_columns_equals_jump_curve_on_a_grid():
    """The column-solver efficiency curve vs efficiency_curve with jump() (two solvers)."""
    from lamsa.core.shell.efficiency import efficiency_curve
    from lamsa.sweep import efficiency_curve_columns

    taus = np.geomspace(3e-3, 1.0, 9)
    off = {"efficiency_atol": math.inf, "log_efficiency_tol": math.inf, "t_jump_tol": math.inf,
           "tau_rtol": 0.5}  # no refinement: the same 9 points on both paths
    a = efficiency_curve_columns(10.0, 0.1, taus, **off)
    b = efficiency_curve(10.0, 0.1, taus, **off)
    np.testing.assert_array_equal(a.tau, b.tau)
    np.testing.assert_array_equal(a.jumped, b.jumped)
    # both certify T_jump to ~1e-6 relative (t_rtol of the column, rtol of jump)
    np.testing.assert_allclose(a.t_jump, b.t_jump, rtol=1e-5)
    # efficiency from V(T_jump)^2: T_jump error 1e-6 moves it by far less than 1e-4 relative
    np.testing.assert_allclose(a.efficiency_percent, b.efficiency_percent, rtol=1e-4, atol=1e-9)
    np.testing.assert_allclose(a.takeoff_velocity, np.abs(b.takeoff_velocity), rtol=1e-4)


def _old_beta_families(beta, sign):
    """The beta-only part of solve_column as it was before ColumnPrep (issue 20), kept
    here as the reference: F0, E0, the F0 = 0 mask, the families and the strictest
    mode tolerance of column_modes."""
    F0 = 6.0 * sign + 5.0 / (8.0 * beta)
    E0 = 3.0 / 8.0 - sign / (192.0 * beta) - 1.0 / (10240.0 * beta**2)
    fams = []
    for sigma, sel in ((1.0, F0 < 0), (-1.0, F0 > 0)):
        idx = np.flatnonzero(sel)
        if idx.size == 0:
            continue
        q = 0.5 / (beta[idx] * np.abs(F0[idx]))
        order = np.argsort(q, kind="stable")
        idx, q = idx[order], q[order]
        fams.append((sigma, idx, q, np.ascontiguousarray(-q)))
    R0 = 0.5 / beta - 0.5 * F0
    with np.errstate(divide="ignore"):
        tol_S = 1e-6 * np.maximum(np.abs(R0), 0.5 / beta) / np.abs(F0)
    k = int(np.argmin(tol_S))
    return F0, E0, F0 == 0, fams, (k, float(tol_S[k]))


@pytest.mark.parametrize("sign", [-1, 1])
def test_column_prep_is_the_old_per_column_work_bit_for_bit(sign):
    from lamsa.core.shell.sweep_kernels import ColumnPrep

    rng = np.random.default_rng(RNG_SEED + 7)
    # unsorted, repeated, and both sign families for sign -1 (F0 > 0 for beta < 5/48)
    beta = np.concatenate((rng.uniform(0.02, 50.0, 61), [0.05, 0.05, 3.0, 3.0]))
    rng.shuffle(beta)
    prep = ColumnPrep.of(beta, sign, 1e-6)
    F0, E0, zero, fams, strictest = _old_beta_families(beta, sign)
    assert np.array_equal(prep.F0, F0) and np.array_equal(prep.E0, E0)
    assert np.array_equal(prep.zero, zero) and prep.strictest == strictest
    assert len(prep.families) == len(fams)
    for a, b in zip(prep.families, fams):
        assert a[0] == b[0] and all(np.array_equal(x, y) for x, y in zip(a[1:], b[1:]))


def test_chunk_with_shared_prep_equals_columns_solved_alone():
    # solve_chunk shares one ColumnPrep among its columns; each column solved on its own
    # (solve_column computing everything itself) must give the same bits
    from lamsa.sweep import solve_chunk

    rng = np.random.default_rng(RNG_SEED + 8)
    beta = rng.uniform(0.05, 40.0, 24)
    taus = np.sort(rng.uniform(2e-3, 2.0, 6))
    for H in (0.0, 0.3):
        out = solve_chunk(beta, taus, H, threads=2)
        for k, tau in enumerate(taus):
            c = solve_column(float(tau), H, beta)
            for name in ("jumped", "t_jump", "t_jump_error", "efficiency_percent", "margin",
                         "certified", "fallback"):
                assert np.array_equal(out[name][:, k], getattr(c, name), equal_nan=True), name
            assert out["n_modes"][k] == c.n_modes


def _old_family_results(idx, q, st, tr, te, vel, mloc, msmp, no_jump, F0, E0, out):
    """The numpy expressions solve_column used before _family_results (issue 20)."""
    jumped, t_jump, t_err, eff, vto, margin, certified, fallback = out
    root = st == 1
    nj = ~root & no_jump
    unc = ~root & ~nj & (st == 2)
    rest = ~root & ~nj & ~unc
    i = idx[root]
    jumped[i] = True
    t_jump[i] = tr[root]
    t_err[i] = te[root]
    V = F0[i] * vel[root]
    vto[i] = V
    eff[i] = 100.0 * 0.5 * V * V / E0[i]
    with np.errstate(invalid="ignore"):
        margin[i] = np.where(np.isfinite(mloc[root]), np.abs(F0[i]) * (q[root] + mloc[root]),
                             np.nan)
    certified[i] = te[root] <= 1e-4 * np.maximum(tr[root], 1e-3)
    i = idx[nj]
    margin[i] = np.abs(F0[i]) * (q[nj] + msmp[nj])
    certified[i] = True
    fallback[idx[unc]] = True
    i = idx[rest]
    margin[i] = np.abs(F0[i]) * (q[rest] + msmp[rest])
    fallback[idx[(st == 1) & ~certified[idx]]] = True


def test_family_results_is_the_old_numpy_scatter_bit_for_bit():
    from lamsa.core.shell.sweep_kernels import _family_results

    rng = np.random.default_rng(RNG_SEED + 9)
    nb, J = 80, 60
    idx = rng.permutation(nb)[:J].astype(np.int64)
    q = rng.uniform(0.01, 3.0, J)
    st = rng.integers(0, 3, J).astype(np.int64)
    tr = rng.uniform(0.0, 5.0, J)
    te = np.where(rng.random(J) < 0.2, 1.0, 1e-7) * tr  # some brackets too wide to certify
    vel = rng.normal(size=J)
    mloc = np.where(rng.random(J) < 0.3, np.inf, rng.normal(size=J))
    msmp = rng.normal(size=J)
    no_jump = rng.random(J) < 0.3
    beta = rng.uniform(0.05, 30.0, nb)
    F0 = 6.0 * -1 + 5.0 / (8.0 * beta)
    E0 = 3.0 / 8.0 + 1 / (192.0 * beta) - 1.0 / (10240.0 * beta**2)

    def fresh():
        return [np.zeros(nb, bool), np.full(nb, np.nan), np.full(nb, np.nan), np.zeros(nb),
                np.full(nb, np.nan), np.full(nb, np.nan), np.zeros(nb, bool), np.zeros(nb, bool)]

    new, old = fresh(), fresh()
    _family_results(idx, q, st, tr, te, vel, mloc, msmp, no_jump, F0, E0, *new)
    _old_family_results(idx, q, st, tr, te, vel, mloc, msmp, no_jump, F0, E0, old)
    for a, b in zip(new, old):
        assert np.array_equal(a, b, equal_nan=True)


def test_clear_width_is_the_largest_split_width():
    # _clear_width visits the splits from the last down and skips, without a square root,
    # the candidates proven below the best so far: it must return the plain maximum
    from lamsa.core.shell.sweep_kernels import _clear_width, _quad_width

    rng = np.random.default_rng(RNG_SEED + 10)
    for _ in range(300):
        nk = int(rng.integers(1, 14))
        ylo = rng.normal(scale=1e-2, size=nk)
        yplo = rng.normal(size=nk)
        ahigh = np.sort(rng.uniform(0, 1e-2, nk))[::-1].copy()
        lhigh = np.sort(rng.uniform(0, 10.0, nk))[::-1].copy()
        m2low = np.sort(rng.uniform(0, 1e4, nk))
        args = (float(rng.uniform(0, 0.05)), float(rng.normal()), float(rng.uniform(0, 1)),
                float(rng.uniform(0.5, 1)), float(rng.normal()), 0.3, 1 / 0.3, 5e-7,
                float(rng.uniform(-0.05, 0.01)))
        ya, ypa, f, ea, Kp, tau, inv_tau, eps, lam = args
        best = 0.0
        for k in range(nk):
            M2 = abs(Kp) * f * inv_tau * inv_tau + ea * m2low[k]
            ypl = -Kp * f * inv_tau + yplo[k]
            for G, b1 in ((Kp * f + ylo[k] - ea * ahigh[k] - eps - lam, ypl),
                          (ya - eps - lam, ypl - ea * lhigh[k])):
                if G > 0:
                    best = max(best, _quad_width(G, b1, M2))
        got = _clear_width(*args, ylo, yplo, ahigh, lhigh, m2low)
        # the compiled kernel may contract/reassociate (fastmath) differently from this
        # loop: rounding-level agreement
        assert got == pytest.approx(best, rel=1e-12, abs=0.0)
