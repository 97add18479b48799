"""Free-free beam modes of the airborne strip (SI "Experiments with a curved strip").

After lift-off both ends of the strip are free.  Implements the airborne problem of
SI sec:experiments: the dimensionless beam equation SI eq:linearized_beam_damped
without gravity (a uniform load only accelerates the centre of mass, see
docs/experiments.md),

    Z_XXXX + Z_TT + H Z_T = 0,   Z_XX = kappa0/|kappa0|,  Z_XXX = 0  at X = 0, 1,

split as Z = w(X) + zeta(X, T) with the natural shape w'' = kappa0/|kappa0| and
zeta free-free.  The elastic modes of zeta are

    phi_n(X) = cosh k X + cos k X - sigma_n (sinh k X + sin k X),
    sigma_n  = (cosh k - cos k) / (sinh k - sin k),

with k = k_n the positive roots of cos k cosh k = 1 (SI eq. after the mode sum), and
each mode evolves as exp(-H T/2) cos(omega_n T + phi_n) with
omega_n = sqrt(k_n^4 - H^2/4).  The SI prints sigma_n as
(cos k + cosh k)/(sinh k - sin k) (a sign typo: that shape violates Z_XX = 0 at the
ends, see tests/test_freebeam.py).  All quantities are dimensionless.
"""

from __future__ import annotations

import functools
import math

import numpy as np

# Brent's zero (lamsa.core._brent, checked against scipy.optimize.brentq in
# tests/test_brent.py; the same roots bit for bit here): importing scipy.optimize costs ~0.5 s
# of CPU, which every `lamsa simulate-tracks` paid while building its parser (issue 17:
# validate before importing heavy layers)
from ._brent import brentq
from ._validate import check_int, check_nonnegative, check_positive, check_real

__all__ = [
    "K1",
    "freefree_roots",
    "freefree_mode",
    "mode_norm_factor",
    "freefree_omega",
    "damping_from_ratio",
    "damping_from_ratio_derivative",
    "ratio_from_damping",
    "midpoint_sag",
]

#: First root of cos k cosh k = 1 (computed in tests to 1e-14; kept here for docs).
K1 = 4.730040744862704


def _char(k: float) -> float:
    """cos k - 1/cosh k: the same roots as cos k cosh k = 1 but bounded (|f| <= 2)."""
    return math.cos(k) - 1.0 / math.cosh(k)


def freefree_roots(n: int) -> np.ndarray:
    """The first ``n`` positive roots k_1 < ... < k_n of cos k cosh k = 1.

    Implements the characteristic equation of SI sec:experiments.  Root n lies in
    the bracket (n pi, (n+1) pi), where cos k - sech k changes sign (checked here;
    no other root exists in (0, pi) beyond the rigid-body root k = 0, see the
    tests).  Each root is polished by ``brentq`` to machine precision.

    Parameters
    ----------
    n : int
        Number of roots, n >= 1.

    Returns
    -------
    numpy.ndarray
        k_n [-], tending to (2n + 1) pi / 2.
    """
    n = check_int("n", n, minimum=1)
    roots = np.empty(n)
    for i in range(1, n + 1):
        a, b = i * math.pi, (i + 1) * math.pi
        fa, fb = _char(a), _char(b)
        if not fa * fb < 0:  # pragma: no cover - guaranteed by the sign of cos at i pi
            raise RuntimeError(f"no sign change of cos k cosh k - 1 in [{a}, {b}]")
        roots[i - 1] = brentq(_char, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
    return roots


def _sigma_parts(k: float) -> tuple[float, float]:
    """(sigma, (1 - sigma) e^k / 2) computed without cancellation for large k."""
    s, c = math.sin(k), math.cos(k)
    em = math.exp(-k)
    # sinh k - sin k = (1 - e^{-2k} - 2 sin k e^{-k}) e^k / 2
    denom_scaled = 1.0 - em * em - 2.0 * s * em  # (sinh k - sin k) * 2 e^{-k}
    sigma = (1.0 + em * em - 2.0 * c * em) / denom_scaled  # (cosh k - cos k)/(sinh k - sin k)
    # 1 - sigma = (cos k - sin k - e^{-k}) / (sinh k - sin k)
    half_one_minus_sigma_ek = (c - s - em) / denom_scaled  # (1 - sigma) e^k / 2
    return sigma, half_one_minus_sigma_ek


def _raw_mode(k: float, X: np.ndarray, derivative: int) -> np.ndarray:
    sigma, a_scaled = _sigma_parts(k)
    m = derivative
    kx = k * X
    # phi = (1-s)/2 e^{kX} + (1+s)/2 e^{-kX} + cos kX - s sin kX, differentiated m times.
    grow = a_scaled * np.exp(k * (X - 1.0))
    decay = 0.5 * (1.0 + sigma) * np.exp(-kx) * (-1.0) ** m
    shift = m * math.pi / 2
    trig = np.cos(kx + shift) - sigma * np.sin(kx + shift)
    return k**m * (grow + decay + trig)


_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(200)


@functools.lru_cache(maxsize=256)
def _norm_factor(k: float) -> float:
    X = 0.5 * (_GL_NODES + 1.0)
    val = _raw_mode(k, X, 0)
    return 1.0 / math.sqrt(0.5 * float(np.sum(_GL_WEIGHTS * val * val)))


def mode_norm_factor(k: float) -> float:
    """1 / sqrt(int_0^1 phi^2 dX) for the unnormalized mode phi of SI sec:experiments.

    Computed by Gauss-Legendre quadrature (beyond the paper); equals 1 to rounding
    for every root of cos k cosh k = 1 (a classical identity, checked in the tests).
    """
    return _norm_factor(check_positive("k", k))


def freefree_mode(k: float, X, derivative: int = 0, *, normalize: bool = True) -> np.ndarray:
    """Free-free mode shape phi(X) for wavenumber ``k`` (or its X-derivative).

    Implements the mode of the separable solution zeta(X, T) in SI sec:experiments
    with the corrected coefficient sigma = (cosh k - cos k)/(sinh k - sin k), evaluated
    in a form free of the cosh - sinh cancellation.

    Parameters
    ----------
    k : float
        Wavenumber; a root of cos k cosh k = 1 for a true mode [-].
    X : array_like
        Position along the strip, 0 <= X <= 1 [-].
    derivative : int
        Order of the X-derivative, 0..4.
    normalize : bool
        Scale so that int_0^1 phi^2 dX = 1 (phi(0) > 0).

    Returns
    -------
    numpy.ndarray
        phi^(derivative)(X) [-].
    """
    k = check_positive("k", k)
    derivative = check_int("derivative", derivative, minimum=0)
    if derivative > 4:
        raise ValueError(f"derivative must be an integer in [0, 4], got {derivative!r}")
    X = np.asarray(X, dtype=float)
    out = _raw_mode(k, X, derivative)
    if normalize:
        out = out * mode_norm_factor(k)
    return out


def freefree_omega(k: float, H: float) -> float:
    """Damped angular frequency omega_n = sqrt(k_n^4 - H^2/4) [-] (SI sec:experiments).

    The SI prints the same quantity as (H/2) sqrt(4 k^4/H^2 - 1).  Raises
    ``ValueError`` for an overdamped mode, H >= 2 k^2.
    """
    k = check_positive("k", k)
    H = check_nonnegative("H", H)
    disc = k**4 - 0.25 * H * H
    if not disc > 0:
        raise ValueError(
            f"H must be < 2 k^2 = {2 * k * k:.6g} for an oscillating mode (allowed range: "
            f"[0, {2 * k * k:.6g})), got {H!r}"
        )
    return math.sqrt(disc)


def ratio_from_damping(H: float, k: float = K1) -> float:
    """Decay rate over angular frequency, (H/2)/omega_n [-] (SI sec:experiments).

    Both are divided by the same time scale, so the ratio is the same with or without
    dimensions: this is how H is identified without material constants.
    """
    return 0.5 * check_nonnegative("H", H) / freefree_omega(k, H)


def damping_from_ratio(ratio: float, k: float = K1) -> float:
    """H from the ratio r = decay rate / angular frequency of mode k (beyond the paper).

    Inverts r = (H/2)/sqrt(k^4 - H^2/4):  H = 2 r k^2 / sqrt(1 + r^2).
    Derived in docs/experiments.md and checked with sympy in the tests.

    Parameters
    ----------
    ratio : float
        r >= 0 [-].
    k : float
        Wavenumber of the fitted mode (k_1 for the fundamental) [-].
    """
    ratio = check_nonnegative("ratio", ratio)
    k = check_positive("k", k)
    return 2.0 * ratio * k * k / math.sqrt(1.0 + ratio * ratio)


def damping_from_ratio_derivative(ratio: float, k: float = K1) -> float:
    """dH/dr = 2 k^2 (1 + r^2)^(-3/2), for the delta-method standard error of H."""
    ratio = check_real("ratio", ratio)
    return 2.0 * k * k * (1.0 + ratio * ratio) ** -1.5


def midpoint_sag(k: float) -> float:
    """phi(1/2) - (phi(0) + phi(1))/2 for the normalized mode [-] (beyond the paper).

    The three tracked points are X = 0, 1/2, 1; to linear order the altitude of their
    triangle changes by this number times the modal coordinate.  It vanishes for the
    antisymmetric modes (n even), so a(t) sees only n = 1, 3, 5, ...
    (docs/experiments.md).
    """
    vals = freefree_mode(k, np.array([0.0, 0.5, 1.0]))
    return float(vals[1] - 0.5 * (vals[0] + vals[2]))
