"""ModalSeries.Q0_period_samples (one FFT) against the direct sum ModalSeries.Q0, and the
no-jump certificate of jump() unchanged by it (issue 20: the full reproduction)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lamsa.core.shell.jump as J
from lamsa.core.shell.modal import ModalSeries, ShellParameters

P = 2.0 / math.pi


@pytest.mark.parametrize("beta, tau, H, modes, n", [
    (0.773, 0.5255, 0.0, 235, 4001),
    (5.0, 0.05, 0.3, 61, 2000),
    (30.0, 0.003, 1.0, 401, 9973),  # a prime number of samples (Bluestein FFT)
    (1.0, 1.0, 0.0, 1, 7),
])
def test_fft_samples_equal_direct_sum(beta, tau, H, modes, n):
    s = ModalSeries(ShellParameters(beta, tau, H, -1), modes)
    fast = s.Q0_period_samples(n)
    direct = s.Q0(np.linspace(0.0, P, n + 1))
    Om = (s.n * math.pi) ** 2
    amp = float(np.sum(np.abs(s._c) * (np.abs(s._a) + np.abs(s._b) / Om)))
    # rounding: the direct sum's phases Om_n T carry eps Om_max P each (cos of a large
    # argument), the FFT ~eps log2(n) per unit amplitude; 64 eps covers the sums' own
    # rounding
    tol = amp * np.finfo(float).eps * (64 + Om.max() * P + math.log2(n))
    np.testing.assert_allclose(fast, direct, rtol=0, atol=tol)


def _direct_lower_bound(series):
    """jump._q0_lower_bound as it was before the FFT (direct sums at linspace samples)."""
    F0, R_inf, LQ = series.params.F0, series.params.R_inf, abs(series.params.F0) * series.Q0_lipschitz()
    n = 2000
    while True:
        vmin = float(np.min(-F0 * series.Q0(np.linspace(0.0, P, n + 1))))
        slack = 0.5 * LQ * (P / n)
        gap = vmin + R_inf
        if gap <= 0 or slack <= 0.25 * gap or n >= 4_000_000:
            return vmin - slack
        n = int(min(4_000_000, n * max(2.0, 1.5 * slack / (0.25 * gap))))


@pytest.mark.parametrize("beta, tau, H", [(0.5, 0.3, 0.0), (2.0, 1.5, 0.05), (8.0, 3.0, 0.0)])
def test_lower_bound_unchanged(beta, tau, H):
    s = ModalSeries(ShellParameters(beta, tau, H, -1), 41)
    new = J._q0_lower_bound(s)
    old = _direct_lower_bound(ModalSeries(ShellParameters(beta, tau, H, -1), 41))
    # the same samples, so the same slack; the minima differ by the rounding bound of the
    # test above (|F0| times it), far below the gaps the certificate compares
    assert abs(new - old) <= 1e-11 * max(1.0, abs(old))
