"""Designing profiled strips: which thickness and curvature profile jumps best (issue 12).

Beyond the paper (docs/design.md).  This is the dimensionless optimisation core: it varies the
cosine coefficients of the thickness and curvature profiles (docs/profiled.md) at fixed
(beta, tau, H) and maximises the efficiency or the jump height of the linear profiled strip.

* global stage: :func:`scipy.optimize.differential_evolution` (the objective is discontinuous
  where the first lift-off switches between two crossings of R, e.g. at the pessimal
  releases, so a local optimiser alone can end in the wrong basin);
* local polish: Nelder-Mead from the best global point (derivative free: the objective is
  only piecewise smooth);
* constraints (thinnest point >= ``min_thickness``) are never violated: an infeasible design
  scores -inf and can never be returned; box bounds are enforced by both stages;
* sensitivities: central differences of the objective at the optimum, per coefficient.

The physical designer :func:`design` (``lamsa.design(device, ...)``, ``lamsa design
DEVICE.toml``) varies the mean thickness, the radius of the mean curvature, the length, the
release time and the profile coefficients of a :class:`lamsa.Device` in SI units, with
constraints in SI units (pint at the edge): the largest latch force, the largest stored
energy, the thinnest point, a fixed mass.  Same two stages, the same "infeasible scores -inf"
rule; the linear model is the profiled shell, the non-linear one the profiled rod.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["DesignResult", "DeviceDesign", "Constraint", "optimise", "design_profile", "design",
           "design_cost", "design_evaluations", "parse_constraint", "parse_bounds", "OBJECTIVES",
           "VARIABLES"]

OBJECTIVES = ("efficiency", "jump_height")
#: most coefficients the designer varies per profile (each adds a dimension to the search)
MAX_DESIGN_COEFFICIENTS = 6


@dataclass(frozen=True)
class DesignResult:
    """Outcome of one design run (beyond the paper; docs/design.md).

    Attributes
    ----------
    x : ndarray
        Optimal variables (thickness coefficients first, then curvature coefficients).
    objective, objective_start : float
        Objective at the optimum and at the start (the uniform strip).
    gain : float
        objective - objective_start.
    active : tuple of str
        Constraints or bounds active at the optimum (within 1e-3).
    sensitivity : ndarray
        d objective / d x_i at the optimum (central differences, step 1e-3).
    n_evaluations : int
    success : bool
    message : str
    """

    x: np.ndarray = field(repr=False)
    objective: float
    objective_start: float
    gain: float
    active: tuple
    sensitivity: np.ndarray = field(repr=False)
    n_evaluations: int
    success: bool
    message: str
    thickness_profile: tuple = ()
    curvature_profile: tuple = ()


def optimise(f, bounds, feasible=None, *, x_start=None, seed=0, maxiter=30, popsize=10,
             polish=True, batch=None):
    """Maximise ``f`` over the box ``bounds`` subject to ``feasible(x)`` (global, then local).

    Returns ``(x_best, f_best, n_evaluations)``.  Infeasible points score -inf, so the result
    is feasible whenever any evaluated point was (``x_start``, if given and feasible, is
    always evaluated and kept if nothing better is found).

    The global stage evaluates each generation as one batch (differential evolution with
    ``updating='deferred'``, ``vectorized=True``): ``batch(xs) -> values`` (default: ``f``
    on each point in turn) receives the in-bounds, feasible points of a generation in
    population order; the bookkeeping (count, best so far) then runs in that order, so any
    ``batch`` that returns the values ``f`` would gives bit-identical results (beyond the
    paper; docs/design.md, "Batched evaluations").  The local polish is sequential.
    """
    from scipy.optimize import differential_evolution, minimize

    lo = np.array([b[0] for b in bounds], dtype=float)
    hi = np.array([b[1] for b in bounds], dtype=float)
    count = [0]
    best = [None, -math.inf]
    if batch is None:
        def batch(xs):
            return [f(x) for x in xs]

    def scores(points) -> list:
        points = [np.asarray(x, dtype=float) for x in points]
        ok = [not (np.any(x < lo) or np.any(x > hi))
              and (feasible is None or bool(feasible(x))) for x in points]
        todo = [x for x, good in zip(points, ok) if good]
        vals = iter(batch(todo) if todo else ())
        out = []
        for x, good in zip(points, ok):
            if not good:
                out.append(-math.inf)
                continue
            count[0] += 1
            v = float(next(vals))
            if not math.isfinite(v):
                out.append(-math.inf)
                continue
            if v > best[1]:
                best[0], best[1] = x.copy(), v
            out.append(v)
        return out

    if x_start is not None:
        scores([x_start])

    def neg_many(X):  # X: (n_variables, n_points), DE's vectorized convention
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[:, None]
        return np.array([1e30 if v == -math.inf else -v  # finite: DE squares the energies
                         for v in scores(list(X.T))])

    def neg(x):
        return float(neg_many(np.asarray(x, dtype=float)[:, None])[0])

    de = differential_evolution(neg_many, list(zip(lo, hi)), seed=seed, maxiter=maxiter,
                                popsize=popsize, tol=1e-6, polish=False, init="sobol",
                                updating="deferred", vectorized=True)
    if polish and best[0] is not None:
        span = hi - lo
        simplex = [best[0]] + [np.clip(best[0] + 0.05 * span[i] * np.eye(len(lo))[i], lo, hi)
                               for i in range(len(lo))]
        minimize(neg, best[0], method="Nelder-Mead",
                 options={"initial_simplex": np.array(simplex), "xatol": 1e-4, "fatol": 1e-6,
                          "maxfev": 60 * len(lo)})
    del de
    return best[0], best[1], count[0]


def thread_map(func, items, threads: int) -> list:
    """``[func(i) for i in items]`` on ``threads`` threads, results in order (beyond the
    paper; docs/design.md).  Pays where ``func`` spends its time with the GIL released
    (the rod's numba kernels, LAPACK); one thread, or one item, runs in the caller."""
    items = list(items)
    if threads <= 1 or len(items) <= 1:
        return [func(i) for i in items]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=min(threads, len(items)),
                            thread_name_prefix="lamsa-design") as pool:
        return list(pool.map(func, items))


def _objective_value(res, objective: str, beta: float) -> float:
    if not res.jumped:
        return 0.0
    if objective == "efficiency":
        return float(res.efficiency_percent)
    # centre-of-mass jump height in units of l^2 kappa0_bar: V^2/(2 g) with g = 1/beta
    return float(0.5 * beta * res.takeoff_velocity**2)


def design_profile(beta: float, tau: float, H: float, *, objective: str = "efficiency",
                   n_thickness: int = 2, n_curvature: int = 2, bound: float = 0.5,
                   min_thickness: float = 0.3, sign: int = -1, seed: int = 0,
                   maxiter: int = 20, popsize: int = 8, threads: int = 1) -> DesignResult:
    """The thickness and curvature profile that maximises ``objective`` at fixed groups.

    Beyond the paper (docs/design.md).  Variables: b_1..b_nt, a_1..a_nc in [-bound, bound];
    constraint: min t(X) >= ``min_thickness``.  Evaluations use the linear profiled strip
    (:func:`lamsa.core.shell.profiled.profiled_jump`, fast path without the resolution check);
    the optimum is then re-solved with the resolution check and reported with it.
    ``threads``: each generation evaluated on that many threads (:func:`thread_map`; the
    result is the serial one bit for bit, docs/design.md "Batched evaluations").
    """
    from lamsa.core._validate import check_int, check_positive
    from lamsa.core.shell.profiled import Profile, profiled_jump

    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    nt = check_int("n_thickness", n_thickness, minimum=0)
    nc = check_int("n_curvature", n_curvature, minimum=0)
    if nt + nc == 0 or max(nt, nc) > MAX_DESIGN_COEFFICIENTS:
        raise ValueError(f"n_thickness, n_curvature must be in 0..{MAX_DESIGN_COEFFICIENTS}, "
                         "not both 0")
    bound = check_positive("bound", bound)
    min_thickness = check_positive("min_thickness", min_thickness)
    threads = _check_threads(threads)

    def split(x):
        return tuple(float(v) for v in x[:nt]), tuple(float(v) for v in x[nt:])

    def feasible(x):
        b, _ = split(x)
        try:
            return Profile(b).min_thickness >= min_thickness
        except ValueError:
            return False

    def f(x):
        b, a = split(x)
        # the search as lamsa.design's: the series to SEARCH_RTOL, the Galerkin model at
        # SEARCH_N_GRID without the resolution check; the optimum is re-solved at the defaults
        res = profiled_jump(beta, tau, H, sign, b, a, error_estimate=False,
                            rtol=SEARCH_RTOL, n_grid=SEARCH_N_GRID if any(b) else None)
        return _objective_value(res, objective, beta)

    x0 = np.zeros(nt + nc)
    with _one_blas_thread():
        f0 = _objective_value(profiled_jump(beta, tau, H, sign, (), ()), objective, beta)
        x, fx, n = optimise(f, [(-bound, bound)] * (nt + nc), feasible, x_start=x0,
                            seed=seed, maxiter=maxiter, popsize=popsize,
                            batch=lambda xs: thread_map(f, xs, threads))
        b, a = split(x)
        final = profiled_jump(beta, tau, H, sign, b, a)
    fx_checked = _objective_value(final, objective, beta)
    h = 1e-3
    sens = np.full(x.size, math.nan)
    for i in range(x.size):
        xp, xm = x.copy(), x.copy()
        xp[i] += h
        xm[i] -= h
        if feasible(xp) and feasible(xm):
            sens[i] = (f(xp) - f(xm)) / (2 * h)
    active = []
    if nt and Profile(b).min_thickness < min_thickness + 1e-3:
        active.append("min_thickness")
    for i, v in enumerate(x):
        if abs(abs(v) - bound) < 1e-3:
            active.append(("b" if i < nt else "a") + str(i + 1 if i < nt else i - nt + 1)
                          + ("=+bound" if v > 0 else "=-bound"))
    ok = abs(fx_checked - fx) <= 5e-3 * max(abs(fx), 1e-12)
    msg = ("optimum re-solved with the resolution check" if ok else
           f"optimum changes from {fx:.6g} to {fx_checked:.6g} with the resolution check")
    return DesignResult(x, fx_checked, f0, fx_checked - f0, tuple(active), sens, n + 2 * x.size,
                        ok, msg, b, a)


# =============================================================================================
# The physical designer: a lamsa.Device, its SI design variables, constraints with units
# =============================================================================================
#: design variables of ``lamsa design --vary`` (issue 12); profiles add their coefficients
PHYSICAL_VARIABLES = ("thickness", "radius", "length", "release_time")
PROFILE_VARIABLES = ("thickness_profile", "curvature_profile")
VARIABLES = PHYSICAL_VARIABLES + PROFILE_VARIABLES
#: SI unit of each physical variable (the JSON keys carry it: thickness_m, ...)
VARIABLE_UNITS = {"thickness": "m", "radius": "m", "length": "m", "release_time": "s"}
#: cosine coefficients varied per profile unless the device's [profile] has more
DEFAULT_COEFFICIENTS = 2
#: default box of a profile coefficient
DEFAULT_COEFFICIENT_BOUND = 0.5
#: default box of a physical variable: [start / f, start * f]
DEFAULT_FACTOR = {"thickness": 2.0, "radius": 2.0, "length": 2.0, "release_time": 10.0}
#: constraints: name -> (operator, SI unit, what); aliases below
CONSTRAINTS = {
    "latch_force": ("<=", "N", "largest latch force |F0| EI kappa0/l"),
    "energy": ("<=", "J", "largest stored energy E0 EI kappa0^2 l"),
    "thickness": (">=", "m", "thinnest point of the strip h_bar min t(X)"),
    "mass": ("=", "kg", "fixed mass rho w h_bar l"),
}
CONSTRAINT_ALIASES = {"stored_energy": "energy", "min_thickness": "thickness",
                      "latch": "latch_force"}
#: basis degree of the profiled linear model in the design runs (the default: the optimum's
#: constraints are evaluated on exactly the discretisation the search used)
DESIGN_N_GRID = 96
#: basis degree of the search for a thickness profile: T_jump to ~3e-5 (docs/profiled.md
#: section 5), an eigenproblem ~3.4x cheaper than at 96; the constraints (the statics) are
#: evaluated at DESIGN_N_GRID in the search too (no eigenproblem: profiled_latch), and the
#: start and the optimum are re-solved at DESIGN_N_GRID with the resolution check
SEARCH_N_GRID = 64
#: series tolerance of the search for a uniform thickness (the start and the optimum are
#: solved at the default, lamsa.core.shell.jump.DEFAULT_RTOL)
SEARCH_RTOL = 1e-4
#: rod resolution of the design runs (``model='nonlinear'``): ~1e-2 relative (docs/nonlinear.md)
DESIGN_ROD_SEGMENTS = 32
#: most differential-evolution generations / population factor accepted
MAX_MAXITER = 500
MAX_POPSIZE = 100
#: fewest uniform candidates sharing (tau, H) that one column solve serves (measured:
#: one column of 2 beta costs less than one series jump; docs/design.md)
COLUMN_MIN_GROUP = 2
#: the column solver serves such groups (False: the per-candidate series, for comparison)
USE_COLUMNS = True
#: most threads evaluating a batch (a generation of the global stage)
MAX_THREADS = 64
#: points of the objective-against-release-time curves of the figure
RELEASE_CURVE_POINTS = 25
#: relative margin a search point must keep from an inequality limit (rounding headroom:
#: the optimum is re-solved, and must still satisfy every constraint)
CONSTRAINT_RTOL = 1e-9
#: relative distance from a limit or bound within which it is reported active
ACTIVE_RTOL = 1e-3


@dataclass(frozen=True)
class Constraint:
    """One design constraint in SI units (beyond the paper; docs/design.md)."""

    name: str
    op: str
    value: float | None  # SI; None for "mass" = the starting device's mass
    unit: str
    text: str

    def margin(self, answer: dict) -> float:
        """>= 0 when satisfied (relative to the limit); the equality is enforced exactly."""
        if self.name == "latch_force":
            return 1.0 - abs(answer["latch_force_N"]) / self.value
        if self.name == "energy":
            return 1.0 - answer["stored_energy_J"] / self.value
        if self.name == "thickness":
            return answer["min_thickness_m"] / self.value - 1.0
        return 0.0


def parse_constraint(text: str) -> Constraint:
    """``latch_force<=2N``, ``energy<=5mJ``, ``thickness>=0.1mm``, ``mass=2g`` (or ``mass``,
    the starting device's mass) -> :class:`Constraint` in SI (pint at the edge)."""
    import re

    from lamsa.units import Q_

    if not isinstance(text, str):
        raise TypeError(f"constraint must be a string like 'latch_force<=2N', got {text!r}")
    m = re.match(r"^\s*([A-Za-z_]+)\s*(?:(<=|>=|==|=)\s*(.*?))?\s*$", text)
    allowed = "latch_force<=F, energy<=E, thickness>=h, mass=m (or mass)"
    if not m:
        raise ValueError(f"constraint {text!r}: expected NAME<=VALUE with units, one of "
                         f"{allowed}")
    name = CONSTRAINT_ALIASES.get(m.group(1), m.group(1))
    if name not in CONSTRAINTS:
        raise ValueError(f"constraint {text!r}: unknown quantity {m.group(1)!r}; allowed: "
                         f"{allowed}")
    op, unit, what = CONSTRAINTS[name]
    given = m.group(2)
    if given is None:
        if name != "mass":
            raise ValueError(f"constraint {text!r}: give a limit, e.g. {name}{op}VALUE")
        return Constraint("mass", "=", None, unit, "mass=start")
    given = "=" if given == "==" else given
    if given != op:
        raise ValueError(f"constraint {text!r}: {name} takes '{op}' ({what}), not '{given}'")
    try:
        q = Q_(m.group(3))
        if not hasattr(q, "to"):
            raise ValueError("a bare number has no units")
        value = float(q.to(unit).magnitude)
    except Exception as exc:  # pint raises many kinds; all are the user's input
        raise ValueError(f"constraint {text!r}: cannot read {m.group(3)!r} as a quantity in "
                         f"{unit} (e.g. {name}{op}2{unit}): {exc}") from None
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"constraint {text!r}: the limit must be > 0 and finite, got {value!r}")
    return Constraint(name, op, value, unit, f"{name}{op}{value:g} {unit}")


def parse_bounds(text) -> dict:
    """``thickness=0.1mm:0.5mm,radius=5cm:20cm,thickness_profile=-0.4:0.4`` (or a dict
    name -> (lo, hi) / "lo:hi", with strings or pint quantities, or plain numbers taken to
    be SI) -> {name: (lo, hi)} in SI (coefficients: plain numbers)."""
    from lamsa.units import Q_

    if text is None:
        return {}
    if isinstance(text, dict):
        items = list(text.items())
    else:
        items = []
        for part in str(text).split(","):
            part = part.strip()
            if not part:
                continue
            if "=" not in part:
                raise ValueError(f"--bounds: expected NAME=LO:HI, got {part!r}")
            k, v = part.split("=", 1)
            items.append((k.strip(), v.strip()))
    out = {}
    for name, v in items:
        if name not in VARIABLES:
            raise ValueError(f"bounds: unknown variable {name!r}; allowed: {', '.join(VARIABLES)}")
        if isinstance(v, str):
            if v.count(":") != 1:
                raise ValueError(f"bounds {name}: expected LO:HI, got {v!r}")
            lo_t, hi_t = (s.strip() for s in v.split(":"))
        else:
            lo_t, hi_t = v
        vals = []
        for t in (lo_t, hi_t):
            if name in VARIABLE_UNITS:
                try:
                    if isinstance(t, (int, float)) and not isinstance(t, bool):
                        vals.append(float(t))  # a plain number is SI (as in lamsa.Device)
                        continue
                    q = Q_(t) if isinstance(t, str) else t
                    vals.append(float(q.to(VARIABLE_UNITS[name]).magnitude))
                except Exception as exc:
                    raise ValueError(f"bounds {name}: cannot read {t!r} as a quantity in "
                                     f"{VARIABLE_UNITS[name]} (e.g. {name}=0.1mm:0.5mm): "
                                     f"{exc}") from None
            else:
                try:
                    vals.append(float(t))
                except (TypeError, ValueError):
                    raise ValueError(f"bounds {name}: {t!r} is not a number") from None
        lo, hi = vals
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"bounds {name}: need finite LO < HI, got {lo!r}:{hi!r}")
        if name in VARIABLE_UNITS and lo <= 0:
            raise ValueError(f"bounds {name}: LO must be > 0, got {lo!r}")
        if name in PROFILE_VARIABLES and max(abs(lo), abs(hi)) > 10:
            raise ValueError(f"bounds {name}: coefficients must stay in [-10, 10]")
        out[name] = (lo, hi)
    return out


@dataclass(frozen=True)
class DeviceDesign:
    """Outcome of :func:`design` (beyond the paper; docs/design.md).

    ``to_dict()`` is the JSON object of ``lamsa design --json``.
    """

    objective: str
    objective_unit: str
    model: str
    model_reason: str
    vary: tuple
    variables: tuple
    bounds: dict
    constraints: tuple
    start: dict
    optimum: dict
    objective_start: float
    objective_optimum: float
    gain: float
    active_constraints: tuple
    sensitivity: dict
    answer_start: dict
    answer_optimum: dict
    start_device: object = field(repr=False)
    optimal_device: object = field(repr=False)
    n_evaluations: int = 0
    success: bool = True
    message: str = ""
    seed: int = 0
    search: dict = field(default_factory=dict, repr=False)

    def to_dict(self) -> dict:
        rel = (100.0 * self.gain / self.objective_start if self.objective_start else None)
        return {
            "objective": self.objective, "objective_unit": self.objective_unit,
            "model": self.model, "model_reason": self.model_reason,
            "vary": list(self.vary), "variables": list(self.variables),
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "constraints": [{"name": c.name, "op": c.op, "value": c.value, "unit": c.unit,
                             "text": c.text} for c in self.constraints],
            "start": dict(self.start), "optimum": dict(self.optimum),
            "objective_start": self.objective_start,
            "objective_optimum": self.objective_optimum,
            "gain": self.gain, "gain_percent": rel,
            "active_constraints": list(self.active_constraints),
            "sensitivity": dict(self.sensitivity),
            "answers": {"start": dict(self.answer_start), "optimum": dict(self.answer_optimum)},
            "start_device": self.start_device.to_fields(),
            "optimal_device": self.optimal_device.to_fields(),
            "n_evaluations": self.n_evaluations, "success": self.success,
            "message": self.message, "seed": self.seed,
        }


def _jump_rtol() -> float:
    from lamsa.core.shell.jump import DEFAULT_RTOL

    return DEFAULT_RTOL


class _Problem:
    """The design problem: search vector <-> device, SI evaluation, constraints (cached)."""

    def __init__(self, device, objective, vary, bounds, constraints, model, n_coefficients,
                 n_grid, rod_segments):
        from lamsa.device import SIGN

        self.sign = SIGN
        self.device = device
        self.objective = objective
        self.model = model
        self.n_grid = n_grid
        self.rod_segments = rod_segments
        si = device.si()
        self.fixed = {k: float(si[k]) for k in ("width", "modulus", "density", "gravity")}
        self.damping_kind = si["damping_kind"]
        self.damping_value = float(si["damping_value"])
        prof = device.profile
        self.start_phys = {"thickness": float(si["thickness"]), "radius": 1.0 / float(si["curvature"]),
                           "length": float(si["length"]), "release_time": float(si["release_time"])}
        self.start_b = tuple(prof.thickness)
        self.start_a = tuple(prof.curvature)
        nb = max(n_coefficients, len(self.start_b)) if "thickness_profile" in vary else 0
        na = max(n_coefficients, len(self.start_a)) if "curvature_profile" in vary else 0
        if max(nb, na) > MAX_DESIGN_COEFFICIENTS:
            raise ValueError(f"at most {MAX_DESIGN_COEFFICIENTS} coefficients per profile are "
                             f"varied, got {max(nb, na)} (n_coefficients or the device's "
                             f"[profile])")
        self.nb, self.na = nb, na
        self.constraints = tuple(constraints)
        mass_c = [c for c in self.constraints if c.name == "mass"]
        start_mass = (self.fixed["density"] * self.fixed["width"] * self.start_phys["thickness"]
                      * self.start_phys["length"])
        self.mass = None
        self.derived = None
        phys = [v for v in PHYSICAL_VARIABLES if v in vary]
        if mass_c:
            self.mass = mass_c[0].value if mass_c[0].value is not None else start_mass
            if "thickness" in phys and "length" in phys:
                self.derived = "thickness"
            elif "thickness" in phys:
                self.derived = "length"
            elif "length" in phys:
                self.derived = "thickness"
            elif abs(start_mass - self.mass) > 1e-9 * self.mass:
                raise ValueError(f"constraint mass={self.mass:g} kg: the device's mass is "
                                 f"{start_mass:g} kg and neither thickness nor length is varied")
            if self.derived is not None and self.derived in phys and len(
                    [v for v in phys if v in ("thickness", "length")]) == 1:
                raise ValueError(f"constraint {mass_c[0].text}: with --vary {self.derived} "
                                 f"alone the mass fixes the {self.derived}; also vary "
                                 f"{'length' if self.derived == 'thickness' else 'thickness'}")
        self.phys = [v for v in phys if v != self.derived]
        self.names = (list(self.phys) + [f"b{k}" for k in range(1, nb + 1)]
                      + [f"a{k}" for k in range(1, na + 1)])
        if not self.names:
            raise ValueError("nothing to vary: give at least one of " + ", ".join(VARIABLES))
        self.bounds_si = {}
        lo, hi = [], []
        for v in self.phys:
            s0 = self.start_phys[v]
            if v in bounds:
                b = bounds[v]
            elif s0 > 0:
                b = (s0 / DEFAULT_FACTOR[v], s0 * DEFAULT_FACTOR[v])
            else:
                raise ValueError(f"{v} of the device is 0: give --bounds {v}=LO:HI")
            self.bounds_si[v] = tuple(b)
            lo.append(math.log(b[0]))
            hi.append(math.log(b[1]))
        for pv, n in (("thickness_profile", nb), ("curvature_profile", na)):
            if n:
                b = bounds.get(pv, (-DEFAULT_COEFFICIENT_BOUND, DEFAULT_COEFFICIENT_BOUND))
                self.bounds_si[pv] = tuple(b)
                lo += [b[0]] * n
                hi += [b[1]] * n
        self.lo, self.hi = np.array(lo), np.array(hi)
        self._cache = {}
        self.n_evaluations = 0
        #: batches of uniform strips sharing (tau, H) go through the column solver
        self.use_columns = USE_COLUMNS

    # --------------------------------------------------------------------- vectors
    def x_start(self) -> np.ndarray:
        x = [math.log(self.start_phys[v]) for v in self.phys]
        x += list(self.start_b) + [0.0] * (self.nb - len(self.start_b))
        x += list(self.start_a) + [0.0] * (self.na - len(self.start_a))
        return np.array(x, dtype=float)

    def values(self, x) -> tuple[dict, tuple, tuple]:
        """Physical values (SI) and the two coefficient tuples of a search vector."""
        x = np.asarray(x, dtype=float)
        phys = dict(self.start_phys)
        for i, v in enumerate(self.phys):
            # the start exactly (exp(log(x)) may differ from x in the last bit)
            phys[v] = (self.start_phys[v] if x[i] == math.log(self.start_phys[v])
                       else float(math.exp(x[i])))
        k = len(self.phys)
        b = tuple(float(v) for v in x[k:k + self.nb]) if self.nb else self.start_b
        a = (tuple(float(v) for v in x[k + self.nb:k + self.nb + self.na]) if self.na
             else self.start_a)
        rw = self.fixed["density"] * self.fixed["width"]
        if self.derived == "thickness":
            phys["thickness"] = self.mass / (rw * phys["length"])
        elif self.derived == "length":
            phys["length"] = self.mass / (rw * phys["thickness"])
        return phys, b, a

    def device_of(self, x):
        phys, b, a = self.values(x)
        return self.device.replace(
            thickness=f"{phys['thickness']!r} m", length=f"{phys['length']!r} m",
            radius_of_curvature=f"{phys['radius']!r} m",
            release_time=f"{phys['release_time']!r} s",
            thickness_profile=list(b), curvature_profile=list(a))

    def report(self, x) -> dict:
        phys, b, a = self.values(x)
        out = {f"{v}_{VARIABLE_UNITS[v]}": phys[v] for v in PHYSICAL_VARIABLES}
        out["thickness_profile"] = list(b)
        out["curvature_profile"] = list(a)
        return out

    # ------------------------------------------------------------------ evaluation
    def groups(self, phys: dict) -> dict:
        from lamsa.device import groups_si

        g = groups_si(length=phys["length"], width=self.fixed["width"],
                      thickness=phys["thickness"], curvature=1.0 / phys["radius"],
                      modulus=self.fixed["modulus"], density=self.fixed["density"],
                      release_time=phys["release_time"], gravity=self.fixed["gravity"],
                      damping_kind=self.damping_kind, damping_value=self.damping_value)
        return {k: float(v) for k, v in g.items()}

    def evaluate(self, x, final: bool = False) -> dict:
        """SI answer of the design ``x`` (cached); ``feasible`` False if a constraint or a
        model limit is violated (then nothing else is guaranteed)."""
        key = (tuple(np.asarray(x, dtype=float).tolist()), final)
        if key in self._cache:
            return self._cache[key]
        self.n_evaluations += 1
        ans = self._safe_answer(x, final)
        self._cache[key] = ans
        return ans

    def evaluate_many(self, xs, final: bool = False, threads: int = 1) -> list:
        """:meth:`evaluate` of every point of ``xs``, the uncached ones on ``threads``
        threads (:func:`thread_map`); the cache and the count are updated in the order of
        ``xs``, so the answers and ``n_evaluations`` equal a serial loop's exactly."""
        keys = [(tuple(np.asarray(x, dtype=float).tolist()), final) for x in xs]
        todo = {}
        for k in keys:
            if k not in self._cache and k not in todo:
                todo[k] = None
        todo = list(todo)
        # uniform strips sharing (tau, H): one column solve for all their beta (search only)
        grouped = self._column_answers(todo) if (self.use_columns and not final
                                                 and self.model == "linear") else {}
        rest = [k for k in todo if k not in grouped]
        new = dict(zip(rest, thread_map(lambda k: self._safe_answer(np.array(k[0]), final),
                                        rest, threads)))
        new.update(grouped)
        for k in todo:
            ans = new[k]
            self.n_evaluations += 1
            self._cache[k] = ans
        return [self._cache[k] for k in keys]

    def _column_answers(self, keys) -> dict:
        """Search answers of the uniform strips (t = c = 1) among ``keys`` that share
        (tau, H) with another candidate, from one :func:`solve_column` per (tau, H): the
        certified first passage for all their beta at once (beyond the paper; docs/design.md,
        "Batched evaluations").  Equal to the per-candidate series within the certified
        brackets (tests/test_design.py)."""
        if self.nb or self.na or any(self.start_b) or any(self.start_a):
            return {}
        groups = {}
        for k in keys:
            phys, b, a = self.values(np.array(k[0]))
            try:
                g = self.groups(phys)
            except (ValueError, ArithmeticError):
                continue
            groups.setdefault((g["tau"], g["H"]), []).append((k, phys, b, a, g))
        out = {}
        for (tau, H), members in groups.items():
            if len(members) < COLUMN_MIN_GROUP:
                continue
            todo = []
            for k, phys, b, a, g in members:
                try:
                    _, ans = self._statics_answer(phys, b, a, g)
                except (ValueError, ArithmeticError):
                    continue  # the serial path reports it
                common = {"beta": g["beta"], "tau": g["tau"], "H": g["H"], "K": g["K"]}
                bad = self._check(ans, strict=True)
                if bad:
                    out[k] = {**ans, **common, "feasible": False, "reason": bad,
                              "objective": -math.inf}
                else:
                    todo.append((k, g, {**ans, **common}))
            if len(todo) < COLUMN_MIN_GROUP:
                continue
            from lamsa.core.shell.sweep_kernels import solve_column

            try:
                col = solve_column(tau, H, np.array([g["beta"] for _, g, _ in todo]),
                                   self.sign, rtol=SEARCH_RTOL)
            except (ValueError, RuntimeError, ArithmeticError):
                continue  # the serial path answers (or reports) each candidate
            for i, (k, g, ans) in enumerate(todo):
                jumped = bool(col.jumped[i])
                V = float(col.takeoff_velocity[i]) * g["velocity"] if jumped else None
                ans.update({
                    "jumped": jumped,
                    "t_jump_s": float(col.t_jump[i]) * g["time"] if jumped else None,
                    "takeoff_velocity_m_s": V,
                    "jump_height_m": V * V / (2 * g["gravity"]) if jumped else 0.0,
                    "efficiency_percent": float(col.efficiency_percent[i]) if jumped else 0.0,
                    "certified": bool(col.certified[i]),
                    "message": "column solver (lamsa.core.shell.sweep_kernels.solve_column)",
                    "feasible": True})
                ans["objective"] = (ans["efficiency_percent"] if self.objective == "efficiency"
                                    else ans["jump_height_m"])
                out[k] = ans
        return out

    def _safe_answer(self, x, final):
        phys, b, a = self.values(x)
        try:
            return self._answer(phys, b, a, final)
        except (ValueError, RuntimeError, ArithmeticError) as exc:
            return {"feasible": False, "reason": str(exc), "objective": -math.inf}

    def _statics_answer(self, phys, b, a, g):
        """Latch force, stored energy, mass, thinnest point: always on the final basis
        (``n_grid``), in the search as at the optimum, so the constraints the search
        enforced are exactly those of the reported design."""
        from lamsa.core.shell.profiled import Profile, curvature_statics, profiled_latch

        prof = Profile(b, a)
        if prof.uniform_thickness:
            F0, E0 = curvature_statics(g["beta"], self.sign, a)
        else:
            F0, E0 = profiled_latch(g["beta"], self.sign, prof, n_grid=self.n_grid)
        return prof, {
            "latch_force_N": -F0 * g["force"], "stored_energy_J": E0 * g["energy"],
            "min_thickness_m": phys["thickness"] * prof.min_thickness,
            "mass_kg": self.fixed["density"] * self.fixed["width"] * phys["thickness"]
            * phys["length"]}

    def _check(self, ans: dict, strict: bool) -> str | None:
        for c in self.constraints:
            if c.name == "mass":
                continue
            m = c.margin(ans)
            if m < (CONSTRAINT_RTOL if strict else 0.0):
                return f"violates {c.text}"
        return None

    def _answer(self, phys, b, a, final):
        g = self.groups(phys)
        common = {"beta": g["beta"], "tau": g["tau"], "H": g["H"], "K": g["K"]}
        if self.model == "linear":
            n_grid = self.n_grid if final else min(SEARCH_N_GRID, self.n_grid)
            prof, ans = self._statics_answer(phys, b, a, g)
            bad = self._check(ans, strict=not final)
            if bad:
                return {**ans, **common, "feasible": False, "reason": bad,
                        "objective": -math.inf}
            from lamsa.core.shell.profiled import profiled_jump

            # the search: the series to rtol 1e-4 (T_jump to ~1e-6, 3-10x faster); the
            # start and the optimum: the default accuracy, with the resolution check
            res = profiled_jump(g["beta"], g["tau"], g["H"], self.sign, prof,
                                n_grid=None if prof.uniform_thickness else n_grid,
                                error_estimate=final,
                                rtol=_jump_rtol() if final else SEARCH_RTOL)
            V = res.takeoff_velocity * g["velocity"] if res.jumped else None
            ans.update(common)
            ans.update({
                "jumped": bool(res.jumped),
                "t_jump_s": res.t_jump * g["time"] if res.jumped else None,
                "takeoff_velocity_m_s": V,
                "jump_height_m": V * V / (2 * g["gravity"]) if res.jumped else 0.0,
                "efficiency_percent": float(res.efficiency_percent) if res.jumped else 0.0,
                "certified": bool(res.certified), "message": res.message})
        else:
            from lamsa.core.rod import nonlinear_jump

            run = nonlinear_jump(g["K"], g["beta"], g["tau"], g["H"], "exponential",
                                 self.rod_segments, flight=self.objective == "jump_height",
                                 error_estimate=final, thickness=b, curvature=a)
            from lamsa.core.shell.profiled import Profile

            l = g["length"]
            ans = {"latch_force_N": -run.latched.latch_force * g["EI"] / l**2,
                   "stored_energy_J": run.stored_energy * g["EI"] / l,
                   "min_thickness_m": phys["thickness"] * Profile(b, a).min_thickness,
                   "mass_kg": self.fixed["density"] * self.fixed["width"] * phys["thickness"]
                   * phys["length"]}
            ans.update(common)
            ans.update({
                "jumped": bool(run.jumped),
                "t_jump_s": run.t_jump * g["time"] if run.jumped else None,
                "takeoff_velocity_m_s": (run.takeoff_velocity_rod * l / g["time"]
                                         if run.jumped else None),
                "jump_height_m": (run.jump_height_rod * l if run.jumped
                                  and math.isfinite(run.jump_height_rod) else 0.0),
                "efficiency_percent": float(run.efficiency_percent) if run.jumped else 0.0,
                "certified": bool(run.liftoff_certified), "message": run.message,
                "n_segments": run.n_segments,
                # the rod's Richardson estimate (N/2, N/4, N/8 segments) at the start and
                # the optimum [percentage points]; None in the search (docs/design.md)
                "efficiency_error_percent": (float(run.efficiency_error) if final
                                             and run.jumped else None)})
            bad = self._check(ans, strict=not final)
            if bad:
                return {**ans, "feasible": False, "reason": bad, "objective": -math.inf}
        ans["feasible"] = True
        ans["objective"] = (ans["efficiency_percent"] if self.objective == "efficiency"
                            else ans["jump_height_m"])
        return ans

    def cheap_feasible(self, x) -> bool:
        """Checks that need no model: the profile itself and the thinnest point."""
        from lamsa.core.shell.profiled import MIN_THICKNESS, Profile

        phys, b, a = self.values(x)
        try:
            tmin = Profile(b, ()).min_thickness
        except ValueError:
            return False
        if tmin < MIN_THICKNESS:
            return False
        for c in self.constraints:
            if c.name == "thickness" and phys["thickness"] * tmin < c.value * (1 + CONSTRAINT_RTOL):
                return False
        return True


def _check_threads(threads) -> int:
    """``threads``: None (one per core) or an int in 1..MAX_THREADS."""
    import os

    from lamsa.core._validate import check_int

    if threads is None:
        return max(1, min(MAX_THREADS, os.cpu_count() or 1))
    n = check_int("threads", threads, minimum=1)
    if n > MAX_THREADS:
        raise ValueError(f"threads must be in 1..{MAX_THREADS}, got {n}")
    return n


def _one_blas_thread():
    """One BLAS thread while designing: every evaluation of a thickness profile solves a
    new dense eigenproblem of size ~2 n_grid, far too small to gain from threads; on a
    busy 2-core machine a threaded BLAS made them 10-25x slower (measured, docs/design.md)."""
    # threadpoolctl limits the BLAS libraries loaded when the limit is set: scipy.linalg
    # brings its own OpenBLAS, and the profiled model imports it lazily (issue 20), so load it
    # first (measured: without this the eigenproblems of a design run kept 2 threads and one
    # evaluation cost 220 ms CPU instead of 24 ms at load ~12)
    import scipy.linalg  # noqa: F401

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a declared dependency
        from contextlib import nullcontext

        return nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


def _choose_model(model: str, problem: "_Problem") -> tuple[str, str]:
    from lamsa.device import AUTO_TOLERANCE_PERCENT, linear_theory_error

    if model not in ("auto", "linear", "nonlinear"):
        raise ValueError(f"model must be auto, linear or nonlinear, got {model!r}")
    # the largest K = l / R the bounds allow
    lmax = problem.bounds_si.get("length", (None, problem.start_phys["length"]))[1]
    rmin = problem.bounds_si.get("radius", (problem.start_phys["radius"], None))[0]
    if problem.derived == "length" or problem.mass is not None and "length" not in problem.phys:
        lmax = max(lmax, problem.mass / (problem.fixed["density"] * problem.fixed["width"]
                                         * problem.bounds_si.get("thickness", (
                                             problem.start_phys["thickness"],))[0]))
    K = lmax / rmin
    err = linear_theory_error(K)
    if model != "auto":
        return model, f"asked for (the linear theory's documented error at K = {K:.3g}: " \
                      f"{err:.2g} %)"
    if err < AUTO_TOLERANCE_PERCENT:
        return "linear", (f"the largest K = l/R within the bounds is {K:.3g}, where the linear "
                          f"theory's documented error is {err:.2g} % < "
                          f"{AUTO_TOLERANCE_PERCENT:g} %")
    return "nonlinear", (f"the largest K = l/R within the bounds is {K:.3g}, where the linear "
                         f"theory's documented error is {err:.2g} % >= "
                         f"{AUTO_TOLERANCE_PERCENT:g} %")


def design_evaluations(n_variables: int, maxiter: int, popsize: int) -> int:
    """Most model evaluations of a design run of ``n_variables`` (beyond the paper;
    docs/limits.md): the start, the global stage's (maxiter + 1) generations of
    differential evolution (a population of popsize x n rounded up to a power of 2, at
    least 5: scipy's init='sobol'), the Nelder-Mead polish (``maxfev`` 60 n), the re-solved
    optimum and the 2 n sensitivity points.  Cached and infeasible points make it fewer."""
    n = max(1, int(n_variables))
    pop = 2 ** math.ceil(math.log2(max(5, int(popsize) * n)))
    return 1 + (int(maxiter) + 1) * pop + 60 * n + 1 + 2 * n


# a design evaluation of the linear model is modelled as one jump() of the reference path or
# at a graze, whichever is dearer
#: (lamsa.core.shell.efficiency_cost.column_cost, method='jump') at the search's rtol:
#: 0.1 s fixed against 1.4-27 ms CPU measured per evaluation (docs/design.md), an upper bound
def design_cost(device, objective: str = "jump_height", vary=("thickness", "radius"), *,
                bounds=None, constraints=(), model: str = "auto",
                n_coefficients: int = DEFAULT_COEFFICIENTS, maxiter: int = 20,
                popsize: int = 8, n_grid: int = DESIGN_N_GRID,
                rod_segments: int = DESIGN_ROD_SEGMENTS, figure: bool = False) -> dict:
    """Modelled CPU seconds of :func:`design` with these arguments, before any solve
    (beyond the paper; docs/limits.md): evaluations (:func:`design_evaluations`) x the
    modelled cost of one evaluation at the dearest corner of the bounds (tau and H at
    every corner of the physical variables' box; the thickness profile at its roughest,
    sum |b_k| at the bounds).  The rod: ``lamsa.core.rod_cost.run_cost`` of each search
    evaluation (no lift-off before t_max, the flight to its cap for the jump height) and
    of the two final ones with the error estimate; the linear model: one reference jump()
    each.  ``figure``: the design figure's 2 x ``RELEASE_CURVE_POINTS`` evaluations and two
    R(T) runs on top.

    Returns a dict: ``seconds``, ``evaluations``, ``model``, ``tau_range`` (the box's
    smallest and largest tau), ``per_evaluation_s``.
    """
    import itertools

    from lamsa.core import rod_cost
    from lamsa.core.shell.efficiency_cost import (
        COST_EDGE_JUMP_PER_MODE_S,
        COST_EDGE_JUMP_S,
        column_cost,
        series_modes,
    )

    if isinstance(vary, str):
        vary = tuple(v.strip() for v in vary.split(",") if v.strip())
    cons = tuple(c if isinstance(c, Constraint) else parse_constraint(c) for c in constraints)
    prob = _Problem(device, objective, tuple(vary), parse_bounds(bounds), cons, "linear",
                    n_coefficients, n_grid, rod_segments)
    chosen, _ = _choose_model(model, prob)
    k = len(prob.phys)
    taus, Hs = [], []
    for corner in itertools.product(*[(prob.lo[i], prob.hi[i]) for i in range(k)]):
        x = prob.x_start()
        x[:k] = corner
        try:
            g = prob.groups(prob.values(x)[0])
        except (ValueError, ArithmeticError):
            continue
        taus.append(g["tau"])
        Hs.append(g["H"])
    if not taus:
        g = prob.groups(prob.values(prob.x_start())[0])
        taus, Hs = [g["tau"]], [g["H"]]
    # the roughest profile the box allows (rod_cost.profile_step_factor of sum |b_k|)
    b_box = prob.bounds_si.get("thickness_profile")
    if prob.nb and b_box:
        rough = (max(abs(b_box[0]), abs(b_box[1])),) * prob.nb
    else:
        rough = tuple(prob.start_b)
    curved = bool(prob.na or any(prob.start_a))
    n_eval = design_evaluations(len(prob.names), maxiter, popsize)
    if chosen == "nonlinear":
        def one(tau, final):
            return rod_cost.run_cost(rod_segments, tau, flight=objective == "jump_height",
                                     error_estimate=final, thickness=rough,
                                     curvature=(1.0,) if curved else ())
        search = max(one(t, False) for t in taus)
        final = max(one(t, True) for t in taus)
        extra = 2 * max(rod_cost.run_cost(rod_segments, t, flight=False, thickness=rough)
                        for t in taus) if figure else 0.0
    else:
        def one(tau, H, rtol):
            # jump() samples R ~1000 times at ~0.33 us per mode near a graze (the edge cost
            # of lamsa boundary): measured 70-90 ms CPU an evaluation at 236 modes, load 11
            # (a curvature profile near its jump/no-jump edge: fuzz finding), over the
            # reference path's 0.1 s fixed at larger N
            ref = column_cost(tau, H, 1, rtol=rtol, method="jump")  # tau = 0: COST_TAU0_S
            if tau <= 0:
                return ref
            return max(ref, COST_EDGE_JUMP_S + COST_EDGE_JUMP_PER_MODE_S * series_modes(tau, rtol))
        search = max(one(t, H, SEARCH_RTOL) for t, H in zip(taus, Hs))
        final = max(one(t, H, 1e-6) for t, H in zip(taus, Hs)) * 3  # the resolution check
        extra = 0.0
    total = (n_eval - 2) * search + 2 * final + extra
    if figure:
        total += 2 * RELEASE_CURVE_POINTS * search
    return {"seconds": float(total), "evaluations": int(n_eval), "model": chosen,
            "tau_range": (float(min(taus)), float(max(taus))),
            "per_evaluation_s": float(search)}


def design(device, objective: str = "jump_height", vary=("thickness", "radius"), *,
           bounds=None, constraints=(), model: str = "auto",
           n_coefficients: int = DEFAULT_COEFFICIENTS, seed: int = 0, maxiter: int = 20,
           popsize: int = 8, n_grid: int = DESIGN_N_GRID,
           rod_segments: int = DESIGN_ROD_SEGMENTS, progress=None,
           threads: int | None = None) -> DeviceDesign:
    """The design of a physical device that maximises ``objective`` (beyond the paper;
    docs/design.md).

    Parameters
    ----------
    device : lamsa.Device
        The starting device (its [profile], if any, is the starting profile).  Width,
        material, gravity and damping stay fixed (a damping given as a drag coefficient
        or a decay rate is converted for every candidate).
    objective : {'jump_height', 'efficiency'}
        Ballistic height V^2/(2 g) of the centre of mass [m] (the rod: the simulated apex)
        or 100 (V^2/2)/E0 [%].
    vary : sequence of str
        Any of thickness (mean), radius (of the mean curvature), length, release_time,
        thickness_profile, curvature_profile (``n_coefficients`` cosine coefficients each).
    bounds : dict or str, optional
        name -> (lo, hi) in SI (or 'lo:hi' strings with units, see :func:`parse_bounds`);
        default [start/2, 2 start] (release time: factor 10), coefficients [-0.5, 0.5].
    constraints : sequence of str or Constraint
        ``latch_force<=2N``, ``energy<=5mJ``, ``thickness>=0.1mm`` (the thinnest point),
        ``mass=2g`` or ``mass`` (the start's).  Never violated by the returned design:
        an infeasible candidate scores -inf; the fixed mass eliminates the thickness
        (or the length).
    model : {'auto', 'linear', 'nonlinear'}
        ``auto``: linear where its documented error at the largest K of the bounds is
        below 1 %, else the rod.
    threads : int or None
        Threads evaluating each generation of the global stage (and the sensitivity
        points) as one batch; None (auto): one per core for the rod, 1 for the linear
        model (measured: threads do not pay there, docs/design.md).  Every answer equals
        the serial one
        bit for bit (the same code runs; docs/design.md, "Batched evaluations"), only
        the wall time changes.

    Returns
    -------
    DeviceDesign
        Optimum, objective at the optimum and at the start, gain, active constraints,
        sensitivity (d objective / d ln x for physical variables, d objective / d b_k for
        coefficients; central differences at the optimum).
    """
    with _one_blas_thread():
        return _design(device, objective, vary, bounds=bounds, constraints=constraints,
                       model=model, n_coefficients=n_coefficients, seed=seed, maxiter=maxiter,
                       popsize=popsize, n_grid=n_grid, rod_segments=rod_segments,
                       progress=progress, threads=threads)


def _design(device, objective, vary, *, bounds, constraints, model, n_coefficients, seed,
            maxiter, popsize, n_grid, rod_segments, progress, threads) -> DeviceDesign:
    from lamsa.core._validate import check_int
    from lamsa.device import Device

    if not isinstance(device, Device):
        raise TypeError(f"device must be a lamsa.Device, got {type(device).__name__}")
    if device.is_array:
        raise ValueError("design needs a device with scalar fields (no arrays)")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if isinstance(vary, str):
        vary = tuple(v.strip() for v in vary.split(",") if v.strip())
    vary = tuple(vary)
    bad = [v for v in vary if v not in VARIABLES]
    if bad or not vary:
        raise ValueError(f"vary: unknown variable(s) {', '.join(bad) or '(none given)'}; "
                         f"allowed: {', '.join(VARIABLES)}")
    if len(set(vary)) != len(vary):
        raise ValueError(f"vary: a variable is named twice in {', '.join(vary)}")
    if device.protocol not in ("exponential", "step"):
        raise ValueError(f"design supports the exponential release (SI eq:latch) only, the "
                         f"device's latch.protocol is {device.protocol!r}")
    bounds = parse_bounds(bounds)
    extra = [k for k in bounds if k not in vary]
    if extra:
        raise ValueError(f"bounds given for {', '.join(extra)}, which is not varied")
    cons = tuple(c if isinstance(c, Constraint) else parse_constraint(c) for c in constraints)
    if len({c.name for c in cons}) != len(cons):
        raise ValueError("each constraint may be given once")
    n_coefficients = check_int("n_coefficients", n_coefficients, minimum=1)
    seed = check_int("seed", seed, minimum=0)
    maxiter = check_int("maxiter", maxiter, minimum=1)
    popsize = check_int("popsize", popsize, minimum=2)
    if maxiter > MAX_MAXITER or popsize > MAX_POPSIZE:
        raise ValueError(f"maxiter must be <= {MAX_MAXITER} and popsize <= {MAX_POPSIZE}")
    rod_segments = check_int("rod_segments", rod_segments, minimum=8)
    threads = None if threads is None else _check_threads(threads)
    prob = _Problem(device, objective, vary, bounds, cons, "linear", n_coefficients,
                    n_grid, rod_segments)
    chosen, reason = _choose_model(model, prob)
    prob.model = chosen
    if threads is None:
        threads = _check_threads(None) if chosen == "nonlinear" else 1
    x0 = prob.x_start()
    start_ans = prob.evaluate(x0, final=True)

    def f_many(xs):
        out = [a["objective"] if a.get("feasible") else -math.inf
               for a in prob.evaluate_many(xs, threads=threads)]
        if progress is not None:
            progress(prob.n_evaluations)
        return out

    def f(x):
        return f_many([x])[0]

    inside = bool(np.all(x0 >= prob.lo) and np.all(x0 <= prob.hi))
    x, fx, _ = optimise(f, list(zip(prob.lo, prob.hi)), prob.cheap_feasible,
                        x_start=x0 if inside else None, seed=seed, maxiter=maxiter,
                        popsize=popsize, batch=f_many)
    if x is None:
        raise ValueError("no feasible design within the bounds and constraints: every "
                         f"candidate violated one (e.g. at the start: "
                         f"{start_ans.get('reason', 'feasible')}); widen the bounds or the "
                         "limits")
    final = prob.evaluate(x, final=True)
    ok = final.get("feasible", False) and prob._check(final, strict=False) is None
    if not ok:  # pragma: no cover - the search kept CONSTRAINT_RTOL of headroom
        raise RuntimeError(f"the optimum violates a constraint when re-solved: "
                           f"{final.get('reason')}")
    # sensitivities by central differences in the search coordinates
    sens = {}
    step = 1e-3
    points = {}
    for i in range(len(prob.names)):
        for sgn in (1, -1):
            xs = x.copy()
            xs[i] += sgn * step
            if prob.lo[i] <= xs[i] <= prob.hi[i] and prob.cheap_feasible(xs):
                points[i, sgn] = xs
    near = dict(zip(points, prob.evaluate_many(list(points.values()), threads=threads)))
    for i, name in enumerate(prob.names):
        vals = []
        for sgn in (1, -1):
            a = near.get((i, sgn), {"feasible": False})
            vals.append(a["objective"] if a.get("feasible") else None)
        if vals[0] is not None and vals[1] is not None:
            s = (vals[0] - vals[1]) / (2 * step)
        elif vals[0] is not None:
            s = (vals[0] - fx) / step
        elif vals[1] is not None:
            s = (fx - vals[1]) / step
        else:
            s = None
        key = f"d_objective_d_ln_{name}" if name in PHYSICAL_VARIABLES else \
            f"d_objective_d_{name}"
        sens[key] = s
    active = []
    for c in prob.constraints:
        if c.name == "mass":
            active.append(f"mass={prob.mass:g} kg (equality: {prob.derived or 'fixed'} follows)")
        elif c.margin(final) < ACTIVE_RTOL:
            active.append(c.text)
    for i, name in enumerate(prob.names):
        span = prob.hi[i] - prob.lo[i]
        for side, bound in (("lower", prob.lo[i]), ("upper", prob.hi[i])):
            if abs(x[i] - bound) <= ACTIVE_RTOL * span:
                active.append(f"{name}: {side} bound")
    fo = final["objective"]
    f0 = start_ans["objective"] if start_ans.get("feasible") else (
        start_ans.get("efficiency_percent" if objective == "efficiency" else "jump_height_m"))
    msg = "optimum re-solved" + (" with the resolution check" if chosen == "linear" else
                                 f" with the rod's error estimate (N = {rod_segments})")
    if not start_ans.get("feasible"):
        msg += f"; the starting device is infeasible ({start_ans.get('reason')})"
    if abs(fo - fx) > 5e-3 * max(abs(fx), 1e-300):
        msg += f"; objective changes from {fx:.6g} to {fo:.6g} when re-solved"
    return DeviceDesign(
        objective=objective, objective_unit="%" if objective == "efficiency" else "m",
        model=chosen, model_reason=reason, vary=vary, variables=tuple(prob.names),
        bounds=dict(prob.bounds_si), constraints=cons,
        start=prob.report(x0), optimum=prob.report(x), objective_start=f0,
        objective_optimum=fo, gain=(fo - f0) if f0 is not None else None,
        active_constraints=tuple(active), sensitivity=sens,
        answer_start={k: v for k, v in start_ans.items() if k != "objective"},
        answer_optimum={k: v for k, v in final.items() if k != "objective"},
        start_device=device, optimal_device=prob.device_of(x),
        n_evaluations=prob.n_evaluations, success=True, message=msg, seed=seed,
        search={"problem": prob, "x": x, "x_start": x0})


# ------------------------------------------------------------------------- figure data
def strip_outline(length: float, thickness: float, radius: float, thickness_profile=(),
                  curvature_profile=(), points: int = 401) -> dict:
    """The unloaded strip to scale [m]: centre line and the two faces of an arch whose
    curvature is kappa0_bar c(s/l) and thickness h_bar t(s/l) (beyond the paper).

    The centre line is the plane curve with tangent angle theta(s) = int kappa ds, chosen
    symmetric about the middle (theta(l/2) = 0, bulging upwards, the paper's arch); the
    faces lie h/2 either side along the normal.  Integrated by the trapezoidal rule on
    ``points`` points (curvature and thickness are smooth: error ~1e-6 l at 401).
    """
    from scipy.integrate import cumulative_trapezoid

    from lamsa.core.shell.profiled import Profile

    prof = Profile(tuple(thickness_profile), tuple(curvature_profile))
    X = np.linspace(0.0, 1.0, points)
    s = X * length
    kappa = prof.c(X) / radius
    theta = cumulative_trapezoid(kappa, s, initial=0.0)
    theta = -(theta - np.interp(0.5 * length, s, theta))  # decreasing: an upward arch
    x = cumulative_trapezoid(np.cos(theta), s, initial=0.0)
    y = cumulative_trapezoid(np.sin(theta), s, initial=0.0)
    x -= 0.5 * x[-1]
    h = thickness * prof.t(X)
    nx, ny = -np.sin(theta), np.cos(theta)
    return {"x": x, "y": y, "upper_x": x + 0.5 * h * nx, "upper_y": y + 0.5 * h * ny,
            "lower_x": x - 0.5 * h * nx, "lower_y": y - 0.5 * h * ny, "thickness": h,
            "s": s}


def _reaction_curve(prob: "_Problem", phys: dict, b, a, ans: dict, points: int = 600) -> dict:
    """R(T) of one design in SI (s, N) up to just past its lift-off."""
    g = prob.groups(phys)
    if prob.model == "linear":
        from lamsa.core.shell.profiled import profiled_release

        rel = profiled_release(g["beta"], g["tau"], g["H"], prob.sign, b, a,
                               n_grid=prob.n_grid)
        T_end = (ans["t_jump_s"] / g["time"] * 1.1) if ans.get("jumped") else 6.0 / math.pi
        T = np.linspace(0.0, T_end, points)
        return {"t_s": T * g["time"], "R_N": rel.reaction_force(T) * g["force"]}
    from lamsa.core.rod import nonlinear_jump

    run = nonlinear_jump(g["K"], g["beta"], g["tau"], g["H"], "exponential",
                         prob.rod_segments, flight=False, thickness=b, curvature=a)
    col = run.SERIES_COLUMNS.index("R0")
    l = g["length"]
    return {"t_s": np.asarray(run.times) * g["time"],
            "R_N": np.asarray(run.series)[:, col] * g["EI"] / l**2}


def design_figure_data(res: DeviceDesign, points: int = RELEASE_CURVE_POINTS) -> dict:
    """Everything the design figure draws (computed here: plotting never computes physics):
    both strips to scale, their R(T), and their objective against the release time over
    the release-time bounds (or a decade either side of each design's release time)."""
    with _one_blas_thread():
        return _figure_data(res, points)


def _figure_data(res: DeviceDesign, points: int) -> dict:
    prob = res.search["problem"]
    out = {"objective": res.objective, "objective_unit": res.objective_unit,
           "model": res.model}
    lo_hi = res.bounds.get("release_time")
    for label, x, ans in (("start", res.search["x_start"], res.answer_start),
                          ("optimum", res.search["x"], res.answer_optimum)):
        phys, b, a = prob.values(x)
        d = {"outline": strip_outline(phys["length"], phys["thickness"], phys["radius"], b, a),
             "release_time_s": phys["release_time"],
             "objective": res.objective_start if label == "start" else res.objective_optimum}
        d["reaction"] = _reaction_curve(prob, phys, b, a, ans)
        t0 = phys["release_time"]
        lo, hi = lo_hi if lo_hi else ((t0 / 10, t0 * 10) if t0 > 0 else (1e-5, 1e-2))
        ts = np.geomspace(lo, hi, points)
        vals = []
        for t in ts:
            p = dict(phys, release_time=float(t))
            try:
                an = prob._answer(p, b, a, final=False)
                vals.append(an["objective"] if an.get("feasible") else math.nan)
            except (ValueError, RuntimeError, ArithmeticError):
                vals.append(math.nan)
        d["release_times_s"] = ts
        d["objective_vs_release_time"] = np.array(vals)
        out[label] = d
    return out
