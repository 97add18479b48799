"""The latch as a mechanism, public layer: build a latch and a body, run, fit, compare.

Beyond the paper (derivation and dimensionless groups in docs/latch.md).  The paper
prescribes the latch force F(T) = F0 exp(-T/tau) (SI eq:latch); here a latch of the LaMSA
template model (geometry y_L(X), mass, friction, unlatching motor) produces F(T), and
:func:`run_latch` reports it together with

* the template model's metrics (``takeoff_time``, ``takeoff_velocity``, ``peak_power``,
  ``peak_kinetic_energy``, ``peak_acceleration``, ``unlatch_time``),
* the effective release: F(T)/F0 fitted by each prescribed protocol of
  :mod:`lamsa.core.release` (SI eq:relaxation), the best fit and its residual,
* the jump computed with the fitted prescribed release (the paper's view) and with the
  produced force replayed as a table (a check of the coupling), next to the coupled one.

:func:`zone_map` sweeps motor force x latch radius (the LaMSA "zone" plot).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .core import latch as _core
from .core.latch import GEOMETRIES, MOTOR_KINDS, Latch, LatchGeometry, LatchRun, Motor

__all__ = [
    "BODIES",
    "GEOMETRIES",
    "MOTOR_KINDS",
    "DEFAULTS",
    "make_latch",
    "make_body",
    "ReleaseFit",
    "fit_release",
    "prescribed_jump",
    "LatchResult",
    "run_latch",
    "zone_map",
    "to_record",
    "MAX_ZONE_POINTS",
    "FIT_SAMPLES",
]

BODIES = ("shell", "massspring", "rod")
FIT_PROTOCOLS = ("exponential", "linear", "cosine")
# Samples of F(T)/F0 used by the least-squares fits (uniform on the fit window).
FIT_SAMPLES = 801
# Largest zone map (motor forces x radii), checked before any run (docs/limits.md).
MAX_ZONE_POINTS = 10_000

# Every default, per body where it differs (documented in docs/latch.md).
DEFAULTS = {
    "geometry": "parabolic",
    "latch_mass": 1.0,
    "friction": 0.1,
    "motor_force": 1.0,
    "motor_speed": 1.0,
    "latch_radius": 0.1,
    "runway": 0.0,
    "latch_width": None,
    "contact_start": 0.0,
    "beta": {"shell": 1.0, "massspring": 5.0, "rod": 10.0},
    "damping": 0.1,
    "mass_ratio": 0.1,
    "curvature": 1.0,
    "modes": _core.DEFAULT_SHELL_MODES,
    "segments": 64,
    "dt": _core.DEFAULT_DT,
    "t_max": 50.0,
}


def make_latch(geometry: str = "parabolic", *, latch_mass: float = 1.0, friction: float = 0.1,
               motor_force: float | None = None, motor_speed: float | None = None,
               latch_speed: float | None = None, latch_radius: float = 0.1,
               runway: float = 0.0, latch_width: float | None = None,
               contact_start: float = 0.0, motor: str | None = None) -> Latch:
    """A :class:`lamsa.core.latch.Latch` from the CLI's groups (docs/latch.md).

    Either a motor (``motor_force`` F in units of the holding force, ``motor_speed``
    V_max; defaults 1 and 1; ``motor="constant"`` ignores the speed) or a given initial
    latch speed ``latch_speed`` V0 (no motor), not both.
    """
    if latch_speed is not None and (motor_force is not None or motor_speed is not None):
        raise ValueError("give either a motor (motor force / motor speed) or a latch speed, "
                         "not both")
    if latch_speed is not None:
        mot = Motor("speed", 0.0, latch_speed)
    else:
        F = DEFAULTS["motor_force"] if motor_force is None else motor_force
        V = DEFAULTS["motor_speed"] if motor_speed is None else motor_speed
        kind = motor or "linear"
        if kind not in ("linear", "constant"):
            raise ValueError(f"motor must be 'linear' or 'constant', got {kind!r}")
        mot = Motor(kind, F, math.inf if kind == "constant" else V)
    geo = LatchGeometry(geometry, latch_radius, runway, latch_width, contact_start)
    return Latch(geo, mot, latch_mass, friction)


def make_body(body: str = "shell", *, beta: float | None = None, damping: float = 0.1,
              mass_ratio: float = 0.1, curvature: float = 1.0,
              modes: int = _core.DEFAULT_SHELL_MODES, segments: int | None = None):
    """The body: ``massspring`` (SI eq:massspring_Z1) or ``shell`` (SI
    eq:linearized_beam_damped) as modes, or ``rod``, the non-linear rod of
    :mod:`lamsa.core.rod` (curvature K = l |kappa0|, ``segments`` edges, default 64;
    :mod:`lamsa.core.latch_rod`, beyond the paper)."""
    if body not in BODIES:
        raise ValueError(f"body must be one of {', '.join(BODIES)}, got {body!r}")
    beta = DEFAULTS["beta"][body] if beta is None else beta
    if body == "massspring":
        return _core.massspring_body(beta, damping, mass_ratio)
    if body == "shell":
        return _core.shell_body(beta, damping, modes)
    from .core.latch_rod import DEFAULT_SEGMENTS, rod_body

    return rod_body(beta, damping, curvature,
                    DEFAULT_SEGMENTS if segments is None else segments)


# --------------------------------------------------------------------------- fits
@dataclass(frozen=True)
class ReleaseFit:
    """Least-squares fit of a produced F(T)/F0 by the prescribed protocols (SI eq:relaxation).

    Attributes
    ----------
    best : str
        Protocol with the smallest RMS residual.
    tau : dict
        Fitted tau per protocol [-].
    residual : dict
        RMS of F/F0 - fit on the window [-].
    window : float
        The fit uses T in [0, window] [-] (twice the release's end).
    """

    best: str
    tau: dict
    residual: dict
    window: float

    @property
    def best_tau(self) -> float:
        return self.tau[self.best]

    @property
    def best_residual(self) -> float:
        return self.residual[self.best]


def _window_samples(T, f, t_end):
    """F/F0 at FIT_SAMPLES uniform points of [0, 2 t_end], linear between the given samples;
    at a repeated time (the jump of a moving latch's force at T = 0+, the edge's drop) the
    last value counts (the right limit: the fit sees f(0+), not the latched 1)."""
    window = 2.0 * t_end
    ts = np.linspace(0.0, window, FIT_SAMPLES)
    order = np.argsort(T, kind="stable")
    T, f = np.asarray(T, dtype=float)[order], np.asarray(f, dtype=float)[order]
    last = np.r_[T[1:] != T[:-1], True]
    fs = np.interp(ts, T[last], f[last], right=0.0)
    fs[ts > t_end] = 0.0
    return ts, fs, window


def fit_release(T, f, t_end: float) -> ReleaseFit:
    """Fit F(T)/F0 (samples ``T``, ``f``; F = 0 after ``t_end``) by exponential, linear and
    cosine releases (SI eq:relaxation) on [0, 2 t_end] (beyond the paper; docs/latch.md).

    Each fit minimises the RMS residual over log tau (bounded search on
    [1e-4, 1e2] t_end, then a golden-section polish); the step (tau = 0) is the limit.
    """
    from scipy.optimize import minimize_scalar

    from .core.release import get_protocol

    t_end = float(t_end)
    if not (math.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be a finite number > 0, got {t_end!r}")
    ts, fs, window = _window_samples(T, f, t_end)
    taus, res = {}, {}
    for name in FIT_PROTOCOLS:
        def rms(logtau, name=name):
            model = get_protocol(name, math.exp(logtau)).value(ts)
            return float(np.sqrt(np.mean((fs - model) ** 2)))
        lo, hi = math.log(1e-4 * t_end), math.log(1e2 * t_end)
        grid = np.linspace(lo, hi, 61)
        vals = [rms(x) for x in grid]
        i = int(np.argmin(vals))
        a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        opt = minimize_scalar(rms, bounds=(a, b), method="bounded",
                              options={"xatol": 1e-10})
        best_x = opt.x if opt.fun <= vals[i] else grid[i]
        taus[name] = math.exp(best_x)
        res[name] = rms(best_x)
    best = min(res, key=res.get)
    return ReleaseFit(best, taus, res, window)


# Modes of the shell when a produced force is replayed as a table: its release variation
# J is large (many small pieces), so the converged policy would ask for thousands of modes;
# 201 modes bound |R - R_N| by |F0| J/(2 pi^3 201^2) ~ 1e-5 |F0| J/15 (docs/protocols.md).
REPLAY_MODES = 201
# Largest mode count of a prescribed shell jump in the comparisons (truncation bound
# |F0| J/(2 pi^3 N^2) ~ 1e-7 |F0| J at 2001 modes).
PRESCRIBED_MODES_CAP = 2001


# A shell comparison whose truncation bound of R exceeds this share of |F0| is not searched
# (jump_protocol's max_tail_rel): reported with status "undetermined" and why.  At the
# threshold (J = 1e-2 * 2 pi^3 N^2) the Lipschitz step is ~5e-6 at N = 201: a few seconds;
# a linear ramp of tau = 1e-4 on 401 modes (tests/test_latch.py) is at 2e-3.
PRESCRIBED_MAX_TAIL = 1e-2
# Budget of R evaluations of a prescribed shell comparison (jump_protocol's max_evals): a
# replayed table of ~7 000 pieces costs ~0.6 ms an evaluation at 201 modes (the Python of
# the piecewise-linear response), so at most ~1 min; spent, the comparison is "undetermined"
# ("no lift-off found up to T"), not searched on.  The fuzz finding of issue 17 (a force
# table replayed to the horizon 55, > 30 s CPU, 64 s at load 5) certifies its three
# comparisons in 44 500 evaluations, 26 s with the cached table arrays.
PRESCRIBED_MAX_EVALS = 100_000


def prescribed_jump(body, protocol, modes="converged", horizon: float | None = None) -> dict:
    """Jump of ``body`` under a prescribed release (the paper's view): SI eq:massspring_Z1 +
    eq:masspring_cond via :func:`lamsa.core.massspring.jump`, or SI eq:R via
    :func:`lamsa.core.shell.protocols.jump_protocol`.  Returns takeoff_time,
    takeoff_velocity, efficiency (percent), jumped; for the shell also ``status`` and
    ``message`` (followed up to ``horizon``: no lift-off by then is "no jump found", not a
    proof, where it could not be certified; a truncation bound over PRESCRIBED_MAX_TAIL |F0|
    is "undetermined", not searched)."""
    if body.name == "massspring":
        from .core.massspring import MassSpringParams, jump

        p = body.params
        r = jump(MassSpringParams(p["beta"], p["damping"], p["mass_ratio"]), protocol)
        v = r.velocity if r.jumped else math.nan
        return {"jumped": bool(r.jumped), "takeoff_time": r.T_jump if r.jumped else math.nan,
                "takeoff_velocity": v,
                "efficiency": 100.0 * 0.5 * v * v / body.stored_energy if r.jumped else 0.0}
    if body.name == "rod":
        return _rod_prescribed_jump(body, protocol)
    from .core.shell.protocols import jump_protocol, modes_for_tolerance_protocol

    p = body.params
    if modes == "converged" and protocol.kind != "step":
        # the converged count grows like tau^-1/2 (1e5 modes for a fitted tau of 3e-4):
        # capped, the result carries its truncation bound (docs/latch.md)
        modes = min(modes_for_tolerance_protocol(protocol, p["damping"], 1e-8),
                    PRESCRIBED_MODES_CAP)
    r = jump_protocol(p["beta"], protocol.tau, p["damping"], protocol, -1, modes,
                      t_max=horizon, max_tail_rel=PRESCRIBED_MAX_TAIL,
                      max_evals=PRESCRIBED_MAX_EVALS)
    return {"jumped": bool(r.jumped), "takeoff_time": r.t_jump if r.jumped else math.nan,
            "takeoff_velocity": r.takeoff_velocity if r.jumped else math.nan,
            "efficiency": r.efficiency_percent if r.jumped else 0.0,
            "status": {0: "certified", 1: "uncertified"}.get(r.status, "undetermined"),
            "message": r.message}


def _rod_prescribed_jump(body, protocol, horizon: float | None = None) -> dict:
    """The rod's jump under a prescribed release (:func:`lamsa.core.rod.nonlinear_jump`,
    the same N and step as the coupled run), in the shell's units.

    Followed until lift-off, at most to ``horizon`` (default: the release's end + 10) and
    at most ``lamsa.core.latch_rod.MAX_ROD_WORK`` node-steps (docs/limits.md); no lift-off
    by then is reported as ``jumped: False`` with ``horizon`` (not a proof of none)."""
    from .core.latch_rod import MAX_ROD_WORK
    from .core.rod import default_time_step, nonlinear_jump

    p = body.params
    n = p["segments"]
    h = default_time_step(n, 0.0)
    tau = float(getattr(protocol, "tau", 0.0) or 0.0)
    if not math.isfinite(tau) or protocol.kind == "tabulated":
        tau = 0.0
    end = getattr(protocol, "t_end", math.inf)
    span = (end if math.isfinite(end) else 5.0 * max(tau, 0.1)) + 10.0
    t_max = min(span, 100.0, (MAX_ROD_WORK // n) * h)
    if horizon is not None:
        t_max = min(t_max, max(float(horizon), 10 * h))
    r = nonlinear_jump(p["curvature"], p["beta"], tau, p["damping"], protocol, n, dt=h,
                       t_max=t_max, flight=False)
    return {"jumped": bool(r.jumped), "takeoff_time": r.t_jump if r.jumped else math.nan,
            "takeoff_velocity": r.takeoff_velocity if r.jumped else math.nan,
            "efficiency": r.efficiency_percent if r.jumped else 0.0,
            "horizon": t_max}


# --------------------------------------------------------------------------- one run
@dataclass(frozen=True)
class LatchResult:
    """A coupled run with its effective release and the prescribed-release comparison.

    Attributes
    ----------
    run : lamsa.core.latch.LatchRun
    body, latch :
        What was run.
    fit : ReleaseFit or None
        None when the latch is stuck or released at T = 0 (nothing to fit).
    fitted_jump : dict or None
        The jump with the best-fitting prescribed release (``prescribed_jump``).
    exponential_jump : dict or None
        The jump with the fitted exponential (the paper's assumption).
    replayed_jump : dict or None
        The jump with the produced F(T) replayed as a tabulated protocol (must equal the
        coupled one up to the coupling's own accuracy); None unless the coupled run
        jumped after unlatching.
    """

    run: LatchRun
    body: object = field(repr=False)
    latch: Latch = field(repr=False)
    fit: ReleaseFit | None = None
    fitted_jump: dict | None = None
    exponential_jump: dict | None = None
    replayed_jump: dict | None = None


def run_latch(body, latch: Latch, *, dt: float = _core.DEFAULT_DT, t_max: float = 50.0,
              compare: bool = True) -> LatchResult:
    """Run the coupled latch + body (:func:`lamsa.core.latch.simulate`), fit the produced
    release and compare with prescribed releases (beyond the paper; docs/latch.md)."""
    from .core.release import get_protocol, tabulated

    run = _core.simulate(body, latch, dt=dt, t_max=t_max)
    if not compare or run.stuck:
        return LatchResult(run, body, latch)
    t_end = run.unlatch_time if math.isfinite(run.unlatch_time) else run.T_jump
    if not (math.isfinite(t_end) and t_end > 0):
        return LatchResult(run, body, latch)
    if run.fine_force is not None:
        # the force at every rod step, or from the contact ODE's dense output every 1e-4:
        # the fit does not depend on the output dt (docs/latch.md)
        fit = fit_release(run.fine_force[0], run.fine_force[1], t_end)
    else:
        fit = fit_release(run.T, run.f, t_end)
    if body.name == "rod":
        # the comparisons are followed as long as the coupled run could be, plus 5
        from .core.latch_rod import FREE_SPAN

        hz = (run.T_jump if run.jumped else t_end + FREE_SPAN) + 5.0
        fitted = _rod_prescribed_jump(body, get_protocol(fit.best, fit.best_tau), hz)
        expo = _rod_prescribed_jump(body, get_protocol("exponential", fit.tau["exponential"]),
                                    hz)
    else:
        # followed as long as the coupled run could be, plus 5 (without damping a "no jump"
        # has no certificate: the search would scan to T = 2e6)
        hz = t_max + 5.0
        fitted = prescribed_jump(body, get_protocol(fit.best, fit.best_tau), horizon=hz)
        expo = prescribed_jump(body, get_protocol("exponential", fit.tau["exponential"]),
                               horizon=hz)
    replay = None
    # the replay checks the coupling on a jump; without one (undecided, never, recontact)
    # the table's lift-off search would scan the whole horizon, piece by piece and mode by
    # mode (minutes for a long, undamped contact: a fuzz finding), for a mere "no jump"
    if not run.jumped:
        pass
    elif math.isfinite(run.unlatch_time) and body.name == "rod":
        ts, fs, _ = run.fine_force
        ts, fs = np.r_[ts, ts[-1] + 1e-12], np.r_[fs, 0.0]
        fs[0] = 1.0  # the latched value (the contact multiplier gives it to rounding)
        replay = _rod_prescribed_jump(body, tabulated(ts, fs),
                                      (run.T_jump if run.jumped else ts[-1] + 10.0) + 5.0)
    elif math.isfinite(run.unlatch_time):
        if run.fine_force is not None:
            ts, fs = _replay_table(run.fine_force[0], run.fine_force[1])
        else:
            ts, fs = run.force_protocol_samples()
        replay = prescribed_jump(body, tabulated(ts, fs), REPLAY_MODES, horizon=t_max + 5.0)
    return LatchResult(run, body, latch, fit, fitted, expo, replay)


# Spacing of the replayed force table of the modal bodies, taken from the dense samples
# (every REPLAY_STRIDE-th of the 1e-4 ones): piecewise linear, its error is ~ h^2 |f''|/8
# ~ 3e-8 |f''| at h = 5e-4, and the replay's cost grows with the pieces x REPLAY_MODES
# (the default shell case: 0.4 s at 5e-4, 1.5 s at 1e-4, 0.3 s before at --dt 1e-3).
REPLAY_STRIDE = 5
# At most this many pieces in the replayed table (a long contact, up to t_max = 100, takes a
# larger stride, chosen from the dense samples alone: still independent of dt).
REPLAY_MAX_PIECES = 4000


def _replay_table(T, f):
    """(T, f) of the produced force (the dense samples of ``LatchRun.fine_force``, every
    ``REPLAY_STRIDE``-th and the last) as a table: latched value 1 at T = 0, times strictly
    increasing (a repeated time, the jump of a moving latch's force at T = 0+, moved 1e-12
    later), and the drop to 0 at the end 1e-12 after the last sample (the edge's drop; ~0
    already after a separation)."""
    T, f = np.asarray(T, dtype=float), np.asarray(f, dtype=float)
    keep = np.zeros(T.size, bool)
    keep[::max(REPLAY_STRIDE, -(-T.size // REPLAY_MAX_PIECES))] = True
    keep[-1] = True
    if T.size > 1 and T[1] <= T[0]:
        keep[1] = True  # f(0+) of a latch moving at T = 0
    ts, fs = T[keep].copy(), f[keep].copy()
    fs[0] = 1.0
    for i in range(1, ts.size):
        if ts[i] <= ts[i - 1]:
            ts[i] = ts[i - 1] + 1e-12
    if fs[-1] != 0.0:
        ts, fs = np.r_[ts, ts[-1] + 1e-12], np.r_[fs, 0.0]
    return ts, fs


def to_record(res: LatchResult, body_name: str | None = None) -> dict:
    """JSON-ready record of a run: the issue's keys (metrics in full, ``stuck``, its reason)
    plus the fit and the comparisons."""
    run, lt = res.run, res.latch
    geo, mot = lt.geometry, lt.motor
    rec = {
        "body": body_name or res.body.name,
        "status": run.status,
        "message": run.message,
        "stuck": bool(run.stuck),
        "reason": run.reason if run.stuck else None,
        "jumped": bool(run.jumped),
        "takeoff_time": run.metrics["takeoff_time"],
        "takeoff_velocity": run.metrics["takeoff_velocity"],
        "peak_power": run.metrics["peak_power"],
        "peak_kinetic_energy": run.metrics["peak_kinetic_energy"],
        "peak_acceleration": run.metrics["peak_acceleration"],
        "unlatch_time": run.metrics["unlatch_time"],
        "unlatch_reason": run.unlatch_reason or None,
        "lift_off_time": run.T_jump,
        "efficiency_percent": run.efficiency,
        "latch": {
            "geometry": geo.kind, "latch_radius": geo.radius, "runway": geo.runway,
            "latch_width": geo.width, "contact_start": geo.start,
            "initial_slope": geo.initial_slope, "latch_mass": lt.mass,
            "friction": lt.friction, "motor": mot.kind,
            "motor_force": mot.force if mot.kind != "speed" else None,
            "motor_speed": mot.speed if mot.kind == "linear" else None,
            "latch_speed": mot.speed if mot.kind == "speed" else None,
            "stuck_threshold": _core.stuck_threshold(geo.initial_slope, lt.friction),
        },
        "body_parameters": dict(res.body.params),
        "stored_energy": res.body.stored_energy,
        "holding_force": res.body.hold,
        "dt": run.dt,
        "n_modes": run.n_modes,
    }
    led = run.ledger
    rec["energy_ledger"] = {
        "motor_work": float(led["motor_work"][-1]),
        "friction_loss": float(led["friction_loss"][-1]),
        "damping_loss": float(led["damping_loss"][-1]),
        "latch_kinetic_energy_change": float(led["latch_kinetic_energy"][-1]
                                             - led["latch_kinetic_energy"][0]),
        "body_energy_change": float(led["body_energy"][-1] - led["body_energy"][0]),
    }
    if res.fit is not None:
        rec["effective_release"] = {
            "best": res.fit.best, "tau": res.fit.best_tau, "residual": res.fit.best_residual,
            "window": res.fit.window,
            "fits": {k: {"tau": res.fit.tau[k], "residual": res.fit.residual[k]}
                     for k in res.fit.tau},
        }
        rec["prescribed_comparison"] = {
            "coupled": {"takeoff_time": run.T_jump, "takeoff_velocity": run.takeoff_velocity,
                        "efficiency": run.efficiency, "jumped": run.jumped},
            "best_fit": res.fitted_jump,
            "exponential_fit": res.exponential_jump,
            "replayed_force": res.replayed_jump,
        }
    else:
        rec["effective_release"] = None
        rec["prescribed_comparison"] = None
    return rec


# --------------------------------------------------------------------------- zone map
def zone_map(body, motor_forces, latch_radii, *, geometry: str = "parabolic",
             latch_mass: float = 1.0, friction: float = 0.1, motor_speed: float = 1.0,
             dt: float = 1e-2, t_max: float = 50.0, progress=None):
    """Take-off velocity over motor force x latch radius (the LaMSA "zone" map).

    Returns an ``xarray.Dataset`` with dimensions (``motor_force``, ``latch_radius``) and
    variables ``takeoff_velocity``, ``efficiency``, ``unlatch_time``, ``takeoff_time``,
    ``stuck``, ``jumped``; at most ``MAX_ZONE_POINTS`` runs (checked first).
    """
    import xarray as xr

    F = np.atleast_1d(np.asarray(motor_forces, dtype=float))
    R = np.atleast_1d(np.asarray(latch_radii, dtype=float))
    if F.size * R.size > MAX_ZONE_POINTS:
        raise ValueError(f"zone map of {F.size} x {R.size} = {F.size * R.size} runs exceeds "
                         f"the limit {MAX_ZONE_POINTS}")
    shape = (F.size, R.size)
    out = {k: np.full(shape, np.nan) for k in
           ("takeoff_velocity", "efficiency", "unlatch_time", "takeoff_time")}
    stuck = np.zeros(shape, bool)
    jumped = np.zeros(shape, bool)
    for i, Fi in enumerate(F):
        for j, Rj in enumerate(R):
            lt = make_latch(geometry, latch_mass=latch_mass, friction=friction,
                            motor_force=float(Fi), motor_speed=motor_speed,
                            latch_radius=float(Rj))
            r = _core.simulate(body, lt, dt=dt, t_max=t_max)
            out["takeoff_velocity"][i, j] = r.takeoff_velocity if r.jumped else 0.0
            out["efficiency"][i, j] = r.efficiency
            out["unlatch_time"][i, j] = r.unlatch_time
            out["takeoff_time"][i, j] = r.T_jump
            stuck[i, j], jumped[i, j] = r.stuck, r.jumped
            if progress is not None:
                progress()
    dims = ("motor_force", "latch_radius")
    ds = xr.Dataset({k: (dims, v) for k, v in out.items()},
                    coords={"motor_force": F, "latch_radius": R})
    ds["stuck"] = (dims, stuck)
    ds["jumped"] = (dims, jumped)
    ds.attrs.update(body=body.name, geometry=geometry, latch_mass=latch_mass,
                    friction=friction, motor_speed=motor_speed, dt=dt,
                    method="lamsa.core.latch.simulate (docs/latch.md)",
                    **{f"body_{k}": v for k, v in body.params.items()})
    return ds
