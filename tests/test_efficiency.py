"""Tests of lamsa.core.shell.efficiency: SI "Efficiency of jumping", SI eq:pessimal, tau -> 0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lamsa.core.shell import efficiency as eff
from lamsa.core.shell.jump import jump
from lamsa.core.shell.modal import ModalSeries, ShellParameters

H_SI = 0.1  # the damping of SI fig:pessimal


@pytest.mark.parametrize("tau,H", [(0.01, 0.0), (0.1, 0.1), (0.3, 1.0), (1.0, 0.1), (5.0, 0.1)])
def test_eq_R_quasistatic_closed_form(tau, H):
    # the cosh-cos term of SI eq:R / eq:pessimal equals 1/2 - sum c_n a_n; the series tail
    # after 200001 modes is ~ n^-4 tau^-2 ~ 1e-21, so agreement to rounding (1e-12 abs)
    assert eff.quasistatic_factor_paper(tau, H) == pytest.approx(
        eff.quasistatic_factor(tau, H), abs=1e-12)


@pytest.mark.parametrize("beta,tau", [(1.0, 0.3), (10.0, 0.8)])
def test_reaction_first_mode_matches_one_mode_series(beta, tau):
    # R1 keeps the n = 1 oscillation and the exact quasi-static part of every mode, which is
    # what the modal series truncated after n = 1 holds (modal.py sums the quasi-static part
    # over all modes); two codes, one formula: agreement to rounding (1e-12 abs)
    p = ShellParameters(beta, tau, H_SI)
    T = np.linspace(0.0, 3.0, 50)
    np.testing.assert_allclose(eff.reaction_first_mode(T, beta, tau, H_SI),
                               ModalSeries(p, 1).reaction_force(T), rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def curve_b10():
    # deliberately coarse start (7 points over three pessimal dips): refinement must find them
    return eff.efficiency_curve(10.0, H_SI, np.linspace(0.3, 0.9, 7))


def test_refinement_finds_every_dip(curve_b10):
    # three dips of R touch zero between tau = 0.3 and 0.9 (the re-derived prediction
    # has three roots there); every one must be bracketed to tau_rtol
    dips = [d for d in curve_b10.discontinuities if d.kind == "dip"]
    pred = [t for t in eff.predicted_pessimal_taus(10.0, H_SI, 0.9) if t > 0.3]
    assert len(dips) == len(pred) == 3
    for d in dips:
        assert (d.tau_high - d.tau_low) <= curve_b10.tau_rtol * d.tau_high * (1 + 1e-9)
        assert abs(d.t_jump_high - d.t_jump_low) > 0.4  # the lift-off moved on by ~a period


def test_pessimal_minima_are_true_local_minima(curve_b10):
    mins = eff.find_pessimal(curve_b10)
    assert len(mins) == 3
    for m in mins:
        # delta larger than the location tolerance, so tau* + delta is across a bracketed
        # discontinuity; E at tau* +- delta must not be lower than at tau*
        delta = 2.0 * m.tolerance
        e0 = eff.efficiency_point(10.0, m.tau, H_SI).efficiency_percent
        for t in (m.tau - delta, m.tau + delta):
            assert eff.efficiency_point(10.0, t, H_SI).efficiency_percent >= e0
        assert m.kind == "discontinuity" and m.side == "left"


def test_smooth_pessimal_minimum_is_true_local_minimum():
    # beta = 10, H = 0.1 has a smooth local minimum near tau = 0.0162 (T_jump ~ 0.17)
    c = eff.efficiency_curve(10.0, H_SI, np.geomspace(0.012, 0.02, 6))
    mins = [m for m in eff.find_pessimal(c) if m.kind == "smooth"]
    assert len(mins) == 1
    m = mins[0]
    e0 = eff.efficiency_point(10.0, m.tau, H_SI).efficiency_percent
    for t in (m.tau - 3 * m.tolerance, m.tau + 3 * m.tolerance):  # 3x: beyond xatol
        assert eff.efficiency_point(10.0, t, H_SI).efficiency_percent >= e0 - 1e-9  # rounding


def test_eq_pessimal_prediction_vs_found(curve_b10):
    found = [m.tau for m in eff.find_pessimal(curve_b10)]
    pred = [t for t in eff.predicted_pessimal_taus(10.0, H_SI, 0.9) if t > 0.3]
    paper = [max(eff.pessimal_tau_paper(10.0, H_SI, k)) for k in range(3)]
    for f, p, q in zip(found, pred, paper):
        # measured 1.8e-4 .. 4.5e-4: the n = 1 truncation leaves the n = 3 oscillation
        # (amplitude ~ a_3, b_3/omega_3 ~ 1e-3 of the n = 1 one at tau ~ 0.5)
        assert p == pytest.approx(f, rel=1e-3)
        assert abs(p - f) <= abs(q - f)  # the re-derived one does better than the printed one
    # the printed form freezes e^{-3 pi H/(4 omega_1)} at k = 0: its error grows with k
    # (measured 0.2 %, 1.1 %, 2.2 %)
    errs = [abs(q - f) / f for f, q in zip(found, paper)]
    assert errs[0] < errs[1] < errs[2]


def test_eq_pessimal_beta1_rederived_within_3_percent():
    c = eff.efficiency_curve(1.0, H_SI, np.linspace(0.28, 0.56, 6))
    found = [m.tau for m in eff.find_pessimal(c)]
    pred = eff.predicted_pessimal_taus(1.0, H_SI, 0.56)
    assert len(found) == 3 and len(pred) >= 3
    for f, p in zip(found, pred):
        # measured 1.5 - 1.8 %: for a heavy shell (beta = 1) lift-off happens earlier, at
        # smaller tau, where the higher modes the n = 1 estimate leaves out are larger
        assert p == pytest.approx(f, rel=0.03)


def test_tau0_limit_sequence_vs_method_of_lines_quick():
    # independent computations of lim tau -> 0+: converged modal jump() at decreasing tau,
    # and the method-of-lines solver (no modal series) with tau = 0 exactly
    seq = eff.efficiency_limit_tau0(1.0, 2.0, taus=(3e-3, 1e-3, 3e-4))
    mol = eff.efficiency_limit_tau0(1.0, 2.0, method="mol", n_grids=(64, 96))
    assert seq.settled and mol.settled
    # the error estimates are the spreads of each sequence; the two must agree within them
    assert abs(seq.value - mol.value) <= seq.error + mol.error


@pytest.mark.slow
@pytest.mark.parametrize("beta,H", [(1.0, 2.0), (10.0, 1.0), (1.0, 0.1)])
def test_tau0_limit_sequence_vs_method_of_lines(beta, H):
    seq = eff.efficiency_limit_tau0(beta, H)  # down to tau = 1e-4
    mol = eff.efficiency_limit_tau0(beta, H, method="mol", n_grids=(64, 96, 128, 192))
    assert seq.settled
    # spreads as error estimates (measured: |seq - mol| 0.01 - 0.05 %, seq.error 0.05 - 0.24 %)
    assert abs(seq.value - mol.value) <= seq.error + mol.error


@pytest.mark.slow
def test_tau0_limit_is_not_smooth_beta10():
    # beta = 10, H = 0.1: an early dip of R (T ~ 0.065) reaches zero only for tau < 1e-4,
    # so the efficiency drops from ~76 % to ~29 % on the way to tau = 0 (docs/efficiency.md)
    a, b = jump(10.0, 1e-4, H_SI), jump(10.0, 3e-5, H_SI)
    assert a.certified and b.certified
    assert a.t_jump == pytest.approx(0.1299, abs=1e-3)  # read off the runs in the docs
    assert b.t_jump == pytest.approx(0.0653, abs=1e-3)
    lim = eff.efficiency_limit_tau0(10.0, H_SI, taus=(3e-4, 1e-4, 3e-5))
    assert not lim.settled and math.isinf(lim.error)


def test_pessimal_times():
    w1 = math.sqrt(math.pi**4 - 0.25 * H_SI**2)
    assert eff.pessimal_times(H_SI, 0) == pytest.approx(1.5 * math.pi / w1, rel=1e-15)
    assert eff.pessimal_times(H_SI, 2) == pytest.approx(5.5 * math.pi / w1, rel=1e-15)
    with pytest.raises(ValueError, match="under-damped"):
        eff.pessimal_times(2 * math.pi**2 + 1, 0)


def test_validation_names_the_parameter():
    with pytest.raises(ValueError, match="beta"):
        eff.efficiency_curve(-1.0, 0.1, [0.1, 0.2])
    with pytest.raises(ValueError, match="tau"):
        eff.efficiency_curve(1.0, 0.1, [-0.1, 0.2])
    with pytest.raises(ValueError, match="method"):
        eff.efficiency_limit_tau0(1.0, 0.1, method="nope")


def test_budget_exhaustion_is_reported():
    c = eff.efficiency_curve(10.0, H_SI, np.linspace(0.3, 0.9, 4), max_evaluations=5)
    assert c.status == 1 and "budget" in c.message
