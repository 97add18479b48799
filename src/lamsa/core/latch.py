"""The latch as a mechanism: contact geometry, friction, unlatching motor (beyond the paper).

The paper prescribes the latch force F(T) = F0 f(T) (SI eq:latch, eq:relaxation).  Here
the force *emerges* from a latch in the sense of the LaMSA template model (Ilton et al.
2018, Divi et al. 2020, Cook et al. 2022): a latch of mass M slides horizontally (X), its
surface y_L(X) (parabolic or circular, with an optional flat runway) presses on the
body, which can rise only as fast as the surface lets it, u = y_L(X) - y_L(X_0); a motor
with a force-velocity law pulls the latch out, Coulomb friction mu acts at the contact.
Derivation (normal force and friction from the slope p = y_L'(X), the latch's equation of
motion, the stuck condition, the end of unlatching, the energy ledger) and the
dimensionless groups: docs/latch.md.

Every body lamsa can couple linearly is a set of normalised oscillators

    g_n'' + c g_n' + k_n g_n = k_n f(T),   g_n(0) = 1, g_n'(0) = 0,

with the rise of the contact point u = F_h sum_n w_n (1 - g_n) (F_h the holding force,
sum w_n the compliance): the 1D mass-spring (SI eq:massspring_Z1: one mode, k = 1,
c = Gamma, w = 1, F_h = 1 - 1/beta) and the linear shell (SI eq:linearized_beam_damped
projected on sin(n pi X): k_n = (n pi)^4, c = H, w_n = 2/(n pi)^4, F_h = |F0|).

Contact phase (ODE, ``scipy.integrate.solve_ivp`` DOP853 with terminal events):

* mass-spring: the contact u = y_L(X) - y_L(X_0) makes (X, V) the only coordinates;
  the body's and the latch's equations then give f explicitly (index reduction);
* shell: modes 1..N are dynamic, the modes above N follow f quasi-statically (g_n = f;
  their summed compliance C_N = 1/48 - sum_{n <= N} w_n is exact), so the contact
  condition gives f = 1 - (y_L(X) - y_L(X_0) - u_N)/(F_h C_N) explicitly: the point of a
  beam has no mass, and the tail of modes is the contact's compliance.

Events: the latch stops (static friction decides whether it is stuck), the contact passes
the surface's edge (the force drops to 0), the surface outruns the body (f = 0:
separation), lift-off.  After unlatching f = 0 and the modes are propagated exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from . import latch_limits as _lim
from ._validate import check_int, check_nonnegative, check_real
from .oscillator import free_response

__all__ = [
    "GEOMETRIES",
    "MOTOR_KINDS",
    "LatchGeometry",
    "Motor",
    "Latch",
    "ModalBody",
    "massspring_body",
    "shell_body",
    "LatchRun",
    "simulate",
    "push_factor",
    "normal_force",
    "friction_power",
    "stuck_threshold",
    "stuck_at_start",
    "MAX_STEPS",
    "MAX_MODES",
    "DEFAULT_DT",
    "DEFAULT_SHELL_MODES",
]

GEOMETRIES = ("parabolic", "circular")
MOTOR_KINDS = ("linear", "constant", "speed")

# Documented size limits (docs/limits.md), checked before any allocation.
MAX_STEPS = _lim.MAX_SAMPLES
MAX_MODES = int(_lim.RANGES["free modes"][1])
DEFAULT_DT = 1e-3
DEFAULT_SHELL_MODES = 7
# Slopes beyond this are treated as vertical (the circular latch's edge, p -> inf): the
# angle differs from 90 degrees by 1e-6 rad.  A body still in contact there would need a
# rise speed p V of 1e6 V: separation always comes first (docs/latch.md).
_P_CAP = 1e6
# On the circle xi is clipped to R/sqrt(1 + 1/_P_CAP^2), where the slope reaches _P_CAP.
_XI_MAX = 1.0 / math.sqrt(1.0 + 1.0 / _P_CAP**2)
# Relative accuracy of the event times and the contact force solve (brentq xtol is set
# relative to dt and to the velocity scale): the scheme's own error is O(dt^2) >> this.
_EVENT_XTOL = 1e-13
# Largest sampling step of the free phase (shell: a tenth of the period of mode 11, whose
# 1/n weight in R still matters; mass-spring: a hundredth of its period 2 pi).
_FREE_STEP_SHELL = 5e-4
_FREE_STEP_MS = 0.05
# Steps between two evaluations of the "never lifts off" energy bound in the free phase.
_BOUND_EVERY = 50


# --------------------------------------------------------------------------- geometry
@dataclass(frozen=True)
class LatchGeometry:
    """Shape y_L(X) of the latch surface that the body presses on (beyond the paper).

    Lengths are in the body's height unit (l0 for the mass-spring, l^2 |kappa0| for the
    shell), for X and y alike, so slopes are true slopes.  y_L = 0 on the runway
    0 <= X <= D, then with xi = X - D

    * ``parabolic``: y_L = xi^2/(2 R) for 0 <= xi <= W (default W = R, end slope 1);
    * ``circular``:  y_L = R - sqrt(R^2 - xi^2) for 0 <= xi <= R (vertical at the edge).

    Attributes
    ----------
    kind : {"parabolic", "circular"}
    radius : float
        R > 0: radius of curvature at the apex [-].
    runway : float
        D >= 0: flat length before the curved part [-].
    width : float or None
        W > 0: extent of the parabola past the runway (default R); ignored (= R) for the
        circle.
    start : float
        X_0 in [0, D + W): where the contact sits when latched [-] (0: the runway's start;
        X_0 > D starts on the curve with slope p0 = y_L'(X_0) > 0).
    """

    kind: str = "parabolic"
    radius: float = 1.0
    runway: float = 0.0
    width: float | None = None
    start: float = 0.0

    def __post_init__(self):
        if self.kind not in GEOMETRIES:
            raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES)}, got {self.kind!r}")
        object.__setattr__(self, "radius", _lim.check("latch radius", self.radius))
        object.__setattr__(self, "runway", _lim.check("runway", self.runway))
        w = self.radius if (self.width is None or self.kind == "circular") else \
            _lim.check("latch width", self.width)
        object.__setattr__(self, "width", float(w))
        s = check_nonnegative("contact start", self.start)
        if not s < self.x_end:
            raise ValueError(f"contact start must be in [0, {self.x_end:g}) (runway + width), "
                             f"got {s!r}")
        object.__setattr__(self, "start", s)

    @property
    def x_end(self) -> float:
        """The surface's edge D + W [-]: the contact leaves the latch there."""
        return self.runway + self.width

    def height(self, X) -> np.ndarray:
        """y_L(X) [-] (X clipped to [0, x_end])."""
        xi = np.clip(np.asarray(X, dtype=float), 0.0, self.x_end) - self.runway
        xi = np.maximum(xi, 0.0)
        R = self.radius
        if self.kind == "parabolic":
            return 0.5 * xi * xi / R
        # R - sqrt(R^2 - xi^2) = xi^2/(R + sqrt(R^2 - xi^2)): no cancellation at small xi
        return xi * xi / (R + np.sqrt(np.maximum(R * R - xi * xi, 0.0)))

    def slope(self, X) -> np.ndarray:
        """p = y_L'(X) = tan(theta) [-], capped at 1e12 at the circle's edge."""
        xi = np.maximum(np.clip(np.asarray(X, dtype=float), 0.0, self.x_end) - self.runway, 0.0)
        R = self.radius
        if self.kind == "parabolic":
            return xi / R
        xi = np.minimum(xi, _XI_MAX * R)
        return xi / np.sqrt(R * R - xi * xi)

    def curvature(self, X) -> np.ndarray:
        """y_L''(X) [-] (0 on the runway)."""
        xr = np.clip(np.asarray(X, dtype=float), 0.0, self.x_end) - self.runway
        on = xr >= 0
        xi = np.maximum(xr, 0.0)
        R = self.radius
        if self.kind == "parabolic":
            return np.where(on, 1.0 / R, 0.0)
        xi = np.minimum(xi, _XI_MAX * R)
        return np.where(on, R * R / (R * R - xi * xi) ** 1.5, 0.0)

    def scalar(self):
        """(height, slope, curvature) as fast scalar functions of X (the ODE right-hand
        sides call them ~1e5 times; same formulas as the array methods)."""
        D, R, xe, kind = self.runway, self.radius, self.x_end, self.kind
        xcap = _XI_MAX * R

        def xi_of(X):
            return max(min(X, xe) - D, 0.0)

        if kind == "parabolic":
            def height(X):
                xi = xi_of(X)
                return 0.5 * xi * xi / R

            def slope(X):
                return xi_of(X) / R

            def curv(X):
                return 1.0 / R if X >= D else 0.0
        else:
            def height(X):
                xi = xi_of(X)
                return xi * xi / (R + math.sqrt(max(R * R - xi * xi, 0.0)))

            def slope(X):
                xi = min(xi_of(X), xcap)
                return xi / math.sqrt(R * R - xi * xi)

            def curv(X):
                if X < D:
                    return 0.0
                xi = min(xi_of(X), xcap)
                return R * R / (R * R - xi * xi) ** 1.5
        return height, slope, curv

    @property
    def initial_slope(self) -> float:
        """p0 = y_L'(X_0) [-]."""
        return float(self.slope(self.start))


# --------------------------------------------------------------------------- motor
@dataclass(frozen=True)
class Motor:
    """The unlatching motor (beyond the paper; the template model's unlatching motor).

    Forces are in units of the latch's holding force F_h (the latched F0), speeds in the
    body's length/time units.

    * ``linear``: force-velocity law F_m(V) = F (1 - V/V_max) for 0 <= V <= V_max, 0 above
      (``speed`` = V_max, inf: a constant force);
    * ``constant``: F_m = F;
    * ``speed``: no motor force; the latch starts with speed V_0 (``speed``) and coasts.
    """

    kind: str = "linear"
    force: float = 1.0
    speed: float = math.inf

    def __post_init__(self):
        if self.kind not in MOTOR_KINDS:
            raise ValueError(f"motor must be one of {', '.join(MOTOR_KINDS)}, got {self.kind!r}")
        object.__setattr__(self, "force", _lim.check("motor force", self.force))
        sp = check_real("motor speed", self.speed, allow_inf=True)
        if self.kind == "speed":
            sp = _lim.check("latch speed", sp)
            object.__setattr__(self, "force", 0.0)
        elif self.kind == "linear":
            sp = _lim.check("motor speed", sp)
        object.__setattr__(self, "speed", sp)

    def force_at(self, V: float) -> float:
        """F_m(V) / F_h [-]."""
        if self.kind == "speed":
            return 0.0
        if self.kind == "constant" or math.isinf(self.speed):
            return self.force
        return self.force * max(0.0, 1.0 - V / self.speed)

    @property
    def stall_force(self) -> float:
        """F_m(0)/F_h: what the motor can push with at rest [-]."""
        return self.force_at(0.0)

    @property
    def initial_speed(self) -> float:
        """V(0) [-]: V_0 for ``speed``, 0 otherwise."""
        return self.speed if self.kind == "speed" else 0.0


@dataclass(frozen=True)
class Latch:
    """A latch: geometry, motor, mass ratio and friction coefficient (beyond the paper).

    Attributes
    ----------
    geometry : LatchGeometry
    motor : Motor
    mass : float
        M = m_L / m_body > 0 [-] (m_body = m1 for the mass-spring, rho h l per width for
        the shell); ``inf``: a latch whose path X = X_0 + V_0 T is prescribed.
    friction : float
        Coulomb coefficient mu >= 0 at the contact [-].
    """

    geometry: LatchGeometry = field(default_factory=LatchGeometry)
    motor: Motor = field(default_factory=Motor)
    mass: float = 1.0
    friction: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass", _lim.check("latch mass", self.mass))
        object.__setattr__(self, "friction", _lim.check("friction", self.friction))
        if math.isinf(self.mass) and self.motor.kind != "speed":
            raise ValueError("an infinitely heavy latch (prescribed path) needs the 'speed' "
                             "motor (a given latch speed)")


# --------------------------------------------------------------------------- contact
def push_factor(p, mu: float):
    """q = (p - mu)/(1 + mu p): horizontal push on the latch per unit latch force [-].

    The contact with slope p = tan(theta), friction angle phi = atan(mu), latch sliding
    out: the body pushes the latch out with F q = F tan(theta - phi) (docs/latch.md).
    """
    p = np.minimum(np.asarray(p, dtype=float), _P_CAP)
    return (p - mu) / (1.0 + mu * p)


def normal_force(f, p, mu: float):
    """N = f sqrt(1 + p^2)/(1 + mu p): normal contact force for a vertical latch force f [-]."""
    p = np.minimum(np.asarray(p, dtype=float), _P_CAP)
    return np.asarray(f, dtype=float) * np.sqrt(1.0 + p * p) / (1.0 + mu * p)


def friction_power(f, p, mu: float, V):
    """Power lost to friction, mu N |v_slide| = mu f V (1 + p^2)/(1 + mu p) [-] (f in F_h)."""
    p = np.minimum(np.asarray(p, dtype=float), _P_CAP)
    return mu * np.asarray(f) * np.asarray(V) * (1.0 + p * p) / (1.0 + mu * p)


def stuck_threshold(p0: float, mu: float) -> float:
    """(mu - p0)/(1 + mu p0) = tan(phi - theta0): the stall force (in units of the holding
    force) at or below which a latch at rest cannot start (docs/latch.md, closed form)."""
    return float((mu - p0) / (1.0 + mu * p0))


def stuck_at_start(latch: Latch) -> tuple[bool, str]:
    """Whether the latch cannot leave its rest position at T = 0, and why."""
    if latch.motor.initial_speed > 0:
        return False, ""
    p0 = latch.geometry.initial_slope
    thr = stuck_threshold(p0, latch.friction)
    if latch.motor.stall_force <= thr:
        return True, (f"stuck at T = 0: the motor's stall force {latch.motor.stall_force:.6g} "
                      f"F0 does not exceed the friction-slope threshold (mu - p0)/(1 + mu p0) = "
                      f"tan(phi - theta0) = {thr:.6g} F0 (mu = {latch.friction:g}, slope "
                      f"p0 = {p0:.6g})")
    return False, ""


# --------------------------------------------------------------------------- bodies
@dataclass(frozen=True, eq=False)
class ModalBody:
    """A linear body as normalised oscillators (see the module docstring).

    Attributes
    ----------
    name : str
        ``"massspring"`` or ``"shell"``.
    k, w : ndarray
        Mode stiffnesses and compliance weights [-].
    c : float
        Damping (Gamma or H) [-].
    hold : float
        F_h > 0: the latched (holding) force in body force units [-].
    stored_energy : float
        E0, the energy the efficiency is measured against [-].
    params : dict
        The body's groups (beta, damping, ...).
    """

    name: str
    k: np.ndarray
    w: np.ndarray
    c: float
    hold: float
    stored_energy: float
    params: dict
    # lift-off: mass-spring target height; shell weights c_n and com-velocity weights
    target: float = math.nan
    cn: np.ndarray | None = None
    vw: np.ndarray | None = None
    F0: float = math.nan
    beta: float = math.nan
    # shell: compliance and com-velocity weight of the quasi-static modes above n_max
    tail_compliance: float = 0.0
    tail_vw: float = 0.0

    @property
    def n_modes(self) -> int:
        return int(self.k.size)

    def rise(self, g) -> float:
        """u = F_h sum w (1 - g): rise of the contact point [-]."""
        return float(self.hold * np.dot(self.w, 1.0 - g))

    def rise_rate(self, v) -> float:
        return float(-self.hold * np.dot(self.w, v))

    def liftoff_function(self, g, v, f) -> float:
        """> 0 while the body is on the ground, 0 at lift-off: target - u (mass-spring,
        SI eq:masspring_cond) or the end reaction R (shell, SI eq:R)."""
        if self.name == "massspring":
            return self.target - self.rise(g)
        # R = 1/(2 beta) - F0 [f/2 + sum c_n (g_n - f)]  (sum c_n = 1/2 exactly)
        return 0.5 / self.beta - self.F0 * (0.5 * f + float(np.dot(self.cn, g - f)))

    def velocity(self, g, v) -> float:
        """Body velocity: Z1' (mass-spring) or the centre-of-mass velocity V (shell)."""
        if self.name == "massspring":
            return self.rise_rate(v)
        return float(self.F0 * np.dot(self.vw, v))

    def acceleration(self, g, v, f) -> float:
        acc = self.k * (f - g) - self.c * v
        if self.name == "massspring":
            return float(-self.hold * np.dot(self.w, acc))
        return float(self.F0 * np.dot(self.vw, acc))

    def energy(self, g, v) -> float:
        """Mechanical energy of the body up to a constant: (F_h^2/2) sum w (v^2/k + g^2)."""
        return float(0.5 * self.hold**2 * np.dot(self.w, v * v / self.k + g * g))

    def damping_power(self, v) -> float:
        return float(self.hold**2 * self.c * np.dot(self.w, v * v / self.k))

    def never_lifts_off(self, g, v) -> bool:
        """With f = 0 from now on, an energy bound proves the body never lifts off.

        Each mode's energy (k g^2 + g'^2)/2 is non-increasing (c >= 0), so |g_n| <= E_n =
        sqrt(g_n^2 + g_n'^2/k_n) for all later times (docs/latch.md).
        """
        E = np.sqrt(g * g + v * v / self.k)
        if self.name == "massspring":
            return self.hold * (1.0 + float(E[0])) < self.target
        return 0.5 / self.beta - abs(self.F0) * float(np.dot(np.abs(self.cn), E)) > 0


def massspring_body(beta: float, gamma: float = 0.1, mu: float = 0.1) -> ModalBody:
    """The 1D mass-spring of SI eq:massspring_Z1 as one mode (k = 1, c = Gamma, F_h = 1 - 1/beta).

    ``mu`` is the paper's mass ratio m2/m1 (lift-off at Z1 = 1 + mu/beta, SI
    eq:masspring_cond), not the friction coefficient.  E0 = 1/2 (the spring's energy
    k l0^2/2 when fully compressed, units k l0^2).
    """
    beta = _lim.check("massspring beta", beta)  # > 1: the holding force 1 - 1/beta > 0
    gamma = _lim.check("damping", gamma)
    mu = _lim.check("mass ratio", mu)
    return ModalBody("massspring", np.array([1.0]), np.array([1.0]), gamma, 1.0 - 1.0 / beta,
                     0.5, {"beta": beta, "damping": gamma, "mass_ratio": mu},
                     target=1.0 + mu / beta, beta=beta)


def shell_body(beta: float, H: float = 0.1, n_max: int = DEFAULT_SHELL_MODES) -> ModalBody:
    """The linear arch (SI eq:linearized_beam_damped, curvature sign -1) as its odd modes 1..n_max.

    k_n = (n pi)^4, c = H, w_n = 2/k_n (centre compliance, sum = 1/48), F_h = |F0| with
    F0 = 6 s + 5/(8 beta) (SI eq:discont_3rd_deriv); lift-off at R = 0 (SI eq:R), E0 of
    SI eq:stored_energy.  Needs beta > 5/48 (the latch pushes the centre down).
    """
    from .shell import statics

    beta = _lim.check("shell beta", beta)  # > 5/48: the latch presses the arch down
    H = _lim.check("damping", H)
    n_max = check_int("modes", n_max, minimum=1)
    if n_max > MAX_MODES:
        raise ValueError(f"modes must be <= {MAX_MODES}, got {n_max}")
    F0 = statics.latch_force(beta, -1)
    n = np.arange(1, n_max + 1, 2, dtype=float)
    sgn = np.where((n.astype(np.int64) // 2) % 2 == 0, 1.0, -1.0)
    lam = (n * math.pi) ** 4
    w = 2.0 / lam
    vw = 4.0 * sgn / (n * math.pi * lam)
    # sum over all odd n of 2/(n pi)^4 = 1/48 (the centre compliance, SI eq:Z0: Z0(1/2)
    # = 0 with U(1/2) = -F0/48) and of 4 sin(n pi/2)/(n pi)^5 = 5/384 (Dirichlet beta(5)
    # = 5 pi^5/1536); the differences are the quasi-static tail (summed high to low)
    return ModalBody("shell", lam, w, H, abs(F0), statics.stored_energy(beta, -1),
                     {"beta": beta, "damping": H, "modes": n_max},
                     cn=2.0 * sgn / (n * math.pi), vw=vw, F0=F0, beta=beta,
                     tail_compliance=_odd_tail_compliance(n_max),
                     tail_vw=_tail_sum(5.0 / 384.0, vw))


def _odd_tail_compliance(n_max: int) -> float:
    """sum_{odd n > n_max} 2/(n pi)^4 = (2/pi^4)(1/16) zeta(4, (N + 2)/2), N the largest odd
    mode <= n_max (Hurwitz zeta: no cancellation against 1/48)."""
    from scipy.special import zeta

    N = n_max if n_max % 2 else n_max - 1
    return float(2.0 / math.pi**4 / 16.0 * zeta(4.0, 0.5 * (N + 2)))


def _tail_sum(total: float, terms: np.ndarray) -> float:
    """total - sum(terms), with the terms summed smallest first (the tail is tiny)."""
    return float(total - math.fsum(terms[::-1]))


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class LatchRun:
    """One coupled latch + body run (beyond the paper; docs/latch.md).

    Arrays are sampled every ``dt`` and at every event (a force drop at the surface's
    edge appears as two samples at the same time).

    Attributes
    ----------
    status : str
        ``jumped``; ``never`` (an energy bound proves no lift-off after unlatching);
        ``stuck`` (static friction holds the latch, or the latch jams); ``recontact``
        (the body caught up with the latch after separating: impacts are not modelled);
        ``undecided`` (t_max reached).
    stuck : bool
    reason : str
        Why the latch is stuck ("" otherwise).
    unlatch_time : float
        First time the latch force is 0 (the contact left the surface) [-]; nan if the
        body lifts off (or the latch sticks) before.
    unlatch_reason : str
        ``separation`` (the surface outran the body), ``edge`` (the contact passed the
        surface's end) or "".
    T_jump, takeoff_velocity, efficiency : float
        Lift-off time, body velocity then (Z1' or the shell's centre-of-mass V),
        100 (V^2/2)/E0 [%] (nan, nan, 0 without a jump).
    metrics : dict
        The template model's metrics up to take-off: ``takeoff_time``,
        ``takeoff_velocity``, ``peak_power`` (max of V V'), ``peak_kinetic_energy`` (max of
        V^2/2), ``peak_acceleration`` (max of V'), ``unlatch_time``; the peaks on samples
        independent of ``dt`` (contact: every 1e-4 from the dense output; free phase: a
        1e-4 grid propagated exactly; docs/latch.md section 5).
    ledger : dict of ndarray
        Cumulative ``motor_work``, ``friction_loss``, ``damping_loss`` and the
        ``latch_kinetic_energy``, ``body_energy`` (mechanical, up to a constant) at the
        samples, in the body's energy unit.
    """

    status: str
    message: str
    stuck: bool
    reason: str
    jumped: bool
    T_jump: float
    takeoff_velocity: float
    efficiency: float
    unlatch_time: float
    unlatch_reason: str
    metrics: dict
    T: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    X: np.ndarray = field(repr=False)
    V_latch: np.ndarray = field(repr=False)
    rise: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    acceleration: np.ndarray = field(repr=False)
    liftoff_function: np.ndarray = field(repr=False)
    ledger: dict = field(repr=False)
    dt: float = DEFAULT_DT
    n_modes: int = 1
    #: (T, f, step) of the produced force in the contact phase, independent of ``dt``:
    #: the rod's force at every rod step; the modal bodies' at a spacing ``step`` (1e-4)
    #: from the contact ODE's dense output, and at the contact's end (the effective-release
    #: fit and the replay of the force as a prescribed protocol use these; docs/latch.md)
    fine_force: tuple | None = field(default=None, repr=False)

    def force_protocol_samples(self):
        """(T, f) of the produced latch force up to its end (unlatching or lift-off), with
        the drop at the edge moved 1e-12 later so that T increases strictly."""
        T, f = self.T.copy(), self.f.copy()
        keep = np.ones(T.size, bool)
        for i in range(1, T.size):
            if T[i] <= T[i - 1]:
                T[i] = T[i - 1] + 1e-12
        end = np.flatnonzero(f == 0.0)
        if end.size:
            keep[end[0] + 1:] = False
        return T[keep], f[keep]


_SOLVER = "DOP853"
# Spacing of the f samples handed to the quasi-static modes at unlatching (piecewise
# linear: their state is then accurate to ~(step)^2 |f''|).
_REPLAY_STEP = 1e-4
# The shell's contact is stiff (the quasi-static tail is a stiff spring of compliance
# C_N ~ N^-3 between the latch and the dynamic modes): an implicit solver.
_SHELL_SOLVER, _SHELL_RTOL = "DOP853", 1e-8
# rtol of the contact-phase ODE; atol relative to the scales (lengths and forces O(1)).
_RTOL, _ATOL = 1e-10, 1e-13
# Restarts after the latch stopped and started again (a chattering latch gives up there).
_MAX_RESTARTS = 1000
#: Right-hand-side evaluations allowed in the contact phase (docs/limits.md): ~40 us each,
#: so a run's contact phase stays within ~10 s on a quiet core; a stiffer or longer contact
#: (a light latch, many modes, a crawling latch) ends as ``undecided`` with that reason.
MAX_RHS_EVALUATIONS = 200_000


class _Budget(Exception):
    """The contact phase used up MAX_RHS_EVALUATIONS."""


class _Contact:
    """Right-hand side, latch force and events of the contact phase (docs/latch.md)."""

    def __init__(self, body: ModalBody, latch: Latch):
        self.b, self.l = body, latch
        self.geo, self.mot, self.mu = latch.geometry, latch.motor, latch.friction
        self.gain = 0.0 if math.isinf(latch.mass) else body.hold / latch.mass
        self.y0 = float(self.geo.height(self.geo.start))
        self.ms = body.name == "massspring"
        self.nd = body.n_modes
        self.h, self.sl, self.cv = self.geo.scalar()
        self.nfev = 0
        mu = self.mu
        self.q = lambda p: (p - mu) / (1.0 + mu * p)
        self.kw = body.k * body.w
        self.C = body.hold * body.tail_compliance
        self._wsum = body.w.sum()
        if not self.ms:
            # the compiled right-hand side (issue 20; the same formulas as _shell_rhs)
            from .latch_kernels import GEOMETRY_CODES, shell_rhs

            geo, mot = self.geo, self.mot
            mkind = (0 if mot.kind == "speed" else
                     1 if mot.kind == "constant" or math.isinf(mot.speed) else 2)
            self._kernel = shell_rhs
            self._kargs = (
                int(self.nd), np.ascontiguousarray(body.w, dtype=float),
                np.ascontiguousarray(body.k, dtype=float), float(body.c), float(body.hold),
                float(self._wsum), self.y0, float(self.C), float(self.gain), float(self.mu),
                GEOMETRY_CODES[geo.kind], float(geo.runway), float(geo.radius),
                float(geo.x_end), float(_XI_MAX * geo.radius), mkind, float(mot.force),
                float(mot.speed))

    # state: mass-spring [X, V, Wm, Wf, D]; shell [g(nd), v(nd), X, V, Wm, Wf, D]
    def split(self, y):
        if self.ms:
            return None, None, y[0], y[1]
        nd = self.nd
        return y[:nd], y[nd:2 * nd], y[2 * nd], y[2 * nd + 1]

    def force(self, y) -> tuple[float, float]:
        """(f, denominator): the latch force and, for the mass-spring, the coefficient of f
        in the contact equation (<= 0: the latch jams)."""
        g, v, X, V = self.split(y)
        yrel = self.h(X) - self.y0
        if self.ms:
            Zi, G = self.b.hold, self.b.c
            p = self.sl(X)
            q = self.q(p)
            kap = self.cv(X)
            den = Zi + p * q * self.gain
            num = Zi - yrel - G * p * V - kap * V * V - p * self.gain * self.mot.force_at(V)
            return num / den, den
        u_low = self.b.hold * (self.b.w.sum() - self.b.w @ g)
        return 1.0 - (yrel - u_low) / self.C, 1.0

    def rhs(self, t, y):
        self.nfev += 1
        if self.nfev > MAX_RHS_EVALUATIONS:
            raise _Budget
        if not self.ms:
            return self._kernel(y, *self._kargs)
        f, _ = self.force(y)
        g, v, X, V = self.split(y)
        p = self.sl(X)
        m = self.mot.force_at(V)
        mu = self.mu
        dV = self.gain * (f * self.q(p) + m)
        hold = self.b.hold
        Pm = hold * m * V
        Pf = hold * mu * f * V * (1.0 + p * p) / (1.0 + mu * p)
        if self.ms:
            Pd = self.b.c * (p * V) ** 2
            return np.array([V, dV, Pm, Pf, Pd])
        k, c = self.b.k, self.b.c
        out = np.empty(y.size)
        nd = self.nd
        out[:nd] = v
        out[nd:2 * nd] = k * (f - g) - c * v
        out[2 * nd:] = (V, dV, Pm, Pf, hold * hold * c * float(self.b.w @ (v * v / k)))
        return out

    def shell_forces(self, Y) -> np.ndarray:
        """f of :meth:`force` (shell) at the states Y[:, j] (issue 20: the hand-over's fine
        samples in one call; the same formula, tests/test_reprospeed.py)."""
        nd, h = self.nd, self.h
        yrel = np.array([h(X) for X in Y[2 * nd].tolist()]) - self.y0
        u_low = self.b.hold * (self._wsum - self.b.w @ Y[:nd])
        return 1.0 - (yrel - u_low) / self.C

    def ms_forces(self, Y) -> np.ndarray:
        """f of :meth:`force` (mass-spring) at the states Y[:, j], vectorised (the dense
        samples of the fit; the same formula, tests/test_latch_fit.py)."""
        geo, mot = self.geo, self.mot
        X, V = np.asarray(Y[0], dtype=float), np.asarray(Y[1], dtype=float)
        Zi, G = self.b.hold, self.b.c
        p = geo.slope(X)
        q = (p - self.mu) / (1.0 + self.mu * p)
        if mot.kind == "speed":
            m = np.zeros_like(V)
        elif mot.kind == "constant" or math.isinf(mot.speed):
            m = np.full_like(V, mot.force)
        else:
            m = mot.force * np.maximum(0.0, 1.0 - V / mot.speed)
        num = Zi - (geo.height(X) - self.y0) - G * p * V - geo.curvature(X) * V * V \
            - p * self.gain * m
        return num / (Zi + p * q * self.gain)

    def dense_kinematics(self, Y, f) -> tuple[np.ndarray, np.ndarray]:
        """(velocity, acceleration) of :meth:`body_state` at the states Y[:, j] with their
        latch forces ``f``, vectorised (the dt-independent peaks; tests/test_latch_fit.py)."""
        b, geo = self.b, self.geo
        if self.ms:
            X, V = Y[0], Y[1]
            du = geo.slope(X) * V
            u = geo.height(X) - self.y0
            return du, b.hold * (1.0 - f) - b.c * du - u
        nd = self.nd
        g, v, X, V = Y[:nd], Y[nd:2 * nd], Y[2 * nd], Y[2 * nd + 1]
        p = geo.slope(X)
        fdot = -(p * V + b.hold * (b.w @ v)) / (b.hold * b.tail_compliance)
        vel = b.F0 * (b.vw @ v) + b.F0 * b.tail_vw * fdot
        R = 0.5 / b.beta - b.F0 * (0.5 * f + b.cn @ (g - f))
        return vel, 2.0 * R - 1.0 / b.beta + b.F0 * f - b.c * vel

    def _shell_rhs(self, y):
        """The shell's right-hand side, in Python: the same operations in the same order
        as the generic branch of :meth:`rhs` before issue 20 (the reference of the compiled
        :func:`lamsa.core.latch_kernels.shell_rhs` that :meth:`rhs` calls;
        tests/test_reprospeed.py)."""
        nd = self.nd
        g = y[:nd]
        v = y[nd:2 * nd]
        X = y[2 * nd]
        V = y[2 * nd + 1]
        b = self.b
        w, hold, k, c, mu = b.w, b.hold, b.k, b.c, self.mu
        u_low = hold * (self._wsum - w @ g)
        f = 1.0 - ((self.h(X) - self.y0) - u_low) / self.C
        p = self.sl(X)
        m = self.mot.force_at(V)
        dV = self.gain * (f * ((p - mu) / (1.0 + mu * p)) + m)
        return np.concatenate((v, k * (f - g) - c * v,
                               (V, dV, hold * m * V,
                                hold * mu * f * V * (1.0 + p * p) / (1.0 + mu * p),
                                hold * hold * c * float(w @ (v * v / k)))))

    def body_state(self, y):
        """(u, u', velocity, acceleration, lift-off function, body energy)."""
        f, _ = self.force(y)
        g, v, X, V = self.split(y)
        b = self.b
        p = float(self.geo.slope(X))
        if self.ms:
            u = float(self.geo.height(X)) - self.y0
            du = p * V
            acc = b.hold * (1.0 - f) - b.c * du - u
            E = 0.5 * du * du + 0.5 * (b.hold - u) ** 2
            return u, du, du, acc, b.target - u, E
        dy = self.rhs(0.0, y)
        du_low = b.rise_rate(v)
        fdot = -(p * V - du_low) / (b.hold * b.tail_compliance)
        u = b.rise(g) + b.hold * b.tail_compliance * (1.0 - f)
        vel = b.velocity(g, v) + b.F0 * b.tail_vw * fdot
        R = b.liftoff_function(g, v, f)
        acc = 2.0 * R - 1.0 / b.beta + b.F0 * f - b.c * vel
        E = b.energy(g, v) + 0.5 * b.hold**2 * b.tail_compliance * f * f
        del dy
        return u, p * V, vel, acc, R, E

    def fdot(self, y) -> float:
        """df/dT in the contact phase (shell; the quasi-static tail's velocity)."""
        g, v, X, V = self.split(y)
        p = float(self.geo.slope(X))
        return -(p * V - self.b.rise_rate(v)) / (self.b.hold * self.b.tail_compliance)

    def events(self):
        evs = []

        def stop(t, y):
            return self.split(y)[3]
        stop.terminal, stop.direction = True, -1

        def edge(t, y):
            return self.geo.x_end - self.split(y)[2]
        edge.terminal, edge.direction = True, -1

        def separation(t, y):
            return self.force(y)[0]
        separation.terminal, separation.direction = True, -1

        def liftoff(t, y):
            return self.body_state(y)[4]
        liftoff.terminal, liftoff.direction = True, -1

        def jam(t, y):
            return self.force(y)[1]
        jam.terminal, jam.direction = True, -1

        names = []
        if self.gain > 0:
            evs.append(stop)
            names.append("stop")
        evs += [edge, separation, liftoff]
        names += ["edge", "separation", "liftoff"]
        if self.ms and self.gain > 0:
            evs.append(jam)
            names.append("jam")
        return evs, names


def simulate(body: ModalBody, latch: Latch, *, dt: float = DEFAULT_DT,
             t_max: float = 50.0, free_modes: int = 201) -> LatchRun:
    """Couple ``latch`` to ``body`` and run until lift-off, a stuck latch or a proof of no jump.

    Beyond the paper: the latch force history f(T) is an output (docs/latch.md).

    Parameters
    ----------
    body : ModalBody
        :func:`massspring_body` or :func:`shell_body`.
    latch : Latch
    dt : float
        Output sampling step [-] (the contact ODE is adaptive, rtol 1e-10; the free phase
        is exact at the samples and the lift-off root is polished); at most ``MAX_STEPS``
        samples up to ``t_max``.
    t_max : float
        Give up (status ``undecided``) after this time [-].
    free_modes : int
        Shell only: modes (odd n <= free_modes) that carry the free vibration after
        unlatching (the quasi-static tail above the dynamic modes is handed to them).
    """
    from scipy.integrate import solve_ivp

    if body.name == "rod":
        from .latch_rod import simulate_rod

        return simulate_rod(body, latch, dt=dt, t_max=t_max)
    dt = _lim.check("time step dt", dt)
    t_max = _lim.check("t_max", t_max)
    if t_max / dt > MAX_STEPS:
        raise ValueError(f"t_max/dt = {t_max / dt:.3g} samples exceeds the limit {MAX_STEPS} "
                         f"(raise dt or lower t_max)")
    free_modes = int(_lim.check("free modes", check_int("free modes", free_modes, minimum=1)))
    if body.name == "shell":
        _lim.check("modes", body.params["modes"])
    cx = _Contact(body, latch)
    geo, mot, mu = latch.geometry, latch.motor, latch.friction
    rows: list[tuple] = []
    led_rows: list[tuple] = []
    KL = (lambda V: 0.0) if math.isinf(latch.mass) else (lambda V: 0.5 * latch.mass * V * V)

    def record_contact(t, y):
        f, _ = cx.force(y)
        u, du, vel, acc, L, E = cx.body_state(y)
        g, v, X, V = cx.split(y)
        rows.append((t, f, X, V, u, vel, acc, L))
        led_rows.append((y[-3], y[-2], y[-1], KL(V), E))

    if cx.ms:
        y = np.array([geo.start, mot.initial_speed, 0.0, 0.0, 0.0])
    else:
        nd = body.n_modes
        y = np.concatenate([np.ones(nd), np.zeros(nd), [geo.start, mot.initial_speed, 0, 0, 0]])
    t = 0.0
    record_contact(t, y)
    if abs(rows[0][1] - 1.0) > 1e-12:
        # a latch already moving at T = 0 on a curved surface changes the force at once
        # (f(0+) = 1 - kappa V0^2/F_h for the point mass): the latched value comes first
        rows.insert(0, (0.0, 1.0) + rows[0][2:])
        led_rows.insert(0, led_rows[0])
    fine: list[tuple[float, float]] = [(0.0, 1.0)] if len(rows) > 1 else []
    # peak power, kinetic energy, acceleration on the dense samples (independent of dt)
    peaks = [-math.inf] * 3
    free_start: dict = {}
    stuck, reason = stuck_at_start(latch)
    status, msg = ("stuck", reason) if stuck else ("undecided", "")
    unlatch_time, unlatch_reason, T_jump = math.nan, "", math.nan
    evs, names = cx.events()
    phase_done = stuck
    restarts = 0
    last = None
    while not phase_done and t < t_max:
        if cx.force(y)[0] < 0.0:
            # the surface moves away faster than the body can follow from the start of
            # this segment (e.g. a fast latch on a curved surface): released at once
            unlatch_time, unlatch_reason = t, "separation"
            last = y
            break
        try:
            if cx.ms or not COMPILED_SHELL_CONTACT:
                sol = solve_ivp(cx.rhs, (t, t_max), y,
                                method=_SOLVER if cx.ms else _SHELL_SOLVER,
                                rtol=_RTOL if cx.ms else _SHELL_RTOL, atol=_ATOL,
                                events=evs, dense_output=True)
            else:
                sol = _compiled_contact(cx, t, t_max, y, names)
        except _Budget:
            status = "undecided"
            msg = (f"the contact phase needed more than {MAX_RHS_EVALUATIONS} evaluations "
                   f"before T = {t_max:g} (a stiff contact: a light latch, many modes or a "
                   f"crawling latch; docs/limits.md); stopped at T = {t:.6g}")
            break
        if sol.status == -1:
            raise RuntimeError(f"contact phase integration failed: {sol.message}")
        t_end = float(sol.t[-1])
        hit = None
        if sol.status == 1:
            cands = [(float(te[0]), nm, ye[0]) for te, ye, nm in
                     zip(sol.t_events, sol.y_events, names) if te.size]
            hit = min(cands, key=lambda c: c[0])
            t_end = hit[0]
        grid = np.arange(math.floor(t / dt) + 1, math.ceil(t_end / dt)) * dt
        for tg in grid[(grid > t) & (grid < t_end)]:
            record_contact(float(tg), sol.sol(tg))
        if t_end > t:
            # f sampled finely from the solver's dense output, whatever the output dt: the
            # hand-over of the shell's quasi-static modes, the effective-release fit and the
            # replayed force use these (docs/latch.md, "How the fit samples the force")
            nf = min(int(math.ceil((t_end - t) / _REPLAY_STEP)), MAX_STEPS)
            tf = np.linspace(t, t_end, nf + 1)
            Yf = sol.sol(tf)
            ff = cx.ms_forces(Yf) if cx.ms else cx.shell_forces(Yf)
            fine.extend(zip(tf[:-1].tolist(), ff[:-1].tolist()))
            # the peaks on the same samples, the segment's end (an event's state) included
            _update_peaks(peaks, *cx.dense_kinematics(Yf, ff))
        y = np.array(hit[2] if hit else sol.y[:, -1], dtype=float)
        t = t_end
        if hit is None:
            record_contact(t, y)
            break
        name = hit[1]
        if name == "stop":
            y[-4] = 0.0  # V = 0 exactly
            record_contact(t, y)
            f, _ = cx.force(y)
            X = cx.split(y)[2]
            p = float(geo.slope(X))
            drive = mot.force_at(0.0) + f * float(push_factor(p, mu))
            restarts += 1
            if drive <= 0 or restarts > _MAX_RESTARTS:
                stuck = True
                reason = (f"stuck at T = {t:.6g}: the latch stopped at X = {X:.6g} (slope "
                          f"p = {p:.6g}) under the force f = {f:.6g} F0 and static friction "
                          f"holds it: motor {mot.force_at(0.0):.6g} <= f (mu - p)/(1 + mu p) "
                          f"= {-f * float(push_factor(p, mu)):.6g}")
                if restarts > _MAX_RESTARTS:
                    reason = f"stuck at T = {t:.6g}: the latch chatters (stopped and " \
                             f"restarted {_MAX_RESTARTS} times)"
                status, msg = "stuck", reason
                phase_done = True
            continue
        if name == "jam":
            record_contact(t, y)
            stuck = True
            X = cx.split(y)[2]
            reason = (f"jammed at T = {t:.6g}: 1 + p (p - mu)/((1 + mu p) M) reaches 0 at "
                      f"X = {X:.6g} (friction self-locks the light latch; the contact "
                      f"equations have no solution, a Painleve-type paradox)")
            status, msg = "stuck", reason
            break
        record_contact(t, y)
        last = y
        if name == "liftoff":
            T_jump, status = t, "jumped"
            msg = f"lift-off at T = {t:.10g} while the latch still presses (f = {rows[-1][1]:.4g})"
            break
        unlatch_time, unlatch_reason = t, name
        break
    # ------------------------------------------------------------ free phase
    t_contact_end, y_contact_end = t, y
    if status == "undecided" and last is not None and t < t_max:
        fine.append((t, float(cx.force(last)[0])))
        status, msg, T_jump = _free_phase(body, latch, cx, last, t, unlatch_reason, dt, t_max,
                                          free_modes, rows, led_rows, KL, fine, free_start)
        if status == "jumped":
            msg = f"lift-off at T = {T_jump:.10g}, {T_jump - unlatch_time:.6g} after " \
                  f"unlatching ({unlatch_reason}) at {unlatch_time:.6g}"
    if status == "undecided":
        msg = msg or f"no lift-off and no proof of none up to t_max = {t_max:g}"
    arr = np.array(rows)
    lr = np.array(led_rows)
    T, vel, acc = arr[:, 0], arr[:, 5], arr[:, 6]
    jumped = status == "jumped"
    upto = T <= (T_jump if jumped else T[-1])
    vto = float(vel[-1]) if jumped else math.nan
    eff = 100.0 * 0.5 * vto**2 / body.stored_energy if jumped else 0.0
    if free_start:
        _free_peaks(peaks, free_start, T_jump if jumped else float(T[-1]))
    if not all(math.isfinite(x) for x in peaks):
        # no dense sample (stuck or released at T = 0): the output samples
        peaks = [-math.inf] * 3
        _update_peaks(peaks, vel[upto], acc[upto])
    metrics = {
        "takeoff_time": T_jump if jumped else math.nan,
        "takeoff_velocity": vto,
        "peak_power": peaks[0],
        "peak_kinetic_energy": peaks[1],
        "peak_acceleration": peaks[2],
        "unlatch_time": unlatch_time,
    }
    ledger = {"motor_work": lr[:, 0], "friction_loss": lr[:, 1], "damping_loss": lr[:, 2],
              "latch_kinetic_energy": lr[:, 3], "body_energy": lr[:, 4]}
    if t_contact_end > 0 and (not fine or fine[-1][0] < t_contact_end):
        # the contact's last state (lift-off under the latch, a stuck latch, t_max)
        fine.append((t_contact_end, float(cx.force(y_contact_end)[0])))
    fine_force = None
    if fine:
        fine_force = (np.array([r[0] for r in fine]), np.array([r[1] for r in fine]),
                      _REPLAY_STEP)
    return LatchRun(status, msg, stuck, reason, jumped, T_jump if jumped else math.nan, vto,
                    eff, unlatch_time, unlatch_reason, metrics, T, arr[:, 1], arr[:, 2],
                    arr[:, 3], arr[:, 4], vel, acc, arr[:, 7], ledger, dt, body.n_modes,
                    fine_force)


#: the shell's contact phase through the compiled DOP853 of lamsa.core.latch_ivp (issue
#: 20); False: through scipy's solve_ivp (the reference, tests/test_latch_ivp.py)
COMPILED_SHELL_CONTACT = True


def _compiled_contact(cx, t, t_max, y, names):
    """:func:`lamsa.core.latch_ivp.shell_contact_ivp` as the part of a ``solve_ivp``
    result that :func:`simulate` reads (status, t, y, t_events, y_events, sol)."""
    from types import SimpleNamespace

    from . import latch_ivp as ivp

    status, ev, dense, t_end, y_end, nfev = ivp.shell_contact_ivp(
        cx, t, t_max, y, _SHELL_RTOL, _ATOL, MAX_RHS_EVALUATIONS - cx.nfev)
    cx.nfev += nfev
    if status == ivp.BUDGET:
        raise _Budget
    # the compiled kernel's event order: stop, edge, separation, lift-off; names drops
    # "stop" for a latch of infinite mass
    code = {"stop": ivp.EV_STOP, "edge": ivp.EV_EDGE, "separation": ivp.EV_SEPARATION,
            "liftoff": ivp.EV_LIFTOFF}
    t_events = [np.array([t_end]) if status == ivp.EVENT and code[nm] == ev else np.empty(0)
                for nm in names]
    y_events = [np.array([y_end]) if te.size else np.empty((0, y_end.size))
                for te in t_events]
    return SimpleNamespace(
        status={ivp.FINISHED: 0, ivp.EVENT: 1, ivp.FAILED: -1}[status],
        message="" if status != ivp.FAILED else "Required step size is less than spacing "
        "between numbers (compiled DOP853).",
        t=np.array([t, t_end]), y=y_end[:, None], t_events=t_events, y_events=y_events,
        sol=dense)


#: spacing of the dense samples of the peaks in the free phase, and their largest count
#: (a longer free phase is sampled more coarsely, still independently of dt)
_PEAK_STEP, _PEAK_MAX_SAMPLES, _PEAK_CHUNK = 1e-4, 20_000, 100


def _update_peaks(peaks, vel, acc):
    """peaks[:] = max(peaks, (max vel acc, max vel^2/2, max acc)) over the samples."""
    vel, acc = np.asarray(vel, dtype=float), np.asarray(acc, dtype=float)
    if vel.size:
        peaks[0] = max(peaks[0], float(np.max(vel * acc)))
        peaks[1] = max(peaks[1], float(np.max(0.5 * vel * vel)))
        peaks[2] = max(peaks[2], float(np.max(acc)))


def _free_peaks(peaks, start, end):
    """The peaks of the free phase (f = 0) from its first state, propagated exactly to a
    uniform grid of step <= _PEAK_STEP (at most _PEAK_MAX_SAMPLES steps) up to ``end``:
    blocks of >= _PEAK_CHUNK steps, each block from the previous block's last state (one
    free_response per run; the restarts cost rounding only)."""
    fb, g, v, t0 = start["fb"], start["g"], start["v"], start["t"]
    if not end > t0:
        return
    n = min(int(math.ceil((end - t0) / _PEAK_STEP)), _PEAK_MAX_SAMPLES)
    h = (end - t0) / n
    m = min(n, max(_PEAK_CHUNK, _PEAK_MAX_SAMPLES // fb.k.size))  # ~2e4 numbers a block
    K, S = np.broadcast_arrays(fb.k[:, None], h * np.arange(1, m + 1)[None, :])
    p0, dp0, p1, dp1 = free_response(np.ascontiguousarray(K), fb.c, np.ascontiguousarray(S))

    def kinematics(G, Vm):
        if fb.name == "massspring":
            return (-fb.hold * (fb.w @ Vm),
                    -fb.hold * (fb.w @ (-fb.k[:, None] * G - fb.c * Vm)))
        vel = fb.F0 * (fb.vw @ Vm)
        L = 0.5 / fb.beta - fb.F0 * (fb.cn @ G)
        return vel, 2.0 * L - 1.0 / fb.beta - fb.c * vel

    _update_peaks(peaks, *kinematics(g[:, None], v[:, None]))
    done = 0
    while done < n:
        b = min(m, n - done)
        G = g[:, None] * p0[:, :b] + v[:, None] * p1[:, :b]
        Vm = g[:, None] * dp0[:, :b] + v[:, None] * dp1[:, :b]
        _update_peaks(peaks, *kinematics(G, Vm))
        g, v = G[:, -1].copy(), Vm[:, -1].copy()
        done += b


def _free_phase(body, latch, cx, y, t, why, dt, t_max, free_modes, rows, led_rows, KL,
                fine, start=None):
    """f = 0 after unlatching: exact modal propagation, lift-off polished with brentq
    (``start``, a dict, receives the free body and its first state for the peaks)."""
    geo = latch.geometry
    f_u, _ = cx.force(y)
    if why == "separation":
        f_u = 0.0
    g, v, X, V = cx.split(y)
    if cx.ms:
        u = float(geo.height(X)) - cx.y0
        fb = body
        g = np.array([1.0 - u / body.hold])
        v = np.array([-float(geo.slope(X)) * V / body.hold])
    else:
        # The modes above the dynamic ones were quasi-static in the contact phase; at the
        # hand-over their state is the exact response to the produced f(T) (the samples
        # so far, piecewise linear): right also when the release was too fast for the
        # tail to be quasi-static (docs/latch.md).
        from .release import tabulated
        from .shell.protocols import modal_amplitudes

        n_dyn = body.params["modes"]
        fb = shell_body(body.beta, body.c, max(free_modes, 2 * n_dyn + 1))
        top = n_dyn if n_dyn % 2 else n_dyn - 1  # the largest dynamic (odd) mode
        n_hi = np.arange(top + 2, fb.params["modes"] + 1, 2, dtype=float)
        ts = np.array([r[0] for r in fine])
        fs = np.array([r[1] for r in fine])
        fs[0] = 1.0  # the latched value (the contact equation gives it to rounding)
        fs[-1] = f_u
        for i in range(1, ts.size):
            if ts[i] <= ts[i - 1]:
                ts[i] = ts[i - 1] + 1e-15 * max(1.0, ts[i - 1])
        if ts.size < 2:
            ts, fs = np.array([0.0, 1e-15]), np.array([1.0, f_u])
        g_hi, v_hi = modal_amplitudes(tabulated(ts, fs), n_hi, body.c, np.array([ts[-1]]))
        g = np.concatenate([g, g_hi[:, 0]])
        v = np.concatenate([v, v_hi[:, 0]])
    if start is not None:
        start.update(fb=fb, g=np.array(g, dtype=float), v=np.array(v, dtype=float), t=t)
    W = [y[-3], y[-2]]
    D = y[-1]

    def row(T, g, v, X, V, D):
        vel = fb.velocity(g, v)
        L = fb.liftoff_function(g, v, 0.0)
        if cx.ms:
            acc = fb.acceleration(g, v, 0.0)
        else:
            acc = 2.0 * L - 1.0 / fb.beta - fb.c * vel
        rows.append((T, 0.0, X, V, fb.rise(g), vel, acc, L))
        led_rows.append((W[0], W[1], D, KL(V), fb.energy(g, v)))

    hold = fb.hold

    row(t, g, v, X, V, D)
    # the free phase samples R (or Z1) at least this densely whatever the output dt: a
    # lift-off window between two samples is found by a local-minimum check below, which
    # needs the sampling to resolve the oscillation of the lift-off function
    dt = min(dt, _FREE_STEP_SHELL if fb.name == "shell" else _FREE_STEP_MS)
    phis = free_response(fb.k, fb.c, np.full(fb.k.shape, dt))
    L_prev = [fb.liftoff_function(g, v, 0.0)] * 2
    t_prev = [t, t]
    state_prev = [(g, v)] * 2

    def prop(g, v, h, ph=None):
        p0, dp0, p1, dp1 = ph if ph is not None else free_response(
            fb.k, fb.c, np.full(fb.k.shape, h))
        return g * p0 + v * p1, g * dp0 + v * dp1

    gain = cx.gain
    opened = False
    count = 0
    while t < t_max:
        h = min(dt, t_max - t)
        g1, v1 = prop(g, v, h, phis if h == dt else None)
        # the latch coasts under its motor only (Heun's rule; it no longer touches the body)
        a0 = gain * latch.motor.force_at(V)
        a1 = gain * latch.motor.force_at(V + h * a0)
        V1 = V + 0.5 * h * (a0 + a1)
        X1 = X + 0.5 * h * (V + V1)
        # the motor's work on the coasting latch (Heun's rule is exact for its KE here:
        # d(M V^2/2) = hold m(V) V dT integrated with the same nodes)
        dW = 0.5 * h * hold * (latch.motor.force_at(V) * V + latch.motor.force_at(V1) * V1)
        D1 = D + 0.5 * h * (fb.damping_power(v) + fb.damping_power(v1))
        if fb.liftoff_function(g1, v1, 0.0) <= 0.0:
            def lf(th, g=g, v=v, h=h):
                ga, va = prop(g, v, th * h)
                return fb.liftoff_function(ga, va, 0.0)

            th = brentq(lf, 0.0, 1.0, xtol=_EVENT_XTOL, maxiter=200)
            ga, va = prop(g, v, th * h)
            Da = D + 0.5 * th * h * (fb.damping_power(v) + fb.damping_power(va))
            row(t + th * h, ga, va, X + th * h * V, V, Da)
            return "jumped", "", t + th * h
        L1 = fb.liftoff_function(g1, v1, 0.0)
        # a dip of the lift-off function between samples: minimise it on the bracket
        if L_prev[1] < L_prev[0] and L1 > L_prev[1] and L_prev[1] < 0.05 * abs(L_prev[0]) + \
                1e-3:
            ga, va = state_prev[1]
            ta = t_prev[1]
            span = (t + h) - t_prev[0]
            g0_, v0_ = state_prev[0]

            def lf2(s_, g0_=g0_, v0_=v0_):
                gs, vs = prop(g0_, v0_, s_)
                return fb.liftoff_function(gs, vs, 0.0)

            from scipy.optimize import minimize_scalar

            opt = minimize_scalar(lf2, bounds=(0.0, span), method="bounded",
                                  options={"xatol": 1e-12})
            if opt.fun <= 0.0:
                th = brentq(lf2, 0.0, float(opt.x), xtol=_EVENT_XTOL, maxiter=200)
                gs, vs = prop(g0_, v0_, th)
                tj = t_prev[0] + th
                Da = D + 0.5 * (tj - t) * (fb.damping_power(v) + fb.damping_power(vs))
                row(tj, gs, vs, X, V, Da)
                return "jumped", "", tj
            del ga, va, ta
        L_prev = [L_prev[1], L1]
        t_prev = [t_prev[1], t + h]
        state_prev = [state_prev[1], (g1, v1)]
        t += h
        g, v, X, V, D = g1, v1, X1, V1, D1
        W[0] += dW
        row(t, g, v, X, V, D)
        if X < geo.x_end:
            gap = float(geo.height(X)) - cx.y0 - fb.rise(g)
            if gap > 1e-9:
                opened = True
            elif opened and gap < 0:
                return ("recontact", f"the body caught up with the latch surface at T = "
                        f"{t:.6g} after separating; impacts are not modelled", math.nan)
        count += 1
        # a later contact could only take energy from the body (f >= 0 while u' = p V >= 0,
        # docs/latch.md), so the free-flight bound is a bound for the real motion too
        if count % _BOUND_EVERY == 0 and fb.never_lifts_off(g, v):
            return ("never", f"no lift-off: from T = {t:.6g} on, an energy bound keeps the "
                    f"body on the ground", math.nan)
    return "undecided", "", math.nan
