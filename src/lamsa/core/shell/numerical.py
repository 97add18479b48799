"""Independent numerical solver of the linearized shell (method of lines, beyond the paper).

Solves the released dynamic beam of SI eq:linearized_beam_damped,

    Z_TT + H Z_T + Z_XXXX + 1/beta = F0 f(T) delta(X - 1/2),   0 < X < 1,  T > 0,

with the boundary conditions SI eq:bcs_linear (Z = 0, Z_XX = s at X = 0, 1), the shear
jump SI eq:discont_3rd_deriv_dyn ([Z_XXX] = F0 f(T) at X = 1/2), the latched shape
SI eq:Z0 as initial condition and Z_T(X, 0) = 0 (SI eqn:ZdotIC), for any release
protocol f(T) = F(T)/F0 with f(0) = 1 (default: SI eq:latch, f = exp(-T/tau)).

It uses none of the paper's series (SI eq:zeta, eq:an, eq:bn, eq:R) nor the analytic
eigenfunctions sin(n pi X): the method is

* **space** -- a Legendre-Galerkin (spectral, p-version finite element) discretisation of
  the symmetric half 0 <= X <= 1/2 with polynomials of degree ``n_grid`` in X.  The
  essential conditions Z(0) = 0 and Z_X(1/2) = 0 (symmetry) are built into the basis; the
  natural ones Z_XX(0) = s and Z_XXX(1/2-) = -F0 f(T)/2 (half the point load) enter the
  weak form exactly, as boundary loads -- the point force needs no smoothing.  The
  basis functions have Legendre polynomials as second derivatives, so the stiffness
  matrix is the identity; the mass matrix is computed with Gauss-Legendre quadrature.
  The latched static shape Z0 (a quartic) lies in the discrete space and is the exact
  Galerkin equilibrium for f = 1.
* **time** -- the semi-discrete system M q'' + H M q' + K q = a + b f(T) is diagonalised
  numerically (generalised symmetric eigenproblem of the discrete matrices) and each
  discrete mode is advanced by its exact propagator; on every time step f is replaced by
  its Chebyshev interpolant of degree ``f_degree`` and the Duhamel integral of the
  interpolant is done exactly (Filon-type weights).  The only time-discretisation error
  is the interpolation error of f (checked step by step, steps are halved where f is
  not resolved to ``f_rtol``), so the time step only sets the output sampling.
* **reaction** -- R(T) = Z_XXX(0, T) is taken from the integrated force balance (the
  variationally consistent, superconvergent "residual" reaction)

      R(T) = 1/(2 beta) - F0 f(T)/2 + (dV/dT + H V)/2,   V(T) = d/dT int_0^1 Z dX,

  derived in docs/numerical.md; the direct spectral value Z_XXX(0, T) is returned too
  (``R_direct``) as a check.

Accuracy is set by ``n_grid`` (the release excites modes up to n ~ 1/(pi sqrt(tau)); the
degree-N half-shell basis resolves the symmetric modes up to n ~ 1.1 N).  See
docs/numerical.md for measured convergence and cost.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np
import numpy.polynomial.legendre as npleg
from scipy.optimize import brentq
from scipy.special import roots_legendre

from .._validate import check_int, check_nonnegative, check_positive, check_sign
from . import statics

__all__ = [
    "MOLSolution",
    "MOLLiftoff",
    "HalfShellGalerkin",
    "discretise",
    "half_strip_basis",
    "solve_mol",
    "liftoff_mol",
]

# Default polynomial degree of the half-shell basis (n_grid): T_jump converged to ~1e-8
# relative for tau >= 1e-3 (docs/numerical.md).
DEFAULT_N_GRID = 96
# Degree of the Chebyshev interpolant of f on each time step.
DEFAULT_F_DEGREE = 12
# Relative size of the two last Chebyshev coefficients of f accepted on a step.
DEFAULT_F_RTOL = 1e-13
# Default output step (sampling of R, V) [-]; also at most tau/4.
DEFAULT_DT_MAX = 5e-4
# Steps are never halved below this length [-] (unresolved jumps of a callable f).
_H_MIN = 1e-12
# |rho| = |r h/2| above which the exact moments use the forward recursion (stable for
# |rho| > f_degree) instead of Gauss-Legendre quadrature (accurate for |rho| <~ 30).
_RHO_SWITCH = 20.0
_N_QUAD_TIME = 48
# Distinct roots r+ != r- of each mode are needed (critical damping H^2 = 4 lambda_k):
_CRITICAL_RTOL = 1e-7


# --------------------------------------------------------------------------- protocols
def _protocol_function(tau: float, protocol) -> tuple[Callable[[np.ndarray], np.ndarray],
                                                     tuple[float, ...], float]:
    """Return (f, kinks, time scale) for ``protocol`` (None = exponential with ``tau``)."""
    if protocol is None:
        if tau == 0.0:
            def f(T):
                return np.where(np.asarray(T, float) <= 0.0, 1.0, 0.0)
            return f, (0.0,), 0.0

        def f(T):
            return np.exp(-np.maximum(np.asarray(T, float), 0.0) / tau)
        return f, (), tau
    if hasattr(protocol, "value"):
        func = protocol.value
        kinks = tuple(float(k) for k in getattr(protocol, "kinks", ()) or ())
        t_end = getattr(protocol, "t_end", math.inf)
        if t_end is not None and math.isfinite(t_end):
            kinks = kinks + (float(t_end),)
        scale = float(getattr(protocol, "tau", tau) or 0.0)
    elif callable(protocol):
        func, kinks, scale = protocol, (), tau
    else:
        raise ValueError("protocol must be None, a callable f(T) or an object with .value(T)")

    def f(T):
        T = np.asarray(T, dtype=float)
        out = np.asarray(func(T), dtype=float)
        if out.shape != T.shape:
            out = np.broadcast_to(out, T.shape).astype(float) if out.size in (1, T.size) \
                else np.array([float(func(t)) for t in T.ravel()]).reshape(T.shape)
            out = out.reshape(T.shape)
        return out

    f0 = float(np.asarray(f(np.array([0.0])))[0])
    if not abs(f0 - 1.0) <= 1e-12:
        raise ValueError(f"protocol must satisfy f(0) = 1, got f(0) = {f0!r}")
    return f, tuple(sorted(k for k in set(kinks) if k > 0.0)), max(scale, 0.0)


# --------------------------------------------------------------------------- space
@dataclass(frozen=True, eq=False)
class HalfShellGalerkin:
    """Legendre-Galerkin discretisation of the symmetric half shell 0 <= X <= 1/2.

    Beyond the paper (discretises SI eq:linearized_beam_damped with SI eq:bcs_linear and
    the half point load of SI eq:discont_3rd_deriv_dyn).  X = (1 + xi)/4, xi in [-1, 1].

    Attributes
    ----------
    n_grid : int
        Polynomial degree N in X; there are N - 1 discrete modes.
    lam : ndarray
        Discrete eigenvalues lambda_k (ascending) of K q = lambda M q [-]; the resolved
        ones approximate (n pi)^4, n odd.
    modes : ndarray, shape (N + 1, N - 1)
        Legendre coefficients (in xi) of the M-orthonormal discrete modes psi_k(X).
    mean : ndarray
        m_k = int_0^{1/2} psi_k dX.
    centre : ndarray
        psi_k(1/2).
    slope0 : ndarray
        dpsi_k/dX at X = 0.
    third0 : ndarray
        d^3 psi_k / dX^3 at X = 0 (for the direct, noisy reaction).
    """

    n_grid: int
    lam: np.ndarray = field(repr=False)
    modes: np.ndarray = field(repr=False)
    mean: np.ndarray = field(repr=False)
    centre: np.ndarray = field(repr=False)
    slope0: np.ndarray = field(repr=False)
    third0: np.ndarray = field(repr=False)

    def evaluate(self, X, coeffs: np.ndarray, derivative: int = 0) -> np.ndarray:
        """sum_k coeffs[..., k] d^j psi_k/dX^j at X in [0, 1] (mirrored for X > 1/2).

        ``coeffs`` has shape (..., N - 1); returns shape (..., len(X)).
        """
        X = np.atleast_1d(np.asarray(X, dtype=float))
        if np.any(~np.isfinite(X)) or np.any((X < 0) | (X > 1)):
            raise ValueError("X must lie in [0, 1]")
        right = X > 0.5
        xi = 4.0 * np.where(right, 1.0 - X, X) - 1.0
        leg = np.asarray(coeffs) @ self.modes.T  # (..., N+1) Legendre coefficients
        if derivative:
            leg = npleg.legder(leg, m=derivative, axis=-1) * 4.0**derivative
        vals = npleg.legval(xi, np.moveaxis(leg, -1, 0))
        if derivative % 2 == 1:
            vals = np.where(right, -vals, vals)
        return vals


@lru_cache(maxsize=16)
def half_strip_basis(N: int) -> np.ndarray:
    """Legendre coefficients (in xi = 4X - 1) of the half-strip basis of degree N.

    Beyond the paper (docs/numerical.md; shared with the profiled strip,
    docs/profiled.md section 3).  phi_j'' (in xi) = P_j, j = 0..N-2, plus a + b xi so
    that phi_j(X=0) = 0 and phi_j'(X=1/2) = 0 (the symmetry condition); scaled so that
    int_0^{1/2} phi_i'' phi_j'' dX = delta_ij.  Returns a read-only (N-1, N+1) array
    (cached).
    """
    nb = N - 1
    C = np.zeros((nb, N + 1))
    for j in range(nb):
        c = np.zeros(j + 1)
        c[j] = 1.0
        Q = npleg.legint(c, m=2)
        Q = np.pad(Q, (0, N + 1 - len(Q)))
        b = -npleg.legval(1.0, npleg.legder(Q))
        a = b - npleg.legval(-1.0, Q)
        Q[0] += a
        Q[1] += b
        # int_0^{1/2} (d^2/dX^2)^2: 16^2 * (1/4) * int P_j^2 dxi = 64 * 2/(2j+1)
        C[j] = Q / math.sqrt(128.0 / (2 * j + 1))
    C.flags.writeable = False
    return C


def discretise(n_grid: int = DEFAULT_N_GRID) -> HalfShellGalerkin:
    """Build the Legendre-Galerkin half-shell discretisation of degree ``n_grid``.

    Beyond the paper.  Basis: phi_j'' = P_j(xi) (j = 0 .. N-2) plus a linear function
    fixing phi_j(X=0) = 0, dphi_j/dX(1/2) = 0, scaled so that the stiffness
    int_0^{1/2} phi_i'' phi_j'' dX is the identity.  The mass matrix is exact
    (Gauss-Legendre with N + 2 points).  Its eigen-decomposition gives mu_k = 1/lambda_k.
    """
    N = check_int("n_grid", n_grid, minimum=6)
    C = half_strip_basis(N)
    xq, wq = roots_legendre(N + 2)
    Phi = npleg.legval(xq, C.T)  # (nb, nq)
    M = (Phi * wq) @ Phi.T / 4.0
    mu, U = np.linalg.eigh(M)
    order = np.argsort(mu)[::-1]
    mu, U = mu[order], U[:, order]
    if not np.all(mu > 0):
        raise RuntimeError(f"discrete mass matrix not positive definite (n_grid={N})")
    modes = (C.T @ U) / np.sqrt(mu)  # (N+1, nb): M-orthonormal, K-diagonal
    lam = 1.0 / mu
    mean = 0.5 * modes[0]  # int_0^{1/2} psi dX = (1/4) int_{-1}^{1} psi dxi = c_0 / 2
    centre = modes.sum(axis=0)  # P_i(1) = 1
    d1 = npleg.legder(modes, m=1, axis=0)
    slope0 = 4.0 * npleg.legval(-1.0, d1)
    d3 = npleg.legder(modes, m=3, axis=0)
    third0 = 64.0 * npleg.legval(-1.0, d3)
    return HalfShellGalerkin(N, lam, modes, mean, centre, slope0, third0)


# --------------------------------------------------------------------------- time
def _cheb_nodes(m: int) -> np.ndarray:
    """Chebyshev points of the first kind on [-1, 1] (interior: never the step ends)."""
    k = np.arange(m + 1)
    return np.cos((2 * k + 1) * np.pi / (2 * (m + 1)))[::-1]


class _Weights:
    """Exact Duhamel weights W_i(r, h) = int_0^h e^{r (h - s)} l_i(s) ds for the Lagrange
    basis l_i of the Chebyshev nodes on [0, h] (beyond the paper)."""

    def __init__(self, m: int):
        self.m = m
        self.x = _cheb_nodes(m)
        xq, wq = npleg.leggauss(_N_QUAD_TIME)
        self.xq, self.wq = xq, wq
        # Lagrange basis at the Gauss nodes (barycentric, stable)
        x = self.x
        bw = np.array([1.0 / np.prod(x[i] - np.delete(x, i)) for i in range(m + 1)])
        d = xq[:, None] - x[None, :]
        lag = (bw / d) / np.sum(bw / d, axis=1, keepdims=True)
        self.lag_q = lag  # (nq, m+1)
        self.vinv = np.linalg.inv(np.vander(x, m + 1, increasing=True))  # (m+1, m+1)
        # values at the nodes -> Chebyshev coefficients (first-kind DCT)
        k = np.arange(m + 1)
        self.dct = (2.0 / (m + 1)) * np.cos(np.outer(k, np.arccos(x)))
        self._cache: dict[tuple[float, int], tuple[np.ndarray, np.ndarray]] = {}

    def get(self, r: np.ndarray, h: float, key: int) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
        """(exp(r h), Re W, Im W) for rates r (shape (n,)) and step h; cached by (h, key)."""
        ck = (h, key)
        if ck in self._cache:
            return self._cache[ck]
        rho = r * (0.5 * h)
        E = np.exp(r * h)
        W = np.empty((r.size, self.m + 1), dtype=complex)
        small = np.abs(rho) <= _RHO_SWITCH
        if np.any(small):
            rs = rho[small][:, None]
            ker = np.exp(rs * (1.0 - self.xq[None, :])) * self.wq[None, :]
            W[small] = (0.5 * h) * (ker @ self.lag_q)
        if np.any(~small):
            rl = rho[~small]
            e2 = np.exp(2.0 * rl)
            moments = np.empty((rl.size, self.m + 1), dtype=complex)
            moments[:, 0] = (e2 - 1.0) / rl
            for j in range(1, self.m + 1):
                moments[:, j] = (-(1.0 - (-1.0) ** j * e2) + j * moments[:, j - 1]) / rl
            W[~small] = (0.5 * h) * (moments @ self.vinv)
        # real and imaginary parts apart: complex @ float matmul is not done by BLAS
        out = (E, np.ascontiguousarray(W.real), np.ascontiguousarray(W.imag))
        if len(self._cache) < 64:
            self._cache[ck] = out
        return out


def _time_grid(t_end: float, h: float, kinks: tuple[float, ...]) -> tuple[np.ndarray,
                                                                           np.ndarray]:
    """Step ends T (T[0] = 0) and step lengths dT (dT[i] = T[i+1] - T[i], bit-identical
    within each interval between kinks of f, so the step weights are reused)."""
    cuts = [0.0] + [k for k in kinks if 0.0 < k < t_end] + [t_end]
    Ts, hs = [np.array([0.0])], []
    for a, b in zip(cuts[:-1], cuts[1:]):
        n = max(1, int(math.ceil((b - a) / h * (1 - 1e-12))))
        hp = (b - a) / n
        T = a + hp * np.arange(1, n + 1)
        T[-1] = b
        Ts.append(T)
        hs.append(np.full(n, hp))
    return np.concatenate(Ts), np.concatenate(hs)


class _Propagator:
    """Exact propagation of the discrete modal system (beyond the paper).

    Deviation from the unlatched equilibrium u_k = q_k - a_k/lambda_k obeys
    u'' + H u' + lambda u = b f(T).  With the roots r+- of r^2 + H r + lambda = 0,
    z = u' - r- u and w = u' - r+ u obey z' = r+ z + b f, w' = r- w + b f.
    """

    def __init__(self, disc: HalfShellGalerkin, beta: float, H: float, sign: int,
                 f: Callable, f_degree: int, f_rtol: float):
        self.disc, self.beta, self.H, self.sign = disc, beta, H, sign
        self.F0 = statics.latch_force(beta, sign)
        lam = disc.lam
        self.a = -disc.mean / beta - sign * disc.slope0
        self.b = 0.5 * self.F0 * disc.centre
        disc_sq = np.sqrt((0.25 * H * H - lam).astype(complex))
        self.rp = -0.5 * H + disc_sq
        self.rm = -0.5 * H - disc_sq
        gap = np.abs(self.rp - self.rm) / np.abs(self.rp)
        if np.any(gap < _CRITICAL_RTOL):
            raise ValueError(
                f"H = {H!r} is critical damping (H^2 = 4 lambda_k) for a discrete mode; "
                "perturb H slightly")
        self.r = np.concatenate([self.rp, self.rm])
        self.bb = np.concatenate([self.b, self.b]).astype(complex)
        self.f = f
        self.f_rtol = f_rtol
        self.weights = _Weights(f_degree)
        u0 = self.b / lam
        self.y0 = np.concatenate([-self.rm * u0, -self.rp * u0]).astype(complex)

    # state y = (z, w) -> (u, u')
    def displacement(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = self.disc.lam.size
        z, w = y[..., :n], y[..., n:]
        d = self.rp - self.rm
        u = ((z - w) / d).real
        up = ((self.rp * z - self.rm * w) / d).real
        return u, up

    def observables(self, y: np.ndarray, fT: np.ndarray) -> dict[str, np.ndarray]:
        """R (force balance), R_direct, V and Z_T(1/2) for states y at f values fT."""
        disc = self.disc
        u, up = self.displacement(np.atleast_2d(y))
        fT = np.atleast_1d(np.asarray(fT, dtype=float))
        V = 2.0 * up @ disc.mean
        # R = 1/(2 beta) - F0 f/2 + int_0^{1/2} (Z_TT + H Z_T) dX, Z_TT + H Z_T = b f - lam u
        R = (0.5 / self.beta - 0.5 * self.F0 * fT
             + fT * (self.b @ disc.mean) - (u * disc.lam) @ disc.mean)
        q = u + self.a / disc.lam
        R_direct = q @ disc.third0
        Zt_c = up @ disc.centre
        return {"R": R, "R_direct": R_direct, "V": V, "Zt_centre": Zt_c}

    def _f_on(self, t0: float, h: float) -> tuple[np.ndarray, bool]:
        x = self.weights.x
        vals = self.f(t0 + 0.5 * h * (1.0 + x))
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"protocol returned non-finite values on [{t0}, {t0 + h}]")
        return vals, bool(self.resolved(vals[None, :])[0])

    def resolved(self, vals: np.ndarray) -> np.ndarray:
        """Whether the Chebyshev interpolants (rows of ``vals``) resolve f to f_rtol: the
        two last Chebyshev coefficients are the error indicator."""
        c = vals @ self.weights.dct[-2:].T
        tail = np.abs(c).sum(axis=1)
        return tail <= self.f_rtol * np.maximum(1.0, np.abs(vals).max(axis=1))

    def step(self, y: np.ndarray, t0: float, h: float, key: int = 0) -> np.ndarray:
        """Advance y from t0 by h exactly for the interpolated f (halving where needed)."""
        vals, ok = self._f_on(t0, h)
        if not ok and h > _H_MIN:
            y = self.step(y, t0, 0.5 * h, key + 1)
            return self.step(y, t0 + 0.5 * h, 0.5 * h, key + 1)
        E, Wr, Wi = self.weights.get(self.r, h, key)
        return E * y + self.bb * (Wr @ vals + 1j * (Wi @ vals))

    def step_exact_dt(self, y: np.ndarray, t0: float, h: float) -> np.ndarray:
        """Same as :meth:`step` for an arbitrary (uncached) h."""
        if h <= 0.0:
            return y
        vals, ok = self._f_on(t0, h)
        if not ok and h > _H_MIN:
            y = self.step_exact_dt(y, t0, 0.5 * h)
            return self.step_exact_dt(y, t0 + 0.5 * h, 0.5 * h)
        w = self.weights
        saved = w._cache
        w._cache = {}
        try:
            E, Wr, Wi = w.get(self.r, h, -1)
        finally:
            w._cache = saved
        return E * y + self.bb * (Wr @ vals + 1j * (Wi @ vals))


# --------------------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class MOLSolution:
    """Method-of-lines solution of the released shell (beyond the paper).

    Attributes
    ----------
    T : ndarray
        Output times (step ends, T[0] = 0) [-].
    R : ndarray
        End reaction R(T) = Z_XXX(0, T) from the integrated force balance [-]
        (units E I |kappa0| / l).
    R_direct : ndarray
        Z_XXX(0, T) from the spectral derivative of Z (noisy check) [-].
    V : ndarray
        Centre-of-mass velocity V(T) = d/dT int_0^1 Z dX [-].
    Zt_centre : ndarray
        Z_T(1/2, T), velocity of the point load [-].
    f : ndarray
        f(T) = F(T)/F0 at the output times [-].
    beta, tau, H : float
        Parameters [-]; ``tau`` is the exponential time scale (or the protocol's).
    sign : int
        Curvature sign kappa0/|kappa0|.
    n_grid : int
        Polynomial degree of the half-shell basis.
    status : int
        0: reached ``t_end``; 1: stopped at lift-off (R <= 0); -1: failure.
    message : str
    error_estimate : float
        max |R_N - R_{N'}| over the output times against a coarser basis N' (nan unless
        ``error_estimate=True`` was requested) [-].
    wall_time : float
        Seconds spent [s].
    """

    T: np.ndarray = field(repr=False)
    R: np.ndarray = field(repr=False)
    R_direct: np.ndarray = field(repr=False)
    V: np.ndarray = field(repr=False)
    Zt_centre: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    beta: float
    tau: float
    H: float
    sign: int
    n_grid: int
    status: int
    message: str
    error_estimate: float
    wall_time: float
    _prop: _Propagator = field(repr=False)
    _states: np.ndarray = field(repr=False)  # checkpoint states
    _checkpoints: np.ndarray = field(repr=False)  # indices into T
    _dT: np.ndarray = field(repr=False)  # step lengths

    @property
    def success(self) -> bool:
        return self.status >= 0

    @property
    def grid(self) -> HalfShellGalerkin:
        """The spatial discretisation (modes, eigenvalues)."""
        return self._prop.disc

    def state(self, T: float) -> np.ndarray:
        """Modal state y at time T (exact propagation from the last checkpoint <= T)."""
        T = check_nonnegative("T", T)
        if T > self.T[-1] * (1 + 1e-14) + 1e-300:
            raise ValueError(f"T must be <= {self.T[-1]!r} (end of the solution), got {T!r}")
        i = int(np.searchsorted(self.T, T, side="right") - 1)
        i = max(0, min(i, self.T.size - 1))
        c = int(np.searchsorted(self._checkpoints, i, side="right") - 1)
        j = int(self._checkpoints[c])
        y = self._states[c]
        for s in range(j, i):
            y = self._prop.step(y, self.T[s], self._dT[s])
        return self._prop.step_exact_dt(y, self.T[i], T - self.T[i])

    def reaction(self, T: float) -> float:
        """R(T) at any T in the solved window (integrated force balance) [-]."""
        y = self.state(T)
        return float(self._prop.observables(y, self._prop.f(np.array([T])))["R"][0])

    def shape(self, X, T: float, derivative: int = 0, time_derivative: int = 0) -> np.ndarray:
        """Z(X, T) (or d^j/dX^j, and Z_T for ``time_derivative=1``) at X in [0, 1] [-]."""
        if time_derivative not in (0, 1):
            raise ValueError(f"time_derivative must be 0 or 1, got {time_derivative!r}")
        u, up = self._prop.displacement(self.state(T))
        disc = self._prop.disc
        coeffs = up if time_derivative else u + self._prop.a / disc.lam
        return disc.evaluate(X, coeffs, derivative)

    def energy(self, T: float) -> float:
        """Total energy int_0^1 [Z_T^2/2 + (Z_XX - s)^2/2 + Z/beta] dX at T [-]
        (SI eq:stored_energy at T = 0), from the modal coordinates."""
        u, up = self._prop.displacement(self.state(T))
        disc = self._prop.disc
        q = u + self._prop.a / disc.lam
        half = 0.5 * up @ up + 0.5 * (q * disc.lam) @ q - q @ self._prop.a + 0.25
        return float(2.0 * half)


@dataclass(frozen=True)
class MOLLiftoff:
    """Lift-off (first zero of R) from the method-of-lines solver (beyond the paper).

    Attributes
    ----------
    t_jump : float
        First T > 0 with R(T) = 0, nan if none before ``t_max`` [-].
    jumped : bool
    velocity : float
        V(T_jump), centre-of-mass velocity at lift-off [-] (nan if no jump).
    efficiency_percent : float
        100 (V^2/2) / E0 (SI "Efficiency of jumping", E0 of SI eq:stored_energy) [%].
    error_estimate : float
        max |T_jump(N) - T_jump(N')| over the coarser bases N' (nan if not requested or no
        jump; inf if a coarser basis disagrees on whether the shell jumps) [-].
    velocity_error_estimate : float
        Same for V(T_jump) [-].
    n_grid : int
    t_max : float
    status : int
        0 success (jump found or none up to t_max); -1 failure.
    message : str
    wall_time : float
        [s]
    """

    t_jump: float
    jumped: bool
    velocity: float
    efficiency_percent: float
    error_estimate: float
    velocity_error_estimate: float
    n_grid: int
    t_max: float
    status: int
    message: str
    wall_time: float

    @property
    def success(self) -> bool:
        return self.status >= 0


# --------------------------------------------------------------------------- drivers
def _prepare(beta, tau, H, sign, protocol, n_grid, f_degree, f_rtol, dt_max):
    beta = check_positive("beta", beta)
    tau = check_nonnegative("tau", tau)
    H = check_nonnegative("H", H)
    sign = check_sign("sign", sign)
    f_degree = check_int("f_degree", f_degree, minimum=2)
    f_rtol = check_positive("f_rtol", f_rtol)
    dt_max = check_positive("dt_max", dt_max)
    f, kinks, scale = _protocol_function(tau, protocol)
    h = dt_max if scale <= 0 else min(dt_max, 0.25 * scale)
    prop = _Propagator(discretise(n_grid), beta, H, sign, f, f_degree, f_rtol)
    return prop, kinks, h, tau


def _run(prop: _Propagator, t_end: float, h: float, kinks, *, stop_at_liftoff: bool,
         n_checkpoints: int, block: int = 256):
    """Advance from T = 0 to t_end; return output times, step lengths, observables and
    checkpoint states.  Blocks of equal steps are advanced at once (closed form of the
    linear recurrence y_{k+1} = E y_k + G_k); steps where f is not resolved fall back to
    :meth:`_Propagator.step`, which halves them."""
    Tg, dT = _time_grid(t_end, h, kinks)
    fT = prop.f(Tg)
    nT = Tg.size
    every = max(1, (nT - 1) // max(1, n_checkpoints))
    names = ("R", "R_direct", "V", "Zt_centre")
    obs = {k: np.empty(nT) for k in names}
    y = prop.y0.copy()
    states, checkpoints = [y], [0]
    o = prop.observables(y, fT[:1])
    for k in names:
        obs[k][0] = o[k][0]
    if obs["R"][0] <= 0.0 and stop_at_liftoff:
        return Tg[:1], dT[:0], {k: v[:1] for k, v in obs.items()}, np.array(states), \
            np.array(checkpoints)
    decay = float(np.max(-prop.r.real))
    x = prop.weights.x
    n_done, i = nT, 0  # i: index of the current state y = y(Tg[i])
    while i < nT - 1:
        hb = dT[i]
        nb = 1
        lim = min(block, nT - 1 - i)
        if decay * hb * lim > 30.0:  # (no division: a decay ~1e-308, H that small, overflows it)
            lim = max(1, int(30.0 / (decay * hb)))
        while nb < lim and dT[i + nb] == hb:
            nb += 1
        t0s = Tg[i:i + nb]
        vals = prop.f(t0s[:, None] + 0.5 * hb * (1.0 + x)[None, :])
        if not np.all(np.isfinite(vals)):
            raise ValueError(f"protocol returned non-finite values in [{t0s[0]}, {t0s[-1] + hb}]")
        if np.all(prop.resolved(vals)):
            E, Wr, Wi = prop.weights.get(prop.r, hb, 0)
            G = (vals @ Wr.T + 1j * (vals @ Wi.T)) * prop.bb[None, :]
            k = np.arange(1, nb + 1)
            P = np.exp(np.outer(k, prop.r * hb))  # E^k
            Y = P * (y[None, :] + np.cumsum(G / P, axis=0))
        else:
            Y = np.empty((nb, y.size), dtype=complex)
            yy = y
            for j in range(nb):
                yy = prop.step(yy, Tg[i + j], hb)
                Y[j] = yy
        o = prop.observables(Y, fT[i + 1:i + 1 + nb])
        for kname in names:
            obs[kname][i + 1:i + 1 + nb] = o[kname]
        for j in range(nb):
            if (i + 1 + j) % every == 0:
                states.append(Y[j])
                checkpoints.append(i + 1 + j)
        y = Y[-1]
        if stop_at_liftoff:
            neg = np.nonzero(o["R"] <= 0.0)[0]
            if neg.size:
                n_done = i + 1 + int(neg[0]) + 1
                break
        i += nb
    keep = np.asarray(checkpoints) < n_done
    return (Tg[:n_done], dT[:n_done - 1], {k: v[:n_done] for k, v in obs.items()},
            np.array(states)[keep], np.asarray(checkpoints)[keep])


def solve_mol(beta: float, tau: float, H: float, *, sign: int = -1, protocol=None,
              t_end: float = 1.0, n_grid: int = DEFAULT_N_GRID,
              f_degree: int = DEFAULT_F_DEGREE, f_rtol: float = DEFAULT_F_RTOL,
              dt_max: float = DEFAULT_DT_MAX, stop_at_liftoff: bool = False,
              error_estimate: bool = False, n_checkpoints: int = 200) -> MOLSolution:
    """Solve the released linear shell by the method of lines (beyond the paper).

    Solves SI eq:linearized_beam_damped with SI eq:bcs_linear, the shear jump
    SI eq:discont_3rd_deriv_dyn, the initial shape SI eq:Z0 and SI eqn:ZdotIC, without
    the paper's series (see the module docstring and docs/numerical.md).

    Parameters
    ----------
    beta : float
        Elastogravity number beta > 0 [-] (SI eq:groups).
    tau : float
        Release time of the exponential protocol f = exp(-T/tau) (SI eq:latch),
        tau >= 0 [-]; tau = 0 is the instantaneous release.  Used only for the step
        size when ``protocol`` is given.
    H : float
        Damping H >= 0 [-].
    sign : {-1, 1}
        Curvature sign kappa0/|kappa0| (-1: the paper's arch).
    protocol : None, callable or object with ``.value(T)``
        Release protocol f(T) = F(T)/F0, vectorised, f(0) = 1.  ``kinks`` and ``t_end``
        attributes (as on :class:`lamsa.core.release.ReleaseProtocol`) become step ends.
    t_end : float
        End of the simulation [-].
    n_grid : int
        Polynomial degree N of the half-shell basis (N - 1 modes).
    f_degree, f_rtol : int, float
        Degree of the Chebyshev interpolant of f per step and its accepted tail.
    dt_max : float
        Output step [-] (steps are also <= tau/4).
    stop_at_liftoff : bool
        Stop at the first output time with R <= 0 (status 1).
    error_estimate : bool
        Also solve with the coarser basis N' = round(2N/3) and report max |R_N - R_N'|.
    n_checkpoints : int
        Number of stored states used by :meth:`MOLSolution.shape` / ``state``.

    Returns
    -------
    MOLSolution
    """
    t0 = time.perf_counter()
    t_end = check_positive("t_end", t_end)
    prop, kinks, h, tau = _prepare(beta, tau, H, sign, protocol, n_grid, f_degree, f_rtol,
                                   dt_max)
    try:
        Tg, dT, obs, states, cps = _run(prop, t_end, h, kinks, stop_at_liftoff=stop_at_liftoff,
                                        n_checkpoints=n_checkpoints)
    except (ValueError, FloatingPointError, np.linalg.LinAlgError) as exc:  # pragma: no cover
        raise exc
    lifted = stop_at_liftoff and obs["R"][-1] <= 0.0
    status, message = (1, "stopped at lift-off (R <= 0)") if lifted else (0, "reached t_end")
    err = float("nan")
    if error_estimate:
        coarse = solve_mol(prop.beta, tau, prop.H, sign=prop.sign, protocol=protocol,
                           t_end=float(Tg[-1]), n_grid=max(6, round(2 * prop.disc.n_grid / 3)),
                           f_degree=f_degree, f_rtol=f_rtol, dt_max=dt_max)
        Rc = np.interp(Tg, coarse.T, coarse.R)
        err = float(np.max(np.abs(obs["R"] - Rc)))
    return MOLSolution(
        T=Tg, R=obs["R"], R_direct=obs["R_direct"], V=obs["V"], Zt_centre=obs["Zt_centre"],
        f=prop.f(Tg), beta=prop.beta, tau=tau, H=prop.H, sign=prop.sign,
        n_grid=prop.disc.n_grid, status=status, message=message, error_estimate=err,
        wall_time=time.perf_counter() - t0, _prop=prop, _states=states, _checkpoints=cps,
        _dT=dT)


def _liftoff_once(beta, tau, H, sign, protocol, t_max, n_grid, f_degree, f_rtol, dt_max):
    sol = solve_mol(beta, tau, H, sign=sign, protocol=protocol, t_end=t_max, n_grid=n_grid,
                    f_degree=f_degree, f_rtol=f_rtol, dt_max=dt_max, stop_at_liftoff=True,
                    n_checkpoints=1)
    if sol.R[0] <= 0.0:
        return sol, float("nan"), float("nan"), "R(0) <= 0: the latched shell is not pressed"
    if sol.status != 1:
        return sol, float("nan"), float("nan"), f"no lift-off before t_max = {t_max!r}"
    a, b = float(sol.T[-2]), float(sol.T[-1])
    prop = sol._prop
    ya = _state_at_index(sol, sol.T.size - 2)  # exact state at a

    def R_of(t):
        y = prop.step_exact_dt(ya, a, t - a)
        return float(prop.observables(y, prop.f(np.array([t])))["R"][0])

    Ra, Rb = R_of(a), float(sol.R[-1])
    if Rb == 0.0:
        t = b
    elif Ra <= 0.0:  # pragma: no cover - the scan stops at the first R <= 0
        t = a
    else:
        t = brentq(R_of, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    y = prop.step_exact_dt(ya, a, t - a)
    V = float(prop.observables(y, prop.f(np.array([t])))["V"][0])
    return sol, t, V, "lift-off found"


def _state_at_index(sol: MOLSolution, i: int) -> np.ndarray:
    c = int(np.searchsorted(sol._checkpoints, i, side="right") - 1)
    y = sol._states[c]
    for s in range(int(sol._checkpoints[c]), i):
        y = sol._prop.step(y, sol.T[s], sol._dT[s])
    return y


def liftoff_mol(beta: float, tau: float, H: float, *, sign: int = -1, protocol=None,
                t_max: float = 10.0, n_grid: int = DEFAULT_N_GRID,
                f_degree: int = DEFAULT_F_DEGREE, f_rtol: float = DEFAULT_F_RTOL,
                dt_max: float = DEFAULT_DT_MAX, error_estimate: bool = True,
                n_coarse=None) -> MOLLiftoff:
    """Lift-off time, velocity and efficiency from the method-of-lines solver.

    Beyond the paper (reference for SI eq:R and SI "Efficiency of jumping"): the first
    T > 0 where R(T) = 0 is bracketed by scanning R at the output times (spacing
    ``min(dt_max, tau/4)``; a dip below zero between two samples would be missed -- this
    is a reference, not a certified search) and polished with brentq on the exact
    propagated solution.  efficiency = 100 V(T_jump)^2/2 / E0.

    Parameters
    ----------
    beta, tau, H, sign, protocol, n_grid, f_degree, f_rtol, dt_max
        As in :func:`solve_mol`.
    t_max : float
        Search window [0, t_max] [-].
    error_estimate : bool
        Repeat with the coarser bases ``n_coarse`` (default round(2 N/3) and round(5 N/6))
        and report the largest difference (the error oscillates with N, two coarse
        levels bound its envelope better than one).
    n_coarse : sequence of int, optional

    Returns
    -------
    MOLLiftoff
    """
    t0 = time.perf_counter()
    t_max = check_positive("t_max", t_max)
    beta = check_positive("beta", beta)
    sign = check_sign("sign", sign)
    sol, t, V, msg = _liftoff_once(beta, tau, H, sign, protocol, t_max, n_grid, f_degree,
                                   f_rtol, dt_max)
    jumped = bool(np.isfinite(t))
    err = verr = float("nan")
    if error_estimate:
        N = sol.n_grid
        coarse = tuple(n_coarse) if n_coarse is not None else (round(2 * N / 3),
                                                               round(5 * N / 6))
        err = verr = 0.0
        for nc in coarse:
            _, tc, Vc, _ = _liftoff_once(beta, tau, H, sign, protocol, t_max, max(6, int(nc)),
                                         f_degree, f_rtol, dt_max)
            if jumped and np.isfinite(tc):
                err, verr = max(err, abs(t - tc)), max(verr, abs(V - Vc))
            elif jumped != bool(np.isfinite(tc)):
                err = verr = float("inf")
                msg += f"; the basis N' = {nc} disagrees on whether the shell jumps"
        if not jumped:
            err = verr = float("nan")
    if (protocol is None and tau == 0.0) or getattr(protocol, "kind", None) == "step":
        msg += ("; instantaneous release: R(T) holds oscillations of every frequency the "
                "basis carries, so T_jump depends on n_grid and dt_max (see error_estimate)")
    E0 = statics.stored_energy(beta, sign)
    eff = 100.0 * 0.5 * V * V / E0 if jumped else float("nan")
    status = 0
    if sol.R[0] <= 0.0:
        status = -1
    return MOLLiftoff(t_jump=t, jumped=jumped, velocity=V, efficiency_percent=eff,
                      error_estimate=err, velocity_error_estimate=verr,
                      n_grid=sol.n_grid, t_max=t_max, status=status, message=msg,
                      wall_time=time.perf_counter() - t0)
