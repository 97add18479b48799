"""Lift-off, jump/no-jump and efficiency of the linear shell (SI eq:R, "Efficiency of jumping")."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from lamsa.core.shell import statics
from lamsa.core.shell.jump import jump
from lamsa.core.shell.modal import ModalSeries, ShellParameters
from lamsa.core.shell.numerical import liftoff_mol


def test_jump_reference_case_is_certified_and_consistent():
    r = jump(10.0, 0.01, 0.1)
    assert r.jumped and r.certified and r.success
    p = ShellParameters(10.0, 0.01, 0.1)
    m = ModalSeries(p, r.n_modes)
    # R(T_jump) ~ 0 within the truncation bound; R > 0 just before on a fine grid
    assert abs(float(m.reaction_force(r.t_jump))) <= r.truncation_bound + 1e-12
    T = np.linspace(0, r.t_jump * (1 - 1e-6), 20001)
    assert np.all(m.reaction_force(T) > 0)
    # efficiency bookkeeping: 100 (V^2/2)/E0 with E0 of SI eq:stored_energy
    assert r.stored_energy == statics.stored_energy(10.0)
    assert r.efficiency_percent == pytest.approx(100 * 0.5 * r.takeoff_velocity**2 / r.stored_energy)
    assert r.takeoff_velocity > 0


def test_paper_truncation_reproduces_paper_series():
    r = jump(10.0, 0.01, 0.1, modes="paper")
    assert r.n_modes == math.ceil(math.sqrt(2 / (math.pi * 0.01))) and r.mode_policy == "paper"
    conv = jump(10.0, 0.01, 0.1)
    # the paper's 8 modes move T_jump by ~1e-4 relative: visible but small
    assert 1e-5 < abs(r.t_jump - conv.t_jump) / conv.t_jump < 1e-2


GRAZE_MODES = 801  # the same truncated series is searched by jump() below


def _grazing_case(tau=0.05, H=0.1, depth=1e-9):
    """beta for which R dips below zero by only ``depth`` at the first record low of S.

    R = 1/(2 beta) + |F0(beta)| S(T) for the arch, S beta-independent: choose beta so that
    the minimum of R at the first deep local minimum of S is exactly -depth.
    """
    p0 = ShellParameters(1.0, tau, H)
    m = ModalSeries(p0, GRAZE_MODES)
    T = np.linspace(0, 1.5, 30001)
    S = m.S(T)
    # first local minimum of S that is negative
    i = next(k for k in range(1, len(S) - 1) if S[k] < S[k - 1] and S[k] <= S[k + 1] and S[k] < 0)
    from scipy.optimize import minimize_scalar

    res = minimize_scalar(lambda t: float(m.S(t)), bounds=(T[i - 2], T[i + 2]), method="bounded",
                          options={"xatol": 1e-13})
    Smin, tmin = res.fun, res.x

    def Rmin(beta):
        return 0.5 / beta + abs(statics.latch_force(beta)) * Smin + depth

    beta = brentq(Rmin, 0.2, 1e4, xtol=1e-15)
    return beta, tmin


def test_certified_finder_catches_grazing_root_a_sign_scan_misses():
    tau, H = 0.05, 0.1
    beta, tmin = _grazing_case(tau, H)
    r = jump(beta, tau, H, modes=GRAZE_MODES)
    # naive scan: first sign change of R sampled every 1e-3
    m = ModalSeries(ShellParameters(beta, tau, H), GRAZE_MODES)
    T = np.arange(0, 5, 1e-3)
    R = m.reaction_force(T)
    k = np.flatnonzero(R <= 0)
    naive = T[k[0]] if k.size else math.inf
    assert r.jumped
    assert r.t_jump == pytest.approx(tmin, abs=1e-4)  # the dip of width ~1e-6 is found
    assert naive > tmin + 1e-3  # the scan steps over it and reports a later root (or none)


def test_no_jump_certified_undamped():
    r = jump(1.0, 3.0, 0.0)
    assert not r.jumped and r.certified and r.margin > 0
    # sanity: far beyond any window, R stays positive on samples
    m = ModalSeries(ShellParameters(1.0, 3.0, 0.0), r.n_modes)
    assert np.min(m.reaction_force(np.linspace(0, 300, 200001))) > 0


def test_no_jump_certified_damped_and_heavy():
    r = jump(0.15, 0.2, 1.0)
    assert not r.jumped and r.certified
    assert r.t_jump != r.t_jump and r.efficiency_percent == 0.0


def test_light_fast_release_jumps_heavy_slow_does_not():
    assert jump(30.0, 0.001, 0.0).jumped
    assert not jump(0.12, 1.0, 0.0).jumped


def test_overdamped_regime_runs():
    r = jump(5.0, 0.01, 40.0)  # mode 1 over-damped (H >= 2 pi^2)
    assert r.status in (0, 1) and r.n_modes >= 1


def test_instantaneous_release_is_flagged_uncertified():
    r = jump(10.0, 0.0, 0.1)
    assert not r.certified and "conditionally" in r.message


@pytest.mark.parametrize("sign", [-1, 1])
def test_curvature_sign_latch_force(sign):
    r = jump(2.0, 0.05, 0.5, sign=sign)
    assert r.latch_force == pytest.approx(6 * sign + 5 / 16)


# 30 jumping points spread over beta in [0.15, 30], tau in [1e-3, 3], H in [0, 10]
_RNG = np.random.default_rng(20261213)


def _mol_points(n=30):
    pts = []
    while len(pts) < n:
        beta = float(np.exp(_RNG.uniform(np.log(0.15), np.log(30))))
        tau = float(np.exp(_RNG.uniform(np.log(1e-3), np.log(3))))
        H = float(_RNG.choice([0.0, 0.01, 0.1, 1.0, 3.0, 10.0]))
        pts.append((beta, tau, H))
    return pts


MOL_POINTS = _mol_points()


@pytest.mark.parametrize("beta,tau,H", MOL_POINTS[:10])
def test_modal_vs_method_of_lines_T_jump(beta, tau, H):
    _compare_mol(beta, tau, H)


@pytest.mark.slow
@pytest.mark.parametrize("beta,tau,H", MOL_POINTS[10:])
def test_modal_vs_method_of_lines_T_jump_more(beta, tau, H):
    _compare_mol(beta, tau, H)


def _compare_mol(beta, tau, H):
    r = jump(beta, tau, H)
    t_max = r.t_jump * 1.02 + 0.01 if r.jumped else 6.0
    mol = liftoff_mol(beta, tau, H, t_max=t_max, n_grid=64, error_estimate=False)
    if r.jumped and not mol.jumped:
        pytest.fail(f"modal jumps at {r.t_jump}, MOL does not")
    if not r.jumped:
        # MOL searched only a window: it must not find an earlier lift-off
        assert not mol.jumped, (r.message, mol.t_jump)
        return
    # MOL at 64 Legendre modes is accurate to ~1e-5 relative on T_jump (docs/numerical.md)
    assert mol.t_jump == pytest.approx(r.t_jump, rel=1e-4)
    assert mol.efficiency_percent == pytest.approx(r.efficiency_percent, rel=1e-3, abs=1e-4)


@pytest.mark.parametrize("beta,H", [(10.0, 5.0), (30.0, 2.0)])
def test_T_jump_and_efficiency_continuous_across_Htau_equal_1(beta, H):
    """The printed eq:R switches branch at H tau = 1; the regular series does not."""
    tau = 1.0 / H
    res = [jump(beta, tau * (1 + d), H) for d in (-1e-9, 0.0, 1e-9)]
    assert all(r.jumped and r.certified for r in res)
    # dT_jump/dtau and dE/dtau are O(1): a 1e-9 relative change of tau moves them by ~1e-9
    for r in (res[0], res[2]):
        assert r.t_jump == pytest.approx(res[1].t_jump, rel=1e-8)
        assert r.efficiency_percent == pytest.approx(res[1].efficiency_percent, rel=1e-7)


@pytest.mark.parametrize("beta,tau,H", [(10.0, 0.01, 22.0), (5.0, 0.001, 30.0)])
def test_overdamped_first_mode_against_method_of_lines(beta, tau, H):
    """H > 2 pi^2: the fundamental is over-damped (left out by the paper); such strong drag
    stops the jump, which both solvers must agree on (the modal answer is certified)."""
    r = jump(beta, tau, H)
    assert r.certified
    mol = liftoff_mol(beta, tau, H, t_max=3.0, n_grid=64, error_estimate=False)
    assert r.jumped == mol.jumped
    if r.jumped:
        assert mol.t_jump == pytest.approx(r.t_jump, rel=1e-4)


def _dense_margin(beta, tau, H, n_modes, t_jump):
    """Smallest local minimum of R_N on [0, T_jump), by dense sampling (step 1e-5, then
    each of the five lowest sampled minima re-sampled at step 1e-9 over +-2 steps): a method
    separate from jump()'s Lipschitz search and Brent refinement."""
    m = ModalSeries(ShellParameters(beta, tau, H), n_modes)
    T = np.arange(0.0, t_jump, 1e-5)
    R = m.reaction_force(T)
    k = np.where((R[1:-1] < R[:-2]) & (R[1:-1] <= R[2:]))[0] + 1
    best = math.inf
    for j in k[np.argsort(R[k])[:5]]:
        fine = np.linspace(T[j] - 2e-5, min(T[j] + 2e-5, t_jump), 40001)
        best = min(best, float(m.reaction_force(fine).min()))
    return best


def test_jump_margin_is_the_smallest_dip_before_liftoff():
    # the smallest dip lies 1.4e-4 before lift-off, inside the refinement window, which
    # reached R(T_jump) ~ 0: the margin was reported as 4.6e-8 instead of 7.9e-5
    beta, tau, H = 0.73, 0.4899, 0.0
    r = jump(beta, tau, H)
    assert r.jumped
    ref = _dense_margin(beta, tau, H, r.n_modes, r.t_jump)
    # the fine samples are 1e-9 apart: R'' ~ omega_1^2 R_0 ~ 1e2 puts the sampled minimum
    # within ~1e-16 of the true one; 1e-9 of R_inf allows Brent's xatol (1e-12 in T) with a
    # slope of R up to 1e3 at the minimiser's tolerance edge
    assert r.margin == pytest.approx(ref, abs=1e-9 * ShellParameters(beta, tau, H).R_inf)


@pytest.mark.parametrize("beta,tau,H", [(10.0, 0.01, 0.1), (2.0, 0.3, 0.01)])
def test_jump_margin_never_below_the_smallest_dip(beta, tau, H):
    # ripples of the high modes finer than the search's sampling step are local minima of
    # R_N it does not resolve (the dense reference finds some on the release's descent), so
    # the margin may lie above the smallest dip; it must never lie below it (as R(T_jump) ~ 0
    # did); 1e-9 R_inf as above
    r = jump(beta, tau, H)
    assert r.jumped
    ref = _dense_margin(beta, tau, H, r.n_modes, r.t_jump)
    assert r.margin >= ref - 1e-9 * ShellParameters(beta, tau, H).R_inf


@pytest.mark.parametrize("sign", [-1, 1])
def test_beta_zero_energy_is_the_root_of_the_stored_energy(sign):
    from lamsa.core.shell.jump import beta_zero_energy

    b = beta_zero_energy(sign)
    # E0 is a quadratic in 1/beta with coefficients ~1e-4..0.4: its value at the computed
    # root is a few ulps of the terms (~0.4 * 1e-15)
    assert abs(statics.stored_energy(b, sign)) < 1e-13
    assert statics.stored_energy(b * 1.01, sign) > 0 > statics.stored_energy(b * 0.99, sign)


def test_physical_warnings_of_a_heavy_shell():
    from lamsa.core.shell.jump import physical_warnings

    # beta = 1e-3: E0 = -92 < 0 and R reaches 0 with V < 0 (the centre passes below the
    # floor in the linear theory; fuzz note of issue 17: 'efficiency -118 %')
    r = jump(1e-3, 1e-3, 0.0)
    assert r.jumped and r.takeoff_velocity < 0 and r.stored_energy < 0
    w = physical_warnings(r)
    assert len(w) == 2 and "E0" in w[0] and "V = " in w[1]
    assert physical_warnings(jump(10.0, 0.01, 0.1)) == []
