"""Strips of non-uniform thickness and natural curvature: the profiled linear shell.

Beyond the paper (issue 12); the derivation is in docs/profiled.md.  Profiles on
X in [0, 1], symmetric about X = 1/2 and of mean exactly 1:

    t(X) = h(X)/h_bar   = 1 + sum_k b_k cos(2 pi k X)     (thickness)
    c(X) = kappa0/kappa0_bar = 1 + sum_k a_k cos(2 pi k X)  (natural curvature)

with bending stiffness B = t^3, mass per length m = t and uniform drag H:

    m Z_TT + H Z_T + (B (Z_XX - s c))_XX + m/beta = F0 f(T) delta(X - 1/2),
    Z = 0 and B (Z_XX - s c) = 0 at X = 0, 1,       f(T) = exp(-T/tau)  (SI eq:latch).

Two solution routes:

* **t = 1** (curvature profile only, or none): the operator is the paper's, so the
  release S(T) of SI eq:R is unchanged; a curvature profile only changes the latch force
  and the stored energy (closed forms in :func:`curvature_statics`), and R = 1/(2 beta)
  - F0 S(T).  The certified series of :mod:`lamsa.core.shell.jump` is reused; with
  c = 1 too, every number is the uniform :func:`~lamsa.core.shell.jump.jump`'s.
* **t != 1**: a Legendre-Galerkin discretisation of the half strip (degree ``n_grid``),
  the generalised eigenproblem K psi = lambda M psi (cached per profile), and, because
  the drag H int Z_T phi is *not* proportional to the mass int t Z_T phi, the modal
  state-space form x' = A x + d f(T) of the damped system diagonalised numerically
  (cached per profile and H).  Each complex mode is released in closed form (divided
  differences of exp, finite at resonance), so every damping regime is one formula.
  The lift-off of the discrete model is certified with a rigorous Lipschitz bound; its
  distance from the continuum is *estimated* by a second resolution (not a bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import numpy.polynomial.legendre as npleg

from .._validate import check_int, check_nonnegative, check_positive, check_real, check_sign
from ..liftoff import first_zero
from . import jump as _jump
from .modal import ShellParameters

# scipy.linalg and scipy.special are imported inside the functions that use them: a
# uniform strip (every `lamsa jump` without a profile) never needs them (issue 20)

__all__ = [
    "MAX_PROFILE_COEFFICIENTS",
    "DEFAULT_N_GRID",
    "Profile",
    "ProfiledParameters",
    "ProfiledJumpResult",
    "ProfiledStatics",
    "ProfiledRelease",
    "curvature_statics",
    "profiled_statics",
    "profiled_latch",
    "profiled_release",
    "profiled_jump",
    "profile_from_table",
]

#: most cosine coefficients accepted per profile (the default basis resolves cos(2 pi k X)
#: for k <= 16 to rounding; docs/profiled.md)
MAX_PROFILE_COEFFICIENTS = 16
#: largest |b_k|, |a_k| accepted (a coefficient of 10 already makes the curvature change sign
#: ten times over; larger ones only test floating point)
MAX_PROFILE_COEFFICIENT = 10.0
#: thinnest point accepted, relative to the mean thickness: t^3 spans 1.25e5 at the limit, which
#: the Galerkin matrices still resolve to rounding (t -> 0 is a hinge, outside the beam model)
MIN_THICKNESS = 0.02
#: default polynomial degree of the half-strip basis for a thickness profile
DEFAULT_N_GRID = 96
#: largest basis degree a user may ask for (dense eigenproblem of size 2 (N - 1))
MAX_N_GRID = 400
#: tau range for a thickness profile: below 1e-4 the release excites modes n ~ 1/(pi sqrt(tau))
#: > 30, at the edge of what the basis resolves well; above 100 the search window (50 tau)
#: costs minutes (docs/profiled.md)
TAU_RANGE = (1e-4, 100.0)
#: largest H for a thickness profile (most modes over-damped beyond; the release is then a
#: slow creep that the window of 50 tau covers)
H_PROFILE_MAX = 1000.0
#: relative change of T_jump between the two resolutions accepted as "resolved"
RESOLUTION_RTOL = 1e-4
#: with the default basis, profiled_jump refines N -> 3N/2 while two resolutions disagree,
#: up to this degree (96 -> 144 -> 216; the mass matrix stays positive definite to rounding
#: at the thinnest profile accepted; docs/profiled.md section 5)
ADAPTIVE_N_GRID_MAX = 216
#: smallest 1/lambda kept, relative to the fundamental's (see _discretise)
MODE_RATIO_MIN = 1e-17


# ------------------------------------------------------------------------- profiles
def _coefficients(name: str, values) -> tuple[float, ...]:
    if values is None:
        return ()
    if isinstance(values, (str, bytes)):
        raise TypeError(f"{name} must be a sequence of numbers, got {values!r}")
    vals = tuple(check_real(f"{name} coefficient", v) for v in values)
    if len(vals) > MAX_PROFILE_COEFFICIENTS:
        raise ValueError(
            f"{name}: at most {MAX_PROFILE_COEFFICIENTS} coefficients are allowed, got {len(vals)}")
    big = [v for v in vals if abs(v) > MAX_PROFILE_COEFFICIENT]
    if big:
        raise ValueError(f"{name}: coefficients must lie in [-{MAX_PROFILE_COEFFICIENT:g}, "
                         f"{MAX_PROFILE_COEFFICIENT:g}], got {big[0]!r}")
    # trailing zeros carry no information: drop them so equal profiles compare equal
    while vals and vals[-1] == 0.0:
        vals = vals[:-1]
    return vals


def _cos_series(coef: tuple[float, ...], X, derivative: int = 0) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    out = np.full(X.shape, 1.0 if derivative == 0 else 0.0)
    for k, a in enumerate(coef, start=1):
        w = 2.0 * math.pi * k
        # d^j/dX^j cos(w X) = w^j cos(w X + j pi/2)
        out = out + a * w**derivative * np.cos(w * X + 0.5 * math.pi * derivative)
    return out


@lru_cache(maxsize=1024)
def _min_on_unit(coef: tuple[float, ...]) -> float:
    """Minimum of 1 + sum a_k cos(2 pi k X) over [0, 1/2] (dense sampling + polish)."""
    if not coef:
        return 1.0
    from scipy.optimize import minimize_scalar

    K = len(coef)
    X = np.linspace(0.0, 0.5, 64 * K + 257)
    v = _cos_series(coef, X)
    i = int(np.argmin(v))
    a, b = X[max(i - 1, 0)], X[min(i + 1, X.size - 1)]
    res = minimize_scalar(lambda x: float(_cos_series(coef, x)), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-12})
    return float(min(v[i], res.fun))


@dataclass(frozen=True)
class Profile:
    """Thickness and curvature profiles of a strip (beyond the paper; docs/profiled.md).

    Parameters
    ----------
    thickness : sequence of float
        b_1, b_2, ...: t(X) = h/h_bar = 1 + sum_k b_k cos(2 pi k X) [-].  t must be > 0
        on [0, 1].
    curvature : sequence of float
        a_1, a_2, ...: c(X) = kappa0/kappa0_bar = 1 + sum_k a_k cos(2 pi k X) [-].

    Both are symmetric about X = 1/2 and have mean exactly 1 by construction; at most
    :data:`MAX_PROFILE_COEFFICIENTS` coefficients each.
    """

    thickness: tuple = ()
    curvature: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "thickness", _coefficients("thickness_profile", self.thickness))
        object.__setattr__(self, "curvature", _coefficients("curvature_profile", self.curvature))
        tmin = _min_on_unit(self.thickness)
        if not tmin > 0:
            raise ValueError(
                "thickness_profile: the thickness t(X) = 1 + sum b_k cos(2 pi k X) must be > 0 "
                f"on [0, 1], but its minimum is {tmin:.6g}")
        if tmin < MIN_THICKNESS:
            raise ValueError(
                f"thickness_profile: the thinnest point must be >= {MIN_THICKNESS:g} of the mean "
                f"thickness (a near-hinge is outside the beam model), got {tmin:.6g}")

    @property
    def uniform_thickness(self) -> bool:
        return not self.thickness

    @property
    def uniform(self) -> bool:
        return not self.thickness and not self.curvature

    @property
    def min_thickness(self) -> float:
        """min over X of t(X) [-]."""
        return _min_on_unit(self.thickness)

    def t(self, X, derivative: int = 0) -> np.ndarray:
        """t(X) = h(X)/h_bar (or its X-derivative)."""
        return _cos_series(self.thickness, X, derivative)

    def c(self, X, derivative: int = 0) -> np.ndarray:
        """c(X) = kappa0(X)/kappa0_bar (or its X-derivative)."""
        return _cos_series(self.curvature, X, derivative)


def profile_from_table(X, values, *, name: str = "profile", n_coefficients: int = 8,
                       symmetry_rtol: float = 1e-6) -> tuple[float, ...]:
    """Cosine coefficients b_k of a tabulated profile ``(X, value)``, normalised to mean 1.

    Beyond the paper.  ``X`` must cover [0, 1] (increasing, X[0] = 0, X[-1] = 1) and the
    values must be symmetric about X = 1/2 (within ``symmetry_rtol`` of their mean); the
    profile is the piecewise-linear interpolant, divided by its mean and projected on
    cos(2 pi k X), k = 1..n_coefficients (b_k = 2 int v cos(2 pi k X) dX / int v).
    """
    X = np.asarray(X, dtype=float).ravel()
    v = np.asarray(values, dtype=float).ravel()
    n = check_int("n_coefficients", n_coefficients, minimum=1)
    if n > MAX_PROFILE_COEFFICIENTS:
        raise ValueError(f"n_coefficients must be <= {MAX_PROFILE_COEFFICIENTS}, got {n}")
    if X.size != v.size or X.size < 2:
        raise ValueError(f"{name}: need at least two (X, value) rows of equal length")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(v))):
        raise ValueError(f"{name}: X and values must be finite")
    if not (np.all(np.diff(X) > 0) and X[0] == 0.0 and X[-1] == 1.0):
        raise ValueError(f"{name}: X must increase from 0 to 1, got {X[0]!r} .. {X[-1]!r}")
    Xf = np.linspace(0.0, 1.0, 8193)
    vf = np.interp(Xf, X, v)
    mean = np.trapezoid(vf, Xf) if hasattr(np, "trapezoid") else np.trapz(vf, Xf)
    if not mean > 0:
        raise ValueError(f"{name}: the mean of the values must be > 0, got {mean!r}")
    asym = float(np.max(np.abs(vf - vf[::-1])))
    if asym > symmetry_rtol * abs(mean):
        raise ValueError(
            f"{name}: the profile must be symmetric about X = 1/2 (value(X) = value(1 - X)); "
            f"largest difference {asym:.3g} (allowed {symmetry_rtol:g} of the mean)")
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    return tuple(float(2.0 * trap(vf * np.cos(2 * math.pi * k * Xf), Xf) / mean)
                 for k in range(1, n + 1))


# ------------------------------------------------------- t = 1: closed-form statics
def curvature_statics(beta: float, sign: int, curvature) -> tuple[float, float]:
    """Latch force F0 and stored energy E0 of a uniform-thickness strip with curvature profile.

    Beyond the paper (docs/profiled.md, section 2).  With Phi'' = c, Phi(0) = Phi(1) = 0,
    Y = Z - s Phi is the simply supported beam under the weight -1/beta and the latch
    force, with Y(1/2) = -s Phi(1/2).  With

        Phi(1/2) = -1/8 + sum_{k odd} a_k/(2 pi^2 k^2),  int Phi = -1/12 + sum_k a_k/(4 pi^2 k^2),

        F0 = 48 (-s Phi(1/2) + 5/(384 beta))  = 6 s + 5/(8 beta) - 24 s sum_{k odd} a_k/(pi k)^2,
        E0 = (1/(2 beta)) (-1/(120 beta) + 5 F0/384) - s F0 Phi(1/2)/2 + (s/beta) int Phi.

    For a = 0 these are SI eq:discont_3rd_deriv and the derived eq:stored_energy.
    """
    beta = check_positive("beta", beta)
    s = check_sign("curvature_sign", sign)
    a = _coefficients("curvature_profile", curvature)
    k = np.arange(1, len(a) + 1, dtype=float)
    av = np.asarray(a, dtype=float)
    odd = (k % 2) == 1
    phi_half = -0.125 + float(np.sum(av[odd] / (2 * math.pi**2 * k[odd] ** 2)))
    phi_int = -1.0 / 12.0 + float(np.sum(av / (4 * math.pi**2 * k**2)))
    F0 = 48.0 * (-s * phi_half + 5.0 / (384.0 * beta))
    E0 = (0.5 / beta) * (-1.0 / (120.0 * beta) + 5.0 * F0 / 384.0) - 0.5 * s * F0 * phi_half \
        + (s / beta) * phi_int
    return F0, E0


@dataclass(frozen=True)
class ProfiledParameters(ShellParameters):
    """:class:`~lamsa.core.shell.modal.ShellParameters` of a uniform-thickness strip with a
    curvature profile: the same release series with the profiled F0 and E0
    (:func:`curvature_statics`).  Beyond the paper."""

    curvature: tuple = ()

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "curvature", _coefficients("curvature_profile", self.curvature))
        F0, E0 = curvature_statics(self.beta, self.sign, self.curvature)
        object.__setattr__(self, "_F0", F0)
        object.__setattr__(self, "_E0", E0)

    @property
    def F0(self) -> float:
        return self._F0

    @property
    def E0(self) -> float:
        return self._E0

    @property
    def R0(self) -> float:
        return 0.5 / self.beta - 0.5 * self._F0


# --------------------------------------------------------- Galerkin discretisation
def __getattr__(name):
    # ``_half_basis``: the half-strip Legendre basis, shared with the uniform Galerkin
    # solver (one construction); looked up on use because lamsa.core.shell.numerical
    # imports scipy.optimize and scipy.special, which a uniform strip never needs (issue 20)
    if name == "_half_basis":
        from .numerical import half_strip_basis

        return half_strip_basis
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclass(frozen=True, eq=False)
class _Discretisation:
    """Galerkin matrices of the profiled half strip and its undamped modes (cached)."""

    profile: Profile
    n_grid: int
    C: np.ndarray = field(repr=False)  # basis Legendre coefficients (nb, N+1)
    lam: np.ndarray = field(repr=False)  # K psi = lam M psi, ascending
    Psi: np.ndarray = field(repr=False)  # M-orthonormal modes in the basis (nb, nb)
    Ehat: np.ndarray = field(repr=False)  # Psi^T E Psi (drag matrix / H)
    K: np.ndarray = field(repr=False)
    g_curv: np.ndarray = field(repr=False)  # int t^3 c phi'' (times s)
    g_weight: np.ndarray = field(repr=False)  # -int t phi (times 1/beta)
    centre: np.ndarray = field(repr=False)  # phi(1/2)
    mass: np.ndarray = field(repr=False)  # int_0^{1/2} t phi
    area: np.ndarray = field(repr=False)  # int_0^{1/2} phi
    xq: np.ndarray = field(repr=False)
    wq: np.ndarray = field(repr=False)
    Phi_q: np.ndarray = field(repr=False)
    Phi2_q: np.ndarray = field(repr=False)
    t_q: np.ndarray = field(repr=False)
    c_q: np.ndarray = field(repr=False)


@dataclass(frozen=True, eq=False)
class _Matrices:
    """Galerkin matrices and quadrature of the profiled half strip (no eigenproblem)."""

    C: np.ndarray
    M: np.ndarray
    E: np.ndarray
    K: np.ndarray
    g_curv: np.ndarray
    g_weight: np.ndarray
    centre: np.ndarray
    mass: np.ndarray
    area: np.ndarray
    xq: np.ndarray
    wq: np.ndarray
    Phi_q: np.ndarray
    Phi2_q: np.ndarray
    t_q: np.ndarray
    c_q: np.ndarray


@lru_cache(maxsize=16)
def _basis_at_nodes(N: int, nq: int):
    """The half-strip basis and its second X-derivative at nq Gauss points (profile-free,
    cached: a design run meets a new profile at every step, the same N and nq)."""
    from scipy.special import roots_legendre

    from .numerical import half_strip_basis

    C = half_strip_basis(N)
    xi, w = roots_legendre(nq)
    Phi = npleg.legval(xi, C.T)  # (nb, nq)
    Phi2 = 16.0 * npleg.legval(xi, npleg.legder(C, m=2, axis=1).T)
    for a in (C, xi, w, Phi, Phi2):
        a.setflags(write=False)
    return C, xi, w, Phi, Phi2


@lru_cache(maxsize=256)
def _galerkin_matrices(profile: Profile, n_grid: int) -> _Matrices:
    N = n_grid
    K_max = max(len(profile.thickness), len(profile.curvature), 1)
    # t^3 c phi_i'' phi_j'' is a polynomial of degree 2N - 4 times an entire function whose
    # Chebyshev content on [0, 1/2] ends near degree ~ 3 pi K_max: 2 N + 8 K_max + 40 Gauss
    # points integrate it to rounding (checked by doubling in the tests)
    nq = 2 * N + 8 * K_max + 40
    C, xi, w, Phi, Phi2 = _basis_at_nodes(N, nq)
    X = 0.25 * (1.0 + xi)
    wX = 0.25 * w
    t = profile.t(X)
    c = profile.c(X)
    M = (Phi * (wX * t)) @ Phi.T
    E = (Phi * wX) @ Phi.T
    K = (Phi2 * (wX * t**3)) @ Phi2.T
    return _Matrices(C, M, E, K, Phi2 @ (wX * t**3 * c), -(Phi @ (wX * t)), C.sum(axis=1),
                     Phi @ (wX * t), Phi @ wX, X, wX, Phi, Phi2, t, c)


@lru_cache(maxsize=64)
def _discretise(profile: Profile, n_grid: int) -> _Discretisation:
    import scipy.linalg as sla

    N = n_grid
    m = _galerkin_matrices(profile, N)
    M, E, K = m.M, m.E, m.K
    # M is badly conditioned (its eigenvalues 1/lambda span ~ N^8), K is not (the basis is
    # orthonormal in int phi'' phi'', t^3 only reweights it): solve M u = (1/lambda) K u
    inv_lam, U = sla.eigh(M, K)
    if not inv_lam[np.argmax(inv_lam)] > 0:
        raise RuntimeError(f"profiled mass matrix not positive definite (n_grid={N})")
    order = np.argsort(inv_lam)[::-1]
    inv_lam, U = inv_lam[order], U[:, order]
    # the top discrete eigenvalues of a Legendre basis are spectral outliers (lambda ~ N^8, not
    # the physical n^4): 1/lambda spans ~1e15 at N = 96 and reaches rounding (even a negative
    # value) at N >= 144 for the thinnest profiles.  Modes below MODE_RATIO_MIN of the
    # fundamental's 1/lambda (omega > ~3e9) are dropped: quasi-static for every accepted tau,
    # their share of the release (the velocity kick w_hat/(tau omega)) is below rounding
    keep = inv_lam > MODE_RATIO_MIN * inv_lam[0]
    inv_lam, U = inv_lam[keep], U[:, keep]
    lam = 1.0 / inv_lam
    Psi = U / np.sqrt(inv_lam)  # M-orthonormal, K-diagonal (Psi^T K Psi = Lambda)
    Ehat = Psi.T @ E @ Psi
    return _Discretisation(
        profile, N, m.C, lam, Psi, 0.5 * (Ehat + Ehat.T), K, m.g_curv, m.g_weight, m.centre,
        m.mass, m.area, m.xq, m.wq, m.Phi_q, m.Phi2_q, m.t_q, m.c_q,
    )


@dataclass(frozen=True, eq=False)
class ProfiledStatics:
    """Latched statics of a profiled strip (beyond the paper; docs/profiled.md section 3).

    Attributes
    ----------
    F0 : float
        Signed latch force (the point force at X = 1/2 holding Z0(1/2) = 0) [-].
    E0 : float
        Stored energy int B (Z0_XX - s c)^2/2 + (1/beta) int m Z0 [-].
    R0 : float
        Latched end reaction 1/(2 beta) - F0/2 [-].
    """

    beta: float
    sign: int
    F0: float
    E0: float
    R0: float
    q_unlatched: np.ndarray = field(repr=False)
    q_latch: np.ndarray = field(repr=False)
    disc: _Discretisation = field(repr=False)

    def shape(self, X, latched: bool = True, derivative: int = 0) -> np.ndarray:
        """Z0(X) (latched) or U(X) (unlatched) on [0, 1] (mirrored about 1/2)."""
        q = self.q_unlatched + (self.F0 * self.q_latch if latched else 0.0)
        return _evaluate(self.disc, X, q, derivative)


def _evaluate(disc: _Discretisation, X, q: np.ndarray, derivative: int = 0) -> np.ndarray:
    """sum_i q[..., i] d^j phi_i/dX^j at X in [0, 1] (symmetric continuation)."""
    X = np.atleast_1d(np.asarray(X, dtype=float))
    if np.any(~np.isfinite(X)) or np.any((X < 0) | (X > 1)):
        raise ValueError("X must lie in [0, 1]")
    right = X > 0.5
    xi = 4.0 * np.where(right, 1.0 - X, X) - 1.0
    leg = np.asarray(q) @ disc.C
    if derivative:
        leg = npleg.legder(leg, m=derivative, axis=-1) * 4.0**derivative
    vals = npleg.legval(xi, np.moveaxis(leg, -1, 0))
    if derivative % 2 == 1:
        vals = np.where(right, -vals, vals)
    return vals


def _check_grid(n_grid) -> int:
    N = check_int("n_grid", n_grid, minimum=8)
    if N > MAX_N_GRID:
        raise ValueError(f"n_grid must be <= {MAX_N_GRID}, got {N}")
    return N


def _profile(thickness, curvature) -> Profile:
    if isinstance(thickness, Profile):
        return thickness
    return Profile(tuple(thickness or ()), tuple(curvature or ()))


def profiled_statics(beta: float, sign: int = -1, thickness=(), curvature=(), *,
                     n_grid: int = DEFAULT_N_GRID) -> ProfiledStatics:
    """Latch force, stored energy and latched shape of a profiled strip (Galerkin).

    Beyond the paper (docs/profiled.md section 3).  K q = s g_c + g_w/beta + F b with
    the latch constraint Z0(1/2) = 0 fixing F0; E0 by Gauss quadrature of the discrete
    Z0 (doubled for the full strip).
    """
    beta = check_positive("beta", beta)
    s = check_sign("curvature_sign", sign)
    prof = _profile(thickness, curvature)
    disc = _discretise(prof, _check_grid(n_grid))
    F0, E0, u, w = _statics(disc, beta, s)
    return ProfiledStatics(beta, s, F0, E0, 0.5 / beta - 0.5 * F0, u, w, disc)


def _statics(m, beta: float, s: int):
    """(F0, E0, u, w) from the Galerkin matrices ``m`` (a _Matrices or _Discretisation)."""
    import scipy.linalg as sla

    lu = sla.cho_factor(m.K)
    u = sla.cho_solve(lu, s * m.g_curv + m.g_weight / beta)
    w = sla.cho_solve(lu, 0.5 * m.centre)  # half the point load on the half strip
    F0 = -float(m.centre @ u) / float(m.centre @ w)
    q0 = u + F0 * w
    curv = q0 @ m.Phi2_q - s * m.c_q
    Z0 = q0 @ m.Phi_q
    E0 = 2.0 * float(np.sum(m.wq * (0.5 * m.t_q**3 * curv**2 + m.t_q * Z0 / beta)))
    return F0, E0, u, w


def profiled_latch(beta: float, sign: int = -1, thickness=(), curvature=(), *,
                   n_grid: int = DEFAULT_N_GRID) -> tuple[float, float]:
    """Latch force F0 and stored energy E0 of a profiled strip, without its eigenproblem.

    Beyond the paper (docs/profiled.md section 3): the same numbers as
    :func:`profiled_statics` (the same computation on the same matrices), for callers that
    need the statics only (the constraints of a design run).
    """
    beta = check_positive("beta", beta)
    s = check_sign("curvature_sign", sign)
    prof = _profile(thickness, curvature)
    F0, E0, _, _ = _statics(_galerkin_matrices(prof, _check_grid(n_grid)), beta, s)
    return F0, E0


# ---------------------------------------------------------------- release dynamics
@lru_cache(maxsize=64)
def _damped_modes(disc: _Discretisation, H: float):
    """Eigen-decomposition of the first-order modal system (cached per profile and H).

    With q = Psi eta, eta'' + H Ehat eta' + Lambda eta = ..., the state
    x = (Omega eta, eta') obeys x' = A x with A = [[0, Omega], [-Omega, -H Ehat]]
    (well conditioned: skew part plus the drag).  Returns (mu, V, V^-1).
    """
    import scipy.linalg as sla
    nb = disc.lam.size
    Om = np.sqrt(disc.lam)
    A = np.zeros((2 * nb, 2 * nb))
    A[:nb, nb:] = np.diag(Om)
    A[nb:, :nb] = -np.diag(Om)
    A[nb:, nb:] = -H * disc.Ehat
    mu, V = sla.eig(A)
    Vinv = sla.inv(V)
    # 1-norm condition number from the inverse already at hand (an SVD for the 2-norm one
    # cost more than the eigenproblem); within a factor 2 nb of it
    cond = np.linalg.norm(V, 1) * np.linalg.norm(Vinv, 1)
    if not np.isfinite(cond) or cond > 1e10:
        raise ValueError(
            f"damping H = {H!r} makes a discrete mode (nearly) critically damped "
            "(defective modal system); perturb H slightly")
    return mu, V, Vinv, Om


@dataclass(frozen=True, eq=False)
class _ModalConstants:
    """Everything of the release that depends on the profile and H only (cached): the
    damped modes and the modal images of the latch shape w (K w = phi(1/2)/2), of the mass
    and of the area; :class:`ProfiledRelease` only scales them by 1/tau."""

    mu: np.ndarray
    V: np.ndarray
    Om: np.ndarray
    Vw: np.ndarray  # V^-1 (0, w_hat)
    VCw: np.ndarray  # V^-1 (0, H Ehat w_hat)
    VOw: np.ndarray  # V^-1 (Omega w_hat, 0) (step release)
    rho: np.ndarray
    nu: np.ndarray
    mCw: float  # m_hat . H Ehat w_hat
    ew: float  # e_hat . w_hat
    mw: float  # m_hat . w_hat


@lru_cache(maxsize=64)
def _modal_constants(disc: _Discretisation, H: float) -> _ModalConstants:
    import scipy.linalg as sla

    mu, V, Vinv, Om = _damped_modes(disc, H)
    Psi = disc.Psi
    w = sla.cho_solve(sla.cho_factor(disc.K), 0.5 * disc.centre)  # = ProfiledStatics.q_latch
    M_w = Psi.T @ (disc.K @ w)  # = Lambda w_hat (K w = b), w_hat = Psi^T M w
    w_hat = M_w / disc.lam
    m_hat = Psi.T @ disc.mass
    e_hat = Psi.T @ disc.area
    Chat = H * disc.Ehat
    nb = Om.size
    # complex @ float is not done by BLAS (slow): make both operands complex
    Vr = np.ascontiguousarray(Vinv[:, nb:])
    Vl = np.ascontiguousarray(Vinv[:, :nb])
    rho = np.concatenate([-Om * m_hat, -Chat.T @ m_hat + H * e_hat])
    return _ModalConstants(
        mu, V, Om, Vr @ w_hat.astype(complex), Vr @ (Chat @ w_hat).astype(complex),
        Vl @ (Om * w_hat).astype(complex), V.T @ rho.astype(complex),
        V.T @ np.concatenate([np.zeros(nb), m_hat]).astype(complex),
        float(m_hat @ (Chat @ w_hat)), float(e_hat @ w_hat), float(m_hat @ w_hat))


def _dd_exp(a, b, T):
    """Divided difference (e^{aT} - e^{bT})/(a - b) of z -> exp(zT), complex nodes,
    accurate when a ~ b (elementwise; T broadcasts against a, b)."""
    d = a - b
    x = d * T
    small = np.abs(x) < 1e-4
    xs = np.where(small, 1.0, x)
    phi = np.where(small, 1.0 + x / 2.0 + x * x / 6.0 + x**3 / 24.0, np.expm1(xs) / xs)
    return np.exp(b * T) * T * phi


@dataclass(eq=False)
class ProfiledRelease:
    """Release of a latched profiled strip in modal state-space form (beyond the paper).

    R(T) (the end reaction from the force balance), V(T) = d/dT int m Z dX and Z(X, T)
    of the discretised strip, every mode released in closed form (docs/profiled.md
    section 4), plus the rigorous bounds the certified lift-off finder needs.
    """

    statics: ProfiledStatics
    tau: float
    H: float

    def __post_init__(self):
        self.tau = check_nonnegative("tau", self.tau)
        self.H = check_nonnegative("damping H", self.H)
        disc = self.statics.disc
        c = _modal_constants(disc, self.H)
        self.mu = c.mu
        self._V = c.V
        self._Om = c.Om
        tau = self.tau
        if tau > 0:
            self._y0 = c.Vw / tau
            self._d = -(c.Vw / tau**2 - c.VCw / tau)
            self._kf = (0.5 - (c.mCw - self.H * c.ew) / tau)
            self._vf = -c.mw / tau  # coefficient of f in V/(2 F0)
        else:  # step release: f = 0 for T > 0, the latched displacement is the initial state
            self._y0 = c.VOw
            self._d = np.zeros(c.mu.size, dtype=complex)
            self._kf = 0.0
            self._vf = 0.0
        self._rho = c.rho  # R - R_inf + F0 f kf = F0 Re(sum rho_k y_k)
        self._nu = c.nu  # V = 2 F0 (f vf + Re sum nu_k y_k)
        self._prepare()

    def _prepare(self):
        """Exponential-sum form of R, R', V (beyond the paper; docs/profiled.md section 4).

        A real system's modes come in conjugate pairs: only Im mu >= 0 is kept (weight 2
        for a pair).  Away from resonance (|mu + 1/tau| > 1e-3/tau) a mode is
        y = e^{mu T}(y0 - D) + D f(T), D = d/(-1/tau - mu), so
        R = R_inf + F0 [c_f f(T) + Re sum_k A_k e^{mu_k T}] with A_k = rho_k (y0_k - D_k);
        modes at resonance keep the divided-difference form.
        """
        mu = self.mu
        keep = mu.imag >= 0
        wgt = np.where(mu.imag > 0, 2.0, 1.0)
        if self.tau > 0:
            r = -1.0 / self.tau
            res = keep & (np.abs(mu - r) <= 1e-3 * abs(r))
        else:
            r = 0.0
            res = np.zeros(mu.shape, dtype=bool)
        reg = keep & ~res
        D = np.zeros(mu.shape, dtype=complex)
        if self.tau > 0:
            D[reg] = self._d[reg] / (r - mu[reg])
        self._reg_mu = mu[reg]
        self._reg_A = (wgt * self._rho * (self._y0 - D))[reg]
        self._reg_B = (wgt * self._nu * (self._y0 - D))[reg]
        self._cf = -self._kf + float(np.sum((wgt * self._rho * D)[reg]).real)
        self._cv = self._vf + float(np.sum((wgt * self._nu * D)[reg]).real)
        self._res = np.flatnonzero(res)
        self._res_w = wgt[res]

    # ------------------------------------------------------------------ values
    @property
    def F0(self) -> float:
        return self.statics.F0

    @property
    def R_inf(self) -> float:
        return 0.5 / self.statics.beta

    def release(self, T):
        T = np.asarray(T, dtype=float)
        return np.exp(-T / self.tau) if self.tau > 0 else np.zeros_like(T)

    def release_derivative(self, T):
        T = np.asarray(T, dtype=float)
        return -np.exp(-T / self.tau) / self.tau if self.tau > 0 else np.zeros_like(T)

    def modal_state(self, T, derivative: bool = False):
        """y_k(T) (or y_k') for every complex mode, shape T.shape + (modes,)."""
        T = np.asarray(T, dtype=float)[..., None]
        mu = self.mu
        y = np.exp(mu * T) * self._y0
        if self.tau > 0:
            y = y + self._d * _dd_exp(-1.0 / self.tau, mu, T)
        if derivative:
            y = mu * y + (self._d * np.exp(-T / self.tau) if self.tau > 0 else 0.0)
        return y

    def _resonant(self, T, weights, derivative=False):
        if not self._res.size:
            return 0.0
        T = np.asarray(T, dtype=float)[..., None]
        k = self._res
        mu = self.mu[k]
        r = -1.0 / self.tau
        y = np.exp(mu * T) * self._y0[k] + self._d[k] * _dd_exp(r, mu, T)
        if derivative:
            y = mu * y + self._d[k] * np.exp(r * T)
        return (y @ (self._res_w * weights[k])).real

    def _expsum(self, T, coef, derivative=False):
        T = np.asarray(T, dtype=float)
        flat = np.atleast_1d(T).ravel()
        c = coef * self._reg_mu if derivative else coef
        out = np.empty(flat.size)
        step = max(1, (1 << 20) // max(self._reg_mu.size, 1))
        for i in range(0, flat.size, step):
            # einsum, not BLAS: a threaded zgemv this small costs more in thread wake-ups
            # than in arithmetic (measured 10-40x slower on a busy machine)
            out[i:i + step] = np.einsum("ij,j->i", _exp_outer(flat[i:i + step], self._reg_mu),
                                        c).real

        return out.reshape(T.shape)

    def reaction_force(self, T):
        """End reaction R(T) of the discretised strip (integrated force balance) [-]."""
        T = np.asarray(T, dtype=float)
        if T.shape == (1,) and not self._res.size and self.tau > 0:
            # one point (the bisections of the lift-off search: most of the calls): the same
            # sum without the array machinery, ~4x less overhead
            t = float(T[0])
            e = np.exp(self._reg_mu * t)
            s = float(np.einsum("i,i->", e, self._reg_A).real)
            return np.array([self.R_inf + self.F0 * (self._cf * math.exp(-t / self.tau) + s)])
        return self.R_inf + self.F0 * (self._cf * self.release(T) + self._expsum(T, self._reg_A)
                                       + self._resonant(T, self._rho))

    def reaction_force_derivative(self, T):
        """dR/dT of the discretised strip."""
        T = np.asarray(T, dtype=float)
        return self.F0 * (self._cf * self.release_derivative(T) + self._expsum(T, self._reg_A, True)
                          + self._resonant(T, self._rho, True))

    def com_velocity(self, T):
        """V(T) = d/dT int_0^1 t Z dX (centre-of-mass velocity; total mass 1) [-]."""
        T = np.asarray(T, dtype=float)
        return 2.0 * self.F0 * (self._cv * self.release(T) + self._expsum(T, self._reg_B)
                                + self._resonant(T, self._nu))

    def shape(self, X, T):
        """Z(X, T) on the grid X, shape (len(T), len(X)) [-]."""
        T = np.atleast_1d(np.asarray(T, dtype=float))
        st = self.statics
        nb = self._Om.size
        x = (self.modal_state(T) @ self._V.T).real  # (len T, 2 nb)
        eta = x[:, :nb] / self._Om
        q = (st.q_unlatched[None, :] + st.F0 * self.release(T)[:, None] * st.q_latch[None, :]
             + st.F0 * eta @ st.disc.Psi.T)
        return _evaluate(st.disc, X, q)

    # ------------------------------------------------------------ rigorous bounds
    def _resonant_bounds(self, Ta: float) -> tuple[float, float]:
        """(sup |sum_res rho_k y_k|, sup |sum_res rho_k y_k'|) over T >= Ta."""
        if not self._res.size:
            return 0.0, 0.0
        k = self._res
        mu = self.mu[k]
        a = np.minimum(mu.real, 0.0)
        r = -1.0 / self.tau
        m = np.maximum(a, r)
        with np.errstate(over="ignore", invalid="ignore"):
            E = np.where(m < 0, _sup_t_exp(m, Ta), np.inf)  # |e[r, mu](T)| <= T e^{mT}
        y = np.abs(self._y0[k]) * np.exp(a * Ta) + np.abs(self._d[k]) * E
        yp = np.abs(mu) * y + np.abs(self._d[k]) * math.exp(r * Ta)
        wr = self._res_w * np.abs(self._rho[k])
        return float(np.sum(wr * y)), float(np.sum(wr * yp))

    def lipschitz(self, Ta: float) -> float:
        """Bound on sup_{T >= Ta} |R'(T)| of the discretised strip (non-increasing in Ta)."""
        fp = math.exp(-Ta / self.tau) / self.tau if self.tau > 0 else 0.0
        a = np.minimum(self._reg_mu.real, 0.0)
        reg = float(np.sum(np.abs(self._reg_A * self._reg_mu) * np.exp(a * Ta)))
        return abs(self.F0) * (abs(self._cf) * fp + reg + self._resonant_bounds(Ta)[1])

    def transient_bound(self, Ta: float) -> float:
        """Bound on sup_{T >= Ta} |R(T) - 1/(2 beta)| of the discretised strip."""
        f = math.exp(-Ta / self.tau) if self.tau > 0 else 0.0
        a = np.minimum(self._reg_mu.real, 0.0)
        reg = float(np.sum(np.abs(self._reg_A) * np.exp(a * Ta)))
        return abs(self.F0) * (abs(self._cf) * f + reg + self._resonant_bounds(Ta)[0])


#: rows of one chunk of the recurrence in :func:`_exp_outer`
_EXP_CHUNK = 64


def _exp_outer(T: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """exp(outer(T, mu)) for a 1-D T, by recurrence where T is a uniform grid.

    The lift-off search and the margin sample R on uniform grids T_j = T_0 + j h (blocks
    of up to 512 points).  There exp(mu T_j) = exp(mu T_c) z^(j - c), z = exp(mu h),
    restarted from an exact exp every ``_EXP_CHUNK`` rows: one complex product per entry
    instead of a complex exp (~30x cheaper; libm's cexp is slow for the phases ~1e8 of the
    highest discrete modes), relative error <= ~70 eps (|z| <= 1: no growth).  Used only
    when T matches the grid to 4 eps max|T| (the rounding of T_0 + j h), so the phase
    error stays of the order of the rounding of mu T itself; anything else: direct exp.
    Checked against the direct exp in tests/test_profiled.py.  Beyond the paper
    (docs/profiled.md section 5).
    """
    n = T.size
    if n >= 2 * _EXP_CHUNK:
        h = (T[-1] - T[0]) / (n - 1)
        grid = T[0] + h * np.arange(n)
        if h > 0 and np.max(np.abs(T - grid)) <= 4 * np.finfo(float).eps * max(abs(T[-1]),
                                                                              abs(T[0])):
            nc = -(-n // _EXP_CHUNK)
            base = np.exp(np.multiply.outer(T[::_EXP_CHUNK], mu))  # (nc, m), exact
            pw = np.empty((_EXP_CHUNK, mu.size), dtype=complex)
            pw[0] = 1.0
            pw[1:] = np.exp(mu * h)
            np.cumprod(pw, axis=0, out=pw)
            # T_{c + j} - T_c = j h up to the grid check above
            E = (base[:, None, :] * pw[None, :, :]).reshape(nc * _EXP_CHUNK, mu.size)
            return E[:n]
    return np.exp(np.multiply.outer(T, mu))


def _sup_t_exp(m, Ta: float):
    """sup_{T >= Ta} T e^{m T} for m < 0 (elementwise)."""
    m = np.asarray(m, dtype=float)
    Ts = np.maximum(Ta, 1.0 / -m)
    return Ts * np.exp(m * Ts)


def profiled_release(beta: float, tau: float, H: float, sign: int = -1, thickness=(),
                     curvature=(), *, n_grid: int = DEFAULT_N_GRID) -> ProfiledRelease:
    """The released profiled strip of degree ``n_grid`` (beyond the paper)."""
    st = profiled_statics(beta, sign, thickness, curvature, n_grid=n_grid)
    return ProfiledRelease(st, tau, H)


# ------------------------------------------------------------------------ lift-off
@dataclass(frozen=True)
class ProfiledJumpResult(_jump.JumpResult):
    """:class:`~lamsa.core.shell.jump.JumpResult` of a profiled strip.

    ``thickness_profile`` and ``curvature_profile`` are the cosine coefficients b_k and
    a_k; ``method`` is 'series' (t = 1: the certified series of SI eq:R with the profiled
    F0, E0) or 'galerkin' (t != 1; ``n_grid`` is the basis degree, ``n_modes`` the number
    of discrete modes, ``t_jump_error`` the change of T_jump against a coarser basis plus
    the root bracket; ``certified`` means the discrete model's first root is proven and
    that change is below 1e-4 T_jump).
    """

    thickness_profile: tuple = ()
    curvature_profile: tuple = ()
    method: str = "series"
    n_grid: int = 0


def _search_release(rel: ProfiledRelease):
    """Certified first zero of the discrete R(T); returns (search, window, certified_no_jump)."""
    P = 2.0 / math.pi  # period of the uniform fundamental
    # sampling cap: resolves the release during it (tau/40 up to 10 tau), the fundamental (or a
    # slow release, up to tau = 10) after; the Lipschitz bound certifies every step anyway
    h_fast = min(1.0 / math.pi**2, rel.tau if rel.tau > 0 else 1.0) / 40.0
    h_slow = max(1.0 / math.pi**2, min(rel.tau, 10.0)) / 40.0
    # a fast release (tau < 1/pi^2) is sampled finely for 10 tau; a slow one at h_slow from
    # the start (the steps shrink by themselves where R nears 0; was 250 samples per
    # fundamental period over 10 tau: 24 ms at tau = 10, 219 ms at tau = 100, docs/profiled.md)
    t_split = 10.0 * rel.tau if rel.tau < 1.0 / math.pi**2 else 0.0
    # time after which the transient bound proves R > 0
    target = rel.R_inf
    t_star = math.inf
    if rel.H > 0 and rel.transient_bound(1e7) < target:
        lo, hi = 0.0, 1.0
        while rel.transient_bound(hi) >= target:
            lo, hi = hi, 2 * hi
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if rel.transient_bound(mid) >= target:
                lo = mid
            else:
                hi = mid
            if hi - lo < 0.01 * hi:
                break
        t_star = hi
    t_cap = _window(rel.tau)
    t1 = min(t_star, t_cap)
    search = None
    t0 = 0.0
    # search in growing windows so a jump is found without paying for the whole window
    w = 10.0 * rel.tau + 2 * P
    while True:
        te = min(t0 + w, t1)
        if t0 < t_split < te:
            te = t_split
        h = h_fast if t0 < t_split else h_slow
        s = first_zero(rel.reaction_force, rel.lipschitz, t0, te, h0=h * 1e-3, h_max=h)
        search = s if search is None else _jump._merge(search, s)
        if s.found or te >= t1:
            break
        t0, w = te, 2 * w
    return search, t1, (not search.found) and t1 >= t_star


def _galerkin_jump(beta, tau, H, sign, prof: Profile, n_grid: int):
    rel = profiled_release(beta, tau, H, sign, prof, n_grid=n_grid)
    search, window, no_jump_ok = _search_release(rel)
    if search.found:
        t = float(search.t_root)
        V = float(rel.com_velocity(np.array([t]))[0])
        return rel, search, t, V, no_jump_ok
    return rel, search, math.nan, math.nan, no_jump_ok


def profiled_jump(beta: float, tau: float, H: float, sign: int = -1, thickness=(), curvature=(),
                  *, modes="converged", rtol: float = _jump.DEFAULT_RTOL,
                  n_grid: int | None = None, error_estimate: bool = True) -> ProfiledJumpResult:
    """Lift-off time, take-off velocity and efficiency of a profiled strip.

    Beyond the paper (docs/profiled.md); the uniform profile is SI eq:R exactly.

    Parameters
    ----------
    beta, tau, H : float
        Groups of the mean strip (mean thickness, mean curvature) [-] (SI eq:groups).
    sign : {-1, 1}
        Sign of the mean curvature (-1: the paper's arch).
    thickness, curvature : sequence of float
        Cosine coefficients b_k, a_k of t(X) and c(X) (see :class:`Profile`).
    modes, rtol
        As :func:`~lamsa.core.shell.jump.jump`, for a uniform thickness (the series route).
    n_grid : int, optional
        Basis degree for a thickness profile (default :data:`DEFAULT_N_GRID`, at most
        :data:`MAX_N_GRID`); the error estimate uses a second basis of degree 2/3 of it.
    error_estimate : bool
        Solve the second basis (default).  Without it ``t_jump_error`` is the root
        bracket only and ``certified`` is False (the resolution is not checked): the
        fast path for many evaluations.

    Returns
    -------
    ProfiledJumpResult
        ``efficiency_percent`` = 100 (V^2/2)/E0 at lift-off with V = d/dT int t Z dX.
    """
    prof = _profile(thickness, curvature)
    if prof.uniform_thickness:
        params = ProfiledParameters(beta, tau, H, sign, curvature=prof.curvature)
        res = _jump.jump_parameters(params, modes, rtol=rtol)
        fields = {k: getattr(res, k) for k in res.__dataclass_fields__}
        return ProfiledJumpResult(**fields, thickness_profile=(),
                                  curvature_profile=prof.curvature, method="series", n_grid=0)
    if isinstance(modes, str):
        if modes not in ("converged",):
            raise ValueError("modes: a thickness profile is solved with the Galerkin basis; "
                             "use modes='converged' and n_grid to set the resolution")
    else:
        raise ValueError("modes: a thickness profile is solved with the Galerkin basis; "
                         "use modes='converged' and n_grid to set the resolution")
    beta = check_positive("beta", beta)
    tau = check_nonnegative("tau", tau)
    H = check_nonnegative("damping H", H)
    sign = check_sign("curvature_sign", sign)
    if tau == 0:
        raise ValueError(
            "tau = 0 with a thickness profile: the step release excites every discrete mode and "
            "its lift-off depends on the resolution (docs/model.md section 6); use tau > 0")
    if not (TAU_RANGE[0] <= tau <= TAU_RANGE[1]):
        raise ValueError(f"tau with a thickness profile must lie in [{TAU_RANGE[0]:g}, "
                         f"{TAU_RANGE[1]:g}] (the release must be resolved by the basis and "
                         f"the search window stay bounded), got {tau!r}")
    if H > H_PROFILE_MAX:
        raise ValueError(f"damping H with a thickness profile must be <= {H_PROFILE_MAX:g}, "
                         f"got {H!r}")
    N = _check_grid(DEFAULT_N_GRID if n_grid is None else n_grid)
    N2 = max(8, (2 * N) // 3)
    rel, search, t, V, no_jump_ok = _galerkin_jump(beta, tau, H, sign, prof, N)
    if error_estimate:
        rel2, search2, t2, V2, _ = _galerkin_jump(beta, tau, H, sign, prof, N2)
        # default basis: refine (x 3/2, up to ADAPTIVE_N_GRID_MAX) while the two resolutions
        # disagree (docs/profiled.md section 5: fast releases at thin points converge slowly)
        while (n_grid is None and N < ADAPTIVE_N_GRID_MAX
               and not _resolved(search, t, search2, t2)):
            search2, t2 = search, t
            N2, N = N, min(ADAPTIVE_N_GRID_MAX, (3 * N) // 2)
            rel, search, t, V, no_jump_ok = _galerkin_jump(beta, tau, H, sign, prof, N)
    else:  # no second basis: nothing to compare with
        search2, t2 = search, t
    st = rel.statics
    E0 = st.E0
    n_evals = search.n_evals + (search2.n_evals if error_estimate else 0)
    common = dict(thickness_profile=prof.thickness, curvature_profile=prof.curvature,
                  method="galerkin", n_grid=N)
    if search.found:
        if search2.found:
            t_err = abs(t - t2)
        else:
            t_err = math.inf
        t_err = max(t_err, 1e-15 * t)
        t_err = float(t_err)
        resolved = error_estimate and t_err <= RESOLUTION_RTOL * max(t, 1e-3)
        certified = bool((not search.graze) and resolved and tau > 0)
        K = 0.5 * V * V
        if tau == 0:
            msg = ("tau = 0: lift-off of the discretised strip; the step release excites every "
                   "mode and the answer depends on the resolution (docs/model.md section 6): "
                   f"T_jump changed by {t_err:.1e} against n_grid = {N2}; not certified")
        elif search.graze:
            msg = "grazing contact: R touches 0"
        elif not error_estimate:
            msg = "lift-off of the discretised strip certified; resolution not checked"
        elif resolved:
            msg = ("lift-off of the discretised strip certified; T_jump changed by "
                   f"{t_err:.1e} against n_grid = {N2} (an estimate, not a bound)")
        else:
            msg = (f"lift-off found, but T_jump changed by {t_err:.1e} against n_grid = {N2}: "
                   "raise n_grid")
        margin = _margin(rel, t)
        return ProfiledJumpResult(
            beta, tau, H, sign, st.F0, E0, True, t, V, K, 100.0 * K / E0, margin,
            float(search.lower_bound), rel.mu.size // 2, "converged", math.nan, t_err, certified,
            _jump.STATUS_OK if certified else _jump.STATUS_UNCERTIFIED, msg, n_evals, **common)
    agree = not search2.found
    certified = bool(no_jump_ok and agree and tau > 0 and error_estimate)
    if certified:
        msg = "no jump: R > 0 for all T for the discretised strip (certified)"
    elif not agree:
        msg = f"no jump at n_grid = {N}, but the strip lifts off at n_grid = {N2}: raise n_grid"
    else:
        msg = (f"no jump found up to T = {_fmt(rel)}; for H = 0 (or a slow decay) R cannot be "
               "proven positive for all later times")
    return ProfiledJumpResult(
        beta, tau, H, sign, st.F0, E0, False, math.nan, math.nan, 0.0, 0.0,
        float(search.min_sample), float(search.lower_bound), rel.mu.size // 2, "converged", math.nan, math.nan, certified,
        _jump.STATUS_OK if certified else _jump.STATUS_UNDETERMINED, msg, n_evals, **common)


def _resolved(search, t, search2, t2) -> bool:
    """Two resolutions agree: both jump with T_jump within RESOLUTION_RTOL, or neither."""
    if search.found != search2.found:
        return False
    if not search.found:
        return True
    return abs(t - t2) <= RESOLUTION_RTOL * max(t, 1e-3)


def _margin(rel: ProfiledRelease, t_jump: float) -> float:
    """Smallest interior local minimum of R on [0, t_jump) (nan if R has none), refined."""
    from scipy.optimize import minimize_scalar

    h = min(1.0 / math.pi**2, rel.tau if rel.tau > 0 else 1.0) / 40.0
    T = np.arange(0.0, t_jump, h)
    if T.size < 3:
        return math.nan
    R = rel.reaction_force(T)
    i = np.flatnonzero((R[1:-1] < R[:-2]) & (R[1:-1] <= R[2:])) + 1
    if not i.size:
        return math.nan
    k = int(i[np.argmin(R[i])])
    res = minimize_scalar(lambda x: float(rel.reaction_force(np.array([x]))[0]),
                          bounds=(T[k - 1], T[k + 1]), method="bounded", options={"xatol": 1e-12})
    return float(min(res.fun, R[k]))


def _window(tau: float) -> float:
    """Longest window searched where no-jump cannot be certified (H = 0 or slow decay):
    the release transient (50 tau) or ~30 fundamental periods (20)."""
    return max(20.0, 50.0 * tau)


def _fmt(rel: ProfiledRelease) -> str:
    return f"{_window(rel.tau):.4g}"
