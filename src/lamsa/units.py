"""Physical units at the edge of lamsa: parameters -> dimensionless groups and scales, and back.

The core works in the paper's natural units (SI "Scaling and slender-body approximation"):
lateral lengths by l, heights by l^2 |kappa0|, times by (rho h l^4/(E I))^{1/2}, vertical
forces (per width) by E I |kappa0| / l, energies (per width) by E I kappa0^2 l.  The groups
are (main text eq:groups, SI eq:groups)::

    beta = E I |kappa0| / (rho g h l^2),   H = 2 eta l^2 / (E I rho h)^{1/2},
    tau = t_u (E I / (rho h l^4))^{1/2},   K = l |kappa0|.

Everything here is written with the bending stiffness ``B = E I`` and the mass per length
``mu = rho A``.  For the paper's 2D strip (per unit width) ``I = h^3/12``, ``A = h``: B is
per width [N m], mu per width [kg m^-2], forces and energies come out per width.  For a
rod (the larva), ``I = pi r^4/4``, ``A = pi r^2``: B [N m^2], mu [kg m^-1], forces [N] and
energies [J].  The drag ``eta`` is then per area [N s m^-3] or per length [N s m^-2].

pint quantities go in and out; plain floats are taken to be SI.  One small function per
scale conversion (galpy habit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pint

from lamsa.core._validate import check_positive

__all__ = [
    "ureg",
    "Q_",
    "CrossSection",
    "plate_section",
    "rod_section",
    "square_section",
    "bending_stiffness",
    "mass_per_length",
    "time_scale",
    "length_scale",
    "height_scale",
    "force_scale",
    "energy_scale",
    "elastogravity_number",
    "damping_number",
    "unlatching_time_number",
    "curvature_length",
    "unlatching_time",
    "drag_coefficient",
    "modulus_from_beta",
    "Shell",
    "Scales",
    "Groups",
]

ureg = pint.get_application_registry()
Q_ = ureg.Quantity

STANDARD_GRAVITY = Q_(9.81, "m/s^2")  # the value used for every number in the paper


def _q(value, unit: str, name: str) -> pint.Quantity:
    """A pint quantity in ``unit``: floats are SI; wrong dimensions raise ValueError."""
    if isinstance(value, pint.Quantity):
        try:
            q = value.to(unit)
        except pint.DimensionalityError:
            raise ValueError(f"{name} must have units of {unit}, got {value.units}") from None
    else:
        q = Q_(float(value), unit)
    check_positive(name, q.magnitude)
    return q


@dataclass(frozen=True)
class CrossSection:
    """Second moment ``I`` and area ``A`` of a cross-section, with what they are per.

    ``per_width=True``: the paper's plate, I [m^3] and A [m] per unit width.
    """

    kind: str
    second_moment: pint.Quantity
    area: pint.Quantity
    per_width: bool


def plate_section(h) -> CrossSection:
    """Plate of thickness ``h``, per unit width: I = h^3/12, A = h (SI "2D model")."""
    h = _q(h, "m", "thickness")
    return CrossSection("plate", (h**3 / 12).to("m^3"), h, True)


def rod_section(r) -> CrossSection:
    """Solid circular rod of radius ``r``: I = pi r^4/4, A = pi r^2 (main text, larva)."""
    r = _q(r, "m", "radius")
    return CrossSection("rod", (math.pi * r**4 / 4).to("m^4"), (math.pi * r**2).to("m^2"), False)


def square_section(h) -> CrossSection:
    """Square h x h (the plate of width h): I = h^4/12, A = h^2 (beyond the paper)."""
    h = _q(h, "m", "thickness")
    return CrossSection("square", (h**4 / 12).to("m^4"), (h**2).to("m^2"), False)


def bending_stiffness(E, section: CrossSection) -> pint.Quantity:
    """B = E I [N m] per width (plate) or [N m^2] (rod)."""
    E = _q(E, "Pa", "E")
    return (E * section.second_moment).to("N m" if section.per_width else "N m^2")


def mass_per_length(rho, section: CrossSection) -> pint.Quantity:
    """mu = rho A [kg m^-2] per width (plate) or [kg m^-1] (rod)."""
    rho = _q(rho, "kg/m^3", "rho")
    return (rho * section.area).to("kg/m^2" if section.per_width else "kg/m")


def time_scale(B, mu, length) -> pint.Quantity:
    """t* = (mu l^4 / B)^{1/2} [s] (SI "Scaling")."""
    return ((mu * length**4 / B) ** 0.5).to("s")


def length_scale(length) -> pint.Quantity:
    """Lateral length scale l [m]."""
    return _q(length, "m", "length")


def height_scale(length, kappa0) -> pint.Quantity:
    """Height scale l^2 |kappa0| [m]."""
    return (_q(length, "m", "length") ** 2 * abs(_kappa(kappa0))).to("m")


def force_scale(B, length, kappa0) -> pint.Quantity:
    """Vertical force scale B |kappa0| / l [N/m per width, or N]."""
    return (B * abs(_kappa(kappa0)) / length).to_base_units().to(
        "N/m" if B.check("[force] * [length]") else "N")


def energy_scale(B, length, kappa0) -> pint.Quantity:
    """Energy scale B kappa0^2 l [J/m per width, or J]."""
    return (B * _kappa(kappa0) ** 2 * length).to_base_units().to(
        "J/m" if B.check("[force] * [length]") else "J")


def _kappa(kappa0) -> pint.Quantity:
    if isinstance(kappa0, pint.Quantity):
        k = kappa0.to("1/m")
    else:
        k = Q_(float(kappa0), "1/m")
    if not (math.isfinite(k.magnitude) and k.magnitude != 0):
        raise ValueError(f"kappa0 must be a non-zero finite curvature, got {kappa0!r}")
    return k


def elastogravity_number(B, mu, length, kappa0, g=STANDARD_GRAVITY) -> float:
    """beta = B |kappa0| / (mu g l^2) [-] (eq:groups)."""
    g = _q(g, "m/s^2", "g")
    return float((B * abs(_kappa(kappa0)) / (mu * g * length**2)).to("").magnitude)


def damping_number(eta, B, mu, length) -> float:
    """H = 2 eta l^2 / (B mu)^{1/2} [-] (eq:groups); eta per area (plate) or per length (rod)."""
    return float((2 * eta * length**2 / (B * mu) ** 0.5).to("").magnitude)


def unlatching_time_number(t_u, B, mu, length) -> float:
    """tau = t_u / t* [-] (main text after eqn:ForceBC)."""
    return float((_q(t_u, "s", "t_u") / time_scale(B, mu, length)).to("").magnitude)


def curvature_length(length, kappa0) -> float:
    """K = l |kappa0| [-] (SI "Non-linear model")."""
    return float((_q(length, "m", "length") * abs(_kappa(kappa0))).to("").magnitude)


def unlatching_time(tau: float, B, mu, length) -> pint.Quantity:
    """Inverse of :func:`unlatching_time_number`: t_u = tau t* [s]."""
    return (check_positive("tau", tau) * time_scale(B, mu, length)).to("s")


def drag_coefficient(H: float, B, mu, length) -> pint.Quantity:
    """Inverse of :func:`damping_number`: eta = H (B mu)^{1/2} / (2 l^2)."""
    eta = check_positive("H", H) * (B * mu) ** 0.5 / (2 * length**2)
    return eta.to("N s/m^3" if B.check("[force] * [length]") else "N s/m^2")


def modulus_from_beta(beta: float, section: CrossSection, rho, length, kappa0,
                      g=STANDARD_GRAVITY) -> pint.Quantity:
    """Inverse of :func:`elastogravity_number` for E: E = beta mu g l^2 / (I |kappa0|) [Pa]."""
    mu = mass_per_length(rho, section)
    g = _q(g, "m/s^2", "g")
    return (check_positive("beta", beta) * mu * g * length**2
            / (section.second_moment * abs(_kappa(kappa0)))).to("Pa")


@dataclass(frozen=True)
class Groups:
    """The dimensionless groups of one physical shell (eq:groups)."""

    beta: float
    H: float
    tau: float
    curvature_length: float
    curvature_sign: int


@dataclass(frozen=True)
class Scales:
    """The natural units of one physical shell; multiply a dimensionless value to get back."""

    time: pint.Quantity
    length: pint.Quantity
    height: pint.Quantity
    force: pint.Quantity
    energy: pint.Quantity

    def to_time(self, T: float) -> pint.Quantity:
        """t = T t*."""
        return T * self.time

    def to_height(self, Z: float) -> pint.Quantity:
        """z = Z l^2 |kappa0|."""
        return Z * self.height

    def to_force(self, F: float) -> pint.Quantity:
        """f = F B |kappa0| / l."""
        return F * self.force

    def to_energy(self, E: float) -> pint.Quantity:
        """e = E B kappa0^2 l."""
        return E * self.energy


@dataclass(frozen=True)
class Shell:
    """A physical shell: material, cross-section, geometry, drag, gravity, unlatching time.

    ``kappa0`` is signed (negative: the paper's arch).  Floats are SI.
    """

    E: pint.Quantity
    rho: pint.Quantity
    section: CrossSection
    length: pint.Quantity
    kappa0: pint.Quantity
    eta: pint.Quantity | None = None
    t_u: pint.Quantity | None = None
    g: pint.Quantity = STANDARD_GRAVITY

    @classmethod
    def create(cls, *, E, rho, section: CrossSection, length, kappa0, eta=None, t_u=None,
               g=STANDARD_GRAVITY) -> "Shell":
        """Validate and convert every parameter to a pint quantity."""
        unit_eta = "N s/m^3" if section.per_width else "N s/m^2"
        return cls(
            E=_q(E, "Pa", "E"), rho=_q(rho, "kg/m^3", "rho"), section=section,
            length=_q(length, "m", "length"), kappa0=_kappa(kappa0),
            eta=None if eta is None else _q(eta, unit_eta, "eta"),
            t_u=None if t_u is None else _q(t_u, "s", "t_u"), g=_q(g, "m/s^2", "g"),
        )

    @property
    def B(self) -> pint.Quantity:
        """Bending stiffness E I."""
        return bending_stiffness(self.E, self.section)

    @property
    def mu(self) -> pint.Quantity:
        """Mass per length rho A."""
        return mass_per_length(self.rho, self.section)

    def scales(self) -> Scales:
        """The natural units of this shell."""
        B, mu, l, k = self.B, self.mu, self.length, self.kappa0
        return Scales(time_scale(B, mu, l), length_scale(l), height_scale(l, k),
                      force_scale(B, l, k), energy_scale(B, l, k))

    def groups(self) -> Groups:
        """beta, H, tau (``nan`` where eta or t_u is not given), K and sign(kappa0)."""
        B, mu, l = self.B, self.mu, self.length
        return Groups(
            beta=elastogravity_number(B, mu, l, self.kappa0, self.g),
            H=math.nan if self.eta is None else damping_number(self.eta, B, mu, l),
            tau=math.nan if self.t_u is None else unlatching_time_number(self.t_u, B, mu, l),
            curvature_length=curvature_length(l, self.kappa0),
            curvature_sign=1 if self.kappa0.magnitude > 0 else -1,
        )

    @classmethod
    def from_groups(cls, groups: Groups, *, rho, section: CrossSection, length,
                    g=STANDARD_GRAVITY) -> "Shell":
        """The shell with given groups, density, section and length (inverse of groups())."""
        l = _q(length, "m", "length")
        kappa0 = groups.curvature_sign * check_positive(
            "curvature_length", groups.curvature_length) / l
        E = modulus_from_beta(groups.beta, section, rho, l, kappa0, g)
        B, mu = bending_stiffness(E, section), mass_per_length(rho, section)
        eta = None if not math.isfinite(groups.H) else drag_coefficient(groups.H, B, mu, l)
        t_u = None if not math.isfinite(groups.tau) else unlatching_time(groups.tau, B, mu, l)
        return cls.create(E=E, rho=rho, section=section, length=l, kappa0=kappa0, eta=eta,
                          t_u=t_u, g=g)
