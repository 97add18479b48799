"""Valid ranges of the dimensionless groups and tolerances, checked at the core's public edge.

Beyond the paper.  Each range says where the model and its numerics are meaningful;
the reason for each bound is written next to it and collected in docs/limits.md.
Outside a range the core raises ``ValueError`` naming the parameter and the range
(:func:`check_range`); the CLI imports the same constants to refuse bad input at
parse time.  Inside every range the computations finish in bounded time (iteration
and refinement caps report an honest status rather than loop).

Pure Python (no numpy), so the CLI can import it before the heavy layers.
"""

from __future__ import annotations

import math
from numbers import Real

__all__ = [
    "BETA_MIN", "BETA_MAX", "TAU_MIN", "TAU_MAX", "H_MAX", "H_ZERO",
    "RTOL_MIN", "RTOL_MAX", "T_RTOL_MIN", "T_RTOL_MAX", "TAU_RTOL_MIN", "TAU_RTOL_MAX",
    "BOUNDARY_TOL_MIN", "BOUNDARY_TOL_MAX",
    "ELASTICA_K_MIN", "ELASTICA_K_MAX", "ELASTICA_BETA_MIN", "ROD_TAU_MIN", "ROD_TAU_MAX", "ROD_FLIGHT_STEPS_MAX", "check_rod_groups", "MS_BETA_MIN", "MS_BETA_MAX", "MS_GAMMA_MAX", "MS_MU_MAX", "MS_TAU_MAX", "MS_TAU_MIN",
    "SERIES_MODES_MAX", "ParameterTypeError",
    "check_real_scalar", "check_range", "check_shell_groups",
]

# ------------------------------------------------------------------- linear shell groups
#: below: the latched shell's gravity sag ~1/(24 beta) is > 1e4 arch heights (far outside the
#: linear theory) and F0 ~ 5/(8 beta) makes R = 1/(2 beta) - F0 S lose all relative precision
BETA_MIN = 1e-6
#: above: gravity is negligible, R_inf = 1/(2 beta) < 5e-7 lies below the default tolerance on
#: R (1e-6 R0, R0 ~ 3): the answer is the weightless limit (beta -> inf) to that tolerance
BETA_MAX = 1e6
#: smallest tau > 0: the certified series needs ~ (F0/(2 pi^3 tau rtol R0))^(1/2) modes (6e4 at
#: 1e-5, ~40 s a solve); a shorter release is the instantaneous one, tau = 0 (allowed)
TAU_MIN = 1e-5
#: above: the release is quasi-static (the oscillation it excites is ~ |F0|/(pi^2 tau) < 1e-5
#: |F0|) and lasts > 1e4 fundamental periods; the asymptotic boundary 24 beta/pi^3 covers it
TAU_MAX = 1e4
#: above: every mode n <= 22 is over-damped and the shell creeps back over T ~ H/pi^4 > 100
#: periods; H^2/4 stays far from overflow and the over-damped modes in the series stay few
H_MAX = 1e4
#: below (and above 0), the shell's damping is H = 0 to double precision over every horizon
#: of the solvers (T <= 1e7): H T / 2 <= 5e-17 < 2^-54, so every factor exp(-H T/2) rounds to
#: 1, and H tau, H^2/4 vanish against 1 and lambda_1; check_shell_groups returns 0 for it, so
#: the undamped certificates apply (H = 1.787e-205 took the damped paths: fuzz finding)
H_ZERO = 1e-23

#: most modes of one modal series (n = 1..N): 2e5 odd modes, ~3 MB a row of samples; the
#: 'converged' policy never asks for more (its tail bound then states what was reached)
SERIES_MODES_MAX = 400_001

# -------------------------------------------------------------------------- tolerances
#: relative tolerance on R ('converged' modes): below 1e-10 the rigorous tail bound would sit
#: under the round-off of the modal sum (~ N 1e-16 relative) and ask for > 4e5 modes
RTOL_MIN = 1e-10
#: above 0.1 the truncation band would be a tenth of R itself: no answer is certified
RTOL_MAX = 0.1
#: relative width of the certified T_jump bracket (column solver): round-off of T ~ 1e-15
T_RTOL_MIN = 1e-12
T_RTOL_MAX = 0.1
#: relative width to which efficiency discontinuities / pessimal minima are located in tau:
#: below 1e-10 the bisection resolves tau finer than T_jump's own certified error
TAU_RTOL_MIN = 1e-10
#: 1 switches the bracketing off (every relative width (b - a)/b of a tau interval is < 1)
TAU_RTOL_MAX = 1.0
#: relative width of the bisected phase boundary in tau (boundary): same reason as TAU_RTOL
BOUNDARY_TOL_MIN = 1e-10
BOUNDARY_TOL_MAX = 0.5

# ---------------------------------------------------------------- non-linear elastica
#: K = l |kappa0|: below, the shell is flat to 1e-8 and the linear theory is exact to K^2 < 1e-16
#: (double precision); the elliptic-integral parameters of the weightless solution underflow
ELASTICA_K_MIN = 1e-8
#: above, the natural shape would wrap > 150 turns: far past the last admissible latched state
ELASTICA_K_MAX = 1e3
#: finite beta of the non-linear statics: below, the heavy shell has no latched state and the
#: continuation from the linear limit no longer closes (at 1e-6 it ran for minutes)
ELASTICA_BETA_MIN = 1e-4

# ------------------------------------------------------------ non-linear rod (dynamics)
#: release time of the rod, the one range for the library and the CLI (tau = 0, the step,
#: besides): the time step is capped at tau/40 and the contact phase runs to 5 + 20 tau, so
#: the cost grows as 1/tau at small tau and as tau at large tau; inside the range the CLI
#: bounds it by the cost model (lamsa.core.rod_cost, `--max-cost`).  Below 1e-5 the release
#: is the step (the shell's TAU_MIN); above 100 a run is > 4e7 steps at N = 64
ROD_TAU_MIN = TAU_MIN
ROD_TAU_MAX = 100.0
#: most time steps of the rod's free flight to the apex: the flight lasts ~ beta V/K (gravity
#: K/beta in rod units), so a light shell (large beta) flies for ever: beta = 6e4, K = 3 asked
#: for 2.8e9 steps (20.6 GiB, hours; fuzz finding).  1e6 steps are ~49 time units at
#: N = 64 (~15 s; the apex of beta = 10, K = 3 takes ~5e4); a longer flight stops there and
#: says that the apex was not reached
ROD_FLIGHT_STEPS_MAX = 1_000_000

# ------------------------------------------------------------------------- mass-spring
#: mass-spring beta = k l0/(m1 g): same reasons as the shell's beta (gravity dominant/negligible)
MS_BETA_MIN = 1e-6
MS_BETA_MAX = 1e6
#: mass-spring damping Gamma: above, the mass creeps over times > 1e6 natural periods
MS_GAMMA_MAX = 1e6
#: mass ratio m2/m1: above, the foot outweighs the body a million times (no meaningful jump)
MS_MU_MAX = 1e6
#: mass-spring release time, smallest non-zero (tau = 0 is the step): below, the linear
#: release's closed form loses digits like eps/tau (T_jump off by 1e-8 at tau = 1e-8, by 0.12 at
#: 1e-15) and a subnormal tau overflowed 1/tau into a hang (fuzz finding, tau = 2.2e-313); the
#: release is then a step to within tau (T_jump moves by ~ tau/2): give tau = 0.  Same as the
#: shell's TAU_MIN
MS_TAU_MIN = 1e-5
#: mass-spring release time: above, the release is quasi-static over > 150 natural periods (the
#: certified scan costs ~ tau: 15 s at 1e3)
MS_TAU_MAX = 1e3


class ParameterTypeError(TypeError, ValueError):
    """A parameter of the wrong type (a string, bool, array...).

    A ``TypeError``, and also a ``ValueError`` so that callers that turn every
    ``ValueError`` into a one-line user error (the CLI) report it the same way.
    """


def check_real_scalar(name: str, value) -> float:
    """``value`` as a float if it is a real scalar (Python or numpy), else ``TypeError``.

    Refuses strings, bools and arrays (a 0-d numpy array is accepted as a scalar),
    naming the parameter; NaN is refused with ``ValueError``.
    """
    if type(value) is float and value == value:  # the common case, without the ABC checks
        return value
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        raise ParameterTypeError(f"{name} must be a real number, got the bool {value!r}")
    if isinstance(value, (str, bytes)):
        raise ParameterTypeError(f"{name} must be a real number, got the string {value!r}")
    if not isinstance(value, Real):
        shape = getattr(value, "shape", None)
        if shape == ():  # a 0-d numpy array
            return check_real_scalar(name, value.item())
        if shape is not None or isinstance(value, (list, tuple)):
            raise ParameterTypeError(f"{name} must be a real scalar, got an array or sequence "
                            f"{'of shape ' + str(shape) if shape is not None else ''}".rstrip())
        if isinstance(value, complex) or type(value).__name__.startswith("complex"):
            raise ParameterTypeError(f"{name} must be a real number, got the complex {value!r}")
        raise ParameterTypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    out = float(value)
    if math.isnan(out):
        raise ValueError(f"{name} must be a finite real number, got nan")
    return out


def _fmt(x: float) -> str:
    return "inf" if x == math.inf else ("-inf" if x == -math.inf else f"{x:g}")


def check_range(name: str, value, lo: float, hi: float, *, lo_open: bool = False,
                hi_open: bool = False, allow_zero: bool = False, reason: str = "") -> float:
    """Return ``value`` as a float if lo <= value <= hi (open ends as asked), else raise.

    ``allow_zero`` also admits exactly 0 below ``lo`` (tau = 0, H = 0).  The
    ``ValueError`` names the parameter and the allowed range (and ``reason`` if given);
    non-real input raises ``TypeError`` (:func:`check_real_scalar`).
    """
    v = check_real_scalar(name, value)
    ok_lo = v > lo if lo_open else v >= lo
    ok_hi = v < hi if hi_open else v <= hi
    if (ok_lo and ok_hi) or (allow_zero and v == 0.0):
        return v
    rng = f"{'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"
    if allow_zero:
        rng = "0 or " + rng
    msg = f"{name} = {value!r} is outside the allowed range {rng}"
    if reason:
        msg += f" ({reason})"
    raise ValueError(msg)


def _sign_first(name: str, value, lo: float, hi: float, positive: bool) -> float:
    """The core's long-standing messages first (not finite; must be > 0 / >= 0), then the range."""
    v = check_real_scalar(name, value)
    if math.isinf(v):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    if (v > 0) if positive else (v >= 0):
        return v
    rng = f"[{_fmt(lo)}, {_fmt(hi)}]"  # formatted only for the message
    if not positive and lo > 0:
        rng = "0 or " + rng
    if positive:
        raise ValueError(f"{name} must be > 0 (allowed range: {rng}), got {value!r}")
    raise ValueError(f"{name} must be >= 0 (allowed range: {rng}), got {value!r}")


def check_shell_groups(beta, tau, H) -> tuple[float, float, float]:
    """(beta, tau, H) of the linear shell as floats, each checked against its range above;
    0 < H < ``H_ZERO`` is returned as 0 (the same shell to double precision)."""
    _sign_first("beta", beta, BETA_MIN, BETA_MAX, True)
    _sign_first("tau", tau, TAU_MIN, TAU_MAX, False)
    _sign_first("damping H", H, 0.0, H_MAX, False)
    beta = check_range("beta", beta, BETA_MIN, BETA_MAX)
    tau = check_range("tau", tau, TAU_MIN, TAU_MAX, allow_zero=True,
                      reason="tau = 0 is the instantaneous release")
    H = check_range("damping H", H, 0.0, H_MAX)
    return beta, tau, (0.0 if H < H_ZERO else H)


def check_rod_groups(K, beta, tau, H) -> tuple[float, float, float, float]:
    """(K, beta, tau, H) of the non-linear rod, each within its range (the elastica's K, the
    shell's beta (the rod's Newton reports a missing latched state itself); tau = 0 or
    [ROD_TAU_MIN, ROD_TAU_MAX] since the step is capped at tau/40; H <= H_MAX)."""
    return (
        check_range("curvature_length", K, ELASTICA_K_MIN, ELASTICA_K_MAX),
        check_range("beta", beta, BETA_MIN, BETA_MAX),
        check_range("tau", tau, ROD_TAU_MIN, ROD_TAU_MAX, allow_zero=True,
                    reason="tau = 0 is the instantaneous release"),
        check_range("damping H", H, 0.0, H_MAX),
    )
