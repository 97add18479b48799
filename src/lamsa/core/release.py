"""Release protocols F(T)/F0 of a force-controlled latch.

Implements SI eq:relaxation (exponential, linear ramp and cosine release, each with
time scale ``tau``) and main-text eqn:ForceBC (the exponential release of the shell),
plus, beyond the paper, the instantaneous step, a table of samples and an arbitrary
callable.  Every protocol is a :class:`ReleaseProtocol`: a frozen object with a
vectorised ``value(T)`` = F(T)/F0 and ``derivative(T)``, the time ``t_end`` after
which F is identically zero, and the ``kinks`` where F or F' is discontinuous.

Conventions (documented in docs/protocols.md):

* F(0) = 1; T < 0 is "latched" and F(T) = 1 there.
* ``tau = 0`` for exponential / linear / cosine is the instantaneous step.
* The step is F(0) = 1, F(T) = 0 for T > 0 (``t_end = 0``).
* A table (T_i, F_i) is piecewise linear, needs T_0 = 0, F_0 = 1, strictly
  increasing finite T and finite F, and **holds its last value** F_last for T > T_last
  (so a table that should release completely must end with F = 0; then ``t_end`` is
  the first sample after which F stays 0).  Holding the last value keeps F continuous;
  dropping to zero would hide an unrequested step in the protocol.
* A callable must be vectorised or scalar, with F(0) = 1 and finite values; its
  derivative is a central finite difference.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ._validate import check_nonnegative, check_real

__all__ = [
    "ReleaseProtocol",
    "PROTOCOL_NAMES",
    "exponential",
    "linear",
    "cosine",
    "step",
    "tabulated",
    "from_callable",
    "get_protocol",
]

PROTOCOL_NAMES = ("exponential", "linear", "cosine", "step")

# |F(0) - 1| allowed for a user callable: rounding of a formula evaluated at 0.
_F0_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class ReleaseProtocol:
    """A normalised latch-release protocol f(T) = F(T)/F0 (SI eq:relaxation).

    Build one with :func:`exponential`, :func:`linear`, :func:`cosine`, :func:`step`,
    :func:`tabulated`, :func:`from_callable` or :func:`get_protocol`.

    Attributes
    ----------
    kind : str
        ``"exponential"``, ``"linear"``, ``"cosine"``, ``"step"``, ``"tabulated"`` or
        ``"callable"``.
    tau : float
        Release time scale [-] (time in units of (rho h l^4/EI)^(1/2) for the shell,
        (m1/k)^(1/2) for the mass-spring).  0 for the step; for a table the last sample
        time; for a callable the user's ``tau`` (a label only).
    t_end : float
        F(T) = 0 for all T >= t_end [-]: tau (linear, cosine), 0 (step), inf
        (exponential, callable unless given).
    kinks : tuple of float
        Times where F or F' is discontinuous [-] (ODE solvers restart there).
    """

    kind: str
    tau: float
    t_end: float
    kinks: tuple[float, ...]
    samples: tuple[tuple[float, ...], tuple[float, ...]] | None = field(default=None, repr=False)
    func: Callable | None = field(default=None, repr=False)

    @functools.cached_property
    def table(self) -> tuple[np.ndarray, np.ndarray]:
        """The samples (ts, fs) of a tabulated release as read-only float arrays, made once
        (a lift-off search evaluates f at tens of thousands of single T: converting the
        tuples on every call was most of a replayed latch table's cost, issue 17)."""
        ts, fs = (np.array(a, dtype=float) for a in self.samples)
        ts.flags.writeable = False
        fs.flags.writeable = False
        return ts, fs

    # ------------------------------------------------------------------ values
    def value(self, T) -> np.ndarray:
        """f(T) = F(T)/F0, vectorised; 1 for T <= 0 [-]."""
        T = np.asarray(T, dtype=float)
        k, tau = self.kind, self.tau
        if k == "step":
            out = np.where(T > 0, 0.0, 1.0)
        elif k == "exponential":
            out = np.exp(-np.maximum(T, 0.0) / tau)
        elif k == "linear":
            out = np.clip(1.0 - T / tau, 0.0, 1.0)
        elif k == "cosine":
            Tc = np.clip(T, 0.0, tau)
            out = np.where(T >= tau, 0.0, np.cos(0.5 * np.pi * Tc / tau))
        elif k == "tabulated":
            ts, fs = self.table
            out = np.interp(T, ts, fs, left=1.0, right=fs[-1])
        else:  # callable
            out = _call(self.func, np.maximum(T, 0.0))
            out = np.where(T < 0, 1.0, out)
            if math.isfinite(self.t_end):
                out = np.where(T >= self.t_end, 0.0, out)
        return out

    def derivative(self, T) -> np.ndarray:
        """f'(T) [-]; at a kink the right-hand derivative.  0 for T < 0 (and the step's
        delta function at T = 0 is not represented)."""
        T = np.asarray(T, dtype=float)
        k, tau = self.kind, self.tau
        inside = (T >= 0) & (T < self.t_end)
        if k == "step":
            out = np.zeros_like(T)
        elif k == "exponential":
            out = np.where(T >= 0, -np.exp(-np.maximum(T, 0.0) / tau) / tau, 0.0)
        elif k == "linear":
            out = np.where(inside, -1.0 / tau, 0.0)
        elif k == "cosine":
            Tc = np.clip(T, 0.0, tau)
            out = np.where(inside, -0.5 * np.pi / tau * np.sin(0.5 * np.pi * Tc / tau), 0.0)
        elif k == "tabulated":
            ts, fs = self.table
            slopes = np.append(np.diff(fs) / np.diff(ts), 0.0)
            idx = np.searchsorted(ts, T, side="right") - 1
            out = np.where(T >= 0, slopes[np.clip(idx, 0, len(slopes) - 1)], 0.0)
        else:
            h = 1e-6 * max(1.0, self.tau if math.isfinite(self.tau) else 1.0)
            Tp = np.maximum(T, 0.0)
            lo = np.maximum(Tp - h, 0.0)
            out = (self.value(Tp + h) - self.value(lo)) / (Tp + h - lo)
            out = np.where(inside, out, 0.0)
        return out

    def integral(self) -> float:
        """int_0^inf |f(T)| dT [-] (inf when F does not vanish), used by error bounds."""
        k, tau = self.kind, self.tau
        if k == "step":
            return 0.0
        if k in ("exponential", "linear"):
            return tau if k == "exponential" else 0.5 * tau
        if k == "cosine":
            return 2.0 * tau / np.pi
        if k == "tabulated":
            ts, fs = self.table
            if fs[-1] != 0:
                return math.inf
            # trapezoid of |F_i|: exact where F keeps its sign on a segment and an upper
            # bound where it changes sign (|a + b s| <= (1-s)|a| + s|b|), as bounds need.
            return float(np.trapezoid(np.abs(fs), ts))
        return math.inf

    @property
    def final_value(self) -> float:
        """F_c: the constant value F takes for T >= the last kink [-] (0 except for a
        table that ends above 0; ``nan`` for a callable without ``t_end``)."""
        if self.kind == "tabulated":
            return float(self.samples[1][-1])
        if self.kind == "callable" and not math.isfinite(self.t_end):
            return math.nan
        return 0.0

    @property
    def sup_abs(self) -> float:
        """sup_T |F(T)| [-] (1 for the paper's protocols; sampled for a callable)."""
        if self.kind == "tabulated":
            return float(np.max(np.abs(self.samples[1])))
        if self.kind == "callable":
            top = self.t_end if math.isfinite(self.t_end) else 20.0 * self.tau
            return float(np.max(np.abs(self.value(np.linspace(0.0, top, 2001)))))
        return 1.0

    def tail_integral(self, T: float) -> float:
        """Upper bound on int_T^inf |F(s) - F_c| ds [-] (inf when unknown), for bounds."""
        k, tau, T = self.kind, self.tau, max(float(T), 0.0)
        if k == "step" or T >= self.t_end:
            return 0.0
        if k == "exponential":
            return tau * math.exp(-T / tau)
        if k == "linear":
            return 0.5 * (tau - T) ** 2 / tau
        if k == "cosine":
            return 2.0 * tau / math.pi * (1.0 - math.sin(0.5 * math.pi * T / tau))
        if k == "tabulated":
            ts, fs = self.table
            d = np.abs(fs - fs[-1])
            keep = ts > T
            tt = np.concatenate([[T], ts[keep]])
            dd = np.concatenate([[abs(float(self.value(T)) - fs[-1])], d[keep]])
            # trapezoid of |.| at the nodes bounds the integral of |piecewise linear|
            return float(np.trapezoid(dd, tt)) if tt.size > 1 else 0.0
        return math.inf

    def __call__(self, T) -> np.ndarray:
        return self.value(T)

    @property
    def label(self) -> str:
        """Short text for legends and messages."""
        if self.kind in ("exponential", "linear", "cosine"):
            return f"{self.kind}, tau={self.tau:g}"
        return self.kind


def _call(func, T: np.ndarray) -> np.ndarray:
    try:
        out = np.asarray(func(T), dtype=float)
        if out.shape != T.shape:
            out = np.broadcast_to(out, T.shape).astype(float)
    except Exception:
        out = np.array([float(func(t)) for t in T.ravel()]).reshape(T.shape)
    return out


def step() -> ReleaseProtocol:
    """Instantaneous release: F(0) = 1, F(T) = 0 for T > 0 (beyond the paper; the
    tau -> 0 limit of SI eq:relaxation)."""
    return ReleaseProtocol("step", 0.0, 0.0, (0.0,))


def exponential(tau: float) -> ReleaseProtocol:
    """F/F0 = exp(-T/tau) (main text eqn:ForceBC, SI eq:relaxation); tau = 0 is the step."""
    tau = check_nonnegative("tau", tau)
    if tau == 0:
        return step()
    return ReleaseProtocol("exponential", tau, math.inf, (0.0,))


def linear(tau: float) -> ReleaseProtocol:
    """F/F0 = (1 - T/tau) Theta(tau - T) (SI eq:relaxation, eq:linear); tau = 0 is the step."""
    tau = check_nonnegative("tau", tau)
    if tau == 0:
        return step()
    return ReleaseProtocol("linear", tau, tau, (0.0, tau))


def cosine(tau: float) -> ReleaseProtocol:
    """F/F0 = cos(pi T/(2 tau)) Theta(tau - T) (SI eq:relaxation, eq:cosine); tau = 0 is the step.

    F is continuous with F'(0) = 0; F' jumps from -pi/(2 tau) to 0 at T = tau.
    """
    tau = check_nonnegative("tau", tau)
    if tau == 0:
        return step()
    return ReleaseProtocol("cosine", tau, tau, (0.0, tau))


def tabulated(T, F) -> ReleaseProtocol:
    """Piecewise-linear protocol through the samples (T_i, F_i) (beyond the paper).

    Parameters
    ----------
    T : array_like
        Sample times [-], finite, strictly increasing, T[0] = 0, at least 2 samples.
    F : array_like
        F/F0 at the samples [-], finite, F[0] = 1.  F is held at F[-1] after T[-1].
    """
    ts = np.asarray(T, dtype=float).ravel()
    fs = np.asarray(F, dtype=float).ravel()
    if ts.size != fs.size:
        raise ValueError(f"T and F must have the same length, got {ts.size} and {fs.size}")
    if ts.size < 2:
        raise ValueError(f"a release table needs at least 2 samples, got {ts.size}")
    if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(fs))):
        raise ValueError("release table: T and F must be finite")
    if ts[0] != 0:
        raise ValueError(f"release table: T[0] must be 0, got {ts[0]!r}")
    if np.any(np.diff(ts) <= 0):
        raise ValueError("release table: T must be strictly increasing (sorted, no repeats)")
    if abs(fs[0] - 1.0) > _F0_TOL:
        raise ValueError(f"release table: F[0] must be 1 (F normalised by F0), got {fs[0]!r}")
    fs[0] = 1.0
    if fs[-1] == 0:
        nz = np.nonzero(fs != 0)[0]
        t_end = float(ts[nz[-1] + 1])
    else:
        t_end = math.inf
    slope = np.diff(fs) / np.diff(ts)
    kink_idx = [0] + [i for i in range(1, ts.size - 1) if slope[i] != slope[i - 1]]
    if fs[-1] != 0 or slope[-1] != 0:
        kink_idx.append(ts.size - 1)
    kinks = tuple(sorted({float(ts[i]) for i in kink_idx if ts[i] <= t_end}))
    return ReleaseProtocol(
        "tabulated", float(ts[-1]), t_end, kinks, samples=(tuple(ts), tuple(fs))
    )


def from_callable(func: Callable, *, tau: float = 1.0, t_end: float = math.inf,
                  kinks=(0.0,)) -> ReleaseProtocol:
    """Wrap a user function F(T)/F0 (beyond the paper).

    Parameters
    ----------
    func : callable
        ``func(T)`` for an array (or scalar) of times T >= 0 [-]; must give F(0) = 1 and
        finite values.  Checked on 201 points in [0, 10 tau] (or [0, t_end]).
    tau : float
        A time scale [-] used only for labels and finite-difference steps.
    t_end : float
        If finite, F is taken as 0 for T >= t_end [-].
    kinks : sequence of float
        Times where F or F' is discontinuous [-].
    """
    if not callable(func):
        raise ValueError(f"func must be callable, got {func!r}")
    tau = check_real("tau", tau)
    if not tau > 0:
        raise ValueError(f"tau must be > 0 (allowed range: (0, inf)), got {tau!r}")
    t_end = check_real("t_end", t_end, allow_inf=True)
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0 (allowed range: (0, inf]), got {t_end!r}")
    f0 = float(_call(func, np.zeros(1))[0])
    if not math.isfinite(f0) or abs(f0 - 1.0) > _F0_TOL:
        raise ValueError(f"release function: F(0) must be 1 (F normalised by F0), got {f0!r}")
    probe = np.linspace(0.0, t_end if math.isfinite(t_end) else 10.0 * tau, 201)
    if not np.all(np.isfinite(_call(func, probe))):
        raise ValueError("release function: F(T) must be finite")
    ks = sorted({0.0, *(float(check_nonnegative("kink", k)) for k in kinks)})
    if math.isfinite(t_end):
        ks = sorted({*(k for k in ks if k <= t_end), t_end})
    return ReleaseProtocol("callable", tau, t_end, tuple(ks), func=func)


def get_protocol(name: str, tau: float = 0.0) -> ReleaseProtocol:
    """Protocol by name: ``exponential``, ``linear``, ``cosine`` (time scale ``tau``) or
    ``step`` (SI eq:relaxation)."""
    makers = {"exponential": exponential, "linear": linear, "cosine": cosine}
    if name == "step":
        return step()
    if name not in makers:
        raise ValueError(
            f"protocol must be one of {', '.join(PROTOCOL_NAMES)}, got {name!r}"
        )
    return makers[name](tau)
