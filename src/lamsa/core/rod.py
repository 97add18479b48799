"""Fully non-linear jump of a naturally curved, inextensible strip (beyond the paper).

A geometrically exact, planar, inextensible discrete rod replaces the paper's
linearized shallow shell (SI eq:linearized_beam_damped).  It keeps the full
non-linear balance laws SI eq:balance_angular_momentum_sc, eq:balance_force_x_sc,
eq:balance_force_z_sc (without rotary inertia, h/l -> 0), with

* natural curvature ``K = l |kappa0|`` (the arch of the paper: unloaded, the rod
  bulges upwards, theta' = -K);
* gravity: weight per unit length ``K/beta`` in rod units (E I/l^2 per l);
* the paper's drag (SI "Dissipation"): axial coefficient eta, transverse 2 eta, i.e.
  per unit mass ``H/2`` along the local tangent and ``H`` across it;
* the latch force at the centre node, ``F_latch f(T)`` with f any release protocol;
* frictionless unilateral contact of both ends with the floor z = 0.

Units inside this module ("rod units"): lengths by l, time by (rho h l^4/(E I))^(1/2)
(the paper's time), forces by E I/l^2, energies by E I/l.  The paper's linear model
measures heights by l^2 |kappa0| (= K l), vertical forces by E I |kappa0|/l (= K E I/l^2)
and energies by E I kappa0^2 l (= K^2 E I/l); results carry both where it matters.

The discrete model, its static equilibrium (Newton on the discrete energy with the
latch and floor constraints), the RATTLE integrator and the lift-off certificate are
derived in docs/nonlinear.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import limits
from . import rod_kernels as _k
from ._validate import check_int, check_nonnegative, check_positive

__all__ = [
    "LatchedRod",
    "NonlinearJump",
    "ConvergenceStudy",
    "latched_state",
    "latched_states",
    "nonlinear_jump",
    "convergence_study",
    "resolve_protocol",
    "default_time_step",
    "richardson_error",
    "resolved_jump",
    "ResolvedJump",
]

# Newton tolerance on the discrete constraints, relative to ds^2 (edges) or ds (ends):
# ~100 ulps of the squared lengths, far below any discretisation error.
_NEWTON_TOL = 1e-12
# Time step as a fraction of the explicit stability limit 1/(2 N^2) of the bending waves
# (highest discrete frequency 4 N^2): 0.4 keeps a factor 2.5 of margin.
_DT_FRACTION = 0.4
# Steps per release time tau (resolves the protocol itself when tau is short).
_STEPS_PER_TAU = 40


# --------------------------------------------------------------------------- protocols
class _Exponential:
    """Fallback exponential release exp(-T/tau) (SI eq:latch), used if release.py is absent."""

    kind = "exponential"

    def __init__(self, tau: float):
        self.tau = float(tau)

    def value(self, T):
        T = np.asarray(T, dtype=float)
        return np.exp(-np.maximum(T, 0.0) / self.tau)


def resolve_protocol(protocol, tau: float):
    """A release protocol object with ``.value(T)`` from a name or an object.

    ``protocol`` is a name understood by :func:`lamsa.core.release.get_protocol`
    (``"exponential"``, ``"linear"``, ``"cosine"``, ``"step"``) or any object with a
    vectorised ``value(T)`` returning F(T)/F0 (F(0) = 1).  SI eq:relaxation.
    """
    if hasattr(protocol, "value"):
        return protocol
    name = str(protocol)
    try:
        from .release import get_protocol
    except ImportError:  # pragma: no cover - release.py not yet merged
        if name != "exponential":
            raise ValueError(
                f"protocol must be 'exponential' (release library unavailable), got {name!r}"
            ) from None
        return _Exponential(check_positive("tau", tau))
    return get_protocol(name, tau)


def default_time_step(n_segments: int, tau: float) -> float:
    """Time step 0.4/(2 N^2), capped at tau/40 [-]. Beyond the paper."""
    dt = _DT_FRACTION * 0.5 / n_segments**2
    if tau > 0:
        dt = min(dt, tau / _STEPS_PER_TAU)
    return dt


# --------------------------------------------------------------------------- statics
@dataclass(frozen=True)
class LatchedRod:
    """Discrete latched equilibrium of the rod (beyond the paper; continuum: SI eq:nonlinear).

    Rod units unless stated.

    Attributes
    ----------
    curvature_length, beta : float
        K = l |kappa0| and the elastogravity number.
    n_segments : int
    theta : ndarray (N,)
        Tangent angles of the edges [rad].
    x, z : ndarray (N+1,)
        Node positions, left end at the origin.
    latch_force : float
        Vertical force on the centre node (negative: pushes down) [E I/l^2].
    reaction_left, reaction_right : float
        Floor reactions on the ends [E I/l^2].
    bending_energy, gravity_energy, stored_energy : float
        E_b, E_g and E0 = E_b + E_g [E I/l] (gravity measured from the floor).
    residual : float
        Max norm of the stationarity residual after Newton.
    newton_iterations : int
    """

    curvature_length: float
    beta: float
    n_segments: int
    theta: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    z: np.ndarray = field(repr=False)
    latch_force: float
    reaction_left: float
    reaction_right: float
    bending_energy: float
    gravity_energy: float
    stored_energy: float
    residual: float
    newton_iterations: int
    thickness_profile: tuple = ()
    curvature_profile: tuple = ()

    @property
    def latch_force_linear_units(self) -> float:
        """latch_force / K: comparable with F0 = 6 s + 5/(8 beta) (SI eq:discont_3rd_deriv)."""
        return self.latch_force / self.curvature_length

    @property
    def stored_energy_linear_units(self) -> float:
        """E0 / K^2: comparable with SI eq:stored_energy."""
        return self.stored_energy / self.curvature_length**2


def _masses(n: int) -> np.ndarray:
    m = np.full(n + 1, 1.0 / n)
    m[0] = m[-1] = 0.5 / n
    return m


def _positions(theta: np.ndarray, ds: float) -> tuple[np.ndarray, np.ndarray]:
    x = np.concatenate(([0.0], np.cumsum(ds * np.cos(theta))))
    z = np.concatenate(([0.0], np.cumsum(ds * np.sin(theta))))
    return x, z


def _statics_residual(theta, mu, K, g, ds, m_tail, ic, cj=None, Bj=None):
    """Stationarity of E(theta) + mu1 z_c + mu2 z_N and the two constraints.

    ``cj``, ``Bj`` (length N-1, joints 1..N-1): curvature profile c(X_j) and joint stiffness
    of a profiled strip (issue 12); None: uniform (bit-identical to the uniform formulas)."""
    n = theta.size
    kap = -K if cj is None else -K * cj
    Bj = 1.0 if Bj is None else Bj
    c = np.cos(theta)
    s = np.sin(theta)
    phi = Bj * (np.diff(theta) - kap * ds)
    grad = np.zeros(n)
    grad[1:] += phi / ds
    grad[:-1] -= phi / ds
    grad += g * ds * c * m_tail
    left = np.arange(n) < ic
    grad += mu[0] * ds * c * left + mu[1] * ds * c
    cons = np.array([ds * s[:ic].sum(), ds * s.sum()])
    # Hessian (dense; n <= a few hundred)
    Hm = np.zeros((n + 2, n + 2))
    idx = np.arange(n)
    main = np.zeros(n)
    main[1:] += Bj / ds
    main[:-1] += Bj / ds
    main += -g * ds * s * m_tail - mu[0] * ds * s * left - mu[1] * ds * s
    Hm[idx, idx] = main
    Hm[idx[1:], idx[:-1]] = -Bj / ds
    Hm[idx[:-1], idx[1:]] = -Bj / ds
    Hm[:n, n] = ds * c * left
    Hm[:n, n + 1] = ds * c
    Hm[n, :n] = ds * c * left
    Hm[n + 1, :n] = ds * c
    return np.concatenate((grad, cons)), Hm


def _profile_arrays(n: int, K: float, H: float, thickness=(), curvature=()):
    """Per-node masses, per-joint curvature and stiffness, per-node drag rate (issue 12).

    Edge e carries t_e = t(X_{e+1/2}) (mass t_e ds, stiffness t_e^3); node j gets half of
    each adjacent edge's mass, joint j the mean stiffness of its two edges and the natural
    curvature -K c(X_j); the drag per unit length stays uniform, so the rate per unit mass
    is H L_j/m_j (L_j the lumped length).  A uniform profile gives exactly the uniform
    arrays (docs/profiled.md section 7).
    """
    from .shell.profiled import Profile

    prof = Profile(tuple(thickness or ()), tuple(curvature or ()))
    ds = 1.0 / n
    L = _masses(n)
    if prof.uniform_thickness:
        m = L.copy()
        B = np.ones(n + 1)
    else:
        te = prof.t((np.arange(n) + 0.5) * ds)
        m = np.zeros(n + 1)
        m[:-1] += 0.5 * te * ds
        m[1:] += 0.5 * te * ds
        B = np.ones(n + 1)
        B[1:-1] = 0.5 * (te[:-1] ** 3 + te[1:] ** 3)
    c = np.ones(n + 1) if not prof.curvature else prof.c(np.arange(n + 1) * ds)
    Hn = np.full(n + 1, float(H)) if prof.uniform_thickness else H * L / m
    return prof, m, -K * c, B, Hn


def latched_state(K: float, beta: float, n_segments: int = 64, *, thickness=(),
                  curvature=()) -> LatchedRod:
    """Discrete latched equilibrium: ends and centre node on the floor, with gravity.

    Solves the discrete static equations (stationarity of the discrete bending +
    gravity energy in the tangent angles, with the constraints z_centre = 0 and
    z_right = 0; z_left = 0 by construction) with Newton and continuation in K,
    starting from the linear shape K Z0(X) (SI eq:Z0).  This is the consistent initial
    state of the discrete dynamics (continuum limit: SI eq:nonlinear).  Beyond the paper.

    Parameters
    ----------
    K : float
        Natural curvature times length, l |kappa0| > 0 [-] (arch of the paper).
    beta : float
        Elastogravity number E I |kappa0|/(rho g h l^2) > 0 [-] (SI eq:groups).
    n_segments : int
        Number of edges N (even, >= 4).
    """
    K = check_positive("curvature_length", K)
    beta = check_positive("beta", beta)
    K, beta, _, _ = limits.check_rod_groups(K, beta, 0.0, 0.0)
    n = check_int("n_segments", n_segments, minimum=4)
    if n % 2:
        raise ValueError(f"n_segments must be even (a node at the centre), got {n}")
    if K >= 2 * math.pi:
        raise ValueError(f"curvature_length must be < 2 pi (a non-closed arch), got {K!r}")
    ds = 1.0 / n
    ic = n // 2
    prof, m, kap_arr, B_arr, _ = _profile_arrays(n, K, 0.0, thickness, curvature)
    cj = None if not prof.curvature else -kap_arr[1:n] / K
    Bj = None if prof.uniform_thickness else B_arr[1:n]
    m_tail = np.cumsum(m[::-1])[::-1][1:]  # sum_{j>i} m_j for edge i
    from .shell.statics import latch_force as _f0
    from .shell.statics import static_shape_derivative

    Xmid = (np.arange(n) + 0.5) * ds
    n_cont = max(1, math.ceil(K / 0.5))
    theta = None
    mu = None
    total_it = 0
    res = np.inf
    for k in range(1, n_cont + 1):
        Kk = K * k / n_cont
        gk = Kk / beta
        if theta is None and not prof.uniform:
            from .shell.profiled import profiled_statics

            lin = profiled_statics(beta, -1, prof)
            theta = Kk * lin.shape(Xmid, derivative=1)
            mu = np.array([-Kk * lin.F0, -Kk * lin.R0])
        elif theta is None:
            theta = Kk * static_shape_derivative(Xmid, beta, 1, -1)
            mu = np.array([-Kk * _f0(beta, -1), 0.0])
            # right-end multiplier: minus the linear reaction
            mu[1] = -Kk * (0.5 / beta - 0.5 * _f0(beta, -1))
        else:
            scale = Kk / (K * (k - 1) / n_cont)
            theta = theta * scale
            mu = mu * scale
        for _it in range(60):
            r, J = _statics_residual(theta, mu, Kk, gk, ds, m_tail, ic, cj, Bj)
            res = float(np.max(np.abs(r)))
            if res < 1e-12 * max(1.0, Kk):
                break
            step = np.linalg.solve(J, -r)
            # damped Newton: limit angle updates to 0.3 rad
            fac = min(1.0, 0.3 / max(1e-300, np.max(np.abs(step[:n]))))
            theta = theta + fac * step[:n]
            mu = mu + fac * step[n:]
            total_it += 1
        else:
            raise RuntimeError(f"latched_state: Newton did not converge (K={Kk}, residual {res:.3g})")
    x, z = _positions(theta, ds)
    z[ic] = 0.0 if abs(z[ic]) < 1e-13 else z[ic]
    g = K / beta
    eb = float(_k.bending_energy_profiled(x, z, kap_arr, B_arr, ds))
    eg = float(g * np.dot(m, z))
    latch = -mu[0]
    rn = -mu[1]
    r0 = g - latch - rn  # vertical balance: R0 + RN + F_latch = weight
    return LatchedRod(K, beta, n, theta, x, z, float(latch), float(r0), float(rn), eb, eg,
                      eb + eg, res, total_it, prof.thickness, prof.curvature)


# --------------------------------------------------------------------------- dynamics
@dataclass(frozen=True)
class NonlinearJump:
    """Result of one non-linear jump (beyond the paper).

    Scalars in rod units unless the name ends in ``_linear_units`` (the paper's units:
    heights l^2|kappa0|, velocities l^2|kappa0|/t0, energies E I kappa0^2 l).

    Attributes
    ----------
    curvature_length, beta, tau, damping : float
        K, beta, tau, H.
    protocol : str
    n_segments : int
    dt : float
        Time step.
    jumped : bool
        Whether an end reaction reached zero before ``t_max``.
    t_jump : float
        Lift-off time (linear interpolation of the reaction between the samples
        around its first sign change); nan if not jumped.
    takeoff_velocity_rod : float
        Vertical velocity of the centre of mass at lift-off [l/t0].
    efficiency_percent : float
        100 (V^2/2)/E0 (same definition as SI "Efficiency of jumping").
    stored_energy : float
        E0 of the discrete latched state [E I/l].
    jump_height_rod : float
        Rise of the centre of mass from lift-off to the apex [l] (nan without flight).
    apex_time : float
        Time of the apex (nan without flight).
    energy_error : float
        max_t |E_b + E_g + E_k + E_diss - W_latch - E0| / E0 over contact and flight.
    liftoff_certified : bool
        True if the sampled reaction stays above the interpolation error bound
        (M2 dt^2/8 with a safety factor 2; M2 the largest second difference) on every
        step before the crossing, i.e. no earlier zero can have been skipped.
    liftoff_margin : float
        min over the earlier steps of (min(R_n, R_n+1) - 2 M2 dt^2/8), rod force units.
    symmetry_error : float
        max |z_j + z_{N-j} mirror mismatch| at lift-off (the motion is not forced to be
        symmetric; this measures how symmetric it stayed) [l].
    status : int
        0 success, 1 no lift-off before t_max, -1 solver failure.
    message : str
    """

    curvature_length: float
    beta: float
    tau: float
    damping: float
    protocol: str
    n_segments: int
    dt: float
    jumped: bool
    t_jump: float
    takeoff_velocity_rod: float
    efficiency_percent: float
    stored_energy: float
    jump_height_rod: float
    apex_time: float
    energy_error: float
    liftoff_certified: bool
    liftoff_margin: float
    symmetry_error: float
    status: int
    message: str
    latched: LatchedRod = field(repr=False)
    times: np.ndarray = field(repr=False)
    series: np.ndarray = field(repr=False)
    frames: np.ndarray = field(repr=False)
    frame_times: np.ndarray = field(repr=False)
    # error estimates (``error_estimate=True``; nan otherwise), paper units like the
    # properties: see :func:`richardson_error` and docs/nonlinear.md "Error estimate"
    t_jump_error: float = math.nan
    takeoff_velocity_error: float = math.nan
    efficiency_error: float = math.nan
    jump_height_error: float = math.nan
    error_segments: tuple = ()
    thickness_profile: tuple = ()
    curvature_profile: tuple = ()

    SERIES_COLUMNS = ("R0", "RN", "Vcom", "zcom", "Ebend", "Egrav", "Ekin", "Ediss", "Wlatch",
                      "zc")

    @property
    def success(self) -> bool:
        return self.status == 0

    @property
    def takeoff_velocity(self) -> float:
        """Take-off velocity in the paper's units, V_rod / K (l^2 |kappa0| / t0)."""
        return self.takeoff_velocity_rod / self.curvature_length

    @property
    def jump_height(self) -> float:
        """Jump height in the paper's units, h_rod / K (l^2 |kappa0|)."""
        return self.jump_height_rod / self.curvature_length

    def ledger(self) -> dict[str, np.ndarray]:
        """Energy ledger time series [E I/l]: bending, gravity, kinetic, dissipated, latch work."""
        s = self.series
        return {"time": self.times, "bending": s[:, 4], "gravity": s[:, 5], "kinetic": s[:, 6],
                "dissipated": s[:, 7], "latch_work": s[:, 8],
                "total": s[:, 4] + s[:, 5] + s[:, 6] + s[:, 7] - s[:, 8]}

    def to_dict(self) -> dict:
        """The JSON record of ``lamsa nonlinear --json``."""
        return {
            "curvature_length": self.curvature_length,
            "beta": self.beta,
            "tau": self.tau,
            "damping": self.damping,
            "protocol": self.protocol,
            "jumped": self.jumped,
            "t_jump": self.t_jump,
            "efficiency_percent": self.efficiency_percent,
            "takeoff_velocity": self.takeoff_velocity,
            "takeoff_velocity_rod": self.takeoff_velocity_rod,
            "jump_height": self.jump_height,
            "jump_height_rod": self.jump_height_rod,
            "n_segments": self.n_segments,
            "dt": self.dt,
            "energy_error": self.energy_error,
            "liftoff_certified": self.liftoff_certified,
            "status": self.status,
            "message": self.message,
            # error estimates (new keys, issue 19); null where not estimated
            "t_jump_error": self.t_jump_error,
            "takeoff_velocity_error": self.takeoff_velocity_error,
            "efficiency_error": self.efficiency_error,
            "jump_height_error": self.jump_height_error,
            "error_segments": list(self.error_segments),
            # issue 12: profiles ([] = uniform)
            "thickness_profile": list(self.thickness_profile),
            "curvature_profile": list(self.curvature_profile),
        }


def _run(x, z, vx, vz, m, ds, kappa, B, g, H, dt, fvals, latch, ic, contact, n_max, stop,
         mu0, mun, frame_every, ledger=True):
    return _k.integrate(x, z, vx, vz, m, ds, kappa, B, g, H, dt, fvals, latch, ic, contact,
                        n_max, stop, mu0, mun, _NEWTON_TOL, frame_every, ledger)


#: steps of the first piece of a run (then doubling): the protocol values and the series
#: are allocated piece by piece, not for all of t_max (5 + 20 tau, ~20-50x the contact phase)
_FIRST_PIECE = 4096


def _run_pieces(x, z, vx, vz, m, ds, kappa, B, g, H, dt, fvals_of, latch, ic, contact, n_max,
                stop, ledger):
    """:func:`_run` without frames, in pieces of growing length: ``fvals_of(a, b)`` gives the
    protocol at steps a..b.  The motion, reactions, V_com and the step of the event are
    those of one long run bit for bit (the state, the multipliers of the last step and the
    protocol values and the Newton predictor's history carry over; the kernel's ``step0``
    and ``lam_hist``); only the ledger's running sums
    (columns 7, 8) are added piecewise (rounding-level differences)."""
    done, size, parts = 0, _FIRST_PIECE, []
    mu0 = mun = np.nan
    lam_hist = np.zeros(2 * x.shape[0] + 3)  # the Newton predictor's history carries over
    e_off = w_off = 0.0
    while True:
        k = min(size, n_max - done)
        fv = fvals_of(done, done + k)
        nd, ev, ser, _, mu0, mun = _k.integrate(x, z, vx, vz, m, ds, kappa, B, g, H, dt, fv,
                                                latch, ic, contact, k, stop, mu0, mun,
                                                _NEWTON_TOL, 0, ledger, done, lam_hist)
        if ledger and (e_off or w_off):
            ser[:, 7] += e_off
            ser[:, 8] += w_off
        if ev != 0 or done + nd >= n_max:
            parts.append(ser[: nd + 1])
            series = parts[0] if len(parts) == 1 else np.concatenate(parts)
            return done + nd, ev, series
        parts.append(ser[:nd])  # row nd is the next piece's first row (with its reaction)
        e_off, w_off = float(ser[nd, 7]), float(ser[nd, 8])
        done += nd
        size *= 2


def _shared_state(latched, K, beta, n, thickness, curvature):
    """The latched state handed in (``latched=``) for this run, checked to be the one
    :func:`latched_state` would compute here; None if none was handed in."""
    if latched is None:
        return None
    st = latched.get(n) if isinstance(latched, dict) else latched
    if st is None:
        return None
    if not isinstance(st, LatchedRod):
        raise TypeError(f"latched must be a LatchedRod or a dict of them, got {type(st).__name__}")
    if st.n_segments != n:  # a single state for another resolution (an error-estimate level)
        return None
    want = (float(K), float(beta), int(n), tuple(thickness or ()), tuple(curvature or ()))
    have = (st.curvature_length, st.beta, st.n_segments, tuple(st.thickness_profile),
            tuple(st.curvature_profile))
    if want != have:
        raise ValueError(f"latched: the state is for (K, beta, N, thickness, curvature) = "
                         f"{have!r}, this run needs {want!r}")
    return st


def latched_states(K: float, beta: float, n_segments: int = 64, *, error_estimate: bool = False,
                   thickness=(), curvature=()) -> dict:
    """The latched states a :func:`nonlinear_jump` at (K, beta, N) needs, by N (with
    ``error_estimate`` also N/2, N/4, N/8): compute them once, pass them as ``latched=``
    to every run that shares (K, beta), e.g. a column of tau values.  Beyond the paper."""
    n = check_int("n_segments", n_segments, minimum=4)
    segs = [n]
    top = 2 ** (ERROR_LEVELS - 1)
    if error_estimate and not (n % (2 * top) or n // top < 4):
        segs += [n // 2**k for k in range(1, ERROR_LEVELS)]
    return {s: latched_state(K, beta, s, thickness=thickness, curvature=curvature)
            for s in segs}


def _flight_time(beta: float, V: float, K: float, dt: float,
                 t_flight_max: float | None) -> tuple[float, bool]:
    """(duration, capped) of the flight phase: ``t_flight_max``, or 4 beta V/K + 1 (twice
    the ballistic apex time, gravity K/beta) capped at ``ROD_FLIGHT_STEPS_MAX`` steps of
    ``dt`` (beyond the paper; docs/limits.md).  An explicit ``t_flight_max`` over the cap
    raises ``ValueError``."""
    longest = limits.ROD_FLIGHT_STEPS_MAX * dt
    if t_flight_max is not None:
        tf = check_positive("t_flight_max", t_flight_max)
        if tf > longest:
            raise ValueError(f"t_flight_max = {tf:g} needs {math.ceil(tf / dt)} steps of "
                             f"dt = {dt:g}, over the limit {limits.ROD_FLIGHT_STEPS_MAX} "
                             "(docs/limits.md)")
        return tf, False
    tf = 4.0 * beta * max(V, 0.0) / K + 1.0
    return (tf, False) if tf <= longest else (longest, True)


def nonlinear_jump(K: float, beta: float, tau: float, H: float = 0.0, protocol="exponential",
                   n_segments: int = 64, *, dt: float | None = None, t_max: float | None = None,
                   flight: bool = True, t_flight_max: float | None = None,
                   frame_every: int = 0, error_estimate: bool = False, thickness=(),
                   curvature=(), latched=None, ledger: bool = True) -> NonlinearJump:
    """Release, contact phase, lift-off and flight to the apex of the non-linear rod.

    Beyond the paper: the non-linear counterpart of SI eq:linearized_beam_damped with
    the latch SI eq:discont_3rd_deriv_dyn, the reaction SI eq:R and the efficiency of
    SI "Efficiency of jumping".  Module-level and picklable, so a sweep can map it.

    Parameters
    ----------
    K : float
        l |kappa0| > 0 [-].
    beta : float
        Elastogravity number > 0 [-].
    tau : float
        Release time >= 0 [-] (0 only for the step protocol).
    H : float
        Transverse drag H = 2 eta l^2/(E I rho h)^(1/2) >= 0 [-] (axial drag H/2).
    protocol : str or object with ``value(T)``
        Release protocol (see :func:`resolve_protocol`).
    n_segments : int
        Number of edges N (even).
    dt : float, optional
        Time step; default :func:`default_time_step`.
    t_max : float, optional
        Give up the contact phase at this time; default 5 + 20 tau.
    flight : bool
        Integrate the free flight after lift-off up to the apex.
    t_flight_max : float, optional
        Longest flight integrated; default 4 beta V/K + 1 (twice the ballistic apex time),
        at most ``ROD_FLIGHT_STEPS_MAX`` steps (a longer flight stops there, and the
        message says the apex was not reached; an explicit value over it is refused).
    frame_every : int
        Store node positions every this many steps (0: none) for animations.
    error_estimate : bool
        Also run N/2, N/4 and N/8 segments (time steps scaled by (N/N_k)^2, ~15 % extra
        work) and fill ``t_jump_error``, ``takeoff_velocity_error``, ``efficiency_error``
        and ``jump_height_error`` with :func:`richardson_error` (needs N divisible by 16,
        N >= 32); ``error_segments`` lists the resolutions.
    thickness, curvature : sequence of float
        Cosine coefficients b_k, a_k of the thickness and curvature profiles (issue 12,
        docs/profiled.md section 7): per-edge mass and stiffness, per-joint curvature.
    latched : LatchedRod or dict {N: LatchedRod}, optional
        The latched state(s) to start from instead of solving for them
        (:func:`latched_states`): it depends on (K, beta, N, profiles) only, not on tau or
        H, so a map shares it along tau.  Checked to be for this run's (K, beta, N,
        profiles); the result is bit-identical to the run without it.
    ledger : bool
        Keep the energy ledger (``energy_error``, ``ledger()``); False skips its work
        (nan energy_error, ledger columns nan), everything else is bit-identical.
    """
    if error_estimate:
        return _with_error_estimate(K, beta, tau, H, protocol, n_segments, dt=dt, t_max=t_max,
                                    flight=flight, t_flight_max=t_flight_max,
                                    frame_every=frame_every, thickness=thickness,
                                    curvature=curvature, latched=latched, ledger=ledger)
    K = check_positive("curvature_length", K)
    beta = check_positive("beta", beta)
    tau = check_nonnegative("tau", tau)
    H = check_nonnegative("damping", H)
    K, beta, tau, H = limits.check_rod_groups(K, beta, tau, H)
    n = check_int("n_segments", n_segments, minimum=4)
    frame_every = check_int("frame_every", frame_every, minimum=0)
    prot = resolve_protocol(protocol, tau)
    pname = getattr(prot, "kind", str(protocol))
    st = _shared_state(latched, K, beta, n, thickness, curvature)
    if st is None:
        st = latched_state(K, beta, n, thickness=thickness, curvature=curvature)
    ds = 1.0 / n
    ic = n // 2
    prof, m, kap_arr, B_arr, H_arr = _profile_arrays(n, K, H, thickness, curvature)
    g = K / beta
    if dt is None:
        dt = default_time_step(n, tau)
        if not prof.uniform_thickness:
            # the fastest bending wave scales with sqrt(B/(m/L)): shrink the step to keep the
            # uniform rod's stability margin (docs/profiled.md section 7)
            dt /= max(1.0, math.sqrt(float(np.max(B_arr * _masses(n) / m))))
    else:
        dt = check_positive("dt", dt)
    t_max = 5.0 + 20.0 * tau if t_max is None else check_positive("t_max", t_max)
    n_max = int(math.ceil(t_max / dt))

    def fvals_of(a, b):
        tg = dt * np.arange(a, b + 1)  # the same floats as (dt * arange(n_max + 1))[a:b + 1]
        fv = np.asarray(prot.value(tg), dtype=float)
        if fv.shape != tg.shape or not np.all(np.isfinite(fv)):
            raise ValueError("protocol.value(T) must return finite values of the shape of T")
        return fv

    x, z = st.x.copy(), st.z.copy()
    vx = np.zeros(n + 1)
    vz = np.zeros(n + 1)
    if frame_every:
        n_done, event, ser, frames, _, _ = _run(x, z, vx, vz, m, ds, kap_arr, B_arr, g, H_arr,
                                                dt, fvals_of(0, n_max), st.latch_force, ic,
                                                True, n_max, 0, np.nan, np.nan, frame_every,
                                                ledger)
    else:
        n_done, event, ser = _run_pieces(x, z, vx, vz, m, ds, kap_arr, B_arr, g, H_arr, dt,
                                         fvals_of, st.latch_force, ic, True, n_max, 0, ledger)
        frames = np.empty((0, 2, n + 1))
    tgrid = dt * np.arange(n_done + 1)
    E0 = st.stored_energy
    nan = float("nan")
    times_c = tgrid[: n_done + 1]
    ser_c = ser[: n_done + 1]
    frame_t = dt * frame_every * np.arange(len(frames)) if frame_every else np.empty(0)

    def ledger_error(s):
        if not ledger:
            return nan
        tot = s[:, 4] + s[:, 5] + s[:, 6] + s[:, 7] - s[:, 8]
        return float(np.nanmax(np.abs(tot - E0)) / E0)

    if event == -1:
        return NonlinearJump(K, beta, tau, H, pname, n, dt, False, nan, nan, nan, E0, nan, nan,
                             ledger_error(ser_c[:-1]), False, nan, nan, -1,
                             "Newton failed in the contact phase", st, times_c, ser_c, frames,
                             frame_t, thickness_profile=prof.thickness,
                             curvature_profile=prof.curvature)
    if event == 0:
        return NonlinearJump(K, beta, tau, H, pname, n, dt, False, nan, nan, 0.0, E0, nan, nan,
                             ledger_error(ser_c), True, nan, nan, 1,
                             f"no lift-off before t_max = {t_max:g}", st, times_c, ser_c, frames,
                             frame_t, thickness_profile=prof.thickness,
                             curvature_profile=prof.curvature)
    # ---- lift-off between samples n_done-1 and n_done
    R = np.minimum(ser_c[:, 0], ser_c[:, 1])
    a, b = R[n_done - 1], R[n_done]
    frac = a / (a - b)
    t_jump = float(tgrid[n_done - 1] + frac * dt)
    V = float(ser_c[n_done - 1, 2] + frac * (ser_c[n_done, 2] - ser_c[n_done - 1, 2]))
    eff = 100.0 * 0.5 * V * V / E0
    # certificate: no zero of the interpolated reaction skipped before the crossing
    Rb = R[:n_done]
    if Rb.size >= 3:
        m2 = float(np.max(np.abs(np.diff(R[: n_done + 1], 2)))) / dt**2
    else:
        m2 = 0.0
    bound = 2.0 * m2 * dt * dt / 8.0
    if Rb.size >= 2:
        margin = float(np.min(np.minimum(Rb[:-1], Rb[1:])) - bound)
    else:
        margin = float(Rb[0] - bound)
    certified = margin > 0
    sym = float(np.max(np.abs(z - z[::-1])) + np.max(np.abs(x + x[::-1] - 2 * x[ic])))
    # state at sample n_done is held in x, z, vx, vz (the step that crossed was not accepted)
    contact_ser = ser_c[:n_done]
    height = nan
    t_apex = nan
    err = ledger_error(contact_ser)
    all_times = times_c
    all_ser = ser_c
    all_frames = frames
    capped = False
    if flight:
        tf, capped = _flight_time(beta, V, K, dt, t_flight_max)
        nf = int(math.ceil(tf / dt))
        zc0 = ser_c[n_done, 3]
        if frame_every:
            nf_done, fev, ser_f, frames_f, _, _ = _run(x, z, vx, vz, m, ds, kap_arr, B_arr, g,
                                                       H_arr, dt, np.zeros(nf + 1),
                                                       0.0, ic, False, nf, 1, np.nan, np.nan,
                                                       frame_every, ledger)
        else:
            nf_done, fev, ser_f = _run_pieces(x, z, vx, vz, m, ds, kap_arr, B_arr, g, H_arr,
                                              dt, lambda a, b: np.zeros(b - a + 1), 0.0, ic,
                                              False, nf, 1, ledger)
            frames_f = np.empty((0, 2, n + 1))
        ser_f = ser_f[: nf_done + 1].copy()
        ser_f[0, 0:2] = ser_c[n_done, 0:2]  # the first negative reaction sample
        # continue the ledger: offsets of dissipation and latch work from the contact phase
        ser_f[:, 7] += ser_c[n_done, 7]
        ser_f[:, 8] += ser_c[n_done, 8]
        err = max(err, ledger_error(ser_f))
        if fev == 1:
            vz_ = ser_f[:, 2]
            i1 = nf_done
            fr = vz_[i1 - 1] / (vz_[i1 - 1] - vz_[i1])
            zap = ser_f[i1 - 1, 3] + fr * (ser_f[i1, 3] - ser_f[i1 - 1, 3])
            height = float(zap - (ser_c[n_done - 1, 3] + frac * (zc0 - ser_c[n_done - 1, 3])))
            t_apex = float(tgrid[n_done] + dt * (i1 - 1 + fr))
        all_times = np.concatenate((tgrid[:n_done], tgrid[n_done] + dt * np.arange(nf_done + 1)))
        all_ser = np.concatenate((contact_ser, ser_f))
        if frame_every:
            frame_t = np.concatenate((frame_t[: len(frames)],
                                      tgrid[n_done] + dt * frame_every * np.arange(len(frames_f))))
            all_frames = np.concatenate((frames, frames_f))
    status, msg = 0, "lift-off" + (" and apex reached" if np.isfinite(height) else "")
    if capped and not np.isfinite(height):
        msg += (f"; apex not reached: the flight was stopped after "
                f"{limits.ROD_FLIGHT_STEPS_MAX} steps (T = {tf:.4g} after lift-off; weak "
                f"gravity, beta = {beta:g}, makes the flight ~ beta V/K long; docs/limits.md)")
    if not certified:
        msg += "; lift-off NOT certified (reaction grazes zero before the crossing)"
    return NonlinearJump(K, beta, tau, H, pname, n, dt, True, t_jump, V, eff, E0, height, t_apex,
                         err, certified, margin, sym, status, msg, st, all_times, all_ser,
                         all_frames, frame_t, thickness_profile=prof.thickness,
                         curvature_profile=prof.curvature)


# --------------------------------------------------------------------------- error estimate
#: safety factor of :func:`richardson_error` over the first-order envelope (docs/nonlinear.md
#: "Error estimate": with it the estimate exceeded the measured error by 2.6x or more in all
#: 36 measured cases; the three-level variant without the envelope fell short once)
ERROR_SAFETY = 1.5
#: the asymptotic order of T_jump and V in N: the O(1/N) dephasing of the discrete modes
ERROR_ORDER = 1.0
#: runs of the error estimate: N/8, N/4, N/2, N
ERROR_LEVELS = 4


def richardson_error(*values: float) -> float:
    """Error estimate of the last of ``values`` (successive doublings N/2^m, ..., N/2, N).

    Beyond the paper.  The first-order envelope of every difference d_k = Q_{N_k} -
    Q_{N_k/2}: ``1.5 max_k |d_k| (N_k/N)`` (for the last difference, the first-order
    Richardson estimate |Q_N - Q_N/2|; the earlier ones guard against a difference that
    happens to be small in an irregular, oscillating sequence).  The order is fixed at 1
    because the observed order of T_jump and V is erratic (0.3-2.6 between successive
    triples) and tends to 1 at fine N; docs/nonlinear.md "Error estimate" has the
    measurements against N = 512.
    """
    v = [float(x) for x in values]
    if len(v) < 2:
        raise ValueError("richardson_error needs at least two resolutions")
    d = np.diff(v)
    if not np.all(np.isfinite(d)):
        return math.nan
    q = 2.0**ERROR_ORDER
    scale = q ** -np.arange(d.size - 1, -1, -1, dtype=float)  # N_k/N for order 1
    return float(ERROR_SAFETY * np.max(np.abs(d) * scale) / (q - 1.0))


def _with_error_estimate(K, beta, tau, H, protocol, n_segments, *, dt, t_max, flight,
                         t_flight_max, frame_every, thickness=(), curvature=(), latched=None,
                         ledger=True) -> NonlinearJump:
    import dataclasses

    n = check_int("n_segments", n_segments, minimum=4)
    prof = dict(thickness=thickness, curvature=curvature, latched=latched, ledger=ledger)
    fine = nonlinear_jump(K, beta, tau, H, protocol, n, dt=dt, t_max=t_max, flight=flight,
                          t_flight_max=t_flight_max, frame_every=frame_every, **prof)
    top = 2 ** (ERROR_LEVELS - 1)
    if n % (2 * top) or n // top < 4:
        return dataclasses.replace(fine, message=fine.message + f"; no error estimate (needs "
                                   f"n_segments divisible by {2 * top} and >= {4 * top})")
    dt_f = fine.dt
    factors = [2**k for k in range(ERROR_LEVELS - 1, 0, -1)]  # 8, 4, 2
    runs = [nonlinear_jump(K, beta, tau, H, protocol, n // f, dt=dt_f * f * f, t_max=t_max,
                           flight=flight, t_flight_max=t_flight_max, **prof)
            for f in factors] + [fine]
    segs = tuple(n // f for f in factors) + (n,)
    if not all(r.jumped == fine.jumped and r.status == fine.status for r in runs):
        return dataclasses.replace(fine, t_jump_error=math.inf, takeoff_velocity_error=math.inf,
                                   efficiency_error=math.inf, jump_height_error=math.inf,
                                   error_segments=segs,
                                   message=fine.message + "; coarser resolutions disagree on "
                                   "whether it jumps: error unbounded, refine")
    if not fine.jumped:
        return dataclasses.replace(fine, error_segments=segs)

    def est(get):
        return richardson_error(*(get(r) for r in runs))

    return dataclasses.replace(
        fine, t_jump_error=est(lambda r: r.t_jump),
        takeoff_velocity_error=est(lambda r: r.takeoff_velocity),
        efficiency_error=est(lambda r: r.efficiency_percent),
        jump_height_error=est(lambda r: r.jump_height) if flight else math.nan,
        error_segments=segs)


#: resolutions tried by :func:`resolved_jump`, each with its own N/2, N/4 error estimate;
#: the largest costs ~5-10 s on one core (N = 512 would take ~1 min)
RESOLVED_SEGMENTS = (32, 64, 128, 256)


@dataclass(frozen=True)
class ResolvedJump:
    """:func:`resolved_jump`'s answer: the run, its error estimates, whether rtol was met."""

    run: NonlinearJump
    error: dict
    converged: bool
    segments_tried: tuple
    method: str


def resolved_jump(K: float, beta: float, tau: float, H: float = 0.0, protocol="exponential",
                  *, rtol: float = 0.01, segments=RESOLVED_SEGMENTS,
                  callback=None) -> ResolvedJump:
    """The rod at the coarsest N of ``segments`` whose error estimates (T_jump, V, efficiency,
    jump height; :func:`richardson_error`) are all below ``rtol`` relative.  Beyond the paper.
    ``callback(N)`` is called after each N tried (progress).  Its cost is bounded by
    :func:`lamsa.core.rod_cost.resolved_cost` (docs/limits.md).

    ``converged`` is False when even the finest N misses ``rtol`` (its estimate is returned).
    A run that does not jump at N, N/2 and N/4 alike is accepted at the first N.
    """
    rtol = check_positive("rtol", rtol)
    tried = []
    r = None
    for n in segments:
        r = nonlinear_jump(K, beta, tau, H, protocol, int(n), error_estimate=True)
        tried.append(int(n))
        if callback is not None:
            callback(int(n))
        err = _errors(r)
        if not r.jumped:
            if not math.isinf(err["t_jump"]):
                return ResolvedJump(r, err, True, tuple(tried), _METHOD)
            continue
        rel = [abs(e / v) if v else (0.0 if e == 0 else math.inf)
               for e, v in ((err["t_jump"], r.t_jump),
                            (err["takeoff_velocity"], r.takeoff_velocity),
                            (err["efficiency_percent"], r.efficiency_percent),
                            (err["jump_height"], r.jump_height))
               if math.isfinite(v)]
        if rel and all(x < rtol for x in rel):
            return ResolvedJump(r, err, True, tuple(tried), _METHOD)
    return ResolvedJump(r, _errors(r), False, tuple(tried), _METHOD)


_METHOD = ("first-order envelope of the differences of N/8, N/4, N/2, N "
           "(lamsa.core.rod.richardson_error), safety factor 1.5")


def _errors(r: NonlinearJump) -> dict:
    return {"t_jump": r.t_jump_error, "takeoff_velocity": r.takeoff_velocity_error,
            "efficiency_percent": r.efficiency_error, "jump_height": r.jump_height_error}


# --------------------------------------------------------------------------- convergence
@dataclass(frozen=True)
class ConvergenceStudy:
    """Richardson study in N (dt = 0.2/N^2 follows): observed order, extrapolation, error.

    ``values[q]`` holds quantity q for each N in ``segments``; ``order[q]`` is
    log2((Q_N/4 - Q_N/2)/(Q_N/2 - Q_N)) from the last three, ``extrapolated[q]``
    Q_N + (Q_N - Q_N/2)/(2^p - 1) with p the observed order when it is plausible
    (0.5 < p < 4, ``order_used[q]``) and the nominal ``expected_order`` otherwise (an
    erratic, non-monotone sequence), and ``error[q]`` the error estimate of the finest run,
    :func:`richardson_error` over all the runs (the first-order envelope; it replaced
    |extrapolated - Q_N|, which was up to ~1.7x too small for T_jump).
    """

    segments: tuple[int, ...]
    values: dict
    order: dict
    extrapolated: dict
    error: dict
    order_used: dict
    runs: tuple = field(repr=False)


def convergence_study(K: float, beta: float, tau: float, H: float = 0.0,
                      protocol="exponential", segments=(16, 32, 64), *,
                      expected_order: float = 2.0, dt_fraction: float | None = None,
                      **kwargs) -> ConvergenceStudy:
    """Run :func:`nonlinear_jump` for N in ``segments`` (each doubling the last) and
    extrapolate T_jump, V and the efficiency.  Beyond the paper.

    ``dt_fraction`` fixes dt = dt_fraction/N^2 for every run (the time error, second
    order in dt, is then fourth order in 1/N); by default the standard time step.
    """
    segs = tuple(int(s) for s in segments)
    if len(segs) < 3 or any(b != 2 * a for a, b in zip(segs, segs[1:])):
        raise ValueError(f"segments must be >= 3 successive doublings, got {segs!r}")
    runs = []
    for N in segs:
        dtN = None if dt_fraction is None else dt_fraction / N**2
        runs.append(nonlinear_jump(K, beta, tau, H, protocol, N, dt=dtN, flight=False,
                                   **kwargs))
    qs = {
        "t_jump": [r.t_jump for r in runs],
        "takeoff_velocity": [r.takeoff_velocity for r in runs],
        "efficiency_percent": [r.efficiency_percent for r in runs],
        "stored_energy_linear_units": [r.latched.stored_energy_linear_units for r in runs],
    }
    order, ext, err, used = {}, {}, {}, {}
    for key, v in qs.items():
        v = np.asarray(v, dtype=float)
        d1, d2 = v[-2] - v[-3], v[-1] - v[-2]
        p = float(np.log2(abs(d1 / d2))) if d2 != 0 and d1 != 0 else float("nan")
        order[key] = p
        # observed order only for a monotone sequence with a plausible rate
        pu = p if (0.5 < p < 4.0 and d1 * d2 > 0) else expected_order
        used[key] = pu
        ext[key] = float(v[-1] + d2 / (2.0**pu - 1.0))
        # the error estimate of the finest run: the first-order envelope of all the
        # differences (richardson_error; issue 19: |ext - Q_N| with the observed order was
        # ~1.7x too small for T_jump at K = 1)
        err[key] = richardson_error(*v)
    return ConvergenceStudy(segs, {k: list(v) for k, v in qs.items()}, order, ext, err, used,
                            tuple(runs))
