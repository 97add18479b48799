"""What the explorer's panels show, as plain data: thin calls into the library (no Panel here).

Every number comes from a library function: the jump and its JSON record from the code
behind ``lamsa jump`` (:func:`lamsa.cli._jump.solve` / ``to_record``, so the page and
the command line cannot disagree), R(T), V(T) and Z(X, T) from the modal series
(:mod:`lamsa.core.shell.modal`, :mod:`lamsa.core.shell.protocols`), the phase slice from
:func:`lamsa.sweep.sweep`, the boundary from :func:`lamsa.core.shell.asymptotics.tau_boundary`
(SI eq:tauboundary), the efficiency curve from :func:`lamsa.sweep.efficiency_curve_columns`
with :func:`lamsa.core.shell.efficiency.find_pessimal` and ``predicted_pessimal_taus``
(SI eq:pessimal), the rod from :func:`lamsa.core.rod.nonlinear_jump`.  This module only
validates the fields, picks sampling grids and packages the results (docs/explore.md).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Params", "JumpView", "EfficiencyView", "RodView", "FieldError",
    "parse_beta", "parse_tau", "parse_damping", "parse_modes_field", "parse_curvature",
    "parse_segments", "command_line", "solve_jump", "phase_slice", "boundary_line",
    "efficiency_view", "rod_view", "to_dataset", "netcdf_bytes", "traces_csv", "figure_bytes",
    "PROTOCOLS", "BETA_RANGE", "TAU_RANGE", "MAX_MODES", "PHASE_COARSE", "PHASE_FINE",
    "SEGMENTS_RANGE", "N_FRAMES", "N_X", "N_T", "device_available", "device_view",
    "DEVICE_FIELDS", "CUSTOM_MATERIAL", "check_rod_cost",
]

#: release protocols offered (those of ``lamsa jump --protocol``)
PROTOCOLS = ("exponential", "linear", "cosine")
#: axes of the phase diagram (those of the README's ``lamsa phase`` example)
BETA_RANGE = (0.1, 30.0)
TAU_RANGE = (1e-3, 3.0)
#: largest integer mode count the page accepts (n = 1..N): a jump panel stays interactive
MAX_MODES = 20001
#: resolutions of the phase slice: drawn first, then refined
PHASE_COARSE = 128
PHASE_FINE = 256
#: segments of the non-linear rod (even; the cost grows like N^3)
SEGMENTS_RANGE = (4, 128)
#: the rod's release times in the explorer (an interactive cap inside the library's range,
#: lamsa.core.limits.ROD_TAU_MIN..ROD_TAU_MAX: outside, a run costs ~1/tau or ~tau)
ROD_TAU_RANGE = (1e-3, 10.0)
#: samples of the jump panel: R(T) and V(T) times, shape frames, shape points
N_T = 600
N_FRAMES = 61
N_X = 101
#: rigorous tolerance of the drawn R(T), V(T) relative to max(|R0|, 1/(2 beta)) (a pixel ~3e-3)
DRAW_RTOL = 1e-4
#: modes used for the drawn shape: its coefficients fall like n^-4 (tail < 1e-9 here)
SHAPE_MODES = 201


class FieldError(ValueError):
    """A bad value typed into one field: ``field`` names it, the message says what is allowed."""

    def __init__(self, name: str, message: str):
        super().__init__(message)
        self.field = name


def _cli(name: str, parse, text):
    """Parse ``text`` with the argparse type of the CLI flag (the same ranges as
    ``lamsa jump`` / ``lamsa nonlinear``, docs/limits.md), as a FieldError naming ``name``."""
    try:
        return parse(str(text).strip())
    except argparse.ArgumentTypeError as exc:
        raise FieldError(name, f"{name}: {exc}") from None


def parse_beta(text) -> float:
    """beta, the range of ``lamsa jump --beta`` (SI eq:groups)."""
    from lamsa.cli._jump import BETA

    return _cli("beta", BETA, text)


def parse_tau(text) -> float:
    """tau: 0 (instantaneous release) or the range of ``lamsa jump --tau``."""
    from lamsa.cli._jump import TAU

    return _cli("tau", TAU, text)


def parse_damping(text) -> float:
    """H, the range of ``lamsa jump --damping``."""
    from lamsa.cli._jump import DAMPING

    return _cli("H", DAMPING, text)


def parse_modes_field(text):
    """'converged' | 'paper' | an integer 1..MAX_MODES (the explorer's cap, below the CLI's)."""
    from lamsa.cli._common import modes_type

    return _cli("modes", modes_type(MAX_MODES), text)


def parse_curvature(text) -> float:
    """K = l |kappa0| of the rod, the range of ``lamsa nonlinear --curvature``."""
    from lamsa.cli import _limits as L
    from lamsa.cli._common import real

    return _cli("K", real(L.K_MIN, L.ROD_K_MAX, hi_open=True), text)


def parse_segments(text) -> int:
    """Even number of rod segments in SEGMENTS_RANGE (the explorer's cap, below the CLI's)."""
    from lamsa.cli._common import count

    return _cli("N", count(*SEGMENTS_RANGE, even=True), text)


def check_rod_tau(tau: float, protocol: str) -> None:
    """The explorer's release-time range of the rod (ROD_TAU_RANGE)."""
    lo, hi = ROD_TAU_RANGE
    if not (lo <= tau <= hi):
        raise FieldError("K", f"the rod needs tau in [{lo:g}, {hi:g}] "
                              f"(docs/limits.md); tau = {tau:g} here")


def check_rod_cost(n_segments: int, tau: float) -> float:
    """The rod run's modelled cost (:func:`lamsa.core.rod_cost.run_cost`: the contact phase
    to t_max = 5 + 20 tau, no error estimate, the two flight steps of :func:`rod_view`
    neglected) against ``lamsa nonlinear``'s default ``--max-cost``
    (ROD_RUN_COST_MAX_S): a larger run is refused naming N (docs/limits.md).  N = 128 at
    tau = 10 is modelled at 572 s; N <= 64 is admitted over the whole ROD_TAU_RANGE.
    Beyond the paper."""
    from lamsa.cli._limits import ROD_RUN_COST_MAX_S
    from lamsa.core.rod_cost import run_cost

    est = run_cost(int(n_segments), float(tau), flight=False)
    if est > ROD_RUN_COST_MAX_S:
        raise FieldError("N", f"N = {int(n_segments)} at tau = {tau:g}: the run is estimated at "
                              f"up to {est:.3g} s of computing (no lift-off before t_max), "
                              f"over the limit {ROD_RUN_COST_MAX_S:g} s (lamsa nonlinear's "
                              f"--max-cost, docs/limits.md); use fewer segments or a smaller "
                              f"tau")
    return est


@dataclass(frozen=True)
class Params:
    """The state of the controls (validated)."""

    beta: float = 10.0
    tau: float = 0.01
    H: float = 0.1
    sign: int = -1
    protocol: str = "exponential"
    modes: object = "converged"

    def __post_init__(self):
        if self.sign not in (-1, 1):
            raise FieldError("sign", f"curvature sign: -1 or 1, got {self.sign!r}")
        if self.protocol not in PROTOCOLS:
            raise FieldError("protocol", f"protocol: one of {', '.join(PROTOCOLS)}, "
                                         f"got {self.protocol!r}")

    def namespace(self) -> argparse.Namespace:
        """The parsed arguments of the equivalent ``lamsa jump`` call."""
        return argparse.Namespace(beta=self.beta, tau=self.tau, damping=self.H,
                                  curvature_sign=self.sign, modes=self.modes,
                                  protocol=self.protocol, rtol=None, json=True,
                                  thickness_profile=(), curvature_profile=())  # uniform strip


def command_line(p: Params) -> str:
    """The ``lamsa jump`` command that prints the numbers panel (floats in round-trip form)."""
    parts = ["lamsa", "jump", "--beta", repr(float(p.beta)), "--tau", repr(float(p.tau)),
             "--damping", repr(float(p.H))]
    if p.sign != -1:
        parts += ["--curvature-sign", str(p.sign)]
    if p.protocol != "exponential":
        parts += ["--protocol", p.protocol]
    if p.modes != "converged":
        parts += ["--modes", str(p.modes)]
    return " ".join(parts + ["--json"])


@dataclass
class JumpView:
    """One jump as the panels draw it."""

    params: Params
    record: dict  # exactly the keys and values of ``lamsa jump --json`` (NaN -> None)
    T: np.ndarray  # times of R and V, 0..t_end
    R: np.ndarray
    V: np.ndarray
    frame_T: np.ndarray  # times of the shape frames, 0..T_jump (or t_end)
    X: np.ndarray
    Z: np.ndarray  # (len(frame_T), len(X))
    t_end: float
    seconds: float = 0.0

    @property
    def jumped(self) -> bool:
        return bool(self.record["jumped"])

    @property
    def t_jump(self) -> float:
        t = self.record["t_jump"]
        return math.nan if t is None else float(t)


def solve_jump(p: Params) -> JumpView:
    """The jump panel and the numbers panel for ``p`` (``lamsa jump`` plus the sampled traces)."""
    import time

    from lamsa.cli._common import to_jsonable
    from lamsa.cli._jump import solve, to_record

    t0 = time.perf_counter()
    res, paper = solve(p.namespace())
    record = to_jsonable(to_record(res, paper, p.protocol))
    w1 = math.sqrt(max(math.pi**4 - 0.25 * p.H**2, 0.0))
    period = 2 * math.pi / w1 if w1 > 0 else 2.0 / math.pi
    t_end = 1.05 * res.t_jump if res.jumped else 3.0 * period
    T = np.linspace(0.0, t_end, N_T)
    if res.jumped:  # the lift-off sample itself, so the curve passes through (T_jump, 0)
        T = np.unique(np.append(T, res.t_jump))
    X = np.linspace(0.0, 1.0, N_X)
    frame_T = np.linspace(0.0, res.t_jump if res.jumped else t_end, N_FRAMES)
    n_shape = min(res.n_modes, SHAPE_MODES)
    if p.protocol == "exponential":
        from lamsa.core.shell.modal import ModalSeries, ShellParameters

        sp = ShellParameters(p.beta, p.tau, p.H, p.sign)
        if p.tau == 0:  # the instantaneous release uses the filtered series of jump()
            from lamsa.core.shell.jump import TAU0_FILTER

            series = ModalSeries(sp, res.n_modes, filter_order=TAU0_FILTER)
        else:  # drawn to DRAW_RTOL of the reaction scale (far below a pixel), at most as solved
            from lamsa.core.shell.modal import modes_for_tolerance

            n_draw = modes_for_tolerance(sp, DRAW_RTOL * max(abs(sp.R0), sp.R_inf))
            series = ModalSeries(sp, min(res.n_modes, n_draw))
        R, V = series.reaction_force(T), series.com_velocity(T)
        Z = ModalSeries(sp, n_shape).shape(X, frame_T)
    else:
        from lamsa.core.shell.protocols import (
            com_velocity_protocol,
            reaction_force_protocol,
            shape_protocol,
        )

        args = (p.beta, p.tau, p.H, p.protocol, p.sign)
        R = reaction_force_protocol(T, *args, modes=res.n_modes)
        V = com_velocity_protocol(T, *args, modes=res.n_modes)
        Z = shape_protocol(X, frame_T, *args, modes=n_shape)
    return JumpView(p, record, T, np.asarray(R), np.asarray(V), frame_T, X, np.asarray(Z),
                    float(t_end), time.perf_counter() - t0)


# ----------------------------------------------------------------------------- phase slice
def phase_axes(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Log-spaced beta and tau axes of an n x n slice."""
    return np.geomspace(*BETA_RANGE, n), np.geomspace(*TAU_RANGE, n)


def phase_slice(H: float, sign: int = -1, modes="converged", n: int = PHASE_COARSE):
    """The (beta, tau) slice at damping H: :func:`lamsa.sweep.sweep`, one H (SI "Phase diagram")."""
    from lamsa.sweep import sweep

    if not 2 <= int(n) <= 1024:
        raise ValueError(f"phase resolution: 2..1024, got {n}")
    beta, tau = phase_axes(int(n))
    return sweep(beta, tau, [float(H)], sign=sign, modes=modes, progress=False)


def boundary_line(n: int = 64) -> tuple[np.ndarray, np.ndarray]:
    """The asymptotic boundary tau = 24 beta/pi^3 (SI eq:tauboundary) inside the drawn axes."""
    from lamsa.core.shell.asymptotics import tau_boundary

    beta = np.geomspace(*BETA_RANGE, n)
    tau = tau_boundary(beta)
    keep = (tau >= TAU_RANGE[0]) & (tau <= TAU_RANGE[1])
    return beta[keep], tau[keep]


# ----------------------------------------------------------------------------- efficiency
@dataclass
class EfficiencyView:
    """Efficiency against tau at the current beta, H with the pessimal releases."""

    beta: float
    H: float
    sign: int
    tau: np.ndarray
    efficiency_percent: np.ndarray
    t_jump: np.ndarray
    jumped: np.ndarray
    found: list  # (tau, efficiency) of the local minima found on the curve
    predicted: list  # tau predicted by the re-derived SI eq:pessimal
    line_tau: np.ndarray = None  # the curve with NaN breaks at its discontinuities
    line_eff: np.ndarray = None
    message: str = ""


def efficiency_view(beta: float, H: float, sign: int = -1, modes="converged",
                    n_initial: int = 60, max_evaluations: int = 1500) -> EfficiencyView:
    """Efficiency vs tau over TAU_RANGE (refined adaptively) with found and predicted minima."""
    from lamsa.core.shell.efficiency import find_pessimal, predicted_pessimal_taus
    from lamsa.plotting.efficiency import curve_xy
    from lamsa.sweep import efficiency_curve_columns

    c = efficiency_curve_columns(beta, H, np.geomspace(*TAU_RANGE, n_initial), sign=sign,
                                 modes=modes, max_evaluations=max_evaluations)
    found = [(m.tau, m.efficiency_percent) for m in find_pessimal(c)]
    predicted = []
    jumped = c.tau[c.jumped]
    if jumped.size and H < 2 * math.pi**2:  # as ``lamsa efficiency``: under-damped fundamental
        tmax = float(jumped.max())
        nxt = c.tau[c.tau > tmax]
        if nxt.size:
            tmax = float(nxt.min())
        try:
            predicted = [t for t in predicted_pessimal_taus(beta, H, tmax, sign=sign)
                         if c.tau.min() <= t <= c.tau.max()]
        except ValueError:
            predicted = []
    lx, ly = curve_xy(c)
    return EfficiencyView(beta, H, sign, c.tau, c.efficiency_percent, c.t_jump, c.jumped,
                          found, predicted, lx, ly, c.message if c.status else "")


# ----------------------------------------------------------------------------- the rod
@dataclass
class RodView:
    """The non-linear rod against the linear shell: shapes in the linear units (Z = z/K)."""

    K: float
    n_segments: int
    record: dict  # ``lamsa nonlinear --json`` keys
    latched_x: np.ndarray
    latched_Z: np.ndarray
    liftoff_x: np.ndarray
    liftoff_Z: np.ndarray
    linear_X: np.ndarray
    linear_Z0: np.ndarray
    linear_Z_liftoff: np.ndarray
    linear: dict = field(default_factory=dict)


def rod_view(K: float, view: JumpView, n_segments: int = 32) -> RodView:
    """Run :func:`lamsa.core.rod.nonlinear_jump` at the current point; compare with ``view``."""
    from lamsa.cli._common import to_jsonable
    from lamsa.core.rod import default_time_step, nonlinear_jump
    from lamsa.core.shell.statics import static_shape

    p = view.params
    if p.sign != -1:
        raise FieldError("K", "the non-linear rod is the arch of the paper: curvature sign -1 only")
    check_rod_tau(p.tau, p.protocol)
    check_rod_cost(n_segments, p.tau)
    dt = default_time_step(n_segments, p.tau)
    # the first flight frame is the state at lift-off; no flight to the apex is integrated
    r = nonlinear_jump(K, p.beta, p.tau, p.H, protocol=p.protocol, n_segments=n_segments,
                       flight=True, t_flight_max=2 * dt, frame_every=1 << 30)
    st = r.latched
    X = view.X
    if r.jumped and len(r.frames):
        fx, fz = r.frames[-1][0], r.frames[-1][1] / K
    else:
        fx, fz = np.array([]), np.array([])
    lin_lift = view.Z[-1] if view.jumped else np.full_like(X, np.nan)
    return RodView(K, n_segments, to_jsonable(r.to_dict()), st.x, st.z / K, fx, fz, X,
                   static_shape(X, p.beta, p.sign), lin_lift,
                   {"t_jump": view.record["t_jump"],
                    "efficiency_percent": view.record["efficiency_percent"]})


# ----------------------------------------------------------------------------- downloads
def to_dataset(view: JumpView, phase=None, eff: EfficiencyView | None = None):
    """Everything on the page as one xarray.Dataset (attrs: the numbers panel as JSON)."""
    import xarray as xr

    ds = xr.Dataset(
        {
            "R": (("T",), view.R, {"description": "end reaction R(T) (SI eq:R)"}),
            "V": (("T",), view.V, {"description": "centre-of-mass velocity V(T)"}),
            "Z": (("frame_T", "X"), view.Z, {"description": "shape Z(X, T) (SI eq:Z)"}),
        },
        coords={"T": view.T, "frame_T": view.frame_T, "X": view.X},
        attrs={"title": "lamsa explore: current point",
               "command": command_line(view.params),
               "jump_json": json.dumps(view.record)},
    )
    if phase is not None:
        sl = phase.isel(damping=0)
        for v in ("jumped", "t_jump", "t_jump_over_T1", "efficiency_percent", "certified"):
            ds[f"phase_{v}"] = (("phase_beta", "phase_tau"), sl[v].values.astype(
                np.int8 if sl[v].dtype == bool else float))
        ds = ds.assign_coords(phase_beta=sl["beta"].values, phase_tau=sl["tau"].values)
        ds.attrs["phase_damping"] = float(sl["damping"].values)
    if eff is not None:
        ds["efficiency_curve"] = (("eff_tau",), eff.efficiency_percent)
        ds["efficiency_t_jump"] = (("eff_tau",), eff.t_jump)
        ds = ds.assign_coords(eff_tau=eff.tau)
        ds.attrs["pessimal_tau_found"] = json.dumps([t for t, _ in eff.found])
        ds.attrs["pessimal_tau_predicted"] = json.dumps(list(eff.predicted))
    return ds


def netcdf_bytes(ds) -> bytes:
    """The dataset as netCDF-4 bytes (through a temporary file)."""
    fd, path = tempfile.mkstemp(suffix=".nc")
    os.close(fd)
    try:
        ds.to_netcdf(path)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.remove(path)


def traces_csv(view: JumpView) -> str:
    """T, R(T), V(T) as CSV, the command line as a comment."""
    buf = io.StringIO()
    buf.write(f"# {command_line(view.params)}\n")
    buf.write("T,R,V\n")
    for t, r, v in zip(view.T, view.R, view.V):
        buf.write(f"{float(t)!r},{float(r)!r},{float(v)!r}\n")
    return buf.getvalue()


def figure_bytes(view: JumpView, phase=None, eff: EfficiencyView | None = None,
                 fmt: str = "png") -> bytes:
    """The page's panels as one matplotlib figure (PNG or SVG)."""
    if fmt not in ("png", "svg"):
        raise ValueError(f"figure format: png or svg, got {fmt!r}")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lamsa.plotting.explorer import plot_summary

    sl = None
    if phase is not None:
        s = phase.isel(damping=0)
        sl = (s["beta"].values, s["tau"].values, s["t_jump"].values)
    bl = boundary_line()
    fig, _ = plot_summary(
        view.T, view.R, view.V, view.X, view.Z, view.frame_T,
        t_jump=view.t_jump if view.jumped else None,
        point=(view.params.beta, view.params.tau), phase=sl, boundary=bl,
        efficiency=None if eff is None else (eff.line_tau, eff.line_eff,
                                             [t for t, _ in eff.found]),
        title=command_line(view.params))
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=110)
    plt.close(fig)
    return buf.getvalue()


# ----------------------------------------------------------------------------- a device (SI)
#: the device panel's fields (key of lamsa.Device, label, default: examples/pet_strip.toml)
DEVICE_FIELDS = (
    ("length", "length", "5 cm"),
    ("width", "width", "1 cm"),
    ("thickness", "thickness", "0.25 mm"),
    ("radius_of_curvature", "radius of curvature", "30 cm"),
    ("release_time", "release time", "1 ms"),
    ("modulus", "modulus (empty: material's)", ""),
    ("density", "density (empty: material's)", ""),
)
CUSTOM_MATERIAL = "(modulus and density given)"


def device_available() -> bool:
    """Whether the device layer (``lamsa.device``) is installed."""
    import importlib.util

    return importlib.util.find_spec("lamsa.device") is not None


def _si(v, unit: str, fmt: str = ".4g") -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else \
        f"{float(v):{fmt}} {unit}"


def device_view(fields: dict, H: float, protocol: str = "exponential") -> dict:
    """A strip in SI units -> its groups and the linear model's answers in SI units.

    :class:`lamsa.device.Device` (docs/device.md) from the panel's strings (empty ones left
    out; ``material`` CUSTOM_MATERIAL means modulus and density are given), damping H and
    the release protocol; :meth:`~lamsa.device.Device.predict` with the linear model.
    Raises :class:`lamsa.device.DeviceError` (a ValueError) naming the bad field.
    """
    from lamsa.device import Device

    kw = {k: v.strip() for k, v in fields.items() if isinstance(v, str) and v.strip()}
    if kw.get("material") == CUSTOM_MATERIAL:
        kw.pop("material")
    d = Device(**kw, damping=float(H), protocol=protocol)
    g = d.groups()
    pr = d.predict(model="linear")
    rows = [
        ("β, τ, H, K", f"{g['beta']:.6g}, {g['tau']:.6g}, {g['damping']:.4g}, "
                       f"{g['curvature_length']:.4g}"),
        ("jumps", "yes" if pr.jumped else "no"),
        ("lift-off time", _si(None if pr.t_jump_s is None else 1e3 * pr.t_jump_s, "ms")),
        ("take-off velocity", _si(pr.takeoff_velocity_m_s, "m/s")),
        ("jump height", _si(1e3 * pr.jump_height_m, "mm")),
        ("efficiency", _si(pr.efficiency_percent, "%")),
        ("stored energy", _si(1e3 * pr.stored_energy_J, "mJ")),
        ("latch force", _si(pr.latch_force_N, "N")),
        ("peak power", _si(None if pr.peak_power_W is None else 1e3 * pr.peak_power_W, "mW")),
    ] + [("warning", w) for w in pr.warnings]
    return {"groups": {k: float(v) for k, v in g.items()}, "rows": rows,
            "prediction": pr.to_dict()}
