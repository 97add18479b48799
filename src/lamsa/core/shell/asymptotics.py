"""Asymptotic estimates of the phase boundary (SI "Asymptotic expressions of the phase boundary").

Implements SI eq:tauboundary, eq:betacrit and the rough estimate from
eq:cond_betacrit, re-derived from the regular modal form of
:mod:`lamsa.core.shell.modal` (R = 1/(2 beta) - F0 S, F0 = -6 + 5/(8 beta) for the arch):

* tau >> 1, T >> tau, H = 0: a_n ~ 1/(lambda_n tau^2) -> 0, b_n ~ 1/tau, so
  S ~ sum_n c_n sin((n pi)^2 T)/((n pi)^2 tau) and, with F0 -> -6 (beta >> 1),
  R ~ 1/(2 beta) + 12 sum_n sin(n pi/2) sin(n^2 pi^2 T)/(n^3 pi^3 tau) (SI eq:Rasym1).
  Keeping n = 1 at its minimum sin(pi^2 T) = -1: 1/(2 beta) = 12/(pi^3 tau), i.e.
  tau_boundary = 24 beta/pi^3.
* tau -> 0, T >> tau: a_n -> 1, h_n -> cos(omega_n T), S ~ sum_n c_n cos((n pi)^2 T)
  (SI eq:Rasym2).  The n = 1 term has R(T, 1) = 1/(2 beta) - F0 (2/pi) cos(pi^2 T)
  with minimum 1/(2 beta) + (2/pi) F0 (F0 < 0); the paper's condition
  "minimum of R(T, 1) = 1" (the RMS of the other modes taken as ~1) gives
  1/(2 beta) + (2/pi)(-6 + 5/(8 beta)) = 1, i.e.
  beta_crit = (1/2 + 5/(4 pi))/(1 + 12/pi) = (5 + 2 pi)/(4 (12 + pi)) ~ 0.18629,
  which equals the main text's (1/2)(5/2 + pi)/(12 + pi).
* F0 = 0 (no latch force needed to hold Z0(1/2) = 0): beta = 5/48 ~ 0.104.
"""

from __future__ import annotations

import math

import numpy as np

from .._validate import check_nonnegative

__all__ = ["tau_boundary", "beta_crit", "beta_crit_main_text", "beta_zero_force", "TAU_SLOPE"]

#: slope of SI eq:tauboundary, 24/pi^3
TAU_SLOPE = 24.0 / math.pi**3


def tau_boundary(beta):
    """Asymptotic phase boundary tau_boundary(beta) = 24 beta/pi^3 (SI eq:tauboundary).

    Valid for beta >> 1, H << 1 (see docs/phase.md for where it holds).

    Parameters
    ----------
    beta : float or array_like
        Elastogravity number >= 0 [-].
    """
    b = np.asarray(beta, dtype=float)
    if np.any(~np.isfinite(b)) or np.any(b < 0):
        raise ValueError("beta must be finite and >= 0")
    out = TAU_SLOPE * b
    return float(out) if out.ndim == 0 else out


def beta_crit() -> float:
    """Asymptotic minimal beta for jumping, (5 + 2 pi)/(4 (12 + pi)) (SI eq:betacrit)."""
    return (5.0 + 2.0 * math.pi) / (4.0 * (12.0 + math.pi))


def beta_crit_main_text() -> float:
    """The main text's form (1/2)(5/2 + pi)/(12 + pi) of the same number."""
    return 0.5 * (2.5 + math.pi) / (12.0 + math.pi)


def beta_zero_force(sign: int = -1) -> float:
    """beta with F0 = 6 sign + 5/(8 beta) = 0 (SI eq:cond_betacrit): 5/48 for the arch."""
    if sign != -1:
        raise ValueError("F0 > 0 for every beta when sign = +1")
    return 5.0 / 48.0


def first_mode_minimum(beta) -> np.ndarray:
    """min_T R(T, 1) = 1/(2 beta) + (2/pi) F0 of the one-mode tau -> 0 limit (SI eq:Rasym2), arch."""
    b = np.asarray(beta, dtype=float)
    check_nonnegative("beta", float(np.min(b)))
    F0 = -6.0 + 5.0 / (8.0 * b)
    return 0.5 / b + (2.0 / math.pi) * F0
