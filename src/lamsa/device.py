"""A physical LaMSA device: SI inputs (TOML, pint) -> groups, scales, model choice, SI answers.

Beyond the paper (the paper works in its dimensionless groups throughout); derivations in
docs/device.md.  A :class:`Device` is a strip of length l, width w and thickness h with
natural curvature kappa0 (an arch, the paper's sign -1), modulus E and density rho,
released by a latch over t_u with one of the protocols of :mod:`lamsa.core.release`,
under gravity g and a drag.  The conventions are fixed (issue 19)::

    EI = E w h^3/12,  mu = rho w h,  beta = EI kappa0/(mu g l^2),  t0 = (mu l^4/EI)^(1/2),
    tau = t_u/t0,     H = 2 eta l^2/(EI mu)^(1/2),   K = l kappa0,

(main text eq:groups with the strip's section I = w h^3/12, A = w h); lengths of the
linear model are in units of kappa0 l^2, velocities kappa0 l^2/t0, forces EI kappa0/l,
energies EI kappa0^2 l, powers EI kappa0^2 l/t0.  The damping may be given as H, as the
drag coefficient eta [N s/m^2] or as the amplitude decay rate lambda [1/s] of the free
strip's vibration, H = 2 lambda t0 (the convention of :mod:`lamsa.fitting`).  The
curvature may be given as kappa0, as a radius 1/kappa0 or as the rise of the unloaded
arch (a circular arc of arc length l: rise = (1 - cos(K/2))/kappa0).

Scalar conversions go through :mod:`lamsa.units` (one function per scale); array-valued
devices (numpy arrays or array quantities, e.g. Monte Carlo samples) use the vectorised
:func:`groups_si`, tested to agree with it.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pint

from lamsa.units import (
    Q_,
    CrossSection,
    bending_stiffness,
    curvature_length,
    damping_number,
    elastogravity_number,
    energy_scale,
    force_scale,
    height_scale,
    mass_per_length,
    time_scale,
    unlatching_time_number,
)

__all__ = ["Device", "DeviceError", "Prediction", "FIELDS", "parse_quantity", "groups_si",
           "rectangle_section", "curvature_from_rise", "linear_theory_error",
           "LINEAR_ERROR_TABLE", "AUTO_TOLERANCE_PERCENT", "MAX_SAMPLES", "PROFILE_KEYS"]

#: curvature sign of every device: the paper's arch (kappa0 < 0, bulging upwards)
SIGN = -1
#: largest Monte Carlo sample count (``samples``): 1e5 linear samples take ~3 min on one
#: core and hold ~20 arrays of 8e5 bytes; beyond that the quantiles do not improve usefully
MAX_SAMPLES = 100_000
#: ``auto`` uses the linear model where its documented error is below this [%]
AUTO_TOLERANCE_PERCENT = 1.0

#: Measured deviation of the non-linear rod from the linear theory (worst of efficiency and
#: T_jump over tau = 0.01, 0.05, 0.2, beta = 10, H = 0), in % -- the table of
#: docs/nonlinear.md "Where the linear theory of the paper can be trusted".
LINEAR_ERROR_TABLE = ((0.3, 0.4), (1.0, 4.2), (2.0, 18.0), (3.0, 32.0), (4.0, 43.0))

#: largest K whose unloaded arch a rise can describe: the rise (1 - cos(K/2)) l/K of a
#: circular arc of arc length l is largest at K/4 = tan(K/4) ... (2v = tan v, v = K/4)
_K_RISE_MAX = 4.0 * 1.1655611852072113


class DeviceError(ValueError):
    """A bad device description (message names the field and what is allowed)."""


@dataclass(frozen=True)
class _Field:
    section: str
    unit: str | None  # None: a name (material, protocol)
    minimum: str  # 'positive' | 'nonnegative' | 'name'
    what: str
    example: str


FIELDS: dict[str, _Field] = {
    "length": _Field("strip", "m", "positive", "a length", "5 cm"),
    "width": _Field("strip", "m", "positive", "a length", "1 cm"),
    "thickness": _Field("strip", "m", "positive", "a length", "0.25 mm"),
    "radius_of_curvature": _Field("strip", "m", "positive", "a length", "10 cm"),
    "curvature": _Field("strip", "1/m", "positive", "an inverse length", "10 1/m"),
    "rise": _Field("strip", "m", "positive", "a length", "5 mm"),
    "material": _Field("strip", None, "name", "a material name", "PET"),
    "modulus": _Field("strip", "Pa", "positive", "a pressure", "4 GPa"),
    "density": _Field("strip", "kg/m^3", "positive", "a density", "1380 kg/m^3"),
    "release_time": _Field("latch", "s", "nonnegative", "a time", "1 ms"),
    "protocol": _Field("latch", None, "name", "a protocol name", "exponential"),
    # the latch as a mechanism (docs/latch.md; used by Device.latch_mechanism only)
    "mechanism": _Field("latch", None, "name", "a latch geometry name", "parabolic"),
    "latch_mass": _Field("latch", "kg", "positive", "a mass", "0.5 g"),
    "friction": _Field("latch", "", "nonnegative", "a dimensionless number", "0.1"),
    "motor_force": _Field("latch", "N", "nonnegative", "a force", "20 mN"),
    "motor_speed": _Field("latch", "m/s", "positive", "a speed", "0.5 m/s"),
    "latch_speed": _Field("latch", "m/s", "nonnegative", "a speed", "0.5 m/s"),
    "latch_radius": _Field("latch", "m", "positive", "a length", "1 mm"),
    "runway": _Field("latch", "m", "nonnegative", "a length", "0 mm"),
    "latch_width": _Field("latch", "m", "positive", "a length", "1 mm"),
    "contact_start": _Field("latch", "m", "nonnegative", "a length", "0 mm"),
    "gravity": _Field("environment", "m/s^2", "positive", "an acceleration", "9.81 m/s^2"),
    "damping": _Field("environment", "", "nonnegative", "a dimensionless number", "0.1"),
    "drag_coefficient": _Field("environment", "N s/m^2", "nonnegative",
                               "a drag per length (force x time / area)", "0.05 N s/m^2"),
    "decay_rate": _Field("environment", "1/s", "nonnegative", "a rate", "3 1/s"),
}
CURVATURE_FIELDS = ("radius_of_curvature", "curvature", "rise")
DAMPING_FIELDS = ("damping", "drag_coefficient", "decay_rate")
REQUIRED = ("length", "width", "thickness", "release_time")
DEFAULT_GRAVITY = "9.81 m/s^2"

_PM = re.compile(r"^\s*\(?\s*([-+]?[0-9.]+(?:[eE][-+]?\d+)?|[-+]?inf|nan)\s*(?:±|\+/-|\+-)\s*"
                 r"([-+]?[0-9.]+(?:[eE][-+]?\d+)?|[-+]?inf|nan)\s*\)?\s*(.*)$", re.IGNORECASE)


def _where(name: str) -> str:
    return f"{FIELDS[name].section}.{name}"


def parse_quantity(name: str, value):
    """``value`` of field ``name`` -> (nominal, std or None) as pint quantities in SI units.

    Accepts a string with units ("5 cm", "4 ± 0.3 GPa", "4 +/- 0.3 GPa"), a pint quantity
    (scalar or array), or a plain number / numpy array taken to be SI.  Raises
    :class:`DeviceError` naming the field for a wrong dimension, a negative or
    non-finite value, or a malformed string.
    """
    f = FIELDS[name]
    where = _where(name)
    std = None
    if isinstance(value, str):
        text = value.strip()
        m = _PM.match(text)
        try:
            if m:
                unit = m.group(3).strip() or "dimensionless"
                nominal = Q_(float(m.group(1)), unit)
                std = Q_(float(m.group(2)), unit)
            else:
                nominal = Q_(text)
        except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError,
                ValueError, TypeError, AttributeError, AssertionError) as exc:
            raise DeviceError(f"{where}: cannot read {value!r} as {f.what} "
                              f"(e.g. {f.example!r}): {exc}") from None
        if not isinstance(nominal, pint.Quantity):
            nominal = Q_(float(nominal), "dimensionless")
    elif isinstance(value, pint.Quantity):
        nominal = value
    elif isinstance(value, bool) or value is None:
        raise DeviceError(f"{where} must be {f.what} (e.g. {f.example!r}), got {value!r}")
    else:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise DeviceError(f"{where} must be {f.what} (e.g. {f.example!r}), "
                              f"got {value!r}") from None
        nominal = Q_(arr if arr.ndim else float(arr), f.unit)
    out = []
    for q, label in ((nominal, "value"), (std, "uncertainty")):
        if q is None:
            out.append(None)
            continue
        try:
            q = q.to(f.unit)
        except pint.DimensionalityError:
            raise DeviceError(f"{where}: {value!r} has units of {q.units:~P}, "
                              f"but {name} must be {f.what} (e.g. {f.example!r})") from None
        mag = np.asarray(q.magnitude, dtype=float)
        if not np.all(np.isfinite(mag)):
            raise DeviceError(f"{where}: the {label} must be finite, got {value!r}")
        if label == "uncertainty" and np.any(mag < 0):
            raise DeviceError(f"{where}: the uncertainty must be >= 0, got {value!r}")
        if label == "value":
            if f.minimum == "positive" and np.any(mag <= 0):
                raise DeviceError(f"{where} must be > 0 (allowed range: (0, inf)), "
                                  f"got {value!r}")
            if f.minimum == "nonnegative" and np.any(mag < 0):
                raise DeviceError(f"{where} must be >= 0 (allowed range: [0, inf)), "
                                  f"got {value!r}")
        out.append(q)
    return out[0], out[1]


def rectangle_section(width, thickness) -> CrossSection:
    """Rectangle w x h: I = w h^3/12, A = w h (absolute, not per width; beyond the paper's
    per-width plate, same I/A ratio, so beta and tau are the plate's)."""
    w, h = Q_(width).to("m"), Q_(thickness).to("m")
    return CrossSection("rectangle", (w * h**3 / 12).to("m^4"), (w * h).to("m^2"), False)


def curvature_from_rise(rise, length):
    """kappa0 [1/m] of the circular arc of arc length ``length`` [m] whose rise is ``rise`` [m].

    Solves rise = (1 - cos(K/2))/kappa0 with K = l kappa0 on the branch 0 < K < 4.662
    (the rise is largest there, 0.3623 l; docs/device.md).  Small K: kappa0 = 8 rise/l^2.
    Floats or arrays in SI; raises ValueError for a rise >= the largest possible.
    """
    from scipy.optimize import brentq

    r = np.asarray(rise, dtype=float)
    l = np.broadcast_to(np.asarray(length, dtype=float), r.shape)
    ratio = r / l
    top = (1.0 - math.cos(_K_RISE_MAX / 2)) / _K_RISE_MAX
    if np.any(ratio >= top):
        raise DeviceError(f"strip.rise must be below {top:.4f} x length (the highest circular "
                          f"arc of that length), got rise/length = {float(np.max(ratio)):.4g}")

    def solve(q):
        # (1 - cos(K/2))/K = q, increasing on (0, K_max); the series starts K/8
        return brentq(lambda K: (2.0 * math.sin(K / 4) ** 2) / K - q, 1e-300, _K_RISE_MAX,
                      xtol=1e-15, rtol=4 * np.finfo(float).eps)

    K = np.vectorize(solve, otypes=[float])(ratio)
    out = K / l
    return float(out) if out.ndim == 0 else out


def groups_si(*, length, width, thickness, curvature, modulus, density, release_time,
              gravity, damping_kind: str, damping_value):
    """The groups and scales from SI floats or numpy arrays (vectorised; issue 19 conventions).

    Returns a dict with EI, mu, t0, beta, tau, H, K and the scales (time, height,
    velocity, force, energy, power, mass); every entry broadcasts over the inputs.
    """
    l, w, h = map(np.asarray, (length, width, thickness))
    k, E, rho = map(np.asarray, (curvature, modulus, density))
    t_u, g, d = map(np.asarray, (release_time, gravity, damping_value))
    EI = E * w * h**3 / 12.0
    mu = rho * w * h
    t0 = np.sqrt(mu * l**4 / EI)
    if damping_kind == "damping":
        H = d * np.ones_like(t0)
    elif damping_kind == "drag_coefficient":
        H = 2.0 * d * l**2 / np.sqrt(EI * mu)
    elif damping_kind == "decay_rate":
        H = 2.0 * d * t0
    else:
        raise ValueError(f"unknown damping kind {damping_kind!r}")
    return {
        "EI": EI, "mu": mu, "t0": t0,
        "beta": EI * k / (mu * g * l**2), "tau": t_u / t0, "H": H, "K": l * k,
        "time": t0, "height": k * l**2, "velocity": k * l**2 / t0, "force": EI * k / l,
        "energy": EI * k**2 * l, "power": EI * k**2 * l / t0, "mass": mu * l, "length": l,
        "gravity": g,
    }


def linear_theory_error(K) -> float:
    """Documented relative error [%] of the linear theory at curvature-length K.

    Beyond the paper: log-log interpolation of :data:`LINEAR_ERROR_TABLE` (measured in
    docs/nonlinear.md); below its first entry the K^2 law the tests established, above its
    last one the last slope.  An estimate of the model error, not a bound.
    """
    K = float(K)
    ks = np.log([k for k, _ in LINEAR_ERROR_TABLE])
    es = np.log([e for _, e in LINEAR_ERROR_TABLE])
    if K <= 0:
        return 0.0
    x = math.log(K)
    if x <= ks[0]:
        return float(math.exp(es[0] + 2.0 * (x - ks[0])))
    if x >= ks[-1]:
        slope = (es[-1] - es[-2]) / (ks[-1] - ks[-2])
        return float(math.exp(es[-1] + slope * (x - ks[-1])))
    return float(math.exp(np.interp(x, ks, es)))


def _read_toml(path) -> dict:
    p = Path(path)
    try:
        text = p.read_bytes()
    except OSError as exc:
        raise DeviceError(f"cannot read device file {str(p)!r}: {exc.strerror}") from None
    try:
        data = tomllib.loads(text.decode("utf-8"))
    except UnicodeDecodeError:
        raise DeviceError(f"device file {str(p)!r} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise DeviceError(f"device file {str(p)!r} is not valid TOML: {exc}") from None
    flat = {}
    sections = {"strip", "latch", "environment", "profile"}
    for sec, table in data.items():
        if sec not in sections:
            raise DeviceError(f"{p.name}: unknown section [{sec}]; allowed: [strip], [latch], "
                              f"[environment], [profile]")
        if not isinstance(table, dict):
            raise DeviceError(f"{p.name}: {sec} must be a table [{sec}]")
        if sec == "profile":
            flat.update(_read_profile_section(table, p))
            continue
        for key, value in table.items():
            if key not in FIELDS:
                known = ", ".join(k for k, f in FIELDS.items() if f.section == sec)
                raise DeviceError(f"{p.name}: unknown field {sec}.{key}; allowed in [{sec}]: "
                                  f"{known}")
            if FIELDS[key].section != sec:
                raise DeviceError(f"{p.name}: {key} belongs in [{FIELDS[key].section}], "
                                  f"not [{sec}]")
            if FIELDS[key].unit not in (None, "") and not isinstance(value, str):
                raise DeviceError(f"{_where(key)} must be a string with units, e.g. "
                                  f"{FIELDS[key].example!r}, got {value!r}")
            flat[key] = value
    return flat


#: keys of the ``[profile]`` section (docs/device.md, docs/profiled.md)
PROFILE_KEYS = ("thickness", "curvature", "coefficients")
#: most rows of a tabulated profile (CSV) read: ample for any measured profile; bounds the
#: memory and the time of the projection
MAX_PROFILE_ROWS = 100_000
#: cosine coefficients a tabulated profile is projected on by default
DEFAULT_TABLE_COEFFICIENTS = 8


def _read_profile_table(path: Path, where: str, n_coefficients: int) -> tuple:
    """Cosine coefficients of a tabulated ``X, value`` CSV profile (normalised to mean 1)."""
    from lamsa.core.shell.profiled import profile_from_table

    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise DeviceError(f"{where}: cannot read the profile table {str(path)!r}: "
                          f"{getattr(exc, 'strerror', None) or exc}") from None
    X, v = [], []
    first = True
    for i, line in enumerate(lines, start=1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        parts = [q.strip() for q in text.split(",")]
        try:
            if len(parts) != 2:
                raise ValueError
            x, y = float(parts[0]), float(parts[1])
        except ValueError:
            if first:  # the first non-empty line may be a header ("X, thickness")
                first = False
                continue
            raise DeviceError(f"{where}: line {i} of {path.name} must be two numbers "
                              f"'X, value', got {line.strip()!r}") from None
        first = False
        X.append(x)
        v.append(y)
        if len(X) > MAX_PROFILE_ROWS:
            raise DeviceError(f"{where}: {path.name} has more than {MAX_PROFILE_ROWS} rows")
    try:
        return profile_from_table(X, v, name=f"{where} ({path.name})",
                                  n_coefficients=n_coefficients)
    except ValueError as exc:
        raise DeviceError(str(exc)) from None


def _read_profile_section(table: dict, path: Path) -> dict:
    """``[profile]`` -> {"thickness_profile": (...), "curvature_profile": (...)}."""
    for key in table:
        if key not in PROFILE_KEYS:
            raise DeviceError(f"{path.name}: unknown field profile.{key}; allowed in [profile]: "
                              f"{', '.join(PROFILE_KEYS)}")
    n = table.get("coefficients", DEFAULT_TABLE_COEFFICIENTS)
    from lamsa.core.shell.profiled import MAX_PROFILE_COEFFICIENTS

    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_PROFILE_COEFFICIENTS:
        raise DeviceError(f"profile.coefficients must be an integer in "
                          f"[1, {MAX_PROFILE_COEFFICIENTS}], got {n!r}")
    out = {}
    for key in ("thickness", "curvature"):
        if key not in table:
            continue
        val = table[key]
        where = f"profile.{key}"
        if isinstance(val, str):
            out[f"{key}_profile"] = _read_profile_table(path.parent / val, where, n)
        elif isinstance(val, list):
            out[f"{key}_profile"] = val
        else:
            raise DeviceError(f"{where} must be a list of cosine coefficients [b1, b2, ...] "
                              f"or the name of an 'X, value' CSV file, got {val!r}")
    return out


def _check_profile(thickness, curvature):
    """The :class:`lamsa.core.shell.profiled.Profile` of the device (DeviceError if bad)."""
    from lamsa.core.shell.profiled import Profile

    for name, val in (("profile.thickness", thickness), ("profile.curvature", curvature)):
        if isinstance(val, (str, bytes, dict)) or not hasattr(val, "__iter__"):
            raise DeviceError(f"{name} must be a list of numbers (cosine coefficients), "
                              f"got {val!r}")
        for v in val:
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise DeviceError(f"{name} must be a list of numbers (cosine coefficients), "
                                  f"got {v!r} in it")
    try:
        return Profile(tuple(float(v) for v in thickness), tuple(float(v) for v in curvature))
    except (ValueError, TypeError) as exc:
        raise DeviceError(f"profile: {exc}") from None


class Device:
    """A physical strip with its latch and environment (beyond the paper; docs/device.md).

    Every keyword is a field of the device file (``FIELDS``): a string with units
    ("5 cm", "4 ± 0.3 GPa"), a pint quantity (scalar or array) or a float / numpy array
    in SI units.  Give one of ``radius_of_curvature``, ``curvature``, ``rise``; ``material``
    (see :mod:`lamsa.materials`) or ``modulus`` and ``density`` (either overrides the
    material's); at most one of ``damping`` (H), ``drag_coefficient`` (eta), ``decay_rate``
    (lambda) -- none means H = 0, with a warning.

    Attributes
    ----------
    values : dict
        Nominal value of every given field (pint quantities; names for material and protocol).
    uncertainty : dict
        Standard deviation of the fields given with ``±`` (pint quantities).
    """

    def __init__(self, **fields):
        # profiles (the [profile] section): cosine coefficients, symmetric and of mean 1 by
        # construction (docs/profiled.md); thickness and curvature are the mean ones
        self.profile = _check_profile(fields.pop("thickness_profile", None) or (),
                                      fields.pop("curvature_profile", None) or ())
        unknown = sorted(set(fields) - set(FIELDS))
        if unknown:
            raise DeviceError(f"unknown device field(s) {', '.join(unknown)}; allowed: "
                              f"{', '.join(FIELDS)}")
        fields = {k: v for k, v in fields.items() if v is not None}
        values, unc = {}, {}
        for name, value in fields.items():
            f = FIELDS[name]
            if f.unit is None:
                if not isinstance(value, str) or not value.strip():
                    raise DeviceError(f"{_where(name)} must be {f.what}, got {value!r}")
                if _PM.match(value) or "±" in value or "+/-" in value:
                    raise DeviceError(f"{_where(name)} is a name and cannot carry an "
                                      f"uncertainty (± is for quantities), got {value!r}")
                values[name] = value.strip()
                continue
            nominal, std = parse_quantity(name, value)
            values[name] = nominal
            if std is not None and np.any(std.magnitude > 0):
                if np.ndim(nominal.magnitude) or np.ndim(std.magnitude):
                    raise DeviceError(f"{_where(name)}: give either an array of values or "
                                      f"one value ± uncertainty, not both")
                unc[name] = std
        for name in REQUIRED:
            if name not in values:
                raise DeviceError(f"missing field {_where(name)} ({FIELDS[name].what}, e.g. "
                                  f"{FIELDS[name].example!r})")
        given = [k for k in CURVATURE_FIELDS if k in values]
        if len(given) != 1:
            raise DeviceError("strip: give exactly one of radius_of_curvature, curvature, rise"
                              + (f" (got {', '.join(given)})" if given else " (missing)"))
        given = [k for k in DAMPING_FIELDS if k in values]
        if len(given) > 1:
            raise DeviceError(f"environment: give at most one of damping, drag_coefficient, "
                              f"decay_rate (got {', '.join(given)})")
        self._material = None
        if "material" in values:
            from lamsa.materials import material

            try:
                self._material = material(values["material"])
            except ValueError as exc:
                raise DeviceError(f"strip.material: {exc}") from None
        for name in ("modulus", "density"):
            if name not in values and self._material is None:
                raise DeviceError(f"missing field strip.{name} (or strip.material; known "
                                  f"materials: see 'lamsa materials'), e.g. "
                                  f"{FIELDS[name].example!r}")
        protocol = values.get("protocol", "exponential")
        from lamsa.core.release import PROTOCOL_NAMES

        if protocol not in PROTOCOL_NAMES:
            raise DeviceError(f"latch.protocol must be one of {', '.join(PROTOCOL_NAMES)}, "
                              f"got {protocol!r}")
        values["protocol"] = protocol
        if "gravity" not in values:
            values["gravity"] = Q_(DEFAULT_GRAVITY)
        self.values = values
        self.uncertainty = unc
        self._si = None

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_toml(cls, path, **overrides) -> "Device":
        """Read a device file (tomllib); keyword ``overrides`` replace its fields (a
        curvature or damping override replaces the file's alternative form as well)."""
        data = _read_toml(path)
        return cls(**_merge(data, overrides))

    @classmethod
    def from_dict(cls, data: dict, **overrides) -> "Device":
        """From a flat dict of fields (as :meth:`to_fields` returns)."""
        return cls(**_merge(dict(data), overrides))

    def to_fields(self) -> dict:
        """The given fields as strings ('5 cm', '4 ± 0.3 GPa'; names as they are)."""
        out = {}
        for k, v in self.values.items():
            if isinstance(v, str):
                out[k] = v
            elif k in self.uncertainty:
                out[k] = (f"{float(v.magnitude)!r} ± {float(self.uncertainty[k].magnitude)!r} "
                          f"{v.units:~}").rstrip()
            else:
                out[k] = (f"{float(v.magnitude)!r} {v.units:~}".rstrip()
                          if np.ndim(v.magnitude) == 0 else v)
        if self.profile.thickness:
            out["thickness_profile"] = list(self.profile.thickness)
        if self.profile.curvature:
            out["curvature_profile"] = list(self.profile.curvature)
        return out

    def replace(self, **changes) -> "Device":
        """A copy with some fields replaced (same rules as overrides)."""
        return Device(**_merge(self.to_fields(), changes))

    # ------------------------------------------------------------------ properties
    @property
    def material(self):
        """The :class:`lamsa.materials.Material` used, or None."""
        return self._material

    @property
    def protocol(self) -> str:
        return self.values["protocol"]

    @property
    def is_array(self) -> bool:
        """Some field holds an array (groups() then returns arrays)."""
        return any(np.ndim(v.magnitude) for v in self.values.values() if not isinstance(v, str))

    @property
    def has_uncertainty(self) -> bool:
        return bool(self.uncertainty)

    @property
    def damping_kind(self) -> str:
        for k in DAMPING_FIELDS:
            if k in self.values:
                return k
        return "damping"

    def quantity(self, name: str) -> pint.Quantity:
        """Nominal value of a physical field, with material defaults and derived curvature."""
        if name == "curvature":
            return Q_(self.si()["curvature"], "1/m")
        if name in ("modulus", "density") and name not in self.values:
            m = self._material
            return Q_(m.modulus if name == "modulus" else m.density, FIELDS[name].unit)
        if name == "damping" and not any(k in self.values for k in DAMPING_FIELDS):
            return Q_(0.0, "")
        return self.values[name]

    def si(self, overrides: dict | None = None) -> dict:
        """SI magnitudes (floats or arrays) of every physical input, curvature resolved.

        ``overrides`` maps field names to SI values (arrays for Monte Carlo samples).
        """
        if self._si is None or overrides:
            v = {}
            for name in ("length", "width", "thickness", "modulus", "density", "release_time",
                         "gravity"):
                v[name] = self.quantity(name).to(FIELDS[name].unit).magnitude
            kind = self.damping_kind
            v["damping_value"] = (self.values[kind].to(FIELDS[kind].unit).magnitude
                                  if kind in self.values else 0.0)
            cname = next(k for k in CURVATURE_FIELDS if k in self.values)
            v["_curvature_field"] = (cname, self.values[cname].to(FIELDS[cname].unit).magnitude)
            for k, val in (overrides or {}).items():
                if k in DAMPING_FIELDS:
                    v["damping_value"] = val
                elif k in CURVATURE_FIELDS:
                    v["_curvature_field"] = (k, val)
                else:
                    v[k] = val
            cname, cval = v.pop("_curvature_field")
            if cname == "curvature":
                v["curvature"] = cval
            elif cname == "radius_of_curvature":
                v["curvature"] = 1.0 / np.asarray(cval, dtype=float)
            else:
                v["curvature"] = curvature_from_rise(cval, v["length"])
            v["damping_kind"] = kind
            if overrides:
                return v
            self._si = v
        return dict(self._si)

    # ------------------------------------------------------------------ groups, scales
    def section(self) -> CrossSection:
        """The strip's rectangle w x h (issue 19: EI = E w h^3/12, mu = rho w h)."""
        return rectangle_section(self.quantity("width"), self.quantity("thickness"))

    def groups(self) -> dict:
        """beta, tau, damping (H) and curvature_length (K) as floats (arrays for array
        devices): eq:groups with EI = E w h^3/12, mu = rho w h."""
        if self.is_array:
            g = groups_si(**self.si())
            return {"beta": g["beta"], "tau": g["tau"], "damping": g["H"],
                    "curvature_length": g["K"]}
        sec = self.section()
        B = bending_stiffness(self.quantity("modulus"), sec)
        mu = mass_per_length(self.quantity("density"), sec)
        l = self.quantity("length")
        k = self.quantity("curvature")
        kind = self.damping_kind
        if kind == "damping":
            H = float(self.quantity("damping").to("").magnitude)
        elif kind == "drag_coefficient":
            H = damping_number(self.values[kind], B, mu, l)
        else:
            H = float((2 * self.values[kind] * time_scale(B, mu, l)).to("").magnitude)
        t_u = self.quantity("release_time")
        tau = (0.0 if t_u.magnitude == 0 else unlatching_time_number(t_u, B, mu, l))
        return {
            "beta": elastogravity_number(B, mu, l, k, self.quantity("gravity")),
            "tau": tau,
            "damping": H,
            "curvature_length": curvature_length(l, k),
        }

    def scales(self) -> dict:
        """The natural units as pint quantities: time t0, length l, height kappa0 l^2,
        velocity kappa0 l^2/t0, force EI kappa0/l, energy EI kappa0^2 l, power
        EI kappa0^2 l/t0, mass mu l, bending stiffness EI, mass per length mu."""
        sec = self.section()
        B = bending_stiffness(self.quantity("modulus"), sec)
        mu = mass_per_length(self.quantity("density"), sec)
        l = self.quantity("length").to("m")
        k = self.quantity("curvature")
        t0 = time_scale(B, mu, l)
        hgt = height_scale(l, k)
        en = energy_scale(B, l, k)
        return {"time": t0, "length": l, "height": hgt, "velocity": (hgt / t0).to("m/s"),
                "force": force_scale(B, l, k), "energy": en, "power": (en / t0).to("W"),
                "mass": (mu * l).to("kg"), "bending_stiffness": B.to("N m^2"),
                "mass_per_length": mu.to("kg/m")}

    # ------------------------------------------------------------------ latch mechanism
    def latch_mechanism(self):
        """The ``[latch]`` mechanism fields as a :class:`lamsa.core.latch.Latch` in the
        shell's groups (docs/latch.md): M = m_L/(mu l), F = F_max/(|F0| EI kappa0/l),
        V = v/(kappa0 l^2/t0), R, the runway, the width and the contact start in kappa0 l^2.
        ``mechanism`` (parabolic, circular) is required; a ``latch_speed`` replaces the
        motor."""
        from lamsa.core.shell.statics import latch_force
        from lamsa.latch import make_latch

        if "mechanism" not in self.values:
            raise DeviceError("latch.mechanism is not given (parabolic or circular): the "
                              "device has no latch mechanism")
        if self.is_array:
            raise DeviceError("latch.mechanism: array devices are not supported")
        sc = self.scales()
        beta = float(self.groups()["beta"])
        hold = abs(latch_force(beta, SIGN)) * sc["force"]

        def ratio(name, scale, default=None):
            if name not in self.values:
                return default
            return float((self.values[name] / scale).to("").magnitude)

        kw = {}
        if "latch_speed" in self.values:
            kw["latch_speed"] = ratio("latch_speed", sc["velocity"])
        else:
            kw["motor_force"] = ratio("motor_force", hold)
            kw["motor_speed"] = ratio("motor_speed", sc["velocity"])
        try:
            return make_latch(self.values["mechanism"],
                              latch_mass=ratio("latch_mass", sc["mass"], 1.0),
                              friction=float(self.quantity("friction").to("").magnitude)
                              if "friction" in self.values else 0.0,
                              latch_radius=ratio("latch_radius", sc["height"], 0.1),
                              runway=ratio("runway", sc["height"], 0.0),
                              latch_width=ratio("latch_width", sc["height"]),
                              contact_start=ratio("contact_start", sc["height"], 0.0), **kw)
        except ValueError as exc:
            raise DeviceError(f"latch mechanism: {exc}") from None

    # ------------------------------------------------------------------ prediction
    def predict(self, model: str = "auto", samples: int = 0, seed: int | None = 0,
                progress: bool = False, max_cost: float | None = None) -> "Prediction":
        """The jump in SI units with the model chosen (``auto``, ``linear``, ``nonlinear``)
        and, with ± inputs or ``samples`` > 0, Monte Carlo uncertainty (docs/device.md).
        ``max_cost`` [s]: refuse (ValueError) before any solve a prediction whose modelled
        cost (:func:`lamsa.uncertainty.predict_cost`, a worst case) exceeds it (docs/limits.md;
        the command line's default ``lamsa predict --max-cost``); None: no bound."""
        from lamsa.uncertainty import predict_device

        return predict_device(self, model=model, samples=samples, seed=seed, progress=progress,
                              max_cost=max_cost)

    def __repr__(self) -> str:
        return f"Device({', '.join(f'{k}={v!r}' for k, v in self.to_fields().items())})"


def _merge(data: dict, overrides: dict) -> dict:
    out = dict(data)
    for k, v in overrides.items():
        if v is None:
            continue
        for group in (CURVATURE_FIELDS, DAMPING_FIELDS):
            if k in group:
                for other in group:
                    out.pop(other, None)
        out[k] = v
    return out


@dataclass(frozen=True)
class Prediction:
    """The jump of one device in SI units (beyond the paper; docs/device.md).

    Top-level answers come from ``model`` ("linear" or "nonlinear"); ``predictions`` holds
    the full answer of every model run; ``uncertainty`` the Monte Carlo summary (or None).
    """

    groups: dict
    model: str
    model_reason: str
    jumped: bool
    t_jump_s: float | None
    takeoff_velocity_m_s: float | None
    jump_height_m: float
    efficiency_percent: float
    stored_energy_J: float
    latch_force_N: float
    peak_power_W: float | None
    warnings: list
    predictions: dict
    uncertainty: dict | None = None
    device: dict = field(default_factory=dict)
    scales: dict = field(default_factory=dict)
    #: Monte Carlo samples ({"outputs": {key: array}, "jumped": array}) or None; not in JSON
    samples: dict | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        """The JSON object of ``lamsa predict --json``."""
        d = {
            "groups": dict(self.groups), "model": self.model, "model_reason": self.model_reason,
            "jumped": self.jumped, "t_jump_s": self.t_jump_s,
            "takeoff_velocity_m_s": self.takeoff_velocity_m_s,
            "jump_height_m": self.jump_height_m, "efficiency_percent": self.efficiency_percent,
            "stored_energy_J": self.stored_energy_J, "latch_force_N": self.latch_force_N,
            "peak_power_W": self.peak_power_W, "warnings": list(self.warnings),
            "predictions": self.predictions,
        }
        if self.uncertainty is not None:
            d["uncertainty"] = self.uncertainty
        d["device"] = self.device
        d["scales"] = self.scales
        return d
