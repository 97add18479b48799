"""Fit of the damped fundamental mode to a(t) (SI sec:experiments, fig:airborne)."""

import dataclasses

import numpy as np
import pytest
from scipy.optimize import OptimizeResult, curve_fit

from lamsa.fitting import MIN_SNR, FitError, FitResult, fit_damped_mode, fit_tracks
from lamsa.tracks import (
    TrackSimulation,
    read_tracks,
    simulate_tracks,
    simulated_amplitude,
    write_tracks,
)

# Clean simulated data are exactly of the fitted form: the fit must reach the
# optimizer's tolerance, far below the 1e-6 the issue asks for.
CLEAN_TOL = 1e-6


def _materials(sim):
    return dict(length=sim.length, thickness=sim.thickness, density=sim.density,
                modulus=sim.modulus)


@pytest.mark.parametrize("kw", [
    dict(H=2.0), dict(H=0.1, duration=0.3), dict(H=1.0, kappa0=40.0, phase=2.0, t0=1.5),
    dict(H=5.0), dict(H=10.0, duration=0.05), dict(H=20.0, duration=0.02, fps=20000.0),
    dict(H=2.0, time_scale=1.0, fps=200.0, duration=3.0),
])
def test_clean_tracks_recover_H(kw):
    sim = TrackSimulation(**kw)
    fit = fit_tracks(simulate_tracks(sim))
    assert fit.success
    assert fit.H == pytest.approx(sim.H, abs=CLEAN_TOL * max(sim.H, 1.0))
    assert fit.decay_rate == pytest.approx(sim.decay_rate, rel=CLEAN_TOL)
    assert fit.omega == pytest.approx(sim.omega, rel=CLEAN_TOL)
    assert fit.frequency_hz == pytest.approx(sim.omega / (2 * np.pi), rel=CLEAN_TOL)
    assert fit.offset == pytest.approx(-sim.curvature / 8, rel=CLEAN_TOL)
    assert fit.time_scale_fit == pytest.approx(sim.t_s, rel=CLEAN_TOL)
    assert fit.H_from_time_scale is None and fit.warnings == ()


def test_clean_csv_round_trip_and_time_scale_estimate(tmp_path):
    sim = TrackSimulation()
    p = write_tracks(tmp_path / "c.csv", simulate_tracks(sim))
    fit = fit_tracks(read_tracks(p), **_materials(sim))
    assert fit.H == pytest.approx(2.0, abs=CLEAN_TOL)
    assert fit.time_scale == pytest.approx(sim.t_s, rel=1e-15)
    assert fit.H_from_time_scale == pytest.approx(2.0, abs=CLEAN_TOL)
    assert fit.warnings == ()
    assert fit.residual_rms < 1e-10 * abs(fit.offset)  # data exactly of the model form


def test_disagreeing_time_scale_warns():
    sim = TrackSimulation(noise=1e-5)
    mat = _materials(sim) | dict(modulus=2 * sim.modulus)  # t_s too small by sqrt(2)
    fit = fit_tracks(simulate_tracks(sim), **mat)
    assert fit.H_from_time_scale == pytest.approx(2.0 / np.sqrt(2), rel=0.01)  # noise 1e-5 m
    assert len(fit.warnings) == 1 and "disagree" in fit.warnings[0]


def test_materials_go_together():
    with pytest.raises(ValueError, match="missing density, modulus"):
        fit_tracks(simulate_tracks(), length=0.067, thickness=3e-4)


def _zscores(seeds, noise=1e-4):
    z = []
    for seed in seeds:
        fit = fit_tracks(simulate_tracks(TrackSimulation(noise=noise, seed=seed)))
        z.append((fit.H - 2.0) / fit.H_stderr)
    return np.array(z)


def test_noisy_tracks_within_standard_error():
    """200 seeds: (H_fit - H)/H_stderr behaves as N(0, 1)."""
    z = _zscores(range(200))
    # bounds are ~4 sampling standard deviations for 200 draws:
    assert 0.6 < np.mean(z**2) < 1.45  # chi^2_200/200 has std 0.10
    assert 0.55 < np.mean(np.abs(z) < 1) < 0.81  # binomial(0.683) std 0.033
    assert np.mean(np.abs(z) < 2) > 0.89  # binomial(0.954) std 0.015
    assert abs(np.mean(z)) < 0.3  # mean of 200 N(0,1) has std 0.07


@pytest.mark.slow
def test_noisy_tracks_within_standard_error_many_seeds():
    z = _zscores(range(1000, 3000), noise=3e-4)
    # 2000 draws, ~4 sampling standard deviations
    assert 0.87 < np.mean(z**2) < 1.13  # std 0.032
    assert 0.64 < np.mean(np.abs(z) < 1) < 0.725  # std 0.010
    assert 0.94 < np.mean(np.abs(z) < 2) < 0.97  # std 0.0047
    assert abs(np.mean(z)) < 0.09  # std 0.022


def test_stderr_agrees_with_curve_fit():
    """Independent implementation of the Jacobian covariance (scipy curve_fit)."""
    sim = TrackSimulation(noise=2e-4, seed=11)
    fit = fit_tracks(simulate_tracks(sim))

    def model(tau, c, B, C, lam, w):
        return c + np.exp(-lam * tau) * (B * np.cos(w * tau) + C * np.sin(w * tau))

    tau = fit.t - fit.t_ref
    p0 = [fit.params[n] for n in ("offset", "B", "C", "decay_rate", "omega")]
    popt, pcov = curve_fit(model, tau, fit.a, p0=p0)
    np.testing.assert_allclose(popt, p0, rtol=1e-6)  # same optimum to the tolerances
    np.testing.assert_allclose(np.sqrt(np.diag(pcov)), [fit.stderr[n] for n in fit.stderr],
                               rtol=1e-4)  # curve_fit's finite-difference Jacobian


def test_result_is_frozen_and_complete():
    fit = fit_tracks(simulate_tracks(TrackSimulation(noise=1e-4)))
    assert isinstance(fit, FitResult) and isinstance(fit.optimizer, OptimizeResult)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.H = 3.0
    np.testing.assert_allclose(fit.residuals, fit.model(fit.t) - fit.a, atol=1e-14)
    assert fit.n_samples == 201 and fit.snr > MIN_SNR
    d = fit.to_dict()
    for key in ("H", "H_stderr", "decay_rate", "frequency_hz", "omega_1", "residual_rms",
                "n_samples"):
        assert key in d
    assert "H_from_time_scale" not in d


def test_third_mode_biases_little():
    """A 5 % third mode (k3^2/k1^2 = 5.4 times faster) is averaged out by the fit."""
    sim = TrackSimulation(mode3=0.05)
    fit = fit_tracks(simulate_tracks(sim))
    assert fit.H == pytest.approx(2.0, rel=0.02)  # bias measured 6.2e-3 relative; 3x margin


# --- bad records: a clear error, never a silent wrong fit ----------------------------------

SIM = TrackSimulation()
T = SIM.times()


def test_too_few_samples():
    with pytest.raises(FitError, match="too few samples"):
        fit_damped_mode(T[:5], simulated_amplitude(SIM, T[:5]))


def test_shorter_than_one_period():
    t = T[:12]  # 5.5 ms of an 11.4 ms period
    with pytest.raises(FitError, match="fewer than one oscillation period"):
        fit_damped_mode(t, simulated_amplitude(SIM, t))


def test_constant_record():
    with pytest.raises(FitError, match="no oscillation: it is constant"):
        fit_damped_mode(T, np.full(T.size, 5.0))


def test_noise_only_is_rejected():
    rng = np.random.default_rng(2)
    with pytest.raises(FitError, match="no oscillation"):
        fit_damped_mode(T, 5.0 + 0.05 * rng.standard_normal(T.size))


def test_monotone_decay_is_rejected():
    rng = np.random.default_rng(4)
    a = 5.0 + np.exp(-T / 0.02) + 1e-3 * rng.standard_normal(T.size)
    with pytest.raises(FitError, match="fewer than one oscillation period"):
        fit_damped_mode(T, a)


def test_growing_oscillation_is_rejected():
    a = 5.0 + np.exp(20 * T) * np.cos(550 * T)
    with pytest.raises(FitError, match="growing amplitude"):
        fit_damped_mode(T, a)


def test_non_finite_and_non_increasing():
    a = simulated_amplitude(SIM, T)
    bad = a.copy()
    bad[7] = np.nan
    with pytest.raises(FitError, match="sample 7"):
        fit_damped_mode(T, bad)
    t = T.copy()
    t[9] = t[8]
    with pytest.raises(FitError, match="sample 9: time"):
        fit_damped_mode(t, a)
