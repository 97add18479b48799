"""Damping H and frequency from the airborne oscillations of a tracked strip.

Implements the fit of SI sec:experiments: the amplitude a(t) = d_z/d_x^2 of the
triangle of the three tracked points is fitted with the damped fundamental free-free
mode,

    a(t) = a_eq + exp(-lambda (t - t_0)) [B cos(omega (t - t_0)) + C sin(omega (t - t_0))],

where lambda = H/(2 t_s) is the decay rate and omega = omega_1/t_s the angular
frequency, omega_1 = sqrt(k_1^4 - H^2/4).  The ratio r = lambda/omega does not contain
t_s, so H = 2 r k_1^2 / sqrt(1 + r^2) needs no material constants; with the material
constants (t_s known) the decay rate alone gives a second estimate H = 2 lambda t_s.
Derivation and checks: docs/experiments.md.

The fit is nonlinear least squares (``scipy.optimize.least_squares``, analytic
Jacobian) started from estimates taken from the data (periodogram peak for omega,
log of the per-period envelope for lambda, then linear least squares for a_eq, B, C).
Standard errors come from the Jacobian at the optimum, s^2 (J^T J)^-1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from .core._validate import check_positive
from .core.freebeam import K1, damping_from_ratio, damping_from_ratio_derivative, freefree_omega
from .tracks import Tracks, strip_time_scale

__all__ = ["FitError", "FitResult", "fit_damped_mode", "fit_damping", "fit_tracks"]

PARAM_NAMES = ("offset", "B", "C", "decay_rate", "omega")

#: Minimum number of frames: 5 parameters plus enough residual degrees of freedom
#: for a meaningful s^2.
MIN_SAMPLES = 10

#: An oscillation is accepted only if its initial amplitude exceeds this many standard
#: errors.  Fits to pure noise reach about 4 (the largest periodogram peak of N/2
#: independent frequencies); see tests/test_fitting.py::test_noise_only_is_rejected.
MIN_SNR = 8.0


class FitError(ValueError):
    """The record cannot be fitted by a damped oscillation (message says why)."""


@dataclass(frozen=True, eq=False)
class FitResult:
    """Result of fitting the damped fundamental mode to a(t) (SI sec:experiments).

    Attributes
    ----------
    H, H_stderr : float
        Damping from the ratio decay rate / angular frequency [-] and its standard error.
    decay_rate, decay_rate_stderr : float
        lambda = H/(2 t_s) [1/s].
    omega, omega_stderr : float
        Angular frequency omega_1/t_s [rad/s].
    frequency_hz : float
        omega / (2 pi) [Hz].
    omega_1_dimensionless : float
        omega_1 = sqrt(k_1^4 - H^2/4) for the fitted H [-].
    time_scale_fit : float
        t_s implied by the fit, omega_1_dimensionless / omega [s].
    offset, amplitude, phase : float
        a_eq [1/m]; initial amplitude sqrt(B^2 + C^2) [1/m]; phase phi with
        a - a_eq = amplitude e^{-lambda tau} cos(omega tau + phi) [rad].
    residual_rms : float
        Root mean square of the residuals of a(t) [1/m].
    n_samples : int
        Number of frames fitted.
    params, stderr : dict
        The raw parameters (offset, B, C, decay_rate, omega) and their standard errors.
    covariance : numpy.ndarray
        5 x 5 covariance of the raw parameters.
    t, a, residuals : numpy.ndarray
        The data [s], [1/m] and model - data [1/m].
    t_ref : float
        Time origin tau = t - t_ref of B, C [s] (first frame).
    snr : float
        amplitude / its standard error [-].
    time_scale, H_from_time_scale, H_from_time_scale_stderr : float or None
        With material constants: t_s [s] and the independent estimate 2 lambda t_s.
    warnings : tuple of str
        E.g. the two estimates of H disagree.
    optimizer : scipy.optimize.OptimizeResult
        The optimizer's own result.
    success, status, message
        From the optimizer.
    """

    H: float
    H_stderr: float
    decay_rate: float
    decay_rate_stderr: float
    omega: float
    omega_stderr: float
    frequency_hz: float
    omega_1_dimensionless: float
    time_scale_fit: float
    offset: float
    amplitude: float
    phase: float
    residual_rms: float
    n_samples: int
    params: dict
    stderr: dict
    covariance: np.ndarray
    t: np.ndarray
    a: np.ndarray
    residuals: np.ndarray
    t_ref: float
    snr: float
    optimizer: OptimizeResult
    success: bool
    status: int
    message: str
    time_scale: float | None = None
    H_from_time_scale: float | None = None
    H_from_time_scale_stderr: float | None = None
    warnings: tuple = field(default=())

    @property
    def omega_1(self) -> float:
        """Angular frequency of the fitted fundamental [rad/s] (= ``omega``)."""
        return self.omega

    def model(self, t) -> np.ndarray:
        """The fitted a(t) [1/m] at times ``t`` [s]."""
        return _model(np.asarray(t, dtype=float) - self.t_ref, self._p)

    def envelope(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper envelopes a_eq -/+ amplitude e^{-lambda tau} [1/m]."""
        tau = np.asarray(t, dtype=float) - self.t_ref
        e = self.amplitude * np.exp(-self.decay_rate * tau)
        return self.offset - e, self.offset + e

    @property
    def _p(self) -> np.ndarray:
        return np.array([self.params[n] for n in PARAM_NAMES])

    def to_dict(self) -> dict:
        """The JSON summary used by ``lamsa fit-damping --json``."""
        out = {
            "H": self.H,
            "H_stderr": self.H_stderr,
            "decay_rate": self.decay_rate,
            "decay_rate_stderr": self.decay_rate_stderr,
            "frequency_hz": self.frequency_hz,
            "omega_1": self.omega,
            "omega_1_stderr": self.omega_stderr,
            "omega_1_dimensionless": self.omega_1_dimensionless,
            "time_scale_fit": self.time_scale_fit,
            "offset": self.offset,
            "amplitude": self.amplitude,
            "residual_rms": self.residual_rms,
            "n_samples": self.n_samples,
            "snr": self.snr,
        }
        if self.time_scale is not None:
            out["time_scale"] = self.time_scale
            out["H_from_time_scale"] = self.H_from_time_scale
            out["H_from_time_scale_stderr"] = self.H_from_time_scale_stderr
        out["warnings"] = list(self.warnings)
        out["message"] = self.message
        return out


def _model(tau: np.ndarray, p: np.ndarray) -> np.ndarray:
    c, B, C, lam, w = p
    e = np.exp(-lam * tau)
    return c + e * (B * np.cos(w * tau) + C * np.sin(w * tau))


def _jacobian(tau: np.ndarray, p: np.ndarray) -> np.ndarray:
    _, B, C, lam, w = p
    e = np.exp(-lam * tau)
    cs, sn = np.cos(w * tau), np.sin(w * tau)
    osc = B * cs + C * sn
    return np.column_stack(
        [np.ones_like(tau), e * cs, e * sn, -tau * e * osc, tau * e * (C * cs - B * sn)]
    )


def _linear_part(tau, a, lam, w):
    """Least-squares (offset, B, C) for fixed decay rate and frequency."""
    e = np.exp(-lam * tau)
    A = np.column_stack([np.ones_like(tau), e * np.cos(w * tau), e * np.sin(w * tau)])
    coef, *_ = np.linalg.lstsq(A, a, rcond=None)
    return coef


def _initial_guess(tau: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, float]:
    """(p0, cycles): start values from the data and the cycles of the periodogram peak."""
    duration = tau[-1] - tau[0]
    n = tau.size
    # Periodogram on a uniform grid (frames may be unevenly spaced), zero-padded 16x.
    grid = np.linspace(tau[0], tau[-1], n)
    y = np.interp(grid, tau, a)
    y = y - y.mean()
    nfft = 16 * int(2 ** math.ceil(math.log2(n)))
    spec = np.abs(np.fft.rfft(y, nfft))
    freqs = np.fft.rfftfreq(nfft, d=grid[1] - grid[0])
    i = int(np.argmax(spec[1:])) + 1
    if 1 <= i < spec.size - 1:  # parabolic refinement of the peak
        s0, s1, s2 = spec[i - 1], spec[i], spec[i + 1]
        den = s0 - 2 * s1 + s2
        shift = 0.5 * (s0 - s2) / den if den != 0 else 0.0
        f0 = freqs[i] + shift * (freqs[1] - freqs[0])
    else:
        f0 = freqs[i]
    cycles = f0 * duration
    w0 = 2 * math.pi * f0
    # Decay from the log of the largest |a - mean| in each period-long window.
    lam0 = 0.0
    if w0 > 0 and cycles >= 2:
        period = 2 * math.pi / w0
        centre = a - a.mean()
        edges = np.arange(tau[0], tau[-1] + period, period)
        tt, amp = [], []
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (tau >= lo) & (tau < hi)
            if np.count_nonzero(sel) >= 2:
                j = np.argmax(np.abs(centre[sel]))
                tt.append(tau[sel][j])
                amp.append(abs(centre[sel][j]))
        amp = np.asarray(amp)
        if amp.size >= 2 and np.all(amp > 0):
            slope = np.polyfit(np.asarray(tt), np.log(amp), 1)[0]
            lam0 = max(0.0, -slope)
    c, B, C = _linear_part(tau, a, lam0, w0)
    return np.array([c, B, C, lam0, w0]), cycles


def fit_damped_mode(t, a, *, time_scale: float | None = None, rtol: float = 0.1) -> FitResult:
    """Fit the damped fundamental free-free mode to an amplitude record a(t).

    Implements the fit of SI sec:experiments (fig:airborne), with H identified from
    the ratio of decay rate to frequency (docs/experiments.md).

    Parameters
    ----------
    t : array_like
        Times, strictly increasing [s].
    a : array_like
        Amplitude a(t) = d_z/d_x^2 [1/m] (any quantity proportional to it works).
    time_scale : float, optional
        t_s = (rho h l^4/(E I))^(1/2) [s]; gives the second estimate
        H_from_time_scale = 2 lambda t_s.
    rtol : float
        The two estimates of H "disagree" (a warning) when they differ by more than
        ``rtol`` relatively and by more than three standard errors of the difference.

    Returns
    -------
    FitResult

    Raises
    ------
    FitError
        Fewer than :data:`MIN_SAMPLES` frames; non-finite values; time not increasing;
        constant a(t); less than one period in the record; no significant oscillation;
        a growing oscillation; the optimizer failed (its message is quoted).
    """
    t = np.asarray(t, dtype=float).ravel()
    a = np.asarray(a, dtype=float).ravel()
    if t.shape != a.shape:
        raise FitError(f"t and a must have the same length, got {t.size} and {a.size}")
    n = t.size
    if n < MIN_SAMPLES:
        raise FitError(f"too few samples: {n} frames, need at least {MIN_SAMPLES}")
    bad = np.flatnonzero(~(np.isfinite(t) & np.isfinite(a)))
    if bad.size:
        raise FitError(
            f"sample {bad[0]} (t={t[bad[0]]!r}): a(t) is not finite "
            "(coinciding end points or NaN)"
        )
    dt = np.diff(t)
    if np.any(dt <= 0):
        j = int(np.flatnonzero(dt <= 0)[0]) + 1
        raise FitError(f"sample {j}: time t={t[j]!r} does not increase (previous {t[j - 1]!r})")
    if time_scale is not None:
        time_scale = check_positive("time_scale", time_scale)
    rtol = check_positive("rtol", rtol)
    scale = float(np.max(np.abs(a)))
    if np.ptp(a) <= 1e-12 * scale:
        raise FitError("a(t) shows no oscillation: it is constant over the record")

    t_ref = float(t[0])
    tau = t - t_ref
    duration = float(tau[-1])
    p0, cycles = _initial_guess(tau, a)
    if cycles < 1:
        raise FitError(
            f"a(t) completes fewer than one oscillation period in the record (about "
            f"{cycles:.2g} cycles of its dominant frequency over {duration:.4g} s): record "
            "at least one full period of the fundamental"
        )
    # Work in units of the record length and of the data's spread: all parameters O(1).
    ys = float(np.std(a)) or 1.0
    unit = np.array([ys, ys, ys, 1.0 / duration, 1.0 / duration])
    s = tau / duration
    y = a / ys

    def fun(q):
        return _model(s, q) - y

    def jac(q):
        return _jacobian(s, q)

    res = least_squares(fun, p0 / unit, jac=jac, method="lm", xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=2000)
    if not res.success:
        raise FitError(f"the least-squares fit failed: {res.message}")
    p = res.x * unit
    if p[4] < 0:  # (B, C, omega) -> (B, -C, -omega) is the same curve
        p[2], p[4] = -p[2], -p[4]
    resid = _model(tau, p) - a
    dof = n - p.size
    s2 = float(resid @ resid) / dof
    J = _jacobian(tau, p)
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        raise FitError("the fit is degenerate (singular Jacobian): a(t) shows no oscillation") from None
    if not np.all(np.isfinite(cov)):
        raise FitError("the fit is degenerate (singular Jacobian): a(t) shows no oscillation")
    err = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    c, B, C, lam, w = (float(v) for v in p)

    amplitude = math.hypot(B, C)
    g_amp = np.array([0.0, B, C, 0.0, 0.0]) / amplitude if amplitude > 0 else np.zeros(5)
    amp_err = math.sqrt(max(float(g_amp @ cov @ g_amp), 0.0))
    snr = amplitude / amp_err if amp_err > 0 else math.inf
    fitted_cycles = w * duration / (2 * math.pi)
    if fitted_cycles < 1:
        raise FitError(
            f"a(t) completes fewer than one oscillation period in the record (fitted "
            f"frequency {w / (2 * math.pi):.4g} Hz gives {fitted_cycles:.2g} cycles over "
            f"{duration:.4g} s): record at least one full period of the fundamental"
        )
    if not snr >= MIN_SNR:
        raise FitError(
            f"a(t) shows no oscillation: the best damped oscillation has amplitude "
            f"{amplitude:.3g} +/- {amp_err:.2g} 1/m, below {MIN_SNR:g} standard errors"
        )
    if w * np.median(dt) > 0.9 * math.pi:
        raise FitError(
            f"the fitted frequency {w / (2 * math.pi):.4g} Hz is at the Nyquist limit of the "
            f"frame rate {1 / np.median(dt):.4g} fps: the record is under-sampled"
        )
    if lam < -3 * err[3]:
        raise FitError(
            f"a(t) oscillates with growing amplitude (decay rate {lam:.4g} +/- {err[3]:.2g} "
            "1/s): not a damped free oscillation"
        )

    r = lam / w
    grad_r = np.array([0.0, 0.0, 0.0, 1.0 / w, -lam / (w * w)])
    r_err = math.sqrt(max(float(grad_r @ cov @ grad_r), 0.0))
    H = math.copysign(damping_from_ratio(abs(r), K1), r)
    dHdr = damping_from_ratio_derivative(r, K1)
    H_err = abs(dHdr) * r_err
    omega1 = freefree_omega(K1, abs(H))
    warnings: list[str] = []
    H_ts = H_ts_err = None
    if time_scale is not None:
        H_ts = 2.0 * lam * time_scale
        H_ts_err = 2.0 * time_scale * float(err[3])
        g_diff = dHdr * grad_r - np.array([0.0, 0.0, 0.0, 2.0 * time_scale, 0.0])
        diff_err = math.sqrt(max(float(g_diff @ cov @ g_diff), 0.0))
        diff = H_ts - H
        if abs(diff) > rtol * abs(H) and abs(diff) > 3.0 * diff_err:
            try:
                f_pred = f"{freefree_omega(K1, abs(H_ts)) / time_scale / (2 * math.pi):.4g} Hz"
            except ValueError:
                f_pred = "no oscillation"
            warnings.append(
                f"the two estimates of H disagree: {H:.4g} +/- {H_err:.2g} from the decay/"
                f"frequency ratio, {H_ts:.4g} +/- {H_ts_err:.2g} from the time scale "
                f"t_s = {time_scale:.4g} s; measured frequency {w / (2 * math.pi):.4g} Hz, "
                f"material constants predict {f_pred}: check l, h, rho, E"
            )
    phase = math.atan2(-C, B)
    return FitResult(
        H=H, H_stderr=H_err, decay_rate=lam, decay_rate_stderr=float(err[3]),
        omega=w, omega_stderr=float(err[4]), frequency_hz=w / (2 * math.pi),
        omega_1_dimensionless=omega1, time_scale_fit=omega1 / w, offset=c,
        amplitude=amplitude, phase=phase,
        residual_rms=float(np.sqrt(np.mean(resid**2))), n_samples=n,
        params=dict(zip(PARAM_NAMES, map(float, p))),
        stderr=dict(zip(PARAM_NAMES, map(float, err))), covariance=cov, t=t, a=a,
        residuals=resid, t_ref=t_ref, snr=snr, optimizer=res, success=bool(res.success),
        status=int(res.status), message=str(res.message), time_scale=time_scale,
        H_from_time_scale=H_ts, H_from_time_scale_stderr=H_ts_err, warnings=tuple(warnings),
    )


def fit_tracks(tracks: Tracks, *, length=None, thickness=None, density=None, modulus=None,
               time_scale=None, rtol: float = 0.1) -> FitResult:
    """Fit H from tracked points (SI sec:experiments): a(t) = d_z/d_x^2, then
    :func:`fit_damped_mode`.

    The material constants (length [m], thickness [m], density [kg/m^3], modulus [Pa])
    are optional but go together; they give t_s (:func:`lamsa.tracks.strip_time_scale`)
    and the second estimate of H.  ``time_scale`` [s] may be given instead.
    """
    given = {k: v for k, v in dict(length=length, thickness=thickness, density=density,
                                   modulus=modulus).items() if v is not None}
    if given and len(given) != 4:
        missing = sorted({"length", "thickness", "density", "modulus"} - set(given))
        raise ValueError(f"material constants go together: missing {', '.join(missing)}")
    if given and time_scale is not None:
        raise ValueError("give either the material constants or time_scale, not both")
    if given:
        time_scale = strip_time_scale(length, thickness, density, modulus)
    return fit_damped_mode(tracks.t, tracks.amplitude(), time_scale=time_scale, rtol=rtol)


#: The name used in STYLE.md and the issue.
fit_damping = fit_tracks
