"""Brent's bracketing root finder and bounded minimiser for scalar functions.

Beyond the paper (numerics only).  These are the two algorithms of R. P. Brent,
*Algorithms for Minimization without Derivatives* (Prentice-Hall 1973; Dover 2002),
chapter 4 ("zero") and chapter 5 ("localmin"), written here from the book's description.
``scipy.optimize.brentq`` and ``minimize_scalar(method="bounded")`` implement the same
algorithms; they are not used on the path of every jump because importing
``scipy.optimize`` costs more CPU time (~0.6 s: it pulls in scipy.linalg, scipy.sparse
and the array-API layer) than the whole solve of ``lamsa jump`` (issue 20, cold start).
``tests/test_brent.py`` checks both against scipy on fixed and random functions.
"""

from __future__ import annotations

import math
from typing import Callable

__all__ = ["brentq", "fminbound"]

_EPS = 2.220446049250313e-16  # float64 machine epsilon


def brentq(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
           rtol: float = 4 * _EPS, maxiter: int = 100) -> float:
    """A root of ``f`` in [a, b], where f(a) and f(b) have opposite signs (or one is 0).

    Brent's method (inverse quadratic interpolation or secant steps, kept inside the
    bracket and falling back to bisection when they do not shrink it fast enough).  The
    returned x lies within ``xtol + rtol |x|`` of a sign change of f.  Raises ValueError if
    [a, b] is not a bracket or ``maxiter`` iterations do not converge.
    """
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    if (fa > 0) == (fb > 0):
        raise ValueError("brentq: f(a) and f(b) must have different signs")
    if not (xtol > 0 and rtol >= 4 * _EPS):
        raise ValueError(f"brentq: need xtol > 0 and rtol >= 4 eps, got {xtol!r}, {rtol!r}")
    # b: best estimate; a: previous b; c: the other end of the bracket (f(b) f(c) < 0)
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0) == (fc > 0):  # keep the root between b and c
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):  # b the end with the smaller |f|
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if fb == 0.0 or abs(m) <= tol:
            return float(b)
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # two points: secant step
                p = 2.0 * m * s
                q = 1.0 - s
            else:  # three points: inverse quadratic interpolation
                q = fa / fc
                r = fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            else:
                p = -p
            # accept the step if it falls well inside the bracket and shrinks faster than
            # the step before last; otherwise bisect
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = float(f(b))
    raise ValueError(f"brentq: no convergence in {maxiter} iterations")


def fminbound(f: Callable[[float], float], a: float, b: float, *, xatol: float = 1e-5,
              maxiter: int = 500) -> tuple[float, float]:
    """A local minimum of ``f`` on [a, b]: returns (x, f(x)).

    Brent's localmin: golden-section steps, replaced by parabolic interpolation through
    the three best points when that step is acceptable; x is located to about
    ``xatol + sqrt(eps) |x|``.  Raises ValueError if a > b.
    """
    if not a <= b:
        raise ValueError(f"fminbound: need a <= b, got {a!r}, {b!r}")
    golden = 0.5 * (3.0 - math.sqrt(5.0))  # (3 - sqrt 5)/2, the golden-section fraction
    sqrt_eps = math.sqrt(_EPS)
    x = w = v = a + golden * (b - a)
    fx = fw = fv = float(f(x))
    d = e = 0.0
    for _ in range(maxiter):
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol1
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            break
        parabolic = False
        if abs(e) > tol1:  # try a parabola through x, w, v
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0:
                p = -p
            q = abs(q)
            if abs(p) < abs(0.5 * q * e) and q * (a - x) < p < q * (b - x):
                e, d = d, p / q
                u = x + d
                if (u - a) < tol2 or (b - u) < tol2:  # not too close to the ends
                    d = math.copysign(tol1, xm - x)
                parabolic = True
        if not parabolic:  # golden section into the larger part
            e = (b - x) if x < xm else (a - x)
            d = golden * e
        u = x + (d if abs(d) >= tol1 else math.copysign(tol1, d))
        fu = float(f(u))
        if fu <= fx:
            if u < x:
                b = x
            else:
                a = x
            v, fv, w, fw, x, fx = w, fw, x, fx, u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv, w, fw = w, fw, u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    return float(x), float(fx)
